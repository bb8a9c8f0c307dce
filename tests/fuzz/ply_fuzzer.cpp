// Point-set PLY files: any bytes either read to a point set whose every position is finite and
// whose normals are unit length (or absent), or throw one Error naming the file; an oriented set
// that reads writes back to bytes that read to the same set, spacing, provenance and the
// closed-surface mark included.
#include <cmath>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/ply.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fabrica;
  const auto path = fuzz::input_file("points.ply", fuzz::as_text(data, size));
  PointSet points;
  try {
    points = read_ply(path);
  } catch (const Error& e) {
    fuzz::expect_error(e, path);
    return 0;
  }
  FABRICA_FUZZ_CHECK(points.normals.empty() || points.normals.size() == points.size(), "normals");
  FABRICA_FUZZ_CHECK(points.spacing >= 0 && std::isfinite(points.spacing), "spacing");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::vec3& p = points.positions[i];
    FABRICA_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                       std::to_string(i));
    if (!points.normals.empty()) {
      const glm::vec3& n = points.normals[i];
      FABRICA_FUZZ_CHECK(std::abs(n.x * n.x + n.y * n.y + n.z * n.z - 1) < 1e-3f,
                         std::to_string(i));
    }
  }
  fuzz::note(std::to_string(points.size()) + " points");
  if (points.normals.empty()) return 0;  // write_ply writes oriented points only
  const auto again_path = fuzz::input_file("again.ply", ply_bytes(points));
  PointSet again = read_ply(again_path);
  FABRICA_FUZZ_CHECK(again.positions == points.positions, "positions round trip");
  FABRICA_FUZZ_CHECK(again.normals == points.normals, "normals round trip");
  FABRICA_FUZZ_CHECK(again.spacing == points.spacing, "spacing round trip");
  FABRICA_FUZZ_CHECK(again.provenance == points.provenance, "provenance round trip");
  FABRICA_FUZZ_CHECK(again.closed == points.closed, "closed round trip");
  return 0;
}
