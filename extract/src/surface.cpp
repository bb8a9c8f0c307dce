#include "fabrica/extract/surface.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <exception>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <memory>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <utility>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/memory.h"
#include "fabrica/illustrate/parallel.h"
#include "set_table.h"

namespace fabrica {

double smoothing_sigma_mm(const Grid& grid, const SurfaceOptions& options) {
  if (options.smooth_mm > 0) return options.smooth_mm;
  // Smoothing must reach across the coarsest voxel steps to hide their staircase, but not
  // blur fine in-plane detail of thick-slice CT: the largest spacing, at most twice the smallest.
  const double lo = std::min({grid.spacing.x, grid.spacing.y, grid.spacing.z});
  const double hi = std::max({grid.spacing.x, grid.spacing.y, grid.spacing.z});
  return std::min(hi, 2.0 * lo);
}

void LabelSets::add(std::int32_t label, int set) {
  map_[label] = set;
  sets_ = std::max(sets_, set + 1);
}

int LabelSets::set_of(std::int32_t label) const {
  auto it = map_.find(label);
  return it == map_.end() ? -1 : it->second;
}

namespace {

using detail::parallel;
using detail::parallel_pieces;
using detail::worker_count;

// How the extractor asks about voxels: code(v) gives set + 1 (0 for none), set_of(v) the set (-1
// for none); in(v, s) whether it belongs to set s; bits(p, taps, s) the pattern of `taps`
// consecutive voxels from p that belong to s (bit t for p[t]), reading at most span(taps) voxels.

// label -> set, as a dense table over the selected labels' range.
class SetLookup : public detail::SetTable {
 public:
  explicit SetLookup(const LabelSets& sets) : SetTable(sets) {}
  bool in(std::int32_t label, int s) const { return set_of(label) == s; }
  // codes[i] = set_of(labels[i]) + 1 for i < n, with the table's place and size in locals (a
  // byte store may alias anything, so set_of() reloaded them for every voxel).
  void recode(const std::int32_t* labels, std::uint8_t* codes, std::int64_t n) const {
    if (!sparse_.empty()) {
      for (std::int64_t i = 0; i < n; ++i)
        codes[i] = static_cast<std::uint8_t>(set_of(labels[i]) + 1);
      return;
    }
    const int* const table = table_.data();
    const std::uint64_t size = table_.size();
    const std::int64_t lo = lo_;
    for (std::int64_t i = 0; i < n; ++i) {
      const std::uint64_t off = static_cast<std::uint64_t>(std::int64_t{labels[i]} - lo);
      codes[i] = off < size ? static_cast<std::uint8_t>(table[off] + 1) : 0;
    }
  }
  using Code = std::int32_t;
  static constexpr bool kDirect = false;
  Code code(std::int32_t label) const { return set_of(label) + 1; }
  static int span(int taps) { return taps; }
  unsigned bits(const std::int32_t* p, int taps, int s) const {
    unsigned b = 0;
    for (int t = 0; t < taps; ++t) b |= unsigned(in(p[t], s)) << t;
    return b;
  }
};

// Every set is one label (--all-labels, a single --label): membership is one compare, four
// voxels at a time with SSE2 (baseline on x86-64).
class SingleLabelLookup : public SetLookup {
 public:
  explicit SingleLabelLookup(const LabelSets& sets) : SetLookup(sets), label_(sets.sets()) {
    for (const auto& [label, set] : sets.map()) label_[set] = label;
  }
  bool in(std::int32_t label, int s) const { return label == label_[s]; }
  static int span(int taps) { return (taps + 3) / 4 * 4; }
  unsigned bits(const std::int32_t* p, int taps, int s) const {
#if defined(__SSE2__)
    const __m128i target = _mm_set1_epi32(label_[s]);
    unsigned b = 0;
    for (int q = 0; q < taps; q += 4) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + q));
      b |= unsigned(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(v, target)))) << q;
    }
    return b & ((1u << taps) - 1);
