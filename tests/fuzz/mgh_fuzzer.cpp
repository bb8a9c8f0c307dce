// FreeSurfer MGH volumes (extract/src/mgh.cpp): the first byte picks the name (.mgh or .mgz, read
// alike: zlib reads plain bytes as they are), labels or intensities, and whether non-finite
// intensities are counted; the rest is the file. Any bytes either read to a volume whose voxel
// count matches its grid, or throw one Error naming the file, within libFuzzer's memory limit
// (the header's size is checked against the machine and the file before anything is
// allocated).
#include <cmath>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "fuzz_support.h"
#include "volume_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fabrica;
  if (size < 1) return 0;
  const auto path = fuzz::input_file(data[0] % 2 ? "volume.mgz" : "volume.mgh",
                                     fuzz::as_text(data + 1, size - 1));
  fuzz::check_image_info(path);
  try {
    if ((data[0] / 2) % 2 == 0) {
      const LabelVolume v = read_label_volume(path);
      FABRICA_FUZZ_CHECK(std::int64_t(v.labels.size()) == v.grid.voxels(), "label count");
    } else {
      ReadOptions o;
      o.allow_nonfinite = data[0] >= 128;
      const IntensityVolume v = read_intensity_volume(path, o);
      FABRICA_FUZZ_CHECK(std::int64_t(v.values.size()) == v.grid.voxels(), "value count");
      for (float x : v.values) FABRICA_FUZZ_CHECK(std::isfinite(x), "a value not finite");
    }
  } catch (const Error& e) {
    fuzz::expect_error(e, path);
  }
  return 0;
}
