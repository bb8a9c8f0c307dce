// INRIMAGE-4 (.inr, .inr.gz), the format of CGAL's 3D images and of its demo data (the
// segmented liver among them), read through CGAL's ImageIO. The one translation unit that
// includes CGAL's ImageIO.
//
// CGAL's reader takes a header on trust: it allocates the voxels the header claims before it
// reads one, matches keys by prefix and skips lines it does not know. So Fabrica reads the
// header first, by a strict grammar on which CGAL reads the same fields, checks the size
// against this machine and the voxel data against the file (decompressed), and only then
// lets CGAL read it.
#define CGAL_USE_ZLIB 1
#include <CGAL/ImageIO.h>
#include <CGAL/Image_3.h>
#include <zlib.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/memory.h"
#include "inr.h"
#include "quiet_stderr.h"
#include "voxel_values.h"

namespace fabrica::detail {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMagic = "#INRIMAGE-4#{";
constexpr std::size_t kMaxHeader = 64 * 1024;

struct InrHeader {
  Grid grid;
  bool is_float = false, is_signed = false;
  int bytes = 0;  // per voxel
  std::string component;
};

struct GzCloser {
  void operator()(gzFile f) const { gzclose(f); }
};
using Gz = std::unique_ptr<std::remove_pointer_t<gzFile>, GzCloser>;

// A whole-token number: "1.5" yes, "1.5mm", "nan" and "" no.
bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(v);
}
bool parse_count(const std::string& s, std::int64_t& v) {
  if (s.empty() || s.size() > 10 || s.find_first_not_of("0123456789") != std::string::npos)
    return false;
  v = std::strtoll(s.c_str(), nullptr, 10);
  return v >= 1 && v <= 2147483647;
}

