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

// A mesh with a unit normal at each vertex (vertex_normals()): the surface a point set was sampled
// from (PointSet::surface).
struct SampledSurface {
  Mesh mesh;
  std::vector<glm::vec3> normals;
};
std::shared_ptr<const SampledSurface> sampled_surface(Mesh mesh);

}  // namespace fabrica
