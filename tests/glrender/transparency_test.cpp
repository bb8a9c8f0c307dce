// Transparency right by construction (2006 paper, Sec. 2.3 and Fig. 3): each translucent object
// shows its nearest surface once, its own hidden lines never shine through it, and objects drawn
// in composition_order() show a core through the shells that nest it, tinted by them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "../illustrate/cameras.h"
#include "../illustrate/meshes.h"
#include "../illustrate/sphere_points.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/composition.h"
#include "fabrica/illustrate/polygons.h"

namespace fabrica::gl {
namespace {

constexpr int kSize = 400;  // 8 pixels per millimetre

Camera along_y() { return test::along_y(50, 300); }

DiskParams plain(glm::vec4 colour) {
  DiskParams p;
  p.object_colour = colour;
  p.halftone = false;
  return p;
}

struct Shells {
  std::vector<PointSet> points;
  std::vector<DiskParams> params;
  std::vector<double> opacity;
};

// Listed outermost first: a green shell (r = 20 mm, alpha 0.4) round a blue one (r = 14, alpha
// 0.5) round an opaque red core (r = 8).
Shells shells() {
  Shells s;
  const double radius[] = {20, 14, 8};
  const glm::vec4 colour[] = {
      {0.1f, 0.7f, 0.1f, 0.4f}, {0.1f, 0.1f, 0.8f, 0.5f}, {0.8f, 0.1f, 0.1f, 1}};
  for (int k = 0; k < 3; ++k) {
    s.points.push_back(
        test::fibonacci_sphere({0, 0, 0}, radius[k], int(400 * radius[k] * radius[k])));
    s.params.push_back(plain(colour[k]));
    s.opacity.push_back(colour[k].a);
  }
  return s;
}

Image draw(const Shells& s, const std::vector<std::size_t>& order, const std::string& name) {
  const Camera c = along_y();
  std::vector<ViewDisks> layers;
  for (std::size_t k : order)
    layers.push_back(classify(s.points[k], c, {kSize, kSize}, s.params[k], static_cast<int>(k)));
  Image im = render_image(layers, c, {1, 1, 1, 1}, kSize, kSize);
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    write_png(im, std::filesystem::path(keep) / (name + ".png"));
  return im;
}

// The core's colour under the blue shell, then the green one: "over", on 8-bit values as the
// framebuffer blends them.
glm::vec3 expected_centre() {
  glm::vec3 c(0.8f, 0.1f, 0.1f);
  c = 0.5f * glm::vec3(0.1f, 0.1f, 0.8f) + 0.5f * c;
  c = 0.4f * glm::vec3(0.1f, 0.7f, 0.1f) + 0.6f * c;
  return c;
}

// Round the middle, the core under both shells, as expected_centre() composites it.
void expect_core_tinted(const Image& im) {
  const glm::vec3 want = expected_centre();
  for (int dy = -4; dy <= 4; dy += 2)
    for (int dx = -4; dx <= 4; dx += 2) {
      const std::uint8_t* p = im.pixel(kSize / 2 + dx, kSize / 2 + dy);
      for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR(p[ch] / 255.0, want[ch], 3 / 255.0)
            << "channel " << ch << " at " << dx << ", " << dy;
    }
}

// Fig. 3a: in the middle only the green shell over the white background is left.
void expect_core_lost(const Image& im) {
  const std::uint8_t* p = im.pixel(kSize / 2, kSize / 2);
  EXPECT_GT(std::abs(p[0] / 255.0 - expected_centre().r), 0.1) << "the order made no difference";
  const glm::vec3 green_over_white = 0.4f * glm::vec3(0.1f, 0.7f, 0.1f) + 0.6f * glm::vec3(1);
  EXPECT_NEAR(p[0] / 255.0, green_over_white.r, 3 / 255.0);
}

TEST(Transparency, TheCoreShowsThroughItsShellsTintedByThem) {
  const Shells s = shells();
  std::vector<Bounds> bounds;
  for (const auto& p : s.points) bounds.push_back(p.bounds());
  // Listed outermost first, the order puts the core first and the shells in to out.
  const std::vector<std::size_t> order = composition_order(s.opacity, bounds);
  ASSERT_EQ(order, (std::vector<std::size_t>{2, 1, 0}));
  const Image im = draw(s, order, "shells_in_order");
  expect_core_tinted(im);
}

// Fig. 3a: drawn out to in, the depth of the outer shell hides everything inside it.
TEST(Transparency, TheWrongOrderLosesTheCore) {
  const Shells s = shells();
  expect_core_lost(draw(s, {0, 1, 2}, "shells_out_to_in"));
}

// The same shells as polygon objects (the container role's style): icospheres of 5120 faces.
Image draw_polygons(const Shells& s, const std::vector<std::size_t>& order,
                    const std::string& name) {
  const Camera c = along_y();
  const double radius[] = {20, 14, 8};
  std::vector<ViewDisks> layers;
  for (std::size_t k : order)
    layers.push_back(classify(test::icosphere(4, radius[k]), c, {kSize, kSize}, s.params[k],
                              static_cast<int>(k)));
  Image im = render_image(layers, c, {1, 1, 1, 1}, kSize, kSize);
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    write_png(im, std::filesystem::path(keep) / (name + ".png"));
  return im;
}

TEST(Transparency, PolygonShellsShowTheCoreTintedInTheComputedOrderAndLoseItInTheWrongOne) {
  const Shells s = shells();
  std::vector<Bounds> bounds;
  for (const double r : {20.0, 14.0, 8.0})
    bounds.push_back(mesh_points(test::icosphere(4, r)).bounds());
  const std::vector<std::size_t> order = composition_order(s.opacity, bounds);
  ASSERT_EQ(order, (std::vector<std::size_t>{2, 1, 0}));
  const Image im = draw_polygons(s, order, "polygon_shells_in_order");
  expect_core_tinted(im);
  // Fig. 3a: out to in, the outer shell's depth hides the rest.
  expect_core_lost(draw_polygons(s, {0, 1, 2}, "polygon_shells_out_to_in"));
}

// The hollow shells below, seen along y: blended once (the near surface over white, not the far
// one as well), no ink on the inner sphere's outline (r = 12 mm) behind the near side, the outer
// outline (r = 20 mm) drawn.
void expect_blended_once_without_the_inner_outline(const Image& im) {
  const glm::vec3 once = 0.4f * glm::vec3(0.3f, 0.5f, 0.9f) + 0.6f * glm::vec3(1);
  std::size_t inner_ink = 0, outer_ink = 0, tinted = 0, near_inner = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double r = std::hypot(x + 0.5 - kSize / 2.0, y + 0.5 - kSize / 2.0) / 8.0;
      const std::uint8_t* p = im.pixel(x, y);
      const bool ink = p[0] < 60 && p[2] < 60;
      if (std::abs(r - 12) < 1.0) {
        ++near_inner;
        inner_ink += ink;
        tinted += std::abs(p[0] / 255.0 - once.r) < 3 / 255.0 &&
                  std::abs(p[1] / 255.0 - once.g) < 3 / 255.0 &&
                  std::abs(p[2] / 255.0 - once.b) < 3 / 255.0;
      }
      if (ink && std::abs(r - 20) < 1.0) ++outer_ink;
    }
  EXPECT_EQ(inner_ink, 0u) << "the inner outline shines through the shell";
  EXPECT_GE(tinted, near_inner * 95 / 100) << "the shell is not one blend of its near surface";
  EXPECT_GT(outer_ink, 500u);
}

// A flat translucent patch of overlapping disks in one plane facing the eye, as on the terraces of
// a surface extracted from voxels: their depths tie exactly, and each sample must still blend
// one of them only (a translucent sphere from a label volume showed a darker ring where its
// middle terrace blended two or three).
TEST(Transparency, CoplanarOverlappingDisksBlendOnce) {
  ViewDisks l;
  const glm::vec4 colour(0.3f, 0.5f, 0.9f, 0.4f);
  for (int i = -10; i <= 10; ++i)
    for (int k = -10; k <= 10; ++k) {
      Disk d;
      d.centre = glm::vec3(i, 0, k);
      d.normal = {0, -1, 0};
      d.radius = 1.2f;  // neighbours overlap, as occluder disks do
      d.colour = colour;
      l.occluders.push_back(d);
    }
  const Camera c = along_y();
  Image im = render_image({l}, c, {1, 1, 1, 1}, kSize, kSize);
  const glm::vec3 once = colour.a * glm::vec3(colour) + (1 - colour.a) * glm::vec3(1);
  std::size_t inside = 0, blended_once = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double wx = (x + 0.5 - kSize / 2.0) / 8.0, wz = (kSize / 2.0 - y - 0.5) / 8.0;
      if (std::abs(wx) > 9 || std::abs(wz) > 9) continue;
      const std::uint8_t* p = im.pixel(x, y);
      ++inside;
      blended_once += std::abs(p[0] / 255.0 - once.r) < 3 / 255.0 &&
                      std::abs(p[1] / 255.0 - once.g) < 3 / 255.0 &&
                      std::abs(p[2] / 255.0 - once.b) < 3 / 255.0;
    }
  ASSERT_GT(inside, 20000u);
  EXPECT_EQ(blended_once, inside);
}

