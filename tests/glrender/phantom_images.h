#pragma once
// The phantom tests' pictures: one layer drawn at 1024 x 1024 on white, kept as
// DIR/NAME_1024.png when FABRICA_TEST_IMAGES=DIR is set.

#include <cstdlib>
#include <filesystem>
#include <string>

#include "fabrica/glrender/offscreen.h"

namespace fabrica::test {

inline constexpr int kPhantomImageSize = 1024;

inline gl::Image render_phantom_image(const ViewDisks& disks, const Camera& c,
                                      const std::string& name) {
  gl::OffscreenRenderer r(kPhantomImageSize, kPhantomImageSize);
  gl::Image im = r.render({disks}, c, {1, 1, 1, 1});
  if (const char* keep = std::getenv("FABRICA_TEST_IMAGES"))
    gl::write_png(im, std::filesystem::path(keep) / (name + "_1024.png"));
  return im;
}

}  // namespace fabrica::test
