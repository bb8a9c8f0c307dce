#include "fabrica/illustrate/mesh.h"

#include <cmath>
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

std::vector<glm::vec3> vertex_normals(const Mesh& mesh) {
  if (mesh.normals.size() == mesh.vertices.size()) return mesh.normals;
  std::vector<glm::dvec3> sum(mesh.vertices.size(), glm::dvec3(0));
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 p(mesh.vertices[t[0]]), q(mesh.vertices[t[1]]), r(mesh.vertices[t[2]]);
    const glm::dvec3 n = glm::cross(q - p, r - p);  // its length is twice the area
    for (auto v : t) sum[v] += n;
  }
  std::vector<glm::vec3> out(sum.size());
  for (std::size_t k = 0; k < sum.size(); ++k) {
    const double l = glm::length(sum[k]);
    out[k] = l > 0 && std::isfinite(l) ? glm::vec3(sum[k] / l) : glm::vec3(0, 0, 1);
  }
  return out;
}

std::shared_ptr<const SampledSurface> sampled_surface(Mesh mesh) {
  auto s = std::make_shared<SampledSurface>();
  s->normals = vertex_normals(mesh);
  s->mesh = std::move(mesh);
  return s;
}

}  // namespace fabrica
