// FreeSurfer's MGH volumes (extract/src/mgh.cpp): files written by nibabel
// (tests/extract/nibabel_fixtures.py mgh), .mgz and .mgh, of each voxel type FreeSurfer writes,
// placed where nibabel places them; several frames, damaged headers and cut data refused in
// one line naming the file.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../cli/nifti_writer.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;

struct Written {
  fs::path dir;
  std::map<std::string, glm::dmat4> affine;  // nibabel's, by file name
};

const Written& written() {
  static Written w;
  static struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      if (!w.dir.empty()) fs::remove_all(w.dir, ec);
    }
  } cleanup;
  if (w.dir.empty()) {
    w.dir = fs::path(::testing::TempDir()) / ("fabrica_mgh_" + std::to_string(getpid()));
    fs::create_directories(w.dir);
    const test::ProcessResult r =
        test::run({"/usr/bin/python3", FABRICA_NIBABEL_FIXTURES, "mgh", w.dir.string()});
    EXPECT_EQ(r.code, 0) << r.err;
    std::istringstream lines(r.out);
    std::string name;
    while (lines >> name) {
      glm::dmat4 m(1.0);
      for (int row = 0; row < 3; ++row)
        for (int c = 0; c < 4; ++c) lines >> m[c][row];
      w.affine[name] = m;
    }
  }
  return w;
}

std::string error_of(const fs::path& p) {
  try {
    read_label_volume(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Mgh, EveryVoxelTypeLandsWhereNibabelPutsIt) {
  const Written& w = written();
  ASSERT_EQ(w.affine.size(), 4u);
  for (const auto& [name, m] : w.affine) {
    SCOPED_TRACE(name);
    const fs::path path = w.dir / name;
    const ImageInfo info = read_image_info(path);
    EXPECT_EQ(info.integral, name.rfind("labels", 0) == 0);
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 ijk(c & 1 ? 19.0 : 0.0, c & 2 ? 15.0 : 0.0, c & 4 ? 11.0 : 0.0);
      EXPECT_LT(glm::length(info.grid.world(ijk) - glm::dvec3(m * glm::dvec4(ijk, 1.0))), 1e-3);
    }
    // The labelled block (i 3..8, j 4..9, k 2..6) where nibabel's affine puts its centre.
    glm::dvec3 sum(0);
    std::int64_t n = 0, at = 0;
    std::vector<double> values;
    if (info.integral) {
      const LabelVolume v = read_label_volume(path);
      for (auto l : v.labels) values.push_back(l);
    } else {
      const IntensityVolume v = read_intensity_volume(path);
      for (auto x : v.values) values.push_back(x);
    }
    ASSERT_EQ(values.size(), 20u * 16 * 12);
    for (int k = 0; k < 12; ++k)
      for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 20; ++i, ++at)
          if (values[static_cast<std::size_t>(at)] == 1) {
            sum += info.grid.world(glm::dvec3(i, j, k));
            ++n;
          }
    EXPECT_EQ(n, 6 * 6 * 5);
    EXPECT_LT(glm::length(sum / double(n) - glm::dvec3(m * glm::dvec4(5.5, 6.5, 4.0, 1.0))), 1e-3);
  }
}

TEST(Mgh, FramesAndDamageAreRefusedNamingTheFile) {
  const Written& w = written();
  const std::string frames = error_of(w.dir / "frames.mgz");
  EXPECT_NE(frames.find("frames.mgz"), std::string::npos) << frames;
  EXPECT_NE(frames.find("2 frames"), std::string::npos) << frames;
  // The .mgh's bytes, cut inside the header, cut in the voxels, and with another version.
  std::string bytes;
  {
    std::ifstream in(w.dir / "labels_i16.mgh", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 284u + 20 * 16 * 12 * 2);
  auto variant = [&](const std::string& name, const std::string& content) {
    const fs::path p = w.dir / name;
    std::ofstream(p, std::ios::binary) << content;
    return error_of(p);
  };
  const std::string header = variant("header.mgh", bytes.substr(0, 50));
  EXPECT_NE(header.find("header.mgh"), std::string::npos) << header;
  EXPECT_NE(header.find("MGH header"), std::string::npos) << header;
  const std::string cut = variant("cut.mgh", bytes.substr(0, 284 + 1000));
  EXPECT_NE(cut.find("cut.mgh"), std::string::npos) << cut;
  EXPECT_NE(cut.find("truncated"), std::string::npos) << cut;
  std::string other = bytes;
  other[3] = 2;
  const std::string version = variant("version.mgh", other);
  EXPECT_NE(version.find("MGH version 2"), std::string::npos) << version;
  std::string type = bytes;
  type[23] = 7;
  EXPECT_NE(variant("type.mgh", type).find("voxel type 7"), std::string::npos);
  // A header claiming far more voxels than the file holds: refused from the header alone,
  // before anything is allocated for them.
  std::string huge = bytes.substr(0, 284 + 64);
  for (int a = 0; a < 3; ++a) {  // 200 x 200 x 200 int16 voxels: 16 MB in 348 bytes
    huge[4 + 4 * a] = huge[5 + 4 * a] = huge[6 + 4 * a] = 0;
    huge[7 + 4 * a] = static_cast<char>(200);
  }
  try {
    const fs::path p = w.dir / "huge.mgh";
    std::ofstream(p, std::ios::binary) << huge;
    read_image_info(p);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than the file can hold"), std::string::npos)
        << e.what();
  }
  // A .mgz whose gzip stream ends early.
  std::string packed;
  {
    std::ifstream in(w.dir / "labels_i32.mgz", std::ios::binary);
    packed.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string short_gz = variant("short.mgz", packed.substr(0, packed.size() / 2));
  EXPECT_NE(short_gz.find("short.mgz"), std::string::npos) << short_gz;
}

}  // namespace
}  // namespace fabrica
