// The one translation unit that includes toml++.
#include "fabrica/illustrate/scene.h"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <glm/geometric.hpp>
#include <initializer_list>
#include <map>
#include <sstream>
#include <utility>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/strings.h"

namespace fabrica {
namespace fs = std::filesystem;
namespace {

// The largest S_all and S_sil, and the widest pen (pixels): beyond them a disk covers the page
// (a scale of 3e38 was taken, and drew a blank picture).
constexpr double kMostScale = 100, kMostPen = 1000;

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Each enum's words in a scene file, in the order docs/scene-format.md lists them.
template <typename E>
constexpr std::array<std::pair<E, const char*>, 0> kWords{};
template <>
constexpr std::array<std::pair<Role, const char*>, 4> kWords<Role>{
    {{Role::none, ""},
     {Role::focus, "focus"},
     {Role::context, "context"},
     {Role::container, "container"}}};
template <>
constexpr std::array<std::pair<Style, const char*>, 2> kWords<Style>{
    {{Style::points, "points"}, {Style::polygons, "polygons"}}};
template <>
constexpr std::array<std::pair<SceneShading, const char*>, 5> kWords<SceneShading>{
    {{SceneShading::standard, "standard"},
     {SceneShading::halftone, "halftone"},
     {SceneShading::cool_warm, "cool-warm"},
     {SceneShading::discrete, "discrete"},
     {SceneShading::none, "none"}}};
template <>
constexpr std::array<std::pair<Sampling, const char*>, 2> kWords<Sampling>{
    {{Sampling::surface, "surface"}, {Sampling::voxels, "voxels"}}};

template <typename E>
std::string word_of(E value) {
  for (const auto& [v, name] : kWords<E>)
    if (v == value) return name;
  return "";
}

// Reads one table, checking every key against the ones it may hold.
class Reader {
 public:
  Reader(const fs::path& file, const toml::table& table, std::string where)
      : file_(file), table_(table), where_(std::move(where)) {}

  // Every key must be one of `allowed`; the first that is not is an error naming it.
  void only(std::initializer_list<const char*> allowed) const {
    for (auto&& [key, node] : table_) {
      const std::string k(key.str());
      if (std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; }))
        continue;
      std::string msg = "\"" + k + "\": unknown key in " + where_;
      const char* best = nullptr;
      std::size_t best_d = 3;
      for (const char* a : allowed)
        if (std::size_t d = edit_distance(k, a); d < best_d) best = a, best_d = d;
      if (best) msg += " (did you mean \"" + std::string(best) + "\"?)";
      throw error(key.source(), msg);
    }
  }

  const toml::node* node(const char* key) const { return table_.get(key); }

  Error error(const toml::source_region& at, const std::string& msg) const {
    return Error(FileLoc(file_, static_cast<int>(at.begin.line), static_cast<int>(at.begin.column)),
                 msg);
  }
  Error error(const char* key, const std::string& msg) const {
    const toml::node* n = node(key);
    return n ? error(n->source(), "\"" + std::string(key) + "\": " + msg)
             : Error(FileLoc(file_, static_cast<int>(table_.source().begin.line)),
                     "\"" + std::string(key) + "\": " + msg);
  }

  // A number in [lo, hi] (open ends where `open_lo` / `open_hi`).
  double number(const char* key, double fallback, double lo, double hi, bool open_lo = false,
                bool open_hi = false) const {
    const toml::node* n = node(key);
    if (!n) return fallback;
    std::optional<double> v = n->value<double>();
    if (!n->is_number() || !v) throw error(key, "must be a number, got " + type_name(*n));
    const bool ok =
        (open_lo ? *v > lo : *v >= lo) && (open_hi ? *v < hi : *v <= hi) && std::isfinite(*v);
    if (!ok) {
      std::string range = std::string(open_lo ? "(" : "[") + number_text(lo) + ", " +
                          (std::isinf(hi) ? "inf" : number_text(hi)) +
                          (open_hi || std::isinf(hi) ? ")" : "]");
      throw error(key, "must be in " + range + ", got " + number_text(*v));
    }
    return *v;
  }

