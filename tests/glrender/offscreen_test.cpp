// The offscreen renderer against analytic answers: ink where the contour is, and only there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <memory>
#include <random>

#include "../illustrate/cameras.h"
#include "../illustrate/meshes.h"
#include "../illustrate/sphere_points.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/polygons.h"

namespace fabrica::gl {
namespace {

constexpr int kSize = 400;
constexpr double kHeightMm = 50;  // 8 pixels per millimetre

Camera ortho_along_y() { return test::along_y(kHeightMm, 300); }

DiskParams grey_with_black_ink() {
  DiskParams p;
  p.object_colour = {0.5f, 0.5f, 0.5f, 1};
  p.halftone = false;
  return p;
}

// Pixel distance from the image centre, in millimetres.
double radius_mm(int x, int y) {
  const double s = kHeightMm / kSize;
  return std::hypot((x + 0.5 - kSize / 2.0) * s, (y + 0.5 - kSize / 2.0) * s);
}

bool ink(const Image& im, int x, int y) { return im.pixel(x, y)[0] < 60; }

// A renderer per test: a context that cannot be made fails the test, it does not skip it.
class Offscreen : public ::testing::Test {
 protected:
  void SetUp() override { renderer_ = std::make_unique<OffscreenRenderer>(kSize, kSize); }
  std::unique_ptr<OffscreenRenderer> renderer_;
};

TEST_F(Offscreen, ASphereIsGreyInsideWhiteOutsideAndInkedAlongItsContour) {
  const double r = 20;
  PointSet s = test::fibonacci_sphere({0, 0, 0}, r, 60000);
  Camera c = ortho_along_y();
  DiskParams p = grey_with_black_ink();
  Image im = renderer_->render({classify(s, c, {kSize, kSize}, p)}, c, {1, 1, 1, 1});
  ASSERT_EQ(im.width, kSize);
  std::printf("renderer: %s\n", renderer_->renderer().c_str());
  // The silhouette band |n.v| <= T projects between r*sqrt(1 - T^2) and the rim, widened by
  // the shift along the normals and the disks' own extent; 1.5 px of slack either side.
  const double px = kHeightMm / kSize, h = s.spacing;
  const double inner = r * std::sqrt(1 - 0.04) - 1.5 * px,
               outer = r + (p.silhouette_shift + 0.2) * h + 1.5 * px;
  std::size_t stray = 0, grey_wrong = 0, white_wrong = 0;
  std::vector<int> inked_angles(360, 0);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double d = radius_mm(x, y);
      const std::uint8_t* v = im.pixel(x, y);
      if (ink(im, x, y)) {
        if (d < inner || d > outer) ++stray;
        const double a = std::atan2(y + 0.5 - kSize / 2.0, x + 0.5 - kSize / 2.0);
        inked_angles[static_cast<int>(std::floor((a + M_PI) / (2 * M_PI) * 360)) % 360] = 1;
      } else if (d < inner - 0.5) {
        grey_wrong += std::abs(int(v[0]) - 128) > 3;
      } else if (d > outer + 0.5) {
        white_wrong += v[0] != 255;
      }
    }
  EXPECT_EQ(stray, 0u) << "ink away from the contour";
  EXPECT_EQ(grey_wrong, 0u) << "holes between the occluder disks";
  EXPECT_EQ(white_wrong, 0u);
  EXPECT_EQ(std::count(inked_angles.begin(), inked_angles.end(), 1), 360) << "the contour has gaps";
}

TEST_F(Offscreen, NoHiddenSilhouetteShowsThroughAnOccludingSurface) {
  PointSet front = test::fibonacci_sphere({0, -40, 0}, 8, 20000);
  PointSet back = test::fibonacci_sphere({9, 40, 0}, 14, 50000);
  Camera c = ortho_along_y();
  DiskParams p = grey_with_black_ink();
  Image im = renderer_->render(
      {classify(front, c, {kSize, kSize}, p), classify(back, c, {kSize, kSize}, p)}, c,
      {1, 1, 1, 1});
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    write_png(im, std::filesystem::path(keep) / "two_spheres.png");
  std::size_t leaks = 0, back_rim = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double d_front = radius_mm(x, y);
      if (ink(im, x, y) && d_front < 8 * std::sqrt(1 - 0.04) - 0.3) ++leaks;
      const double s = kHeightMm / kSize;
      const double d_back =
          std::hypot((x + 0.5 - kSize / 2.0) * s - 9, (y + 0.5 - kSize / 2.0) * s);
      if (ink(im, x, y) && d_front > 9 && std::abs(d_back - 14) < 0.5) ++back_rim;
    }
  EXPECT_EQ(leaks, 0u) << "the back sphere's rim shows through the front sphere";
  EXPECT_GT(back_rim, 500u) << "the back sphere's rim should show where nothing is in front";
}

