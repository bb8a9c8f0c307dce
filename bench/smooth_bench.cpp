// The smooth surfaces and points of every AAL label (extract/smooth_surface.h), in one process,
// as `fabrica extract --all-labels` makes them. bench/smooth.sh runs it beside 3D Slicer's
// conversion of the same labels (bench/vtk_slicer_surfaces.py). Reading the file is not timed.
//
//   bench_smooth AAL.nii.gz [--repeat N] [--threads N] [--parts]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "fabrica/extract/mesh.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/smooth_surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/parallel.h"

using namespace fabrica;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_smooth AAL.nii.gz [--repeat N] [--threads N] [--parts]\n");
    return 2;
  }
  int repeat = 5, threads = 0;
  bool parts = false;
  for (int a = 2; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--parts")) parts = true;
    if (a + 1 >= argc) continue;
    if (!std::strcmp(argv[a], "--repeat")) repeat = std::max(1, std::atoi(argv[a + 1]));
    if (!std::strcmp(argv[a], "--threads")) threads = std::atoi(argv[a + 1]);
  }
  const LabelVolume v = read_label_volume(argv[1]);
  Selection sel;
  sel.all_labels = true;
  LabelSets sets;
  const auto structures = resolve(sel, v, label_counts(v.labels), sets);
  if (parts) {
    // Where the surfaces' time goes: each step left out in turn, cumulatively.
    const char* steps[] = {"everything", "no merging of repeated slices", "no normal filtering",
                           "no windowed sinc (the raw surface nets)"};
    for (int step = 0; step < 4; ++step) {
      SmoothSurfaceOptions o;
      o.threads = threads;
      if (step >= 1) o.merge_repeated_slices = false;
      if (step >= 2) o.normal_steps = 0;
      if (step >= 3) o.iterations = 0;
      std::vector<double> t;
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        smooth_surfaces(v.labels, v.grid, sets, o);
        t.push_back(seconds_since(t0));
      }
      std::printf("%-44s %.4f s\n", steps[step], median(t));
    }
    return 0;
  }
  std::vector<double> surfaces_s, points_s, total_s;
  std::size_t vertices = 0, points = 0;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    SmoothSurfaceOptions o;
    o.threads = threads;
    const std::vector<Mesh> meshes = smooth_surfaces(v.labels, v.grid, sets, o);
    surfaces_s.push_back(seconds_since(t0));
    const auto t1 = std::chrono::steady_clock::now();
    std::vector<PointSet> sampled(meshes.size());
    ResampleOptions ro;
    ro.spacing = kSampleSpacing * std::min({v.grid.spacing.x, v.grid.spacing.y, v.grid.spacing.z});
    ro.threads = 1;  // the meshes spread over the cores, as fabrica extract does
    detail::parallel_pieces(meshes.size(), threads, [&](std::size_t k, int) {
      if (!meshes[k].triangles.empty()) sampled[k] = resample(meshes[k], ro);
    });
    points_s.push_back(seconds_since(t1));
    total_s.push_back(seconds_since(t0));
    vertices = points = 0;
    for (const auto& m : meshes) vertices += m.vertices.size();
    for (const auto& p : sampled) points += p.size();
  }
  std::printf("fabrica %.4f %.4f %.4f %zu %zu %zu\n", median(total_s), median(surfaces_s),
              median(points_s), vertices, points, structures.size());
  return 0;
}