  int integer(const char* key, int fallback, int lo, int hi) const {
    const toml::node* n = node(key);
    if (!n) return fallback;
    if (!n->is_integer()) throw error(key, "must be an integer, got " + type_name(*n));
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < lo || v > hi)
      throw error(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                           std::to_string(v));
    return static_cast<int>(v);
  }

  bool boolean(const char* key, bool fallback) const {
    const toml::node* n = node(key);
    if (!n) return fallback;
    if (!n->is_boolean()) throw error(key, "must be true or false, got " + type_name(*n));
    return *n->value<bool>();
  }

  std::optional<std::string> text(const char* key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) throw error(key, "must be a string, got " + type_name(*n));
    return *n->value<std::string>();
  }

  // One of the enum's words (kWords above), or `fallback` where the key is absent.
  template <typename E>
  E word(const char* key, E fallback) const {
    auto v = text(key);
    if (!v) return fallback;
    std::string list;
    for (const auto& [value, name] : kWords<E>) {
      if (*name == '\0') continue;  // Role::none: no word for it in a file
      if (*v == name) return value;
      list += (list.empty() ? "" : ", ") + std::string(name);
    }
    throw error(key, "must be one of " + list + ", got \"" + *v + "\"");
  }

  std::string choice(const char* key, const std::string& fallback,
                     std::initializer_list<const char*> options) const {
    auto v = text(key);
    if (!v) return fallback;
    for (const char* o : options)
      if (*v == o) return *v;
    std::string list;
    for (const char* o : options) list += (list.empty() ? "" : ", ") + std::string(o);
    throw error(key, "must be one of " + list + ", got \"" + *v + "\"");
  }

  glm::vec4 color(const char* key, const glm::vec4& fallback) const {
    auto v = text(key);
    if (!v) return fallback;
    auto c = parse_color(*v);
    if (!c) throw error(key, "must be a colour \"#rrggbb\" or \"#rrggbbaa\", got \"" + *v + "\"");
    return *c;
  }

  std::optional<glm::dvec3> vec3(const char* key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3 ||
        !std::all_of(a->begin(), a->end(), [](const toml::node& e) { return e.is_number(); }))
      throw error(key, "must be an array of three numbers");
    glm::dvec3 v;
    for (int i = 0; i < 3; ++i) v[i] = *(*a)[static_cast<std::size_t>(i)].value<double>();
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      throw error(key, "must be finite");
    return v;
  }

  const toml::table* subtable(const char* key) const {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->is_table()) throw error(key, "must be a table, got " + type_name(*n));
    return n->as_table();
  }

  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string:
        return "a string";
      case toml::node_type::integer:
        return "an integer";
      case toml::node_type::floating_point:
        return "a number";
      case toml::node_type::boolean:
        return "a boolean";
      case toml::node_type::array:
        return "an array";
      case toml::node_type::table:
        return "a table";
      default:
        return "a date or time";
    }
  }

  const fs::path& file() const { return file_; }

 private:
  const fs::path& file_;
  const toml::table& table_;
  std::string where_;
};

