// Surface points lie on the analytic surface and their normals agree with the analytic ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "fabrica/extract/surface.h"
#include "fabrica/illustrate/errors.h"
#include "phantoms.h"

namespace fabrica::test {
namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

PointSet extract(const Phantom& p, SurfaceOptions o = {}) {
  LabelSets sets;
  sets.add(1, 0);
  return std::move(surface_points(p.labels, p.grid, sets, o)[0]);
}

double angle_deg(const glm::dvec3& a, const glm::dvec3& b) {
  return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)) *
         kDegrees;
}

double mean_angular_error(const Phantom& p, const PointSet& pts) {
  double sum = 0;
  for (std::size_t n = 0; n < pts.size(); ++n)
    sum += angle_deg(pts.normals[n], p.normal(pts.positions[n]));
  return sum / pts.size();
}

class PhantomTest : public ::testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() { phantoms_ = new std::vector<Phantom>(all_phantoms()); }
  static void TearDownTestSuite() { delete phantoms_; }
  static std::vector<Phantom>* phantoms_;
};
std::vector<Phantom>* PhantomTest::phantoms_ = nullptr;

TEST_P(PhantomTest, EveryPointLiesWithinHalfAVoxelDiagonalOfTheSurface) {
  const Phantom& p = (*phantoms_)[GetParam()];
  PointSet pts = extract(p);
  ASSERT_GT(pts.size(), 100u);
  const double tolerance = 0.5 * glm::length(p.grid.spacing);
  double worst = 0;
  for (const auto& x : pts.positions) worst = std::max(worst, p.distance(x));
  EXPECT_LE(worst, tolerance) << p.name;
  RecordProperty("worst_distance_mm", std::to_string(worst));
}

TEST_P(PhantomTest, NormalsAgreeWithTheAnalyticNormals) {
  const Phantom& p = (*phantoms_)[GetParam()];
  PointSet pts = extract(p);
  double mean = mean_angular_error(p, pts);
  std::size_t flipped = 0;
  for (std::size_t n = 0; n < pts.size(); ++n)
    flipped += glm::dot(glm::dvec3(pts.normals[n]), p.normal(pts.positions[n])) < 0;
  EXPECT_LT(mean, 6.0) << p.name;
  EXPECT_EQ(flipped, 0u) << p.name << ": normals pointing inward";
  for (const auto& n : pts.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
}

INSTANTIATE_TEST_SUITE_P(Phantoms, PhantomTest, ::testing::Range(0, 5));

TEST(Normals, SmoothedBeatsTheRawBinaryGradientThreefoldOnASphereOfRadius20) {
  Phantom p = sphere(20);
  SurfaceOptions binary;
  binary.normals = NormalMethod::binary_gradient;
  const double ours = mean_angular_error(p, extract(p));
  const double raw = mean_angular_error(p, extract(p, binary));
  std::printf(
      "mean angular error on the r=20 sphere: smoothed %.3f deg, binary gradient %.3f deg "
      "(%.1fx)\n",
      ours, raw, raw / ours);
  RecordProperty("smoothed_deg", std::to_string(ours));
  RecordProperty("binary_deg", std::to_string(raw));
  EXPECT_LE(3.0 * ours, raw);
}

TEST(Normals, AnisotropicBoundsAreSpacingTimesDimensions) {
  Grid g;
  g.size = {10, 12, 7};
  g.spacing = glm::dvec3(0.7, 0.75, 2.5);
  g.origin = glm::dvec3(-3, 4, 10);
  std::vector<std::int32_t> block(g.voxels(), 1);
  LabelSets sets;
  sets.add(1, 0);
  SurfaceOptions centres;
  centres.subvoxel = false;
  PointSet pts = std::move(surface_points(block, g, sets, centres)[0]);
  Bounds b = pts.bounds();
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(b.lo[a], g.origin[a], 1e-5);
    EXPECT_NEAR(b.hi[a] - b.lo[a], (g.size[a] - 1) * g.spacing[a], 1e-5);
  }
  EXPECT_FLOAT_EQ(pts.spacing, 2.5f);

  // And the ellipsoid in anisotropic voxels spans its semi-axes in millimetres.
  Phantom e = ellipsoid(glm::dvec3(18, 12, 9), glm::dvec3(0.8, 0.8, 2.0));
  Bounds eb = extract(e).bounds();
  const glm::dvec3 axes(18, 12, 9);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(eb.hi[a], axes[a], 0.5 * glm::length(e.grid.spacing));
    EXPECT_NEAR(eb.lo[a], -axes[a], 0.5 * glm::length(e.grid.spacing));
  }
}

TEST(Normals, ARotatedDirectionMatrixRotatesThePoints) {
  Phantom e = ellipsoid(glm::dvec3(14, 9, 7), glm::dvec3(0.9, 1.0, 1.6));
  PointSet plain = extract(e);
  const glm::dmat3 r(glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(1, 2, 3))));
  const glm::dvec3 t(12.5, -40, 7);
  Phantom rotated = e;
  rotated.grid.direction = r;
  rotated.grid.origin = r * e.grid.origin + t;
  PointSet turned = extract(rotated);
  ASSERT_EQ(turned.size(), plain.size());
  for (std::size_t n = 0; n < plain.size(); ++n) {
    glm::dvec3 expect = r * glm::dvec3(plain.positions[n]) + t;
    ASSERT_LT(glm::length(glm::dvec3(turned.positions[n]) - expect), 1e-4) << n;
    ASSERT_LT(glm::length(glm::dvec3(turned.normals[n]) - r * glm::dvec3(plain.normals[n])), 1e-5)
        << n;
  }
}

