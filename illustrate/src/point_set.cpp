#include "fabrica/illustrate/point_set.h"

#include "fabrica/illustrate/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <sstream>
#include <unordered_map>

namespace fabrica {

void Bounds::add(const glm::vec3& p) {
  lo = glm::min(lo, p);
  hi = glm::max(hi, p);
}

std::ostream& operator<<(std::ostream& os, const Bounds& b) {
  if (b.empty()) return os << "[empty]";
  return os << "[" << b.lo.x << ", " << b.lo.y << ", " << b.lo.z << "] .. [" << b.hi.x << ", "
            << b.hi.y << ", " << b.hi.z << "]";
}

PointSet PointSet::clone() const {
  PointSet p;
  p.positions = positions;
  p.normals = normals;
  p.spacing = spacing;
  p.closed = closed;
  p.provenance = provenance;
  p.surface = surface;
  return p;
}

Bounds PointSet::bounds() const {
  Bounds b;
  for (const auto& p : positions) b.add(p);
  return b;
}

void PointSet::append(const PointSet& other) {
  if (other.empty()) return;
  if (empty()) {
    surface = other.surface;
  } else if (surface && other.surface) {
    auto joined = std::make_shared<SampledSurface>(*surface);
    const auto base = static_cast<std::uint32_t>(joined->mesh.vertices.size());
    const Mesh& m = other.surface->mesh;
    // The meshes' own normals where both have them; else the faces' for all.
    if (joined->mesh.normals.size() == joined->mesh.vertices.size() &&
        m.normals.size() == m.vertices.size())
      joined->mesh.normals.insert(joined->mesh.normals.end(), m.normals.begin(), m.normals.end());
    else
      joined->mesh.normals.clear();
    joined->mesh.vertices.insert(joined->mesh.vertices.end(), m.vertices.begin(), m.vertices.end());
    joined->normals.insert(joined->normals.end(), other.surface->normals.begin(),
                           other.surface->normals.end());
    for (auto t : m.triangles)
      joined->mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    surface = std::move(joined);
  } else {
    surface = nullptr;
  }
  closed = empty() ? other.closed : closed && other.closed;
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  spacing = std::max(spacing, other.spacing);
}

PointSet thinned(const PointSet& p, std::size_t at_most) {
  at_most = std::max<std::size_t>(at_most, 1);
  if (p.size() <= at_most) return p.clone();
  const bool normals = p.normals.size() == p.size();
  auto finite = [](const glm::vec3& x) {
    return std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
  };
  Bounds b;  // of the points that can be drawn at all
  for (const glm::vec3& x : p.positions)
    if (finite(x)) b.add(x);
  const glm::dvec3 lo(b.lo), extent(b.size());
  // Cells a side stay below 2^21, so that a cell's three indices pack into one key.
  const double widest = std::max({extent.x, extent.y, extent.z, 1e-9});
  const double own = std::isfinite(p.spacing) && p.spacing > 0 ? double(p.spacing) : 0.0;
  double cell = std::max(own, widest * 1e-6) * std::sqrt(double(p.size()) / double(at_most));
  struct Kept {
    std::size_t index;
    double d2;  // from the cell's centre
  };
  constexpr std::uint64_t kNoCell = ~std::uint64_t(0);
  std::unordered_map<std::uint64_t, Kept> kept;
  std::vector<std::uint64_t> key(p.size(), kNoCell);
  for (;;) {
    cell = std::max(cell, widest / double((1 << 21) - 2));
    kept.clear();
    kept.reserve(2 * at_most);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!finite(p.positions[i])) continue;
      glm::dvec3 g = glm::floor((glm::dvec3(p.positions[i]) - lo) / cell);
      g = glm::clamp(g, glm::dvec3(0), glm::dvec3((1 << 21) - 1));
      const glm::dvec3 centre = lo + (g + 0.5) * cell;
      const glm::dvec3 d = glm::dvec3(p.positions[i]) - centre;
      const double d2 = glm::dot(d, d);
      key[i] = std::uint64_t(g.x) | std::uint64_t(g.y) << 21 | std::uint64_t(g.z) << 42;
      const auto [it, fresh] = kept.try_emplace(key[i], Kept{i, d2});
      if (!fresh && d2 < it->second.d2) it->second = {i, d2};
    }
    if (kept.size() <= at_most) break;
    // Coarser by the excess: the count goes as the surface's area over the cell's. Where nearly
    // every point had a cell of its own, the spacing said little: twice as coarse.
    cell *= kept.size() > 0.9 * double(p.size())
                ? 2.0
                : std::sqrt(double(kept.size()) / double(at_most)) * 1.02;
  }
  std::vector<std::size_t> order;
  order.reserve(kept.size());
  for (const auto& [k, v] : kept) order.push_back(v.index);
  std::sort(order.begin(), order.end());
  PointSet out;
  out.positions.reserve(order.size());
  out.normals.reserve(normals ? order.size() : 0);
  for (const std::size_t i : order) {
    out.positions.push_back(p.positions[i]);
    if (normals) out.normals.push_back(p.normals[i]);
  }
  double reach2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (key[i] == kNoCell) continue;
    const glm::dvec3 d =
        glm::dvec3(p.positions[i]) - glm::dvec3(p.positions[kept.at(key[i]).index]);
    reach2 = std::max(reach2, glm::dot(d, d));
  }
  out.spacing = static_cast<float>(std::max({own, cell, std::sqrt(reach2)}));
  out.closed = p.closed;
  out.surface = p.surface;
  out.provenance = p.provenance;
  std::ostringstream line;
  line << "thinned from " << p.size() << " to " << out.size() << " points, one a " << cell
       << " mm cell";
  out.provenance.push_back(line.str());
  return out;
}

std::ostream& operator<<(std::ostream& os, const PointSet& p) {
  return os << "PointSet{" << p.size() << " points, spacing " << p.spacing << " mm, "
            << (p.closed ? "closed, " : "") << "bounds " << p.bounds() << "}";
}

}  // namespace fabrica
