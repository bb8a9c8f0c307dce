#pragma once
// Polygon-style drawing, the 2006 paper's Section 2.1: a mesh's faces coloured through the
// object's shading scale, its silhouette edges (between a front- and a back-facing triangle),
// and halftone disks at the triangle midpoints, facing the viewer (Polygons, in disks.h). No
// OpenGL here.

#include <array>
#include <cstdint>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/mesh.h"

namespace fabrica {

// The mesh's vertices as a point set (positions, vertex_normals(), spacing the mean edge length),
// for what works on points: bounds, nesting, the tables printed.
PointSet mesh_points(const Mesh& mesh);

// The spacing of halftone disks at the midpoints of a triangle of `area` mm^2: the distance
// between the midpoints of neighbouring triangles of an equilateral mesh, sqrt(4 area / 3^1.5).
double midpoint_spacing(double area);

// Whether each triangle faces the eye: its normal points toward the eye (perspective: from any
// point of its plane; orthographic: against the view direction). Degenerate triangles face away.
std::vector<std::uint8_t> front_facing(const Mesh& mesh, const Camera& camera);

// One view of a polygon-style object: ViewDisks with `polygons` filled, no occluder or silhouette
// disks, and the halftone disks (when the shading is halftone): one at each front-facing
// triangle's midpoint whose halftone_scale() of the face's L is positive, of radius that scale
// times S_all times midpoint_spacing(), facing the viewer, moved toward the eye by enough that
// the face it stands for does not cut it (radius x tan of the face's tilt, at most 3 radii, plus
// the silhouette shift). A disk whose midpoint lies nearer the object's outline on screen than
// its radius has the radius cut to that distance (distance_inside()), so no dot sticks out past
// the outline. `viewport` sizes the raster for that and for the silhouette edges' visibility
// (at most kVisibilityRaster a side).
ViewDisks classify(const Mesh& mesh, const Camera& camera, const Viewport& viewport,
                   const DiskParams& params = {}, int object = 0);

// The part of a sampled surface's triangles that faces the eye by the vertex normals
// interpolated across them (as glrender's clip and the contour take them): each triangle cut
// where n . v = 0, those whose corners all have n . v < -band left out (band 1: none). Its
// normals, which shade it, are the mesh's own (Mesh::normals) where it has them, else the
// surface's, interpolated at the cuts; a triangle cut to four corners is two.
struct FacingPart {
  Mesh mesh;
  std::vector<glm::vec3> normals;  // unit, at mesh.vertices
};
FacingPart facing_part(const SampledSurface& surface, const Camera& camera, double band = 1);
// ViewDisks::underlay of a point object sampled from `surface`: the part of its triangles that
// faces the eye by the vertex normals interpolated across them (as glrender's clip and the
// contour take them: the triangles cut where n . v = 0), in the band near the contour where the
// disks, seen obliquely, can leave gaps (a corner with |n . v| < 0.6 / S_all, the disks' radius
// over the points' spacing; inside it they overlap), each vertex moved `behind` mm away from
// the eye along its ray (its projection unchanged; the object's own disks, tangent to the
// surface, stay in front of it), shaded as classify(mesh) shades faces with the surface's own
// vertex normals. No edges, no halftone disks.
Polygons underlay_of(const SampledSurface& surface, const Camera& camera, const DiskParams& params,
                     int object, double behind);
// The nearest triangle at each pixel of a viewport, as rasterise() gives it for disks: the depth
// along the view direction where the ray through the pixel's centre meets it (perspective-correct;
// infinity where none does) and its index (-1 where none). Rows top first.
DiskRaster rasterise(const Mesh& mesh, const Camera& camera, const Viewport& viewport);
// Only which pixels a triangle covers, as rasterise() finds them (1 covered, 0 not), at a byte a
// pixel and without the depths: for a mask at print sizes.
std::vector<std::uint8_t> coverage(const Mesh& mesh, const Camera& camera,
                                   const Viewport& viewport);

// For each pixel of a raster, the distance in pixels to the nearest pixel no triangle covers
// (the raster's border counts as uncovered): 0 outside the object, growing inward. An exact
// Euclidean distance transform (Felzenszwalb and Huttenlocher's).
std::vector<float> distance_inside(const DiskRaster& raster);

// The parts of `edges` (pairs of vertex indices of `mesh`) that are not hidden in `raster`:
// each edge is sampled every half pixel, and a sample is hidden where each of the 3 x 3 pixels
// round it holds a triangle other than `faces_of` the edge more than two pixels' width (in mm,
// at the sample's depth) nearer than the sample. Outside the raster is visible.
std::vector<Segment> visible_edges(const Mesh& mesh,
                                   const std::vector<std::array<std::uint32_t, 2>>& edges,
                                   const std::vector<std::array<std::int32_t, 2>>& faces_of,
                                   const DiskRaster& raster, const Camera& camera);

// Every edge of a mesh once, with the triangles on it; it does not depend on the view.
// silhouette_edges() and triangle_adjacency() read it.
struct EdgeTable {
  std::vector<std::array<std::uint32_t, 2>> ends;  // vertex indices, the lower first; ascending
  std::vector<std::uint32_t> first;  // edge i's triangles: faces[first[i] .. first[i + 1])
  std::vector<std::int32_t> faces;   // in ascending order on each edge
};
EdgeTable edge_table(const Mesh& mesh);

// Whether the mesh is watertight and consistently wound: every edge on exactly two triangles,
// which run along it in opposite directions, and every connected piece enclosing a volume of
// the sign of the whole's (so that one flip, by the whole's sign, turns every piece outward).
// Its outside is then one side of it everywhere.
bool closed(const Mesh& mesh, const EdgeTable& table);
bool closed(const Mesh& mesh);

// The silhouette edges of a mesh for a view, as vertex index pairs in ascending order, and the
// (up to two) faces on each (-1 for none): edges between a front- and a back-facing triangle,
// and boundary edges (on one triangle), whichever way it faces.
void silhouette_edges(const EdgeTable& table, const std::vector<std::uint8_t>& front,
                      std::vector<std::array<std::uint32_t, 2>>& edges,
                      std::vector<std::array<std::int32_t, 2>>& faces_of);
void silhouette_edges(const Mesh& mesh, const std::vector<std::uint8_t>& front,
                      std::vector<std::array<std::uint32_t, 2>>& edges,
                      std::vector<std::array<std::int32_t, 2>>& faces_of);

// Polygons::adjacency of a mesh: across each triangle's edge a -> b, the third vertex of the
// first triangle that holds it as b -> a (on an edge of more than two triangles too), or its own
// third vertex where none does (a boundary).
std::vector<std::array<std::uint32_t, 6>> triangle_adjacency(const Mesh& mesh,
                                                             const EdgeTable& table);
std::vector<std::array<std::uint32_t, 6>> triangle_adjacency(const Mesh& mesh);

// classify() of the object's mesh when it has triangles (polygon style), else of its points.
ViewDisks classify_object(const PointSet& points, const Mesh& mesh, const Camera& camera,
                          const Viewport& viewport, const DiskParams& params, int object);

}  // namespace fabrica
