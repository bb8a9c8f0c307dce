// The per-view disk sets, against exact answers on analytic spheres.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <tuple>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <limits>
#include <string>

#include "cameras.h"
#include "fabrica/illustrate/disks.h"
#include "fabrica/illustrate/shading.h"
#include "sphere_points.h"

namespace fabrica {
namespace {

Camera looking_along_y(Projection projection) { return test::along_y(80, 400, projection, 12); }

TEST(Disks, SilhouettesAreExactlyThePointsWithinTheThreshold) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 20000);
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    Camera c = looking_along_y(proj);
    DiskParams p;
    ViewDisks v = classify(s, c, {400, 400}, p);
    std::size_t expected = 0;
    for (std::size_t k = 0; k < s.size(); ++k)
      expected += std::abs(glm::dot(glm::dvec3(s.normals[k]),
                                    c.view_direction(glm::dvec3(s.positions[k])))) <= 0.2;
    EXPECT_EQ(v.silhouettes.size(), expected);
    EXPECT_EQ(v.silhouettes.size() + v.occluders.size(), s.size());
    for (const Disk& d : v.silhouettes) {
      const glm::dvec3 x =
          glm::dvec3(d.centre) - glm::dvec3(d.normal) * (p.silhouette_shift * s.spacing);
      EXPECT_LE(std::abs(glm::dot(glm::dvec3(d.normal), c.view_direction(x))), 0.2 + 1e-5);
    }
  }
  // Seen along one axis, the band |cos| <= T of a uniformly sampled sphere is the fraction T of it.
  ViewDisks ortho = classify(s, looking_along_y(Projection::orthographic), {200, 200});
  EXPECT_NEAR(double(ortho.silhouettes.size()) / s.size(), 0.2, 0.005);
}

// silhouette.draw = false (the 2006 paper's container may go without a line): no silhouette set,
// every point an occluder, as if no point were within T_sil.
TEST(Disks, NoSilhouettesWhenTheyAreNotDrawn) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 5000);
  DiskParams p;
  p.silhouettes = false;
  p.silhouette_threshold = 1;  // every point would be a silhouette point
  const ViewDisks v = classify(s, looking_along_y(Projection::orthographic), {200, 200}, p);
  EXPECT_TRUE(v.silhouettes.empty());
  EXPECT_EQ(v.occluders.size(), s.size());
  EXPECT_EQ(v.visible_silhouettes(), 0u);
}

// One rule for glrender and the exporters: the object's opacity, whichever way its layer is
// made; translucent halftone dots alone do not make an opaque surface blended.
TEST(Disks, ALayerIsTranslucentWhenItsObjectsOpacityIsBelowOne) {
  const PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 2000);
  const Camera c = looking_along_y(Projection::orthographic);
  DiskParams p;
  EXPECT_FALSE(translucent(classify(s, c, {200, 200}, p)));
  p.halftone_colour.a = 0.5f;
  EXPECT_FALSE(translucent(classify(s, c, {200, 200}, p)));
  p.object_colour.a = 0.5f;
  EXPECT_TRUE(translucent(classify(s, c, {200, 200}, p)));
  p.make_disks = false;
  EXPECT_TRUE(translucent(classify(s, c, {200, 200}, p)));
  p.object_colour.a = 1;
  EXPECT_FALSE(translucent(classify(s, c, {200, 200}, p)));
}

TEST(Disks, RadiiFollowTheSpacingAndTheScales) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 5000);
  DiskParams p;
  p.scale_all = 1.5;
  p.scale_silhouette = 2.0;
  ViewDisks v = classify(s, looking_along_y(Projection::orthographic), {200, 200}, p);
  ASSERT_FALSE(v.occluders.empty());
  ASSERT_FALSE(v.silhouettes.empty());
  for (const Disk& d : v.occluders) EXPECT_FLOAT_EQ(d.radius, 1.5f * s.spacing);
  for (const Disk& d : v.silhouettes) EXPECT_FLOAT_EQ(d.radius, 3.0f * s.spacing);
}

TEST(Disks, HalftoneGrowsWithDarknessAndVanishesWhereLit) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 5000);
  DiskParams p;
  p.halftone_area = 0.5;
  p.halftone_intensity = 0.8;
  p.halftone_exponent = 2.0;
  p.light = glm::dvec3(0, -1, 0);
  const Camera c = looking_along_y(Projection::orthographic);
  ViewDisks v = classify(s, c, {200, 200}, p);
  ASSERT_FALSE(v.halftone.empty());
  // The points' halftone radii (the paper's), and their dots in the same order (halftone_dot()).
  PointClasses cls;
  classify_points(s, c, p, cls);
  std::size_t dot = 0;
  for (std::size_t q = 0; q < s.size(); ++q) {
    if (cls.set[q] != PointClasses::occluder_halftone) continue;
    const glm::dvec3 n(s.normals[q]);
    const double lit = glm::dot(n, glm::dvec3(0, -1, 0)), r = cls.halftone[q];
    EXPECT_LE(r, 0.8 * s.spacing + 1e-6);
    EXPECT_LT(lit, 0.5);  // none where A_shd - L <= 0
    EXPECT_NEAR(r, 0.8 * std::pow((0.5 - lit) / 1.5, 2.0) * s.spacing, 1e-4);
    ASSERT_LT(dot, v.halftone.size());
    const Disk& d = v.halftone[dot++];
    const glm::dvec3 ray = c.view_direction(glm::dvec3(s.positions[q]));
    EXPECT_NEAR(glm::dot(glm::dvec3(d.normal), -ray), 1.0, 1e-6);  // facing the eye
    EXPECT_NEAR(d.radius, r * std::sqrt(std::abs(glm::dot(n, ray))), 1e-5);
  }
  EXPECT_EQ(dot, v.halftone.size());
  EXPECT_DOUBLE_EQ(halftone_scale(0.5, p), 0.0);
  EXPECT_DOUBLE_EQ(halftone_scale(0.7, p), 0.0);
  EXPECT_DOUBLE_EQ(halftone_scale(-1.0, p), 0.8);  // the darkest point gets I_shd
  EXPECT_LT(halftone_scale(0.0, p), halftone_scale(-0.5, p));
  p.halftone = false;
  EXPECT_TRUE(
      classify(s, looking_along_y(Projection::orthographic), {200, 200}, p).halftone.empty());
}

