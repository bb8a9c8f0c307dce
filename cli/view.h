#pragma once
// What `fabrica render` and `fabrica export` share: a scene loaded, its objects' points
// extracted, the camera framed and the per-view disk sets classified for one image size.

#include <functional>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "args.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/mesh.h"
#include "fabrica/illustrate/point_set.h"
#include "fabrica/illustrate/scene.h"

namespace fabrica::cli {

struct PreparedView {
  Scene scene;
  int width = 0, height = 0;  // pixels
  Camera camera;
  std::optional<glm::dvec3> light;  // world, toward the light; absent: the default light
  std::vector<PointSet> points;     // one per scene object (a polygon object's: its vertices)
  std::vector<Mesh> meshes;         // one per scene object: a polygon object's mesh, else empty
  // One per scene object, in the order they are drawn (composition_order()): layer n shows
  // scene object order[n]; its disks carry that object's index.
  std::vector<ViewDisks> layers;
  std::vector<std::size_t> order;
  Nesting nested;  // which scene object lies inside which (nesting()), scene indices
  std::vector<std::string> names() const;        // the objects' names, in the scene's order
  std::vector<std::string> layer_names() const;  // the same, in the layers' order
};

// Declares --width, --height and --view.
void declare_view_options(Args& args);

// Loads `scene_path`, applies --width/--height (limited to `max_side`) and --view, extracts
// every object (a progress bar unless `quiet`) and classifies its disks. `memory`, if given,
// says how many bytes the command's image of a width x height takes; one larger than
// memory_budget() is refused before anything is extracted. Without `make_disks`, the point
// objects' disks are left unmade (DiskParams::make_disks), for glrender alone. Throws Error.
PreparedView prepare_view(const std::string& scene_path, const Args& args, int max_side, bool quiet,
                          const std::function<double(int, int)>& memory = {},
                          bool make_disks = true);

// The per-object table the commands print, in drawing order: points, occluders, silhouettes,
// halftone disks (a polygon object: vertices, triangles, silhouette edges, halftone disks), and
// the objects each lies inside.
void print_layers(const PreparedView& view);

}  // namespace fabrica::cli
