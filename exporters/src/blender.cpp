#include "fabrica/exporters/blender.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <type_traits>

#include "common.h"
#include "fabrica/exporters/process.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/interrupt.h"

#ifndef FABRICA_BLENDER_ADDON_SOURCE
#define FABRICA_BLENDER_ADDON_SOURCE ""
#endif

namespace fabrica::blender {
namespace fs = std::filesystem;
namespace {

static_assert(std::endian::native == std::endian::little, "the .npy files are written '<f4'");

// NumPy's .npy format, version 1.0: magic, header length, a Python-literal header padded with
// spaces to a multiple of 64 bytes, then the C-ordered little-endian data: float32 ('<f4') or,
// for vertex indices, int32 ('<i4').
template <typename T>
// Writes `path` (a staging file); errors name `named`, the file the user will see.
std::size_t write_npy(const fs::path& path, const fs::path& named, const std::vector<T>& data,
                      std::size_t rows, int columns) {
  static_assert(sizeof(T) == 4);
  const char* descr = std::is_floating_point_v<T> ? "<f4" : "<i4";
  std::string header = std::string("{'descr': '") + descr +
                       "', 'fortran_order': False, 'shape': (" + std::to_string(rows) +
                       (columns == 1 ? std::string(",") : ", " + std::to_string(columns)) + "), }";
  const std::size_t fixed = 10;  // magic (6), version (2), header length (2)
  header.append(64 - (fixed + header.size() + 1) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(FileLoc(named), "cannot write");
  const unsigned char head[10] = {0x93,
                                  'N',
                                  'U',
                                  'M',
                                  'P',
                                  'Y',
                                  1,
                                  0,
                                  static_cast<unsigned char>(header.size() & 0xff),
                                  static_cast<unsigned char>(header.size() >> 8)};
  out.write(reinterpret_cast<const char*>(head), sizeof head);
  out << header;
  out.write(reinterpret_cast<const char*>(data.data()),
            static_cast<std::streamsize>(data.size() * sizeof(T)));
  out.close();
  if (!out) throw Error(FileLoc(named), "write failed (disk full?)");
  return fixed + header.size() + data.size() * sizeof(T);
}

nlohmann::ordered_json vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
nlohmann::ordered_json rgba(const glm::vec4& c) { return {c.r, c.g, c.b, c.a}; }

// One pass of one layer, as the arrays go to disk.
struct Arrays {
  std::vector<float> centre, normal, radius, colour, pen, pen_depth;
  std::size_t count = 0;
  void add(const Disk& d) {
    const glm::vec3 n = glm::normalize(d.normal);
    centre.insert(centre.end(), {d.centre.x, d.centre.y, d.centre.z});
    normal.insert(normal.end(), {n.x, n.y, n.z});
    radius.push_back(d.radius);
    colour.insert(colour.end(), {d.colour.r, d.colour.g, d.colour.b, d.colour.a});
    ++count;
  }
};

}  // namespace

BundleSummary write_bundle(const Frame& f, const exporters::ExportOptions& o, const fs::path& dir) {
  const std::vector<ViewDisks>& layers = f.layers;
  const Camera& camera = f.camera;
  const int width = f.viewport.width, height = f.viewport.height;
  if (width < 1 || height < 1)
    throw Error(FileLoc(dir), "image size must be at least 1 x 1 pixels");
  exporters::require_made_disks(layers, FileLoc(dir));
  AtomicFolder folder(dir);
  BundleSummary summary;
  summary.files.push_back("manifest.json");
  const exporters::PixelSize pixel(camera, height);
  const bool perspective = camera.projection == Projection::perspective;

  nlohmann::ordered_json m;
  m["format"] = kFormat;
  m["version"] = kVersion;
  m["title"] = o.title;
  m["units"] = "mm";
  m["coordinates"] = "RAS";
  m["image"] = {{"width", width}, {"height", height}, {"background", rgba(f.background)}};
  m["camera"] = {{"projection", perspective ? "perspective" : "orthographic"},
                 {"eye", vec(camera.eye)},
                 {"target", vec(camera.target)},
                 {"forward", vec(camera.forward())},
                 {"right", vec(camera.right())},
                 {"up", vec(camera.image_up())},
                 {"fov_deg", camera.fov_deg},
                 {"height_mm", camera.height_mm}};
  m["light"] = {{"direction", vec(glm::normalize(f.light.value_or(default_light(camera))))}};
  m["colours"] = "sRGB-encoded RGBA, alpha straight";
  auto objects = nlohmann::ordered_json::array();
  glm::dvec3 lo(1e300), hi(-1e300);
  const std::vector<std::string> names = f.layer_names();
  for (std::size_t n = 0; n < layers.size(); ++n) {
    const ViewDisks& l = layers[n];
    const std::string name = n < names.size() ? names[n] : std::string();
    const bool translucent = fabrica::translucent(l);
    Arrays arrays[3];
    for (const Disk& d : l.occluders) arrays[0].add(d);
    for (std::size_t k = 0; k < l.silhouettes.size(); ++k)
      if (exporters::exported_silhouette(l, k, translucent)) {
        const Disk& d = l.silhouettes[k];
        arrays[1].add(d);
        const double pen = std::max(0.0, 0.5 * l.silhouette_width * pixel.at(d.centre));
        arrays[1].pen.push_back(static_cast<float>(pen));
        // The add-on's pen is a flat cylinder pen wider than the disk and `pen_depth` thick each
        // side; seen at angle t to the normal it reaches (r + pen) cos t + depth sin t across
        // the line, so depth = pen tan(t / 2) makes that r cos t + pen, glrender's pen exactly
        // (as wide as the pen beyond the ellipse), where a cylinder pen thick reached up to
        // 0.41 pen further (Blender's lines came out heavier).
        const glm::dvec3 view =
            glm::normalize(perspective ? glm::dvec3(d.centre) - camera.eye : camera.forward());
        const double cos_t =
            std::min(1.0, std::abs(glm::dot(view, glm::normalize(glm::dvec3(d.normal)))));
        const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
        arrays[1].pen_depth.push_back(static_cast<float>(pen * sin_t / (1.0 + cos_t)));
      }
    for (const Disk& d : l.halftone) arrays[2].add(d);
    const std::string stem = exporters::layer_stem(n, name);
    nlohmann::ordered_json obj;
    obj["name"] = name;
    obj["role"] = f.layer_role(n);
    obj["object"] = n < f.order.size() ? static_cast<int>(f.order[n]) : 0;
    obj["translucent"] = translucent;
    obj["silhouette_width_px"] = l.silhouette_width;
    auto passes = nlohmann::ordered_json::array();
    for (int p = 0; p < 3; ++p) {
      Arrays& a = arrays[p];
      if (a.count == 0) continue;
      for (std::size_t k = 0; k < a.count; ++k) {
        const glm::dvec3 c(a.centre[3 * k], a.centre[3 * k + 1], a.centre[3 * k + 2]);
        lo = glm::min(lo, c - double(a.radius[k]));
        hi = glm::max(hi, c + double(a.radius[k]));
      }
      nlohmann::ordered_json pass;
      pass["pass"] = exporters::kPassName[p];
      pass["count"] = a.count;
      nlohmann::ordered_json files;
      auto put = [&](const char* what, const std::vector<float>& data, int columns) {
        const std::string file = stem + "-" + exporters::kPassName[p] + "-" + what + ".npy";
        summary.bytes += write_npy(folder.staging_path(file), dir / file, data, a.count, columns);
        summary.files.push_back(file);
        files[what] = file;
      };
      put("centre", a.centre, 3);
      put("normal", a.normal, 3);
      put("radius", a.radius, 1);
      put("colour", a.colour, 4);
      if (p == 1) put("pen", a.pen, 1), put("pen_depth", a.pen_depth, 1);
      pass["arrays"] = std::move(files);
      passes.push_back(std::move(pass));
      summary.disks += a.count;
    }
    obj["passes"] = std::move(passes);
    // The faces (positions, sRGB colours per vertex, triangles) of a polygon object, or of a
    // point object's underlay; a polygon object's visible silhouette pieces (ends, the line's
    // width in mm at their middles).
    const Polygons& g = l.polygons.empty() ? l.underlay : l.polygons;
    if (!g.empty()) {
      std::vector<float> position, colour, a, b, pen;
      std::vector<std::int32_t> triangles;
      for (std::size_t k = 0; k < g.positions.size(); ++k) {
        const glm::vec3 p = g.positions[k];
        const glm::vec4 c = g.colour(k);
        position.insert(position.end(), {p.x, p.y, p.z});
        colour.insert(colour.end(), {c.r, c.g, c.b, c.a});
        lo = glm::min(lo, glm::dvec3(p));
        hi = glm::max(hi, glm::dvec3(p));
      }
      for (const auto& t : g.triangles)
        for (auto v : t) triangles.push_back(static_cast<std::int32_t>(v));
      for (const Segment& e : g.visible_edges) {
        a.insert(a.end(), {e.a.x, e.a.y, e.a.z});
        b.insert(b.end(), {e.b.x, e.b.y, e.b.z});
        pen.push_back(static_cast<float>(std::max(
            0.0, l.silhouette_width * pixel.at(0.5 * (glm::dvec3(e.a) + glm::dvec3(e.b))))));
      }
      auto put = [&](const std::string& what, const auto& data, std::size_t rows, int columns) {
        const std::string file = stem + "-" + what + ".npy";
        summary.bytes += write_npy(folder.staging_path(file), dir / file, data, rows, columns);
        summary.files.push_back(file);
        return file;
      };
      const std::size_t v = g.positions.size(), t = g.triangles.size(), e = g.visible_edges.size();
      nlohmann::ordered_json faces;
      faces["vertices"] = v;
      faces["triangles"] = t;
      faces["arrays"] = {{"position", put("faces-position", position, v, 3)},
                         {"colour", put("faces-colour", colour, v, 4)},
                         {"triangles", put("faces-triangles", triangles, t, 3)}};
      obj["faces"] = std::move(faces);
      summary.triangles += t;
      if (!l.polygons.empty()) {
        nlohmann::ordered_json edges;
        edges["count"] = e;
        edges["colour"] = rgba(g.silhouette_colour);
        if (e > 0)
          edges["arrays"] = {{"a", put("edges-a", a, e, 3)},
                             {"b", put("edges-b", b, e, 3)},
                             {"pen", put("edges-pen", pen, e, 1)}};
        obj["edges"] = std::move(edges);
        summary.edges += e;
      }
    }
    objects.push_back(std::move(obj));
  }
  m["objects"] = std::move(objects);
  if (summary.disks > 0 || summary.triangles > 0)
    m["bounds"] = {{"min", vec(lo)}, {"max", vec(hi)}};
  {
    std::ofstream out(folder.staging_path("manifest.json"), std::ios::binary);
    // Names are any bytes (a label table in Latin-1, say): what is not UTF-8 becomes U+FFFD.
    const std::string text =
        m.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
    out << text;
    out.close();
    if (!out) throw Error(FileLoc(dir / "manifest.json"), "write failed (disk full?)");
    summary.bytes += text.size();
  }
  folder.commit("manifest.json");
  return summary;
}

fs::path default_addon_dir() {
  auto holds = [](const fs::path& d) {
    std::error_code ec;
    return fs::exists(d / "fabrica_blender" / "__init__.py", ec);
  };
  if (const char* env = std::getenv("FABRICA_BLENDER_ADDON"); env && *env) {
    if (!holds(env))
      throw Error(FileLoc(env), "FABRICA_BLENDER_ADDON names no folder holding fabrica_blender/");
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && holds(exe.parent_path() / "blender")) return exe.parent_path() / "blender";
  if (holds(FABRICA_BLENDER_ADDON_SOURCE)) return FABRICA_BLENDER_ADDON_SOURCE;
  throw Error(FileLoc("fabrica_blender"),
              "the Blender add-on is not beside the program (set FABRICA_BLENDER_ADDON)");
}

RenderResult render(const fs::path& dir, const fs::path& image, const RenderOptions& options) {
  if (!fs::exists(dir / "manifest.json"))
    throw Error(FileLoc(dir), "no manifest.json here (write the bundle first)");
  const auto blender = find_program(options.blender);
  if (!blender)
    throw Error(FileLoc(options.blender),
                "Blender is not installed or not on PATH (Debian: apt install blender)");
  const fs::path script = options.addon / "fabrica_blender" / "render.py";
  if (!fs::exists(script)) throw Error(FileLoc(script), "the add-on's render script is missing");
  AtomicFile out(image);
  std::optional<AtomicFile> blend;
  if (options.blend) blend.emplace(*options.blend);
  static int serial = 0;
  const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(serial++);
  const fs::path rendered = fs::temp_directory_path() / ("fabrica-blender-" + tag + ".png");
  const fs::path saved = fs::temp_directory_path() / ("fabrica-blender-" + tag + ".blend");
  std::vector<std::string> argv = {blender->string(),
                                   "-b",
                                   "--factory-startup",
                                   "-noaudio",
                                   "--python-exit-code",
                                   "3",
                                   "--python",
                                   script.string(),
                                   "--",
                                   fs::absolute(dir).string(),
                                   rendered.string(),
                                   "--samples",
                                   std::to_string(std::max(1, options.samples))};
  if (options.blend) argv.insert(argv.end(), {"--blend", saved.string()});
  auto progress = each_line([&](const std::string& line) {
    if (!options.progress) return;
    int done = 0, total = 0;
    if (const auto s = line.find("Sample ");
        s != std::string::npos &&
        std::sscanf(line.c_str() + s, "Sample %d/%d", &done, &total) == 2 && total > 0)
      options.progress("rendering", double(done) / total);
    else if (line.rfind("fabrica: imported", 0) == 0)
      options.progress("importing", 1.0);
  });
  const RegisteredTemporary rendering(rendered), saving(saved);  // removed if interrupted
  ProcessOutput r = run_process(argv, dir, progress, {"PYTHONDONTWRITEBYTECODE=1"});
  RenderResult result;
  result.output = std::move(r.output);
  std::string error, last;
  {
    std::istringstream lines(result.output);
    for (std::string l; std::getline(lines, l);) {
      while (!l.empty() && (l.back() == '\r' || l.back() == ' ')) l.pop_back();
      if (l.empty()) continue;
      last = l;
      if (l.rfind("fabrica: warning: ", 0) == 0 || l.rfind("Warning: ", 0) == 0 ||
          l.find("WARNING") != std::string::npos)
        result.warnings.push_back(l);
      if (error.empty() && l.rfind("fabrica: error: ", 0) == 0) error = l.substr(16);
    }
  }
  std::error_code ec;
  if (r.exit_code != 0 || !fs::exists(rendered)) {
    fs::remove(rendered, ec);
    fs::remove(saved, ec);
    throw Error(FileLoc(dir / "manifest.json"),
                "Blender failed: " + (!error.empty() ? error
                                      : !last.empty()
                                          ? last
                                          : "exited with status " + std::to_string(r.exit_code)));
  }
  auto copy_into = [&](const fs::path& from, AtomicFile& to, const char* what) {
    std::ifstream in(from, std::ios::binary);
    std::error_code size_ec;
    if (!in || fs::file_size(from, size_ec) == 0 || size_ec)
      throw Error(FileLoc(from), std::string("Blender wrote no ") + what);
    to.stream() << in.rdbuf();
  };
  copy_into(rendered, out, "picture");
  fs::remove(rendered, ec);
  if (blend) {
    copy_into(saved, *blend, ".blend file");
    fs::remove(saved, ec);
    blend->commit();
  }
  out.commit();
  return result;
}

}  // namespace fabrica::blender