// The silhouette pen round a slanted disk takes the depth of the rim point it is on: where the
// rim lies behind an occluder the pen is hidden too, where the rim comes in front it shows. (It
// once took the depth of the disk's nearest point everywhere, and drew the whole ring.)
TEST_F(Offscreen, ThePenHidesWhereTheRimHides) {
  ViewDisks l;
  Disk occluder;
  occluder.centre = {0, 0, 0};
  occluder.normal = {0, -1, 0};
  occluder.radius = 20;
  occluder.colour = {0.5f, 0.5f, 0.5f, 1};
  l.occluders = {occluder};
  // 3 mm behind the occluder, tilted 60 degrees: its rim runs from 3.9 mm in front of the
  // occluder (top of its ellipse) to 9.9 mm behind (bottom); at its left and right ends the
  // rim is 3 mm behind. On screen: semi-axes 8 mm (64 px) across and 4 mm (32 px) up.
  const double t = 60 * 3.14159265358979323846 / 180;
  Disk s;
  s.centre = {0, 3, 0};
  s.normal = glm::vec3(0, std::cos(t), std::sin(t));
  s.radius = 8;
  s.colour = {0, 0, 0, 1};
  s.pass = Pass::silhouette;
  l.silhouettes = {s};
  l.silhouette_visible = {1};
  l.silhouette_width = 2;
  Image im = renderer_->render({l}, ortho_along_y(), {1, 1, 1, 1});
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    write_png(im, std::filesystem::path(keep) / "pen_depth.png");
  // Just outside the ellipse's left and right ends (half a pixel into the pen): hidden.
  for (int y : {199, 200}) {
    EXPECT_FALSE(ink(im, 264, y)) << "pen drawn in front of the occluder at (264, " << y << ")";
    EXPECT_FALSE(ink(im, 135, y)) << "pen drawn in front of the occluder at (135, " << y << ")";
    EXPECT_EQ(im.pixel(264, y)[0], 128) << "the occluder shows there";
  }
  // Just outside its top, where the rim is in front of the occluder: ink.
  EXPECT_TRUE(ink(im, 199, 167) || ink(im, 200, 167));
}

TEST_F(Offscreen, TheSameDisksGiveTheSameBytes) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 15, 20000);
  Camera c = ortho_along_y();
  DiskParams p;
  p.object_colour = {0.8f, 0.3f, 0.2f, 1};
  const std::vector<ViewDisks> layers = {classify(s, c, {kSize, kSize}, p)};
  Image a = renderer_->render(layers, c, {1, 1, 1, 1});
  Image b = renderer_->render(layers, c, {1, 1, 1, 1});
  OffscreenRenderer fresh(kSize, kSize);
  Image d = fresh.render(layers, c, {1, 1, 1, 1});
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_EQ(a.rgba, d.rgba);
  const auto dir = std::filesystem::temp_directory_path();
  const auto pa = dir / ("fabrica_same_a_" + std::to_string(::getpid()) + ".png");
  const auto pb = dir / ("fabrica_same_b_" + std::to_string(::getpid()) + ".png");
  write_png(a, pa);
  write_png(d, pb);
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(slurp(pa), slurp(pb));
  std::filesystem::remove(pa);
  std::filesystem::remove(pb);
}