// A hollow translucent shell (outer surface facing out, inner facing in, one object): the inner
// surface's contour is a silhouette hidden behind the shell's own near side; not one pixel of it
// may be ink, while the outer contour is drawn.
TEST(Transparency, ATranslucentShellHidesItsOwnHiddenLines) {
  PointSet shell = test::fibonacci_sphere({0, 0, 0}, 20, 160000);
  const PointSet inner = test::fibonacci_sphere({0, 0, 0}, 12, 57600);
  for (std::size_t k = 0; k < inner.size(); ++k) {
    shell.positions.push_back(inner.positions[k]);
    shell.normals.push_back(-inner.normals[k]);
  }
  const Camera c = along_y();
  const ViewDisks l = classify(shell, c, {kSize, kSize}, plain({0.3f, 0.5f, 0.9f, 0.4f}));
  Image im = render_image({l}, c, {1, 1, 1, 1}, kSize, kSize);
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    write_png(im, std::filesystem::path(keep) / "hollow_shell.png");
  expect_blended_once_without_the_inner_outline(im);
}

// The same hollow shell as one polygon object (an icosphere round an inverted one): the inner
// sphere's outline is a silhouette of front and back faces, behind the shell's near side.
TEST(Transparency, ATranslucentPolygonShellHidesItsOwnHiddenLines) {
  Mesh inner = test::icosphere(4, 12);
  for (auto& t : inner.triangles) std::swap(t[1], t[2]);  // facing in
  const Mesh shell = test::merged(test::icosphere(4, 20), inner);
  const Camera c = along_y();
  const ViewDisks l = classify(shell, c, {kSize, kSize}, plain({0.3f, 0.5f, 0.9f, 0.4f}));
  ASSERT_GT(l.polygons.silhouette_edges, 0u);
  Image im = render_image({l}, c, {1, 1, 1, 1}, kSize, kSize);
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    write_png(im, std::filesystem::path(keep) / "hollow_polygon_shell.png");
  expect_blended_once_without_the_inner_outline(im);
}

}  // namespace
}  // namespace fabrica::gl