ObjectSpec read_object(const Reader& r, const fs::path& base, std::size_t index) {
  r.only({"name", "source", "labels", "threshold", "role", "style", "shading", "color", "opacity",
          "interest", "scale", "smooth", "sampling", "transform", "cull", "silhouette", "halftone",
          "shade", "noise"});
  ObjectSpec o;
  o.name = r.text("name").value_or("object" + std::to_string(index + 1));
  auto source = r.text("source");
  if (!source) throw r.error("source", "every [[object]] needs a source file");
  fs::path p(*source);
  o.source = (p.is_absolute() ? p : base / p).lexically_normal();
  std::error_code ec;
  if (!fs::exists(o.source, ec)) throw r.error("source", "no such file: " + o.source.string());
  if (const toml::node* n = r.node("labels")) {
    const toml::array* a = n->as_array();
    if (!a) throw r.error("labels", "must be an array of label names or numbers");
    for (const toml::node& e : *a) {
      if (e.is_string())
        o.labels.push_back(*e.value<std::string>());
      else if (e.is_integer())
        o.labels.push_back(std::to_string(*e.value<std::int64_t>()));
      else
        throw r.error(e.source(), "\"labels\": each label must be a name or a number");
      o.label_locations.emplace_back(r.file(), static_cast<int>(e.source().begin.line),
                                     static_cast<int>(e.source().begin.column));
    }
    if (o.labels.empty()) throw r.error("labels", "must name at least one label");
  }
  if (const toml::node* n = r.node("threshold")) {
    if (n->is_number()) {
      o.threshold = std::pair{*n->value<double>(), INFINITY};
    } else if (const toml::array* a = n->as_array();
               a && a->size() == 2 && (*a)[0].is_number() && (*a)[1].is_number()) {
      o.threshold = std::pair{*(*a)[0].value<double>(), *(*a)[1].value<double>()};
      if (o.threshold->second < o.threshold->first)
        throw r.error("threshold", "[lo, hi] needs lo <= hi");
    } else {
      throw r.error("threshold", "must be a number or [lo, hi]");
    }
    // NaN passes every comparison above; the volume would be blamed for selecting nothing.
    if (std::isnan(o.threshold->first) || std::isnan(o.threshold->second) ||
        std::isinf(o.threshold->first))
      throw r.error("threshold", "needs a finite lo (and a hi that is not NaN)");
    if (!o.labels.empty()) throw r.error("threshold", "give labels or threshold, not both");
  }
  o.role = r.word("role", Role::none);
  apply_role(o);  // the role's defaults; every key below may override them
  if (r.node("style")) o.style_by_role = false;
  o.style = r.word("style", o.style);
  o.shading = r.word("shading", o.shading);
  // No role and no colour: the label table's, where it has one; a role's colour is the method's.
  o.color_from_labels = o.role == Role::none;
  if (auto c = r.text("color")) {
    o.color_from_labels = *c == "labels";
    if (!o.color_from_labels) {
      auto parsed = parse_color(*c);
      if (!parsed)
        throw r.error("color",
                      "must be a colour \"#rrggbb\" or \"#rrggbbaa\", or \"labels\", got \"" +
                          c->substr(0, 40) + "\"");
      o.color = *parsed;
    }
  }
  o.opacity = r.number("opacity", o.opacity, 0, 1);
  if (r.node("interest")) o.interest = r.number("interest", 1, 0, 1, true);
  o.scale = r.number("scale", o.scale, 0, kMostScale, true);
  o.smooth = r.integer("smooth", o.smooth, 0, 1000);
  o.sampling = r.word("sampling", o.sampling);
  o.transform = r.choice("transform", o.transform, {"auto", "qform", "sform"});
  o.cull = r.boolean("cull", o.cull);
  if (const toml::table* t = r.subtable("silhouette")) {
    Reader s(r.file(), *t, "silhouette");
    s.only({"draw", "threshold", "scale", "width", "color"});
    o.silhouette.draw = s.boolean("draw", o.silhouette.draw);
    o.silhouette.threshold = s.number("threshold", o.silhouette.threshold, 0, 1);
    o.silhouette.scale = s.number("scale", o.silhouette.scale, 0, kMostScale, true);
    o.silhouette.width = s.number("width", o.silhouette.width, 0, kMostPen, true);
    o.silhouette.color = s.color("color", o.silhouette.color);
  }
  if (const toml::table* t = r.subtable("halftone")) {
    Reader h(r.file(), *t, "halftone");
    h.only({"intensity", "area", "exponent"});
    o.halftone.intensity = h.number("intensity", o.halftone.intensity, 0, INFINITY);
    o.halftone.area = h.number("area", o.halftone.area, 0, 2);
    o.halftone.exponent = h.number("exponent", o.halftone.exponent, 0, INFINITY, true);
  }
  if (const toml::table* t = r.subtable("shade")) {
    Reader h(r.file(), *t, "shade");
    h.only({"levels", "ambient", "cool", "warm", "blend"});
    if (t->contains("levels")) o.shade.levels = h.integer("levels", 3, 2, 256);
    o.shade.ambient = h.number("ambient", o.shade.ambient, 0, 1);
    o.shade.cool = h.color("cool", o.shade.cool);
    o.shade.warm = h.color("warm", o.shade.warm);
    o.shade.blend = h.number("blend", o.shade.blend, 0, 1);
  }
  if (const toml::table* t = r.subtable("noise")) {
    Reader h(r.file(), *t, "noise");
    h.only({"amount", "scale", "seed"});
    o.noise.amount = h.number("amount", o.noise.amount, 0, 1);
    o.noise.scale = h.number("scale", o.noise.scale, 0, INFINITY, true);
    o.noise.seed = h.integer("seed", o.noise.seed, 0, 1 << 30);
  }
  return o;
}

}  // namespace

