// DICOM SEG (extract/src/dicom_seg.cpp, through DCMTK's dcmseg; read_volume_input(): the first
// byte picks labels or intensities, which a SEG refuses; the rest is the file): frames placed by
// their functional groups, segments into layers, all within the machine's memory.
#include "volume_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fabrica::fuzz::read_volume_input(data, size, "seg.dcm", "segmentation.dcm");
  return 0;
}
