#pragma once
// Raw point clouds (PLY or XYZ without normals): normals estimated and consistently oriented
// with CGAL's point set processing.

#include <cstddef>
#include <filesystem>

#include "fabrica/illustrate/point_set.h"

namespace fabrica {

struct NormalEstimate {
  int neighbours = 18;         // k of the jet fit and of the orientation's graph
  std::size_t unoriented = 0;  // out: points whose normal could not be oriented (dropped)
  std::size_t coincident = 0;  // out: repeats of a position already in the set (dropped)
};

// Unit normals for `points` by jet fitting over k neighbours (CGAL::jet_estimate_normals),
// oriented consistently along a minimum spanning tree (CGAL::mst_orient_normals) and then
// outward: the point farthest from the centroid faces away from it. Points whose normal cannot
// be oriented are dropped and counted, and so are repeats of a position already in the set (a
// neighbourhood of coincident points has no plane to fit: Eigen 3.4's SVD crashes on it). The
// spacing becomes CGAL::compute_average_spacing over 6 neighbours. Throws Error for fewer than k +
// 1 points.
PointSet estimate_normals(PointSet points, NormalEstimate& options);

// A point set from PLY (read_ply) or XYZ ("x y z" or "x y z nx ny nz" per line, CGAL's reader),
// with normals estimated where the file has none. Throws Error naming the file.
PointSet read_point_cloud(const std::filesystem::path& path, NormalEstimate* estimate = nullptr);

}  // namespace fabrica
