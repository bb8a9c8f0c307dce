// INRIMAGE volumes through CGAL's ImageIO (read_volume_input(): the first byte picks .inr or
// .inr.gz, labels or intensities, and whether non-finite intensities are counted; the rest is
// the file), within libFuzzer's memory limit: Fabrica checks the header's size and the data
// before CGAL allocates.
#include "volume_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fabrica::fuzz::read_volume_input(data, size, "volume.inr", "volume.inr.gz");
  return 0;
}
