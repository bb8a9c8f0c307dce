// Volumes through ITK: the first byte picks the format (NIfTI, gzipped NIfTI, NRRD, MetaImage),
// the rest is the file. Any bytes either read to a volume whose voxel count matches its grid,
// or throw one Error naming the file, with no more memory than max_voxels() allows.
#include <cmath>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "fuzz_support.h"
#include "volume_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fabrica;
  if (size < 1) return 0;
  static const char* kNames[] = {"volume.nii", "volume.nii.gz", "volume.nrrd", "volume.mha"};
  const auto path = fuzz::input_file(kNames[data[0] % 4], fuzz::as_text(data + 1, size - 1));
  const bool labels = (data[0] / 4) % 2 == 0;
  fuzz::check_image_info(path);
  try {
    if (labels) {
      const LabelVolume v = read_label_volume(path);
      FABRICA_FUZZ_CHECK(std::int64_t(v.labels.size()) == v.grid.voxels(), "label count");
    } else {
      ReadOptions o;
      o.allow_nonfinite = data[0] >= 128;
      const IntensityVolume v = read_intensity_volume(path, o);
      FABRICA_FUZZ_CHECK(std::int64_t(v.values.size()) == v.grid.voxels(), "value count");
    }
  } catch (const Error& e) {
    fuzz::expect_error(e, path);
  }
  return 0;
}
