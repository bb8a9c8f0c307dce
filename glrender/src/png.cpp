#include <png.h>

#include <cmath>
#include <csetjmp>

#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"

namespace fabrica::gl {

void write_png(const Image& image, const std::filesystem::path& path, double dpi) {
  if (!(dpi > 0) || dpi > 1e6) throw Error(FileLoc(path), "DPI must be positive");
  AtomicFile file(path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw Error(FileLoc(path), "cannot start a PNG writer");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error(FileLoc(path), "PNG encoding failed");
  }
  png_set_write_fn(
      png, &file.stream(),
      [](png_structp p, png_bytep data, png_size_t n) {
        static_cast<std::ofstream*>(png_get_io_ptr(p))
            ->write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
      },
      [](png_structp p) { static_cast<std::ofstream*>(png_get_io_ptr(p))->flush(); });
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // 8-bit sRGB (the scene's colours are sRGB and are written as given), with the DPI.
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  const auto per_metre = static_cast<png_uint_32>(std::lround(dpi / 0.0254));
  png_set_pHYs(png, info, per_metre, per_metre, PNG_RESOLUTION_METER);
  // Rows unfiltered: an illustration's flat colours and repeated dots deflate better raw than
  // as differences, and libpng's adaptive choice tries all five filters on every row.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.pixel(0, y)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  file.commit();
}

}  // namespace fabrica::gl
