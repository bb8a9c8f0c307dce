#include <chrono>
#include <cstdio>
#include <string>

#include "args.h"
#include "commands.h"
#include "fabrica/exporters/pov.h"
#include "fabrica/exporters/process.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "progress.h"
#include "view.h"

namespace fabrica::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHelp = R"(usage: fabrica export pov SCENE.toml -o DIR [options]

Writes the scene's view as a self-contained POV-Ray 3.7 scene in DIR (docs/export-pov.md):
scene.pov (camera, light, one flat texture per pass and colour), scene.ini (size and
anti-aliasing: 'povray scene.ini' renders it) and one include file of discs per object.
The camera and every disk are those 'fabrica render' draws for the same size and view
(silhouette lines keep their width for that size: export again for another).

options:
  --render OUT.png        also render the scene with POV-Ray (Debian's povray, on PATH)
  --width W, --height H   image size in pixels (default: the scene's [output])
  --view NAME             anterior, posterior, left, right, superior or inferior
  --quiet, -q             print nothing but errors
)";

// POV-Ray has no hard limit; this keeps a typo from asking for a terapixel.
constexpr int kMaxSide = 65536;

}  // namespace

int export_command(int argc, char** argv) {
  Args args;
  args.flag("--help", "-h");
  args.value("--output", "-o");
  args.value("--render");
  declare_view_options(args);
  args.flag("--quiet", "-q");
  args.parse(argc, argv, 2);
  const FileLoc cmd("command line");
  if (args.has("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.positional().empty())
    throw Error(cmd, "fabrica export takes a format (pov) and a SCENE.toml (see --help)");
  const std::string format = args.positional()[0];
  if (format != "pov")
    throw Error(cmd, "unknown export format \"" + format + "\" (this build writes: pov)");
  if (args.positional().size() != 2)
    throw Error(cmd, "fabrica export pov takes one SCENE.toml (see --help)");
  const auto out = args.get("--output");
  if (!out) throw Error(cmd, "missing -o DIR");
  const fs::path dir = *out;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(FileLoc(dir), "exists and is not a folder");
  std::optional<fs::path> image;
  if (auto r = args.get("--render")) {
    image = *r;
    std::string ext = image->extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".png") throw Error(FileLoc(*image), "--render writes a .png file");
    if (!find_program("povray"))
      throw Error(FileLoc("povray"),
                  "POV-Ray is not installed or not on PATH (Debian: apt install povray)");
  }
  const bool quiet = args.has("--quiet");
  const auto t0 = std::chrono::steady_clock::now();
  // Claim the outputs first: an unwritable destination fails before the work.
  { AtomicFolder probe(dir); }
  if (image) AtomicFile probe(*image);

  const PreparedView v = prepare_view(args.positional()[1], args, kMaxSide, quiet);
  pov::SceneOptions options;
  options.width = v.width;
  options.height = v.height;
  options.background = v.scene.output.background;
  options.names = v.layer_names();
  options.light = v.light;
  options.title = v.scene.file.filename().string();
  const auto t1 = std::chrono::steady_clock::now();
  const pov::ExportSummary summary = pov::write_scene(v.layers, v.camera, options, dir);
  const double export_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  if (!quiet) {
    std::printf("%s: %zu object%s, %zu discs -> %s (%zu files, %.1f MB, %.2f s)\n",
                v.scene.file.c_str(), v.layers.size(), v.layers.size() == 1 ? "" : "s",
                summary.disks, (dir / "scene.pov").c_str(), summary.files.size(),
                summary.bytes / 1e6, export_s);
    print_layers(v);
  }
  if (image) {
    ProgressBar parsing("povray: parsing", !quiet);
    ProgressBar rendering("povray: rendering", !quiet);
    bool parsed = false;
    pov::RenderOptions ro;
    ro.progress = [&](const std::string& phase, double f) {
      if (phase == "parsing") return parsing.update(0.0);
      if (!parsed) parsing.finish(), parsed = true;
      rendering.update(f);
    };
    const auto t2 = std::chrono::steady_clock::now();
    const pov::RenderResult r = pov::render(dir, *image, ro);
    if (!parsed) parsing.finish();
    rendering.finish();
    for (const auto& w : r.warnings) std::fprintf(stderr, "fabrica: povray: %s\n", w.c_str());
    if (!quiet)
      std::printf("POV-Ray: %d x %d -> %s (%.2f s)\n", v.width, v.height, image->c_str(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count());
  }
  if (!quiet)
    std::printf("done in %.2f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace fabrica::cli
