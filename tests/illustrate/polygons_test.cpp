// Polygon-style drawing's plain data, against exact answers: the silhouette of a convex faceted
// shape is the outline of its projected vertices' convex hull; hidden pieces are cut where a
// nearer shape covers them; the triangle raster is the nearest ray hit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "fabrica/illustrate/polygons.h"
#include "fabrica/illustrate/shading.h"
#include "meshes.h"

namespace fabrica {
namespace {
using test::cross;
using test::distance_to_outline;
using test::hull;
using test::inside;
using test::perimeter;

Camera camera_from(const glm::dvec3& eye, Projection projection) {
  Camera c;
  c.eye = eye;
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.projection = projection;
  c.height_mm = 60;
  c.fov_deg = 20;
  return c;
}

const Viewport kView{600, 600};

glm::dvec2 pixel(const Camera& c, const glm::vec3& p) {
  double x = 0, y = 0, d = 0;
  EXPECT_TRUE(project(c, kView, glm::dvec3(p), x, y, d));
  return {x, y};
}

std::vector<glm::dvec2> projected_hull(const Camera& c, const Mesh& m) {
  std::vector<glm::dvec2> p;
  for (const auto& v : m.vertices) p.push_back(pixel(c, v));
  return hull(p);
}

// An 80-face icosphere from a direction where no face is seen edge-on.
const glm::dvec3 kEye = glm::normalize(glm::dvec3(0.31, -1, 0.47)) * 300.0;

// closed(): watertight and wound one way. An icosphere is; with a face removed (a hole) or
// turned over (wound against its neighbours), or two of its faces stacked on one edge, not.
TEST(Polygons, AClosedMeshHasEveryEdgeOnTwoFacesWoundOpposite) {
  const Mesh sphere = test::icosphere(2, 10);
  EXPECT_TRUE(closed(sphere));
  Mesh holed = sphere;
  holed.triangles.pop_back();
  EXPECT_FALSE(closed(holed));
  Mesh flipped = sphere;
  std::swap(flipped.triangles[7][0], flipped.triangles[7][1]);
  EXPECT_FALSE(closed(flipped));
  Mesh fin = sphere;
  const auto t = fin.triangles[3];
  fin.vertices.push_back({50, 50, 50});
  fin.triangles.push_back({t[1], t[0], static_cast<std::uint32_t>(fin.vertices.size() - 1)});
  EXPECT_FALSE(closed(fin)) << "an edge on three faces";
  // Two spheres, each wound one way, the second inward: one flip cannot turn both outward.
  Mesh two = sphere;
  const Mesh other = test::icosphere(2, 5, {40, 0, 0});
  const auto base = static_cast<std::uint32_t>(two.vertices.size());
  two.vertices.insert(two.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (auto t : other.triangles) two.triangles.push_back({t[0] + base, t[2] + base, t[1] + base});
  EXPECT_FALSE(closed(two));
  for (std::size_t k = sphere.triangles.size(); k < two.triangles.size(); ++k)
    std::swap(two.triangles[k][1], two.triangles[k][2]);
  EXPECT_TRUE(closed(two)) << "both outward";
  EXPECT_FALSE(closed(Mesh{}));
}

TEST(Polygons, AConvexShapesSilhouetteEdgesAreItsProjectedHullsOutline) {
  const Mesh m = test::icosphere(1, 20);
  ASSERT_EQ(m.triangles.size(), 80u);
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    SCOPED_TRACE(proj == Projection::perspective ? "perspective" : "orthographic");
    const Camera c = camera_from(kEye, proj);
    const ViewDisks v = classify(m, c, kView);
    const auto h = projected_hull(c, m);
    // Each outline edge of the hull is one mesh edge; all of it is visible.
    EXPECT_EQ(v.polygons.silhouette_edges, h.size());
    ASSERT_EQ(v.polygons.visible_edges.size(), h.size());
    double length = 0;
    for (const Segment& s : v.polygons.visible_edges) {
      const glm::dvec2 a = pixel(c, s.a), b = pixel(c, s.b);
      EXPECT_LT(distance_to_outline(a, h), 1e-4);
      EXPECT_LT(distance_to_outline(b, h), 1e-4);
      EXPECT_LT(distance_to_outline(0.5 * (a + b), h), 1e-4);
      length += glm::length(b - a);
    }
    EXPECT_NEAR(length, perimeter(h), 1e-6 * perimeter(h));
  }
}

TEST(Polygons, FrontFacesCoverTheProjectedHullOnce) {
  const Mesh m = test::icosphere(2, 20);
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    const Camera c = camera_from(kEye, proj);
    const auto front = front_facing(m, c);
    double front_area = 0, back_area = 0;
    for (std::size_t k = 0; k < m.triangles.size(); ++k) {
      const auto& t = m.triangles[k];
      // Pixels run down: a face seen counter-clockwise has a negative area here.
      const double a = -0.5 * cross(pixel(c, m.vertices[t[0]]), pixel(c, m.vertices[t[1]]),
                                    pixel(c, m.vertices[t[2]]));
      EXPECT_EQ(front[k] != 0, a > 0) << k;
      (front[k] ? front_area : back_area) += std::abs(a);
    }
    auto h = projected_hull(c, m);
    double hull_area = 0;
    for (std::size_t i = 1; i + 1 < h.size(); ++i) hull_area += 0.5 * cross(h[0], h[i], h[i + 1]);
    EXPECT_NEAR(front_area, std::abs(hull_area), 1e-6 * std::abs(hull_area));
    EXPECT_NEAR(back_area, std::abs(hull_area), 1e-6 * std::abs(hull_area));
  }
}

// The nearest triangle along each pixel's ray, by brute force (Moller-Trumbore).
TEST(Polygons, TheTriangleRasterIsTheNearestRayHit) {
  const Mesh m = test::icosphere(1, 20);
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    const Camera c = camera_from(kEye, proj);
    const Viewport vp{48, 40};
    const DiskRaster r = rasterise(m, c, vp);
    const glm::dvec3 f = c.forward(), right = c.right(), up = c.image_up();
    const double tan_half = std::tan(0.5 * c.fov_deg * 3.14159265358979323846 / 180);
    std::size_t hits = 0;
    for (int j = 0; j < vp.height; ++j)
      for (int i = 0; i < vp.width; ++i) {
        const double x = 2 * (i + 0.5) / vp.width - 1, y = 1 - 2 * (j + 0.5) / vp.height;
        glm::dvec3 o = c.eye, d = f;
        if (proj == Projection::perspective)
          d = glm::normalize(f + right * (x * tan_half * vp.aspect()) + up * (y * tan_half));
        else
          o = c.eye + right * (x * 0.5 * c.height_mm * vp.aspect()) + up * (y * 0.5 * c.height_mm);
        double best = std::numeric_limits<double>::infinity();
        for (const auto& t : m.triangles) {
          const glm::dvec3 a(m.vertices[t[0]]), e1 = glm::dvec3(m.vertices[t[1]]) - a,
                                                e2 = glm::dvec3(m.vertices[t[2]]) - a;
          const glm::dvec3 pv = glm::cross(d, e2);
          const double det = glm::dot(e1, pv);
          if (std::abs(det) < 1e-12) continue;
          const glm::dvec3 tv = o - a;
          const double u = glm::dot(tv, pv) / det;
          const glm::dvec3 qv = glm::cross(tv, e1);
          const double w = glm::dot(d, qv) / det, s = glm::dot(e2, qv) / det;
          if (u < 0 || w < 0 || u + w > 1 || s <= 0) continue;
          best = std::min(best, glm::dot(o + s * d - c.eye, f));
        }
        const float got = r.depth[static_cast<std::size_t>(j) * vp.width + i];
        if (std::isinf(best)) {
          EXPECT_TRUE(std::isinf(got)) << i << ", " << j;
        } else {
          ++hits;
          EXPECT_NEAR(got, best, 1e-3) << i << ", " << j;
        }
      }
    EXPECT_GT(hits, 100u);
  }
}

