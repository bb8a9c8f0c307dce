#pragma once
// One smooth closed surface of a selection in a volume: what points, polygons and
// `fabrica extract` all take (docs/extract.md, "The smooth surface"). Surface nets on the voxel
// grid, with each sign change between two slices of a thick-slice volume placed by shape-based
// interpolation of the slices' in-plane signed distances, then smoothed by a non-shrinking
// low-pass filter (Taubin's windowed sinc) and by normal filtering, while each vertex stays
// inside its own cell of voxel centres, so that every voxel centre of the selection stays
// inside the surface and every other one outside. Its vertices carry their own normals
// (Mesh::normals), averaged over a few cells.

#include <cstdint>
#include <functional>
#include <vector>

#include "fabrica/extract/surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/mesh.h"

namespace fabrica {

struct SmoothSurfaceOptions {
  // Terms of the windowed-sinc smoothing filter; 0 is none, the raw surface net.
  int iterations = 40;
  // Its pass band, in the eigenvalues of the mesh's Laplacian, (0, 2]: lower is smoother.
  double pass_band = 0.1;
  // Then normal filtering: steps of averaging the faces' normals over their neighbours (on
  // isotropic voxels; scaled by the finest over the coarsest spacing), and steps of moving the
  // vertices to fit them. 0 in either: none.
  int normal_steps = 15;
  int normal_moves = 20;
  // Then the vertices' own normals (Mesh::normals): their faces', averaged with their
  // neighbours' this many times. 0: none, the faces' normals.
  int vertex_normal_steps = 16;
  // Take each run of equal slices once, at its centre, along an axis whose slices repeat (a
  // volume resampled by nearest neighbour: a quarter or more of its neighbouring non-empty
  // slices equal, in runs of at most three). Its voxel centres then need not keep their sides.
  bool merge_repeated_slices = true;
  // Worker threads, over the sets; 0 means one per core.
  int threads = 0;
  // Called from one thread with the fraction of sets done, in [0, 1].
  std::function<void(double)> progress;
};

// One triangle mesh per set of `sets` in RAS mm, closed, wound outward (counter-clockwise seen
// from outside); empty for a set with no voxel. Voxels on the volume's border are closed off as
// if the volume were padded with background.
std::vector<Mesh> smooth_surfaces(const std::vector<std::int32_t>& labels, const Grid& grid,
                                  const LabelSets& sets, const SmoothSurfaceOptions& options = {});
// The same for a binary mask (non-zero = inside). Throws Error for an empty mask.
Mesh smooth_surface(const std::vector<std::uint8_t>& mask, const Grid& grid,
                    const SmoothSurfaceOptions& options = {});

// The default distance between surface samples, in smallest voxel spacings. Disks a voxel wide
// reached past the contour at a structure's sharper bends by up to their radius, and their
// halftone dots were coarse at print sizes (19 pixels a millimetre in scenes/brain.toml).
inline constexpr double kSampleSpacing = 0.5;

// Points on a smooth surface of a volume on `grid`, as every stage takes them: blue noise
// (resample(), with `seed` and `threads`) kSampleSpacing smallest voxel spacings apart (or
// `spacing` mm where it is > 0), normals interpolated from the surface's, closed when the mesh
// is. Throws Error for a mesh of no area.
PointSet surface_samples(const Mesh& mesh, const Grid& grid, double spacing = 0,
                         std::uint64_t seed = 0, int threads = 0);

}  // namespace fabrica
