// `fabrica view` in a real window under Xvfb: the window opens, draws the scene and its panel,
// draws the disks again only when something changes, and a screenshot of it shows the objects.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>

#include "../exporters/images.h"
#include "nifti_writer.h"

namespace fabrica::test {
namespace {
namespace fs = std::filesystem;

// xvfb-run with a screen, and with its server number searched from one of this process's own:
// `-a` alone starts at 99, and two tests starting at once can both take it. -noreset: by
// default Xvfb resets whenever its last client leaves, and a window opening just then fails to
// connect (the drag test's xdotool calls come and go while the window starts).
std::vector<std::string> xvfb_run(std::vector<std::string> command) {
  static int calls = 0;
  std::vector<std::string> a = {"/usr/bin/xvfb-run",
                                "-a",
                                "-n",
                                std::to_string(100 + (::getpid() % 2000) * 4 + calls++ % 4),
                                "-s",
                                "-screen 0 1400x1000x24 -noreset"};
  a.insert(a.end(), command.begin(), command.end());
  return a;
}

TEST(ViewCli, AWindowUnderXvfbShowsTheSceneAndItsPanel) {
  const fs::path shot =
      fs::temp_directory_path() / ("fabrica_view_" + std::to_string(::getpid()) + ".png");
  const std::string scene = std::string(FABRICA_SCENES) + "/brain.toml";
  ProcessResult r = run(xvfb_run({FABRICA_BIN, "view", scene, "--width", "1000", "--height", "700",
                                  "--screenshot", shot.string(), "--frames", "6"}),
                        kGlChildEnv);
  ASSERT_EQ(r.code, 0) << r.err;
  // Nothing changed after the first frame, which drew the disks (and, being quick, the second,
  // to time them without compiling the shaders): the frames after show the picture kept, and
  // the last of them, screenshot below, still shows the objects.
  int frames = 0, draws = 0, previews = -1;
  const auto at = r.out.find(" after ");
  ASSERT_NE(at, std::string::npos) << r.out;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at,
                        " after %d frames (the disks drawn in %d of them, %d from fewer points",
                        &frames, &draws, &previews),
            3)
      << r.out;
  EXPECT_GE(draws, 1) << r.out;
  EXPECT_LE(draws, 2) << r.out;
  EXPECT_EQ(frames, draws + 5) << r.out;  // the screenshot 6 frames after the last draw
  EXPECT_EQ(previews, 0) << r.out;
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

// A drag with a real mouse (xdotool, through tests/cli/window_driver.cpp) orbits the view: while
// it moves the window draws from fewer points (--preview-ms 1: every full frame is slower than
// that), and once the button is up it draws them all again, before the screenshot.
TEST(ViewCli, ADragOrbitsFromFewerPointsThenDrawsThemAll) {
  const std::string tag = std::to_string(::getpid());
  const fs::path still = fs::temp_directory_path() / ("fabrica_still_" + tag + ".png");
  const fs::path moved = fs::temp_directory_path() / ("fabrica_moved_" + tag + ".png");
  const std::string scene = std::string(FABRICA_SCENES) + "/brain.toml";
  ProcessResult r0 = run(xvfb_run({FABRICA_BIN, "view", scene, "--width", "1000", "--height", "700",
                                   "--screenshot", still.string(), "--frames", "2"}),
                         kGlChildEnv);
  ASSERT_EQ(r0.code, 0) << r0.err;
  ProcessResult r =
      run(xvfb_run({FABRICA_WINDOW_DRIVER, FABRICA_BIN, scene, moved.string(), "--width", "1000",
                    "--height", "700", "--frames", "1000", "--preview-ms", "1"}),
          kGlChildEnv);
  ASSERT_EQ(r.code, 0) << r.err;
  int frames = 0, draws = 0, previews = 0;
  std::size_t fewest = 0, all = 0;
  const auto at = r.out.find(" after ");
  ASSERT_NE(at, std::string::npos) << r.out;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at,
                        " after %d frames (the disks drawn in %d of them, %d from fewer points, "
                        "as few as %zu of %zu;",
                        &frames, &draws, &previews, &fewest, &all),
            5)
      << r.out;
  EXPECT_GE(previews, 1) << r.out;
  // Thinned: four objects of 5666 to 8449 points, each to at most and near 2000 (thinned()
  // keeps one point a grid cell, as many cells as fit in that).
  EXPECT_LT(fewest, all / 2) << r.out;
  EXPECT_GE(fewest, 4u * 1000) << r.out;
  // The first frame drew every point, and the last, after the release.
  EXPECT_GE(draws, previews + 2) << r.out;
  EXPECT_NE(r.out.find("the last of every point)"), std::string::npos) << r.out;
  const Rgba a = read_png(still), b = read_png(moved);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  std::size_t differ = 0, red = 0, green = 0;
  for (int y = 0; y < b.height; ++y)
    for (int x = 340; x < b.width; ++x) {
      const std::uint8_t *p = a.at(x, y), *q = b.at(x, y);
      differ += p[0] != q[0] || p[1] != q[1] || p[2] != q[2];
      auto near = [&](int r0, int g0, int b0) {
        return std::abs(q[0] - r0) < 8 && std::abs(q[1] - g0) < 8 && std::abs(q[2] - b0) < 8;
      };
      red += near(200, 50, 30), green += near(159, 200, 160);
    }
  EXPECT_GT(differ, 20000u) << "the drag did not turn the view";
  EXPECT_GT(red, 5000u);
  EXPECT_GT(green, 5000u);
  fs::remove(still);
  fs::remove(moved);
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
