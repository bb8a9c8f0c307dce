#include "fabrica/illustrate/shading.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/gtc/noise.hpp>

namespace fabrica {

double to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double to_srgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}
glm::dvec3 linear(const glm::vec4& c) { return {to_linear(c.r), to_linear(c.g), to_linear(c.b)}; }
glm::vec4 modulated(const glm::vec4& c, double f) {
  const glm::dvec3 l = linear(c) * f;
  return {static_cast<float>(to_srgb(l.x)), static_cast<float>(to_srgb(l.y)),
          static_cast<float>(to_srgb(l.z)), c.a};
}

glm::vec4 shaded_colour(double diffuse, const DiskParams& p) { return Shader(p, false)(diffuse); }

double turbulence(const glm::dvec3& x, const DiskParams& p) {
  // The seed picks a far corner of the noise's domain (deterministically, on every platform).
  std::uint64_t h = 0x9E3779B97F4A7C15ull * (p.noise_seed + 1);
  auto next = [&h] {
    h ^= h >> 31, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
    return double(h % 100000) / 10.0;
  };
  const glm::dvec3 offset(next(), next(), next());
  const glm::dvec3 q = x / std::max(p.noise_scale, 1e-6) + offset;
  double sum = 0, weight = 1, total = 0;
  for (int octave = 0; octave < 4; ++octave, weight *= 0.5) {
    sum += weight * std::abs(glm::perlin(q * double(1 << octave)));
    total += weight;
  }
  // The mean of sum / total is 0.236 (sd 0.105, measured over 200k points): centred on 1/2, so
  // the modulation 2t - 1 averages zero and neither darkens nor lightens the object overall.
  return std::clamp(0.5 + (sum / total - 0.236) / 0.5, 0.0, 1.0);
}

glm::dvec3 light_direction(const DiskParams& p, const Camera& camera) {
  return p.light ? glm::normalize(*p.light) : default_light(camera);
}

double halftone_scale(double diffuse, const DiskParams& p) {
  const double x = p.halftone_area - diffuse;
  // Normalised so that the darkest point (L = -1) gets I_shd: the disks never outgrow the
  // occluders at I_shd <= 1, whatever A_shd and n.
  if (!(x > 0)) return 0.0;
  const double y = x / (1.0 + p.halftone_area);
  // n = 1 (the default) without pow(), which gives y itself there (pow() had been a third of
  // classify()'s time).
  return p.halftone_intensity * (p.halftone_exponent == 1 ? y : std::pow(y, p.halftone_exponent));
}

std::vector<glm::vec4> shading_scale(const DiskParams& p, int most) {
  return Shader(p, true).entries(most);
}

}  // namespace fabrica
