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

glm::dvec3 default_light(const Camera& camera) {
  return glm::normalize(-camera.right() + camera.image_up() - camera.forward());
}

}  // namespace fabrica