// A halftone dot is round on screen and as large as the paper's disk in the surface's plane
// would project: facing the eye, its radius the disk's times sqrt(|n . v|), lifted toward the
// eye so that its rim stays in front of the surface's plane, by three radii at most.
TEST(Disks, AHalftoneDotFacesTheEyeWithTheObliqueDisksArea) {
  const glm::dvec3 ray = glm::normalize(glm::dvec3(0.2, 1, -0.1));
  for (double degrees : {0.0, 30.0, 60.0, 80.0, 89.0}) {
    // A normal at `degrees` from -ray.
    const glm::dvec3 side = glm::normalize(glm::cross(ray, glm::dvec3(0, 0, 1)));
    const double a = degrees * 3.14159265358979 / 180;
    const glm::dvec3 n = -ray * std::cos(a) + side * std::sin(a);
    const HalftoneDot d = halftone_dot(n, ray, 2.0f);
    EXPECT_NEAR(glm::dot(glm::dvec3(d.normal), -ray), 1.0, 1e-6) << degrees;
    // The oblique disk projects to an ellipse of area pi r^2 cos(a); the dot to a circle.
    EXPECT_NEAR(d.radius * d.radius, 4.0 * std::cos(a), 1e-5) << degrees;
    // Its rim, d.radius from the centre on screen, is tan(a) d.radius nearer on the plane.
    EXPECT_NEAR(d.lift, d.radius * std::min(std::tan(a), 3.0), 1e-5) << degrees;
  }
}

// The 2006 paper's styles, on a sphere lit from the viewer's side (-y).
std::vector<Disk> shaded_occluders(Shading shading, int levels) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 6000);
  DiskParams p;
  p.shading = shading;
  p.levels = levels;
  p.halftone = false;
  p.object_colour = {0.8f, 0.3f, 0.2f, 1};
  p.light = glm::dvec3(0, -1, 0);
  return classify(s, looking_along_y(Projection::orthographic), {200, 200}, p).occluders;
}

double lit_side(const Disk& d) { return glm::dot(glm::dvec3(d.normal), glm::dvec3(0, -1, 0)); }

TEST(Styles, StandardDiffuseDarkensMonotonicallyAwayFromTheLight) {
  auto disks = shaded_occluders(Shading::standard, 32);
  std::sort(disks.begin(), disks.end(),
            [](const Disk& a, const Disk& b) { return lit_side(a) < lit_side(b); });
  for (std::size_t k = 1; k < disks.size(); ++k)
    EXPECT_LE(disks[k - 1].colour.r, disks[k].colour.r + 1e-6f);
  // Facing the light: the object colour; facing away: the ambient share of it.
  EXPECT_NEAR(disks.back().colour.r, 0.8f, 0.01f);
  DiskParams p;
  p.shading = Shading::standard;
  p.object_colour = {0.8f, 0.3f, 0.2f, 1};
  // Where the light does not reach: the ambient share of the colour, on linear values.
  auto lin = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  auto srgb = [](double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
  };
  EXPECT_NEAR(shaded_colour(-1, p).r, srgb(0.2 * lin(0.8)), 1e-5);
  EXPECT_NEAR(shaded_colour(1, p).r, 0.8, 1e-5);
  EXPECT_EQ(shaded_colour(-1, p), shaded_colour(0, p));  // no light behind the terminator
}

TEST(Styles, DiscreteShadingHasExactlyKShades) {
  for (int k : {2, 3, 5}) {
    std::set<std::tuple<float, float, float>> shades;
    for (const Disk& d : shaded_occluders(Shading::discrete, k))
      shades.insert({d.colour.r, d.colour.g, d.colour.b});
    EXPECT_EQ(shades.size(), std::size_t(k)) << "k = " << k;
  }
  // Toon (k = 2): one shade below L = 1/2, the other above.
  DiskParams toon;
  toon.shading = Shading::discrete;
  toon.levels = 2;
  EXPECT_EQ(shaded_colour(0.49, toon), shaded_colour(-0.5, toon));
  EXPECT_EQ(shaded_colour(0.51, toon), shaded_colour(1.0, toon));
  EXPECT_NE(shaded_colour(0.49, toon), shaded_colour(0.51, toon));
}

TEST(Styles, CoolToWarmIsWarmOnTheLitSideAndCoolOnTheOther) {
  std::size_t lit = 0, unlit = 0;
  for (const Disk& d : shaded_occluders(Shading::cool_warm, 32)) {
    const double warmth = d.colour.r - d.colour.b;  // red-yellow against blue
    if (lit_side(d) > 0.7) {
      EXPECT_GT(warmth, 0.3) << "lit side not warm";
      ++lit;
    }
    if (lit_side(d) < -0.7) {
      EXPECT_LT(warmth, 0.05) << "unlit side not cool";
      ++unlit;
    }
  }
  EXPECT_GT(lit, 100u);
  EXPECT_GT(unlit, 100u);
  // Few entries: discrete cool-to-warm.
  std::set<std::tuple<float, float, float>> shades;
  for (const Disk& d : shaded_occluders(Shading::cool_warm, 4))
    shades.insert({d.colour.r, d.colour.g, d.colour.b});
  EXPECT_EQ(shades.size(), 4u);
}

TEST(Styles, FlatIsTheObjectColour) {
  for (const Disk& d : shaded_occluders(Shading::flat, 32))
    EXPECT_EQ(d.colour, glm::vec4(0.8f, 0.3f, 0.2f, 1));
}

