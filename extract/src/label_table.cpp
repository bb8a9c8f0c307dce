#include "fabrica/extract/label_table.h"

#include <libxml/parser.h>
#include <libxml/tree.h>
#include "fabrica/illustrate/files.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/strings.h"

namespace fabrica {
namespace fs = std::filesystem;
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::optional<std::int64_t> LabelTable::find(const std::string& name) const {
  for (const auto& [label, n] : names)
    if (n == name) return label;
  const std::string l = lower(name);
  for (const auto& [label, n] : names)
    if (lower(n) == l) return label;
  return std::nullopt;
}

std::vector<std::string> LabelTable::near(const std::string& name, std::size_t count) const {
  const std::string l = lower(name);
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& [label, n] : names) {
    std::string ln = lower(n);
    std::size_t d = edit_distance(l, ln);
    if (ln.find(l) != std::string::npos || l.find(ln) != std::string::npos)
      d = std::min<std::size_t>(d, 1);
    scored.emplace_back(d, n);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (const auto& [d, n] : scored) {
    if (out.size() >= count) break;
    if (d > std::max<std::size_t>(3, l.size() / 3)) break;
    out.push_back(n);
  }
  return out;
}

std::string LabelTable::name_of(std::int64_t label) const {
  auto it = names.find(label);
  return it == names.end() ? std::string() : it->second;
}

const std::array<std::uint8_t, 3>* LabelTable::colour_of(std::int64_t label) const {
  auto it = colours.find(label);
  return it == colours.end() ? nullptr : &it->second;
}

namespace {

// A colour component: a whole number 0-255.
std::uint8_t colour_value(const std::string& text, const fs::path& path, int line_no,
                          const std::string& what) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || v > 255)
    throw Error(FileLoc(path, line_no),
                what + " '" + text.substr(0, 40) + "' is not a colour value from 0 to 255");
  return static_cast<std::uint8_t>(v);
}

// The fields of one CSV line: separated by ',', a field that holds a comma put in '"' (Slicer's
// writer puts no '"' inside one). False for an unterminated quote.
bool csv_fields(const std::string& line, std::vector<std::string>& out, std::size_t& bad) {
  out.assign(1, "");
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == ',') {
      out.emplace_back();
    } else if (c == '"' && out.back().empty()) {
      const std::size_t e = line.find('"', i + 1);
      if (e == std::string::npos) {
        bad = i;
        return false;
      }
      out.back() = line.substr(i + 1, e - i - 1);
      i = e;
    } else {
      out.back() += c;
    }
  }
  for (auto& f : out) {
    const std::size_t a = f.find_first_not_of(" \t"), b = f.find_last_not_of(" \t");
    f = a == std::string::npos ? "" : f.substr(a, b - a + 1);
  }
  return true;
}

// 3D Slicer 5.6's colour table (.csv): a header naming the columns (LabelValue, Name, Color_R,
// ..., and terminology columns), then one label a line; Name may be empty or absent.
LabelTable read_csv_table(const fs::path& path, std::istream& in) {
  LabelTable table;
  table.source = path;
  std::string line;
  std::vector<std::string> fields;
  std::size_t bad = 0;
  int line_no = 0;
  std::ptrdiff_t value_col = -1, name_col = -1;
  std::array<std::ptrdiff_t, 3> colour_col{-1, -1, -1};
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (!csv_fields(line, fields, bad))
      throw Error(FileLoc(path, line_no, static_cast<int>(bad) + 1), "unterminated quoted field");
    if (value_col < 0) {  // the header
      for (std::size_t c = 0; c < fields.size(); ++c) {
        if (fields[c] == "LabelValue") value_col = static_cast<std::ptrdiff_t>(c);
        if (fields[c] == "Name") name_col = static_cast<std::ptrdiff_t>(c);
        for (int k = 0; k < 3; ++k)
          if (fields[c] == std::string("Color_") + "RGB"[k]) colour_col[k] = std::ptrdiff_t(c);
      }
      if (value_col < 0)
        throw Error(FileLoc(path, line_no),
                    "a CSV colour table's header names no LabelValue column");
      continue;
    }
    if (static_cast<std::size_t>(value_col) >= fields.size())
      throw Error(FileLoc(path, line_no), "no LabelValue field");
    const std::string& v = fields[static_cast<std::size_t>(value_col)];
    char* end = nullptr;
    const long long index = std::strtoll(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0')
      throw Error(FileLoc(path, line_no), "LabelValue '" + v.substr(0, 40) + "' is not a number");
    if (name_col < 0 || static_cast<std::size_t>(name_col) >= fields.size() ||
        fields[static_cast<std::size_t>(name_col)].empty())
      continue;  // a colour without a name
    if (colour_col[0] >= 0 && colour_col[1] >= 0 && colour_col[2] >= 0) {
      std::array<std::uint8_t, 3> rgb{};
      for (int k = 0; k < 3; ++k) {
        const auto c = static_cast<std::size_t>(colour_col[k]);
        const std::string f = c < fields.size() ? fields[c] : "";
        rgb[k] = colour_value(f, path, line_no, std::string("Color_") + "RGB"[k]);
      }
      table.colours[index] = rgb;
    }
    if (table.names.count(index))
      throw Error(FileLoc(path, line_no), "label " + std::to_string(index) + " is named twice");
    table.names[index] = fields[static_cast<std::size_t>(name_col)];
  }
  if (table.names.empty()) throw Error(FileLoc(path), "label table names no labels");
  return table;
}

}  // namespace

