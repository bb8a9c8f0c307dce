// Meshes: reading through OpenMesh with its repairs and refusals, and resampling into blue-noise
// point sets, on analytic meshes and on the anatomical meshes of CGAL's demo data.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>
#include <random>

#include "../illustrate/meshes.h"
#include "fabrica/extract/mesh.h"
#include "fabrica/extract/smooth_surface.h"
#include "fabrica/extract/subsample.h"
#include "fabrica/illustrate/errors.h"
#include "phantoms.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;
using test::icosphere;

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("fabrica_mesh_" + std::to_string(::getpid()) + "_" + name);
}

Mesh cube(double side) {
  Mesh m;
  for (int k = 0; k < 8; ++k)
    m.vertices.emplace_back((k & 1 ? 0.5 : -0.5) * side, (k & 2 ? 0.5 : -0.5) * side,
                            (k & 4 ? 0.5 : -0.5) * side);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// The coefficient of variation of the nearest-neighbour distances (brute force).
double nn_cv(const PointSet& p) {
  std::vector<double> d(p.size(), 1e30);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const glm::vec3 e = p.positions[i] - p.positions[j];
      const double dd = glm::dot(e, e);
      d[i] = std::min(d[i], dd);
      d[j] = std::min(d[j], dd);
    }
  double mean = 0, var = 0;
  for (auto& x : d) mean += (x = std::sqrt(x));
  mean /= d.size();
  for (double x : d) var += (x - mean) * (x - mean);
  return std::sqrt(var / d.size()) / mean;
}

