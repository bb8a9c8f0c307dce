#include "fabrica/extract/subsample.h"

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
  std::unordered_map<std::uint64_t, Pick> cells;
  cells.reserve(points.size() / 4 + 16);
  auto key = [](std::int64_t a, std::int64_t b, std::int64_t c) {
    const std::uint64_t m = (1u << 21) - 1;
    return (static_cast<std::uint64_t>(a) & m) | ((static_cast<std::uint64_t>(b) & m) << 21) |
           ((static_cast<std::uint64_t>(c) & m) << 42);
  };
  for (std::size_t n = 0; n < points.size(); ++n) {
    const glm::dvec3 p(points.positions[n]);
    const glm::dvec3 q = p / cell_mm;
    const glm::dvec3 cell(std::floor(q.x), std::floor(q.y), std::floor(q.z));
    const glm::dvec3 off = q - cell - glm::dvec3(0.5);
    const double d2 = off.x * off.x + off.y * off.y + off.z * off.z;
    auto k = key(static_cast<std::int64_t>(cell.x), static_cast<std::int64_t>(cell.y),
                 static_cast<std::int64_t>(cell.z));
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
  return out;
}

}  // namespace fabrica
