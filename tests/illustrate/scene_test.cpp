#include <gtest/gtest.h>

#include <fstream>

#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/scene.h"
#include "sphere_points.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;

class SceneTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fabrica_scene_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "data");
    std::ofstream(dir_ / "data" / "atlas.nii.gz") << "x";
  }
  void TearDown() override { fs::remove_all(dir_); }
  Scene parse(const std::string& text) { return parse_scene(text, dir_ / "scene.toml"); }
  // The one-line message parse gives for `text`.
  std::string error_of(const std::string& text) {
    try {
      parse(text);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  }
  std::string scene_path() const { return (dir_ / "scene.toml").string(); }
  fs::path dir_;
};

constexpr const char* kScene = R"(
[output]
width = 1200
height = 900
background = "#fafaf0"

[camera]
view = "superior"
projection = "orthographic"
fov = 25

[light]
direction = [-1, 2, 2]

[[object]]
name = "hippocampus"
source = "data/atlas.nii.gz"
labels = ["Hippocampus_L", 38]
role = "focus"
shading = "halftone"
color = "#c8321e"
cull = true
silhouette = { threshold = 0.15, scale = 1.5, color = "#101010" }
halftone = { intensity = 0.8, area = 1.1, exponent = 2 }

[[object]]
source = "data/atlas.nii.gz"
threshold = [100, 300.5]
style = "polygons"
opacity = 0.25
)";

TEST_F(SceneTest, ReadsEveryKeyWithPathsRelativeToTheSceneFile) {
  Scene s = parse(kScene);
  EXPECT_EQ(s.output.width, 1200);
  EXPECT_EQ(format_color(s.output.background), "#fafaf0");
  EXPECT_EQ(s.camera.view, AnatomicalView::superior);
  EXPECT_EQ(s.camera.projection, Projection::orthographic);
  EXPECT_DOUBLE_EQ(s.camera.fov_deg, 25);
  ASSERT_TRUE(s.light.direction);
  EXPECT_NEAR(s.light.direction->y, 2.0 / 3.0, 1e-12);
  ASSERT_EQ(s.objects.size(), 2u);
  const ObjectSpec& h = s.objects[0];
  EXPECT_EQ(h.source, (dir_ / "data" / "atlas.nii.gz").lexically_normal());
  EXPECT_EQ(h.labels, (std::vector<std::string>{"Hippocampus_L", "38"}));
  EXPECT_EQ(h.role, Role::focus);
  EXPECT_DOUBLE_EQ(h.silhouette.threshold, 0.15);
  EXPECT_EQ(format_color(h.silhouette.color), "#101010");
  EXPECT_DOUBLE_EQ(h.halftone.exponent, 2);
  EXPECT_TRUE(h.cull);
  EXPECT_TRUE(disk_params(h, std::nullopt).cull_back_faces);
  const ObjectSpec& b = s.objects[1];
  EXPECT_EQ(b.name, "object2");
  ASSERT_TRUE(b.threshold);
  EXPECT_DOUBLE_EQ(b.threshold->second, 300.5);
  EXPECT_EQ(b.style, Style::polygons);
  EXPECT_DOUBLE_EQ(b.opacity, 0.25);
  EXPECT_EQ(b.shading, SceneShading::halftone);  // the default
  EXPECT_FALSE(b.cull);
}

TEST_F(SceneTest, SavedScenesLoadToTheSameScene) {
  Scene s = parse(kScene);
  std::string text = save_scene(s);
  Scene again = parse_scene(text, dir_ / "elsewhere.toml");
  EXPECT_EQ(again, s) << text;
  EXPECT_EQ(save_scene(again), text);
}

