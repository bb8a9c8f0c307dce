#include "fabrica/exporters/pov.h"

#include <unistd.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <glm/geometric.hpp>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "common.h"
#include "fabrica/exporters/process.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/interrupt.h"

namespace fabrica::pov {
namespace fs = std::filesystem;
namespace {

using exporters::kPassName;

// Text out fast: numbers through to_chars into one buffer, flushed to the file in large pieces
// (1M disks must export in well under a second).
class Writer {
 public:
  // Writes `path` (a staging file); errors name `named`, the file the user will see.
  Writer(const fs::path& path, const fs::path& named) : path_(named), out_(path, std::ios::binary) {
    if (!out_) throw Error(FileLoc(named), "cannot write");
    buf_.reserve(kFlush + 4096);
  }
  Writer& operator<<(std::string_view s) {
    buf_.append(s);
    return *this;
  }
  Writer& operator<<(char c) {
    buf_.push_back(c);
    return *this;
  }
  Writer& operator<<(long long v) {
    char t[24];
    auto r = std::to_chars(t, t + sizeof t, v);
    buf_.append(t, r.ptr);
    return *this;
  }
  Writer& operator<<(int v) { return *this << static_cast<long long>(v); }
  Writer& operator<<(std::size_t v) { return *this << static_cast<long long>(v); }
  // Fixed point with `digits` decimals, trailing zeros dropped ("-0" written as "0").
  Writer& num(double v, int digits) {
    if (!std::isfinite(v)) v = 0;
    char t[64];
    auto r = std::to_chars(t, t + sizeof t, v, std::chars_format::fixed, digits);
    if (r.ec != std::errc()) throw Error(FileLoc(path_), "a coordinate too large to write");
    char* end = r.ptr;
    if (std::find(t, end, '.') != end) {
      while (end[-1] == '0') --end;
      if (end[-1] == '.') --end;
    }
    if (end - t == 2 && t[0] == '-' && t[1] == '0')
      buf_.push_back('0');
    else
      buf_.append(t, end);
    return *this;
  }
  // Shortest text that reads back as the same double: for the camera's vectors, which POV-Ray
  // checks for perpendicularity to 1e-10.
  Writer& exact(const glm::dvec3& v) {
    buf_.push_back('<');
    for (int k = 0; k < 3; ++k) {
      char t[32];
      auto r = std::to_chars(t, t + sizeof t, std::isfinite(v[k]) ? v[k] : 0.0);
      buf_.append(t, r.ptr);
      buf_.push_back(k < 2 ? ',' : '>');
    }
    return *this;
  }
  Writer& vec(const glm::dvec3& v, int digits) {
    buf_.push_back('<');
    num(v.x, digits).buf_.push_back(',');
    num(v.y, digits).buf_.push_back(',');
    num(v.z, digits).buf_.push_back('>');
    return *this;
  }
  void maybe_flush() {
    if (buf_.size() >= kFlush) flush();
  }
  std::size_t close() {
    flush();
    out_.close();
    if (!out_) throw Error(FileLoc(path_), "write failed (disk full?)");
    return bytes_;
  }

 private:
  static constexpr std::size_t kFlush = 1 << 22;
  void flush() {
    out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    bytes_ += buf_.size();
    buf_.clear();
    if (!out_) throw Error(FileLoc(path_), "write failed (disk full?)");
  }
  fs::path path_;
  std::ofstream out_;
  std::string buf_;
  std::size_t bytes_ = 0;
};

// A colour as the 8-bit sRGB value a texture is declared for.
std::uint32_t colour_key(const glm::vec4& c) {
  auto q = [](float v) {
    return static_cast<std::uint32_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
  };
  return q(c.r) << 24 | q(c.g) << 16 | q(c.b) << 8 | q(c.a);
}

void write_rgb(Writer& w, std::uint32_t key) {
  const unsigned alpha = key & 255;
  w << (alpha == 255 ? "rgb <" : "rgbt <");
  w.num(((key >> 24) & 255) / 255.0, 4) << ',';
  w.num(((key >> 16) & 255) / 255.0, 4) << ',';
  w.num(((key >> 8) & 255) / 255.0, 4);
  if (alpha != 255) w << ',', w.num(1.0 - alpha / 255.0, 4);
  w << '>';
}

// Two unit vectors completing `n` to an orthonormal basis.
void basis(const glm::dvec3& n, glm::dvec3& a, glm::dvec3& b) {
  a = glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0))
                                         : glm::cross(n, glm::dvec3(0, 1, 0)));
  b = glm::cross(n, a);
}

