#include "fabrica/illustrate/composition.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include "fabrica/illustrate/parallel.h"

namespace fabrica {

std::vector<std::size_t> composition_order(const std::vector<double>& opacity,
                                           const std::vector<Bounds>& bounds) {
  const std::size_t n = opacity.size();
  Nesting nested(n, std::vector<bool>(n, false));
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const Bounds& x = bounds[a];
      const Bounds& y = bounds[b];
      nested[a][b] = a != b && !x.empty() && !y.empty() &&
                     glm::all(glm::greaterThanEqual(x.lo, y.lo)) &&
                     glm::all(glm::lessThanEqual(x.hi, y.hi));
    }
  return composition_order(opacity, nested);
}

std::vector<std::size_t> composition_order(const std::vector<double>& opacity,
                                           const Nesting& nested) {
  const std::size_t n = opacity.size();
  auto inside = [&](std::size_t a, std::size_t b) {
    return a < nested.size() && b < nested[a].size() && nested[a][b];
  };
  std::vector<std::size_t> opaque, translucent;
  for (std::size_t i = 0; i < n; ++i) (opacity[i] < 1 ? translucent : opaque).push_back(i);
  // How deep each translucent object is nested among the translucent ones.
  std::vector<int> depth(n, 0);
  for (std::size_t i : translucent)
    for (std::size_t j : translucent) depth[i] += inside(i, j);
  std::stable_sort(translucent.begin(), translucent.end(), [&](std::size_t a, std::size_t b) {
    if (depth[a] != depth[b]) return depth[a] > depth[b];
    return opacity[a] > opacity[b];
  });
  opaque.insert(opaque.end(), translucent.begin(), translucent.end());
  return opaque;
}

namespace {

// The outer's points in cubic cells, for the nearest-point search of encloses(): every point, so
// that the nearest is never taken from the far wall of a thin cavity (a brain mask's sulci and
// ventricles, a few mm across, beside the deep structures).
class NearestPoint {
 public:
  explicit NearestPoint(const PointSet& p) : points_(p) {
    if (p.empty()) return;
    bounds_ = p.bounds();
    const glm::dvec3 e = glm::dvec3(bounds_.size()) + 1e-6;
    // About four points a cell on a surface, and at most 2^22 cells (coarser where the points
    // are flat or have no spacing).
    cell_ = std::max({p.spacing > 0 ? 2.0 * p.spacing : 0.0, std::cbrt(e.x * e.y * e.z / (1 << 22)),
                      std::max({e.x, e.y, e.z}) / (1 << 20), 1e-6});
    if (!std::isfinite(cell_) || !std::isfinite(e.x + e.y + e.z)) {
      cell_ = std::numeric_limits<double>::infinity();  // one cell: every point searched
    } else {
      for (;; cell_ *= 2) {
        for (int a = 0; a < 3; ++a) n_[a] = static_cast<std::int64_t>(e[a] / cell_) + 1;
        if (double(n_[0]) * double(n_[1]) * double(n_[2]) <= double(1 << 22)) break;
      }
    }
    start_.assign(static_cast<std::size_t>(n_[0] * n_[1] * n_[2]) + 1, 0);
    std::vector<std::uint32_t> cell(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      cell[k] = static_cast<std::uint32_t>(index(cell_of(p.positions[k])));
      ++start_[cell[k] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(p.size());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t k = 0; k < p.size(); ++k)
      order_[fill[cell[k]]++] = static_cast<std::uint32_t>(k);
  }
  // The index of the point nearest q.
  std::size_t nearest(const glm::vec3& q) const {
    const std::array<std::int64_t, 3> c = cell_of(q);
    float best = std::numeric_limits<float>::infinity();
    std::size_t near = 0;
    auto visit = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      if (x < 0 || y < 0 || z < 0 || x >= n_[0] || y >= n_[1] || z >= n_[2]) return;
      const std::size_t i = index({x, y, z});
      for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k) {
        const glm::vec3 d = q - points_.positions[order_[k]];
        const float d2 = glm::dot(d, d);
        if (d2 < best) best = d2, near = order_[k];
      }
    };
    const std::int64_t widest = std::max({n_[0], n_[1], n_[2]});
    for (std::int64_t r = 0; r <= widest; ++r) {
      // The shell of cells at Chebyshev distance r; none in it is nearer than (r - 1) cells.
      if (std::isfinite(best) && double(r - 1) * cell_ > std::sqrt(double(best))) break;
      for (std::int64_t dz = -r; dz <= r; ++dz)
        for (std::int64_t dy = -r; dy <= r; ++dy) {
          if (std::abs(dz) == r || std::abs(dy) == r) {
            for (std::int64_t dx = -r; dx <= r; ++dx) visit(c[0] + dx, c[1] + dy, c[2] + dz);
          } else {
            visit(c[0] - r, c[1] + dy, c[2] + dz);
            if (r > 0) visit(c[0] + r, c[1] + dy, c[2] + dz);
          }
        }
    }
    return near;
  }

