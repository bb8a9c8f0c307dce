// The smooth surface of a selection (docs/extract.md, "The smooth surface"): surface nets with
// one vertex per piece of surface in each cell of eight voxel centres, sign changes between
// thick slices placed by shape-based interpolation, then Taubin's non-shrinking smoothing with
// every vertex held inside its own cell.
#include "fabrica/extract/smooth_surface.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/parallel.h"
#include "set_table.h"

namespace fabrica {
namespace {

// A cell's corners are numbered c = dx + 2 dy + 4 dz; its twelve edges join corners that differ
// in one bit.
constexpr std::array<std::array<int, 2>, 12> kEdges{{{0, 1},
                                                     {2, 3},
                                                     {4, 5},
                                                     {6, 7},
                                                     {0, 2},
                                                     {1, 3},
                                                     {4, 6},
                                                     {5, 7},
                                                     {0, 4},
                                                     {1, 5},
                                                     {2, 6},
                                                     {3, 7}}};
// The six faces' corners, in order round each face.
constexpr std::array<std::array<int, 4>, 6> kFaces{
    {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}}};

int edge_between(int a, int b) {
  for (int e = 0; e < 12; ++e)
    if ((kEdges[e][0] == a && kEdges[e][1] == b) || (kEdges[e][0] == b && kEdges[e][1] == a))
      return e;
  return -1;
}

// A cell's pieces of surface: which piece each edge with a sign change belongs to (-1 for the
// others), and how many there are.
struct Pieces {
  std::array<std::int8_t, 12> piece{};
  std::uint8_t count = 0;
};

// The pieces of a cell whose corners inside are the bits of p. Two sign changes on one face are
// one piece; on a face whose inside corners sit diagonally, each inside corner's two edges make
// a piece (the inside is 6-connected, the outside 18-connected), unless the face's bit is set in
// `joined`: then each outside corner's two edges do (the inside is joined across that face).
// Both cells of a face decide alike, so every mesh edge has two triangles and the surface is
// closed and manifold at its edges.
Pieces pieces_of(int p, unsigned joined) {
  std::array<int, 12> parent;
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int e) {
    while (parent[e] != e) e = parent[e] = parent[parent[e]];
    return e;
  };
  auto unite = [&](int a, int b) { parent[find(a)] = find(b); };
  auto in = [&](int c) { return (p >> c) & 1; };
  for (int k = 0; k < 6; ++k) {
    const auto& f = kFaces[k];
    std::array<int, 4> e;
    std::array<bool, 4> change;
    int changes = 0;
    for (int i = 0; i < 4; ++i) {
      e[i] = edge_between(f[i], f[(i + 1) % 4]);
      change[i] = in(f[i]) != in(f[(i + 1) % 4]);
      changes += change[i];
    }
    if (changes == 2) {
      int a = -1;
      for (int i = 0; i < 4; ++i)
        if (change[i]) {
          if (a < 0)
            a = e[i];
          else
            unite(a, e[i]);
        }
    } else if (changes == 4) {
      const int cut_off = (joined >> k & 1) ? 0 : 1;  // which corners' edges make the pieces
      for (int i = 0; i < 4; ++i)
        if (in(f[i]) == cut_off) unite(e[(i + 3) % 4], e[i]);
    }
  }
  Pieces out;
  std::array<int, 12> id;
  id.fill(-1);
  for (int e = 0; e < 12; ++e) {
    out.piece[e] = -1;
    if (in(kEdges[e][0]) == in(kEdges[e][1])) continue;
    const int r = find(e);
    if (id[r] < 0) id[r] = out.count++;
    out.piece[e] = static_cast<std::int8_t>(id[r]);
  }
  return out;
}

// The faces (a bit each, kFaces' order) whose sign changes all belong to one of these pieces:
// faces whose inside corners sit diagonally, their two pieces there joined through the cell's
// other corners. Where both cells of a face do so, the face's two pieces of surface would meet
// the same two vertices, and the edge between them have four triangles.
unsigned faces_joined(int p, const Pieces& pieces) {
  unsigned out = 0;
  for (int k = 0; k < 6; ++k) {
    const auto& f = kFaces[k];
    int changes = 0;
    std::array<int, 4> piece;
    for (int i = 0; i < 4; ++i) {
      changes += ((p >> f[i]) & 1) != ((p >> f[(i + 1) % 4]) & 1);
      piece[i] = pieces.piece[edge_between(f[i], f[(i + 1) % 4])];
    }
    if (changes == 4 && piece[0] == piece[1] && piece[1] == piece[2] && piece[2] == piece[3])
      out |= 1u << k;
  }
  return out;
}

// Every pattern's pieces with no face joined, and the faces that then join.
struct PieceTable {
  std::array<Pieces, 256> entry;
  std::array<std::uint8_t, 256> joined{};
  PieceTable() {
    for (int p = 0; p < 256; ++p) {
      entry[p] = pieces_of(p, 0);
      joined[p] = static_cast<std::uint8_t>(faces_joined(p, entry[p]));
    }
  }
};

const PieceTable& piece_table() {
  static const PieceTable table;
  return table;
}

