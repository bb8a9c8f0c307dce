#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>

#include "fabrica/illustrate/camera.h"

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