std::string to_string(Role role) { return word_of(role); }
std::string to_string(Style style) { return word_of(style); }
std::string to_string(SceneShading shading) { return word_of(shading); }
std::string to_string(Sampling sampling) { return word_of(sampling); }

void apply_role(ObjectSpec& o) {
  if (o.role == Role::focus) {  // saturated warm colour, halftone, opaque, the thickest line
    o.color = *parse_color("#c8321e");
    o.shading = SceneShading::halftone;
    o.opacity = 1;
    o.silhouette.scale = 1.5;
    o.silhouette.width = 3;
  } else if (o.role == Role::context) {  // a cooler colour, cool-to-warm, outlined
    o.color = *parse_color("#7f9fc8");
    o.shading = SceneShading::cool_warm;
    o.opacity = 1;
    o.silhouette.width = 2;
  } else if (o.role == Role::container) {  // very translucent, skin-like, standard, polygons, thin
    o.color = *parse_color("#f0d2b4");
    o.style = Style::polygons;
    o.style_by_role = true;
    o.shading = SceneShading::standard;
    o.opacity = 0.25;
    o.silhouette.width = 1;
  }
}

bool ObjectSpec::operator==(const ObjectSpec& o) const {
  return name == o.name && source == o.source && labels == o.labels && threshold == o.threshold &&
         role == o.role && style == o.style && style_by_role == o.style_by_role &&
         shading == o.shading && color == o.color && color_from_labels == o.color_from_labels &&
         opacity == o.opacity && interest == o.interest && scale == o.scale && smooth == o.smooth &&
         sampling == o.sampling && transform == o.transform && cull == o.cull &&
         silhouette == o.silhouette && halftone == o.halftone && shade == o.shade &&
         noise == o.noise;
}

bool Scene::operator==(const Scene& o) const {
  return output == o.output && camera == o.camera && light == o.light && objects == o.objects &&
         order == o.order;
}

std::ostream& operator<<(std::ostream& os, const Scene& s) { return os << save_scene(s); }

std::optional<glm::vec4> parse_color(const std::string& text) {
  if ((text.size() != 7 && text.size() != 9) || text[0] != '#') return std::nullopt;
  glm::vec4 c(0, 0, 0, 1);
  for (std::size_t i = 0; i + 1 < text.size(); i += 2) {
    unsigned v = 0;
    for (char ch : text.substr(i + 1, 2)) {
      v <<= 4;
      if (ch >= '0' && ch <= '9')
        v |= unsigned(ch - '0');
      else if (ch >= 'a' && ch <= 'f')
        v |= unsigned(ch - 'a' + 10);
      else if (ch >= 'A' && ch <= 'F')
        v |= unsigned(ch - 'A' + 10);
      else
        return std::nullopt;
    }
    c[static_cast<int>(i / 2)] = static_cast<float>(v) / 255.0f;
  }
  return c;
}

std::string format_color(const glm::vec4& c) {
  char buf[16];
  auto b = [](float x) {
    return static_cast<unsigned>(std::lround(std::clamp(x, 0.0f, 1.0f) * 255.0f));
  };
  if (b(c.a) == 255)
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", b(c.r), b(c.g), b(c.b));
  else
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x%02x", b(c.r), b(c.g), b(c.b), b(c.a));
  return buf;
}

