// thinned(): the coarser sample the window draws while the view moves.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "fabrica/illustrate/point_set.h"
#include "sphere_points.h"

namespace fabrica::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Thinned, AtMostTheAskedPointsEachAnOriginalWithItsNormalInOrder) {
  PointSet p = fibonacci_sphere({10, -20, 30}, 50, 100000);
  p.closed = true;
  p.provenance = {"a sphere"};
  const PointSet q = thinned(p, 10000);
  EXPECT_LE(q.size(), 10000u);
  EXPECT_GE(q.size(), 7000u) << "thinned far more than asked";
  ASSERT_EQ(q.normals.size(), q.size());
  // Each kept point is one of p's, with its own normal, in p's order.
  std::size_t at = 0;
  for (std::size_t k = 0; k < q.size(); ++k) {
    while (at < p.size() && p.positions[at] != q.positions[k]) ++at;
    ASSERT_LT(at, p.size()) << "point " << k << " is not one of the originals, in order";
    EXPECT_EQ(q.normals[k], p.normals[at]);
    ++at;
  }
  EXPECT_TRUE(q.closed);
  ASSERT_EQ(q.provenance.size(), 2u);
  EXPECT_EQ(q.provenance[0], "a sphere");
  EXPECT_NE(q.provenance[1].find("thinned from 100000 to"), std::string::npos) << q.provenance[1];
  // The same points every time.
  const PointSet again = thinned(p, 10000);
  EXPECT_EQ(again.positions, q.positions);
  EXPECT_EQ(again.spacing, q.spacing);
}

TEST(Thinned, EveryOriginalPointLiesWithinTheSpacingOfAKeptOne) {
  for (const std::size_t at_most : {6000u, 2000u, 300u}) {
    const PointSet p = fibonacci_sphere({0, 0, 0}, 40, 20000);
    const PointSet q = thinned(p, at_most);
    ASSERT_LE(q.size(), at_most);
    // The disks drawn at the kept points, of radius spacing, leave no original point uncovered.
    double farthest = 0;
    for (const glm::vec3& x : p.positions) {
      double nearest = 1e30;
      for (const glm::vec3& y : q.positions)
        nearest = std::min(nearest, double(glm::distance(x, y)));
      farthest = std::max(farthest, nearest);
    }
    EXPECT_LE(farthest, q.spacing) << at_most;
    // ... and are not much larger than the kept points' own share of the area needs.
    const double share = std::sqrt(4 * kPi * 40 * 40 / double(q.size()));
    EXPECT_GT(q.spacing, p.spacing) << at_most;
    EXPECT_LT(q.spacing, 2.0 * share) << at_most;
  }
}

TEST(Thinned, LeavesOutWhatCannotBeDrawnAndNeedsNoSpacing) {
  PointSet p = fibonacci_sphere({0, 0, 0}, 40, 20000);
  p.spacing = 0;  // unknown: PLY files may say nothing
  p.normals.clear();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  p.positions[5] = {nan, 0, 0};
  p.positions[7] = {0, std::numeric_limits<float>::infinity(), 0};
  const PointSet q = thinned(p, 19000);  // nearly all: the cell must grow from next to nothing
  EXPECT_LE(q.size(), 19000u);
  EXPECT_GE(q.size(), 2000u);
  EXPECT_TRUE(q.normals.empty());
  EXPECT_GT(q.spacing, 0.0f);
  for (const glm::vec3& x : q.positions)
    ASSERT_TRUE(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z));
}

TEST(Thinned, ASetWithNoMorePointsComesBackWhole) {
  const PointSet p = fibonacci_sphere({0, 0, 0}, 10, 500);
  const PointSet q = thinned(p, 500);
  EXPECT_EQ(q.positions, p.positions);
  EXPECT_EQ(q.normals, p.normals);
  EXPECT_EQ(q.spacing, p.spacing);
  EXPECT_EQ(thinned(p, 0).size(), 1u);  // at least one point
}

}  // namespace
}  // namespace fabrica::test
