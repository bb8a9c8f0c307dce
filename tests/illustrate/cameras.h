#pragma once
// The camera most tests look with: along +y from `distance` mm in front of the origin, z up.

#include "fabrica/illustrate/camera.h"

namespace fabrica::test {

inline Camera along_y(double height_mm, double distance = 1000,
                      Projection projection = Projection::orthographic, double fov_deg = 30) {
  Camera c;
  c.eye = {0, -distance, 0};
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.projection = projection;
  c.height_mm = height_mm;
  c.fov_deg = fov_deg;
  return c;
}

}  // namespace fabrica::test