// What the window's "Save scene" does: parameters tuned and the camera moved, written back to
// the scene's file, and read again as they were left.
TEST_F(SceneTest, TunedParametersAndTheCameraAreWrittenBackToTheFile) {
  Scene s = parse(kScene);
  s.file = dir_ / "tuned.toml";
  s.objects[0].silhouette.threshold = 0.35;
  s.objects[0].color = {51 / 255.0f, 102 / 255.0f, 153 / 255.0f, 1};  // 8-bit, as saved
  Camera c;
  c.eye = {10, -200, 30};
  c.target = {1, 2, 3};
  c.up = {0, 0.1, 1};
  c.projection = Projection::orthographic;
  c.height_mm = 123;
  store_camera(s, c);
  write_scene_file(s);
  Scene again = load_scene(s.file);
  EXPECT_EQ(again, s);
  EXPECT_FALSE(again.camera.view);
  ASSERT_TRUE(again.camera.eye);
  EXPECT_EQ(*again.camera.eye, c.eye);
  EXPECT_EQ(again.camera.height_mm, std::optional<double>(123));
  EXPECT_DOUBLE_EQ(again.objects[0].silhouette.threshold, 0.35);
}

// toml++ parses dotted keys and nested arrays by recursion: 40,000 of either overflowed the
// stack. Past 64 the scene is refused at the place, before toml++ sees it; numbers, dates and
// strings with dots in them are not keys.
TEST_F(SceneTest, KeysAndNestingPastSixtyFourAreRefused) {
  std::string dotted = "a";
  for (int k = 0; k < 40000; ++k) dotted += ".b";
  EXPECT_EQ(error_of("[output]\n" + dotted + " = 1\n"),
            scene_path() + ":2:128: a key of more than 64 dotted parts");
  EXPECT_EQ(error_of("[" + dotted + "]\n"),
            scene_path() + ":1:129: a key of more than 64 dotted parts");
  const std::string nested = "[output]\nwidth = " + std::string(40000, '[') + "\n";
  EXPECT_EQ(error_of(nested),
            scene_path() + ":2:73: arrays or inline tables nested more than 64 deep");
  std::string fine = "[[object]]\nsource = \"data/atlas.nii.gz\"\nname = \"";
  fine += std::string(100, '.') + "\"\nopacity = 0.5\n# " + std::string(100, '.') + "\n";
  EXPECT_EQ(parse(fine).objects.at(0).opacity, 0.5);
  EXPECT_NE(error_of(fine + "a.b.c = 1\n").find("unknown key"), std::string::npos);
}

TEST_F(SceneTest, ScalesAndPensThatCoverThePageAreRefused) {
  const std::string base = "[[object]]\nsource = \"data/atlas.nii.gz\"\n";
  EXPECT_EQ(error_of(base + "scale = 3e38\n"),
            scene_path() + ":3:9: \"scale\": must be in (0, 100], got 3e+38");
  EXPECT_EQ(error_of(base + "silhouette = { width = 5000 }\n"),
            scene_path() + ":3:24: \"width\": must be in (0, 1000], got 5000");
  EXPECT_EQ(parse(base + "scale = 100\n").objects.at(0).scale, 100);
}

