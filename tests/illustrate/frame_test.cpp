// The road from a parsed scene to a Frame (frame.h): resolved once for the geometry, classified
// per view, the scene never changed.
#include "fabrica/illustrate/frame.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/polygons.h"
#include "meshes.h"
#include "sphere_points.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;

class FrameTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fabrica_frame_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "a.ply") << "x";
    // A translucent skin round two organs side by side: the heart has the higher interest.
    scene_ = parse_scene(R"(
[output]
width = 400
height = 300
background = "#fafaf0"
[camera]
view = "anterior"
[[object]]
name = "skin"
source = "a.ply"
opacity = 0.4
[[object]]
name = "heart"
source = "a.ply"
opacity = 0.9
interest = 1.0
[[object]]
name = "lung"
source = "a.ply"
opacity = 0.8
interest = 0.5
)",
                         dir_ / "scene.toml");
    points_.push_back(test::fibonacci_sphere({0, 0, 0}, 60, 6000));
    points_.push_back(test::fibonacci_sphere({-25, 0, 0}, 20, 2000));
    points_.push_back(test::fibonacci_sphere({25, 0, 0}, 20, 2000));
    meshes_.resize(3);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  Scene scene_;
  std::vector<PointSet> points_;
  std::vector<Mesh> meshes_;
};

TEST_F(FrameTest, ResolveGivesTheNestingTheInterestsOpacitiesAndTheOrder) {
  const Resolved r = resolve(scene_, points_);
  const Nesting nested = nesting(points_);
  EXPECT_EQ(r.nested, nested);
  EXPECT_EQ(r.opacity, interest_opacities(scene_, nested));
  EXPECT_DOUBLE_EQ(r.opacity[2], 0.8 * 0.5);  // half the heart's interest, at its level
  EXPECT_EQ(r.order, drawing_order(scene_, nested));
  EXPECT_EQ(r.order, (std::vector<std::size_t>{1, 2, 0}));  // the organs in the skin first
}

TEST_F(FrameTest, EachObjectIsOneLayerInTheResolvedOrderWithItsOpacity) {
  const Resolved r = resolve(scene_, points_);
  const Viewport viewport{400, 300};
  const Camera camera = scene_camera(scene_, points_, viewport.aspect());
  const Frame f = classify_scene(scene_, r, points_, meshes_, camera, viewport);
  EXPECT_EQ(f.order, r.order);
  EXPECT_EQ(f.names, (std::vector<std::string>{"skin", "heart", "lung"}));
  EXPECT_EQ(f.layer_names(), (std::vector<std::string>{"heart", "lung", "skin"}));
  EXPECT_EQ(f.background, scene_.output.background);
  EXPECT_EQ(f.viewport.width, 400);
  EXPECT_EQ(f.viewport.height, 300);
  ASSERT_EQ(f.layers.size(), 3u);
  for (std::size_t n = 0; n < f.layers.size(); ++n) {
    const std::size_t k = f.order[n];
    ASSERT_FALSE(f.layers[n].occluders.empty());
    EXPECT_EQ(f.layers[n].occluders.front().object, static_cast<int>(k));
    // The opacity drawn is the resolved one, times the colour's alpha.
    EXPECT_FLOAT_EQ(f.layers[n].occluders.front().colour.a,
                    float(r.opacity[k] * scene_.objects[k].color.a));
  }
  // The same classification as each object's own, with the scene's light.
  const ViewDisks alone = classify_object(
      points_[2], meshes_[2], camera, viewport,
      disk_params(scene_.objects[2], world_light(scene_.light, camera), r.opacity[2]), 2);
  EXPECT_EQ(f.layers[1].occluders.size(), alone.occluders.size());
  EXPECT_EQ(f.layers[1].silhouettes.size(), alone.silhouettes.size());
  EXPECT_EQ(f.layers[1].halftone.size(), alone.halftone.size());
}