TEST(Polygons, TheDistanceInsideIsExact) {
  const Mesh m = test::icosphere(1, 20);
  const DiskRaster r = rasterise(m, camera_from(kEye, Projection::perspective), {61, 47});
  const std::vector<float> d = distance_inside(r);
  const int w = r.viewport.width, h = r.viewport.height;
  std::size_t inside = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double best = std::numeric_limits<double>::infinity();
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
          if (r.index[std::size_t(j) * w + i] < 0 || i == 0 || j == 0 || i == w - 1 || j == h - 1)
            best = std::min(best, std::hypot(double(i - x), double(j - y)));
      EXPECT_NEAR(d[std::size_t(y) * w + x], best, 1e-4) << x << ", " << y;
      inside += best > 0;
    }
  EXPECT_GT(inside, 200u);
}

// Two spheres, one half in front of the other: the far one's outline is cut where the near one
// covers it, and nowhere else.
TEST(Polygons, SilhouetteEdgesAreCutWhereANearerSurfaceHidesThem) {
  const glm::dvec3 near_c(-6, -10, 0), far_c(10, 25, 3);
  const Mesh a = test::icosphere(2, 12, near_c), b = test::icosphere(2, 12, far_c);
  const Mesh m = test::merged(a, b);
  const Camera c = camera_from({0, -300, 0}, Projection::orthographic);
  const ViewDisks v = classify(m, c, kView);
  const auto ha = projected_hull(c, a), hb = projected_hull(c, b);
  double far_visible = 0;
  for (const Segment& s : v.polygons.visible_edges) {
    const glm::dvec3 mid = 0.5 * (glm::dvec3(s.a) + glm::dvec3(s.b));
    const bool far = glm::length(mid - far_c) < glm::length(mid - near_c);
    const glm::dvec2 p = 0.5 * (pixel(c, s.a) + pixel(c, s.b));
    if (far) {
      // Not more than two pixels inside the near sphere's outline.
      EXPECT_FALSE(inside(p, ha) && distance_to_outline(p, ha) > 2.0) << p.x << ", " << p.y;
      far_visible += glm::length(pixel(c, s.b) - pixel(c, s.a));
    } else {
      EXPECT_LT(distance_to_outline(p, ha), 1e-4);
    }
  }
  // The far outline's length outside the near one's, by fine sampling.
  double expected = 0;
  for (std::size_t i = 0; i < hb.size(); ++i) {
    const glm::dvec2 p = hb[i], q = hb[(i + 1) % hb.size()];
    for (int k = 0; k < 1000; ++k)
      if (!inside(p + (q - p) * ((k + 0.5) / 1000), ha)) expected += glm::length(q - p) / 1000;
  }
  ASSERT_GT(expected, 0.3 * perimeter(hb));  // the test means something: part is hidden
  ASSERT_LT(expected, 0.9 * perimeter(hb));
  EXPECT_NEAR(far_visible, expected, 0.01 * perimeter(hb));
}

