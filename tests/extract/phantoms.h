#pragma once
// Analytic phantoms voxelised in the tests: a voxel is inside when its centre is.

#include <functional>
#include <string>
#include <vector>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/camera.h"

namespace fabrica::test {

struct Phantom {
  std::string name;
  Grid grid;
  std::vector<std::int32_t> labels;
  // Distance in mm from a world point to the analytic surface (exact or first-order).
  std::function<double(const glm::dvec3&)> distance;
  // Outward unit normal of the analytic surface nearest a world point.
  std::function<glm::dvec3(const glm::dvec3&)> normal;
};

Phantom sphere(double radius_voxels, glm::dvec3 spacing = glm::dvec3(1));
Phantom ellipsoid(glm::dvec3 semi_axes_mm, glm::dvec3 spacing);
Phantom torus(double major_voxels, double minor_voxels);
// Material between two concentric spheres: outer surface faces out, inner faces in.
Phantom nested_shells(double inner_voxels, double outer_voxels);
// One voxel thick in k, `extent` voxels wide in i and j.
Phantom plate(int extent);

// The smooth-surface phantoms of docs/extract.md: a sphere of radius 40 mm, a torus (radii 28 and
// 11 mm) and a tilted round-ended cylinder (radius 12 mm, 50 mm between its ends' centres), their
// centres off the voxel lattice, each at 1 x 1 x 1, 0.7 x 0.7 x 2.5 and 0.7 x 0.7 x 5 mm.
// `volume_mm3` is the analytic volume.
struct SmoothPhantom {
  Phantom phantom;
  double volume_mm3 = 0;
};
SmoothPhantom smooth_sphere(glm::dvec3 spacing);
SmoothPhantom smooth_torus(glm::dvec3 spacing);
SmoothPhantom tilted_cylinder(glm::dvec3 spacing);
// The three spacings, in the order above.
std::vector<glm::dvec3> clinical_spacings();

// A cube of 24 voxels a side (1 mm) in a 40^3 grid centred on the origin, as a mask, and an
// orthographic camera 50 mm high seeing it across a corner: its outline bends sharply at the
// cube's rounded edges, where tangent disks reach past the contour.
struct CubeAcrossACorner {
  Grid grid;
  std::vector<std::uint8_t> mask;
  Camera camera;
};
CubeAcrossACorner cube_across_a_corner();

// Every phantom above, with the spacings the tests use.
std::vector<Phantom> all_phantoms();

// The grid of n^3 voxels centred on the world origin.
Grid centred_grid(std::array<std::int64_t, 3> size, glm::dvec3 spacing);

}  // namespace fabrica::test