// Culled back faces (DiskParams::cull_back_faces) lie behind the sphere's front: on a convex
// shape sampled this finely the picture is the very same, from a third fewer disks.
TEST_F(Offscreen, CulledBackFacesLeaveAConvexShapesPictureAsItWas) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 15, 40000);
  s.closed = true;
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    Camera c = ortho_along_y();
    c.projection = proj;
    DiskParams p;
    p.object_colour = {0.8f, 0.3f, 0.2f, 1};
    const ViewDisks all = classify(s, c, {kSize, kSize}, p);
    p.cull_back_faces = true;
    const ViewDisks culled = classify(s, c, {kSize, kSize}, p);
    ASSERT_GT(culled.culled, s.size() / 4);
    ASSERT_GT(all.halftone.size(), culled.halftone.size() + s.size() / 4);
    const Image a = renderer_->render({all}, c, {1, 1, 1, 1});
    const Image b = renderer_->render({culled}, c, {1, 1, 1, 1});
    EXPECT_EQ(a.rgba, b.rgba) << (proj == Projection::perspective ? "perspective" : "ortho");
  }
}

// The renderer keeps its disk buffers from frame to frame and refills them in place: after a
// larger scene of two objects (more draws, more disks a draw), other disks that fit its
// buffers (refilled in place) and a much smaller scene (buffers made anew) draw exactly as on a
// renderer that never saw the larger, and the larger again as it did the first time.
TEST_F(Offscreen, BuffersKeptFromFrameToFrameLeaveNothingBehind) {
  Camera c = ortho_along_y();
  DiskParams p;
  p.object_colour = {0.8f, 0.3f, 0.2f, 1};
  const std::vector<ViewDisks> large = {
      classify(test::fibonacci_sphere({-8, 0, 0}, 10, 30000), c, {kSize, kSize}, p, 0),
      classify(test::fibonacci_sphere({9, 0, 4}, 7, 20000), c, {kSize, kSize}, p, 1)};
  const std::vector<ViewDisks> fits = {
      classify(test::fibonacci_sphere({2, 0, 1}, 11, 20000), c, {kSize, kSize}, p)};
  const std::vector<ViewDisks> small = {
      classify(test::fibonacci_sphere({3, 0, -2}, 12, 4000), c, {kSize, kSize}, p)};
  const Image first = renderer_->render(large, c, {1, 1, 1, 1});
  const Image refilled = renderer_->render(fits, c, {1, 1, 1, 1});
  const Image after = renderer_->render(small, c, {1, 1, 1, 1});
  const Image again = renderer_->render(large, c, {1, 1, 1, 1});
  OffscreenRenderer fresh(kSize, kSize);
  EXPECT_EQ(refilled.rgba, fresh.render(fits, c, {1, 1, 1, 1}).rgba);
  OffscreenRenderer fresh2(kSize, kSize);
  const Image alone = fresh2.render(small, c, {1, 1, 1, 1});
  EXPECT_EQ(after.rgba, alone.rgba);
  EXPECT_EQ(again.rgba, first.rgba);
  EXPECT_NE(first.rgba, alone.rgba);
}

