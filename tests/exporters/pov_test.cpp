// The POV-Ray exporter against glrender, with the real povray: the same view drawn by both must
// give the same picture (ink and object masks, flat colours, handedness), the exported scene
// must parse without a warning, and names from a scene must never become POV-Ray code.
// FABRICA_TEST_IMAGES=DIR keeps the pictures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "../cli/nifti_writer.h"
#include "../extract/phantoms.h"
#include "../illustrate/meshes.h"
#include "compare.h"
#include "fabrica/exporters/pov.h"
#include "fabrica/exporters/process.h"
#include "fabrica/extract/surface.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/polygons.h"
#include "fabrica/illustrate/scene.h"
#include "images.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_pov_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

struct Pictures {
  test::Rgba gl, pov;
  pov::RenderResult povray;
};

// The same layers and camera drawn by glrender and by POV-Ray at w x h.
Pictures render_both(const std::vector<ViewDisks>& layers, const Camera& camera, int w, int h,
                     const std::string& name, const std::vector<std::string>& names = {"object"}) {
  const fs::path dir = temp(name);
  fs::create_directories(dir);
  const glm::vec4 white(1, 1, 1, 1);
  gl::write_png(gl::render_image(layers, camera, white, w, h, {}, gl::kTileSize, false,
                                 gl::kPrintSupersample),
                dir / "gl.png");
  exporters::ExportOptions o;
  o.title = name;
  pov::write_scene(make_frame(layers, camera, {w, h}, names), o, dir / "pov");
  Pictures p;
  p.povray = pov::render(dir / "pov", dir / "pov.png");
  p.gl = test::read_png(dir / "gl.png");
  p.pov = test::read_png(dir / "pov.png");
  EXPECT_EQ(p.pov.width, w);
  EXPECT_EQ(p.pov.height, h);
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES")) {
    fs::copy_file(dir / "gl.png", fs::path(keep) / (name + "_gl.png"),
                  fs::copy_options::overwrite_existing);
    fs::copy_file(dir / "pov.png", fs::path(keep) / (name + "_pov.png"),
                  fs::copy_options::overwrite_existing);
  }
  fs::remove_all(dir);
  return p;
}

// A figure from POV-Ray's statistics ("Transmitted Rays:" and the like), -1 if it has none.
double povray_stat(const pov::RenderResult& r, const std::string& name) {
  const std::size_t at = r.output.find(name);
  if (at == std::string::npos) return -1.0;
  return std::strtod(r.output.c_str() + at + name.size(), nullptr);
}

using test::expect_drawn;
using test::expect_flat_colours_agree;
using test::extract;
using test::joined;
using test::orthographic_along_y;

// Issue 6's ink IoU of 0.95 against glrender's print render (2 x 2 supersampled, 16 samples a
// pixel, as `fabrica render` draws), with POV-Ray's adaptive anti-aliasing to depth 4 (up to
// 17 x 17 rays a pixel where it varies). Where lines are dense and two pixels wide (internal
// silhouettes of voxel terraces, halftone dots), 4x multisampling alone and depth 3 disagreed on a
// pixel in ten along every edge: 0.944, 0.899 and 0.93; now 0.957, 0.956 and 0.959.
constexpr double kInkIouSphere = 0.95, kInkIouHalftone = 0.95, kInkIouBrain = 0.95;

const glm::vec3 kWhite(1), kBlue(0.5f, 0.62f, 0.78f);  // the caudate's of scenes/brain.toml

TEST(PovExport, SphereMatchesGlrender) {
  const test::PhantomView v = test::sphere_view(800, 800);
  Pictures p = render_both(v.layers, v.camera, v.width, v.height, "sphere");
  EXPECT_TRUE(p.povray.warnings.empty()) << joined(p.povray.warnings);
  const auto a = test::masks(p.gl, v.palette), b = test::masks(p.pov, v.palette);
  expect_drawn(a, b);
  const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
  RecordProperty("ink_iou", std::to_string(ink));
  RecordProperty("object_iou", std::to_string(object));
  EXPECT_GE(ink, kInkIouSphere);
  EXPECT_GE(object, 0.98);
  expect_flat_colours_agree(p.gl, p.pov);
}

