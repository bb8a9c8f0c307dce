#include "fabrica/illustrate/polygons.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <unordered_map>

#include "fabrica/illustrate/contours.h"
#include "fabrica/illustrate/shading.h"

namespace fabrica {

PointSet mesh_points(const Mesh& mesh) {
  PointSet p;
  p.positions = mesh.vertices;
  p.normals = vertex_normals(mesh);
  double total = 0;
  std::size_t edges = 0;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e, ++edges)
      total +=
          glm::length(glm::dvec3(mesh.vertices[t[e]]) - glm::dvec3(mesh.vertices[t[(e + 1) % 3]]));
  p.spacing = edges ? static_cast<float>(total / edges) : 1.0f;
  return p;
}

double midpoint_spacing(double area) {
  return std::sqrt(4.0 * std::max(area, 0.0) / std::pow(3.0, 1.5));
}

namespace {

glm::dvec3 face_normal(const Mesh& m, const std::array<std::uint32_t, 3>& t,
                       double* area = nullptr) {
  const glm::dvec3 p(m.vertices[t[0]]), q(m.vertices[t[1]]), r(m.vertices[t[2]]);
  const glm::dvec3 c = glm::cross(q - p, r - p);
  const double l = glm::length(c);
  if (area) *area = 0.5 * l;
  return l > 0 ? c / l : glm::dvec3(0);
}

glm::dvec3 centroid(const Mesh& m, const std::array<std::uint32_t, 3>& t) {
  return (glm::dvec3(m.vertices[t[0]]) + glm::dvec3(m.vertices[t[1]]) +
          glm::dvec3(m.vertices[t[2]])) /
         3.0;
}

// The size of a pixel of `viewport`, in mm, at `depth` along the view direction.
double pixel_mm(const Camera& camera, const Viewport& viewport, double depth) {
  if (camera.projection == Projection::orthographic) return camera.height_mm / viewport.height;
  return 2 * depth * std::tan(0.5 * camera.fov_deg * 3.14159265358979323846 / 180.0) /
         viewport.height;
}

// The squared distance transform of one line (Felzenszwalb and Huttenlocher 2012): d[q] =
// min over p of (q - p)^2 + f[p].
void distance_line(const float* f, float* d, int n, int stride, std::vector<int>& v,
                   std::vector<float>& z, std::vector<float>& g) {
  const float inf = std::numeric_limits<float>::infinity();
  v.assign(n, 0);
  z.assign(n + 1, 0);
  g.resize(n);
  for (int q = 0; q < n; ++q) g[q] = f[q * stride];
  int k = 0;
  z[0] = -inf, z[1] = inf;
  for (int q = 1; q < n; ++q) {
    if (std::isinf(g[q])) continue;
    if (std::isinf(g[v[k]])) {
      v[k] = q;
      continue;
    }
    float s = 0;
    while (true) {
      s = ((g[q] + float(q) * q) - (g[v[k]] + float(v[k]) * v[k])) / (2.0f * (q - v[k]));
      if (s > z[k] || k == 0) break;
      --k;
    }
    if (s <= z[k] && k == 0) {
      v[0] = q;
      z[1] = inf;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const float dq = float(q - v[k]);
    d[q * stride] = std::isinf(g[v[k]]) ? inf : dq * dq + g[v[k]];
  }
}

}  // namespace

std::vector<float> distance_inside(const DiskRaster& raster) {
  const int W = raster.viewport.width, H = raster.viewport.height;
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> out(raster.index.size(), 0.0f);
  // Only the covered pixels' box matters, grown by a pixel (uncovered, or the raster's edge):
  // a small object on a large raster costs its own size.
  int x0 = W, y0 = H, x1 = -1, y1 = -1;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (raster.index[std::size_t(y) * W + x] >= 0)
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  if (x1 < 0) return out;
  x0 = std::max(0, x0 - 1), y0 = std::max(0, y0 - 1);
  x1 = std::min(W - 1, x1 + 1), y1 = std::min(H - 1, y1 + 1);
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<float> f(std::size_t(w) * h), d(f.size());
  // Zero on the pixels no triangle covers, and all round the box.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      f[std::size_t(y) * w + x] = raster.index[std::size_t(y + y0) * W + x + x0] < 0 || x == 0 ||
                                          y == 0 || x == w - 1 || y == h - 1
                                      ? 0
                                      : inf;
  std::vector<int> v;
  std::vector<float> z, g;
  for (int y = 0; y < h; ++y)
    distance_line(&f[std::size_t(y) * w], &d[std::size_t(y) * w], w, 1, v, z, g);
  for (int x = 0; x < w; ++x) distance_line(&d[x], &f[x], h, w, v, z, g);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      out[std::size_t(y + y0) * W + x + x0] = std::sqrt(f[std::size_t(y) * w + x]);
  return out;
}

std::vector<std::uint8_t> front_facing(const Mesh& mesh, const Camera& camera) {
  std::vector<std::uint8_t> front(mesh.triangles.size(), 0);
  const glm::dvec3 f = camera.forward();
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const auto& t = mesh.triangles[k];
    const glm::dvec3 n = face_normal(mesh, t);
    // The sign of n . (p - eye) is the same for every point p of the face's plane.
    const glm::dvec3 to = camera.projection == Projection::perspective
                              ? glm::dvec3(mesh.vertices[t[0]]) - camera.eye
                              : f;
    front[k] = glm::dot(n, to) < 0;
  }
  return front;
}