// Squared distances along one line of `n` samples `step` mm apart: out[i] = min_j (step (i - j))^2
// + f[j] (Felzenszwalb and Huttenlocher's lower envelope of parabolas). f holds +inf for none.
void distance_1d(const float* f, std::ptrdiff_t stride, int n, float step, float* out,
                 std::vector<int>& v, std::vector<float>& z) {
  // out is written with the same stride as f is read.
  constexpr float inf = std::numeric_limits<float>::infinity();
  v.resize(n);
  z.resize(n + 1);
  const float s2 = step * step;
  int k = -1;
  for (int q = 0; q < n; ++q) {
    const float fq = f[q * stride];
    if (!(fq < inf)) continue;
    float s = 0;
    while (k >= 0) {
      const int p = v[k];
      s = ((fq + s2 * q * q) - (f[p * stride] + s2 * p * p)) / (2 * s2 * (q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -inf : s;
    z[k + 1] = inf;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) out[q * stride] = inf;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const float d = static_cast<float>(q - v[j]);
    out[q * stride] = s2 * d * d + f[v[j] * stride];
  }
}

// One set's cropped mask: `size` voxels with one voxel of background all round, voxel (0, 0, 0)
// at `origin` of the volume's index space.
struct Box {
  std::array<int, 3> size{};
  std::array<std::int64_t, 3> origin{};
  std::vector<std::uint8_t> in;
  std::int64_t at(int x, int y, int z) const {
    return x + static_cast<std::int64_t>(size[0]) * (y + static_cast<std::int64_t>(size[1]) * z);
  }
};

// Signed in-plane distances (mm, positive inside) of every slice across `axis`, the surface
// half-way between an inside voxel and its outside neighbour. A slice with no inside voxel has
// -inf; `deepest[s]` is the largest distance in slice s.
struct SliceDistances {
  std::vector<float> d;
  std::vector<float> deepest;
};

SliceDistances slice_distances(const Box& b, int axis, const glm::dvec3& spacing) {
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const int nu = b.size[u], nv = b.size[v], ns = b.size[axis];
  std::array<std::int64_t, 3> stride{1, b.size[0],
                                     static_cast<std::int64_t>(b.size[0]) * b.size[1]};
  constexpr float inf = std::numeric_limits<float>::infinity();
  SliceDistances r;
  r.d.assign(b.in.size(), 0.0f);
  r.deepest.assign(ns, -inf);
  const float su = static_cast<float>(spacing[u]), sv = static_cast<float>(spacing[v]);
  const float half = 0.25f * (su + sv);
  std::vector<float> f(static_cast<std::size_t>(nu) * nv), g(f.size()), to_in(f.size()),
      to_out(f.size());
  std::vector<int> env;
  std::vector<float> z;
  for (int s = 0; s < ns; ++s) {
    auto at = [&](int i, int j) { return s * stride[axis] + i * stride[u] + j * stride[v]; };
    bool any = false;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) any |= b.in[at(i, j)] != 0;
    if (!any) {
      for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) r.d[at(i, j)] = -inf;
      continue;
    }
    for (int pass = 0; pass < 2; ++pass) {  // 0: to the nearest inside voxel; 1: outside
      std::vector<float>& out = pass == 0 ? to_in : to_out;
      for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i)
          f[i + nu * j] = (b.in[at(i, j)] != 0) == (pass == 0) ? 0.0f : inf;
      for (int j = 0; j < nv; ++j) distance_1d(&f[nu * j], 1, nu, su, &g[nu * j], env, z);
      for (int i = 0; i < nu; ++i) distance_1d(&g[i], nu, nv, sv, &out[i], env, z);
    }
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const std::size_t k = i + static_cast<std::size_t>(nu) * j;
        const float dist =
            b.in[at(i, j)] ? std::sqrt(to_out[k]) - half : half - std::sqrt(to_in[k]);
        r.d[at(i, j)] = dist;
        r.deepest[s] = std::max(r.deepest[s], dist);
      }
  }
  return r;
}

// Where each slice of a box lies along each axis, in the box's voxel indices: the identity, or,
// where a volume repeats slices (resampled by nearest neighbour), the centre of each run of
// equal slices, which then count as one.
using SliceCoords = std::array<std::vector<double>, 3>;