// Random points on the surface (another seed than the sampler's), and the largest distance
// from any of them to the nearest sample.
double largest_gap(const Mesh& m, const PointSet& p, int probes) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<double> area;
  double total = 0;
  for (auto [a, b, c] : m.triangles)
    area.push_back(total +=
                   0.5 * glm::length(glm::cross(glm::dvec3(m.vertices[b] - m.vertices[a]),
                                                glm::dvec3(m.vertices[c] - m.vertices[a]))));
  double worst = 0;
  for (int k = 0; k < probes; ++k) {
    const auto t = std::lower_bound(area.begin(), area.end(), unit(rng) * total) - area.begin();
    double u = unit(rng), v = unit(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const auto [a, b, c] = m.triangles[std::min<std::size_t>(t, m.triangles.size() - 1)];
    const glm::vec3 x = m.vertices[a] + float(u) * (m.vertices[b] - m.vertices[a]) +
                        float(v) * (m.vertices[c] - m.vertices[a]);
    double best = 1e30;
    for (const auto& q : p.positions) best = std::min(best, double(glm::length(q - x)));
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(Resample, AnIcosphereGivesBlueNoiseWithRadialNormals) {
  const Mesh m = icosphere(3, 30);
  ResampleOptions o;
  o.points = 4000;
  o.seed = 7;
  const PointSet p = resample(m, o);
  ASSERT_EQ(p.size(), 4000u);
  const double cv = nn_cv(p);
  RecordProperty("nn_cv", std::to_string(cv));
  EXPECT_LE(cv, 0.2);
  EXPECT_LE(largest_gap(m, p, 3000), 2 * p.spacing)
      << "a surface disk of radius 2 x spacing is empty";
  for (std::size_t k = 0; k < p.size(); ++k)
    EXPECT_GT(glm::dot(p.normals[k], glm::normalize(p.positions[k])), std::cos(0.2))
        << "normal far from the sphere's at " << k;
  // Plain random sampling, for the record: far from uniform.
  ResampleOptions same_count = o;
  const PointSet again = resample(m, same_count);
  EXPECT_EQ(again.positions, p.positions) << "the same seed, the same points";
  same_count.seed = 8;
  EXPECT_NE(resample(m, same_count).positions, p.positions);
}

TEST(Resample, SharpEdgesKeepTheirSidesNormals) {
  const PointSet p = resample(cube(20), {0, 3000, 1});
  ASSERT_EQ(p.size(), 3000u);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const glm::vec3 n = glm::abs(p.normals[k]);
    EXPECT_NEAR(std::max({n.x, n.y, n.z}), 1.0f, 1e-4f) << "a cube's normal is an axis";
    const glm::vec3 x = p.positions[k];
    // Outward: the normal's axis is where the point lies on the cube's face.
    const int axis = n.x > 0.5f ? 0 : n.y > 0.5f ? 1 : 2;
    EXPECT_NEAR(p.normals[k][axis] * 10.0f, x[axis], 1e-3f);
  }
  EXPECT_LE(nn_cv(p), 0.2);
}

// A mesh with its own vertex normals (Mesh::normals) gives its points those, interpolated, not
// its faces': one normal at every vertex, every point gets it.
TEST(Resample, TakesTheMeshsOwnNormals) {
  Mesh m = icosphere(2, 30);
  const glm::vec3 own = glm::normalize(glm::vec3(1, 2, 3));
  m.normals.assign(m.vertices.size(), own);
  const PointSet p = resample(m, {0, 2000, 3});
  ASSERT_EQ(p.size(), 2000u);
  for (std::size_t k = 0; k < p.size(); ++k) ASSERT_GT(glm::dot(p.normals[k], own), 1 - 1e-6f) << k;
  m.normals.clear();
  const PointSet faces = resample(m, {0, 2000, 3});
  std::size_t other = 0;
  for (std::size_t k = 0; k < faces.size(); ++k) other += glm::dot(faces.normals[k], own) < 0.99f;
  EXPECT_GT(other, faces.size() / 2);
}

TEST(Resample, SpacingSetsTheDensity) {
  const Mesh m = icosphere(2, 20);
  const PointSet p = resample(m, {1.5, 0, 0});
  EXPECT_NEAR(p.spacing, 1.5, 0.02);
  EXPECT_NEAR(double(p.size()), m.area() / (std::sqrt(3.0) / 2 * 1.5 * 1.5), 2.0);
}

// A box of 40 x 40 x 0.3 mm: at a spacing of 1 mm its two faces lie within the sampler's
// distance of each other, so the first pass keeps about half the points and the next ones make
// up the rest, without overshooting into a clustered set.
TEST(Resample, AThinPlateStillGetsExactlyItsPointsUniformly) {
  Mesh plate = cube(1);
  for (auto& v : plate.vertices) v *= glm::vec3(40, 40, 0.3f);
  const PointSet p = resample(plate, {0, 4000, 5});
  ASSERT_EQ(p.size(), 4000u);
  const double cv = nn_cv(p);
  RecordProperty("nn_cv", std::to_string(cv));
  EXPECT_LE(cv, 0.2);
  EXPECT_LE(largest_gap(plate, p, 2000), 2 * p.spacing);
}

// A watertight, consistently wound mesh gives a closed point set (PointSet::closed, which lets
// classify() cull hidden back faces), and so does its subsample; an open mesh does not, nor a
// subsample of points without normals.
TEST(Resample, AClosedMeshGivesAClosedPointSetAndAnOpenOneDoesNot) {
  const PointSet sphere = resample(icosphere(2, 20), {0, 3000, 1});
  EXPECT_TRUE(sphere.closed);
  EXPECT_TRUE(subsample(sphere, 3).closed);
  PointSet bare = sphere.clone();
  bare.normals.clear();
  EXPECT_FALSE(subsample(bare, 3).closed);
  Mesh open = icosphere(2, 20);
  open.triangles.resize(open.triangles.size() / 2);
  EXPECT_FALSE(resample(open, {0, 3000, 1}).closed);
}

// Few points, one triangle, a flat square: exactly what is asked, or a clear refusal.
TEST(Resample, FewPointsOnOneTriangleAndAFlatSquare) {
  Mesh triangle;
  triangle.vertices = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}};
  triangle.triangles = {{0, 1, 2}};
  for (const std::size_t n : {1u, 2u, 10u, 300u}) {
    const PointSet p = resample(triangle, {0, n, 2});
    ASSERT_EQ(p.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
      EXPECT_GE(p.positions[k].x, -1e-4f);
      EXPECT_GE(p.positions[k].y, -1e-4f);
      EXPECT_LE(p.positions[k].x + p.positions[k].y, 10 + 1e-4f);
      EXPECT_FLOAT_EQ(p.positions[k].z, 0);
      EXPECT_FLOAT_EQ(p.normals[k].z, 1);
    }
  }
  Mesh square;
  square.vertices = {{0, 0, 5}, {30, 0, 5}, {30, 30, 5}, {0, 30, 5}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  const PointSet p = resample(square, {0, 2000, 4});
  ASSERT_EQ(p.size(), 2000u);
  EXPECT_LE(nn_cv(p), 0.2);
}

