// Mesh to points: area-uniform candidates thinned by Poisson-disk dart throwing into a
// blue-noise set of exactly the points asked for. Neighbours come from a grid of our own, not
// from CGAL's k-d tree: measured on 100k points from CGAL's armadillo (bench/resample_bench.cpp),
// the k-d tree's fuzzy-sphere queries took 9.3 s in all, the grid with the candidates stored cell
// by cell 1.6 s (for weighted sample elimination, Yuksel 2015, which this replaced: 12.5 s for
// 1M points from CGAL's refined elephant; dart throwing as built here 0.28 s on two cores,
// CGAL's plain random sampling 0.20 s; BENCHMARKS.md). CGAL's own sampler
// (PMP::sample_triangle_mesh) is the benchmark's reference, not a part of it.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <future>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/limits.h"
#include "fabrica/illustrate/memory.h"
#include "fabrica/illustrate/parallel.h"
#include "fabrica/illustrate/polygons.h"

namespace fabrica {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Per triangle corner: the vertex's own normal where the mesh has them (Mesh::normals), else the
// mean of the area-weighted face normals round the corner's vertex that lie within 40 degrees of
// the triangle's own; so a sharp edge keeps both sides' normals.
std::vector<std::array<glm::vec3, 3>> corner_normals(const Mesh& m, double orientation,
                                                     int threads) {
  const std::size_t nt = m.triangles.size(), nv = m.vertices.size();
  if (m.normals.size() == nv) {
    std::vector<std::array<glm::vec3, 3>> out(nt);
    for (std::size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) out[t][k] = m.normals[m.triangles[t][k]];
    return out;
  }
  std::vector<glm::dvec3> face(nt), weighted(nt);
  // The triangles round each vertex, as one array (first[v] .. first[v + 1]).
  std::vector<std::uint32_t> first(nv + 1, 0), around(3 * nt);
  for (const auto& tri : m.triangles)
    for (auto v : tri) ++first[v + 1];
  for (std::size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  std::vector<std::uint32_t> at(first.begin(), first.end() - 1);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = m.triangles[t];
    const glm::dvec3 a(m.vertices[tri[0]]), b(m.vertices[tri[1]]), c(m.vertices[tri[2]]);
    weighted[t] = orientation * glm::cross(b - a, c - a);  // twice the area, outward
    face[t] = glm::normalize(weighted[t]);
    for (auto v : tri) around[at[v]++] = static_cast<std::uint32_t>(t);
  }
  const double cos_sharp = std::cos(40 * kPi / 180);
  std::vector<std::array<glm::vec3, 3>> out(nt);
  constexpr std::size_t kPieces = 16;
  detail::parallel_pieces(kPieces, threads, [&](std::size_t piece, int) {
    for (std::size_t t = nt * piece / kPieces; t < nt * (piece + 1) / kPieces; ++t)
      for (int k = 0; k < 3; ++k) {
        glm::dvec3 sum(0);
        const auto v = m.triangles[t][k];
        for (std::uint32_t i = first[v]; i < first[v + 1]; ++i)
          if (glm::dot(face[around[i]], face[t]) >= cos_sharp) sum += weighted[around[i]];
        out[t][k] = glm::vec3(glm::length(sum) > 0 ? glm::normalize(sum) : face[t]);
      }
  });
  return out;
}

// Sorts words by their bits [lo, hi), stably: an LSD radix sort, at most 11 bits a pass (the
// counts stay in the first-level cache), each pass's counting and scattering split between the
// cores (the result does not depend on how). `a` holds the sorted words on return (it may have
// been swapped with `tmp`).
template <class Word>
void radix_sort(std::unique_ptr<Word[]>& a, std::unique_ptr<Word[]>& tmp, std::size_t count, int lo,
                int hi, int threads) {
  if (hi <= lo) return;
  const int passes = (hi - lo + 10) / 11, width = (hi - lo + passes - 1) / passes;
  const std::size_t buckets = std::size_t{1} << width;
  const int parts = detail::worker_count(threads, count / 65536 + 1);
  std::vector<std::uint32_t> counts(parts * buckets);
  for (int pass = 0; pass < passes; ++pass) {
    const int shift = lo + pass * width;
    const Word mask = Word(buckets - 1);
    Word* from = a.get();
    Word* to = tmp.get();
    std::fill(counts.begin(), counts.end(), 0);
    detail::parallel(parts, [&](int w) {
      std::uint32_t* c = counts.data() + w * buckets;
      for (std::size_t k = count * w / parts, e = count * (w + 1) / parts; k < e; ++k)
        ++c[std::size_t((from[k] >> shift) & mask)];
    });
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < buckets; ++b)
      for (int w = 0; w < parts; ++w) sum += std::exchange(counts[w * buckets + b], sum);
    detail::parallel(parts, [&](int w) {
      std::uint32_t* c = counts.data() + w * buckets;
      for (std::size_t k = count * w / parts, e = count * (w + 1) / parts; k < e; ++k)
        to[c[std::size_t((from[k] >> shift) & mask)]++] = from[k];
    });
    a.swap(tmp);
  }
}

