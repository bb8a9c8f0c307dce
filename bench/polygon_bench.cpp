// Polygon-style frame time (issue 4): the isosurfaces of every label of a label volume (ITK's
// marching cubes, smoothed as a scene's `smooth` does), one polygon object each, drawn by
// Fabrica's offscreen renderer at 1920 x 1080 as the 2006 paper draws them (front faces shaded
// through a cool-to-warm scale, the two-pass z-buffer silhouettes, halftone disks at the
// midpoints), seen from the left. Writes all the meshes as one PLY so that
// bench/vtk_polygons.py can draw the very same triangles with vtkPolyDataMapper.
//
// usage: bench_polygons LABELS.nii.gz OUT.ply [--frames F] [--smooth S] [--no-halftone]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "fabrica/extract/mesh.h"
#include "fabrica/extract/volume.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/polygons.h"

using namespace fabrica;
using Clock = std::chrono::steady_clock;

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
}  // namespace

int main(int argc, char** argv) try {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: bench_polygons LABELS.nii.gz OUT.ply [--frames F] [--smooth S] "
                 "[--no-halftone]\n");
    return 2;
  }
  int frames = 5, smooth = 10;
  bool halftone = true;
  for (int a = 3; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--frames" && a + 1 < argc)
      frames = std::max(1, std::atoi(argv[++a]));
    else if (arg == "--smooth" && a + 1 < argc)
      smooth = std::atoi(argv[++a]);
    else if (arg == "--no-halftone")
      halftone = false;
    else {
      std::fprintf(stderr, "bench_polygons: unknown argument %s\n", arg.c_str());
      return 2;
    }
  }
  const LabelVolume v = read_label_volume(argv[1]);
  std::map<std::int32_t, std::vector<std::size_t>> voxels;
  for (std::size_t k = 0; k < v.labels.size(); ++k)
    if (v.labels[k] != 0) voxels[v.labels[k]].push_back(k);
  std::vector<Mesh> meshes;
  std::vector<std::uint8_t> mask(v.labels.size(), 0);
  auto t0 = Clock::now();
  Bounds bounds;
  Mesh all;
  for (const auto& [label, list] : voxels) {
    for (auto k : list) mask[k] = 1;
    meshes.push_back(smooth_mesh(isosurface(mask, v.grid), smooth));
    for (auto k : list) mask[k] = 0;
    const Bounds b = meshes.back().bounds();
    bounds.add(b.lo);
    bounds.add(b.hi);
    const auto base = static_cast<std::uint32_t>(all.vertices.size());
    all.vertices.insert(all.vertices.end(), meshes.back().vertices.begin(),
                        meshes.back().vertices.end());
    for (auto t : meshes.back().triangles)
      all.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  const double extract_ms = ms_since(t0);
  write_mesh(all, argv[2]);
  const int w = 1920, h = 1080;
  const Camera c = frame(AnatomicalView::left, bounds, double(w) / h);
  std::vector<ViewDisks> layers;
  std::vector<double> cls;
  for (int f = 0; f < std::max(3, frames); ++f) {
    layers.clear();
    t0 = Clock::now();
    for (std::size_t n = 0; n < meshes.size(); ++n) {
      DiskParams p;
      p.shading = Shading::cool_warm;
      p.halftone = halftone;
      p.object_colour = {0.5f + 0.4f * float(n % 3) / 2, 0.6f, 0.8f - 0.3f * float(n % 5) / 4, 1};
      layers.push_back(classify(meshes[n], c, {w, h}, p, static_cast<int>(n)));
    }
    cls.push_back(ms_since(t0));
  }
  gl::OffscreenRenderer renderer(w, h);
  renderer.render(layers, c, {1, 1, 1, 1});  // warm-up: shaders, buffers
  std::vector<double> frame_ms;
  for (int f = 0; f < frames; ++f) {
    t0 = Clock::now();
    const gl::Image im = renderer.render(layers, c, {1, 1, 1, 1});
    frame_ms.push_back(ms_since(t0));
    if (f == 0) {
      std::size_t drawn = 0;
      for (std::size_t k = 0; k < im.rgba.size(); k += 4) drawn += im.rgba[k] != 255;
      if (drawn < im.rgba.size() / 400) {
        std::fprintf(stderr, "bench_polygons: the image is nearly empty\n");
        return 1;
      }
    }
  }
  std::size_t halftone_disks = 0, pieces = 0;
  for (const auto& l : layers)
    halftone_disks += l.halftone.size(), pieces += l.polygons.visible_edges.size();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf(
      "renderer %s | objects %zu | triangles %zu | halftone %zu | silhouette pieces %zu | "
      "extract %.0f ms | classify %.1f ms | frame %.1f ms (%.2f fps) | peak RSS %.0f MB | "
      "eye %.4f %.4f %.4f | target %.4f %.4f %.4f | up %.4f %.4f %.4f | fov %.3f\n",
      renderer.renderer().c_str(), meshes.size(), all.triangles.size(), halftone_disks, pieces,
      extract_ms, median(cls), median(frame_ms), 1000.0 / median(frame_ms), ru.ru_maxrss / 1024.0,
      c.eye.x, c.eye.y, c.eye.z, c.target.x, c.target.y, c.target.z, c.up.x, c.up.y, c.up.z,
      c.fov_deg);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_polygons: %s\n", e.what());
  return 1;
}