// The disks of one layer, grouped by pass and colour: each group one union with one texture.
struct Group {
  Pass pass;
  std::uint32_t colour;
  std::vector<const Disk*> disks;
  std::string texture;  // its identifier
};

// A translucent point layer's occluders are drawn as its nearest surface's sheet instead (see
// nearest_sheet(); `nearest` is its occluders' own raster), and it keeps only the halftone disks
// of that surface (exporters::shown_disks()).
std::vector<Group> groups_of(const ViewDisks& l, int layer, const Camera& camera,
                             const DiskRaster* nearest) {
  std::map<std::pair<int, std::uint32_t>, std::vector<const Disk*>> by;
  const bool translucent = fabrica::translucent(l);
  std::vector<std::uint8_t> halftone(l.halftone.size(), 1);
  if (nearest)
    halftone = exporters::shown_disks(l.halftone, l.occluders, camera, *nearest);
  else
    for (const Disk& d : l.occluders) by[{0, colour_key(d.colour)}].push_back(&d);
  for (std::size_t n = 0; n < l.silhouettes.size(); ++n)
    if (exporters::exported_silhouette(l, n, translucent))
      by[{1, colour_key(l.silhouettes[n].colour)}].push_back(&l.silhouettes[n]);
  for (std::size_t n = 0; n < l.halftone.size(); ++n)
    if (halftone[n]) by[{2, colour_key(l.halftone[n].colour)}].push_back(&l.halftone[n]);
  std::vector<Group> out;
  std::map<int, int> count;
  for (auto& [key, disks] : by) {
    Group g{static_cast<Pass>(key.first), key.second, std::move(disks), {}};
    const int k = count[key.first]++;
    g.texture = "Fabrica_" + std::to_string(layer) + "_" + kPassName[key.first] +
                (k ? "_" + std::to_string(k) : "");
    out.push_back(std::move(g));
  }
  return out;
}

// A translucent point object's nearest surface as one sheet of quads. glrender blends the colour
// of its nearest occluder disk once a sample; POV-Ray blends every transmitting disc a ray
// passes, and a surface's discs overlap two or three deep (the sphere of
// PovExport.ATranslucentPointObjectShowsItsNearestSurfaceOnce came out 38.6 steps darker as
// discs). The sheet covers the pixels of the object's own raster (the nearest disk through each
// pixel centre): each row's covered pixels in runs of one colour whose depths lie within a tenth
// of a pixel of a line, each run one quad at that line's depth (tilted down the picture as the
// rows above and below go), its corners unprojected from the pixel edges, so that the quads tile
// the covered pixels exactly on screen whatever their depths.
// It lies two occluder radii behind the surface. A ray meets it once.
// Neighbouring quads meet on screen but not in depth, so a ray exactly on their common edge
// would pass both and be tinted twice; POV-Ray's anti-aliasing samples lie at sixteenths of a
// pixel (pixel edges among them), so the sheet is moved by a thousandth of a pixel off them.
constexpr double kSheetOffset = 1e-3;

struct Sheet {
  std::vector<glm::dvec3> corners;    // four a quad, round it
  std::vector<std::uint32_t> colour;  // one a quad
};

