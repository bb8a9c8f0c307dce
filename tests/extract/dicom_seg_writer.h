#pragma once
// DICOM SEG files written for the tests with DCMTK's dcmseg, as dcmqi (3D Slicer's
// QuantitativeReporting) writes them: one frame per segment and slice it covers, each placed by
// its Plane Position (Patient), the orientation and pixel spacing shared. Geometry in DICOM's
// patient coordinates (LPS, mm).

#include <array>
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace fabrica::test {

struct SegSpec {
  int rows = 0, cols = 0;
  glm::dvec3 row{1, 0, 0}, col{0, 1, 0};  // Image Orientation (Patient): along a row, a column
  double between_rows = 1, between_columns = 1;  // Pixel Spacing, in DICOM's order
  double between_slices = 0;                     // Spacing Between Slices; 0 leaves it out
  struct Segment {
    std::string name;
    std::array<std::uint8_t, 3> rgb;  // written as its CIELab (DCMTK's rgb2DicomLab)
  };
  std::vector<Segment> segments;
  struct Frame {
    int segment = 1;                 // 1-based
    glm::dvec3 position;             // Image Position (Patient) of its first pixel
    std::vector<std::uint8_t> data;  // rows x cols, row by row: 0/1, or 0-255 when fractional
  };
  std::vector<Frame> frames;
  bool fractional = false;  // occupancy, Maximum Fractional Value 255
  // Malformed variants: the per-frame Plane Position (Patient) left out of every frame.
  bool drop_positions = false;
  // and Number of Frames set to this where it is 0 or more (dcmseg writes the frames' count).
  int number_of_frames = -1;
};

// Writes `spec` to `path`; throws std::runtime_error with DCMTK's message if it cannot.
void write_dicom_seg(const std::filesystem::path& path, const SegSpec& spec);

}  // namespace fabrica::test
