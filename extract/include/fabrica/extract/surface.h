#pragma once
// Surface points of segmented structures: the 2005 paper's Section 3.1. For each selected
// structure S, the shell C = S - erode(S) with the 3x3x3 box (voxels on the volume's border
// count as surface), and at each shell voxel an outward unit normal from the gradient of
// the mask of S.

#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/point_set.h"

namespace fabrica {

enum class NormalMethod {
  // Gradient of the mask smoothed by a Gaussian of `smooth_mm`; with `subvoxel`, the point
  // moves onto the smoothed mask's 0.5 level. The default.
  smoothed,
  // Central differences of the raw binary mask at the voxel centre (the paper's method):
  // normals quantised to a few dozen directions. For comparison.
  binary_gradient,
};

struct SurfaceOptions {
  NormalMethod normals = NormalMethod::smoothed;
  // Gaussian sigma in mm; 0 means the largest voxel spacing, but at most twice the smallest. Each
  // axis takes at least 0.6 voxels, so thick CT slices are still smoothed across, and at most
  // kMaxSigmaVoxels.
  double smooth_mm = 0.0;
  bool subvoxel = true;
  // Worker threads; 0 means one per core.
  int threads = 0;
  // Called from one thread with the fraction done, in [0, 1].
  std::function<void(double)> progress;
};

// The largest Gaussian sigma, in voxels along any axis, that surface_points() accepts.
inline constexpr double kMaxSigmaVoxels = 8.0;

// The Gaussian sigma in mm that `options` asks for on `grid`.
double smoothing_sigma_mm(const Grid& grid, const SurfaceOptions& options);

// Which structure each label belongs to: labels mapped to the same set form one mask (a
// union of labels); unmapped labels are background.
class LabelSets {
 public:
  void add(std::int32_t label, int set);
  int set_of(std::int32_t label) const;
  int sets() const { return sets_; }
  bool empty() const { return map_.empty(); }
  const std::map<std::int32_t, int>& map() const { return map_; }

 private:
  std::map<std::int32_t, int> map_;
  int sets_ = 0;
};

// One PointSet per set of `sets`, positions and normals in RAS mm, spacing the largest voxel
// spacing. Points come in voxel order (k, then j, then i), whatever the thread count.
// Where a structure is one voxel thin the mask has no gradient across it; such a voxel
// gives one point at the centre of each exposed face instead, so both sides are drawn.
std::vector<PointSet> surface_points(const std::vector<std::int32_t>& labels, const Grid& grid,
                                     const LabelSets& sets, const SurfaceOptions& options = {});
// The same for a binary mask (non-zero = inside); one PointSet.
PointSet surface_points(const std::vector<std::uint8_t>& mask, const Grid& grid,
                        const SurfaceOptions& options = {});

// The shell voxels of each set, as linear voxel indices in increasing order.
std::vector<std::vector<std::int64_t>> shell_voxels(const std::vector<std::int32_t>& labels,
                                                    const Grid& grid, const LabelSets& sets);

}  // namespace fabrica
