#pragma once
// Uniform subsampling of point sets.

#include "fabrica/illustrate/point_set.h"

namespace fabrica {

// At most one point per cube of side `cell_mm` of a world-aligned grid: the one nearest the
// cube's centre. Order of first appearance is kept; spacing becomes max(spacing, cell_mm).
PointSet subsample(const PointSet& points, double cell_mm);

}  // namespace fabrica
