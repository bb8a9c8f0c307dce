#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "fabrica/illustrate/camera.h"
#include "sphere_points.h"

namespace fabrica {
namespace {

// Normalised image coordinates of a world point: inside the image when both are in [-1, 1].
glm::dvec2 ndc(const Camera& c, double aspect, const glm::dvec3& p) {
  const glm::dvec3 d = p - c.eye;
  const double depth = glm::dot(d, c.forward());
  double x = glm::dot(d, c.right()), y = glm::dot(d, c.image_up());
  if (c.projection == Projection::perspective) {
    const double t = std::tan(0.5 * c.fov_deg * 3.14159265358979323846 / 180.0);
    return {x / (depth * t * aspect), y / (depth * t)};
  }
  return {x / (0.5 * c.height_mm * aspect), y / (0.5 * c.height_mm)};
}

// The share of the image's width and height the points' projection covers, and how far off
// centre it is (the projection's midpoint in normalised coordinates).
struct Coverage {
  glm::dvec2 share, centre;
};
Coverage coverage(const Camera& c, double aspect, const std::vector<PointSet>& objects) {
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (const auto& o : objects)
    for (const auto& p : o.positions) {
      const glm::dvec2 q = ndc(c, aspect, glm::dvec3(p));
      lo = glm::min(lo, q), hi = glm::max(hi, q);
    }
  return {(hi - lo) / 2.0, (hi + lo) / 2.0};
}

TEST(Camera, NamedViewsFitTheProjectedPoints) {
  // An elongated, off-centre pair of objects: an ellipsoid and a sphere beside it.
  std::vector<PointSet> objects;
  objects.push_back(test::fibonacci_sphere({20, -30, 10}, 25, 4000));
  for (auto& p : objects[0].positions) p.x = 20 + 2.5f * (p.x - 20);
  objects.push_back(test::fibonacci_sphere({-60, 10, 40}, 12, 2000));
  objects.emplace_back();  // an empty object is passed over
  for (const auto projection : {Projection::perspective, Projection::orthographic})
    for (const double aspect : {4.0 / 3.0, 1.0, 0.7})
      for (const auto view :
           {AnatomicalView::anterior, AnatomicalView::posterior, AnatomicalView::left,
            AnatomicalView::right, AnatomicalView::superior, AnatomicalView::inferior}) {
        const Camera c = frame(view, objects, aspect, projection, 30.0);
        const Coverage cov = coverage(c, aspect, objects);
        SCOPED_TRACE(to_string(view) + " aspect " + std::to_string(aspect) +
                     (projection == Projection::perspective ? " perspective" : " orthographic"));
        // The limiting dimension filled to 85-92%, the other no more; centred on both axes.
        EXPECT_GE(std::max(cov.share.x, cov.share.y), 0.85);
        EXPECT_LE(std::max(cov.share.x, cov.share.y), 0.92);
        EXPECT_NEAR(cov.centre.x, 0.0, 0.01);
        EXPECT_NEAR(cov.centre.y, 0.0, 0.01);
        // The view's side and up are frame()'s.
        Bounds b;
        for (const auto& o : objects)
          for (const auto& p : o.positions) b.add(p);
        const Camera by_box = frame(view, b, aspect, projection, 30.0);
        EXPECT_NEAR(glm::dot(c.forward(), by_box.forward()), 1.0, 1e-9);
        EXPECT_NEAR(glm::dot(c.image_up(), by_box.image_up()), 1.0, 1e-9);
      }
}

TEST(Camera, NamedViewsStandOnTheNamedSideOfTheSubject) {
  Bounds b;
  b.add({-70, -100, -50});
  b.add({70, 80, 90});
  const struct {
    const char* name;
    glm::dvec3 side, up;
  } views[] = {{"anterior", {0, 1, 0}, {0, 0, 1}}, {"posterior", {0, -1, 0}, {0, 0, 1}},
               {"left", {-1, 0, 0}, {0, 0, 1}},    {"right", {1, 0, 0}, {0, 0, 1}},
               {"superior", {0, 0, 1}, {0, 1, 0}}, {"inferior", {0, 0, -1}, {0, 1, 0}}};
  for (const auto& v : views) {
    auto view = parse_view(v.name);
    ASSERT_TRUE(view) << v.name;
    EXPECT_EQ(to_string(*view), v.name);
    Camera c = frame(*view, b, 4.0 / 3.0);
    EXPECT_LT(glm::length(glm::normalize(c.eye - c.target) - v.side), 1e-12) << v.name;
    EXPECT_LT(glm::length(c.image_up() - v.up), 1e-12) << v.name;
  }
  EXPECT_FALSE(parse_view("lateral"));
}

TEST(Camera, FramingFitsTheWholeBoxForEitherProjectionAndAnyAspect) {
  Bounds b;
  b.add({-70, -100, -50});
  b.add({70, 80, 90});
  for (Projection proj : {Projection::perspective, Projection::orthographic})
    for (double aspect : {0.5, 1.0, 4.0 / 3.0, 2.5})
      for (auto view : {AnatomicalView::left, AnatomicalView::superior, AnatomicalView::anterior}) {
        Camera c = frame(view, b, aspect, proj, 30.0, 1.0);
        double extent = 0;
        for (int corner = 0; corner < 8; ++corner) {
          glm::dvec3 p(corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y,
                       corner & 4 ? b.hi.z : b.lo.z);
          glm::dvec2 q = ndc(c, aspect, p);
          EXPECT_LE(std::abs(q.x), 1.0 + 1e-9) << c;
          EXPECT_LE(std::abs(q.y), 1.0 + 1e-9) << c;
          extent = std::max({extent, std::abs(q.x), std::abs(q.y)});
        }
        EXPECT_GT(extent, 0.5) << "framed far too loosely: " << c;
      }
}

TEST(Camera, TheDefaultLightIsUpperLeftBehindTheViewer) {
  Bounds b;
  b.add({-1, -1, -1});
  b.add({1, 1, 1});
  Camera c = frame(AnatomicalView::left, b, 1.0);
  glm::dvec3 l = default_light(c);
  EXPECT_NEAR(glm::length(l), 1.0, 1e-12);
  EXPECT_LT(glm::dot(l, c.right()), 0);     // left
  EXPECT_GT(glm::dot(l, c.image_up()), 0);  // up
  EXPECT_LT(glm::dot(l, c.forward()), 0);   // behind the viewer: toward the eye's side
}

TEST(Camera, ViewDirectionIsUnitFromTheEyeOrTheViewAxis) {
  Camera c;
  c.eye = {0, -50, 0};
  c.target = {0, 0, 0};
  glm::dvec3 v = c.view_direction({30, 0, 40});
  EXPECT_NEAR(glm::length(v), 1.0, 1e-12);
  EXPECT_LT(glm::length(v - glm::normalize(glm::dvec3(30, 50, 40))), 1e-12);
  c.projection = Projection::orthographic;
  EXPECT_LT(glm::length(c.view_direction({30, 0, 40}) - glm::dvec3(0, 1, 0)), 1e-12);
}

}  // namespace
}  // namespace fabrica
