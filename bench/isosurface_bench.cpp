// Isosurfaces of every label of a label volume (issue 4): ITK's marching cubes through
// fabrica::isosurface(), one label at a time, as bench/vtk_flying_edges.py times VTK's discrete
// flying edges on all labels at once. Median of --repeat runs, reading excluded.
//
// usage: bench_isosurface LABELS.nii.gz [--repeat R]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "fabrica/extract/mesh.h"
#include "fabrica/extract/volume.h"

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_isosurface LABELS.nii.gz [--repeat R]\n");
    return 2;
  }
  const int repeat = argc > 3 && std::string(argv[2]) == "--repeat" ? std::atoi(argv[3]) : 3;
  const fabrica::LabelVolume v = fabrica::read_label_volume(argv[1]);
  std::map<std::int32_t, std::vector<std::size_t>> voxels;
  for (std::size_t k = 0; k < v.labels.size(); ++k)
    if (v.labels[k] != 0) voxels[v.labels[k]].push_back(k);
  std::vector<double> times;
  std::size_t vertices = 0, triangles = 0;
  std::vector<std::uint8_t> mask(v.labels.size(), 0);
  for (int r = 0; r < std::max(1, repeat); ++r) {
    vertices = triangles = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& [label, list] : voxels) {
      for (auto k : list) mask[k] = 1;
      const fabrica::Mesh m = fabrica::isosurface(mask, v.grid);
      for (auto k : list) mask[k] = 0;
      vertices += m.vertices.size();
      triangles += m.triangles.size();
    }
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(times.begin(), times.end());
  std::printf("fabrica %.4f %zu %zu %zu\n", times[times.size() / 2], vertices, triangles,
              voxels.size());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_isosurface: %s\n", e.what());
  return 1;
}
