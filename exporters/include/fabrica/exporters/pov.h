#pragma once
// POV-Ray 3.7 scenes of the per-view disk sets (docs/export-pov.md): the camera and light of
// glrender's view, each disk a POV-Ray disc with one declared flat texture per pass and
// colour, the disks in include files, and a driver for Debian's `povray` that renders them.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fabrica/exporters/options.h"
#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/frame.h"

namespace fabrica::pov {

struct ExportSummary {
  std::size_t disks = 0;           // discs written (each silhouette disc with its pen torus)
  std::size_t triangles = 0;       // polygon objects' faces written
  std::size_t edges = 0;           // polygon objects' visible silhouette pieces written
  std::size_t sheet_quads = 0;     // translucent point objects' nearest-surface quads written
  std::size_t bytes = 0;           // of every file written
  std::vector<std::string> files;  // names inside the folder, scene.pov first
};

// Writes `dir`/scene.pov, scene.ini and one NN-name.inc per layer (AtomicFolder: written aside,
// then moved in, scene.pov last; other files in `dir` are left alone). Occluder and halftone
// disks are plain discs. Silhouette disks are each a disc and a torus round its rim whose tube
// is the silhouette pen (half of ViewDisks::silhouette_width pixels at the disk's depth, for
// this width and height), so the line keeps glrender's width: all of them for an opaque layer
// (POV-Ray hides them as glrender's depth test does), only those classify() marked visible for
// a translucent one. A polygon layer's faces are one mesh2 with a colour per vertex, its
// visible silhouette edges (Polygons::visible_edges) cylinders of radius silhouette_width
// pixels at their depth, the width glrender's line shows beyond the outline. Names never
// reach POV-Ray code: identifiers are Fabrica's own, file names
// and comments keep letters, digits and a few safe marks. Throws Error.
ExportSummary write_scene(const Frame& frame, const exporters::ExportOptions& options,
                          const std::filesystem::path& dir);

struct RenderOptions {
  std::string povray = "povray";  // a name looked up on $PATH, or a path
  // Called with "parsing" (fraction 0) and "rendering" (fraction done) as POV-Ray goes.
  std::function<void(const std::string& phase, double fraction)> progress;
};

struct RenderResult {
  std::string output;                 // everything POV-Ray printed
  std::vector<std::string> warnings;  // its warning lines, about the scene
};

// Renders `dir`/scene.pov as scene.ini sets it up (anti-aliased, alpha) with the real POV-Ray,
// and writes the picture to `image` (PNG) atomically. Throws Error naming the scene file's
// line when POV-Ray rejects it, or saying that povray is missing.
RenderResult render(const std::filesystem::path& dir, const std::filesystem::path& image,
                    const RenderOptions& options = {});

// Text safe to put in a POV-Ray comment: letters, digits, space and _ . , + - ( ) kept, all else
// '_', at most 80 characters. Exposed for the tests.
std::string comment_text(const std::string& text);

}  // namespace fabrica::pov