EdgeTable edge_table(const Mesh& mesh) {
  // Each triangle edge under its lower vertex (a counting sort), then each vertex's few edges
  // ordered by the higher vertex; equal neighbours are one edge. Linear, no hashing.
  const std::size_t nv = mesh.vertices.size(), nt = mesh.triangles.size();
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) ++start[std::min(t[e], t[(e + 1) % 3]) + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  struct Entry {
    std::uint32_t hi;
    std::int32_t face;
  };
  std::vector<Entry> entries(3 * nt);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < nt; ++k) {
      const auto& t = mesh.triangles[k];
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = t[e], b = t[(e + 1) % 3];
        entries[fill[std::min(a, b)]++] = {std::max(a, b), static_cast<std::int32_t>(k)};
      }
    }
  }
  EdgeTable out;
  out.ends.reserve(3 * nt / 2 + 1);
  out.first.reserve(3 * nt / 2 + 2);
  out.faces.reserve(3 * nt);
  for (std::size_t v = 0; v < nv; ++v) {
    Entry* begin = entries.data() + start[v];
    Entry* end = entries.data() + start[v + 1];
    std::sort(begin, end, [](const Entry& x, const Entry& y) {
      return x.hi < y.hi || (x.hi == y.hi && x.face < y.face);
    });
    for (Entry* e = begin; e < end;) {
      out.ends.push_back({static_cast<std::uint32_t>(v), e->hi});
      out.first.push_back(static_cast<std::uint32_t>(out.faces.size()));
      const std::uint32_t hi = e->hi;
      for (; e < end && e->hi == hi; ++e) out.faces.push_back(e->face);
    }
  }
  out.first.push_back(static_cast<std::uint32_t>(out.faces.size()));
  return out;
}