#else
    unsigned b = 0;
    for (int t = 0; t < taps; ++t) b |= unsigned(p[t] == label_[s]) << t;
    return b;
#endif
  }

 private:
  std::vector<std::int32_t> label_;
};

// Labels recoded to one byte per voxel: 0 for background, s + 1 for set s (up to 255 sets).
// A quarter of the memory traffic of int32 labels, and sixteen voxels per compare.
struct CodeLookup {
  static constexpr int kMaxSets = 255;
  using Code = std::uint8_t;
  static constexpr bool kDirect = true;  // the volume holds the codes
  Code code(std::uint8_t v) const { return v; }
  int set_of(std::uint8_t v) const { return int(v) - 1; }
  bool in(std::uint8_t v, int s) const { return v == s + 1; }
  static int span(int) { return 16; }
  unsigned bits(const std::uint8_t* p, int taps, int s) const {
#if defined(__SSE2__)
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const __m128i code = _mm_set1_epi8(static_cast<char>(s + 1));
    return unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(v, code))) & ((1u << taps) - 1);
#else
    unsigned b = 0;
    for (int t = 0; t < taps; ++t) b |= unsigned(in(p[t], s)) << t;
    return b;
#endif
  }
};

// A binary mask: non-zero is inside, sixteen voxels at a time.
struct MaskLookup {
  using Code = std::uint8_t;
  static constexpr bool kDirect = false;
  Code code(std::uint8_t v) const { return v != 0; }
  int set_of(std::uint8_t v) const { return v ? 0 : -1; }
  bool in(std::uint8_t v, int) const { return v != 0; }
  static int span(int) { return 16; }
  unsigned bits(const std::uint8_t* p, int taps, int) const {
#if defined(__SSE2__)
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const unsigned outside = unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128())));
    return ~outside & ((1u << taps) - 1);
#else
    unsigned b = 0;
    for (int t = 0; t < taps; ++t) b |= unsigned(p[t] != 0) << t;
    return b;
#endif
  }
};

// Where the extractor finds slice z of the volume it reads. prepare(k) is called before slice
// k is scanned, with k increasing; afterwards the slices that point() reads around k (the
// Gaussian window and one more, for thin sheets) are available.
template <class T>
struct WholeVolume {
  const T* voxels;
  std::int64_t plane;
  const T* slice(std::int64_t z) const { return voxels + z * plane; }
  void prepare(std::int64_t) {}
};

// int32 labels recoded to one byte per voxel (CodeLookup's codes) slice by slice, into a ring
// of the slices near the scan: no copy of the whole volume is made.
class RecodedRing {
 public:
  RecodedRing(const std::int32_t* labels, const Grid& grid, const SetLookup& lookup, int reach)
      : labels_(labels),
        plane_(grid.size[0] * grid.size[1]),
        nz_(grid.size[2]),
        reach_(reach),
        slots_(std::bit_ceil(static_cast<std::uint64_t>(2 * reach + 1))),
        lookup_(&lookup) {}
  // Slots are a power of two, so finding one is a mask, not a division.
  const std::uint8_t* slice(std::int64_t z) const {
    return ring_.data() + (z & (slots_ - 1)) * plane_;
  }
  void prepare(std::int64_t k) {
    if (ring_.empty()) ring_.resize(static_cast<std::size_t>(slots_ * plane_));
    const std::int64_t lo = std::max<std::int64_t>(0, k - reach_),
                       hi = std::min(nz_, k + reach_ + 1);
    for (std::int64_t z = std::max(lo, next_); z < hi; ++z) {
      lookup_->recode(labels_ + z * plane_, ring_.data() + (z & (slots_ - 1)) * plane_, plane_);
    }
    next_ = std::max(next_, hi);
  }

