// The one translation unit of extract/ that includes OpenMesh.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "fabrica/extract/mesh.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica {
namespace fs = std::filesystem;
namespace {

std::string extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

bool ply_declares_faces(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string line;
  for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
    std::istringstream ls(line);
    std::string word, name;
    long long count = 0;
    ls >> word;
    if (word == "end_header") return false;
    if (word == "element" && (ls >> name >> count) && name == "face" && count > 0) return true;
  }
  return false;
}

}  // namespace

bool is_mesh_file(const fs::path& path) {
  const std::string e = extension(path);
  if (e == ".obj" || e == ".off" || e == ".stl") return true;
  return e == ".ply" && ply_declares_faces(path);
}

MeshInfo read_mesh_info(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(FileLoc(path), "no such file");
  using Mesh = OpenMesh::PolyMesh_ArrayKernelT<>;
  Mesh mesh;
  // OpenMesh reports problems on its own streams; Fabrica reports one line of its own.
  omerr().disable();
  omlog().disable();
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::read_mesh(mesh, path.string(), options))
    throw Error(FileLoc(path),
                "cannot read as a mesh (OBJ, OFF, PLY or STL): malformed or unsupported");
  // OpenMesh's readers are lenient: a truncated or garbled file reads as a mesh with
  // vertices and no faces. Such a file is not a mesh Fabrica can use.
  if (mesh.n_faces() == 0)
    throw Error(FileLoc(path), "no faces read (" + std::to_string(mesh.n_vertices()) +
                                   " vertices): malformed, or not a mesh");
  MeshInfo info;
  info.vertices = mesh.n_vertices();
  info.faces = mesh.n_faces();
  info.edges = mesh.n_edges();
  for (auto f : mesh.faces()) info.triangles += mesh.valence(f) == 3;
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    info.bounds.add(glm::vec3(p[0], p[1], p[2]));
  }
  return info;
}

}  // namespace fabrica