 private:
  std::array<std::int64_t, 3> cell_of(const glm::vec3& q) const {
    std::array<std::int64_t, 3> c;
    for (int a = 0; a < 3; ++a) {  // clamped before the cast: a point far off, or not finite
      const double f = std::floor((q[a] - bounds_.lo[a]) / cell_);
      c[a] = f >= 0 ? static_cast<std::int64_t>(std::min(f, double(n_[a] - 1))) : 0;
    }
    return c;
  }
  std::size_t index(const std::array<std::int64_t, 3>& c) const {
    return static_cast<std::size_t>(c[0] + n_[0] * (c[1] + n_[1] * c[2]));
  }
  const PointSet& points_;
  Bounds bounds_;
  double cell_ = 1;
  std::array<std::int64_t, 3> n_{1, 1, 1};
  std::vector<std::uint32_t> start_, order_;
};

bool encloses_with(const PointSet& outer, const Bounds& o, const NearestPoint& search,
                   const PointSet& inner, const Bounds& i) {
  if (outer.empty() || inner.empty() || &outer == &inner) return false;
  if (outer.normals.size() != outer.size()) return false;
  const float grow = outer.spacing;
  if (!glm::all(glm::greaterThanEqual(i.lo, o.lo - grow)) ||
      !glm::all(glm::lessThanEqual(i.hi, o.hi + grow)))
    return false;
  const std::size_t inner_step = std::max<std::size_t>(1, inner.size() / 256);
  const std::size_t samples = (inner.size() + inner_step - 1) / inner_step;
  // Three in four: atlas structures from another template poke out of a brain mask here and
  // there (scenes/container.toml: 86 to 97% of the deep structures' points lie inside ch2bet's);
  // a ball in a torus's hole has none behind the torus. The samples stop once the answer is
  // known: as many behind as it takes, or more not behind than it allows.
  const double needed = 0.75 * double(samples);
  std::size_t tried = 0, behind = 0;
  for (std::size_t k = 0; k < inner.size(); k += inner_step) {
    const glm::vec3 p = inner.positions[k];
    const std::size_t near = search.nearest(p);
    ++tried;
    behind += glm::dot(p - outer.positions[near], outer.normals[near]) < 0;
    if (double(behind) >= needed) return true;
    if (double(behind + samples - tried) < needed) return false;
  }
  return false;
}

}  // namespace

bool encloses(const PointSet& outer, const PointSet& inner) {
  if (outer.empty() || inner.empty() || &outer == &inner) return false;
  return encloses_with(outer, outer.bounds(), NearestPoint(outer), inner, inner.bounds());
}

Nesting nesting(const std::vector<PointSet>& points) {
  const std::size_t n = points.size();
  Nesting nested(n, std::vector<bool>(n, false));
  std::vector<Bounds> bounds(n);
  for (std::size_t a = 0; a < n; ++a) bounds[a] = points[a].bounds();
  // Each outer's search, then the pairs, both spread over the cores (a row of bytes an inner:
  // vector<bool>'s bits are not a thread's own).
  std::vector<std::unique_ptr<NearestPoint>> search(n);
  detail::parallel_pieces(
      n, 0, [&](std::size_t b, int) { search[b] = std::make_unique<NearestPoint>(points[b]); });
  std::vector<std::vector<std::uint8_t>> rows(n, std::vector<std::uint8_t>(n, 0));
  detail::parallel_pieces(n, 0, [&](std::size_t a, int) {
    for (std::size_t b = 0; b < n; ++b)
      rows[a][b] = a != b && encloses_with(points[b], bounds[b], *search[b], points[a], bounds[a]);
  });
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) nested[a][b] = rows[a][b] != 0;
  return nested;
}

}  // namespace fabrica
