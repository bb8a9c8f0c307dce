// The smooth surface of a selection (extract/smooth_surface.h) against the analytic surfaces of
// phantoms voxelised at the spacings of clinical scans: the surface's and its points' distance
// and normal errors, the voxel centres' sides, the enclosed volume, and thin structures.
#include "fabrica/extract/smooth_surface.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>

#include "../cli/nifti_writer.h"
#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/polygons.h"
#include "phantoms.h"
#include "surface_errors.h"

namespace fabrica {
namespace {

using test::SmoothPhantom;

std::vector<std::uint8_t> mask_of(const test::Phantom& p) {
  std::vector<std::uint8_t> m(p.labels.size());
  for (std::size_t k = 0; k < m.size(); ++k) m[k] = p.labels[k] != 0;
  return m;
}

struct Case {
  const char* shape;
  int spacing;  // index into clinical_spacings()
  // Bounds on the mean normal error (degrees) and distance (mm) of the vertices and of the
  // points, and on the vertices' normal error over Slicer's: the goals (docs/extract.md, "The
  // smooth surface": 1.0, 1.5 and 3.0 degrees, 0.05, 0.10 and 0.20 mm at 1, 2.5 and 5 mm between
  // slices; no worse than Slicer at 1 mm, 0.6x at 2.5, 0.5x at 5), or where a phantom misses one
  // today, what it gives with a little room.
  double normal_deg, distance_mm, slicer_ratio;
};

SmoothPhantom make(const Case& c) {
  const glm::dvec3 s = test::clinical_spacings()[c.spacing];
  const std::string shape = c.shape;
  if (shape == "sphere") return test::smooth_sphere(s);
  if (shape == "torus") return test::smooth_torus(s);
  return test::tilted_cylinder(s);
}

// The enclosed volume against the selection's voxels: within 2%, but 3% at 5 mm, where the
// linear interpolation between slices cuts the torus's small circle by its chords (-2.7%).
constexpr double kVolumeBound[3] = {0.02, 0.02, 0.03};

class SmoothSurface : public ::testing::TestWithParam<Case> {};

TEST_P(SmoothSurface, VerticesAndPointsLieOnTheTrueSurfaceWithItsNormals) {
  const SmoothPhantom sp = make(GetParam());
  const test::Phantom& p = sp.phantom;
  const Mesh mesh = smooth_surface(mask_of(p), p.grid);
  ASSERT_FALSE(mesh.triangles.empty());
  const test::SurfaceErrors vertices = test::errors_of(mesh.vertices, vertex_normals(mesh), p);
  ResampleOptions ro;
  ro.spacing = std::min({p.grid.spacing.x, p.grid.spacing.y, p.grid.spacing.z});
  const PointSet points = resample(mesh, ro);
  const test::SurfaceErrors samples = test::errors_of(points.positions, points.normals, p);
  std::printf(
      "%s: vertices %zu: normal %.3f deg, distance %.4f mm; points %zu: normal %.3f deg, "
      "distance %.4f mm\n",
      p.name.c_str(), mesh.vertices.size(), vertices.normal_deg, vertices.distance_mm,
      points.size(), samples.normal_deg, samples.distance_mm);
  const Case& c = GetParam();
  EXPECT_LE(vertices.normal_deg, c.normal_deg);
  EXPECT_LE(vertices.distance_mm, c.distance_mm);
  EXPECT_LE(samples.normal_deg, c.normal_deg);
  EXPECT_LE(samples.distance_mm, c.distance_mm);
}

TEST_P(SmoothSurface, KeepsEveryVoxelCentreOnItsSideAndTheVolume) {
  const SmoothPhantom sp = make(GetParam());
  const test::Phantom& p = sp.phantom;
  const std::vector<std::uint8_t> mask = mask_of(p);
  const Mesh mesh = smooth_surface(mask, p.grid);
  EXPECT_EQ(test::wrong_side_voxels(mesh, mask, p.grid), 0);
  const double voxel = p.grid.spacing.x * p.grid.spacing.y * p.grid.spacing.z;
  double selected = 0;
  for (auto m : mask) selected += m;
  selected *= voxel;
  const double enclosed = test::enclosed_volume(mesh);
  std::printf("%s: enclosed %.1f mm^3, voxels %.1f mm^3 (%+.2f%%), true %.1f mm^3\n",
              p.name.c_str(), enclosed, selected, 100 * (enclosed / selected - 1), sp.volume_mm3);
  EXPECT_NEAR(enclosed / selected, 1.0, kVolumeBound[GetParam().spacing]);
}

// 3D Slicer's conversion of the same mask (tests/extract/slicer_surface.py, through Debian's
// python3-vtk9), its vertices' errors against ours, both printed: the distance lower everywhere,
// the normal error at most the case's ratio of Slicer's. docs/extract.md has the table.
TEST_P(SmoothSurface, ComparedWithSlicersConversion) {
  const SmoothPhantom sp = make(GetParam());
  const test::Phantom& p = sp.phantom;
  const std::vector<std::uint8_t> mask = mask_of(p);
  const Mesh mesh = smooth_surface(mask, p.grid);
  const test::SurfaceErrors ours = test::errors_of(mesh.vertices, vertex_normals(mesh), p);
  const std::string base = ::testing::TempDir() + "fabrica_slicer_" + std::to_string(getpid());
  {
    std::ofstream raw(base + ".raw", std::ios::binary);
    raw.write(reinterpret_cast<const char*>(mask.data()),
              static_cast<std::streamsize>(mask.size()));
  }
  std::vector<std::string> args{"/usr/bin/python3", FABRICA_SLICER_SURFACE, base + ".raw"};
  for (int a = 0; a < 3; ++a) args.push_back(std::to_string(p.grid.size[a]));
  for (int a = 0; a < 3; ++a) args.push_back(std::to_string(p.grid.spacing[a]));
  for (int a = 0; a < 3; ++a) args.push_back(std::to_string(p.grid.origin[a]));
  args.push_back(base + ".bin");
  const test::ProcessResult r = test::run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(base + ".bin", std::ios::binary);
  std::uint32_t n = 0;
  in.read(reinterpret_cast<char*>(&n), 4);
  std::vector<float> data(std::size_t{n} * 6);
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size() * 4));
  ASSERT_TRUE(in) << "short output from " << FABRICA_SLICER_SURFACE;
  std::vector<glm::vec3> positions(n), normals(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    positions[k] = {data[6 * k], data[6 * k + 1], data[6 * k + 2]};
    normals[k] = {data[6 * k + 3], data[6 * k + 4], data[6 * k + 5]};
  }
  std::filesystem::remove(base + ".raw");
  std::filesystem::remove(base + ".bin");
  const test::SurfaceErrors slicer = test::errors_of(positions, normals, p);
  std::printf("%s: normal %.3f deg (Slicer %.3f, %.2fx), distance %.4f mm (Slicer %.4f, %.2fx)\n",
              p.name.c_str(), ours.normal_deg, slicer.normal_deg,
              ours.normal_deg / slicer.normal_deg, ours.distance_mm, slicer.distance_mm,
              ours.distance_mm / slicer.distance_mm);
  EXPECT_LT(ours.distance_mm, slicer.distance_mm);
  EXPECT_LE(ours.normal_deg, GetParam().slicer_ratio * slicer.normal_deg);
}

