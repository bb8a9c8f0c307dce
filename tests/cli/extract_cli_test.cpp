// `fabrica extract` and `fabrica info` end to end, on the AAL atlas.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <glm/geometric.hpp>
#include <iterator>
#include <sstream>

#include "../exporters/images.h"
#include "../extract/layered_seg.h"
#include "fabrica/illustrate/ply.h"
#include "nifti_writer.h"

namespace fabrica::test {
namespace {
namespace fs = std::filesystem;

// fabrica render of a scene at 320 x 240 into `png`.
ProcessResult render_small(const std::string& scene, const fs::path& png) {
  return run(
      {FABRICA_BIN, "render", scene, "--width", "320", "--height", "240", "-o", png.string()},
      kGlChildEnv);
}

// The lines fabrica render prints for its layers, one an object, in drawing order.
std::vector<std::string> layer_rows(const std::string& out) {
  std::vector<std::string> rows;
  std::istringstream lines(out);
  for (std::string l; std::getline(lines, l);)
    if (l.rfind("  ", 0) == 0) rows.push_back(l);
  return rows;
}

fs::path temp(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_cli_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

TEST(ExtractCli, ByNameAndByNumberWriteTheSameFile) {
  fs::path a = temp("a.ply"), b = temp("b.ply");
  ProcessResult ra =
      run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "Hippocampus_L", "-o", a.string()});
  ProcessResult rb = run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "-o", b.string()});
  ASSERT_EQ(ra.code, 0) << ra.err;
  ASSERT_EQ(rb.code, 0) << rb.err;
  EXPECT_TRUE(ra.err.empty()) << "no progress bar when stderr is not a terminal: " << ra.err;
  EXPECT_NE(ra.out.find("Hippocampus_L"), std::string::npos) << ra.out;
  PointSet pa = read_ply(a), pb = read_ply(b);
  EXPECT_GT(pa.size(), 1000u);
  EXPECT_EQ(pa.positions, pb.positions);
  // Blue noise half a voxel (0.5 mm, kSampleSpacing) apart: the spacing is the hexagonal packing
  // distance of the points over the surface's area.
  EXPECT_NEAR(pa.spacing, 0.5f, 0.005f);
  EXPECT_NE(pa.provenance.at(1).find("labels 37"), std::string::npos);
  fs::remove(a);
  fs::remove(b);
}

// An output that is the input is refused before any work, and the input stays as it was; a
// FIFO as an input or a scene is refused at once instead of blocking for ever.
TEST(ExtractCli, NeitherTheInputNorAFifoIsTakenAsItIsNot) {
  const fs::path d = temp("same");
  fs::create_directories(d);
  const fs::path copy = d / "aal.nii.gz";
  fs::copy_file(FABRICA_AAL, copy);
  const auto size = fs::file_size(copy);
  ProcessResult r =
      run({FABRICA_BIN, "extract", copy.string(), "--label", "Hippocampus_L", "-o", copy.string()});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("cannot write: it is the input"), std::string::npos) << r.err;
  EXPECT_EQ(fs::file_size(copy), size);
  r = run({FABRICA_BIN, "extract", copy.string(), "--label", "Hippocampus_L", "-o", ""});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("-o is empty"), std::string::npos) << r.err;
  ASSERT_EQ(::mkfifo((d / "pipe.nii.gz").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((d / "pipe.toml").c_str(), 0600), 0);
  r = run({FABRICA_BIN, "extract", (d / "pipe.nii.gz").string(), "--label", "1", "-o",
           (d / "out.ply").string()});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("pipe.nii.gz: cannot read: is a FIFO"), std::string::npos) << r.err;
  r = run({FABRICA_BIN, "render", (d / "pipe.toml").string(), "-o", (d / "out.png").string()},
          kGlChildEnv);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("pipe.toml: cannot read: is a FIFO"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out.ply"));
  EXPECT_FALSE(fs::exists(d / "out.png"));
  fs::remove_all(d);
}

