// Reading volumes through ITK: geometry in RAS millimetres, every format, DICOM series.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>

#include "fabrica/extract/scene_objects.h"
#include "fabrica/extract/selection.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "itk_support.h"
#include "layered_seg.h"
#include "phantoms.h"

namespace fabrica::test {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Phantom rotated_ellipsoid() {
  Phantom e = ellipsoid(glm::dvec3(9, 7, 5), glm::dvec3(0.9, 1.1, 2.0));
  e.grid.direction =
      glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.4, glm::normalize(glm::dvec3(0.3, -1, 2))));
  e.grid.origin = glm::dvec3(-20.5, 33.25, 7);
  return e;
}

void expect_same_grid(const Grid& a, const Grid& b, double tol) {
  for (int ax = 0; ax < 3; ++ax) {
    EXPECT_EQ(a.size[ax], b.size[ax]);
    EXPECT_NEAR(a.spacing[ax], b.spacing[ax], tol);
    EXPECT_NEAR(a.origin[ax], b.origin[ax], tol);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(a.direction[ax][r], b.direction[ax][r], tol);
  }
}

class FormatTest : public ::testing::TestWithParam<const char*> {};

TEST_P(FormatTest, GeometryAndLabelsSurviveAWriteAndRead) {
  Phantom e = rotated_ellipsoid();
  for (auto& l : e.labels) l *= 7;
  fs::path file = temp_dir("fmt") / (std::string("ellipsoid") + GetParam());
  itk_write(e.labels, e.grid, file);
  LabelVolume v = read_label_volume(file);
  expect_same_grid(v.grid, e.grid, 1e-4);
  EXPECT_EQ(v.labels, e.labels);
  ImageInfo info = read_image_info(file);
  EXPECT_TRUE(info.integral);
  fs::remove_all(file.parent_path());
}

INSTANTIATE_TEST_SUITE_P(Formats, FormatTest,
                         ::testing::Values(".nii.gz", ".nii", ".nrrd", ".mha", ".mhd"));

