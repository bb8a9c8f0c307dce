// Reading volumes through ITK: geometry in RAS millimetres, every format, DICOM series.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "itk_support.h"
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
  fs::remove_all(dir);
}

TEST(VolumeIo, SlicerSegNrrdNamesItsSegments) {
  Phantom s = sphere(5);
  for (auto& l : s.labels) l *= 3;
  fs::path file = temp_dir("seg") / "liver.seg.nrrd";
  itk_write(s.labels, s.grid, file,
            {{"Segment0_Name", "liver"}, {"Segment0_LabelValue", "3"}, {"Segment0_Layer", "0"}});
  LabelVolume v = read_label_volume(file);
  ASSERT_TRUE(v.table);
  EXPECT_EQ(v.table->find("liver"), 3);
  fs::remove_all(file.parent_path());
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
