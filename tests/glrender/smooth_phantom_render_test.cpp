// Pictures of the smooth surface (extract/smooth_surface.h) on phantoms voxelised as scans are,
// at 1024 x 1024: no terraces inked inside a thick-slice sphere's outline, smooth shading across
// its slices, its contour where the exact sphere's is, and halftone dots that are not a lattice.
// FABRICA_TEST_IMAGES=DIR keeps the images.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <glm/geometric.hpp>

#include "../extract/phantoms.h"
#include "fabrica/extract/mesh.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/smooth_surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/polygons.h"
#include "phantom_images.h"

namespace fabrica::gl {
namespace {

constexpr int kSize = test::kPhantomImageSize;

std::vector<std::uint8_t> mask_of(const test::Phantom& p) {
  std::vector<std::uint8_t> m(p.labels.size());
  for (std::size_t k = 0; k < m.size(); ++k) m[k] = p.labels[k] != 0;
  return m;
}

// Orthographic along +y (across the slices of a volume whose thick axis is z), centred on `c`.
Camera looking_along_y(const glm::dvec3& c, double height_mm) {
  Camera cam;
  cam.eye = c + glm::dvec3(0, -1000, 0);
  cam.target = c;
  cam.up = {0, 0, 1};
  cam.projection = Projection::orthographic;
  cam.height_mm = height_mm;
  return cam;
}

Image render(const ViewDisks& disks, const Camera& c, const std::string& name) {
  return test::render_phantom_image(disks, c, name);
}

// The sphere's centre and radius, as smooth_sphere() makes it.
const glm::dvec3 kCentre(0.31, -0.17, 0.23);
constexpr double kRadius = 40, kHeight = 100;  // mm; 10.24 px a mm

// Pixel (x, y)'s distance in mm from the sphere's projected centre.
double rho(int x, int y) {
  const double s = kHeight / kSize;
  return std::hypot((x + 0.5 - kSize / 2.0) * s, (y + 0.5 - kSize / 2.0) * s);
}

DiskParams standard(double t_sil) {
  DiskParams d;
  d.object_colour = {0.9f, 0.9f, 0.9f, 1};  // its darkest shade, 0.18, is lighter than ink
  d.halftone = false;
  d.shading = Shading::standard;
  d.silhouette_threshold = t_sil;
  return d;
}

struct Interior {
  double ink = 0;        // the share of interior pixels that are ink
  double laplacian = 0;  // mean |Laplacian| of the luminance after a 1 px Gaussian, 0-1 scale
};

// Pixels more than 3 mm inside the exact outline: ink (darker than the shading can be) and the
// smoothness of the shading.
Interior interior(const Image& im) {
  std::vector<double> lum(kSize * kSize), blurred(kSize * kSize);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) lum[y * kSize + x] = im.pixel(x, y)[0] / 255.0;
  const double w[3] = {std::exp(-0.5), 1.0, std::exp(-0.5)};
  const double sum = w[0] + w[1] + w[2];
  std::vector<double> tmp(lum.size());
  for (int y = 0; y < kSize; ++y)
    for (int x = 1; x + 1 < kSize; ++x)
      tmp[y * kSize + x] = (w[0] * lum[y * kSize + x - 1] + w[1] * lum[y * kSize + x] +
                            w[2] * lum[y * kSize + x + 1]) /
                           sum;
  for (int y = 1; y + 1 < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      blurred[y * kSize + x] = (w[0] * tmp[(y - 1) * kSize + x] + w[1] * tmp[y * kSize + x] +
                                w[2] * tmp[(y + 1) * kSize + x]) /
                               sum;
  Interior r;
  std::size_t n = 0;
  for (int y = 2; y + 2 < kSize; ++y)
    for (int x = 2; x + 2 < kSize; ++x) {
      if (rho(x, y) > kRadius - 3) continue;
      ++n;
      r.ink += im.pixel(x, y)[0] < 40;
      const std::size_t k = y * kSize + x;
      r.laplacian += std::abs(blurred[k - 1] + blurred[k + 1] + blurred[k - kSize] +
                              blurred[k + kSize] - 4 * blurred[k]);
    }
  r.ink /= double(n);
  r.laplacian /= double(n);
  return r;
}

// The 5 mm sphere seen across its slices, as points and as polygons: no terrace edge inked inside
// the outline, and the shading smooth (a wedding cake steps at every slice).
TEST(SmoothPhantomRender, AThickSliceSphereShowsNoTerraces) {
  const test::SmoothPhantom sp = test::smooth_sphere({0.7, 0.7, 5});
  const Mesh mesh = smooth_surface(mask_of(sp.phantom), sp.phantom.grid);
  const PointSet points = surface_samples(mesh, sp.phantom.grid);
  const Camera c = looking_along_y(kCentre, kHeight);
  const DiskParams d = standard(0.2);
  const Interior as_points =
      interior(render(classify(points, c, {kSize, kSize}, d), c, "sphere5_points"));
  const PointSet vertices = mesh_points(mesh);
  const Interior as_polygons = interior(
      render(classify_object(vertices, mesh, c, {kSize, kSize}, d, 0), c, "sphere5_polygons"));
  RecordProperty("ink_points", std::to_string(as_points.ink));
  RecordProperty("ink_polygons", std::to_string(as_polygons.ink));
  std::printf(
      "5 mm sphere: ink inside the outline %.4f%% (points), %.4f%% (polygons); mean "
      "|Laplacian| %.5f (points), %.5f (polygons)\n",
      100 * as_points.ink, 100 * as_polygons.ink, as_points.laplacian, as_polygons.laplacian);
  EXPECT_LE(as_points.ink, 0.002);
  EXPECT_LE(as_polygons.ink, 0.002);
  EXPECT_LE(as_points.laplacian, 4e-3);
  EXPECT_LE(as_polygons.laplacian, 4e-3);
}

// The structure factor of 2D points: S(k) = |sum_j exp(-i k.x_j)|^2 / N, its largest value over
// wave numbers from 0.6 to 2.2 cycles per dot spacing (sqrt(area / N)), every direction. Random
// dots give about 9 at most over that ring, Poisson-disk dots about 10, a lattice N / 3 or more.
double structure_factor_peak(const std::vector<glm::dvec2>& x, double area) {
  const double spacing = std::sqrt(area / double(x.size()));
  double peak = 0;
  for (int ir = 0; ir <= 32; ++ir) {
    const double cycles = 0.6 + 1.6 * ir / 32.0;
    const double k = 2 * M_PI * cycles / spacing;
    for (int ia = 0; ia < 90; ++ia) {
      const double a = M_PI * ia / 90.0;
      const glm::dvec2 kv(k * std::cos(a), k * std::sin(a));
      std::complex<double> s = 0;
      for (const auto& p : x) s += std::polar(1.0, -glm::dot(kv, p));
      peak = std::max(peak, std::norm(s) / double(x.size()));
    }
  }
  return peak;
}

// The halftone dots within 25 mm of the sphere's centre on screen, in the view's (x, z) plane.
std::vector<glm::dvec2> central_dots(const ViewDisks& v) {
  std::vector<glm::dvec2> x;
  for (const auto& disk : v.halftone) {
    const glm::dvec3 q = glm::dvec3(disk.centre) - kCentre;
    if (std::hypot(q.x, q.z) < 25) x.emplace_back(q.x, q.z);
  }
  return x;
}

// Halftone dots of the 1 mm sphere facing the eye (within 25 mm of the centre on screen, where
// the surface is within 39 degrees of facing it): blue noise, not the voxel lattice.
TEST(SmoothPhantomRender, HalftoneDotsAreNotALattice) {
  const test::SmoothPhantom sp = test::smooth_sphere({1, 1, 1});
  const Mesh mesh = smooth_surface(mask_of(sp.phantom), sp.phantom.grid);
  const Camera c = looking_along_y(kCentre, kHeight);
  DiskParams d;
  d.halftone = true;
  d.halftone_area = 2.0;  // dots everywhere
  auto dots = [&](const PointSet& p) { return central_dots(classify(p, c, {kSize, kSize}, d)); };
  const std::vector<glm::dvec2> surface = dots(surface_samples(mesh, sp.phantom.grid));
  ASSERT_GT(surface.size(), 1000u);
  const double area = M_PI * 25 * 25;
  const double peak = structure_factor_peak(surface, area);
  // The paper's voxel shell, for comparison: its dots sit on the lattice.
  LabelSets sets;
  sets.add(1, 0);
  const std::vector<glm::dvec2> voxels =
      dots(surface_points(sp.phantom.labels, sp.phantom.grid, sets)[0]);
  const double voxel_peak = structure_factor_peak(voxels, area);
  RecordProperty("structure_factor_peak", std::to_string(peak));
  std::printf("halftone dots: structure-factor peak %.1f (%zu dots); voxel shell %.1f (%zu)\n",
              peak, surface.size(), voxel_peak, voxels.size());
  EXPECT_LE(peak, 20);
  EXPECT_GT(voxel_peak, 20);  // the measure sees a lattice
}

// The same for the sphere's smooth surface drawn as polygons: dots at blue-noise sites on it
// (add_dot_sites()), where one at each triangle's centroid put them on the voxel lattice.
TEST(SmoothPhantomRender, PolygonHalftoneDotsAreNotALattice) {
  const test::SmoothPhantom sp = test::smooth_sphere({1, 1, 1});
  Mesh mesh = smooth_surface(mask_of(sp.phantom), sp.phantom.grid);
  const Camera c = looking_along_y(kCentre, kHeight);
  DiskParams d;
  d.halftone = true;
  d.halftone_area = 2.0;  // dots everywhere
  d.silhouettes = false;
  auto dots = [&](const Mesh& m) { return central_dots(classify(m, c, {kSize, kSize}, d)); };
  const double area = M_PI * 25 * 25;
  const std::vector<glm::dvec2> centroids = dots(mesh);
  add_dot_sites(mesh);
  ASSERT_EQ(mesh.dot_sites.size(), mesh.triangles.size());
  const std::vector<glm::dvec2> sites = dots(mesh);
  // As many dots either way (one a triangle), so the tone is the same.
  EXPECT_NEAR(double(sites.size()) / double(centroids.size()), 1.0, 0.05);
  const double peak = structure_factor_peak(sites, area);
  const double centroid_peak = structure_factor_peak(centroids, area);
  std::printf(
      "polygon halftone dots: structure-factor peak %.1f (%zu dots); centroids %.1f (%zu)\n", peak,
      sites.size(), centroid_peak, centroids.size());
  EXPECT_LE(peak, 20);
  EXPECT_GT(centroid_peak, 20);  // the measure sees the lattice of the triangles' centroids
}

struct ContourFit {
  double recall = 0;     // of the exact circle, inked within 2 px
  double precision = 0;  // of the ink, within 2 px of the exact circle
};

ContourFit contour_fit(const Image& im) {
  const double px = kSize / kHeight;  // pixels a mm
  std::size_t ink = 0, ink_near = 0, contour = 0, found = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      if (im.pixel(x, y)[0] < 60) {
        ++ink;
        ink_near += std::abs(rho(x, y) - kRadius) * px <= 2.0;
      }
  for (int k = 0; k < 4000; ++k) {
    const double a = 2 * M_PI * k / 4000;
    const double fx = kSize / 2.0 + kRadius * px * std::cos(a),
                 fy = kSize / 2.0 + kRadius * px * std::sin(a);
    ++contour;
    bool hit = false;
    for (int dy = -2; dy <= 2 && !hit; ++dy)
      for (int dx = -2; dx <= 2 && !hit; ++dx) {
        const int x = int(std::floor(fx)) + dx, y = int(std::floor(fy)) + dy;
        if (std::hypot(x + 0.5 - fx, y + 0.5 - fy) <= 2.0) hit = im.pixel(x, y)[0] < 60;
      }
    found += hit;
  }
  return {double(found) / contour, double(ink_near) / std::max<std::size_t>(1, ink)};
}

// The 1 mm sphere's contour against the exact circle: all of it inked within 2 px, and the ink
// within 2 px of it. The line runs along the smooth surface's contour (DiskParams::contours),
// with the default T_sil; the paper's band of silhouette points, for comparison, even at a thin
// T_sil = 0.04 (at 10 px a mm 0.2 inks 0.8 mm inside the contour), runs from 1.5 px inside to
// 3 px outside: its disks sit 0.1 spacing out along their normals.
TEST(SmoothPhantomRender, ContourFollowsTheExactCircle) {
  const test::SmoothPhantom sp = test::smooth_sphere({1, 1, 1});
  const Mesh mesh = smooth_surface(mask_of(sp.phantom), sp.phantom.grid);
  const Camera c = looking_along_y(kCentre, kHeight);
  const PointSet points = surface_samples(mesh, sp.phantom.grid);
  ASSERT_TRUE(points.surface);
  const ContourFit line =
      contour_fit(render(classify(points, c, {kSize, kSize}, standard(0.2)), c, "sphere1_contour"));
  DiskParams band = standard(0.04);
  band.contours = false;
  const ContourFit paper =
      contour_fit(render(classify(points, c, {kSize, kSize}, band), c, "sphere1_band"));
  RecordProperty("recall", std::to_string(line.recall));
  RecordProperty("precision", std::to_string(line.precision));
  std::printf(
      "1 mm sphere contour: recall %.4f, precision %.4f; the paper's band (T_sil 0.04): recall "
      "%.4f, precision %.4f\n",
      line.recall, line.precision, paper.recall, paper.precision);
  EXPECT_GE(line.recall, 0.98);
  EXPECT_GE(line.precision, 0.95);
  EXPECT_GT(line.precision, paper.precision);
}

// The same sphere drawn as polygons: the surface's contour (Polygons::contour, from its vertex
// normals) against the exact circle, and the paper's edges between front and back faces, which
// follow the mesh's crinkles (within its cells) for comparison. The exporters' lines
// (Polygons::visible_edges) are the contour's visible pieces: on the circle too.
TEST(SmoothPhantomRender, PolygonContourFollowsTheExactCircle) {
  const test::SmoothPhantom sp = test::smooth_sphere({1, 1, 1});
  const Mesh mesh = smooth_surface(mask_of(sp.phantom), sp.phantom.grid);
  ASSERT_TRUE(mesh.smooth);
  const Camera c = looking_along_y(kCentre, kHeight);
  const ViewDisks v = classify(mesh, c, {kSize, kSize}, standard(0.2));
  ASSERT_FALSE(v.polygons.contour.empty());
  const ContourFit line = contour_fit(render(v, c, "sphere1_polygon_contour"));
  DiskParams edges = standard(0.2);
  edges.contours = false;
  const ViewDisks e = classify(mesh, c, {kSize, kSize}, edges);
  EXPECT_TRUE(e.polygons.contour.empty());
  const ContourFit paper = contour_fit(render(e, c, "sphere1_polygon_edges"));
  // The exporters' segments: every point of them within 2 px of the circle.
  const double px = kHeight / kSize;
  double worst = 0, length = 0;
  for (const Segment& s : v.polygons.visible_edges)
    for (double t : {0.0, 0.5, 1.0}) {
      const glm::dvec3 q = glm::dvec3(s.a) + t * (glm::dvec3(s.b) - glm::dvec3(s.a)) - kCentre;
      worst = std::max(worst, std::abs(std::hypot(q.x, q.z) - kRadius) / px);
      if (t == 0) length += std::hypot(s.b.x - s.a.x, s.b.z - s.a.z);  // on screen, in mm
    }
  std::printf(
      "1 mm sphere as polygons: contour recall %.4f, precision %.4f; the paper's edges: recall "
      "%.4f, precision %.4f; exported lines %.1f mm (the circle %.1f), at most %.2f px off\n",
      line.recall, line.precision, paper.recall, paper.precision, length,
      2 * 3.14159265358979 * kRadius, worst);
  EXPECT_GE(line.recall, 0.98);
  EXPECT_GE(line.precision, 0.95);
  EXPECT_LE(worst, 2.0);
  EXPECT_NEAR(length, 2 * 3.14159265358979 * kRadius, 0.02 * 2 * 3.14159265358979 * kRadius);
}

// A voxel cube seen across a corner, as points: its outline bends sharply at the cube's rounded
// edges, where the occluder disks tangent to the surface reached past the contour's line (the
// object's colour on the background beyond the surface, in slivers). glrender clips them to the
// surface's projection (ViewDisks::clip): no pixel of the object's colour more than a pixel outside
// the triangles' own coverage (illustrate's raster of the mesh, not glrender's). And the line runs
// along it: lifted one disk radius, the tangent disks hid it in dashes along the edges.
TEST(SmoothPhantomRender, OccludersStayInsideTheSurfacesOutline) {
  const test::CubeAcrossACorner cube = test::cube_across_a_corner();
  const Mesh mesh = smooth_surface(cube.mask, cube.grid);
  const PointSet points = surface_samples(mesh, cube.grid);
  ASSERT_TRUE(points.surface);
  const Camera& c = cube.camera;
  DiskParams d = standard(0.2);
  d.object_colour = {0.9f, 0.1f, 0.1f, 1};
  const ViewDisks v = classify(points, c, {kSize, kSize}, d);
  ASSERT_TRUE(v.clip);
  const Image im = render(v, c, "cube_outline");
  const DiskRaster cover = rasterise(mesh, c, {kSize, kSize});
  auto covered = [&](int x, int y) {
    for (int j = std::max(0, y - 1); j <= std::min(kSize - 1, y + 1); ++j)
      for (int i = std::max(0, x - 1); i <= std::min(kSize - 1, x + 1); ++i)
        if (cover.index[std::size_t(j) * kSize + i] >= 0) return true;
    return false;
  };
  std::size_t outside = 0, object = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const auto* p = im.pixel(x, y);
      if (p[0] < p[1] + 60) continue;  // white background, black ink: the object is red
      ++object;
      outside += !covered(x, y);
    }
  // And the line along the whole outline: ink within 2 px of every pixel of the coverage's edge.
  auto inked_near = [&](int x, int y) {
    for (int j = std::max(0, y - 2); j <= std::min(kSize - 1, y + 2); ++j)
      for (int i = std::max(0, x - 2); i <= std::min(kSize - 1, x + 2); ++i)
        if (const auto* p = im.pixel(i, j); std::max({p[0], p[1], p[2]}) < 90) return true;
    return false;
  };
  std::size_t edge = 0, inked = 0;
  for (int y = 1; y + 1 < kSize; ++y)
    for (int x = 1; x + 1 < kSize; ++x) {
      auto in = [&](int i, int j) { return cover.index[std::size_t(j) * kSize + i] >= 0; };
      if (!in(x, y) || (in(x - 1, y) && in(x + 1, y) && in(x, y - 1) && in(x, y + 1))) continue;
      ++edge;
      inked += inked_near(x, y);
    }
  const double recall = double(inked) / double(std::max<std::size_t>(edge, 1));
  std::printf(
      "cube seen across a corner: %zu object pixels, %zu beyond its outline; outline inked %.4f\n",
      object, outside, recall);
  EXPECT_GT(object, 100000u);
  EXPECT_EQ(outside, 0u);
  // 0.807 with the line lifted one disk radius, 0.868 at two; 0.979 with the outline's own
  // normals (outline_normals()): the mesh's normals, averaged over a few cells, rounded the
  // corners inside the triangles' own sharper ones, where the contour ran over the surface's
  // front, hidden.
  EXPECT_GE(recall, 0.96);
}

// AAL's left hippocampus: its smooth surface, its points, and the camera from the left that
// frames them, as scenes/brain.toml shows it.
struct LeftHippocampus {
  Mesh mesh;
  std::vector<PointSet> objects;  // one: the points
  Camera camera;
};
LeftHippocampus left_hippocampus() {
  const LabelVolume aal = read_label_volume(FABRICA_AAL);
  Selection sel;
  sel.labels = {"Hippocampus_L"};
  LabelSets sets;
  resolve(sel, aal, label_counts(aal.labels), sets);
  LeftHippocampus h;
  h.mesh = std::move(smooth_surfaces(aal.labels, aal.grid, sets)[0]);
  h.objects.push_back(surface_samples(h.mesh, aal.grid));
  h.camera = frame(AnatomicalView::left, h.objects, 1.0);
  return h;
}

// Where the disks of an opaque point object leave a gap between them (seen at a grazing angle,
// where the surface is crinkled within its cells and the disks follow its smoothed normals), the
// surface under them shows (ViewDisks::underlay), not the background. AAL's left hippocampus
// seen from the left, as scenes/brain.toml shows it, had white notches along its edges: no
// background pixel where the nearest triangle (illustrate's raster of the mesh) faces the eye
// by its corners' normals, two pixels in from such triangles' edge, now; without the underlay,
// the same picture has them.
TEST(SmoothPhantomRender, NoGapBetweenTheDisksShowsWhatIsBehind) {
  const LeftHippocampus h = left_hippocampus();
  const PointSet& points = h.objects[0];
  ASSERT_TRUE(points.surface);
  const Camera& c = h.camera;
  DiskParams d = standard(0.2);
  d.object_colour = {0.9f, 0.1f, 0.1f, 1};
  ViewDisks v = classify(points, c, {kSize, kSize}, d);
  ASSERT_FALSE(v.underlay.empty());
  // Where the nearest triangle faces the eye by the normals of all its corners, as the clip and
  // the contour take them (beyond the contour's line the disks are clipped away).
  const SampledSurface& s = *points.surface;
  const DiskRaster cover = rasterise(s.mesh, c, {kSize, kSize});
  auto faces_eye = [&](std::int32_t t) {
    if (t < 0) return false;
    for (const auto k : s.mesh.triangles[std::size_t(t)])
      if (glm::dot(glm::dvec3(s.normals[k]), c.view_direction(glm::dvec3(s.mesh.vertices[k]))) >= 0)
        return false;
    return true;
  };
  auto inside = [&](int x, int y) {
    for (int j = y - 2; j <= y + 2; ++j)
      for (int i = x - 2; i <= x + 2; ++i)
        if (i < 0 || j < 0 || i >= kSize || j >= kSize ||
            !faces_eye(cover.index[std::size_t(j) * kSize + i]))
          return false;
    return true;
  };
  auto gaps = [&](const Image& im) {
    std::size_t n = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        if (const auto* q = im.pixel(x, y); q[0] > 250 && q[1] > 250 && q[2] > 250)
          n += inside(x, y);
    return n;
  };
  const std::size_t with = gaps(render(v, c, "hippocampus_underlay"));
  v.underlay = {};
  const std::size_t without = gaps(render(v, c, "hippocampus_no_underlay"));
  std::printf(
      "left hippocampus: background pixels inside its surface: %zu with the underlay, %zu "
      "without\n",
      with, without);
  EXPECT_EQ(with, 0u);
  EXPECT_GT(without, 0u);  // the picture has what the underlay is for
}

// The line runs all round an object's outline. AAL's left hippocampus seen from the left, as
// points and as polygons, in one flat colour: the share of its outline's pixels (object beside
// background) with ink within two pixels. The contour of the surface's own normals (Mesh::normals,
// averaged over several cells) lies behind the outline where the surface is held in its cells
// (its thin anterior end, the flattened rims) and went hidden there; the points drawn along it
// are the comparison. The outline's normals (outline_normals()) keep to the surface's faces.
TEST(SmoothPhantomRender, TheOutlineIsInkedAllRound) {
  const LeftHippocampus h = left_hippocampus();
  const Mesh& mesh = h.mesh;
  const PointSet& points = h.objects[0];
  ASSERT_TRUE(points.surface);
  ASSERT_TRUE(mesh.smooth);
  const Camera& c = h.camera;
  DiskParams d = standard(0.2);
  d.shading = Shading::flat;
  d.object_colour = {0.9f, 0.1f, 0.1f, 1};
  auto inked = [&](const Image& im) {
    auto background = [&](int x, int y) {
      const auto* q = im.pixel(x, y);
      return q[0] > 250 && q[1] > 250 && q[2] > 250;
    };
    auto ink = [&](int x, int y) {
      const auto* q = im.pixel(x, y);
      return std::max({q[0], q[1], q[2]}) < 150;  // half a line over the red or the white
    };
    std::size_t outline = 0, covered = 0;
    for (int y = 3; y < kSize - 3; ++y)
      for (int x = 3; x < kSize - 3; ++x) {
        if (background(x, y)) continue;
        if (!background(x - 1, y) && !background(x + 1, y) && !background(x, y - 1) &&
            !background(x, y + 1))
          continue;
        ++outline;
        bool near = false;
        for (int j = y - 2; j <= y + 2 && !near; ++j)
          for (int i = x - 2; i <= x + 2 && !near; ++i) near = ink(i, j);
        covered += near;
      }
    EXPECT_GT(outline, 1000u);
    return double(covered) / double(std::max<std::size_t>(outline, 1));
  };
  const double as_points =
      inked(render(classify(points, c, {kSize, kSize}, d), c, "hippocampus_outline_points"));
  const double as_polygons =
      inked(render(classify(mesh, c, {kSize, kSize}, d), c, "hippocampus_outline_polygons"));
  PointSet own = points.clone();
  auto surface = std::make_shared<SampledSurface>(*points.surface);
  surface->normals = vertex_normals(surface->mesh);  // the mesh's own, Mesh::normals
  own.surface = surface;
  const double own_normals =
      inked(render(classify(own, c, {kSize, kSize}, d), c, "hippocampus_outline_own_normals"));
  std::printf(
      "left hippocampus: outline inked %.4f as points, %.4f as polygons; %.4f along the "
      "contour of the mesh's own normals\n",
      as_points, as_polygons, own_normals);
  // Measured 0.968 and 0.984 (the rest: slivers of a part seen edge-on past a line that its own
  // nearer disks hide in dashes), against 0.793.
  EXPECT_GE(as_points, 0.96);
  EXPECT_GE(as_polygons, 0.975);
  EXPECT_LT(own_normals, 0.85);  // what the outline's normals are for
}

}  // namespace
}  // namespace fabrica::gl
