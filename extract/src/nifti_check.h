#pragma once
// Checks of NIfTI voxel data that ITK 5.2 does not make. Its bundled niftilib silently
// replaces NaN and infinite voxels with 0 (fixed only in ITK 6, InsightSoftwareConsortium/ITK
// pull request 6683) and accepts a .nii.gz whose compressed stream ends early, filling the
// rest with zeros. Fabrica reads the voxels through ITK and then checks the file itself.

#include <cstdint>
#include <filesystem>
#include <glm/mat4x4.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fabrica::detail {

enum class NonFinite { reject, count };

// A single-file NIfTI-1's (.nii, .nii.gz) qform and sform codes and transforms, voxel index to
// RAS mm (NIfTI's world is RAS): the qform from the quaternion, its offsets and pixdim as
// niftilib builds it, the sform from srow_x, srow_y and srow_z. None for other files, a
// NIfTI-2 file or a short header.
struct NiftiTransforms {
  int qform_code = 0, sform_code = 0;
  glm::dmat4 qform{1.0}, sform{1.0};
};
std::optional<NiftiTransforms> nifti_transforms(const std::filesystem::path& path);

// A single-file NIfTI-1's dimensions and voxel type, for the files whose header ITK 5.2 refuses
// for its geometry alone ("only supports orthonormal direction cosines": a sheared sform, or a
// rotated one whose float rows miss ITK's orthonormality test), which Fabrica places from the
// header itself. None for other files.
struct NiftiLayout {
  std::int64_t dims[8] = {};
  std::int16_t datatype = 0;
  bool integral = true;  // an integer datatype, unscaled
};
std::optional<NiftiLayout> nifti_layout(const std::filesystem::path& path);

// Such a file's voxels, `count` of them in file order, as `Pixel` (int32, float, double), scaled
// by scl_slope and scl_inter as ITK would. Throws Error naming the file for a datatype it cannot
// read (complex, RGB) and for data that ends early.
template <class Pixel>
std::vector<Pixel> read_nifti_voxels(const std::filesystem::path& path, std::int64_t count);

// A single-file NIfTI-1's header extensions (after the 348-byte header, before vox_offset): each
// one's code and its data. Empty for other files and a header without extensions. Throws Error
// naming the file for an extension that does not fit before the voxels, or more than 64 MiB
// of them.
std::vector<std::pair<int, std::string>> nifti_extensions(const std::filesystem::path& path);

// For a single-file NIfTI (.nii, .nii.gz), before ITK reads it: throws Error for a NIfTI-2 file
// (ITK 5.2 reads NIfTI-1 only, and any other header as one), and when a field ITK turns into the
// image's geometry (pixdim, the quaternion and its offsets, the sform rows) is NaN, infinite or
// beyond 1e12. ITK 5.2 passes them to vnl's SVD, which aborts the process on a non-finite
// matrix. Does nothing for other files or a header too short to judge.
void check_nifti_header(const std::filesystem::path& path);

// Before ITK reads the voxels: throws Error when the voxel data the header declares cannot be in
// the file (a .nii shorter than it, a .nii.gz more than zlib's 1032:1 smaller), so that no header
// can make Fabrica allocate for data that is not there.
void check_nifti_size(const std::filesystem::path& path);

// For a single-file NIfTI-1 (.nii, .nii.gz): throws Error if the data is shorter
// than the header says. For float data, `reject` throws naming the first NaN or infinite
// voxel; `count` returns how many there are. Returns 0 for other files.
std::int64_t check_nifti_data(const std::filesystem::path& path, NonFinite mode);

}  // namespace fabrica::detail
