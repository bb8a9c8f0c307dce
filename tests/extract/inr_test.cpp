// INRIMAGE volumes (.inr, .inr.gz) through CGAL's ImageIO: a phantom written in every voxel type
// and byte order reads back exactly; damaged headers are refused in one line; CGAL's own demo
// liver reads with the label counts its raw bytes hold.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <fstream>
#include <map>

#include "fabrica/extract/surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "phantoms.h"

namespace fabrica::test {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("fabrica_inr_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// A header as CGAL writes one: fields, then blank lines to 256 bytes, "##}" last.
std::string header(const std::string& fields) {
  std::string h = "#INRIMAGE-4#{\n" + fields;
  const std::size_t end = 4;  // "##}\n"
  const std::size_t size = (h.size() + end + 255) / 256 * 256;
  h.append(size - h.size() - end, '\n');
  return h + "##}\n";
}

std::string fields(const Grid& g, const std::string& type, int bits, const std::string& cpu) {
  std::ostringstream s;
  s.precision(17);
  s << "XDIM=" << g.size[0] << "\nYDIM=" << g.size[1] << "\nZDIM=" << g.size[2] << "\nVDIM=1\n"
    << "TYPE=" << type << "\nPIXSIZE=" << bits << " bits\nCPU=" << cpu << "\nVX=" << g.spacing.x
    << "\nVY=" << g.spacing.y << "\nVZ=" << g.spacing.z << "\nTX=" << g.origin.x
    << "\nTY=" << g.origin.y << "\nTZ=" << g.origin.z << "\n";
  return s.str();
}

// The phantom's labels as words of T, in the given byte order.
template <class T>
std::string words(const std::vector<std::int32_t>& labels, bool big_endian) {
  std::string out(labels.size() * sizeof(T), '\0');
  for (std::size_t n = 0; n < labels.size(); ++n) {
    const T v = static_cast<T>(labels[n]);
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_endian) std::reverse(b, b + sizeof(T));
    std::memcpy(&out[n * sizeof(T)], b, sizeof(T));
  }
  return out;
}

void write_file(const fs::path& p, const std::string& bytes, bool gzip = false) {
  if (gzip) {
    gzFile f = gzopen(p.c_str(), "wb");
    ASSERT_TRUE(f);
    ASSERT_EQ(gzwrite(f, bytes.data(), static_cast<unsigned>(bytes.size())), int(bytes.size()));
    gzclose(f);
  } else {
    std::ofstream(p, std::ios::binary) << bytes;
  }
}

TEST(Inr, APhantomReadsBackExactlyInEveryTypeAndByteOrder) {
  const fs::path dir = temp_dir();
  Phantom p = sphere(9, glm::dvec3(0.6, 0.6, 1.3));
  p.grid.origin = glm::dvec3(-12.5, 40.25, 3);
  for (auto& l : p.labels) l *= 200;  // 0 and 200: fits every type, and not 1
  struct Case {
    std::string name, type, cpu;
    int bits;
    std::string data;
    bool gzip;
  };
  const std::vector<Case> cases = {
      {"u8.inr", "unsigned fixed", "decm", 8, words<std::uint8_t>(p.labels, false), false},
      {"s16-sun.inr", "signed fixed", "sun", 16, words<std::int16_t>(p.labels, true), false},
      {"u32-sgi.inr.gz", "unsigned fixed", "sgi", 32, words<std::uint32_t>(p.labels, true), true},
      {"f32.inr.gz", "float", "pc", 32, words<float>(p.labels, false), true},
      {"f64-sun.inr", "float", "sun", 64, words<double>(p.labels, true), false},
  };
  for (const Case& c : cases) {
    const fs::path f = dir / c.name;
    write_file(f, header(fields(p.grid, c.type, c.bits, c.cpu)) + c.data, c.gzip);
    const ImageInfo info = read_image_info(f);
    EXPECT_EQ(info.grid.size, p.grid.size) << c.name;
    EXPECT_EQ(info.integral, c.type != "float") << c.name;
    const LabelVolume v = read_label_volume(f);
    EXPECT_EQ(v.grid.size, p.grid.size) << c.name;
    for (int a = 0; a < 3; ++a) {
      EXPECT_DOUBLE_EQ(v.grid.spacing[a], p.grid.spacing[a]) << c.name;
      // CGAL keeps the origin as a float.
      EXPECT_NEAR(v.grid.origin[a], p.grid.origin[a], 1e-5) << c.name;
    }
    EXPECT_EQ(v.grid.direction, glm::dmat3(1.0)) << c.name;
    EXPECT_EQ(v.labels, p.labels) << c.name;
    const IntensityVolume iv = read_intensity_volume(f);
    ASSERT_EQ(iv.values.size(), p.labels.size()) << c.name;
    for (std::size_t n = 0; n < iv.values.size(); ++n)
      ASSERT_EQ(iv.values[n], float(p.labels[n])) << c.name << " voxel " << n;
  }
  // And the points of the INRIMAGE are those of the same labels in memory.
  const LabelVolume v = read_label_volume(dir / "s16-sun.inr");
  auto mask = [](const std::vector<std::int32_t>& l) {
    std::vector<std::uint8_t> m(l.size());
    for (std::size_t n = 0; n < l.size(); ++n) m[n] = l[n] != 0;
    return m;
  };
  const PointSet a = surface_points(mask(v.labels), v.grid),
                 b = surface_points(mask(p.labels), p.grid);
  ASSERT_GT(a.size(), 100u);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  fs::remove_all(dir);
}

TEST(Inr, DamagedHeadersAndDataAreRefusedInOneLine) {
  const fs::path dir = temp_dir();
  Grid g;
  g.size = {9, 4, 3};
  const std::string good = fields(g, "unsigned fixed", 8, "decm");
  const std::string data(9 * 4 * 3, '\1');
  auto refused = [&](const std::string& name, const std::string& bytes, const std::string& says) {
    const fs::path f = dir / name;
    write_file(f, bytes);
    try {
      read_label_volume(f);
      ADD_FAILURE() << name << " was read";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(f.string()), std::string::npos) << what;
      EXPECT_NE(what.find(says), std::string::npos) << name << ": " << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  };
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    return s.replace(s.find(from), from.size(), to);
  };
  refused("magic.inr", "#INRIMAGE-5#{\n" + header(good).substr(14) + data, ":1: not an INRIMAGE-4");
  refused("zero.inr", header(replace(good, "XDIM=9", "XDIM=0")) + data,
          ":2: XDIM must be a whole number from 1");
  refused("vector.inr", header(replace(good, "VDIM=1", "VDIM=3")) + data, "scalar volume");
  refused("type.inr", header(replace(good, "TYPE=unsigned fixed", "TYPE=complex")) + data,
          ":6: TYPE must be float, signed fixed or unsigned fixed");
  refused("bits.inr", header(replace(good, "PIXSIZE=8 bits", "PIXSIZE=12 bits")) + data,
          ":7: PIXSIZE=12 bits");
  refused("cpu.inr", header(replace(good, "CPU=decm\n", "")) + data, "CPU (the byte order)");
  refused("twice.inr", header(good + "XDIM=9\n") + data, "XDIM is given twice");
  refused("spacing.inr", header(replace(good, "VX=1", "VX=-1")) + data, "VX (the voxel size)");
  refused("nan.inr", header(replace(good, "TX=0", "TX=nan")) + data, "TX (the origin)");
  refused("line.inr", header(good + "just words\n") + data, "expected KEY=VALUE");
  refused("nul.inr", header(replace(good, "CPU=decm", std::string("CPU=de\0cm", 9))) + data,
          "a control character");
  refused("after.inr", replace(header(good), "\n\n##}", "\n\nXDIM=4\n##}") + data,
          "a field after the header's blank lines");
  refused("noend.inr", header(good).substr(0, 200), "without its \"##}\" line");
  refused("short.inr", header(good) + data.substr(0, data.size() - 1), "(truncated)");
  refused("huge.inr",
          header(replace(
              replace(replace(good, "XDIM=9", "XDIM=2000000000"), "YDIM=4", "YDIM=2000000000"),
              "ZDIM=3", "ZDIM=2000000000")),
          "more than this machine can hold");
  fs::remove_all(dir);
}