// Reads and checks the header; leaves `in` at the first voxel byte.
InrHeader read_header(const fs::path& path, gzFile in) {
  auto fail = [&](int line, const std::string& why) { return Error(FileLoc(path, line), why); };
  // The header's lines, as CGAL's reader splits them (at '\n', at most 256 characters).
  std::size_t consumed = 0;
  int line_no = 0;
  auto next_line = [&](std::string& line) -> bool {
    line.clear();
    for (;;) {
      const int c = gzgetc(in);
      if (c < 0) return false;
      if (++consumed > kMaxHeader)
        throw fail(line_no + 1, "header longer than 64 KB (not an INRIMAGE header?)");
      if (c == '\n') break;
      // CGAL reads the lines as C strings: a NUL would end one early.
      if (c < 0x20 || c == 0x7f) throw fail(line_no + 1, "a control character in the header");
      line += static_cast<char>(c);
      if (line.size() > 255) throw fail(line_no + 1, "header line longer than 255 characters");
    }
    ++line_no;
    return true;
  };
  std::string line;
  if (!next_line(line) || line != kMagic)
    throw fail(1, "not an INRIMAGE-4 file (no \"#INRIMAGE-4#{\" line)");
  std::map<std::string, std::string> fields;
  std::map<std::string, int> where;
  for (;;) {
    if (!next_line(line)) throw fail(line_no, "header ends without its \"##}\" line");
    if (line.empty() || line[0] == '#') break;
    const auto eq = line.find('=');
    const std::string key = line.substr(0, eq);
    if (eq == std::string::npos || key.empty() ||
        key.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos)
      throw fail(line_no, "expected KEY=VALUE, got \"" + one_line(line.substr(0, 60)) + "\"");
    if (fields.count(key)) throw fail(line_no, key + " is given twice");
    fields[key] = line.substr(eq + 1);
    where[key] = line_no;
  }
  // Blank lines (the padding to 256 bytes) and '#' lines up to "##}".
  while (line.rfind("##}", 0) != 0) {
    if (!line.empty() && line[0] != '#')
      throw fail(line_no, "a field after the header's blank lines: \"" +
                              one_line(line.substr(0, 60)) + "\"");
    if (!next_line(line)) throw fail(line_no, "header ends without its \"##}\" line");
  }
  if (line != "##}") throw fail(line_no, "expected \"##}\" alone on the header's last line");

  InrHeader h;
  auto get = [&](const char* key) -> const std::string* {
    auto it = fields.find(key);
    return it == fields.end() ? nullptr : &it->second;
  };
  auto at = [&](const char* key) { return where.count(key) ? where[key] : 1; };
  for (int a = 0; a < 3; ++a) {
    const std::string key = std::string(1, char('X' + a)) + "DIM";
    const std::string* v = get(key.c_str());
    if (!v) throw fail(1, "no " + key + " in the header");
    if (!parse_count(*v, h.grid.size[a]))
      throw fail(at(key.c_str()), key + " must be a whole number from 1, got \"" +
                                      one_line(v->substr(0, 40)) + "\"");
    const std::string vkey = std::string("V") + char('X' + a);
    if (const std::string* s = get(vkey.c_str()))
      if (!parse_double(*s, h.grid.spacing[a]) || !(h.grid.spacing[a] > 0) ||
          h.grid.spacing[a] > 1e6)
        throw fail(at(vkey.c_str()), vkey + " (the voxel size) must be a positive number, got \"" +
                                         one_line(s->substr(0, 40)) + "\"");
    const std::string tkey = std::string("T") + char('X' + a);
    if (const std::string* s = get(tkey.c_str()))
      if (!parse_double(*s, h.grid.origin[a]) || std::abs(h.grid.origin[a]) > 1e9)
        throw fail(at(tkey.c_str()), tkey + " (the origin) must be a number, got \"" +
                                         one_line(s->substr(0, 40)) + "\"");
  }
  if (const std::string* v = get("VDIM"); v && *v != "1")
    throw fail(at("VDIM"),
               "VDIM=" + one_line(v->substr(0, 20)) + ": Fabrica needs a scalar volume (VDIM=1)");
  const std::string* type = get("TYPE");
  if (!type) throw fail(1, "no TYPE in the header");
  if (*type == "float")
    h.is_float = true;
  else if (*type == "signed fixed")
    h.is_signed = true;
  else if (*type != "unsigned fixed")
    throw fail(at("TYPE"), "TYPE must be float, signed fixed or unsigned fixed, got \"" +
                               one_line(type->substr(0, 40)) + "\"");
  const std::string* pixsize = get("PIXSIZE");
  if (!pixsize) throw fail(1, "no PIXSIZE in the header");
  const bool fixed_ok = *pixsize == "8 bits" || *pixsize == "16 bits" || *pixsize == "32 bits";
  const bool float_ok = *pixsize == "32 bits" || *pixsize == "64 bits";
  if (!(h.is_float ? float_ok : fixed_ok))
    throw fail(at("PIXSIZE"), "PIXSIZE=" + one_line(pixsize->substr(0, 20)) + " for TYPE=" + *type +
                                  (h.is_float ? " (32 or 64 bits)" : " (8, 16 or 32 bits)"));
  h.bytes = std::atoi(pixsize->c_str()) / 8;
  h.component = std::string(h.is_float    ? "float"
                            : h.is_signed ? "int"
                                          : "uint") +
                std::to_string(8 * h.bytes);
  const std::string* cpu = get("CPU");
  static const std::set<std::string> kCpus = {"decm", "alpha", "pc", "sun", "sgi"};
  if (!cpu || !kCpus.count(*cpu))
    throw fail(at("CPU"), "CPU (the byte order) must be decm, alpha, pc, sun or sgi");
  // INRIMAGE has no orientation: its axes are taken as Fabrica's world axes (RAS).
  h.grid.direction = glm::dmat3(1.0);
  return h;
}

// Checks the size against this machine and that the file holds every voxel.
void check_data(const fs::path& path, gzFile in, const InrHeader& h) {
  const long double voxels =
      static_cast<long double>(h.grid.size[0]) * h.grid.size[1] * h.grid.size[2];
  if (voxels > static_cast<long double>(max_voxels()))
    throw Error(FileLoc(path), "header claims " + std::to_string(h.grid.size[0]) + " x " +
                                   std::to_string(h.grid.size[1]) + " x " +
                                   std::to_string(h.grid.size[2]) +
                                   " voxels, more than this machine can hold (" +
                                   std::to_string(max_voxels()) + ")");
  const std::uint64_t need = static_cast<std::uint64_t>(voxels) * h.bytes;
  std::uint64_t have = 0;
  std::vector<char> buf(1 << 16);
  while (have < need) {
    const int n = gzread(in, buf.data(), static_cast<unsigned>(buf.size()));
    if (n < 0) throw Error(FileLoc(path), "corrupt compressed data");
    if (n == 0) break;
    have += static_cast<std::uint64_t>(n);
  }
  if (have < need)
    throw Error(FileLoc(path), "the header's " + std::to_string(h.grid.size[0]) + " x " +
                                   std::to_string(h.grid.size[1]) + " x " +
                                   std::to_string(h.grid.size[2]) + " voxels of " +
                                   std::to_string(h.bytes) + " bytes need " + std::to_string(need) +
                                   " bytes of data, the file holds " + std::to_string(have) +
                                   " (truncated)");
}