bool closed(const Mesh& mesh, const EdgeTable& table) {
  if (mesh.triangles.empty()) return false;
  // Whether triangle t runs from a to b (a, b two of its corners).
  auto runs = [&](std::int32_t t, std::uint32_t a, std::uint32_t b) {
    const auto& v = mesh.triangles[static_cast<std::size_t>(t)];
    for (int e = 0; e < 3; ++e)
      if (v[e] == a) return v[(e + 1) % 3] == b;
    return false;
  };
  // The pieces: faces joined across their edges (union-find).
  std::vector<std::uint32_t> root(mesh.triangles.size());
  for (std::uint32_t t = 0; t < root.size(); ++t) root[t] = t;
  auto find = [&](std::uint32_t t) {
    while (root[t] != t) t = root[t] = root[root[t]];
    return t;
  };
  for (std::size_t i = 0; i < table.ends.size(); ++i) {
    if (table.first[i + 1] - table.first[i] != 2) return false;
    const auto [a, b] = table.ends[i];
    const std::int32_t f = table.faces[table.first[i]], g = table.faces[table.first[i] + 1];
    if (runs(f, a, b) == runs(g, a, b)) return false;
    root[find(static_cast<std::uint32_t>(f))] = find(static_cast<std::uint32_t>(g));
  }
  std::vector<double> volume(mesh.triangles.size(), 0.0);
  double total = 0;
  for (std::uint32_t t = 0; t < root.size(); ++t) {
    const auto& v = mesh.triangles[t];
    const double six_v =
        glm::dot(glm::dvec3(mesh.vertices[v[0]]),
                 glm::cross(glm::dvec3(mesh.vertices[v[1]]), glm::dvec3(mesh.vertices[v[2]])));
    volume[find(t)] += six_v;
    total += six_v;
  }
  for (std::uint32_t t = 0; t < root.size(); ++t)
    if (root[t] == t && volume[t] * total <= 0) return false;
  return true;
}

bool closed(const Mesh& mesh) { return closed(mesh, edge_table(mesh)); }

void silhouette_edges(const EdgeTable& table, const std::vector<std::uint8_t>& front,
                      std::vector<std::array<std::uint32_t, 2>>& edges,
                      std::vector<std::array<std::int32_t, 2>>& faces_of) {
  edges.clear();
  faces_of.clear();
  for (std::size_t i = 0; i < table.ends.size(); ++i) {
    const std::uint32_t b = table.first[i], e = table.first[i + 1];
    // Between a front and a back face, or on one face only (a boundary).
    bool silhouette = e - b == 1;
    for (std::uint32_t f = b + 1; f < e && !silhouette; ++f)
      silhouette = front[table.faces[f]] != front[table.faces[b]];
    if (!silhouette) continue;
    edges.push_back(table.ends[i]);
    faces_of.push_back({table.faces[b], e - b > 1 ? table.faces[b + 1] : -1});
  }
}

void silhouette_edges(const Mesh& mesh, const std::vector<std::uint8_t>& front,
                      std::vector<std::array<std::uint32_t, 2>>& edges,
                      std::vector<std::array<std::int32_t, 2>>& faces_of) {
  silhouette_edges(edge_table(mesh), front, edges, faces_of);
}

namespace {

// Calls covered(cell, k, l0, l1, l2, a, b, c) for each pixel centre of `viewport` that triangle k
// of `mesh` covers: l0..l2 its screen-space barycentric coordinates, a, b and c the corners in
// pixels with their depths.
template <class Covered>
void scan_triangles(const Mesh& mesh, const Camera& camera, const Viewport& viewport,
                    Covered&& covered) {
  const int w = viewport.width, h = viewport.height;
  std::vector<glm::dvec3> px(mesh.vertices.size());  // x, y in pixels, depth
  std::vector<std::uint8_t> ok(mesh.vertices.size());
  for (std::size_t k = 0; k < mesh.vertices.size(); ++k)
    ok[k] = project(camera, viewport, glm::dvec3(mesh.vertices[k]), px[k].x, px[k].y, px[k].z);
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const auto& t = mesh.triangles[k];
    if (!ok[t[0]] || !ok[t[1]] || !ok[t[2]]) continue;
    const glm::dvec3 a = px[t[0]], b = px[t[1]], c = px[t[2]];
    const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (std::abs(area) < 1e-12) continue;
    const int i0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x}))));
    const int i1 = std::min(w - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
    const int j0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y}))));
    const int j1 = std::min(h - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double x = i + 0.5, y = j + 0.5;
        // Screen-space barycentric coordinates; inside where all three are non-negative.
        const double l0 = ((b.x - x) * (c.y - y) - (b.y - y) * (c.x - x)) / area;
        const double l1 = ((c.x - x) * (a.y - y) - (c.y - y) * (a.x - x)) / area;
        const double l2 = 1 - l0 - l1;
        if (l0 < 0 || l1 < 0 || l2 < 0) continue;
        covered(static_cast<std::size_t>(j) * w + i, k, l0, l1, l2, a, b, c);
      }
  }
}

}  // namespace

