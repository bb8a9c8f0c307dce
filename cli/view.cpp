#include "view.h"

#include <cstdio>

#include "fabrica/extract/scene_objects.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/limits.h"
#include "fabrica/illustrate/polygons.h"
#include "progress.h"

namespace fabrica::cli {
namespace fs = std::filesystem;

std::vector<std::string> PreparedView::names() const {
  std::vector<std::string> n;
  for (const auto& o : scene.objects) n.push_back(o.name);
  return n;
}

std::vector<std::string> PreparedView::layer_names() const {
  std::vector<std::string> n;
  for (std::size_t k : order) n.push_back(scene.objects[k].name);
  return n;
}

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
  v.width = static_cast<int>(width);
  v.height = static_cast<int>(height);
  if (memory) {
    const bool from_args = args.get("--width") || args.get("--height");
    check_memory(from_args ? cmd : FileLoc(scene.file),
                 "a " + std::to_string(v.width) + " x " + std::to_string(v.height) + " image",
                 memory(v.width, v.height));
  }
  if (auto name = args.get("--view")) {
    scene.camera.view = parse_view(*name);
    if (!scene.camera.view)
      throw Error(cmd, "--view must be anterior, posterior, left, right, superior or inferior");
    scene.camera.eye.reset();
  }

  ProgressBar bar("extracting", !quiet);
  SceneVolumes volumes;
  Bounds bounds;
  for (std::size_t n = 0; n < scene.objects.size(); ++n) {
    SceneVolumes::Geometry g = volumes.geometry(scene.objects[n]);
    v.meshes.push_back(std::move(g.mesh));
    v.points.push_back(std::move(g.points));
    Bounds b = v.points.back().bounds();
    bounds.add(b.lo);
    bounds.add(b.hi);
    bar.update(double(n + 1) / scene.objects.size());
  }
  bar.finish();

  const Viewport viewport{v.width, v.height};
  Camera& camera = v.camera;
  if (scene.camera.eye) {
    camera.eye = *scene.camera.eye;
    camera.target = scene.camera.target;
    camera.up = scene.camera.up;
    camera.projection = scene.camera.projection;
    camera.fov_deg = scene.camera.fov_deg;
    camera.height_mm = scene.camera.height_mm.value_or(glm::length(bounds.size()) * 1.05);
  } else {
    camera = frame(scene.camera.view.value_or(AnatomicalView::left), v.points, viewport.aspect(),
                   scene.camera.projection, scene.camera.fov_deg);
    if (scene.camera.height_mm) camera.height_mm = *scene.camera.height_mm;
  }
  v.light = world_light(scene.light, camera);
  v.nested = nesting(v.points);
  // Opacities from the degrees of interest, level by level; the scene keeps its own.
  const std::vector<double> opacity = interest_opacities(scene, v.nested);
  v.order = drawing_order(scene, v.nested);
  for (std::size_t n : v.order) {
    DiskParams p = disk_params(scene.objects[n], v.light, opacity[n]);
    p.make_disks = make_disks;
    v.layers.push_back(
        classify_object(v.points[n], v.meshes[n], camera, viewport, p, static_cast<int>(n)));
  }
  return v;
}

void print_layers(const PreparedView& v) {
  const std::vector<double> opacity = interest_opacities(v.scene, v.nested);
  for (std::size_t n = 0; n < v.layers.size(); ++n) {
    const std::size_t k = v.order[n];
    std::string inside;
    for (std::size_t j = 0; j < v.scene.objects.size(); ++j)
      if (k < v.nested.size() && j < v.nested[k].size() && v.nested[k][j])
        inside += (inside.empty() ? "  inside " : ", ") + v.scene.objects[j].name;
    if (v.scene.objects[k].interest) {  // the opacity drawn, from the interest
      char buf[80];
      std::snprintf(buf, sizeof buf, "  opacity %.3g from interest %.3g", opacity[k],
                    *v.scene.objects[k].interest);
      inside += buf;
    }
    const Polygons& g = v.layers[n].polygons;
    if (!g.empty()) {
      std::printf(
          "  %-24s %8zu vertices  %8zu triangles  %7zu silhouette edges (%zu visible "
          "pieces)  %8zu halftone%s\n",
          v.scene.objects[k].name.c_str(), g.positions.size(), g.triangles.size(),
          g.silhouette_edges, g.visible_edges.size(), v.layers[n].halftone.size(), inside.c_str());
      continue;
    }
    const ViewDisks& l = v.layers[n];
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