TEST_F(FrameTest, TheOptionsLeaveOutObjectsDisksAndTheExportersFlags) {
  const Resolved r = resolve(scene_, points_);
  const Viewport viewport{400, 300};
  const Camera camera = scene_camera(scene_, points_, viewport.aspect());
  FrameOptions o;
  o.shown = {1, 0, 1};  // the heart's box unticked
  o.make_disks = false;
  o.exporter_flags = false;
  const Frame f = classify_scene(scene_, r, points_, meshes_, camera, viewport, o);
  EXPECT_EQ(f.order, (std::vector<std::size_t>{2, 0}));
  ASSERT_EQ(f.layers.size(), 2u);
  for (const ViewDisks& l : f.layers) {
    EXPECT_FALSE(l.unmade.empty());
    EXPECT_TRUE(l.occluders.empty());
    EXPECT_TRUE(l.silhouette_visible.empty());
  }
  EXPECT_EQ(f.layers[0].unmade.object, 2);
  // Made without the exporters' flags (the window's): silhouette disks, none marked visible,
  // and a polygon object (the skin as a mesh) without its object-space edges; with them, both.
  std::vector<Mesh> meshes = meshes_;
  meshes[0] = test::icosphere(3, 60);
  FrameOptions window;
  window.exporter_flags = false;
  const Frame w = classify_scene(scene_, r, points_, meshes, camera, viewport, window);
  const Frame e = classify_scene(scene_, r, points_, meshes, camera, viewport);
  ASSERT_EQ(w.order, (std::vector<std::size_t>{1, 2, 0}));
  ASSERT_FALSE(w.layers[0].silhouettes.empty());
  EXPECT_TRUE(w.layers[0].silhouette_visible.empty());
  EXPECT_EQ(e.layers[0].silhouette_visible.size(), e.layers[0].silhouettes.size());
  ASSERT_FALSE(w.layers[2].polygons.empty());
  EXPECT_TRUE(w.layers[2].polygons.visible_edges.empty());
  EXPECT_FALSE(e.layers[2].polygons.visible_edges.empty());
}

TEST_F(FrameTest, GeometryThatIsNotOnePerObjectIsRefused) {
  const Resolved r = resolve(scene_, points_);
  std::vector<Mesh> two(2);
  EXPECT_THROW(classify_scene(scene_, r, points_, two, Camera(), {400, 300}), Error);
}

TEST_F(FrameTest, TheSceneCameraIsANamedViewFramedOrTheSceneEye) {
  const double aspect = 4.0 / 3.0;
  const Camera framed = frame(AnatomicalView::anterior, points_, aspect);
  const Camera c = scene_camera(scene_, points_, aspect);
  EXPECT_EQ(c.eye, framed.eye);
  EXPECT_EQ(c.target, framed.target);
  EXPECT_EQ(c.up, framed.up);
  // No view named: the left one.
  Scene none = scene_;
  none.camera.view.reset();
  EXPECT_EQ(scene_camera(none, points_, aspect).eye,
            frame(AnatomicalView::left, points_, aspect).eye);
  // An orthographic height the scene gives is kept with a named view.
  Scene ortho = scene_;
  ortho.camera.projection = Projection::orthographic;
  ortho.camera.height_mm = 77;
  EXPECT_DOUBLE_EQ(scene_camera(ortho, points_, aspect).height_mm, 77);
  // An explicit eye is kept as written; the height, where not given, 1.05 times the diagonal
  // of the points' bounds (the skin's: 120 mm a side).
  Scene eye = scene_;
  eye.camera.eye = glm::dvec3(0, -500, 10);
  eye.camera.target = glm::dvec3(1, 2, 3);
  eye.camera.up = glm::dvec3(0, 0, 1);
  eye.camera.projection = Projection::orthographic;
  const Camera e = scene_camera(eye, points_, aspect);
  EXPECT_EQ(e.eye, glm::dvec3(0, -500, 10));
  EXPECT_EQ(e.target, glm::dvec3(1, 2, 3));
  EXPECT_EQ(e.projection, Projection::orthographic);
  EXPECT_NEAR(e.height_mm, 1.05 * std::sqrt(3.0) * 120, 0.05);
}

}  // namespace
}  // namespace fabrica
