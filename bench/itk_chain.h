#pragma once
// The 2005 paper's own pipeline, in ITK: per label, a binary mask, BinaryErodeImageFilter
// (3x3x3 box), a subtraction for the shell, and DerivativeImageFilter along each axis for
// the normals at the shell voxels.

#include <cstdint>
#include <vector>

#include "fabrica/extract/volume.h"

namespace fabrica::bench {

// Returns the number of shell points of `label`.
std::size_t itk_chain(const std::vector<std::int32_t>& labels, const Grid& grid,
                      std::int32_t label);

}  // namespace fabrica::bench
