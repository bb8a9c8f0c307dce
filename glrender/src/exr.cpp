// Multi-layer OpenEXR output for compositing. OpenEXR's headers stay in this file.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStringVectorAttribute.h>

#include <Imath/half.h>
#include <cmath>
#include <exception>

#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"

namespace fabrica::gl {
namespace {

float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace

void write_exr(const Image& image, const std::filesystem::path& path,
               const std::vector<std::string>& objects, double dpi) {
  if (!image.has_layers())
    throw Error(FileLoc(path), "an EXR needs the render layers (depth, object id, coverage)");
  if (!(dpi > 0) || dpi > 1e6) throw Error(FileLoc(path), "DPI must be positive");
  const std::size_t pixels = static_cast<std::size_t>(image.width) * image.height;
  // Planar copies in the channels' own types.
  std::vector<half> rgba(pixels * 4), coverage(pixels * 3);
  float decode[256];
  for (int v = 0; v < 256; ++v) decode[v] = srgb_to_linear(v / 255.0f);
  for (std::size_t n = 0; n < pixels; ++n) {
    for (int c = 0; c < 3; ++c) rgba[4 * n + c] = half(decode[image.rgba[4 * n + c]]);
    rgba[4 * n + 3] = half(image.rgba[4 * n + 3] / 255.0f);
    for (int c = 0; c < 3; ++c) coverage[3 * n + c] = half(image.coverage[4 * n + c] / 255.0f);
  }

  AtomicFile file(path);
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::addXDensity(header, static_cast<float>(dpi));
    header.insert("fabrica.objects", Imf::StringVectorAttribute(objects));
    Imf::ChannelList& ch = header.channels();
    for (const char* c : {"R", "G", "B", "A"}) ch.insert(c, Imf::Channel(Imf::HALF));
    ch.insert("Z", Imf::Channel(Imf::FLOAT));
    ch.insert("object.id", Imf::Channel(Imf::UINT));
    for (const char* c : {"coverage.occluder", "coverage.silhouette", "coverage.halftone"})
      ch.insert(c, Imf::Channel(Imf::HALF));

    Imf::FrameBuffer fb;
    const std::size_t w = static_cast<std::size_t>(image.width);
    auto slice = [&](const char* name, Imf::PixelType type, const void* base,
                     std::size_t x_stride) {
      fb.insert(name, Imf::Slice(type, const_cast<char*>(static_cast<const char*>(base)), x_stride,
                                 x_stride * w));
    };
    const char* rgba_names[] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c) slice(rgba_names[c], Imf::HALF, &rgba[c], 4 * sizeof(half));
    slice("Z", Imf::FLOAT, image.depth.data(), sizeof(float));
    slice("object.id", Imf::UINT, image.object.data(), sizeof(std::uint32_t));
    const char* coverage_names[] = {"coverage.occluder", "coverage.silhouette",
                                    "coverage.halftone"};
    for (int c = 0; c < 3; ++c) slice(coverage_names[c], Imf::HALF, &coverage[c], 3 * sizeof(half));

    Imf::StdOFStream stream(file.stream(), path.c_str());
    Imf::OutputFile out(stream, header);
    out.setFrameBuffer(fb);
    out.writePixels(image.height);
  } catch (const std::exception& e) {
    throw Error(FileLoc(path), std::string("EXR encoding failed: ") + e.what());
  }
  file.commit();
}

}  // namespace fabrica::gl
