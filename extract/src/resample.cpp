// Mesh to points: area-uniform candidates thinned by Poisson-disk dart throwing into a
// blue-noise set of exactly the points asked for. Neighbours come from a grid of our own, not
// from CGAL's k-d tree: measured on 100k points from CGAL's armadillo (bench/resample_bench.cpp),
// the k-d tree's fuzzy-sphere queries took 9.3 s in all, the grid with the candidates stored cell
// by cell 1.6 s (for weighted sample elimination, Yuksel 2015, which this replaced: 12.5 s for
// 1M points from CGAL's refined elephant, dart throwing 1.3 to 1.7 s; BENCHMARKS.md). CGAL's
// own sampler (PMP::sample_triangle_mesh) is the benchmark's reference, not a part of it.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <thread>
#include <utility>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/limits.h"
#include "fabrica/illustrate/memory.h"
#include "fabrica/illustrate/polygons.h"

namespace fabrica {
namespace {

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
  // Each point takes three candidates (position, face and barycentric coordinates; their keys,
  // twice while sorted; a copy while gathered), its grid cells and its output: about 300 bytes.
  // Refused before any of it is allocated.
  std::ostringstream what;
  what << std::setprecision(3);
  if (o.spacing > 0) what << "a spacing of " << o.spacing << " mm over " << area << " mm^2 (";
  what << std::setprecision(15) << wanted << " points" << (o.spacing > 0 ? ")" : "");
  check_memory(FileLoc("resample"), what.str(), wanted * 300.0);
  const auto n = static_cast<std::size_t>(wanted);

