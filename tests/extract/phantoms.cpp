#include "phantoms.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <cmath>
#include <glm/geometric.hpp>

namespace fabrica::test {

Grid centred_grid(std::array<std::int64_t, 3> size, glm::dvec3 spacing) {
  Grid g;
  g.size = size;
  g.spacing = spacing;
  for (int a = 0; a < 3; ++a) g.origin[a] = -0.5 * double(size[a] - 1) * spacing[a];
  return g;
}

namespace {

// Inside where the signed distance is <= 0.
Phantom voxelise(std::string name, Grid grid,
                 std::function<double(const glm::dvec3&)> signed_distance,
                 std::function<glm::dvec3(const glm::dvec3&)> normal) {
  Phantom p;
  p.name = std::move(name);
  p.grid = grid;
  p.labels.resize(grid.voxels());
  for (std::int64_t k = 0; k < grid.size[2]; ++k)
    for (std::int64_t j = 0; j < grid.size[1]; ++j)
      for (std::int64_t i = 0; i < grid.size[0]; ++i)
        p.labels[i + grid.size[0] * (j + grid.size[1] * k)] =
            signed_distance(grid.world(glm::dvec3(i, j, k))) <= 0;
  p.distance = [signed_distance](const glm::dvec3& x) { return std::abs(signed_distance(x)); };
  p.normal = std::move(normal);
  return p;
}

std::array<std::int64_t, 3> fit(glm::dvec3 half_extent_mm, glm::dvec3 spacing, int margin = 4) {
  std::array<std::int64_t, 3> s{};
  for (int a = 0; a < 3; ++a)
    s[a] =
        2 * static_cast<std::int64_t>(std::ceil(half_extent_mm[a] / spacing[a])) + 2 * margin + 1;
  return s;
}

std::string spacing_name(const glm::dvec3& s) {
  std::ostringstream o;
  o << s.x << "x" << s.y << "x" << s.z;
  return o.str();
}

// A grid covering [-half, half] mm about the origin with four voxels to spare.
Grid cover(glm::dvec3 half, glm::dvec3 spacing) {
  return centred_grid(fit(half, spacing), spacing);
}

}  // namespace

std::vector<glm::dvec3> clinical_spacings() {
  return {glm::dvec3(1, 1, 1), glm::dvec3(0.7, 0.7, 2.5), glm::dvec3(0.7, 0.7, 5)};
}

SmoothPhantom smooth_sphere(glm::dvec3 spacing) {
  const glm::dvec3 c(0.31, -0.17, 0.23);
  const double r = 40;
  SmoothPhantom p;
  p.phantom = voxelise(
      "sphere " + spacing_name(spacing), cover(glm::dvec3(r + 1), spacing),
      [c, r](const glm::dvec3& x) { return glm::length(x - c) - r; },
      [c](const glm::dvec3& x) { return glm::normalize(x - c); });
  p.volume_mm3 = 4.0 / 3.0 * M_PI * r * r * r;
  return p;
}

SmoothPhantom smooth_torus(glm::dvec3 spacing) {
  // Axis tilted 25 degrees from z toward x, centre off the lattice.
  const double R = 28, r = 11, t = 25 * M_PI / 180;
  const glm::dvec3 c(0.23, 0.41, -0.37), axis(std::sin(t), 0, std::cos(t)),
      e1(std::cos(t), 0, -std::sin(t)), e2(0, 1, 0);
  auto local = [=](const glm::dvec3& x) {
    const glm::dvec3 d = x - c;
    return glm::dvec3(glm::dot(d, e1), glm::dot(d, e2), glm::dot(d, axis));
  };
  SmoothPhantom p;
  p.phantom = voxelise(
      "torus " + spacing_name(spacing), cover(glm::dvec3(R + r + 1), spacing),
      [=](const glm::dvec3& x) {
        const glm::dvec3 l = local(x);
        return std::hypot(std::hypot(l.x, l.y) - R, l.z) - r;
      },
      [=](const glm::dvec3& x) {
        const glm::dvec3 l = local(x);
        const double q = std::hypot(l.x, l.y);
        const glm::dvec3 ring =
            q > 0 ? glm::dvec3(l.x / q * R, l.y / q * R, 0) : glm::dvec3(R, 0, 0);
        const glm::dvec3 n = glm::normalize(l - ring);
        return n.x * e1 + n.y * e2 + n.z * axis;
      });
  p.volume_mm3 = 2 * M_PI * M_PI * R * r * r;
  return p;
}

SmoothPhantom tilted_cylinder(glm::dvec3 spacing) {
  // A capsule: radius 12 mm round a segment of 50 mm, tilted 35 degrees from z.
  const double r = 12, h = 25, t = 35 * M_PI / 180, s = 20 * M_PI / 180;
  const glm::dvec3 c(-0.29, 0.13, 0.44),
      axis(std::sin(t) * std::cos(s), std::sin(t) * std::sin(s), std::cos(t));
  auto nearest = [=](const glm::dvec3& x) {
    return c + std::clamp(glm::dot(x - c, axis), -h, h) * axis;
  };
  SmoothPhantom p;
  p.phantom = voxelise(
      "cylinder " + spacing_name(spacing), cover(glm::dvec3(h + r + 1), spacing),
      [=](const glm::dvec3& x) { return glm::length(x - nearest(x)) - r; },
      [=](const glm::dvec3& x) { return glm::normalize(x - nearest(x)); });
  p.volume_mm3 = M_PI * r * r * 2 * h + 4.0 / 3.0 * M_PI * r * r * r;
  return p;
}

Phantom sphere(double r, glm::dvec3 spacing) {
  const double rmm = r * spacing.x;
  return voxelise(
      "sphere", centred_grid(fit(glm::dvec3(rmm), spacing), spacing),
      [rmm](const glm::dvec3& x) { return glm::length(x) - rmm; },
      [](const glm::dvec3& x) { return glm::normalize(x); });
}

Phantom ellipsoid(glm::dvec3 a, glm::dvec3 spacing) {
  auto q = [a](const glm::dvec3& x) { return glm::dot(x / a, x / a); };
  auto grad = [a](const glm::dvec3& x) { return 2.0 * x / (a * a); };
  // First-order distance (q - 1) / |grad q|: exact to second order near the surface.
  return voxelise(
      "ellipsoid", centred_grid(fit(a, spacing), spacing),
      [q, grad](const glm::dvec3& x) {
        return (q(x) - 1.0) / std::max(1e-12, glm::length(grad(x)));
      },
      [grad](const glm::dvec3& x) { return glm::normalize(grad(x)); });
}

Phantom torus(double R, double r) {
  auto axis_point = [R](const glm::dvec3& x) {
    glm::dvec3 flat(x.x, x.y, 0);
    double l = glm::length(flat);
    return l > 0 ? flat * (R / l) : glm::dvec3(R, 0, 0);
  };
  return voxelise(
      "torus", centred_grid(fit(glm::dvec3(R + r, R + r, r), glm::dvec3(1)), glm::dvec3(1)),
      [axis_point, r](const glm::dvec3& x) { return glm::length(x - axis_point(x)) - r; },
      [axis_point](const glm::dvec3& x) { return glm::normalize(x - axis_point(x)); });
}

Phantom nested_shells(double inner, double outer) {
  const double mid = 0.5 * (inner + outer);
  return voxelise(
      "nested_shells", centred_grid(fit(glm::dvec3(outer), glm::dvec3(1)), glm::dvec3(1)),
      [inner, outer](const glm::dvec3& x) {
        double l = glm::length(x);
        return std::max(l - outer, inner - l);
      },
      [mid](const glm::dvec3& x) {
        return glm::length(x) > mid ? glm::normalize(x) : -glm::normalize(x);
      });
}

Phantom plate(int extent) {
  const double h = 0.5 * extent;
  // The plate is the slab |z| <= 0.5 (one voxel) and |x|, |y| <= h: the faces that matter are z =
  // +-0.5.
  Grid g = centred_grid({extent + 8, extent + 8, 9}, glm::dvec3(1));
  Phantom p;
  p.name = "plate";
  p.grid = g;
  p.labels.resize(g.voxels());
  for (std::int64_t k = 0; k < g.size[2]; ++k)
    for (std::int64_t j = 0; j < g.size[1]; ++j)
      for (std::int64_t i = 0; i < g.size[0]; ++i) {
        glm::dvec3 x = g.world(glm::dvec3(i, j, k));
        p.labels[i + g.size[0] * (j + g.size[1] * k)] =
            std::abs(x.z) < 0.25 && std::abs(x.x) < h && std::abs(x.y) < h;
      }
  p.distance = [h](const glm::dvec3& x) {
    // Distance to the box |x|,|y| <= h, |z| <= 0.5, measured to its boundary.
    glm::dvec3 e(h, h, 0.5);
    glm::dvec3 d = glm::abs(x) - e;
    glm::dvec3 out = glm::max(d, glm::dvec3(0));
    double inside = std::min(std::max(d.x, std::max(d.y, d.z)), 0.0);
    return std::abs(glm::length(out) + inside);
  };
  p.normal = [](const glm::dvec3& x) { return glm::dvec3(0, 0, x.z >= 0 ? 1 : -1); };
  return p;
}

std::vector<Phantom> all_phantoms() {
  std::vector<Phantom> v;
  v.push_back(sphere(20));
  v.push_back(ellipsoid(glm::dvec3(18, 12, 9), glm::dvec3(0.8, 0.8, 2.0)));
  v.push_back(torus(16, 6));
  v.push_back(nested_shells(8, 16));
  v.push_back(plate(24));
  return v;
}

CubeAcrossACorner cube_across_a_corner() {
  CubeAcrossACorner c;
  c.grid.size = {40, 40, 40};
  c.grid.origin = {-19.5, -19.5, -19.5};
  c.mask.assign(static_cast<std::size_t>(c.grid.voxels()), 0);
  for (int k = 8; k < 32; ++k)
    for (int j = 8; j < 32; ++j)
      for (int i = 8; i < 32; ++i) c.mask[(std::size_t(k) * 40 + j) * 40 + i] = 1;
  c.camera.eye = glm::dvec3(1000, 620, 810);
  c.camera.target = {0, 0, 0};
  c.camera.up = {0, 0, 1};
  c.camera.projection = Projection::orthographic;
  c.camera.height_mm = 50;
  return c;
}

}  // namespace fabrica::test