// The surface of box `b` whose slices lie at `coords` in the volume's box, `spacing` mm apart on
// average.
Mesh surface_of(const Box& b, const Grid& grid, const glm::dvec3& spacing,
                const SliceCoords& coords, const glm::dvec3& origin,
                const SmoothSurfaceOptions& options) {
  const PieceTable& table = piece_table();
  const int nx = b.size[0], ny = b.size[1], nz = b.size[2];
  const std::int64_t cells = b.at(nx - 1, ny - 1, nz - 1);
  auto cell_at = [&](int x, int y, int z) { return b.at(x, y, z); };
  auto pattern = [&](int x, int y, int z) {
    int p = 0;
    for (int c = 0; c < 8; ++c)
      p |= (b.in[b.at(x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1))] ? 1 : 0) << c;
    return p;
  };

  // Thick axes: spacing over 1.5 times the finest. Their sign changes are placed by shape-based
  // interpolation of the slices' signed distances.
  const double finest = std::min({spacing.x, spacing.y, spacing.z});
  std::array<SliceDistances, 3> slices;
  std::array<bool, 3> thick{};
  for (int a = 0; a < 3; ++a) {
    thick[a] = spacing[a] > 1.5 * finest;
    if (thick[a]) slices[a] = slice_distances(b, a, spacing);
  }
  const std::array<std::int64_t, 3> stride{1, nx, std::int64_t{nx} * ny};
  // The zero between slices sp and sp + 1 of the Catmull-Rom cubic through the signed distances
  // of slices sp - 1 .. sp + 2 at this in-plane position (a slice beyond the box or without the
  // selection extrapolated linearly), so that the surface's slope runs on across each slice's
  // contour instead of turning there, as straight lines between slices would.
  auto interpolated = [&](std::int64_t p, std::int64_t q, int axis, int sp) {
    const SliceDistances& sd = slices[axis];
    const double f1 = sd.d[p], f2 = sd.d[q];
    double f0 = 2 * f1 - f2, f3 = 2 * f2 - f1;
    if (sp >= 1 && sd.d[p - stride[axis]] > -1e30f) f0 = sd.d[p - stride[axis]];
    if (sp + 2 < b.size[axis] && sd.d[q + stride[axis]] > -1e30f) f3 = sd.d[q + stride[axis]];
    const double c1 = -f0 + f2, c2 = 2 * f0 - 5 * f1 + 4 * f2 - f3, c3 = -f0 + 3 * f1 - 3 * f2 + f3;
    auto f = [&](double t) { return 2 * f1 + t * (c1 + t * (c2 + t * c3)); };
    double lo = 0, hi = 1;  // f(lo) has f1's sign, f(hi) f2's, which differ
    for (int it = 0; it < 32; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((f(mid) > 0) == (f1 > 0) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  // Where along the edge from voxel p to its neighbour q = p + e_axis (one inside, one outside)
  // the surface crosses, in [0, 1] from p; sp is p's slice across the axis.
  auto crossing = [&](std::int64_t p, std::int64_t q, int axis, int sp) -> double {
    if (!thick[axis]) return 0.5;
    const SliceDistances& sd = slices[axis];
    const float dp = sd.d[p], dq = sd.d[q];
    // Past the last slice that has the selection, the surface closes over it as a dome. At depth
    // u inside the last slice's contour, r the slice's deepest distance: where the deepest
    // distances shrink toward the gap as a round end's do (below), the height at which a round
    // end's would be r - u; else h (1 - (1 - u / r)^2), level with the side where the contour is
    // (u = 0) and as steep there as the side runs from the slice before, r / (2 dr) of the gap
    // with dr how much deeper that one is (half the gap where it is not), at most the whole gap.
    auto dome = [&](std::int64_t v, int last, int before) {
      const double u = sd.d[v], r = sd.deepest[last];
      // Where the squares of the deepest distances of the last three slices fit a parabola in
      // the slice, q(t), that falls to (r - u)^2 within the gap, the surface there is where it
      // does: what a sphere, an ellipsoid or a round tube gives exactly (their half-widths'
      // squares are quadratic along any axis).
      const int before2 = last + 2 * (before - last);
      if (before >= 0 && before < b.size[axis] && before2 >= 0 && before2 < b.size[axis] &&
          sd.deepest[before] > 0 && sd.deepest[before2] > 0 && r > 0) {
        const double q0 = r * r, q1 = double(sd.deepest[before]) * sd.deepest[before],
                     q2 = double(sd.deepest[before2]) * sd.deepest[before2];
        // q(t) = q0 + b1 t + c t^2 through q(-1) = q1 and q(-2) = q2: taken where it falls
        // toward the gap (b1 < 0) and reaches 0 within it, where the structure must end.
        const double c = 0.5 * (q2 - q0) - (q1 - q0), b1 = c - (q1 - q0);
        // The least root t >= 0 of c t^2 + b1 t + k, k >= 0, b1 < 0 (-1: none), in the form
        // that keeps its digits where c is small.
        auto least_root = [&](double k) {
          const double disc = b1 * b1 - 4 * c * k;
          return disc >= 0 ? 2 * k / (-b1 + std::sqrt(disc)) : -1.0;
        };
        const double end = b1 < 0 ? least_root(q0) : -1;
        if (end >= 0 && end <= 1) {
          const double left = std::clamp(r - u, 0.0, r);
          const double t = least_root(q0 - left * left);
          if (t >= 0) return std::min(t, 0.98);
        }
      }
      // Else the parabola in the depth.
      const std::int64_t w = v + (before - last) * stride[axis];
      double h = 0.5;
      if (before >= 0 && before < b.size[axis] && sd.d[w] > u + 1e-6)
        h = std::min(0.98, r / (2.0 * (sd.d[w] - u)));
      const double x = std::clamp(1.0 - u / r, 0.0, 1.0);
      return h * (1 - x * x);
    };
    double t;
    if (!(dq > -1e30f))
      t = dome(p, sp, sp - 1);
    else if (!(dp > -1e30f))
      t = 1 - dome(q, sp + 1, sp + 2);
    else
      t = interpolated(p, q, axis, sp);
    return std::clamp(std::isfinite(t) ? t : 0.5, 0.02, 0.98);
  };

  std::vector<std::uint8_t> pat(static_cast<std::size_t>(cells) + 1, 0);
  for (int z = 0; z + 1 < nz; ++z)
    for (int y = 0; y + 1 < ny; ++y)
      for (int x = 0; x + 1 < nx; ++x)
        pat[cell_at(x, y, z)] = static_cast<std::uint8_t>(pattern(x, y, z));
  // Faces whose inside corners sit diagonally and that both their cells join (see
  // faces_joined()) are joined across instead: each cell's pieces there then cut off its outside
  // corners, two pieces a cell, and the face's two pieces of surface meet four vertices.
  // Rare (2 faces in the Colin 27 brain); a joined face can make another face of its cells
  // joined, so they are looked for again round each one joined, each face joined once at most.
  std::unordered_map<std::int64_t, std::uint8_t> joined_faces;  // cell -> faces (bits)
  std::unordered_map<std::int64_t, Pieces> changed;             // the pieces of their cells
  auto pieces_at = [&](std::int64_t c) -> const Pieces& {
    if (!changed.empty())
      if (auto it = changed.find(c); it != changed.end()) return it->second;
    return table.entry[pat[c]];
  };
  auto joined_at = [&](std::int64_t c) -> unsigned {
    if (!changed.empty())
      if (auto it = changed.find(c); it != changed.end()) return faces_joined(pat[c], it->second);
    return table.joined[pat[c]];
  };
  {
    // Face k of a cell is face k ^ 1 of the cell next to it across axis k / 2.
    auto neighbour = [&](int x, int y, int z, int k, std::array<int, 3>& n) {
      n = {x, y, z};
      n[k / 2] += (k & 1) ? 1 : -1;
      return n[k / 2] >= 0 && n[k / 2] + 1 < b.size[k / 2];
    };
    std::vector<std::array<int, 3>> work;
    for (int z = 0; z + 1 < nz; ++z)
      for (int y = 0; y + 1 < ny; ++y)
        for (int x = 0; x + 1 < nx; ++x)
          if (table.joined[pat[cell_at(x, y, z)]] != 0) work.push_back({x, y, z});
    for (std::size_t w = 0; w < work.size(); ++w) {
      const auto [x, y, z] = work[w];
      const std::int64_t c = cell_at(x, y, z);
      const unsigned here = joined_at(c);
      for (int k = 0; k < 6; ++k) {
        std::array<int, 3> n;
        if (!(here >> k & 1) || !neighbour(x, y, z, k, n)) continue;
        const std::int64_t cn = cell_at(n[0], n[1], n[2]);
        if (!(joined_at(cn) >> (k ^ 1) & 1)) continue;
        if ((joined_faces[c] >> k & 1) || (joined_faces[cn] >> (k ^ 1) & 1)) continue;
        joined_faces[c] |= std::uint8_t(1u << k);
        joined_faces[cn] |= std::uint8_t(1u << (k ^ 1));
        changed[c] = pieces_of(pat[c], joined_faces[c]);
        changed[cn] = pieces_of(pat[cn], joined_faces[cn]);
        work.push_back({x, y, z});
        work.push_back(n);
      }
    }
  }

  // Vertices: one per piece of surface in each cell, at the mean of its sign changes.
  std::vector<std::int32_t> first(static_cast<std::size_t>(cells) + 1, -1);
  std::vector<glm::dvec3> pos;
  std::vector<std::array<int, 3>> home;  // the cell each vertex stays in
  for (int z = 0; z + 1 < nz; ++z)
    for (int y = 0; y + 1 < ny; ++y)
      for (int x = 0; x + 1 < nx; ++x) {
        const int p = pat[cell_at(x, y, z)];
        if (p == 0 || p == 255) continue;
        const Pieces& pieces = pieces_at(cell_at(x, y, z));
        const int n = pieces.count;
        first[cell_at(x, y, z)] = static_cast<std::int32_t>(pos.size());
        std::array<glm::dvec3, 4> sum{};
        std::array<int, 4> count{};
        for (int e = 0; e < 12; ++e) {
          const int piece = pieces.piece[e];
          if (piece < 0) continue;
          const int c0 = kEdges[e][0], c1 = kEdges[e][1];
          const int axis = (c0 ^ c1) == 1 ? 0 : (c0 ^ c1) == 2 ? 1 : 2;
          const glm::dvec3 a(x + (c0 & 1), y + ((c0 >> 1) & 1), z + ((c0 >> 2) & 1));
          const std::int64_t va = b.at(int(a.x), int(a.y), int(a.z));
          const std::int64_t vb = va + (axis == 0 ? 1 : axis == 1 ? nx : std::int64_t{nx} * ny);
          glm::dvec3 c = a;
          c[axis] += crossing(va, vb, axis, static_cast<int>(a[axis]));
          sum[piece] += c;
          ++count[piece];
        }
        for (int k = 0; k < n; ++k) {
          pos.push_back(sum[k] / double(count[k]));
          home.push_back({x, y, z});
        }
      }

  // Quads: one for each edge between an inside and an outside voxel, joining the four cells
  // round it, turned so that its normal points from the inside voxel to the outside one.
  std::vector<std::array<std::uint32_t, 4>> quads;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const bool here = b.in[b.at(x, y, z)] != 0;
        for (int a = 0; a < 3; ++a) {
          std::array<int, 3> q{x, y, z};
          ++q[a];
          if (q[a] >= b.size[a]) continue;
          if ((b.in[b.at(q[0], q[1], q[2])] != 0) == here) continue;
          const int u = (a + 1) % 3, v = (a + 2) % 3;
          // Never at the padding, which is background: the four cells are inside the box.
          if (q[u] < 1 || q[u] > b.size[u] - 2 || q[v] < 1 || q[v] > b.size[v] - 2) continue;
          constexpr int du[4] = {1, 0, 0, 1}, dv[4] = {1, 1, 0, 0};
          std::array<std::uint32_t, 4> quad;
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> c{x, y, z};
            c[u] -= du[k];
            c[v] -= dv[k];
            // The edge in cell c runs from corner (du, dv along u, v; 0 along a) up along a.
            const int c0 = (du[k] << u) | (dv[k] << v);
            const int e = edge_between(c0, c0 | (1 << a));
            const std::int64_t cell = cell_at(c[0], c[1], c[2]);
            quad[k] = static_cast<std::uint32_t>(first[cell] + pieces_at(cell).piece[e]);
          }
          if (!here) std::swap(quad[1], quad[3]);
          quads.push_back(quad);
        }
      }

  // Neighbours along the quads' sides, with weights 1 / length^2 in mm (of the first placement),
  // so that smoothing works alike on thin and thick slices.
  const glm::dmat3 to_mm =
      grid.direction * glm::dmat3(glm::dvec3(spacing.x, 0, 0), glm::dvec3(0, spacing.y, 0),
                                  glm::dvec3(0, 0, spacing.z));
  const std::size_t nv = pos.size();
  // Each vertex's neighbours: its quads' sides, each side in two quads, kept once (a vertex has
  // a handful, sorted in place).
  std::vector<std::uint32_t> offset(nv + 1, 0);
  for (const auto& q : quads)
    for (auto v : q) offset[v + 1] += 2;
  for (std::size_t i = 0; i < nv; ++i) offset[i + 1] += offset[i];
  std::vector<std::uint32_t> nbr(offset[nv]);
  {
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (const auto& q : quads)
      for (int k = 0; k < 4; ++k) {
        nbr[fill[q[k]]++] = q[(k + 1) % 4];
        nbr[fill[q[k]]++] = q[(k + 3) % 4];
      }
    std::uint32_t out = 0;
    for (std::size_t i = 0; i < nv; ++i) {
      const auto begin = nbr.begin() + offset[i], end = nbr.begin() + offset[i + 1];
      std::sort(begin, end);
      const auto last = std::unique(begin, end);
      offset[i] = out;
      for (auto it = begin; it != last; ++it) nbr[out++] = *it;
    }
    offset[nv] = out;
    nbr.resize(out);
  }
  std::vector<double> weight(nbr.size());
  for (std::size_t i = 0; i < nv; ++i)
    for (auto k = offset[i]; k < offset[i + 1]; ++k) {
      const glm::dvec3 d = to_mm * (pos[nbr[k]] - pos[i]);
      weight[k] = 1.0 / std::max(glm::dot(d, d), 1e-12);
    }
  for (std::size_t i = 0; i < nv; ++i) {
    double sum = 0;
    for (auto k = offset[i]; k < offset[i + 1]; ++k) sum += weight[k];
    for (auto k = offset[i]; k < offset[i + 1]; ++k) weight[k] /= sum > 0 ? sum : 1;
  }

  // Taubin's windowed-sinc low-pass filter (as VTK's vtkWindowedSincPolyDataFilter): the sum of
  // w_i c_i T_i(I - D/2) x over i <= n, T_i the Chebyshev polynomials, D = I - the weighted mean
  // of the neighbours (eigenvalues in [0, 2]), c_i the Fourier coefficients of the ideal low-pass
  // with the pass band asked, w_i a Hamming window, normalised so that a plane stays. It does not
  // shrink. Then every vertex is held inside its cell, a hundredth of a voxel in from its faces.
  const int n = options.iterations;
  constexpr double margin = 0.01;
  if (n > 0) {
    const double theta = std::acos(1 - 0.5 * options.pass_band);
    std::vector<double> c(n + 1);
    double sum = 0;
    for (int i = 0; i <= n; ++i) {
      const double ci = i == 0 ? theta / M_PI : 2 * std::sin(i * theta) / (i * M_PI);
      c[i] = ci * (0.54 + 0.46 * std::cos(i * M_PI / (n + 1)));
      sum += c[i];
    }
    for (auto& ci : c) ci /= sum;
    // In floats (index space, a few hundred voxels at most: 3e-5 of a voxel), each term in one
    // pass: x_k = 2 (I - D/2) x_{k-1} - x_{k-2} = x_{k-1} + (mean - x_{k-1}) + (x_{k-1} - x_{k-2})
    // written over x_{k-2}, which only its own vertex reads.
    std::vector<glm::vec3> prev(nv), cur(nv), acc(nv);
    std::vector<float> w(weight.begin(), weight.end());
    auto mean = [&](const std::vector<glm::vec3>& x, std::size_t i) {
      glm::vec3 m(0);
      for (auto k = offset[i]; k < offset[i + 1]; ++k) m += w[k] * x[nbr[k]];
      return offset[i] == offset[i + 1] ? x[i] : m;
    };
    for (std::size_t i = 0; i < nv; ++i) prev[i] = glm::vec3(pos[i]);
    const float c0 = float(c[0]), c1 = float(c[1]);
    for (std::size_t i = 0; i < nv; ++i) {
      cur[i] = 0.5f * (prev[i] + mean(prev, i));
      acc[i] = c0 * prev[i] + c1 * cur[i];
    }
    for (int k = 2; k <= n; ++k) {
      const float ck = float(c[k]);
      for (std::size_t i = 0; i < nv; ++i) {
        const glm::vec3 x = cur[i] + mean(cur, i) - prev[i];
        prev[i] = x;
        acc[i] += ck * x;
      }
      std::swap(prev, cur);
    }
    for (std::size_t i = 0; i < nv; ++i) pos[i] = glm::dvec3(acc[i]);
  }
  for (std::size_t i = 0; i < nv; ++i)
    for (int a = 0; a < 3; ++a)
      pos[i][a] = std::clamp(pos[i][a], home[i][a] + margin, home[i][a] + 1 - margin);

  // Normal filtering: the quads' area-weighted normals averaged over their neighbours `spread`
  // times (fewer where slices are thick, whose quads reach far along the thick axis), then the
  // vertices moved `moves` times toward the planes of their quads with those normals, held in
  // their cells. Averaged normals of a sphere or a torus stay their own, so the wide terraces
  // where a surface runs nearly parallel to a voxel plane flatten without small radii rounding.
  const double coarsest = std::max({spacing.x, spacing.y, spacing.z});
  const int spread = static_cast<int>(std::lround(options.normal_steps * finest / coarsest));
  const int moves = options.normal_moves;
  if (spread > 0 && moves > 0) {
    const std::size_t nq = quads.size();
    std::vector<std::uint32_t> vstart(nv + 1, 0), vfaces(nq * 4);
    for (const auto& q : quads)
      for (auto v : q) ++vstart[v + 1];
    for (std::size_t i = 0; i < nv; ++i) vstart[i + 1] += vstart[i];
    {
      std::vector<std::uint32_t> fill(vstart.begin(), vstart.end() - 1);
      for (std::size_t f = 0; f < nq; ++f)
        for (auto v : quads[f]) vfaces[fill[v]++] = static_cast<std::uint32_t>(f);
    }
    // In floats, in mm relative to the box (positions a few hundred mm at most); moves mapped
    // back to index space to hold each vertex in its cell.
    const glm::mat3 to_w(to_mm), back(glm::inverse(to_mm));
    std::vector<glm::vec3> w(nv), fn(nq), vn(nv), centre(nq);
    std::vector<float> area(nq);
    for (std::size_t i = 0; i < nv; ++i) w[i] = to_w * glm::vec3(pos[i]);
    for (std::size_t f = 0; f < nq; ++f) {
      const auto& q = quads[f];
      const glm::vec3 g = 0.5f * glm::cross(w[q[2]] - w[q[0]], w[q[3]] - w[q[1]]);
      area[f] = glm::length(g);
      fn[f] = area[f] > 0 ? g / area[f] : glm::vec3(0);
    }
    for (int it = 0; it < spread; ++it) {
      for (std::size_t i = 0; i < nv; ++i) {
        glm::vec3 sum(0);
        for (auto k = vstart[i]; k < vstart[i + 1]; ++k) sum += area[vfaces[k]] * fn[vfaces[k]];
        vn[i] = sum;
      }
      for (std::size_t f = 0; f < nq; ++f) {
        const auto& q = quads[f];
        const glm::vec3 sum = vn[q[0]] + vn[q[1]] + vn[q[2]] + vn[q[3]];
        const float l2 = glm::dot(sum, sum);
        if (l2 > 0 && area[f] > 0) fn[f] = sum / std::sqrt(l2);
      }
    }
    // Each vertex's cell, a hundredth in from its faces, in index space.
    for (int it = 0; it < moves; ++it) {
      for (std::size_t f = 0; f < nq; ++f) {
        const auto& q = quads[f];
        centre[f] = 0.25f * (w[q[0]] + w[q[1]] + w[q[2]] + w[q[3]]);
      }
      for (std::size_t i = 0; i < nv; ++i) {
        const auto deg = vstart[i + 1] - vstart[i];
        if (!deg) continue;
        glm::vec3 d(0);
        for (auto k = vstart[i]; k < vstart[i + 1]; ++k) {
          const auto f = vfaces[k];
          d += fn[f] * glm::dot(fn[f], centre[f] - w[i]);
        }
        glm::vec3 u = back * (w[i] + d / float(deg));
        const glm::vec3 lo = glm::vec3(home[i][0], home[i][1], home[i][2]) + float(margin);
        u = glm::clamp(u, lo, lo + float(1 - 2 * margin));
        w[i] = to_w * u;
      }
    }
    for (std::size_t i = 0; i < nv; ++i) pos[i] = glm::dvec3(back * w[i]);
  }

  Mesh m;
  m.smooth = true;
  m.vertices.reserve(nv);
  for (const auto& p : pos) {
    glm::dvec3 q;
    for (int a = 0; a < 3; ++a) {  // along the slices' coordinates, linearly between them
      const auto& c = coords[a];
      const int i =
          std::clamp(static_cast<int>(std::floor(p[a])), 0, static_cast<int>(c.size()) - 2);
      q[a] = c[i] + (p[a] - i) * (c[i + 1] - c[i]);
    }
    m.vertices.emplace_back(grid.world(origin + q));
  }
  m.triangles.reserve(quads.size() * 2);
  const bool mirrored = glm::determinant(grid.direction) < 0;
  for (const auto& q : quads) {
    // Split along the shorter diagonal.
    const auto& v = m.vertices;
    const bool d02 = glm::distance(v[q[0]], v[q[2]]) <= glm::distance(v[q[1]], v[q[3]]);
    std::array<std::uint32_t, 3> t1 =
        d02 ? std::array{q[0], q[1], q[2]} : std::array{q[0], q[1], q[3]};
    std::array<std::uint32_t, 3> t2 =
        d02 ? std::array{q[0], q[2], q[3]} : std::array{q[1], q[2], q[3]};
    if (mirrored) std::swap(t1[1], t1[2]), std::swap(t2[1], t2[2]);
    m.triangles.push_back(t1);
    m.triangles.push_back(t2);
  }
  // The vertices' normals: their faces', then averaged with their neighbours' (weights 1 /
  // length^2 as above, the vertex's own half) `vertex_normal_steps` times. Within a cell the
  // vertices stay crinkled by the constraint, and their faces' normals with them; over a few
  // cells the averaged normals are the shape's.
  if (options.vertex_normal_steps > 0) {
    std::vector<glm::vec3> a = vertex_normals(m);
    average_normals(a, offset, nbr, std::vector<float>(weight.begin(), weight.end()),
                    options.vertex_normal_steps);
    m.normals = std::move(a);
  }
  return m;
}

