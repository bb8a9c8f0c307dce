#include "fabrica/illustrate/disks.h"

#include "fabrica/illustrate/contours.h"
#include "fabrica/illustrate/polygons.h"
#include "fabrica/illustrate/shading.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/noise.hpp>
#include <glm/vector_relational.hpp>
#include <limits>
#include <stdexcept>

#include "fabrica/illustrate/memory.h"
#include "fabrica/illustrate/parallel.h"

namespace fabrica {

std::ostream& operator<<(std::ostream& os, const Disk& d) {
  static const char* passes[] = {"occluder", "silhouette", "halftone"};
  return os << "Disk{" << passes[static_cast<int>(d.pass)] << ", centre (" << d.centre.x << ", "
            << d.centre.y << ", " << d.centre.z << "), normal (" << d.normal.x << ", " << d.normal.y
            << ", " << d.normal.z << "), radius " << d.radius << ", object " << d.object << "}";
}

std::size_t ViewDisks::visible_silhouettes() const {
  return static_cast<std::size_t>(
      std::count(silhouette_visible.begin(), silhouette_visible.end(), 1));
}

std::size_t ViewDisks::occluder_count() const {
  return unmade.empty() ? occluders.size() : unmade.classes.occluders;
}
std::size_t ViewDisks::silhouette_count() const {
  return silhouettes.size() + (unmade.empty() ? 0 : unmade.classes.silhouettes);
}
std::size_t ViewDisks::halftone_count() const {
  return unmade.empty() ? halftone.size() : unmade.classes.halftones;
}

bool translucent(const ViewDisks& l) {
  if (!l.polygons.empty()) return !l.polygons.scale.empty() && l.polygons.scale[0].a < 1.0f;
  if (!l.unmade.empty()) return l.unmade.alpha < 1.0f;
  for (const Disk& d : l.occluders)
    if (d.colour.a < 1.0f) return true;
  return false;
}

glm::vec4 Polygons::colour(std::size_t k) const {
  if (scale.empty()) return {0, 0, 0, 1};
  const int n = static_cast<int>(scale.size());
  const int i =
      std::clamp(static_cast<int>(std::lround((diffuse[k] + 1.0) * 0.5 * (n - 1))), 0, n - 1);
  return tone[k] == 1.0f ? scale[i] : modulated(scale[i], tone[k]);
}

glm::vec4 Polygons::face_colour(std::size_t t) const {
  const auto& v = triangles[t];
  return (colour(v[0]) + colour(v[1]) + colour(v[2])) / 3.0f;
}

namespace {

// Eye-space projection onto the viewport: pixel coordinates (x right, y down) and depth along
// the view direction.
struct Projector {
  const Camera& cam;
  Viewport vp;
  glm::dvec3 eye, f, r, u;
  double tan_half = 0, half_h = 0;