namespace {

// A scene's keys of at most this many dotted parts, and arrays and inline tables nested at most
// this deep: toml++ parses both by recursion, and 40,000 of either overflowed the stack.
constexpr int kTomlDepth = 64;

// Refuses text past kTomlDepth before toml++ sees it, scanning outside strings and comments: the
// dots on a line that are not a number's (between two digits), and the depth of the brackets of
// values (a [table] header's own are not).
void check_toml_depth(const std::string& text, const fs::path& path) {
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  int line = 1, depth = 0, dots = 0;
  bool header = false, line_start = true;
  std::size_t line_begin = 0;
  auto fail = [&](std::size_t i, const std::string& what) {
    throw Error(FileLoc(path, line, static_cast<int>(i - line_begin) + 1), what);
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line, line_begin = i + 1, dots = 0, header = false, line_start = true;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') continue;
    if (line_start) header = depth == 0 && c == '[', line_start = false;
    if (c == '#') {  // a comment, to the end of the line
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      continue;
    }
    if (c == '"' || c == '\'') {  // a string, basic or literal, on one line or in three quotes
      const std::string end(text.compare(i, 3, std::string(3, c)) == 0 ? 3 : 1, c);
      for (i += end.size(); i < text.size() && text.compare(i, end.size(), end) != 0; ++i) {
        if (text[i] == '\n') ++line, line_begin = i + 1;
        if (c == '"' && text[i] == '\\') ++i;  // an escaped character
      }
      i += end.size() - 1;
      continue;
    }
    if (c == '.' && !(i > 0 && digit(text[i - 1]) && i + 1 < text.size() && digit(text[i + 1])) &&
        ++dots >= kTomlDepth)
      fail(i, "a key of more than " + std::to_string(kTomlDepth) + " dotted parts");
    if (header) continue;
    if ((c == '[' || c == '{') && ++depth > kTomlDepth)
      fail(i, "arrays or inline tables nested more than " + std::to_string(kTomlDepth) + " deep");
    if ((c == ']' || c == '}') && depth > 0) --depth;
  }
}

}  // namespace

