#pragma once
// Fabrica's OpenGL renderer, offscreen: OpenGL 4.5 core through EGL with no display at all
// (EGL_PLATFORM_SURFACELESS_MESA; Mesa's llvmpipe where there is no GPU), 4x multisampled.
// It draws the plain per-view data of illustrate/ and knows nothing of the method.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/vec4.hpp>
#include <memory>
#include <string>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/frame.h"

namespace fabrica::gl {

// RGBA, 8 bits a channel, top row first; with layers (a renderer made with layers = true), per
// pixel also: the coverage of each pass in [0, 255] (occluder, silhouette, halftone, unused),
// the eye-space depth in mm of one sample (infinity for the background), and that sample's
// object (the layer index + 1; 0 for the background).
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  std::vector<std::uint8_t> coverage;
  std::vector<float> depth;
  std::vector<std::uint32_t> object;
  std::string
      renderer;  // the OpenGL renderer that drew it, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  bool has_layers() const { return !depth.empty(); }
  const std::uint8_t* pixel(int x, int y) const {
    return rgba.data() + 4 * (static_cast<std::size_t>(y) * width + x);
  }
};

// Part of a larger image (a tile): the renderer's own size of pixels whose top left corner is
// pixel (x, y) of an image of full_width x full_height. Zero sizes mean the whole image.
// `pen_scale`: the renderer's pixels per pixel of the picture (supersampling, see
// render_image()), by which the silhouette pens, given in the picture's pixels, are widened.
struct Region {
  int x = 0, y = 0, full_width = 0, full_height = 0;
  int pen_scale = 1;
};

class OffscreenRenderer {
 public:
  // Creates the EGL context and framebuffers. Throws Error when no OpenGL 4.5 core context
  // can be had (the message says what EGL reported).
  OffscreenRenderer(int width, int height, bool layers = false);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Draws every layer in order (composition_order() gives the 2006 paper's), each in the paper's
  // passes: occluders, then silhouettes with LEQUAL, then halftone disks. A layer whose
  // occluders are translucent shows its nearest surface once, blended over what was drawn
  // before (a depth pass, then colour with LEQUAL), and none of its own hidden lines. Disks are
  // exact oriented disks: ellipses on screen with the per-pixel depth of their plane,
  // anti-aliased by per-sample shading.
  // `region` draws only part of a larger image (a tile, see Region).
  Image render(const std::vector<ViewDisks>& layers, const Camera& camera,
               const glm::vec4& background, const Region& region = {});
  // "llvmpipe (LLVM 15.0.6, 256 bits)" and the like.
  std::string renderer() const;

 private:
  void make_current() const;  // its own context, if another renderer made its own current
  struct State;
  std::unique_ptr<State> s_;
};

// The largest tile render_image() draws at once, in renderer pixels, and the largest image it
// draws: an A0 page at 600 dpi is 19866 x 28087. Tiles of 2048 (1024 picture pixels at the
// print supersampling) take half the memory of 4096 and draw a page faster (BENCHMARKS.md).
inline constexpr int kTileSize = 2048;
inline constexpr int kMaxImageSide = 65536;

// The most supersampling render_image() does: 4 x 4 renderer pixels a picture pixel.
inline constexpr int kMaxSupersample = 4;
// `fabrica render`'s supersampling, for print: 2 x 2 pixels of 4 samples each a pixel.
inline constexpr int kPrintSupersample = 2;

// The memory an image of width x height takes, in bytes, from render_image() through write_png()
// (RGBA, 4 bytes a pixel) or write_exr() (layers: 16 bytes a pixel, and 14 more while the EXR's
// half-float channels are written), and one tile's read-back (supersampled: k x k times larger).
double image_memory(int width, int height, bool layers, int tile = kTileSize, int supersample = 1);

// Renders an image of any size up to kMaxImageSide a side: in one piece when it fits in a tile,
// otherwise tile by tile, each with its own part of the view's frustum, so the pixels are those
// one large framebuffer would hold. `progress` gets the fraction done. An image larger than
// memory_budget() (limits.h) is refused, with what it needs, before anything is allocated.
// `supersample` k (1 to kMaxSupersample): each pixel is drawn as k x k pixels, each 4x
// multisampled, and averaged (16 samples a pixel at 2, for print), its pens k times wider so
// that lines keep their width; with layers, a pixel's depth and object are its nearest
// sample's. `tile` counts the picture's pixels.
Image render_image(const std::vector<ViewDisks>& disks, const Camera& camera,
                   const glm::vec4& background, int width, int height,
                   const std::function<void(double)>& progress = {}, int tile = kTileSize,
                   bool layers = false, int supersample = 1);
// The same of a Frame (frame.h): its layers, camera and background at its viewport's size.
Image render_image(const Frame& frame, const std::function<void(double)>& progress = {},
                   int tile = kTileSize, bool layers = false, int supersample = 1);

// Writes an Image with layers as a multi-layer OpenEXR file, atomically: R, G, B, A (half,
// linear: the sRGB pixels decoded), Z (float, eye depth in mm), object.id (uint, 0 for the
// background, else 1 + the index into `objects`, whose names go in the header as
// fabrica.objects) and coverage.occluder, coverage.silhouette, coverage.halftone (half, the
// fraction of the pixel each pass covers). Throws Error.
void write_exr(const Image& image, const std::filesystem::path& path,
               const std::vector<std::string>& objects, double dpi = 300);

// Writes an Image as an 8-bit sRGB PNG recording `dpi` (pHYs), atomically. Throws Error.
void write_png(const Image& image, const std::filesystem::path& path, double dpi = 300);

}  // namespace fabrica::gl
