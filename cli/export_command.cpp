#include <chrono>
#include <cstdio>
#include <string>

#include "args.h"
#include "commands.h"
#include "fabrica/exporters/blender.h"
#include "fabrica/exporters/pov.h"
#include "fabrica/exporters/process.h"
#include "fabrica/exporters/vector.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "progress.h"
#include "view.h"

namespace fabrica::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHelp = R"(usage: fabrica export pov|blender SCENE.toml -o DIR [options]
       fabrica export svg|pdf SCENE.toml -o OUT.svg|OUT.pdf [options]

pov:
Writes the scene's view as a self-contained POV-Ray 3.7 scene in DIR (docs/export-pov.md):
scene.pov (camera, light, one flat texture per pass and colour), scene.ini (size and
anti-aliasing: 'povray scene.ini' renders it) and one include file of discs per object.
The camera and every disk are those 'fabrica render' draws for the same size and view
(silhouette lines keep their width for that size: export again for another).

blender:
Writes the view as a bundle for Fabrica's Blender add-on in DIR (docs/export-blender.md):
manifest.json (objects, roles, passes, camera, light, order, colours) and NumPy .npy arrays
of disk centres, normals, radii and colours per object and pass. In Blender: File > Import >
Fabrica illustration (install build/fabrica_blender.zip in Preferences > Add-ons).

svg, pdf:
Writes the view as a vector illustration through cairo (docs/export-vector.md): the visible
disks as ellipses, back to front, one group per object and pass ("hippocampus / silhouette";
named layers in SVG), on a page of the scene's size at its dpi (or its paper, e.g. A4).

