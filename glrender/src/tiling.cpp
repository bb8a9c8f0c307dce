// Images of any size: tiles of the view drawn one by one, supersampled and averaged down
// (render_tiled(), render_image()).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "drawer.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/limits.h"

namespace fabrica::gl {
namespace {

void check_supersample(int k) {
  if (k < 1 || k > kMaxSupersample)
    throw Error(FileLoc("render"), "supersampling must be 1 to " + std::to_string(kMaxSupersample) +
                                       ", not " + std::to_string(k));
}

// A k x k supersampled image averaged down to one pixel a block: colour and coverage averaged
// (rounded), depth and object those of the block's nearest pixel.
Image downsampled(const Image& big, int k) {
  Image out;
  out.width = big.width / k;
  out.height = big.height / k;
  out.renderer = big.renderer;
  const std::size_t pixels = std::size_t(out.width) * out.height;
  const int n = k * k;
  auto average = [&](const std::vector<std::uint8_t>& from, std::vector<std::uint8_t>& to) {
    to.resize(pixels * 4);
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) {
        unsigned sum[4] = {0, 0, 0, 0};
        for (int j = 0; j < k; ++j) {
          const std::uint8_t* row =
              from.data() + 4 * ((std::size_t(y) * k + j) * big.width + std::size_t(x) * k);
          for (int i = 0; i < 4 * k; ++i) sum[i & 3] += row[i];
        }
        std::uint8_t* px = to.data() + 4 * (std::size_t(y) * out.width + x);
        for (int c = 0; c < 4; ++c) px[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
      }
  };
  average(big.rgba, out.rgba);
  if (!big.has_layers()) return out;
  average(big.coverage, out.coverage);
  out.depth.resize(pixels);
  out.object.resize(pixels);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      std::size_t nearest = (std::size_t(y) * k) * big.width + std::size_t(x) * k;
      for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) {
          const std::size_t at = (std::size_t(y) * k + j) * big.width + std::size_t(x) * k + i;
          if (big.depth[at] < big.depth[nearest]) nearest = at;
        }
      out.depth[std::size_t(y) * out.width + x] = big.depth[nearest];
      out.object[std::size_t(y) * out.width + x] = big.object[nearest];
    }
  return out;
}

}  // namespace

Image render_tiled(const TileDrawer& draw_in, int width, int height,
                   const std::function<void(double)>& progress, int tile_in, bool layers,
                   int supersample) {
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide)
    throw Error(FileLoc("glrender"), "image size " + std::to_string(width) + " x " +
                                         std::to_string(height) + " is outside 1 .. " +
                                         std::to_string(kMaxImageSide) + " pixels a side");
  check_supersample(supersample);
  // Supersampled: each tile drawn k times larger, its part of a k times larger image, and
  // averaged down.
  const int k = supersample, tile = std::max(1, tile_in / k);
  const TileDrawer draw = k == 1 ? draw_in : TileDrawer([&](const Region& region, int tw, int th) {
    const bool whole = region.full_width <= 0 || region.full_height <= 0;
    const Region big{k * region.x, k * region.y, k * (whole ? tw : region.full_width),
                     k * (whole ? th : region.full_height), k};
    return downsampled(draw_in(big, k * tw, k * th), k);
  });
  if (width <= tile && height <= tile) {
    Image im = draw(Region{}, width, height);
    if (progress) progress(1.0);
    return im;
  }
  // As few tiles as `tile` allows, of even sizes, so the last ones overhang the edge little.
  const int nx = (width + tile - 1) / tile, ny = (height + tile - 1) / tile;
  const int tw = (width + nx - 1) / nx, th = (height + ny - 1) / ny;
  Image out;
  out.width = width;
  out.height = height;
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  out.rgba.resize(pixels * 4);
  if (layers) out.coverage.resize(pixels * 4), out.depth.resize(pixels), out.object.resize(pixels);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int x0 = i * tw, y0 = j * th;
      const Image part = draw({x0, y0, width, height}, tw, th);
      out.renderer = part.renderer;
      const int cw = std::min(tw, width - x0), ch = std::min(th, height - y0);
      auto copy = [&](const auto& from, auto& to, std::size_t per_pixel) {
        for (int y = 0; y < ch; ++y)
          std::copy_n(from.begin() + per_pixel * static_cast<std::size_t>(y) * tw, per_pixel * cw,
                      to.begin() + per_pixel * (static_cast<std::size_t>(y0 + y) * width + x0));
      };
      copy(part.rgba, out.rgba, 4);
      if (layers) {
        copy(part.coverage, out.coverage, 4);
        copy(part.depth, out.depth, 1);
        copy(part.object, out.object, 1);
      }
      if (progress) progress(double(j * nx + i + 1) / (nx * ny));
    }
  return out;
}

double image_memory(int width, int height, bool layers, int tile, int supersample) {
  const double per_pixel = layers ? 16 + 14 : 4;
  const int k = std::max(1, supersample), t = std::max(1, tile / k);
  const double tile_pixels = double(std::min(width, t)) * std::min(height, t) * k * k;
  return double(width) * height * per_pixel + tile_pixels * (layers ? 16 : 4);
}

Image render_image(const Frame& frame, const std::function<void(double)>& progress, int tile,
                   bool layers, int supersample) {
  return render_image(frame.layers, frame.camera, frame.background, frame.viewport.width,
                      frame.viewport.height, progress, tile, layers, supersample);
}

Image render_image(const std::vector<ViewDisks>& disks, const Camera& camera,
                   const glm::vec4& background, int width, int height,
                   const std::function<void(double)>& progress, int tile, bool layers,
                   int supersample) {
  check_supersample(supersample);
  check_memory(FileLoc("render"),
               "a " + std::to_string(width) + " x " + std::to_string(height) + " image",
               image_memory(width, height, layers, tile, supersample));
  std::unique_ptr<OffscreenRenderer> r;
  return render_tiled(
      [&](const Region& region, int tw, int th) {
        if (!r) r = std::make_unique<OffscreenRenderer>(tw, th, layers);
        return r->render(disks, camera, background, region);
      },
      width, height, progress, tile, layers, supersample);
}

}  // namespace fabrica::gl