LabelTable read_label_table(const fs::path& path) {
  check_input_file(path);
  std::ifstream in(path);
  if (!in) throw Error(FileLoc(path), "cannot open label table");
  {
    // A CSV colour table starts with its header; the other formats with a number or a comment.
    std::string first;
    while (std::getline(in, first) && first.find_first_not_of(" \t\r") == std::string::npos) {
    }
    const bool csv =
        first.find("LabelValue") != std::string::npos && first.find(',') != std::string::npos;
    in.clear();
    in.seekg(0);
    if (csv) return read_csv_table(path, in);
  }
  LabelTable table;
  table.source = path;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    long long index = 0;
    if (!(ls >> index))
      throw Error(FileLoc(path, line_no, static_cast<int>(first) + 1), "expected a label number");
    std::string name;
    std::vector<std::string> numbers;  // the fields beside the name
    std::size_t q = line.find('"');
    if (q != std::string::npos) {  // ITK-SNAP: index r g b a visible mesh "name"
      std::size_t e = line.find('"', q + 1);
      if (e == std::string::npos)
        throw Error(FileLoc(path, line_no, static_cast<int>(q) + 1), "unterminated label name");
      name = line.substr(q + 1, e - q - 1);
      std::istringstream before(line.substr(0, q));
      std::string f;
      before >> f;  // the index
      while (before >> f) numbers.push_back(f);
    } else if (!(ls >> name)) {  // MRIcron "index name code", Slicer "index name r g b a"
      throw Error(FileLoc(path, line_no), "expected a label name after the number");
    } else {
      std::string f;
      while (ls >> f) numbers.push_back(f);
    }
    if (table.names.count(index))
      throw Error(FileLoc(path, line_no), "label " + std::to_string(index) + " is named twice");
    table.names[index] = name;
    // ITK-SNAP and Slicer give r g b a (and more); MRIcron's one code is no colour.
    if (numbers.size() >= 4) {
      std::array<std::uint8_t, 3> rgb{};
      for (int k = 0; k < 3; ++k)
        rgb[k] = colour_value(numbers[k], path, line_no, std::string(1, "rgb"[k]));
      table.colours[index] = rgb;
    }
  }
  if (table.names.empty()) throw Error(FileLoc(path), "label table names no labels");
  return table;
}

std::optional<LabelTable> caret_label_table(const std::string& xml, const fs::path& source) {
  if (xml.find("LabelTable") == std::string::npos) return std::nullopt;
  if (xml.size() > (std::size_t{64} << 20))
    throw Error(FileLoc(source), "header extension's label table is too large");
  // No network, no entities substituted, no DTD loaded: the text is the file's, not a reference.
  std::unique_ptr<xmlDoc, void (*)(xmlDoc*)> doc(
      xmlReadMemory(xml.data(), static_cast<int>(xml.size()), nullptr, nullptr,
                    XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING),
      xmlFreeDoc);
  if (!doc) {
    const xmlError* e = xmlGetLastError();
    std::string why = e && e->message ? one_line(e->message) : "not well-formed";
    throw Error(FileLoc(source), "header extension's label table is not XML: " + why);
  }
  auto attribute = [](xmlNode* n, const char* name) -> std::optional<std::string> {
    xmlChar* v = xmlGetProp(n, reinterpret_cast<const xmlChar*>(name));
    if (!v) return std::nullopt;
    std::string s(reinterpret_cast<const char*>(v));
    xmlFree(v);
    return s;
  };
  LabelTable table;
  table.source = source;
  bool found = false;
  // Every <Label> inside a <LabelTable>, depth first (a few levels deep in a CaretExtension).
  std::vector<xmlNode*> stack{xmlDocGetRootElement(doc.get())};
  while (!stack.empty()) {
    xmlNode* n = stack.back();
    stack.pop_back();
    if (!n) continue;
    for (xmlNode* c = n->children; c; c = c->next)
      if (c->type == XML_ELEMENT_NODE) stack.push_back(c);
    if (n->type != XML_ELEMENT_NODE) continue;
    const std::string name = reinterpret_cast<const char*>(n->name);
    if (name == "LabelTable") found = true;
    if (name != "Label" || !n->parent ||
        std::string(reinterpret_cast<const char*>(n->parent->name)) != "LabelTable")
      continue;
    const auto key = attribute(n, "Key");
    char* end = nullptr;
    const long long label = key ? std::strtoll(key->c_str(), &end, 10) : 0;
    if (!key || key->empty() || *end != '\0')
      throw Error(FileLoc(source), "header extension's label table: a Label's Key '" +
                                       key.value_or("").substr(0, 40) + "' is not a whole number");
    xmlChar* text = xmlNodeGetContent(n);
    std::string label_name = text ? reinterpret_cast<const char*>(text) : "";
    if (text) xmlFree(text);
    const std::size_t a = label_name.find_first_not_of(" \t\r\n"),
                      b = label_name.find_last_not_of(" \t\r\n");
    label_name = a == std::string::npos ? "" : label_name.substr(a, b - a + 1);
    if (label_name.empty()) continue;
    if (table.names.count(label))
      throw Error(FileLoc(source),
                  "header extension's label table names label " + std::to_string(label) + " twice");
    table.names[label] = label_name;
    const auto r = attribute(n, "Red"), g = attribute(n, "Green"), bl = attribute(n, "Blue");
    if (r && g && bl) {
      std::array<std::uint8_t, 3> rgb{};
      const std::string* parts[3] = {&*r, &*g, &*bl};
      for (int k = 0; k < 3; ++k) {
        char* e = nullptr;
        const double v = std::strtod(parts[k]->c_str(), &e);
        if (parts[k]->empty() || *e != '\0' || !(v >= 0 && v <= 1))
          throw Error(FileLoc(source), "header extension's label table: label " +
                                           std::to_string(label) + "'s colour '" +
                                           parts[k]->substr(0, 40) + "' is not from 0 to 1");
        rgb[k] = static_cast<std::uint8_t>(std::lround(v * 255));
      }
      table.colours[label] = rgb;
    }
  }
  if (!found || table.names.empty()) return std::nullopt;
  return table;
}

