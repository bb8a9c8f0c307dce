#include "fabrica/illustrate/disks.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/noise.hpp>
#include <glm/vector_relational.hpp>
#include <limits>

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

namespace {
double to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double to_srgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}
glm::dvec3 linear(const glm::vec4& c) { return {to_linear(c.r), to_linear(c.g), to_linear(c.b)}; }
// An sRGB colour with its linear value scaled by f.
glm::vec4 modulated(const glm::vec4& c, double f) {
  const glm::dvec3 l = linear(c) * f;
  return {static_cast<float>(to_srgb(l.x)), static_cast<float>(to_srgb(l.y)),
          static_cast<float>(to_srgb(l.z)), c.a};
}
}  // namespace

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

glm::vec4 shaded_colour(double diffuse, const DiskParams& p) {
  if (p.shading == Shading::flat) return p.object_colour;
  const glm::dvec3 kd = linear(p.object_colour);
  const int n = std::max(2, p.levels);
  const double lit = std::clamp(diffuse, 0.0, 1.0);
  glm::dvec3 c;
  switch (p.shading) {
    case Shading::standard:
      c = kd * (p.ambient + (1 - p.ambient) * lit);
      break;
    case Shading::discrete: {
      const double level = std::min(n - 1.0, std::floor(lit * n)) / (n - 1);
      c = kd * (p.ambient + (1 - p.ambient) * level);
      break;
    }
    default: {  // cool_warm
      const double t = std::clamp((1 + diffuse) / 2, 0.0, 1.0);
      const double s = std::min(n - 1.0, std::floor(t * n)) / (n - 1);
      const glm::dvec3 cool = linear(p.cool) + p.gooch_alpha * kd,
                       warm = linear(p.warm) + p.gooch_beta * kd;
      c = p.blend * glm::mix(cool, warm, s) + (1 - p.blend) * (kd * s);
      break;
    }
  }
  return {static_cast<float>(to_srgb(c.x)), static_cast<float>(to_srgb(c.y)),
          static_cast<float>(to_srgb(c.z)), p.object_colour.a};
}

double turbulence(const glm::dvec3& x, const DiskParams& p) {
  // The seed picks a far corner of the noise's domain (deterministically, on every platform).
  std::uint64_t h = 0x9E3779B97F4A7C15ull * (p.noise_seed + 1);
  auto next = [&h] {
    h ^= h >> 31, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
    return double(h % 100000) / 10.0;
  };
  const glm::dvec3 offset(next(), next(), next());
  const glm::dvec3 q = x / std::max(p.noise_scale, 1e-6) + offset;
  double sum = 0, weight = 1, total = 0;
  for (int octave = 0; octave < 4; ++octave, weight *= 0.5) {
    sum += weight * std::abs(glm::perlin(q * double(1 << octave)));
    total += weight;
  }
  // The mean of sum / total is 0.236 (sd 0.105, measured over 200k points): centred on 1/2, so
  // the modulation 2t - 1 averages zero and neither darkens nor lightens the object overall.
  return std::clamp(0.5 + (sum / total - 0.236) / 0.5, 0.0, 1.0);
}