TEST(Polygons, HalftoneDisksSitAtFrontFaceMidpointsFacingTheViewer) {
  const Mesh m = test::icosphere(2, 20);
  const Camera c = camera_from(kEye, Projection::perspective);
  DiskParams p;
  p.halftone_intensity = 0.8;
  const ViewDisks v = classify(m, c, kView, p, 3);
  const glm::dvec3 light = default_light(c);
  const auto front = front_facing(m, c);
  const auto outline = projected_hull(c, m);
  std::size_t expected = 0, k = 0, cut = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const glm::dvec3 x(m.vertices[tri[0]]), y(m.vertices[tri[1]]), z(m.vertices[tri[2]]);
    const glm::dvec3 cr = glm::cross(y - x, z - x), n = glm::normalize(cr);
    const double scale = halftone_scale(glm::dot(n, light), p);
    if (!front[t] || scale <= 0) continue;
    const glm::dvec3 mid = (x + y + z) / 3.0, dir = c.view_direction(mid);
    // The radius, cut where the outline is nearer on screen than it reaches: the exact
    // distance from the midpoint to the projected outline, within the raster's 1.5 pixels. A
    // midpoint within that of the outline may get no disk.
    const double full = scale * midpoint_spacing(0.5 * glm::length(cr));
    double depth = 0, px = 0, py = 0;
    ASSERT_TRUE(project(c, kView, mid, px, py, depth));
    const double mm =
        2 * depth * std::tan(0.5 * c.fov_deg * 3.14159265358979323846 / 180) / kView.height;
    const double room = distance_to_outline({px, py}, outline) * mm;
    ASSERT_LT(k, v.halftone.size());
    const Disk& d = v.halftone[k];
    if (room < 1.5 * mm && glm::length(glm::cross(glm::dvec3(d.centre) - mid, dir)) > 1e-4)
      continue;  // none for this face
    ++k;
    ++expected;
    EXPECT_EQ(d.object, 3);
    EXPECT_EQ(d.pass, Pass::halftone);
    EXPECT_LE(d.radius, std::min(full, room + 1.5 * mm) + 1e-5);
    EXPECT_GE(d.radius, std::min(full, room - 1.5 * mm) - 1e-5);
    cut += d.radius < full - 1e-5;
    EXPECT_NEAR(glm::dot(glm::dvec3(d.normal), -dir), 1.0, 1e-6);  // facing the eye
    // On the eye's ray through the midpoint, in front of it...
    const glm::dvec3 off = glm::dvec3(d.centre) - mid;
    EXPECT_NEAR(glm::length(glm::cross(off, dir)), 0.0, 1e-4);
    EXPECT_LT(glm::dot(off, dir), 0.0);
    // ...by enough that no point of its rim is behind the face's plane.
    const double cos_tilt = std::abs(glm::dot(n, dir));
    if (std::sqrt(1 - cos_tilt * cos_tilt) / cos_tilt <= 3) {
      const glm::dvec3 in_plane = glm::normalize(n - dir * glm::dot(n, dir));
      const glm::dvec3 deepest = glm::dvec3(d.centre) - in_plane * double(d.radius);
      EXPECT_GE(glm::dot(deepest - mid, n), -1e-4);
    }
  }
  EXPECT_EQ(v.halftone.size(), expected);
  EXPECT_GT(expected, 50u);
  EXPECT_GT(cut, 5u);  // the rim's disks are cut, and the test sees it
  EXPECT_TRUE(v.occluders.empty());
  EXPECT_TRUE(v.silhouettes.empty());
}