// Two small squares a metre apart along each axis: the grid is about 2^17 cells a side, so a
// cell's key (51 bits) and a candidate's index no longer share one 64-bit word and the
// candidates are sorted as 128-bit words. Half the points on each square, all on them, still
// blue noise.
TEST(Resample, FarApartPartsSortOnWideKeys) {
  Mesh m;
  for (const float o : {0.0f, 1000.0f})
    for (const glm::vec3 c :
         {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(1, 1, 0), glm::vec3(0, 1, 0)})
      m.vertices.push_back(c + glm::vec3(o));
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  const PointSet p = resample(m, {0, 6000, 9});
  ASSERT_EQ(p.size(), 6000u);
  std::size_t near = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const glm::vec3 x = p.positions[k], base = glm::vec3(x.x > 500 ? 1000.0f : 0.0f);
    const glm::vec3 q = x - base;
    near += x.x < 500;
    EXPECT_NEAR(q.z, 0, 1e-4) << k;
    EXPECT_GE(q.x, -1e-4f);
    EXPECT_LE(q.x, 1 + 1e-4f);
    EXPECT_GE(q.y, -1e-4f);
    EXPECT_LE(q.y, 1 + 1e-4f);
    EXPECT_FLOAT_EQ(p.normals[k].z, 1);
  }
  EXPECT_NEAR(double(near), 3000.0, 60.0) << "half the points on each square";
  EXPECT_LE(nn_cv(p), 0.2);
}

class CgalMeshes : public ::testing::TestWithParam<std::string> {};

TEST_P(CgalMeshes, ResampleUniformlyWithNoHoles) {
  const fs::path path = fs::path(FABRICA_CGAL_MESHES) / GetParam();
  MeshRepairs repairs;
  const Mesh m = read_mesh(path, &repairs);
  ASSERT_GT(m.triangles.size(), 1000u);
  const PointSet p = resample(m, {0, 5000, 3});
  ASSERT_EQ(p.size(), 5000u);
  const double cv = nn_cv(p);
  RecordProperty("nn_cv", std::to_string(cv));
  EXPECT_LE(cv, 0.2) << GetParam();
  EXPECT_LE(largest_gap(m, p, 2000), 2 * p.spacing) << GetParam();
}

// The work is spread over the cores in pieces fixed by the mesh and the seed (blocks of
// triangles, slabs of cells thinned even ones first, a stable sort), so one thread and every
// core give the same points, bit for bit.
TEST_P(CgalMeshes, ResampleGivesTheSamePointsOnOneThreadAsOnAll) {
  const Mesh m = read_mesh(fs::path(FABRICA_CGAL_MESHES) / GetParam());
  ResampleOptions one{0, 30000, 11, 1}, all{0, 30000, 11, 0};
  const PointSet a = resample(m, one), b = resample(m, all);
  ASSERT_EQ(a.size(), 30000u);
  EXPECT_EQ(a.positions, b.positions) << GetParam();
  EXPECT_EQ(a.normals, b.normals) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Anatomy, CgalMeshes,
                         ::testing::Values("femur.off", "bones.off", "head.off"),
                         [](const auto& info) {
                           return info.param.substr(0, info.param.find('.'));
                         });

