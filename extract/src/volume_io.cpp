// The one translation unit of extract/ that includes ITK's image IO.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImageFileReader.h>
#include <itkImageIOFactory.h>
#include <itkImageSeriesReader.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIOFactory.h>
#include <itkNiftiImageIOFactory.h>
#include <itkNrrdImageIOFactory.h>

#include "dicom_seg.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/memory.h"
#include "inr.h"
#include "mask_folder.h"
#include "mgh.h"
#include "nifti_check.h"
#include "quiet_stderr.h"
#include "voxel_values.h"

namespace fabrica {
namespace fs = std::filesystem;
namespace {

void register_io() {
  static std::once_flag once;
  std::call_once(once, [] {
    itk::Object::GlobalWarningDisplayOff();
    itk::NiftiImageIOFactory::RegisterOneFactory();
    itk::NrrdImageIOFactory::RegisterOneFactory();
    itk::MetaImageIOFactory::RegisterOneFactory();
    // Not GDCM: its CanReadFile parses any file it is shown, and a few damaged bytes declaring
    // a 4 GB element make it allocate and clear 4 GB first (found by the volume fuzzer). DICOM
    // is read from a series folder only, with GDCMImageIO named outright.
  });
}

using detail::QuietStderr;

bool is_dicom_folder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// A DICOM Part 10 file: a 128-byte preamble, then "DICM". Fabrica reads DICOM series from their
// folder (the slices of one series are ordered by their positions, which one file cannot do).
void refuse_single_dicom_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[132];
  if (!in.read(head, sizeof head) || std::memcmp(head + 128, "DICM", 4) != 0) return;
  throw Error(FileLoc(path),
              "a single DICOM file: Fabrica reads a DICOM series from the folder that holds it");
}

// A DICOM folder's file names, slices in order; throws when the folder holds no series.
std::vector<std::string> dicom_files(const fs::path& dir) {
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(dir.string());
  const auto& uids = names->GetSeriesUIDs();
  if (uids.empty()) throw Error(FileLoc(dir), "folder holds no DICOM series");
  std::vector<std::string> best;
  for (const auto& uid : uids) {
    auto files = names->GetFileNames(uid);
    if (files.size() > best.size()) best = files;
  }
  return best;
}

struct Header {
  Grid grid;
  itk::IOComponentEnum component = itk::IOComponentEnum::UNKNOWNCOMPONENTTYPE;
  unsigned components = 1;
  itk::MetaDataDictionary dictionary;
  std::optional<NiftiGeometry> nifti;
  // A NIfTI whose geometry ITK 5.2 refuses: its voxels are read from the file itself.
  bool own_nifti = false;
  // A layered segmentation: an integer 4D .seg.nrrd whose list axis ITK reads as `components`
  // values a voxel, one a layer, its segments placed by SegmentN_Layer.
  bool layered = false;
};

// Whether a header's dictionary is a 3D Slicer segmentation's with layers (SegmentN_Layer).
bool has_segment_layers(const itk::MetaDataDictionary& dict) {
  std::string layer;
  return itk::ExposeMetaData<std::string>(dict, "Segment0_Layer", layer);
}

itk::IOComponentEnum nifti_component(const detail::NiftiLayout& l) {
  using C = itk::IOComponentEnum;
  if (!l.integral && l.datatype != 64) return C::FLOAT;
  switch (l.datatype) {
    case 2:
      return C::UCHAR;
    case 256:
      return C::CHAR;
    case 4:
      return C::SHORT;
    case 512:
      return C::USHORT;
    case 8:
      return C::INT;
    case 768:
      return C::UINT;
    case 1024:
      return C::LONGLONG;
    case 1280:
      return C::ULONGLONG;
    case 16:
      return C::FLOAT;
    case 64:
      return C::DOUBLE;
    default:
      return C::UNKNOWNCOMPONENTTYPE;
  }
}

// The grid of an affine voxel-to-RAS transform: its columns' lengths are the spacing, their
// directions the axes (not orthogonal where the transform shears), its last column the origin.
Grid grid_from_affine(const std::array<std::int64_t, 3>& size, const glm::dmat4& m) {
  Grid g;
  g.size = size;
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 column(m[a]);
    g.spacing[a] = glm::length(column);
    g.direction[a] = g.spacing[a] > 0 ? column / g.spacing[a] : column;
  }
  g.origin = glm::dvec3(m[3]);
  return g;
}

// How far apart two transforms put a volume's eight corners, and the largest angle between
// their axes.
void compare_transforms(const std::array<std::int64_t, 3>& size, NiftiGeometry& n) {
  n.offset_mm = 0;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec4 ijk(c & 1 ? double(size[0] - 1) : 0.0, c & 2 ? double(size[1] - 1) : 0.0,
                         c & 4 ? double(size[2] - 1) : 0.0, 1.0);
    n.offset_mm = std::max(n.offset_mm, glm::length(glm::dvec3(n.qform * ijk - n.sform * ijk)));
  }
  n.angle_deg = 0;
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 q(n.qform[a]), s(n.sform[a]);
    const double lq = glm::length(q), ls = glm::length(s);
    if (!(lq > 0) || !(ls > 0)) continue;
    const double cosine = std::clamp(glm::dot(q, s) / (lq * ls), -1.0, 1.0);
    n.angle_deg = std::max(n.angle_deg, std::acos(cosine) * 180.0 / M_PI);
  }
}