  Projector(const Camera& c, const Viewport& v)
      : cam(c), vp(v), eye(c.eye), f(c.forward()), r(c.right()), u(c.image_up()) {
    tan_half = std::tan(0.5 * c.fov_deg * 3.14159265358979323846 / 180.0);
    half_h = 0.5 * c.height_mm;
  }
  bool perspective() const { return cam.projection == Projection::perspective; }
  // Returns false behind the eye.
  bool project(const glm::dvec3& p, double& px, double& py, double& depth) const {
    const glm::dvec3 d = p - eye;
    depth = glm::dot(d, f);
    double x = glm::dot(d, r), y = glm::dot(d, u);
    if (perspective()) {
      if (depth <= 1e-9) return false;
      x /= depth * tan_half * vp.aspect();
      y /= depth * tan_half;
    } else {
      x /= half_h * vp.aspect();
      y /= half_h;
    }
    px = 0.5 * (x + 1) * vp.width;
    py = 0.5 * (1 - y) * vp.height;
    return true;
  }
  glm::dvec3 unproject(double px, double py, double depth) const {
    const double x = 2 * px / vp.width - 1, y = 1 - 2 * py / vp.height;
    if (perspective())
      return eye + (f + r * (x * tan_half * vp.aspect()) + u * (y * tan_half)) * depth;
    return eye + f * depth + r * (x * half_h * vp.aspect()) + u * (y * half_h);
  }
  // The ray through the centre of pixel (i, j).
  void ray(int i, int j, glm::dvec3& origin, glm::dvec3& dir) const {
    const double x = 2 * (i + 0.5) / vp.width - 1, y = 1 - 2 * (j + 0.5) / vp.height;
    if (perspective()) {
      origin = eye;
      dir = glm::normalize(f + r * (x * tan_half * vp.aspect()) + u * (y * tan_half));
    } else {
      origin = eye + r * (x * half_h * vp.aspect()) + u * (y * half_h);
      dir = f;
    }
  }
};

// Visits the pixels whose centre's ray meets disk d, each with the depth along the view
// direction of the point where it does: hit(cell, depth). The disk's exact projection: along
// a row, the ray's point on the disk's plane moves linearly (orthographic) or as the ratio of
// two linear functions (perspective), so each pixel costs a few multiply-adds.
template <class Hit>
void scan_disk(const Disk& d, const Projector& pj, Hit&& hit) {
  const int w = pj.vp.width, h = pj.vp.height;
  const glm::dvec3 c(d.centre), n(d.normal);
  const double radius = d.radius, r2 = radius * radius;
  // The disk's bounding box on screen: exact extents in orthographic projection, the projected
  // corners of its bounding square in perspective.
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  if (!pj.perspective()) {
    double px = 0, py = 0, depth = 0;
    pj.project(c, px, py, depth);
    const double sx = pj.vp.width / (2 * pj.half_h * pj.vp.aspect()),
                 sy = pj.vp.height / (2 * pj.half_h);
    const double nr = glm::dot(n, pj.r), nu = glm::dot(n, pj.u);
    const double ex = radius * std::sqrt(std::max(0.0, 1 - nr * nr)) * sx,
                 ey = radius * std::sqrt(std::max(0.0, 1 - nu * nu)) * sy;
    x0 = px - ex, x1 = px + ex, y0 = py - ey, y1 = py + ey;
  } else {
    const glm::dvec3 a = glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0))
                                                            : glm::cross(n, glm::dvec3(0, 1, 0)));
    const glm::dvec3 b = glm::cross(n, a);
    x0 = y0 = 1e30, x1 = y1 = -1e30;
    for (int s = 0; s < 4; ++s) {
      const glm::dvec3 corner = c + radius * ((s & 1 ? 1.0 : -1.0) * a + (s & 2 ? 1.0 : -1.0) * b);
      double px = 0, py = 0, depth = 0;
      if (!pj.project(corner, px, py, depth)) return;  // reaches behind the eye
      x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
    }
  }
  if (!(x1 >= 0 && y1 >= 0 && x0 < w && y0 < h)) return;  // off the viewport (or NaN)
  // Clamped before the casts: a corner just in front of a perspective eye lands far off.
  const int i0 = int(std::max(0.0, std::floor(x0))), i1 = int(std::min(w - 1.0, std::ceil(x1)));
  const int j0 = int(std::max(0.0, std::floor(y0))), j1 = int(std::min(h - 1.0, std::ceil(y1)));
  // Pixel (i, j)'s centre as screen coordinates X = kx i + bx, Y = ky j + by (millimetres on
  // the image plane at unit distance in perspective, on the film in orthographic).
  const double aspect = pj.vp.aspect();
  const double span_x = pj.perspective() ? pj.tan_half * aspect : pj.half_h * aspect,
               span_y = pj.perspective() ? pj.tan_half : pj.half_h;
  const double kx = 2 * span_x / w, bx = (1.0 / w - 1) * span_x;
  const double ky = -2 * span_y / h, by = (1 - 1.0 / h) * span_y;
  const glm::dvec3 to_c = c - pj.eye;
  const double nr = glm::dot(n, pj.r), nu = glm::dot(n, pj.u), nf = glm::dot(n, pj.f);
  const double nc = glm::dot(n, to_c);

  if (pj.perspective()) {
    // The ray eye + s D, D = f + X r + Y u (D . f = 1: s is the depth), meets the plane at
    // s = (n . (c - eye)) / (n . D); along a row, D and n . D grow by fixed steps.
    const glm::dvec3 dD = kx * pj.r;
    const double dden = kx * nr;
    for (int j = j0; j <= j1; ++j) {
      const double Y = ky * j + by, X0 = kx * i0 + bx;
      glm::dvec3 D = pj.f + X0 * pj.r + Y * pj.u;
      double den = nf + X0 * nr + Y * nu;
      const std::size_t row = static_cast<std::size_t>(j) * w;
      for (int i = i0; i <= i1; ++i, D += dD, den += dden) {
        if (den * den < 1e-24 * glm::dot(D, D)) continue;  // along the plane
        const double t = nc / den;
        const glm::dvec3 e = D * t - to_c;
        if (glm::dot(e, e) > r2 || !(t > 0)) continue;
        hit(row + static_cast<std::size_t>(i), static_cast<float>(t));
      }
    }
    return;
  }
  // The ray o + t f, o = eye + X r + Y u (t is the depth), meets the plane at
  // t = (n . (c - eye) - X n . r - Y n . u) / (n . f): t and the point's offset from the centre
  // grow by fixed steps along a row.
  if (std::abs(nf) < 1e-12) return;  // edge-on: no pixel centre's ray meets it
  const double inv = 1 / nf, dt = -kx * nr * inv;
  const glm::dvec3 de = kx * pj.r + dt * pj.f;
  for (int j = j0; j <= j1; ++j) {
    const double Y = ky * j + by, X0 = kx * i0 + bx;
    double t = (nc - X0 * nr - Y * nu) * inv;
    glm::dvec3 e = X0 * pj.r + Y * pj.u + t * pj.f - to_c;
    const std::size_t row = static_cast<std::size_t>(j) * w;
    for (int i = i0; i <= i1; ++i, t += dt, e += de)
      if (glm::dot(e, e) <= r2 && t > 0)
        hit(row + static_cast<std::size_t>(i), static_cast<float>(t));
  }
}

