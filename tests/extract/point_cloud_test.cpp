// Raw point clouds: normals estimated and oriented with CGAL, against the exact normals of
// analytic shapes; XYZ files read.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>
#include <random>
#include <tuple>

#include "fabrica/extract/mesh.h"
#include "fabrica/extract/point_cloud.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;

// Area-uniform points on a torus (R, r) about z, and their exact outward normals.
std::pair<PointSet, std::vector<glm::vec3>> torus(double R, double r, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  PointSet p;
  std::vector<glm::vec3> exact;
  const double pi = 3.14159265358979323846;
  while (static_cast<int>(p.size()) < n) {
    const double u = 2 * pi * unit(rng), v = 2 * pi * unit(rng);
    if (unit(rng) * (R + r) > R + r * std::cos(v)) continue;  // area element
    const glm::dvec3 nrm(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
    p.positions.emplace_back(glm::dvec3((R + r * std::cos(v)) * std::cos(u),
                                        (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)));
    exact.emplace_back(nrm);
  }
  return {std::move(p), exact};
}

TEST(PointCloud, TorusNormalsAreEstimatedAndOrientedOutward) {
  auto [p, exact] = torus(30, 10, 20000, 5);
  NormalEstimate e;
  const PointSet out = estimate_normals(p.clone(), e);
  ASSERT_EQ(out.size() + e.unoriented, p.size());
  EXPECT_EQ(e.unoriented, 0u);
  // Points come back in another order: match them by position.
  std::size_t outward = 0, close = 0;
  std::map<std::tuple<float, float, float>, glm::vec3> truth;
  for (std::size_t k = 0; k < p.size(); ++k)
    truth[{p.positions[k].x, p.positions[k].y, p.positions[k].z}] = exact[k];
  for (std::size_t k = 0; k < out.size(); ++k) {
    const glm::vec3 t = truth.at({out.positions[k].x, out.positions[k].y, out.positions[k].z});
    const float d = glm::dot(out.normals[k], t);
    outward += d > 0;
    close += d > std::cos(10 * 3.14159265f / 180);
  }
  EXPECT_EQ(outward, out.size()) << "every normal outward";
  EXPECT_GE(close, out.size() * 99 / 100) << "within 10 degrees of the exact normal";
  EXPECT_NEAR(out.spacing, std::sqrt(4 * 3.14159265 * 3.14159265 * 30 * 10 / 20000.0), 0.3);
}

// Scanners and merged exports repeat points: every repeat is dropped (the first kept, in order)
// and the rest get the normals they would get alone. Eight copies of each point made Eigen's
// SVD read out of bounds before (a fuzzer's find).
TEST(PointCloud, RepeatedPositionsAreMergedBeforeTheFit) {
  auto [p, exact] = torus(30, 10, 3000, 7);
  PointSet repeated;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int c = 0; c < 8; ++c) repeated.positions.push_back(p.positions[i]);
  NormalEstimate once, eight;
  const PointSet a = estimate_normals(p.clone(), once);
  const PointSet b = estimate_normals(std::move(repeated), eight);
  EXPECT_EQ(eight.coincident, 7 * p.size());
  EXPECT_EQ(once.coincident, 0u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(b.positions[i], a.positions[i]) << i;
    EXPECT_GT(glm::dot(b.normals[i], a.normals[i]), 0.9999f) << i;
  }
  PointSet few;
  for (int c = 0; c < 40; ++c) few.positions.emplace_back(c % 5, 0, 0);
  try {
    NormalEstimate e;
    estimate_normals(std::move(few), e);
    ADD_FAILURE() << "five distinct points got normals";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at least 19 distinct points"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("has 5 (35 repeat a position)"), std::string::npos)
        << e.what();
  }
}