TEST_F(SceneTest, ErrorsNameFileLineColumnAndKey) {
  std::string base = "[[object]]\nsource = \"data/atlas.nii.gz\"\n";
  EXPECT_EQ(error_of(base + "silhouette = { threshold = 1.5 }\n"),
            scene_path() + ":3:28: \"threshold\": must be in [0, 1], got 1.5");
  EXPECT_EQ(error_of(base + "colour = \"#ffffff\"\n"),
            scene_path() + ":3:1: \"colour\": unknown key in [[object]] (did you mean \"color\"?)");
  EXPECT_EQ(error_of("[camera]\nfov = \"wide\"\n" + base),
            scene_path() + ":2:7: \"fov\": must be a number, got a string");
  EXPECT_EQ(error_of(base + "halftone = { area = 2.5 }\n"),
            scene_path() + ":3:21: \"area\": must be in [0, 2], got 2.5");
  EXPECT_EQ(error_of(base + "opacity = -0.1\n"),
            scene_path() + ":3:11: \"opacity\": must be in [0, 1], got -0.1");
  EXPECT_EQ(error_of(base + "color = \"red\"\n"),
            scene_path() +
                ":3:9: \"color\": must be a colour \"#rrggbb\" or \"#rrggbbaa\", or \"labels\", "
                "got \"red\"");
  EXPECT_EQ(error_of(base + "scale = 0\n"),
            scene_path() + ":3:9: \"scale\": must be in (0, 100], got 0");
  EXPECT_EQ(error_of("[output]\nwidth = 0\n" + base),
            scene_path() + ":2:9: \"width\": must be in [1, 65536], got 0");
  EXPECT_EQ(error_of("[camera]\nview = \"lateral\"\n" + base),
            scene_path() +
                ":2:8: \"view\": must be one of anterior, posterior, left, right, superior, "
                "inferior, got \"lateral\"");
  EXPECT_NE(error_of("[[object]]\nsource = \"data/missing.nii\"\n")
                .find(":2:10: \"source\": no such file"),
            std::string::npos);
  EXPECT_NE(error_of("[[object]]\nname = \"x\"\n").find("needs a source"), std::string::npos);
  EXPECT_NE(error_of("[output\nwidth = 3\n").find(scene_path() + ":1:"), std::string::npos);
  EXPECT_EQ(error_of("[output]\n"), scene_path() + ": the scene has no [[object]]");
}

// A paper size sets the pixels from the dpi (A4 is 210 x 297 mm), and is what a saved scene keeps.
TEST_F(SceneTest, PaperSizesSetWidthAndHeightFromDpi) {
  const std::string base = "[[object]]\nsource = \"data/atlas.nii.gz\"\n";
  Scene a4 = parse("[output]\npaper = \"A4\"\ndpi = 300\n" + base);
  EXPECT_EQ(a4.output.width, 2480);
  EXPECT_EQ(a4.output.height, 3508);
  EXPECT_EQ(a4.output.paper, "A4");
  Scene a3 = parse("[output]\npaper = \"A3-landscape\"\ndpi = 150\n" + base);
  EXPECT_EQ(a3.output.width, 2480);  // 420 mm at 150 dpi
  EXPECT_EQ(a3.output.height, 1754);
  Scene again = parse_scene(save_scene(a3), dir_ / "s.toml");
  EXPECT_EQ(again.output, a3.output);
  EXPECT_EQ(error_of("[output]\npaper = \"B5\"\n" + base),
            scene_path() +
                ":2:9: \"paper\": must be A5, A4, A3, A2, letter or legal, optionally with "
                "\"-landscape\", got \"B5\"");
  EXPECT_EQ(error_of("[output]\npaper = \"A4\"\nwidth = 100\n" + base),
            scene_path() +
                ":2:9: \"paper\": sets width and height (from dpi): give paper or width and "
                "height");
  EXPECT_EQ(
      error_of("[output]\npaper = \"A2\"\ndpi = 3000\n" + base),
      scene_path() + ":2:9: \"paper\": at 3000 dpi is 49606 x 70157 pixels, outside [1, 65536]");
}

// `order` overrides the computed drawing order: every object once, by name.
TEST_F(SceneTest, AnOrderOverridesTheComputedOne) {
  const std::string objects =
      "[[object]]\nname = \"skin\"\nsource = \"data/atlas.nii.gz\"\nopacity = 0.3\n"
      "[[object]]\nname = \"bone\"\nsource = \"data/atlas.nii.gz\"\n"
      "[[object]]\nname = \"vessel\"\nsource = \"data/atlas.nii.gz\"\nopacity = 0.5\n";
  const Nesting none(3, std::vector<bool>(3, false));
  Scene computed = parse(objects);
  EXPECT_TRUE(computed.order.empty());
  // Opaque first, then the translucent ones, more opaque first.
  EXPECT_EQ(drawing_order(computed, none), (std::vector<std::size_t>{1, 2, 0}));
  Scene forced = parse("order = [\"skin\", \"vessel\", \"bone\"]\n" + objects);
  EXPECT_EQ(drawing_order(forced, none), (std::vector<std::size_t>{0, 2, 1}));
  EXPECT_EQ(parse_scene(save_scene(forced), dir_ / "s.toml"), forced);
  EXPECT_EQ(error_of("order = [\"skin\", \"liver\"]\n" + objects),
            scene_path() + ":1:18: \"order\": \"liver\" names no object");
  EXPECT_EQ(error_of("order = [\"skin\", \"skin\"]\n" + objects),
            scene_path() + ":1:18: \"order\": \"skin\" is listed twice");
  EXPECT_EQ(
      error_of("order = [\"skin\", \"bone\"]\n" + objects),
      scene_path() + ":1:9: \"order\": does not list object \"vessel\" (list every object once)");
  EXPECT_EQ(error_of("order = 3\n" + objects),
            scene_path() + ":1:9: \"order\": must be an array of object names");
}

