#pragma once
// Checks of NIfTI voxel data that ITK 5.2 does not make. Its bundled niftilib silently
// replaces NaN and infinite voxels with 0 (fixed only in ITK 6, InsightSoftwareConsortium/ITK
// pull request 6683) and accepts a .nii.gz whose compressed stream ends early, filling the
// rest with zeros. Fabrica reads the voxels through ITK and then checks the file itself.

#include <cstdint>
#include <filesystem>

namespace fabrica::detail {

enum class NonFinite { reject, count };

// For a single-file NIfTI-1 or NIfTI-2 (.nii, .nii.gz): throws Error if the data is shorter
// than the header says. For float data, `reject` throws naming the first NaN or infinite
// voxel; `count` returns how many there are. Returns 0 for other files.
std::int64_t check_nifti_data(const std::filesystem::path& path, NonFinite mode);

}  // namespace fabrica::detail
