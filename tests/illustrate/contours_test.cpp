// Silhouettes along a surface's contour (contours.h) on an icosphere: the contour where the exact
// sphere's is, closed loops, disks seen edge-on, and classify() drawing them in place of the
// paper's band.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <map>
#include <tuple>

#include "fabrica/illustrate/contours.h"
#include "fabrica/illustrate/disks.h"
#include "meshes.h"
#include "sphere_points.h"

namespace fabrica {
namespace {

const glm::dvec3 kCentre(3, -2, 5);
constexpr double kRadius = 20;

// The icosphere with its exact normals (radial), as the contour's reference.
SampledSurface exact_sphere(int levels) {
  SampledSurface s;
  s.mesh = test::icosphere(levels, kRadius, kCentre);
  for (const auto& v : s.mesh.vertices)
    s.normals.push_back(glm::vec3(glm::normalize(glm::dvec3(v) - kCentre)));
  return s;
}

Camera camera_at(const glm::dvec3& eye, Projection projection) {
  Camera c;
  c.eye = eye;
  c.target = kCentre;
  c.up = {0, 0, 1};
  c.projection = projection;
  c.height_mm = 60;
  return c;
}

// Each end shared by exactly two segments: the segments close into loops.
void expect_closed_loops(const std::vector<Segment>& segments) {
  std::map<std::tuple<float, float, float>, int> ends;
  for (const Segment& s : segments)
    for (const glm::vec3& p : {s.a, s.b}) ++ends[{p.x, p.y, p.z}];
  for (const auto& [p, n] : ends) EXPECT_EQ(n, 2) << std::get<0>(p) << " " << std::get<1>(p);
}

// A contour curve shorter than kShortestContour mean edges is left out: beside the large
// sphere, a bump-sized sphere's loop (5 mm round, under the 8 mm that six mean edges make) goes,
// a small sphere's (12.6 mm) stays, whole.
TEST(Contours, CurvesShorterThanSixEdgesAreLeftOut) {
  SampledSurface s = exact_sphere(4);
  auto add = [&](double r, const glm::dvec3& centre) {
    const Mesh m = test::icosphere(2, r, centre);
    const auto base = static_cast<std::uint32_t>(s.mesh.vertices.size());
    for (const auto& v : m.vertices) {
      s.mesh.vertices.push_back(v);
      s.normals.push_back(glm::vec3(glm::normalize(glm::dvec3(v) - centre)));
    }
    for (const auto& t : m.triangles)
      s.mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  };
  const glm::dvec3 tiny = kCentre + glm::dvec3(30, 0, 0), small = kCentre + glm::dvec3(-30, 0, 0);
  add(0.8, tiny);
  add(2.0, small);
  double edges = 0;
  for (const auto& t : s.mesh.triangles)
    for (int k = 0; k < 3; ++k)
      edges += glm::length(glm::dvec3(s.mesh.vertices[t[k]]) -
                           glm::dvec3(s.mesh.vertices[t[(k + 1) % 3]]));
  edges /= 3.0 * s.mesh.triangles.size();
  ASSERT_GT(kShortestContour * edges, 2 * 3.14159265 * 0.8);
  ASSERT_LT(kShortestContour * edges, 2 * 3.14159265 * 2.0);
  const Camera c = camera_at(kCentre + glm::dvec3(0.3, -100, 0.2), Projection::orthographic);
  double on_tiny = 0, on_small = 0, on_large = 0;
  for (const Segment& seg : contour_segments(s, c)) {
    const glm::dvec3 m = 0.5 * (glm::dvec3(seg.a) + glm::dvec3(seg.b));
    const double l = glm::length(glm::dvec3(seg.b - seg.a));
    (glm::length(m - tiny) < 2 ? on_tiny : glm::length(m - small) < 3 ? on_small : on_large) += l;
  }
  EXPECT_EQ(on_tiny, 0);
  EXPECT_NEAR(on_small, 2 * 3.14159265 * 2.0, 0.1 * 2 * 3.14159265 * 2.0);
  EXPECT_NEAR(on_large, 2 * 3.14159265 * kRadius, 0.02 * 2 * 3.14159265 * kRadius);
}

TEST(Contours, OrthographicSphereContourIsItsGreatCircle) {
  const SampledSurface s = exact_sphere(5);
  const Camera c = camera_at(kCentre + glm::dvec3(0.3, -100, 0.2), Projection::orthographic);
  const std::vector<Segment> segments = contour_segments(s, c);
  ASSERT_GT(segments.size(), 100u);
  double length = 0;
  for (const Segment& seg : segments) {
    length += glm::length(glm::dvec3(seg.b - seg.a));
    for (const glm::dvec3 p : {glm::dvec3(seg.a), glm::dvec3(seg.b)}) {
      // n . v is linear along an edge with radial normals, so its zero is on the plane through
      // the centre across the view, on an edge: within a chord's sag of the sphere.
      EXPECT_NEAR(glm::dot(p - kCentre, c.forward()), 0.0, 1e-4);
      EXPECT_LE(glm::length(p - kCentre), kRadius + 1e-4);
      EXPECT_GE(glm::length(p - kCentre), kRadius * 0.999);
    }
  }
  EXPECT_NEAR(length, 2 * M_PI * kRadius, 0.005 * 2 * M_PI * kRadius);
  expect_closed_loops(segments);
}

TEST(Contours, PerspectiveSphereContourIsWhereTheRaysGraze) {
  const SampledSurface s = exact_sphere(5);
  const glm::dvec3 eye = kCentre + glm::dvec3(10, -80, 30);
  const Camera c = camera_at(eye, Projection::perspective);
  const std::vector<Segment> segments = contour_segments(s, c);
  ASSERT_GT(segments.size(), 100u);
  double worst = 0;
  for (const Segment& seg : segments)
    for (const glm::dvec3 p : {glm::dvec3(seg.a), glm::dvec3(seg.b)})
      worst =
          std::max(worst, std::abs(glm::dot(glm::normalize(p - kCentre), glm::normalize(p - eye))));
  // The exact contour has n . v = 0; an icosphere of 2.3 degree edges is off by a small part.
  EXPECT_LT(worst, 0.01);
  expect_closed_loops(segments);
}

TEST(Contours, DisksAreEdgeOnAndLiftedAsThePenNeeds) {
  const SampledSurface s = exact_sphere(4);
  const glm::dvec3 eye = kCentre + glm::dvec3(0, -90, 20);
  const Camera c = camera_at(eye, Projection::perspective);
  const Viewport viewport{300, 200};
  const std::vector<Segment> segments = contour_segments(s, c);
  const glm::vec4 ink(0.1f, 0.2f, 0.3f, 1);
  const double lift = 0.7, pen = 3;
  const std::vector<Disk> disks = contour_disks(s, c, viewport, pen, lift, ink, 4);
  ASSERT_EQ(disks.size(), segments.size());
  for (std::size_t k = 0; k < disks.size(); ++k) {
    const Disk& d = disks[k];
    const glm::dvec3 mid = 0.5 * (glm::dvec3(segments[k].a) + glm::dvec3(segments[k].b));
    const glm::dvec3 to = glm::normalize(mid - eye), n(d.normal);
    // Through the segment's direction and the eye ray, facing out of the sphere.
    EXPECT_NEAR(glm::length(n), 1.0, 1e-5);
    EXPECT_NEAR(glm::dot(n, to), 0.0, 1e-5);
    EXPECT_NEAR(glm::dot(n, glm::dvec3(segments[k].b - segments[k].a)), 0.0, 1e-4);
    EXPECT_GT(glm::dot(n, mid - kCentre), 0.0);
    // On the ray from the eye through the segment's midpoint, lifted toward the eye by
    // sqrt(2 R d) for d half the pen (pixels of the viewport at the midpoint's depth), R the
    // sphere's radius (that of the icosphere's n . v gradient within a few per cent), between
    // 2 `lift` and 4 `lift`.
    const double pixel =
        2 * std::tan(glm::radians(c.fov_deg) / 2) * glm::dot(mid - eye, c.forward()) / 200;
    const double need = std::clamp(std::sqrt(2 * kRadius * 0.5 * pen * pixel), 2 * lift, 4 * lift);
    const glm::dvec3 centre(d.centre);
    EXPECT_NEAR(glm::length(glm::cross(glm::normalize(centre - eye), to)), 0.0, 1e-5);
    EXPECT_NEAR(glm::length(mid - eye) - glm::length(centre - eye), need, 0.05 * need);
    EXPECT_NEAR(d.radius, 0.5 * glm::length(glm::dvec3(segments[k].b - segments[k].a)), 1e-5);
    EXPECT_EQ(d.colour, ink);
    EXPECT_EQ(d.pass, Pass::silhouette);
    EXPECT_EQ(d.object, 4);
  }
  // Orthographic: the pixel is the visible height over the rows; what the pen needs, at least
  // 2 lift and at most 4 lift.
  Camera o = c;
  o.projection = Projection::orthographic;
  const std::vector<Segment> across = contour_segments(s, o);
  const glm::dvec3 mid = 0.5 * (glm::dvec3(across[0].a) + glm::dvec3(across[0].b));
  const double need = std::sqrt(2 * kRadius * 0.5 * pen * o.height_mm / 200);
  for (const double l : {0.01, need / 4 * 1.5, need})
    EXPECT_NEAR(glm::dot(mid - glm::dvec3(contour_disks(s, o, viewport, pen, l, ink)[0].centre),
                         o.forward()),
                std::clamp(need, 2 * l, 4 * l), 0.05 * need)
        << l;
}

// A vertex exactly on the contour is on one side: the loop neither breaks nor doubles there.
TEST(Contours, AContourThroughAVertexStaysOneLoop) {
  SampledSurface s = exact_sphere(3);
  // Looking along x: the vertices with x = centre's lie exactly on the contour.
  const Camera c = camera_at(kCentre + glm::dvec3(-100, 0, 0), Projection::orthographic);
  std::size_t on = 0;
  for (const auto& v : s.mesh.vertices) on += std::abs(v.x - kCentre.x) < 1e-6;
  ASSERT_GT(on, 0u);
  expect_closed_loops(contour_segments(s, c));
}

TEST(Contours, ClassifyDrawsTheContourInPlaceOfTheBand) {
  PointSet p = test::fibonacci_sphere(kCentre, kRadius, 4000);
  p.surface = std::make_shared<SampledSurface>(exact_sphere(4));
  const Camera c = camera_at(kCentre + glm::dvec3(0, -100, 0), Projection::orthographic);
  DiskParams d;
  const ViewDisks v = classify(p, c, {200, 200}, d, 2);
  const std::size_t contour = contour_segments(*p.surface, c).size();
  EXPECT_EQ(v.silhouettes.size(), contour);
  EXPECT_EQ(v.silhouette_count(), contour);
  EXPECT_EQ(v.occluders.size(), p.size());  // every point occludes
  // On the contour, lifted toward the eye by what the pen (2 px of 60 mm over 200) needs,
  // sqrt(2 R 0.3), above one occluder radius (S_all h, 1.1 mm) and below four.
  const glm::dvec3 q = glm::dvec3(v.silhouettes[0].centre) - kCentre;
  EXPECT_NEAR(-glm::dot(q, c.forward()), std::sqrt(2 * kRadius * 0.3), 0.15);
  EXPECT_NEAR(glm::length(q - glm::dot(q, c.forward()) * c.forward()), kRadius, 0.03);
  // No halftone in the band where the paper's silhouette points would be.
  d.halftone_area = 2.0;
  for (const Disk& h : classify(p, c, {200, 200}, d).halftone)
    EXPECT_GT(std::abs(glm::dot(glm::dvec3(h.normal), c.forward())), d.silhouette_threshold);
  // Unmade occluders, made contour disks beside them.
  d.make_disks = false;
  const ViewDisks u = classify(p, c, {200, 200}, d);
  EXPECT_FALSE(u.unmade.empty());
  EXPECT_EQ(u.unmade.classes.silhouettes, 0u);
  EXPECT_EQ(u.silhouettes.size(), contour);
  EXPECT_EQ(u.silhouette_count(), contour);
  // Without contours, or without a surface: the paper's |n . v| <= T_sil.
  d.make_disks = true;
  d.contours = false;
  const ViewDisks band = classify(p, c, {200, 200}, d);
  std::size_t expected = 0;
  for (const auto& n : p.normals)
    expected += std::abs(glm::dot(glm::dvec3(n), c.forward())) <= d.silhouette_threshold;
  EXPECT_EQ(band.silhouettes.size(), expected);
  p.surface = nullptr;
  d.contours = true;
  EXPECT_EQ(classify(p, c, {200, 200}, d).silhouettes.size(), expected);
}

TEST(Contours, PointSetsKeepAndJoinTheirSurfaces) {
  PointSet a = test::fibonacci_sphere(kCentre, kRadius, 500);
  PointSet b = test::fibonacci_sphere(kCentre + glm::dvec3(50, 0, 0), kRadius, 500);
  a.surface = std::make_shared<SampledSurface>(exact_sphere(1));
  b.surface = std::make_shared<SampledSurface>(exact_sphere(2));
  EXPECT_EQ(a.clone().surface, a.surface);
  EXPECT_EQ(thinned(a, 100).surface, a.surface);
  PointSet joined = a.clone();
  joined.append(b);
  ASSERT_TRUE(joined.surface);
  const Mesh& m = joined.surface->mesh;
  EXPECT_EQ(m.vertices.size(), a.surface->mesh.vertices.size() + b.surface->mesh.vertices.size());
  EXPECT_EQ(m.triangles.size(),
            a.surface->mesh.triangles.size() + b.surface->mesh.triangles.size());
  EXPECT_EQ(joined.surface->normals.size(), m.vertices.size());
  EXPECT_EQ(m.triangles.back()[0],
            b.surface->mesh.triangles.back()[0] + a.surface->mesh.vertices.size());
  EXPECT_EQ(a.surface->mesh.vertices.size(), exact_sphere(1).mesh.vertices.size());  // unchanged
  PointSet bare = test::fibonacci_sphere(kCentre, kRadius, 50);
  joined.append(bare);
  EXPECT_FALSE(joined.surface);  // part of it has none
  // The meshes' own normals (Mesh::normals) join where both have them, else none.
  auto own = [](int levels, float z) {
    SampledSurface s = exact_sphere(levels);
    s.mesh.normals.assign(s.mesh.vertices.size(), glm::vec3(0, 0, z));
    return std::make_shared<SampledSurface>(s);
  };
  a.surface = own(1, 1);
  b.surface = own(2, -1);
  PointSet both = a.clone();
  both.append(b);
  const Mesh& j = both.surface->mesh;
  ASSERT_EQ(j.normals.size(), j.vertices.size());
  EXPECT_EQ(j.normals.front(), glm::vec3(0, 0, 1));
  EXPECT_EQ(j.normals.back(), glm::vec3(0, 0, -1));
  b.surface = std::make_shared<SampledSurface>(exact_sphere(2));
  PointSet one = a.clone();
  one.append(b);
  EXPECT_TRUE(one.surface->mesh.normals.empty());
}

// An octahedron's vertex normals are its axes, by symmetry; a vertex on no face gets +z.
TEST(Contours, SampledSurfaceNormalsAreTheFacesMean) {
  Mesh m;
  m.vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {7, 7, 7}};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                 {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  const auto s = sampled_surface(m);
  ASSERT_EQ(s->normals.size(), 7u);
  for (std::size_t k = 0; k < 6; ++k)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(s->normals[k][a], m.vertices[k][a], 1e-6) << k;
  EXPECT_EQ(s->normals[6], glm::vec3(0, 0, 1));
  EXPECT_EQ(s->mesh.triangles, m.triangles);
}

}  // namespace
}  // namespace fabrica
