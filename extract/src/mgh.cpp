// FreeSurfer's MGH format, as FreeSurfer's mghRead() and nibabel's mghformat read it: a 284-byte
// big-endian header (version 1; width, height, depth, frames; the voxel type; the degrees of
// freedom; goodRASFlag; the voxel size, the direction cosines, and the RAS of the volume's
// centre), then the voxels, x fastest, big-endian, then optional tags (ignored). .mgz is the
// same gzipped; zlib reads either.
#include "mgh.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <glm/geometric.hpp>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/files.h"
#include "fabrica/illustrate/memory.h"
#include "voxel_values.h"

namespace fabrica::detail {
namespace fs = std::filesystem;
namespace {

constexpr std::int64_t kDataOffset = 284;

struct GzCloser {
  void operator()(gzFile f) const { gzclose(f); }
};
using Gz = std::unique_ptr<std::remove_pointer_t<gzFile>, GzCloser>;

std::uint32_t be32(const unsigned char* b) {
  return std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 | b[3];
}
std::int32_t int32(const unsigned char* b) { return static_cast<std::int32_t>(be32(b)); }
std::int16_t int16(const unsigned char* b) {
  return static_cast<std::int16_t>(std::uint16_t(b[0]) << 8 | b[1]);
}
float float32(const unsigned char* b) {
  const std::uint32_t u = be32(b);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

struct MghHeader {
  Grid grid;
  int type = 0;  // 0 uint8, 1 int32, 3 float32, 4 int16
  int bytes = 1;
  std::string component;
};

// Reads and checks the header, and the size it claims against the file's; leaves `in` at the
// first voxel.
MghHeader read_header(const fs::path& path, gzFile in) {
  unsigned char h[kDataOffset];
  const int got = gzread(in, h, sizeof h);
  if (got < 90)
    throw Error(FileLoc(path), "file ends inside its MGH header (" +
                                   std::to_string(std::max(got, 0)) + " bytes of 90)");
  if (got < kDataOffset) throw Error(FileLoc(path), "file ends before its voxel data (truncated?)");
  const std::int32_t version = int32(h);
  if (version != 1)
    throw Error(FileLoc(path), "MGH version " + std::to_string(version) +
                                   " (FreeSurfer writes 1; not an MGH file?)");
  std::int64_t dims[4];
  for (int a = 0; a < 4; ++a) dims[a] = int32(h + 4 + 4 * a);
  for (int a = 0; a < 3; ++a)
    if (dims[a] < 1)
      throw Error(FileLoc(path),
                  "MGH axis " + std::to_string(a) + " has " + std::to_string(dims[a]) + " voxels");
  if (dims[3] != 1)
    throw Error(FileLoc(path), "MGH volume of " + std::to_string(dims[3]) +
                                   " frames; Fabrica needs a 3D volume (one frame)");
  MghHeader m;
  m.type = int32(h + 20);
  switch (m.type) {
    case 0:
      m.bytes = 1, m.component = "uint8";
      break;
    case 1:
      m.bytes = 4, m.component = "int32";
      break;
    case 3:
      m.bytes = 4, m.component = "float32";
      break;
    case 4:
      m.bytes = 2, m.component = "int16";
      break;
    default:
      throw Error(FileLoc(path), "MGH voxel type " + std::to_string(m.type) +
                                     " is not one FreeSurfer writes (0 uchar, 1 int, 3 float, 4 "
                                     "short)");
  }
  const long double voxels = static_cast<long double>(dims[0]) * dims[1] * dims[2];
  if (voxels > static_cast<long double>(max_voxels()))
    throw Error(FileLoc(path), "header claims " + std::to_string(dims[0]) + " x " +
                                   std::to_string(dims[1]) + " x " + std::to_string(dims[2]) +
                                   " voxels, more than this machine can hold");
  // The voxel-to-RAS transform: columns the direction cosines times the voxel size, the volume's
  // centre (voxel dims / 2) at c_ras. Without goodRASFlag, FreeSurfer's default: coronal, 1 mm,
  // the centre at the origin.
  glm::dvec3 delta(1.0), centre(0.0);
  glm::dmat3 mdc(glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0));
  if (int16(h + 28) != 0) {
    for (int a = 0; a < 3; ++a) {
      delta[a] = float32(h + 30 + 4 * a);
      for (int r = 0; r < 3; ++r) mdc[a][r] = float32(h + 42 + 12 * a + 4 * r);
      centre[a] = float32(h + 78 + 4 * a);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!(delta[a] > 0) || !std::isfinite(delta[a]) || delta[a] > 1e6)
      throw Error(FileLoc(path), "MGH voxel size along axis " + std::to_string(a) +
                                     " is not positive and finite: " + std::to_string(delta[a]));
    const double l = glm::length(mdc[a]);
    if (!(l > 1e-6) || !std::isfinite(l) || !std::isfinite(centre[a]) || std::abs(centre[a]) > 1e9)
      throw Error(FileLoc(path), "MGH direction cosines or centre not finite or zero (axis " +
                                     std::to_string(a) + ")");
    mdc[a] /= l;
  }
  if (std::abs(glm::determinant(mdc)) < 1e-6)
    throw Error(FileLoc(path), "MGH direction cosines are singular");
  // What the data can be: zlib inflates at most 1032:1. Checked here, before the caller
  // allocates for the voxels.
  std::error_code ec;
  const auto file_size = static_cast<long double>(fs::file_size(path, ec));
  if (!ec && voxels * m.bytes > file_size * 1032.0L)
    throw Error(FileLoc(path),
                "header and voxel data need " +
                    std::to_string(static_cast<long long>(voxels * m.bytes) + kDataOffset) +
                    " bytes, more than the file can hold (truncated?)");
  Grid& g = m.grid;
  g.size = {dims[0], dims[1], dims[2]};
  g.spacing = delta;
  g.direction = mdc;
  glm::dvec3 half(dims[0] / 2.0, dims[1] / 2.0, dims[2] / 2.0);
  g.origin = centre - mdc * (delta * half);
  return m;
}

Gz open(const fs::path& path) {
  check_input_file(path);
  Gz in(gzopen(path.c_str(), "rb"));
  if (!in) throw Error(FileLoc(path), "cannot open the file");
  return in;
}

// Hands each voxel's value to `store(index, value)`, in file order.
template <class Store>
void read_values(const fs::path& path, gzFile in, const MghHeader& m, const ReadOptions& options,
                 Store&& store) {
  const std::int64_t n = m.grid.voxels(), bytes = n * m.bytes;
  std::vector<unsigned char> buf(std::size_t{1} << 20);  // a multiple of 4
  std::int64_t done = 0;
  while (done < n) {
    const std::int64_t want = std::min<std::int64_t>(std::int64_t(buf.size()) / m.bytes, n - done);
    const int got = gzread(in, buf.data(), static_cast<unsigned>(want * m.bytes));
    if (got < want * m.bytes)
      throw Error(FileLoc(path), "voxel data ends after " +
                                     std::to_string(done * m.bytes + std::max(got, 0)) + " of " +
                                     std::to_string(bytes) + " bytes (truncated?)");
    for (std::int64_t i = 0; i < want; ++i) {
      const unsigned char* b = buf.data() + i * m.bytes;
      double v = 0;
      switch (m.type) {
        case 0:
          v = b[0];
          break;
        case 1:
          v = int32(b);
          break;
        case 3:
          v = float32(b);
          break;
        case 4:
          v = int16(b);
          break;
      }
      store(done + i, v);
    }
    done += want;
    if (options.progress) options.progress(double(done) / double(n));
  }
}

}  // namespace

bool is_mgh(const fs::path& path) {
  std::string e = path.extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ".mgh" || e == ".mgz";
}

ImageInfo read_mgh_info(const fs::path& path) {
  Gz in = open(path);
  const MghHeader m = read_header(path, in.get());
  ImageInfo info;
  info.path = path;
  info.grid = m.grid;
  info.component = m.component;
  info.integral = m.type != 3;
  return info;
}

LabelVolume read_mgh_labels(const fs::path& path, const ReadOptions& options) {
  Gz in = open(path);
  const MghHeader m = read_header(path, in.get());
  LabelVolume v;
  v.path = path;
  v.grid = m.grid;
  v.labels = huge_vector<std::int32_t>(static_cast<std::size_t>(v.grid.voxels()));
  read_values(path, in.get(), m, options, [&](std::int64_t k, double x) {
    if (x != std::floor(x) || !(x >= -2147483648.0 && x <= 2147483647.0))
      throw Error(FileLoc(path), "value " + std::to_string(x) + " at voxel " +
                                     voxel_string(v.grid, k) +
                                     " is not a label (an integer); for an intensity image use "
                                     "--threshold");
    v.labels[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(x);
  });
  v.table = label_table_beside(path);
  return v;
}

IntensityVolume read_mgh_intensities(const fs::path& path, const ReadOptions& options) {
  Gz in = open(path);
  const MghHeader m = read_header(path, in.get());
  IntensityVolume v;
  v.path = path;
  v.grid = m.grid;
  v.values = huge_vector<float>(static_cast<std::size_t>(v.grid.voxels()));
  read_values(path, in.get(), m, options, [&](std::int64_t k, double x) {
    // Finite as a float too: a scaled value past its range is as infinite as one stored so.
    const float f = static_cast<float>(x);
    if (!std::isfinite(f)) {
      if (!options.allow_nonfinite)
        throw Error(FileLoc(path), std::string(std::isnan(x) ? "NaN" : "infinite") +
                                       " intensity at voxel " + voxel_string(v.grid, k));
      ++v.nonfinite;
    }
    // Counted ones read as 0, as ITK gives them for the other formats (volume.h).
    v.values[static_cast<std::size_t>(k)] = std::isfinite(f) ? f : 0.0f;
  });
  return v;
}

}  // namespace fabrica::detail
