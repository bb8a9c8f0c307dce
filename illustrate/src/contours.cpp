#include "fabrica/illustrate/contours.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

namespace fabrica {
namespace {

// A segment of the contour with the surface's normal at its midpoint.
struct Piece {
  glm::dvec3 a, b, normal;
  double curvature = 0;  // |gradient of n . v| over the triangle, 1/mm: 1/R across the rim
};

template <typename Fn>
void for_each_piece(const SampledSurface& s, const Camera& camera, Fn&& fn) {
  const Mesh& m = s.mesh;
  const std::size_t n = m.vertices.size();
  if (s.normals.size() != n) return;
  const bool ortho = camera.projection == Projection::orthographic;
  const glm::dvec3 forward = camera.forward(), eye = camera.eye;
  std::vector<double> g(n);
  for (std::size_t k = 0; k < n; ++k) {
    const glm::dvec3 x(m.vertices[k]);
    glm::dvec3 v = forward;
    if (!ortho) {
      const glm::dvec3 d = x - eye;
      const double l = glm::length(d);
      if (l > 0) v = d / l;
    }
    const double nv = glm::dot(glm::dvec3(s.normals[k]), v);
    // A vertex exactly on the contour counts as facing away: each vertex has a side, and a
    // contour through a vertex is found on one side of it only.
    g[k] = std::isfinite(nv) ? (nv == 0 ? 1e-300 : nv) : 1.0;
  }
  // The zero of n . v on edge (i, j), the same from either triangle of the edge.
  auto cross_at = [&](std::uint32_t i, std::uint32_t j, glm::dvec3& x, glm::dvec3& nrm) {
    if (i > j) std::swap(i, j);
    const double w = g[i] / (g[i] - g[j]);
    x = glm::dvec3(m.vertices[i]) + w * (glm::dvec3(m.vertices[j]) - glm::dvec3(m.vertices[i]));
    nrm = glm::dvec3(s.normals[i]) + w * (glm::dvec3(s.normals[j]) - glm::dvec3(s.normals[i]));
  };
  for (const auto& t : m.triangles) {
    if (t[0] >= n || t[1] >= n || t[2] >= n) continue;
    const bool s0 = g[t[0]] > 0, s1 = g[t[1]] > 0, s2 = g[t[2]] > 0;
    if (s0 == s1 && s1 == s2) continue;
    // The vertex alone on its side, and the two edges from it that the contour crosses.
    const int odd = s0 == s1 ? 2 : s0 == s2 ? 1 : 0;
    const std::uint32_t o = t[odd], p = t[(odd + 1) % 3], q = t[(odd + 2) % 3];
    Piece piece;
    glm::dvec3 na, nb;
    cross_at(o, p, piece.a, na);
    cross_at(o, q, piece.b, nb);
    piece.normal = na + nb;
    {
      const glm::dvec3 x0(m.vertices[t[0]]), e1 = glm::dvec3(m.vertices[t[1]]) - x0,
                                             e2 = glm::dvec3(m.vertices[t[2]]) - x0;
      const double g1 = g[t[1]] - g[t[0]], g2 = g[t[2]] - g[t[0]];
      const double a11 = glm::dot(e1, e1), a12 = glm::dot(e1, e2), a22 = glm::dot(e2, e2);
      const double det = a11 * a22 - a12 * a12;
      if (det > 0) {
        const double u = (g1 * a22 - g2 * a12) / det, w = (g2 * a11 - g1 * a12) / det;
        piece.curvature = glm::length(u * e1 + w * e2);
      }
    }
    // Through a vertex on the contour both ends fall on it: nothing to draw.
    if (piece.a != piece.b) fn(piece);
  }
}

}  // namespace

std::vector<Segment> contour_segments(const SampledSurface& surface, const Camera& camera) {
  std::vector<Segment> out;
  for_each_piece(surface, camera, [&](const Piece& p) {
    out.push_back({glm::vec3(p.a), glm::vec3(p.b)});
  });
  return out;
}

std::vector<Disk> contour_disks(const SampledSurface& surface, const Camera& camera,
                                const Viewport& viewport, double pen_px, double lift,
                                const glm::vec4& colour, int object) {
  std::vector<Disk> out;
  const bool ortho = camera.projection == Projection::orthographic;
  const glm::dvec3 forward = camera.forward(), eye = camera.eye;
  const double rows = std::max(1, viewport.height);
  // Millimetres a pixel at depth z: across the visible height through that depth.
  const double per_depth = 2 * std::tan(glm::radians(camera.fov_deg) / 2) / rows,
               ortho_px = camera.height_mm / rows;
  for_each_piece(surface, camera, [&](const Piece& p) {
    const glm::dvec3 mid = 0.5 * (p.a + p.b), along = p.b - p.a;
    const double length = glm::length(along);
    if (!(length > 0) || !std::isfinite(length)) return;
    glm::dvec3 v = forward;
    if (!ortho) {
      const double l = glm::length(mid - eye);
      if (!(l > 0)) return;
      v = (mid - eye) / l;
    }
    glm::dvec3 nrm = glm::cross(along, v);
    const double l = glm::length(nrm);
    if (!(l > 1e-9 * length)) return;  // along the ray: it projects to a point
    nrm /= l;
    if (glm::dot(nrm, p.normal) < 0) nrm = -nrm;
    const double pixel = ortho ? ortho_px : per_depth * glm::dot(mid - eye, forward);
    // The pen's inner edge, half_pen inside the rim, lies over the surface's own front, which
    // stands sqrt(2 R half_pen) nearer the eye there: lifted that far (at least `lift`, at most
    // four times it), the whole pen shows where the rim does.
    const double half_pen = 0.5 * pen_px * std::max(pixel, 0.0);
    const double need = p.curvature > 0 ? std::sqrt(2 * half_pen / p.curvature) : 4 * lift;
    const glm::dvec3 centre = mid - std::clamp(need, lift, 4 * lift) * v;
    out.push_back({glm::vec3(centre), glm::vec3(nrm), static_cast<float>(0.5 * length), colour,
                   Pass::silhouette, object});
  });
  return out;
}

}  // namespace fabrica