Scene parse_scene(const std::string& text, const fs::path& path) {
  check_toml_depth(text, path);
  toml::table root;
  try {
    root = toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    throw Error(FileLoc(path, static_cast<int>(e.source().begin.line),
                        static_cast<int>(e.source().begin.column)),
                std::string(e.description()));
  }
  Scene scene;
  scene.file = path;
  const fs::path base = fs::absolute(path).parent_path();
  Reader top(path, root, "the scene");
  top.only({"output", "camera", "light", "object", "order"});
  if (const toml::table* t = top.subtable("output")) {
    Reader r(path, *t, "[output]");
    r.only({"width", "height", "background", "dpi", "paper"});
    scene.output.width = r.integer("width", scene.output.width, 1, 65536);
    scene.output.height = r.integer("height", scene.output.height, 1, 65536);
    scene.output.background = r.color("background", scene.output.background);
    scene.output.dpi = r.number("dpi", scene.output.dpi, 0, 1e6, true);
    if (auto paper = r.text("paper")) {
      const auto mm = paper_size_mm(*paper);
      if (!mm)
        throw r.error("paper",
                      "must be A5, A4, A3, A2, letter or legal, optionally with "
                      "\"-landscape\", got \"" +
                          *paper + "\"");
      if (t->contains("width") || t->contains("height"))
        throw r.error("paper", "sets width and height (from dpi): give paper or width and height");
      const int w = static_cast<int>(std::lround(mm->x / 25.4 * scene.output.dpi));
      const int h = static_cast<int>(std::lround(mm->y / 25.4 * scene.output.dpi));
      if (w < 1 || h < 1 || w > 65536 || h > 65536)
        throw r.error("paper", "at " + number_text(scene.output.dpi) + " dpi is " +
                                   std::to_string(w) + " x " + std::to_string(h) +
                                   " pixels, outside [1, 65536]");
      scene.output.paper = *paper;
      scene.output.width = w;
      scene.output.height = h;
    }
  }
  if (const toml::table* t = top.subtable("camera")) {
    Reader r(path, *t, "[camera]");
    r.only({"view", "eye", "target", "up", "fov", "projection", "height"});
    if (auto v = r.text("view")) {
      scene.camera.view = parse_view(*v);
      if (!scene.camera.view)
        throw r.error(
            "view", "must be one of anterior, posterior, left, right, superior, inferior, got \"" +
                        *v + "\"");
    }
    scene.camera.eye = r.vec3("eye");
    if (scene.camera.view && scene.camera.eye)
      throw r.error("eye", "give a view or an eye, not both");
    if (auto v = r.vec3("target")) scene.camera.target = *v;
    if (auto v = r.vec3("up")) scene.camera.up = *v;
    if (scene.camera.eye && glm::length(scene.camera.target - *scene.camera.eye) < 1e-9)
      throw r.error("eye", "is the target: the camera needs a line from the eye to look along");
    if (scene.camera.eye &&
        glm::length(glm::cross(scene.camera.target - *scene.camera.eye, scene.camera.up)) < 1e-9)
      throw r.error("up", "must not be parallel to the line from eye to target");
    scene.camera.fov_deg = r.number("fov", scene.camera.fov_deg, 0, 180, true, true);
    scene.camera.projection =
        r.choice("projection", "perspective", {"perspective", "orthographic"}) == "orthographic"
            ? Projection::orthographic
            : Projection::perspective;
    if (r.node("height")) scene.camera.height_mm = r.number("height", 0, 0, INFINITY, true);
  }
  if (const toml::table* t = top.subtable("light")) {
    Reader r(path, *t, "[light]");
    r.only({"direction"});
    scene.light.direction = r.vec3("direction");
    if (scene.light.direction) {
      if (glm::length(*scene.light.direction) < 1e-12)
        throw r.error("direction", "must not be zero");
      // Normalised, unless unit already within rounding (as a saved scene holds it): normalising
      // that again could move its last bit, and the scene would not load back to itself.
      if (std::abs(glm::length(*scene.light.direction) - 1) > 1e-12)
        scene.light.direction = glm::normalize(*scene.light.direction);
    }
  }
  if (const toml::node* n = root.get("object")) {
    const toml::array* objects = n->as_array();
    if (!objects) throw top.error("object", "must be [[object]] tables");
    for (std::size_t i = 0; i < objects->size(); ++i) {
      const toml::table* t = (*objects)[i].as_table();
      if (!t) throw top.error((*objects)[i].source(), "\"object\": each entry must be a table");
      Reader r(path, *t, "[[object]]");
      ObjectSpec o = read_object(r, base, i);
      o.line = static_cast<int>(t->source().begin.line);
      scene.objects.push_back(std::move(o));
    }
  }
  if (scene.objects.empty()) throw Error(FileLoc(path), "the scene has no [[object]]");
  if (const toml::node* n = root.get("order")) {
    const toml::array* names = n->as_array();
    if (!names) throw top.error("order", "must be an array of object names");
    std::vector<bool> used(scene.objects.size(), false);
    for (const toml::node& e : *names) {
      const std::optional<std::string> name = e.value<std::string>();
      if (!e.is_string() || !name) throw top.error(e.source(), "\"order\": names must be strings");
      std::size_t found = scene.objects.size(), matches = 0;
      for (std::size_t k = 0; k < scene.objects.size(); ++k)
        if (scene.objects[k].name == *name) found = k, ++matches;
      if (matches == 0) throw top.error(e.source(), "\"order\": \"" + *name + "\" names no object");
      if (matches > 1)
        throw top.error(e.source(), "\"order\": \"" + *name + "\" names " +
                                        std::to_string(matches) +
                                        " objects; give them other names");
      if (used[found]) throw top.error(e.source(), "\"order\": \"" + *name + "\" is listed twice");
      used[found] = true;
      scene.order.push_back(*name);
    }
    for (std::size_t k = 0; k < used.size(); ++k)
      if (!used[k])
        throw top.error("order", "does not list object \"" + scene.objects[k].name +
                                     "\" (list every object once)");
  }
  return scene;
}

std::vector<std::size_t> drawing_order(const Scene& scene, const Nesting& nested) {
  if (!scene.order.empty()) {
    std::vector<std::size_t> order;
    for (const std::string& name : scene.order)
      for (std::size_t k = 0; k < scene.objects.size(); ++k)
        if (scene.objects[k].name == name) order.push_back(k);
    if (order.size() == scene.objects.size()) return order;
  }
  std::vector<double> opacity = interest_opacities(scene, nested);
  for (std::size_t k = 0; k < opacity.size(); ++k) opacity[k] *= scene.objects[k].color.a;
  return composition_order(opacity, nested);
}

