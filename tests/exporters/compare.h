#pragma once
// What the exporter tests share: a phantom's surface points, the camera they look along, and
// the checks that two renderers' pictures of one view agree.

#include <cstdint>
#include <string>
#include <vector>

#include "../extract/phantoms.h"
#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/point_set.h"
#include "images.h"

namespace fabrica::test {

// The surface points of label 1.
PointSet extract(const Phantom& p);

// Looking along +y (from anterior), orthographic, `height_mm` high.
Camera orthographic_along_y(double height_mm);

// Two overlapping flat disks facing the camera of orthographic_along_y: a layer for the tests
// that only need something to write.
ViewDisks two_disks();

// The phantom views every exporter is checked on, with the palette of their masks.
struct PhantomView {
  std::vector<ViewDisks> layers;
  Camera camera;
  int width = 0, height = 0;
  std::vector<glm::vec3> palette;
};
// The sphere, r = 60 mm, orthographic along y, one flat blue, no halftone.
PhantomView sphere_view(int width, int height);
// A 320-face icosphere, r = 60 mm, drawn as polygons: flat blue faces, silhouettes, halftone
// disks at the face midpoints; orthographic, from a direction no face is seen edge-on, 800 x 800.
PhantomView polygon_view();
// The ellipsoid of axes 70, 40, 45 mm at spacing 0.5/0.5/0.75, halftoned, focus red, in
// perspective from anterior at 1000 x 750.
PhantomView ellipsoid_view();

std::size_t count(const std::vector<std::uint8_t>& mask);

// Both pictures show the object and some ink: an IoU of two blank pictures proves nothing.
void expect_drawn(const Masks& a, const Masks& b);

// Where `a` is one flat colour over 5 x 5 pixels, `b` must be the same colour within 2/255 (at
// 99.5% of such pixels: two renderers anti-alias differently at an edge that passes a pixel's
// corner).
void expect_flat_colours_agree(const Rgba& a, const Rgba& b);

std::string joined(const std::vector<std::string>& lines);

// Pixels that differ from white by more than 6/255 in a channel: what a picture shows.
std::vector<std::uint8_t> drawn(const Rgba& im);

// The mean difference per channel (in 8-bit steps) where `where` is set.
double mean_difference(const Rgba& a, const Rgba& b, const std::vector<std::uint8_t>& where);

}  // namespace fabrica::test