// Two renderers alive at once each draw in their own context: the one made first still draws
// its own frames, among its own buffers, after the second has drawn (it used to draw into the
// second's context, its kept buffers' sizes wrong there: an OpenGL error, or another picture).
TEST_F(Offscreen, TwoRenderersEachDrawInTheirOwnContext) {
  Camera c = ortho_along_y();
  DiskParams p;
  p.object_colour = {0.8f, 0.3f, 0.2f, 1};
  const std::vector<ViewDisks> large = {
      classify(test::fibonacci_sphere({-8, 0, 0}, 10, 30000), c, {kSize, kSize}, p)};
  const std::vector<ViewDisks> small = {
      classify(test::fibonacci_sphere({3, 0, -2}, 12, 2000), c, {kSize, kSize}, p)};
  const Image first = renderer_->render(large, c, {1, 1, 1, 1});
  OffscreenRenderer other(kSize, kSize);
  const Image alone = other.render(small, c, {1, 1, 1, 1});
  EXPECT_EQ(renderer_->render(large, c, {1, 1, 1, 1}).rgba, first.rgba);
  EXPECT_EQ(other.render(small, c, {1, 1, 1, 1}).rgba, alone.rgba);
  EXPECT_EQ(renderer_->render(small, c, {1, 1, 1, 1}).rgba, alone.rgba);
  EXPECT_NE(first.rgba, alone.rgba);
}

// Tiles, each with its part of the frustum, add up to the image one framebuffer gives: the same
// sphere in one piece and in 3 x 3 tiles of 150 px (the last ones overhanging the edge), in
// orthographic and in perspective.
TEST(Tiles, ATiledImageMatchesTheImageDrawnWhole) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 15, 20000);
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    Camera c = ortho_along_y();
    c.projection = proj;
    c.fov_deg = 2 * std::atan(0.5 * kHeightMm / 300) * 180 / M_PI;
    DiskParams p;
    p.object_colour = {0.8f, 0.3f, 0.2f, 1};
    const std::vector<ViewDisks> layers = {classify(s, c, {kSize, kSize}, p)};
    Image whole = render_image(layers, c, {1, 1, 1, 1}, kSize, kSize);
    std::vector<double> seen;
    Image tiled = render_image(
        layers, c, {1, 1, 1, 1}, kSize, kSize, [&](double f) { seen.push_back(f); }, 150);
    ASSERT_EQ(tiled.width, kSize);
    ASSERT_EQ(tiled.height, kSize);
    ASSERT_EQ(seen.size(), 9u);
    EXPECT_EQ(seen.back(), 1.0);
    std::size_t differ = 0, inked = 0;
    int worst = 0;
    for (std::size_t n = 0; n < whole.rgba.size(); ++n) {
      const int d = std::abs(int(whole.rgba[n]) - int(tiled.rgba[n]));
      differ += d > 0;
      worst = std::max(worst, d);
    }
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) inked += ink(tiled, x, y);
    EXPECT_GT(inked, 500u);
    // Depth interpolated from a moved origin may still settle a tie between overlapping disks
    // the other way in a sample or two: at most one sample of four in a pixel.
    EXPECT_LE(double(differ) / whole.rgba.size(), 1e-4) << int(proj);
    EXPECT_LE(worst, 64) << int(proj);
  }
}

TEST(Tiles, SizesBeyondTheLimitAreRefusedWithTheirNumbers) {
  try {
    render_image({}, ortho_along_y(), {1, 1, 1, 1}, kMaxImageSide + 1, 10);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(kMaxImageSide + 1)), std::string::npos);
  }
}

TEST_F(Offscreen, PngFilesAreWrittenWhole) {
  Image im;
  im.width = 3;
  im.height = 2;
  im.rgba.assign(24, 200);
  const auto path = std::filesystem::temp_directory_path() /
                    ("fabrica_png_" + std::to_string(::getpid()) + ".png");
  write_png(im, path);
  std::ifstream in(path, std::ios::binary);
  char magic[8];
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  in.seekg(0);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto phys = bytes.find("pHYs");
  ASSERT_NE(phys, std::string::npos);
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(bytes[at])) << 24) |
           (std::uint32_t(std::uint8_t(bytes[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(bytes[at + 2])) << 8) |
           std::uint32_t(std::uint8_t(bytes[at + 3]));
  };
  EXPECT_EQ(be32(phys + 4), 11811u);  // 300 dpi in pixels per metre
  EXPECT_NE(bytes.find("sRGB"), std::string::npos);
  std::filesystem::remove(path);
}

