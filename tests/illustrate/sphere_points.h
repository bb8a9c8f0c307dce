#pragma once
// Analytic point sets for the illustrate tests: spheres sampled by the Fibonacci lattice,
// nearly uniform, with exact outward normals.

#include <cmath>
#include <glm/geometric.hpp>

#include "fabrica/illustrate/point_set.h"

namespace fabrica::test {

inline PointSet fibonacci_sphere(glm::dvec3 centre, double radius, int n) {
  PointSet p;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / n, r = std::sqrt(1.0 - z * z), a = golden * k;
    const glm::dvec3 u(r * std::cos(a), r * std::sin(a), z);
    p.positions.emplace_back(centre + radius * u);
    p.normals.emplace_back(u);
  }
  p.spacing = static_cast<float>(std::sqrt(4.0 * 3.14159265358979323846 * radius * radius / n));
  return p;
}

}  // namespace fabrica::test
