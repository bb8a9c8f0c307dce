// Real data: the AAL atlas from Debian's mricron-data, with its label names.
#include <gtest/gtest.h>

#include "fabrica/extract/scene_objects.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/frame.h"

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

// A shell is closed (PointSet::closed): a point facing away from the eye by more than
// kHiddenFacing lies behind the surface in front of it, so classify() may cull it. Checked on
// real structures from the six views: each culled point's depth against the nearest kept
// disk at its pixel.
TEST_F(Aal, ShellPointsFacingAwayLieBehindTheSurfaceInFrontOfThem) {
  for (const char* label : {"Hippocampus_L", "Caudate_R", "Cerebelum_Crus1_L"}) {
    const PointSet s = select({label});
    ASSERT_TRUE(s.closed);
    for (AnatomicalView view :
         {AnatomicalView::anterior, AnatomicalView::posterior, AnatomicalView::left,
          AnatomicalView::right, AnatomicalView::superior, AnatomicalView::inferior}) {
      const Viewport vp{600, 600};
      const Camera c = frame(view, s.bounds(), vp.aspect());
      DiskParams p;
      p.cull_back_faces = true;
      const ViewDisks v = classify(s, c, vp, p);
      std::vector<const Disk*> kept;
      for (const auto* set : {&v.occluders, &v.silhouettes})
        for (const Disk& d : *set) kept.push_back(&d);
      const DiskRaster r = rasterise(kept, c, vp);
      std::size_t culled = 0, in_front = 0, uncovered = 0;
      for (std::size_t k = 0; k < s.size(); ++k) {
        const glm::dvec3 x(s.positions[k]);
        if (glm::dot(glm::dvec3(s.normals[k]), c.view_direction(x)) <= kHiddenFacing) continue;
        ++culled;
        double px = 0, py = 0, depth = 0;
        ASSERT_TRUE(project(c, vp, x, px, py, depth));
        const int i = int(px), j = int(py);
        ASSERT_TRUE(i >= 0 && j >= 0 && i < vp.width && j < vp.height);
        // Behind the nearest kept disk there, by more than a voxel's half diagonal less.
        const float nearest = r.depth[std::size_t(j) * vp.width + i];
        uncovered += std::isinf(nearest);
        in_front += depth < nearest - 0.5 * s.spacing;
      }
      EXPECT_EQ(culled, v.culled);
      EXPECT_GT(culled, s.size() / 5) << label << " " << to_string(view);
      // A few lie at the outline of thin parts, past every kept disk (measured at most 8 of
      // 2846, 0.3%, nearly all with no disk at their pixel): culled, the outline is that much
      // thinner there (docs/scene-format.md says so).
      EXPECT_LE(in_front, culled / 200)
          << label << " " << to_string(view) << ": " << in_front << " of " << culled
          << " culled points in front of the surface, " << uncovered << " where no disk is";
    }
  }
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

TEST_F(Aal, AUnionOfLabelsIsTheStructureOfTheirMergedMask) {
  PointSet both = select({"Hippocampus_L", "ParaHippocampal_L"});
  // The same union, made by hand: both labels recoded to one value in a copy of the atlas.
  const std::int32_t a = static_cast<std::int32_t>(*aal_->table->find("Hippocampus_L"));
  const std::int32_t b = static_cast<std::int32_t>(*aal_->table->find("ParaHippocampal_L"));
  std::vector<std::int32_t> merged = aal_->labels;
  for (auto& l : merged)
    if (l == b) l = a;
  LabelSets one;
  one.add(a, 0);
  PointSet expected = std::move(surface_points(merged, aal_->grid, one)[0]);
  EXPECT_EQ(both.positions, expected.positions);
  EXPECT_EQ(both.normals, expected.normals);
  EXPECT_LT(both.size(), select({"Hippocampus_L"}).size() + select({"ParaHippocampal_L"}).size());
}

TEST_F(Aal, AnteriorAndSuperiorStructuresLieAtLargerYAndZ) {
  auto centroid = [](const PointSet& p) {
    glm::dvec3 c(0);
    for (const auto& x : p.positions) c += glm::dvec3(x);
    return c / double(p.size());
  };
  // RAS: +y anterior (frontal before occipital), +z superior (parietal above cerebellum).
  EXPECT_GT(centroid(select({"Frontal_Sup_L"})).y, centroid(select({"Occipital_Sup_L"})).y + 50);
  EXPECT_GT(centroid(select({"Parietal_Sup_L"})).z, centroid(select({"Cerebelum_8_L"})).z + 60);
}

// AAL's colours come from MRIcron's aal.nii.lut beside it (the .txt table has none): an object
// with no colour of its own takes its first label's; one with a colour keeps it.
TEST(AalColours, AnObjectWithoutAColourTakesItsLabelsFromTheLut) {
  const auto table = label_table_beside(FABRICA_AAL);
  ASSERT_TRUE(table);
  EXPECT_EQ(table->colours.size(), table->names.size());
  // MRIcron colours each left and right pair alike; not every label alike.
  EXPECT_EQ(*table->colour_of(*table->find("Hippocampus_L")),
            *table->colour_of(*table->find("Hippocampus_R")));
  EXPECT_NE(*table->colour_of(*table->find("Hippocampus_L")),
            *table->colour_of(*table->find("Frontal_Mid_L")));
  SceneVolumes volumes;
  ObjectSpec o;
  o.name = "hippocampi";
  o.source = FABRICA_AAL;
  o.labels = {"Hippocampus_R", "Hippocampus_L"};
  o.color_from_labels = true;
  o.color.a = 0.5f;
  const std::optional<glm::vec3> label = volumes.geometry(o).label_colour;
  const auto& rgb = *table->colour_of(*table->find("Hippocampus_R"));
  ASSERT_TRUE(label);
  EXPECT_EQ(drawn_object(o, label).color,
            glm::vec4(rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f, 0.5f));
  ObjectSpec kept = o;
  kept.color_from_labels = false;
  kept.color = {0.1f, 0.2f, 0.3f, 1};
  EXPECT_EQ(drawn_object(kept, volumes.geometry(kept).label_colour).color,
            glm::vec4(0.1f, 0.2f, 0.3f, 1));
}

}  // namespace
}  // namespace fabrica::test
