// Polygon-style drawing through the offscreen renderer: the 2006 paper's two-pass silhouettes
// against the exact outline of faceted shapes (the convex hull of the projected vertices), no
// hidden line through a nearer surface, the shading scale per pixel, translucency and the
// layers. FABRICA_TEST_IMAGES=DIR keeps the images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <map>

#include "../illustrate/cameras.h"
#include "../illustrate/meshes.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/polygons.h"
#include "fabrica/illustrate/shading.h"

namespace fabrica::gl {
namespace {

constexpr int kSize = 800;
const Viewport kView{kSize, kSize};

Camera looking_along_y(double height_mm) { return test::along_y(height_mm); }

DiskParams plain(double width = 2) {
  DiskParams p;
  p.object_colour = {0.5f, 0.5f, 0.5f, 1};
  p.halftone = false;
  p.silhouette_width = width;
  return p;
}

Image render(const std::vector<ViewDisks>& layers, const Camera& c, const std::string& name,
             bool with_layers = false) {
  OffscreenRenderer r(kSize, kSize, with_layers);
  Image im = r.render(layers, c, {1, 1, 1, 1});
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    write_png(im, std::filesystem::path(keep) / ("polygons_" + name + ".png"));
  return im;
}

std::vector<glm::dvec2> outline(const Camera& c, const Mesh& m) {
  std::vector<glm::dvec2> p;
  for (const auto& v : m.vertices) {
    double x = 0, y = 0, d = 0;
    project(c, kView, glm::dvec3(v), x, y, d);
    p.push_back({x, y});
  }
  return test::hull(p);
}

bool ink(const Image& im, int x, int y) { return im.pixel(x, y)[0] < 60; }

struct Lines {
  double recall = 0, precision = 0;
  std::size_t ink = 0, deep_inside = 0;  // ink pixels, and those more than 3 px inside
};

// Against the outline: recall, the share of outline points (every half pixel) with ink within
// 1.5 px; precision, the share of ink pixels within `reach` px of the outline.
Lines measure(const Image& im, const std::vector<glm::dvec2>& h, double reach) {
  Lines l;
  std::size_t near = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      if (!ink(im, x, y)) continue;
      ++l.ink;
      const glm::dvec2 p(x + 0.5, y + 0.5);
      const double d = test::distance_to_outline(p, h);
      near += d <= reach;
      l.deep_inside += test::inside(p, h) && d > 3;
    }
  std::size_t found = 0, samples = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const glm::dvec2 a = h[i], b = h[(i + 1) % h.size()];
    const int n = int(std::ceil(2 * glm::length(b - a)));
    for (int k = 0; k < n; ++k, ++samples) {
      const glm::dvec2 p = a + (b - a) * ((k + 0.5) / n);
      bool hit = false;
      for (int dy = -2; dy <= 2 && !hit; ++dy)
        for (int dx = -2; dx <= 2 && !hit; ++dx) {
          const int x = int(std::floor(p.x)) + dx, y = int(std::floor(p.y)) + dy;
          hit = x >= 0 && y >= 0 && x < kSize && y < kSize && ink(im, x, y) &&
                glm::length(glm::dvec2(x + 0.5, y + 0.5) - p) <= 1.5;
        }
      found += hit;
    }
  }
  l.recall = double(found) / std::max<std::size_t>(1, samples);
  l.precision = double(near) / std::max<std::size_t>(1, l.ink);
  return l;
}

void record(const Lines& l) {
  ::testing::Test::RecordProperty("recall", std::to_string(l.recall));
  ::testing::Test::RecordProperty("precision", std::to_string(l.precision));
}

// The continuity test, drawn as polygons: an 80-face icosphere's silhouette is the
// outline of its facets.
TEST(PolygonRender, AnIcospheresSilhouetteIsTheExactOutlineOfItsFacets) {
  const Mesh m = test::icosphere(1, 100);
  Camera c = looking_along_y(260);
  c.eye = glm::normalize(glm::dvec3(0.31, -1, 0.47)) * 1000.0;
  const Image im = render({classify(m, c, kView, plain(2))}, c, "icosphere");
  const Lines l = measure(im, outline(c, m), 3.0);
  record(l);
  EXPECT_GE(l.recall, 0.98);
  EXPECT_GE(l.precision, 0.95);
  EXPECT_EQ(l.deep_inside, 0u);  // no back-face edge shows through the front faces
}

