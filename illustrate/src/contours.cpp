#include "fabrica/illustrate/contours.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

namespace fabrica {
namespace {

// A segment of the contour with the surface's normal at its midpoint.
struct Piece {
  glm::dvec3 a, b, normal;
  double curvature = 0;  // |gradient of n . v| over the triangle, 1/mm: 1/R across the rim
  std::size_t face = 0;
};

// The contour on each triangle of `m`, but for its short curves: `normal(t, k)` gives the unit
// normal at corner k of triangle t.
// The pieces whose curve (the pieces joined end to end) is shorter than `least` mm: a bump of
// a voxel or two has a contour loop of its own, which an illustrator leaves out.
void drop_short_curves(std::vector<Piece>& pieces, double least) {
  if (pieces.empty() || !(least > 0)) return;
  // The ends, sorted, so that pieces that share one (computed the same from either triangle of
  // an edge) are next to each other; joined by union-find.
  struct End {
    double x, y, z;
    std::uint32_t piece;
  };
  std::vector<End> ends;
  ends.reserve(2 * pieces.size());
  for (std::size_t k = 0; k < pieces.size(); ++k)
    for (const glm::dvec3& e : {pieces[k].a, pieces[k].b})
      ends.push_back({e.x, e.y, e.z, static_cast<std::uint32_t>(k)});
  std::sort(ends.begin(), ends.end(), [](const End& u, const End& v) {
    return u.x < v.x || (u.x == v.x && (u.y < v.y || (u.y == v.y && u.z < v.z)));
  });
  std::vector<std::uint32_t> root(pieces.size());
  for (std::uint32_t k = 0; k < root.size(); ++k) root[k] = k;
  auto find = [&](std::uint32_t k) {
    while (root[k] != k) k = root[k] = root[root[k]];
    return k;
  };
  for (std::size_t i = 1; i < ends.size(); ++i)
    if (ends[i].x == ends[i - 1].x && ends[i].y == ends[i - 1].y && ends[i].z == ends[i - 1].z)
      root[find(ends[i].piece)] = find(ends[i - 1].piece);
  std::vector<double> length(pieces.size(), 0.0);
  for (std::uint32_t k = 0; k < root.size(); ++k)
    length[find(k)] += glm::length(pieces[k].b - pieces[k].a);
  std::size_t kept = 0;
  for (std::uint32_t k = 0; k < root.size(); ++k)
    if (length[find(k)] >= least) pieces[kept++] = pieces[k];
  pieces.resize(kept);
}

template <typename Normal>
std::vector<Piece> pieces_of(const Mesh& m, const Camera& camera, Normal&& normal) {
  std::vector<Piece> pieces;
  const std::size_t n = m.vertices.size();
  const bool ortho = camera.projection == Projection::orthographic;
  const glm::dvec3 forward = camera.forward(), eye = camera.eye;
  std::vector<glm::dvec3> view(ortho ? 0 : n);  // unit, from the eye to each vertex
  for (std::size_t k = 0; k < view.size(); ++k) {
    const glm::dvec3 d = glm::dvec3(m.vertices[k]) - eye;
    const double l = glm::length(d);
    view[k] = l > 0 ? d / l : forward;
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    if (tri[0] >= n || tri[1] >= n || tri[2] >= n) continue;
    std::array<glm::dvec3, 3> nrm;
    std::array<double, 3> g;
    for (int k = 0; k < 3; ++k) {
      nrm[k] = glm::dvec3(normal(t, k));
      const double nv = glm::dot(nrm[k], ortho ? forward : view[tri[k]]);
      // A vertex exactly on the contour counts as facing away: each vertex has a side, and a
      // contour through a vertex is found on one side of it only.
      g[k] = std::isfinite(nv) ? (nv == 0 ? 1e-300 : nv) : 1.0;
    }
    const bool s0 = g[0] > 0, s1 = g[1] > 0, s2 = g[2] > 0;
    if (s0 == s1 && s1 == s2) continue;
    // The zero of n . v on the edge between corners i and j, computed from the lower vertex
    // index, so that it is the same from either triangle of the edge.
    auto cross_at = [&](int i, int j, glm::dvec3& x, glm::dvec3& nx) {
      if (tri[i] > tri[j]) std::swap(i, j);
      const double w = g[i] / (g[i] - g[j]);
      const glm::dvec3 xi(m.vertices[tri[i]]), xj(m.vertices[tri[j]]);
      x = xi + w * (xj - xi);
      nx = nrm[i] + w * (nrm[j] - nrm[i]);
    };
    // The corner alone on its side, and the two edges from it that the contour crosses.
    const int odd = s0 == s1 ? 2 : s0 == s2 ? 1 : 0;
    Piece piece;
    piece.face = t;
    glm::dvec3 na, nb;
    cross_at(odd, (odd + 1) % 3, piece.a, na);
    cross_at(odd, (odd + 2) % 3, piece.b, nb);
    piece.normal = na + nb;
    {
      const glm::dvec3 x0(m.vertices[tri[0]]), e1 = glm::dvec3(m.vertices[tri[1]]) - x0,
                                               e2 = glm::dvec3(m.vertices[tri[2]]) - x0;
      const double g1 = g[1] - g[0], g2 = g[2] - g[0];
      const double a11 = glm::dot(e1, e1), a12 = glm::dot(e1, e2), a22 = glm::dot(e2, e2);
      const double det = a11 * a22 - a12 * a12;
      if (det > 0) {
        const double u = (g1 * a22 - g2 * a12) / det, w = (g2 * a11 - g1 * a12) / det;
        piece.curvature = glm::length(u * e1 + w * e2);
      }
    }
    // Through a vertex on the contour both ends fall on it: nothing to draw.
    if (piece.a != piece.b) pieces.push_back(piece);
  }
  double edges = 0;  // the mean edge length
  for (const auto& t : m.triangles)
    if (t[0] < n && t[1] < n && t[2] < n)
      for (int k = 0; k < 3; ++k)
        edges += glm::length(glm::dvec3(m.vertices[t[k]]) - glm::dvec3(m.vertices[t[(k + 1) % 3]]));
  edges /= double(3 * std::max<std::size_t>(1, m.triangles.size()));
  drop_short_curves(pieces, kShortestContour * edges);
  return pieces;
}

template <typename Fn>
void for_each_piece(const Mesh& m, const std::vector<glm::vec3>& normals, const Camera& camera,
                    Fn&& fn) {
  if (normals.size() != m.vertices.size()) return;
  for (const Piece& p : pieces_of(m, camera, [&](std::size_t t, int k) {
         return normals[m.triangles[t][std::size_t(k)]];
       }))
    fn(p);
}

// The disk of one piece (contour_disks()).
struct DiskMaker {
  bool ortho;
  glm::dvec3 forward, eye;
  double per_depth, ortho_px, pen_px, lift;
  glm::vec4 colour;
  int object;
  DiskMaker(const Camera& camera, const Viewport& viewport, double pen, double lift_mm,
            const glm::vec4& c, int obj)
      : ortho(camera.projection == Projection::orthographic),
        forward(camera.forward()),
        eye(camera.eye),
        pen_px(pen),
        lift(lift_mm),
        colour(c),
        object(obj) {
    const double rows = std::max(1, viewport.height);
    // Millimetres a pixel at depth z: across the visible height through that depth.
    per_depth = 2 * std::tan(glm::radians(camera.fov_deg) / 2) / rows;
    ortho_px = camera.height_mm / rows;
  }
  void operator()(const Piece& p, std::vector<Disk>& out) const {
    const glm::dvec3 mid = 0.5 * (p.a + p.b), along = p.b - p.a;
    const double length = glm::length(along);
    if (!(length > 0) || !std::isfinite(length)) return;
    glm::dvec3 v = forward;
    if (!ortho) {
      const double l = glm::length(mid - eye);
      if (!(l > 0)) return;
      v = (mid - eye) / l;
    }
    glm::dvec3 nrm = glm::cross(along, v);
    const double l = glm::length(nrm);
    if (!(l > 1e-9 * length)) return;  // along the ray: it projects to a point
    nrm /= l;
    if (glm::dot(nrm, p.normal) < 0) nrm = -nrm;
    const double pixel = ortho ? ortho_px : per_depth * glm::dot(mid - eye, forward);
    // The pen's inner edge, half_pen inside the rim, lies over the surface's own front, which
    // stands sqrt(2 R half_pen) nearer the eye there: lifted that far (at least `lift`, at most
    // four times it), the whole pen shows where the rim does.
    const double half_pen = 0.5 * pen_px * std::max(pixel, 0.0);
    const double need = p.curvature > 0 ? std::sqrt(2 * half_pen / p.curvature) : 4 * lift;
    const glm::dvec3 centre = mid - std::clamp(need, 2 * lift, 4 * lift) * v;
    out.push_back({glm::vec3(centre), glm::vec3(nrm), static_cast<float>(0.5 * length), colour,
                   Pass::silhouette, object});
  }
};

}  // namespace

std::vector<Segment> contour_segments(const SampledSurface& surface, const Camera& camera) {
  std::vector<Segment> out;
  for_each_piece(surface.mesh, surface.normals, camera, [&](const Piece& p) {
    out.push_back({glm::vec3(p.a), glm::vec3(p.b)});
  });
  return out;
}

std::vector<Disk> contour_disks(const SampledSurface& surface, const Camera& camera,
                                const Viewport& viewport, double pen_px, double lift,
                                const glm::vec4& colour, int object) {
  std::vector<Disk> out;
  const DiskMaker make(camera, viewport, pen_px, lift, colour, object);
  for_each_piece(surface.mesh, surface.normals, camera, [&](const Piece& p) { make(p, out); });
  return out;
}

MeshContour mesh_contour(const Mesh& mesh, const std::vector<glm::vec3>& normals,
                         const Camera& camera, const Viewport& viewport, double pen_px, double lift,
                         const glm::vec4& colour, int object) {
  MeshContour out;
  const DiskMaker make(camera, viewport, pen_px, lift, colour, object);
  for_each_piece(mesh, normals, camera, [&](const Piece& p) {
    out.segments.push_back({glm::vec3(p.a), glm::vec3(p.b)});
    out.faces.push_back(static_cast<std::int32_t>(p.face));
    make(p, out.disks);
  });
  return out;
}

}  // namespace fabrica