// The nearest disk per pixel, each disk rasterised exactly: a pixel is covered where the ray
// through its centre meets the disk. On ties the first disk keeps the pixel.
void rasterise_into(DiskRaster& out, const std::vector<const Disk*>& disks, const Projector& pj) {
  out.viewport = pj.vp;
  out.depth.assign(static_cast<std::size_t>(pj.vp.width) * pj.vp.height,
                   std::numeric_limits<float>::infinity());
  out.index.assign(out.depth.size(), -1);
  for (std::size_t k = 0; k < disks.size(); ++k)
    scan_disk(*disks[k], pj, [&](std::size_t cell, float depth) {
      if (depth < out.depth[cell])
        out.depth[cell] = depth, out.index[cell] = static_cast<std::int32_t>(k);
    });
}

// The nearest depth per pixel of `count` disks, disk(k) the k-th (as rasterise_into() finds it),
// on every core: each worker rasterises pieces of the disks into its own buffer, and the buffers
// are merged.
template <class At>
std::vector<float> nearest_depth(std::size_t count, At&& disk, const Projector& pj) {
  const std::size_t cells = static_cast<std::size_t>(pj.vp.width) * pj.vp.height;
  constexpr std::size_t kPiece = 16384;
  const std::size_t pieces = (count + kPiece - 1) / kPiece;
  // Each worker its own buffer: as many as 512 MB of them hold (one at least).
  const std::size_t fit = (std::size_t{512} << 20) / (cells * sizeof(float) + 1);
  const int workers = std::min(detail::worker_count(0, pieces),
                               static_cast<int>(std::clamp<std::size_t>(fit, 1, 1024)));
  std::vector<std::vector<float>> depth(std::max(1, workers));
  auto buffer = [&](int w) -> std::vector<float>& {
    if (depth[w].empty()) {
      depth[w] = detail::huge_vector<float>(cells);
      std::fill(depth[w].begin(), depth[w].end(), std::numeric_limits<float>::infinity());
    }
    return depth[w];
  };
  buffer(0);
  detail::parallel_pieces(pieces, workers, [&](std::size_t k, int w) {
    std::vector<float>& z = buffer(w);
    const std::size_t end = std::min(count, (k + 1) * kPiece);
    for (std::size_t q = k * kPiece; q < end; ++q)
      scan_disk(disk(q), pj, [&](std::size_t cell, float d) { z[cell] = std::min(z[cell], d); });
  });
  for (std::size_t w = 1; w < depth.size(); ++w)
    if (!depth[w].empty())
      for (std::size_t c = 0; c < cells; ++c) depth[0][c] = std::min(depth[0][c], depth[w][c]);
  return std::move(depth[0]);
}

// Millimetres a pixel spans at `depth` (on the film in orthographic projection).
double mm_per_pixel(const Projector& pj, double depth) {
  return (pj.perspective() ? 2 * depth * pj.tan_half : 2 * pj.half_h) / pj.vp.height;
}

}  // namespace

DiskRaster rasterise(const std::vector<const Disk*>& disks, const Camera& camera,
                     const Viewport& viewport) {
  DiskRaster out;
  rasterise_into(out, disks, Projector(camera, viewport));
  return out;
}

std::vector<float> nearest_depth(const std::vector<const Disk*>& disks, const Camera& camera,
                                 const Viewport& viewport) {
  return nearest_depth(
      disks.size(), [&](std::size_t k) -> const Disk& { return *disks[k]; },
      Projector(camera, viewport));
}

namespace {

// A disk's ellipse on screen as glrender's silhouette shader finds it: the centre, the images
// ja, jb of the disk's two radii, and from them the semi-axes and the major axis's direction.
struct PenEllipse {
  glm::dvec2 centre, e1{1, 0}, e2{0, 1};
  double major = 0, minor = 0;
  PenEllipse(glm::dvec2 c, glm::dvec2 ja, glm::dvec2 jb) : centre(c) {
    const double sxx = ja.x * ja.x + jb.x * jb.x, sxy = ja.x * ja.y + jb.x * jb.y,
                 syy = ja.y * ja.y + jb.y * jb.y;
    const double mid = 0.5 * (sxx + syy),
                 disc = std::sqrt(std::max(mid * mid - (sxx * syy - sxy * sxy), 0.0));
    const double l1 = mid + disc, l2 = std::max(mid - disc, 0.0);
    if (std::abs(sxy) > 1e-9 * l1)
      e1 = glm::normalize(glm::dvec2(l1 - syy, sxy));
    else
      e1 = sxx >= syy ? glm::dvec2(1, 0) : glm::dvec2(0, 1);
    e2 = glm::dvec2(-e1.y, e1.x);
    major = std::sqrt(l1);
    minor = std::sqrt(l2);
    if (minor >= 0.05) {
      inv = glm::dvec2(1 / major, 1 / minor);
      evolute = glm::dvec2((l1 - l2) / major, (l2 - l1) / minor);
    }
  }
  glm::dvec2 inv{0}, evolute{0};  // 1 / the semi-axes; (a^2 - b^2) / a and (b^2 - a^2) / b
  // The distance from a point (along e1, e2 from the centre) to the ellipse, zero inside, and
  // the ellipse's point nearest it in the first quadrant (`foot`): the shader's few steps of the
  // curvature-based iteration, and a segment where the ellipse is too thin to iterate on.
  double distance(glm::dvec2 local, glm::dvec2& foot) const {
    const glm::dvec2 p = glm::abs(local);
    const double a = major, b = minor;
    foot = p;
    if (b < 0.05) {
      foot = glm::dvec2(std::min(p.x, a), 0.0);
      return glm::length(glm::dvec2(std::max(p.x - a, 0.0), p.y));
    }
    const glm::dvec2 u = p * inv;
    if (u.x * u.x + u.y * u.y <= 1.0) return 0.0;
    double tx = 0.70710678118654752, ty = 0.70710678118654752;
    for (int k = 0; k < 4; ++k) {
      const glm::dvec2 ev(evolute.x * tx * tx * tx, evolute.y * ty * ty * ty);
      const glm::dvec2 r = glm::dvec2(a * tx, b * ty) - ev, q = p - ev;
      glm::dvec2 t = glm::clamp((q * (glm::length(r) / glm::length(q)) + ev) * inv, 0.0, 1.0);
      t /= glm::length(t);
      tx = t.x;
      ty = t.y;
    }
    foot = glm::dvec2(a * tx, b * ty);
    return glm::distance(p, foot);
  }
};

}  // namespace