// Bad meshes: one clear line naming the file.
void expect_refused(const std::string& name, const std::string& text, const std::string& says) {
  const fs::path f = temp(name);
  std::ofstream(f) << text;
  try {
    read_mesh(f);
    ADD_FAILURE() << name << " was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(f.string()), std::string::npos) << what;
    EXPECT_NE(what.find(says), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  fs::remove(f);
}

TEST(ReadMesh, RefusesBadMeshesInOneLine) {
  expect_refused("empty.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "no faces");
  expect_refused("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n",
                 ":4: vertex 1 has a non-finite coordinate");
  expect_refused("short.off", "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 3\n",
                 "declares 3 faces but 2 follow");
  // A face colour has at most four numbers: more after the corners is not OFF (a fuzzer's find:
  // OpenMesh's reader took a long number there for the next face's count and looped on it).
  expect_refused("colour.off",
                 "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0 0 7\n3 0 2 3\n",
                 ":7: face 0 has 5 numbers after its 3 corners");
  expect_refused("word.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 two\n",
                 ":6: \"two\" is not a number");
  expect_refused("corner.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
                 ":6: face 0: corner 2 is not a vertex index in [0, 3)");
  expect_refused("w0.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 0\n0 1 0 1\n3 0 1 2\n",
                 ":4: vertex 1 has a non-finite coordinate");
  expect_refused("flat.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n",
                 "no triangle with an area");
  // Two triangles crossing an edge the same way: one of them is wound the wrong way round.
  expect_refused("flipped.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n",
                 "wound inconsistently");
  // Three triangles on one edge: not a manifold.
  expect_refused("fin.off",
                 "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n",
                 "not a manifold");
  // OpenMesh reads each line of an OBJ on its own: a '\' at a line's end does not make the next
  // line part of it, so the face line after it is checked (its corner "/1" made OpenMesh assert).
  expect_refused("continued.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0 \\\nf /1 2 3\n",
                 ":4: face corner '/1' is not v, v/t, v//n or v/t/n");
  // A number after a '#' on a face line is a corner to OpenMesh.
  expect_refused("comment.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 # 9\n",
                 ":4: face corner 9 names no vertex (3 so far)");
}

// What OpenMesh passes over on a face line, Fabrica does too: words that are not numbers.
TEST(ReadMesh, ObjFaceLinesMayEndInWords) {
  const fs::path f = temp("words.obj");
  std::ofstream(f) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 # the only face\n";
  EXPECT_EQ(read_mesh(f).triangles.size(), 1u);
  fs::remove(f);
}

// Geomview's OFF as it is written in the wild: comments anywhere, face colours after the corners
// (OpenMesh's own reader took both for data), the counts on the header line or no header
// keyword at all, homogeneous 4OFF, and the vertex extras of COFF and NOFF.
TEST(ReadMesh, ReadsOffWithCommentsColoursAndEveryHeader) {
  const std::string tetra_faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"comments.off",
       "# a tetrahedron\nOFF # the keyword\n# counts\n4 4 6\n0 0 0 # origin\n"
       "1 0 0\n\n0 1 0\n# last vertex\n0 0 1\n# faces\n" +
           tetra_faces + "# the end\n"},
      {"colours.off",
       "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1 255 0 0\n"
       "3 0 1 3 0.5 0.5 0.5 1\n3 0 3 2 7\n3 1 2 3\n"},
      {"counts.off", "OFF 4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + tetra_faces},
      {"nokeyword.off", "4 4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + tetra_faces},
      {"homogeneous.off", "4OFF\n4 4 6\n0 0 0 1\n2 0 0 2\n0 0.5 0 0.5\n0 0 -1 -1\n" + tetra_faces},
      {"coloured.off",
       "CNOFF\n4 4 6\n0 0 0 0 0 -1 1 0 0 1\n1 0 0 0 0 -1 1 0 0 1\n"
       "0 1 0 0 0 -1 1 0 0 1\n0 0 1 0 0 1 1 0 0 1\n" +
           tetra_faces},
  };
  for (const auto& [name, text] : files) {
    const fs::path f = temp(name);
    std::ofstream(f) << text;
    const Mesh m = read_mesh(f);
    EXPECT_EQ(m.vertices.size(), 4u) << name;
    ASSERT_EQ(m.triangles.size(), 4u) << name;
    EXPECT_EQ(m.vertices[1], glm::vec3(1, 0, 0)) << name;
    EXPECT_EQ(m.vertices[3], glm::vec3(0, 0, 1)) << name;
    EXPECT_EQ(m.triangles[3], (std::array<std::uint32_t, 3>{1, 2, 3})) << name;
    EXPECT_NEAR(m.area(), 1.5 + std::sqrt(3.0) / 2, 1e-6) << name;
    fs::remove(f);
  }
}

// CGAL's demo data: a pentagonal prism whose every face carries a colour (OpenMesh's reader made
// it one face) and a cube of two triangles and five quads between comment lines.
TEST(ReadMesh, ReadsCgalDemoOffWithColoursAndComments) {
  MeshRepairs r;
  const Mesh prism = read_mesh(fs::path(FABRICA_CGAL_MESHES) / "quint_tris.off", &r);
  EXPECT_EQ(prism.vertices.size(), 12u);
  EXPECT_EQ(prism.triangles.size(), 20u);
  EXPECT_EQ(r.unused_vertices, 0u);
  const Mesh cube = read_mesh(fs::path(FABRICA_CGAL_MESHES) / "cube_poly.off", &r);
  EXPECT_EQ(cube.vertices.size(), 8u);
  EXPECT_EQ(cube.triangles.size(), 12u);
  EXPECT_EQ(r.polygons_split, 5u);
  EXPECT_NEAR(cube.area(), 24.0, 1e-9);  // a cube of side 2
}

TEST(ReadMesh, RepairsPolygonsDegenerateAndRepeatedTriangles) {
  const fs::path f = temp("repair.off");
  // A quad, a triangle beside it, a triangle with a repeated vertex, the same triangle as the
  // second again, and an unused vertex.
  std::ofstream(f) << "OFF\n6 5 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n3 3 3\n"
                      "4 0 1 2 3\n3 1 4 2\n3 0 1 1\n3 2 1 4\n3 1 4 2\n";
  MeshRepairs r;
  const Mesh m = read_mesh(f, &r);
  EXPECT_EQ(r.polygons_split, 1u);
  EXPECT_EQ(m.triangles.size(), 3u);  // the quad's two and the second
  EXPECT_GE(r.degenerate_removed + r.duplicates_removed, 2u);
  EXPECT_EQ(r.unused_vertices, 1u);  // (3, 3, 3)
  fs::remove(f);
}

TEST(Isosurface, AVoxelisedSphereGivesAClosedManifoldWithinHalfAVoxel) {
  for (const glm::dvec3 spacing : {glm::dvec3(1), glm::dvec3(0.5, 0.5, 0.8)}) {
    const test::Phantom p = test::sphere(18, spacing);
    std::vector<std::uint8_t> mask(p.labels.begin(), p.labels.end());
    const Mesh m = isosurface(mask, p.grid);
    ASSERT_GT(m.triangles.size(), 1000u);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed, undirected;
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        ++directed[{t[k], t[(k + 1) % 3]}];
        ++undirected[std::minmax(t[k], t[(k + 1) % 3])];
      }
    std::size_t open = 0, inconsistent = 0;
    for (const auto& [e, n] : undirected) open += n != 2;
    for (const auto& [e, n] : directed) inconsistent += n != 1;
    EXPECT_EQ(open, 0u) << "every edge between exactly two triangles: closed and manifold";
    EXPECT_EQ(inconsistent, 0u) << "consistently wound";
    const double half_voxel = 0.5 * std::max({spacing.x, spacing.y, spacing.z});
    double worst = 0, volume = 0;
    for (const auto& v : m.vertices) worst = std::max(worst, std::abs(p.distance(glm::dvec3(v))));
    for (const auto& t : m.triangles)
      volume += glm::dot(glm::dvec3(m.vertices[t[0]]),
                         glm::cross(glm::dvec3(m.vertices[t[1]]), glm::dvec3(m.vertices[t[2]]))) /
                6;
    EXPECT_LE(worst, half_voxel + 1e-6) << "spacing " << spacing.x << ", " << spacing.z;
    const double r = 18 * spacing.x, exact = 4.0 / 3 * 3.14159265358979 * r * r * r;
    EXPECT_NEAR(volume / exact, 1.0, 0.05) << "outward, and the sphere's volume";
  }
}

// A block of voxels against the volume's corner, anisotropic spacing, an origin: the surface is
// closed where the block touches the edge (the box padded by a voxel of background), and its
// extent is the block's to half a voxel, exactly, in world millimetres.
TEST(Isosurface, ABlockAtTheVolumesEdgeClosesAndKeepsItsExtent) {
  Grid g;
  g.size = {7, 6, 9};
  g.spacing = {0.5, 1, 2};
  g.origin = {10, 20, 30};
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(g.voxels()), 0);
  const std::array<std::int64_t, 3> lo{2, 0, 4}, hi{6, 3, 8};  // touches x = 6, y = 0, z = 8
  for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
    for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
      for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
        mask[static_cast<std::size_t>(i + g.size[0] * (j + g.size[1] * k))] = 7;  // any non-zero
  const Mesh m = isosurface(mask, g);
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++edges[std::minmax(t[k], t[(k + 1) % 3])];
  for (const auto& [e, n] : edges) ASSERT_EQ(n, 2) << "an open or non-manifold edge";
  glm::dvec3 a(INFINITY), b(-INFINITY);
  for (const auto& v : m.vertices) a = glm::min(a, glm::dvec3(v)), b = glm::max(b, glm::dvec3(v));
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(a[d], g.origin[d] + (lo[d] - 0.5) * g.spacing[d], 1e-4) << "axis " << d;
    EXPECT_NEAR(b[d], g.origin[d] + (hi[d] + 0.5) * g.spacing[d], 1e-4) << "axis " << d;
  }
}

