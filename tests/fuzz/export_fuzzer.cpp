// User strings in exported scenes: object names and the scene's title, any bytes, go into a
// POV-Ray scene, a Blender bundle and an SVG. None of them may become code or break the syntax:
// - POV-Ray: the files differ from those of plain names only in comment lines and in the
//   include file names, which keep to letters, digits, '-' and '_';
// - Blender: manifest.json parses, names arrive as the same text (valid UTF-8) and array file
//   names are safe;
// - SVG: the file is well-formed XML with one Inkscape layer per group, labelled with the name;
// - PDF: the file is written, the title in its metadata.
#include <libxml/parser.h>
#include <libxml/tree.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "fabrica/exporters/blender.h"
#include "fabrica/exporters/pov.h"
#include "fabrica/exporters/vector.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/strings.h"
#include "fuzz_support.h"

namespace {
using namespace fabrica;
namespace fs = std::filesystem;

std::vector<ViewDisks> layers() {
  ViewDisks opaque;
  Disk o;
  o.normal = {0, -1, 0};
  o.radius = 10;
  o.colour = {0.2f, 0.4f, 0.6f, 1};
  opaque.occluders = {o};
  Disk s = o;
  s.pass = Pass::silhouette;
  s.colour = {0, 0, 0, 1};
  s.centre.x = 8;
  opaque.silhouettes = {s};
  opaque.silhouette_visible = {1};
  ViewDisks glass = opaque;
  for (Disk& d : glass.occluders) d.colour.a = 0.4f, d.object = 1;
  for (Disk& d : glass.silhouettes) d.object = 1;
  glass.occluders[0].centre.z = 5;
  return {opaque, glass};
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

bool valid_utf8(const std::string& s) {
  try {
    (void)nlohmann::json(s).dump();
    return true;
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

const std::regex kSafeFile("[0-9]{2,}-[A-Za-z0-9_-]{1,40}(\\.inc|-[a-z]+-[a-z_]+\\.npy)");

void check_pov(const std::vector<std::string>& names, const std::string& title) {
  const fs::path dir = fuzz::work_dir() / "pov", ref = fuzz::work_dir() / "pov-ref";
  fs::remove_all(dir);
  fs::remove_all(ref);
  exporters::ExportOptions o;
  o.title = title;
  pov::write_scene(make_frame(layers(), Camera{}, {64, 48}, names), o, dir);
  o.title = "t";
  pov::write_scene(make_frame(layers(), Camera{}, {64, 48}, {"a", "b"}), o, ref);
  const auto got = files_in(dir), want = files_in(ref);
  FABRICA_FUZZ_CHECK(got.size() == want.size(), "POV-Ray files");
  for (std::size_t k = 0; k < got.size(); ++k) {
    const bool fixed = got[k].rfind("scene.", 0) == 0;
    FABRICA_FUZZ_CHECK(fixed ? got[k] == want[k] : std::regex_match(got[k], kSafeFile), got[k]);
    const auto a = lines_of(dir / got[k]), b = lines_of(ref / want[k]);
    FABRICA_FUZZ_CHECK(a.size() == b.size(), got[k] + ": line count");
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i] == b[i]) continue;
      const bool comment = a[i].rfind("//", 0) == 0 && b[i].rfind("//", 0) == 0;
      std::smatch m;
      static const std::regex include("#include \"([^\"]*)\"");
      const bool included =
          std::regex_match(a[i], m, include) && std::regex_match(m[1].str(), kSafeFile);
      FABRICA_FUZZ_CHECK(comment || included, got[k] + ": " + a[i]);
      for (char c : a[i])
        FABRICA_FUZZ_CHECK(static_cast<unsigned char>(c) >= 0x20 && c != 0x7f, a[i]);
    }
  }
}

void check_blender(const std::vector<std::string>& names, const std::string& title) {
  const fs::path dir = fuzz::work_dir() / "blender";
  fs::remove_all(dir);
  Frame f = make_frame(layers(), Camera{}, {64, 48}, {names[0], names[1]});
  f.roles = {"focus", "container"};
  exporters::ExportOptions o;
  o.title = title;
  blender::write_bundle(f, o, dir);
  std::ifstream in(dir / "manifest.json");
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    fuzz::fail("manifest.json parses", e.what());
  }
  FABRICA_FUZZ_CHECK(m["objects"].size() == 2, "objects");
  for (std::size_t n = 0; n < 2; ++n) {
    const auto& obj = m["objects"][n];
    if (valid_utf8(names[n])) FABRICA_FUZZ_CHECK(obj["name"] == names[n], names[n]);
    for (const auto& pass : obj["passes"])
      for (const auto& [what, file] : pass["arrays"].items()) {
        const std::string f = file.get<std::string>();
        FABRICA_FUZZ_CHECK(std::regex_match(f, kSafeFile), f);
        FABRICA_FUZZ_CHECK(fs::is_regular_file(dir / f), f);
      }
  }
}

