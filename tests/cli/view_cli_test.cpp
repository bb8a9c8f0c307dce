// `fabrica view` in a real window under Xvfb: the window opens, draws the scene and its panel,
// draws the disks again only when something changes, and a screenshot of it shows the objects.
#include <gtest/gtest.h>
#include <unistd.h>

#include "../exporters/images.h"
#include "nifti_writer.h"

namespace fabrica::test {
namespace {
namespace fs = std::filesystem;

TEST(ViewCli, AWindowUnderXvfbShowsTheSceneAndItsPanel) {
  const fs::path shot =
      fs::temp_directory_path() / ("fabrica_view_" + std::to_string(::getpid()) + ".png");
  const std::string scene = std::string(FABRICA_SCENES) + "/brain.toml";
  ProcessResult r =
      run({"/usr/bin/xvfb-run", "-a", "-s", "-screen 0 1400x1000x24", FABRICA_BIN, "view", scene,
           "--width", "1000", "--height", "700", "--screenshot", shot.string(), "--frames", "6"},
          kGlChildEnv);
  ASSERT_EQ(r.code, 0) << r.err;
  // Nothing changed after the first frame: the other five show the picture it kept, and the
  // last of them, screenshot below, still shows the objects.
  EXPECT_NE(r.out.find("after 6 frames (the disks drawn in 1 of them)"), std::string::npos)
      << r.out;
  const Rgba im = read_png(shot);
  ASSERT_EQ(im.width, 1000);
  ASSERT_EQ(im.height, 700);
  // The objects: the hippocampi's red (200, 50, 30) and the putamina's green, right of the panel.
  std::size_t red = 0, green = 0, panel = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const std::uint8_t* p = im.at(x, y);
      auto near = [&](int r0, int g0, int b0) {
        return std::abs(p[0] - r0) < 8 && std::abs(p[1] - g0) < 8 && std::abs(p[2] - b0) < 8;
      };
      if (x > 340) red += near(200, 50, 30), green += near(159, 200, 160);
      // Dear ImGui's dark window background, at the left.
      if (x < 300) panel += p[0] < 40 && p[1] < 40 && p[2] < 40;
    }
  EXPECT_GT(red, 5000u);
  EXPECT_GT(green, 5000u);
  // Without the panel this region is the white background; with it, mostly the panel's dark
  // background between its widgets.
  EXPECT_GT(panel, 300u * 700 / 4) << "no panel";
  fs::remove(shot);
}

// Before any slow work: the scene is not even read.
TEST(ViewCli, WithoutADisplayItSaysSoInOneLine) {
  ProcessResult r =
      run({FABRICA_BIN, "view", "/nonexistent/scene.toml"}, {"DISPLAY=", "WAYLAND_DISPLAY="});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
  EXPECT_NE(r.err.find("cannot open a window"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace fabrica::test
