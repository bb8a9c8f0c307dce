// NIfTI geometry as the neuroimaging tools read it: files written by nibabel
// (tests/extract/nibabel_fixtures.py), rotated, anisotropic, off-origin, sheared, with qform
// and sform agreeing or not, placed where nibabel places them; the atlases of mricron-data
// together, each structure where nibabel puts it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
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

struct Fixture {
  int qform_code = 0, sform_code = 0;
  glm::dmat4 placed{1.0}, qform{1.0};  // nibabel's affine, and the qform
};

glm::dmat4 rows(const std::vector<double>& v, std::size_t at) {
  glm::dmat4 m(1.0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m[c][r] = v.at(at + 4 * r + c);
  return m;
}

// Writes the fixtures once into a folder of this process.
const std::map<std::string, Fixture>& fixtures(fs::path& dir) {
  static fs::path folder;
  static std::map<std::string, Fixture> all;
  static struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      if (!folder.empty()) fs::remove_all(folder, ec);
    }
  } cleanup;
  if (all.empty()) {
    folder = fs::path(::testing::TempDir()) / ("fabrica_nifti_" + std::to_string(getpid()));
    fs::create_directories(folder);
    const test::ProcessResult r =
        test::run({"/usr/bin/python3", FABRICA_NIBABEL_FIXTURES, "write", folder.string()});
    EXPECT_EQ(r.code, 0) << r.err;
    std::istringstream lines(r.out);
    std::string name;
    for (Fixture f; lines >> name >> f.qform_code >> f.sform_code;) {
      std::vector<double> v(24);
      for (double& x : v) lines >> x;
      f.placed = rows(v, 0);
      f.qform = rows(v, 12);
      all[name] = f;
    }
  }
  dir = folder;
  return all;
}

// The largest distance between where `g` and `m` put the volume's eight corners.
double corner_error(const Grid& g, const glm::dmat4& m) {
  double worst = 0;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 ijk(c & 1 ? double(g.size[0] - 1) : 0.0, c & 2 ? double(g.size[1] - 1) : 0.0,
                         c & 4 ? double(g.size[2] - 1) : 0.0);
    worst = std::max(worst, glm::length(g.world(ijk) - glm::dvec3(m * glm::dvec4(ijk, 1.0))));
  }
  return worst;
}

// The centre of label 1's voxels (the fixtures' block at i 3..8, j 4..9, k 2..6).
glm::dvec3 centre_of(const LabelVolume& v, std::int32_t label) {
  glm::dvec3 sum(0);
  std::int64_t n = 0, at = 0;
  for (std::int64_t k = 0; k < v.grid.size[2]; ++k)
    for (std::int64_t j = 0; j < v.grid.size[1]; ++j)
      for (std::int64_t i = 0; i < v.grid.size[0]; ++i, ++at)
        if (v.labels[static_cast<std::size_t>(at)] == label) {
          sum += v.grid.world(glm::dvec3(i, j, k));
          ++n;
        }
  return n ? sum / double(n) : glm::dvec3(NAN);
}

TEST(NiftiGeometry, EveryFixtureLandsWhereNibabelPutsIt) {
  fs::path dir;
  const auto& all = fixtures(dir);
  ASSERT_EQ(all.size(), 6u);
  for (const auto& [name, f] : all) {
    SCOPED_TRACE(name);
    std::vector<std::string> warnings;
    ReadOptions o;
    o.warning = [&](const std::string& w) { warnings.push_back(w); };
    const fs::path path = dir / (name + ".nii.gz");
    const ImageInfo info = read_image_info(path, o);
    EXPECT_LT(corner_error(info.grid, f.placed), 1e-3);
    ASSERT_TRUE(info.nifti);
    EXPECT_EQ(info.nifti->qform_code, f.qform_code);
    EXPECT_EQ(info.nifti->sform_code, f.sform_code);
    EXPECT_EQ(info.nifti->used, f.sform_code > 0 ? "sform" : "qform");
    // Warned once where the two disagree (the sheared sform and the moved qform), never else.
    const bool disagree = name == "disagree" || name == "sheared_sform";
    ASSERT_EQ(warnings.size(), disagree ? 1u : 0u);
    if (disagree) {
      EXPECT_NE(warnings[0].find(path.string()), std::string::npos) << warnings[0];
      EXPECT_NE(warnings[0].find("using the sform"), std::string::npos) << warnings[0];
      EXPECT_EQ(warnings[0].find('\n'), std::string::npos);
    }
    // The voxels too: the labelled block's centre where nibabel's affine puts it.
    const LabelVolume v = read_label_volume(path, o);
    const glm::dvec3 expected(f.placed * glm::dvec4(5.5, 6.5, 4.0, 1.0));
    EXPECT_LT(glm::length(centre_of(v, 1) - expected), 1e-3);
  }
}