// Supersampling (render_image's `supersample`, fabrica render's --supersample): k x k renderer
// pixels a picture pixel, each 4x multisampled, averaged. Against the exact coverage of disks
// facing the camera, it must be nearer than 4x multisampling alone; it must keep the pens'
// width in the picture's pixels, tile like the whole image, and give each pixel's nearest
// depth and object.

// Black halftone disks facing the camera on white, apart from each other, with radii of 0.6 to
// 3 pixels: where 4 samples a pixel miss most.
std::vector<Disk> small_disks(int n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-22, 22), rad(0.075, 0.375);
  std::vector<Disk> disks;
  while (static_cast<int>(disks.size()) < n) {
    Disk d;
    d.centre = glm::vec3(pos(rng), 0, pos(rng));
    d.radius = static_cast<float>(rad(rng));
    d.normal = {0, -1, 0};
    d.colour = {0, 0, 0, 1};
    d.pass = Pass::halftone;
    bool apart = true;
    for (const Disk& o : disks)
      apart = apart && glm::distance(o.centre, d.centre) > o.radius + d.radius + 0.3f;
    if (apart) disks.push_back(d);
  }
  return disks;
}

// The exact share of each pixel that the disks cover, from 32 x 32 points a pixel (the disks
// lie apart, so their shares add up).
std::vector<double> exact_coverage(const std::vector<Disk>& disks) {
  const double s = kHeightMm / kSize;
  std::vector<double> share(kSize * kSize, 0.0);
  for (const Disk& d : disks) {
    const double cx = d.centre.x / s + kSize / 2.0, cy = -d.centre.z / s + kSize / 2.0,
                 r = d.radius / s;
    for (int y = std::max(0, int(cy - r) - 1); y <= std::min(kSize - 1, int(cy + r) + 1); ++y)
      for (int x = std::max(0, int(cx - r) - 1); x <= std::min(kSize - 1, int(cx + r) + 1); ++x) {
        int inside = 0;
        for (int j = 0; j < 32; ++j)
          for (int i = 0; i < 32; ++i)
            inside += std::hypot(x + (i + 0.5) / 32 - cx, y + (j + 0.5) / 32 - cy) <= r;
        share[std::size_t(y) * kSize + x] += inside / 1024.0;
      }
  }
  return share;
}

double rms_coverage_error(const Image& im, const std::vector<Disk>& disks) {
  const std::vector<double> exact = exact_coverage(disks);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double drawn = 1.0 - im.pixel(x, y)[0] / 255.0, e = exact[std::size_t(y) * kSize + x];
      if (drawn == 0 && e == 0) continue;
      sum += (drawn - e) * (drawn - e);
      ++n;
    }
  return std::sqrt(sum / std::max(n, 1));
}

TEST(Supersample, TwoByTwoIsNearerTheExactCoverageThanMultisamplingAlone) {
  ViewDisks l;
  l.halftone = small_disks(150);
  const Camera c = ortho_along_y();
  const glm::vec4 white(1, 1, 1, 1);
  const double e1 = rms_coverage_error(render_image({l}, c, white, kSize, kSize), l.halftone);
  const double e2 = rms_coverage_error(
      render_image({l}, c, white, kSize, kSize, {}, kTileSize, false, 2), l.halftone);
  ::testing::Test::RecordProperty("rms_error_1", std::to_string(e1));
  ::testing::Test::RecordProperty("rms_error_2", std::to_string(e2));
  EXPECT_GT(e1, 0.05) << "four samples a pixel must be seen to miss";
  EXPECT_LT(e2, 0.6 * e1);  // four times the samples: about half the error
}

std::size_t inked_pixels(const Image& im) {
  std::size_t n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += im.pixel(x, y)[0] < 128;
  return n;
}