// A candidate's face and its barycentric coordinates: the point is a + u (b - a) + v (c - a).
// The coordinates are kept to 16 bits (1.5e-5), enough to interpolate a normal.
struct FaceUV {
  std::uint32_t face;
  std::uint16_t u, v;
};

// A candidate in cell order: its position and where its face and coordinates are, with kKept
// set once it is kept.
struct Candidate {
  float x, y, z;
  std::uint32_t id;
};
constexpr std::uint32_t kKept = std::uint32_t{1} << 31;

// The candidates of a cell are [begin, next cell's begin); the first `kept` of them are kept.
struct Cell {
  std::uint32_t begin, kept;
};

}  // namespace

PointSet resample(const Mesh& m, const ResampleOptions& o) {
  // Whether the mesh is closed, found on a thread of its own while the sequential parts below
  // leave a core idle.
  std::future<bool> is_closed = std::async(std::launch::async, [&m] { return closed(m); });
  const double area = m.area();
  if (m.triangles.empty() || !(area > 0)) throw Error(FileLoc("resample"), "the mesh has no area");
  // Hexagonal packing: n points at distance h cover (sqrt(3) / 2) h^2 each.
  double wanted = double(o.points);
  if (o.spacing > 0) wanted = std::ceil(area / (std::sqrt(3.0) / 2 * o.spacing * o.spacing));
  if (wanted == 0) wanted = std::max(20000.0, std::floor(area));
  // Each point takes three candidates (position, later the distance that rejected it; face and
  // barycentric coordinates; their keys, twice while sorted; the position again in cell order),
  // its grid cells and its output: about 165 bytes at the most (a process resampling 1M points
  // from CGAL's refined elephant peaks 148 MB above one doing 100k), checked at 240. Refused
  // before any of it is allocated.
  std::ostringstream what;
  what << std::setprecision(3);
  if (o.spacing > 0) what << "a spacing of " << o.spacing << " mm over " << area << " mm^2 (";
  what << std::setprecision(15) << wanted << " points" << (o.spacing > 0 ? ")" : "");
  check_memory(FileLoc("resample"), what.str(), wanted * 240.0);
  const auto n = static_cast<std::size_t>(wanted);
  if (3 * wanted + 1 >= double(kKept))  // candidates' indices are 31-bit
    throw Error(FileLoc("resample"), what.str() + ": more than 715827882 points");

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
  auto bits = [](std::uint64_t v) {  // the bits that hold 0 .. v - 1
    int b = 1;
    while (b < 64 && (std::uint64_t{1} << b) < v) ++b;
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
  const glm::vec3 lo_f(lo);
  const float per_cell = float(1 / r);
  auto axis = [&](float x, int a) {
    return std::clamp<std::int64_t>(std::int64_t((x - lo_f[a]) * per_cell), 0, grid[a] - 1);
  };

  // Candidates: about three per point, uniform by area, by systematic sampling: with S(t) the
  // running sum of 3n area(t) / area up to triangle t and U one uniform offset, triangle t gets
  // the whole numbers in [S(t - 1) + U, S(t) + U), its expected number rounded up or down. So
  // the candidates are drawn triangle by triangle, in one pass over them (not one random
  // triangle a candidate), and no triangle gets many more or fewer than its share.
  struct Triangle {
    glm::vec3 a, ab, ac;
  };
  // The triangles go in the mesh's order. Taking them in the order of their centres' cells, so
  // that the candidates came out nearly sorted, was 1-4% slower at 1M points, both on CGAL's
  // refined elephant as read and with its triangles shuffled.
  const std::size_t nt = m.triangles.size();
  std::vector<Triangle> tris(nt);
  std::vector<std::uint32_t> first(nt + 1);  // triangle i's candidates: first[i] .. first[i + 1]
  const std::uint64_t seed = o.seed * 0x9e3779b97f4a7c15ull;
  {
    std::mt19937_64 rng(seed ^ 0x5bd1e995u);
    const double offset = double(rng() >> 11) * 0x1.0p-53, per_area = 3 * double(n) / area;
    double sum = 0;
    for (std::size_t i = 0; i < nt; ++i) {
      const auto& tri = m.triangles[i];
      const glm::vec3 a = m.vertices[tri[0]], b = m.vertices[tri[1]], c = m.vertices[tri[2]];
      tris[i] = {a, b - a, c - a};
      first[i] = static_cast<std::uint32_t>(sum + offset);
      sum += 0.5 * glm::length(glm::cross(glm::dvec3(b - a), glm::dvec3(c - a))) * per_area;
    }
    first[nt] = static_cast<std::uint32_t>(sum + offset);
  }
  const std::size_t candidates = first[nt];
  // Drawn in 64 blocks of triangles (those whose candidates begin in each 64th of them), each
  // block from its own generator seeded by the seed and the block: the same points whatever the
  // number of threads (the machine's cores). Each candidate's sort word is its cell's key above
  // its index.
  const int index_bits = bits(candidates), key_bits = bx + by + bz;
  constexpr std::size_t kBlocks = 64, kSentinels = 20;
  auto block_range = [&](std::size_t block) {  // of candidates
    return std::array<std::size_t, 2>{candidates * block / kBlocks,
                                      candidates * (block + 1) / kBlocks};
  };
  std::size_t cells = 0;
  std::unique_ptr<std::uint64_t[]> cell_key;  // and kSentinels keys past the last cell's
  std::unique_ptr<Cell[]> cell;               // one more at the end, where the candidates end
  auto sorted = detail::huge_array<Candidate>(candidates);
  auto faces = detail::huge_array<FaceUV>(candidates);
  // The candidates' positions as drawn, three floats each; later (its first third) each one's
  // squared distance to what rejected it. One buffer, as fresh memory costs its zeroing here.
  auto scratch = detail::huge_array<float>(3 * candidates);
  auto in_cells = [&]<class Word>(Word) {
    auto words = detail::huge_array<Word>(candidates);
    detail::parallel_pieces(kBlocks, o.threads, [&](std::size_t block, int) {
      std::mt19937_64 rng(seed + block);
      const auto [from, to] = block_range(block);
      std::size_t t =
          std::size_t(std::lower_bound(first.begin(), first.end() - 1, from) - first.begin());
      const std::size_t t_end =
          std::size_t(std::lower_bound(first.begin() + t, first.end() - 1, to) - first.begin());
      for (; t < t_end; ++t) {
        const Triangle& tri = tris[t];
        for (std::size_t k = first[t]; k < first[t + 1]; ++k) {
          const std::uint64_t uv = rng();  // two coordinates of 24 bits
          float u = float(uv >> 40) * 0x1.0p-24f, v = float((uv >> 8) & 0xffffff) * 0x1.0p-24f;
          if (u + v > 1) u = 1 - u, v = 1 - v;
          const glm::vec3 p = tri.a + u * tri.ab + v * tri.ac;
          std::copy_n(&p.x, 3, scratch.get() + 3 * k);
          faces[k] = {static_cast<std::uint32_t>(t), std::uint16_t(u * 65535.0f + 0.5f),
                      std::uint16_t(v * 65535.0f + 0.5f)};
          words[k] = Word(key_of(axis(p.x, 0), axis(p.y, 1), axis(p.z, 2))) << index_bits | Word(k);
        }
      }
    });
    {
      auto tmp = detail::huge_array<Word>(candidates);
      radix_sort(words, tmp, candidates, index_bits, index_bits + key_bits, o.threads);
    }
    // The cells where the keys change, counted and then written block by block, with the
    // candidates' positions gathered into cell order.
    auto key = [&](std::size_t k) { return std::uint64_t(words[k] >> index_bits); };
    std::vector<std::size_t> cells_before(kBlocks + 1, 0);
    detail::parallel_pieces(kBlocks, o.threads, [&](std::size_t block, int) {
      const auto [from, to] = block_range(block);
      std::size_t count = 0;
      for (std::size_t k = from; k < to; ++k) count += k == 0 || key(k) != key(k - 1);
      cells_before[block + 1] = count;
    });
    for (std::size_t b = 0; b < kBlocks; ++b) cells_before[b + 1] += cells_before[b];
    cells = cells_before[kBlocks];
    cell_key = detail::huge_array<std::uint64_t>(cells + kSentinels);
    std::fill_n(cell_key.get() + cells, kSentinels, std::numeric_limits<std::uint64_t>::max());
    cell = detail::huge_array<Cell>(cells + 1);
    cell[cells] = {static_cast<std::uint32_t>(candidates), 0};
    const Word index_mask = (Word(1) << index_bits) - 1;
    detail::parallel_pieces(kBlocks, o.threads, [&](std::size_t block, int) {
      const auto [from, to] = block_range(block);
      std::size_t c = cells_before[block];
      for (std::size_t k = from; k < to; ++k) {
        if (k == 0 || key(k) != key(k - 1)) {
          cell_key[c] = key(k);
          cell[c++] = {static_cast<std::uint32_t>(k), 0};
        }
        const auto id = static_cast<std::uint32_t>(words[k] & index_mask);
        const float* p = scratch.get() + 3 * std::size_t(id);
        sorted[k] = {p[0], p[1], p[2], id};
      }
    });
  };
  if (index_bits + key_bits <= 64)
    in_cells(std::uint64_t{});
  else
    in_cells((unsigned __int128){});

  // The cells round a cell, without a hash table: for each of the nine rows (dy, dz) round it,
  // the cells x - 1 .. x + 1 of that row are consecutive in key order, and where they begin only
  // moves forward as the cells are visited in order. A row is found when it is first needed for
  // the cell at hand (a conflict is mostly found in the first row or two), by walking on from
  // where that row was; keys past the last cell's end the walks, and a row's few cells are
  // counted without branches (which the trip counts of walks, 0 to 3, kept mispredicting).
  struct Rows {
    std::array<std::uint32_t, 9> at{};                    // where each row's walk has got to
    std::array<std::array<std::uint32_t, 2>, 9> range{};  // this cell's: [first, last) candidates
    std::int64_t y = 0, z = 0;
    std::uint64_t from = 0, to = 0;  // the cell's row's keys at x - 1 and x + 1 (within the grid)
    std::uint32_t found = 0;         // a bit a row
  };
  // The cell's own row first: a conflict is found soonest there.
  static constexpr std::array<std::array<int, 2>, 9> kRows{
      {{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}}};
  const std::uint64_t x_mask = (std::uint64_t{1} << bx) - 1, y_mask = (std::uint64_t{1} << by) - 1;
  std::array<std::uint64_t, 9> row_step{};  // from a key to the key in row q, x the same (mod 2^64)
  for (std::size_t q = 0; q < 9; ++q)
    row_step[q] = std::uint64_t(std::int64_t(kRows[q][0]) * (std::int64_t{1} << bx) +
                                std::int64_t(kRows[q][1]) * (std::int64_t{1} << (bx + by)));
  // The first cell at or after a key.
  auto cell_at = [&](std::uint64_t key) {
    return std::uint32_t(std::lower_bound(cell_key.get(), cell_key.get() + cells, key) -
                         cell_key.get());
  };
  // Rows whose walks start at cell c's layer's predecessor: ready for c and the cells after it.
  auto rows_from = [&](std::size_t c) {
    const std::int64_t z = std::int64_t(cell_key[c] >> (bx + by));
    Rows w;
    w.at.fill(cell_at(key_of(0, 0, std::max<std::int64_t>(z - 1, 0))));
    return w;
  };
  auto visit = [&](Rows& w, std::size_t c) {
    const std::uint64_t kc = cell_key[c];
    const std::int64_t x = std::int64_t(kc & x_mask);
    w.y = std::int64_t((kc >> bx) & y_mask), w.z = std::int64_t(kc >> (bx + by));
    w.from = kc - std::uint64_t(x > 0), w.to = kc + std::uint64_t(x + 1 < grid[0]);
    w.found = 0;
  };
  auto row = [&](Rows& w, std::size_t q) -> const std::array<std::uint32_t, 2>& {
    auto& range = w.range[q];
    if (w.found >> q & 1) return range;
    w.found |= 1u << q;
    range = {0, 0};
    const std::int64_t yy = w.y + kRows[q][0], zz = w.z + kRows[q][1];
    if (yy < 0 || yy >= grid[1] || zz < 0 || zz >= grid[2]) return range;
    const std::uint64_t from = w.from + row_step[q], to = w.to + row_step[q];
    std::uint32_t at = w.at[q];
    while (cell_key[at + 16] < from) at += 16;
    for (std::uint32_t step = 4; step == 4; at += step)
      step = std::uint32_t(cell_key[at] < from) + std::uint32_t(cell_key[at + 1] < from) +
             std::uint32_t(cell_key[at + 2] < from) + std::uint32_t(cell_key[at + 3] < from);
    w.at[q] = at;
    const std::uint32_t end = at + std::uint32_t(cell_key[at] <= to) +
                              std::uint32_t(cell_key[at + 1] <= to) +
                              std::uint32_t(cell_key[at + 2] <= to);
    range = {cell[at].begin, cell[end].begin};  // the row's cells are consecutive, and so theirs
    return range;
  };
  // Whether a kept candidate in the rows round p whose bits are set lies within r2 of p: if so,
  // `conflict` is set to its squared distance (the nearest found), if not `nearest` to the
  // nearest kept one's. All the candidates of a row's cells are looked at in one loop, rather
  // than the kept of each cell in two: the few, varying numbers kept the loops mispredicting.
  constexpr std::uint32_t kAllRows = 0x1ff;
  auto blocked = [&](Rows& w, const Candidate& p, std::uint32_t rows, float r2, float& conflict,
                     float& nearest) {
    float near = std::numeric_limits<float>::max();
    for (; rows != 0; rows &= rows - 1) {
      const auto [first, last] = row(w, std::size_t(std::countr_zero(rows)));
      for (std::uint32_t j = first; j < last; ++j) {
        const Candidate& c = sorted[j];
        const float ex = c.x - p.x, ey = c.y - p.y, ez = c.z - p.z;
        // Not kept: as far as a float goes (a multiply, not a branch).
        near = std::min(near, ex * ex + ey * ey + ez * ez +
                                  float(~c.id >> 31) * std::numeric_limits<float>::max());
      }
      if (near < r2) return conflict = near, true;
    }
    nearest = near;
    return false;
  };

  // The passes go slab by slab, a slab being `thick` layers of cells (z): the points within r of
  // a slab's lie in it or in the layers next to it, so the even slabs are thinned at once, one a
  // core, and then the odd ones. The slabs depend on the grid alone, so the points do not depend
  // on the cores.
  const std::int64_t thick = std::max<std::int64_t>(2, (grid[2] + 63) / 64);
  const std::size_t slabs = std::size_t((grid[2] + thick - 1) / thick);
  std::vector<std::size_t> slab_begin(slabs + 1);
  for (std::size_t s = 0; s <= slabs; ++s)
    slab_begin[s] = cell_at(key_of(0, 0, std::int64_t(s) * thick));
  std::size_t total_kept = 0;
  // Each slab's points kept in the pass, in cell order: where they are (a cell's kept stay where
  // they were put while the pass lasts).
  struct Weighed {
    float d2;  // to the nearest point kept before it
    std::uint32_t self;
  };
  std::vector<std::vector<Weighed>> kept_in(slabs);
  // A rejected candidate's squared distance to the kept point that rejected it: a later pass
  // whose r is larger rejects it again without looking.
  float* const conflict = scratch.get();
  // And each cell's largest of those among its candidates not kept: a later pass whose r is no
  // larger passes the cell by.
  auto reach = detail::huge_array<float>(cells);
  for (int pass = 0; total_kept < n && pass < 64; ++pass) {
    // Density goes as 1 / r^2, but the points of a later pass only fill the gaps between the
    // kept ones: on CGAL's meshes a pass adds about as large a share of points as r shrinks by
    // (2.9% for 2.9% on the refined elephant), so r shrinks by the share q kept (1 - q being the
    // share missing), and by 0.25% at least, doubling each pass, so that the passes end soon
    // with a small excess. The passes after the first are cheap: a candidate is looked at again
    // only when what rejected it lies beyond the new r. By sqrt(q) at most: a thin part, whose
    // sides lie within r of each other, can keep half in the first pass.
    if (pass > 0) {
      const double q = double(total_kept) / double(n);
      const double least = 0.0025 * std::ldexp(1.0, pass - 1);
      r *= std::max(std::min(q, 1 - least), std::sqrt(q) * 0.9);
    }
    const float r2 = float(r * r);
    for (auto& k : kept_in) k.clear();
    for (std::size_t parity = 0; parity < 2; ++parity)
      detail::parallel_pieces((slabs + 1 - parity) / 2, o.threads, [&](std::size_t piece, int) {
        const std::size_t s = 2 * piece + parity;
        if (slab_begin[s] == slab_begin[s + 1]) return;
        Rows w = rows_from(slab_begin[s]);
        std::vector<Weighed>& kept = kept_in[s];
        const std::int64_t z0 = std::int64_t(s) * thick, z1 = z0 + thick;
        for (std::size_t c = slab_begin[s]; c < slab_begin[s + 1]; ++c) {
          if (cell[c].begin + cell[c].kept == cell[c + 1].begin) continue;  // none left to try
          if (pass > 0 && reach[c] < r2) continue;
          visit(w, c);
          // The first pass has kept nothing yet in the rows it comes to later: the next row
          // (dy = 1), the next layer (unless it is an even slab's, thinned first), and the
          // layer before when that is an odd slab's and this slab is even.
          std::uint32_t rows = kAllRows;
          if (pass == 0) {
            rows &= ~(1u << 2);
            if (!(w.z + 1 == z1 && s % 2 == 1)) rows &= ~(1u << 4 | 1u << 7 | 1u << 8);
            if (w.z == z0 && s % 2 == 0 && s > 0) rows &= ~(1u << 3 | 1u << 5 | 1u << 6);
          }
          float top = 0;
          for (std::size_t k = cell[c].begin + cell[c].kept; k < cell[c + 1].begin; ++k) {
            float nearest = INFINITY;
            if ((pass > 0 && conflict[k] < r2) ||
                blocked(w, sorted[k], rows, r2, conflict[k], nearest)) {
              top = std::max(top, conflict[k]);
              continue;
            }
            const std::size_t to = cell[c].begin + cell[c].kept;
            std::swap(sorted[k], sorted[to]);
            std::swap(conflict[k], conflict[to]);
            sorted[to].id |= kKept;
            kept.push_back({nearest, static_cast<std::uint32_t>(to)});
            ++cell[c].kept;
          }
          reach[c] = top;
        }
      });
    for (const auto& k : kept_in) total_kept += k.size();
  }
  if (total_kept < n)  // only where the candidates coincide: a mesh of almost no extent
    throw Error(FileLoc("resample"), "only " + std::to_string(total_kept) + " of " +
                                         std::to_string(n) +
                                         " points are distinct on this mesh (too small for them)");
  // Too many: the last pass's points nearest a point kept before them go. Points kept before
  // the last pass are farther apart than the last r, so each close pair holds a point of the
  // last pass, and the later one of the pair saw the earlier when it was kept: each point of the
  // last pass weighs the squared distance to its nearest neighbour as it was kept.
  if (total_kept > n) {
    const std::size_t excess = total_kept - n;  // no more than the last pass kept
    std::vector<Weighed> weighed;
    for (const auto& k : kept_in) weighed.insert(weighed.end(), k.begin(), k.end());
    auto closer = [](const Weighed& x, const Weighed& y) {
      return x.d2 < y.d2 || (x.d2 == y.d2 && x.self < y.self);
    };
    std::nth_element(weighed.begin(), weighed.begin() + std::ptrdiff_t(excess - 1), weighed.end(),
                     closer);
    for (std::size_t i = 0; i < excess; ++i) sorted[weighed[i].self].id &= ~kKept;  // gone
  }
  auto is_gone = [&](std::size_t k) { return !(sorted[k].id & kKept); };

  // A closed mesh wound inward still gives outward normals.
  double volume = 0;
  for (const auto& tri : m.triangles)
    volume += glm::dot(glm::dvec3(m.vertices[tri[0]]),
                       glm::cross(glm::dvec3(m.vertices[tri[1]]), glm::dvec3(m.vertices[tri[2]])));
  const auto corners = corner_normals(m, volume < 0 ? -1.0 : 1.0, o.threads);
  // The kept that are not gone, in cell order, written by pieces of cells at their offsets.
  constexpr std::size_t kPieces = 64;
  std::vector<std::size_t> offset(kPieces + 1, 0);
  auto cells_of = [&](std::size_t piece) {
    return std::array<std::size_t, 2>{cells * piece / kPieces, cells * (piece + 1) / kPieces};
  };
  detail::parallel_pieces(kPieces, o.threads, [&](std::size_t piece, int) {
    const auto [from, to] = cells_of(piece);
    std::size_t count = 0;
    for (std::size_t c = from; c < to; ++c)
      for (std::size_t k = cell[c].begin; k < cell[c].begin + cell[c].kept; ++k)
        count += !is_gone(k);
    offset[piece + 1] = count;
  });
  for (std::size_t p = 0; p < kPieces; ++p) offset[p + 1] += offset[p];
  PointSet out;
  out.positions = detail::huge_vector<glm::vec3>(n);
  out.normals = detail::huge_vector<glm::vec3>(n);
  detail::parallel_pieces(kPieces, o.threads, [&](std::size_t piece, int) {
    const auto [from, to] = cells_of(piece);
    std::size_t i = offset[piece];
    for (std::size_t c = from; c < to; ++c)
      for (std::size_t k = cell[c].begin; k < cell[c].begin + cell[c].kept; ++k) {
        if (is_gone(k)) continue;
        const Candidate& p = sorted[k];
        const FaceUV& f = faces[p.id & ~kKept];
        const auto& cn = corners[f.face];
        const float u = f.u * (1 / 65535.0f), v = f.v * (1 / 65535.0f);
        out.positions[i] = {p.x, p.y, p.z};
        const glm::vec3 n = (1 - u - v) * cn[0] + u * cn[1] + v * cn[2];
        if (glm::length(n) > 1e-6f) {
          out.normals[i] = glm::normalize(n);
        } else {  // the mesh's own normals cancel here: the face's, outward
          const auto& tri = m.triangles[f.face];
          const glm::vec3 a = m.vertices[tri[0]], b = m.vertices[tri[1]], c = m.vertices[tri[2]];
          const glm::vec3 g = float(volume < 0 ? -1 : 1) * glm::cross(b - a, c - a);
          out.normals[i] = glm::length(g) > 0 ? glm::normalize(g) : glm::vec3(0, 0, 1);
        }
        ++i;
      }
  });
  out.spacing = static_cast<float>(std::sqrt(area / (std::sqrt(3.0) / 2 * out.positions.size())));
  out.closed = is_closed.get();
  out.surface = sampled_surface(m);
  return out;
}

void add_dot_sites(Mesh& mesh, std::uint64_t seed) {
  ResampleOptions o;
  o.points = std::max<std::size_t>(mesh.triangles.size(), 1);
  o.seed = seed;
  PointSet sites = resample(mesh, o);
  mesh.dot_sites = std::move(sites.positions);
  mesh.dot_normals = std::move(sites.normals);
}

}  // namespace fabrica
