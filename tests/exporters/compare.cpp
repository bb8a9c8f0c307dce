#include "compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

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

Camera orthographic_along_y(double height_mm) {
  Camera c;
  c.eye = {0, -1000, 0};
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.projection = Projection::orthographic;
  c.height_mm = height_mm;
  return c;
}

}  // namespace fabrica::test