std::vector<std::uint8_t> shown_pixels(const std::vector<const Disk*>& disks, const Camera& camera,
                                       const Viewport& viewport, const std::vector<float>& front,
                                       double pen_px, std::vector<std::uint8_t>* shows) {
  const Projector pj(camera, viewport);
  const int w = viewport.width, h = viewport.height;
  std::vector<std::uint8_t> shown(static_cast<std::size_t>(w) * h, 0);
  if (front.size() != shown.size())
    throw std::invalid_argument("shown_pixels: the front depth is not the viewport's size");
  // glrender's LEQUAL, with room for the float depth of two triangles in one plane.
  if (shows) shows->assign(disks.size(), 0);
  std::uint8_t* disk_shows = nullptr;  // the current disk's entry in `shows`
  auto mark = [&](std::size_t cell, double depth) {
    const double f = front[cell];
    const bool in_front = depth <= f + 1e-5 * std::abs(f) + 1e-4;
    shown[cell] = std::max<std::uint8_t>(shown[cell], in_front ? 2 : 1);
    if (disk_shows) *disk_shows = std::max<std::uint8_t>(*disk_shows, in_front ? 2 : 1);
  };
  // The ray through pixel position (x, y): origin + x origin_x + y origin_y, along
  // dir + x dir_x + y dir_y.
  struct {
    glm::dvec3 origin{0}, origin_x{0}, origin_y{0}, dir{0}, dir_x{0}, dir_y{0};
  } ray;
  if (pj.perspective()) {
    ray.origin = pj.eye;
    ray.dir = pj.unproject(0, 0, 1) - pj.eye;
    ray.dir_x = pj.unproject(1, 0, 1) - pj.eye - ray.dir;
    ray.dir_y = pj.unproject(0, 1, 1) - pj.eye - ray.dir;
  } else {
    ray.origin = pj.unproject(0, 0, 0);
    ray.origin_x = pj.unproject(1, 0, 0) - ray.origin;
    ray.origin_y = pj.unproject(0, 1, 0) - ray.origin;
    ray.dir = pj.f;
  }
  for (std::size_t k = 0; k < disks.size(); ++k) {
    const Disk* d = disks[k];
    if (shows) disk_shows = &(*shows)[k];
    const glm::dvec3 c(d->centre), n(d->normal);
    double px = 0, py = 0, depth = 0;
    if (!pj.project(c, px, py, depth)) continue;
    const double mm = mm_per_pixel(pj, depth);
    if (pen_px <= 0) {
      Disk grown = *d;
      grown.radius = static_cast<float>(d->radius + kShownGrowPx * mm);
      scan_disk(grown, pj, [&](std::size_t cell, float z) { mark(cell, z); });
      continue;
    }
    // A pen: glrender's silhouette shader (glrender/src/offscreen.cpp) at each pixel centre.
    // The disk's ellipse on screen, its principal axes, and the pixels within half the pen (and
    // the growth) of it, each at the shader's depth: the disk's plane where the pixel's ray
    // meets the disk, the rim point the pen is on in the widening, the disk's point nearest the
    // eye where the ellipse is thinner than the pen.
    const double radius = d->radius;
    if (!std::isfinite(radius / mm)) continue;  // at a perspective eye
    const glm::dvec3 a = glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0))
                                                            : glm::cross(n, glm::dvec3(0, 1, 0)));
    const glm::dvec3 b = glm::cross(n, a);
    glm::dvec2 at[4];
    bool in_front = true;
    for (int m = 0; m < 4 && in_front; ++m) {
      double z = 0;
      const glm::dvec3 q = c + (m < 2 ? a : b) * (m % 2 ? -radius : radius);
      in_front = pj.project(q, at[m].x, at[m].y, z);
    }
    if (!in_front) continue;
    const PenEllipse e(glm::dvec2(px, py), 0.5 * (at[0] - at[1]), 0.5 * (at[2] - at[3]));
    const double half = 0.5 * pen_px, reach = half + kShownGrowPx;
    const double ex = std::abs(e.e1.x) * (e.major + reach) + std::abs(e.e1.y) * (e.minor + reach),
                 ey = std::abs(e.e1.y) * (e.major + reach) + std::abs(e.e1.x) * (e.minor + reach);
    if (!(px + ex >= 0 && py + ey >= 0 && px - ex <= w && py - ey <= h)) continue;
    // Clamped before the casts (a disk just in front of a perspective eye is huge on screen).
    const int i0 = int(std::max(0.0, std::floor(px - ex))), i1 = int(std::min(w - 1.0, px + ex));
    const int j0 = int(std::max(0.0, std::floor(py - ey))), j1 = int(std::min(h - 1.0, py + ey));
    // The point where the ray through pixel position (x, y) meets the disk's plane.
    auto on_plane = [&](double x, double y, glm::dvec3& q) {
      const glm::dvec3 o = ray.origin + x * ray.origin_x + y * ray.origin_y,
                       dir = ray.dir + x * ray.dir_x + y * ray.dir_y;
      const double den = glm::dot(n, dir);
      if (std::abs(den) <= 1e-6 * glm::length(dir)) return false;
      q = o + dir * (glm::dot(n, c - o) / den);
      return true;
    };
    // The disk's point nearest the eye (for an ellipse thinner than the pen).
    const glm::dvec3 toward = pj.perspective() ? glm::normalize(pj.eye - c) : -pj.f;
    const glm::dvec3 slope = toward - n * glm::dot(n, toward);
    const double slope_len = glm::length(slope);
    const glm::dvec3 nearest_to_eye = slope_len > 1e-6 ? c + slope * (radius / slope_len) : c;
    const bool thin = e.minor < half;
    const double grown_a = 1 / ((e.major + reach) * (e.major + reach)),
                 grown_b = 1 / ((e.minor + reach) * (e.minor + reach));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double x = i + 0.5, y = j + 0.5;
        const glm::dvec2 local(glm::dot(glm::dvec2(x, y) - e.centre, e.e1),
                               glm::dot(glm::dvec2(x, y) - e.centre, e.e2));
        // Beyond the pen's rectangle along the ellipse's axes (the screen's box round it is
        // mostly that for a tilted line).
        if (std::abs(local.x) > e.major + reach || std::abs(local.y) > e.minor + reach) continue;
        // Within the ellipse of semi-axes grown by `reach`, which the pen holds: covered, and
        // where the ellipse is thinner than the pen the rim point is not needed.
        glm::dvec2 foot{0};
        const bool held = local.x * local.x * grown_a + local.y * local.y * grown_b <= 1;
        if (!(held && thin) && e.distance(local, foot) > reach) continue;
        glm::dvec3 q;
        if (!on_plane(x, y, q) || glm::distance(q, c) > radius) {
          const glm::dvec2 rim = e.centre + std::copysign(foot.x, local.x) * e.e1 +
                                 std::copysign(foot.y, local.y) * e.e2;
          if (thin || !on_plane(rim.x, rim.y, q)) {
            q = nearest_to_eye;
          } else if (const double l = glm::distance(q, c); l > radius) {
            q = c + (q - c) * (radius / l);
          }
        }
        mark(static_cast<std::size_t>(j) * w + i, glm::dot(q - pj.eye, pj.f));
      }
  }
  return shown;
}