// A NIfTI's grid from the transform `options` choose (NiftiTransform), in place of ITK 5.2's,
// which prefers the qform; warns once where both are set and disagree.
void place_nifti(const fs::path& path, const std::array<std::int64_t, 3>& size,
                 const ReadOptions& options, Header& h) {
  const auto t = detail::nifti_transforms(path);
  if (!t) return;
  NiftiGeometry n;
  n.qform_code = t->qform_code;
  n.sform_code = t->sform_code;
  n.qform = t->qform;
  n.sform = t->sform;
  if (n.qform_code > 0 && n.sform_code > 0) compare_transforms(size, n);
  auto missing = [&](const char* which) {
    return Error(FileLoc(path), std::string("transform = \"") + which + "\" asked for, but its " +
                                    which + "_code is 0: the file has no " + which);
  };
  bool sform = false;
  switch (options.transform) {
    case NiftiTransform::qform:
      if (n.qform_code <= 0) throw missing("qform");
      break;
    case NiftiTransform::sform:
      if (n.sform_code <= 0) throw missing("sform");
      sform = true;
      break;
    case NiftiTransform::automatic:
      sform = n.sform_code > 0;
      break;
  }
  if (sform || n.qform_code > 0) {
    n.used = sform ? "sform" : "qform";
    h.grid = grid_from_affine(size, sform ? n.sform : n.qform);
  } else {
    n.used = "pixdim";
  }
  if (n.disagree()) {
    std::ostringstream line;
    line << std::fixed << std::setprecision(1) << "warning: " << path.string()
         << ": the qform and the sform disagree by " << n.offset_mm << " mm and " << n.angle_deg
         << " degrees; using the " << n.used
         << (n.used == "sform" ? " (as nibabel, FSL and ANTs do; transform = \"qform\" takes the "
                                 "other)"
                               : " (asked for)");
    if (options.warning)
      options.warning(line.str());
    else
      std::fprintf(stderr, "%s\n", line.str().c_str());
  }
  h.nifti = n;
}

Grid grid_from_lps(const std::array<std::int64_t, 3>& size, const double spacing[3],
                   const double origin[3], const double direction[3][3]) {
  Grid g;
  g.size = size;
  const glm::dvec3 flip(-1, -1, 1);  // LPS -> RAS
  for (int a = 0; a < 3; ++a) {
    g.spacing[a] = spacing[a];
    g.origin[a] = origin[a] * flip[a];
    for (int r = 0; r < 3; ++r) g.direction[a][r] = direction[r][a] * flip[r];  // column a = axis a
  }
  return g;
}

std::string component_name(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR:
      return "uint8";
    case C::CHAR:
      return "int8";
    case C::USHORT:
      return "uint16";
    case C::SHORT:
      return "int16";
    case C::UINT:
      return "uint32";
    case C::INT:
      return "int32";
    case C::ULONG:
    case C::ULONGLONG:
      return "uint64";
    case C::LONG:
    case C::LONGLONG:
      return "int64";
    case C::FLOAT:
      return "float32";
    case C::DOUBLE:
      return "float64";
    default:
      return itk::ImageIOBase::GetComponentTypeAsString(c);
  }
}

bool component_integral(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  return c != C::FLOAT && c != C::DOUBLE && c != C::UNKNOWNCOMPONENTTYPE;
}

void check_grid(const fs::path& path, const Grid& g) {
  for (int a = 0; a < 3; ++a) {
    if (!(g.spacing[a] > 0) || !std::isfinite(g.spacing[a]))
      throw Error(FileLoc(path), "voxel spacing along axis " + std::to_string(a) +
                                     " is not positive: " + std::to_string(g.spacing[a]));
    if (!std::isfinite(g.origin[a])) throw Error(FileLoc(path), "origin is not finite");
  }
  if (std::abs(glm::determinant(g.direction)) < 1e-6)
    throw Error(FileLoc(path), "direction matrix is singular");
}

// True when a MetaImage slice pattern ("slice%03d.raw 1 10 1": file name, first, last, step)
// is safe for ITK 5.2's MetaIO, which passes the name to snprintf as the format and loops from
// first to last by step: one %d (flags and width allowed) and "%%" only, and a step of 1 or more
// over at most a million slices.
bool safe_slice_pattern(std::string_view value, std::string& why) {
  std::istringstream words{std::string(value)};
  std::string name, rest;
  long long first = 0, last = 0, step = 0;
  if (!(words >> name >> first >> last >> step) || (words >> rest)) {
    why = "a slice pattern that is not 'NAME FIRST LAST STEP'";
    return false;
  }
  int conversions = 0;
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (name[i] != '%') continue;
    if (i + 1 < name.size() && name[i + 1] == '%') {
      ++i;
      continue;
    }
    ++i;
    while (i < name.size() && std::strchr("-+ 0#", name[i])) ++i;
    for (int digits = 0; i < name.size() && std::isdigit(static_cast<unsigned char>(name[i])); ++i)
      if (++digits > 2) {
        why = "a slice pattern with a width over 99";
        return false;
      }
    if (i >= name.size() || name[i] != 'd' || ++conversions > 1) {
      why = "a slice pattern with a conversion other than one %d";
      return false;
    }
  }
  if (step < 1 || first > last || (last - first) / step >= 1000000) {
    why =
        "a slice pattern that does not step by 1 or more from FIRST up to LAST (a million at most)";
    return false;
  }
  return true;
}

// ITK 5.2's MetaIO reads a MetaImage header with fixed buffers and few checks: a key of more
// than 254 characters overflows one (an abort), a huge NDims makes it read for ever, and the
// ElementDataFile slice pattern becomes a printf format. Its reader takes a key up to '=' or ':'
// wherever a line starts, skips keys it does not know and looks for a value past line ends, so
// in a damaged header where it finds a field cannot be told from the lines. Every line up to
// ElementDataFile (the last field) must therefore be a plain "Key = value" line, in which case
// MetaIO reads the same fields: a key of at most 64 letters, digits and '_', '=' or ':', and a
// value without control characters (UTF-8 passes), not empty, of at most 255 bytes. Blank lines
// pass.
// A count of bytes as a whole number, for a message.
std::string whole(long double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(0) << v;
  return s.str();
}