// The bounding boxes, in voxel indices, of the `n` sets that set_of(v) puts each voxel v in (-1
// for none), in one pass; hi[s][0] < 0 for a set with no voxel.
template <class SetOf>
void bounds_of(const Grid& grid, int n, SetOf&& set_of,
               std::vector<std::array<std::int64_t, 3>>& lo,
               std::vector<std::array<std::int64_t, 3>>& hi) {
  lo.assign(n, {grid.size[0], grid.size[1], grid.size[2]});
  hi.assign(n, {-1, -1, -1});
  const std::int64_t nx = grid.size[0], ny = grid.size[1], nz = grid.size[2];
  for (std::int64_t k = 0, v = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i, ++v) {
        const int s = set_of(v);
        if (s < 0) continue;
        auto& l = lo[s];
        auto& h = hi[s];
        l[0] = std::min(l[0], i), h[0] = std::max(h[0], i);
        l[1] = std::min(l[1], j), h[1] = std::max(h[1], j);
        l[2] = std::min(l[2], k), h[2] = std::max(h[2], k);
      }
}

template <class InSet>
Box box_of(const Grid& grid, const std::array<std::int64_t, 3>& lo,
           const std::array<std::int64_t, 3>& hi, InSet&& in_set) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.origin[a] = lo[a] - 1;
    b.size[a] = static_cast<int>(hi[a] - lo[a] + 3);
  }
  b.in.assign(static_cast<std::size_t>(b.size[0]) * b.size[1] * b.size[2], 0);
  const std::int64_t nx = grid.size[0], ny = grid.size[1];
  for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
    for (std::int64_t j = lo[1]; j <= hi[1]; ++j) {
      const std::int64_t row = nx * (j + ny * k);
      for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
        b.in[b.at(int(i - b.origin[0]), int(j - b.origin[1]), int(k - b.origin[2]))] =
            in_set(row + i) ? 1 : 0;
    }
  return b;
}

