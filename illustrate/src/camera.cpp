#include "fabrica/illustrate/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace fabrica {

glm::dvec3 Camera::forward() const { return glm::normalize(target - eye); }
glm::dvec3 Camera::right() const { return glm::normalize(glm::cross(forward(), up)); }
glm::dvec3 Camera::image_up() const { return glm::cross(right(), forward()); }

glm::dvec3 Camera::view_direction(const glm::dvec3& point) const {
  if (projection == Projection::orthographic) return forward();
  const glm::dvec3 d = point - eye;
  const double l = glm::length(d);
  return l > 0 ? d / l : forward();
}

glm::dmat4 Camera::view_matrix() const { return glm::lookAt(eye, target, up); }

std::ostream& operator<<(std::ostream& os, const Camera& c) {
  return os << "Camera{eye (" << c.eye.x << ", " << c.eye.y << ", " << c.eye.z << "), target ("
            << c.target.x << ", " << c.target.y << ", " << c.target.z << "), up (" << c.up.x << ", "
            << c.up.y << ", " << c.up.z << "), "
            << (c.projection == Projection::perspective ? "perspective fov "
                                                        : "orthographic height ")
            << (c.projection == Projection::perspective ? c.fov_deg : c.height_mm) << "}";
}

std::optional<AnatomicalView> parse_view(const std::string& name) {
  static const std::pair<const char*, AnatomicalView> views[] = {
      {"anterior", AnatomicalView::anterior}, {"posterior", AnatomicalView::posterior},
      {"left", AnatomicalView::left},         {"right", AnatomicalView::right},
      {"superior", AnatomicalView::superior}, {"inferior", AnatomicalView::inferior}};
  for (const auto& [n, v] : views)
    if (name == n) return v;
  return std::nullopt;
}

std::string to_string(AnatomicalView view) {
  switch (view) {
    case AnatomicalView::anterior:
      return "anterior";
    case AnatomicalView::posterior:
      return "posterior";
    case AnatomicalView::left:
      return "left";
    case AnatomicalView::right:
      return "right";
    case AnatomicalView::superior:
      return "superior";
    case AnatomicalView::inferior:
      return "inferior";
  }
  return "?";
}

Camera frame(AnatomicalView view, const Bounds& bounds, double aspect, Projection projection,
             double fov_deg, double margin) {
  // RAS: +x right, +y anterior, +z superior. The eye sits on the named side of the subject.
  glm::dvec3 side(0, -1, 0), up(0, 0, 1);
  switch (view) {
    case AnatomicalView::anterior:
      side = {0, 1, 0};
      break;
    case AnatomicalView::posterior:
      side = {0, -1, 0};
      break;
    case AnatomicalView::left:
      side = {-1, 0, 0};
      break;
    case AnatomicalView::right:
      side = {1, 0, 0};
      break;
    case AnatomicalView::superior:
      side = {0, 0, 1}, up = {0, 1, 0};
      break;
    case AnatomicalView::inferior:
      side = {0, 0, -1}, up = {0, 1, 0};
      break;
  }
  const glm::dvec3 lo = bounds.empty() ? glm::dvec3(-1) : glm::dvec3(bounds.lo);
  const glm::dvec3 hi = bounds.empty() ? glm::dvec3(1) : glm::dvec3(bounds.hi);
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double radius = std::max(1e-6, 0.5 * glm::length(hi - lo)) * margin;
  Camera c;
  c.target = centre;
  c.up = up;
  c.projection = projection;
  c.fov_deg = fov_deg;
  if (projection == Projection::perspective) {
    const double half_v = 0.5 * fov_deg * 3.14159265358979323846 / 180.0;
    const double half_h = std::atan(std::tan(half_v) * aspect);
    c.eye = centre + side * (radius / std::sin(std::min(half_v, half_h)));
    c.height_mm = 2 * radius;
  } else {
    c.height_mm = 2 * radius * std::max(1.0, 1.0 / aspect);
    c.eye = centre + side * (4 * radius);
  }
  return c;
}

