// FreeSurfer MGH volumes (extract/src/mgh.cpp; read_volume_input(): the first byte picks .mgh or
// .mgz, labels or intensities, and whether non-finite intensities are counted; the rest is the
// file), within libFuzzer's memory limit: the header's size is checked against the machine and
// the file before anything is allocated.
#include "volume_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fabrica::fuzz::read_volume_input(data, size, "volume.mgh", "volume.mgz");
  return 0;
}