DiskRaster rasterise(const Mesh& mesh, const Camera& camera, const Viewport& viewport) {
  DiskRaster out;
  out.viewport = viewport;
  out.depth.assign(static_cast<std::size_t>(viewport.width) * viewport.height,
                   std::numeric_limits<float>::infinity());
  out.index.assign(out.depth.size(), -1);
  const bool perspective = camera.projection == Projection::perspective;
  scan_triangles(mesh, camera, viewport,
                 [&](std::size_t cell, std::size_t k, double l0, double l1, double l2,
                     const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
                   // Depth is linear on screen in orthographic views, its reciprocal in
                   // perspective ones.
                   const double d = perspective ? 1 / (l0 / a.z + l1 / b.z + l2 / c.z)
                                                : l0 * a.z + l1 * b.z + l2 * c.z;
                   if (d > 0 && d < out.depth[cell])
                     out.depth[cell] = static_cast<float>(d),
                     out.index[cell] = static_cast<std::int32_t>(k);
                 });
  return out;
}

std::vector<std::uint8_t> coverage(const Mesh& mesh, const Camera& camera,
                                   const Viewport& viewport) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(viewport.width) * viewport.height, 0);
  scan_triangles(mesh, camera, viewport,
                 [&](std::size_t cell, std::size_t, double, double, double, const glm::dvec3&,
                     const glm::dvec3&, const glm::dvec3&) { out[cell] = 1; });
  return out;
}

namespace {

// visible_edges() of segments, each on up to two faces (-1 for none).
std::vector<Segment> visible_segments(const std::vector<Segment>& segments,
                                      const std::vector<std::array<std::int32_t, 2>>& faces_of,
                                      const DiskRaster& raster, const Camera& camera) {
  std::vector<Segment> out;
  const Viewport& vp = raster.viewport;
  for (std::size_t e = 0; e < segments.size(); ++e) {
    const glm::dvec3 p(segments[e].a), q(segments[e].b);
    double ax = 0, ay = 0, ad = 0, bx = 0, by = 0, bd = 0;
    if (!project(camera, vp, p, ax, ay, ad) || !project(camera, vp, q, bx, by, bd)) continue;
    const int steps = std::clamp(int(std::ceil(2 * std::hypot(bx - ax, by - ay))), 1, 1 << 16);
    // Samples at the middles of `steps` equal pieces; a run of visible pieces is one segment.
    int run = -1;
    auto close = [&](int end) {
      if (run < 0) return;
      out.push_back({glm::vec3(p + (q - p) * (double(run) / steps)),
                     glm::vec3(p + (q - p) * (double(end) / steps))});
      run = -1;
    };
    for (int s = 0; s < steps; ++s) {
      const glm::dvec3 x = p + (q - p) * ((s + 0.5) / steps);
      double px = 0, py = 0, d = 0;
      bool visible = false;
      if (project(camera, vp, x, px, py, d)) {
        const int i = int(std::floor(px)), j = int(std::floor(py));
        const double tolerance = 2 * pixel_mm(camera, vp, d);
        // Hidden only where all nine pixels round it hold a nearer surface of other faces: the
        // pixel centres miss the edge by up to a pixel, and next to an outline, where the
        // surface turns away, that pixel's depth can be far from the edge's.
        for (int dj = -1; dj <= 1 && !visible; ++dj)
          for (int di = -1; di <= 1 && !visible; ++di) {
            const int x = i + di, y = j + dj;
            if (x < 0 || y < 0 || x >= vp.width || y >= vp.height) {
              visible = true;
              continue;
            }
            const std::size_t cell = static_cast<std::size_t>(y) * vp.width + x;
            const std::int32_t f = raster.index[cell];
            visible = f < 0 || f == faces_of[e][0] || f == faces_of[e][1] ||
                      raster.depth[cell] >= d - tolerance;
          }
      }
      if (visible && run < 0) run = s;
      if (!visible) close(s);
    }
    close(steps);
  }
  return out;
}

}  // namespace