TEST(ExtractCli, AllLabelsWritesOneFileNamedAfterEachLabel) {
  fs::path dir = temp("all");
  ProcessResult r =
      run({FABRICA_BIN, "extract", FABRICA_AAL, "--all-labels", "-q", "-o", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path().extension() == ".ply";
  EXPECT_EQ(files, 116u);
  PointSet h = read_ply(dir / "Hippocampus_L.ply");
  fs::path one = temp("one.ply");
  ASSERT_EQ(run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "Hippocampus_L", "-q", "-o",
                 one.string()})
                .code,
            0);
  EXPECT_EQ(h.positions, read_ply(one).positions);
  // Each file has its label's colour on every vertex (PLY red, green, blue after the normal),
  // the one `fabrica info` lists: MRIcron's aal.nii.lut, a left and right pair alike.
  auto colour_of = [](const fs::path& ply) {
    std::ifstream in(ply, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t end = bytes.find("end_header\n");
    EXPECT_NE(bytes.find("property uchar red\nproperty uchar green\nproperty uchar blue\n"),
              std::string::npos)
        << ply;
    char hex[8] = "";
    if (end == std::string::npos || bytes.size() < end + 11 + 27) return std::string();
    const auto* rgb = reinterpret_cast<const unsigned char*>(bytes.data() + end + 11 + 24);
    std::snprintf(hex, sizeof hex, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
    return std::string(hex);
  };
  const std::string left = colour_of(dir / "Hippocampus_L.ply");
  EXPECT_EQ(left, colour_of(dir / "Hippocampus_R.ply"));
  EXPECT_NE(left, colour_of(dir / "Precentral_L.ply"));
  ProcessResult info = run({FABRICA_BIN, "info", FABRICA_AAL});
  EXPECT_NE(info.out.find(left + "  Hippocampus_L\n"), std::string::npos) << left << info.out;
  fs::remove_all(dir);
  fs::remove(one);
}

// A layered .seg.nrrd (3D Slicer's, a tumour inside its liver): --all-labels writes a file a
// segment, the tumour's as `--label tumour` gives it and inside the liver's bounds, and `info`
// lists the layers.
TEST(ExtractCli, ALayeredSegmentationGivesEachSegmentWhole) {
  const fs::path dir = temp("layered"), file = temp("abdomen.seg.nrrd");
  write_layered(file);
  ProcessResult r =
      run({FABRICA_BIN, "extract", file.string(), "--all-labels", "-q", "-o", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* name : {"liver.ply", "tumour.ply", "vessel.ply"})
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  const PointSet liver = read_ply(dir / "liver.ply"), tumour = read_ply(dir / "tumour.ply");
  ASSERT_GT(tumour.size(), 100u);
  const Bounds a = liver.bounds(), b = tumour.bounds();
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(b.lo[k], a.lo[k]);
    EXPECT_LT(b.hi[k], a.hi[k]);
  }
  const fs::path one = temp("tumour.ply");
  ASSERT_EQ(
      run({FABRICA_BIN, "extract", file.string(), "--label", "tumour", "-q", "-o", one.string()})
          .code,
      0);
  EXPECT_EQ(read_ply(one).positions, tumour.positions);
  ProcessResult info = run({FABRICA_BIN, "info", file.string()});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("layers       2"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("65537"), std::string::npos) << info.out;
  fs::remove_all(dir);
  fs::remove(file);
  fs::remove(one);
}

TEST(ExtractCli, SpacingSubsamples) {
  fs::path a = temp("sub.ply");
  ASSERT_EQ(run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "--spacing", "3", "-q", "-o",
                 a.string()})
                .code,
            0);
  PointSet p = read_ply(a);
  EXPECT_NEAR(p.spacing, 3.0f, 0.03f);
  EXPECT_LT(p.size(), 1000u);
  fs::remove(a);
}

TEST(ExtractCli, SubsampleKeepsOnePointPerBlockOfVoxels) {
  // --subsample belongs to the paper's voxel sampling, a point a surface voxel.
  fs::path a = temp("k.ply"), full = temp("full.ply");
  ASSERT_EQ(run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "--sampling", "voxels",
                 "--subsample", "2", "-q", "-o", a.string()})
                .code,
            0);
  ASSERT_EQ(run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "--sampling", "voxels", "-q",
                 "-o", full.string()})
                .code,
            0);
  const ProcessResult mixed = run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37",
                                   "--subsample", "2", "-q", "-o", a.string()});
  EXPECT_NE(mixed.code, 0);
  EXPECT_NE(mixed.err.find("--subsample is for --sampling voxels"), std::string::npos) << mixed.err;
  PointSet p = read_ply(a), f = read_ply(full);
  EXPECT_FLOAT_EQ(p.spacing, 2.0f);
  EXPECT_LT(p.size(), f.size() / 2);
  EXPECT_GT(p.size(), f.size() / 8);
  fs::remove(a);
  fs::remove(full);
}