TEST(Polygons, VerticesCarryTheirDiffuseTermAndTheScaleIsTheObjectsShading) {
  const Mesh m = test::icosphere(2, 20);
  const Camera c = camera_from(kEye, Projection::orthographic);
  DiskParams p;
  p.shading = Shading::discrete;
  p.levels = 3;
  p.object_colour = {0.8f, 0.4f, 0.2f, 0.5f};
  p.light = glm::dvec3(0, -1, 0);
  const ViewDisks v = classify(m, c, kView, p);
  const Polygons& g = v.polygons;
  ASSERT_EQ(g.positions.size(), m.vertices.size());
  ASSERT_EQ(g.scale.size(), std::size_t(kScaleEntries));
  for (std::size_t k = 0; k < m.vertices.size(); ++k) {
    const glm::dvec3 radial = glm::normalize(glm::dvec3(m.vertices[k]));
    EXPECT_GT(glm::dot(glm::dvec3(g.normals[k]), radial), 0.995);  // area-weighted, near radial
    EXPECT_NEAR(g.diffuse[k], -g.normals[k].y, 1e-6);
    EXPECT_EQ(g.tone[k], 1.0f);
  }
  for (int i = 0; i < kScaleEntries; i += 37) {
    const glm::vec4 want = shaded_colour(-1 + 2.0 * i / (kScaleEntries - 1), p);
    EXPECT_EQ(g.scale[i], want) << i;
  }
  EXPECT_EQ(g.scale[0].a, 0.5f);
}

TEST(Polygons, NoiseSetsEachVertexsTone) {
  const Mesh m = test::icosphere(2, 20);
  DiskParams p;
  p.noise_amount = 0.5;
  p.noise_scale = 5;
  const ViewDisks v = classify(m, camera_from(kEye, Projection::orthographic), kView, p);
  double lo = 2, hi = 0;
  for (std::size_t k = 0; k < m.vertices.size(); ++k) {
    const double want = 1 + 0.5 * (2 * turbulence(glm::dvec3(m.vertices[k]), p) - 1);
    EXPECT_NEAR(v.polygons.tone[k], want, 1e-6);
    lo = std::min(lo, want), hi = std::max(hi, want);
  }
  EXPECT_LT(lo, 0.9);
  EXPECT_GT(hi, 1.1);
}