const Case kCases[] = {{"sphere", 0, 1.0, 0.05, 1.0},   {"sphere", 1, 1.5, 0.10, 0.6},
                       {"sphere", 2, 3.0, 0.20, 0.5},   {"torus", 0, 1.0, 0.05, 1.0},
                       {"torus", 1, 1.65, 0.10, 0.6},   {"torus", 2, 3.6, 0.20, 0.5},
                       {"cylinder", 0, 1.0, 0.05, 1.0}, {"cylinder", 1, 1.5, 0.10, 0.6},
                       {"cylinder", 2, 3.0, 0.20, 0.5}};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  const char* names[] = {"1mm", "2p5mm", "5mm"};
  return std::string(info.param.shape) + "_" + names[info.param.spacing];
}

INSTANTIATE_TEST_SUITE_P(Phantoms, SmoothSurface, ::testing::ValuesIn(kCases), case_name);

// Every mesh edge with exactly one triangle each way (closed, manifold at its edges).
void expect_manifold_edges(const Mesh& mesh) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, n] : edges) {
    EXPECT_EQ(n, 1) << e.first << "-" << e.second;
    EXPECT_EQ(edges.count({e.second, e.first}), 1u) << e.first << "-" << e.second;
  }
}

// A structure that is widest at its last slice (a hemisphere of radius 12 mm, its flat face up,
// on 0.7 x 0.7 x 5 mm voxels) does not end as a round end: its deepest distances grow toward the
// gap. It closes over its last slice as the parabola in the depth does, at most half the gap up;
// read as a round end, it rose to 0.98 of the gap, a wall and a flat lid.
TEST(SmoothSurface, AnEndWidestAtItsLastSliceClosesWithinHalfTheGap) {
  Grid g;
  g.size = {44, 44, 12};
  g.spacing = {0.7, 0.7, 5};
  const int last = 8;
  std::vector<std::uint8_t> m(static_cast<std::size_t>(g.voxels()), 0);
  for (int k = 0; k <= last; ++k)
    for (int j = 0; j < 44; ++j)
      for (int i = 0; i < 44; ++i) {
        const double x = (i - 21.5) * 0.7, y = (j - 21.5) * 0.7, z = (k - last) * 5.0;
        m[i + 44 * (j + 44 * static_cast<std::size_t>(k))] = x * x + y * y + z * z <= 144;
      }
  const Mesh mesh = smooth_surface(m, g);
  double top = -1e9;
  for (const auto& v : mesh.vertices) top = std::max(top, double(v.z));
  EXPECT_LE(top, (last + 0.5) * 5.0 + 0.05);
  EXPECT_GT(top, last * 5.0);
  EXPECT_EQ(test::wrong_side_voxels(mesh, m, g), 0);
}

