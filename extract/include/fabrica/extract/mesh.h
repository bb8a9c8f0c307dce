#pragma once
// Polygonal meshes read through OpenMesh. For now only what `fabrica info` prints; mesh
// resampling and polygon-style illustration build on this.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/mesh.h"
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

// What read_mesh() mended.
struct MeshRepairs {
  std::size_t polygons_split = 0;      // faces of more than three vertices, fanned into triangles
  std::size_t degenerate_removed = 0;  // triangles of no area (repeated or collinear vertices)
  std::size_t duplicates_removed = 0;  // triangles on the same three vertices as another
  std::size_t unused_vertices = 0;     // vertices no triangle uses (kept, ignored)
};

// A triangle mesh in the file's coordinates (taken as millimetres), through OpenMesh; polygons
// are fanned into triangles, triangles of no area and repeated triangles removed (and counted in
// `repairs`). Throws Error naming the file: unreadable, no faces, a non-finite coordinate, a
// face index out of range, or nothing left after the repairs. Mesh::smooth where write_mesh()
// marked the file so, and then Mesh::normals from the file's vertex normals where it has them
// (all finite and non-zero); a file not so marked is drawn from its faces' normals.
Mesh read_mesh(const std::filesystem::path& path, MeshRepairs* repairs = nullptr);

// The isosurface of a binary mask (non-zero inside) on `grid`, in world millimetres: ITK's
// marching cubes (itk::BinaryMask3DMeshSource) with the mask padded by a voxel, so the surface
// is closed; triangles wound outward. Throws Error for an empty mask.
Mesh isosurface(const std::vector<std::uint8_t>& mask, const Grid& grid);

// The mesh smoothed by `iterations` steps of OpenMesh's Jacobi Laplace smoother (tangential and
// normal, C1): the terraces of a voxel isosurface fade. Vertices and triangles keep their order;
// the mesh's own normals are dropped (its faces' are the smoothed surface's).
Mesh smooth_mesh(const Mesh& mesh, int iterations);

// Writes a mesh as PLY (binary) or OBJ, by the path's extension, through OpenMesh, atomically
// (a failed write, a full disk, is an Error and leaves the old file). A face on an edge that
// already has two is left out (OpenMesh's half-edges, and read_mesh(), hold two faces an edge
// at most): returns how many were. A smooth surface (Mesh::smooth) is marked so in the file, a
// PLY header's comment or an OBJ's first comment line holding kSmoothMark, and read_mesh() reads
// it back so. The mesh's own normals (Mesh::normals) are written too: PLY `nx ny nz`, OBJ `vn`.
// Throws Error.
inline constexpr const char* kSmoothMark = "fabrica: smooth surface, drawn with its contour";
std::size_t write_mesh(const Mesh& mesh, const std::filesystem::path& path);

struct ResampleOptions {
  double spacing = 0;      // mm between neighbouring points; 0: from `points`
  std::size_t points = 0;  // how many; 0 with no spacing: one per mm^2, at least 20000
  std::uint64_t seed = 0;  // the same seed, the same points
  int threads = 0;         // 0: one per core; the points do not depend on it
};

// A dense, uniform, blue-noise (Poisson-disk) point set on the mesh's surface, of exactly the
// points asked for: about three times that many drawn uniformly by area, then thinned by dart
// throwing (a candidate is kept when no kept point lies within r of it; r shrinks in a further
// pass where too few are kept, and the few too many go where they are closest to a neighbour),
// the neighbours from a grid. The same seed gives the same points. Normals are interpolated from
// the surface: the mesh's own at its vertices (Mesh::normals) where it has them; else each
// corner takes the mean of the face normals around its vertex that lie within 40 degrees of its
// own face's, so sharp edges keep their sides' normals. `spacing` of the
// result is the hexagonal packing distance of that many points over the area; its `surface` is
// the mesh (sampled_surface()), along whose contour classify() draws the silhouettes.
PointSet resample(const Mesh& mesh, const ResampleOptions& options = {});

// Gives the mesh its halftone dots' sites (Mesh::dot_sites): resample()'s blue noise, as many
// points as triangles, so that polygon-style halftone is stippled, not a screen on the mesh's
// own pattern (on a volume's surface, the voxel lattice).
void add_dot_sites(Mesh& mesh, std::uint64_t seed = 0);

// True for the extensions OpenMesh reads as meshes (.obj, .stl); a .ply or .off is a mesh when
// its header declares faces (an unreadable .off too, so that read_mesh() says what is wrong).
bool is_mesh_file(const std::filesystem::path& path);
// The vertices of a text OFF file (a point set where it declares no faces, as CGAL's demo
// kitten.off), read as read_mesh() reads them; Error naming the file and line otherwise.
std::vector<glm::dvec3> read_off_vertices(const std::filesystem::path& path);

}  // namespace fabrica
