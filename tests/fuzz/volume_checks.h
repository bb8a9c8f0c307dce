#pragma once
// What the volume, inr and mgh targets require of any volume file: its header reads to a grid
// of voxels with a positive finite spacing and a finite origin, or throws one Error naming it.
#include <cmath>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "fuzz_support.h"

namespace fabrica::fuzz {

inline void check_image_info(const std::filesystem::path& path) {
  try {
    const ImageInfo info = read_image_info(path);
    note(info.component + " " + std::to_string(info.grid.voxels()) + " voxels");
    FABRICA_FUZZ_CHECK(info.grid.voxels() > 0, "an image of no voxels");
    for (int a = 0; a < 3; ++a)
      FABRICA_FUZZ_CHECK(info.grid.spacing[a] > 0 && std::isfinite(info.grid.spacing[a]) &&
                             std::isfinite(info.grid.origin[a]),
                         "a spacing or origin that is not a positive finite number");
  } catch (const Error& e) {
    expect_error(e, path);
  }
}

// The inr and mgh targets' input: the first byte picks the name (`plain` when even, `packed`
// when odd; zlib reads plain bytes as they are), labels or intensities (bit 1), and whether
// non-finite intensities are counted (128 and up); the rest is the file. It reads to a volume
// whose voxel count matches its grid, every intensity finite, or throws one Error naming it.
inline void read_volume_input(const std::uint8_t* data, std::size_t size, const char* plain,
                              const char* packed) {
  if (size < 1) return;
  const auto path = input_file(data[0] % 2 ? packed : plain, as_text(data + 1, size - 1));
  check_image_info(path);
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
    expect_error(e, path);
  }
}

}  // namespace fabrica::fuzz