 private:
  const std::int32_t* labels_;
  std::int64_t plane_, nz_, reach_, slots_;
  const SetLookup* lookup_;
  std::vector<std::uint8_t> ring_;
  std::int64_t next_ = 0;  // first slice not yet recoded
};

// Sampled Gaussian and its derivative on [-r, r], normalised so that the smoothing weights
// sum to 1 and the derivative of a unit ramp is 1.
struct Kernel {
  int r = 0;
  std::vector<double> w, d;  // index i + r
  // For windows of up to kMaxTableBits taps: the smoothing and derivative sums of every
  // inside/outside pattern (bit t = tap t inside), so a row costs compares, not arithmetic.
  static constexpr int kMaxTableBits = 13;
  static constexpr double kTruncate = 2.0;
  std::vector<glm::dvec2> sums;  // (smoothing, derivative) of each pattern, side by side
  // Taps on each side for a sigma in voxels (at least 0.6 voxels, as every kernel is).
  static int radius(double sigma) {
    return std::max(1, static_cast<int>(std::ceil(kTruncate * std::max(0.6, sigma))));
  }
  explicit Kernel(double sigma) {
    r = radius(sigma);
    w.resize(2 * r + 1);
    d.resize(2 * r + 1);
    double sw = 0, sd = 0;
    for (int i = -r; i <= r; ++i) {
      w[i + r] = std::exp(-0.5 * i * i / (sigma * sigma));
      sw += w[i + r];
    }
    for (int i = -r; i <= r; ++i) {
      w[i + r] /= sw;
      sd += double(i) * i * w[i + r];
    }
    for (int i = -r; i <= r; ++i) d[i + r] = i * w[i + r] / sd;
    const int taps = 2 * r + 1;
    if (taps <= kMaxTableBits) {
      sums.assign(std::size_t{1} << taps, glm::dvec2(0.0));
      for (std::size_t bits = 1; bits < sums.size(); ++bits) {
        const int t = std::countr_zero(bits);  // build from the pattern without its lowest tap
        sums[bits] = sums[bits & (bits - 1)] + glm::dvec2(w[t], d[t]);
      }
    }
  }
};

// One oriented point of one set, as the workers produce them.
struct Sample {
  int set;
  glm::vec3 position, normal;
};

// Slices [k0, k1) and their samples in voxel order.
struct Chunk {
  std::int64_t k0, k1;
  std::vector<Sample> samples;
};

template <class T, class Lookup, class Source>
class Extractor {
 public:
  // `source` is copied for each chunk of slices.
  Extractor(const Source& source, const Grid& grid, const Lookup& lookup, int sets,
            const SurfaceOptions& options)
      : source_(source),
        g_(grid),
        cls_(lookup),
        sets_(sets),
        opt_(options),
        nx_(grid.size[0]),
        ny_(grid.size[1]),
        nz_(grid.size[2]),
        plane_(nx_ * ny_) {
    glm::dmat3 a = grid.direction;
    for (int c = 0; c < 3; ++c) a[c] *= grid.spacing[c];
    to_index_ = glm::inverse(a);
    covector_ = glm::transpose(to_index_);
    half_diagonal_ = 0.5 * glm::length(grid.spacing);
    const double sigma = smoothing_sigma_mm(grid, options);
    for (int c = 0; c < 3; ++c) {
      const double voxels = sigma / grid.spacing[c];
      if (!(voxels <= kMaxSigmaVoxels)) {
        std::ostringstream m;
        m << "sigma " << sigma << " mm is " << voxels << " voxels along axis " << c << "; at most "
          << kMaxSigmaVoxels << " are allowed";
        throw Error(FileLoc("--smooth"), m.str());
      }
      kernels_.emplace_back(std::max(0.6, voxels));
    }
  }

  // Calls emit(set, i, j, k) for every shell voxel of slices [k0, k1), in voxel order.