TEST(Normals, AOneVoxelThinPlateHasPointsOnBothSides) {
  Phantom p = plate(24);
  PointSet pts = extract(p);
  std::size_t up = 0, down = 0;
  for (const auto& n : pts.normals) {
    up += n.z > 0.99f;
    down += n.z < -0.99f;
  }
  // Every plate voxel shows both faces; two voxels in from the rim they face straight out.
  EXPECT_EQ(pts.size(), 2u * 24u * 24u);
  EXPECT_GE(up, 20u * 20u);
  EXPECT_EQ(up, down);
}

// A shell voxel that touches the outside only at an edge or a corner sits up to a voxel diagonal
// inside; its point must still reach the surface, not stop half a diagonal short.
TEST(Normals, PointsFromCornerShellVoxelsReachTheSurface) {
  Phantom p = sphere(60);
  PointSet pts = extract(p, {});
  std::size_t far = 0;
  double worst = 0;
  for (const auto& x : pts.positions) {
    const double d = p.distance(x);
    far += d > 0.35;
    worst = std::max(worst, d);
  }
  RecordProperty("worst_distance_mm", std::to_string(worst));
  EXPECT_LE(double(far) / pts.size(), 0.01) << far << " of " << pts.size();
  EXPECT_LE(worst, 0.6);
}

// Labels 1 to `count` in cubes of `block` voxels, numbered 1 + (i + 10 j + 100 k) mod count
// for the cube at (i, j, k).
std::vector<std::int32_t> block_labels(const Grid& g, std::int64_t block, int count) {
  const std::int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  std::vector<std::int32_t> labels(g.voxels());
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i)
        labels[i + nx * (j + ny * k)] =
            1 +
            static_cast<std::int32_t>((i / block + 10 * (j / block) + 100 * (k / block)) % count);
  return labels;
}

TEST(Normals, TheResultDoesNotDependOnTheThreadCount) {
  Phantom p = torus(16, 6);
  SurfaceOptions one, two;
  one.threads = 1;
  two.threads = 3;
  PointSet a = extract(p, one), b = extract(p, two);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t n = 0; n < a.size(); ++n) {
    ASSERT_EQ(a.positions[n], b.positions[n]);
    ASSERT_EQ(a.normals[n], b.normals[n]);
  }
}

TEST(Normals, ManySetsDoNotDependOnTheThreadCount) {
  // 64 labels in 5-voxel blocks, all at once: the sets are gathered on however many threads.
  Grid g = centred_grid({40, 40, 40}, glm::dvec3(0.8, 1.0, 1.3));
  std::vector<std::int32_t> labels = block_labels(g, 5, 64);
  LabelSets all;
  for (int l = 1; l <= 64; ++l) all.add(l, l - 1);
  SurfaceOptions one, three;
  one.threads = 1;
  three.threads = 3;
  auto a = surface_points(labels, g, all, one), b = surface_points(labels, g, all, three);
  ASSERT_EQ(a.size(), 64u);
  ASSERT_EQ(b.size(), 64u);
  for (std::size_t s = 0; s < a.size(); ++s) {
    ASSERT_GT(a[s].size(), 0u) << s;
    EXPECT_EQ(a[s].positions, b[s].positions) << s;
    EXPECT_EQ(a[s].normals, b[s].normals) << s;
  }
}

TEST(Normals, ProgressIsReportedAlongTheWayAndEndsAtOne) {
  Phantom p = sphere(12);
  std::vector<double> seen;
  SurfaceOptions o;
  o.threads = 1;
  o.progress = [&](double f) { seen.push_back(f); };
  extract(p, o);
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  std::size_t partial = 0;
  for (double f : seen) partial += f > 0 && f < 1;
  EXPECT_GE(partial, 3u) << "progress only at the end";
}

TEST(Normals, MoreThan255LabelsGiveTheSamePointsAsOneLabelAtATime) {
  // 300 labels in 4-voxel blocks: all sets at once take the int32 path, one set the byte path.
  Grid g = centred_grid({40, 40, 40}, glm::dvec3(1.0, 1.2, 0.9));
  std::vector<std::int32_t> labels = block_labels(g, 4, 300);
  LabelSets all;
  for (int l = 1; l <= 300; ++l) all.add(l, l - 1);
  auto together = surface_points(labels, g, all);
  ASSERT_EQ(together.size(), 300u);
  for (int l : {1, 2, 77, 150, 299, 300}) {
    LabelSets one;
    one.add(l, 0);
    PointSet alone = std::move(surface_points(labels, g, one)[0]);
    ASSERT_GT(alone.size(), 0u) << l;
    EXPECT_EQ(together[l - 1].positions, alone.positions) << l;
    EXPECT_EQ(together[l - 1].normals, alone.normals) << l;
  }
}

TEST(Normals, SmoothingWiderThanAllowedIsAnError) {
  Phantom p = sphere(6);
  SurfaceOptions o;
  o.smooth_mm = 50;
  EXPECT_THROW(extract(p, o), Error);
}

}  // namespace
}  // namespace fabrica::test