TEST(Isosurface, WrittenAsPlyAndObjReadsBack) {
  const test::Phantom p = test::sphere(8);
  const Mesh m = isosurface(std::vector<std::uint8_t>(p.labels.begin(), p.labels.end()), p.grid);
  for (const char* ext : {".ply", ".obj"}) {
    const fs::path f = temp(std::string("iso") + ext);
    write_mesh(m, f);
    const Mesh back = read_mesh(f);
    EXPECT_EQ(back.triangles.size(), m.triangles.size()) << ext;
    EXPECT_NEAR(back.area(), m.area(), 1e-3 * m.area()) << ext;
    fs::remove(f);
  }
}

// A smooth surface keeps Mesh::smooth through its file (a PLY header's comment, an OBJ's first
// comment line), so that a scene drawing the file draws its contour; another mesh does not.
TEST(WriteMesh, ASmoothSurfaceReadsBackSmooth) {
  const test::Phantom p = test::sphere(8);
  Mesh m = isosurface(std::vector<std::uint8_t>(p.labels.begin(), p.labels.end()), p.grid);
  for (bool smooth : {true, false})
    for (const char* ext : {".ply", ".obj"}) {
      m.smooth = smooth;
      const fs::path f = temp(std::string("marked") + ext);
      write_mesh(m, f);
      const Mesh back = read_mesh(f);
      EXPECT_EQ(back.smooth, smooth) << ext;
      EXPECT_EQ(back.triangles.size(), m.triangles.size()) << ext;
      EXPECT_NEAR(back.area(), m.area(), 1e-3 * m.area()) << ext;
      std::ifstream in(f, std::ios::binary);
      std::string first, second;
      std::getline(in, first);
      std::getline(in, second);
      if (std::string(ext) == ".ply") {
        EXPECT_EQ(first, "ply");
        EXPECT_EQ(second.rfind("format binary_little_endian 1.0", 0), 0u) << second;
      } else {
        EXPECT_EQ(first == std::string("# ") + kSmoothMark, smooth) << first;
      }
      fs::remove(f);
    }
}

