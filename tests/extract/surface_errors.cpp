#include "surface_errors.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace fabrica::test {

SurfaceErrors errors_of(const std::vector<glm::vec3>& positions,
                        const std::vector<glm::vec3>& normals, const Phantom& phantom) {
  SurfaceErrors e;
  if (positions.empty()) return e;
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const glm::dvec3 x(positions[k]);
    e.distance_mm += phantom.distance(x);
    const double c = glm::dot(glm::normalize(glm::dvec3(normals[k])), phantom.normal(x));
    e.normal_deg += std::acos(std::clamp(c, -1.0, 1.0)) * 180 / M_PI;
  }
  e.distance_mm /= double(positions.size());
  e.normal_deg /= double(positions.size());
  return e;
}

std::int64_t wrong_side_voxels(const Mesh& mesh, const std::vector<std::uint8_t>& mask,
                               const Grid& grid) {
  const std::int64_t nx = grid.size[0], ny = grid.size[1], nz = grid.size[2];
  // Crossings of each row's line (fixed j, k) with the triangles, as fractional i.
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(ny * nz));
  auto index = [&](const glm::vec3& p) {
    return (glm::dvec3(p) - grid.origin) / grid.spacing;  // direction is the identity
  };
  // The rows' lines are moved a little off the lattice, where vertices of a surface net of axis-
  // aligned faces sit exactly, so that no line passes through a vertex or an edge.
  const glm::dvec3 off(0, 1.2345e-4, 2.3456e-4);
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a = index(mesh.vertices[t[0]]) - off, b = index(mesh.vertices[t[1]]) - off,
                     c = index(mesh.vertices[t[2]]) - off;
    const double jlo = std::ceil(std::min({a.y, b.y, c.y})), jhi = std::max({a.y, b.y, c.y});
    const double klo = std::ceil(std::min({a.z, b.z, c.z})), khi = std::max({a.z, b.z, c.z});
    for (double k = std::max(0.0, klo); k <= std::min(khi, double(nz - 1)); ++k)
      for (double j = std::max(0.0, jlo); j <= std::min(jhi, double(ny - 1)); ++j) {
        // Barycentric coordinates of (j, k) in the triangle's projection on the j-k plane.
        const double d = (b.y - a.y) * (c.z - a.z) - (c.y - a.y) * (b.z - a.z);
        if (d == 0) continue;
        const double u = ((j - a.y) * (c.z - a.z) - (c.y - a.y) * (k - a.z)) / d;
        const double v = ((b.y - a.y) * (k - a.z) - (j - a.y) * (b.z - a.z)) / d;
        if (u < 0 || v < 0 || u + v > 1) continue;
        rows[static_cast<std::size_t>(j + ny * k)].push_back(a.x + u * (b.x - a.x) +
                                                             v * (c.x - a.x));
      }
  }
  std::int64_t wrong = 0;
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j) {
      auto& r = rows[static_cast<std::size_t>(j + ny * k)];
      std::sort(r.begin(), r.end());
      std::size_t next = 0;
      for (std::int64_t i = 0; i < nx; ++i) {
        while (next < r.size() && r[next] < double(i)) ++next;
        const bool inside = next % 2 == 1;
        wrong += inside != (mask[i + nx * (j + ny * k)] != 0);
      }
    }
  return wrong;
}

double enclosed_volume(const Mesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles)
    v += glm::dot(glm::dvec3(mesh.vertices[t[0]]),
                  glm::cross(glm::dvec3(mesh.vertices[t[1]]), glm::dvec3(mesh.vertices[t[2]])));
  return v / 6;
}

}  // namespace fabrica::test