double halftone_scale(double diffuse, const DiskParams& p) {
  const double x = p.halftone_area - diffuse;
  // Normalised so that the darkest point (L = -1) gets I_shd: the disks never outgrow the
  // occluders at I_shd <= 1, whatever A_shd and n.
  return x > 0 ? p.halftone_intensity * std::pow(x / (1.0 + p.halftone_area), p.halftone_exponent)
               : 0.0;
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

// The nearest disk per pixel, each disk rasterised exactly: a pixel is covered where the ray
// through its centre meets the disk.
void rasterise_into(DiskRaster& out, const std::vector<const Disk*>& disks, const Projector& pj) {
  const int w = pj.vp.width, h = pj.vp.height;
  out.viewport = pj.vp;
  out.depth.assign(static_cast<std::size_t>(w) * h, std::numeric_limits<float>::infinity());
  out.index.assign(out.depth.size(), -1);
  for (std::size_t k = 0; k < disks.size(); ++k) {
    const Disk& d = *disks[k];
    const glm::dvec3 c(d.centre), n(d.normal);
    const glm::dvec3 a = glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0))
                                                            : glm::cross(n, glm::dvec3(0, 1, 0)));
    const glm::dvec3 b = glm::cross(n, a);
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    bool ok = true;
    for (int s = 0; s < 4 && ok; ++s) {  // the disk lies inside its bounding square
      const glm::dvec3 corner =
          c + double(d.radius) * ((s & 1 ? 1.0 : -1.0) * a + (s & 2 ? 1.0 : -1.0) * b);
      double px = 0, py = 0, depth = 0;
      ok = pj.project(corner, px, py, depth);
      if (ok)
        x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
    }
    if (!ok) continue;
    const int i0 = std::max(0, int(std::floor(x0))), i1 = std::min(w - 1, int(std::ceil(x1)));
    const int j0 = std::max(0, int(std::floor(y0))), j1 = std::min(h - 1, int(std::ceil(y1)));
    const double r2 = double(d.radius) * d.radius;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        glm::dvec3 o, dir;
        pj.ray(i, j, o, dir);
        const double den = glm::dot(n, dir);
        if (std::abs(den) < 1e-12) continue;
        const double t = glm::dot(n, c - o) / den;
        const glm::dvec3 p = o + t * dir;
        const glm::dvec3 e = p - c;
        if (glm::dot(e, e) > r2) continue;
        const float depth = static_cast<float>(glm::dot(p - pj.eye, pj.f));
        const std::size_t cell = static_cast<std::size_t>(j) * w + i;
        if (depth > 0 && depth < out.depth[cell])
          out.depth[cell] = depth, out.index[cell] = static_cast<std::int32_t>(k);
      }
  }
}

}  // namespace

DiskRaster rasterise(const std::vector<const Disk*>& disks, const Camera& camera,
                     const Viewport& viewport) {
  DiskRaster out;
  rasterise_into(out, disks, Projector(camera, viewport));
  return out;
}

bool project(const Camera& camera, const Viewport& viewport, const glm::dvec3& point, double& x,
             double& y, double& depth) {
  return Projector(camera, viewport).project(point, x, y, depth);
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

ViewDisks classify(const PointSet& points, const Camera& camera, const Viewport& viewport,
                   const DiskParams& p, int object) {
  ViewDisks out;
  out.silhouette_width = static_cast<float>(p.silhouette_width);
  const glm::dvec3 light = p.light ? glm::normalize(*p.light) : default_light(camera);
  const double h = points.spacing > 0 ? points.spacing : 1.0;
  const float occluder_radius = static_cast<float>(p.scale_all * h);
  const float silhouette_radius = static_cast<float>(p.scale_silhouette * p.scale_all * h);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const glm::dvec3 x(points.positions[k]), n(points.normals[k]);
    const double nv = glm::dot(n, camera.view_direction(x));
    if (p.silhouettes && std::abs(nv) <= p.silhouette_threshold) {
      out.silhouettes.push_back({glm::vec3(x + n * (p.silhouette_shift * h)), glm::vec3(n),
                                 silhouette_radius, p.silhouette_colour, Pass::silhouette, object});
      continue;
    }
    const double diffuse = glm::dot(n, light);
    const double noise = p.noise_amount > 0 ? 1 + p.noise_amount * (2 * turbulence(x, p) - 1) : 1;
    glm::vec4 colour = shaded_colour(diffuse, p);
    if (noise != 1) colour = modulated(colour, noise);
    out.occluders.push_back(
        {glm::vec3(x), glm::vec3(n), occluder_radius, colour, Pass::occluder, object});
    if (!p.halftone) continue;
    const double scale = halftone_scale(diffuse, p) * std::max(noise, 0.0);
    if (scale > 0)
      // Off the occluder's plane, as the silhouettes are: coplanar disks would z-fight.
      out.halftone.push_back({glm::vec3(x + n * (p.silhouette_shift * h)), glm::vec3(n),
                              static_cast<float>(scale * h), p.halftone_colour, Pass::halftone,
                              object});
  }
  // A silhouette disk is visible when its centre is not behind the nearest occluder there.
  // Rasterised at most kVisibilityRaster pixels a side: the flags are per disk, and a finer
  // raster would only cost time at print sizes.
  const Viewport raster = visibility_viewport(viewport);
  const Projector pj(camera, raster);
  std::vector<const Disk*> occluders;
  occluders.reserve(out.occluders.size());
  for (const Disk& d : out.occluders) occluders.push_back(&d);
  DiskRaster nearest;
  rasterise_into(nearest, occluders, pj);
  const std::vector<float>& depth = nearest.depth;
  out.silhouette_visible.assign(out.silhouettes.size(), 0);
  // Near the rim, the tangent disks of the silhouette's own surface overlap it in depth by about
  // a disk radius; only an occluder more than two radii nearer hides it (a surface that close
  // behind is the same surface, at the sampling's resolution).
  const double tolerance = 2.0 * occluder_radius;
  for (std::size_t k = 0; k < out.silhouettes.size(); ++k) {
    double px = 0, py = 0, d = 0;
    if (!pj.project(glm::dvec3(out.silhouettes[k].centre), px, py, d)) continue;
    const int i = int(std::floor(px)), j = int(std::floor(py));
    if (i < 0 || j < 0 || i >= raster.width || j >= raster.height) continue;
    out.silhouette_visible[k] =
        d <= depth[static_cast<std::size_t>(j) * raster.width + i] + tolerance;
  }
  return out;
}