// The degree of interest: read, range-checked and saved; drawn, it scales each object's opacity
// by its interest over the highest of its nesting level.
TEST_F(SceneTest, InterestSetsOpacitiesLevelByLevel) {
  const std::string src = "source = \"data/atlas.nii.gz\"\n";
  // A skin (no interest) around two organs side by side, one holding a small core.
  Scene s = parse("[[object]]\nname = \"skin\"\nrole = \"container\"\n" + src +
                  "[[object]]\nname = \"heart\"\ninterest = 1\n" + src +
                  "[[object]]\nname = \"lung\"\ninterest = 0.4\nopacity = 0.9\n" + src +
                  "[[object]]\nname = \"core\"\ninterest = 0.1\nopacity = 0.8\n" + src);
  ASSERT_EQ(s.objects.size(), 4u);
  EXPECT_FALSE(s.objects[0].interest);
  EXPECT_EQ(s.objects[2].interest, 0.4);
  EXPECT_EQ(parse_scene(save_scene(s), dir_ / "s.toml"), s);
  EXPECT_EQ(error_of("[[object]]\n" + src + "interest = 0\n"),
            scene_path() + ":3:12: \"interest\": must be in (0, 1], got 0");
  EXPECT_EQ(error_of("[[object]]\n" + src + "interest = 1.5\n"),
            scene_path() + ":3:12: \"interest\": must be in (0, 1], got 1.5");

  // The nesting from the geometry: organs inside the skin, the core inside the lung.
  std::vector<PointSet> points;
  points.push_back(test::fibonacci_sphere({0, 0, 0}, 60, 6000));
  points.push_back(test::fibonacci_sphere({-25, 0, 0}, 20, 2000));
  points.push_back(test::fibonacci_sphere({25, 0, 0}, 20, 2000));
  points.push_back(test::fibonacci_sphere({25, 3, 0}, 6, 400));
  const Nesting nested = nesting(points);
  ASSERT_TRUE(nested[1][0] && nested[2][0] && nested[3][2] && nested[3][0]);
  ASSERT_FALSE(nested[1][2] || nested[2][1] || nested[3][1]);
  const Scene before = s;
  const std::vector<double> drawn = interest_opacities(s, nested);
  EXPECT_DOUBLE_EQ(drawn[0], 0.25);       // no interest: as it was
  EXPECT_DOUBLE_EQ(drawn[1], 1.0);        // the most interesting of its level
  EXPECT_DOUBLE_EQ(drawn[2], 0.9 * 0.4);  // 0.4 of the heart's interest
  EXPECT_DOUBLE_EQ(drawn[3], 0.8);        // alone at its level
  // The scene keeps the opacities it was given: saved after drawing, and drawn again, nothing
  // compounds (apply_interest() multiplied them in place: 0.36, then 0.144 after a save).
  EXPECT_EQ(s, before);
  EXPECT_EQ(interest_opacities(parse_scene(save_scene(s), dir_ / "s.toml"), nested), drawn);
  EXPECT_DOUBLE_EQ(disk_params(s.objects[2], std::nullopt, drawn[2]).object_colour.a,
                   float(0.9 * 0.4 * s.objects[2].color.a));
  // Drawn opaque first, then the translucent ones in to out: the core, the lung, the skin.
  EXPECT_EQ(drawing_order(s, nested), (std::vector<std::size_t>{1, 3, 2, 0}));
  // Were the heart inside the lung, the lung would be alone at its level and keep its opacity,
  // and the core would share the heart's level (both inside the skin and the lung).
  Nesting heart_in_lung = nested;
  heart_in_lung[1][2] = true;
  const std::vector<double> apart = interest_opacities(s, heart_in_lung);
  EXPECT_DOUBLE_EQ(apart[1], 1.0);
  EXPECT_DOUBLE_EQ(apart[2], 0.9);
  EXPECT_DOUBLE_EQ(apart[3], 0.8 * 0.1);
}