TEST(PolygonRender, PerspectiveSilhouettesFollowTheOutlineToo) {
  const Mesh m = test::icosphere(2, 100);
  Camera c = looking_along_y(260);
  c.projection = Projection::perspective;
  c.fov_deg = 18;
  c.eye = glm::normalize(glm::dvec3(-0.4, -1, 0.2)) * 900.0;
  const Image im = render({classify(m, c, kView, plain(2))}, c, "icosphere_perspective");
  const Lines l = measure(im, outline(c, m), 3.0);
  record(l);
  EXPECT_GE(l.recall, 0.98);
  EXPECT_GE(l.precision, 0.95);
  EXPECT_EQ(l.deep_inside, 0u);
}

TEST(PolygonRender, TheLineWidthIsControllable) {
  const Mesh m = test::icosphere(1, 100);
  const Camera c = looking_along_y(260);
  const auto h = outline(c, m);
  const Lines thin = measure(render({classify(m, c, kView, plain(1))}, c, "width1"), h, 3.0);
  const Lines wide = measure(render({classify(m, c, kView, plain(5))}, c, "width5"), h, 6.0);
  const double perimeter = test::perimeter(h);
  // The line shows about `width` pixels beyond the outline.
  EXPECT_NEAR(thin.ink / perimeter, 1.0, 0.6);
  EXPECT_NEAR(wide.ink / perimeter, 5.0, 1.5);
  EXPECT_GE(wide.precision, 0.95);
}

// silhouette.draw = false: the faces alone, no line anywhere (grey faces, never ink), and no
// silhouette edges for the exporters either.
TEST(PolygonRender, NoSilhouetteWhenItIsNotDrawn) {
  const Mesh m = test::icosphere(1, 100);
  const Camera c = looking_along_y(260);
  DiskParams p = plain(5);
  p.silhouettes = false;
  const ViewDisks l = classify(m, c, kView, p);
  EXPECT_TRUE(l.polygons.visible_edges.empty());
  EXPECT_EQ(l.polygons.silhouette_edges, 0u);
  const Image im = render({l}, c, "no_silhouette");
  std::size_t inked = 0, drawn = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      inked += ink(im, x, y);
      drawn += im.pixel(x, y)[0] < 250;
    }
  EXPECT_EQ(inked, 0u);
  EXPECT_GT(drawn, std::size_t(kSize * kSize / 4));  // the faces are there
  // The same with the line: ink along the outline.
  EXPECT_GT(
      measure(render({classify(m, c, kView, plain(5))}, c, "with_silhouette"), outline(c, m), 6.0)
          .ink,
      std::size_t(4 * test::perimeter(outline(c, m))));
}

// The window leaves out the exporters' object-space edges (DiskParams::object_space_edges): the
// same picture, since glrender draws its silhouettes from the adjacency, with halftone and
// without.
TEST(PolygonRender, TheExportersEdgesChangeNothingGlrenderDraws) {
  const Mesh m = test::icosphere(3, 100);
  const Camera c = looking_along_y(260);
  for (const bool halftone : {false, true}) {
    DiskParams p = plain(3);
    p.halftone = halftone;
    p.shading = Shading::standard;
    const ViewDisks full = classify(m, c, kView, p);
    p.object_space_edges = false;
    const ViewDisks light = classify(m, c, kView, p);
    EXPECT_FALSE(full.polygons.visible_edges.empty());
    EXPECT_TRUE(light.polygons.visible_edges.empty());
    EXPECT_EQ(light.polygons.adjacency, full.polygons.adjacency);
    EXPECT_EQ(light.halftone.size(), full.halftone.size());
    const Image a = render({full}, c, "edges_full"), b = render({light}, c, "edges_left_out");
    EXPECT_EQ(a.rgba, b.rgba) << "halftone " << halftone;
  }
}

