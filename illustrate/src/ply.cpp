#include "fabrica/illustrate/ply.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <vector>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"

namespace fabrica {
namespace {

static_assert(std::endian::native == std::endian::little, "Fabrica assumes a little-endian host");

constexpr const char* kSpacingKey = "fabrica spacing ";
constexpr const char* kProvenanceKey = "fabrica ";
// PointSet::closed: the whole comment, exactly.
constexpr const char* kClosedComment = "fabrica closed surface";

// A comment's text as it is written and as it is read: on one header line, control characters
// as spaces, each run of spaces one space, none at either end. Applying it twice changes
// nothing, so a comment read and written again reads back the same, and the reader sees
// exactly what the writer wrote ("fabrica spacing\t5" read is the spacing, not provenance that
// would come back as the spacing).
std::string header_safe(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  return one_line(out);
}

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };

bool parse_type(const std::string& s, Type& t) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::i8},   {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},
      {"short", Type::i16}, {"int16", Type::i16},   {"ushort", Type::u16}, {"uint16", Type::u16},
      {"int", Type::i32},   {"int32", Type::i32},   {"uint", Type::u32},   {"uint32", Type::u32},
      {"float", Type::f32}, {"float32", Type::f32}, {"double", Type::f64}, {"float64", Type::f64}};
  for (const auto& [n, v] : names)
    if (s == n) {
      t = v;
      return true;
    }
  return false;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::i8:
    case Type::u8:
      return 1;
    case Type::i16:
    case Type::u16:
      return 2;
    case Type::i32:
    case Type::u32:
    case Type::f32:
      return 4;
    case Type::f64:
      return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  Type type = Type::f32;
  bool list = false;
  Type count_type = Type::u8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

enum class Format { ascii, binary_le, binary_be };

