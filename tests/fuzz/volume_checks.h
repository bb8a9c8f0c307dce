#pragma once
// What the volume and inr targets both require of any volume file: its header reads to a grid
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

}  // namespace fabrica::fuzz
