// Mesh resampling (issue 4): Fabrica's blue-noise resample() against CGAL's own
// PMP::sample_triangle_mesh, random and grid, as it comes, on the same mesh for the same number
// of points; medians of --runs runs, and the nearest-neighbour coefficient of variation of each.
//
// usage: bench_resample MESH [--points N] [--runs R]
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fabrica/extract/mesh.h"

using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Clock = std::chrono::steady_clock;
namespace PMP = CGAL::Polygon_mesh_processing;

namespace {

double nn_cv(const std::vector<Point>& pts) {
  using Search = CGAL::Orthogonal_k_neighbor_search<CGAL::Search_traits_3<K>>;
  Search::Tree tree(pts.begin(), pts.end());
  double mean = 0, sq = 0;
  for (const Point& p : pts) {
    Search s(tree, p, 2);
    auto it = s.begin();
    ++it;  // the point itself
    const double d = std::sqrt(it->second);
    mean += d, sq += d * d;
  }
  mean /= pts.size();
  return std::sqrt(std::max(0.0, sq / pts.size() - mean * mean)) / mean;
}

template <class F>
double median_ms(int runs, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_resample MESH [--points N] [--runs R]\n");
    return 2;
  }
  std::size_t n = 1000000;
  int runs = 3;
  for (int k = 2; k + 1 < argc; k += 2) {
    if (std::string(argv[k]) == "--points") n = std::strtoull(argv[k + 1], nullptr, 10);
    if (std::string(argv[k]) == "--runs") runs = std::max(1, std::atoi(argv[k + 1]));
  }
  const fabrica::Mesh mesh = fabrica::read_mesh(argv[1]);
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> v;
  for (const auto& p : mesh.vertices) v.push_back(sm.add_vertex(Point(p.x, p.y, p.z)));
  for (const auto& t : mesh.triangles) sm.add_face(v[t[0]], v[t[1]], v[t[2]]);
  std::printf("%s: %zu triangles, %zu points, %d runs\n", argv[1], mesh.triangles.size(), n, runs);

  std::vector<Point> random, grid, ours;
  const double random_ms = median_ms(runs, [&] {
    random.clear();
    PMP::sample_triangle_mesh(sm, std::back_inserter(random),
                              CGAL::parameters::use_random_uniform_sampling(true)
                                  .number_of_points_on_faces(n)
                                  .do_sample_edges(false)
                                  .do_sample_vertices(false));
  });
  // Grid sampling takes a spacing: the one that gives about n points.
  const double h = std::sqrt(mesh.area() / n);
  const double grid_ms = median_ms(runs, [&] {
    grid.clear();
    PMP::sample_triangle_mesh(sm, std::back_inserter(grid),
                              CGAL::parameters::use_grid_sampling(true).grid_spacing(h)
                                  .do_sample_edges(false).do_sample_vertices(false));
  });
  fabrica::PointSet p;
  const double ours_ms = median_ms(runs, [&] { p = fabrica::resample(mesh, {0, n, 1}); });
  for (const auto& q : p.positions) ours.emplace_back(q.x, q.y, q.z);
  std::printf("| method | points | median ms | NN CV |\n|---|---|---|---|\n");
  std::printf("| CGAL random (sample_triangle_mesh) | %zu | %.0f | %.3f |\n", random.size(), random_ms, nn_cv(random));
  std::printf("| CGAL grid (sample_triangle_mesh) | %zu | %.0f | %.3f |\n", grid.size(), grid_ms, nn_cv(grid));
  std::printf("| Fabrica resample (blue noise) | %zu | %.0f | %.3f |\n", ours.size(), ours_ms, nn_cv(ours));
  std::printf("Fabrica / CGAL random: %.1fx the time\n", ours_ms / random_ms);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_resample: %s\n", e.what());
  return 1;
}
