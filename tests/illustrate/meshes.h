#pragma once
// Analytic meshes for the tests: icospheres, counter-clockwise seen from outside.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "fabrica/illustrate/mesh.h"

namespace fabrica::test {

// An icosahedron subdivided `levels` times onto the sphere of `radius`.
inline Mesh icosphere(int levels, double radius, glm::dvec3 centre = glm::dvec3(0)) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  Mesh m;
  for (auto v : std::vector<glm::dvec3>{{-1, t, 0},
                                        {1, t, 0},
                                        {-1, -t, 0},
                                        {1, -t, 0},
                                        {0, -1, t},
                                        {0, 1, t},
                                        {0, -1, -t},
                                        {0, 1, -t},
                                        {t, 0, -1},
                                        {t, 0, 1},
                                        {-t, 0, -1},
                                        {-t, 0, 1}})
    m.vertices.emplace_back(glm::normalize(v) * radius);
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto middle = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.emplace_back(glm::normalize(glm::dvec3(m.vertices[a] + m.vertices[b])) * radius);
      return mid[key] = static_cast<std::uint32_t>(m.vertices.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (auto [a, b, c] : m.triangles) {
      const auto ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
      next.push_back({a, ab, ca});
      next.push_back({b, bc, ab});
      next.push_back({c, ca, bc});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  for (auto& v : m.vertices) v += glm::vec3(centre);
  return m;
}

// Two meshes as one (b's vertex indices moved past a's).
inline Mesh merged(const Mesh& a, const Mesh& b) {
  Mesh m = a;
  const auto n = static_cast<std::uint32_t>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) m.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  return m;
}

// Outlines in the plane (pixels or millimetres): the convex hull of points, counter-clockwise
// (Andrew's monotone chain), and distances to it.
inline double cross(glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

inline std::vector<glm::dvec2> hull(std::vector<glm::dvec2> p) {
  std::sort(p.begin(), p.end(),
            [](auto a, auto b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  std::vector<glm::dvec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); h[k++] = p[i++])
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0; h[k++] = p[i])
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
  h.resize(k - 1);
  return h;
}

inline double distance_to_segment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

inline double distance_to_outline(glm::dvec2 p, const std::vector<glm::dvec2>& h) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < h.size(); ++i)
    best = std::min(best, distance_to_segment(p, h[i], h[(i + 1) % h.size()]));
  return best;
}

inline bool inside(glm::dvec2 p, const std::vector<glm::dvec2>& h) {  // h counter-clockwise
  for (std::size_t i = 0; i < h.size(); ++i)
    if (cross(h[i], h[(i + 1) % h.size()], p) < 0) return false;
  return true;
}

inline double perimeter(const std::vector<glm::dvec2>& h) {
  double l = 0;
  for (std::size_t i = 0; i < h.size(); ++i) l += glm::length(h[(i + 1) % h.size()] - h[i]);
  return l;
}

}  // namespace fabrica::test
