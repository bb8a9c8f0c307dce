#pragma once
// Blender bundles of the per-view disk sets (docs/export-blender.md): a JSON manifest (objects,
// roles, passes, camera, light, drawing order, colours) and NumPy .npy arrays per object and
// pass, which Fabrica's Blender add-on (exporters/blender/) imports as point objects whose disks
// Geometry Nodes instance; and a driver for Debian's `blender -b` that renders them.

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

namespace fabrica::blender {

// The manifest's "format" and "version": the add-on refuses a bundle of another version.
inline constexpr const char* kFormat = "fabrica-blender-bundle";
inline constexpr int kVersion = 2;  // 2: polygon objects

struct BundleSummary {
  std::size_t disks = 0;           // disks written, all passes
  std::size_t triangles = 0;       // polygon objects' faces written
  std::size_t edges = 0;           // polygon objects' visible silhouette pieces written
  std::size_t bytes = 0;           // of every file written
  std::vector<std::string> files;  // names inside the folder, manifest.json first
};

// Writes `dir`/manifest.json and, per layer and non-empty pass, NN-name-PASS-{centre,normal,
// radius,colour}.npy (float32: N x 3, N x 3, N, N x 4 sRGB-encoded RGBA) and, for silhouettes,
// -pen.npy (N: the pen's half width in mm at each disk, half of ViewDisks::silhouette_width
// pixels for this width and height). The disks are those POV-Ray gets (all silhouettes of an
// opaque layer; only the visible ones of a translucent layer). A polygon layer also has
// "faces" (NN-name-faces-{position,colour,triangles}.npy: V x 3 and V x 4 float32, sRGB
// colours per vertex as glrender shades them, T x 3 int32 vertex indices) and "edges" (its
// visible silhouette pieces, NN-name-edges-{a,b,pen}.npy: the ends, E x 3, and the line's width
// in mm at each, E: silhouette_width pixels, what glrender's line shows beyond the outline).
// Written through an AtomicFolder, manifest.json last. Throws Error.
BundleSummary write_bundle(const Frame& frame, const exporters::ExportOptions& options,
                           const std::filesystem::path& dir);

struct RenderOptions {
  std::string blender = "blender";             // a name looked up on $PATH, or a path
  std::filesystem::path addon;                 // the folder that holds the fabrica_blender package
  int samples = 32;                            // Cycles samples per pixel
  std::optional<std::filesystem::path> blend;  // also save the imported scene as a .blend
  // Called with the fraction done as Blender reports it (imported, then rendered tiles).
  std::function<void(const std::string& phase, double fraction)> progress;
};

struct RenderResult {
  std::string output;                 // everything Blender printed
  std::vector<std::string> warnings;  // the add-on's and Blender's warning and error lines
};

// Imports `dir` (a bundle) into an empty Blender scene with the add-on and renders it with
// Cycles on the CPU, writing `image` (PNG) atomically. Runs `blender -b --factory-startup` from
// an argument vector; the bundle is read as data. Throws Error saying that Blender is missing,
// or quoting what the add-on or Blender said when it fails.
RenderResult render(const std::filesystem::path& dir, const std::filesystem::path& image,
                    const RenderOptions& options);

// The add-on's folder (holding fabrica_blender/): $FABRICA_BLENDER_ADDON if set, else the one
// the build placed beside the running program, else the source tree's. Throws Error if none.
std::filesystem::path default_addon_dir();

}  // namespace fabrica::blender
