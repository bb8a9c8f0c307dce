#pragma once
// What the exporter tests share: a phantom's surface points, the camera they look along, and
// the checks that two renderers' pictures of one view agree.

#include <cstdint>
#include <string>
#include <vector>

#include "../extract/phantoms.h"
#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/point_set.h"
#include "images.h"

namespace fabrica::test {

// The surface points of label 1.
PointSet extract(const Phantom& p);

// Looking along +y (from anterior), orthographic, `height_mm` high.
Camera orthographic_along_y(double height_mm);

std::size_t count(const std::vector<std::uint8_t>& mask);

// Both pictures show the object and some ink: an IoU of two blank pictures proves nothing.
void expect_drawn(const Masks& a, const Masks& b);

// Where `a` is one flat colour over 5 x 5 pixels, `b` must be the same colour within 2/255 (at
// 99.5% of such pixels: two renderers anti-alias differently at an edge that passes a pixel's
// corner).
void expect_flat_colours_agree(const Rgba& a, const Rgba& b);

std::string joined(const std::vector<std::string>& lines);

}  // namespace fabrica::test
