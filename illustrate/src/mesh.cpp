#include "fabrica/illustrate/mesh.h"

#include <glm/geometric.hpp>

namespace fabrica {

double Mesh::area() const {
  double a = 0;
  for (const auto& t : triangles) {
    const glm::dvec3 p(vertices[t[0]]), q(vertices[t[1]]), r(vertices[t[2]]);
    a += 0.5 * glm::length(glm::cross(q - p, r - p));
  }
  return a;
}

Bounds Mesh::bounds() const {
  Bounds b;
  for (const auto& v : vertices) b.add(v);
  return b;
}

}  // namespace fabrica
