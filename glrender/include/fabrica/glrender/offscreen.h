#pragma once
// Fabrica's OpenGL renderer, offscreen: OpenGL 4.5 core through EGL with no display at all
// (EGL_PLATFORM_SURFACELESS_MESA; Mesa's llvmpipe where there is no GPU), 4x multisampled.
// It draws the plain per-view data of illustrate/ and knows nothing of the method.

#include <cstdint>
#include <filesystem>
#include <glm/vec4.hpp>
#include <memory>
#include <string>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"

namespace fabrica::gl {

// RGBA, 8 bits a channel, top row first.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  const std::uint8_t* pixel(int x, int y) const {
    return rgba.data() + 4 * (static_cast<std::size_t>(y) * width + x);
  }
};

class OffscreenRenderer {
 public:
  // Creates the EGL context and framebuffers. Throws Error when no OpenGL 4.5 core context
  // can be had (the message says what EGL reported).
  OffscreenRenderer(int width, int height);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Draws every layer in order, each in the paper's passes: occluders, then silhouettes with
  // LEQUAL, then halftone disks. Disks are exact oriented disks: ellipses on screen with the
  // per-pixel depth of their plane, anti-aliased by per-sample shading.
  Image render(const std::vector<ViewDisks>& layers, const Camera& camera,
               const glm::vec4& background);
  // "llvmpipe (LLVM 15.0.6, 256 bits)" and the like.
  std::string renderer() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// Writes an Image as an 8-bit sRGB PNG recording `dpi` (pHYs), atomically. Throws Error.
void write_png(const Image& image, const std::filesystem::path& path, double dpi = 300);

}  // namespace fabrica::gl