TEST(NiftiGeometry, AShearedSformIsKeptExactly) {
  fs::path dir;
  const Fixture f = fixtures(dir).at("sheared_sform");
  const Grid g = read_image_info(dir / "sheared_sform.nii.gz", {}).grid;
  // Columns of the grid's transform are the sform's, sheared (not orthogonal).
  for (int a = 0; a < 3; ++a)
    EXPECT_LT(glm::length(g.direction[a] * g.spacing[a] - glm::dvec3(f.placed[a])), 1e-5);
  EXPECT_GT(std::abs(glm::dot(g.direction[0], g.direction[1])), 0.05);
}

// Fabrica reads the voxels of a file ITK refuses for its geometry itself: cut short, it is an
// error naming the file, as ITK's are.
TEST(NiftiGeometry, AShearedFileCutShortIsRefused) {
  fs::path dir;
  fixtures(dir);
  test::NiftiSpec spec;
  spec.dims = {20, 16, 12};
  spec.data = std::string(20 * 16 * 12 / 2, '\1');  // half the voxels
  const fs::path cut = dir / "cut.nii";
  test::write_nifti(cut, spec);
  // Give it the sheared fixture's transforms: qform_code 0, sform sheared, sform_code 2.
  {
    std::fstream f(cut, std::ios::in | std::ios::out | std::ios::binary);
    const short qcode = 0, scode = 2;
    const float srow[12] = {1, 0.3f, 0, 0, 0, 1, 0.2f, 0, 0, 0, 1, 0};
    f.seekp(252);
    f.write(reinterpret_cast<const char*>(&qcode), 2);
    f.write(reinterpret_cast<const char*>(&scode), 2);
    f.seekp(280);
    f.write(reinterpret_cast<const char*>(srow), sizeof srow);
  }
  try {
    read_label_volume(cut, {});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.nii"), std::string::npos) << e.what();
  }
}

TEST(NiftiGeometry, TheOverrideTakesTheOtherTransform) {
  fs::path dir;
  const auto& all = fixtures(dir);
  ReadOptions q;
  q.transform = NiftiTransform::qform;
  std::vector<std::string> warnings;
  q.warning = [&](const std::string& w) { warnings.push_back(w); };
  const ImageInfo info = read_image_info(dir / "disagree.nii.gz", q);
  EXPECT_LT(corner_error(info.grid, all.at("disagree").qform), 1e-3);
  EXPECT_EQ(info.nifti->used, "qform");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("using the qform (asked for)"), std::string::npos) << warnings[0];
  // Asking for a transform the file does not have names the file and the code.
  ReadOptions s;
  s.transform = NiftiTransform::sform;
  try {
    read_image_info(dir / "qform_only.nii.gz", s);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("qform_only.nii.gz"), std::string::npos) << what;
    EXPECT_NE(what.find("sform_code is 0"), std::string::npos) << what;
  }
  EXPECT_EQ(parse_nifti_transform("qform"), NiftiTransform::qform);
  EXPECT_EQ(parse_nifti_transform("auto"), NiftiTransform::automatic);
  EXPECT_FALSE(parse_nifti_transform("xform"));
}

// The atlases of one template space in mricron-data, seven of which have a qform that is not their
// sform (by 2 to 180 mm; one upside down): each structure's centre within a voxel of nibabel's.
TEST(NiftiGeometry, TheAtlasesOfMricronDataAgreeWithNibabel) {
  const fs::path templates = fs::path(FABRICA_AAL).parent_path();
  std::vector<std::string> args{"/usr/bin/python3", FABRICA_NIBABEL_FIXTURES, "centres"};
  for (const char* name :
       {"aal.nii.gz", "AICHAmc.nii.gz", "HarvardOxford-cort-maxprob-thr0-1mm.nii.gz",
        "JHU-WhiteMatter-labels-1mm.nii.gz", "JHU-WhiteMatter-labels-2mm.nii.gz",
        "inia19-NeuroMaps.nii.gz", "jhu189.nii.gz", "natbrainlab.nii.gz"})
    if (fs::exists(templates / name)) args.push_back((templates / name).string());
  ASSERT_GE(args.size(), 9u) << "mricron-data's atlases";
  const test::ProcessResult r = test::run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string file;
  int label = 0, checked = 0;
  for (glm::dvec3 c; lines >> file >> label >> c.x >> c.y >> c.z; ++checked) {
    SCOPED_TRACE(file);
    ReadOptions quiet;
    quiet.warning = [](const std::string&) {};
    const LabelVolume v = read_label_volume(file, quiet);
    const double voxel = std::max({v.grid.spacing.x, v.grid.spacing.y, v.grid.spacing.z});
    EXPECT_LT(glm::length(centre_of(v, label) - c), voxel) << label;
  }
  EXPECT_EQ(checked, int(args.size()) - 3);
}

}  // namespace
}  // namespace fabrica
