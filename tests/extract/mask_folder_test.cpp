// A folder of masks as one source (extract/src/mask_folder.cpp), as TotalSegmentator writes
// them: written by nibabel (tests/extract/nibabel_fixtures.py masks), each file one label named
// by its file name, on the masks' grid; masks of another grid, or a file of two labels, refused
// naming the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "../cli/nifti_writer.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;

const fs::path& folders() {
  static fs::path dir;
  static struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } cleanup;
  if (dir.empty()) {
    dir = fs::path(::testing::TempDir()) / ("fabrica_masks_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const test::ProcessResult r =
        test::run({"/usr/bin/python3", FABRICA_NIBABEL_FIXTURES, "masks", dir.string()});
    EXPECT_EQ(r.code, 0) << r.err;
  }
  return dir;
}

std::string error_of(const fs::path& p) {
  try {
    ReadOptions quiet;
    quiet.warning = [](const std::string&) {};
    read_label_volume(p, quiet);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MaskFolder, EachFileIsALabelNamedByItsFile) {
  const fs::path masks = folders() / "masks";
  std::vector<std::string> warnings;
  ReadOptions o;
  o.warning = [&](const std::string& w) { warnings.push_back(w); };
  const LabelVolume v = read_label_volume(masks, o);
  const LabelVolume liver = read_label_volume(masks / "liver.nii.gz");
  EXPECT_EQ(v.grid.size, liver.grid.size);
  EXPECT_LT(glm::length(v.grid.origin - liver.grid.origin), 1e-9);
  ASSERT_TRUE(v.table);
  EXPECT_EQ(v.table->source, masks);
  // Labels in the files' order by name.
  EXPECT_EQ(v.table->find("kidney_left"), 1);
  EXPECT_EQ(v.table->find("liver"), 2);
  EXPECT_EQ(v.table->find("spleen"), 3);
  std::int64_t count[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < v.labels.size(); ++k) {
    ASSERT_GE(v.labels[k], 0);
    ASSERT_LE(v.labels[k], 3);
    ++count[v.labels[k]];
    // Every voxel of the liver's own file is the liver's here, or the kidney's where they meet.
    if (liver.labels[k]) {
      EXPECT_TRUE(v.labels[k] == 2 || v.labels[k] == 1) << k;
    }
  }
  EXPECT_EQ(count[1], 4 * 5 * 4);              // kidney_left, whole: it comes first
  EXPECT_EQ(count[2], 7 * 6 * 5 - 2 * 2 * 2);  // liver, less what the kidney keeps
  EXPECT_EQ(count[3], 5 * 5 * 5);              // spleen
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("8 voxels lie in more than one mask"), std::string::npos)
      << warnings[0];
  EXPECT_TRUE(read_image_info(masks).integral);
}

TEST(MaskFolder, OtherGridsAndLabelMapsAreRefusedNamingTheFile) {
  const std::string grid = error_of(folders() / "mismatch");
  EXPECT_NE(grid.find("zz_moved.nii.gz"), std::string::npos) << grid;
  EXPECT_NE(grid.find("grid differs"), std::string::npos) << grid;
  const std::string two = error_of(folders() / "twolabels");
  EXPECT_NE(two.find("kidney_left.nii.gz"), std::string::npos) << two;
  EXPECT_NE(two.find("not a mask"), std::string::npos) << two;
  // Intensities are not what a folder of masks holds.
  try {
    read_intensity_volume(folders() / "masks");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("a folder of masks"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fabrica
