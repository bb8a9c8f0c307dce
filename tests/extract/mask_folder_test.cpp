// A folder of masks as one source (extract/src/mask_folder.cpp), as TotalSegmentator writes
// them: written by nibabel (tests/extract/nibabel_fixtures.py masks), each file one label named
// by its file name, on the masks' grid; masks of another grid, or a file of two labels, refused
// naming the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "../cli/nifti_writer.h"
#include "fabrica/extract/scene_objects.h"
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

// A scene naming the folder two ways ("masks/" and "masks", as people type it) reads it once.
TEST(MaskFolder, ASceneReadsTheFolderOnceHoweverItIsSpelt) {
  SceneVolumes volumes;
  for (const std::string& spelling :
       {(folders() / "masks").string() + "/", (folders() / "masks").string(),
        (folders() / "masks" / "." / "").string()}) {
    ObjectSpec o;
    o.name = "liver";
    o.source = spelling;
    o.labels = {"liver"};
    EXPECT_FALSE(volumes.geometry(o).points.empty()) << spelling;
  }
  EXPECT_EQ(volumes.volumes_read(), 1u);
}

// TotalSegmentator's multi-label file (--ml) names its labels, with colours, in a NIfTI header
// extension (code 0: a CaretExtension's LabelTable, as nibabel_fixtures.py multilabel writes it
// the way TotalSegmentator's add_label_map_to_nifti() does; Connectome Workbench's code 30 alike).
// Those names come before a table beside; an extension of another kind leaves the table beside.
TEST(MultiLabelNifti, NamesAndColoursComeFromTheHeaderExtension) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("fabrica_ml_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const test::ProcessResult r =
      test::run({"/usr/bin/python3", FABRICA_NIBABEL_FIXTURES, "multilabel", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  using Rgb = std::array<std::uint8_t, 3>;
  const LabelVolume ts = read_label_volume(dir / "ts.nii.gz");
  ASSERT_TRUE(ts.table);
  EXPECT_EQ(ts.table->source, dir / "ts.nii.gz");
  EXPECT_EQ(ts.table->find("spleen"), 1);
  EXPECT_EQ(ts.table->find("kidney_right"), 2);
  EXPECT_EQ(ts.table->find("liver & gallbladder"), 5);
  ASSERT_NE(ts.table->colour_of(5), nullptr);
  EXPECT_EQ(*ts.table->colour_of(5), (Rgb{255, 128, 0}));
  EXPECT_EQ(*ts.table->colour_of(2), (Rgb{0, 255, 0}));
  const LabelVolume caret = read_label_volume(dir / "caret.nii");
  ASSERT_TRUE(caret.table);
  EXPECT_EQ(caret.table->find("kidney_right"), 2);
  EXPECT_EQ(caret.table->names.size(), 2u);
  const LabelVolume other = read_label_volume(dir / "other.nii.gz");
  ASSERT_TRUE(other.table);
  EXPECT_EQ(other.table->find("beside_five"), 5);
  const std::string bad_xml = error_of(dir / "badxml.nii.gz");
  EXPECT_EQ(
      bad_xml.rfind(
          (dir / "badxml.nii.gz").string() + ": header extension's label table is not XML", 0),
      0u)
      << bad_xml;
  EXPECT_EQ(bad_xml.find('\n'), std::string::npos) << bad_xml;
  const std::string bad_key = error_of(dir / "badkey.nii.gz");
  EXPECT_NE(bad_key.find("a Label's Key 'two' is not a whole number"), std::string::npos)
      << bad_key;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fabrica
