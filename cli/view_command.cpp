#include <cstdio>
#include <string>

#include "args.h"
#include "commands.h"
#include "fabrica/glrender/window.h"
#include "fabrica/illustrate/errors.h"
#include "view.h"

namespace fabrica::cli {
namespace {

constexpr const char* kHelp = R"(usage: fabrica view SCENE.toml [options]

Shows the scene in a window: drag to orbit, right-drag to pan, the wheel to zoom. The panel
has the named views, the light, and each object's colours and parameters (T_sil, S_all,
S_sil, line width, I_shd, A_shd, n), all live; 'Snapshot' renders the view offscreen at any
size to a PNG, 'Save scene' writes the tuned parameters and camera back to SCENE.toml.

options:
  --width W, --height H   window size in pixels (default 1280 x 800)
  --view NAME             anterior, posterior, left, right, superior or inferior
  --preview-ms MS         while the view moves, draw a slower scene from fewer points, to
                          keep a frame near MS milliseconds (default 100; 0: never)
  --screenshot OUT.png    write the window's picture after --frames frames and close
  --frames N              frames before the screenshot, from the last that drew the disks
                          or moved the view (default 3)
  --quiet, -q             print nothing but errors
)";

}  // namespace

int view_command(int argc, char** argv) {
  Args args;
  args.flag("--help", "-h");
  declare_view_options(args);
  args.value("--screenshot");
  args.value("--frames");
  args.value("--preview-ms");
  args.flag("--quiet", "-q");
  args.parse(argc, argv, 2);
  if (args.has("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const FileLoc cmd("command line");
  if (args.positional().size() != 1)
    throw Error(cmd, "fabrica view takes one SCENE.toml (see --help)");
  gl::WindowOptions o;
  o.width = static_cast<int>(args.integer("--width", o.width));
  o.height = static_cast<int>(args.integer("--height", o.height));
  if (o.width < 64 || o.height < 64 || o.width > 16384 || o.height > 16384)
    throw Error(cmd, "--width and --height of a window must be in 64 .. 16384");
  if (auto s = args.get("--screenshot")) o.screenshot = *s;
  o.frames = static_cast<int>(args.integer("--frames", o.frames));
  if (o.frames < 1) throw Error(cmd, "--frames must be at least 1");
  o.preview_ms = args.number("--preview-ms", o.preview_ms);
  if (!(o.preview_ms >= 0)) throw Error(cmd, "--preview-ms must be 0 or more");
  const bool quiet = args.has("--quiet");
  gl::check_display();  // before the extraction, which takes a while
  // The window classifies each view itself: nothing here but the table needs the disks.
  PreparedView v = prepare_view(args.positional()[0], args, 16384, quiet, {}, /*make_disks=*/false);
  const gl::WindowStats stats =
      gl::run_window(v.scene, v.points, v.meshes, v.resolved, v.frame.camera, o);
  if (!quiet && !o.screenshot.empty()) {
    const int full = stats.disk_draws - stats.preview_draws;
    std::printf(
        "wrote %s after %d frames (the disks drawn in %d of them, %d from fewer points, as few as "
        "%zu of %zu; %.0f ms a full draw, %.0f ms a preview; the last %s)\n",
        o.screenshot.c_str(), stats.frames, stats.disk_draws, stats.preview_draws,
        stats.preview_draws > 0 ? stats.fewest_points : stats.points, stats.points,
        full > 0 ? stats.full_ms / full : 0.0,
        stats.preview_draws > 0 ? stats.preview_ms / stats.preview_draws : 0.0,
        stats.last_preview ? "a preview" : "of every point");
  }
  return 0;
}

}  // namespace fabrica::cli