// A header's detached data file, if it exists, must be a regular file: a FIFO or a device would
// be read for ever, or as zeros. The error names the header and the line that names the file
// (a missing one ITK reports, naming the header too).
void check_data_file(const fs::path& header, int line, const fs::path& data) {
  std::error_code ec;
  const fs::file_status st = fs::status(data, ec);
  if (!fs::exists(st) || st.type() == fs::file_type::regular) return;
  throw Error(FileLoc(header, line), "its data file " + data.string() + " is not a regular file");
}

// Whether the data a MetaImage's header declares is there (checked from its fields, before ITK
// allocates for it): raw data must be whole, and compressed data can at most be the deflate
// format's 1032 times its size, and as long as CompressedDataSize says. ITK reads a short raw
// file or a cut zlib stream as zeros without a word. `at` is where LOCAL data begins; a
// detached file (ElementDataFile NAME) is checked the same way, beside the header.
void check_metaimage_data(const fs::path& path, int line,
                          const std::map<std::string, std::string>& fields,
                          const std::string& data_file, std::uintmax_t at) {
  if (data_file == "LIST" || data_file.find('%') != std::string::npos) return;  // slices
  auto field = [&](const char* k) {
    const auto it = fields.find(k);
    return it == fields.end() ? std::string() : it->second;
  };
  static const std::map<std::string, int> kBytes = {
      {"MET_CHAR", 1},      {"MET_UCHAR", 1},      {"MET_SHORT", 2}, {"MET_USHORT", 2},
      {"MET_INT", 4},       {"MET_UINT", 4},       {"MET_LONG", 4},  {"MET_ULONG", 4},
      {"MET_LONG_LONG", 8}, {"MET_ULONG_LONG", 8}, {"MET_FLOAT", 4}, {"MET_DOUBLE", 8}};
  const auto type = kBytes.find(field("ElementType"));
  if (type == kBytes.end()) return;  // ITK says what is wrong with it
  long double bytes = type->second;
  {
    std::istringstream dims(field("DimSize"));
    long double d = 0;
    int axes = 0;
    while (dims >> d) bytes *= d, ++axes;
    // Larger than memory: read_header() says so, with the count.
    if (axes == 0 || !(bytes > 0) || bytes / type->second > max_voxels()) return;
    const std::string channels = field("ElementNumberOfChannels");
    if (!channels.empty()) bytes *= std::max(1.0L, std::strtold(channels.c_str(), nullptr));
  }
  fs::path data = path;
  if (data_file != "LOCAL") {
    data = fs::path(data_file).is_absolute() ? fs::path(data_file) : path.parent_path() / data_file;
    check_data_file(path, line, data);
    at = 0;
  }
  if (const std::string skip = field("HeaderSize"); !skip.empty() && skip != "-1")
    at += static_cast<std::uintmax_t>(std::clamp(std::strtold(skip.c_str(), nullptr), 0.0L, 1e18L));
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(data, ec);
  if (ec) return;  // ITK names the missing file
  const long double held = size > at ? static_cast<long double>(size - at) : 0.0L;
  const std::string compressed = field("CompressedData");
  // Named at the header's line; a detached file by its name too.
  const FileLoc where(path, line);
  const std::string in = data_file == "LOCAL" ? "" : " (in " + data.string() + ")";
  if (compressed == "True" || compressed == "true") {
    const std::string declared = field("CompressedDataSize");
    if (!declared.empty() && std::strtold(declared.c_str(), nullptr) > held)
      throw Error(where, "the compressed data is cut short: " + whole(held) + " bytes of the " +
                             declared + " CompressedDataSize declares" + in);
    if (bytes > 1032 * held)
      throw Error(where, "the header declares " + whole(bytes) + " bytes of voxels, more than " +
                             whole(held) + " compressed bytes can hold" + in);
  } else if (bytes > held) {
    throw Error(where, "the data is cut short: " + whole(held) + " bytes of the " + whole(bytes) +
                           " the header declares" + in);
  }
}

