#include "fabrica/illustrate/mesh.h"

#include <algorithm>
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

namespace {

// Each vertex's faces' normals weighted by their areas, whatever normals the mesh has.
std::vector<glm::vec3> area_weighted_normals(const Mesh& mesh) {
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

}  // namespace

std::vector<glm::vec3> vertex_normals(const Mesh& mesh) {
  if (mesh.normals.size() == mesh.vertices.size()) return mesh.normals;
  return area_weighted_normals(mesh);
}

std::vector<glm::vec3> outline_normals(const Mesh& mesh, int steps) {
  const std::size_t nv = mesh.vertices.size();
  std::vector<glm::vec3> a = area_weighted_normals(mesh);
  if (steps <= 0 || nv == 0) return a;
  // Each vertex's neighbours along its triangles' edges: an inner edge is in two triangles and
  // so listed twice, which weighs every neighbour alike.
  std::vector<std::uint32_t> first(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (auto v : t) first[v + 1] += 2;
  for (std::size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  std::vector<std::uint32_t> nbr(first[nv]), at(first.begin(), first.end() - 1);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      nbr[at[t[k]]++] = t[(k + 1) % 3];
      nbr[at[t[k]]++] = t[(k + 2) % 3];
    }
  std::vector<float> weight(nbr.size());
  for (std::size_t v = 0; v < nv; ++v) {
    float sum = 0;
    for (auto k = first[v]; k < first[v + 1]; ++k) {
      const glm::vec3 d = mesh.vertices[nbr[k]] - mesh.vertices[v];
      sum += weight[k] = 1.0f / std::max(glm::dot(d, d), 1e-12f);
    }
    for (auto k = first[v]; k < first[v + 1]; ++k) weight[k] /= sum;
  }
  average_normals(a, first, nbr, weight, steps);
  return a;
}

void average_normals(std::vector<glm::vec3>& normals, const std::vector<std::uint32_t>& first,
                     const std::vector<std::uint32_t>& neighbours, const std::vector<float>& weight,
                     int steps) {
  std::vector<glm::vec3> next(normals.size());
  for (int it = 0; it < steps; ++it) {
    for (std::size_t v = 0; v < normals.size(); ++v) {
      glm::vec3 s = normals[v];
      for (auto k = first[v]; k < first[v + 1]; ++k) s += weight[k] * normals[neighbours[k]];
      const float l2 = glm::dot(s, s);
      next[v] = l2 > 0 ? s / std::sqrt(l2) : normals[v];
    }
    std::swap(normals, next);
  }
}

std::shared_ptr<const SampledSurface> sampled_surface(Mesh mesh) {
  auto s = std::make_shared<SampledSurface>();
  s->normals = mesh.smooth ? outline_normals(mesh) : vertex_normals(mesh);
  s->mesh = std::move(mesh);
  return s;
}

}  // namespace fabrica
