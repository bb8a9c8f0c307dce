#include "nifti_check.h"

#include <nifti1_io.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "fabrica/illustrate/errors.h"

namespace fabrica::detail {
namespace {

template <class T>
T swapped(T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(&v, b, sizeof v);
  return v;
}

template <class T>
T field(const unsigned char* h, std::size_t offset, bool swap) {
  T v;
  std::memcpy(&v, h + offset, sizeof v);
  return swap ? swapped(v) : v;
}

struct GzFile {
  gzFile f = nullptr;
  explicit GzFile(const std::filesystem::path& p) : f(gzopen(p.c_str(), "rb")) {}
  ~GzFile() {
    if (f) gzclose(f);
  }
};

// The first bytes of a single-file NIfTI (.nii or .nii.gz), if the file is one and holds a
// whole NIfTI-1 header. ITK 5.2's bundled niftilib reads NIfTI-1 only, and reads any header
// under a NIfTI name as one whatever its sizeof_hdr and magic say (a fuzzer's file with
// sizeof_hdr 540 and "n+1" at 344 was): its byte order from dim[0] (1 to 7 as it stands or
// swapped), or from sizeof_hdr when dim[0] is 0, as niftilib's need_nhdr_swap() decides.
struct Head {
  unsigned char bytes[540] = {};
  bool two = false;  // a NIfTI-2 header: sizeof_hdr 540 and the magic "n+2" or "ni2" at 4
  bool swap = false, gz = false;
};
std::optional<Head> read_head(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  auto ends = [&](const char* s) {
    std::size_t n = std::strlen(s);
    return name.size() >= n && name.compare(name.size() - n, n, s) == 0;
  };
  if (!ends(".nii") && !ends(".nii.gz")) return std::nullopt;
  GzFile file(path);
  if (!file.f) return std::nullopt;
  Head head;
  const int got = gzread(file.f, head.bytes, sizeof head.bytes);
  if (got < 348) return std::nullopt;  // ITK will say the file is short
  const std::int32_t size = field<std::int32_t>(head.bytes, 0, false);
  const unsigned char* m = head.bytes + 4;
  head.two = (size == 540 || swapped(size) == 540) && m[0] == 'n' && (m[1] == '+' || m[1] == 'i') &&
             m[2] == '2';
  const std::int16_t d0 = field<std::int16_t>(head.bytes, 40, false);
  if (d0 != 0)
    head.swap = !(d0 >= 1 && d0 <= 7) && swapped(d0) >= 1 && swapped(d0) <= 7;
  else
    head.swap = size != 348 && swapped(size) == 348;
  head.gz = ends(".gz");
  return head;
}

// scl_slope and scl_inter as ITK 5.2 applies them: niftilib zeroes a non-finite one, ITK takes a
// slope within double's epsilon of 0 as 1, and rescales only where NiftiImageIO::MustRescale()
// says so (then its pixels are float, not the file's integers).
struct Rescale {
  bool on = false;
  double slope = 1, inter = 0;
};
Rescale itk_rescale(const unsigned char* h, bool swap) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  auto finite = [](double v) { return std::isfinite(v) ? v : 0.0; };
  Rescale r;
  r.slope = finite(field<float>(h, 112, swap));
  r.inter = finite(field<float>(h, 116, swap));
  if (std::abs(r.slope) < eps) r.slope = 1;
  r.on = std::abs(r.slope) > eps && (std::abs(r.slope - 1) > eps || std::abs(r.inter) > eps);
  return r;
}

// A voxel's value as Pixel, never past its range: an integer type takes only a whole value it
// can hold (Error naming the file otherwise), float takes +-inf beyond its range.
template <class Pixel>
Pixel as_pixel(double v, const std::filesystem::path& path) {
  if constexpr (std::is_integral_v<Pixel>) {
    if (!(v >= double(std::numeric_limits<Pixel>::min()) &&
          v <= double(std::numeric_limits<Pixel>::max()) && v == std::floor(v)))
      throw Error(
          FileLoc(path), "voxel value " +
                             [v] {
                               std::ostringstream text;
                               text << v;
                               return text.str();
                             }() +
                             " (after scl_slope and scl_inter) is not a whole number within a " +
                             std::to_string(8 * sizeof(Pixel)) + "-bit label's range");
    return static_cast<Pixel>(v);
  } else {
    if (std::isnan(v) || std::abs(v) <= double(std::numeric_limits<Pixel>::max()))
      return static_cast<Pixel>(v);
    return v > 0 ? std::numeric_limits<Pixel>::infinity() : -std::numeric_limits<Pixel>::infinity();
  }
}

// Bytes a voxel takes as ITK's niftilib counts them: by the datatype code (bitpix is not used),
// and never less than one byte (an unknown code, which ITK refuses).
std::int64_t bytes_per_voxel(std::int16_t datatype) {
  int bytes = 0, swap = 0;
  nifti_datatype_sizes(datatype, &bytes, &swap);
  return std::max(bytes, 1);
}

}  // namespace

