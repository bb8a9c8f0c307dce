// Meshes through OpenMesh: the first byte picks the format (OBJ, OFF, PLY, STL), the rest is the
// file. Any bytes either read to a triangle mesh whose every index is in range and every
// coordinate finite, or throw one Error naming the file.
#include <cmath>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fabrica;
  if (size < 1) return 0;
  static const char* kNames[] = {"mesh.obj", "mesh.off", "mesh.ply", "mesh.stl"};
  const auto path = fuzz::input_file(kNames[data[0] % 4], fuzz::as_text(data + 1, size - 1));
  try {
    read_mesh_info(path);
  } catch (const Error& e) {
    fuzz::expect_error(e, path);
  }
  try {
    MeshRepairs repairs;
    const Mesh mesh = read_mesh(path, &repairs);
    fuzz::note(std::to_string(mesh.triangles.size()) + " triangles");
    FABRICA_FUZZ_CHECK(!mesh.triangles.empty(), "a mesh of no triangles");
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k)
        FABRICA_FUZZ_CHECK(t[k] < mesh.vertices.size(), "an index out of range");
    for (const auto& p : mesh.vertices)
      FABRICA_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                         "a coordinate not finite");
  } catch (const Error& e) {
    fuzz::expect_error(e, path);
  }
  return 0;
}