Sheet nearest_sheet(const std::vector<Disk>& occluders, const DiskRaster& r, const Camera& camera) {
  Sheet s;
  // Two occluder radii behind the nearest depth: what shown_disks() takes for the same surface,
  // so the halftone dots and silhouettes on it stay in front of it where its depth, a line
  // through pixel centres, strays from theirs.
  const double behind = 2.0 * double(occluders.front().radius);
  const Viewport& v = r.viewport;
  for (int j = 0; j < v.height; ++j) {
    const std::size_t row = std::size_t(j) * v.width;
    for (int i = 0; i < v.width;) {
      const std::int32_t first = r.index[row + i];
      if (first < 0) {
        ++i;
        continue;
      }
      const std::uint32_t key = colour_key(occluders[std::size_t(first)].colour);
      const double z0 = r.depth[row + i] + behind;
      const double tolerance = 0.1 * glm::distance(unproject(camera, v, i, j + 0.5, z0),
                                                   unproject(camera, v, i + 1, j + 0.5, z0));
      // The slopes through the first centre that keep every centre so far within the tolerance.
      double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
      int last = i;
      for (int k = i + 1; k < v.width; ++k) {
        const std::int32_t d = r.index[row + k];
        if (d < 0 || colour_key(occluders[std::size_t(d)].colour) != key) break;
        const double dz = r.depth[row + k] + behind - z0, dx = k - i;
        const double l = std::max(lo, (dz - tolerance) / dx),
                     h = std::min(hi, (dz + tolerance) / dx);
        if (l > h) break;
        lo = l, hi = h, last = k;
      }
      const double slope = last > i ? 0.5 * (lo + hi) : 0.0;
      const double left = z0 - 0.5 * slope, right = z0 + (last - i + 0.5) * slope;
      // The slope down the picture, the run's mean over the rows above and below where the
      // surface goes on (within two pixels' depth a pixel): the quad tilts with the surface, so
      // that a halftone dot on it is in front of it across the pixel, not only at its centre.
      double down = 0;
      int counted = 0;
      for (int k = i; k <= last; ++k) {
        const double z = r.depth[row + k];
        auto step = [&](int jj) {
          const double none = std::numeric_limits<double>::quiet_NaN();
          if (jj < 0 || jj >= v.height) return none;
          const std::size_t at = std::size_t(jj) * v.width + k;
          if (r.index[at] < 0) return none;
          const double dz = (r.depth[at] - z) * (jj > j ? 1 : -1);
          return std::abs(dz) <= 20 * tolerance ? dz : none;
        };
        const double above = step(j - 1), below = step(j + 1);
        if (!std::isnan(above) && !std::isnan(below))
          down += 0.5 * (above + below), ++counted;
        else if (!std::isnan(above) || !std::isnan(below))
          down += std::isnan(above) ? below : above, ++counted;
      }
      if (counted) down /= counted;
      const double x0 = i + kSheetOffset, x1 = last + 1 + kSheetOffset, y0 = j + kSheetOffset,
                   y1 = j + 1 + kSheetOffset;
      s.corners.push_back(unproject(camera, v, x0, y0, left - 0.5 * down));
      s.corners.push_back(unproject(camera, v, x1, y0, right - 0.5 * down));
      s.corners.push_back(unproject(camera, v, x1, y1, right + 0.5 * down));
      s.corners.push_back(unproject(camera, v, x0, y1, left + 0.5 * down));
      s.colour.push_back(key);
      i = last + 1;
    }
  }
  return s;
}

// A mesh2's texture_list of flat textures, one per colour.
void write_texture_list(Writer& w, const std::vector<std::uint32_t>& keys) {
  w << "}\ntexture_list { " << keys.size() << ",\n";
  for (std::size_t k = 0; k < keys.size(); ++k) {
    w << "texture { pigment { ";
    write_rgb(w, keys[k]);
    w << " } finish { ambient 0 diffuse 0 specular 0 emission 1 } }"
      << (k + 1 < keys.size() ? ",\n" : "\n");
  }
}