TEST(Polygons, AnOpenMeshsBoundaryIsPartOfItsOutline) {
  // A square of two triangles facing the eye: its four sides are the outline.
  Mesh m;
  m.vertices = {{-10, 0, -10}, {10, 0, -10}, {10, 0, 10}, {-10, 0, 10}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};  // normal -y: toward an eye at -y
  const ViewDisks v = classify(m, camera_from({0, -300, 0}, Projection::orthographic), kView);
  EXPECT_EQ(v.polygons.silhouette_edges, 4u);
  double length = 0;
  for (const Segment& s : v.polygons.visible_edges) length += glm::length(s.b - s.a);
  EXPECT_NEAR(length, 80, 1e-4);
  // Across each of the four rim edges stands the triangle's own third vertex; across the
  // diagonal, the other triangle's.
  ASSERT_EQ(v.polygons.adjacency.size(), 2u);
  const std::array<std::uint32_t, 6> first{0, 2, 1, 0, 2, 3}, second{0, 1, 2, 0, 3, 2};
  EXPECT_EQ(v.polygons.adjacency[0], first);
  EXPECT_EQ(v.polygons.adjacency[1], second);
  // Seen from behind, the square faces away, and its rim still outlines it.
  const ViewDisks back = classify(m, camera_from({0, 300, 0}, Projection::orthographic), kView);
  EXPECT_EQ(back.polygons.silhouette_edges, 4u);
  // A closed mesh has no boundary: across every edge stands another triangle's vertex, the one
  // whose triangle holds the edge the other way round.
  const Mesh sphere = test::icosphere(1, 20);
  const auto adj = triangle_adjacency(sphere);
  for (std::size_t k = 0; k < sphere.triangles.size(); ++k)
    for (int e = 0; e < 3; ++e) {
      const auto& t = sphere.triangles[k];
      const std::uint32_t a = t[e], b = t[(e + 1) % 3], across = adj[k][2 * e + 1];
      EXPECT_NE(across, t[(e + 2) % 3]);
      bool found = false;
      for (const auto& u : sphere.triangles)
        for (int f = 0; f < 3; ++f)
          found = found || (u[f] == b && u[(f + 1) % 3] == a && u[(f + 2) % 3] == across);
      EXPECT_TRUE(found) << k << ", " << e;
    }
}

// Two closed tetrahedra sharing one edge: four triangles on it (not a manifold). Each still
// finds one wound against it across the edge, none is taken for a boundary, which glrender
// would outline in every view.
TEST(Polygons, AnEdgeOfFourTrianglesPairsEachWithOneWoundAgainstIt) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {10, 0, 0}, {5, 8, 1}, {5, 3, 9}, {5, -8, 1}, {5, -3, -9}};
  auto tetra = [&](std::array<std::uint32_t, 4> v) {
    const std::array<std::array<int, 3>, 4> faces{{{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {0, 2, 3}}};
    glm::dvec3 centre(0);
    for (auto i : v) centre += glm::dvec3(m.vertices[i]) / 4.0;
    for (const auto& f : faces) {
      std::array<std::uint32_t, 3> t{v[f[0]], v[f[1]], v[f[2]]};
      const glm::dvec3 a(m.vertices[t[0]]), b(m.vertices[t[1]]), c(m.vertices[t[2]]);
      if (glm::dot(glm::cross(b - a, c - a), a - centre) < 0) std::swap(t[1], t[2]);  // outward
      m.triangles.push_back(t);
    }
  };
  tetra({0, 1, 2, 3});
  tetra({0, 1, 4, 5});
  const EdgeTable table = edge_table(m);
  std::size_t shared = 0;
  for (std::size_t i = 0; i < table.ends.size(); ++i)
    shared += table.first[i + 1] - table.first[i] == 4;
  ASSERT_EQ(shared, 1u);
  const auto adj = triangle_adjacency(m, table);
  EXPECT_EQ(adj, triangle_adjacency(m));
  for (std::size_t k = 0; k < m.triangles.size(); ++k)
    for (int e = 0; e < 3; ++e) {
      const auto& t = m.triangles[k];
      const std::uint32_t a = t[e], b = t[(e + 1) % 3], across = adj[k][2 * e + 1];
      EXPECT_NE(across, t[(e + 2) % 3]) << "triangle " << k << " taken for a boundary";
      bool found = false;
      for (const auto& u : m.triangles)
        for (int f = 0; f < 3; ++f)
          found = found || (u[f] == b && u[(f + 1) % 3] == a && u[(f + 2) % 3] == across);
      EXPECT_TRUE(found) << k << ", " << e;
    }
}

TEST(Polygons, MeshPointsAreTheVerticesWithTheirNormals) {
  const Mesh m = test::icosphere(1, 20);
  const PointSet p = mesh_points(m);
  ASSERT_EQ(p.size(), m.vertices.size());
  EXPECT_EQ(p.normals, vertex_normals(m));
  // The 80-face icosphere's edges: 30 of the icosahedron's halves and 90 new ones.
  EXPECT_GT(p.spacing, 5.0f);
  EXPECT_LT(p.spacing, 13.0f);
}

}  // namespace
}  // namespace fabrica