  template <class Emit>
  void scan(Source& src, std::int64_t k0, std::int64_t k1, Emit&& emit) const {
    using C = typename Lookup::Code;  // set + 1 per voxel, 0 for none
    // Per slice: the codes (straight from the volume when it holds them already), and a flag
    // per voxel saying its 3x3 in-plane block is uniform.
    std::vector<C> store[3], zeros(plane_, C(0));
    std::vector<std::uint8_t> p[3], row(plane_);
    const C* c[3];
    for (int b = 0; b < 3; ++b) {
      if (!Lookup::kDirect) store[b].resize(plane_);
      p[b].resize(plane_);
    }
    auto fill = [&](std::int64_t k, int b) {
      std::vector<std::uint8_t>& ps = p[b];
      if (k < 0 || k >= nz_) {
        c[b] = zeros.data();
        std::fill(ps.begin(), ps.end(), 0);
        return;
      }
      const T* s = src.slice(k);
      if constexpr (Lookup::kDirect) {
        c[b] = reinterpret_cast<const C*>(s);
      } else {
        for (std::int64_t n = 0; n < plane_; ++n) store[b][n] = cls_.code(s[n]);
        c[b] = store[b].data();
      }
      const C* cs = c[b];
      // row[n]: voxel n equals both neighbours along i; ps[n]: its 3x3 in-plane block is equal.
      // Unaliased, and the sizes in locals (a byte store may alias anything, members included),
      // so that the compiler vectorises the loops.
      const std::int64_t nx = nx_, ny = ny_;
      for (std::int64_t j = 0; j < ny; ++j) {
        const C* __restrict cr = cs + j * nx;
        std::uint8_t* __restrict rr = row.data() + j * nx;
        rr[0] = rr[nx - 1] = 0;
        for (std::int64_t i = 1; i + 1 < nx; ++i)
          rr[i] = (cr[i - 1] == cr[i]) & (cr[i + 1] == cr[i]);
      }
      std::fill(ps.begin(), ps.begin() + nx, 0);
      std::fill(ps.end() - nx, ps.end(), 0);
      const std::uint8_t* __restrict rw = row.data();
      std::uint8_t* __restrict pw = ps.data();
      for (std::int64_t j = 1; j + 1 < ny; ++j) {
        const std::int64_t o = j * nx;
        for (std::int64_t i = 0; i < nx; ++i) {
          const std::int64_t n = o + i;
          pw[n] = rw[n - nx] & rw[n] & rw[n + nx] & (cs[n - nx] == cs[n]) & (cs[n + nx] == cs[n]);
        }
      }
    };
    int below = 0, here = 1, above = 2;
    src.prepare(k0);
    fill(k0 - 1, below);
    fill(k0, here);
    for (std::int64_t k = k0; k < k1; ++k) {
      src.prepare(k);
      fill(k + 1, above);
      const C *cb = c[below], *ch = c[here], *ca = c[above];
      const std::uint8_t *pb = p[below].data(), *ph = p[here].data(), *pa = p[above].data();
      std::int64_t n = 0;
#if defined(__SSE2__)
      if constexpr (sizeof(C) == 1) {
        // Sixteen voxels a step: those inside a set (non-zero) and not interior (their 3x3
        // blocks in this slice and the two next to it uniform, and the voxels above and below
        // the same) are the shell, taken in order from the mask. Background comes in long runs
        // and costs one compare a step.
        const __m128i zero = _mm_setzero_si128(), one = _mm_set1_epi8(1);
        auto load = [](const void* q) { return _mm_loadu_si128(static_cast<const __m128i*>(q)); };
        for (; n + 16 <= plane_; n += 16) {
          const __m128i h = load(ch + n);
          const unsigned inside = ~unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(h, zero))) & 0xffffu;
          if (!inside) continue;
          const __m128i flat =
              _mm_and_si128(_mm_and_si128(load(pb + n), load(ph + n)), load(pa + n));
          const __m128i same =
              _mm_and_si128(_mm_cmpeq_epi8(load(cb + n), h), _mm_cmpeq_epi8(load(ca + n), h));
          const unsigned interior =
              unsigned(_mm_movemask_epi8(_mm_and_si128(same, _mm_cmpeq_epi8(flat, one))));
          for (unsigned shell = inside & ~interior; shell != 0; shell &= shell - 1) {
            const std::int64_t v = n + std::countr_zero(shell);
            emit(int(ch[v]) - 1, v % nx_, v / nx_, k);
          }
        }
      }
#endif
      for (; n < plane_; ++n) {
        const C code = ch[n];
        if (code && !(pb[n] & ph[n] & pa[n] & (cb[n] == code) & (ca[n] == code)))
          emit(int(code) - 1, n % nx_, n / nx_, k);
      }
      int t = below;
      below = here;
      here = above;
      above = t;
    }
  }

  void point(const Source& src, int s, std::int64_t i, std::int64_t j, std::int64_t k,
             std::vector<Sample>& out) const {
    auto inside = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      if (x < 0 || y < 0 || z < 0 || x >= nx_ || y >= ny_ || z >= nz_) return false;
      return cls_.in(src.slice(z)[x + nx_ * y], s);
    };
    const glm::dvec3 centre(i, j, k);
    static const int step[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                   {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    glm::dvec3 g(0);
    double f = 1.0;
    if (opt_.normals == NormalMethod::binary_gradient) {
      g = 0.5 * glm::dvec3(double(inside(i + 1, j, k)) - double(inside(i - 1, j, k)),
                           double(inside(i, j + 1, k)) - double(inside(i, j - 1, k)),
                           double(inside(i, j, k + 1)) - double(inside(i, j, k - 1)));
    } else {
      // One voxel thin along an axis (outside on both sides): the mask has no gradient across
      // it, so each side gets its own point, on the face, with the normal taken from the
      // smoothed gradient one voxel out on that side, which points back at the sheet.
      bool thin = false;
      for (int a = 0; a < 3; ++a) {
        const int* p = step[2 * a];
        if (inside(i + p[0], j + p[1], k + p[2]) || inside(i - p[0], j - p[1], k - p[2])) continue;
        thin = true;
        for (int side = 2 * a; side < 2 * a + 2; ++side) {
          const glm::dvec3 e(step[side][0], step[side][1], step[side][2]);
          glm::dvec3 gq;
          double fq;
          smoothed(src, s, i + step[side][0], j + step[side][1], k + step[side][2], fq, gq);
          const glm::dvec3 face = glm::normalize(covector_ * e);
          glm::dvec3 n = glm::length(gq) > 1e-9 ? glm::normalize(covector_ * -gq) : face;
          if (glm::dot(n, face) <= 0.0) n = face;
          push(out, s, g_.world(centre + 0.5 * e), n);
        }
      }
      if (thin) return;
      smoothed(src, s, i, j, k, f, g);
    }
    const double glen = glm::length(g);
    const bool weak = opt_.normals == NormalMethod::binary_gradient ? glen == 0 : glen < 0.02;
    if (weak) {  // no direction to be had: a point on each exposed face
      for (const auto& st : step) {
        if (inside(i + st[0], j + st[1], k + st[2])) continue;
        glm::dvec3 e(st[0], st[1], st[2]);
        push(out, s, g_.world(centre + 0.5 * e), glm::normalize(covector_ * e));
      }
      return;
    }
    glm::dvec3 n = glm::normalize(covector_ * -g);
    glm::dvec3 p = g_.world(centre);
    if (opt_.normals == NormalMethod::smoothed && opt_.subvoxel) {
      // A Newton step toward the 0.5 level of the smoothed mask, in world millimetres.
      auto newton = [&](double fv, const glm::dvec3& gv) {
        const glm::dvec3 gw = covector_ * gv;
        return (0.5 - fv) * gw / glm::dot(gw, gw);
      };
      glm::dvec3 step = newton(f, g);
      // A shell voxel touching the outside only at an edge or a corner lies up to a voxel
      // diagonal deep, where one step from the mask's flat interior falls short. When the step
      // leaves the voxel, take it again from the voxel it lands in, nearer the level.
      glm::dvec3 d = to_index_ * step;
      if (const double l = glm::length(step); l > 2 * half_diagonal_) d *= 2 * half_diagonal_ / l;
      if (std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) > 0.5) {
        const glm::dvec3 c2 = glm::round(centre + d);
        if (c2.x >= 0 && c2.y >= 0 && c2.z >= 0 && c2.x < nx_ && c2.y < ny_ && c2.z < nz_) {
          double f2;
          glm::dvec3 g2;
          smoothed(src, s, std::int64_t(c2.x), std::int64_t(c2.y), std::int64_t(c2.z), f2, g2);
          if (glm::length(g2) >= 0.02) {
            p = g_.world(c2);
            step = newton(f2, g2);
          }
        }
      }
      const double len = glm::length(step);
      if (len > half_diagonal_) step *= half_diagonal_ / len;
      p += step;
    }
    push(out, s, p, n);
  }

  std::vector<PointSet> run() const {
    const int cores = worker_count(opt_.threads, static_cast<std::size_t>(nz_));
    // Chunks of slices for the workers to take; a ring source recodes a few slices at each end.
    const std::int64_t per = std::max<std::int64_t>(8, nz_ / (4 * cores));
    std::vector<Chunk> chunks;
    for (std::int64_t k = 0; k < nz_; k += per) chunks.push_back({k, std::min(nz_, k + per), {}});
    std::atomic<std::size_t> next{0};
    std::atomic<std::int64_t> done{0};
    parallel(worker_count(opt_.threads, chunks.size()), [&](int worker) {
      for (std::size_t c; (c = next++) < chunks.size();) {
        Chunk& ch = chunks[c];
        // Room for one sample per 16 voxels without reallocating; untouched room costs nothing.
        ch.samples.reserve(static_cast<std::size_t>((ch.k1 - ch.k0) * plane_ / 16));
        detail::advise_huge_pages(ch.samples.data(), ch.samples.capacity() * sizeof(Sample));
        Source src = source_;
        scan(src, ch.k0, ch.k1, [&](int s, std::int64_t i, std::int64_t j, std::int64_t k) {
          point(src, s, i, j, k, ch.samples);
        });
        std::int64_t d = done += ch.k1 - ch.k0;
        if (worker == 0 && opt_.progress) opt_.progress(double(d) / double(nz_));
      }
    });
    if (opt_.progress) opt_.progress(1.0);

    // Gather: each chunk's count per set first, so that each set's arrays are allocated once at
    // their size and the chunks are copied into them at their offsets, on every core.
    std::vector<std::vector<std::size_t>> at(chunks.size(), std::vector<std::size_t>(sets_, 0));
    parallel_pieces(chunks.size(), opt_.threads, [&](std::size_t c, int) {
      for (const auto& x : chunks[c].samples) ++at[c][x.set];
    });
    std::vector<PointSet> result(sets_);
    const float spacing = static_cast<float>(std::max({g_.spacing.x, g_.spacing.y, g_.spacing.z}));
    // The sets' arrays are mostly too small for huge pages, and each of their pages costs a
    // fault when first touched (BENCHMARKS.md): huge_vector() populates them in one call each,
    // and the sets are taken on every core.
    parallel_pieces(static_cast<std::size_t>(sets_), opt_.threads, [&](std::size_t s, int) {
      std::size_t total = 0;
      for (auto& a : at) total += std::exchange(a[s], total);  // counts become offsets
      result[s].positions = detail::huge_vector<glm::vec3>(total);
      result[s].normals = detail::huge_vector<glm::vec3>(total);
      result[s].spacing = spacing;
      result[s].closed = true;  // a shell: voxels on the volume's border count as surface
    });
    parallel_pieces(chunks.size(), opt_.threads, [&](std::size_t c, int) {
      for (const auto& x : chunks[c].samples) {
        const std::size_t i = at[c][x.set]++;
        result[x.set].positions[i] = x.position;
        result[x.set].normals[i] = x.normal;
      }
      std::vector<Sample>().swap(chunks[c].samples);
    });
    return result;
  }

 private:
  static void push(std::vector<Sample>& out, int s, const glm::dvec3& p, const glm::dvec3& n) {
    out.push_back({s, glm::vec3(p), glm::vec3(n)});
  }

  // The mask of set s smoothed by the Gaussian, and its gradient in index space, at (i, j, k).
  void smoothed(const Source& src, int s, std::int64_t i, std::int64_t j, std::int64_t k, double& f,
                glm::dvec3& g) const {
    const Kernel &kx = kernels_[0], &ky = kernels_[1], &kz = kernels_[2];
    const std::int64_t x0 = std::max<std::int64_t>(0, i - kx.r),
                       x1 = std::min<std::int64_t>(nx_ - 1, i + kx.r);
    const std::int64_t y0 = std::max<std::int64_t>(0, j - ky.r),
                       y1 = std::min<std::int64_t>(ny_ - 1, j + ky.r);
    const std::int64_t z0 = std::max<std::int64_t>(0, k - kz.r),
                       z1 = std::min<std::int64_t>(nz_ - 1, k + kz.r);
    const int taps = 2 * kx.r + 1;
    // The pattern table needs the whole window, and the vector loads may read a little past it.
    const bool table = !kx.sums.empty() && x0 == i - kx.r && i - kx.r + Lookup::span(taps) <= nx_;
    // Over y: (smooth(smooth_x), smooth(deriv_x)) side by side, and deriv_y(smooth_x); over z:
    // (the value, its x derivative) side by side, and the y and z derivatives.
    glm::dvec2 fx(0.0);
    double gy = 0, gz = 0;
    for (std::int64_t z = z0; z <= z1; ++z) {
      glm::dvec2 a(0.0);
      double ay = 0;
      const T* plane = src.slice(z);
      for (std::int64_t y = y0; y <= y1; ++y) {
        const T* r = plane + nx_ * y;
        glm::dvec2 row(0.0);
        if (table) {
          row = kx.sums[cls_.bits(r + (i - kx.r), taps, s)];
        } else {
          const double* w = kx.w.data() + kx.r - i;
          const double* d = kx.d.data() + kx.r - i;
          for (std::int64_t x = x0; x <= x1; ++x) {  // branch-free: inside is unpredictable
            const double m = cls_.in(r[x], s);
            row += m * glm::dvec2(w[x], d[x]);
          }
        }
        a += ky.w[y - j + ky.r] * row;
        ay += ky.d[y - j + ky.r] * row.x;
      }
      const double wz = kz.w[z - k + kz.r];
      fx += wz * a;
      gy += wz * ay;
      gz += kz.d[z - k + kz.r] * a.x;
    }
    f = fx.x;
    g = glm::dvec3(fx.y, gy, gz);
  }

  Source source_;
  const Grid& g_;
  const Lookup& cls_;
  int sets_;
  const SurfaceOptions& opt_;
  std::int64_t nx_, ny_, nz_, plane_;
  glm::dmat3 covector_, to_index_;
  double half_diagonal_ = 0;
  std::vector<Kernel> kernels_;
};

