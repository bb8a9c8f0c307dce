#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "fabrica/extract/subsample.h"
#include "fabrica/extract/surface.h"
#include "phantoms.h"

namespace fabrica::test {
namespace {

TEST(Subsample, KeepsAtMostOnePointPerCellAndCoversEveryOccupiedCell) {
  Phantom p = sphere(15);
  LabelSets sets;
  sets.add(1, 0);
  PointSet dense = std::move(surface_points(p.labels, p.grid, sets)[0]);
  const double cell = 3.0;
  PointSet sparse = subsample(dense, cell);
  auto key = [&](const glm::vec3& x) {
    return std::array<long, 3>{long(std::floor(x.x / cell)), long(std::floor(x.y / cell)),
                               long(std::floor(x.z / cell))};
  };
  std::set<std::array<long, 3>> occupied, kept;
  for (const auto& x : dense.positions) occupied.insert(key(x));
  for (const auto& x : sparse.positions)
    EXPECT_TRUE(kept.insert(key(x)).second) << "two points in one cell";
  EXPECT_EQ(kept, occupied);
  EXPECT_FLOAT_EQ(sparse.spacing, 3.0f);
  EXPECT_EQ(sparse.normals.size(), sparse.size());
  EXPECT_LT(sparse.size(), dense.size() / 4);
}

}  // namespace
}  // namespace fabrica::test