ViewDisks noisy(double amount, std::uint32_t seed) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 6000);
  DiskParams p;
  p.object_colour = {0.6f, 0.6f, 0.6f, 1};
  p.light = glm::dvec3(0, -1, 0);
  p.noise_amount = amount;
  p.noise_seed = seed;
  return classify(s, looking_along_y(Projection::orthographic), {200, 200}, p);
}

TEST(Noise, AmountZeroIsNoNoiseAndTheSameSeedTheSamePicture) {
  const ViewDisks none = noisy(0, 7), a = noisy(0.5, 7), b = noisy(0.5, 7), c = noisy(0.5, 8);
  for (const Disk& d : none.occluders) EXPECT_EQ(d.colour, glm::vec4(0.6f, 0.6f, 0.6f, 1));
  ASSERT_EQ(a.occluders.size(), b.occluders.size());
  std::size_t same = 0, differ = 0;
  for (std::size_t k = 0; k < a.occluders.size(); ++k) {
    same += a.occluders[k].colour == b.occluders[k].colour;
    differ += a.occluders[k].colour != c.occluders[k].colour;
  }
  EXPECT_EQ(same, a.occluders.size());
  EXPECT_GT(differ, a.occluders.size() * 9 / 10) << "another seed, another picture";
}

TEST(Noise, ModulatesColourAndHalftoneSizeWithinTheAmount) {
  const ViewDisks plain = noisy(0, 0), n = noisy(0.4, 3);
  ASSERT_EQ(plain.halftone.size(), n.halftone.size());
  std::set<float> shades;
  const double base = std::pow((0.6 + 0.055) / 1.055, 2.4);  // the grey's linear value
  for (const Disk& d : n.occluders) {
    shades.insert(d.colour.r);
    const double lin =
        d.colour.r <= 0.04045 ? d.colour.r / 12.92 : std::pow((d.colour.r + 0.055) / 1.055, 2.4);
    EXPECT_GE(lin / base, 0.6 - 1e-3);
    EXPECT_LE(lin / base, 1.4 + 1e-3);
  }
  EXPECT_GT(shades.size(), 100u);
  std::size_t changed = 0;
  for (std::size_t k = 0; k < n.halftone.size(); ++k) {
    EXPECT_LE(n.halftone[k].radius, 1.4f * plain.halftone[k].radius + 1e-5f);
    EXPECT_GE(n.halftone[k].radius, 0.6f * plain.halftone[k].radius - 1e-5f);
    changed += n.halftone[k].radius != plain.halftone[k].radius;
  }
  EXPECT_GT(changed, n.halftone.size() / 2);
}

TEST(Noise, TurbulenceIsInRangeAndCoherentAtItsScale) {
  DiskParams p;
  p.noise_scale = 8;
  double lo = 1, hi = 0;
  for (int k = 0; k < 2000; ++k) {
    const glm::dvec3 x(k * 0.37, k * 0.11, -k * 0.23);
    const double t = turbulence(x, p);
    lo = std::min(lo, t), hi = std::max(hi, t);
    EXPECT_NEAR(t, turbulence(x + glm::dvec3(0.05, 0, 0), p), 0.05) << "not smooth at " << k;
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_GT(hi - lo, 0.4) << "barely varies";
  // Centred: the modulation 2t - 1 neither darkens nor lightens an object overall.
  double mean = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k)
    mean += 2 * turbulence(glm::dvec3(k * 1.37, k * 0.51, k * -0.83), p) - 1;
  EXPECT_NEAR(mean / n, 0.0, 0.03);
}

TEST(Disks, HalftoneAreaTwoCoversTheModelAndZeroOnlyTheSideAwayFromTheLight) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 5000);
  DiskParams p;
  p.light = glm::dvec3(0, -1, 0);
  p.halftone_area = 2.0;
  ViewDisks all = classify(s, looking_along_y(Projection::orthographic), {200, 200}, p);
  EXPECT_EQ(all.halftone.size(), all.occluders.size());  // L <= 1 < 2 everywhere
  p.halftone_area = 0.0;
  ViewDisks away = classify(s, looking_along_y(Projection::orthographic), {200, 200}, p);
  ASSERT_FALSE(away.halftone.empty());
  PointClasses cls;
  classify_points(s, looking_along_y(Projection::orthographic), p, cls);
  for (std::size_t q = 0; q < s.size(); ++q) {
    if (cls.set[q] == PointClasses::occluder_halftone) {
      EXPECT_LT(glm::dot(glm::dvec3(s.normals[q]), glm::dvec3(0, -1, 0)), 0.0);
    }
  }
  // Darkness grows monotonically as the diffuse term falls.
  for (double l = 1.0; l > -1.0; l -= 0.05)
    EXPECT_LE(halftone_scale(l, p), halftone_scale(l - 0.05, p));
}