// Roles, styles, shadings and samplings are enums: each written as its word and read back, and
// a word that is none of them named with the ones there are.
TEST_F(SceneTest, EachChoiceIsWrittenAsItsWordAndReadBack) {
  for (SceneShading shading : {SceneShading::standard, SceneShading::halftone,
                               SceneShading::cool_warm, SceneShading::discrete, SceneShading::none})
    for (Role role : {Role::none, Role::focus, Role::context, Role::container})
      for (Sampling sampling : {Sampling::surface, Sampling::voxels}) {
        std::string text = "[[object]]\nsource = \"data/atlas.nii.gz\"\nlabels = [1]\n";
        if (role != Role::none) text += "role = \"" + to_string(role) + "\"\n";
        text += "shading = \"" + to_string(shading) + "\"\nsampling = \"" + to_string(sampling) +
                "\"\nstyle = \"polygons\"\n";
        const Scene s = parse(text);
        ASSERT_EQ(s.objects.size(), 1u);
        EXPECT_EQ(s.objects[0].role, role);
        EXPECT_EQ(s.objects[0].shading, shading);
        EXPECT_EQ(s.objects[0].sampling, sampling);
        EXPECT_EQ(s.objects[0].style, Style::polygons);
        EXPECT_EQ(parse_scene(save_scene(s), dir_ / "s.toml"), s) << text;
      }
  EXPECT_EQ(to_string(SceneShading::cool_warm), "cool-warm");
  EXPECT_EQ(to_string(Role::none), "");
  EXPECT_EQ(error_of("[[object]]\nsource = \"data/atlas.nii.gz\"\nrole = \"\"\n"),
            scene_path() + ":3:8: \"role\": must be one of focus, context, container, got \"\"");
  EXPECT_EQ(error_of("[[object]]\nsource = \"data/atlas.nii.gz\"\nshading = \"toon\"\n"),
            scene_path() +
                ":3:11: \"shading\": must be one of standard, halftone, cool-warm, discrete, "
                "none, got \"toon\"");
}

// An object that sets nothing is drawn with the method's own defaults (DiskParams): the scene's
// defaults are not a second copy that could drift from them.
TEST(Scenes, AnObjectThatSetsNothingHasTheMethodsDefaults) {
  const DiskParams want, got = disk_params(ObjectSpec{});
  EXPECT_EQ(got.silhouettes, want.silhouettes);
  EXPECT_EQ(got.cull_back_faces, want.cull_back_faces);
  EXPECT_EQ(got.silhouette_threshold, want.silhouette_threshold);
  EXPECT_EQ(got.scale_all, want.scale_all);
  EXPECT_EQ(got.scale_silhouette, want.scale_silhouette);
  EXPECT_EQ(got.silhouette_width, want.silhouette_width);
  EXPECT_EQ(got.silhouette_colour, want.silhouette_colour);
  EXPECT_EQ(got.halftone, want.halftone);
  EXPECT_EQ(got.halftone_intensity, want.halftone_intensity);
  EXPECT_EQ(got.halftone_area, want.halftone_area);
  EXPECT_EQ(got.halftone_exponent, want.halftone_exponent);
  EXPECT_EQ(got.shading, want.shading);
  EXPECT_EQ(got.levels, want.levels);
  EXPECT_EQ(got.ambient, want.ambient);
  EXPECT_EQ(got.cool, want.cool);
  EXPECT_EQ(got.warm, want.warm);
  EXPECT_EQ(got.blend, want.blend);
  EXPECT_EQ(got.noise_amount, want.noise_amount);
  EXPECT_EQ(got.noise_scale, want.noise_scale);
  EXPECT_EQ(got.noise_seed, want.noise_seed);
  EXPECT_EQ(got.light, want.light);
}