std::vector<std::vector<glm::dvec2>> mask_outlines(const std::vector<std::uint8_t>& mask,
                                                   std::uint8_t value, const Viewport& raster,
                                                   double sx, double sy) {
  const int w = raster.width, h = raster.height;
  if (mask.size() != static_cast<std::size_t>(w) * h)
    throw std::invalid_argument("mask_outlines: the mask is not the raster's size");
  auto in = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < w && j < h &&
           mask[static_cast<std::size_t>(j) * w + static_cast<std::size_t>(i)] == value;
  };
  // The top edges walked along, so that each loop is traced once (every loop has one).
  std::vector<bool> walked(mask.size(), false);
  std::vector<std::vector<glm::dvec2>> out;
  std::vector<glm::ivec2> mids;  // twice the edge midpoints, in pixels
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      if (!in(i, j) || in(i, j - 1) || walked[static_cast<std::size_t>(j) * w + i]) continue;
      // From the top-left corner of pixel (i, j) eastward, the pixels inside on the right.
      glm::ivec2 v(i, j), d(1, 0);
      const glm::ivec2 v0 = v;
      mids.clear();
      do {
        if (d == glm::ivec2(1, 0)) walked[static_cast<std::size_t>(v.y) * w + v.x] = true;
        mids.push_back(2 * v + d);
        v += d;
        // The two pixels ahead, right and left of the way on (pixel (x, y) spans x .. x + 1).
        const glm::ivec2 r(-d.y, d.x);
        const glm::ivec2 ahead_r = (2 * v + d + r - 1) / 2, ahead_l = (2 * v + d - r - 1) / 2;
        if (!in(ahead_r.x, ahead_r.y))
          d = r;  // round the inside
        else if (in(ahead_l.x, ahead_l.y))
          d = -r;
      } while (v != v0 || d != glm::ivec2(1, 0));
      std::vector<glm::dvec2> loop;
      const std::size_t n = mids.size();
      for (std::size_t k = 0; k < n; ++k) {
        const glm::ivec2 a = mids[(k + n - 1) % n], b = mids[k], c = mids[(k + 1) % n];
        if (b - a != c - b) loop.emplace_back(0.5 * b.x * sx, 0.5 * b.y * sy);
      }
      out.push_back(std::move(loop));
    }
  return out;
}