// True when there is nothing to scan (an empty axis).
bool empty_grid(const Grid& grid) {
  return grid.size[0] <= 0 || grid.size[1] <= 0 || grid.size[2] <= 0;
}

void check_size(const Grid& grid, std::size_t voxels) {
  if (grid.voxels() != static_cast<std::int64_t>(voxels))
    throw Error(FileLoc(), "volume has " + std::to_string(voxels) + " voxels but its grid " +
                               std::to_string(grid.voxels()));
}

}  // namespace

std::vector<PointSet> surface_points(const std::vector<std::int32_t>& labels, const Grid& grid,
                                     const LabelSets& sets, const SurfaceOptions& options) {
  check_size(grid, labels.size());
  if (sets.empty()) return {};
  if (empty_grid(grid)) return std::vector<PointSet>(sets.sets());
  if (sets.sets() <= CodeLookup::kMaxSets) {
    // One byte per voxel (unions of labels become one code), recoded slice by slice as the
    // scan goes: a quarter of the memory traffic, no copy of the volume.
    SetLookup lookup(sets);
    const int reach = Kernel::radius(smoothing_sigma_mm(grid, options) / grid.spacing[2]) + 1;
    RecodedRing ring(labels.data(), grid, lookup, reach);
    CodeLookup code_lookup;
    return Extractor<std::uint8_t, CodeLookup, RecodedRing>(ring, grid, code_lookup, sets.sets(),
                                                            options)
        .run();
  }
  if (static_cast<int>(sets.map().size()) == sets.sets()) {
    SingleLabelLookup lookup(sets);
    const WholeVolume<std::int32_t> volume{labels.data(), grid.size[0] * grid.size[1]};
    return Extractor<std::int32_t, SingleLabelLookup, WholeVolume<std::int32_t>>(
               volume, grid, lookup, sets.sets(), options)
        .run();
  }
  SetLookup lookup(sets);
  const WholeVolume<std::int32_t> volume{labels.data(), grid.size[0] * grid.size[1]};
  return Extractor<std::int32_t, SetLookup, WholeVolume<std::int32_t>>(volume, grid, lookup,
                                                                       sets.sets(), options)
      .run();
}