std::optional<LabelTable> label_table_beside(const fs::path& volume) {
  const auto found = find_label_table(volume);
  if (!found) return std::nullopt;
  LabelTable table = read_label_table(*found);
  if (!table.colours.empty()) return table;
  const std::string file = volume.filename().string();
  std::vector<fs::path> luts;
  if (file.size() > 3 && lower(file.substr(file.size() - 3)) == ".gz")
    luts.push_back(volume.parent_path() / (file.substr(0, file.size() - 3) + ".lut"));
  luts.push_back(volume.parent_path() / (volume_stem(volume) + ".lut"));
  for (const auto& lut : luts) {
    std::error_code ec;
    if (!fs::is_regular_file(lut, ec) || fs::file_size(lut, ec) != 768) continue;
    std::ifstream in(lut, std::ios::binary);
    std::array<char, 768> bytes{};
    if (!in.read(bytes.data(), bytes.size())) continue;
    for (const auto& [label, name] : table.names)
      if (label >= 0 && label < 256)
        for (int k = 0; k < 3; ++k)
          table.colours[label][k] = static_cast<std::uint8_t>(bytes[256 * k + label]);
    break;
  }
  return table;
}

std::string volume_stem(const fs::path& volume) {
  std::string name = volume.filename().string();
  if (name.empty()) name = volume.parent_path().filename().string();
  for (const char* ext :
       {".seg.nrrd", ".nii.gz", ".nii", ".nrrd", ".nhdr", ".mha", ".mhd", ".mgz", ".mgh", ".gz"}) {
    std::string e = ext;
    if (name.size() > e.size() && lower(name.substr(name.size() - e.size())) == e)
      return name.substr(0, name.size() - e.size());
  }
  return name;
}

std::optional<fs::path> find_label_table(const fs::path& volume) {
  const fs::path dir = volume.parent_path();
  const std::string file = volume.filename().string();
  const std::string stem = volume_stem(volume);
  std::vector<std::string> candidates;
  // "aal.nii.gz" -> "aal.nii.txt" (MRIcron), then stem-based names.
  if (file.size() > 3 && file.substr(file.size() - 3) == ".gz")
    candidates.push_back(file.substr(0, file.size() - 3) + ".txt");
  candidates.insert(candidates.end(), {stem + ".txt", file + ".txt", stem + ".label",
                                       stem + ".ctbl", stem + ".label.txt", stem + "_labels.txt",
                                       stem + ".lut.txt", stem + "_ColorTable.csv", stem + ".csv"});
  // FreeSurfer's volumes (aseg.mgz) take their names from its colour table, where it is beside.
  const std::string e = lower(volume.extension().string());
  if (e == ".mgz" || e == ".mgh") candidates.push_back("FreeSurferColorLUT.txt");
  for (const auto& c : candidates) {
    fs::path p = dir.empty() ? fs::path(c) : dir / c;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p;
  }
  return std::nullopt;
}

}  // namespace fabrica