std::vector<Segment> visible_edges(const Mesh& mesh,
                                   const std::vector<std::array<std::uint32_t, 2>>& edges,
                                   const std::vector<std::array<std::int32_t, 2>>& faces_of,
                                   const DiskRaster& raster, const Camera& camera) {
  std::vector<Segment> segments(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e)
    segments[e] = {mesh.vertices[edges[e][0]], mesh.vertices[edges[e][1]]};
  return visible_segments(segments, faces_of, raster, camera);
}

namespace {

// A polygon layer's shading from its positions and normals: the diffuse term and the noise's
// tone at each vertex, the object's shading scale, its silhouette colour and index.
void shade_faces(Polygons& g, const glm::dvec3& light, const DiskParams& p, int object) {
  g.diffuse.resize(g.positions.size());
  g.tone.assign(g.positions.size(), 1.0f);
  for (std::size_t k = 0; k < g.positions.size(); ++k) {
    g.diffuse[k] = static_cast<float>(glm::dot(glm::dvec3(g.normals[k]), light));
    if (p.noise_amount > 0)
      g.tone[k] = static_cast<float>(
          std::max(0.0, 1 + p.noise_amount * (2 * turbulence(glm::dvec3(g.positions[k]), p) - 1)));
  }
  g.scale.resize(kScaleEntries);
  for (int i = 0; i < kScaleEntries; ++i)
    g.scale[i] = shaded_colour(-1 + 2.0 * i / (kScaleEntries - 1), p);
  g.silhouette_colour = p.silhouette_colour;
  g.object = object;
}

}  // namespace

FacingPart facing_part(const SampledSurface& s, const Camera& camera, double band) {
  FacingPart out;
  const Mesh& m = s.mesh;
  if (s.normals.size() != m.vertices.size()) return out;
  const std::size_t nv = m.vertices.size();
  // The cuts' normals interpolate the mesh's own where it has them (a smooth surface's, which
  // shade), the surface's where not.
  const std::vector<glm::vec3>& shade = m.normals.size() == nv ? m.normals : s.normals;
  // n . v at each vertex, v the unit ray from the eye: facing where it is below 0.
  std::vector<double> facing(nv);
  for (std::size_t k = 0; k < nv; ++k) {
    const glm::dvec3 x(m.vertices[k]);
    facing[k] = glm::dot(glm::dvec3(s.normals[k]), camera.view_direction(x));
  }
  // Output vertices: the mesh's that are used (index + 1 in `kept`, 0 for not yet), and points
  // on the edges where n . v = 0, one an edge (keyed by its ends).
  std::vector<std::uint32_t> kept(nv, 0);
  std::unordered_map<std::uint64_t, std::uint32_t> cut;
  std::vector<glm::dvec3> normal;
  auto add = [&](const glm::dvec3& x, const glm::dvec3& n) {
    out.mesh.vertices.push_back(glm::vec3(x));
    normal.push_back(n);
    return static_cast<std::uint32_t>(out.mesh.vertices.size() - 1);
  };
  auto vertex = [&](std::uint32_t a) {
    if (!kept[a]) kept[a] = add(glm::dvec3(m.vertices[a]), glm::dvec3(shade[a])) + 1;
    return kept[a] - 1;
  };
  auto crossing = [&](std::uint32_t a, std::uint32_t b) {
    const std::uint64_t key = std::uint64_t(std::min(a, b)) << 32 | std::max(a, b);
    if (auto it = cut.find(key); it != cut.end()) return it->second;
    const double t = facing[a] / (facing[a] - facing[b]);
    const glm::dvec3 x = glm::mix(glm::dvec3(m.vertices[a]), glm::dvec3(m.vertices[b]), t);
    const glm::dvec3 n = glm::mix(glm::dvec3(shade[a]), glm::dvec3(shade[b]), t);
    return cut[key] = add(x, n);
  };
  for (const auto& t : m.triangles) {
    if (std::max({facing[t[0]], facing[t[1]], facing[t[2]]}) < -band) continue;
    // The facing part of the triangle, a polygon of up to four corners (Sutherland-Hodgman
    // against n . v < 0), fanned from its first corner.
    std::array<std::uint32_t, 4> poly{};
    int corners = 0;
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[e], b = t[(e + 1) % 3];
      const bool in_a = facing[a] < 0, in_b = facing[b] < 0;
      if (in_a) poly[corners++] = vertex(a);
      if (in_a != in_b && corners < 4) poly[corners++] = crossing(a, b);
    }
    for (int k = 1; k + 1 < corners; ++k)
      out.mesh.triangles.push_back({poly[0], poly[k], poly[k + 1]});
  }
  out.normals.resize(normal.size());
  for (std::size_t k = 0; k < normal.size(); ++k) {
    const double l = glm::length(normal[k]);
    out.normals[k] = glm::vec3(l > 0 ? normal[k] / l : glm::dvec3(0, 0, 1));
  }
  return out;
}

