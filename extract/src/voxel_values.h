#pragma once
// Private to extract/: how a voxel is named in a message, and the check that values read
// exactly (wide integers, floats) are labels. Shared by the ITK and INRIMAGE readers.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/memory.h"

namespace fabrica::detail {

// "(i, j, k)" of a linear voxel index of `g`.
inline std::string voxel_string(const Grid& g, std::int64_t index) {
  const std::int64_t i = index % g.size[0], j = (index / g.size[0]) % g.size[1],
                     k = index / (g.size[0] * g.size[1]);
  return "(" + std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) + ")";
}

// Each value as an int32 label; throws Error naming the file and the first voxel that is NaN,
// not an integer or outside int32.
inline std::vector<std::int32_t> labels_from_values(const std::filesystem::path& path,
                                                    const Grid& grid,
                                                    const std::vector<double>& values) {
  std::vector<std::int32_t> labels(values.size());
  for (std::size_t n = 0; n < values.size(); ++n) {
    const double x = values[n];
    const auto at = [&] { return voxel_string(grid, static_cast<std::int64_t>(n)); };
    if (std::isnan(x)) throw Error(FileLoc(path), "NaN at voxel " + at() + " of a label image");
    if (x != std::floor(x) || x < -2147483648.0 || x > 2147483647.0)
      throw Error(FileLoc(path),
                  "value " + std::to_string(x) + " at voxel " + at() +
                      " is not a label (an integer); for an intensity image use --threshold");
    labels[n] = static_cast<std::int32_t>(x);
  }
  return labels;
}

// A layered segmentation's labels (LabelVolume::labels): each voxel's first segment, the lowest
// layer's, 0 where no layer has one. Shared by the .seg.nrrd and DICOM SEG readers.
inline std::vector<std::int32_t> lowest_layer_labels(
    const std::vector<std::vector<std::int32_t>>& layers, std::size_t voxels) {
  std::vector<std::int32_t> labels = huge_vector<std::int32_t>(voxels);
  std::fill(labels.begin(), labels.end(), 0);
  for (auto k = layers.size(); k-- > 0;)
    for (std::size_t i = 0; i < voxels; ++i)
      if (layers[k][i]) labels[i] = layers[k][i];
  return labels;
}

}  // namespace fabrica::detail
