#pragma once
// `fabrica view`: the illustration in a window (GLFW), with orbit, pan and zoom, the named
// views, and every parameter of the papers live in a Dear ImGui panel. Each change re-classifies
// the disks for the new view and redraws.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/frame.h"
#include "fabrica/illustrate/mesh.h"
#include "fabrica/illustrate/point_set.h"
#include "fabrica/illustrate/scene.h"

namespace fabrica::gl {

struct WindowOptions {
  int width = 1280, height = 800;  // the window, in pixels
  // With a path: `frames` frames after the last that drew the disks or moved the view (so that,
  // after input, the picture has settled), the window's picture (panel included) is written to
  // it as a PNG and the window closes. For tests and documentation.
  std::filesystem::path screenshot;
  int frames = 3;
  // While the view moves (a drag, a widget held down, the wheel and 0.3 s after it), a scene
  // whose last full frame took longer than this many milliseconds is drawn from fewer points
  // (thinned(), at the share of them that fits the time); the full picture once the button is
  // released or the wheel still. 0: never thinned.
  double preview_ms = 100;
};

// Shows `scene` (its objects' points in `points`, one per object, and a polygon-style object's
// mesh in `meshes`, empty for the others; the first view `camera`, or,
// when the scene names a view rather than an eye, that view framed beside the panel)
// until the window is closed. The panel edits `scene` in place: "Save scene" writes it back to
// scene.file (atomically, camera included), "Snapshot" renders the view offscreen at any size to
// a PNG. Throws Error when no window can be opened (no display) or OpenGL 4.5 core is missing.
// Throws the Error run_window() would when there is no display, before any slow work.
void check_display();

// What a window did, for the screenshot line and tests: the frames it showed, and how many of
// them classified and drew the disks (the others, where nothing changed, show the picture
// kept from the last; an idle window waits for input instead of drawing).
struct WindowStats {
  int frames = 0;
  int disk_draws = 0;
  int preview_draws = 0;  // of the disk draws, those from thinned points
  // Their classification and drawing, in milliseconds, summed: full draws and previews.
  double full_ms = 0, preview_ms = 0;
  // The point objects' points, and the fewest of them a preview drew.
  std::size_t points = 0, fewest_points = SIZE_MAX;
  bool last_preview = false;  // the last disk draw was a preview
};

WindowStats run_window(Scene& scene, const std::vector<PointSet>& points,
                       const std::vector<Mesh>& meshes, const Resolved& resolved,
                       const Camera& camera, const WindowOptions& options = {});

}  // namespace fabrica::gl