// Which slices repeat the one before, along each axis of a volume whose slices come in runs of
// equal ones (a volume resampled by nearest neighbour: CGAL's demo liver repeats every third of
// its 1.33 mm slices). An axis counts as resampled where it has at least 32 neighbouring pairs
// of non-empty slices, a quarter of them or more equal, and no run longer than three: a
// structure that is truly constant over a stretch (a prism) repeats all along it.
template <class Same, class Empty>
std::array<std::vector<bool>, 3> repeated_slices(const Grid& grid, Same&& same, Empty&& empty) {
  std::array<std::vector<bool>, 3> out;
  for (int a = 0; a < 3; ++a) {
    const std::int64_t n = grid.size[a];
    std::vector<bool> rep(static_cast<std::size_t>(n), false);
    std::int64_t pairs = 0, equal = 0, run = 1, longest = 1;
    for (std::int64_t s = 1; s < n; ++s) {
      if (empty(a, s) || empty(a, s - 1)) {
        run = 1;
        continue;
      }
      ++pairs;
      if (same(a, s)) {
        rep[static_cast<std::size_t>(s)] = true;
        ++equal;
        longest = std::max(longest, ++run);
      } else {
        run = 1;
      }
    }
    if (pairs >= 32 && 4 * equal >= pairs && longest <= 3) out[a] = std::move(rep);
  }
  return out;
}

