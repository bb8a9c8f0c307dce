#pragma once
// Silhouettes along the contour of the surface a point set was sampled from: one line where
// the surface turns from facing the eye to facing away, in place of the paper's band of points
// with |n . v| <= T_sil, whose disks drew a hatched line as wide as the band and the disks.

#include <cstdint>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/mesh.h"

namespace fabrica {

// A curve of the contour (its segments joined end to end, hidden parts included) shorter than
// this many mean edge lengths of the surface is left out: the loop round a bump of a voxel or
// two, which an illustrator would not draw.
inline constexpr double kShortestContour = 6;

// The contour of `surface` seen by `camera`: on each triangle, the segment where n . v, linear
// between its vertices' (their unit normals and unit view vectors, as the method's v), is zero
// (Hertzmann and Zorin's smooth silhouettes, 2000). Each segment's ends lie on the triangle's
// edges and are the same for the two triangles of an edge, so the segments join into curves.
// Hidden parts included: the occluders hide them. Curves shorter than kShortestContour are left
// out.
std::vector<Segment> contour_segments(const SampledSurface& surface, const Camera& camera);

// One silhouette disk per contour segment, seen edge-on: its plane through the segment and the
// eye ray, its normal the surface's side, its radius half the segment's length, centred on the
// segment's midpoint moved toward the eye along its ray (so it stays where it projects). The
// pen (`pen_px` pixels of `viewport`) is centred on the contour; its inner half lies over the
// surface's own front, which near a rim of radius R stands sqrt(2 R d) nearer the eye at d
// inside it. The disk is lifted that far for d = half the pen (R from the gradient of n . v
// over the triangle), at least 2 `lift` mm (the tangent occluder disks reach past the rim by up to
// `lift`, their radius, and at one `lift` hid the line in dashes along a cube's rounded edges),
// and at most 4 `lift`, so that a contour hidden behind a nearby surface stays hidden. Drawn with
// the pen, the disks of a curve join into one line.
std::vector<Disk> contour_disks(const SampledSurface& surface, const Camera& camera,
                                const Viewport& viewport, double pen_px, double lift,
                                const glm::vec4& colour, int object = 0);

// The contour of a polygon-style smooth surface (Mesh::smooth) with unit `normals` at its
// vertices: `segments` as contour_segments() gives them, each on triangle `faces[i]`, and
// `disks` as contour_disks() makes them, one a segment.
struct MeshContour {
  std::vector<Segment> segments;
  std::vector<std::int32_t> faces;
  std::vector<Disk> disks;
};
MeshContour mesh_contour(const Mesh& mesh, const std::vector<glm::vec3>& normals,
                         const Camera& camera, const Viewport& viewport, double pen_px, double lift,
                         const glm::vec4& colour, int object = 0);

}  // namespace fabrica
