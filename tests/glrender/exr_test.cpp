// The multi-layer EXR against analytic answers: read back with OpenEXR, every layer checked on a
// sphere whose depth and outline are known.
#include <OpenEXR/ImfArray.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringVectorAttribute.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Imath/half.h>
#include <cmath>
#include <filesystem>

#include "../illustrate/cameras.h"
#include "../illustrate/sphere_points.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica::gl {
namespace {

TEST(Exr, EveryLayerMatchesTheSphereItShows) {
  constexpr int kSize = 256;
  const double r = 15, height_mm = 40;
  PointSet s = test::fibonacci_sphere({0, 0, 0}, r, 30000);
  const Camera c = test::along_y(height_mm, 300);
  DiskParams p;
  p.object_colour = {0.5f, 0.5f, 0.5f, 1};
  p.halftone = false;
  Image im =
      render_image({classify(s, c, {kSize, kSize}, p)}, c, {1, 1, 1, 1}, kSize, kSize, {}, 100,
                   true);  // in tiles, to check the layers are stitched too
  ASSERT_TRUE(im.has_layers());
  const auto path = std::filesystem::temp_directory_path() /
                    ("fabrica_layers_" + std::to_string(::getpid()) + ".exr");
  write_exr(im, path, {"ball"}, 600);

  Imf::InputFile in(path.c_str());
  const Imf::Header& h = in.header();
  ASSERT_EQ(h.dataWindow().max.x, kSize - 1);
  for (const char* name : {"R", "G", "B", "A", "Z", "object.id", "coverage.occluder",
                           "coverage.silhouette", "coverage.halftone"})
    EXPECT_NE(h.channels().findChannel(name), nullptr) << name;
  EXPECT_EQ(h.channels().findChannel("object.id")->type, Imf::UINT);
  ASSERT_TRUE(Imf::hasXDensity(h));
  EXPECT_EQ(Imf::xDensity(h), 600.0f);
  const auto* names = h.findTypedAttribute<Imf::StringVectorAttribute>("fabrica.objects");
  ASSERT_NE(names, nullptr);
  EXPECT_EQ(names->value(), std::vector<std::string>{"ball"});

  const std::size_t n = std::size_t(kSize) * kSize;
  std::vector<half> red(n), occ(n), sil(n), half_tone(n);
  std::vector<float> z(n);
  std::vector<std::uint32_t> id(n);
  Imf::FrameBuffer fb;
  auto slice = [&](const char* name, Imf::PixelType t, void* base, std::size_t size) {
    fb.insert(name, Imf::Slice(t, static_cast<char*>(base), size, size * kSize));
  };
  slice("R", Imf::HALF, red.data(), sizeof(half));
  slice("Z", Imf::FLOAT, z.data(), sizeof(float));
  slice("object.id", Imf::UINT, id.data(), sizeof(std::uint32_t));
  slice("coverage.occluder", Imf::HALF, occ.data(), sizeof(half));
  slice("coverage.silhouette", Imf::HALF, sil.data(), sizeof(half));
  slice("coverage.halftone", Imf::HALF, half_tone.data(), sizeof(half));
  in.setFrameBuffer(fb);
  in.readPixels(0, kSize - 1);
  std::filesystem::remove(path);

  const double px = height_mm / kSize;
  std::size_t inside = 0, outside = 0, z_bad = 0, id_bad = 0, cover_bad = 0, rim_ink = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const std::size_t k = std::size_t(y) * kSize + x;
      const double u = (x + 0.5 - kSize / 2.0) * px, v = (kSize / 2.0 - y - 0.5) * px;
      const double d = std::hypot(u, v);
      if (d < r - 1.0) {  // well inside: the front of the sphere, occluders only
        ++inside;
        const double front = 300 - std::sqrt(r * r - d * d);
        z_bad += std::abs(z[k] - front) > 0.25;
        id_bad += id[k] != 1;
        cover_bad += std::abs(float(occ[k]) - 1.0f) > 1e-3f || float(half_tone[k]) != 0.0f;
        // Mid-grey, sRGB 0.5, is linear 0.214.
        cover_bad += std::abs(float(red[k]) - 0.214f) > 0.003f;
      } else if (d > r + 1.0) {
        ++outside;
        z_bad += !std::isinf(z[k]);
        id_bad += id[k] != 0;
        cover_bad += float(occ[k]) != 0.0f || float(sil[k]) != 0.0f;
        cover_bad += float(red[k]) != 1.0f;
      } else {
        rim_ink += float(sil[k]) > 0.5f;
      }
    }
  EXPECT_GT(inside, 10000u);
  EXPECT_GT(outside, 10000u);
  EXPECT_EQ(z_bad, 0u);
  EXPECT_EQ(id_bad, 0u);
  EXPECT_EQ(cover_bad, 0u);
  EXPECT_GT(rim_ink, std::size_t(2 * M_PI * r / px));  // the silhouette runs round the rim
}

TEST(Exr, AnImageWithoutLayersIsRefused) {
  Image im;
  im.width = im.height = 2;
  im.rgba.assign(16, 255);
  EXPECT_THROW(write_exr(im, "/tmp/never.exr", {}), Error);
  EXPECT_FALSE(std::filesystem::exists("/tmp/never.exr"));
}

}  // namespace
}  // namespace fabrica::gl