// classify() spreads the points over the cores in pieces; its disks must be those of the plain
// loop over the points, in the points' order, for every style: the loop written out here from
// the definitions (shaded_colour(), halftone_scale(), turbulence()), on 150k points (five
// pieces), perspective so that each point has its own view direction.
TEST(Disks, ClassifiedOnEveryCoreAsByOnePlainLoop) {
  PointSet s = test::fibonacci_sphere({3, 1, -2}, 20, 150000);
  const Camera c = looking_along_y(Projection::perspective);
  for (Shading shading : {Shading::flat, Shading::standard, Shading::discrete, Shading::cool_warm})
    for (double noise : {0.0, 0.4}) {
      DiskParams p;
      p.shading = shading;
      p.levels = 5;
      p.noise_amount = noise;
      p.halftone_exponent = noise > 0 ? 1.7 : 1.0;
      p.object_colour = {0.7f, 0.4f, 0.3f, 0.8f};
      p.silhouette_visibility = false;
      const ViewDisks v = classify(s, c, {400, 400}, p, 3);
      std::vector<Disk> sil, occ, ht;
      const glm::dvec3 light = default_light(c);
      const double h = s.spacing;
      for (std::size_t k = 0; k < s.size(); ++k) {
        const glm::dvec3 x(s.positions[k]), n(s.normals[k]);
        if (std::abs(glm::dot(n, c.view_direction(x))) <= p.silhouette_threshold) {
          sil.push_back({glm::vec3(x + n * (p.silhouette_shift * h)), glm::vec3(n), float(h),
                         p.silhouette_colour, Pass::silhouette, 3});
          continue;
        }
        const double l = glm::dot(n, light);
        const double f = noise > 0 ? 1 + noise * (2 * turbulence(x, p) - 1) : 1;
        glm::vec4 colour = shaded_colour(l, p);
        if (f != 1) {  // the linear colour times f, back to sRGB
          auto lin = [](double u) {
            return u <= 0.04045 ? u / 12.92 : std::pow((u + 0.055) / 1.055, 2.4);
          };
          auto srgb = [](double u) {
            u = std::clamp(u, 0.0, 1.0);
            return u <= 0.0031308 ? 12.92 * u : 1.055 * std::pow(u, 1 / 2.4) - 0.055;
          };
          colour = {float(srgb(lin(colour.r) * f)), float(srgb(lin(colour.g) * f)),
                    float(srgb(lin(colour.b) * f)), colour.a};
        }
        occ.push_back({glm::vec3(x), glm::vec3(n), float(h), colour, Pass::occluder, 3});
        if (const double scale = halftone_scale(l, p) * std::max(f, 0.0); scale > 0) {
          const HalftoneDot dot = halftone_dot(n, c.view_direction(x), float(scale * h));
          ht.push_back({glm::vec3(x + n * (p.silhouette_shift * h) -
                                  c.view_direction(x) * (p.halftone_bias * h + dot.lift)),
                        dot.normal, dot.radius, p.halftone_colour, Pass::halftone, 3});
        }
      }
      auto same = [](const std::vector<Disk>& a, const std::vector<Disk>& b) {
        if (a.size() != b.size()) return false;
        for (std::size_t k = 0; k < a.size(); ++k)
          if (a[k].centre != b[k].centre || a[k].normal != b[k].normal ||
              a[k].radius != b[k].radius || a[k].colour != b[k].colour || a[k].pass != b[k].pass ||
              a[k].object != b[k].object)
            return false;
        return true;
      };
      const std::string what =
          "shading " + std::to_string(int(shading)) + ", noise " + std::to_string(noise);
      ASSERT_GT(sil.size(), 10000u);
      ASSERT_GT(ht.size(), 10000u);
      EXPECT_TRUE(same(v.silhouettes, sil)) << what;
      EXPECT_TRUE(same(v.occluders, occ)) << what;
      EXPECT_TRUE(same(v.halftone, ht)) << what;
      EXPECT_TRUE(v.silhouette_visible.empty()) << "no visibility asked for";
    }
}

// classify_points() gives each point the set the plain loop puts it in, with its halftone radius
// and tone, into storage kept from a call on a larger set under other parameters (as a window
// reuses it); classify() without made disks gives the same sets and the shading scale.
TEST(Disks, PointClassesAreThePlainLoopsSetsInReusedStorage) {
  const PointSet big = test::fibonacci_sphere({0, 0, 0}, 30, 200000);
  PointSet s = test::fibonacci_sphere({3, 1, -2}, 20, 150000);
  s.closed = true;
  PointClasses classes;
  DiskParams other;
  other.noise_amount = 0.3;
  classify_points(big, looking_along_y(Projection::orthographic), other, classes);
  ASSERT_EQ(classes.set.size(), big.size());
  for (Projection projection : {Projection::perspective, Projection::orthographic})
    for (bool cull : {false, true})
      for (double noise : {0.0, 0.4}) {
        const Camera c = looking_along_y(projection);
        DiskParams p;
        p.noise_amount = noise;
        p.halftone_exponent = noise > 0 ? 1.7 : 1.0;
        p.cull_back_faces = cull;
        classify_points(s, c, p, classes);
        const std::string what = "projection " + std::to_string(int(projection)) + ", cull " +
                                 std::to_string(cull) + ", noise " + std::to_string(noise);
        ASSERT_EQ(classes.set.size(), s.size()) << what;
        ASSERT_EQ(classes.halftone.size(), s.size()) << what;
        ASSERT_EQ(classes.tone.size(), noise > 0 ? s.size() : 0u) << what;
        const glm::dvec3 light = default_light(c);
        std::size_t wrong = 0, counts[4] = {0, 0, 0, 0};
        for (std::size_t k = 0; k < s.size(); ++k) {
          const glm::dvec3 x(s.positions[k]), n(s.normals[k]);
          const double nv = glm::dot(n, c.view_direction(x));
          std::uint8_t set = PointClasses::occluder;
          double f = 1, scale = 0;
          if (std::abs(nv) <= p.silhouette_threshold) {
            set = PointClasses::silhouette;
          } else if (cull && nv > std::max(kHiddenFacing, p.silhouette_threshold)) {
            set = PointClasses::hidden;
          } else {
            f = noise > 0 ? 1 + noise * (2 * turbulence(x, p) - 1) : 1;
            scale = halftone_scale(glm::dot(n, light), p) * std::max(f, 0.0);
            if (scale > 0) set = PointClasses::occluder_halftone;
          }
          ++counts[set];
          wrong += classes.set[k] != set;
          if (set == PointClasses::occluder_halftone)
            wrong += classes.halftone[k] != float(scale * s.spacing);
          if (noise > 0 &&
              (set == PointClasses::occluder || set == PointClasses::occluder_halftone))
            wrong += classes.tone[k] != f;
        }
        EXPECT_EQ(wrong, 0u) << what;
        EXPECT_EQ(classes.silhouettes, counts[PointClasses::silhouette]) << what;
        EXPECT_EQ(classes.occluders,
                  counts[PointClasses::occluder] + counts[PointClasses::occluder_halftone])
            << what;
        EXPECT_EQ(classes.halftones, counts[PointClasses::occluder_halftone]) << what;
        EXPECT_EQ(classes.culled, counts[PointClasses::hidden]) << what;
        EXPECT_EQ(cull, counts[PointClasses::hidden] > 10000) << what;
        ASSERT_GT(counts[PointClasses::silhouette], 10000u) << what;
        ASSERT_GT(counts[PointClasses::occluder_halftone], 10000u) << what;

        // The same sets left unmade in a ViewDisks, with the occluders' shading scale.
        DiskParams u = p;
        u.make_disks = false;
        u.shading = Shading::cool_warm;
        const ViewDisks v = classify(s, c, {400, 400}, u, 2);
        ASSERT_EQ(v.unmade.points, &s);
        EXPECT_TRUE(v.occluders.empty() && v.silhouettes.empty() && v.halftone.empty());
        EXPECT_TRUE(v.unmade.classes.set == classes.set) << what;
        EXPECT_EQ(v.silhouette_count(), classes.silhouettes);
        EXPECT_EQ(v.occluder_count(), classes.occluders);
        EXPECT_EQ(v.halftone_count(), classes.halftones);
        EXPECT_EQ(v.culled, classes.culled);
        EXPECT_EQ(v.unmade.object, 2);
        EXPECT_FLOAT_EQ(v.unmade.shift, float(p.silhouette_shift * s.spacing));
        // Cool-to-warm's 32 levels: entry k is the colour at the middle of its run of L.
        EXPECT_EQ(v.unmade.shading, Shading::cool_warm);
        EXPECT_EQ(v.unmade.alpha, u.object_colour.a);
        ASSERT_EQ(v.unmade.scale.size(), std::size_t(u.levels));
        for (int k = 0; k < u.levels; ++k)
          EXPECT_EQ(v.unmade.scale[k], shaded_colour(2 * (k + 0.5) / u.levels - 1, u)) << k;
      }
}