PointSet surface_points(const std::vector<std::uint8_t>& mask, const Grid& grid,
                        const SurfaceOptions& options) {
  check_size(grid, mask.size());
  if (empty_grid(grid)) return {};
  MaskLookup lookup;
  const WholeVolume<std::uint8_t> volume{mask.data(), grid.size[0] * grid.size[1]};
  auto sets = Extractor<std::uint8_t, MaskLookup, WholeVolume<std::uint8_t>>(volume, grid, lookup,
                                                                             1, options)
                  .run();
  return std::move(sets[0]);
}

std::vector<std::vector<std::int64_t>> shell_voxels(const std::vector<std::int32_t>& labels,
                                                    const Grid& grid, const LabelSets& sets) {
  check_size(grid, labels.size());
  if (empty_grid(grid)) return std::vector<std::vector<std::int64_t>>(sets.sets());
  SetLookup lookup(sets);
  SurfaceOptions options;
  std::vector<std::vector<std::int64_t>> out(sets.sets());
  const std::int64_t nx = grid.size[0], ny = grid.size[1];
  auto collect = [&](int s, std::int64_t i, std::int64_t j, std::int64_t k) {
    out[s].push_back(i + nx * (j + ny * k));
  };
  // The same scan as surface_points() runs: sets recoded to bytes (sixteen voxels a compare)
  // where they fit, so that the tests against ITK check the path the extraction takes.
  if (sets.sets() <= CodeLookup::kMaxSets) {
    RecodedRing ring(labels.data(), grid, lookup, 1);
    CodeLookup code_lookup;
    Extractor<std::uint8_t, CodeLookup, RecodedRing> x(ring, grid, code_lookup, sets.sets(),
                                                       options);
    x.scan(ring, 0, grid.size[2], collect);
    return out;
  }
  WholeVolume<std::int32_t> volume{labels.data(), grid.size[0] * grid.size[1]};
  Extractor<std::int32_t, SetLookup, WholeVolume<std::int32_t>> x(volume, grid, lookup, sets.sets(),
                                                                  options);
  x.scan(volume, 0, grid.size[2], collect);
  return out;
}

}  // namespace fabrica