TEST(PovExport, HalftonedEllipsoidMatchesGlrenderInPerspective) {
  const test::PhantomView v = test::ellipsoid_view();
  Pictures p = render_both(v.layers, v.camera, v.width, v.height, "ellipsoid");
  EXPECT_TRUE(p.povray.warnings.empty()) << joined(p.povray.warnings);
  const auto a = test::masks(p.gl, v.palette), b = test::masks(p.pov, v.palette);
  expect_drawn(a, b);
  const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
  RecordProperty("ink_iou", std::to_string(ink));
  RecordProperty("object_iou", std::to_string(object));
  EXPECT_GE(ink, kInkIouHalftone);
  EXPECT_GE(object, 0.98);
}

// A polygon object: the faces as a mesh2, the silhouette edges as cylinders, the halftone disks
// at the midpoints, from an oblique direction (the camera's vectors written exactly: POV-Ray
// warns when they are not perpendicular to 1e-10).
TEST(PovExport, APolygonObjectMatchesGlrender) {
  const test::PhantomView v = test::polygon_view();
  Pictures p = render_both(v.layers, v.camera, v.width, v.height, "polygons");
  EXPECT_TRUE(p.povray.warnings.empty()) << joined(p.povray.warnings);
  const auto a = test::masks(p.gl, v.palette), b = test::masks(p.pov, v.palette);
  expect_drawn(a, b);
  const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
  RecordProperty("ink_iou", std::to_string(ink));
  RecordProperty("object_iou", std::to_string(object));
  EXPECT_GE(ink, 0.95);  // issue 6's goal, met here (0.988 measured): lines on an outline only
  EXPECT_GE(object, 0.98);
  expect_flat_colours_agree(p.gl, p.pov);
}

// A translucent polygon object: POV-Ray shades each texture of an interpolated face in full, so
// a translucent face with three different vertex textures would send three rays on, and the rays
// through a mesh of n layers would grow as 3^n (four thousand a sample through the Colin 27
// brain). Its faces are flat instead, and only its nearest surface is exported (what glrender
// blends): one transmitted ray a layer, one layer through a sphere. Shaded, so that its vertices
// differ; flat, the colour seen through its middle is that one layer over the background,
// exactly, as glrender gives it.
TEST(PovExport, ATranslucentMeshSendsOneRayOnPerLayer) {
  const double r = 60;
  const Camera camera = orthographic_along_y(2.5 * r);
  const int size = 240;
  DiskParams d;
  d.object_colour = {0.5f, 0.62f, 0.78f, 0.3f};
  d.halftone = false;
  d.shading = Shading::standard;
  d.light = glm::normalize(glm::dvec3(-1, -1, 1));
  Pictures shaded = render_both({classify(test::icosphere(3, r), camera, {size, size}, d)}, camera,
                                size, size, "translucent_mesh");
  EXPECT_TRUE(shaded.povray.warnings.empty()) << joined(shaded.povray.warnings);
  auto stat = [&](const std::string& name) { return povray_stat(shaded.povray, name); };
  // Primary rays: one a pixel corner and one an anti-aliasing sample (Rays = both + transmitted).
  const double primary = stat("Pixels:") + stat("Samples:"),
               transmitted = stat("Transmitted Rays:");
  ASSERT_GT(primary, 0) << shaded.povray.output;
  ASSERT_GE(transmitted, 0) << shaded.povray.output;
  RecordProperty("transmitted_per_ray", std::to_string(transmitted / primary));
  // Half the picture is sphere: about half a ray on a primary ray with its near faces only (one
  // with its far ones too), several (3 + 9 on the sphere) with interpolated ones.
  EXPECT_LE(transmitted, 0.75 * primary) << shaded.povray.output;

  d.shading = Shading::flat;
  Pictures flat = render_both({classify(test::icosphere(3, r), camera, {size, size}, d)}, camera,
                              size, size, "translucent_mesh_flat");
  auto q = [](float v) { return std::lround(v * 255.0f) / 255.0; };
  const double a = q(d.object_colour.a);
  const std::uint8_t* centre = flat.pov.at(size / 2, size / 2);
  const std::uint8_t* gl = flat.gl.at(size / 2, size / 2);
  for (int c = 0; c < 3; ++c) {
    const double face = q(d.object_colour[c]);
    const double expected = a * face + (1 - a) * 1.0;  // the near surface over white, once
    EXPECT_NEAR(centre[c], expected * 255, 2.0) << "channel " << c;
    EXPECT_NEAR(centre[c], gl[c], 2.0) << "channel " << c << " against glrender";
  }
}