// A smooth surface's own vertex normals (Mesh::normals) are written (PLY nx ny nz, OBJ vn) and
// read back with it; a mesh file not marked smooth takes its faces' normals, whatever it holds.
TEST(WriteMesh, ASmoothSurfaceKeepsItsOwnNormals) {
  const test::Phantom p = test::sphere(8);
  std::vector<std::uint8_t> mask(p.labels.begin(), p.labels.end());
  Mesh m = smooth_surface(mask, p.grid);
  ASSERT_EQ(m.normals.size(), m.vertices.size());
  const std::vector<glm::vec3> faces = [&] {
    Mesh f = m;
    f.normals.clear();
    return vertex_normals(f);
  }();
  double apart = 0;  // the own normals are not the faces': a test that can fail
  for (std::size_t k = 0; k < faces.size(); ++k)
    apart = std::max(apart, double(glm::distance(faces[k], m.normals[k])));
  ASSERT_GT(apart, 1e-3);
  for (bool smooth : {true, false})
    for (const char* ext : {".ply", ".obj"}) {
      m.smooth = smooth;
      const fs::path f = temp(std::string("normals") + ext);
      write_mesh(m, f);
      const Mesh back = read_mesh(f);
      ASSERT_EQ(back.vertices.size(), m.vertices.size()) << ext;
      if (!smooth) {
        EXPECT_TRUE(back.normals.empty()) << ext;
        fs::remove(f);
        continue;
      }
      ASSERT_EQ(back.normals.size(), m.normals.size()) << ext;
      double worst = 0;
      for (std::size_t k = 0; k < m.normals.size(); ++k)
        worst = std::max(worst, double(glm::distance(back.normals[k], m.normals[k])));
      EXPECT_LT(worst, 1e-5) << ext;
      EXPECT_EQ(vertex_normals(back), back.normals) << ext;
      fs::remove(f);
    }
}

