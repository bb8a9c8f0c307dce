#pragma once
// Cameras and the named anatomical views, in Fabrica's RAS world (docs/coordinates.md).

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "fabrica/illustrate/point_set.h"

namespace fabrica {

enum class Projection { perspective, orthographic };

struct Camera {
  glm::dvec3 eye{0, -100, 0}, target{0}, up{0, 0, 1};
  Projection projection = Projection::perspective;
  double fov_deg = 30.0;     // vertical field of view, perspective
  double height_mm = 100.0;  // visible height through the target, orthographic

  glm::dvec3 forward() const;   // unit, from the eye toward the target
  glm::dvec3 right() const;     // unit, image x
  glm::dvec3 image_up() const;  // unit, image y (up made orthogonal to forward)
  // v̂ at a world point: the unit vector from the eye to the point (perspective) or the view
  // direction (orthographic), as the method defines it.
  glm::dvec3 view_direction(const glm::dvec3& point) const;
  glm::dmat4 view_matrix() const;
};
std::ostream& operator<<(std::ostream& os, const Camera& c);

// Where the viewer stands relative to the subject: "left" looks at the subject's left side.
enum class AnatomicalView { anterior, posterior, left, right, superior, inferior };
std::optional<AnatomicalView> parse_view(const std::string& name);
std::string to_string(AnatomicalView view);

// A camera looking at the centre of `bounds` from `view`, far enough that the bounding sphere
// fits the image (width / height = aspect) with `margin` to spare. Superior and inferior views
// have anterior at the top of the image; the others have superior at the top.
Camera frame(AnatomicalView view, const Bounds& bounds, double aspect,
             Projection projection = Projection::perspective, double fov_deg = 30.0,
             double margin = 1.05);

// The fraction of the image's limiting dimension a framed subject's points fill: its disks and
// lines reach a little farther (scenes/brain.toml: 0.88 to 0.90 of the picture).
inline constexpr double kFramedFill = 0.86;

// A camera looking at `objects` from `view`, placed so that their points' projection fills
// `fill` of the image's limiting dimension (width / height = aspect) and is centred on both axes:
// fitted to the points as they project, not to a bounding sphere. The orientation is frame()'s.
// Objects with no points are passed over; with none at all, this is frame() of an empty box.
Camera frame(AnatomicalView view, const std::vector<PointSet>& objects, double aspect,
             Projection projection = Projection::perspective, double fov_deg = 30.0,
             double fill = kFramedFill);

// The default light of the 2006 paper: upper left, behind the viewer. A unit vector toward
// the light, in world coordinates.
glm::dvec3 default_light(const Camera& camera);

}  // namespace fabrica