// The real AAL scene end to end through `fabrica render` and `fabrica export pov --render`, at
// its own size (2400 x 1800).
TEST(PovExport, BrainSceneThroughTheCommandLineMatchesGlrender) {
  const fs::path dir = temp("brain"), scene = fs::path(FABRICA_SCENES) / "brain.toml";
  fs::create_directories(dir);
  test::ProcessResult gl =
      test::run({FABRICA_BIN, "render", scene.string(), "-q", "-o", (dir / "gl.png").string()},
                test::kGlChildEnv);
  ASSERT_EQ(gl.code, 0) << gl.err;
  test::ProcessResult pov =
      test::run({FABRICA_BIN, "export", "pov", scene.string(), "-o", (dir / "pov").string(),
                 "--render", (dir / "pov.png").string()});
  ASSERT_EQ(pov.code, 0) << pov.err;
  EXPECT_EQ(pov.err.find("Warning"), std::string::npos) << pov.err;
  EXPECT_NE(pov.out.find("POV-Ray: 2400 x 1800"), std::string::npos) << pov.out;
  std::vector<glm::vec3> palette{kWhite};
  for (const auto& o : load_scene(scene).objects) palette.emplace_back(o.color);
  const test::Rgba a_png = test::read_png(dir / "gl.png"), b_png = test::read_png(dir / "pov.png");
  ASSERT_EQ(a_png.width, b_png.width);
  ASSERT_EQ(a_png.height, b_png.height);
  const auto a = test::masks(a_png, palette), b = test::masks(b_png, palette);
  expect_drawn(a, b);
  const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
  RecordProperty("ink_iou", std::to_string(ink));
  RecordProperty("object_iou", std::to_string(object));
  EXPECT_GE(ink, kInkIouBrain);
  EXPECT_GE(object, 0.98);
  expect_flat_colours_agree(a_png, b_png);
  fs::remove_all(dir);
}

// The surfaces two pictures share: where both show something and neither has ink within a pixel
// (lines and dots fall a pixel apart between the two renderers, and their anti-aliased edges mix
// into the pixels next to them, as in the opaque scenes).
std::vector<std::uint8_t> surface_of(const test::Rgba& a_png, const test::Rgba& b_png) {
  const auto a = test::drawn(a_png), b = test::drawn(b_png);
  const int w = a_png.width, h = a_png.height;
  auto dark = [&](const test::Rgba& im, int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    const std::uint8_t* p = im.at(x, y);
    return std::min({p[0], p[1], p[2]}) < 120;
  };
  std::vector<std::uint8_t> surface(a.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      bool ink = false;
      for (int dy = -1; dy <= 1 && !ink; ++dy)
        for (int dx = -1; dx <= 1 && !ink; ++dx)
          ink = dark(a_png, x + dx, y + dy) || dark(b_png, x + dx, y + dy);
      surface[i] = a[i] && b[i] && !ink;
    }
  return surface;
}