// The same for an NRRD file (.nrrd, or a detached .nhdr): its sizes, type and encoding against
// the data that follows the header's blank line, or its "data file". Text and bzip2 data, skips
// and lists of data files are left to ITK.
void check_nrrd_data(const fs::path& path) {
  std::string e = path.extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (e != ".nrrd" && e != ".nhdr") return;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("NRRD", 0) != 0) return;  // ITK says what is wrong
  std::map<std::string, std::string> fields;
  int n = 1, data_line = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;  // the header ends; attached data follows
    if (line[0] == '#' || line.size() > 4096) continue;
    const auto colon = line.find(": ");
    if (colon == std::string::npos) continue;  // a key:=value pair, or not NRRD: ITK's business
    std::string key = line.substr(0, colon);
    for (auto& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (key == "datafile") key = "data file";
    if (key == "data file") data_line = n;
    fields[key] = line.substr(colon + 2);
  }
  auto field = [&](const char* k) {
    const auto it = fields.find(k);
    return it == fields.end() ? std::string() : it->second;
  };
  if (!field("byte skip").empty() || !field("line skip").empty()) return;
  static const std::map<std::string, int> kBytes = {{"signed char", 1},
                                                    {"int8", 1},
                                                    {"int8_t", 1},
                                                    {"uchar", 1},
                                                    {"unsigned char", 1},
                                                    {"uint8", 1},
                                                    {"uint8_t", 1},
                                                    {"short", 2},
                                                    {"short int", 2},
                                                    {"signed short", 2},
                                                    {"signed short int", 2},
                                                    {"int16", 2},
                                                    {"int16_t", 2},
                                                    {"ushort", 2},
                                                    {"unsigned short", 2},
                                                    {"unsigned short int", 2},
                                                    {"uint16", 2},
                                                    {"uint16_t", 2},
                                                    {"int", 4},
                                                    {"signed int", 4},
                                                    {"int32", 4},
                                                    {"int32_t", 4},
                                                    {"uint", 4},
                                                    {"unsigned int", 4},
                                                    {"uint32", 4},
                                                    {"uint32_t", 4},
                                                    {"longlong", 8},
                                                    {"long long", 8},
                                                    {"long long int", 8},
                                                    {"int64", 8},
                                                    {"int64_t", 8},
                                                    {"ulonglong", 8},
                                                    {"unsigned long long", 8},
                                                    {"uint64", 8},
                                                    {"uint64_t", 8},
                                                    {"float", 4},
                                                    {"double", 8}};
  const auto type = kBytes.find(field("type"));
  if (type == kBytes.end()) return;
  long double bytes = type->second;
  {
    std::istringstream sizes(field("sizes"));
    long double d = 0;
    int axes = 0;
    while (sizes >> d) bytes *= d, ++axes;
    if (axes == 0 || !(bytes > 0) || bytes / type->second > max_voxels()) return;
  }
  const std::string encoding = field("encoding");
  const bool gzip = encoding == "gz" || encoding == "gzip";
  if (encoding == "hex")
    bytes *= 2;
  else if (encoding != "raw" && !gzip)
    return;
  fs::path data = path;
  std::uintmax_t at = 0;
  const std::string file = field("data file");
  if (!file.empty()) {
    if (file.find(' ') != std::string::npos || file == "LIST" ||
        file.find('%') != std::string::npos)
      return;  // a list or a pattern of files
    data = fs::path(file).is_absolute() ? fs::path(file) : path.parent_path() / file;
    check_data_file(path, data_line, data);
  } else {
    const auto pos = in.tellg();
    if (pos < 0) return;
    at = static_cast<std::uintmax_t>(pos);
  }
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(data, ec);
  if (ec) return;
  const long double held = size > at ? static_cast<long double>(size - at) : 0.0L;
  const FileLoc where = file.empty() ? FileLoc(path) : FileLoc(path, data_line);
  if (gzip && bytes > 1032 * held)
    throw Error(where, "the header declares " + whole(bytes) + " bytes of voxels, more than " +
                           whole(held) + " gzip-compressed bytes can hold");
  if (!gzip && bytes > held)
    throw Error(where, "the data is cut short: " + whole(held) + " bytes of the " + whole(bytes) +
                           " the header declares");
}

void check_metaimage_header(const fs::path& path) {
  std::map<std::string, std::string> fields;  // the header's, up to ElementDataFile
  std::string e = path.extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (e != ".mha" && e != ".mhd") return;
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // ITK says why
  std::string line;
  for (int n = 1;; ++n) {
    line.clear();
    int c;
    while ((c = in.get()) != EOF && c != '\n')
      if (line.size() < 1024) line += static_cast<char>(c);
    if (c == EOF && line.empty())
      throw Error(FileLoc(path, n), "the MetaImage header ends before its ElementDataFile line");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto bad = [&](const std::string& why) {
      return Error(FileLoc(path, n), "not a MetaImage header line (" + why + ")");
    };
    if (line.size() > 300) throw bad("over 300 characters");
    std::size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos) continue;
    const std::size_t key_begin = i;
    while (i < line.size() && (std::isalnum(static_cast<unsigned char>(line[i])) || line[i] == '_'))
      ++i;
    const std::string key = line.substr(key_begin, i - key_begin);
    if (key.empty() || !std::isalpha(static_cast<unsigned char>(key[0])) || key.size() > 64)
      throw bad("a key is a letter then up to 63 letters, digits or '_'");
    i = line.find_first_not_of(" \t", i);
    if (i == std::string::npos || (line[i] != '=' && line[i] != ':'))
      throw bad("no '=' after " + key);
    for (std::size_t j = i + 1; j < line.size(); ++j)
      if (static_cast<unsigned char>(line[j]) < 0x20 && line[j] != '\t')
        throw bad("a control character in the value of " + key);
    i = line.find_first_not_of("=: \t", i);
    if (i == std::string::npos) throw bad(key + " has no value");
    std::string value = line.substr(i);
    value.erase(value.find_last_not_of(" \t") + 1);
    if (value.size() > 255) throw bad("the value of " + key + " is over 255 characters");
    if (key == "NDims") {
      // MetaIO reads that many numbers for each of DimSize, ElementSpacing, ...
      const bool digit = value.size() == 1 && value[0] >= '1' && value[0] <= '9';
      if (!digit && value != "10")
        throw Error(FileLoc(path, n), "NDims must be 1 to 10, not " + value.substr(0, 40));
    } else if (key == "ElementDataFile") {
      std::string why;
      if (value.find('%') != std::string::npos && !safe_slice_pattern(value, why))
        throw Error(FileLoc(path, n), "ElementDataFile holds " + why + ": " + value.substr(0, 60));
      // The header's last field: the data (or a list of files) follows.
      check_metaimage_data(path, n, fields, value, static_cast<std::uintmax_t>(in.tellg()));
      return;
    } else {
      fields[key] = value;
    }
  }
}