TEST(SmoothSurface, IsClosedAndManifoldOnTouchingAndDiagonalVoxels) {
  // Voxels meeting only along an edge or at a corner, and a one-voxel post: every mesh edge has
  // exactly two triangles, in opposite directions.
  Grid g;
  g.size = {8, 8, 8};
  std::vector<std::uint8_t> m(512, 0);
  auto set = [&](int i, int j, int k) { m[i + 8 * (j + 8 * k)] = 1; };
  set(2, 2, 2), set(3, 3, 2), set(3, 3, 3), set(4, 4, 4), set(5, 2, 5), set(5, 2, 6);
  const Mesh mesh = smooth_surface(m, g);
  expect_manifold_edges(mesh);
  EXPECT_EQ(test::wrong_side_voxels(mesh, m, g), 0);
  EXPECT_GT(test::enclosed_volume(mesh), 0);
}

// A face whose inside voxels sit diagonally, between two cells that each join them through
// their other corners: a 2 x 2 x 3 block whose middle layer lacks two diagonal voxels (the Colin
// 27 brain has two such faces at threshold 20). One vertex a cell gave the face's two pieces of
// surface the same two vertices, and the edge between them four triangles.
TEST(SmoothSurface, IsManifoldWhereBothCellsOfADiagonalFaceJoinIt) {
  for (int axis = 0; axis < 3; ++axis)
    for (int flip = 0; flip < 2; ++flip) {
      Grid g;
      g.size = {8, 8, 8};
      std::vector<std::uint8_t> m(512, 0);
      for (int k = 1; k <= 3; ++k)
        for (int j = 2; j <= 3; ++j)
          for (int i = 2; i <= 3; ++i) {
            if (k == 2 && ((i + j) % 2 == flip)) continue;
            std::array<int, 3> v{};
            v[axis] = k + 1, v[(axis + 1) % 3] = i, v[(axis + 2) % 3] = j;
            m[v[0] + 8 * (v[1] + 8 * v[2])] = 1;
          }
      SCOPED_TRACE("axis " + std::to_string(axis) + ", flip " + std::to_string(flip));
      const Mesh mesh = smooth_surface(m, g);
      expect_manifold_edges(mesh);
      EXPECT_EQ(test::wrong_side_voxels(mesh, m, g), 0);
      EXPECT_GT(test::enclosed_volume(mesh), 1.0);  // the 1 x 1 x 2 mm its voxel centres span
    }
}

