#include <chrono>
#include <cstdio>
#include <map>
#include <memory>

#include "args.h"
#include "commands.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/ply.h"
#include "fabrica/illustrate/scene.h"
#include "progress.h"

namespace fabrica::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHelp = R"(usage: fabrica render SCENE.toml -o OUT.png|OUT.exr [options]

Renders a scene (docs/scene-format.md) with Fabrica's OpenGL renderer, offscreen: the
2005 paper's occluder, silhouette and halftone disks, hidden silhouettes removed.
PNG: 8-bit sRGB with its DPI. EXR: multi-layer for compositing (RGBA, Z, object.id,
coverage.occluder, coverage.silhouette, coverage.halftone). Images larger than 4096
pixels a side are drawn in tiles, up to 65536 (an A3 page at 600 dpi is 7016 x 9921).

options:
  --width W, --height H   image size in pixels (default: the scene's [output])
  --dpi D                 print resolution stored in the image (default: the scene's, 300)
  --view NAME             anterior, posterior, left, right, superior or inferior
  --quiet, -q             print nothing but errors
)";

// The points of one scene object: a PLY point set, or surface points of a volume selection.
PointSet object_points(const ObjectSpec& o,
                       std::map<fs::path, std::shared_ptr<LabelVolume>>& volumes) {
  std::string ext = o.source.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".ply") {
    PointSet p = read_ply(o.source);
    if (p.normals.empty()) throw Error(FileLoc(o.source), "point set has no normals");
    return p;
  }
  if (o.threshold) {
    IntensityVolume v = read_intensity_volume(o.source);
    return surface_points(threshold_mask(v, o.threshold->first, o.threshold->second), v.grid);
  }
  if (o.labels.empty())
    throw Error(FileLoc(o.source),
                "object \"" + o.name + "\" needs labels or a threshold to select a structure");
  auto& v = volumes[o.source];
  if (!v) v = std::make_shared<LabelVolume>(read_label_volume(o.source));
  Selection sel;
  sel.labels = o.labels;
  LabelSets sets;
  resolve(sel, *v, label_counts(v->labels), sets);
  return std::move(surface_points(v->labels, v->grid, sets)[0]);
}

DiskParams disk_params(const ObjectSpec& o) {
  DiskParams p;
  p.silhouette_threshold = o.silhouette.threshold;
  p.scale_all = o.scale;
  p.scale_silhouette = o.silhouette.scale;
  p.silhouette_width = o.silhouette.width;
  p.silhouette_colour = o.silhouette.color;
  p.object_colour = o.color;
  p.object_colour.a *= static_cast<float>(o.opacity);
  p.halftone = o.shading == "halftone";
  p.halftone_intensity = o.halftone.intensity;
  p.halftone_area = o.halftone.area;
  p.halftone_exponent = o.halftone.exponent;
  return p;
}

}  // namespace

int render_command(int argc, char** argv) {
  Args args;
  args.flag("--help", "-h");
  args.value("--output", "-o");
  args.value("--width");
  args.value("--height");
  args.value("--view");
  args.value("--dpi");
  args.flag("--quiet", "-q");
  args.parse(argc, argv, 2);
  if (args.has("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const FileLoc cmd("command line");
  if (args.positional().size() != 1)
    throw Error(cmd, "fabrica render takes one SCENE.toml (see --help)");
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

  Scene scene = load_scene(args.positional()[0]);
  const int width = static_cast<int>(args.integer("--width", scene.output.width));
  const int height = static_cast<int>(args.integer("--height", scene.output.height));
  if (width < 1 || height < 1 || width > gl::kMaxImageSide || height > gl::kMaxImageSide)
    throw Error(cmd, "--width and --height must be in 1 .. " + std::to_string(gl::kMaxImageSide));
  double dpi = scene.output.dpi;
  if (auto d = args.get("--dpi")) {
    char* end = nullptr;
    dpi = std::strtod(d->c_str(), &end);
    if (end == d->c_str() || *end || !(dpi > 0) || dpi > 1e6)
      throw Error(cmd, "--dpi must be a positive number, not \"" + *d + "\"");
  }
  if (auto v = args.get("--view")) {
    scene.camera.view = parse_view(*v);
    if (!scene.camera.view)
      throw Error(cmd, "--view must be anterior, posterior, left, right, superior or inferior");
    scene.camera.eye.reset();
  }
  // Claim the output first: an unwritable destination fails before the work.
  { AtomicFile probe(out_path); }

  ProgressBar bar("extracting", !quiet);
  std::map<fs::path, std::shared_ptr<LabelVolume>> volumes;
  std::vector<PointSet> points;
  Bounds bounds;
  for (std::size_t n = 0; n < scene.objects.size(); ++n) {
    points.push_back(object_points(scene.objects[n], volumes));
    if (points.back().empty())
      throw Error(FileLoc(scene.objects[n].source),
                  "object \"" + scene.objects[n].name + "\" has no points");
    Bounds b = points.back().bounds();
    bounds.add(b.lo);
    bounds.add(b.hi);
    bar.update(double(n + 1) / scene.objects.size());
  }
  bar.finish();

  const Viewport viewport{width, height};
  Camera camera;
  if (scene.camera.eye) {
    camera.eye = *scene.camera.eye;
    camera.target = scene.camera.target;
    camera.up = scene.camera.up;
    camera.projection = scene.camera.projection;
    camera.fov_deg = scene.camera.fov_deg;
    camera.height_mm = scene.camera.height_mm.value_or(glm::length(bounds.size()) * 1.05);
  } else {
    camera = frame(scene.camera.view.value_or(AnatomicalView::left), bounds, viewport.aspect(),
                   scene.camera.projection, scene.camera.fov_deg);
    if (scene.camera.height_mm) camera.height_mm = *scene.camera.height_mm;
  }
  std::optional<glm::dvec3> light;
  if (scene.light.direction) {
    const glm::dvec3 d = *scene.light.direction;
    light = glm::normalize(d.x * camera.right() + d.y * camera.image_up() - d.z * camera.forward());
  }
  std::vector<ViewDisks> layers;
  for (std::size_t n = 0; n < scene.objects.size(); ++n) {
    DiskParams p = disk_params(scene.objects[n]);
    p.light = light;
    layers.push_back(classify(points[n], camera, viewport, p, static_cast<int>(n)));
  }
  ProgressBar drawing("rendering", !quiet);
  gl::Image image = gl::render_image(
      layers, camera, scene.output.background, width, height, [&](double f) { drawing.update(f); },
      gl::kTileSize, exr);
  drawing.finish();
  if (exr) {
    std::vector<std::string> names;
    for (const auto& o : scene.objects) names.push_back(o.name);
    gl::write_exr(image, out_path, names, dpi);
  } else {
    gl::write_png(image, out_path, dpi);
  }
  if (!quiet) {
    std::printf("%s: %zu object%s, %d x %d -> %s (%s, %.2f s)\n", scene.file.c_str(),
                scene.objects.size(), scene.objects.size() == 1 ? "" : "s", width, height,
                out_path.c_str(), image.renderer.c_str(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    for (std::size_t n = 0; n < layers.size(); ++n)
      std::printf(
          "  %-24s %8zu points  %8zu occluders  %7zu silhouettes (%zu visible)  %8zu halftone\n",
          scene.objects[n].name.c_str(), points[n].size(), layers[n].occluders.size(),
          layers[n].silhouettes.size(), layers[n].visible_silhouettes(), layers[n].halftone.size());
  }
  return 0;
}

}  // namespace fabrica::cli