Header read_header(const fs::path& path, const ReadOptions& options) {
  register_io();
  check_input_file(path, /*folder=*/true);
  Header h;
  std::size_t dims = 0;
  std::vector<std::int64_t> sizes;
  double spacing[3] = {1, 1, 1}, origin[3] = {0, 0, 0},
         direction[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  detail::check_nifti_header(path);
  check_metaimage_header(path);
  check_nrrd_data(path);
  if (!is_dicom_folder(path)) refuse_single_dicom_file(path);
  try {
    QuietStderr quiet;
    itk::ImageIOBase::Pointer io;
    if (is_dicom_folder(path)) {
      auto files = dicom_files(path);
      auto reader = itk::ImageSeriesReader<itk::Image<float, 3>>::New();
      auto gdcm = itk::GDCMImageIO::New();
      reader->SetImageIO(gdcm);
      reader->SetFileNames(files);
      reader->UpdateOutputInformation();
      auto* out = reader->GetOutput();
      auto region = out->GetLargestPossibleRegion().GetSize();
      dims = 3;
      for (int a = 0; a < 3; ++a) {
        sizes.push_back(static_cast<std::int64_t>(region[a]));
        spacing[a] = out->GetSpacing()[a];
        origin[a] = out->GetOrigin()[a];
        for (int r = 0; r < 3; ++r) direction[r][a] = out->GetDirection()[r][a];
      }
      h.component = gdcm->GetComponentType();
      h.components = gdcm->GetNumberOfComponents();
      h.dictionary = gdcm->GetMetaDataDictionary();
    } else {
      io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
      if (!io)
        throw Error(FileLoc(path),
                    "not an image file Fabrica can read (NIfTI, NRRD, MetaImage, INRIMAGE, MGH, "
                    "DICOM folder)");
      io->SetFileName(path.string());
      try {
        io->ReadImageInformation();
      } catch (const itk::ExceptionObject& e) {
        // ITK 5.2 refuses a sheared sform, and a rotated one whose float rows miss its
        // orthonormality test: Fabrica places such a file from its header (place_nifti()).
        const auto layout = detail::nifti_layout(path);
        if (!layout || std::string(e.GetDescription()).find("orthonormal") == std::string::npos)
          throw;
        const auto n = static_cast<std::size_t>(std::clamp<std::int64_t>(layout->dims[0], 1, 7));
        for (std::size_t a = 1; a <= n; ++a) sizes.push_back(layout->dims[a]);
        dims = n;
        h.component = nifti_component(*layout);
        if (h.component == itk::IOComponentEnum::UNKNOWNCOMPONENTTYPE)
          throw Error(FileLoc(path), "NIfTI datatype " + std::to_string(layout->datatype) +
                                         " is not a scalar Fabrica reads");
        h.own_nifti = true;
        io = nullptr;
      }
    }
    if (io) {
      dims = io->GetNumberOfDimensions();
      for (std::size_t a = 0; a < dims; ++a)
        sizes.push_back(static_cast<std::int64_t>(io->GetDimensions(a)));
      for (std::size_t a = 0; a < std::min<std::size_t>(dims, 3); ++a) {
        spacing[a] = io->GetSpacing(a);
        origin[a] = io->GetOrigin(a);
        auto d = io->GetDirection(a);
        for (std::size_t r = 0; r < std::min<std::size_t>(d.size(), 3); ++r) direction[r][a] = d[r];
      }
      h.component = io->GetComponentType();
      h.components = io->GetNumberOfComponents();
      h.dictionary = io->GetMetaDataDictionary();
    }
  } catch (const itk::ExceptionObject& e) {
    throw Error(FileLoc(path), "cannot read image header: " + std::string(e.GetDescription()));
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // ITK's readers let the standard library's exceptions out on some malformed headers.
    throw Error(FileLoc(path), "cannot read image header: " + one_line(e.what()));
  }
  // Trailing axes of length 1 (a 4D file with one time point) are not extra dimensions.
  while (sizes.size() > 3 && sizes.back() == 1) sizes.pop_back();
  if (sizes.size() > 3) {
    std::ostringstream s;
    s << sizes.size() << "D image (";
    for (std::size_t a = 0; a < sizes.size(); ++a) s << (a ? " x " : "") << sizes[a];
    s << "); Fabrica needs a 3D volume";
    throw Error(FileLoc(path), s.str());
  }
  if (sizes.size() == 3 && std::count(sizes.begin(), sizes.end(), 1) >= 2) {
    std::ostringstream s;
    s << "image of " << sizes[0] << " x " << sizes[1] << " x " << sizes[2]
      << " voxels, one voxel thick along two axes or all three; Fabrica needs a 3D volume";
    throw Error(FileLoc(path), s.str());
  }
  if (sizes.size() < 3 || std::count(sizes.begin(), sizes.end(), 1) > 0) {
    std::ostringstream s;
    s << "2D image (";
    for (std::size_t a = 0; a < sizes.size(); ++a) s << (a ? " x " : "") << sizes[a];
    s << "); Fabrica needs a 3D volume";
    throw Error(FileLoc(path), s.str());
  }
  std::array<std::int64_t, 3> size{sizes[0], sizes[1], sizes[2]};
  for (auto s : size)
    if (s <= 0) throw Error(FileLoc(path), "image has an empty axis");
  h.layered =
      h.components > 1 && component_integral(h.component) && has_segment_layers(h.dictionary);
  // Multiply in long double: a corrupt header must not overflow the check itself (a layered
  // segmentation holds a label map a layer, and while it is split into them, two).
  long double voxels = static_cast<long double>(size[0]) * size[1] * size[2] *
                       (h.layered ? 2.0L * h.components : 1.0L);
  if (voxels > static_cast<long double>(max_voxels())) {
    std::ostringstream s;
    s << "header claims " << size[0] << " x " << size[1] << " x " << size[2] << " = " << std::fixed
      << std::setprecision(0) << voxels << " voxels, more than this machine can hold ("
      << max_voxels() << ")";
    throw Error(FileLoc(path), s.str());
  }
  h.grid = grid_from_lps(size, spacing, origin, direction);
  if (!is_dicom_folder(path)) place_nifti(path, size, options, h);
  check_grid(path, h.grid);
  if (h.components != 1 && !h.layered)
    throw Error(FileLoc(path), "image has " + std::to_string(h.components) +
                                   " components per voxel; Fabrica needs a scalar volume");
  if (h.layered && h.components >= static_cast<unsigned>(INT32_MAX / kLayerStride))
    throw Error(FileLoc(path), "a segmentation of " + std::to_string(h.components) +
                                   " layers, more than Fabrica numbers");
  return h;
}

// Converts n values of an ITK component type to Pixel.
template <class Pixel, class From>
void convert(const void* src, Pixel* dst, std::size_t n) {
  const From* s = static_cast<const From*>(src);
  for (std::size_t i = 0; i < n; ++i) dst[i] = static_cast<Pixel>(s[i]);
}

// Reads a file's voxels with its ImageIO, in file order (what ImageFileReader gives too).
template <class Pixel>
std::vector<Pixel> read_through_io(const fs::path& path, const Grid& grid,
                                   unsigned components = 1) {
  itk::ImageIOBase::Pointer io =
      itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
  if (!io) throw Error(FileLoc(path), "not an image file Fabrica can read");
  io->SetFileName(path.string());
  io->ReadImageInformation();
  itk::ImageIORegion region(io->GetNumberOfDimensions());
  for (unsigned a = 0; a < io->GetNumberOfDimensions(); ++a) {
    region.SetIndex(a, 0);
    region.SetSize(a, io->GetDimensions(a));
  }
  io->SetIORegion(region);
  const std::size_t voxels = static_cast<std::size_t>(grid.voxels()), n = voxels * components;
  if (static_cast<std::size_t>(io->GetImageSizeInPixels()) != voxels ||
      io->GetNumberOfComponents() != components)
    throw Error(FileLoc(path), "voxel data does not match the header's size");
  std::vector<Pixel> out = detail::huge_vector<Pixel>(n);
  using C = itk::IOComponentEnum;
  const C c = io->GetComponentType();
  if (itk::ImageIOBase::MapPixelType<Pixel>::CType == c) {
    io->Read(out.data());
    return out;
  }
  std::vector<unsigned char> raw = detail::huge_vector<unsigned char>(n * io->GetComponentSize());
  io->Read(raw.data());
  switch (c) {
    case C::UCHAR:
      convert<Pixel, std::uint8_t>(raw.data(), out.data(), n);
      break;
    case C::CHAR:
      convert<Pixel, std::int8_t>(raw.data(), out.data(), n);
      break;
    case C::USHORT:
      convert<Pixel, std::uint16_t>(raw.data(), out.data(), n);
      break;
    case C::SHORT:
      convert<Pixel, std::int16_t>(raw.data(), out.data(), n);
      break;
    case C::UINT:
      convert<Pixel, std::uint32_t>(raw.data(), out.data(), n);
      break;
    case C::INT:
      convert<Pixel, std::int32_t>(raw.data(), out.data(), n);
      break;
    case C::ULONG:
    case C::ULONGLONG:
      convert<Pixel, std::uint64_t>(raw.data(), out.data(), n);
      break;
    case C::LONG:
    case C::LONGLONG:
      convert<Pixel, std::int64_t>(raw.data(), out.data(), n);
      break;
    case C::FLOAT:
      convert<Pixel, float>(raw.data(), out.data(), n);
      break;
    case C::DOUBLE:
      convert<Pixel, double>(raw.data(), out.data(), n);
      break;
    default:
      throw Error(FileLoc(path), "unsupported voxel type " + component_name(c));
  }
  return out;
}

template <class Pixel>
std::vector<Pixel> read_voxels(const fs::path& path, const Grid& grid, const ReadOptions& options,
                               std::int64_t* nonfinite = nullptr) {
  const detail::NonFinite mode =
      options.allow_nonfinite ? detail::NonFinite::count : detail::NonFinite::reject;
  auto watch = [&](const itk::ProcessObject* reader) {
    if (options.progress)
      reader->AddObserver(itk::ProgressEvent(), [&options, reader](const itk::EventObject&) {
        options.progress(reader->GetProgress());
      });
  };
  using Image = itk::Image<Pixel, 3>;
  typename Image::Pointer image;
  try {
    QuietStderr quiet;
    if (is_dicom_folder(path)) {
      auto reader = itk::ImageSeriesReader<Image>::New();
      reader->SetImageIO(itk::GDCMImageIO::New());
      reader->SetFileNames(dicom_files(path));
      watch(reader);
      reader->Update();
      image = reader->GetOutput();
    } else {
      // The ImageIO straight into our own buffer: ITK's reader pipeline would allocate,
      // convert and copy the volume twice more. A single-file NIfTI through Fabrica's own
      // reader, streamed into that buffer: ITK 5.2's NiftiImageIO reads the whole volume into
      // a buffer of its own first and copies it out, twice the memory at its peak.
      detail::check_nifti_size(path);
      std::vector<Pixel> out = detail::nifti_layout(path)
                                   ? detail::read_nifti_voxels<Pixel>(path, grid.voxels())
                                   : read_through_io<Pixel>(path, grid);
      // ITK 5.2 hides short NIfTI data and NaN voxels; see nifti_check.h.
      const std::int64_t bad = detail::check_nifti_data(path, mode);
      if (nonfinite) *nonfinite = bad;
      if (options.progress) options.progress(1.0);
      return out;
    }
  } catch (const itk::MemoryAllocationError&) {
    throw Error(FileLoc(path),
                "out of memory reading " + std::to_string(grid.voxels()) + " voxels");
  } catch (const itk::ExceptionObject& e) {
    std::string why = one_line(e.GetDescription());
    throw Error(FileLoc(path), "cannot read voxels (file truncated or corrupt?): " + why);
  } catch (const std::bad_alloc&) {
    throw Error(FileLoc(path),
                "out of memory reading " + std::to_string(grid.voxels()) + " voxels");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // MetaIO, for one, throws std::length_error on a malformed ElementDataFile pattern.
    throw Error(FileLoc(path), "cannot read voxels (file corrupt?): " + one_line(e.what()));
  }
  auto region = image->GetLargestPossibleRegion().GetSize();
  if (static_cast<std::int64_t>(region[0]) != grid.size[0] ||
      static_cast<std::int64_t>(region[1]) != grid.size[1] ||
      static_cast<std::int64_t>(region[2]) != grid.size[2])
    throw Error(FileLoc(path), "voxel data does not match the header's size");
  // Only a DICOM series gets here: no NIfTI checks apply.
  const Pixel* data = image->GetBufferPointer();
  return std::vector<Pixel>(data, data + grid.voxels());
}

// 3D Slicer's .seg.nrrd names its segments in the header: SegmentN_Name, SegmentN_LabelValue,
// and in a layered file SegmentN_Layer, its label then layer * kLayerStride + value.
std::optional<LabelTable> segment_names(const fs::path& path, const itk::MetaDataDictionary& dict,
                                        unsigned layers = 0) {
  LabelTable table;
  table.source = path;
  for (int n = 0;; ++n) {
    std::string prefix = "Segment" + std::to_string(n) + "_";
    std::string name, value;
    if (!itk::ExposeMetaData<std::string>(dict, prefix + "Name", name)) break;
    if (!itk::ExposeMetaData<std::string>(dict, prefix + "LabelValue", value))
      value = std::to_string(n + 1);
    std::int64_t label = 0;
    try {
      label = std::stoll(value);
    } catch (const std::exception&) {
      throw Error(FileLoc(path), prefix + "LabelValue is not a number: '" + value + "'");
    }
    if (layers > 0) {
      std::string text;
      long long layer = -1;  // a segment of a layered file must say its layer
      if (itk::ExposeMetaData<std::string>(dict, prefix + "Layer", text)) {
        try {
          std::size_t used = 0;
          layer = std::stoll(text, &used);
          if (used != text.size()) layer = -1;
        } catch (const std::exception&) {
          layer = -1;
        }
      }
      if (text.empty())
        throw Error(FileLoc(path),
                    prefix + "Layer is missing in a file of " + std::to_string(layers) + " layers");
      if (layer < 0 || layer >= static_cast<long long>(layers))
        throw Error(FileLoc(path), prefix + "Layer is not one of the file's " +
                                       std::to_string(layers) + " layers: '" + text.substr(0, 40) +
                                       "'");
      if (label <= 0 || label >= kLayerStride)
        throw Error(FileLoc(path), prefix + "LabelValue " + value + " is not in 1 .. " +
                                       std::to_string(kLayerStride - 1) + " in a layered file");
      label += layer * kLayerStride;
    }
    table.names[label] = name;
    // SegmentN_Color: "r g b", each 0 to 1.
    std::string colour;
    if (itk::ExposeMetaData<std::string>(dict, prefix + "Color", colour)) {
      std::istringstream in(colour);
      std::array<double, 3> rgb{};
      if (!(in >> rgb[0] >> rgb[1] >> rgb[2]) ||
          std::any_of(rgb.begin(), rgb.end(), [](double c) { return !(c >= 0 && c <= 1); }))
        throw Error(FileLoc(path), prefix + "Color is not three numbers from 0 to 1: '" +
                                       colour.substr(0, 40) + "'");
      for (int k = 0; k < 3; ++k)
        table.colours[label][k] = static_cast<std::uint8_t>(std::lround(rgb[k] * 255));
    }
  }
  if (table.names.empty()) return std::nullopt;
  return table;
}

// A layered segmentation's label maps, one a layer (the file's list axis, which ITK reads as
// the components of a voxel), layer k's value v numbered k * kLayerStride + v.
std::vector<std::vector<std::int32_t>> read_layers(const fs::path& path, const Grid& grid,
                                                   const Header& h) {
  using C = itk::IOComponentEnum;
  const C c = h.component;
  if (!(c == C::UCHAR || c == C::CHAR || c == C::USHORT || c == C::SHORT || c == C::INT))
    throw Error(FileLoc(path), "a layered segmentation of " + component_name(c) +
                                   " voxels; Fabrica reads 8, 16 "
                                   "and 32-bit integer layers");
  std::vector<std::int32_t> raw;
  try {
    QuietStderr quiet;
    raw = read_through_io<std::int32_t>(path, grid, h.components);
  } catch (const itk::ExceptionObject& e) {
    throw Error(FileLoc(path),
                "cannot read voxels (file truncated or corrupt?): " + one_line(e.GetDescription()));
  } catch (const std::bad_alloc&) {
    throw Error(FileLoc(path), "out of memory reading " + std::to_string(grid.voxels()) +
                                   " voxels of " + std::to_string(h.components) + " layers");
  }
  const std::size_t n = static_cast<std::size_t>(grid.voxels()), layers = h.components;
  std::vector<std::vector<std::int32_t>> out(layers);
  for (std::size_t k = 0; k < layers; ++k) {
    out[k] = detail::huge_vector<std::int32_t>(n);
    const std::int32_t base = static_cast<std::int32_t>(k) * kLayerStride;
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t value = raw[i * layers + k];
      if (value < 0 || value >= kLayerStride)
        throw Error(FileLoc(path),
                    "value " + std::to_string(value) + " in layer " + std::to_string(k) +
                        " at voxel " + detail::voxel_string(grid, static_cast<std::int64_t>(i)) +
                        " is not a segment's (0 .. " + std::to_string(kLayerStride - 1) + ")");
      out[k][i] = value ? base + value : 0;
    }
  }
  return out;
}

}  // namespace

