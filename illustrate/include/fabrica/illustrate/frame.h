#pragma once
// One road from a parsed scene to what a backend draws: the scene resolved against its objects'
// geometry (which lies inside which, the opacities its degrees of interest give, the drawing
// order: all view-independent), the camera it asks for, and one view's layers (a Frame).
// `fabrica render` and `export`, the window and the benches all take it; none rebuilds it. The
// scene is read, never changed.

#include <cstddef>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/mesh.h"
#include "fabrica/illustrate/point_set.h"
#include "fabrica/illustrate/scene.h"

namespace fabrica {

// Per scene object, the colour its source's label table gives its first label (in [0, 1];
// extract/'s SceneVolumes::Geometry::label_colour), where the object takes its colour from
// the labels; empty, or nullopt for an object: none.
using LabelColours = std::vector<std::optional<glm::vec3>>;

// What the scene says about drawing its objects once their geometry is known, for any view:
// `nested` as nesting() of the objects' points, each object's `opacity` as drawn
// (interest_opacities()), the `order` they are drawn in (drawing_order(), scene indices), and
// the label colours they take.
struct Resolved {
  Nesting nested;
  std::vector<double> opacity;
  std::vector<std::size_t> order;
  LabelColours label_colours;
};
Resolved resolve(const Scene& scene, const std::vector<PointSet>& points,
                 LabelColours label_colours = {});
// The same with the nesting already known: after the scene's interest, opacity or order changed
// and its geometry did not (the window's panel).
Resolved resolve(const Scene& scene, Nesting nested, LabelColours label_colours = {});

// The object as it is drawn: with ObjectSpec::color_from_labels and a `label_colour`, that
// colour with the object's own alpha; else the object as it is.
ObjectSpec drawn_object(const ObjectSpec& object, const std::optional<glm::vec3>& label_colour);

// The camera the scene asks for on an image of width / height = `aspect`: its explicit eye,
// target and up (orthographic height the scene's, else 1.05 times the diagonal of the points'
// bounds), or its named view (left where it names none) framed on the points (frame()), with the
// scene's orthographic height where it gives one.
Camera scene_camera(const Scene& scene, const std::vector<PointSet>& points, double aspect);

// Whom a frame's layers are classified for.
struct FrameOptions {
  // The point objects' disks made (the exporters need them); false: left as the points' sets
  // (DiskParams::make_disks), which only glrender draws.
  bool make_disks = true;
  // What only the exporters use: polygon objects' object-space edges and the point objects'
  // silhouette visibility flags (DiskParams). The window, which redoes a view at every move,
  // leaves them out.
  bool exporter_flags = true;
  // Per scene object, whether it is drawn (the window's check boxes); empty: all.
  std::vector<char> shown;
};

// One view of a scene, what glrender and every exporter take: the camera and image size, the
// background (sRGB-encoded RGBA, as scenes give colours), the light (world, toward it; absent:
// the default light), the objects' names and roles ("", focus, context, container) in the
// scene's order, and the layers in drawing order. Layer n shows scene object order[n]
// (Resolved::order, less the objects not shown) and its disks carry that object's index.
struct Frame {
  Camera camera;
  Viewport viewport;
  glm::vec4 background{1, 1, 1, 1};
  std::optional<glm::dvec3> light;
  std::vector<std::string> names, roles;
  std::vector<std::size_t> order;
  std::vector<ViewDisks> layers;
  // names[order[n]] for each layer n ("" where it has none).
  std::vector<std::string> layer_names() const;
  // roles[order[n]] for layer n, "" where it has none.
  const std::string& layer_role(std::size_t n) const;
};

// A frame of layers made without a scene (tests, benches, tools): layer n is object n, named
// names[n] where given, no role, a white background and the default light.
Frame make_frame(std::vector<ViewDisks> layers, const Camera& camera, const Viewport& viewport,
                 std::vector<std::string> names = {});

// The scene's objects (`points` and `meshes`, one of each per object; a polygon object's mesh,
// else an empty one) classified for `camera` on `viewport`: the disk_params() of each
// drawn_object() with the scene's light and its resolved opacity, then classify_object().
// Throws Error when the geometry is not one per object.
Frame classify_scene(const Scene& scene, const Resolved& resolved,
                     const std::vector<PointSet>& points, const std::vector<Mesh>& meshes,
                     const Camera& camera, const Viewport& viewport,
                     const FrameOptions& options = {});

}  // namespace fabrica