// rasterise() against the ray through each pixel's centre intersected with every disk, the
// nearest kept: oblique disks of random sizes, orthographic and perspective.
// The ray through the centre of pixel (i, j), worked out from the camera on its own (the
// brute-force reference of the rasteriser tests).
void pixel_ray(const Camera& c, const Viewport& vp, int i, int j, glm::dvec3& o, glm::dvec3& dir) {
  const glm::dvec3 f = c.forward(), right = c.right(), up = c.image_up();
  const double tan_half = std::tan(0.5 * c.fov_deg * M_PI / 180), half_h = 0.5 * c.height_mm;
  const double x = 2 * (i + 0.5) / vp.width - 1, y = 1 - 2 * (j + 0.5) / vp.height;
  o = c.eye, dir = f;
  if (c.projection == Projection::perspective)
    dir = glm::normalize(f + right * (x * tan_half * vp.aspect()) + up * (y * tan_half));
  else
    o = c.eye + right * (x * half_h * vp.aspect()) + up * (y * half_h);
}

// A deterministic uniform draw in [0, 1) (xorshift), and `count` disks of random centre (within
// 30 mm of the origin), orientation and radius (1 to 7 mm) drawn with it.
struct Draws {
  std::uint64_t state;
  double operator()() {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return double(state >> 11) * (1.0 / 9007199254740992.0);
  }
};
std::vector<Disk> random_disks(Draws& uniform, int count) {
  std::vector<Disk> out;
  for (int k = 0; k < count; ++k) {
    const glm::dvec3 n =
        glm::normalize(glm::dvec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5));
    out.push_back({glm::vec3(60 * uniform() - 30, 60 * uniform() - 30, 60 * uniform() - 30),
                   glm::vec3(n),
                   float(1 + 6 * uniform()),
                   {1, 1, 1, 1},
                   Pass::occluder,
                   0});
  }
  return out;
}

// unproject() inverts project(), in both projections, off the view's centre and at any depth.
TEST(Disks, UnprojectIsTheInverseOfProject) {
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    Camera c = looking_along_y(proj);
    c.eye = {3, -150, 7};
    c.up = glm::normalize(glm::dvec3(0.2, 0, 1));
    const Viewport v{640, 360};
    for (const glm::dvec3 p :
         {glm::dvec3(0, 0, 0), glm::dvec3(14, 20, -9), glm::dvec3(-25, -40, 12)}) {
      double x = 0, y = 0, depth = 0;
      ASSERT_TRUE(project(c, v, p, x, y, depth));
      const glm::dvec3 q = unproject(c, v, x, y, depth);
      EXPECT_NEAR(glm::distance(p, q), 0.0, 1e-9) << int(proj);
    }
    // A pixel's corner, unprojected, projects back onto it.
    double x = 0, y = 0, depth = 0;
    ASSERT_TRUE(project(c, v, unproject(c, v, 17, 301, 120), x, y, depth));
    EXPECT_NEAR(x, 17, 1e-9);
    EXPECT_NEAR(y, 301, 1e-9);
    EXPECT_NEAR(depth, 120, 1e-9);
  }
}

TEST(Disks, TheRasterIsTheNearestDiskThroughEachPixelCentre) {
  Draws uniform{12345};
  const std::vector<Disk> disks = random_disks(uniform, 300);
  std::vector<const Disk*> ptrs;
  for (const Disk& d : disks) ptrs.push_back(&d);
  const Viewport vp{160, 120};
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    const Camera c = looking_along_y(proj);
    const DiskRaster r = rasterise(ptrs, c, vp);
    const glm::dvec3 f = c.forward();
    std::size_t covered = 0, mismatched = 0;
    for (int j = 0; j < vp.height; ++j)
      for (int i = 0; i < vp.width; ++i) {
        glm::dvec3 o, dir;
        pixel_ray(c, vp, i, j, o, dir);
        double best = std::numeric_limits<double>::infinity();
        int which = -1;
        for (std::size_t k = 0; k < disks.size(); ++k) {
          const glm::dvec3 centre(disks[k].centre), n(disks[k].normal);
          const double t = glm::dot(n, centre - o) / glm::dot(n, dir);
          const glm::dvec3 e = o + t * dir - centre;
          const double depth = glm::dot(o + t * dir - c.eye, f);
          if (glm::dot(e, e) <= double(disks[k].radius) * disks[k].radius && depth > 0 &&
              depth < best)
            best = depth, which = int(k);
        }
        const std::size_t cell = std::size_t(j) * vp.width + i;
        covered += which >= 0;
        if (which != r.index[cell]) {
          // Only where two disks meet at the same depth may the nearest be either.
          const bool tie =
              which >= 0 && r.index[cell] >= 0 && std::abs(best - r.depth[cell]) < 1e-4 * best;
          mismatched += !tie;
          continue;
        }
        if (which >= 0) {
          EXPECT_NEAR(r.depth[cell], best, 1e-5 * best);
        }
      }
    EXPECT_GT(covered, std::size_t(vp.width) * vp.height / 4);
    EXPECT_EQ(mismatched, 0u) << (proj == Projection::perspective ? "perspective" : "orthographic");
  }
}

