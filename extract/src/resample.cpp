// Mesh to points: area-uniform candidates thinned by weighted sample elimination (Yuksel,
// "Sample Elimination for Generating Poisson Disk Sample Sets", 2015) into a blue-noise set.
// The one translation unit of extract/ that includes CGAL (its kernel's points). Neighbours come
// from a grid of our own, not from CGAL's k-d tree: measured on 100k points from CGAL's
// armadillo (bench/resample_bench.cpp), the k-d tree's fuzzy-sphere queries took 9.3 s in all,
// the grid with the candidates stored cell by cell 1.6 s, at the same five candidates a point.
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <iomanip>
#include <random>
#include <sstream>
#include <unordered_map>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/limits.h"

namespace fabrica {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;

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
  double wanted = double(o.points);
  if (o.spacing > 0) wanted = std::ceil(area / (std::sqrt(3.0) / 2 * o.spacing * o.spacing));
  if (wanted == 0) wanted = std::max(20000.0, std::floor(area));
  // Each point takes three candidates (position, face, barycentric coordinates, elimination
  // weight and heap entry, grid cell) and its output: about 280 bytes. Refused before any of it
  // is allocated.
  std::ostringstream what;
  what << std::setprecision(3);
  if (o.spacing > 0) what << "a spacing of " << o.spacing << " mm over " << area << " mm^2 (";
  what << std::setprecision(15) << wanted << " points" << (o.spacing > 0 ? ")" : "");
  check_memory(FileLoc("resample"), what.str(), wanted * 280.0);
  const auto n = static_cast<std::size_t>(wanted);