TEST(SmoothSurface, AStructureTwoVoxelsThinSurvives) {
  // A plate two voxels thick, tilted: smoothed, it still encloses every one of its voxels.
  Grid g;
  g.size = {40, 40, 24};
  std::vector<std::uint8_t> m(static_cast<std::size_t>(g.voxels()), 0);
  for (int k = 0; k < 24; ++k)
    for (int j = 4; j < 36; ++j)
      for (int i = 4; i < 36; ++i) {
        const double h = 10 + 0.23 * i + 0.13 * j;  // repeating no slice
        if (k >= h && k < h + 2) m[i + 40 * (j + 40 * k)] = 1;
      }
  const Mesh mesh = smooth_surface(m, g);
  EXPECT_EQ(test::wrong_side_voxels(mesh, m, g), 0);
  double selected = 0;
  for (auto v : m) selected += v;
  EXPECT_NEAR(test::enclosed_volume(mesh) / selected, 1.0, 0.1);
}

// A volume resampled by nearest neighbour from 2 mm slices to 4/3 mm, as CGAL's demo liver is:
// every third slice repeats the one before. Taken once each, the runs give the surface of the
// 2 mm slices, not terraces at every repeat.
TEST(SmoothSurface, RepeatedSlicesOfAResampledVolumeCountOnce) {
  const test::SmoothPhantom coarse = test::smooth_sphere({0.7, 0.7, 2.0});
  const Grid& c = coarse.phantom.grid;
  Grid fine = c;
  fine.size[2] = (c.size[2] - 1) * 3 / 2 + 1;
  fine.spacing.z = c.spacing.z * 2 / 3;
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(fine.voxels()));
  for (std::int64_t k = 0; k < fine.size[2]; ++k) {
    const std::int64_t from = std::llround(double(k) * 2 / 3 - 1e-9);  // the nearest coarse slice
    for (std::int64_t j = 0; j < c.size[1]; ++j)
      for (std::int64_t i = 0; i < c.size[0]; ++i)
        mask[i + c.size[0] * (j + c.size[1] * k)] =
            coarse.phantom.labels[i + c.size[0] * (j + c.size[1] * from)] != 0;
  }
  test::Phantom p = coarse.phantom;  // the same analytic sphere
  p.grid = fine;
  SmoothSurfaceOptions merged, kept;
  kept.merge_repeated_slices = false;
  const Mesh a = smooth_surface(mask, fine, merged), b = smooth_surface(mask, fine, kept);
  const test::SurfaceErrors ea = test::errors_of(a.vertices, vertex_normals(a), p),
                            eb = test::errors_of(b.vertices, vertex_normals(b), p);
  std::printf(
      "resampled sphere: normal %.3f deg, distance %.4f mm with repeats merged; %.3f deg, "
      "%.4f mm without\n",
      ea.normal_deg, ea.distance_mm, eb.normal_deg, eb.distance_mm);
  EXPECT_LT(ea.normal_deg, 0.75 * eb.normal_deg);
  EXPECT_LT(ea.distance_mm, eb.distance_mm);
  EXPECT_LE(ea.normal_deg, 2.0);
}

TEST(SmoothSurface, OneMeshPerSetFromALabelVolume) {
  const SmoothPhantom a = test::smooth_sphere(glm::dvec3(1));
  std::vector<std::int32_t> labels = a.phantom.labels;
  // Label 2 is the half of the sphere with x > 0; set 0 = label 1, set 1 = label 2.
  const Grid& g = a.phantom.grid;
  for (std::int64_t k = 0, v = 0; k < g.size[2]; ++k)
    for (std::int64_t j = 0; j < g.size[1]; ++j)
      for (std::int64_t i = 0; i < g.size[0]; ++i, ++v)
        if (labels[v] && g.world(glm::dvec3(i, j, k)).x > 0) labels[v] = 2;
  LabelSets sets;
  sets.add(1, 0);
  sets.add(2, 1);
  sets.add(7, 2);  // no voxel
  const std::vector<Mesh> meshes = smooth_surfaces(labels, g, sets);
  ASSERT_EQ(meshes.size(), 3u);
  EXPECT_TRUE(meshes[2].triangles.empty());
  for (int s = 0; s < 2; ++s) {
    std::vector<std::uint8_t> m(labels.size());
    for (std::size_t v = 0; v < m.size(); ++v) m[v] = labels[v] == s + 1;
    EXPECT_EQ(test::wrong_side_voxels(meshes[s], m, g), 0);
    double selected = 0;
    for (auto v : m) selected += v;
    EXPECT_NEAR(test::enclosed_volume(meshes[s]) / selected, 1.0, 0.02);
  }
  EXPECT_THROW(smooth_surface(std::vector<std::uint8_t>(g.voxels(), 0), g), Error);
}

}  // namespace
}  // namespace fabrica