void write_sheet(Writer& w, const Sheet& s) {
  std::map<std::uint32_t, std::size_t> palette;
  std::vector<std::size_t> texture;
  for (const std::uint32_t key : s.colour)
    texture.push_back(palette.emplace(key, palette.size()).first->second);
  std::vector<std::uint32_t> keys(palette.size());
  for (auto [key, i] : palette) keys[i] = key;
  const std::size_t quads = s.colour.size();
  w << "// occluder: the nearest surface as one sheet, " << quads << " quads, " << keys.size()
    << " colours (translucent: a ray meets it once)\n";
  if (quads == 0) return;  // POV-Ray refuses a mesh2 of no faces
  w << "mesh2 {\nvertex_vectors { " << s.corners.size() << ",\n";
  for (std::size_t k = 0; k < s.corners.size(); ++k) {
    w.vec(s.corners[k], 4) << (k + 1 < s.corners.size() ? ",\n" : "\n");
    w.maybe_flush();
  }
  write_texture_list(w, keys);
  w << "}\nface_indices { " << 2 * quads << ",\n";
  for (std::size_t q = 0; q < quads; ++q) {
    const long long a = static_cast<long long>(4 * q);
    w << '<' << a << ',' << a + 1 << ',' << a + 2 << ">," << texture[q] << ",\n<" << a << ','
      << a + 2 << ',' << a + 3 << ">," << texture[q] << (q + 1 < quads ? ",\n" : "\n");
    w.maybe_flush();
  }
  w << "}\n}\n";
}

std::string edge_texture(std::size_t layer) {
  return "Fabrica_" + std::to_string(layer) + "_edges";
}

// Whether two points read back the same from `digits` decimals (POV-Ray refuses a cylinder whose
// ends are one point).
bool same_when_written(const glm::dvec3& a, const glm::dvec3& b, int digits) {
  for (int k = 0; k < 3; ++k) {
    double back[2];
    const double v[2] = {a[k], b[k]};
    for (int i = 0; i < 2; ++i) {
      char t[64];
      const auto r = std::to_chars(t, t + sizeof t, v[i], std::chars_format::fixed, digits);
      back[i] = v[i];
      if (r.ec == std::errc()) std::from_chars(t, r.ptr, back[i]);
    }
    if (back[0] != back[1]) return false;
  }
  return true;
}

