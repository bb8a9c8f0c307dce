#pragma once
// Shading, the 2006 paper's styles (Sec. 2.2): the light, an occluder's colour under each
// shading and the scale of a discrete or cool-to-warm one, the halftone scale, the Perlin-noise
// turbulence, and the sRGB transfer the shading is computed through.

#include <algorithm>
#include <cmath>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <vector>

#include "fabrica/illustrate/camera.h"
#include "fabrica/illustrate/disks.h"

namespace fabrica {

// The unit vector toward the light of `params`: params.light, else default_light(camera).
glm::dvec3 light_direction(const DiskParams& params, const Camera& camera);

// The halftone scale of the 2006 paper, I_shd * ((A_shd - L) / (1 + A_shd))^n where
// A_shd - L > 0, else 0, with L = n . l the unclamped diffuse term in [-1, 1]: normalised so the
// darkest point gets I_shd. A halftone disk's radius is this scale times the occluder radius
// (S_all * spacing); it sits at its point, shifted along the normal like a silhouette disk.
double halftone_scale(double diffuse, const DiskParams& params);

// An occluder disk's colour under `params.shading`, for L = n . l (the unclamped diffuse term in
// [-1, 1]). Colours are sRGB-encoded in and out; the shading is computed on linear values. The
// scales are indexed by intensity: max(0, L) for standard and discrete, (1 + L) / 2 for
// cool-to-warm, whose entry i of n is blend x lerp(cool + alpha kd, warm + beta kd, i / (n - 1))
// + (1 - blend) x lerp(0, kd, i / (n - 1)). Alpha is the object colour's.
glm::vec4 shaded_colour(double diffuse, const DiskParams& params);

// The turbulence in [0, 1] at a world point (four octaves of glm::perlin, absolute values,
// centred on 1/2), for `params.noise_scale` and `params.noise_seed`.
double turbulence(const glm::dvec3& point, const DiskParams& params);

// The entries of the discrete or cool-to-warm scale of `params` (the object colour alone when
// flat or standard), at most `most` (where there are more, the middle one of each run of them),
// each as shaded_colour() gives it.
std::vector<glm::vec4> shading_scale(const DiskParams& params, int most);

// sRGB-encoded colour to linear RGB, and an sRGB-encoded colour whose linear value is scaled by
// `factor` (alpha kept).
double to_linear(double c);
double to_srgb(double c);
glm::dvec3 linear(const glm::vec4& srgb);
glm::vec4 modulated(const glm::vec4& srgb, double factor);

// shaded_colour() for one object's parameters (which it refers to: they must outlive it), with
// what depends on them alone done once: the
// linear colours and, with `tabulate`, each colour of a scale of few entries (discrete and
// cool-to-warm shading take one of `levels` colours), computed as shaded_colour() computes it.
class Shader {
 public:
  Shader(const DiskParams& p, bool tabulate)
      : p_(p), n_(std::max(2, p.levels)), kd_(linear(p.object_colour)) {
    if (p.shading == Shading::cool_warm)
      cool_ = linear(p.cool) + p.gooch_alpha * kd_, warm_ = linear(p.warm) + p.gooch_beta * kd_;
    if (tabulate && (p.shading == Shading::discrete || p.shading == Shading::cool_warm) &&
        n_ <= 4096)
      for (int k = 0; k < n_; ++k) table_.push_back(entry(k));
  }
  // The entries of the discrete or cool-to-warm scale (the object colour alone when flat or
  // standard), at most `most` (when there are more, the middle one of each run of them).
  std::vector<glm::vec4> entries(int most) const {
    if (p_.shading == Shading::flat || p_.shading == Shading::standard) return {p_.object_colour};
    const int n = std::min(n_, most);
    std::vector<glm::vec4> out;
    for (int k = 0; k < n; ++k)
      out.push_back(n == n_ ? at(k) : entry(static_cast<int>(std::floor((k + 0.5) * n_ / n))));
    return out;
  }
  glm::vec4 operator()(double diffuse) const {
    const double lit = std::clamp(diffuse, 0.0, 1.0);
    switch (p_.shading) {
      case Shading::flat:
        return p_.object_colour;
      case Shading::standard:
        return srgb(kd_ * (p_.ambient + (1 - p_.ambient) * lit));
      case Shading::discrete:
        return at(static_cast<int>(std::min(n_ - 1.0, std::floor(lit * n_))));
      default: {
        const double t = std::clamp((1 + diffuse) / 2, 0.0, 1.0);
        return at(static_cast<int>(std::min(n_ - 1.0, std::floor(t * n_))));
      }
    }
  }

 private:
  glm::vec4 at(int k) const { return table_.empty() ? entry(k) : table_[k]; }
  // Entry k of the discrete or the cool-to-warm scale.
  glm::vec4 entry(int k) const {
    const double s = double(k) / (n_ - 1);
    if (p_.shading == Shading::discrete) return srgb(kd_ * (p_.ambient + (1 - p_.ambient) * s));
    return srgb(p_.blend * glm::mix(cool_, warm_, s) + (1 - p_.blend) * (kd_ * s));
  }
  glm::vec4 srgb(const glm::dvec3& c) const {
    return {static_cast<float>(to_srgb(c.x)), static_cast<float>(to_srgb(c.y)),
            static_cast<float>(to_srgb(c.z)), p_.object_colour.a};
  }
  const DiskParams& p_;
  int n_;
  glm::dvec3 kd_, cool_{0}, warm_{0};
  std::vector<glm::vec4> table_;
};

}  // namespace fabrica
