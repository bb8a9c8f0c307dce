#pragma once
// Volumes read from medical image files, in world millimetres. Fabrica's world frame is
// RAS (docs/coordinates.md): +x toward the subject's right, +y toward anterior, +z toward
// superior. ITK reads in LPS; the flip to RAS happens here, once, when a file is read.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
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

// Which of a NIfTI file's transforms places its voxels: by default the sform where sform_code
// > 0, else the qform where qform_code > 0, else pixdim alone (the rule nibabel documents, and
// FSL, MRIcron and ANTs follow; ITK 5.2 prefers the qform). `qform` or `sform` asks for that one.
enum class NiftiTransform { automatic, qform, sform };
std::optional<NiftiTransform> parse_nifti_transform(const std::string& name);
std::string to_string(NiftiTransform t);

// A NIfTI-1 header's two transforms, voxel index (i, j, k, 1) to RAS mm, and which one the grid
// took.
struct NiftiGeometry {
  int qform_code = 0, sform_code = 0;
  glm::dmat4 qform{1.0}, sform{1.0};
  std::string used;  // "sform", "qform", or "pixdim" (both codes 0: ITK's grid, pixdim alone)
  // Where both codes are > 0: how far apart the two put the volume's corners (mm), and the
  // largest angle between their axes (degrees).
  double offset_mm = 0, angle_deg = 0;
  // Both codes > 0 and the two more than 0.1 mm or 0.1 degrees apart.
  bool disagree() const;
};

// What a file holds, read from its header only.
struct ImageInfo {
  std::filesystem::path path;
  Grid grid;
  std::string component;               // "uint8", "int16", "float32", ...
  int components = 1;                  // values per voxel
  int layers = 0;                      // a layered segmentation's (LabelVolume::layers)
  bool integral = true;                // integer component type
  std::optional<NiftiGeometry> nifti;  // a NIfTI-1 file's transforms
};

// A label image: one integer per voxel (0 usually background). `table` is the label names
// found beside the volume or inside it (3D Slicer's .seg.nrrd), if any.
struct LabelVolume {
  std::filesystem::path path;
  Grid grid;
  std::vector<std::int32_t> labels;
  std::optional<LabelTable> table;
  // A layered segmentation (3D Slicer's .seg.nrrd where segments overlap: one layer a 4D file's
  // list axis): each layer's labels, layer k's value v numbered k * kLayerStride + v, as the
  // table names them; `labels` then holds each voxel's first segment, the lowest layer's. Empty
  // for every other volume. labels_for() (selection.h) gives a selection's own label map.
  std::vector<std::vector<std::int32_t>> layers;
};
inline constexpr std::int32_t kLayerStride = 65536;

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
  // NIfTI: which transform places the voxels. Asking for one the file does not have (its code
  // 0) is an error naming the file.
  NiftiTransform transform = NiftiTransform::automatic;
  // Called with each one-line warning (a NIfTI whose qform and sform disagree, which names the
  // transform taken); unset, the line goes to standard error.
  std::function<void(const std::string&)> warning;
  // Called with the fraction read so far, on the calling thread.
  std::function<void(double)> progress;
};

ImageInfo read_image_info(const std::filesystem::path& path, const ReadOptions& options = {});
LabelVolume read_label_volume(const std::filesystem::path& path, const ReadOptions& options = {});
IntensityVolume read_intensity_volume(const std::filesystem::path& path,
                                      const ReadOptions& options = {});

// The largest volume Fabrica will allocate, in voxels (checked before reading a voxel).
std::int64_t max_voxels();

}  // namespace fabrica