TEST_F(SceneTest, StringsFromTheSceneStayStringsWhenSaved) {
  Scene s = parse(
      "[[object]]\nname = \"a\\\"]\\n[[object]]\\nsource = 'x'\"\nsource = "
      "\"data/atlas.nii.gz\"\n");
  ASSERT_EQ(s.objects.size(), 1u);
  Scene again = parse_scene(save_scene(s), dir_ / "s.toml");
  ASSERT_EQ(again.objects.size(), 1u);
  EXPECT_EQ(again.objects[0].name, s.objects[0].name);
}

TEST(Scenes, TheDefaultSceneLoads) {
  Scene s = load_scene(FABRICA_SCENES "/brain.toml");
  ASSERT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(s.objects[0].labels, (std::vector<std::string>{"Hippocampus_L", "Hippocampus_R"}));
  EXPECT_EQ(s.objects[0].role, Role::focus);
  EXPECT_EQ(s.camera.view, AnatomicalView::left);
}

TEST(Scenes, TheStylesSceneGivesEachObjectItsStyle) {
  Scene s = load_scene(FABRICA_SCENES "/styles.toml");
  ASSERT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(disk_params(s.objects[0]).shading, Shading::flat);
  EXPECT_TRUE(disk_params(s.objects[0]).halftone);
  EXPECT_EQ(disk_params(s.objects[1]).shading, Shading::cool_warm);
  EXPECT_EQ(disk_params(s.objects[1]).levels, 32);
  EXPECT_EQ(disk_params(s.objects[2]).shading, Shading::discrete);
  EXPECT_EQ(disk_params(s.objects[2]).levels, 3);
  EXPECT_FALSE(disk_params(s.objects[2]).halftone);
  EXPECT_EQ(disk_params(s.objects[3]).shading, Shading::standard);
  // Saved and read back, the shade tables stay as they were.
  EXPECT_EQ(parse_scene(save_scene(s), s.file), s);
}

// scenes/gallery/: the paper's figure set-up once per style, the context structures in it.
TEST(Scenes, EachGallerySceneShowsItsStyle) {
  struct Want {
    const char* file;
    Shading shading;
    bool halftone;
    int levels;
    double noise;
  };
  const Want wants[] = {{"halftone", Shading::flat, true, 32, 0},
                        {"standard", Shading::standard, false, 32, 0},
                        {"cool-warm", Shading::cool_warm, false, 32, 0},
                        {"toon", Shading::discrete, false, 2, 0},
                        {"discrete-cool-warm", Shading::cool_warm, false, 4, 0},
                        {"noise", Shading::standard, false, 32, 0.4}};
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(FABRICA_SCENES "/gallery"))
    files += e.path().extension() == ".toml";
  EXPECT_EQ(files, std::size(wants)) << "every gallery scene is checked here";
  for (const Want& w : wants) {
    SCOPED_TRACE(w.file);
    const Scene s = load_scene(std::string(FABRICA_SCENES "/gallery/") + w.file + ".toml");
    ASSERT_EQ(s.objects.size(), 4u);
    EXPECT_EQ(s.objects[0].role, Role::focus);
    EXPECT_EQ(s.objects[3].role, Role::container);
    EXPECT_LT(s.objects[3].opacity, 1.0);
    for (const std::size_t k : {1u, 2u}) {
      const DiskParams d = disk_params(s.objects[k]);
      EXPECT_EQ(s.objects[k].role, Role::context);
      EXPECT_EQ(d.shading, w.shading);
      EXPECT_EQ(d.halftone, w.halftone);
      if (w.shading != Shading::flat && w.shading != Shading::standard) {
        EXPECT_EQ(d.levels, w.levels);
      }
      EXPECT_EQ(d.noise_amount, w.noise);
    }
  }
}

