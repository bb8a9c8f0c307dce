// The Blender exporter with the real Blender (Debian's, headless): the add-on imports a bundle
// with no error or warning and makes one instance per exported disk; Blender's Cycles render of
// a view must give glrender's picture (ink and object masks, flat colours), translucent objects
// included; names from a scene stay data. FABRICA_TEST_IMAGES=DIR keeps the pictures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "../cli/nifti_writer.h"
#include "compare.h"
#include "fabrica/exporters/blender.h"
#include "fabrica/exporters/process.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/scene.h"
#include "images.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;
using test::expect_drawn;
using test::expect_flat_colours_agree;
using test::extract;
using test::joined;
using test::orthographic_along_y;

fs::path temp(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_blender_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

blender::RenderOptions options() {
  blender::RenderOptions o;
  o.addon = FABRICA_BLENDER_ADDON;
  return o;
}

void keep(const fs::path& file, const std::string& as) {
  if (const char* dir = std::getenv("FABRICA_TEST_IMAGES"))
    fs::copy_file(file, fs::path(dir) / as, fs::copy_options::overwrite_existing);
}

// Lines of Blender's output that say something went wrong.
std::vector<std::string> complaints(const std::string& output) {
  std::vector<std::string> bad;
  std::istringstream in(output);
  for (std::string l; std::getline(in, l);)
    if (l.find("Error") != std::string::npos || l.find("Warning") != std::string::npos ||
        l.find("WARN") != std::string::npos || l.find("Traceback") != std::string::npos)
      bad.push_back(l);
  return bad;
}

struct Pictures {
  test::Rgba gl, blender;
  blender::RenderResult result;
};

// The same layers and camera drawn by glrender and by Blender at w x h.
Pictures render_both(const std::vector<ViewDisks>& layers, const Camera& camera, int w, int h,
                     const std::string& name) {
  const fs::path dir = temp(name);
  fs::create_directories(dir);
  gl::write_png(gl::render_image(layers, camera, glm::vec4(1), w, h, {}, gl::kTileSize, false,
                                 gl::kPrintSupersample),
                dir / "gl.png");
  std::vector<std::string> names;
  for (std::size_t n = 0; n < layers.size(); ++n) names.push_back("object " + std::to_string(n));
  exporters::ExportOptions o;
  o.title = name;
  blender::write_bundle(make_frame(layers, camera, {w, h}, names), o, dir / "bundle");
  Pictures p;
  p.result = blender::render(dir / "bundle", dir / "blender.png", options());
  p.gl = test::read_png(dir / "gl.png");
  p.blender = test::read_png(dir / "blender.png");
  EXPECT_EQ(p.blender.width, w);
  EXPECT_EQ(p.blender.height, h);
  keep(dir / "gl.png", name + "_gl.png");
  keep(dir / "blender.png", name + "_blender.png");
  fs::remove_all(dir);
  return p;
}

// Issue 7's ink IoU of 0.95 against glrender's print render (2 x 2 supersampled, 16 samples a
// pixel, as `fabrica render` draws), with Cycles at 32 box-filtered samples and pens as wide as
// glrender's at every angle (their thickness pen tan(t / 2); a disk thinner than its pen with
// its faces flattened inside the rim). Measured: sphere 0.954, halftoned ellipsoid 0.958, brain
// scene at its own 2400 x 1800 0.953 (0.953, 0.899 and 0.897, the brain at 1200 x 900,
// against 4x multisampling alone, 16 samples and pens a pen thick).
constexpr double kInkIouHalftone = 0.95, kInkIouBrain = 0.95;

// Cycles mixes colours in linear light under the Standard view transform.
constexpr test::Mixing kCycles = test::Mixing::linear;
const glm::vec3 kWhite(1);

TEST(BlenderExport, SphereMatchesGlrender) {
  // Wider than high: Blender's orthographic scale must span the height.
  const test::PhantomView v = test::sphere_view(800, 600);
  Pictures p = render_both(v.layers, v.camera, v.width, v.height, "sphere");
  EXPECT_TRUE(p.result.warnings.empty()) << joined(p.result.warnings);
  const auto a = test::masks(p.gl, v.palette), b = test::masks(p.blender, v.palette, kCycles);
  expect_drawn(a, b);
  const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
  RecordProperty("ink_iou", std::to_string(ink));
  RecordProperty("object_iou", std::to_string(object));
  EXPECT_GE(ink, 0.95);
  EXPECT_GE(object, 0.98);
  expect_flat_colours_agree(p.gl, p.blender);
}

// A polygon object: the faces as a mesh with a colour per vertex, the silhouette pieces as
// tubes, the halftone disks at the midpoints.
TEST(BlenderExport, APolygonObjectMatchesGlrender) {
  const test::PhantomView v = test::polygon_view();
  Pictures p = render_both(v.layers, v.camera, v.width, v.height, "polygons");
  EXPECT_TRUE(p.result.warnings.empty()) << joined(p.result.warnings);
  const auto a = test::masks(p.gl, v.palette), b = test::masks(p.blender, v.palette, kCycles);
  expect_drawn(a, b);
  const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
  RecordProperty("ink_iou", std::to_string(ink));
  RecordProperty("object_iou", std::to_string(object));
  EXPECT_GE(ink, 0.95);
  EXPECT_GE(object, 0.98);
  expect_flat_colours_agree(p.gl, p.blender);
}

TEST(BlenderExport, HalftonedEllipsoidMatchesGlrenderInPerspective) {
  const test::PhantomView v = test::ellipsoid_view();
  Pictures p = render_both(v.layers, v.camera, v.width, v.height, "ellipsoid");
  EXPECT_TRUE(p.result.warnings.empty()) << joined(p.result.warnings);
  const auto a = test::masks(p.gl, v.palette), b = test::masks(p.blender, v.palette, kCycles);
  expect_drawn(a, b);
  const double ink = test::iou(a.ink, b.ink), object = test::iou(a.object, b.object);
  RecordProperty("ink_iou", std::to_string(ink));
  RecordProperty("object_iou", std::to_string(object));
  EXPECT_GE(ink, kInkIouHalftone);
  EXPECT_GE(object, 0.98);
}

// A scene through `fabrica render` and `fabrica export blender --render` at w x h; the
// pictures' masks over the scene's palette.
struct SceneRun {
  test::Rgba gl, blender;
  test::Masks a, b;
  std::string out, err;
};

SceneRun scene_both(const std::string& scene_name, int w, int h) {
  SceneRun s;
  const fs::path dir = temp(scene_name), scene = fs::path(FABRICA_SCENES) / scene_name;
  fs::create_directories(dir);
  const std::vector<std::string> size = {"--width", std::to_string(w), "--height",
                                         std::to_string(h)};
  std::vector<std::string> gl = {FABRICA_BIN, "render", scene.string(),
                                 "-q",        "-o",     (dir / "gl.png").string()};
  gl.insert(gl.end(), size.begin(), size.end());
  test::ProcessResult g = test::run(gl, test::kGlChildEnv);
  EXPECT_EQ(g.code, 0) << g.err;
  std::vector<std::string> bl = {FABRICA_BIN, "export",
                                 "blender",   scene.string(),
                                 "-o",        (dir / "bundle").string(),
                                 "--render",  (dir / "blender.png").string()};
  bl.insert(bl.end(), size.begin(), size.end());
  test::ProcessResult b = test::run(bl, {"FABRICA_BLENDER_ADDON=" FABRICA_BLENDER_ADDON});
  EXPECT_EQ(b.code, 0) << b.err;
  s.out = b.out;
  s.err = b.err;
  if (g.code != 0 || b.code != 0) return s;
  std::vector<glm::vec3> palette{kWhite};
  for (const auto& o : load_scene(scene).objects) palette.emplace_back(o.color);
  s.gl = test::read_png(dir / "gl.png");
  s.blender = test::read_png(dir / "blender.png");
  EXPECT_EQ(s.gl.width, s.blender.width);
  EXPECT_EQ(s.gl.height, s.blender.height);
  s.a = test::masks(s.gl, palette);
  s.b = test::masks(s.blender, palette, kCycles);
  keep(dir / "gl.png", scene_name + "_gl.png");
  keep(dir / "blender.png", scene_name + "_blender.png");
  fs::remove_all(dir);
  return s;
}

// The real AAL scene end to end through the command line, at its own size (as POV-Ray's test).
TEST(BlenderExport, BrainSceneThroughTheCommandLineMatchesGlrender) {
  SceneRun s = scene_both("brain.toml", 2400, 1800);
  ASSERT_FALSE(s.gl.px.empty());
  EXPECT_EQ(s.err.find("blender:"), std::string::npos) << s.err;  // no warning passed on
  EXPECT_NE(s.out.find("Blender (Cycles, 32 samples): 2400 x 1800"), std::string::npos) << s.out;
  expect_drawn(s.a, s.b);
  const double ink = test::iou(s.a.ink, s.b.ink), object = test::iou(s.a.object, s.b.object);
  RecordProperty("ink_iou", std::to_string(ink));
  RecordProperty("object_iou", std::to_string(object));
  EXPECT_GE(ink, kInkIouBrain);
  EXPECT_GE(object, 0.98);
  expect_flat_colours_agree(s.gl, s.blender);
  std::vector<std::uint8_t> both(s.a.object.size());
  for (std::size_t i = 0; i < both.size(); ++i) both[i] = s.a.object[i] && s.b.object[i];
  RecordProperty("mean_difference", std::to_string(test::mean_difference(s.gl, s.blender, both)));
}

// A translucent container over nested structures (scenes/container.toml: the brain, drawn as
// polygons, translucent, over the opaque context and focus): the view layers and the
// compositor blend them in glrender's order, each showing its nearest surface once.
TEST(BlenderExport, TranslucentContainerMatchesGlrender) {
  SceneRun s = scene_both("container.toml", 800, 600);
  ASSERT_FALSE(s.gl.px.empty());
  const auto a = test::drawn(s.gl), b = test::drawn(s.blender);
  std::vector<std::uint8_t> both(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) both[i] = a[i] && b[i];
  const double object = test::iou(a, b), diff = test::mean_difference(s.gl, s.blender, both);
  RecordProperty("object_iou", std::to_string(object));
  RecordProperty("mean_difference", std::to_string(diff));
  EXPECT_GT(test::count(a), a.size() / 10);
  EXPECT_GE(object, 0.98);
  // The difference the opaque brain scene shows too (8.2 steps: Cycles anti-aliases dots and
  // lines in linear light); with the translucent layers also blended in linear light it was 13.1.
  EXPECT_LE(diff, 8.5);
}

// Runs the add-on's script in Blender to import `bundle` only, and returns its output.
test::ProcessResult import_only(const fs::path& bundle) {
  const auto exe = find_program("blender");
  if (!exe) return {};
  return test::run(
      {exe->string(), "-b", "--factory-startup", "-noaudio", "--python-exit-code", "3", "--python",
       (fs::path(FABRICA_BLENDER_ADDON) / "fabrica_blender" / "render.py").string(), "--",
       bundle.string(), "-", "--import-only", "--counts"},
      {"PYTHONDONTWRITEBYTECODE=1"});
}

nlohmann::json counts_of(const std::string& output) {
  const std::string key = "fabrica: counts ";
  const auto at = output.find(key);
  if (at == std::string::npos) return {};
  return nlohmann::json::parse(
      output.substr(at + key.size(), output.find('\n', at) - at - key.size()));
}

TEST(BlenderExport, ImportMakesOneDiskPerExportedDiskWithNoComplaint) {
  const PointSet sphere = extract(test::sphere(30));
  const PointSet ellipsoid = extract(test::ellipsoid({40, 25, 20}, glm::dvec3(1)));
  const int w = 400, h = 300;
  const Camera c = frame(AnatomicalView::left, ellipsoid.bounds(), double(w) / h);
  DiskParams opaque, glass;
  glass.object_colour = {0.3f, 0.6f, 0.9f, 0.4f};
  std::vector<ViewDisks> layers = {classify(sphere, c, {w, h}, opaque, 0),
                                   classify(ellipsoid, c, {w, h}, glass, 1)};
  const fs::path dir = temp("counts");
  Frame f = make_frame(layers, c, {w, h}, {"sphere", "ellipsoid"});
  f.roles = {"focus", "container"};
  const blender::BundleSummary summary = blender::write_bundle(f, {}, dir);
  // What the bundle should hold: every disk of the opaque sphere, only the visible silhouettes
  // of the translucent ellipsoid.
  const std::size_t sil1 = layers[1].visible_silhouettes();
  ASSERT_GT(sil1, 0u);
  ASSERT_LT(sil1, layers[1].silhouettes.size());
  const std::map<std::string, std::size_t> expected = {
      {"sphere / occluder", layers[0].occluders.size()},
      {"sphere / silhouette", layers[0].silhouettes.size()},
      {"sphere / halftone", layers[0].halftone.size()},
      {"ellipsoid / occluder", layers[1].occluders.size()},
      {"ellipsoid / silhouette", sil1},
      {"ellipsoid / halftone", layers[1].halftone.size()}};
  std::size_t total = 0;
  for (const auto& [name, n] : expected) total += n;
  EXPECT_EQ(summary.disks, total);

  const test::ProcessResult r = import_only(dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(complaints(r.out + r.err).empty()) << joined(complaints(r.out + r.err));
  const nlohmann::json counts = counts_of(r.out);
  ASSERT_EQ(counts.size(), expected.size()) << r.out;
  for (const auto& [name, n] : expected) {
    ASSERT_TRUE(counts.contains(name)) << name << "\n" << r.out;
    EXPECT_EQ(counts[name]["vertices"], n) << name;
    EXPECT_EQ(counts[name]["instances"], n) << name;
    EXPECT_EQ(counts[name]["disks"], n) << name;
  }
  EXPECT_EQ(counts["sphere / occluder"]["collection"], "00 sphere");
  EXPECT_EQ(counts["ellipsoid / halftone"]["collection"], "01 ellipsoid");
  fs::remove_all(dir);
}

// Names from a scene are data in Blender: quotes, newlines and Python that would run if the
// add-on ever built source from them reach Blender as names, and nothing runs.
TEST(BlenderExport, HostileNamesStayData) {
  const fs::path dir = temp("evil");
  const fs::path sentinel =
      fs::temp_directory_path() / ("fabrica_pwned_" + std::to_string(::getpid()));
  fs::remove(sentinel);
  const std::string evil1 = "x\"); __import__('os').system('touch " + sentinel.string() + "') #";
  const std::string evil2 = "'''\nimport os; open('" + sentinel.string() + "', 'w') \\\"";
  const ViewDisks l = test::two_disks();
  Frame f = make_frame({l, l}, orthographic_along_y(40), {64, 48}, {evil1, evil2});
  f.roles = {"", "context"};
  exporters::ExportOptions bo;
  bo.title = evil1;
  const auto summary = blender::write_bundle(f, bo, dir);
  for (const auto& f : summary.files)
    EXPECT_EQ(f.find_first_of("/'\"\n() "), std::string::npos) << f;
  const test::ProcessResult r = import_only(dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_FALSE(fs::exists(sentinel));
  const nlohmann::json counts = counts_of(r.out);
  ASSERT_EQ(counts.size(), 2u) << r.out;
  // Blender keeps names of up to 63 bytes: the names arrive as given, cut there.
  for (const std::string& evil : {evil1, evil2}) {
    const std::string name = (evil + " / occluder").substr(0, 63);
    ASSERT_TRUE(counts.contains(name)) << name << "\n" << r.out;
    EXPECT_EQ(counts[name]["instances"], 2);
  }
  fs::remove_all(dir);
}

// The packaged add-on as an artist gets it: build/fabrica_blender.zip installed through Blender's
// preferences (into a scripts folder of the test's own), enabled, and the import operator called
// from File > Import's operator with the manifest, as the file browser would.
TEST(BlenderExport, PackagedAddOnInstallsAndImports) {
  const auto exe = find_program("blender");
  ASSERT_TRUE(exe) << "Debian's blender is installed by scripts/install-deps.sh";
  const fs::path dir = temp("addon"), scripts = dir / "scripts";
  fs::create_directories(scripts);
  ViewDisks l;
  Disk o;
  o.normal = {0, -1, 0};
  o.radius = 5;
  for (int k = 0; k < 7; ++k) {
    o.centre.x = float(k);
    l.occluders.push_back(o);
  }
  Frame f = make_frame({l}, orthographic_along_y(40), {}, {"liver"});
  f.roles = {"focus"};
  blender::write_bundle(f, {}, dir / "bundle");
  // The paths reach Blender as arguments; the expression is a constant.
  const std::string script =
      "import sys, bpy\n"
      "zip_path, manifest = sys.argv[sys.argv.index('--') + 1:]\n"
      "bpy.ops.preferences.addon_install(filepath=zip_path)\n"
      "bpy.ops.preferences.addon_enable(module='fabrica_blender')\n"
      "print('fabrica-test: menu', hasattr(bpy.types, 'IMPORT_SCENE_OT_fabrica'))\n"
      "r = bpy.ops.import_scene.fabrica(filepath=manifest)\n"
      "objs = [o for o in bpy.data.objects if o.get('fabrica_pass')]\n"
      "print('fabrica-test: result', sorted(r), [(o.name, len(o.data.vertices)) for o in objs],\n"
      "      [c.name for c in bpy.data.collections])\n"
      "print('fabrica-test: set up', bpy.context.scene.render.engine,\n"
      "      bpy.context.scene.view_layers[0].name)\n"
      "other = bpy.data.scenes.new('mine')\n"
      "bpy.context.window.scene = other\n"
      "r = bpy.ops.import_scene.fabrica(filepath=manifest, setup_render=False)\n"
      "print('fabrica-test: kept', sorted(r), other.render.engine, other.view_layers[0].name,\n"
      "      len(other.collection.children), other.use_nodes)\n";
  const test::ProcessResult r =
      test::run({exe->string(), "-b", "--factory-startup", "-noaudio", "--python-exit-code", "3",
                 "--python-expr", script, "--", FABRICA_BLENDER_ZIP,
                 (dir / "bundle" / "manifest.json").string()},
                {"BLENDER_USER_SCRIPTS=" + scripts.string(), "PYTHONDONTWRITEBYTECODE=1"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::exists(scripts / "addons" / "fabrica_blender" / "__init__.py"));
  EXPECT_NE(r.out.find("fabrica-test: menu True"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fabrica-test: result ['FINISHED'] [('liver / occluder', 7)]"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("['00 liver', 'Collection', 'Fabrica', 'Focus']"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("fabrica-test: set up CYCLES Fabrica opaque"), std::string::npos) << r.out;
  // Without setting up rendering, a scene of the artist's keeps its engine and view layer.
  EXPECT_NE(r.out.find("fabrica-test: kept ['FINISHED'] BLENDER_EEVEE ViewLayer 1 False"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(complaints(r.out + r.err).empty()) << joined(complaints(r.out + r.err));
  fs::remove_all(dir);
}

TEST(BlenderExport, BadBundlesAreOneClearLine) {
  ViewDisks l;
  Disk o;
  o.radius = 1;
  l.occluders = {o, o};
  const fs::path dir = temp("bad");
  blender::write_bundle(make_frame({l}, orthographic_along_y(10), {}, {"liver"}), {}, dir);
  auto fails_with = [&](const std::string& needle) {
    try {
      blender::render(dir, dir / "out.png", options());
      ADD_FAILURE() << "Blender accepted a broken bundle (" << needle << ")";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(needle), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
    EXPECT_FALSE(fs::exists(dir / "out.png"));
  };
  // A truncated array names its file.
  const fs::path radius = dir / "00-liver-occluder-radius.npy";
  ASSERT_TRUE(fs::exists(radius));
  fs::resize_file(radius, fs::file_size(radius) - 4);
  fails_with("00-liver-occluder-radius.npy");
  // A manifest that is not JSON names its line and column.
  {
    std::ofstream(dir / "manifest.json")
        << "{\n  \"format\": \"fabrica-blender-bundle\",\n  oops\n}\n";
  }
  fails_with("manifest.json:3:3");
  // A file name that leaves the bundle is refused.
  {
    std::ofstream(dir / "manifest.json")
        << "{\"format\": \"fabrica-blender-bundle\", \"version\": 9}";
  }
  fails_with("bundle version 9");
  fs::remove_all(dir);
}

// Layers drawn in another order than the scene's: each object in the manifest keeps its own
// name, role and scene index, and its files are numbered in drawing order.
TEST(BlenderExport, TheManifestNamesEachLayersOwnObject) {
  ViewDisks a, b;
  Disk o;
  o.radius = 1;
  a.occluders = {o};
  o.centre.x = 5;
  b.occluders = {o, o};
  Frame f = make_frame({a, b}, orthographic_along_y(20), {64, 48}, {"liver", "skin"});
  f.order = {1, 0};  // layer 0 shows scene object 1, the skin
  f.roles = {"focus", "container"};
  const fs::path dir = temp("order");
  blender::write_bundle(f, {}, dir);
  std::ifstream in(dir / "manifest.json");
  const nlohmann::json m = nlohmann::json::parse(in);
  ASSERT_EQ(m["objects"].size(), 2u);
  EXPECT_EQ(m["objects"][0]["name"], "skin");
  EXPECT_EQ(m["objects"][0]["role"], "container");
  EXPECT_EQ(m["objects"][0]["object"], 1);
  EXPECT_EQ(m["objects"][1]["name"], "liver");
  EXPECT_EQ(m["objects"][1]["role"], "focus");
  EXPECT_EQ(m["objects"][1]["object"], 0);
  EXPECT_TRUE(fs::exists(dir / "00-skin-occluder-centre.npy"));
  EXPECT_TRUE(fs::exists(dir / "01-liver-occluder-centre.npy"));
  fs::remove_all(dir);
}

TEST(BlenderExport, MissingBlenderIsOneClearLine) {
  ViewDisks l;
  Disk o;
  o.radius = 1;
  l.occluders = {o};
  const fs::path dir = temp("missing");
  blender::write_bundle(make_frame({l}, orthographic_along_y(10), {}), {}, dir);
  blender::RenderOptions ro = options();
  ro.blender = "fabrica-no-such-blender";
  try {
    blender::render(dir, dir / "out.png", ro);
    FAIL() << "rendered without Blender";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Blender is not installed"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// The .npy files are NumPy's format 1.0, which numpy.load reads without pickle.
TEST(BlenderExport, ArraysAreNpyFiles) {
  ViewDisks l;
  Disk o;
  o.radius = 2;
  for (int k = 0; k < 5; ++k) {
    o.centre.x = float(k);
    l.occluders.push_back(o);
  }
  const fs::path dir = temp("npy");
  blender::write_bundle(make_frame({l}, orthographic_along_y(10), {}, {"a"}), {}, dir);
  std::ifstream in(dir / "00-a-occluder-centre.npy", std::ios::binary);
  std::string head(10, '\0');
  in.read(head.data(), 10);
  EXPECT_EQ(head.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t len = static_cast<unsigned char>(head[8]) | static_cast<unsigned char>(head[9])
                                                                    << 8;
  EXPECT_EQ((10 + len) % 64, 0u);
  std::string dict(len, '\0');
  in.read(dict.data(), static_cast<std::streamsize>(len));
  EXPECT_NE(dict.find("'descr': '<f4', 'fortran_order': False, 'shape': (5, 3), }"),
            std::string::npos)
      << dict;
  std::vector<float> data(15);
  in.read(reinterpret_cast<char*>(data.data()), 60);
  EXPECT_EQ(in.gcount(), 60);
  EXPECT_EQ(data[3], 1.0f);
  EXPECT_EQ(data[12], 4.0f);
  in.get();
  EXPECT_TRUE(in.eof());
  fs::remove_all(dir);
}

// The pen cylinder's thickness each side is pen tan(t / 2) for a disk at angle t to the view, so
// that it reaches r cos t + pen across the line, as glrender's pen does: a pen thick edge-on,
// none face-on.
TEST(BlenderExport, PenDepthMakesTheCylinderAsWideAsGlrendersPen) {
  ViewDisks l;
  const double angles[] = {0, 30, 60, 90};  // between the normal and the view (+y)
  for (double t : angles) {
    Disk d;
    d.radius = 2;
    d.pass = Pass::silhouette;
    const double r = t * M_PI / 180;
    d.normal = glm::vec3(float(std::sin(r)), float(-std::cos(r)), 0);
    l.silhouettes.push_back(d);
  }
  const fs::path dir = temp("pen_depth");
  // 0.1 mm a pixel
  blender::write_bundle(make_frame({l}, orthographic_along_y(10), {100, 100}, {"a"}), {}, dir);
  auto read = [&](const std::string& name) {
    std::ifstream in(dir / name, std::ios::binary);
    std::string head(10, '\0');
    in.read(head.data(), 10);
    const std::size_t len =
        static_cast<unsigned char>(head[8]) | static_cast<unsigned char>(head[9]) << 8;
    in.seekg(static_cast<std::streamoff>(10 + len));
    std::vector<float> v(4);
    in.read(reinterpret_cast<char*>(v.data()), 16);
    EXPECT_EQ(in.gcount(), 16) << name;
    return v;
  };
  const std::vector<float> pen = read("00-a-silhouette-pen.npy"),
                           depth = read("00-a-silhouette-pen_depth.npy");
  for (int k = 0; k < 4; ++k) {
    const double t = angles[k] * M_PI / 180;
    EXPECT_NEAR(pen[k], 0.5 * 2.0 * 0.1, 1e-6);  // half the 2-pixel line, in mm
    EXPECT_NEAR(depth[k], pen[k] * std::tan(t / 2), 1e-6) << angles[k];
    // Across the line the cylinder reaches (r + pen) cos t + depth sin t: glrender's r cos t + pen.
    EXPECT_NEAR((2 + pen[k]) * std::cos(t) + depth[k] * std::sin(t), 2 * std::cos(t) + pen[k],
                1e-6);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fabrica