InrHeader check(const fs::path& path, bool data) {
  check_input_file(path);
  Gz in(gzopen(path.c_str(), "rb"));
  if (!in) throw Error(FileLoc(path), std::string("cannot open: ") + std::strerror(errno));
  InrHeader h = read_header(path, in.get());
  if (data) check_data(path, in.get(), h);
  return h;
}

template <class Word, class Pixel>
void copy_words(const void* src, Pixel* dst, std::size_t n) {
  const Word* s = static_cast<const Word*>(src);
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (std::is_same_v<Word, double> && std::is_same_v<Pixel, float>) {
      // Beyond float's range is infinite (a cast would be undefined).
      const double x = s[i];
      dst[i] = std::abs(x) <= std::numeric_limits<float>::max() || std::isnan(x)
                   ? static_cast<float>(x)
                   : std::copysign(std::numeric_limits<float>::infinity(), float(x > 0 ? 1 : -1));
    } else {
      dst[i] = static_cast<Pixel>(s[i]);
    }
  }
}

// The voxels as CGAL's ImageIO reads them (byte order swapped to this machine's), converted.
template <class Pixel>
std::vector<Pixel> read_voxels(const fs::path& path, const InrHeader& h) {
  CGAL::Image_3 image;
  bool ok = false;
  {
    QuietStderr quiet;
    ok = image.read(path.string());
  }
  if (!ok || image.xdim() != std::size_t(h.grid.size[0]) ||
      image.ydim() != std::size_t(h.grid.size[1]) || image.zdim() != std::size_t(h.grid.size[2]) ||
      image.image()->wdim != std::size_t(h.bytes) ||
      (image.image()->wordKind == WK_FLOAT) != h.is_float ||
      (!h.is_float && (image.image()->sign == SGN_SIGNED) != h.is_signed))
    throw Error(FileLoc(path), "CGAL's ImageIO cannot read it (damaged INRIMAGE data?)");
  const std::size_t n = image.size();
  std::vector<Pixel> out = huge_vector<Pixel>(n);
  const void* src = image.data();
  if (h.is_float) {
    if (h.bytes == 4)
      copy_words<float>(src, out.data(), n);
    else
      copy_words<double>(src, out.data(), n);
  } else if (h.is_signed) {
    if (h.bytes == 1)
      copy_words<std::int8_t>(src, out.data(), n);
    else if (h.bytes == 2)
      copy_words<std::int16_t>(src, out.data(), n);
    else
      copy_words<std::int32_t>(src, out.data(), n);
  } else {
    if (h.bytes == 1)
      copy_words<std::uint8_t>(src, out.data(), n);
    else if (h.bytes == 2)
      copy_words<std::uint16_t>(src, out.data(), n);
    else
      copy_words<std::uint32_t>(src, out.data(), n);
  }
  return out;
}

}  // namespace

bool is_inr(const fs::path& path) {
  std::string name = path.filename().string();
  for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  auto ends = [&](const std::string& s) {
    return name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  return ends(".inr") || ends(".inr.gz");
}

ImageInfo read_inr_info(const fs::path& path) {
  const InrHeader h = check(path, false);
  ImageInfo info;
  info.path = path;
  info.grid = h.grid;
  info.component = h.component;
  info.integral = !h.is_float;
  return info;
}

LabelVolume read_inr_labels(const fs::path& path, const ReadOptions& options) {
  const InrHeader h = check(path, true);
  LabelVolume v;
  v.path = path;
  v.grid = h.grid;
  if (!h.is_float && (h.bytes < 4 || h.is_signed)) {
    v.labels = read_voxels<std::int32_t>(path, h);
  } else {  // uint32 and floating-point labels: each must be an int32 value
    v.labels = labels_from_values(path, v.grid, read_voxels<double>(path, h));
  }
  if (options.progress) options.progress(1.0);
  v.table = label_table_beside(path);
  return v;
}

IntensityVolume read_inr_intensities(const fs::path& path, const ReadOptions& options) {
  const InrHeader h = check(path, true);
  IntensityVolume v;
  v.path = path;
  v.grid = h.grid;
  v.values = read_voxels<float>(path, h);
  for (std::size_t n = 0; n < v.values.size(); ++n) {
    if (std::isfinite(v.values[n])) continue;
    if (!options.allow_nonfinite)
      throw Error(FileLoc(path), "a NaN or infinite value at voxel " +
                                     voxel_string(v.grid, static_cast<std::int64_t>(n)));
    ++v.nonfinite;
    v.values[n] = 0;  // as ITK gives them for the other formats (see volume.h)
  }
  if (options.progress) options.progress(1.0);
  return v;
}

}  // namespace fabrica::detail