bool project(const Camera& camera, const Viewport& viewport, const glm::dvec3& point, double& x,
             double& y, double& depth) {
  return Projector(camera, viewport).project(point, x, y, depth);
}

glm::dvec3 unproject(const Camera& camera, const Viewport& viewport, double x, double y,
                     double depth) {
  return Projector(camera, viewport).unproject(x, y, depth);
}

Viewport visibility_viewport(const Viewport& viewport) {
  Viewport raster = viewport;
  if (const int side = std::max(viewport.width, viewport.height); side > kVisibilityRaster) {
    const double s = double(kVisibilityRaster) / side;
    raster = {std::max(1, int(std::lround(viewport.width * s))),
              std::max(1, int(std::lround(viewport.height * s)))};
  }
  return raster;
}

namespace {

// The points are classified, and their disks made, in pieces of this many, one worker a piece.
constexpr std::size_t kPiece = 32768;

// Whether culling applies (DiskParams::cull_back_faces): the rays must start outside the
// surfaces: a perspective eye outside their bounds; an orthographic one's plane (where the rays
// start, and glrender's near plane) in front of all of them, or a cut-open object would show its
// inside, which is its back faces.
bool culls(const PointSet& points, const Camera& camera, const DiskParams& p) {
  if (!p.cull_back_faces || !points.closed) return false;
  const Bounds b = points.bounds();
  const glm::dvec3 e(camera.eye);
  if (camera.projection == Projection::orthographic) {
    const glm::dvec3 forward = camera.forward();
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner(k & 1 ? b.hi.x : b.lo.x, k & 2 ? b.hi.y : b.lo.y,
                              k & 4 ? b.hi.z : b.lo.z);
      if (!(glm::dot(corner - e, forward) > 0)) return false;
    }
    return true;
  }
  return glm::any(glm::lessThan(e, glm::dvec3(b.lo))) ||
         glm::any(glm::greaterThan(e, glm::dvec3(b.hi)));
}

// One piece's loop of classify_points(): orthographic (one view direction) or perspective, with
// Perlin noise or without. The dot products are glm::dot, as the plain loops' are.
template <bool kOrtho, bool kNoisy>
std::array<std::size_t, 4> classify_piece(const PointSet& points, std::size_t begin,
                                          std::size_t end, const Camera& camera,
                                          const DiskParams& p, const glm::dvec3& light, bool cull,
                                          PointClasses& out) {
  const glm::dvec3 forward = camera.forward(), eye = camera.eye;
  const double threshold = p.silhouettes ? p.silhouette_threshold : -1;
  const bool contour = p.silhouettes && p.contours && points.surface;
  const double hidden = cull ? std::max(kHiddenFacing, p.silhouette_threshold)
                             : std::numeric_limits<double>::infinity();
  const double h = points.spacing > 0 ? points.spacing : 1.0;
  std::uint8_t* set = out.set.data();
  float* radius = p.halftone ? out.halftone.data() : nullptr;
  double* tone = kNoisy ? out.tone.data() : nullptr;
  std::array<std::size_t, 4> c = {0, 0, 0, 0};
  for (std::size_t q = begin; q < end; ++q) {
    const glm::vec3 xf = points.positions[q];
    const glm::dvec3 nrm(points.normals[q]);
    double nv;
    if constexpr (kOrtho) {
      nv = glm::dot(nrm, forward);
    } else {  // Camera::view_direction()
      const glm::dvec3 d = glm::dvec3(xf) - eye;
      const double l = glm::length(d);
      nv = glm::dot(nrm, l > 0 ? d / l : forward);
    }
    std::uint8_t s;
    if (std::abs(nv) <= threshold && !contour) {
      s = PointClasses::silhouette;
    } else if (nv > hidden) {
      s = PointClasses::hidden;
    } else {
      s = PointClasses::occluder;
      double f = 1;
      if constexpr (kNoisy) {
        f = 1 + p.noise_amount * (2 * turbulence(glm::dvec3(xf), p) - 1);
        tone[q] = f;
      }
      // Along the contour too: the dots are round and shrink with |n . v| (halftone_dot()), so
      // the tone runs on to the line. (Drawn in the surface's plane, the band that would have
      // been silhouette points had none: its dots, seen edge-on, drew a black seam inside it.)
      if (radius) {
        double scale = halftone_scale(glm::dot(nrm, light), p);
        if constexpr (kNoisy) scale *= std::max(f, 0.0);
        radius[q] = static_cast<float>(scale * h);
        if (scale > 0) s = PointClasses::occluder_halftone;
      }
    }
    set[q] = s;
    ++c[s];
  }
  return c;
}

}  // namespace

