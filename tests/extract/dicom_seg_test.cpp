// DICOM SEG (extract/src/dicom_seg.cpp) against files written by DCMTK's dcmseg as dcmqi writes
// them: oblique, anisotropic and off-origin, frames in any order and only where a segment is,
// overlapping segments, fractional frames, a SEG beside its CT series, and malformed variants.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>
#include <map>

#include "dicom_seg_writer.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"
#include "itk_support.h"

namespace fabrica {
namespace {

namespace fs = std::filesystem;
using test::SegSpec;

fs::path temp_dir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("fabrica_test_seg_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// An oblique grid of 40 x 30 pixels, 0.7 mm between columns and 0.8 mm between rows, slices
// 2.5 mm apart, its first pixel off the origin (LPS).
constexpr int kCols = 40, kRows = 30, kSlices = 12;
const double kT = 0.5, kU = 0.3;
const glm::dvec3 kRow(std::cos(kT), std::sin(kT), 0);
const glm::dvec3 kCol(-std::sin(kT) * std::cos(kU), std::cos(kT) * std::cos(kU), std::sin(kU));
const glm::dvec3 kOrigin(-100.3, 50.2, 20.1);

glm::dvec3 lps(int i, int j, int k) {
  return kOrigin + i * 0.7 * kRow + j * 0.8 * kCol + k * 2.5 * glm::cross(kRow, kCol);
}

// Segment `s`'s voxels: 1 a box, 2 a ball inside it (overlapping), 3 a box apart.
bool in_segment(int s, int i, int j, int k) {
  if (s == 1) return i >= 5 && i <= 20 && j >= 4 && j <= 15 && k >= 2 && k <= 8;
  if (s == 2) return std::hypot((i - 12) * 0.7, (j - 10) * 0.8, (k - 5) * 2.5) < 4.0;
  return i >= 28 && i <= 36 && j >= 20 && j <= 27 && k >= 6 && k <= 10;
}

SegSpec phantom_seg() {
  SegSpec spec;
  spec.rows = kRows;
  spec.cols = kCols;
  spec.row = kRow;
  spec.col = kCol;
  spec.between_rows = 0.8;
  spec.between_columns = 0.7;
  spec.between_slices = 2.5;
  spec.segments = {{"liver", {200, 60, 40}}, {"tumour", {250, 220, 50}}, {"spleen", {90, 40, 160}}};
  // Frames slice by slice from the top, segments interleaved: not in the volume's order.
  for (int k = kSlices - 1; k >= 0; --k)
    for (int s : {3, 1, 2}) {
      SegSpec::Frame f;
      f.segment = s;
      f.position = lps(0, 0, k);
      f.data.assign(std::size_t(kRows) * kCols, 0);
      bool any = false;
      for (int j = 0; j < kRows; ++j)
        for (int i = 0; i < kCols; ++i)
          if (in_segment(s, i, j, k)) f.data[std::size_t(j) * kCols + i] = 1, any = true;
      if (any) spec.frames.push_back(std::move(f));
    }
  return spec;
}

std::size_t voxel(int i, int j, int k) {
  return (std::size_t(k) * kRows + std::size_t(j)) * kCols + std::size_t(i);
}

TEST(DicomSeg, SegmentsArePlacedByTheirFramesWithNamesAndColours) {
  const fs::path dir = temp_dir("place");
  const fs::path file = dir / "seg.dcm";
  test::write_dicom_seg(file, phantom_seg());
  const LabelVolume v = read_label_volume(file);
  // The SEG's frames span slices 2 to 10 of the 12 (as dcmqi writes, none where no segment is):
  // its volume is theirs.
  const int k0 = 2;
  ASSERT_EQ(v.grid.size[0], kCols);
  ASSERT_EQ(v.grid.size[1], kRows);
  ASSERT_EQ(v.grid.size[2], 9);
  // Every corner where the DICOM geometry puts it, in RAS.
  for (int c = 0; c < 8; ++c) {
    const int i = c & 1 ? kCols - 1 : 0, j = c & 2 ? kRows - 1 : 0, k = c & 4 ? 8 : 0;
    const glm::dvec3 want = lps(i, j, k0 + k) * glm::dvec3(-1, -1, 1);
    const glm::dvec3 got = v.grid.world(glm::dvec3(i, j, k));
    EXPECT_LT(glm::length(got - want), 1e-3) << "corner " << c;
  }
  // The tumour overlaps the liver: a layer of its own, both whole.
  ASSERT_EQ(v.layers.size(), 2u);
  const std::int32_t liver = 1, tumour = kLayerStride + 2, spleen = 3;
  std::map<std::int32_t, std::size_t> wrong;
  for (int k = 0; k < kSlices; ++k)
    for (int j = 0; j < kRows; ++j)
      for (int i = 0; i < kCols; ++i) {
        if (k < k0 || k > 10) {
          for (int s = 1; s <= 3; ++s) wrong[3] += in_segment(s, i, j, k);
          continue;
        }
        const std::size_t n = voxel(i, j, k - k0);
        const std::int32_t base = in_segment(1, i, j, k)   ? liver
                                  : in_segment(3, i, j, k) ? spleen
                                                           : 0;
        wrong[1] += v.layers[0][n] != base;
        wrong[2] += v.layers[1][n] != (in_segment(2, i, j, k) ? tumour : 0);
        wrong[0] += v.labels[n] != (base ? base : in_segment(2, i, j, k) ? tumour : 0);
      }
  EXPECT_EQ(wrong[0] + wrong[1] + wrong[2] + wrong[3], 0u);
  ASSERT_TRUE(v.table);
  EXPECT_EQ(v.table->name_of(liver), "liver");
  EXPECT_EQ(v.table->name_of(tumour), "tumour");
  EXPECT_EQ(v.table->name_of(spleen), "spleen");
  EXPECT_EQ(v.table->find("tumour"), tumour);
  const std::map<std::int32_t, std::array<int, 3>> rgb = {
      {liver, {200, 60, 40}}, {tumour, {250, 220, 50}}, {spleen, {90, 40, 160}}};
  for (const auto& [label, want] : rgb) {
    const auto* c = v.table->colour_of(label);
    ASSERT_NE(c, nullptr) << label;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR((*c)[a], want[a], 1) << label;
  }
  const ImageInfo info = read_image_info(file);
  EXPECT_EQ(info.grid.size[2], 9);
  EXPECT_TRUE(info.integral);
  fs::remove_all(dir);
}

TEST(DicomSeg, FractionalFramesAreInsideFromHalfTheirMaximum) {
  SegSpec spec;
  spec.rows = 2;
  spec.cols = 3;
  spec.fractional = true;
  spec.segments = {{"lesion", {255, 255, 255}}};
  for (int k = 0; k < 2; ++k)
    spec.frames.push_back({1, glm::dvec3(0, 0, k), {0, 127, 128, 255, 64, 200}});
  const fs::path dir = temp_dir("fraction");
  test::write_dicom_seg(dir / "f.dcm", spec);
  const LabelVolume v = read_label_volume(dir / "f.dcm");
  ASSERT_EQ(v.labels.size(), 12u);
  const std::vector<std::int32_t> want = {0, 0, 1, 1, 0, 1};
  for (std::size_t n = 0; n < 12; ++n) EXPECT_EQ(v.labels[n], want[n % 6]) << n;
  EXPECT_TRUE(v.layers.empty());
  // White's CIELab (100, 0, 0) is sRGB white.
  const auto* c = v.table->colour_of(1);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ((*c)[0], 255);
  EXPECT_EQ((*c)[2], 255);
  fs::remove_all(dir);
}

// A folder holding a CT series and the SEG made on it: labels come from the SEG, intensities
// from the series.
TEST(DicomSeg, AFolderWithItsSeriesGivesTheSegsLabels) {
  const fs::path dir = temp_dir("folder");
  Grid ct;
  ct.size = {kCols, kRows, kSlices};
  ct.spacing = {0.7, 0.8, 2.5};
  ct.origin = kOrigin * glm::dvec3(-1, -1, 1);
  ct.direction = glm::dmat3(kRow * glm::dvec3(-1, -1, 1), kCol * glm::dvec3(-1, -1, 1),
                            glm::cross(kRow, kCol) * glm::dvec3(-1, -1, 1));
  std::vector<std::int32_t> hu(static_cast<std::size_t>(ct.voxels()));
  for (std::size_t n = 0; n < hu.size(); ++n) hu[n] = static_cast<std::int32_t>(n % 1000) - 500;
  test::itk_write_dicom(hu, ct, dir);
  test::write_dicom_seg(dir / "seg.dcm", phantom_seg());
  const LabelVolume v = read_label_volume(dir);
  ASSERT_TRUE(v.table);
  EXPECT_EQ(v.table->name_of(1), "liver");
  EXPECT_EQ(v.labels[voxel(10, 10, 4 - 2)], 1);  // the SEG's first slice is the series' third
  const IntensityVolume i = read_intensity_volume(dir);
  ASSERT_EQ(i.values.size(), hu.size());
  EXPECT_EQ(i.values[voxel(10, 10, 4)], hu[voxel(10, 10, 4)]);
  EXPECT_EQ(i.grid.size[2], kSlices);
  fs::remove_all(dir);
}

std::string refusal(const fs::path& file) {
  try {
    read_label_volume(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "(read)";
}

TEST(DicomSeg, MalformedSegsAreRefusedNamingTheFile) {
  const fs::path dir = temp_dir("bad");
  SegSpec spec = phantom_seg();
  spec.drop_positions = true;
  test::write_dicom_seg(dir / "nopos.dcm", spec);
  std::string e = refusal(dir / "nopos.dcm");
  EXPECT_NE(e.find((dir / "nopos.dcm").string() + ": frame 1 has no Plane Position (Patient)"),
            std::string::npos)
      << e;

  spec = phantom_seg();
  spec.frames[3].position += 1.5 * kRow;  // one frame moved along its row: off the stack
  test::write_dicom_seg(dir / "off.dcm", spec);
  e = refusal(dir / "off.dcm");
  EXPECT_NE(e.find((dir / "off.dcm").string() + ": frame 4 is 1.5 mm off the stack"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("off the stack"), std::string::npos) << e;

  spec = phantom_seg();
  spec.frames[2].position += 1.0 * glm::cross(kRow, kCol);  // between two slices
  test::write_dicom_seg(dir / "between.dcm", spec);
  e = refusal(dir / "between.dcm");
  EXPECT_NE(e.find("not a whole number of the 2.5"), std::string::npos) << e;

  // Fewer frames than the functional groups list (dcmseg then holds none: the fuzzer's SEGV).
  spec = phantom_seg();
  spec.number_of_frames = 2;
  test::write_dicom_seg(dir / "few.dcm", spec);
  e = refusal(dir / "few.dcm");
  EXPECT_NE(e.find((dir / "few.dcm").string() + ": functional groups for " +
                   std::to_string(spec.frames.size()) + " frames, but Number of Frames 2"),
            std::string::npos)
      << e;

  // Cut short: DCMTK's own message, after the file's name.
  {
    test::write_dicom_seg(dir / "whole.dcm", phantom_seg());
    const auto size = fs::file_size(dir / "whole.dcm");
    fs::copy_file(dir / "whole.dcm", dir / "cut.dcm");
    fs::resize_file(dir / "cut.dcm", size / 2);
  }
  e = refusal(dir / "cut.dcm");
  EXPECT_EQ(e.rfind((dir / "cut.dcm").string() + ": ", 0), 0u) << e;

  // Two SEGs in one folder: which one is meant is not guessed.
  fs::create_directories(dir / "two");
  test::write_dicom_seg(dir / "two" / "a.dcm", phantom_seg());
  test::write_dicom_seg(dir / "two" / "b.dcm", phantom_seg());
  e = refusal(dir / "two");
  EXPECT_NE(e.find("folder holds two DICOM SEGs"), std::string::npos) << e;

  // A SEG has no intensities.
  try {
    read_intensity_volume(dir / "whole.dcm");
    ADD_FAILURE() << "intensities read from a SEG";
  } catch (const Error& x) {
    EXPECT_NE(std::string(x.what()).find("holds segments, not intensities"), std::string::npos);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fabrica
