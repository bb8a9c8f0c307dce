// Real data: the AAL atlas from Debian's mricron-data, with its label names.
#include <gtest/gtest.h>

#include "fabrica/extract/selection.h"
#include "fabrica/extract/surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica::test {
namespace {

class Aal : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    aal_ = new LabelVolume(read_label_volume(FABRICA_AAL));
    counts_ = new std::map<std::int32_t, std::int64_t>(label_counts(aal_->labels));
  }
  static void TearDownTestSuite() {
    delete aal_;
    delete counts_;
  }
  static PointSet select(const std::vector<std::string>& labels) {
    Selection s;
    s.labels = labels;
    LabelSets sets;
    resolve(s, *aal_, *counts_, sets);
    return std::move(surface_points(aal_->labels, aal_->grid, sets)[0]);
  }
  static LabelVolume* aal_;
  static std::map<std::int32_t, std::int64_t>* counts_;
};
LabelVolume* Aal::aal_ = nullptr;
std::map<std::int32_t, std::int64_t>* Aal::counts_ = nullptr;

TEST_F(Aal, HasItsLabelTableAnd116Structures) {
  ASSERT_TRUE(aal_->table);
  EXPECT_EQ(aal_->table->names.size(), 116u);
  EXPECT_EQ(counts_->size(), 117u);  // with background
  EXPECT_EQ(aal_->grid.orientation(), "RAS");
}

TEST_F(Aal, ALabelByNameGivesTheSamePointsAsItsNumber) {
  PointSet by_name = select({"Hippocampus_L"});
  PointSet by_number = select({"37"});
  ASSERT_GT(by_name.size(), 1000u);
  EXPECT_EQ(by_name.positions, by_number.positions);
  EXPECT_EQ(by_name.normals, by_number.normals);
}

TEST_F(Aal, LeftStructuresLieAtNegativeXInRas) {
  // MNI space is RAS: the left hippocampus has x < 0, the right x > 0.
  Bounds left = select({"Hippocampus_L"}).bounds(), right = select({"Hippocampus_R"}).bounds();
  EXPECT_LT(left.hi.x, 0.0f);
  EXPECT_GT(right.lo.x, 0.0f);
}

TEST_F(Aal, AllLabelsInOnePassEqualThePerLabelRuns) {
  Selection all;
  all.all_labels = true;
  LabelSets sets;
  auto structures = resolve(all, *aal_, *counts_, sets);
  ASSERT_EQ(structures.size(), 116u);
  auto together = surface_points(aal_->labels, aal_->grid, sets);
  ASSERT_EQ(together.size(), 116u);
  for (std::size_t n = 0; n < structures.size(); ++n) {
    LabelSets one;
    one.add(structures[n].labels[0], 0);
    PointSet alone = std::move(surface_points(aal_->labels, aal_->grid, one)[0]);
    ASSERT_EQ(together[n].size(), alone.size()) << structures[n].name;
    EXPECT_EQ(together[n].positions, alone.positions) << structures[n].name;
  }
}

TEST_F(Aal, UnknownNamesListNearOnes) {
  try {
    select({"Hipocampus_L"});
    FAIL();
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("Hippocampus_L"), std::string::npos) << m;
    EXPECT_NE(m.find("aal.nii.gz"), std::string::npos) << m;
  }
  EXPECT_THROW(select({"200"}), Error);  // no voxels
}

TEST_F(Aal, AUnionOfLabelsIsOneStructure) {
  PointSet both = select({"Hippocampus_L", "ParaHippocampal_L"});
  PointSet a = select({"Hippocampus_L"}), b = select({"ParaHippocampal_L"});
  // Where the two touch, the shared boundary is interior to the union.
  EXPECT_LT(both.size(), a.size() + b.size());
  EXPECT_GT(both.size(), std::max(a.size(), b.size()));
}

}  // namespace
}  // namespace fabrica::test
