#include "fabrica/illustrate/frame.h"

#include <glm/geometric.hpp>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/polygons.h"

namespace fabrica {

Resolved resolve(const Scene& scene, const std::vector<PointSet>& points,
                 LabelColours label_colours) {
  return resolve(scene, nesting(points), std::move(label_colours));
}

Resolved resolve(const Scene& scene, Nesting nested, LabelColours label_colours) {
  Resolved r;
  r.nested = std::move(nested);
  r.opacity = interest_opacities(scene, r.nested);
  r.order = drawing_order(scene, r.nested);
  r.label_colours = std::move(label_colours);
  return r;
}

ObjectSpec drawn_object(const ObjectSpec& object, const std::optional<glm::vec3>& label_colour) {
  ObjectSpec o = object;
  if (o.color_from_labels && label_colour) o.color = glm::vec4(*label_colour, o.color.a);
  return o;
}

Camera scene_camera(const Scene& scene, const std::vector<PointSet>& points, double aspect) {
  const CameraSpec& spec = scene.camera;
  Camera camera;
  if (spec.eye) {
    Bounds bounds;
    for (const PointSet& p : points) {
      if (p.empty()) continue;
      const Bounds b = p.bounds();
      bounds.add(b.lo);
      bounds.add(b.hi);
    }
    camera.eye = *spec.eye;
    camera.target = spec.target;
    camera.up = spec.up;
    camera.projection = spec.projection;
    camera.fov_deg = spec.fov_deg;
    camera.height_mm = spec.height_mm.value_or(glm::length(bounds.size()) * 1.05);
    return camera;
  }
  camera = frame(spec.view.value_or(AnatomicalView::left), points, aspect, spec.projection,
                 spec.fov_deg);
  if (spec.height_mm) camera.height_mm = *spec.height_mm;
  return camera;
}

std::vector<std::string> Frame::layer_names() const {
  std::vector<std::string> out;
  for (std::size_t k : order) out.push_back(k < names.size() ? names[k] : std::string());
  return out;
}

const std::string& Frame::layer_role(std::size_t n) const {
  static const std::string none;
  return n < order.size() && order[n] < roles.size() ? roles[order[n]] : none;
}

Frame make_frame(std::vector<ViewDisks> layers, const Camera& camera, const Viewport& viewport,
                 std::vector<std::string> names) {
  Frame f;
  f.camera = camera;
  f.viewport = viewport;
  f.names = std::move(names);
  for (std::size_t n = 0; n < layers.size(); ++n) f.order.push_back(n);
  f.layers = std::move(layers);
  return f;
}

Frame classify_scene(const Scene& scene, const Resolved& resolved,
                     const std::vector<PointSet>& points, const std::vector<Mesh>& meshes,
                     const Camera& camera, const Viewport& viewport, const FrameOptions& options) {
  const std::size_t n = scene.objects.size();
  if (points.size() != n || meshes.size() != n)
    throw Error(FileLoc(scene.file), "one point set and one mesh per object are needed");
  if (resolved.opacity.size() != n)
    throw Error(FileLoc(scene.file), "the scene was resolved with another number of objects");
  Frame f;
  f.camera = camera;
  f.viewport = viewport;
  f.background = scene.output.background;
  f.light = world_light(scene.light, camera);
  for (const ObjectSpec& o : scene.objects) {
    f.names.push_back(o.name);
    f.roles.push_back(to_string(o.role));
  }
  for (std::size_t k : resolved.order) {
    if (k < options.shown.size() && !options.shown[k]) continue;
    const std::optional<glm::vec3> none;
    const std::optional<glm::vec3>& label =
        k < resolved.label_colours.size() ? resolved.label_colours[k] : none;
    DiskParams p = disk_params(drawn_object(scene.objects[k], label), f.light, resolved.opacity[k]);
    p.make_disks = options.make_disks;
    if (!options.exporter_flags) {
      p.object_space_edges = false;
      p.silhouette_visibility = false;
    }
    f.order.push_back(k);
    f.layers.push_back(
        classify_object(points[k], meshes[k], camera, viewport, p, static_cast<int>(k)));
  }
  return f;
}

}  // namespace fabrica