void classify_points(const PointSet& points, const Camera& camera, const DiskParams& p,
                     PointClasses& out) {
  const std::size_t n = points.size(), pieces = (n + kPiece - 1) / kPiece;
  const glm::dvec3 light = light_direction(p, camera);
  const bool noisy = p.noise_amount > 0, cull = culls(points, camera, p);
  const bool ortho = camera.projection == Projection::orthographic;
  // Storage kept from an earlier call is written once; new storage is also zeroed first, in huge
  // pages (a first call at 1M points: 16 ms in 4 kB pages, most of it page faults).
  auto fit = [n](auto& v, bool wanted) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if (!wanted)
      v.clear();
    else if (v.capacity() < n)
      v = detail::huge_vector<T>(n);
    else
      v.resize(n);
  };
  fit(out.set, true);
  fit(out.halftone, p.halftone);
  fit(out.tone, noisy);
  std::vector<std::array<std::size_t, 4>> count(pieces);
  auto piece = [&](std::size_t k, int) {
    const std::size_t begin = k * kPiece, end = std::min(n, begin + kPiece);
    auto run = [&](auto fn) { count[k] = fn(points, begin, end, camera, p, light, cull, out); };
    if (ortho)
      noisy ? run(classify_piece<true, true>) : run(classify_piece<true, false>);
    else
      noisy ? run(classify_piece<false, true>) : run(classify_piece<false, false>);
  };
  // One thread for few points: starting another costs more than the work.
  detail::parallel_pieces(pieces, pieces > 2 ? 0 : 1, piece);
  std::array<std::size_t, 4> total = {0, 0, 0, 0};
  for (const auto& c : count)
    for (int s = 0; s < 4; ++s) total[s] += c[s];
  out.silhouettes = total[PointClasses::silhouette];
  out.halftones = total[PointClasses::occluder_halftone];
  out.occluders = total[PointClasses::occluder] + out.halftones;
  out.culled = total[PointClasses::hidden];
}

HalftoneDot halftone_dot(const glm::dvec3& normal, const glm::dvec3& ray, float radius) {
  const double c = std::min(1.0, std::abs(glm::dot(normal, ray)));
  const double tan_tilt = std::sqrt(std::max(0.0, 1 - c * c)) / std::max(c, 1e-9);
  HalftoneDot dot;
  dot.normal = glm::vec3(-ray);
  dot.radius = static_cast<float>(radius * std::sqrt(c));
  dot.lift = dot.radius * std::min(tan_tilt, 3.0);
  return dot;
}

ViewDisks disks_of(const PointClasses& cls, const PointSet& points, const Camera& camera,
                   const DiskParams& p, int object) {
  ViewDisks out;
  out.silhouette_width = static_cast<float>(p.silhouette_width);
  out.culled = cls.culled;
  const std::size_t n = points.size(), pieces = (n + kPiece - 1) / kPiece;
  if (cls.set.size() != n)
    throw std::invalid_argument("disks_of: the classes are of another point set");
  const glm::dvec3 light = light_direction(p, camera);
  const double h = points.spacing > 0 ? points.spacing : 1.0;
  const float occluder_radius = static_cast<float>(p.scale_all * h);
  const float silhouette_radius = static_cast<float>(p.scale_silhouette * p.scale_all * h);
  const Shader shade(p, true);
  const bool noisy = !cls.tone.empty();
  // Each piece's first disk of each set: the disks of the pieces before it.
  std::vector<std::array<std::size_t, 3>> first(pieces + 1, {0, 0, 0});
  detail::parallel_pieces(pieces, pieces > 2 ? 0 : 1, [&](std::size_t k, int) {
    std::array<std::size_t, 3> c = {0, 0, 0};
    for (std::size_t q = k * kPiece; q < std::min(n, (k + 1) * kPiece); ++q) {
      const std::uint8_t s = cls.set[q];
      c[0] += s == PointClasses::silhouette;
      c[1] += s == PointClasses::occluder || s == PointClasses::occluder_halftone;
      c[2] += s == PointClasses::occluder_halftone;
    }
    first[k + 1] = c;
  });
  for (std::size_t k = 1; k <= pieces; ++k)
    for (int s = 0; s < 3; ++s) first[k][s] += first[k - 1][s];
  out.silhouettes = detail::huge_vector<Disk>(first[pieces][0]);
  out.occluders = detail::huge_vector<Disk>(first[pieces][1]);
  out.halftone = detail::huge_vector<Disk>(first[pieces][2]);
  detail::parallel_pieces(pieces, pieces > 2 ? 0 : 1, [&](std::size_t k, int) {
    Disk* sil = out.silhouettes.data() + first[k][0];
    Disk* occ = out.occluders.data() + first[k][1];
    Disk* ht = out.halftone.data() + first[k][2];
    for (std::size_t q = k * kPiece; q < std::min(n, (k + 1) * kPiece); ++q) {
      const std::uint8_t s = cls.set[q];
      if (s == PointClasses::hidden) continue;
      const glm::dvec3 x(points.positions[q]), nrm(points.normals[q]);
      if (s == PointClasses::silhouette) {
        *sil++ = {glm::vec3(x + nrm * (p.silhouette_shift * h)),
                  glm::vec3(nrm),
                  silhouette_radius,
                  p.silhouette_colour,
                  Pass::silhouette,
                  object};
        continue;
      }
      const double f = noisy ? cls.tone[q] : 1;
      glm::vec4 colour = shade(glm::dot(nrm, light));
      if (f != 1) colour = modulated(colour, f);
      *occ++ = {glm::vec3(x), glm::vec3(nrm), occluder_radius, colour, Pass::occluder, object};
      if (s == PointClasses::occluder_halftone) {
        // A round dot facing the eye, as a pen stipples (halftone_dot()); off the occluder's
        // plane, as the silhouettes are, and toward the eye, in front of the neighbours'
        // occluders.
        const HalftoneDot dot = halftone_dot(nrm, camera.view_direction(x), cls.halftone[q]);
        *ht++ = {glm::vec3(x + nrm * (p.silhouette_shift * h) -
                           camera.view_direction(x) * (p.halftone_bias * h + dot.lift)),
                 dot.normal,
                 dot.radius,
                 p.halftone_colour,
                 Pass::halftone,
                 object};
      }
    }
  });
  return out;
}

