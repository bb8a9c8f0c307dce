#include "fabrica/extract/subsample.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "fabrica/illustrate/errors.h"

namespace fabrica {

PointSet subsample(const PointSet& points, double cell_mm) {
  if (!(cell_mm > 0) || !std::isfinite(cell_mm))
    throw Error(FileLoc(), "subsampling spacing must be positive");
  struct Pick {
    std::size_t index;
    double d2;
    std::size_t order;
  };
  struct Cell {
    std::int64_t x, y, z;
    bool operator==(const Cell&) const = default;
  };
  struct CellHash {
    std::size_t operator()(const Cell& c) const {
      std::uint64_t h = static_cast<std::uint64_t>(c.x) * 0x9E3779B97F4A7C15ull;
      h ^= static_cast<std::uint64_t>(c.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
      h ^= static_cast<std::uint64_t>(c.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  // Cell indices must fit an int64 for every point: a spacing absurdly small for the extent is an
  // error.
  const Bounds b = points.bounds();
  const double reach = std::max({std::abs(b.lo.x), std::abs(b.lo.y), std::abs(b.lo.z),
                                 std::abs(b.hi.x), std::abs(b.hi.y), std::abs(b.hi.z)});
  if (!points.empty() && reach / cell_mm > 1e15)
    throw Error(FileLoc(), "subsampling spacing " + std::to_string(cell_mm) +
                               " mm is too small for points " + std::to_string(reach) +
                               " mm from the origin");
  std::unordered_map<Cell, Pick, CellHash> cells;
  cells.reserve(points.size() / 4 + 16);
  for (std::size_t n = 0; n < points.size(); ++n) {
    const glm::dvec3 p(points.positions[n]);
    const glm::dvec3 q = p / cell_mm;
    const glm::dvec3 cell(std::floor(q.x), std::floor(q.y), std::floor(q.z));
    const glm::dvec3 off = q - cell - glm::dvec3(0.5);
    const double d2 = off.x * off.x + off.y * off.y + off.z * off.z;
    const Cell k{static_cast<std::int64_t>(cell.x), static_cast<std::int64_t>(cell.y),
                 static_cast<std::int64_t>(cell.z)};
    auto [it, fresh] = cells.try_emplace(k, Pick{n, d2, cells.size()});
    if (!fresh && d2 < it->second.d2) {
      it->second.index = n;
      it->second.d2 = d2;
    }
  }
  std::vector<const Pick*> picks(cells.size());
  for (const auto& [k, pick] : cells) picks[pick.order] = &pick;
  PointSet out;
  out.positions.reserve(picks.size());
  out.normals.reserve(picks.size());
  for (const Pick* p : picks) {
    out.positions.push_back(points.positions[p->index]);
    if (!points.normals.empty()) out.normals.push_back(points.normals[p->index]);
  }
  out.spacing = std::max(points.spacing, static_cast<float>(cell_mm));
  out.provenance = points.provenance;
  out.closed = points.closed && !points.normals.empty();
  return out;
}

}  // namespace fabrica
