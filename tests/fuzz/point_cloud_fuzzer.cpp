// Raw point clouds: XYZ text read through CGAL, with normals estimated (jet fitting) and
// oriented (minimum spanning tree) where the file has none. Any bytes either give a point set
// with finite positions and unit normals for every point, or throw one Error naming the file.
#include <cmath>

#include "fabrica/extract/point_cloud.h"
#include "fabrica/illustrate/errors.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fabrica;
  if (size > 16384) return 0;  // a few hundred points: enough for the reader and the fit
  const auto path = fuzz::input_file("points.xyz", fuzz::as_text(data, size));
  PointSet points;
  NormalEstimate estimate;
  estimate.neighbours = 6;
  try {
    points = read_point_cloud(path, &estimate);
  } catch (const Error& e) {
    fuzz::expect_error(e, path);
    return 0;
  }
  fuzz::note(std::to_string(points.size()) + " points");
  FABRICA_FUZZ_CHECK(!points.empty(), "no points and no error");
  FABRICA_FUZZ_CHECK(points.normals.size() == points.size(), "a point without a normal");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::vec3 &p = points.positions[i], &n = points.normals[i];
    FABRICA_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                       std::to_string(i));
    FABRICA_FUZZ_CHECK(std::abs(n.x * n.x + n.y * n.y + n.z * n.z - 1) < 1e-3f,
                       "normal " + std::to_string(i));
  }
  FABRICA_FUZZ_CHECK(std::isfinite(points.spacing) && points.spacing >= 0, "spacing");
  return 0;
}