// One scene file through `fabrica render` and `fabrica export pov --render`, `extra` given to
// both, in `dir`: the drawn pixels' IoU and the mean difference of the surfaces both show.
struct SurfaceRun {
  double object = 0, diff = 0;
  std::size_t drawn = 0, surface = 0, pixels = 0;
  std::string out;  // the export's
};
SurfaceRun render_scene_both(const fs::path& dir, const fs::path& scene,
                             const std::vector<std::string>& extra, const std::string& name) {
  std::vector<std::string> gl = {FABRICA_BIN, "render", scene.string(),
                                 "-q",        "-o",     (dir / "gl.png").string()};
  gl.insert(gl.end(), extra.begin(), extra.end());
  const test::ProcessResult g = test::run(gl, test::kGlChildEnv);
  EXPECT_EQ(g.code, 0) << g.err;
  std::vector<std::string> pv = {FABRICA_BIN, "export",
                                 "pov",       scene.string(),
                                 "-o",        (dir / "pov").string(),
                                 "--render",  (dir / "pov.png").string()};
  pv.insert(pv.end(), extra.begin(), extra.end());
  const test::ProcessResult pov = test::run(pv);
  EXPECT_EQ(pov.code, 0) << pov.err;
  EXPECT_EQ(pov.err.find("Warning"), std::string::npos) << pov.err;
  SurfaceRun r;
  r.out = pov.out;
  if (g.code != 0 || pov.code != 0) return r;
  const test::Rgba a_png = test::read_png(dir / "gl.png"), b_png = test::read_png(dir / "pov.png");
  const auto a = test::drawn(a_png), b = test::drawn(b_png);
  const std::vector<std::uint8_t> surface = surface_of(a_png, b_png);
  r.object = test::iou(a, b);
  r.diff = test::mean_difference(a_png, b_png, surface);
  r.drawn = test::count(a);
  r.surface = test::count(surface);
  r.pixels = a.size();
  ::testing::Test::RecordProperty("object_iou", std::to_string(r.object));
  ::testing::Test::RecordProperty("surface_mean_difference", std::to_string(r.diff));
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES")) {
    fs::copy_file(dir / "gl.png", fs::path(keep) / (name + "_gl.png"),
                  fs::copy_options::overwrite_existing);
    fs::copy_file(dir / "pov.png", fs::path(keep) / (name + "_pov.png"),
                  fs::copy_options::overwrite_existing);
  }
  return r;
}

// scenes/container.toml through the command line at 800 x 600: the brain a translucent polygon
// container over three opaque structures. POV-Ray gets only the container's nearest surface, as
// glrender blends it; with every fold of the cortex layered behind it, the picture was darker.
TEST(PovExport, TheTranslucentContainerSceneMatchesGlrender) {
  const fs::path dir = temp("container");
  fs::create_directories(dir);
  const SurfaceRun r = render_scene_both(dir, fs::path(FABRICA_SCENES) / "container.toml",
                                         {"--width", "800", "--height", "600"}, "container");
  EXPECT_GT(r.drawn, r.pixels / 10);
  EXPECT_GT(r.surface, r.pixels / 10);
  EXPECT_GE(r.object, 0.98);
  // Measured 0.55 steps away from ink; every fold layered (the export before) made the brain
  // several times darker than glrender's.
  EXPECT_LE(r.diff, 5.0);
  fs::remove_all(dir);
}

// A real scene with a translucent point object: the temporal lobes of the AAL atlas as a point
// container (alpha 0.25) round the hippocampi, through the command line at 800 x 600. POV-Ray
// gets the container's nearest surface as one sheet; the hippocampi show through it tinted once.
TEST(PovExport, AnAtlasPointContainerMatchesGlrender) {
  const fs::path dir = temp("point_container");
  fs::create_directories(dir);
  const std::string aal = "/usr/share/mricron/templates/aal.nii.gz";
  {
    std::ofstream toml(dir / "scene.toml");
    toml << "[output]\nwidth = 800\nheight = 600\n[camera]\nview = \"left\"\nfov = 30\n"
         << "[[object]]\nname = \"hippocampus\"\nsource = \"" << aal
         << "\"\nlabels = [\"Hippocampus_L\", \"Hippocampus_R\"]\nrole = \"focus\"\n"
         << "[[object]]\nname = \"temporal\"\nsource = \"" << aal << "\"\nlabels = ["
         << "\"Temporal_Sup_L\", \"Temporal_Mid_L\", \"Temporal_Inf_L\", \"Temporal_Sup_R\", "
         << "\"Temporal_Mid_R\", \"Temporal_Inf_R\", \"Fusiform_L\", \"Fusiform_R\"]\n"
         << "role = \"container\"\nstyle = \"points\"\n";
  }
  const SurfaceRun r = render_scene_both(dir, dir / "scene.toml", {}, "point_container");
  EXPECT_NE(r.out.find("nearest-surface quads"), std::string::npos) << r.out;
  EXPECT_GT(r.surface, r.pixels / 20);
  EXPECT_GE(r.object, 0.98);
  // Measured 0.92 steps; as overlapping discs, the container came out darker (65.4).
  EXPECT_LE(r.diff, 2.0);
  fs::remove_all(dir);
}