TEST(Scenes, ShadeKeysAreChecked) {
  auto error = [](const std::string& shade) {
    try {
      parse_scene("[[object]]\nsource = \"" FABRICA_SCENES "/brain.toml\"\nshade = " + shade + "\n",
                  "s.toml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("{ levels = 1 }").find("\"levels\": must be in [2, 256], got 1"),
            std::string::npos)
      << error("{ levels = 1 }");
  EXPECT_NE(error("{ ambient = 1.5 }").find("\"ambient\""), std::string::npos);
  EXPECT_NE(error("{ cool = \"blue\" }").find("\"cool\""), std::string::npos);
  EXPECT_NE(error("{ levles = 3 }").find("levles"), std::string::npos);
}

TEST(Roles, SetThePapersDefaultsAndEveryOneCanBeOverridden) {
  const std::string src = "source = \"" FABRICA_SCENES "/brain.toml\"\n";
  const Scene s =
      parse_scene("[[object]]\nrole = \"focus\"\n" + src + "[[object]]\nrole = \"context\"\n" +
                      src + "[[object]]\nrole = \"container\"\n" + src +
                      "[[object]]\nrole = \"container\"\nopacity = 0.6\n"
                      "shading = \"discrete\"\ncolor = \"#123456\"\nstyle = \"points\"\n" +
                      src + "[[object]]\n" + src,
                  "roles.toml");
  ASSERT_EQ(s.objects.size(), 5u);
  const ObjectSpec &focus = s.objects[0], &context = s.objects[1], &container = s.objects[2],
                   &tuned = s.objects[3], &none = s.objects[4];
  EXPECT_EQ(format_color(focus.color), "#c8321e");
  EXPECT_EQ(focus.shading, SceneShading::halftone);
  EXPECT_DOUBLE_EQ(focus.silhouette.width, 3);
  EXPECT_GT(focus.silhouette.width, context.silhouette.width);  // the thickest line
  EXPECT_GT(context.silhouette.width, container.silhouette.width);
  EXPECT_EQ(context.shading, SceneShading::cool_warm);
  EXPECT_EQ(container.shading, SceneShading::standard);
  EXPECT_DOUBLE_EQ(container.opacity, 0.25);
  EXPECT_EQ(container.style, Style::polygons);  // the role's: a point set falls back to points
  EXPECT_TRUE(container.style_by_role);
  EXPECT_EQ(tuned.style, Style::points);  // the scene's own word
  EXPECT_FALSE(tuned.style_by_role);
  EXPECT_EQ(focus.style, Style::points);
  EXPECT_EQ(context.style, Style::points);
  EXPECT_DOUBLE_EQ(tuned.opacity, 0.6);
  EXPECT_EQ(tuned.shading, SceneShading::discrete);
  EXPECT_EQ(format_color(tuned.color), "#123456");
  EXPECT_DOUBLE_EQ(tuned.silhouette.width, 1);      // the role's, not overridden
  EXPECT_EQ(none.shading, SceneShading::halftone);  // no role: the plain defaults
  EXPECT_EQ(format_color(none.color), "#cccccc");
  // Saved with their resolved values, they load the same; the container's style stays the role's.
  EXPECT_EQ(parse_scene(save_scene(s), "roles.toml"), s);
  EXPECT_EQ(save_scene(s).find("'polygons'"), std::string::npos) << save_scene(s);
}

// The container's silhouette is optional (2006 paper, Sec. 2.3): silhouette.draw.
TEST(Scenes, TheSilhouetteCanBeLeftOut) {
  const std::string src = "source = \"" FABRICA_SCENES "/brain.toml\"\n";
  const Scene s = parse_scene("[[object]]\nrole = \"container\"\n" + src +
                                  "silhouette = { draw = false }\n[[object]]\n" + src,
                              "draw.toml");
  EXPECT_FALSE(s.objects[0].silhouette.draw);
  EXPECT_FALSE(disk_params(s.objects[0]).silhouettes);
  EXPECT_TRUE(s.objects[1].silhouette.draw);  // drawn by default
  EXPECT_TRUE(disk_params(s.objects[1]).silhouettes);
  EXPECT_EQ(parse_scene(save_scene(s), "draw.toml"), s);
  try {
    parse_scene("[[object]]\n" + src + "silhouette = { draw = 0 }\n", "draw.toml");
    ADD_FAILURE() << "draw = 0 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"draw\": must be true or false, got an integer"),
              std::string::npos)
        << e.what();
  }
}