// The far sphere's outline behind the near one: the z-buffer hides it, however wide the line.
TEST(PolygonRender, NoHiddenSilhouetteShowsThroughANearerSurface) {
  const Mesh a = test::icosphere(2, 60, {-40, -50, 0}), b = test::icosphere(2, 60, {40, 80, 20});
  const Camera c = looking_along_y(300);
  const Image im = render({classify(test::merged(a, b), c, kView, plain(4))}, c, "hidden");
  const Lines near = measure(im, outline(c, a), 5.0);
  EXPECT_EQ(near.deep_inside, 0u);
  EXPECT_GE(near.recall, 0.98);
  // The far outline outside the near one is drawn.
  const auto hb = outline(c, b), ha = outline(c, a);
  std::size_t outside = 0, found = 0;
  for (std::size_t i = 0; i < hb.size(); ++i)
    for (int k = 0; k < 50; ++k) {
      const glm::dvec2 p = hb[i] + (hb[(i + 1) % hb.size()] - hb[i]) * ((k + 0.5) / 50);
      if (test::inside(p, ha) || test::distance_to_outline(p, ha) < 5) continue;
      ++outside;
      bool hit = false;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) hit = hit || ink(im, int(p.x) + dx, int(p.y) + dy);
      found += hit;
    }
  EXPECT_GT(outside, 100u);
  EXPECT_EQ(found, outside);
}

// Discrete shading with three levels: every face pixel takes one of three colours, looked up per
// pixel (Gouraud-interpolated colours would blend them), and those are the scale's.
TEST(PolygonRender, DiscreteShadingGivesItsLevelsPerPixel) {
  const Mesh m = test::icosphere(3, 100);
  const Camera c = looking_along_y(260);
  DiskParams p = plain(2);
  p.shading = Shading::discrete;
  p.levels = 3;
  p.object_colour = {0.9f, 0.6f, 0.3f, 1};
  const ViewDisks v = classify(m, c, kView, p);
  const Image im = render({v}, c, "discrete");
  std::map<std::uint32_t, std::size_t> colours;
  std::size_t face_pixels = 0;
  const auto h = outline(c, m);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const glm::dvec2 q(x + 0.5, y + 0.5);
      if (!test::inside(q, h) || test::distance_to_outline(q, h) < 4) continue;
      const std::uint8_t* px = im.pixel(x, y);
      ++face_pixels;
      ++colours[px[0] | px[1] << 8 | px[2] << 16];
    }
  // Three levels, and a few pixels blended where two bands meet (the multisampling).
  std::size_t in_levels = 0;
  int levels_seen = 0;
  for (double lit : {0.0, 0.5, 1.0}) {
    const glm::vec4 want = shaded_colour(lit, p);
    std::size_t n = 0;
    for (auto [key, count] : colours) {
      const int r = key & 255, g = key >> 8 & 255, b = key >> 16 & 255;
      if (std::abs(r - want.r * 255) <= 1 && std::abs(g - want.g * 255) <= 1 &&
          std::abs(b - want.b * 255) <= 1)
        n += count;
    }
    in_levels += n;
    levels_seen += n > 1000;
  }
  EXPECT_EQ(levels_seen, 3);
  EXPECT_GE(double(in_levels) / face_pixels, 0.97);
}

// Cool-to-warm on a polygon object: the side toward the light (upper left, the default) warm,
// the side away from it cool.
TEST(PolygonRender, CoolToWarmIsWarmOnTheLitSideAndCoolOnTheOther) {
  const Mesh m = test::icosphere(3, 100);
  const Camera c = looking_along_y(260);
  DiskParams p = plain(2);
  p.shading = Shading::cool_warm;
  p.blend = 1;  // the cool-to-warm scale alone
  const Image im = render({classify(m, c, kView, p)}, c, "cool_warm");
  // The light is behind the viewer: most of the disc is lit; the least lit is the lower right
  // rim (L = -0.65 at 0.95 of the radius), the most the upper left (L = 0.91 at half of it).
  const double r_px = 100.0 * kSize / 260, lit_d = 0.5 * r_px / std::sqrt(2.0),
               unlit_d = 0.95 * r_px / std::sqrt(2.0);
  const std::uint8_t* lit = im.pixel(int(kSize / 2 - lit_d), int(kSize / 2 - lit_d));
  const std::uint8_t* unlit = im.pixel(int(kSize / 2 + unlit_d), int(kSize / 2 + unlit_d));
  EXPECT_GT(lit[0], lit[2] + 60) << "warm: yellow over blue";
  EXPECT_GT(unlit[2], unlit[0] + 60) << "cool: blue over yellow";
}