std::vector<std::size_t> composition_order(const std::vector<double>& opacity,
                                           const std::vector<Bounds>& bounds) {
  const std::size_t n = opacity.size();
  Nesting nested(n, std::vector<bool>(n, false));
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const Bounds& x = bounds[a];
      const Bounds& y = bounds[b];
      nested[a][b] = a != b && !x.empty() && !y.empty() &&
                     glm::all(glm::greaterThanEqual(x.lo, y.lo)) &&
                     glm::all(glm::lessThanEqual(x.hi, y.hi));
    }
  return composition_order(opacity, nested);
}

std::vector<std::size_t> composition_order(const std::vector<double>& opacity,
                                           const Nesting& nested) {
  const std::size_t n = opacity.size();
  auto inside = [&](std::size_t a, std::size_t b) {
    return a < nested.size() && b < nested[a].size() && nested[a][b];
  };
  std::vector<std::size_t> opaque, translucent;
  for (std::size_t i = 0; i < n; ++i) (opacity[i] < 1 ? translucent : opaque).push_back(i);
  // How deep each translucent object is nested among the translucent ones.
  std::vector<int> depth(n, 0);
  for (std::size_t i : translucent)
    for (std::size_t j : translucent) depth[i] += inside(i, j);
  std::stable_sort(translucent.begin(), translucent.end(), [&](std::size_t a, std::size_t b) {
    if (depth[a] != depth[b]) return depth[a] > depth[b];
    return opacity[a] > opacity[b];
  });
  opaque.insert(opaque.end(), translucent.begin(), translucent.end());
  return opaque;
}

bool encloses(const PointSet& outer, const PointSet& inner) {
  if (outer.empty() || inner.empty() || &outer == &inner) return false;
  const Bounds o = outer.bounds(), i = inner.bounds();
  const float grow = outer.spacing;
  if (!glm::all(glm::greaterThanEqual(i.lo, o.lo - grow)) ||
      !glm::all(glm::lessThanEqual(i.hi, o.hi + grow)))
    return false;
  const std::size_t outer_step = std::max<std::size_t>(1, outer.size() / 20000);
  const std::size_t inner_step = std::max<std::size_t>(1, inner.size() / 256);
  std::size_t tried = 0, behind = 0;
  for (std::size_t k = 0; k < inner.size(); k += inner_step) {
    const glm::vec3 p = inner.positions[k];
    float best = std::numeric_limits<float>::infinity();
    std::size_t near = 0;
    for (std::size_t j = 0; j < outer.size(); j += outer_step) {
      const glm::vec3 d = p - outer.positions[j];
      const float d2 = glm::dot(d, d);
      if (d2 < best) best = d2, near = j;
    }
    ++tried;
    behind += glm::dot(p - outer.positions[near], outer.normals[near]) < 0;
  }
  // Three in four: atlas structures from another template poke out of a brain mask here and
  // there (scenes/container.toml: 86 to 97% of the deep structures' points lie inside ch2bet's);
  // a ball in a torus's hole has none behind the torus.
  return tried > 0 && behind >= 0.75 * double(tried);
}

Nesting nesting(const std::vector<PointSet>& points) {
  const std::size_t n = points.size();
  Nesting nested(n, std::vector<bool>(n, false));
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) nested[a][b] = a != b && encloses(points[b], points[a]);
  return nested;
}

}  // namespace fabrica