TEST(ExtractCli, VerbosePrintsTimingsAndQuietNothing) {
  fs::path a = temp("v.ply");
  ProcessResult v =
      run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "-v", "-o", a.string()});
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.err.find("read "), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("total "), std::string::npos) << v.err;
  ProcessResult q =
      run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "-q", "-o", a.string()});
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_TRUE(q.out.empty() && q.err.empty()) << q.out << q.err;
  fs::remove(a);
}

TEST(InfoCli, PointSetsGiveCountBoundsAndProvenance) {
  fs::path a = temp("i.ply");
  ASSERT_EQ(
      run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "Hippocampus_L", "-q", "-o", a.string()})
          .code,
      0);
  ProcessResult r = run({FABRICA_BIN, "info", a.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("points       " + std::to_string(read_ply(a).size())), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("structure Hippocampus_L labels 37"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frame RAS mm"), std::string::npos) << r.out;
  fs::remove(a);
}

TEST(ExtractCli, ThresholdSelectsIntensities) {
  std::vector<float> v(20 * 20 * 20, 0.0f);
  for (int k = 5; k < 15; ++k)
    for (int j = 5; j < 15; ++j)
      for (int i = 5; i < 15; ++i) v[i + 20 * (j + 20 * k)] = 700.0f;
  fs::path f = temp("ct.nii"), out = temp("bone.ply");
  write_nifti(
      f, {{20, 20, 20}, 16, std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4)});
  ProcessResult r =
      run({FABRICA_BIN, "extract", f.string(), "--threshold", "300:2000", "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  PointSet p = read_ply(out);
  EXPECT_EQ(p.size(), 10u * 10u * 10u - 8u * 8u * 8u);  // the shell of a 10^3 cube
  fs::remove(f);
  fs::remove(out);
}

// A float NIfTI is read once into Fabrica's own buffer: ITK 5.2's NiftiImageIO read the whole
// volume into a buffer of its own and copied it out, twice the memory at its peak (a 1000^3
// float .nii.gz took 15 GB). 256^3 floats are 64 MiB; the process holds them once, beside what
// a tiny volume's process takes.
TEST(InfoCli, AFloatNiftiIsHeldOnce) {
  auto volume = [](const fs::path& p, std::int64_t n) {
    NiftiSpec s;
    s.dims = {n, n, n};
    s.datatype = 16;
    std::vector<float> v(std::size_t(n * n * n), 0.0f);
    for (std::int64_t k = n / 4; k < 3 * n / 4; ++k) v[std::size_t((k * n + k) * n + k)] = 500;
    s.data.assign(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    write_nifti(p, s);
  };
  const fs::path small = temp("small.nii"), big = temp("big.nii");
  volume(small, 8);
  volume(big, 256);
  const ProcessResult a = run({FABRICA_BIN, "info", small.string()});
  const ProcessResult b = run({FABRICA_BIN, "info", big.string()});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("value range  0 .. 500"), std::string::npos) << b.out;
  const double data_kb = 256.0 * 256 * 256 * 4 / 1024;
  EXPECT_LT(double(b.peak_kb - a.peak_kb), 1.3 * data_kb)
      << b.peak_kb << " KB for 256^3 floats, " << a.peak_kb << " KB for 8^3";
  fs::remove(small);
  fs::remove(big);
}

TEST(InfoCli, NamesLabelsWithCounts) {
  ProcessResult r = run({FABRICA_BIN, "info", FABRICA_AAL});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("181 x 217 x 181"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Hippocampus_L"), std::string::npos);
  EXPECT_NE(r.out.find("RAS"), std::string::npos);
  EXPECT_NE(r.out.find("116 non-zero labels present"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace fabrica::test

namespace fabrica::test {
namespace {

TEST(InfoCli, MeshesGiveCountsAndBounds) {
  fs::path off = temp("cube.off"), obj = temp("tri.obj"), bad = temp("bad.off");
  std::ofstream(off) << "OFF\n8 6 0\n0 0 0\n2 0 0\n2 3 0\n0 3 0\n0 0 4\n2 0 4\n2 3 4\n0 3 4\n"
                        "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n";
  ProcessResult r = run({FABRICA_BIN, "info", off.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("vertices     8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("faces        6 (0 triangles)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[2, 3, 4]"), std::string::npos) << r.out;
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  r = run({FABRICA_BIN, "info", obj.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("faces        1 (1 triangles)"), std::string::npos) << r.out;
  std::ofstream(bad) << "OFF\n3 1 0\n0 0 0\n";
  r = run({FABRICA_BIN, "info", bad.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad.off"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  fs::remove(off);
  fs::remove(obj);
  fs::remove(bad);
}

}  // namespace
}  // namespace fabrica::test

namespace fabrica::test {
namespace {

TEST(RenderCli, TheDefaultSceneRendersToAPng) {
  fs::path png = temp("brain.png");
  ProcessResult r = render_small(FABRICA_SCENES "/brain.toml", png);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("hippocampus"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("320 x 240"), std::string::npos) << r.out;
  std::ifstream in(png, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  fs::remove(png);
}

// Named views frame the subject on its projected points: scenes/brain.toml from each of the six
// sides fills 85-92% of the picture's limiting dimension (the picture's extent of anything not
// background, disks and lines included), centred.
TEST(RenderCli, NamedViewsFillTheFrame) {
  for (const char* view : {"anterior", "posterior", "left", "right", "superior", "inferior"}) {
    SCOPED_TRACE(view);
    const fs::path png = temp(std::string("frame_") + view + ".png");
    const ProcessResult r = run({FABRICA_BIN, "render", FABRICA_SCENES "/brain.toml", "--width",
                                 "400", "--height", "300", "--view", view, "-o", png.string()},
                                kGlChildEnv);
    ASSERT_EQ(r.code, 0) << r.err;
    const test::Rgba im = test::read_png(png);
    int lo_x = im.width, hi_x = -1, lo_y = im.height, hi_y = -1;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) {
        const std::uint8_t* p = im.at(x, y);
        if (p[0] > 250 && p[1] > 250 && p[2] > 250) continue;  // the white background
        lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
        lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
      }
    ASSERT_GE(hi_x, 0);
    const double share_x = double(hi_x - lo_x + 1) / im.width,
                 share_y = double(hi_y - lo_y + 1) / im.height;
    std::printf("%s: %.3f x %.3f of the picture\n", view, share_x, share_y);
    EXPECT_GE(std::max(share_x, share_y), 0.85) << share_x << " x " << share_y;
    EXPECT_LE(std::max(share_x, share_y), 0.92) << share_x << " x " << share_y;
    // Centred: the margins on either side differ by at most 2% of the side.
    EXPECT_LE(std::abs(lo_x - (im.width - 1 - hi_x)), 0.02 * im.width);
    EXPECT_LE(std::abs(lo_y - (im.height - 1 - hi_y)), 0.02 * im.height);
    fs::remove(png);
  }
}

// The nesting found from the surfaces on real data: the deep AAL structures of
// scenes/container.toml lie inside ch2bet's brain mask, the mask inside none of them; the
// translucent ones are drawn in to out, after the opaque focus.
TEST(RenderCli, TheContainerSceneFindsItsNestingFromTheSurfaces) {
  fs::path png = temp("container.png");
  ProcessResult r = render_small(FABRICA_SCENES "/container.toml", png);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> rows = layer_rows(r.out);
  ASSERT_EQ(rows.size(), 4u) << r.out;
  const std::vector<std::string> order = {"hippocampus", "thalamus", "caudate", "brain"};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(rows[k].substr(2, order[k].size()), order[k]) << r.out;
    const bool inside = rows[k].find("inside brain") != std::string::npos;
    EXPECT_EQ(inside, k < 3) << rows[k];
  }
  fs::remove(png);
}

// The degree of interest on real data: the three deep structures of scenes/interest.toml are
// found at one nesting level (inside the brain, none inside another), so each is drawn with its
// interest over the hippocampus's as its opacity, and the translucent ones more opaque first.
TEST(RenderCli, TheInterestSceneGetsItsOpacitiesFromTheNesting) {
  fs::path png = temp("interest.png");
  ProcessResult r = render_small(FABRICA_SCENES "/interest.toml", png);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> rows = layer_rows(r.out);
  ASSERT_EQ(rows.size(), 4u) << r.out;
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"hippocampus", "inside brain  opacity 1 from interest 1"},
      {"thalamus", "inside brain  opacity 0.6 from interest 0.6"},
      {"caudate", "inside brain  opacity 0.3 from interest 0.3"},
      {"brain", ""}};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(rows[k].substr(2, expected[k].first.size()), expected[k].first) << r.out;
    if (!expected[k].second.empty()) {
      EXPECT_NE(rows[k].find(expected[k].second), std::string::npos) << rows[k];
    }
  }
  EXPECT_EQ(rows[3].find("opacity"), std::string::npos) << rows[3];  // no interest: unchanged
  fs::remove(png);
}

// CGAL's demo liver, an INRIMAGE, through extract and render: scenes/liver.toml (its source
// pointed at this build's unpacked copy) draws its three structures, the focus halftoned.
TEST(RenderCli, TheLiverSceneDrawsCgalsInrimage) {
  std::ifstream in(FABRICA_SCENES "/liver.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string scene = text.str();
  const std::string from = "../build/tests/cgal-data/data/images/liver.inr.gz";
  const std::string to = FABRICA_CGAL_IMAGES "/liver.inr.gz";
  int replaced = 0;
  for (std::size_t at; (at = scene.find(from)) != std::string::npos; ++replaced)
    scene.replace(at, from.size(), to);
  ASSERT_EQ(replaced, 3);
  const fs::path toml = temp("liver.toml"), png = temp("liver.png");
  std::ofstream(toml) << scene;
  ProcessResult r = run({FABRICA_BIN, "render", toml.string(), "--width", "320", "--height", "240",
                         "-o", png.string()},
                        kGlChildEnv);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> rows = layer_rows(r.out);
  ASSERT_EQ(rows.size(), 3u) << r.out;
  EXPECT_EQ(rows[0].substr(2, 12), "structure 85") << r.out;  // the opaque focus first
  EXPECT_EQ(rows[2].substr(2, 5), "liver") << r.out;
  EXPECT_EQ(rows[0].find(" 0 halftone"), std::string::npos) << rows[0];
  EXPECT_GT(fs::file_size(png), 1000u);
  fs::remove(toml);
  fs::remove(png);
}

TEST(RenderCli, AnExrHasEveryLayerAsOpenExrsOwnToolReadsIt) {
  fs::path exr = temp("brain.exr");
  ProcessResult r = run({FABRICA_BIN, "render", FABRICA_SCENES "/brain.toml", "--width", "320",
                         "--height", "240", "--dpi", "600", "-q", "-o", exr.string()},
                        kGlChildEnv);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  ProcessResult h = run({"/usr/bin/exrheader", exr.string()});
  ASSERT_EQ(h.code, 0) << h.err;
  for (const char* line :
       {"R, 16-bit floating-point", "Z, 32-bit floating-point",
        "object.id, 32-bit unsigned integer", "coverage.occluder, 16-bit",
        "coverage.silhouette, 16-bit", "coverage.halftone, 16-bit", "\"hippocampus\"",
        "\"thalamus\"", "xDensity (type float): 600", "(0 0) - (319 239)"})
    EXPECT_NE(h.out.find(line), std::string::npos) << line << "\n" << h.out;
  fs::remove(exr);
}

// Larger than one tile (gl::kTileSize): drawn in tiles, every pixel filled.
TEST(RenderCli, APrintSizeIsDrawnInTiles) {
  fs::path png = temp("tall.png");
  ProcessResult r = run({FABRICA_BIN, "render", FABRICA_SCENES "/brain.toml", "--width", "300",
                         "--height", "5000", "-o", png.string()},
                        kGlChildEnv);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("300 x 5000"), std::string::npos) << r.out;
  ProcessResult info = run({"/usr/bin/file", png.string()});
  EXPECT_NE(info.out.find("300 x 5000, 8-bit/color RGBA"), std::string::npos) << info.out;
  fs::remove(png);
}

// `render` asks glibc for transparent huge pages (cli/main.cpp): llvmpipe's zero-filled
// framebuffers then fault a 2 MiB page at a time. A user's own setting of the tunable is kept.
TEST(RenderCli, FramebuffersAreGivenHugePagesUnlessTheUserSaysNo) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizer's allocator has no such tunable";
#endif
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(thp, modes);
  if (modes.empty() || modes.find("[never]") != std::string::npos)
    GTEST_SKIP() << "transparent huge pages are off on this machine: " << modes;
  fs::path png = temp("huge.png");
  auto faults = [&](std::vector<std::string> env) {
    env.push_back(kGlChildEnv.front());
    ProcessResult r = run({FABRICA_BIN, "render", FABRICA_SCENES "/brain.toml", "--width", "1200",
                           "--height", "900", "-q", "-o", png.string()},
                          env);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.minor_faults;
  };
  const long asked = faults({}), refused = faults({"GLIBC_TUNABLES=glibc.malloc.hugetlb=0"});
  EXPECT_LT(2 * asked, refused) << asked << " page faults asked, " << refused << " refused";
  fs::remove(png);
}

TEST(RenderCli, AnUnknownOutputTypeIsRefusedBeforeAnyWork) {
  fs::path out = temp("brain.tif");
  ProcessResult r = run({FABRICA_BIN, "render", FABRICA_SCENES "/brain.toml", "-o", out.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(out.string() + ": output must be a .png or an .exr file"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(RenderCli, ABadSceneIsOneLineNamingTheKeyAndWritesNothing) {
  fs::path scene = temp("bad.toml"), png = temp("bad.png");
  std::ofstream(scene) << "[[object]]\nsource = \"" FABRICA_AAL
                          "\"\nlabels = [\"Hippocampus_L\"]\n"
                          "silhouette = { treshold = 0.3 }\n";
  ProcessResult r = run({FABRICA_BIN, "render", scene.string(), "-o", png.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(
      r.err.find(scene.string() +
                 ":4:16: \"treshold\": unknown key in silhouette (did you mean \"threshold\"?)"),
      std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_FALSE(fs::exists(png));
  fs::remove(scene);
}

// `fabrica render --explain`: the scene with every value resolved, the roles' defaults included,
// as TOML that loads again; nothing is rendered.
TEST(RenderCli, ExplainPrintsTheResolvedScene) {
  ProcessResult r =
      run({FABRICA_BIN, "render", std::string(FABRICA_SCENES) + "/brain.toml", "--explain"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("role = 'focus'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("width = 3.0"), std::string::npos) << "the focus role's line width";
  EXPECT_NE(r.out.find("[object.shade]"), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;
}

// A mesh from CGAL's demo data resampled into points, then drawn as a scene object.
TEST(ExtractCli, AMeshIsResampledIntoPointsAndRendersAsAnObject) {
  const std::string mesh = std::string(FABRICA_CGAL_MESHES) + "/head.off";
  fs::path ply = temp("head.ply"), scene = temp("head.toml"), png = temp("head.png");
  ProcessResult r =
      run({FABRICA_BIN, "extract", mesh, "--points", "3000", "--seed", "2", "-o", ply.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("3000 points"), std::string::npos) << r.out;
  const PointSet p = read_ply(ply);
  EXPECT_EQ(p.size(), 3000u);
  ASSERT_EQ(p.normals.size(), 3000u);
  EXPECT_GT(p.spacing, 0.0f);
  ProcessResult bad = run({FABRICA_BIN, "extract", mesh, "--label", "3", "-o", ply.string()});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--label is for volumes"), std::string::npos) << bad.err;
  std::ofstream(scene) << "[output]\nwidth = 320\nheight = 240\n[[object]]\nsource = \"" << mesh
                       << "\"\nshading = \"standard\"\n";
  ProcessResult drawn =
      run({FABRICA_BIN, "render", scene.string(), "-q", "-o", png.string()}, kGlChildEnv);
  ASSERT_EQ(drawn.code, 0) << drawn.err;
  EXPECT_TRUE(fs::exists(png));
  fs::remove(ply);
  fs::remove(scene);
  fs::remove(png);
}

// A raw XYZ cloud gets its normals estimated (CGAL) and is written as PLY.
TEST(ExtractCli, AnXyzCloudGetsNormals) {
  fs::path xyz = temp("cloud.xyz"), ply = temp("cloud.ply");
  {
    std::ofstream out(xyz);
    const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < 2000; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / 2000, r = std::sqrt(1.0 - z * z), a = golden * k;
      out << 15 * r * std::cos(a) << " " << 15 * r * std::sin(a) << " " << 15 * z << "\n";
    }
  }
  ProcessResult r = run({FABRICA_BIN, "extract", xyz.string(), "-q", "-o", ply.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const PointSet p = read_ply(ply);
  ASSERT_EQ(p.size(), 2000u);
  ASSERT_EQ(p.normals.size(), 2000u);
  std::size_t outward = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    outward += glm::dot(p.normals[k], glm::normalize(p.positions[k])) > 0.95f;
  EXPECT_EQ(outward, p.size());
  fs::remove(xyz);
  fs::remove(ply);
}

// fabrica extract VOLUME --mesh: the isosurface of a selection, read back as a mesh.
TEST(ExtractCli, MeshWritesTheIsosurfaceOfASelection) {
  fs::path obj = temp("hippocampus.obj");
  ProcessResult r = run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "Hippocampus_L", "--mesh",
                         "-o", obj.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_EQ(r.out.find("OBJWriter"), std::string::npos) << "OpenMesh's chatter: " << r.out;
  ProcessResult info = run({FABRICA_BIN, "info", obj.string()});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("kind         mesh"), std::string::npos) << info.out;
  ProcessResult stl = run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "--mesh", "-o",
                           temp("h.stl").string()});
  EXPECT_EQ(stl.code, 1);
  EXPECT_NE(stl.err.find("a mesh is written as .ply or .obj"), std::string::npos) << stl.err;
  EXPECT_FALSE(fs::exists(temp("h.stl")));
  fs::remove(obj);
}

// scenes/polygons.toml: the context and the container drawn as isosurfaces (polygon style), the
// focus as points. A polygon object's mesh is the isosurface `fabrica extract --mesh` writes,
// smoothed by the object's `smooth` steps.
TEST(RenderCli, ThePolygonsSceneDrawsIsosurfacesWithTheirSilhouettes) {
  fs::path png = temp("polygons.png"), ply = temp("caudate.ply");
  ProcessResult r = render_small(FABRICA_SCENES "/polygons.toml", png);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> rows = layer_rows(r.out);
  ASSERT_EQ(rows.size(), 4u) << r.out;
  EXPECT_EQ(rows[0].substr(2, 11), "hippocampus");
  EXPECT_NE(rows[0].find(" points "), std::string::npos) << rows[0];
  for (std::size_t k = 1; k < 4; ++k) {
    EXPECT_NE(rows[k].find(" triangles "), std::string::npos) << rows[k];
    EXPECT_NE(rows[k].find(" silhouette edges ("), std::string::npos) << rows[k];
  }
  EXPECT_EQ(rows[3].substr(2, 5), "brain");  // the translucent container last
  EXPECT_GT(fs::file_size(png), 1000u);
  // The caudate's triangles are those of its isosurface, smoothed 10 steps (the default).
  ProcessResult mesh = run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "Caudate_L", "--label",
                            "Caudate_R", "--mesh", "--smooth-mesh", "10", "-o", ply.string()});
  ASSERT_EQ(mesh.code, 0) << mesh.err;
  const auto at = mesh.out.find(" triangles");
  ASSERT_NE(at, std::string::npos) << mesh.out;
  const std::string count =
      mesh.out.substr(mesh.out.rfind(' ', at - 1) + 1, at - mesh.out.rfind(' ', at - 1) - 1);
  const std::string row = *std::find_if(
      rows.begin(), rows.end(), [](const std::string& l) { return l.find("caudate") == 2; });
  EXPECT_NE(row.find(" " + count + " triangles"), std::string::npos) << row << "\n" << mesh.out;
  fs::remove(png);
  fs::remove(ply);
}

// A point set has no faces: style = "polygons" on one is one line naming it, and nothing is
// written.
// A PLY point set of three points with normals, no faces.
void write_three_points(const fs::path& path) {
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty "
                         "float y\nproperty float z\nproperty float nx\nproperty float "
                         "ny\nproperty float nz\nend_header\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 "
                         "0 1\n";
}

TEST(RenderCli, APointSetCannotBeDrawnAsPolygons) {
  fs::path cloud = temp("cloud.ply"), scene = temp("cloud.toml"), png = temp("cloud.png");
  write_three_points(cloud);
  std::ofstream(scene) << "[[object]]\nsource = \"" << cloud.string()
                       << "\"\nstyle = \"polygons\"\n";
  ProcessResult r =
      run({FABRICA_BIN, "render", scene.string(), "-q", "-o", png.string()}, kGlChildEnv);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(cloud.string() + ": object \"object1\" is a point set, which has no faces"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_FALSE(fs::exists(png));
  fs::remove(cloud);
  fs::remove(scene);
}

// The container role draws polygons (the 2006 paper's container, Sec. 2.3): the brain of
// scenes/container.toml as its isosurface, with triangles; a point set, which has no faces, as
// points, as --explain says of it.
TEST(RenderCli, TheContainerRoleDrawsPolygonsAndAPointSetAsPoints) {
  ProcessResult explain =
      run({FABRICA_BIN, "render", FABRICA_SCENES "/container.toml", "--explain"}, kGlChildEnv);
  ASSERT_EQ(explain.code, 0) << explain.err;
  const std::size_t brain = explain.out.find("name = 'brain'");
  ASSERT_NE(brain, std::string::npos) << explain.out;
  EXPECT_NE(explain.out.find("style = 'polygons'", brain), std::string::npos) << explain.out;
  fs::path png = temp("container.png");
  ProcessResult r = run({FABRICA_BIN, "render", FABRICA_SCENES "/container.toml", "--width", "320",
                         "--height", "240", "-o", png.string()},
                        kGlChildEnv);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::size_t line = r.out.find("  brain ");
  ASSERT_NE(line, std::string::npos) << r.out;
  EXPECT_NE(r.out.substr(line, r.out.find('\n', line) - line).find(" triangles"), std::string::npos)
      << r.out;
  fs::remove(png);

  fs::path cloud = temp("shell.ply"), scene = temp("shell.toml");
  write_three_points(cloud);
  std::ofstream(scene) << "[[object]]\nsource = \"" << cloud.string()
                       << "\"\nrole = \"container\"\n";
  explain = run({FABRICA_BIN, "render", scene.string(), "--explain"}, kGlChildEnv);
  ASSERT_EQ(explain.code, 0) << explain.err;
  EXPECT_NE(explain.out.find("style = 'points'"), std::string::npos) << explain.out;
  r = run({FABRICA_BIN, "render", scene.string(), "-q", "-o", png.string()}, kGlChildEnv);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(png));
  for (const fs::path& p : {cloud, scene, png}) fs::remove(p);
}

// scenes/polygons.toml through `fabrica export svg`: each polygon object gets its faces and
// silhouette layers, the translucent container laid over last.
TEST(ExportCli, ThePolygonsSceneExportsItsFacesAndSilhouettes) {
  fs::path svg = temp("polygons.svg");
  ProcessResult r = run({FABRICA_BIN, "export", "svg", FABRICA_SCENES "/polygons.toml", "--width",
                         "320", "--height", "240", "-o", svg.string()},
                        kGlChildEnv);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(" triangles, "), std::string::npos) << r.out;
  std::ifstream in(svg);
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  std::vector<std::size_t> at;
  for (const char* layer :
       {"caudate / faces", "caudate / silhouette", "brain / faces", "brain / silhouette"}) {
    at.push_back(doc.find("inkscape:label=\"" + std::string(layer) + "\""));
    EXPECT_NE(at.back(), std::string::npos) << layer;
  }
  EXPECT_LT(at[1], at[2]);  // the opaque context before the translucent container
  fs::remove(svg);
}

}  // namespace
}  // namespace fabrica::test

namespace fabrica::test {
namespace {

// A NIfTI whose qform and sform disagree (tests/extract/nibabel_fixtures.py, nibabel's):
// `fabrica info` shows both and says which it takes, warning once; extract places the points by
// the sform, or by the qform with --transform qform.
TEST(ExtractCli, ANiftiOfTwoTransformsIsPlacedByItsSform) {
  const fs::path dir = temp("nibabel");
  fs::create_directories(dir);
  const ProcessResult made =
      run({"/usr/bin/python3", FABRICA_NIBABEL_FIXTURES, "write", dir.string()});
  ASSERT_EQ(made.code, 0) << made.err;
  const std::string file = (dir / "disagree.nii.gz").string();
  const ProcessResult info = run({FABRICA_BIN, "info", file});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("transform    sform"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("qform      code 2"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("sform      code 4"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("(they disagree)"), std::string::npos) << info.out;
  std::size_t warnings = 0;
  for (std::size_t at = 0; (at = info.err.find("warning: ", at)) != std::string::npos; ++at)
    ++warnings;
  EXPECT_EQ(warnings, 1u) << info.err;
  EXPECT_NE(info.err.find(file + ": the qform and the sform disagree"), std::string::npos)
      << info.err;

  const fs::path by_s = dir / "s.ply", by_q = dir / "q.ply";
  ASSERT_EQ(run({FABRICA_BIN, "extract", file, "--label", "1", "-q", "-o", by_s.string()}).code, 0);
  ASSERT_EQ(run({FABRICA_BIN, "extract", file, "--label", "1", "-q", "--transform", "qform", "-o",
                 by_q.string()})
                .code,
            0);
  const Bounds s = read_ply(by_s).bounds(), q = read_ply(by_q).bounds();
  // The two transforms put the block about 100 mm apart.
  EXPECT_GT(glm::length(glm::dvec3(s.lo) - glm::dvec3(q.lo)), 50.0);
  const ProcessResult bad = run({FABRICA_BIN, "extract", file, "--label", "1", "--transform",
                                 "xform", "-o", (dir / "x.ply").string()});
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--transform must be auto, qform or sform"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "x.ply"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fabrica::test
