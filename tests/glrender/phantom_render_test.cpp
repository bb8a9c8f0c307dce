// Analytic phantoms through extract and render, against the exact contour of the same view:
// issue 3's acceptance tests for line quality, at 1024 x 1024.
//
// What a binary mask can resolve sets the scale. Where the surface runs nearly parallel to a
// voxel plane the mask is one flat terrace, and its 0.5 level strays up to half a voxel from the
// true surface; the tests therefore draw about 2.7 pixels per voxel, where that stays inside the
// 1.5 px tolerance. The silhouette band, |n.v| <= T_sil, lies on screen within rho (T_sil +
// delta)^2 / 2 of the contour (rho the contour's radius of curvature in pixels, delta the normal
// error), so a thin line on a large smooth object asks for a small T_sil and smooth normals:
// T_sil = 0.04 and sigma = 2 mm (--smooth 2), the 1.5 px line width given by the silhouette pen
// (silhouette.width, 2 px). FABRICA_TEST_IMAGES=DIR keeps the images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <glm/geometric.hpp>
#include <string>

#include "../extract/phantoms.h"
#include "../illustrate/cameras.h"
#include "fabrica/extract/surface.h"
#include "fabrica/glrender/offscreen.h"
#include "phantom_images.h"

namespace fabrica::gl {
namespace {

constexpr int kSize = test::kPhantomImageSize;

struct Metrics {
  double recall = 0, precision = 0, iou = 0;
};

// `inside(x, z)`: whether world (x, z) lies inside the exact projection (orthographic along +y);
// the contour is where that changes. Ink is dark, the object mid-grey, the background white.
Metrics measure(const Image& im, double height_mm,
                const std::function<bool(double, double)>& inside) {
  const double s = height_mm / kSize;
  auto world = [&](int x, int y) {
    return std::pair{(x + 0.5 - kSize / 2.0) * s, -(y + 0.5 - kSize / 2.0) * s};
  };
  std::vector<std::uint8_t> truth(kSize * kSize), ink(kSize * kSize), drawn(kSize * kSize);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      auto [wx, wz] = world(x, y);
      truth[y * kSize + x] = inside(wx, wz);
      const std::uint8_t v = im.pixel(x, y)[0];
      ink[y * kSize + x] = v < 60;
      drawn[y * kSize + x] = v < 250;
    }
  // Contour pixels: inside pixels with an outside 4-neighbour.
  auto contour = [&](int x, int y) {
    if (!truth[y * kSize + x]) return false;
    return !truth[y * kSize + x - 1] || !truth[y * kSize + x + 1] || !truth[(y - 1) * kSize + x] ||
           !truth[(y + 1) * kSize + x];
  };
  std::vector<std::pair<int, int>> edge;
  for (int y = 1; y + 1 < kSize; ++y)
    for (int x = 1; x + 1 < kSize; ++x)
      if (contour(x, y)) edge.emplace_back(x, y);
  // Distance transform would be cleaner; a 2-pixel window is all the tolerance needs.
  std::vector<std::uint8_t> near_contour(kSize * kSize, 0), near_ink(kSize * kSize, 0);
  auto stamp = [&](std::vector<std::uint8_t>& m, int x, int y) {
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        if (dx * dx + dy * dy <= 2.25 && x + dx >= 0 && y + dy >= 0 && x + dx < kSize &&
            y + dy < kSize)
          m[(y + dy) * kSize + x + dx] = 1;
  };
  for (auto [x, y] : edge) stamp(near_contour, x, y);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      if (ink[y * kSize + x]) stamp(near_ink, x, y);
  Metrics m;
  std::size_t found = 0, ink_total = 0, ink_good = 0, both = 0, either = 0;
  for (auto [x, y] : edge) found += near_ink[y * kSize + x];
  for (int n = 0; n < kSize * kSize; ++n) {
    if (ink[n]) ++ink_total, ink_good += near_contour[n];
    both += truth[n] && drawn[n];
    either += truth[n] || drawn[n];
  }
  m.recall = double(found) / std::max<std::size_t>(1, edge.size());
  m.precision = double(ink_good) / std::max<std::size_t>(1, ink_total);
  m.iou = double(both) / std::max<std::size_t>(1, either);
  return m;
}

struct LineSetup {
  double t_sil = 0.04, smooth_mm = 2.0, shift = 0.1;
};

Camera looking_along_y(double height_mm) { return test::along_y(height_mm); }

PointSet extract(const test::Phantom& p, double smooth_mm) {
  LabelSets sets;
  sets.add(1, 0);
  SurfaceOptions o;
  o.smooth_mm = smooth_mm;
  return std::move(surface_points(p.labels, p.grid, sets, o)[0]);
}

DiskParams params(const LineSetup& s) {
  DiskParams d;
  d.object_colour = {0.5f, 0.5f, 0.5f, 1};
  d.halftone = false;
  d.silhouette_threshold = s.t_sil;
  d.silhouette_shift = s.shift;
  return d;
}

Image render(const ViewDisks& disks, const Camera& c, const std::string& name) {
  return test::render_phantom_image(disks, c, name);
}

Image render_phantom(const test::Phantom& p, double height_mm, const LineSetup& s = {}) {
  const Camera c = looking_along_y(height_mm);
  return render(classify(extract(p, s.smooth_mm), c, {kSize, kSize}, params(s)), c, p.name);
}

// The issue's bounds, with the figures recorded in the test report.
void expect_issue_line_quality(const Metrics& m) {
  ::testing::Test::RecordProperty("recall", std::to_string(m.recall));
  ::testing::Test::RecordProperty("precision", std::to_string(m.precision));
  ::testing::Test::RecordProperty("iou", std::to_string(m.iou));
  EXPECT_GE(m.recall, 0.98);
  EXPECT_GE(m.precision, 0.95);
  EXPECT_GE(m.iou, 0.99);
}

TEST(PhantomRender, SphereContourAndMaskMatchTheExactProjection) {
  const double r = 150;  // voxels of 1 mm: 2.7 px per voxel
  test::Phantom p = test::sphere(r);
  Image im = render_phantom(p, 2.5 * r);
  Metrics m = measure(im, 2.5 * r, [&](double x, double z) { return x * x + z * z <= r * r; });
  expect_issue_line_quality(m);
}

TEST(PhantomRender, AnisotropicEllipsoidContourAndMaskMatchTheExactProjection) {
  const glm::dvec3 a(70, 40, 45);
  test::Phantom p = test::ellipsoid(a, glm::dvec3(0.5, 0.5, 0.75));  // CT-like thicker slices
  Image im = render_phantom(p, 2.2 * a.x);
  Metrics m = measure(im, 2.2 * a.x, [&](double x, double z) {
    return (x / a.x) * (x / a.x) + (z / a.z) * (z / a.z) <= 1;
  });
  expect_issue_line_quality(m);
}

// Without the pen width, a silhouette disk seen edge-on covers no pixels and the line breaks up:
// the same sphere drawn with a vanishing width loses most of its contour.
TEST(PhantomRender, ThePenWidthIsWhatKeepsEdgeOnDisksVisible) {
  const double r = 150;
  test::Phantom p = test::sphere(r);
  const Camera c = looking_along_y(2.5 * r);
  DiskParams d = params({});
  d.silhouette_width = 0.01;
  Image im = render(classify(extract(p, 2.0), c, {kSize, kSize}, d), c, "sphere_no_pen");
  Metrics m = measure(im, 2.5 * r, [&](double x, double z) { return x * x + z * z <= r * r; });
  EXPECT_LT(m.recall, 0.5);
}

// A torus seen from 30 degrees above its plane: the far side of the hole's rim and the inner
// rim behind the near tube are contours that the tube hides. Not one pixel of them may be ink,
// and every silhouette disk there must be classified hidden, for the exporters.
TEST(PhantomRender, TorusHiddenInnerContourGetsNoInk) {
  const double R = 100, r = 40;  // voxels of 1 mm
  test::Phantom p = test::torus(R, r);
  const double pi = 3.14159265358979323846, tilt = 30 * pi / 180;
  const glm::dvec3 toward_eye(0, -std::cos(tilt), std::sin(tilt));
  Camera c;
  c.eye = 1000.0 * toward_eye;
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.projection = Projection::orthographic;
  c.height_mm = 2.4 * (R + r);
  const glm::dvec3 d = -toward_eye, right = glm::normalize(glm::cross(d, c.up)),
                   up = glm::cross(right, d);
  auto implicit = [&](const glm::dvec3& x) {  // < 0 inside the tube
    const double q = std::hypot(x.x, x.y) - R;
    return q * q + x.z * x.z - r * r;
  };
  auto to_pixel = [&](const glm::dvec3& x) {
    const double s = kSize / c.height_mm;
    return glm::dvec2(kSize / 2.0 + glm::dot(x, right) * s, kSize / 2.0 - glm::dot(x, up) * s);
  };
  // The exact contour, N . d = 0, and whether the tube hides each point from the eye.
  std::vector<glm::dvec2> hidden, visible;
  for (int k = 0; k < 20000; ++k) {
    const double u = 2 * pi * k / 20000;
    // N = (cos v cos u, cos v sin u, sin v); N . d = 0 gives tan v = (d.x cos u + d.y sin u) /
    // -d.z.
    const double v0 = std::atan2(d.x * std::cos(u) + d.y * std::sin(u), -d.z);
    for (double v : {v0, v0 + pi}) {
      const glm::dvec3 x((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
                         r * std::sin(v));
      bool occluded = false;
      for (double t = 0.5; t < 4 * (R + r) && !occluded; t += 0.05)
        occluded = implicit(x + t * toward_eye) < 0;
      (occluded ? hidden : visible).push_back(to_pixel(x));
    }
  }
  ASSERT_GT(hidden.size(), 1000u);
  ASSERT_GT(visible.size(), 1000u);

  const LineSetup s{.t_sil = 0.1};
  ViewDisks disks = classify(extract(p, s.smooth_mm), c, {kSize, kSize}, params(s));
  Image im = render(disks, c, "torus_30deg");

  // Hidden contour pixels at least 4 px from any visible contour (where the two meet, the
  // visible line is rightly there).
  std::vector<std::uint8_t> near_visible(kSize * kSize, 0);
  for (const auto& q : visible)
    for (int dy = -4; dy <= 4; ++dy)
      for (int dx = -4; dx <= 4; ++dx) {
        const int x = int(q.x) + dx, y = int(q.y) + dy;
        if (x >= 0 && y >= 0 && x < kSize && y < kSize && dx * dx + dy * dy <= 16)
          near_visible[y * kSize + x] = 1;
      }
  std::size_t checked = 0, inked = 0;
  for (const auto& q : hidden) {
    const int x = int(q.x), y = int(q.y);
    if (x < 0 || y < 0 || x >= kSize || y >= kSize || near_visible[y * kSize + x]) continue;
    ++checked;
    inked += im.pixel(x, y)[0] < 96;  // darker than the object's grey: ink showing through
  }
  RecordProperty("hidden_contour_pixels_checked", std::to_string(checked));
  EXPECT_GT(checked, 500u);
  EXPECT_EQ(inked, 0u);
  // The visible contour is drawn.
  std::size_t drawn = 0, shown = 0;
  for (const auto& q : visible) {
    const int x = int(q.x), y = int(q.y);
    if (x < 2 || y < 2 || x >= kSize - 2 || y >= kSize - 2) continue;
    ++shown;
    bool ink = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) ink |= im.pixel(x + dx, y + dy)[0] < 60;
    drawn += ink;
  }
  EXPECT_GE(double(drawn) / shown, 0.98);
  // And classify() agrees with the exact answer: a silhouette disk whose line of sight runs
  // at least 1 mm deep through the tube is hidden; one whose line of sight never enters it is
  // visible (disks in between, grazing their own tube, are not judged).
  auto signed_distance = [&](const glm::dvec3& x) {
    return std::hypot(std::hypot(x.x, x.y) - R, x.z) - r;
  };
  std::size_t hidden_disks = 0, leaked = 0, clear_disks = 0, shown_disks = 0;
  for (std::size_t k = 0; k < disks.silhouettes.size(); ++k) {
    const glm::dvec3 x(disks.silhouettes[k].centre);
    double deepest = 1e30, nearest = 1e30;
    for (double t = 0.5; t < 4 * (R + r); t += 0.1) {
      const double sd = signed_distance(x + t * toward_eye);
      nearest = std::min(nearest, sd);
      if (t >= 3) deepest = std::min(deepest, sd);
    }
    if (deepest < -1.0) {
      ++hidden_disks;
      leaked += disks.silhouette_visible[k];
    } else if (nearest > 0) {
      ++clear_disks;
      shown_disks += disks.silhouette_visible[k];
    }
  }
  RecordProperty("hidden_silhouette_disks", std::to_string(hidden_disks));
  RecordProperty("visible_silhouette_disks_shown",
                 std::to_string(shown_disks) + " of " + std::to_string(clear_disks));
  EXPECT_GT(hidden_disks, 1000u);
  EXPECT_EQ(leaked, 0u);
  EXPECT_GE(double(shown_disks) / clear_disks, 0.99) << shown_disks << " of " << clear_disks;
}

}  // namespace
}  // namespace fabrica::gl