std::vector<std::pair<int, std::string>> nifti_extensions(const std::filesystem::path& path) {
  std::vector<std::pair<int, std::string>> out;
  const auto head = read_head(path);
  if (!head || head->two) return out;
  const unsigned char* h = head->bytes;
  const bool swap = head->swap;
  // The extender's first byte says whether extensions follow the header.
  if (h[348] == 0) return out;
  const float vox_offset = field<float>(h, 108, swap);
  if (!(vox_offset >= 352 && vox_offset < 9e18f)) return out;  // ITK judges the file
  constexpr std::int64_t kMost = std::int64_t{64} << 20;
  const std::int64_t end = static_cast<std::int64_t>(vox_offset);
  if (end - 352 > kMost)
    throw Error(FileLoc(path), "header extensions of " + std::to_string(end - 352) +
                                   " bytes (vox_offset): more than Fabrica reads (64 MiB)");
  GzFile file(path);
  if (!file.f || gzseek(file.f, 352, SEEK_SET) < 0) return out;
  std::string bytes(static_cast<std::size_t>(end - 352), '\0');
  const int got = gzread(file.f, bytes.data(), static_cast<unsigned>(bytes.size()));
  if (got < 0 || std::size_t(got) < bytes.size())
    throw Error(FileLoc(path), "file ends within its header extensions (truncated?)");
  // Each: esize (a multiple of 16, header of 8 bytes included), ecode, then its data.
  for (std::size_t at = 0; at + 8 <= bytes.size();) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + at);
    const std::int32_t size = field<std::int32_t>(p, 0, swap),
                       code = field<std::int32_t>(p, 4, swap);
    if (size < 16 || size % 16 != 0 || std::size_t(size) > bytes.size() - at)
      throw Error(FileLoc(path), "header extension at byte " + std::to_string(352 + at) +
                                     " has size " + std::to_string(size) +
                                     ", not a multiple of 16 that fits before the voxels");
    std::string data = bytes.substr(at + 8, std::size_t(size) - 8);
    while (!data.empty() && data.back() == '\0') data.pop_back();
    out.emplace_back(code, std::move(data));
    at += std::size_t(size);
  }
  return out;
}

std::optional<NiftiTransforms> nifti_transforms(const std::filesystem::path& path) {
  const auto head = read_head(path);
  if (!head || head->two) return std::nullopt;
  const unsigned char* h = head->bytes;
  const bool swap = head->swap;
  auto f = [&](std::size_t offset) { return field<float>(h, offset, swap); };
  NiftiTransforms t;
  t.qform_code = field<std::int16_t>(h, 252, swap);
  t.sform_code = field<std::int16_t>(h, 254, swap);
  const mat44 q = nifti_quatern_to_mat44(f(256), f(260), f(264), f(268), f(272), f(276), f(80),
                                         f(84), f(88), f(76) < 0 ? -1.0f : 1.0f);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t.qform[c][r] = double(q.m[r][c]);  // glm: column, row
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) t.sform[c][r] = double(f(280 + 16 * r + 4 * c));
  return t;
}