Camera frame(AnatomicalView view, const std::vector<PointSet>& objects, double aspect,
             Projection projection, double fov_deg, double fill) {
  Bounds bounds;
  for (const auto& o : objects)
    if (!o.empty()) {
      const Bounds b = o.bounds();
      bounds.add(b.lo);
      bounds.add(b.hi);
    }
  Camera c = frame(view, bounds, aspect, projection, fov_deg);
  if (bounds.empty()) return c;
  const glm::dvec3 r = c.right(), u = c.image_up(), f = c.forward();
  auto each = [&](auto&& fn) {
    for (const auto& o : objects)
      for (const auto& p : o.positions) fn(glm::dvec3(p));
  };
  double lo_f = INFINITY, hi_f = -INFINITY;
  each([&](const glm::dvec3& p) {
    lo_f = std::min(lo_f, glm::dot(p, f)), hi_f = std::max(hi_f, glm::dot(p, f));
  });
  const double radius = 0.5 * glm::length(bounds.size()) + 1e-6;
  if (projection == Projection::orthographic) {
    double lo_r = INFINITY, hi_r = -INFINITY, lo_u = INFINITY, hi_u = -INFINITY;
    each([&](const glm::dvec3& p) {
      lo_r = std::min(lo_r, glm::dot(p, r)), hi_r = std::max(hi_r, glm::dot(p, r));
      lo_u = std::min(lo_u, glm::dot(p, u)), hi_u = std::max(hi_u, glm::dot(p, u));
    });
    c.target = r * (0.5 * (lo_r + hi_r)) + u * (0.5 * (lo_u + hi_u)) + f * (0.5 * (lo_f + hi_f));
    c.eye = c.target - f * (4 * radius);
    c.height_mm = std::max({hi_u - lo_u, (hi_r - lo_r) / aspect, 1e-6}) / fill;
    return c;
  }
  // Perspective: the eye at (e_r, e_u, e_f) in the camera's axes. A frustum whose sides have
  // slope s = fill * tan(half angle) touches the points where e_r + s e_f = min(a + s b) and
  // -e_r + s e_f = min(s b - a) (a, b a point's coordinates along r and f); the axis that needs
  // the eye farther back limits, and the other is centred at that distance by bisection.
  const double tv = std::tan(0.5 * fov_deg * M_PI / 180), th = tv * aspect;
  auto tight = [&](const glm::dvec3& axis, double slope) {
    double lo = INFINITY, hi = INFINITY;
    each([&](const glm::dvec3& p) {
      const double a = glm::dot(p, axis), b = glm::dot(p, f);
      lo = std::min(lo, a + slope * b), hi = std::min(hi, slope * b - a);
    });
    return std::pair{(lo + hi) / (2 * slope), 0.5 * (lo - hi)};  // e_f, e_axis
  };
  const auto [ef_r, er] = tight(r, fill * th);
  const auto [ef_u, eu] = tight(u, fill * tv);
  const double ef = std::min({ef_r, ef_u, lo_f - 1e-3 * radius});
  // The centre along `axis` at depth ef: the offset e where the largest (a - e) / z equals the
  // largest (e - a) / z, z = b - ef > 0.
  auto centred = [&](const glm::dvec3& axis, double guess) {
    double lo = guess - 2 * radius, hi = guess + 2 * radius;
    for (int it = 0; it < 48; ++it) {
      const double e = 0.5 * (lo + hi);
      double plus = -INFINITY, minus = -INFINITY;
      each([&](const glm::dvec3& p) {
        const double z = glm::dot(p, f) - ef, a = glm::dot(p, axis);
        plus = std::max(plus, (a - e) / z), minus = std::max(minus, (e - a) / z);
      });
      (plus > minus ? lo : hi) = e;
    }
    return 0.5 * (lo + hi);
  };
  const double cr = ef_r <= ef_u ? er : centred(r, er);
  const double cu = ef_u <= ef_r ? eu : centred(u, eu);
  c.eye = r * cr + u * cu + f * ef;
  c.target = c.eye + f * (0.5 * (lo_f + hi_f) - ef);
  return c;
}

glm::dvec3 default_light(const Camera& camera) {
  return glm::normalize(-camera.right() + camera.image_up() - camera.forward());
}

}  // namespace fabrica