// shown_pixels() for halftone disks: a pixel is covered where the ray through its centre meets
// the disk grown by kShownGrowPx pixels, and shown where that point is no farther than the
// nearest occluder there; checked against brute-force ray casting, and nearest_depth() against
// rasterise().
TEST(Disks, ShownPixelsAreWhereTheGrownDiskMeetsTheRayInFrontOfTheOccluders) {
  Draws uniform{987};
  const std::vector<Disk> occluders = random_disks(uniform, 200), dots = random_disks(uniform, 100);
  std::vector<const Disk*> front_ptrs, dot_ptrs;
  for (const Disk& d : occluders) front_ptrs.push_back(&d);
  for (const Disk& d : dots) dot_ptrs.push_back(&d);
  const Viewport vp{160, 120};
  for (Projection proj : {Projection::orthographic, Projection::perspective}) {
    const Camera c = looking_along_y(proj);
    const std::vector<float> front = nearest_depth(front_ptrs, c, vp);
    EXPECT_EQ(front, rasterise(front_ptrs, c, vp).depth);
    const std::vector<std::uint8_t> shown = shown_pixels(dot_ptrs, c, vp, front);
    const glm::dvec3 f = c.forward();
    const double tan_half = std::tan(0.5 * c.fov_deg * M_PI / 180), half_h = 0.5 * c.height_mm;
    std::size_t counts[3] = {0, 0, 0}, mismatched = 0;
    for (int j = 0; j < vp.height; ++j)
      for (int i = 0; i < vp.width; ++i) {
        glm::dvec3 o, dir;
        pixel_ray(c, vp, i, j, o, dir);
        const std::size_t cell = std::size_t(j) * vp.width + i;
        int expected = 0;
        bool near_edge = false;  // within a rounding of a disk's rim or the occluders' depth
        for (const Disk& d : dots) {
          const glm::dvec3 centre(d.centre), n(d.normal);
          const double at = glm::dot(centre - c.eye, f);
          const double px = proj == Projection::perspective ? 2 * at * tan_half / vp.height
                                                            : 2 * half_h / vp.height;
          const double grown = d.radius + kShownGrowPx * px;
          const double t = glm::dot(n, centre - o) / glm::dot(n, dir);
          const glm::dvec3 e = o + t * dir - centre;
          const double depth = glm::dot(o + t * dir - c.eye, f);
          if (!(depth > 0)) continue;
          const double r = std::sqrt(glm::dot(e, e));
          if (std::abs(r - grown) < 1e-6 * grown) near_edge = true;
          if (r > grown) continue;
          // shown_pixels()'s tolerance: float depths of two disks in one plane.
          const double z = front[cell], at_most = z + 1e-5 * std::abs(z) + 1e-4;
          if (std::abs(depth - at_most) < 1e-3) near_edge = true;
          expected = std::max(expected, depth <= at_most ? 2 : 1);
        }
        ++counts[shown[cell]];
        mismatched += shown[cell] != expected && !near_edge;
      }
    EXPECT_EQ(mismatched, 0u) << (proj == Projection::perspective ? "perspective" : "orthographic");
    EXPECT_GT(counts[1], 500u);  // hidden parts
    EXPECT_GT(counts[2], 500u);  // and shown ones
  }
  // Enough disks for several pieces on several workers, merged.
  std::vector<Disk> many;
  for (int k = 0; k < 40000; ++k) {
    Disk d = dots[k % dots.size()];
    d.centre += glm::vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5) * 20.0f;
    d.radius *= 0.3f;
    many.push_back(d);
  }
  std::vector<const Disk*> many_ptrs;
  for (const Disk& d : many) many_ptrs.push_back(&d);
  const Camera c = looking_along_y(Projection::perspective);
  EXPECT_EQ(nearest_depth(many_ptrs, c, vp), rasterise(many_ptrs, c, vp).depth);
}