// A translucent point object: glrender blends its nearest surface once (its occluders' depth
// first). POV-Ray gets that surface as one sheet of quads over the pixels its occluders cover,
// in their colours (no disc: a ray would blend each of the two or three that overlap there, 38.6
// steps darker on average), and only that surface's halftone disks, so no ray meets the far side
// of the sphere, nor its halftone dots through the near one. Each primary ray through the
// sphere passes one layer.
TEST(PovExport, ATranslucentPointObjectShowsItsNearestSurfaceOnce) {
  const double r = 60;
  const Camera camera = orthographic_along_y(2.5 * r);
  const int size = 400;
  DiskParams d;
  d.object_colour = glm::vec4(0.5f, 0.62f, 0.78f, 0.5f);
  d.halftone_intensity = 0.6;
  const std::vector<ViewDisks> layers = {
      classify(extract(test::sphere(r)), camera, {size, size}, d)};
  ASSERT_FALSE(layers[0].halftone.empty());
  Pictures p = render_both(layers, camera, size, size, "translucent_points");
  EXPECT_TRUE(p.povray.warnings.empty()) << joined(p.povray.warnings);
  const auto a = test::drawn(p.gl), b = test::drawn(p.pov);
  const std::vector<std::uint8_t> surface = surface_of(p.gl, p.pov);
  const double object = test::iou(a, b), diff = test::mean_difference(p.gl, p.pov, surface);
  RecordProperty("object_iou", std::to_string(object));
  RecordProperty("surface_mean_difference", std::to_string(diff));
  EXPECT_GT(test::count(surface), a.size() / 10);
  EXPECT_GE(object, 0.98);
  // What is left is the anti-aliasing of halftone dots smaller than a pixel, which the surface
  // mask cannot tell from the surface (measured 7.4; 6.7 before the halftone disks' depth bias,
  // which draws in glrender the parts of dots that neighbouring occluders, tilted with the
  // voxel sphere's facets, cut off; 38.6 with the discs, before the ink's neighbours were left
  // out of the mask).
  EXPECT_LE(diff, 7.5);
  // Over the whole sphere, its dots too: measured 10.6 (14.3 before the depth bias, where glrender
  // lost those parts of dots and POV-Ray, whose dots lie on a sheet, did not).
  std::vector<std::uint8_t> both(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) both[k] = a[k] || b[k];
  const double whole = test::mean_difference(p.gl, p.pov, both);
  RecordProperty("object_mean_difference", std::to_string(whole));
  EXPECT_LE(whole, 12.0);
  // The sphere's commonest colour, its surface between the dots, is the object's colour over
  // white once, in both pictures.
  auto commonest = [&](const test::Rgba& im) {
    std::map<std::uint32_t, std::size_t> count;
    for (std::size_t i = 0; i < surface.size(); ++i)
      if (surface[i])
        ++count[std::uint32_t(im.px[4 * i]) << 16 | std::uint32_t(im.px[4 * i + 1]) << 8 |
                im.px[4 * i + 2]];
    return std::max_element(count.begin(), count.end(),
                            [](const auto& x, const auto& y) { return x.second < y.second; })
        ->first;
  };
  const std::uint32_t gl = commonest(p.gl), pov = commonest(p.pov);
  auto q = [](float v) { return std::lround(v * 255.0f) / 255.0; };
  for (int c = 0; c < 3; ++c) {
    const double once = q(d.object_colour.a) * q(d.object_colour[c]) + 1 - q(d.object_colour.a);
    EXPECT_NEAR((gl >> (16 - 8 * c)) & 255, once * 255, 2.0) << "glrender, channel " << c;
    EXPECT_NEAR((pov >> (16 - 8 * c)) & 255, once * 255, 2.0) << "POV-Ray, channel " << c;
  }
  auto stat = [&](const std::string& name) { return povray_stat(p.povray, name); };
  const double primary = stat("Pixels:") + stat("Samples:"),
               transmitted = stat("Transmitted Rays:");
  ASSERT_GT(primary, 0) << p.povray.output;
  RecordProperty("transmitted_per_ray", std::to_string(transmitted / primary));
  // The sphere covers half the picture: about half a transmitted ray a primary one (more where
  // anti-aliasing samples its dots); overlapping discs passed two or three.
  EXPECT_LE(transmitted, 0.75 * primary) << p.povray.output;
}

