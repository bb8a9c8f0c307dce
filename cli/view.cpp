#include "view.h"

#include <cstdio>

#include "fabrica/extract/scene_objects.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/limits.h"
#include "fabrica/illustrate/polygons.h"
#include "progress.h"

namespace fabrica::cli {
namespace fs = std::filesystem;

void declare_view_options(Args& args) {
  args.value("--width");
  args.value("--height");
  args.value("--view");
}

PreparedView prepare_view(const std::string& scene_path, const Args& args, int max_side, bool quiet,
                          const std::function<double(int, int)>& memory, bool make_disks) {
  const FileLoc cmd("command line");
  PreparedView v;
  v.scene = load_scene(scene_path);
  Scene& scene = v.scene;
  const long width = args.integer("--width", scene.output.width);
  const long height = args.integer("--height", scene.output.height);
  if (width < 1 || height < 1 || width > max_side || height > max_side)
    throw Error(cmd, "--width and --height must be in 1 .. " + std::to_string(max_side));
  if (memory) {
    const bool from_args = args.get("--width") || args.get("--height");
    check_memory(from_args ? cmd : FileLoc(scene.file),
                 "a " + std::to_string(width) + " x " + std::to_string(height) + " image",
                 memory(static_cast<int>(width), static_cast<int>(height)));
  }
  if (auto name = args.get("--view")) {
    scene.camera.view = parse_view(*name);
    if (!scene.camera.view)
      throw Error(cmd, "--view must be anterior, posterior, left, right, superior or inferior");
    scene.camera.eye.reset();
  }

  ProgressBar bar("extracting", !quiet);
  SceneGeometry g = scene_geometry(scene, [&](double f) { bar.update(f); });
  bar.finish();
  v.points = std::move(g.points);
  v.meshes = std::move(g.meshes);

  const Viewport viewport{static_cast<int>(width), static_cast<int>(height)};
  v.resolved = resolve(scene, v.points, std::move(g.label_colours));
  FrameOptions options;
  options.make_disks = make_disks;
  v.frame = classify_scene(scene, v.resolved, v.points, v.meshes,
                           scene_camera(scene, v.points, viewport.aspect()), viewport, options);
  return v;
}

void print_layers(const PreparedView& v) {
  const std::vector<double>& opacity = v.resolved.opacity;
  const Nesting& nested = v.resolved.nested;
  const std::vector<ViewDisks>& layers = v.frame.layers;
  for (std::size_t n = 0; n < layers.size(); ++n) {
    const std::size_t k = v.frame.order[n];
    std::string inside;
    for (std::size_t j = 0; j < v.scene.objects.size(); ++j)
      if (k < nested.size() && j < nested[k].size() && nested[k][j])
        inside += (inside.empty() ? "  inside " : ", ") + v.scene.objects[j].name;
    if (v.scene.objects[k].interest) {  // the opacity drawn, from the interest
      char buf[80];
      std::snprintf(buf, sizeof buf, "  opacity %.3g from interest %.3g", opacity[k],
                    *v.scene.objects[k].interest);
      inside += buf;
    }
    const Polygons& g = layers[n].polygons;
    if (!g.empty()) {
      std::printf(
          "  %-24s %8zu vertices  %8zu triangles  %7zu silhouette edges (%zu visible "
          "pieces)  %8zu halftone%s\n",
          v.scene.objects[k].name.c_str(), g.positions.size(), g.triangles.size(),
          g.silhouette_edges, g.visible_edges.size(), layers[n].halftone.size(), inside.c_str());
      continue;
    }
    const ViewDisks& l = layers[n];
    if (l.culled) inside = "  " + std::to_string(l.culled) + " culled" + inside;
    // Unmade disks have no visibility flags: glrender's depth test finds what shows.
    const std::string visible =
        l.unmade.empty() ? " (" + std::to_string(l.visible_silhouettes()) + " visible)" : "";
    std::printf("  %-24s %8zu points  %8zu occluders  %7zu silhouettes%s  %8zu halftone%s\n",
                v.scene.objects[k].name.c_str(), v.points[k].size(), l.occluder_count(),
                l.silhouette_count(), visible.c_str(), l.halftone_count(), inside.c_str());
  }
}

}  // namespace fabrica::cli