// shown_pixels() for silhouette pens: an edge-on disk (a vertical line on screen), half of it
// behind a facing occluder, shows where the occluder is not, over half the pen and the grown rim
// either side of the line, and is hidden (covered, 1) behind it.
TEST(Disks, ShownPixelsOfAPenAreItsWidthAndStopAtTheOccluder) {
  const Camera c = looking_along_y(Projection::orthographic);  // 80 mm high
  const Viewport vp{200, 200};                                 // 0.4 mm a pixel
  // In the plane x = 0.3 (pixel centres 0.25, 0.75, 1.25 ... pixels from it), radius 20 mm:
  // depths 380-420.
  const Disk pen{{0.3f, 0, 0}, {1, 0, 0}, 20, {0, 0, 0, 1}, Pass::silhouette, 0};
  // Facing the eye at depth 300 (y = -100), covering z > 0 only: x in [-30, 30], z in [0, 60].
  const Disk occluder{{0, -100, 30}, {0, -1, 0}, 30, {1, 1, 1, 1}, Pass::occluder, 0};
  const std::vector<float> front = nearest_depth({&occluder}, c, vp);
  const double pen_px = 3;
  const std::vector<std::uint8_t> shown = shown_pixels({&pen}, c, vp, front, pen_px);
  const double reach = 0.5 * pen_px + kShownGrowPx;
  for (int j = 0; j < vp.height; ++j)
    for (int i = 0; i < vp.width; ++i) {
      const double x = (i + 0.5 - 100) * 0.4, z = (100 - (j + 0.5)) * 0.4;  // mm
      const double off = std::abs(x - 0.3) / 0.4;                           // pixels
      const std::uint8_t got = shown[std::size_t(j) * vp.width + i];
      if (off > reach + 0.01 || std::abs(z) > 20 + reach * 0.4 + 0.01) {
        EXPECT_EQ(got, 0) << i << "," << j;  // beyond the pen
      } else if (off < reach - 0.1 && std::abs(z) < 19) {
        // Within the pen: hidden above z = 0 (the occluder, 30 mm with its rim at z = 0), shown
        // below.
        if (z > 0.5) {
          EXPECT_EQ(got, 1) << i << "," << j;
        } else if (z < -0.5) {
          EXPECT_EQ(got, 2) << i << "," << j;
        }
      }
    }
}

// shown_pixels()'s `shows`, for pens and plain disks: one half behind the occluder shows (2), one
// wholly behind it is hidden wherever it covers (1), one off the picture covers nothing (0); one
// whose centre is behind the occluder but whose lower end reaches past its rim shows, as it does
// in glrender.
TEST(Disks, ShownPixelsTellWhichDisksShowAnywhere) {
  const Camera c = looking_along_y(Projection::orthographic);  // 80 mm high, +-40 mm
  const Viewport vp{200, 200};
  // Facing the eye at depth 300, covering x in [-30, 30], z in [0, 60] (as above).
  const Disk occluder{{0, -100, 30}, {0, -1, 0}, 30, {1, 1, 1, 1}, Pass::occluder, 0};
  const std::vector<float> front = nearest_depth({&occluder}, c, vp);
  auto pen_at = [](float x, float z, float radius) {  // tilted 45 degrees from the eye
    return Disk{{x, 0, z}, {0.7071068f, -0.7071068f, 0}, radius, {0, 0, 0, 1}, Pass::silhouette, 0};
  };
  const Disk half = pen_at(0.3f, 0, 20), behind = pen_at(-10, 30, 15), away = pen_at(500, 0, 5),
             reaching = pen_at(10, 20, 22);  // z from -2 to 42, its centre hidden
  for (const double pen_px : {0.0, 3.0}) {
    std::vector<std::uint8_t> shows;
    shown_pixels({&half, &behind, &away, &reaching}, c, vp, front, pen_px, &shows);
    EXPECT_EQ(shows, (std::vector<std::uint8_t>{2, 1, 0, 2})) << pen_px;
  }
}

// The winding number of `loops` about p.
int winding(const std::vector<std::vector<glm::dvec2>>& loops, glm::dvec2 p) {
  int w = 0;
  for (const auto& loop : loops)
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const glm::dvec2 a = loop[k], b = loop[(k + 1) % loop.size()];
      const double cross = (b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y);
      if (a.y <= p.y && b.y > p.y && cross > 0) ++w;
      if (a.y > p.y && b.y <= p.y && cross < 0) --w;
    }
  return w;
}