// A polygon layer: its faces as one mesh2, then its visible silhouette edges as cylinders of the
// line's width in millimetres at their depth, with a sphere at each end so that the pieces join.
// An opaque mesh's vertices carry their colours (POV-Ray blends them across each face, as
// glrender interpolates the shading). A translucent mesh's faces are flat, each the mean of its
// vertices' colours (as the vector exporter draws them): POV-Ray shades each of a face's three
// textures in full, so a translucent face would send three transmitted rays on and the rays
// through a mesh of n layers would grow as 3^n (the Colin 27 brain, 492k triangles: 4200 rays a
// sample, 185 s at 200 x 150, flat 0.3 s; PovExport.ATranslucentMeshSendsOneRayOnPerLayer).
// And a translucent mesh keeps only the faces the view shows (exporters::shown_faces()), its
// nearest surface, which is what glrender blends: a ray meets one layer of it, not every fold
// behind.
void write_polygons(Writer& w, const Polygons& g, const std::vector<std::uint8_t>* shown,
                    const std::string& edges_texture, float width,
                    const exporters::PixelSize& pixel) {
  const bool translucent = shown != nullptr;
  std::map<std::uint32_t, std::size_t> palette;
  auto index = [&](const glm::vec4& c) {
    return palette.emplace(colour_key(c), palette.size()).first->second;
  };
  std::vector<std::size_t> texture;  // per vertex, or per face when translucent
  std::size_t faces = g.triangles.size();
  if (translucent) {
    faces = 0;
    texture.assign(g.triangles.size(), 0);
    for (std::size_t t = 0; t < g.triangles.size(); ++t)
      if ((*shown)[t]) texture[t] = index(g.face_colour(t)), ++faces;
  } else {
    for (std::size_t k = 0; k < g.positions.size(); ++k) texture.push_back(index(g.colour(k)));
  }
  std::vector<std::uint32_t> keys(palette.size());
  for (auto [key, i] : palette) keys[i] = key;
  w << "// faces: " << faces << " of " << g.triangles.size() << " triangles, " << keys.size()
    << " colours" << (translucent ? ", flat, the nearest surface (translucent)" : "") << "\n";
  if (faces > 0) {  // POV-Ray refuses a mesh2 of no faces
    w << "mesh2 {\nvertex_vectors { " << g.positions.size() << ",\n";
    for (std::size_t k = 0; k < g.positions.size(); ++k) {
      w.vec(glm::dvec3(g.positions[k]), 4) << (k + 1 < g.positions.size() ? ",\n" : "\n");
      w.maybe_flush();
    }
    write_texture_list(w, keys);
    w << "}\nface_indices { " << faces << ",\n";
    for (std::size_t k = 0, written = 0; k < g.triangles.size(); ++k) {
      if (translucent && !(*shown)[k]) continue;
      const auto& t = g.triangles[k];
      w << '<' << static_cast<long long>(t[0]) << ',' << static_cast<long long>(t[1]) << ','
        << static_cast<long long>(t[2]) << ">,";
      if (translucent)
        w << texture[k];
      else
        w << texture[t[0]] << ',' << texture[t[1]] << ',' << texture[t[2]];
      w << (++written < faces ? ",\n" : "\n");
      w.maybe_flush();
    }
    w << "}\n}\n";
  }
  std::size_t written = 0;
  for (const Segment& e : g.visible_edges) {
    const glm::dvec3 a(e.a), b(e.b);
    const double r = width * pixel.at(0.5 * (a + b));
    if (!(r > 0)) continue;
    if (written == 0) w << "// silhouette: the visible parts of the silhouette edges\nunion {\n";
    if (glm::length(b - a) > 1e-6 * r && !same_when_written(a, b, 4)) {
      w << "cylinder{";
      w.vec(a, 4) << ',';
      w.vec(b, 4) << ',';
      w.num(r, 5) << "}\n";
    }
    w << "sphere{";
    w.vec(a, 4) << ',';
    w.num(r, 5) << "}\nsphere{";
    w.vec(b, 4) << ',';
    w.num(r, 5) << "}\n";
    ++written;
    w.maybe_flush();
  }
  if (written) w << "texture { " << edges_texture << " }\n}\n";
}

}  // namespace

std::string comment_text(const std::string& text) {
  std::string s;
  for (char c : text) {
    if (s.size() >= 80) break;
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string_view(" _.,+-()").find(c) != std::string_view::npos;
    s.push_back(ok ? c : '_');
  }
  return s;
}