std::int64_t max_voxels() {
  long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  std::int64_t memory =
      (pages > 0 && page > 0) ? static_cast<std::int64_t>(pages) * page : (std::int64_t{8} << 30);
  // A label voxel takes 4 bytes in Fabrica and up to 8 while ITK converts it: keep to a third.
  return memory / 24;
}

std::optional<NiftiTransform> parse_nifti_transform(const std::string& name) {
  if (name == "auto") return NiftiTransform::automatic;
  if (name == "qform") return NiftiTransform::qform;
  if (name == "sform") return NiftiTransform::sform;
  return std::nullopt;
}

std::string to_string(NiftiTransform t) {
  return t == NiftiTransform::qform ? "qform" : t == NiftiTransform::sform ? "sform" : "auto";
}

bool NiftiGeometry::disagree() const {
  return qform_code > 0 && sform_code > 0 && (offset_mm > 0.1 || angle_deg > 0.1);
}

ImageInfo read_image_info(const fs::path& path, const ReadOptions& options) {
  if (detail::is_inr(path)) return detail::read_inr_info(path);
  if (detail::is_mgh(path)) return detail::read_mgh_info(path);
  if (const auto seg = detail::dicom_seg(path)) {
    ImageInfo info = detail::read_dicom_seg_info(*seg);
    info.path = path;
    return info;
  }
  if (const auto masks = detail::mask_files(path); !masks.empty()) {
    ImageInfo info = read_image_info(masks.front(), options);
    info.path = path;
    info.integral = true;
    return info;
  }
  Header h = read_header(path, options);
  ImageInfo info;
  info.path = path;
  info.grid = h.grid;
  info.component = component_name(h.component);
  info.components = static_cast<int>(h.components);
  info.layers = h.layered ? static_cast<int>(h.components) : 0;
  info.integral = component_integral(h.component);
  info.nifti = h.nifti;
  return info;
}

