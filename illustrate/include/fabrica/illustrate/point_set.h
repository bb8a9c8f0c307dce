#pragma once
// Oriented surface samples: the input of the point-based method.

#include <glm/vec3.hpp>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace fabrica {

// An axis-aligned box in world millimetres. Empty when lo > hi on any axis.
struct Bounds {
  glm::vec3 lo{1e30f}, hi{-1e30f};
  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void add(const glm::vec3& p);
  glm::vec3 size() const { return empty() ? glm::vec3(0) : hi - lo; }
};
std::ostream& operator<<(std::ostream& os, const Bounds& b);

struct SampledSurface;  // mesh.h

// #P positions in world millimetres (RAS, see docs/coordinates.md), #P unit outward
// normals, and the typical distance between neighbouring samples in millimetres, which
// sizes the disks drawn at them. Move-only: copy explicitly with clone().
class PointSet {
 public:
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  float spacing = 0.0f;
  // The points sample closed, consistently oriented surfaces (a volume's shell, a watertight
  // mesh): a point whose normal faces away from an eye outside them is hidden by the surface in
  // front of it, so classify() may leave it out. False where that is not known (point clouds).
  bool closed = false;
  // Free-text lines saying where the points came from (source file, selection, options).
  std::vector<std::string> provenance;
  // The surface the points were sampled from, where there is one (a volume's smooth surface, a
  // mesh): classify() draws the silhouette along its contour. Shared, never changed; null for
  // point clouds and the voxel shell, whose silhouettes are the paper's |n . v| <= T_sil.
  std::shared_ptr<const SampledSurface> surface;

  PointSet() = default;
  PointSet(PointSet&&) noexcept = default;
  PointSet& operator=(PointSet&&) noexcept = default;
  PointSet(const PointSet&) = delete;
  PointSet& operator=(const PointSet&) = delete;
  PointSet clone() const;

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  Bounds bounds() const;
  // Appends every point of `other` (spacing becomes the larger of the two; closed when both
  // are, or when this set was empty; the surfaces joined when both have one, else none).
  void append(const PointSet& other);
};
std::ostream& operator<<(std::ostream& os, const PointSet& p);

// A coarser sample of the same surfaces, for a preview drawn in less time: at most `at_most`
// points (at least 1), one a cell of a cubic grid, the one nearest the cell's centre, with its
// own normal, in their order. The grid's cell is as fine as that allows. The spacing is the
// farthest any of `p`'s points lies from the one kept for its cell (at least the cell and p's own
// spacing), so disks sized by it leave no point of `p` uncovered: larger than the kept points'
// own share of the surface needs (1.5x at a third of the points, on a torus). Points with a
// non-finite coordinate are left out; normals are kept where `p` has them. A clone where `p`
// has no more than `at_most` points. The surface is `p`'s.
PointSet thinned(const PointSet& p, std::size_t at_most);

}  // namespace fabrica