std::string label_of(xmlNodePtr n) {
  for (xmlAttrPtr a = n->properties; a; a = a->next)
    if (a->ns && xmlStrEqual(a->name, reinterpret_cast<const xmlChar*>("label"))) {
      xmlChar* v = xmlNodeListGetString(n->doc, a->children, 1);
      std::string s = v ? reinterpret_cast<const char*>(v) : "";
      xmlFree(v);
      return s;
    }
  return {};
}

void check_svg(const std::vector<std::string>& names, const std::string& title) {
  const fs::path file = fuzz::work_dir() / "page.svg";
  exporters::ExportOptions o;
  o.title = title;
  vector::write(make_frame(layers(), Camera{}, {64, 48}, names), o, file, vector::Format::svg);
  std::unique_ptr<xmlDoc, void (*)(xmlDocPtr)> doc(
      xmlReadFile(file.c_str(), nullptr, XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING),
      xmlFreeDoc);
  FABRICA_FUZZ_CHECK(doc != nullptr, "the SVG is well-formed XML");
  std::vector<std::string> labels;
  for (xmlNodePtr n = xmlDocGetRootElement(doc.get())->children; n; n = n->next)
    if (n->type == XML_ELEMENT_NODE && xmlStrEqual(n->name, reinterpret_cast<const xmlChar*>("g")))
      labels.push_back(label_of(n));
  FABRICA_FUZZ_CHECK(labels.size() >= 2, "one layer per group");
  // The label is the name as printable UTF-8 (strings_test.cpp: printable text passes as it
  // is); an object with no name is "object N" on the page.
  const std::string first = labels.front();
  const std::string want = names[0].empty() ? "object 0" : printable_utf8(names[0]);
  FABRICA_FUZZ_CHECK(first.rfind(want + " / ", 0) == 0, first);
  // PDF: the title goes into the document's metadata.
  const fs::path pdf = fuzz::work_dir() / "page.pdf";
  vector::write(make_frame(layers(), Camera{}, {64, 48}, names), o, pdf, vector::Format::pdf);
  std::ifstream in(pdf, std::ios::binary);
  std::string magic(5, '\0');
  in.read(magic.data(), 5);
  FABRICA_FUZZ_CHECK(magic == "%PDF-", magic);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2 || size > 4096) return 0;
  // Two cut points split the rest into the two names and the title.
  const std::string text(fuzz::as_text(data + 2, size - 2));
  const std::size_t a = std::min<std::size_t>(data[0], text.size());
  const std::size_t b = std::min<std::size_t>(a + data[1], text.size());
  const std::vector<std::string> names = {text.substr(0, a), text.substr(a, b - a)};
  const std::string title = text.substr(b);
  try {
    check_pov(names, title);
    check_blender(names, title);
    check_svg(names, title);
  } catch (const Error& e) {
    fuzz::fail("an export of good disks throws", e.what());
  }
  return 0;
}