  // Candidates: three per point, uniform by area: the triangle by Walker's alias method (one
  // draw, one compare), the point by two more.
  const std::size_t nt = m.triangles.size();
  std::vector<double> prob(nt);
  std::vector<std::uint32_t> alias(nt);
  {
    std::vector<double> w(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      const auto& tri = m.triangles[t];
      const glm::dvec3 a(m.vertices[tri[0]]), b(m.vertices[tri[1]]), c(m.vertices[tri[2]]);
      w[t] = 0.5 * glm::length(glm::cross(b - a, c - a)) * double(nt) / area;
    }
    std::vector<std::uint32_t> small, large;
    for (std::size_t t = 0; t < nt; ++t)
      (w[t] < 1 ? small : large).push_back(static_cast<std::uint32_t>(t));
    while (!small.empty() && !large.empty()) {
      const std::uint32_t s = small.back(), l = large.back();
      small.pop_back();
      prob[s] = w[s], alias[s] = l;
      w[l] -= 1 - w[s];
      if (w[l] < 1) large.pop_back(), small.push_back(l);
    }
    for (auto t : small) prob[t] = 1, alias[t] = t;
    for (auto t : large) prob[t] = 1, alias[t] = t;
  }
  // Poisson-disk dart throwing: a candidate is kept when no kept one lies within r of it, the
  // candidates taken cell by cell. Where they give fewer than n, r shrinks and the rejected ones
  // are tried again, until there are n or more; the few too many go where they are closest to a
  // neighbour. The grid's cells are as wide as the first r, so the points within r of a
  // candidate lie in the 27 cells round its own. The first r is measured, not derived: three
  // candidates a point keep somewhat fewer than n at 0.68 sqrt(area / n) on CGAL's meshes, 81%
  // of random sequential adsorption's jamming distance on a plane (0.6965 / r^2 points a unit
  // of area; a thin part, whose sides are nearer than r, keeps fewer), and a pass at a smaller r
  // makes up the rest.
  double r = 0.68 * std::sqrt(area / double(n));
  const glm::dvec3 lo(m.bounds().lo), extent = glm::dvec3(m.bounds().hi) - lo;
  // A cell's key: z, y, x as bit fields, so that the cells of a row are consecutive in key order
  // and a key's coordinates are shifts away.
  const std::array<std::int64_t, 3> grid{std::int64_t(extent.x / r) + 1,
                                         std::int64_t(extent.y / r) + 1,
                                         std::int64_t(extent.z / r) + 1};
  auto bits = [](std::int64_t v) {
    int b = 1;
    while ((std::int64_t{1} << b) < v) ++b;
    return b;
  };
  const int bx = bits(grid[0]), by = bits(grid[1]), bz = bits(grid[2]);
  if (bx + by + bz > 63)
    throw Error(FileLoc("resample"), "the mesh is too large for its spacing (" +
                                         std::to_string(bx + by + bz) + " bits of grid)");
  auto key_of = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>(z) << (bx + by) | static_cast<std::uint64_t>(y) << bx |
           static_cast<std::uint64_t>(x);
  };
  auto axis = [&](float x, int a) {
    return std::clamp<std::int64_t>(std::int64_t((double(x) - lo[a]) / r), 0, grid[a] - 1);
  };
  const std::size_t candidates = 3 * n;
  if (candidates >= (std::size_t{1} << 32))  // indices are 32-bit
    throw Error(FileLoc("resample"), what.str() + ": more than 1431655765 points");
  struct Candidate {
    float x, y, z;
    std::uint32_t face;
    float u, v;  // barycentric: the point is a + u (b - a) + v (c - a)
  };
  struct Keyed {
    std::uint64_t key;
    std::uint32_t index;
  };
  std::vector<Candidate> cand = detail::huge_vector<Candidate>(candidates);
  std::vector<Keyed> keyed = detail::huge_vector<Keyed>(candidates);
  // Drawn in 64 blocks, each from its own generator seeded by the seed and the block: the same
  // points whatever the number of threads (two here, the machine's cores).
  constexpr std::size_t kBlocks = 64;
  auto draw = [&](std::size_t block) {
    std::mt19937_64 rng(o.seed * 0x9e3779b97f4a7c15ull + block);
    auto unit = [&rng] { return double(rng() >> 11) * 0x1.0p-53; };
    const std::size_t from = candidates * block / kBlocks, to = candidates * (block + 1) / kBlocks;
    for (std::size_t k = from; k < to; ++k) {
      const double pick = unit() * double(nt);
      std::size_t t = std::min(static_cast<std::size_t>(pick), nt - 1);
      if (pick - double(t) >= prob[t]) t = alias[t];
      double u = unit(), v = unit();
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const auto& tri = m.triangles[t];
      const glm::dvec3 a(m.vertices[tri[0]]), b(m.vertices[tri[1]]), c(m.vertices[tri[2]]);
      const glm::dvec3 p = a + u * (b - a) + v * (c - a);
      const Candidate x{float(p.x), float(p.y), float(p.z), static_cast<std::uint32_t>(t),
                        float(u),   float(v)};
      cand[k] = x;
      keyed[k] = {key_of(axis(x.x, 0), axis(x.y, 1), axis(x.z, 2)), static_cast<std::uint32_t>(k)};
    }
  };
  {
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t b; (b = next++) < kBlocks;) draw(b);
    };
    std::thread helper(work);
    work();
    helper.join();
  }
  const std::uint64_t top = key_of(grid[0] - 1, grid[1] - 1, grid[2] - 1);
  // The candidates stored cell by cell, the cells in key order (z, then y, then x), each cell's
  // candidates in the order they were drawn: an LSD radix sort (16 bits a pass, stable) of the
  // keys with the candidates' indices, then one gather.
  {
    std::vector<Keyed> other = detail::huge_vector<Keyed>(candidates);
    std::vector<std::uint32_t> count(1 << 16);
    for (int shift = 0; shift < 64 && (top >> shift) != 0; shift += 16) {
      std::fill(count.begin(), count.end(), 0);
      for (const Keyed& e : keyed) ++count[(e.key >> shift) & 0xffff];
      std::uint32_t sum = 0;
      for (auto& c : count) sum += std::exchange(c, sum);
      for (const Keyed& e : keyed) other[count[(e.key >> shift) & 0xffff]++] = e;
      keyed.swap(other);
    }
    std::vector<Candidate> sorted = detail::huge_vector<Candidate>(candidates);
    for (std::size_t k = 0; k < candidates; ++k) sorted[k] = cand[keyed[k].index];
    cand.swap(sorted);
  }
  std::vector<std::uint32_t> cell_begin;
  std::vector<std::uint64_t> cell_key;
  for (std::size_t k = 0; k < candidates; ++k)
    if (k == 0 || keyed[k].key != keyed[k - 1].key) {
      cell_begin.push_back(static_cast<std::uint32_t>(k));
      cell_key.push_back(keyed[k].key);
    }
  const std::size_t cells = cell_key.size();
  cell_begin.push_back(static_cast<std::uint32_t>(candidates));
  std::vector<Keyed>().swap(keyed);
  // The cells round a cell, without a hash table: for each of the nine rows (dy, dz) round it,
  // the cells x - 1 .. x + 1 of that row are consecutive in key order, and where they begin only
  // moves forward as the cells are visited in order. `advance` walks the cells so, giving each the
  // ranges [first, last) of cell indices round it.
  struct Rows {
    std::array<std::size_t, 9> at{};
    std::array<std::array<std::uint32_t, 2>, 9> range{};
  };
  // The cell's own row first: a conflict is found soonest there.
  static constexpr std::array<std::array<int, 2>, 9> kRows{
      {{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}}};
  const std::uint64_t x_mask = (std::uint64_t{1} << bx) - 1, y_mask = (std::uint64_t{1} << by) - 1;
  auto advance = [&](Rows& w, std::size_t c) {
    const std::uint64_t kc = cell_key[c];
    const std::int64_t x = std::int64_t(kc & x_mask), y = std::int64_t((kc >> bx) & y_mask),
                       z = std::int64_t(kc >> (bx + by));
    for (std::size_t q = 0; q < 9; ++q) {
      auto& range = w.range[q];
      range = {0, 0};
      const std::int64_t yy = y + kRows[q][0], zz = z + kRows[q][1];
      if (yy < 0 || yy >= grid[1] || zz < 0 || zz >= grid[2]) continue;
      const std::uint64_t from = key_of(std::max<std::int64_t>(x - 1, 0), yy, zz);
      const std::uint64_t to = key_of(std::min<std::int64_t>(x + 1, grid[0] - 1), yy, zz);
      std::size_t& at = w.at[q];
      while (at < cells && cell_key[at] < from) ++at;
      std::size_t end = at;
      while (end < cells && cell_key[end] <= to) ++end;
      range = {static_cast<std::uint32_t>(at), static_cast<std::uint32_t>(end)};
    }
  };
  // Each cell keeps its kept candidates at the front of its range: kept[c] of them; those kept
  // in the last pass are marked.
  std::vector<std::uint32_t> kept(cells, 0);
  std::vector<std::uint8_t> last_pass(candidates, 0);
  std::size_t total_kept = 0;
  // Calls stop(j, d2) for the kept candidates j in the cells round (the squared distance d2 to
  // p) until it returns true; whether one did.
  auto near_kept = [&](const Rows& w, const Candidate& p, auto&& stop) {
    for (const auto& [first, last] : w.range)
      for (std::uint32_t d = first; d < last; ++d)
        for (std::uint32_t j = cell_begin[d], e = cell_begin[d] + kept[d]; j < e; ++j) {
          const float ex = cand[j].x - p.x, ey = cand[j].y - p.y, ez = cand[j].z - p.z;
          if (stop(j, ex * ex + ey * ey + ez * ez)) return true;
        }
    return false;
  };
  auto conflict = [&](const Rows& w, const Candidate& p, float r2) {
    return near_kept(w, p, [r2](std::uint32_t, float d2) { return d2 < r2; });
  };
  for (int pass = 0; total_kept < n && pass < 64; ++pass) {
    // Density goes as 1 / r^2, but the points of a later pass only fill the gaps between the
    // kept ones: r shrinks by the kept share q itself (and 2%), which overshoots a little rather
    // than take more passes; by sqrt(q) at most (a thin part, whose sides lie within r of each
    // other, can keep half in the first pass).
    if (pass > 0) {
      const double q = double(total_kept) / double(n);
      r *= std::max(q * 0.98, std::sqrt(q) * 0.9);
    }
    const float r2 = float(r * r);
    std::fill(last_pass.begin(), last_pass.end(), 0);
    Rows w;
    for (std::size_t c = 0; c < cells; ++c) {
      advance(w, c);
      for (std::size_t k = cell_begin[c] + kept[c]; k < cell_begin[c + 1]; ++k) {
        if (conflict(w, cand[k], r2)) continue;
        const std::size_t to = cell_begin[c] + kept[c];
        std::swap(cand[k], cand[to]);
        last_pass[to] = 1;
        ++kept[c];
        ++total_kept;
      }
    }
  }
  if (total_kept < n)  // only where the candidates coincide: a mesh of almost no extent
    throw Error(FileLoc("resample"), "only " + std::to_string(total_kept) + " of " +
                                         std::to_string(n) +
                                         " points are distinct on this mesh (too small for them)");
  // Too many: in rounds, those nearest a kept neighbour go, one of each close pair a round, and
  // the neighbours are found again. Points kept before the last pass are farther apart than the
  // last r, so the closest pairs hold a point of the last pass: only those are weighed while
  // there are enough of them.
  struct Nearest {
    float d2;
    std::uint32_t self, partner;
  };
  std::vector<Nearest> nearest;
  std::vector<std::uint8_t> gone(candidates, 0);
  while (total_kept > n) {
    std::size_t excess = total_kept - n, in_last_pass = 0;
    for (std::size_t c = 0; c < cells; ++c)
      for (std::size_t k = cell_begin[c]; k < cell_begin[c] + kept[c]; ++k)
        in_last_pass += last_pass[k];
    const bool all = in_last_pass < 2 * excess;
    nearest.clear();
    Rows w;
    for (std::size_t c = 0; c < cells; ++c) {
      advance(w, c);
      for (std::uint32_t k = cell_begin[c]; k < cell_begin[c] + kept[c]; ++k) {
        if (!all && !last_pass[k]) continue;
        Nearest best{INFINITY, k, k};
        near_kept(w, cand[k], [&](std::uint32_t j, float d2) {
          if (j != k && d2 < best.d2) best.d2 = d2, best.partner = j;
          return false;
        });
        nearest.push_back(best);
      }
    }
    // Only the closest matter: twice the excess (and some) sorted, and only those looked at.
    const std::size_t look = std::min(nearest.size(), 2 * excess + 64);
    auto closer = [](const Nearest& x, const Nearest& y) {
      return x.d2 < y.d2 || (x.d2 == y.d2 && x.self < y.self);
    };
    std::nth_element(nearest.begin(), nearest.begin() + (look - 1), nearest.end(), closer);
    std::sort(nearest.begin(), nearest.begin() + look, closer);
    for (std::size_t i = 0; i < look && excess > 0; ++i) {
      const Nearest& e = nearest[i];
      if (gone[e.partner] || gone[e.self]) continue;  // its pair lost one this round
      gone[e.self] = 1;
      --excess;
    }
    // The survivors stay at the front of their cells, the last pass's marks with them.
    for (std::size_t c = 0; c < cells; ++c) {
      std::size_t to = cell_begin[c];
      for (std::size_t k = cell_begin[c]; k < cell_begin[c] + kept[c]; ++k) {
        if (gone[k]) {
          gone[k] = 0;
          continue;
        }
        if (to != k) std::swap(cand[to], cand[k]), std::swap(last_pass[to], last_pass[k]);
        ++to;
      }
      total_kept -= cell_begin[c] + kept[c] - to;
      kept[c] = static_cast<std::uint32_t>(to - cell_begin[c]);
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
  for (std::size_t cell = 0; cell < cells; ++cell)  // the kept: each cell's first kept[cell]
    for (std::size_t k = cell_begin[cell]; k < cell_begin[cell] + kept[cell]; ++k) {
      const Candidate& p = cand[k];
      const auto& c = corners[p.face];
      const double u = p.u, v = p.v;
      out.positions.emplace_back(p.x, p.y, p.z);
      out.normals.emplace_back(glm::normalize((1 - u - v) * c[0] + u * c[1] + v * c[2]));
    }
  out.spacing = static_cast<float>(std::sqrt(area / (std::sqrt(3.0) / 2 * out.positions.size())));
  out.closed = closed(m);
  return out;
}

}  // namespace fabrica