LabelVolume read_label_volume(const fs::path& path, const ReadOptions& options) {
  if (detail::is_inr(path)) return detail::read_inr_labels(path, options);
  if (detail::is_mgh(path)) return detail::read_mgh_labels(path, options);
  // A DICOM SEG, or a folder holding one beside the series it segments: the SEG's segments.
  if (const auto seg = detail::dicom_seg(path)) return detail::read_dicom_seg_labels(*seg, options);
  if (const auto masks = detail::mask_files(path); !masks.empty())
    return detail::read_mask_folder(path, masks, options, &read_label_volume);
  Header h = read_header(path, options);
  LabelVolume v;
  v.path = path;
  v.grid = h.grid;
  using C = itk::IOComponentEnum;
  const C c = h.component;
  if (h.own_nifti) {
    detail::check_nifti_size(path);
    v.labels = detail::labels_from_values(path, v.grid,
                                          detail::read_nifti_voxels<double>(path, v.grid.voxels()));
    if (options.progress) options.progress(1.0);
  } else if (h.layered) {
    v.layers = read_layers(path, v.grid, h);
    v.labels = detail::lowest_layer_labels(v.layers, static_cast<std::size_t>(v.grid.voxels()));
    if (options.progress) options.progress(1.0);
  } else if (c == C::UCHAR || c == C::CHAR || c == C::USHORT || c == C::SHORT || c == C::INT) {
    v.labels = read_voxels<std::int32_t>(path, v.grid, options);
  } else {
    // Wide or floating-point labels: read exactly, then check that each is an int32 value.
    v.labels = detail::labels_from_values(path, v.grid, read_voxels<double>(path, v.grid, options));
  }
  v.table = segment_names(path, h.dictionary, h.layered ? h.components : 0);
  // A multi-label NIfTI's own names (TotalSegmentator's header extension), else a table beside.
  for (const auto& [code, data] : detail::nifti_extensions(path))
    if (!v.table && (code == 0 || code == 30)) v.table = caret_label_table(data, path);
  if (!v.table) v.table = label_table_beside(path);
  return v;
}