Polygons underlay_of(const SampledSurface& s, const Camera& camera, const DiskParams& p, int object,
                     double behind) {
  // Only near the contour: a disk of radius S_all h seen at n . v covers an ellipse S_all h |n . v|
  // across, and its neighbours lie about h from it, so from |n . v| = 1 / (2 S_all) on they
  // overlap; the band reaches a fifth farther.
  FacingPart part = facing_part(s, camera, std::min(1.0, 0.6 / std::max(p.scale_all, 1e-6)));
  Polygons g;
  g.positions = std::move(part.mesh.vertices);
  g.triangles = std::move(part.mesh.triangles);
  g.normals = std::move(part.normals);
  shade_faces(g, light_direction(p, camera), p, object);
  for (auto& x : g.positions) x += glm::vec3(camera.view_direction(glm::dvec3(x)) * behind);
  return g;
}

ViewDisks classify(const Mesh& mesh, const Camera& camera, const Viewport& viewport,
                   const DiskParams& p, int object) {
  ViewDisks out;
  out.silhouette_width = static_cast<float>(p.silhouette_width);
  Polygons& g = out.polygons;
  const glm::dvec3 light = light_direction(p, camera);
  g.positions = mesh.vertices;
  g.normals = vertex_normals(mesh);
  g.triangles = mesh.triangles;
  shade_faces(g, light, p, object);

  const std::vector<std::uint8_t> front = front_facing(mesh, camera);
  const bool exact_edges = p.silhouettes && p.object_space_edges;
  DiskRaster raster;  // for the halftone disks' outline cut and the edges' visibility
  if (p.halftone || exact_edges) raster = rasterise(mesh, camera, visibility_viewport(viewport));
  const std::vector<float> inside = p.halftone ? distance_inside(raster) : std::vector<float>();
  // A dot of the shading's size at c (normal n) for a surface whose dots are `spacing` apart,
  // lifted toward the eye so that no point of its rim is behind the surface's plane.
  auto dot_at = [&](const glm::dvec3& c, const glm::dvec3& n, double spacing) {
    const double noise = p.noise_amount > 0 ? 1 + p.noise_amount * (2 * turbulence(c, p) - 1) : 1;
    double r = halftone_scale(glm::dot(n, light), p) * std::max(noise, 0.0) * p.scale_all * spacing;
    if (!(r > 0)) return;
    const glm::dvec3 v = camera.view_direction(c);  // unit, from the eye
    const double cos_tilt = std::abs(glm::dot(n, v));
    const double tan_tilt =
        std::sqrt(std::max(0.0, 1 - cos_tilt * cos_tilt)) / std::max(cos_tilt, 1e-9);
    // No dot reaches past the object's outline: where the midpoint lies nearer the outline
    // than the disk's radius, on screen, the radius is cut to that distance.
    double px = 0, py = 0, depth = 0;
    if (!project(camera, raster.viewport, c, px, py, depth)) return;
    const int i = std::clamp(int(std::floor(px)), 0, raster.viewport.width - 1);
    const int j = std::clamp(int(std::floor(py)), 0, raster.viewport.height - 1);
    const double room = inside[static_cast<std::size_t>(j) * raster.viewport.width + i] *
                        pixel_mm(camera, raster.viewport, depth);
    r = std::min(r, room);
    if (!(r > 0)) return;
    const double lift = r * std::min(tan_tilt, 3.0) + p.silhouette_shift * spacing;
    out.halftone.push_back({glm::vec3(c - v * lift), glm::vec3(-v), static_cast<float>(r),
                            p.halftone_colour, Pass::halftone, object});
  };
  if (p.halftone && !mesh.dot_sites.empty()) {
    // Blue-noise sites, one a triangle on average: each dot as large as a centroid's on a
    // triangle of the mean area, so the tone is the same.
    const double spacing =
        midpoint_spacing(mesh.area() / double(std::max<std::size_t>(mesh.triangles.size(), 1)));
    for (std::size_t k = 0; k < mesh.dot_sites.size(); ++k) {
      const glm::dvec3 c(mesh.dot_sites[k]), n(mesh.dot_normals[k]);
      if (glm::dot(n, camera.view_direction(c)) < 0) dot_at(c, n, spacing);  // facing the eye
    }
  } else if (p.halftone) {
    for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
      if (!front[k]) continue;
      double area = 0;
      const glm::dvec3 n = face_normal(mesh, mesh.triangles[k], &area);
      dot_at(centroid(mesh, mesh.triangles[k]), n, midpoint_spacing(area));
    }
  }

  if (!p.silhouettes) return out;            // no edges: glrender's second pass draws nothing
  const EdgeTable table = edge_table(mesh);  // one table for both
  g.adjacency = triangle_adjacency(mesh, table);
  // A smooth surface's (Mesh::smooth) silhouette is the contour of its vertex normals, and its
  // own edges only on one face. Other meshes keep the paper's edges: the faces are drawn flat,
  // and on a coarse mesh the contour runs inside the facets' outline.
  const bool contours = p.contours && mesh.smooth;
  MeshContour contour;
  if (contours) {
    // Only a boundary's quads (or a non-manifold edge's) are drawn: the others have their own
    // first vertex across them.
    for (std::size_t i = 0; i < table.ends.size(); ++i) {
      if (table.first[i + 1] - table.first[i] != 2) continue;
      for (std::uint32_t j = table.first[i]; j < table.first[i + 1]; ++j) {
        const auto x = static_cast<std::size_t>(table.faces[j]);
        const auto& t = mesh.triangles[x];
        for (int e = 0; e < 3; ++e)
          if (std::min(t[e], t[(e + 1) % 3]) == table.ends[i][0] &&
              std::max(t[e], t[(e + 1) % 3]) == table.ends[i][1])
            g.adjacency[x][2 * e + 1] = t[e];
      }
    }
    double length = 0;  // the mean edge length: the contour disks' least lift
    for (const auto& [a, b] : table.ends)
      length += glm::length(glm::dvec3(mesh.vertices[a]) - glm::dvec3(mesh.vertices[b]));
    length /= double(std::max<std::size_t>(1, table.ends.size()));
    contour = mesh_contour(mesh, outline_normals(mesh), camera, viewport, p.silhouette_width,
                           length, p.silhouette_colour, object);
    g.contour = std::move(contour.disks);
  }
  if (!exact_edges) return out;
  std::vector<std::array<std::uint32_t, 2>> edges;
  std::vector<std::array<std::int32_t, 2>> faces_of;
  silhouette_edges(table, front, edges, faces_of);
  if (contours) {  // the boundary edges only
    std::size_t kept = 0;
    for (std::size_t e = 0; e < edges.size(); ++e)
      if (faces_of[e][1] < 0) edges[kept] = edges[e], faces_of[kept++] = faces_of[e];
    edges.resize(kept);
    faces_of.resize(kept);
  }
  g.silhouette_edges = edges.size() + contour.segments.size();
  g.visible_edges = visible_edges(mesh, edges, faces_of, raster, camera);
  std::vector<std::array<std::int32_t, 2>> on(contour.faces.size());
  for (std::size_t k = 0; k < on.size(); ++k) on[k] = {contour.faces[k], -1};
  const std::vector<Segment> seen = visible_segments(contour.segments, on, raster, camera);
  g.visible_edges.insert(g.visible_edges.end(), seen.begin(), seen.end());
  return out;
}