  // Candidates: three per point, uniform by area (five gave a nearest-neighbour CV of 0.108
  // against 0.123 here, in more than twice the time).
  std::vector<double> cumulative(m.triangles.size());
  double total = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const glm::dvec3 a(m.vertices[tri[0]]), b(m.vertices[tri[1]]), c(m.vertices[tri[2]]);
    total += 0.5 * glm::length(glm::cross(b - a, c - a));
    cumulative[t] = total;
  }
  const std::size_t candidates = 3 * n;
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
  // Neighbours within d_max: a grid of cells d_max wide, 27 cells a query.
  const double r_max = std::sqrt(area / (2 * std::sqrt(3.0) * n)), d_max = 2 * r_max;
  const Bounds box = m.bounds();
  auto cell_of = [&](const glm::dvec3& p) {
    return glm::ivec3(glm::floor((p - glm::dvec3(box.lo)) / d_max));
  };
  auto key_of = [](const glm::ivec3& c) {
    return (std::uint64_t(std::uint32_t(c.x + 1)) << 42) |
           (std::uint64_t(std::uint32_t(c.y + 1)) << 21) | std::uint64_t(std::uint32_t(c.z + 1));
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(candidates);
  for (std::size_t k = 0; k < candidates; ++k)
    keyed[k] = {key_of(cell_of(glm::dvec3(points[k].x(), points[k].y(), points[k].z()))),
                static_cast<std::uint32_t>(k)};
  std::sort(keyed.begin(), keyed.end());
  // The candidates stored cell by cell: a query then reads neighbouring memory (in candidate
  // order, the loads of the points were most of the time).
  {
    std::vector<Point> p2(candidates);
    std::vector<std::uint32_t> f2(candidates);
    std::vector<glm::dvec2> b2(candidates);
    for (std::size_t k = 0; k < candidates; ++k) {
      p2[k] = points[keyed[k].second];
      f2[k] = face[keyed[k].second];
      b2[k] = bary[keyed[k].second];
      keyed[k].second = static_cast<std::uint32_t>(k);
    }
    points.swap(p2);
    face.swap(f2);
    bary.swap(b2);
  }
  // Cells in key order, each with the candidates it holds and the cells around it (27 at most),
  // looked up once here rather than per query.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> cell_range;
  std::vector<std::uint32_t> cell_of_candidate(candidates);
  std::unordered_map<std::uint64_t, std::uint32_t> cell_index;
  cell_index.reserve(candidates / 2);
  for (std::size_t k = 0; k < candidates;) {
    std::size_t e = k;
    while (e < candidates && keyed[e].first == keyed[k].first) ++e;
    const auto c = static_cast<std::uint32_t>(cell_range.size());
    cell_index.emplace(keyed[k].first, c);
    cell_range.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(e)});
    for (std::size_t q = k; q < e; ++q) cell_of_candidate[q] = c;
    k = e;
  }
  std::vector<std::uint32_t> around_start(cell_range.size() + 1, 0), around;
  around.reserve(cell_range.size() * 9);
  for (std::size_t c = 0; c < cell_range.size(); ++c) {
    const std::size_t first = cell_range[c].first;
    const glm::ivec3 cc =
        cell_of(glm::dvec3(points[first].x(), points[first].y(), points[first].z()));
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cell_index.find(key_of(cc + glm::ivec3(dx, dy, dz)));
          if (it != cell_index.end()) around.push_back(it->second);
        }
    around_start[c + 1] = static_cast<std::uint32_t>(around.size());
  }
  const double d2_max = d_max * d_max;
  auto neighbours = [&](std::size_t i, auto&& visit) {
    const std::uint32_t c = cell_of_candidate[i];
    const double px = points[i].x(), py = points[i].y(), pz = points[i].z();
    for (std::uint32_t a = around_start[c]; a < around_start[c + 1]; ++a) {
      const auto [begin, end] = cell_range[around[a]];
      for (std::uint32_t j = begin; j < end; ++j) {
        const double ex = points[j].x() - px, ey = points[j].y() - py, ez = points[j].z() - pz;
        const double d2 = ex * ex + ey * ey + ez * ez;
        if (d2 < d2_max && j != i) {
          const double f = 1 - std::sqrt(d2) / d_max, f2 = f * f, f4 = f2 * f2;
          visit(j, f4 * f4);  // Yuksel's (1 - d / d_max)^8
        }
      }
    }
  };
  std::vector<double> w(candidates, 0);
  for (std::size_t i = 0; i < candidates; ++i)
    neighbours(i, [&](std::size_t, double x) { w[i] += x; });
  // A max-heap on the weights with the position of each candidate in it, so that a weight that
  // falls moves down in place.
  std::vector<std::uint32_t> heap(candidates), at(candidates);
  for (std::size_t k = 0; k < candidates; ++k) heap[k] = static_cast<std::uint32_t>(k);
  std::make_heap(heap.begin(), heap.end(),
                 [&](std::uint32_t a, std::uint32_t b) { return w[a] < w[b]; });
  for (std::size_t k = 0; k < candidates; ++k) at[heap[k]] = static_cast<std::uint32_t>(k);
  auto swap_at = [&](std::size_t a, std::size_t b) {
    std::swap(heap[a], heap[b]);
    at[heap[a]] = static_cast<std::uint32_t>(a);
    at[heap[b]] = static_cast<std::uint32_t>(b);
  };
  std::size_t size = candidates;
  auto sift_down = [&](std::size_t k) {
    for (;;) {
      std::size_t big = k;
      const std::size_t l = 2 * k + 1, r = l + 1;
      if (l < size && w[heap[l]] > w[heap[big]]) big = l;
      if (r < size && w[heap[r]] > w[heap[big]]) big = r;
      if (big == k) return;
      swap_at(k, big);
      k = big;
    }
  };
  std::vector<std::uint8_t> removed(candidates, 0);
  while (size > n) {
    const std::size_t i = heap[0];
    swap_at(0, size - 1);
    --size;
    sift_down(0);
    removed[i] = 1;
    neighbours(i, [&](std::size_t j, double x) {
      if (removed[j]) return;
      w[j] -= x;
      sift_down(at[j]);  // a weight only falls
    });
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
