// Mesh to points: area-uniform candidates thinned by weighted sample elimination (Yuksel,
// "Sample Elimination for Generating Poisson Disk Sample Sets", 2015) into a blue-noise set.
// The one translation unit of extract/ that includes CGAL (its k-d tree finds the neighbours).
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <queue>
#include <random>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using PointMap = CGAL::Pointer_property_map<Point>::type;
using Traits = CGAL::Search_traits_adapter<std::size_t, PointMap, CGAL::Search_traits_3<K>>;
using Tree = CGAL::Kd_tree<Traits>;
using Sphere = CGAL::Fuzzy_sphere<Traits>;

constexpr double kPi = 3.14159265358979323846;

// Per triangle corner: the mean of the area-weighted face normals round the corner's vertex
// that lie within 40 degrees of the triangle's own; so a sharp edge keeps both sides' normals.
std::vector<std::array<glm::dvec3, 3>> corner_normals(const Mesh& m, double orientation) {
  const std::size_t nt = m.triangles.size();
  std::vector<glm::dvec3> face(nt), weighted(nt);
  std::vector<std::vector<std::uint32_t>> around(m.vertices.size());
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = m.triangles[t];
    const glm::dvec3 a(m.vertices[tri[0]]), b(m.vertices[tri[1]]), c(m.vertices[tri[2]]);
    weighted[t] = orientation * glm::cross(b - a, c - a);  // twice the area, outward
    face[t] = glm::normalize(weighted[t]);
    for (auto v : tri) around[v].push_back(static_cast<std::uint32_t>(t));
  }
  const double cos_sharp = std::cos(40 * kPi / 180);
  std::vector<std::array<glm::dvec3, 3>> out(nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      glm::dvec3 sum(0);
      for (auto g : around[m.triangles[t][k]])
        if (glm::dot(face[g], face[t]) >= cos_sharp) sum += weighted[g];
      out[t][k] = glm::length(sum) > 0 ? glm::normalize(sum) : face[t];
    }
  return out;
}

}  // namespace

PointSet resample(const Mesh& m, const ResampleOptions& o) {
  const double area = m.area();
  if (m.triangles.empty() || !(area > 0)) throw Error(FileLoc("resample"), "the mesh has no area");
  // Hexagonal packing: n points at distance h cover (sqrt(3) / 2) h^2 each.
  std::size_t n = o.points;
  if (o.spacing > 0)
    n = static_cast<std::size_t>(std::ceil(area / (std::sqrt(3.0) / 2 * o.spacing * o.spacing)));
  if (n == 0) n = std::max<std::size_t>(20000, static_cast<std::size_t>(area));
  if (n > 200000000) throw Error(FileLoc("resample"), "more than 200 million points asked for");

  // Candidates: five per point, uniform by area.
  std::vector<double> cumulative(m.triangles.size());
  double total = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const glm::dvec3 a(m.vertices[tri[0]]), b(m.vertices[tri[1]]), c(m.vertices[tri[2]]);
    total += 0.5 * glm::length(glm::cross(b - a, c - a));
    cumulative[t] = total;
  }
  const std::size_t candidates = 5 * n;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Point> points(candidates);
  std::vector<std::uint32_t> face(candidates);
  std::vector<glm::dvec2> bary(candidates);
  for (std::size_t k = 0; k < candidates; ++k) {
    const double pick = unit(rng) * total;
    const std::size_t t = std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        m.triangles.size() - 1);
    double u = unit(rng), v = unit(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const auto& tri = m.triangles[t];
    const glm::dvec3 a(m.vertices[tri[0]]), b(m.vertices[tri[1]]), c(m.vertices[tri[2]]);
    const glm::dvec3 p = a + u * (b - a) + v * (c - a);
    points[k] = Point(p.x, p.y, p.z);
    face[k] = static_cast<std::uint32_t>(t);
    bary[k] = {u, v};
  }

  // Weighted sample elimination: the candidate with the most close neighbours goes first.
  const double r_max = std::sqrt(area / (2 * std::sqrt(3.0) * n)), d_max = 2 * r_max;
  std::vector<std::size_t> ids(candidates);
  for (std::size_t k = 0; k < candidates; ++k) ids[k] = k;
  Tree tree(ids.begin(), ids.end(), Tree::Splitter(), Traits(PointMap(points.data())));
  tree.build();
  auto weight = [&](std::size_t i, std::size_t j) {
    const double d = std::sqrt(CGAL::squared_distance(points[i], points[j]));
    return d < d_max ? std::pow(1 - d / d_max, 8) : 0.0;
  };
  std::vector<double> w(candidates, 0);
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < candidates; ++i) {
    near.clear();
    tree.search(std::back_inserter(near), Sphere(points[i], d_max, 0, tree.traits()));
    for (std::size_t j : near)
      if (j != i) w[i] += weight(i, j);
  }
  std::priority_queue<std::pair<double, std::size_t>> heap;
  for (std::size_t i = 0; i < candidates; ++i) heap.push({w[i], i});
  std::vector<std::uint8_t> removed(candidates, 0);
  std::size_t left = candidates;
  while (left > n && !heap.empty()) {
    const auto [wi, i] = heap.top();
    heap.pop();
    if (removed[i] || wi != w[i]) continue;  // gone, or a stale weight
    removed[i] = 1;
    --left;
    near.clear();
    tree.search(std::back_inserter(near), Sphere(points[i], d_max, 0, tree.traits()));
    for (std::size_t j : near)
      if (!removed[j] && j != i) {
        w[j] -= weight(i, j);
        heap.push({w[j], j});
      }
  }

  // A closed mesh wound inward still gives outward normals.
  double volume = 0;
  for (const auto& tri : m.triangles)
    volume += glm::dot(glm::dvec3(m.vertices[tri[0]]),
                       glm::cross(glm::dvec3(m.vertices[tri[1]]), glm::dvec3(m.vertices[tri[2]])));
  const auto corners = corner_normals(m, volume < 0 ? -1.0 : 1.0);
  PointSet out;
  out.positions.reserve(n);
  out.normals.reserve(n);
  for (std::size_t k = 0; k < candidates; ++k) {
    if (removed[k]) continue;
    const auto& c = corners[face[k]];
    const double u = bary[k].x, v = bary[k].y;
    out.positions.emplace_back(points[k].x(), points[k].y(), points[k].z());
    out.normals.emplace_back(glm::normalize((1 - u - v) * c[0] + u * c[1] + v * c[2]));
  }
  out.spacing = static_cast<float>(std::sqrt(area / (std::sqrt(3.0) / 2 * out.positions.size())));
  return out;
}

}  // namespace fabrica
