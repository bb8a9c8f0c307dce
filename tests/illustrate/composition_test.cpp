// The drawing order and which object lies inside which (composition.h).
#include "fabrica/illustrate/composition.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/vector_relational.hpp>

#include "sphere_points.h"

namespace fabrica {
namespace {

PointSet torus_points(double big, double small, int nu, int nv) {
  PointSet p;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      const glm::dvec3 n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
      p.positions.emplace_back(glm::dvec3(big * std::cos(u), big * std::sin(u), 0) + small * n);
      p.normals.emplace_back(n);
    }
  p.spacing = static_cast<float>(2 * M_PI * small / nv);
  return p;
}

// Nesting from the geometry, the 2006 paper's future work: a ball inside a shell is enclosed by
// it; a ball in a torus's hole lies within the torus's bounds (so bounds alone would nest it)
// but outside its surface.
TEST(Nesting, FoundFromTheSurfaceNotTheBounds) {
  std::vector<PointSet> nested_balls, ring;
  nested_balls.push_back(test::fibonacci_sphere({0, 0, 0}, 50, 4000));
  nested_balls.push_back(test::fibonacci_sphere({5, -3, 2}, 20, 1000));
  ring.push_back(torus_points(40, 12, 180, 40));
  ring.push_back(test::fibonacci_sphere({0, 0, 0}, 8, 500));
  const PointSet &shell = nested_balls[0], &core = nested_balls[1];
  const PointSet &torus = ring[0], &in_hole = ring[1];
  EXPECT_TRUE(encloses(shell, core));
  EXPECT_FALSE(encloses(core, shell));
  EXPECT_FALSE(encloses(torus, in_hole));
  EXPECT_FALSE(encloses(in_hole, torus));
  const Bounds t = torus.bounds(), h = in_hole.bounds();
  ASSERT_TRUE(glm::all(glm::greaterThanEqual(h.lo, t.lo)) &&
              glm::all(glm::lessThanEqual(h.hi, t.hi)))
      << "the test needs the ball within the torus's bounds";
  // The order: both translucent, the bounds would put the ball first (nested); the geometry
  // says neither is nested, so the more opaque goes first.
  const std::vector<double> opacity = {0.6, 0.3};  // torus, ball
  EXPECT_EQ(composition_order(opacity, std::vector<Bounds>{t, h}),
            (std::vector<std::size_t>{1, 0}));
  EXPECT_EQ(composition_order(opacity, nesting(ring)), (std::vector<std::size_t>{0, 1}));
  const Nesting n = nesting(nested_balls);
  EXPECT_TRUE(n[1][0]);
  EXPECT_FALSE(n[0][1]);
}

}  // namespace
}  // namespace fabrica