ViewDisks classify(const PointSet& points, const Camera& camera, const Viewport& viewport,
                   const DiskParams& p, int object) {
  const double h = points.spacing > 0 ? points.spacing : 1.0;
  // Along the surface's contour: no point is a silhouette point then.
  const bool contour = p.silhouettes && p.contours && points.surface;
  // The rim's tangent occluders stand up to their radius in front of it.
  auto contour_of = [&] {
    return contour_disks(*points.surface, camera, viewport, p.silhouette_width, p.scale_all * h,
                         p.silhouette_colour, object);
  };
  if (!p.make_disks) {
    ViewDisks out;
    out.silhouette_width = static_cast<float>(p.silhouette_width);
    PointDisks& u = out.unmade;
    classify_points(points, camera, p, u.classes);
    out.culled = u.classes.culled;
    u.points = &points;
    u.object = object;
    u.occluder_radius = static_cast<float>(p.scale_all * h);
    u.silhouette_radius = static_cast<float>(p.scale_silhouette * p.scale_all * h);
    u.shift = static_cast<float>(p.silhouette_shift * h);
    u.bias = static_cast<float>(p.halftone_bias * h);
    u.silhouette_colour = p.silhouette_colour;
    u.halftone_colour = p.halftone_colour;
    u.light = glm::vec3(light_direction(p, camera));
    u.shading = p.shading;
    u.diffuse = glm::vec3(linear(p.object_colour));
    u.ambient = static_cast<float>(p.ambient);
    u.alpha = p.object_colour.a;
    u.scale = shading_scale(p, kUnmadeLevels);
    if (contour) {
      out.silhouettes = contour_of();
      out.clip = points.surface;
      if (p.object_colour.a >= 1)
        out.underlay = underlay_of(*points.surface, camera, p, object, u.occluder_radius);
    }
    return out;
  }
  PointClasses classes;
  classify_points(points, camera, p, classes);
  ViewDisks out = disks_of(classes, points, camera, p, object);
  if (contour) {
    out.silhouettes = contour_of();
    out.clip = points.surface;
    if (p.object_colour.a >= 1)
      out.underlay = underlay_of(*points.surface, camera, p, object, p.scale_all * h);
  }
  classes = {};
  const float occluder_radius = static_cast<float>(p.scale_all * h);
  if (!p.silhouette_visibility) return out;
  // A silhouette disk is visible when its centre is not behind the nearest occluder there.
  // Rasterised at most kVisibilityRaster pixels a side: the flags are per disk, and a finer
  // raster would only cost time at print sizes.
  const Viewport raster = visibility_viewport(viewport);
  const Projector pj(camera, raster);
  const std::vector<float> depth = nearest_depth(
      out.occluders.size(), [&](std::size_t k) -> const Disk& { return out.occluders[k]; }, pj);
  out.silhouette_visible.assign(out.silhouettes.size(), 0);
  // Near the rim, the tangent disks of the silhouette's own surface overlap it in depth by about
  // a disk radius; only an occluder more than two radii nearer hides it (a surface that close
  // behind is the same surface, at the sampling's resolution).
  const double tolerance = 2.0 * occluder_radius;
  for (std::size_t k = 0; k < out.silhouettes.size(); ++k) {
    double px = 0, py = 0, d = 0;
    if (!pj.project(glm::dvec3(out.silhouettes[k].centre), px, py, d)) continue;
    if (!(px >= 0 && py >= 0 && px < raster.width && py < raster.height)) continue;
    const int i = int(px), j = int(py);
    out.silhouette_visible[k] =
        d <= depth[static_cast<std::size_t>(j) * raster.width + i] + tolerance;
  }
  return out;
}

}  // namespace fabrica