TEST(Scenes, TheContainerSceneLoadsWithItsRoles) {
  Scene s = load_scene(FABRICA_SCENES "/container.toml");
  ASSERT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(s.objects[3].role, Role::container);
  EXPECT_DOUBLE_EQ(s.objects[3].opacity, 0.25);
  ASSERT_TRUE(s.objects[3].threshold);
  EXPECT_EQ(s.objects[1].shading, SceneShading::cool_warm);
}

TEST(Colors, ParseAndFormat) {
  EXPECT_EQ(format_color(*parse_color("#C8321E")), "#c8321e");
  EXPECT_EQ(format_color(*parse_color("#c8321e80")), "#c8321e80");
  EXPECT_FALSE(parse_color("#c8321"));
  EXPECT_FALSE(parse_color("c8321e0"));
  EXPECT_FALSE(parse_color("#g8321e"));
}

}  // namespace
}  // namespace fabrica

namespace fabrica {
namespace {

// transform: which of a NIfTI's transforms places its voxels; "auto" unless the scene says.
TEST(Scenes, TheNiftiTransformIsAChoice) {
  const std::string src = "[[object]]\nsource = \"" FABRICA_SCENES "/brain.toml\"\n";
  EXPECT_EQ(parse_scene(src, "s.toml").objects.at(0).transform, "auto");
  const Scene q = parse_scene(src + "transform = \"qform\"\n", "s.toml");
  EXPECT_EQ(q.objects.at(0).transform, "qform");
  EXPECT_EQ(parse_scene(save_scene(q), "s.toml"), q);
  Scene other = q;
  other.objects[0].transform = "sform";
  EXPECT_FALSE(other == q);
  try {
    parse_scene(src + "transform = \"xform\"\n", "s.toml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("s.toml:3"), std::string::npos) << what;
    EXPECT_NE(what.find("transform"), std::string::npos) << what;
  }
}

// The label table's colour: `color = "labels"`, and the default for an object with no role and
// no colour; a role's colour or the scene's own is kept. It survives a save.
TEST(Scenes, AnObjectMayTakeItsLabelsColour) {
  const std::string src = "[[object]]\nsource = \"" FABRICA_SCENES "/brain.toml\"\n";
  EXPECT_TRUE(parse_scene(src, "s.toml").objects.at(0).color_from_labels);
  EXPECT_FALSE(
      parse_scene(src + "color = \"#102030\"\n", "s.toml").objects.at(0).color_from_labels);
  EXPECT_FALSE(parse_scene(src + "role = \"focus\"\n", "s.toml").objects.at(0).color_from_labels);
  const Scene labels = parse_scene(src + "role = \"focus\"\ncolor = \"labels\"\n", "s.toml");
  EXPECT_TRUE(labels.objects.at(0).color_from_labels);
  EXPECT_EQ(parse_scene(save_scene(labels), "s.toml"), labels);
  Scene other = labels;
  other.objects[0].color_from_labels = false;
  EXPECT_FALSE(other == labels);
  try {
    parse_scene(src + "color = \"label\"\n", "s.toml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("s.toml:3"), std::string::npos) << what;
    EXPECT_NE(what.find("or \"labels\""), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace fabrica
