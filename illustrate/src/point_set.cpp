#include "fabrica/illustrate/point_set.h"

#include <algorithm>
#include <glm/common.hpp>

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
  return p;
}

Bounds PointSet::bounds() const {
  Bounds b;
  for (const auto& p : positions) b.add(p);
  return b;
}

void PointSet::append(const PointSet& other) {
  if (other.empty()) return;
  closed = empty() ? other.closed : closed && other.closed;
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  spacing = std::max(spacing, other.spacing);
}

std::ostream& operator<<(std::ostream& os, const PointSet& p) {
  return os << "PointSet{" << p.size() << " points, spacing " << p.spacing << " mm, "
            << (p.closed ? "closed, " : "") << "bounds " << p.bounds() << "}";
}

}  // namespace fabrica
