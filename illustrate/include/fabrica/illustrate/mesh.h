#pragma once
// Triangle meshes as plain data, in world millimetres (RAS): what extract/ reads and resamples
// into point sets, and what polygon-style drawing will take.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "fabrica/illustrate/point_set.h"

namespace fabrica {

struct Mesh {
  std::vector<glm::vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
  // A volume's smooth surface (smooth_surface()): every edge is smooth, however far apart its
  // faces' normals (the mesh crinkles within its cells), so a polygon-style view draws its
  // contour from the vertex normals alone and none of its edges.
  bool smooth = false;
  // Where polygon-style halftone puts its dots: blue-noise sites on the surface with their unit
  // normals, one a triangle on average (add_dot_sites() in extract/mesh.h). Empty: one dot at
  // each triangle's centroid, which on a volume's surface sit on the voxel lattice.
  std::vector<glm::vec3> dot_sites, dot_normals;
  // Unit normals at the vertices where the mesh has its own (a smooth surface's, averaged wider
  // than its faces); empty: vertex_normals() takes them from the faces.
  std::vector<glm::vec3> normals;
  double area() const;  // mm^2
  Bounds bounds() const;
};

// Unit vertex normals of a mesh: Mesh::normals where it has one a vertex, else each vertex's
// faces' normals weighted by their areas (a vertex with no face, or only degenerate ones, gets
// (0, 0, 1)).
std::vector<glm::vec3> vertex_normals(const Mesh& mesh);

// Unit vertex normals that keep to the mesh's own shape: each vertex's faces' normals weighted
// by their areas, averaged with its neighbours' (weights 1 / length^2, the vertex's own half)
// kOutlineNormalSteps times. A smooth surface's own normals (Mesh::normals) are averaged over
// several cells, and where the surface is held in its cells (a structure a voxel or two thin,
// the flattened rim of a thin part) they turn away from its faces: the n . v = 0 they give lay
// behind the surface's outline there, hidden, and the outline went without its line.
inline constexpr int kOutlineNormalSteps = 2;
// Unit `normals` averaged `steps` times with their neighbours': vertex v's are
// neighbours[first[v] .. first[v + 1]), weighted by `weight` (summing to 1 a vertex), its own
// normal weighing as much as they all.
void average_normals(std::vector<glm::vec3>& normals, const std::vector<std::uint32_t>& first,
                     const std::vector<std::uint32_t>& neighbours, const std::vector<float>& weight,
                     int steps);
std::vector<glm::vec3> outline_normals(const Mesh& mesh, int steps = kOutlineNormalSteps);

// A mesh with a unit normal at each vertex: the surface a point set was sampled from
// (PointSet::surface), along whose n . v = 0 the contour is drawn and the disks are clipped.
// `normals` are outline_normals() for a smooth surface (Mesh::smooth), whose own normals shade,
// and vertex_normals() for any other mesh.
struct SampledSurface {
  Mesh mesh;
  std::vector<glm::vec3> normals;
};
std::shared_ptr<const SampledSurface> sampled_surface(Mesh mesh);

}  // namespace fabrica
