#pragma once
// Comparing pictures of the same view from two renderers: 8-bit RGBA images read with libpng,
// and masks of ink (the silhouette and halftone colour) and of objects, for IoU.

#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <vector>

namespace fabrica::test {

struct Rgba {
  int width = 0, height = 0;
  std::vector<std::uint8_t> px;  // RGBA, top row first
  const std::uint8_t* at(int x, int y) const {
    return px.data() + 4 * (std::size_t(y) * width + x);
  }
};

// Reads a PNG as 8-bit RGBA, composited over `over` where it has alpha. Throws on failure.
Rgba read_png(const std::filesystem::path& path, glm::vec3 over = glm::vec3(1));

// Per pixel: the colour of `palette` (sRGB in [0, 1]: the background and the objects' colours)
// that, mixed with black ink, explains the pixel best, and the ink's share of that mix.
// Ink: a share of at least ~1/2 (0.4: 4x multisampling gives shares in quarters, 8-bit colour
// rounds them). Object: the best palette colour is not the first (the background), or the pixel
// is ink.
struct Masks {
  std::vector<std::uint8_t> ink, object;
};
// How the renderer mixed colours at a partly covered pixel: in the 8-bit sRGB-encoded values
// (glrender's framebuffer, POV-Ray with assumed_gamma 2.2) or in linear light (Cycles under the
// Standard view transform). The share of ink is taken in the same terms, so that it is the
// pixel's coverage for both.
enum class Mixing { encoded, linear };
Masks masks(const Rgba& image, const std::vector<glm::vec3>& palette,
            Mixing mixing = Mixing::encoded);

// Each k x k block of `image` averaged into one pixel (in the encoded values, as glrender
// averages its samples and supersampled pixels). The size must be a multiple of k.
Rgba averaged(const Rgba& image, int k);

double iou(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b);
// `a` mirrored left to right, for the handedness test.
std::vector<std::uint8_t> mirrored(const std::vector<std::uint8_t>& a, int width, int height);

}  // namespace fabrica::test
