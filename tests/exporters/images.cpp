#include "images.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fabrica::test {

Rgba read_png(const std::filesystem::path& path, glm::vec3 over) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    throw std::runtime_error(path.string() + ": " + image.message);
  image.format = PNG_FORMAT_RGBA;
  Rgba out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.px.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.px.data(), 0, nullptr))
    throw std::runtime_error(path.string() + ": " + image.message);
  for (std::size_t i = 0; i < out.px.size(); i += 4) {
    const float a = out.px[i + 3] / 255.0f;
    for (int c = 0; c < 3; ++c)
      out.px[i + c] =
          static_cast<std::uint8_t>(std::lround(out.px[i + c] * a + 255.0f * over[c] * (1 - a)));
    out.px[i + 3] = 255;
  }
  return out;
}

namespace {
float decoded(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}
glm::vec3 decoded(glm::vec3 c) { return {decoded(c.x), decoded(c.y), decoded(c.z)}; }
}  // namespace

Masks masks(const Rgba& im, const std::vector<glm::vec3>& palette_in, Mixing mixing) {
  const bool linear = mixing == Mixing::linear;
  std::vector<glm::vec3> palette = palette_in;
  if (linear)
    for (auto& c : palette) c = decoded(c);
  Masks m;
  const std::size_t n = std::size_t(im.width) * im.height;
  m.ink.assign(n, 0);
  m.object.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    glm::vec3 p(im.px[4 * i] / 255.0f, im.px[4 * i + 1] / 255.0f, im.px[4 * i + 2] / 255.0f);
    if (linear) p = decoded(p);
    float best = 1e9f, share = 0;
    std::size_t which = 0;
    for (std::size_t k = 0; k < palette.size(); ++k) {
      const glm::vec3 c = palette[k];
      const float cc = c.x * c.x + c.y * c.y + c.z * c.z;
      const float t = cc > 0 ? std::clamp((p.x * c.x + p.y * c.y + p.z * c.z) / cc, 0.0f, 1.0f) : 0;
      const glm::vec3 r = p - t * c;
      const float e = r.x * r.x + r.y * r.y + r.z * r.z;
      // Ties (a grey explained as white half inked): the lighter ink wins.
      if (e + 1e-4f * (1 - t) < best) best = e + 1e-4f * (1 - t), share = 1 - t, which = k;
    }
    m.ink[i] = share > 0.4f;
    m.object[i] = m.ink[i] || which != 0;
  }
  return m;
}

Rgba averaged(const Rgba& im, int k) {
  if (k < 1 || im.width % k || im.height % k)
    throw std::invalid_argument("averaged: the image is not a multiple of the block");
  Rgba out;
  out.width = im.width / k;
  out.height = im.height / k;
  out.px.assign(std::size_t(out.width) * out.height * 4, 0);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 4; ++c) {
        int sum = 0;
        for (int dy = 0; dy < k; ++dy)
          for (int dx = 0; dx < k; ++dx) sum += im.at(x * k + dx, y * k + dy)[c];
        out.px[4 * (std::size_t(y) * out.width + x) + c] =
            static_cast<std::uint8_t>((sum + k * k / 2) / (k * k));
      }
  return out;
}

double iou(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    both += a[i] && b[i];
    either += a[i] || b[i];
  }
  return either ? double(both) / either : 1.0;
}

std::vector<std::uint8_t> mirrored(const std::vector<std::uint8_t>& a, int width, int height) {
  std::vector<std::uint8_t> m(a.size());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      m[std::size_t(y) * width + x] = a[std::size_t(y) * width + (width - 1 - x)];
  return m;
}

}  // namespace fabrica::test