template <class At>
std::array<std::vector<bool>, 3> repeats_of(const Grid& grid, At&& at) {
  // One pass: which slices differ from the one before, and which hold anything, on each axis.
  const std::int64_t nx = grid.size[0], ny = grid.size[1], nz = grid.size[2];
  std::array<std::vector<char>, 3> differs, filled;
  for (int a = 0; a < 3; ++a) {
    differs[a].assign(static_cast<std::size_t>(grid.size[a]), 0);
    filled[a].assign(static_cast<std::size_t>(grid.size[a]), 0);
  }
  for (std::int64_t k = 0, v = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i, ++v) {
        const auto x = at(v);
        if (x != 0) filled[0][i] = filled[1][j] = filled[2][k] = 1;
        if (i > 0 && x != at(v - 1)) differs[0][i] = 1;
        if (j > 0 && x != at(v - nx)) differs[1][j] = 1;
        if (k > 0 && x != at(v - nx * ny)) differs[2][k] = 1;
      }
  return repeated_slices(
      grid, [&](int a, std::int64_t s) { return !differs[a][static_cast<std::size_t>(s)]; },
      [&](int a, std::int64_t s) { return !filled[a][static_cast<std::size_t>(s)]; });
}

// Box b with each run of repeated slices taken once, and where its slices lie.
struct Reduced {
  Box box;
  SliceCoords coords;
  glm::dvec3 spacing;
};
Reduced reduce(const Box& b, const Grid& grid, const std::array<std::vector<bool>, 3>& repeats) {
  Reduced r;
  std::array<std::vector<int>, 3> first;  // each kept slice's first slice in b
  for (int a = 0; a < 3; ++a) {
    const auto& rep = repeats[a];
    std::vector<double> sum;
    std::vector<int> count;
    for (int s = 0; s < b.size[a]; ++s) {
      const std::int64_t g = b.origin[a] + s;
      const bool again = s > 0 && g > 0 && g < static_cast<std::int64_t>(rep.size()) &&
                         rep[static_cast<std::size_t>(g)] && !first[a].empty() && s - 1 > 0 &&
                         s < b.size[a] - 1;
      if (again) {
        sum.back() += s;
        ++count.back();
      } else {
        first[a].push_back(s);
        sum.push_back(s);
        count.push_back(1);
      }
    }
    for (std::size_t i = 0; i < sum.size(); ++i) r.coords[a].push_back(sum[i] / count[i]);
    r.box.size[a] = static_cast<int>(first[a].size());
    r.box.origin[a] = b.origin[a];
    const double span = r.coords[a].back() - r.coords[a].front();
    r.spacing[a] = grid.spacing[a] * (r.box.size[a] > 1 ? span / (r.box.size[a] - 1) : 1.0);
  }
  r.box.in.resize(static_cast<std::size_t>(r.box.size[0]) * r.box.size[1] * r.box.size[2]);
  for (int z = 0; z < r.box.size[2]; ++z)
    for (int y = 0; y < r.box.size[1]; ++y)
      for (int x = 0; x < r.box.size[0]; ++x)
        r.box.in[r.box.at(x, y, z)] = b.in[b.at(first[0][x], first[1][y], first[2][z])];
  return r;
}