// An L-shaped block (the upper right quarter of a square slab missing, seen from the front)
// has no mirror symmetry: POV-Ray's left-handed world would show it flipped left to right.
TEST(PovExport, LShapedBlockKeepsItsHandedness) {
  test::Phantom p;
  p.grid = test::centred_grid({80, 40, 80}, glm::dvec3(1));
  p.labels.assign(80 * 40 * 80, 0);
  for (int k = 0; k < 80; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 80; ++i) {
        const glm::dvec3 x = p.grid.world(glm::dvec3(i, j, k));
        const bool slab = std::abs(x.x) < 30 && std::abs(x.y) < 12 && std::abs(x.z) < 30;
        const bool notch = x.x > 0 && x.z > 0;
        p.labels[(std::size_t(k) * 40 + j) * 80 + i] = slab && !notch;
      }
  const PointSet pts = extract(p);
  const int w = 640, h = 480;
  const Camera c = frame(AnatomicalView::anterior, pts.bounds(), double(w) / h);
  DiskParams d;
  d.object_colour = glm::vec4(kBlue, 1);
  Pictures pic = render_both({classify(pts, c, {w, h}, d)}, c, w, h, "lblock");
  EXPECT_TRUE(pic.povray.warnings.empty()) << joined(pic.povray.warnings);
  const auto a = test::masks(pic.gl, {kWhite, kBlue}), b = test::masks(pic.pov, {kWhite, kBlue});
  expect_drawn(a, b);
  const double same = test::iou(a.object, b.object),
               flipped = test::iou(a.object, test::mirrored(b.object, w, h));
  RecordProperty("object_iou", std::to_string(same));
  RecordProperty("mirrored_iou", std::to_string(flipped));
  EXPECT_GE(same, 0.98);
  EXPECT_LT(flipped, 0.8) << "the test must tell a mirrored picture apart";
}

// Names from a scene file: quotes, newlines and directives must stay inert text in comments.
TEST(PovExport, HostileNamesCannotInjectCode) {
  const fs::path dir = temp("evil");
  // POV-Ray may write only in its working folder (Debian's povray.conf): the sentinel lies there,
  // where a successful #fopen would create it.
  const fs::path sentinel = dir / "pwned";
  const std::string evil = "x\" }\n#declare Evil = 1;\n#fopen F \"" + sentinel.string() +
                           "\" write #write (F, \"gotcha\") #fclose F\r\n// */ #system(\"touch " +
                           sentinel.string() + "\") \\\" #end";
  const ViewDisks l = test::two_disks();
  const Camera c = orthographic_along_y(40);
  exporters::ExportOptions so;
  so.title = evil;
  const auto summary =
      pov::write_scene(make_frame({l, l}, c, {64, 48}, {evil, "../../etc/passwd"}), so, dir);
  // Every directive in every file is one Fabrica writes, and no name's text escapes a comment.
  // The directives Fabrica writes: #version, #declare of its own textures, #include of its own
  // files (a two-digit number, then letters, digits, '-' and '_').
  auto allowed = [](const std::string& code) {
    auto safe = [](const std::string& t) {
      return !t.empty() && std::all_of(t.begin(), t.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
      });
    };
    if (code == "#version 3.7;") return true;
    if (code.starts_with("#declare Fabrica_")) {
      const auto eq = code.find(" = texture { pigment { rgb");
      return eq != std::string::npos && safe(code.substr(9, eq - 9)) &&
             code.find('"') == std::string::npos && code.find('#', 1) == std::string::npos;
    }
    if (code.starts_with("#include \"") && code.ends_with(".inc\"") && code.size() > 17)
      return std::isdigit(static_cast<unsigned char>(code[10])) &&
             std::isdigit(static_cast<unsigned char>(code[11])) && code[12] == '-' &&
             safe(code.substr(13, code.size() - 18));
    return false;
  };
  for (const auto& name : summary.files) {
    EXPECT_EQ(name.find('/'), std::string::npos) << name;
    std::ifstream in(dir / name);
    ASSERT_TRUE(in) << name;
    for (std::string line; std::getline(in, line);) {
      const std::string code = line.substr(0, line.find("//"));
      if (code.find('#') != std::string::npos) {
        EXPECT_TRUE(allowed(code)) << name << ": " << line;
      }
      if (!line.starts_with("#include")) {
        EXPECT_EQ(code.find("Evil"), std::string::npos) << name << ": " << line;
      }
      EXPECT_EQ(code.find('"') == std::string::npos || line.starts_with("#include"), true)
          << name << ": " << line;
    }
  }
  const pov::RenderResult r = pov::render(dir, dir / "out.png");
  EXPECT_TRUE(r.warnings.empty()) << joined(r.warnings);
  EXPECT_FALSE(fs::exists(sentinel));
  fs::remove_all(dir);
}