ViewDisks red_sphere(const Camera& c) {
  DiskParams p;
  p.object_colour = {0.8f, 0.3f, 0.2f, 1};
  p.halftone = false;
  return classify(test::fibonacci_sphere({0, 0, 0}, 15, 20000), c, {kSize, kSize}, p);
}

// The pen is given in the picture's pixels: drawn k times wider in the renderer's, the contour
// keeps its width (with a pen left as it was, it would come out half as wide at k = 2).
TEST(Supersample, LinesKeepTheirWidth) {
  const Camera c = ortho_along_y();
  const std::vector<ViewDisks> layers = {red_sphere(c)};
  const glm::vec4 white(1, 1, 1, 1);
  const double one = double(inked_pixels(render_image(layers, c, white, kSize, kSize)));
  ASSERT_GT(one, 500);
  for (int k : {2, 3}) {
    const double many =
        double(inked_pixels(render_image(layers, c, white, kSize, kSize, {}, kTileSize, false, k)));
    EXPECT_NEAR(many / one, 1.0, 0.05) << "k = " << k;
  }
}

// Tiles of a supersampled image (120 picture pixels, 240 renderer pixels a side) add up to the
// image drawn whole, layers included.
TEST(Supersample, TilesMatchTheImageDrawnWhole) {
  const Camera c = ortho_along_y();
  const std::vector<ViewDisks> layers = {red_sphere(c)};
  const glm::vec4 white(1, 1, 1, 1);
  const Image whole = render_image(layers, c, white, kSize, kSize, {}, kTileSize, true, 2);
  const Image tiled = render_image(layers, c, white, kSize, kSize, {}, 240, true, 2);
  ASSERT_EQ(tiled.width, kSize);
  ASSERT_EQ(tiled.rgba.size(), whole.rgba.size());
  std::size_t differ = 0;
  for (std::size_t n = 0; n < whole.rgba.size(); ++n) differ += whole.rgba[n] != tiled.rgba[n];
  EXPECT_LE(double(differ) / whole.rgba.size(), 1e-3);
  EXPECT_EQ(whole.object, tiled.object);
}

// With layers, a pixel's depth and object are its nearest sample's: the sphere's front at its
// middle, the background (object 0, infinite depth) in the corners, and never farther than the
// depth 4x multisampling alone finds where that one sees the sphere.
TEST(Supersample, DepthAndObjectAreTheNearestSamples) {
  const Camera c = ortho_along_y();
  const std::vector<ViewDisks> layers = {red_sphere(c)};
  const glm::vec4 white(1, 1, 1, 1);
  const Image one = render_image(layers, c, white, kSize, kSize, {}, kTileSize, true, 1);
  const Image two = render_image(layers, c, white, kSize, kSize, {}, kTileSize, true, 2);
  ASSERT_TRUE(two.has_layers());
  const std::size_t middle = std::size_t(kSize / 2) * kSize + kSize / 2;
  EXPECT_EQ(two.object[middle], 1u);
  EXPECT_NEAR(two.depth[middle], 300 - 15, 0.5);
  EXPECT_EQ(two.object[0], 0u);
  EXPECT_TRUE(std::isinf(two.depth[0]));
  std::size_t seen = 0;
  for (std::size_t i = 0; i < one.depth.size(); ++i)
    if (one.object[i] != 0) {
      ++seen;
      EXPECT_NE(two.object[i], 0u) << i;
      EXPECT_LE(two.depth[i], one.depth[i] + 0.05f) << i;
    }
  EXPECT_GT(seen, std::size_t(kSize * kSize / 4));
}

TEST(Supersample, OutOfRangeIsRefused) {
  for (int k : {0, kMaxSupersample + 1})
    EXPECT_THROW(render_image({}, ortho_along_y(), {1, 1, 1, 1}, 10, 10, {}, kTileSize, false, k),
                 Error);
}

}  // namespace
}  // namespace fabrica::gl