std::optional<NiftiLayout> nifti_layout(const std::filesystem::path& path) {
  const auto head = read_head(path);
  if (!head || head->two) return std::nullopt;
  NiftiLayout l;
  for (int d = 0; d < 8; ++d) l.dims[d] = field<std::int16_t>(head->bytes, 40 + 2 * d, head->swap);
  l.datatype = field<std::int16_t>(head->bytes, 70, head->swap);
  l.integral = l.datatype != 16 && l.datatype != 64 && !itk_rescale(head->bytes, head->swap).on;
  return l;
}

template <class Pixel>
std::vector<Pixel> read_nifti_voxels(const std::filesystem::path& path, std::int64_t count) {
  const auto head = read_head(path);
  if (!head || head->two) throw Error(FileLoc(path), "not a NIfTI-1 file");
  const unsigned char* h = head->bytes;
  const bool swap = head->swap;
  const std::int16_t datatype = field<std::int16_t>(h, 70, swap);
  int width = 0;
  switch (datatype) {
    case 2:
    case 256:
      width = 1;
      break;  // uint8, int8
    case 4:
    case 512:
      width = 2;
      break;  // int16, uint16
    case 8:
    case 768:
    case 16:
      width = 4;
      break;  // int32, uint32, float32
    case 1024:
    case 1280:
    case 64:
      width = 8;
      break;  // int64, uint64, float64
    default:
      throw Error(FileLoc(path),
                  "NIfTI datatype " + std::to_string(datatype) + " is not a scalar Fabrica reads");
  }
  const Rescale rescale = itk_rescale(h, swap);
  const float vox_offset = field<float>(h, 108, swap);
  if (!(vox_offset >= 348 && vox_offset < 9e18f))
    throw Error(FileLoc(path),
                "vox_offset " + std::to_string(vox_offset) + " is not past the header");
  GzFile file(path);
  if (!file.f || gzseek(file.f, static_cast<z_off_t>(vox_offset), SEEK_SET) < 0)
    throw Error(FileLoc(path), "file ends before its voxel data (truncated?)");
  std::vector<Pixel> out(static_cast<std::size_t>(count));
  std::vector<unsigned char> buf(std::size_t{1} << 20);  // a multiple of 8
  std::int64_t done = 0;
  while (done < count) {
    const std::int64_t want =
        std::min<std::int64_t>(std::int64_t(buf.size()) / width, count - done);
    const int n = gzread(file.f, buf.data(), static_cast<unsigned>(want * width));
    if (n < want * width)
      throw Error(FileLoc(path), "voxel data ends after " +
                                     std::to_string(done * width + std::max(n, 0)) + " of " +
                                     std::to_string(count * width) + " bytes (truncated?)");
    for (std::int64_t i = 0; i < want; ++i) {
      const unsigned char* b = buf.data() + i * width;
      double v = 0;
      switch (datatype) {
        case 2:
          v = b[0];
          break;
        case 256:
          v = static_cast<std::int8_t>(b[0]);
          break;
        case 4:
          v = field<std::int16_t>(b, 0, swap);
          break;
        case 512:
          v = field<std::uint16_t>(b, 0, swap);
          break;
        case 8:
          v = field<std::int32_t>(b, 0, swap);
          break;
        case 768:
          v = field<std::uint32_t>(b, 0, swap);
          break;
        case 16:
          v = field<float>(b, 0, swap);
          break;
        case 1024:
          v = double(field<std::int64_t>(b, 0, swap));
          break;
        case 1280:
          v = double(field<std::uint64_t>(b, 0, swap));
          break;
        case 64:
          v = field<double>(b, 0, swap);
          break;
      }
      if (rescale.on) v = v * rescale.slope + rescale.inter;
      out[static_cast<std::size_t>(done + i)] = as_pixel<Pixel>(v, path);
    }
    done += want;
  }
  return out;
}

template std::vector<std::int32_t> read_nifti_voxels(const std::filesystem::path&, std::int64_t);
template std::vector<float> read_nifti_voxels(const std::filesystem::path&, std::int64_t);
template std::vector<double> read_nifti_voxels(const std::filesystem::path&, std::int64_t);