// Noise on a polygon object: the same seed gives the same picture, another seed another, and
// amount 0 none at all.
TEST(PolygonRender, NoiseIsSeededAndAmountZeroIsNone) {
  const Mesh m = test::icosphere(3, 100);
  const Camera c = looking_along_y(260);
  auto draw = [&](double amount, int seed) {
    DiskParams p = plain(2);
    p.shading = Shading::standard;
    p.noise_amount = amount;
    p.noise_scale = 20;
    p.noise_seed = static_cast<std::uint32_t>(seed);
    OffscreenRenderer r(kSize, kSize);
    return r.render({classify(m, c, kView, p)}, c, {1, 1, 1, 1}).rgba;
  };
  const auto plain_image = draw(0, 0), a = draw(0.5, 1), b = draw(0.5, 1), other = draw(0.5, 2);
  EXPECT_EQ(a, b);
  std::size_t differ = 0, from_plain = 0;
  for (std::size_t k = 0; k < a.size(); k += 4)
    differ += a[k] != other[k], from_plain += a[k] != plain_image[k];
  EXPECT_GT(differ, 10000u);
  EXPECT_GT(from_plain, 10000u);
  EXPECT_EQ(draw(0, 7), plain_image);  // amount 0: the seed does nothing
}

// A translucent square over an opaque one: the colour, and the far square's outline, blended
// once.
TEST(PolygonRender, ATranslucentPolygonObjectBlendsOnceOverWhatIsBehind) {
  auto square = [](double y, double half) {
    Mesh m;
    m.vertices = {{float(-half), float(y), float(-half)},
                  {float(half), float(y), float(-half)},
                  {float(half), float(y), float(half)},
                  {float(-half), float(y), float(half)}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};  // facing -y, the eye
    return m;
  };
  const Camera c = looking_along_y(200);
  DiskParams back = plain(2), front = plain(2);
  back.object_colour = {1, 0, 0, 1};
  front.object_colour = {0, 0, 1, 0.5f};
  const std::vector<ViewDisks> layers = {classify(square(50, 40), c, kView, back, 0),
                                         classify(square(-50, 80), c, kView, front, 1)};
  const Image im = render(layers, c, "translucent", true);
  const std::uint8_t* centre = im.pixel(kSize / 2, kSize / 2);
  EXPECT_NEAR(centre[0], 0.5 * 255, 1.5);
  EXPECT_NEAR(centre[1], 0, 1.5);
  EXPECT_NEAR(centre[2], 0.5 * 255, 1.5);
  // Layers: the front square is the nearest surface there, and its faces' pass covers it.
  const std::size_t at = std::size_t(kSize / 2) * kSize + kSize / 2;
  EXPECT_EQ(im.object[at], 2u);
  EXPECT_NEAR(im.depth[at], 950, 1e-2);
  EXPECT_EQ(im.coverage[4 * at + 0], 255);
  // The front square's rim: a face-on rim's line shows `width` pixels to each side (its face is
  // at the rim's depth), so 4 px round 640 px sides, black.
  std::size_t black = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const std::uint8_t* q = im.pixel(x, y);
      black += q[0] < 60 && q[1] < 60 && q[2] < 60;
    }
  const double side_px = 160.0 * kSize / 200;
  EXPECT_NEAR(double(black), 4 * side_px * 4, 0.05 * 4 * side_px * 4);
  EXPECT_GT(
      im.coverage[4 * (std::size_t(kSize / 2 - int(side_px / 2) - 1) * kSize + kSize / 2) + 1], 0);
  // The opaque square's rim seen through the translucent one: its black blended once with blue.
  const std::uint8_t* rim = im.pixel(kSize / 2 - 160 + 1, kSize / 2);
  EXPECT_NEAR(rim[0], 0, 1.5);
  EXPECT_NEAR(rim[2], 0.5 * 255, 1.5);
}

}  // namespace
}  // namespace fabrica::gl
