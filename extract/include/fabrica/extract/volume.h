#pragma once
// Volumes read from medical image files, in world millimetres. Fabrica's world frame is
// RAS (docs/coordinates.md): +x toward the subject's right, +y toward anterior, +z toward
// superior. ITK reads in LPS; the flip to RAS happens here, once, when a file is read.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "fabrica/extract/label_table.h"

namespace fabrica {

// A regular grid of voxels and its placement in the world. Voxel (i, j, k) is stored at
// i + size[0] * (j + size[1] * k); its centre is at world(i, j, k).
struct Grid {
  std::array<std::int64_t, 3> size{0, 0, 0};
  glm::dvec3 spacing{1.0};    // mm along i, j, k
  glm::dvec3 origin{0.0};     // RAS mm of the centre of voxel (0, 0, 0)
  glm::dmat3 direction{1.0};  // columns: RAS unit vectors of the i, j, k axes

  std::int64_t voxels() const { return size[0] * size[1] * size[2]; }
  // RAS mm of a (fractional) voxel index.
  glm::dvec3 world(const glm::dvec3& ijk) const;
  // A gradient taken in index space (d/di, d/dj, d/dk), as a unit world direction.
  glm::dvec3 world_direction_of_gradient(const glm::dvec3& g_index) const;
  // Three letters naming the world directions the i, j, k axes point toward, e.g. "RAS" or
  // "LPI" (the nearest anatomical axis of each).
  std::string orientation() const;
};
std::ostream& operator<<(std::ostream& os, const Grid& g);

// What a file holds, read from its header only.
struct ImageInfo {
  std::filesystem::path path;
  Grid grid;
  std::string component;  // "uint8", "int16", "float32", ...
  int components = 1;     // values per voxel
  bool integral = true;   // integer component type
};

// A label image: one integer per voxel (0 usually background). `table` is the label names
// found beside the volume or inside it (3D Slicer's .seg.nrrd), if any.
struct LabelVolume {
  std::filesystem::path path;
  Grid grid;
  std::vector<std::int32_t> labels;
  std::optional<LabelTable> table;
};

// A scalar image (CT Hounsfield units, MRI intensities).
struct IntensityVolume {
  std::filesystem::path path;
  Grid grid;
  std::vector<float> values;
  // NaN or infinite voxels in the file (only when read with allow_nonfinite; ITK 5.2 reads
  // them as 0).
  std::int64_t nonfinite = 0;
};

// Reads with ITK: NIfTI (.nii, .nii.gz), NRRD (.nrrd, .seg.nrrd), MetaImage (.mha, .mhd),
// or a folder holding one DICOM series; with CGAL's ImageIO: INRIMAGE (.inr, .inr.gz), whose
// axes, having no orientation, are taken as RAS. Throws Error naming the file and the problem for a
// missing or unreadable file, an image that is not 3D, one too large for this machine, a
// multi-component image, and (labels) non-integral or NaN values.
struct ReadOptions {
  // Intensity volumes: count NaN and infinite voxels instead of rejecting the file.
  bool allow_nonfinite = false;
  // Called with the fraction read so far, on the calling thread.
  std::function<void(double)> progress;
};

ImageInfo read_image_info(const std::filesystem::path& path);
LabelVolume read_label_volume(const std::filesystem::path& path, const ReadOptions& options = {});
IntensityVolume read_intensity_volume(const std::filesystem::path& path,
                                      const ReadOptions& options = {});

// The largest volume Fabrica will allocate, in voxels (checked before reading a voxel).
std::int64_t max_voxels();

}  // namespace fabrica