// CGAL's demo data: a segmented liver, 438 x 353 x 165 voxels of 0.62 x 0.62 x 1.33 mm. The
// label counts come from the file's own bytes, decompressed here with zlib.
TEST(Inr, CgalsDemoLiverReadsWithEveryLabel) {
  const fs::path f = fs::path(FABRICA_CGAL_IMAGES) / "liver.inr.gz";
  gzFile z = gzopen(f.c_str(), "rb");
  ASSERT_TRUE(z) << f;
  std::string raw;
  char buf[1 << 16];
  for (int n; (n = gzread(z, buf, sizeof buf)) > 0;) raw.append(buf, n);
  gzclose(z);
  ASSERT_GT(raw.size(), 256u);
  std::map<std::int32_t, std::int64_t> expected;
  for (std::size_t n = 256; n < raw.size(); ++n) ++expected[static_cast<unsigned char>(raw[n])];

  const LabelVolume v = read_label_volume(f);
  EXPECT_EQ(v.grid.size, (std::array<std::int64_t, 3>{438, 353, 165}));
  EXPECT_DOUBLE_EQ(v.grid.spacing.x, 0.617188);
  EXPECT_DOUBLE_EQ(v.grid.spacing.z, 1.33333);
  std::map<std::int32_t, std::int64_t> counted;
  for (std::int32_t l : v.labels) ++counted[l];
  EXPECT_EQ(counted, expected);
  EXPECT_GE(counted.size(), 4u);  // background and at least three structures
}

}  // namespace
}  // namespace fabrica::test
