// Analytic phantoms through extract and render, against the exact contour of the same view.
//
// These are issue 3's acceptance tests for line quality and they do not pass yet, so they are
// DISABLED_ rather than loosened. Measured at 1024 x 1024 (run with
// --gtest_also_run_disabled_tests; FABRICA_TEST_IMAGES=DIR keeps the images): sphere r = 60
// voxels, T_sil = 0.1: contour recall 0.74, ink precision 0.56, mask IoU 0.990; ellipsoid
// 70 x 40 x 45 mm: 0.65, 0.59, 0.985. Voxel-spaced silhouette disks seen edge-on leave gaps in
// the line at this zoom, and the band of |n.v| <= T_sil is wider than 1.5 px; the mask is
// right. Making the line continuous and thin at any zoom is the work these tests wait for.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>

#include "../extract/phantoms.h"
#include "fabrica/extract/surface.h"
#include "fabrica/glrender/offscreen.h"

namespace fabrica::gl {
namespace {

constexpr int kSize = 1024;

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

Image render_phantom(const test::Phantom& p, double height_mm, double t_sil) {
  LabelSets sets;
  sets.add(1, 0);
  PointSet pts = std::move(surface_points(p.labels, p.grid, sets)[0]);
  Camera c;
  c.eye = {0, -1000, 0};
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.projection = Projection::orthographic;
  c.height_mm = height_mm;
  DiskParams d;
  d.object_colour = {0.5f, 0.5f, 0.5f, 1};
  d.halftone = false;
  d.silhouette_threshold = t_sil;
  OffscreenRenderer r(kSize, kSize);
  Image im = r.render({classify(pts, c, {kSize, kSize}, d)}, c, {1, 1, 1, 1});
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    write_png(im, std::filesystem::path(keep) / (p.name + "_1024.png"));
  return im;
}

TEST(PhantomRender, DISABLED_SphereContourAndMaskMatchTheExactProjection) {
  const double r = 60;
  test::Phantom p = test::sphere(r);
  Image im = render_phantom(p, 2.5 * r, 0.1);
  Metrics m = measure(im, 2.5 * r, [&](double x, double z) { return x * x + z * z <= r * r; });
  std::printf("sphere r=%g: contour recall %.4f, ink precision %.4f, mask IoU %.4f\n", r, m.recall,
              m.precision, m.iou);
  EXPECT_GE(m.recall, 0.98);
  EXPECT_GE(m.precision, 0.95);
  EXPECT_GE(m.iou, 0.99);
}

TEST(PhantomRender, DISABLED_EllipsoidContourAndMaskMatchTheExactProjection) {
  const glm::dvec3 a(70, 40, 45);
  test::Phantom p = test::ellipsoid(a, glm::dvec3(1.0, 1.0, 1.5));
  Image im = render_phantom(p, 2.2 * a.x, 0.1);
  Metrics m = measure(im, 2.2 * a.x, [&](double x, double z) {
    return (x / a.x) * (x / a.x) + (z / a.z) * (z / a.z) <= 1;
  });
  std::printf("ellipsoid %g x %g x %g: contour recall %.4f, ink precision %.4f, mask IoU %.4f\n",
              a.x, a.y, a.z, m.recall, m.precision, m.iou);
  EXPECT_GE(m.recall, 0.98);
  EXPECT_GE(m.precision, 0.95);
  EXPECT_GE(m.iou, 0.99);
}

}  // namespace
}  // namespace fabrica::gl
