// The shell C = S - erode(S) equals, voxel for voxel, ITK's BinaryErodeImageFilter (3x3x3
// box, boundary not foreground) followed by a subtraction.
#include <gtest/gtest.h>

#include "fabrica/extract/surface.h"
#include "itk_support.h"
#include "phantoms.h"

namespace fabrica::test {
namespace {

class ShellTest : public ::testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() { phantoms_ = new std::vector<Phantom>(all_phantoms()); }
  static void TearDownTestSuite() { delete phantoms_; }
  static std::vector<Phantom>* phantoms_;
};
std::vector<Phantom>* ShellTest::phantoms_ = nullptr;

TEST_P(ShellTest, EqualsItkErodeAndSubtract) {
  const Phantom& p = (*phantoms_)[GetParam()];
  LabelSets sets;
  sets.add(1, 0);
  auto ours = shell_voxels(p.labels, p.grid, sets);
  auto theirs = itk_shell(p.labels, p.grid, 1);
  ASSERT_FALSE(theirs.empty()) << p.name;
  EXPECT_EQ(ours[0], theirs) << p.name;
}

INSTANTIATE_TEST_SUITE_P(Phantoms, ShellTest, ::testing::Range(0, 5));

TEST(Shell, VoxelsOnTheVolumeBorderAreSurface) {
  Grid g = centred_grid({6, 5, 4}, glm::dvec3(1));
  std::vector<std::int32_t> full(g.voxels(), 1);
  LabelSets sets;
  sets.add(1, 0);
  auto ours = shell_voxels(full, g, sets);
  EXPECT_EQ(ours[0], itk_shell(full, g, 1));
  // Everything but the 4 x 3 x 2 interior.
  EXPECT_EQ(ours[0].size(), static_cast<std::size_t>(6 * 5 * 4 - 4 * 3 * 2));
}

TEST(Shell, TouchingLabelsEachMatchItkAndTheirUnionIsOneMask) {
  Phantom s = sphere(10);
  std::vector<std::int32_t> two = s.labels;
  for (std::int64_t k = 0; k < s.grid.size[2]; ++k)
    for (std::int64_t j = 0; j < s.grid.size[1]; ++j)
      for (std::int64_t i = 0; i < s.grid.size[0] / 2; ++i) {
        auto n = i + s.grid.size[0] * (j + s.grid.size[1] * k);
        if (two[n]) two[n] = 2;
      }
  LabelSets each;
  each.add(1, 0);
  each.add(2, 1);
  auto ours = shell_voxels(two, s.grid, each);
  EXPECT_EQ(ours[0], itk_shell(two, s.grid, 1));
  EXPECT_EQ(ours[1], itk_shell(two, s.grid, 2));

  LabelSets both;
  both.add(1, 0);
  both.add(2, 0);
  EXPECT_EQ(shell_voxels(two, s.grid, both)[0], itk_shell(s.labels, s.grid, 1));
}

}  // namespace
}  // namespace fabrica::test
