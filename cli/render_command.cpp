#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "args.h"
#include "commands.h"
#include "fabrica/extract/scene_objects.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/scene.h"
#include "progress.h"
#include "view.h"

namespace fabrica::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHelp = R"(usage: fabrica render SCENE.toml -o OUT.png|OUT.exr [options]

Renders a scene (docs/scene-format.md) with Fabrica's OpenGL renderer, offscreen: the
2005 paper's occluder, silhouette and halftone disks, hidden silhouettes removed.
PNG: 8-bit sRGB with its DPI. EXR: multi-layer for compositing (RGBA, Z, object.id,
coverage.occluder, coverage.silhouette, coverage.halftone). Large images are drawn in
tiles, up to 65536 pixels a side (an A3 page at 600 dpi is 7016 x 9921).

options:
  --width W, --height H   image size in pixels (default: the scene's [output])
  --dpi D                 print resolution stored in the image (default: the scene's, 300)
  --view NAME             anterior, posterior, left, right, superior or inferior
  --supersample K         draw each pixel as K x K, each 4x multisampled, and average
                          them: 1 to 4 (default 2, 16 samples a pixel; 1 is 4x faster)
  --explain               print the scene with every value resolved (role defaults
                          included) as TOML, and render nothing
  --quiet, -q             print nothing but errors
)";

}  // namespace

int render_command(int argc, char** argv) {
  Args args;
  args.flag("--help", "-h");
  args.value("--output", "-o");
  declare_view_options(args);
  args.value("--dpi");
  args.value("--supersample");
  args.flag("--quiet", "-q");
  args.flag("--explain");
  args.parse(argc, argv, 2);
  if (args.has("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const FileLoc cmd("command line");
  if (args.positional().size() != 1)
    throw Error(cmd, "fabrica render takes one SCENE.toml (see --help)");
  if (args.has("--explain")) {
    Scene scene = load_scene(args.positional()[0]);
    for (ObjectSpec& o : scene.objects) resolve_style(o);  // the style a point set falls back to
    std::fputs(save_scene(scene).c_str(), stdout);
    return 0;
  }
  const auto out = args.get("--output");
  if (!out) throw Error(cmd, "missing -o OUT.png");
  const fs::path out_path = *out;
  std::string ext = out_path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".exr")
    throw Error(FileLoc(out_path), "output must be a .png or an .exr file");
  const bool exr = ext == ".exr";
  const bool quiet = args.has("--quiet");
  const auto t0 = std::chrono::steady_clock::now();

  double dpi = 0;
  if (auto d = args.get("--dpi")) {
    char* end = nullptr;
    dpi = std::strtod(d->c_str(), &end);
    if (end == d->c_str() || *end || !(dpi > 0) || dpi > 1e6)
      throw Error(cmd, "--dpi must be a positive number, not \"" + *d + "\"");
  }
  int supersample = gl::kPrintSupersample;
  if (args.has("--supersample")) {
    const long k = args.integer("--supersample", supersample);
    if (k < 1 || k > gl::kMaxSupersample)
      throw Error(cmd, "--supersample must be a whole number from 1 to " +
                           std::to_string(gl::kMaxSupersample) + ", not \"" + std::to_string(k) +
                           "\"");
    supersample = static_cast<int>(k);
  }
  // Claim the output first: an unwritable destination fails before the work.
  { AtomicFile probe(out_path); }

  const PreparedView v = prepare_view(
      args.positional()[0], args, gl::kMaxImageSide, quiet,
      [&](int w, int h) { return gl::image_memory(w, h, exr, gl::kTileSize, supersample); },
      /*make_disks=*/false);
  const Scene& scene = v.scene;
  if (!(dpi > 0)) dpi = scene.output.dpi;
  ProgressBar drawing("rendering", !quiet);
  gl::Image image = gl::render_image(
      v.frame, [&](double f) { drawing.update(f); }, gl::kTileSize, exr, supersample);
  drawing.finish();
  if (exr) {
    gl::write_exr(image, out_path, v.frame.names, dpi);
  } else {
    gl::write_png(image, out_path, dpi);
  }
  if (!quiet) {
    std::printf("%s: %zu object%s, %d x %d -> %s (%s, %.2f s)\n", scene.file.c_str(),
                scene.objects.size(), scene.objects.size() == 1 ? "" : "s", v.frame.viewport.width,
                v.frame.viewport.height, out_path.c_str(), image.renderer.c_str(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    print_layers(v);
  }
  return 0;
}

}  // namespace fabrica::cli