ExportSummary write_scene(const Frame& f, const exporters::ExportOptions& o, const fs::path& dir) {
  const std::vector<ViewDisks>& layers = f.layers;
  const Camera& camera = f.camera;
  const int width = f.viewport.width, height = f.viewport.height;
  const std::vector<std::string> names = f.layer_names();
  if (width < 1 || height < 1)
    throw Error(FileLoc(dir), "image size must be at least 1 x 1 pixels");
  exporters::require_made_disks(layers, FileLoc(dir));
  AtomicFolder folder(dir);
  ExportSummary summary;
  summary.files = {"scene.pov", "scene.ini"};
  std::vector<std::vector<Group>> groups;
  std::vector<std::string> includes;
  // A translucent point layer's own raster: its nearest surface (groups_of(), nearest_sheet()).
  std::vector<std::optional<DiskRaster>> nearest(layers.size());
  for (std::size_t n = 0; n < layers.size(); ++n) {
    const ViewDisks& l = layers[n];
    if (fabrica::translucent(l) && l.polygons.empty() && !l.occluders.empty()) {
      std::vector<const Disk*> own;
      for (const Disk& d : l.occluders) own.push_back(&d);
      nearest[n] = rasterise(own, camera, visibility_viewport({width, height}));
    }
    groups.push_back(
        groups_of(l, static_cast<int>(n), camera, nearest[n] ? &*nearest[n] : nullptr));
    includes.push_back(exporters::layer_stem(n, n < names.size() ? names[n] : "") + ".inc");
    summary.files.push_back(includes.back());
  }

  // The pen: half the line's width in pixels, as millimetres at a depth.
  const double aspect = double(width) / height;
  const bool perspective = camera.projection == Projection::perspective;
  const double tan_half = std::tan(camera.fov_deg * M_PI / 360.0);
  const glm::dvec3 forward = camera.forward();
  const exporters::PixelSize pixel(camera, height);
  auto pixel_mm = [&](const glm::dvec3& p) { return pixel.at(p); };

  for (std::size_t n = 0; n < layers.size(); ++n) {
    Writer w(folder.staging_path(includes[n]), folder.destination() / includes[n]);
    w << "// Fabrica: the disks of object " << n << " ("
      << comment_text(n < names.size() ? names[n] : "") << "), included by scene.pov.\n";
    const double half_pen = 0.5 * layers[n].silhouette_width;
    if (nearest[n]) {
      const Sheet sheet = nearest_sheet(layers[n].occluders, *nearest[n], camera);
      write_sheet(w, sheet);
      summary.sheet_quads += sheet.colour.size();
    }
    for (const Group& g : groups[n]) {
      w << "// " << kPassName[static_cast<int>(g.pass)] << ": " << g.disks.size() << " disc"
        << (g.disks.size() == 1 ? "" : "s") << "\n";
      const bool with_pen = g.pass == Pass::silhouette && half_pen > 0;
      const bool single = g.disks.size() == 1 && !with_pen;  // a union needs two objects
      w << (single ? "object {\n" : "union {\n");
      for (const Disk* d : g.disks) {
        const glm::dvec3 c(d->centre), nn = glm::normalize(glm::dvec3(d->normal));
        w << "disc{";
        w.vec(c, 4) << ',';
        w.vec(nn, 5) << ',';
        w.num(d->radius, 4) << "}\n";
        // Behind the eye (perspective) nothing is seen, and the pen would have no size.
        if (with_pen && pixel_mm(c) > 0) {
          glm::dvec3 a, b;
          basis(nn, a, b);
          w << "torus{";
          w.num(d->radius, 4) << ',';
          w.num(half_pen * pixel_mm(c), 5) << " matrix<";
          for (const glm::dvec3& v : {a, nn, b}) {
            w.num(v.x, 5) << ',';
            w.num(v.y, 5) << ',';
            w.num(v.z, 5) << ',';
          }
          w.num(c.x, 4) << ',';
          w.num(c.y, 4) << ',';
          w.num(c.z, 4) << ">}\n";
        }
        ++summary.disks;
        w.maybe_flush();
      }
      w << "texture { " << g.texture << " }\n}\n";
    }
    if (const Polygons& u = layers[n].underlay; !u.empty()) {
      w << "// underlay: the surface under the disks, behind them along the rays\n";
      write_polygons(w, u, nullptr, edge_texture(n), 0, pixel);
      summary.triangles += u.triangles.size();
    }
    if (!layers[n].polygons.empty()) {
      const Polygons& g = layers[n].polygons;
      std::vector<std::uint8_t> shown;
      const bool translucent = fabrica::translucent(layers[n]);
      if (translucent) {
        const Mesh mesh = exporters::mesh_of(g);
        shown = exporters::shown_faces(
            mesh, camera, rasterise(mesh, camera, visibility_viewport({width, height})));
      }
      write_polygons(w, g, translucent ? &shown : nullptr, edge_texture(n),
                     layers[n].silhouette_width, pixel);
      summary.triangles += layers[n].polygons.triangles.size();
      summary.edges += layers[n].polygons.visible_edges.size();
    }
    summary.bytes += w.close();
  }

  {
    Writer w(folder.staging_path("scene.pov"), folder.destination() / "scene.pov");
    w << "// Fabrica: a POV-Ray 3.7 scene of " << comment_text(o.title) << "\n"
      << "// Render it with:  povray scene.ini   (" << width << " x " << height
      << ", anti-aliased; docs/export-pov.md)\n"
      << "#version 3.7;\n"
      << "// Colours are sRGB-encoded values and are mixed as such, as glrender mixes them: the\n"
      << "// working gamma is the file's, so anti-aliased edges and thin lines match its picture.\n"
      << "global_settings { assumed_gamma 2.2 }\n\n";
    const glm::vec4 bg = f.background;
    w << "background { rgbt <";
    w.num(bg.r, 4) << ',';
    w.num(bg.g, 4) << ',';
    w.num(bg.b, 4) << ',';
    w.num(1.0 - bg.a, 4) << "> }\n\n";
    // Explicit vectors in Fabrica's right-handed RAS world: no look_at, so POV-Ray's
    // left-handed convention and its default 4:3 aspect play no part. A ray leaves through
    // direction + x right + y up, x and y in [-1/2, 1/2], as glrender's frustum.
    w << "// glrender's view. The world is Fabrica's (RAS, millimetres, right-handed); the\n"
         "// camera's right and up vectors are given explicitly, so the picture is not mirrored.\n";
    w << "camera {\n  " << (perspective ? "perspective" : "orthographic") << "\n  location ";
    w.vec(camera.eye, 5) << "\n  direction ";
    w.exact(forward) << "\n  right ";
    const double up_len = perspective ? 2.0 * tan_half : camera.height_mm;
    w.exact(camera.right() * (up_len * aspect)) << "\n  up ";
    w.exact(camera.image_up() * up_len) << "\n}\n";
    const glm::dvec3 light = f.light.value_or(default_light(camera));
    const double far = 1e5;
    w << "// The light of the view (the flat textures below ignore it; styles that shade use it).\n"
      << "light_source { ";
    w.vec(camera.target + light * far, 2) << " color rgb 1 parallel point_at ";
    w.vec(camera.target, 4) << " }\n\n";
    w << "// Flat textures, one per pass and colour: the colour as given, no diffuse or "
         "highlight.\n";
    for (std::size_t n = 0; n < groups.size(); ++n)
      for (const Group& g : groups[n]) {
        w << "#declare " << g.texture << " = texture { pigment { ";
        write_rgb(w, g.colour);
        w << " } finish { ambient 0 diffuse 0 specular 0 emission 1 } }\n";
      }
    for (std::size_t n = 0; n < layers.size(); ++n)
      if (const Polygons& g = layers[n].polygons; !g.empty()) {
        w << "#declare " << edge_texture(n) << " = texture { pigment { ";
        write_rgb(w, colour_key(g.silhouette_colour));
        w << " } finish { ambient 0 diffuse 0 specular 0 emission 1 } }\n";
      }
    w << '\n';
    for (std::size_t n = 0; n < layers.size(); ++n) {
      const ViewDisks& l = layers[n];
      w << "// object " << n << ": " << comment_text(n < names.size() ? names[n] : "") << " (";
      if (l.polygons.empty())
        w << l.occluders.size() << " occluders, " << l.visible_silhouettes()
          << " visible silhouettes, ";
      else
        w << l.polygons.triangles.size() << " triangles, " << l.polygons.visible_edges.size()
          << " silhouette pieces, ";
      w << l.halftone.size() << " halftone)\n"
        << "#include \"" << includes[n] << "\"\n";
    }
    summary.bytes += w.close();
  }
  {
    Writer w(folder.staging_path("scene.ini"), folder.destination() / "scene.ini");
    w << "; Fabrica: POV-Ray settings for scene.pov. Render with:  povray scene.ini\n"
      << "Input_File_Name=scene.pov\nOutput_File_Name=scene.png\nOutput_File_Type=N8\n"
      << "Output_Alpha=on\nFile_Gamma=2.2\nWidth=" << width << "\nHeight=" << height << "\n"
      << "Antialias=on\nSampling_Method=2\nAntialias_Threshold=0.1\nAntialias_Depth=4\n"
      << "Jitter=off\nDisplay=off\nPause_When_Done=off\n";
    summary.bytes += w.close();
  }
  folder.commit("scene.pov");
  return summary;
}

