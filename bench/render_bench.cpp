// Per-view classification and frame time of Fabrica's offscreen renderer, on points spread
// evenly over a torus (major radius 100 mm, minor 40 mm, axis y) with their exact normals, at
// 1920 x 1080, orthographic, looking along +y tilted up by --tilt degrees (0: face on), drawn with
// the paper's disk sets (made, and left unmade for glrender to make: DiskParams::make_disks)
// and with hidden back faces culled (DiskParams::cull_back_faces). Writes
// each point set as PLY so that bench/vtk_splats.py can draw the very same points with
// vtkPointGaussianMapper.
//
// usage: bench_render OUT_DIR [--frames F] [--tilt DEG] [--unmade-only] [--passes]
//                    [--points N]...
//        (default 10 frames, 30 degrees, 100000 1000000 4000000 points)
// --unmade-only: only the classification into sets and the frames of the unmade disks, which
// is what `fabrica render` and the window draw (for their peak memory).
// --passes: also where a frame's time goes: the frames of no disks, of the occluders alone, of
// the occluders and silhouettes, and of all three sets (made disks), each pass's the difference.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/ply.h"

using namespace fabrica;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kR = 100, kTube = 40, kPi = 3.14159265358979323846;

// Area-uniform points on the torus: u uniform, v by rejection on the area element (R + r cos v).
PointSet torus_points(std::size_t n) {
  PointSet p;
  p.positions.reserve(n);
  p.normals.reserve(n);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto uniform = [&] {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return double(state >> 11) * (1.0 / 9007199254740992.0);
  };
  while (p.positions.size() < n) {
    const double u = 2 * kPi * uniform(), v = 2 * kPi * uniform();
    if (uniform() * (kR + kTube) > kR + kTube * std::cos(v)) continue;
    // The torus's axis is y: face on to a camera looking along +y.
    const glm::dvec3 nrm(std::cos(v) * std::cos(u), std::sin(v), std::cos(v) * std::sin(u));
    const glm::dvec3 x = glm::dvec3(kR * std::cos(u), 0, kR * std::sin(u)) + kTube * nrm;
    p.positions.emplace_back(x);
    p.normals.emplace_back(nrm);
  }
  // Mean spacing of n points over the area 4 pi^2 R r.
  p.spacing = static_cast<float>(std::sqrt(4 * kPi * kPi * kR * kTube / double(n)));
  p.provenance.push_back("bench_render torus R=100 r=40, " + std::to_string(n) + " points");
  return p;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    std::fprintf(stderr,
                 "usage: bench_render OUT_DIR [--frames F] [--tilt DEG] [--unmade-only] "
                 "[--passes] [--points N]...\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  int frames = 10;
  double tilt_deg = 30;
  std::vector<std::size_t> sizes;
  bool unmade_only = false, passes = false;
  for (int a = 2; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--unmade-only")
      unmade_only = true;
    else if (arg == "--passes")
      passes = true;
    else if (arg == "--frames" && a + 1 < argc)
      frames = std::atoi(argv[++a]);
    else if (arg == "--tilt" && a + 1 < argc)
      tilt_deg = std::atof(argv[++a]);
    else if (arg == "--points" && a + 1 < argc)
      sizes.push_back(std::strtoull(argv[++a], nullptr, 10));
    else {
      std::fprintf(stderr, "bench_render: unknown argument %s\n", arg.c_str());
      return 2;
    }
  }
  if (passes && unmade_only) {
    std::fprintf(stderr, "bench_render: --passes draws the made disks, not with --unmade-only\n");
    return 2;
  }
  if (sizes.empty()) sizes = {100000, 1000000, 4000000};
  std::filesystem::create_directories(out);
  const int w = 1920, h = 1080;
  const double tilt = tilt_deg * kPi / 180;
  Camera c;
  c.eye = 1000.0 * glm::dvec3(0, -std::cos(tilt), std::sin(tilt));
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.projection = Projection::orthographic;
  c.height_mm = 2.4 * (kR + kTube);  // as bench/vtk_splats.py is run by bench/render.sh
  gl::OffscreenRenderer renderer(w, h);
  std::printf("renderer: %s\n", renderer.renderer().c_str());
  for (std::size_t n : sizes) {
    PointSet pts = torus_points(n);
    const auto ply = out / ("torus_" + std::to_string(n) + ".ply");
    write_ply(pts, ply);
    DiskParams p;
    p.object_colour = {0.5f, 0.5f, 0.5f, 1};
    // Classification alone (the sets glrender draws) and with the silhouette visibility
    // raster (which the exporters need), medians of `frames`.
    std::vector<double> cls, sets, classes_ms, expand_ms;
    ViewDisks disks;
    // The sets alone, per point (classify_points(), its storage reused as a window's is), and
    // the disks made from them (disks_of()).
    PointClasses classes;
    auto t0 = Clock::now();
    classify_points(pts, c, p, classes);
    const double first_classes_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    for (int f = 0; f < std::max(3, frames); ++f) {
      t0 = Clock::now();
      classify_points(pts, c, p, classes);
      classes_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (unmade_only) continue;
      t0 = Clock::now();
      disks = disks_of(classes, pts, c, p);
      expand_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      disks = {};
    }
    for (int f = 0; f < (unmade_only ? 0 : std::max(3, frames)); ++f) {
      t0 = Clock::now();
      disks = classify(pts, c, {w, h}, p);
      cls.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      DiskParams only = p;
      only.silhouette_visibility = false;
      disks = {};
      t0 = Clock::now();
      disks = classify(pts, c, {w, h}, only);
      sets.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    // Frames of the paper's disk sets, then of the same view with the hidden back faces culled
    // (DiskParams::cull_back_faces: the torus is closed), medians of `frames`.
    auto frames_of = [&](const std::vector<ViewDisks>& layers, double& ms, bool inked = true) {
      renderer.render(layers, c, {1, 1, 1, 1});  // warm-up: shaders, buffers
      std::vector<double> frame;
      for (int f = 0; f < frames; ++f) {
        const auto t0 = Clock::now();
        gl::Image im = renderer.render(layers, c, {1, 1, 1, 1});
        frame.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        std::size_t ink = 0;
        for (std::size_t k = 0; k < im.rgba.size(); k += 4) ink += im.rgba[k] != 255;
        if (inked && ink < im.rgba.size() / 400) {
          std::fprintf(stderr, "bench_render: the image is nearly empty\n");
          return false;
        }
      }
      ms = median(frame);
      return true;
    };
    // The sets left unmade (DiskParams::make_disks = false, as the window classifies):
    // glrender makes each disk from its point in the vertex shader.
    classes = {};
    DiskParams unmade = p;
    unmade.make_disks = false;
    const std::vector<ViewDisks> points_only = {classify(pts, c, {w, h}, unmade)};
    double frame_ms = 0, culled_ms = 0, unmade_ms = 0;
    if (unmade_only) {
      if (!frames_of(points_only, unmade_ms)) return 1;
      rusage ru{};
      getrusage(RUSAGE_SELF, &ru);
      std::printf(
          "points %zu | classes %.2f ms (first call %.2f) | unmade frame %.1f ms | peak "
          "RSS %.0f MB\n",
          n, median(classes_ms), first_classes_ms, unmade_ms, ru.ru_maxrss / 1024.0);
      continue;
    }
    const std::vector<ViewDisks> layers = {std::move(disks)};
    if (!frames_of(layers, frame_ms)) return 1;
    if (!frames_of(points_only, unmade_ms)) return 1;
    {
      const gl::Image a = renderer.render(layers, c, {1, 1, 1, 1});
      const gl::Image b = renderer.render(points_only, c, {1, 1, 1, 1});
      std::size_t differ = 0, ink_a = 0, ink_b = 0, both = 0;
      for (std::size_t k = 0; k < a.rgba.size(); k += 4) {
        differ += a.rgba[k] != b.rgba[k];
        ink_a += a.rgba[k] < 128, ink_b += b.rgba[k] < 128;
        both += a.rgba[k] < 128 && b.rgba[k] < 128;
      }
      std::printf("made vs unmade: %zu of %zu pixels differ; ink %zu / %zu, IoU %.4f\n", differ,
                  a.rgba.size() / 4, ink_a, ink_b, double(both) / double(ink_a + ink_b - both));
    }
    const std::size_t disk_count =
        layers[0].occluders.size() + layers[0].silhouettes.size() + layers[0].halftone.size();
    if (passes) {
      // Cumulative, so that each pass draws over the depth it draws over in a whole frame; the
      // layer otherwise the whole frame's (its pen width, its silhouettes' visibility flags).
      std::vector<ViewDisks> part = {layers[0]};
      part[0].occluders.clear(), part[0].silhouettes.clear(), part[0].halftone.clear();
      part[0].silhouette_visible.clear();
      double none = 0, occluders = 0, silhouettes = 0;
      if (!frames_of(part, none, false)) return 1;
      part[0].occluders = layers[0].occluders;
      if (!frames_of(part, occluders)) return 1;
      part[0].silhouettes = layers[0].silhouettes;
      part[0].silhouette_visible = layers[0].silhouette_visible;
      if (!frames_of(part, silhouettes)) return 1;
      std::printf(
          "passes %zu | no disks %.1f ms | occluders +%.1f ms (%zu) | silhouettes +%.1f ms (%zu) "
          "| halftone +%.1f ms (%zu)\n",
          n, none, occluders - none, layers[0].occluders.size(), silhouettes - occluders,
          layers[0].silhouettes.size(), frame_ms - silhouettes, layers[0].halftone.size());
    }
    pts.closed = true;
    DiskParams cull = p;
    cull.cull_back_faces = true;
    cull.silhouette_visibility = false;
    std::vector<ViewDisks> culled = {classify(pts, c, {w, h}, cull)};
    const std::size_t culled_count =
        culled[0].occluders.size() + culled[0].silhouettes.size() + culled[0].halftone.size();
    if (!frames_of(culled, culled_ms)) return 1;
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf(
        "points %zu | disks %zu | classes %.2f ms (first call %.2f), disks from them %.1f ms | "
        "classify %.1f ms (sets %.1f ms) | frame %.1f ms (%.1f fps), unmade %.1f ms | "
        "culled: disks %zu, frame %.1f ms | peak RSS %.0f MB | splat radius %.3f mm | %s\n",
        n, disk_count, median(classes_ms), first_classes_ms, median(expand_ms), median(cls),
        median(sets), frame_ms, 1000.0 / frame_ms, unmade_ms, culled_count, culled_ms,
        ru.ru_maxrss / 1024.0, pts.spacing, ply.c_str());
  }
  return 0;
}
