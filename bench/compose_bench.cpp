// Multi-object frame time (issue 5): a scene's objects drawn together by the offscreen renderer,
// against the sum of each drawn alone, same size and camera; medians of --frames frames. Objects
// with labels or a threshold on a volume (the scenes in scenes/ are); polygon-style objects (the
// container role's default) as their isosurfaces, as `fabrica render` draws them.
//
// usage: bench_compose SCENE.toml [--frames F] [--width W] [--height H]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fabrica/extract/scene_objects.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/frame.h"
#include "fabrica/illustrate/polygons.h"
#include "fabrica/illustrate/scene.h"

using namespace fabrica;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_compose SCENE.toml [--frames F] [--width W] [--height H]\n");
    return 2;
  }
  int frames = 7, w = 1920, h = 1080;
  for (int k = 2; k + 1 < argc; k += 2) {
    const std::string a = argv[k];
    const int v = std::atoi(argv[k + 1]);
    if (a == "--frames")
      frames = std::max(1, v);
    else if (a == "--width")
      w = v;
    else if (a == "--height")
      h = v;
  }
  Scene scene = load_scene(argv[1]);
  SceneGeometry g = scene_geometry(scene);
  const std::vector<PointSet>& points = g.points;
  const std::vector<Mesh>& meshes = g.meshes;
  const Camera camera = scene_camera(scene, points, double(w) / h);
  const Frame f = classify_scene(scene, resolve(scene, points, std::move(g.label_colours)), points,
                                 meshes, camera, {w, h});
  const std::vector<ViewDisks>& layers = f.layers;
  const std::vector<std::size_t>& order = f.order;
  gl::OffscreenRenderer renderer(w, h);
  auto time = [&](const std::vector<ViewDisks>& l) {
    renderer.render(l, camera, scene.output.background);  // warm-up
    std::vector<double> t;
    for (int f = 0; f < frames; ++f) {
      const auto t0 = Clock::now();
      renderer.render(l, camera, scene.output.background);
      t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    return median(t);
  };
  const double together = time(layers);
  double alone = 0;
  std::printf("renderer: %s, %d x %d, %d frames\n", renderer.renderer().c_str(), w, h, frames);
  for (std::size_t k = 0; k < layers.size(); ++k) {
    const ViewDisks& l = layers[k];
    const double ms = time({l});
    alone += ms;
    ObjectSpec o = scene.objects[order[k]];
    resolve_style(o);  // the style it is drawn in
    char what[64];
    if (l.polygons.empty())
      std::snprintf(what, sizeof what, "%zu disks",
                    l.occluders.size() + l.silhouettes.size() + l.halftone.size());
    else
      std::snprintf(what, sizeof what, "%zu triangles", l.polygons.triangles.size());
    std::printf("  %-16s %-9s %-9s %16s %8.1f ms alone\n", o.name.c_str(),
                to_string(o.style).c_str(), to_string(o.shading).c_str(), what, ms);
  }
  std::printf("together %.1f ms, sum alone %.1f ms, ratio %.2f\n", together, alone,
              together / alone);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_compose: %s\n", e.what());
  return 1;
}
