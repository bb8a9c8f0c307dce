// fabrica extract side by side with the 2005 paper's ITK chain, on the AAL atlas and on a
// 512^3 label volume. VTK's flying edges runs from bench/vtk_flying_edges.py; bench/run.sh
// runs both in one go. Timings exclude reading the file, which every method shares.
//
//   bench_extract AAL.nii.gz [--repeat N] [--itk-all-repeat N] [--only-512]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "fabrica/extract/selection.h"
#include "fabrica/extract/surface.h"
#include "fabrica/extract/volume.h"
#include "itk_chain.h"

using namespace fabrica;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Median seconds of `repeat` runs of f.
double time_median(int repeat, const std::function<void()>& f) {
  std::vector<double> t;
  for (int r = 0; r < repeat; ++r) {
    auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  return median(t);
}

long status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::strlen(key)));
  return -1;
}

void reset_peak_rss() { std::ofstream("/proc/self/clear_refs") << "5"; }

std::size_t total(const std::vector<PointSet>& sets) {
  std::size_t n = 0;
  for (const auto& s : sets) n += s.size();
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_extract AAL.nii.gz [--repeat N] [--itk-all-repeat N]\n");
    return 2;
  }
  int repeat = 7, itk_all_repeat = 1;  // the ITK chain over all labels may be left out (0)
  bool only_big = false;
  for (int a = 2; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--repeat") && a + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++a]));
    else if (!std::strcmp(argv[a], "--itk-all-repeat") && a + 1 < argc)
      itk_all_repeat = std::max(0, std::atoi(argv[++a]));
    else if (!std::strcmp(argv[a], "--only-512"))
      only_big = true;
  }
  LabelVolume aal = read_label_volume(argv[1]);
  auto counts = label_counts(aal.labels);
  Selection all;
  all.all_labels = true;
  LabelSets all_sets;
  auto structures = resolve(all, aal, counts, all_sets);
  const std::int32_t hippocampus =
      aal.table ? static_cast<std::int32_t>(*aal.table->find("Hippocampus_L")) : 37;
  LabelSets one_set;
  one_set.add(hippocampus, 0);

  std::size_t points = 0;
  if (!only_big) {
    std::printf("AAL %lldx%lldx%lld, %zu labels; medians of %d runs (ITK all labels: %d)\n\n",
                (long long)aal.grid.size[0], (long long)aal.grid.size[1],
                (long long)aal.grid.size[2], structures.size(), repeat, itk_all_repeat);
    std::printf("| task | method | seconds (median) | points |\n|---|---|---|---|\n");
    double read =
        time_median(std::max(3, repeat / 2), [&] { LabelVolume v = read_label_volume(argv[1]); });
    std::printf("| read aal.nii.gz | ITK reader (shared by all methods) | %.4f | |\n", read);

    double f1 = time_median(
        repeat, [&] { points = surface_points(aal.labels, aal.grid, one_set)[0].size(); });
    std::printf("| Hippocampus_L | fabrica extract (2 threads) | %.4f | %zu |\n", f1, points);
    double i1 =
        time_median(repeat, [&] { points = bench::itk_chain(aal.labels, aal.grid, hippocampus); });
    std::printf("| Hippocampus_L | ITK chain (paper) | %.4f | %zu |\n", i1, points);

    double fa = time_median(
        repeat, [&] { points = total(surface_points(aal.labels, aal.grid, all_sets)); });
    std::printf("| all 116 labels | fabrica extract (2 threads) | %.4f | %zu |\n", fa, points);
    SurfaceOptions single;
    single.threads = 1;
    double fa1 = time_median(
        repeat, [&] { points = total(surface_points(aal.labels, aal.grid, all_sets, single)); });
    std::printf("| all 116 labels | fabrica extract (1 thread) | %.4f | %zu |\n", fa1, points);
    if (itk_all_repeat > 0) {  // --itk-all-repeat 0 leaves out the minute it takes
      double ia = time_median(itk_all_repeat, [&] {
        points = 0;
        for (const auto& s : structures)
          points += bench::itk_chain(aal.labels, aal.grid, s.labels[0]);
      });
      std::printf("| all 116 labels | ITK chain (paper), one label at a time | %.3f | %zu |\n", ia,
                  points);
      std::printf("\nratios: ITK chain / fabrica = %.0fx (one label), %.0fx (all labels)\n\n",
                  i1 / f1, ia / fa);
    } else {
      std::printf("\nratio: ITK chain / fabrica = %.0fx (one label)\n\n", i1 / f1);
    }
  }

  // A 512^3 label volume: AAL resampled (nearest neighbour) to 512^3 voxels of 0.424 mm.
  Grid big;
  big.size = {512, 512, 512};
  const double scale = 217.0 / 512.0;
  big.spacing = aal.grid.spacing * scale;
  big.origin = aal.grid.origin;
  std::vector<std::int32_t> labels(big.voxels());
  for (std::int64_t k = 0; k < 512; ++k)
    for (std::int64_t j = 0; j < 512; ++j)
      for (std::int64_t i = 0; i < 512; ++i) {
        std::int64_t si = std::min<std::int64_t>(aal.grid.size[0] - 1, std::int64_t(i * scale));
        std::int64_t sj = std::min<std::int64_t>(aal.grid.size[1] - 1, std::int64_t(j * scale));
        std::int64_t sk = std::min<std::int64_t>(aal.grid.size[2] - 1, std::int64_t(k * scale));
        labels[i + 512 * (j + 512 * k)] =
            aal.labels[si + aal.grid.size[0] * (sj + aal.grid.size[1] * sk)];
      }
  const long rss_before = status_kb("VmRSS:");
  reset_peak_rss();
  auto a = std::chrono::steady_clock::now();
  auto sets = surface_points(labels, big, all_sets);
  double first = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  const long peak = status_kb("VmHWM:");
  points = total(sets);
  sets.clear();
  double tb = std::min(first, time_median(std::max(1, repeat / 2), [&] {
                         points = total(surface_points(labels, big, all_sets));
                       }));
  const double voxels = double(big.voxels());
  std::printf(
      "512^3 label volume (AAL resampled, 116 labels): %.3f s, %.0f M voxels/s, %zu points\n", tb,
      voxels / tb / 1e6, points);
  std::printf("peak memory beyond the input: %.1f MB = %.3f bytes per voxel (input %.0f MB)\n",
              (peak - rss_before) / 1024.0, (peak - rss_before) * 1024.0 / voxels,
              voxels * 4 / 1e6);
  return 0;
}
