// Raw point clouds: normals estimated and oriented with CGAL, against the exact normals of
// analytic shapes; XYZ files read.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>
#include <random>
#include <tuple>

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

}  // namespace
}  // namespace fabrica