RenderResult render(const fs::path& dir, const fs::path& image, const RenderOptions& options) {
  const fs::path scene = dir / "scene.pov";
  if (!fs::exists(scene) || !fs::exists(dir / "scene.ini"))
    throw Error(FileLoc(dir), "no scene.pov and scene.ini here (write the scene first)");
  const auto povray = find_program(options.povray);
  if (!povray)
    throw Error(FileLoc(options.povray),
                "POV-Ray is not installed or not on PATH (Debian: apt install povray)");
  // POV-Ray may only write in its working folder (Debian's povray.conf); it renders there under
  // a temporary name, and the picture is then copied to its destination atomically.
  AtomicFile out(image);
  const std::string tmp = ".fabrica-render-" + std::to_string(::getpid()) + ".png";
  auto progress = each_line([&](const std::string& line) {
    if (!options.progress) return;
    long long done = 0, total = 0;
    if (line.find("[Parsing...]") != std::string::npos)
      options.progress("parsing", 0.0);
    else if (std::sscanf(line.c_str(), "Rendered %lld of %lld pixels", &done, &total) == 2 &&
             total > 0)
      options.progress("rendering", double(done) / total);
  });
  // POVINI: POV-Ray's defaults come from Fabrica's scene.ini, never from a povray.ini that
  // happens to lie in the folder.
  const RegisteredTemporary rendering(dir / tmp);  // removed if Fabrica is interrupted
  ProcessOutput r = run_process({povray->string(), "scene.ini", "+O" + tmp}, dir, progress,
                                {"POVINI=" + fs::absolute(dir / "scene.ini").string()});
  const fs::path rendered = dir / tmp;
  RenderResult result;
  result.output = std::move(r.output);
  // POV-Ray wraps its messages at 80 columns, continuing with an indented line: joined here.
  std::vector<std::string> messages;
  {
    std::istringstream lines(result.output);
    for (std::string l; std::getline(lines, l);) {
      while (!l.empty() && l.back() == '\r') l.pop_back();
      if (const auto cr = l.rfind('\r'); cr != std::string::npos) l.erase(0, cr + 1);  // progress
      if (!messages.empty() && !l.empty() && l[0] == ' ' && !messages.back().empty())
        messages.back() += l;
      else
        messages.push_back(l);
    }
  }
  std::string error;
  for (const std::string& l : messages) {
    if (l.find("Warning") != std::string::npos && l.find("Warning Stream") == std::string::npos)
      result.warnings.push_back(l);
    if (error.empty() && l.find("Error") != std::string::npos) error = l;
  }
  if (r.exit_code != 0 || !fs::exists(rendered)) {
    std::error_code ec;
    fs::remove(rendered, ec);
    // "File 'x.inc' line 3: Parse Error: ..." names the place; otherwise the last words said.
    if (const auto f = error.find("File '"); f != std::string::npos) {
      const auto q = error.find('\'', f + 6);
      const auto l = q == std::string::npos ? q : error.find(" line ", q);
      if (l == q + 1) {
        char* end = nullptr;
        const long line = std::strtol(error.c_str() + l + 6, &end, 10);
        if (end && end[0] == ':' && end[1] == ' ')
          throw Error(FileLoc(dir / error.substr(f + 6, q - f - 6),
                              static_cast<int>(std::clamp(line, 0L, 1L << 30))),
                      "POV-Ray: " + std::string(end + 2));
      }
    }
    std::string said = error.empty() ? "exited with status " + std::to_string(r.exit_code) : error;
    throw Error(FileLoc(scene), "POV-Ray failed: " + said);
  }
  {
    std::ifstream in(rendered, std::ios::binary);
    std::error_code size_ec;
    if (!in || fs::file_size(rendered, size_ec) == 0 || size_ec)
      throw Error(FileLoc(rendered), "POV-Ray wrote no picture");
    out.stream() << in.rdbuf();
  }
  std::error_code ec;
  fs::remove(rendered, ec);
  out.commit();
  return result;
}

}  // namespace fabrica::pov
