#include "compare.h"

#include "../illustrate/meshes.h"
#include "fabrica/illustrate/polygons.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "../illustrate/cameras.h"
#include "fabrica/extract/surface.h"

namespace fabrica::test {

PointSet extract(const Phantom& p) {
  LabelSets sets;
  sets.add(1, 0);
  return std::move(surface_points(p.labels, p.grid, sets)[0]);
}

std::size_t count(const std::vector<std::uint8_t>& mask) {
  return static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1));
}

void expect_drawn(const Masks& a, const Masks& b) {
  EXPECT_GT(count(a.object), a.object.size() / 20);
  EXPECT_GT(count(b.object), b.object.size() / 20);
  EXPECT_GT(count(a.ink), a.ink.size() / 1000);
  EXPECT_GT(count(b.ink), b.ink.size() / 1000);
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// See compare.h.
void expect_flat_colours_agree(const Rgba& a, const Rgba& b) {
  std::size_t flat = 0, agree = 0;
  for (int y = 2; y + 2 < a.height; ++y)
    for (int x = 2; x + 2 < a.width; ++x) {
      const std::uint8_t* c = a.at(x, y);
      bool uniform = true;
      for (int dy = -2; dy <= 2 && uniform; ++dy)
        for (int dx = -2; dx <= 2 && uniform; ++dx)
          uniform = std::equal(c, c + 3, a.at(x + dx, y + dy));
      if (!uniform || (c[0] == 255 && c[1] == 255 && c[2] == 255)) continue;
      ++flat;
      const std::uint8_t* d = b.at(x, y);
      agree +=
          std::abs(c[0] - d[0]) <= 2 && std::abs(c[1] - d[1]) <= 2 && std::abs(c[2] - d[2]) <= 2;
    }
  ASSERT_GT(flat, 1000u);
  EXPECT_GE(double(agree) / flat, 0.995) << agree << " of " << flat << " flat pixels agree";
}

ViewDisks two_disks() {
  ViewDisks l;
  Disk o;
  o.normal = {0, -1, 0};
  o.radius = 10;
  o.colour = {0.2f, 0.4f, 0.6f, 1};
  l.occluders = {o, o};
  l.occluders[1].centre.x = 5;
  return l;
}

PhantomView sphere_view(int width, int height) {
  const double r = 60;
  PhantomView v;
  v.camera = orthographic_along_y(2.5 * r);
  v.width = width;
  v.height = height;
  DiskParams d;
  const glm::vec3 blue(0.5f, 0.62f, 0.78f);  // the caudate's of scenes/brain.toml
  d.object_colour = glm::vec4(blue, 1);
  d.halftone = false;
  v.layers = {classify(extract(sphere(r)), v.camera, {width, height}, d)};
  v.palette = {glm::vec3(1), blue};
  return v;
}

PhantomView polygon_view() {
  const double r = 60;
  PhantomView v;
  v.camera = orthographic_along_y(2.5 * r);
  v.camera.eye = glm::normalize(glm::dvec3(0.3, -1, 0.4)) * 1000.0;
  v.width = v.height = 800;
  DiskParams d;
  const glm::vec3 blue(0.5f, 0.62f, 0.78f);
  d.object_colour = glm::vec4(blue, 1);
  d.halftone_intensity = 0.9;
  v.layers = {classify(icosphere(2, r), v.camera, {v.width, v.height}, d)};
  v.palette = {glm::vec3(1), blue};
  return v;
}

PhantomView ellipsoid_view() {
  const PointSet pts = extract(ellipsoid({70, 40, 45}, glm::dvec3(0.5, 0.5, 0.75)));
  PhantomView v;
  v.width = 1000;
  v.height = 750;
  v.camera = frame(AnatomicalView::anterior, pts.bounds(), double(v.width) / v.height);
  DiskParams d;
  d.object_colour = {0.784f, 0.196f, 0.118f, 1};  // the focus red of scenes/brain.toml
  v.layers = {classify(pts, v.camera, {v.width, v.height}, d)};
  v.palette = {glm::vec3(1), glm::vec3(d.object_colour)};
  return v;
}

Camera orthographic_along_y(double height_mm) { return test::along_y(height_mm); }

std::vector<std::uint8_t> drawn(const Rgba& im) {
  std::vector<std::uint8_t> m(std::size_t(im.width) * im.height);
  for (std::size_t i = 0; i < m.size(); ++i)
    m[i] = std::min({im.px[4 * i], im.px[4 * i + 1], im.px[4 * i + 2]}) < 249;
  return m;
}

double mean_difference(const Rgba& a, const Rgba& b, const std::vector<std::uint8_t>& where) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < where.size(); ++i) {
    if (!where[i]) continue;
    for (int c = 0; c < 3; ++c) sum += std::abs(int(a.px[4 * i + c]) - int(b.px[4 * i + c]));
    n += 3;
  }
  return n ? sum / double(n) : 0;
}

}  // namespace fabrica::test