Mesh surface_of(const Box& b, const Grid& grid, const std::array<std::vector<bool>, 3>& repeats,
                const SmoothSurfaceOptions& options) {
  const glm::dvec3 origin(b.origin[0], b.origin[1], b.origin[2]);
  if (repeats[0].empty() && repeats[1].empty() && repeats[2].empty()) {
    SliceCoords coords;
    for (int a = 0; a < 3; ++a)
      for (int s = 0; s < b.size[a]; ++s) coords[a].push_back(s);
    return surface_of(b, grid, grid.spacing, coords, origin, options);
  }
  const Reduced r = reduce(b, grid, repeats);
  return surface_of(r.box, grid, r.spacing, r.coords, origin, options);
}

}  // namespace

std::vector<Mesh> smooth_surfaces(const std::vector<std::int32_t>& labels, const Grid& grid,
                                  const LabelSets& sets, const SmoothSurfaceOptions& options) {
  if (labels.size() != static_cast<std::size_t>(grid.voxels()))
    throw Error(FileLoc("smooth surface"), "labels and grid differ in size");
  const detail::SetTable table(sets);
  auto set_of = [&](std::int64_t v) { return table.set_of(labels[v]); };
  const int n = sets.sets();
  std::vector<std::array<std::int64_t, 3>> lo, hi;
  bounds_of(grid, n, set_of, lo, hi);
  const auto repeats = options.merge_repeated_slices
                           ? repeats_of(grid, [&](std::int64_t v) { return labels[v]; })
                           : std::array<std::vector<bool>, 3>{};
  std::vector<Mesh> out(n);
  std::atomic<int> done{0};
  detail::parallel_pieces(n, options.threads, [&](std::size_t s, int w) {
    if (hi[s][0] >= 0) {
      const Box b = box_of(grid, lo[s], hi[s], [&](std::int64_t v) { return set_of(v) == int(s); });
      out[s] = surface_of(b, grid, repeats, options);
    }
    const int d = ++done;
    if (w == 0 && options.progress) options.progress(double(d) / n);
  });
  return out;
}