IntensityVolume read_intensity_volume(const fs::path& path, const ReadOptions& options) {
  if (detail::is_inr(path)) return detail::read_inr_intensities(path, options);
  if (detail::is_mgh(path)) return detail::read_mgh_intensities(path, options);
  // A folder holding a SEG and its series gives the series' intensities; the SEG alone has none.
  std::error_code ec;
  if (!fs::is_directory(path, ec) && detail::dicom_seg(path))
    throw Error(FileLoc(path), "a DICOM SEG holds segments, not intensities: select them by label");
  if (!detail::mask_files(path).empty())
    throw Error(FileLoc(path),
                "a folder of masks holds structures, not intensities: select them "
                "by label (their file names)");
  Header h = read_header(path, options);
  if (h.layered)
    throw Error(FileLoc(path), "a layered segmentation (" + std::to_string(h.components) +
                                   " layers) holds segments, not intensities: select them by "
                                   "label");
  IntensityVolume v;
  v.path = path;
  v.grid = h.grid;
  if (h.own_nifti) {
    detail::check_nifti_size(path);
    v.values = detail::read_nifti_voxels<float>(path, v.grid.voxels());
    v.nonfinite = detail::check_nifti_data(
        path, options.allow_nonfinite ? detail::NonFinite::count : detail::NonFinite::reject);
    if (options.progress) options.progress(1.0);
  } else {
    v.values = read_voxels<float>(path, v.grid, options, &v.nonfinite);
  }
  return v;
}

}  // namespace fabrica