void check_nifti_header(const std::filesystem::path& path) {
  const auto head = read_head(path);
  if (!head) return;
  if (head->two)
    throw Error(FileLoc(path),
                "a NIfTI-2 file: ITK 5.2, which Fabrica reads NIfTI with, reads NIfTI-1 only "
                "(save it as NIfTI-1)");
  const unsigned char* h = head->bytes;
  const bool swap = head->swap;
  // Every field ITK may build the geometry from: pixdim (all eight), the quaternion and its
  // offsets, the sform rows, whatever qform_code and sform_code say (ITK 5.2 reads more of them
  // than the codes ask: a fuzzer found an abort with both codes 0). Finite, and small enough that
  // the 4 x 4 products stay finite in float.
  struct Run {
    std::size_t count, offset;
    const char* name;
  };
  const std::vector<Run> runs = {{8, 76, "pixdim"}, {6, 256, "quatern/qoffset"}, {12, 280, "srow"}};
  for (const Run& r : runs)
    for (std::size_t k = 0; k < r.count; ++k) {
      const float f = field<float>(h, r.offset + 4 * k, swap);
      const double v = double(f);
      // Subnormal values too: ITK's SVD of the orientation (netlib's ssvdc) looped for ever on
      // an srow holding one (a fuzzer's input, kept as a regression).
      if (!std::isfinite(v) || std::abs(v) > 1e12 || std::fpclassify(f) == FP_SUBNORMAL)
        throw Error(
            FileLoc(path),
            std::string("header field ") + r.name + "[" + std::to_string(k) + "] is " +
                (std::isnan(v)                        ? "NaN"
                 : std::fpclassify(f) == FP_SUBNORMAL ? "subnormal (" + std::to_string(v) + ")"
                 : std::isfinite(v)                   ? "out of range (" + std::to_string(v) + ")"
                                                      : "infinite") +
                ": the image has no geometry");
    }
}

void check_nifti_size(const std::filesystem::path& path) {
  const auto head = read_head(path);
  if (!head) return;
  if (head->two) return;  // refused by check_nifti_header()
  const unsigned char* h = head->bytes;
  const bool swap = head->swap;
  const std::int32_t size = 348;
  // The voxel data's size against the file's, before ITK allocates for it: a .nii holds it
  // all; a .nii.gz at most 1032 times its own size (zlib's largest ratio).
  std::int64_t dims[8] = {};
  for (int d = 0; d < 8; ++d) dims[d] = field<std::int16_t>(h, 40 + 2 * d, swap);
  const std::int64_t voxel_bytes = bytes_per_voxel(field<std::int16_t>(h, 70, swap));
  const float f = field<float>(h, 108, swap);
  const std::int64_t offset = f >= 0 && f < 9e18f ? static_cast<std::int64_t>(f) : 0;
  if (dims[0] < 1 || dims[0] > 7) return;  // ITK will judge
  long double bytes = std::max<std::int64_t>(offset, size);
  // By the datatype, as niftilib sizes the data: a fuzzed header with bitpix 0 and 894 million
  // uint16 voxels in 351 bytes went past this check and had Fabrica allocate 5 GB.
  long double data = static_cast<long double>(voxel_bytes);
  for (int d = 1; d <= dims[0]; ++d) data *= std::max<std::int64_t>(dims[d], 1);
  bytes += data;
  std::error_code ec;
  const auto file_size = static_cast<long double>(std::filesystem::file_size(path, ec));
  if (ec) return;
  const bool gz = head->gz;
  if (bytes > file_size * (gz ? 1032 : 1)) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(0) << "header and voxel data need " << bytes << " bytes"
      << (gz ? " but a gzip stream of " : " but the file holds ") << file_size << " bytes"
      << (gz ? " cannot hold them" : "") << " (truncated?)";
    throw Error(FileLoc(path), s.str());
  }
}