PointSet surface_samples(const Mesh& mesh, const Grid& grid, double spacing, std::uint64_t seed,
                         int threads) {
  ResampleOptions o;
  o.spacing = spacing > 0
                  ? spacing
                  : kSampleSpacing * std::min({grid.spacing.x, grid.spacing.y, grid.spacing.z});
  o.seed = seed;
  o.threads = threads;
  return resample(mesh, o);
}

Mesh smooth_surface(const std::vector<std::uint8_t>& mask, const Grid& grid,
                    const SmoothSurfaceOptions& options) {
  if (mask.size() != static_cast<std::size_t>(grid.voxels()))
    throw Error(FileLoc("smooth surface"), "mask and grid differ in size");
  std::vector<std::array<std::int64_t, 3>> lo, hi;
  bounds_of(
      grid, 1, [&](std::int64_t v) { return mask[v] ? 0 : -1; }, lo, hi);
  if (hi[0][0] < 0) throw Error(FileLoc("smooth surface"), "the selection is empty");
  const Box b = box_of(grid, lo[0], hi[0], [&](std::int64_t v) { return mask[v] != 0; });
  const auto repeats = options.merge_repeated_slices
                           ? repeats_of(grid, [&](std::int64_t v) { return mask[v] != 0; })
                           : std::array<std::vector<bool>, 3>{};
  Mesh m = surface_of(b, grid, repeats, options);
  if (options.progress) options.progress(1.0);
  return m;
}

}  // namespace fabrica