TEST(PointCloud, XyzFilesAreReadAndGetNormals) {
  auto [p, exact] = torus(20, 8, 4000, 9);
  const fs::path f =
      fs::temp_directory_path() / ("fabrica_cloud_" + std::to_string(::getpid()) + ".xyz");
  {
    std::ofstream out(f);
    for (const auto& x : p.positions) out << x.x << " " << x.y << " " << x.z << "\n";
  }
  const PointSet q = read_point_cloud(f);
  EXPECT_EQ(q.size(), p.size());
  EXPECT_EQ(q.normals.size(), q.size());
  { std::ofstream(f) << "1 2 3\n"; }
  try {
    read_point_cloud(f);
    ADD_FAILURE() << "a single point got normals";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at least 19 points"), std::string::npos) << e.what();
  }
  fs::remove(f);
}

// The mean distance to the six nearest other points, by brute force.
double mean_six_nearest(const PointSet& p) {
  double sum = 0;
  std::vector<double> d;
  for (std::size_t i = 0; i < p.size(); ++i) {
    d.clear();
    for (std::size_t j = 0; j < p.size(); ++j)
      if (j != i) d.push_back(glm::length(glm::dvec3(p.positions[i] - p.positions[j])));
    std::partial_sort(d.begin(), d.begin() + 6, d.end());
    for (int k = 0; k < 6; ++k) sum += d[static_cast<std::size_t>(k)] / 6;
  }
  return sum / double(p.size());
}

// CGAL's demo kitten twice: kitten.off, an OFF of vertices and no faces (a point set, not a
// mesh), and kitten.xyz, the same points with their normals. The OFF gets normals estimated,
// which agree with the XYZ's; both get the spacing of their points (the XYZ has none stored).
TEST(PointCloud, CgalsKittenAsAnOffOfPointsAndAsXyzWithNormals) {
  const fs::path off = fs::path(FABRICA_CGAL_POINTS) / "kitten.off",
                 xyz = fs::path(FABRICA_CGAL_POINTS) / "kitten.xyz";
  EXPECT_FALSE(is_mesh_file(off)) << "no faces: not a mesh";
  const std::vector<glm::dvec3> vertices = read_off_vertices(off);
  ASSERT_EQ(vertices.size(), 5210u);
  NormalEstimate e;
  const PointSet a = read_point_cloud(off, &e);
  const PointSet b = read_point_cloud(xyz);
  ASSERT_EQ(b.size(), 5210u);
  ASSERT_EQ(b.normals.size(), b.size());  // as given
  EXPECT_EQ(a.size() + e.unoriented + e.coincident, 5210u);
  ASSERT_EQ(a.normals.size(), a.size());
  // The same points (the OFF's written with fewer digits): each of the OFF's within 1e-5 of one
  // of the XYZ's, whose normal the estimated one must be near.
  std::size_t agree = 0, matched = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    std::size_t best = 0;
    double d = INFINITY;
    for (std::size_t j = 0; j < b.size(); ++j)
      if (const double x = glm::length(glm::dvec3(a.positions[k] - b.positions[j])); x < d)
        d = x, best = j;
    if (d > 1e-5) continue;
    ++matched;
    agree += glm::dot(a.normals[k], b.normals[best]) > std::cos(0.5);
  }
  EXPECT_EQ(matched, a.size()) << "the OFF's points are the XYZ's";
  RecordProperty("normals_within_30_degrees", std::to_string(double(agree) / matched));
  EXPECT_GE(agree, matched * 9 / 10) << "estimated normals against kitten.xyz's";
  // Spacing: CGAL's average spacing over six neighbours, which counts the point itself among its
  // seven nearest (at distance 0): 6/7 of the mean distance to the six nearest others.
  const double exact = mean_six_nearest(b) * 6.0 / 7.0;
  EXPECT_NEAR(b.spacing, exact, 1e-5 * exact);
  EXPECT_NEAR(a.spacing, exact, 0.01 * exact);  // less the few points dropped, if any
  EXPECT_NE(b.provenance.back().find("average spacing estimated"), std::string::npos);
}

}  // namespace
}  // namespace fabrica
