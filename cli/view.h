#pragma once
// What `fabrica render`, `export` and `view` share: a scene loaded, its objects' points
// extracted, and its Frame (frame.h) for one image size.

#include <functional>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "args.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/frame.h"
#include "fabrica/illustrate/mesh.h"
#include "fabrica/illustrate/point_set.h"
#include "fabrica/illustrate/scene.h"

namespace fabrica::cli {

struct PreparedView {
  Scene scene;
  std::vector<PointSet> points;  // one per scene object (a polygon object's: its vertices)
  std::vector<Mesh> meshes;      // one per scene object: a polygon object's mesh, else empty
  Resolved resolved;             // nesting, opacities and order (resolve())
  Frame frame;                   // the view: camera, image size, light and layers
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