std::vector<std::array<std::uint32_t, 6>> triangle_adjacency(const Mesh& mesh,
                                                             const EdgeTable& table) {
  // Each triangle's edges with its own third vertex (a boundary: no neighbour); then, for each
  // triangle on an edge a -> b, the third vertex of the first triangle (by index) that holds
  // the edge as b -> a, the one across it on a consistently wound surface. An edge of more than
  // two triangles so pairs each with one wound against it.
  std::vector<std::array<std::uint32_t, 6>> out(mesh.triangles.size());
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const auto& t = mesh.triangles[k];
    for (int e = 0; e < 3; ++e) out[k][2 * e] = t[e], out[k][2 * e + 1] = t[(e + 2) % 3];
  }
  // The local edge of triangle f that joins lo and hi, and whether it runs lo -> hi.
  auto local = [&](std::int32_t f, std::uint32_t lo, std::uint32_t hi, bool& forward) {
    const auto& t = mesh.triangles[static_cast<std::size_t>(f)];
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[e], b = t[(e + 1) % 3];
      if ((a == lo && b == hi) || (a == hi && b == lo)) {
        forward = a == lo;
        return e;
      }
    }
    return -1;
  };
  for (std::size_t i = 0; i < table.ends.size(); ++i) {
    const std::uint32_t begin = table.first[i], end = table.first[i + 1];
    if (end - begin < 2) continue;
    const auto [lo, hi] = table.ends[i];
    for (std::uint32_t x = begin; x < end; ++x) {
      bool fx = false;
      const int ex = local(table.faces[x], lo, hi, fx);
      if (ex < 0) continue;
      for (std::uint32_t y = begin; y < end; ++y) {
        bool fy = false;
        const int ey = local(table.faces[y], lo, hi, fy);
        if (y == x || ey < 0 || fy == fx) continue;
        // Across: the vertex of y's triangle after its edge, the one not on it.
        out[static_cast<std::size_t>(table.faces[x])][2 * ex + 1] =
            mesh.triangles[static_cast<std::size_t>(table.faces[y])][(ey + 2) % 3];
        break;
      }
    }
  }
  return out;
}

std::vector<std::array<std::uint32_t, 6>> triangle_adjacency(const Mesh& mesh) {
  return triangle_adjacency(mesh, edge_table(mesh));
}

ViewDisks classify_object(const PointSet& points, const Mesh& mesh, const Camera& camera,
                          const Viewport& viewport, const DiskParams& params, int object) {
  return mesh.triangles.empty() ? classify(points, camera, viewport, params, object)
                                : classify(mesh, camera, viewport, params, object);
}

}  // namespace fabrica