// Four faces on one edge (as a smooth surface of real data has at a few saddles): OpenMesh
// cannot attach the later two. They are left out, counted, and nothing is said on stderr
// (OpenMesh used to print "complex edge" there); the file reads back.
TEST(WriteMesh, FacesOnAnEdgeOfMoreThanTwoAreCounted) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {1, 0, 5}};
  for (const char* ext : {".ply", ".obj"}) {
    const fs::path f = temp(std::string("fan") + ext);
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(write_mesh(m, f), 2u) << ext;
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << ext;
    const Mesh back = read_mesh(f);
    EXPECT_EQ(back.triangles.size(), 2u) << ext;
    fs::remove(f);
  }
}

TEST(Isosurface, SmoothingBringsTheSurfaceCloserToTheSphere) {
  const test::Phantom p = test::sphere(18);
  const Mesh m = isosurface(std::vector<std::uint8_t>(p.labels.begin(), p.labels.end()), p.grid);
  auto rms = [&](const Mesh& x) {
    double s = 0;
    for (const auto& v : x.vertices) s += std::pow(p.distance(glm::dvec3(v)), 2);
    return std::sqrt(s / x.vertices.size());
  };
  const Mesh smooth = smooth_mesh(m, 10);
  EXPECT_EQ(smooth.triangles, m.triangles);
  EXPECT_LT(rms(smooth), 0.75 * rms(m)) << rms(m) << " -> " << rms(smooth);  // 0.21 -> 0.13 mm
  EXPECT_EQ(smooth_mesh(m, 0).vertices, m.vertices);
}

}  // namespace
}  // namespace fabrica