TEST(VolumeIo, ADicomSeriesFolderReadsAsOneVolume) {
  Phantom e = ellipsoid(glm::dvec3(9, 7, 5), glm::dvec3(0.8, 0.8, 2.5));
  e.grid.origin = glm::dvec3(-12, 30, -4);
  fs::path dir = temp_dir("dicom");
  itk_write_dicom(e.labels, e.grid, dir / "series");
  LabelVolume v = read_label_volume(dir / "series");
  expect_same_grid(v.grid, e.grid, 1e-3);
  EXPECT_EQ(v.labels, e.labels);

  // An oblique acquisition: the direction cosines survive, and so the RAS positions.
  e.grid.direction =
      glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.5, glm::normalize(glm::dvec3(1, -2, 0.5))));
  itk_write_dicom(e.labels, e.grid, dir / "oblique");
  LabelVolume o = read_label_volume(dir / "oblique");
  expect_same_grid(o.grid, e.grid, 1e-3);
  EXPECT_EQ(o.labels, e.labels);

  // One slice of it on its own is refused, with the way to read it: its folder.
  const fs::path slice = dir / "series" / "slice002.dcm";
  try {
    read_label_volume(slice);
    ADD_FAILURE() << slice << " was read";
  } catch (const Error& x) {
    EXPECT_NE(std::string(x.what()).find(slice.string() + ": a single DICOM file"),
              std::string::npos)
        << x.what();
    EXPECT_NE(std::string(x.what()).find("from the folder that holds it"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(VolumeIo, SlicerSegNrrdNamesItsSegments) {
  Phantom s = sphere(5);
  for (auto& l : s.labels) l *= 3;
  fs::path file = temp_dir("seg") / "liver.seg.nrrd";
  itk_write(s.labels, s.grid, file,
            {{"Segment0_Name", "liver"},
             {"Segment0_LabelValue", "3"},
             {"Segment0_Layer", "0"},
             {"Segment0_Color", "0.866667 0.509804 0.396078"}});
  LabelVolume v = read_label_volume(file);
  ASSERT_TRUE(v.table);
  EXPECT_EQ(v.table->find("liver"), 3);
  ASSERT_NE(v.table->colour_of(3), nullptr);  // Slicer writes 0-1: 221 130 101
  EXPECT_EQ(*v.table->colour_of(3), (std::array<std::uint8_t, 3>{221, 130, 101}));
  itk_write(s.labels, s.grid, file, {{"Segment0_Name", "liver"}, {"Segment0_Color", "0.5 2 0"}});
  EXPECT_THROW(read_label_volume(file), Error);
  fs::remove_all(file.parent_path());
}

TEST(VolumeIo, SlicerLayeredSegNrrdKeepsOverlappingSegmentsWhole) {
  const fs::path dir = temp_dir("layered"), file = dir / "abdomen.seg.nrrd";
  const test::Layered m = test::write_layered(file);
  const LabelVolume v = read_label_volume(file);
  ASSERT_EQ(v.layers.size(), 2u);
  ASSERT_TRUE(v.table);
  const std::int64_t liver = *v.table->find("liver"), tumour = *v.table->find("tumour"),
                     vessel = *v.table->find("vessel");
  EXPECT_EQ(liver, 1);
  EXPECT_EQ(vessel, 2);
  EXPECT_EQ(tumour, kLayerStride + 1);
  ASSERT_NE(v.table->colour_of(liver), nullptr);
  EXPECT_EQ(*v.table->colour_of(liver), (std::array<std::uint8_t, 3>{221, 130, 101}));
  const ImageInfo info = read_image_info(file);
  EXPECT_EQ(info.layers, 2);
  EXPECT_EQ(info.grid.size, (std::array<std::int64_t, 3>{24, 24, 24}));
  // Each segment whole, the tumour's voxels in the liver's too.
  auto count = [](const std::vector<std::uint8_t>& mask) {
    return static_cast<std::int64_t>(std::count(mask.begin(), mask.end(), 1));
  };
  const auto counts = label_counts(v);
  EXPECT_EQ(counts.at(1), count(m.liver));
  EXPECT_EQ(counts.at(kLayerStride + 1), count(m.tumour));
  EXPECT_EQ(counts.at(2), count(m.vessel));
  ASSERT_GT(count(m.tumour), 50);
  for (const auto& [label, mask] : std::vector<std::pair<std::int32_t, std::vector<std::uint8_t>>>{
           {1, m.liver}, {kLayerStride + 1, m.tumour}, {2, m.vessel}}) {
    std::vector<std::int32_t> storage;
    const auto& labels = labels_for(v, {label}, storage);
    ASSERT_EQ(labels.size(), mask.size());
    for (std::size_t k = 0; k < mask.size(); ++k)
      ASSERT_EQ(labels[k] == label, mask[k] == 1) << label << " at voxel " << k;
  }
  // The combined map: each voxel's first segment, the liver where the tumour is too.
  for (std::size_t k = 0; k < m.liver.size(); ++k)
    ASSERT_EQ(v.labels[k], m.liver[k] ? 1 : m.vessel[k] ? 2 : 0) << k;
  // A scene's liver and its tumour, each whole, from one read: the tumour's points inside the
  // liver's bounds.
  SceneVolumes volumes;
  ObjectSpec liver_object, tumour_object;
  liver_object.source = tumour_object.source = file;
  liver_object.labels = {"liver"};
  tumour_object.labels = {"tumour"};
  const PointSet a = volumes.geometry(liver_object).points,
                 b = volumes.geometry(tumour_object).points;
  ASSERT_GT(b.size(), 100u);
  EXPECT_GT(a.size(), 5 * b.size());
  const Bounds la = a.bounds(), lb = b.bounds();
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(lb.lo[k], la.lo[k]);
    EXPECT_LT(lb.hi[k], la.hi[k]);
  }
  EXPECT_EQ(volumes.volumes_read(), 1u);
  // Segments, not intensities; a layer the file has not; a value past the numbering.
  EXPECT_THROW(read_intensity_volume(file), Error);
  for (const auto& [layer, message] : std::vector<std::pair<std::string, std::string>>{
           {"2", "Segment1_Layer is not one of the file's 2 layers"},
           {"", "Segment1_Layer is missing in a file of 2 layers"}}) {
    test::write_layered(file, layer);
    try {
      read_label_volume(file);
      ADD_FAILURE() << "a segment with layer '" << layer << "' was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

// MetaImage headers pass a strict line check before ITK 5.2's MetaIO sees them (which aborts,
// hangs or takes a printf format from a damaged one). A slice-per-file image with a pattern
// reads through it; each kind of damage is refused with its line.
TEST(VolumeIo, MetaImageSlicePatternsReadAndDamagedHeadersAreRefused) {
  const fs::path dir = temp_dir("mhd");
  for (int z = 1; z <= 4; ++z) {
    char name[32];
    std::snprintf(name, sizeof name, "slice%03d.raw", z);
    std::string bytes(12, '\0');
    for (int i = 0; i < 12; ++i) bytes[i] = static_cast<char>(z * 16 + i);
    std::ofstream(dir / name, std::ios::binary) << bytes;
  }
  const auto header = [&](const std::string& name, const std::string& ndims,
                          const std::string& extra, const std::string& data) {
    std::ofstream(dir / name) << "ObjectType = Image\nNDims = " << ndims
                              << "\nDimSize = 4 3 4\nElementSpacing = 0.5 0.5 2\n"
                              << extra << "ElementType = MET_UCHAR\nElementDataFile = " << data
                              << "\n";
    return dir / name;
  };
  const LabelVolume v = read_label_volume(header("ok.mhd", "3", "", "slice%03d.raw 1 4 1"));
  ASSERT_EQ(v.labels.size(), 48u);
  for (int z = 0; z < 4; ++z)
    for (int i = 0; i < 12; ++i) EXPECT_EQ(v.labels[z * 12 + i], (z + 1) * 16 + i);
  EXPECT_DOUBLE_EQ(v.grid.spacing.z, 2.0);
  EXPECT_EQ(
      read_label_volume(header("utf8.mhd", "3", "Comment = M\xc3\xbcller\n", "slice%03d.raw 1 4 1"))
          .labels,
      v.labels);
  const auto refused = [&](const fs::path& file, const std::string& says) {
    try {
      read_label_volume(file);
      ADD_FAILURE() << file << " was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(file.string() + ":"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused(header("ndims.mhd", "11", "", "slice%03d.raw 1 4 1"), "NDims must be 1 to 10");
  refused(header("format.mhd", "3", "", "slice%s.raw 1 4 1"), "other than one %d");
  refused(header("two.mhd", "3", "", "s%d-%d.raw 1 4 1"), "other than one %d");
  refused(header("step.mhd", "3", "", "slice%03d.raw 1 4 0"), "step by 1 or more");
  refused(header("words.mhd", "3", "", "slice%03d.raw"), "'NAME FIRST LAST STEP'");
  refused(header("key.mhd", "3", std::string(70, 'K') + " = 1\n", "LOCAL"), "a key is a letter");
  refused(header("empty.mhd", "3", "Offset =\n", "LOCAL"), "Offset has no value");
  refused(header("nul.mhd", "3", std::string("Comment = a\0b\n", 14), "LOCAL"),
          "a control character in the value of Comment");
  fs::remove_all(dir);
}

TEST(VolumeIo, FloatLabelsMustBeIntegers) {
  Phantom s = sphere(4);
  std::vector<float> values(s.labels.begin(), s.labels.end());
  values[values.size() / 2] = 0.5f;
  fs::path file = temp_dir("float") / "half.nii";
  itk_write_float(values, s.grid, file);
  try {
    read_label_volume(file);
    FAIL() << "accepted a non-integer label";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a label"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("half.nii"), std::string::npos) << e.what();
  }
  IntensityVolume iv = read_intensity_volume(file);
  EXPECT_FLOAT_EQ(iv.values[values.size() / 2], 0.5f);
  fs::remove_all(file.parent_path());
}

TEST(VolumeIo, OrientationNamesTheAxes) {
  Grid g;
  EXPECT_EQ(g.orientation(), "RAS");
  g.direction = glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1));
  EXPECT_EQ(g.orientation(), "LPS");
}

}  // namespace
}  // namespace fabrica::test
