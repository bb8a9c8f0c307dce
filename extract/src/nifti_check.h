#pragma once
// Checks of NIfTI voxel data that ITK 5.2 does not make. Its bundled niftilib silently
// replaces NaN and infinite voxels with 0 (fixed only in ITK 6, InsightSoftwareConsortium/ITK
// pull request 6683) and accepts a .nii.gz whose compressed stream ends early, filling the
// rest with zeros. Fabrica reads the voxels through ITK and then checks the file itself.

#include <cstdint>
#include <filesystem>

namespace fabrica::detail {

enum class NonFinite { reject, count };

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