options:
  --render OUT.png        also render the scene: POV-Ray (Debian's povray) for pov, Blender's
                          Cycles on the CPU (Debian's blender, run headless) for blender
  --samples N             blender: Cycles samples per pixel (default 32)
  --blend OUT.blend       blender, with --render: also save the imported Blender scene
  --merge-silhouettes     svg, pdf: each object's silhouette disks as stroked, smoothed lines
  --width W, --height H   image size in pixels (default: the scene's [output])
  --view NAME             anterior, posterior, left, right, superior or inferior
  --quiet, -q             print nothing but errors
)";

// POV-Ray has no hard limit; this keeps a typo from asking for a terapixel.
constexpr int kMaxSide = 65536;

}  // namespace

namespace {

std::string lower_extension(const fs::path& file) {
  std::string ext = file.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// ", 51402 triangles, 2180 silhouette pieces" where polygon objects were written, else "".
std::string polygon_counts(std::size_t triangles, std::size_t edges) {
  if (triangles == 0) return "";
  return ", " + std::to_string(triangles) + " triangles, " + std::to_string(edges) +
         " silhouette pieces";
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The scene file's name and print resolution.
exporters::ExportOptions export_options(const PreparedView& v) {
  exporters::ExportOptions o;
  o.title = v.scene.file.filename().string();
  o.dpi = v.scene.output.dpi;
  return o;
}

void export_pov(const PreparedView& v, const fs::path& dir, const std::optional<fs::path>& image,
                bool quiet) {
  const auto t1 = std::chrono::steady_clock::now();
  const pov::ExportSummary summary = pov::write_scene(v.frame, export_options(v), dir);
  if (!quiet) {
    std::string polygons = polygon_counts(summary.triangles, summary.edges);
    if (summary.sheet_quads)
      polygons += ", " + std::to_string(summary.sheet_quads) + " nearest-surface quads";
    std::printf("%s: %zu object%s, %zu discs%s -> %s (%zu files, %.1f MB, %.2f s)\n",
                v.scene.file.c_str(), v.frame.layers.size(), v.frame.layers.size() == 1 ? "" : "s",
                summary.disks, polygons.c_str(), (dir / "scene.pov").c_str(), summary.files.size(),
                summary.bytes / 1e6, seconds_since(t1));
    print_layers(v);
  }
  if (!image) return;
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
    std::printf("POV-Ray: %d x %d -> %s (%.2f s)\n", v.frame.viewport.width,
                v.frame.viewport.height, image->c_str(), seconds_since(t2));
}

void export_vector(const PreparedView& v, const fs::path& file, vector::Format format, bool merge,
                   bool quiet) {
  exporters::ExportOptions options = export_options(v);
  options.merge_silhouettes = merge;
  const auto t1 = std::chrono::steady_clock::now();
  const vector::VectorSummary s = vector::write(v.frame, options, file, format);
  if (!quiet) {
    const std::string lines =
        merge ? "; silhouettes as " + std::to_string(s.lines) + " lines" : std::string();
    std::printf(
        "%s: %zu object%s, %zu disks%s in %zu groups (%zu hidden left out%s) -> %s "
        "(%.0f x %.0f mm, %.1f MB, %.2f s)\n",
        v.scene.file.c_str(), v.frame.layers.size(), v.frame.layers.size() == 1 ? "" : "s",
        s.ellipses, polygon_counts(s.faces, s.segments).c_str(), s.groups, s.culled, lines.c_str(),
        file.c_str(), s.width_pt / 72 * 25.4, s.height_pt / 72 * 25.4, s.bytes / 1e6,
        seconds_since(t1));
    print_layers(v);
  }
}

void export_blender(const PreparedView& v, const fs::path& dir,
                    const std::optional<fs::path>& image, const blender::RenderOptions& render,
                    bool quiet) {
  const auto t1 = std::chrono::steady_clock::now();
  const blender::BundleSummary summary = blender::write_bundle(v.frame, export_options(v), dir);
  if (!quiet) {
    std::printf("%s: %zu object%s, %zu disks%s -> %s (%zu files, %.1f MB, %.2f s)\n",
                v.scene.file.c_str(), v.frame.layers.size(), v.frame.layers.size() == 1 ? "" : "s",
                summary.disks, polygon_counts(summary.triangles, summary.edges).c_str(),
                (dir / "manifest.json").c_str(), summary.files.size(), summary.bytes / 1e6,
                seconds_since(t1));
    print_layers(v);
  }
  if (!image) return;
  ProgressBar importing("blender: importing", !quiet);
  ProgressBar rendering("blender: rendering", !quiet);
  bool imported = false;
  blender::RenderOptions ro = render;
  ro.progress = [&](const std::string& phase, double f) {
    if (phase == "importing") return importing.update(0.0);
    if (!imported) importing.finish(), imported = true;
    rendering.update(f);
  };
  const auto t2 = std::chrono::steady_clock::now();
  const blender::RenderResult r = blender::render(dir, *image, ro);
  if (!imported) importing.finish();
  rendering.finish();
  for (const auto& w : r.warnings) std::fprintf(stderr, "fabrica: blender: %s\n", w.c_str());
  if (!quiet)
    std::printf("Blender (Cycles, %d samples): %d x %d -> %s (%.2f s)\n", ro.samples,
                v.frame.viewport.width, v.frame.viewport.height, image->c_str(), seconds_since(t2));
}

}  // namespace

int export_command(int argc, char** argv) {
  Args args;
  args.flag("--help", "-h");
  args.value("--output", "-o");
  args.value("--render");
  args.value("--samples");
  args.value("--blend");
  args.flag("--merge-silhouettes");
  declare_view_options(args);
  args.flag("--quiet", "-q");
  args.parse(argc, argv, 2);
  const FileLoc cmd("command line");
  if (args.has("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.positional().empty())
    throw Error(cmd, "fabrica export takes a format (pov, blender) and a SCENE.toml (see --help)");
  const std::string format = args.positional()[0];
  if (format != "pov" && format != "blender" && format != "svg" && format != "pdf")
    throw Error(cmd, "unknown export format \"" + format +
                         "\" (this build writes: pov, blender, svg, pdf)");
  if (args.positional().size() != 2)
    throw Error(cmd, "fabrica export " + format + " takes one SCENE.toml (see --help)");
  const bool to_blender = format == "blender";
  if (args.has("--merge-silhouettes") && format != "svg" && format != "pdf")
    throw Error(cmd, "--merge-silhouettes is an option of fabrica export svg and pdf");
  if (!to_blender && (args.has("--samples") || args.has("--blend")))
    throw Error(cmd, "--samples and --blend are options of fabrica export blender");
  const bool to_vector = format == "svg" || format == "pdf";
  const auto out = args.get("--output");
  if (!out) throw Error(cmd, to_vector ? "missing -o OUT." + format : "missing -o DIR");
  if (to_vector) {
    if (args.has("--render") || args.has("--samples") || args.has("--blend"))
      throw Error(cmd, "fabrica export " + format + " takes no --render, --samples or --blend");
    const fs::path file = *out;
    if (lower_extension(file) != "." + format)
      throw Error(FileLoc(file), "fabrica export " + format + " writes a ." + format + " file");
    const bool quiet = args.has("--quiet");
    const auto t0 = std::chrono::steady_clock::now();
    { AtomicFile probe(file); }
    const PreparedView v = prepare_view(args.positional()[1], args, kMaxSide, quiet);
    export_vector(v, file, format == "svg" ? vector::Format::svg : vector::Format::pdf,
                  args.has("--merge-silhouettes"), quiet);
    if (!quiet) std::printf("done in %.2f s\n", seconds_since(t0));
    return 0;
  }
  const fs::path dir = *out;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(FileLoc(dir), "exists and is not a folder");
  std::optional<fs::path> image;
  blender::RenderOptions render;
  if (auto r = args.get("--render")) {
    image = *r;
    if (lower_extension(*image) != ".png")
      throw Error(FileLoc(*image), "--render writes a .png file");
    if (!to_blender && !find_program("povray"))
      throw Error(FileLoc("povray"),
                  "POV-Ray is not installed or not on PATH (Debian: apt install povray)");
    if (to_blender && !find_program("blender"))
      throw Error(FileLoc("blender"),
                  "Blender is not installed or not on PATH (Debian: apt install blender)");
    if (to_blender) render.addon = blender::default_addon_dir();
  }
  if (args.has("--samples")) {
    const long samples = args.integer("--samples", 32);
    if (samples < 1 || samples > 65536)
      throw Error(cmd, "--samples must be in [1, 65536], got " + std::to_string(samples));
    render.samples = static_cast<int>(samples);
  }
  if (const auto b = args.get("--blend")) {
    if (!image) throw Error(cmd, "--blend saves the scene that --render imports: give --render");
    render.blend = *b;
    if (render.blend->extension() != ".blend")
      throw Error(FileLoc(*render.blend), "--blend writes a .blend file");
  }
  const bool quiet = args.has("--quiet");
  const auto t0 = std::chrono::steady_clock::now();
  // Claim the outputs first: an unwritable destination fails before the work.
  { AtomicFolder probe(dir); }
  if (image) AtomicFile probe(*image);
  if (render.blend) AtomicFile probe(*render.blend);

  const PreparedView v = prepare_view(args.positional()[1], args, kMaxSide, quiet);
  if (to_blender)
    export_blender(v, dir, image, render, quiet);
  else
    export_pov(v, dir, image, quiet);
  if (!quiet) std::printf("done in %.2f s\n", seconds_since(t0));
  return 0;
}

}  // namespace fabrica::cli