namespace fabrica::gl {
namespace {

// Disks left unmade (DiskParams::make_disks = false, as the window and `fabrica render` ask
// for), which glrender makes from each point in its vertex shader, draw what the made disks
// draw: colour, pass coverage, depth and object. `a` and `b` are the two renders.
void expect_same_picture(const Image& a, const Image& b, const std::string& what) {
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  ASSERT_TRUE(a.has_layers() && b.has_layers());
  const std::size_t pixels = a.rgba.size() / 4;
  // The disks' centres are moved along their normals in float on the GPU, in double on the
  // CPU, which moves a rare edge sample; standard shading's colour is worked out in float.
  std::size_t colour_off = 0, coverage_off = 0, depth_off = 0, object_off = 0, ink = 0;
  int largest = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    int d = 0, e = 0;
    for (int ch = 0; ch < 4; ++ch) {
      d = std::max(d, std::abs(a.rgba[4 * i + ch] - b.rgba[4 * i + ch]));
      e = std::max(e, std::abs(a.coverage[4 * i + ch] - b.coverage[4 * i + ch]));
    }
    largest = std::max(largest, d);
    colour_off += d > 2;
    coverage_off += e > 2;
    depth_off += !(std::abs(a.depth[i] - b.depth[i]) <= 1e-3f ||
                   (std::isinf(a.depth[i]) && a.depth[i] == b.depth[i]));
    object_off += a.object[i] != b.object[i];
    ink += a.coverage[4 * i + 1] > 128;  // the silhouette pass's
  }
  std::printf(
      "%s: of %zu pixels, %zu with colour off by more than 2 (largest %d), coverage "
      "%zu, depth %zu, object %zu; %zu inked\n",
      what.c_str(), pixels, colour_off, largest, coverage_off, depth_off, object_off, ink);
  EXPECT_GT(ink, 2000u) << what;
  EXPECT_LE(colour_off, pixels / 2000) << what;
  EXPECT_LE(coverage_off, pixels / 2000) << what;
  EXPECT_LE(depth_off, pixels / 2000) << what;
  EXPECT_LE(object_off, pixels / 2000) << what;
}

// For each style, both projections, a translucent object over an opaque one, culled back
// faces, and two objects in one frame (each its own uploads), the inner one showing beside
// the outer; then a frame mixing a polygon object, made disks and unmade ones; then points
// drawn in pieces (a storage buffer's range smaller than the points).
TEST(Unmade, DisksDrawAsTheMadeOnes) {
  OffscreenRenderer renderer(kSize, kSize, /*layers=*/true);
  PointSet inner = test::fibonacci_sphere({-12, 0, 9}, 10, 30000);
  PointSet outer = test::fibonacci_sphere({4, 0, -2}, 18, 50000);
  inner.closed = outer.closed = true;
  struct Case {
    const char* name;
    Shading shading;
    double noise;
    double alpha;
    bool perspective, cull;
  };
  const Case cases[] = {{"flat", Shading::flat, 0, 1, false, false},
                        {"standard with noise", Shading::standard, 0.4, 1, false, false},
                        {"discrete, perspective", Shading::discrete, 0, 1, true, false},
                        {"cool-warm, translucent outer", Shading::cool_warm, 0, 0.5, true, false},
                        {"standard, culled, translucent", Shading::standard, 0, 0.6, false, true}};
  auto camera = [](bool perspective) {
    Camera c = ortho_along_y();
    if (perspective) {
      c.projection = Projection::perspective;
      c.fov_deg = 12;
    }
    return c;
  };
  auto params = [](const Case& k) {
    DiskParams p;
    p.shading = k.shading;
    p.levels = 3;
    p.noise_amount = k.noise;
    p.object_colour = {0.8f, 0.5f, 0.4f, 1};
    p.halftone_area = 0.6;
    p.cull_back_faces = k.cull;
    return p;
  };
  for (const Case& k : cases) {
    const Camera c = camera(k.perspective);
    const DiskParams p = params(k);
    DiskParams q = p;
    q.object_colour.a = static_cast<float>(k.alpha);
    auto layers = [&](bool made) {
      DiskParams a = p, b = q;
      a.make_disks = b.make_disks = made;
      return std::vector<ViewDisks>{classify(inner, c, {kSize, kSize}, a, 0),
                                    classify(outer, c, {kSize, kSize}, b, 1)};
    };
    const std::vector<ViewDisks> made = layers(true), unmade = layers(false);
    for (int n = 0; n < 2; ++n) {
      ASSERT_FALSE(unmade[n].unmade.empty()) << k.name;
      ASSERT_TRUE(unmade[n].occluders.empty() && unmade[n].halftone.empty()) << k.name;
      EXPECT_EQ(unmade[n].occluder_count(), made[n].occluders.size()) << k.name;
      EXPECT_EQ(unmade[n].silhouette_count(), made[n].silhouettes.size()) << k.name;
      EXPECT_EQ(unmade[n].halftone_count(), made[n].halftone.size()) << k.name;
      EXPECT_EQ(unmade[n].culled, made[n].culled) << k.name;
      ASSERT_GT(made[n].halftone.size(), 1000u) << k.name;
      EXPECT_EQ(made[n].culled > 5000, k.cull) << k.name;
    }
    const Image a = renderer.render(made, c, {1, 1, 1, 1});
    const Image b = renderer.render(unmade, c, {1, 1, 1, 1});
    expect_same_picture(a, b, k.name);
    // Both objects show: the inner one sticks out of the outer.
    std::size_t shown[3] = {0, 0, 0};
    for (std::uint32_t id : b.object) ++shown[std::min<std::uint32_t>(id, 2)];
    EXPECT_GT(shown[1], 2000u) << k.name;
    EXPECT_GT(shown[2], 20000u) << k.name;
  }

  // A polygon object, made disks and unmade ones in one frame, against the same made.
  const Camera c = camera(false);
  Mesh ball = test::icosphere(3, 8, {14, -20, 14});
  ball.smooth = true;  // drawn with its contour (Polygons::contour), made disks among unmade
  DiskParams p = params(cases[1]), unmade_p = p;
  unmade_p.make_disks = false;
  const std::vector<ViewDisks> made = {classify(ball, c, {kSize, kSize}, p, 2),
                                       classify(inner, c, {kSize, kSize}, p, 0),
                                       classify(outer, c, {kSize, kSize}, p, 1)};
  const std::vector<ViewDisks> mixed = {classify(ball, c, {kSize, kSize}, p, 2),
                                        classify(inner, c, {kSize, kSize}, p, 0),
                                        classify(outer, c, {kSize, kSize}, unmade_p, 1)};
  const Image all_made = renderer.render(made, c, {1, 1, 1, 1});
  expect_same_picture(all_made, renderer.render(mixed, c, {1, 1, 1, 1}), "mixed frame");
  EXPECT_GT(std::count(all_made.object.begin(), all_made.object.end(), 3u), 2000)
      << "the polygon object shows";

  // Storage buffers bound 64 kB at a time: the points are drawn in pieces of about 5000.
  ::setenv("FABRICA_GL_STORAGE_BYTES", "65536", 1);
  OffscreenRenderer pieces(kSize, kSize, /*layers=*/true);
  ::unsetenv("FABRICA_GL_STORAGE_BYTES");
  const std::vector<ViewDisks> unmade = {classify(inner, c, {kSize, kSize}, unmade_p, 0),
                                         classify(outer, c, {kSize, kSize}, unmade_p, 1)};
  expect_same_picture(renderer.render({made[1], made[2]}, c, {1, 1, 1, 1}),
                      pieces.render(unmade, c, {1, 1, 1, 1}), "in pieces");
}

}  // namespace
}  // namespace fabrica::gl
