#pragma once
// Polygonal meshes read through OpenMesh. For now only what `fabrica info` prints; mesh
// resampling and polygon-style illustration build on this.

#include <cstddef>
#include <filesystem>

#include "fabrica/illustrate/point_set.h"

namespace fabrica {

struct MeshInfo {
  std::size_t vertices = 0, faces = 0, edges = 0;
  std::size_t triangles = 0;  // faces with three vertices
  Bounds bounds;              // of the vertices, in the file's units
};

// OBJ, OFF, PLY (with a face element) and STL. Throws Error naming the file when OpenMesh
// cannot read it.
MeshInfo read_mesh_info(const std::filesystem::path& path);

// True for the extensions OpenMesh reads as meshes (.obj, .off, .stl); a .ply is a mesh when
// its header declares faces.
bool is_mesh_file(const std::filesystem::path& path);

}  // namespace fabrica