std::int64_t check_nifti_data(const std::filesystem::path& path, NonFinite mode) {
  const auto head = read_head(path);
  if (!head || head->two) return 0;  // ITK already read it; nothing more to check.
  const unsigned char* h = head->bytes;
  const bool swap = head->swap;
  const std::int64_t size = 348;
  std::int64_t dims[8] = {};
  for (int d = 0; d < 8; ++d) dims[d] = field<std::int16_t>(h, 40 + 2 * d, swap);
  const std::int16_t datatype = field<std::int16_t>(h, 70, swap);
  const std::int64_t voxel_bytes = bytes_per_voxel(datatype);  // as ITK read it
  // vox_offset is a float: any bit pattern, NaN and 1e38 included (ITK has judged the file).
  const float vox_offset = field<float>(h, 108, swap);
  if (!(vox_offset >= 0 && vox_offset < 9e18f)) return 0;
  const auto offset = static_cast<std::int64_t>(vox_offset);
  if (dims[0] < 1 || dims[0] > 7 || offset < size) return 0;
  GzFile file(path);
  if (!file.f) return 0;
  std::int64_t voxels = 1, bytes = 0, expected = 0;
  for (int d = 1; d <= dims[0]; ++d)
    if (__builtin_mul_overflow(voxels, std::max<std::int64_t>(dims[d], 1), &voxels)) return 0;
  if (__builtin_mul_overflow(voxels, voxel_bytes, &bytes) ||
      __builtin_add_overflow(offset, bytes, &expected))
    return 0;  // more than any file holds: ITK's header check refuses such sizes
  const bool is_float = datatype == 16 || datatype == 64;
  const auto width = static_cast<int>(voxel_bytes);

  std::error_code ec;
  const auto file_size = static_cast<std::int64_t>(std::filesystem::file_size(path, ec));
  if (ec) return 0;
  const bool gz = head->gz;
  const bool scan_values = is_float;
  std::int64_t nonfinite = 0;
  if (!scan_values) {
    if (!gz) {
      if (file_size < expected)
        throw Error(FileLoc(path), "file holds " + std::to_string(file_size) +
                                       " bytes but its header needs " + std::to_string(expected) +
                                       " (truncated?)");
      return 0;
    }
    // gzip's trailer keeps the uncompressed size (mod 2^32): when it agrees, the stream is whole
    // and decompressing it a second time would only cost time.
    if (std::FILE* raw = std::fopen(path.c_str(), "rb")) {
      unsigned char t[4] = {};
      bool read = std::fseek(raw, -4, SEEK_END) == 0 && std::fread(t, 1, 4, raw) == 4;
      std::fclose(raw);
      const std::uint32_t isize = t[0] | (t[1] << 8) | (t[2] << 16) | (std::uint32_t(t[3]) << 24);
      if (read && isize == static_cast<std::uint32_t>(expected)) return 0;
    }
  }
  if (gzseek(file.f, static_cast<z_off_t>(offset), SEEK_SET) < 0)
    throw Error(FileLoc(path), "file ends before its voxel data (truncated?)");
  std::vector<unsigned char> buf(1 << 20);  // a multiple of 8: values never straddle chunks
  std::int64_t done = 0;
  while (done < bytes) {
    const int want = static_cast<int>(
        std::min<std::int64_t>(static_cast<std::int64_t>(buf.size()), bytes - done));
    const int n = gzread(file.f, buf.data(), static_cast<unsigned>(want));
    if (n <= 0) {
      int code = 0;
      const char* why = gzerror(file.f, &code);
      throw Error(FileLoc(path), "voxel data ends after " + std::to_string(done) + " of " +
                                     std::to_string(bytes) + " bytes (truncated or corrupt" +
                                     (code ? std::string(": ") + why : "") + ")");
    }
    if (scan_values) {
      for (int i = 0; i + width <= n; i += width) {
        double v = width == 4 ? static_cast<double>(field<float>(buf.data(), i, swap))
                              : field<double>(buf.data(), i, swap);
        if (!std::isfinite(v) && mode == NonFinite::count) {
          ++nonfinite;
        } else if (!std::isfinite(v)) {
          std::int64_t index = (done + i) / width;
          const std::int64_t nx = std::max<std::int64_t>(dims[1], 1),
                             ny = std::max<std::int64_t>(dims[2], 1);
          throw Error(FileLoc(path), std::string(std::isnan(v) ? "NaN" : "infinite") +
                                         " intensity at voxel (" + std::to_string(index % nx) +
                                         ", " + std::to_string((index / nx) % ny) + ", " +
                                         std::to_string(index / (nx * ny)) + ")");
        }
      }
    }
    done += n;
  }
  return nonfinite;
}

}  // namespace fabrica::detail