std::vector<double> interest_opacities(const Scene& scene, const Nesting& nested) {
  const std::size_t n = scene.objects.size();
  std::vector<std::size_t> depth(n, 0);
  for (std::size_t i = 0; i < n && i < nested.size(); ++i)
    for (std::size_t j = 0; j < n && j < nested[i].size(); ++j) depth[i] += nested[i][j];
  std::map<std::size_t, double> highest;  // by level
  for (std::size_t i = 0; i < n; ++i)
    if (const auto& d = scene.objects[i].interest)
      highest[depth[i]] = std::max(highest[depth[i]], *d);
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = scene.objects[i].opacity;
    if (const auto& d = scene.objects[i].interest) out[i] *= *d / highest[depth[i]];
  }
  return out;
}

Scene load_scene(const fs::path& path) {
  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileLoc(path), "cannot open scene file");
  std::stringstream s;
  s << in.rdbuf();
  return parse_scene(s.str(), path);
}

std::optional<glm::dvec2> paper_size_mm(const std::string& name) {
  static const std::pair<const char*, glm::dvec2> sizes[] = {
      {"A5", {148, 210}}, {"A4", {210, 297}},         {"A3", {297, 420}},
      {"A2", {420, 594}}, {"letter", {215.9, 279.4}}, {"legal", {215.9, 355.6}}};
  const std::string suffix = "-landscape";
  const bool landscape = name.size() > suffix.size() &&
                         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  const std::string base = landscape ? name.substr(0, name.size() - suffix.size()) : name;
  for (const auto& [n, mm] : sizes)
    if (base == n) return landscape ? glm::dvec2(mm.y, mm.x) : mm;
  return std::nullopt;
}

std::string save_scene(const Scene& scene) {
  auto vec = [](const glm::dvec3& v) { return toml::array{v.x, v.y, v.z}; };
  toml::table root;
  toml::table output;
  if (scene.output.paper.empty()) {
    output.insert("width", scene.output.width);
    output.insert("height", scene.output.height);
  } else {
    output.insert("paper", scene.output.paper);
  }
  output.insert("background", format_color(scene.output.background));
  output.insert("dpi", scene.output.dpi);
  root.insert("output", std::move(output));
  toml::table camera;
  if (scene.camera.view) camera.insert("view", to_string(*scene.camera.view));
  if (scene.camera.eye) camera.insert("eye", vec(*scene.camera.eye));
  camera.insert("target", vec(scene.camera.target));
  camera.insert("up", vec(scene.camera.up));
  camera.insert("fov", scene.camera.fov_deg);
  camera.insert("projection", scene.camera.projection == Projection::orthographic ? "orthographic"
                                                                                  : "perspective");
  if (scene.camera.height_mm) camera.insert("height", *scene.camera.height_mm);
  root.insert("camera", std::move(camera));
  if (scene.light.direction)
    root.insert("light", toml::table{{"direction", vec(*scene.light.direction)}});
  toml::array objects;
  for (const ObjectSpec& o : scene.objects) {
    toml::table t{{"name", o.name}, {"source", o.source.string()}};
    if (!o.labels.empty()) {
      toml::array labels;
      for (const auto& l : o.labels) labels.push_back(l);
      t.insert("labels", std::move(labels));
    }
    if (o.threshold) {
      if (std::isinf(o.threshold->second))
        t.insert("threshold", o.threshold->first);
      else
        t.insert("threshold", toml::array{o.threshold->first, o.threshold->second});
    }
    if (o.role != Role::none) t.insert("role", to_string(o.role));
    if (!o.style_by_role) t.insert("style", to_string(o.style));
    t.insert("shading", to_string(o.shading));
    t.insert("color", o.color_from_labels ? std::string("labels") : format_color(o.color));
    t.insert("opacity", o.opacity);
    if (o.interest) t.insert("interest", *o.interest);
    t.insert("scale", o.scale);
    t.insert("smooth", o.smooth);
    t.insert("sampling", to_string(o.sampling));
    t.insert("transform", o.transform);
    t.insert("cull", o.cull);
    t.insert("silhouette", toml::table{{"draw", o.silhouette.draw},
                                       {"threshold", o.silhouette.threshold},
                                       {"scale", o.silhouette.scale},
                                       {"width", o.silhouette.width},
                                       {"color", format_color(o.silhouette.color)}});
    t.insert("halftone", toml::table{{"intensity", o.halftone.intensity},
                                     {"area", o.halftone.area},
                                     {"exponent", o.halftone.exponent}});
    toml::table shade{{"ambient", o.shade.ambient},
                      {"cool", format_color(o.shade.cool)},
                      {"warm", format_color(o.shade.warm)},
                      {"blend", o.shade.blend}};
    if (o.shade.levels) shade.insert("levels", *o.shade.levels);
    t.insert("shade", std::move(shade));
    t.insert(
        "noise",
        toml::table{{"amount", o.noise.amount}, {"scale", o.noise.scale}, {"seed", o.noise.seed}});
    objects.push_back(std::move(t));
  }
  root.insert("object", std::move(objects));
  if (!scene.order.empty()) {
    toml::array order;
    for (const auto& name : scene.order) order.push_back(name);
    root.insert("order", std::move(order));
  }
  std::ostringstream s;
  s << "# Fabrica scene (docs/scene-format.md)\n" << root << "\n";
  return s.str();
}

