// The road from a scene file to its picture (frame.h) reads the scene and never writes into it:
// saved and opened again, it is the same scene and renders the same bytes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "../illustrate/sphere_points.h"
#include "fabrica/extract/scene_objects.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/frame.h"
#include "fabrica/illustrate/ply.h"

namespace fabrica::gl {
namespace {
namespace fs = std::filesystem;

// The scene's picture at 200 x 150 as `fabrica render` draws it (disks left unmade).
std::vector<std::uint8_t> picture(const Scene& scene) {
  SceneGeometry g = scene_geometry(scene);
  const Viewport viewport{200, 150};
  FrameOptions options;
  options.make_disks = false;
  const Frame f =
      classify_scene(scene, resolve(scene, g.points, g.label_colours), g.points, g.meshes,
                     scene_camera(scene, g.points, viewport.aspect()), viewport, options);
  return render_image(f).rgba;
}

TEST(SceneRoad, SavedAndOpenedFiveTimesTheSceneAndItsPictureStayAsTheFileSays) {
  const fs::path dir = fs::temp_directory_path() / ("fabrica_road_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_ply(test::fibonacci_sphere({0, 0, 0}, 30, 6000), dir / "skin.ply");
  write_ply(test::fibonacci_sphere({-12, 0, 0}, 8, 800), dir / "heart.ply");
  write_ply(test::fibonacci_sphere({12, 0, 0}, 8, 800), dir / "lung.ply");
  // A container (polygons by its role, which a point set falls back from), and two organs at
  // one level whose interests make the lung more transparent than the file says.
  std::ofstream(dir / "scene.toml") << R"([output]
width = 200
height = 150
[camera]
view = "anterior"
[[object]]
name = "skin"
source = "skin.ply"
role = "container"
[[object]]
name = "heart"
source = "heart.ply"
role = "focus"
opacity = 0.9
interest = 1.0
[[object]]
name = "lung"
source = "lung.ply"
role = "context"
opacity = 0.8
interest = 0.5
)";
  const Scene first = load_scene(dir / "scene.toml");
  const std::vector<std::uint8_t> bytes = picture(first);
  Scene s = first;
  for (int round = 1; round <= 5; ++round) {
    write_scene_file(s);  // the window's Save
    s = load_scene(dir / "scene.toml");
    EXPECT_EQ(s, first) << "round " << round;
    EXPECT_DOUBLE_EQ(s.objects[2].opacity, 0.8) << "round " << round;
    EXPECT_TRUE(s.objects[0].style_by_role) << "round " << round;
    EXPECT_TRUE(picture(s) == bytes) << "round " << round;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fabrica::gl