double decode(const unsigned char* p, Type t, bool swap) {
  unsigned char b[8];
  std::size_t n = type_size(t);
  for (std::size_t i = 0; i < n; ++i) b[i] = swap ? p[n - 1 - i] : p[i];
  switch (t) {
    case Type::i8: {
      std::int8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case Type::u8: {
      std::uint8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case Type::i16: {
      std::int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case Type::u16: {
      std::uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case Type::i32: {
      std::int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::u32: {
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::f32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::f64: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
  return 0;
}

}  // namespace

std::string ply_bytes(const PointSet& points, const std::array<std::uint8_t, 3>* colour) {
  if (points.normals.size() != points.positions.size())
    throw Error(FileLoc(), "point set has " + std::to_string(points.positions.size()) +
                               " positions but " + std::to_string(points.normals.size()) +
                               " normals");
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\n";
  h << "comment " << kSpacingKey << std::setprecision(9) << points.spacing << "\n";
  for (const auto& line : points.provenance) {
    const std::string text = kProvenanceKey + header_safe(line);
    if (text.rfind(kSpacingKey, 0) == 0 || text == kClosedComment)
      throw Error(FileLoc(),
                  "provenance line \"" + text.substr(0, 60) + "\" would read back as the " +
                      (text == kClosedComment ? "closed-surface" : "spacing") + " comment");
    h << "comment " << text << "\n";
  }
  if (points.closed) h << "comment " << kClosedComment << "\n";
  h << "element vertex " << points.size() << "\n";
  for (const char* p : {"x", "y", "z", "nx", "ny", "nz"}) h << "property float " << p << "\n";
  if (colour)
    for (const char* p : {"red", "green", "blue"}) h << "property uchar " << p << "\n";
  h << "end_header\n";
  std::string out = h.str();
  const std::size_t header = out.size(), record = 6 * sizeof(float) + (colour ? 3 : 0);
  out.resize(header + points.size() * record);
  char* dst = out.data() + header;
  for (std::size_t i = 0; i < points.size(); ++i) {
    float v[6] = {points.positions[i].x, points.positions[i].y, points.positions[i].z,
                  points.normals[i].x,   points.normals[i].y,   points.normals[i].z};
    std::memcpy(dst, v, sizeof v);
    if (colour) std::memcpy(dst + sizeof v, colour->data(), 3);
    dst += record;
  }
  return out;
}

void write_ply(const PointSet& points, const std::filesystem::path& path) {
  std::string bytes = ply_bytes(points);
  AtomicFile file(path);
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.commit();
}

namespace {

// read_ply(), or with `structure_only` check_ply(): every element read and checked against the
// header, no vertex taken.
PointSet read_elements(const std::filesystem::path& path, bool structure_only) {
  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileLoc(path), std::string("cannot open: ") + std::strerror(errno));
  PointSet result;
  std::vector<Element> elements;
  Format format = Format::ascii;
  bool have_format = false;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& why) -> Error { return Error(FileLoc(path, line_no), why); };

  if (!std::getline(in, line) || (line != "ply" && line != "ply\r")) {
    line_no = 1;
    throw fail("not a PLY file (no 'ply' magic)");
  }
  line_no = 1;
  for (;;) {
    if (!std::getline(in, line)) throw fail("header ends without end_header");
    ++line_no;
    if (line_no > 100000) throw fail("header too long");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "end_header") break;
    if (word.empty() || word == "obj_info") continue;
    if (word == "comment") {
      const std::string rest =
          header_safe(line.substr(std::min(line.size(), line.find("comment") + 7)));
      if (rest.rfind(kSpacingKey, 0) == 0) {
        result.spacing = std::strtof(rest.c_str() + std::strlen(kSpacingKey), nullptr);
        if (!(result.spacing >= 0) || !std::isfinite(result.spacing))
          throw fail("spacing comment is not a non-negative number");
      } else if (rest == kClosedComment) {
        result.closed = true;
      } else if (rest.rfind(kProvenanceKey, 0) == 0) {
        result.provenance.push_back(rest.substr(std::strlen(kProvenanceKey)));
      }
      continue;
    }
    if (word == "format") {
      std::string f, version;
      ls >> f >> version;
      if (f == "ascii")
        format = Format::ascii;
      else if (f == "binary_little_endian")
        format = Format::binary_le;
      else if (f == "binary_big_endian")
        format = Format::binary_be;
      else
        throw fail("unknown format '" + f + "'");
      have_format = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (e.name.empty() || count < 0) throw fail("element needs a name and a non-negative count");
      e.count = static_cast<std::uint64_t>(count);
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw fail("property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.list = true;
        if (!parse_type(ct, p.count_type) || !parse_type(it, p.type))
          throw fail("unknown list property type");
      } else {
        ls >> p.name;
        if (!parse_type(t, p.type)) throw fail("unknown property type '" + t + "'");
      }
      if (p.name.empty()) throw fail("property without a name");
      elements.back().properties.push_back(p);
    } else {
      throw fail("unknown header keyword '" + word + "'");
    }
  }
  if (!have_format) throw fail("header has no format line");

  const bool swap = format == Format::binary_be;
  std::uint64_t file_left = 0;
  std::streamoff file_end = 0;
  {
    auto here = in.tellg();
    in.seekg(0, std::ios::end);
    file_end = in.tellg();
    file_left = static_cast<std::uint64_t>(file_end - here);
    in.seekg(here);
  }
  for (const Element& e : elements) {
    const bool is_vertex = !structure_only && e.name == "vertex";
    if (e.properties.empty()) continue;  // carries no data, however many it claims
    if (format != Format::ascii) {       // every item takes at least its fixed-size part
      std::uint64_t fixed = 0;
      for (const auto& p : e.properties)
        fixed += p.list ? type_size(p.count_type) : type_size(p.type);
      if (e.count > file_left / fixed)
        throw Error(FileLoc(path), "header claims " + std::to_string(e.count) + " " + e.name +
                                       " items but the file is too short");
    }
    int ix[6] = {-1, -1, -1, -1, -1, -1};
    if (is_vertex) {
      const char* names[6] = {"x", "y", "z", "nx", "ny", "nz"};
      for (std::size_t k = 0; k < e.properties.size(); ++k)
        for (int c = 0; c < 6; ++c)
          if (e.properties[k].name == names[c] && !e.properties[k].list)
            ix[c] = static_cast<int>(k);
      if (ix[0] < 0 || ix[1] < 0 || ix[2] < 0)
        throw Error(FileLoc(path), "vertex element has no x, y, z");
      // Each vertex takes at least one byte (ascii) or its fixed size (binary).
      std::uint64_t min_bytes = 1;
      if (format != Format::ascii) {
        min_bytes = 0;
        for (const auto& p : e.properties)
          min_bytes += p.list ? type_size(p.count_type) : type_size(p.type);
      }
      if (min_bytes > 0 && e.count > file_left / min_bytes)
        throw Error(FileLoc(path), "header claims " + std::to_string(e.count) +
                                       " vertices but the file is too short");
      result.positions.resize(e.count);
      if (ix[3] >= 0 && ix[4] >= 0 && ix[5] >= 0) result.normals.resize(e.count);
    }
    std::vector<double> values(e.properties.size());
    std::vector<unsigned char> buf;
    // One ascii value, a token at a time through strtod: "nan" and "inf" are numbers (refused
    // below as not finite), "zero" and "3-2" are not, and the message says which.
    auto ascii_value = [&](std::uint64_t item) {
      std::string token;
      if (!(in >> token))
        throw Error(FileLoc(path),
                    "element " + e.name + " " + std::to_string(item) + ": file ends early");
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end)
        throw Error(FileLoc(path), "element " + e.name + " " + std::to_string(item) + ": \"" +
                                       one_line(token.substr(0, 40)) + "\" is not a number");
      return v;
    };
    for (std::uint64_t item = 0; item < e.count; ++item) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (format == Format::ascii) {
          if (p.list) {
            const double n = ascii_value(item);
            if (n < 0 || n != std::floor(n) || n > 1e9)
              throw Error(FileLoc(path),
                          "element " + e.name + " " + std::to_string(item) + ": bad list");
            for (long long j = 0; j < static_cast<long long>(n); ++j) ascii_value(item);
          } else {
            values[k] = ascii_value(item);
          }
        } else {
          if (p.list) {
            buf.resize(type_size(p.count_type));
            if (!in.read(reinterpret_cast<char*>(buf.data()),
                         static_cast<std::streamsize>(buf.size())))
              throw Error(FileLoc(path),
                          "element " + e.name + " " + std::to_string(item) + ": file ends early");
            double n = decode(buf.data(), p.count_type, swap);
            if (n < 0 || n != std::floor(n) || n * type_size(p.type) > double(file_left))
              throw Error(FileLoc(path),
                          "element " + e.name + " " + std::to_string(item) + ": bad list size");
            in.seekg(
                static_cast<std::streamoff>(n) * static_cast<std::streamoff>(type_size(p.type)),
                std::ios::cur);
            // A seek past the end succeeds: the list must lie within the file.
            if (in.tellg() > file_end)
              throw Error(FileLoc(path),
                          "element " + e.name + " " + std::to_string(item) + ": file ends early");
          } else {
            buf.resize(type_size(p.type));
            if (!in.read(reinterpret_cast<char*>(buf.data()),
                         static_cast<std::streamsize>(buf.size())))
              throw Error(FileLoc(path),
                          "element " + e.name + " " + std::to_string(item) + ": file ends early");
            values[k] = decode(buf.data(), p.type, swap);
          }
        }
      }
      if (is_vertex) {
        glm::vec3 pos(values[ix[0]], values[ix[1]], values[ix[2]]);
        if (!std::isfinite(pos.x) || !std::isfinite(pos.y) || !std::isfinite(pos.z))
          throw Error(FileLoc(path), "vertex " + std::to_string(item) + ": position is not finite");
        result.positions[item] = pos;
        if (!result.normals.empty()) {
          const glm::dvec3 n(values[ix[3]], values[ix[4]], values[ix[5]]);
          const double len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
          if (!(len > 0) || !std::isfinite(len))
            throw Error(FileLoc(path),
                        "vertex " + std::to_string(item) + ": normal is zero or not finite");
          // Unit within float precision (as write_ply wrote it): kept as it is, so that a set
          // read and written again reads back the same.
          result.normals[item] = glm::vec3(std::abs(len - 1) <= 1e-6 ? n : n / len);
        }
      }
    }
    if (is_vertex) return result;
  }
  if (structure_only) return result;
  throw Error(FileLoc(path), "no vertex element");
}

}  // namespace

PointSet read_ply(const std::filesystem::path& path) { return read_elements(path, false); }

void check_ply(const std::filesystem::path& path) { read_elements(path, true); }

}  // namespace fabrica