TEST(PovExport, PovrayErrorsNameTheFileAndLine) {
  ViewDisks l;
  Disk o;
  o.radius = 1;
  l.occluders = {o, o};
  const fs::path dir = temp("broken");
  pov::write_scene(make_frame({l}, orthographic_along_y(10), {}, {"liver"}), {}, dir);
  { std::ofstream(dir / "00-liver.inc", std::ios::app) << "disc { <0,0,0>, oops_undeclared }\n"; }
  int lines = 0;
  {
    std::ifstream in(dir / "00-liver.inc");
    for (std::string l; std::getline(in, l);) ++lines;
  }
  try {
    pov::render(dir, dir / "out.png");
    FAIL() << "POV-Ray accepted a broken scene";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("00-liver.inc:" + std::to_string(lines) + ":"), std::string::npos) << what;
    // POV-Ray wraps its message at 80 columns; the whole of it is on the one line.
    EXPECT_NE(what.find("oops_undeclared"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir / "out.png"));
  fs::remove_all(dir);
}

TEST(PovExport, MissingPovrayIsOneClearLine) {
  ViewDisks l;
  const fs::path dir = temp("nopov");
  pov::write_scene(make_frame({l}, orthographic_along_y(10), {}), {}, dir);
  pov::RenderOptions ro;
  ro.povray = "/nonexistent/povray";
  try {
    pov::render(dir, dir / "out.png", ro);
    FAIL() << "no error without povray";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("POV-Ray is not installed"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(find_program("no-such-program-fabrica"));
  EXPECT_TRUE(find_program("povray"));
  fs::remove_all(dir);
}

// A commit that fails halfway (here: a folder where scene.ini goes) keeps the old scene.pov,
// which is moved in last, and leaves no staging folder behind.
TEST(PovExport, AFailedExportKeepsTheOldScene) {
  const fs::path dir = temp("keep");
  fs::create_directories(dir / "scene.ini");
  { std::ofstream(dir / "scene.pov") << "// the user's own\n"; }
  EXPECT_THROW(pov::write_scene(make_frame({ViewDisks{}}, orthographic_along_y(10), {}), {}, dir),
               Error);
  std::ifstream in(dir / "scene.pov");
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "// the user's own");
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(dir.filename().string() + "."), std::string::npos)
        << "left behind: " << e.path();
  fs::remove_all(dir);
}

TEST(PovExport, EmptyLayersAndSingleDisksParseWithoutWarnings) {
  ViewDisks one;
  Disk o;
  o.centre = {0, 0, 0};
  o.normal = {0, -1, 0};
  o.radius = 5;
  o.colour = {0.3f, 0.6f, 0.2f, 1};
  one.occluders = {o};
  Disk s = o;
  s.normal = {1, 0, 0};
  s.pass = Pass::silhouette;
  s.colour = {0, 0, 0, 1};
  one.silhouettes = {s};
  one.silhouette_visible = {1};
  ViewDisks no_pen = one;
  no_pen.silhouette_width = 0;
  const fs::path dir = temp("small");
  pov::write_scene(make_frame({ViewDisks{}, one, no_pen}, orthographic_along_y(20), {64, 48}), {},
                   dir);
  const pov::RenderResult r = pov::render(dir, dir / "out.png");
  EXPECT_TRUE(r.warnings.empty()) << joined(r.warnings);
  EXPECT_EQ(test::read_png(dir / "out.png").width, 64);
  fs::remove_all(dir);
}

TEST(PovExport, CommentTextKeepsOnlySafeCharacters) {
  EXPECT_EQ(pov::comment_text("Hippocampus_L (left)"), "Hippocampus_L (left)");
  EXPECT_EQ(pov::comment_text("a\nb\"c#d*/e\\"), "a_b_c_d__e_");
  EXPECT_EQ(pov::comment_text(std::string(200, 'x')).size(), 80u);
}

}  // namespace
}  // namespace fabrica