DiskParams disk_params(const ObjectSpec& o, const std::optional<glm::dvec3>& light,
                       std::optional<double> opacity) {
  DiskParams p;
  p.silhouettes = o.silhouette.draw;
  p.cull_back_faces = o.cull;
  p.silhouette_threshold = o.silhouette.threshold;
  p.scale_all = o.scale;
  p.scale_silhouette = o.silhouette.scale;
  p.silhouette_width = o.silhouette.width;
  p.silhouette_colour = o.silhouette.color;
  p.object_colour = o.color;
  p.object_colour.a *= static_cast<float>(opacity.value_or(o.opacity));
  p.halftone = o.shading == SceneShading::halftone;
  p.shading = o.shading == SceneShading::standard    ? Shading::standard
              : o.shading == SceneShading::cool_warm ? Shading::cool_warm
              : o.shading == SceneShading::discrete  ? Shading::discrete
                                                     : Shading::flat;
  p.levels = shade_levels(o);
  p.ambient = o.shade.ambient;
  p.cool = o.shade.cool;
  p.warm = o.shade.warm;
  p.blend = o.shade.blend;
  p.noise_amount = o.noise.amount;
  p.noise_scale = o.noise.scale;
  p.noise_seed = static_cast<std::uint32_t>(o.noise.seed);
  p.halftone_intensity = o.halftone.intensity;
  p.halftone_area = o.halftone.area;
  p.halftone_exponent = o.halftone.exponent;
  p.light = light;
  return p;
}

int shade_levels(const ObjectSpec& o) {
  return o.shade.levels.value_or(o.shading == SceneShading::discrete ? 3 : kMethodDefaults.levels);
}

std::optional<glm::dvec3> world_light(const LightSpec& light, const Camera& camera) {
  if (!light.direction) return std::nullopt;
  const glm::dvec3 d = *light.direction;
  return glm::normalize(d.x * camera.right() + d.y * camera.image_up() - d.z * camera.forward());
}

void store_camera(Scene& scene, const Camera& c) {
  scene.camera.view.reset();
  scene.camera.eye = c.eye;
  scene.camera.target = c.target;
  scene.camera.up = c.up;
  scene.camera.projection = c.projection;
  scene.camera.fov_deg = c.fov_deg;
  if (c.projection == Projection::orthographic)
    scene.camera.height_mm = c.height_mm;
  else
    scene.camera.height_mm.reset();
}

void write_scene_file(const Scene& scene) {
  AtomicFile out(scene.file);
  out.stream() << save_scene(scene);
  out.commit();
}

}  // namespace fabrica
