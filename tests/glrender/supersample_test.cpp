// Supersampling (render_image's `supersample`, fabrica render's --supersample): k x k renderer
// pixels a picture pixel, each 4x multisampled, averaged. Against the exact coverage of disks
// facing the camera, it must be nearer than 4x multisampling alone; it must keep the pens'
// width in the picture's pixels, tile like the whole image, and give each pixel's nearest
// depth and object.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../illustrate/sphere_points.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica::gl {
namespace {

constexpr int kSize = 200;
constexpr double kHeightMm = 50;  // 4 pixels per millimetre

Camera ortho_along_y() {
  Camera c;
  c.eye = {0, -300, 0};
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.projection = Projection::orthographic;
  c.height_mm = kHeightMm;
  return c;
}

// Black halftone disks facing the camera on white, apart from each other, with radii of 0.6 to
// 3 pixels: where 4 samples a pixel miss most.
std::vector<Disk> small_disks(int n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-22, 22), rad(0.15, 0.75);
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
      apart = apart && glm::distance(o.centre, d.centre) > o.radius + d.radius + 0.6f;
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

std::size_t inked(const Image& im) {
  std::size_t n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += im.pixel(x, y)[0] < 128;
  return n;
}

ViewDisks sphere(const Camera& c) {
  DiskParams p;
  p.object_colour = {0.8f, 0.3f, 0.2f, 1};
  p.halftone = false;
  return classify(test::fibonacci_sphere({0, 0, 0}, 15, 20000), c, {kSize, kSize}, p);
}

// The pen is given in the picture's pixels: drawn k times wider in the renderer's, the contour
// keeps its width (with a pen left as it was, it would come out half as wide at k = 2).
TEST(Supersample, LinesKeepTheirWidth) {
  const Camera c = ortho_along_y();
  const std::vector<ViewDisks> layers = {sphere(c)};
  const glm::vec4 white(1, 1, 1, 1);
  const double one = double(inked(render_image(layers, c, white, kSize, kSize)));
  ASSERT_GT(one, 500);
  for (int k : {2, 3}) {
    const double many =
        double(inked(render_image(layers, c, white, kSize, kSize, {}, kTileSize, false, k)));
    EXPECT_NEAR(many / one, 1.0, 0.05) << "k = " << k;
  }
}

// Tiles of a supersampled image (60 picture pixels, 120 renderer pixels a side) add up to the
// image drawn whole, layers included.
TEST(Supersample, TilesMatchTheImageDrawnWhole) {
  const Camera c = ortho_along_y();
  const std::vector<ViewDisks> layers = {sphere(c)};
  const glm::vec4 white(1, 1, 1, 1);
  const Image whole = render_image(layers, c, white, kSize, kSize, {}, kTileSize, true, 2);
  const Image tiled = render_image(layers, c, white, kSize, kSize, {}, 120, true, 2);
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
  const std::vector<ViewDisks> layers = {sphere(c)};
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