double signed_area(const std::vector<glm::dvec2>& loop) {
  double a = 0;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const glm::dvec2 p = loop[k], q = loop[(k + 1) % loop.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

// mask_outlines(): the loops hold exactly the centres of the pixels of the value, by the
// even-odd and the non-zero rule alike, on random masks of three values; and the shapes of a
// pixel alone (a diamond of half its area), a ring (an outline and a hole, run opposite ways)
// and two pixels that meet at a corner (apart), with the scale applied.
TEST(Disks, MaskOutlinesHoldExactlyThePixelsOfTheirValue) {
  Draws uniform{4242};
  for (const double density : {0.1, 0.5, 0.9}) {
    const Viewport vp{37, 23};
    std::vector<std::uint8_t> mask(std::size_t(vp.width) * vp.height);
    for (auto& m : mask) m = uniform() < density ? 1 : uniform() < 0.5 ? 0 : 2;
    const auto loops = mask_outlines(mask, 1, vp, 2.0, 3.0);
    // Inside, the winding is that of one loop run the way of cairo_rectangle() (clockwise on
    // the screen, y down), which vector.cpp turns the loops against.
    const int rectangle = winding({{{0, 0}, {1e3, 0}, {1e3, 1e3}, {0, 1e3}}}, {1, 1});
    ASSERT_NE(rectangle, 0);
    std::size_t wrong = 0;
    for (int j = 0; j < vp.height; ++j)
      for (int i = 0; i < vp.width; ++i) {
        const int w = winding(loops, {(i + 0.5) * 2.0, (j + 0.5) * 3.0});
        const bool inside = mask[std::size_t(j) * vp.width + i] == 1;
        wrong += w != (inside ? rectangle : 0);
      }
    EXPECT_EQ(wrong, 0u) << density;
    EXPECT_GT(loops.size(), 3u);
  }
  const Viewport vp{5, 5};
  std::vector<std::uint8_t> one(25, 0);
  one[2 * 5 + 2] = 1;
  const auto diamond = mask_outlines(one, 1, vp);
  ASSERT_EQ(diamond.size(), 1u);
  EXPECT_EQ(diamond[0].size(), 4u);
  EXPECT_DOUBLE_EQ(signed_area(diamond[0]), 0.5);  // the pixel on the right, y down
  std::vector<std::uint8_t> ring(25, 0);
  for (int j = 1; j <= 3; ++j)
    for (int i = 1; i <= 3; ++i) ring[j * 5 + i] = !(i == 2 && j == 2);
  const auto rings = mask_outlines(ring, 1, vp, 10, 10);
  ASSERT_EQ(rings.size(), 2u);
  const double outer = signed_area(rings[0]), hole = signed_area(rings[1]);
  // Marching squares: the outer loop cuts the ring's four corners by an eighth of a pixel
  // each, the hole is a diamond of half a pixel, run the other way.
  EXPECT_NEAR(outer, (9 - 4 * 0.125) * 100, 1e-9);
  EXPECT_NEAR(hole, -0.5 * 100, 1e-9);
  std::vector<std::uint8_t> corner(25, 0);
  corner[1 * 5 + 1] = corner[2 * 5 + 2] = 1;
  EXPECT_EQ(mask_outlines(corner, 1, vp).size(), 2u);
  EXPECT_THROW(mask_outlines(corner, 1, Viewport{4, 5}), std::invalid_argument);
}

// DiskParams::cull_back_faces: a closed set loses exactly its points with n . v above
// kHiddenFacing (or T_sil where larger), seen from outside; an open set, the option off, or a
// perspective eye inside the set's bounds lose none.
TEST(Disks, CullingLeavesOutExactlyTheClosedSetsPointsFacingAway) {
  PointSet s = test::fibonacci_sphere({0, 0, 0}, 20, 20000);
  s.closed = true;
  for (Projection proj : {Projection::orthographic, Projection::perspective})
    for (double t_sil : {0.2, 0.5}) {
      const Camera c = looking_along_y(proj);
      DiskParams p;
      p.silhouette_threshold = t_sil;
      p.cull_back_faces = true;
      const ViewDisks v = classify(s, c, {400, 400}, p);
      std::size_t away = 0;
      for (std::size_t k = 0; k < s.size(); ++k)
        away += glm::dot(glm::dvec3(s.normals[k]), c.view_direction(glm::dvec3(s.positions[k]))) >
                std::max(kHiddenFacing, t_sil);
      ASSERT_GT(away, s.size() / 5);
      EXPECT_EQ(v.culled, away);
      EXPECT_EQ(v.occluders.size() + v.silhouettes.size() + away, s.size());
      for (const Disk& d : v.occluders)
        EXPECT_LE(glm::dot(glm::dvec3(d.normal), c.view_direction(glm::dvec3(d.centre))),
                  std::max(kHiddenFacing, t_sil) + 1e-6);
      const ViewDisks all = classify(s, c, {400, 400}, DiskParams{});
      EXPECT_EQ(all.culled, 0u);
      EXPECT_EQ(v.silhouettes.size(), classify(s, c, {400, 400},
                                               [&] {
                                                 DiskParams q;
                                                 q.silhouette_threshold = t_sil;
                                                 return q;
                                               }())
                                          .silhouettes.size());
    }
  DiskParams p;
  p.cull_back_faces = true;
  const Camera c = looking_along_y(Projection::perspective);
  s.closed = false;
  EXPECT_EQ(classify(s, c, {400, 400}, p).culled, 0u) << "not known to be closed";
  s.closed = true;
  Camera inside = c;
  inside.eye = {0, -5, 0};
  EXPECT_EQ(classify(s, inside, {400, 400}, p).culled, 0u) << "the eye inside";
  Camera cut = looking_along_y(Projection::orthographic);
  EXPECT_GT(classify(s, cut, {400, 400}, p).culled, 0u);
  cut.eye = {0, -10, 0};  // the rays start in the sphere: it is drawn cut open
  cut.target = {0, 30, 0};
  EXPECT_EQ(classify(s, cut, {400, 400}, p).culled, 0u) << "an orthographic eye plane inside";
}

TEST(Disks, SilhouettesBehindAnotherSurfaceAreHidden) {
  // A small sphere in front hides part of the rim of a larger one behind it.
  const glm::dvec3 front_centre(0, -40, 0), back_centre(12, 40, 0);
  const double front_r = 10, back_r = 15;
  PointSet front = test::fibonacci_sphere(front_centre, front_r, 8000);
  PointSet back = test::fibonacci_sphere(back_centre, back_r, 18000);
  PointSet both = front.clone();
  both.append(back);
  both.spacing = std::max(front.spacing, back.spacing);
  // At screen size, and at print size, where the visibility raster is capped.
  for (const Viewport vp : {Viewport{800, 800}, Viewport{7016, 9921}})
    for (Projection proj : {Projection::orthographic, Projection::perspective}) {
      Camera c = looking_along_y(proj);
      ViewDisks v = classify(both, c, vp);
      std::size_t hidden_expected = 0, hidden_wrongly_shown = 0, shown_expected = 0, shown = 0;
      for (std::size_t k = 0; k < v.silhouettes.size(); ++k) {
        const glm::dvec3 x(v.silhouettes[k].centre);
        if (glm::length(x - back_centre) > back_r + 1) continue;  // only the back sphere's rim
        // Where the line of sight from the eye passes relative to the front sphere.
        const glm::dvec3 dir = c.view_direction(x);
        const double miss = glm::length(x + glm::dot(front_centre - x, dir) * dir - front_centre);
        if (miss < front_r - 1.0) {
          ++hidden_expected;
          hidden_wrongly_shown += v.silhouette_visible[k];
        } else if (miss > front_r + 1.0) {
          ++shown_expected;
          shown += v.silhouette_visible[k];
        }
      }
      ASSERT_GT(hidden_expected, 50u);
      ASSERT_GT(shown_expected, 500u);
      EXPECT_EQ(hidden_wrongly_shown, 0u) << "hidden silhouette leaks through the front sphere";
      EXPECT_GT(double(shown) / shown_expected, 0.9) << shown << " of " << shown_expected;
      std::printf(
          "%d x %d %s: %zu of %zu rim disks clear of the front sphere visible, %zu of %zu behind "
          "it "
          "hidden\n",
          vp.width, vp.height, proj == Projection::perspective ? "perspective" : "orthographic",
          shown, shown_expected, hidden_expected - hidden_wrongly_shown, hidden_expected);
    }
}

}  // namespace
}  // namespace fabrica
