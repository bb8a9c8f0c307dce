#pragma once
// Checks of NIfTI voxel data that ITK 5.2 does not make. Its bundled niftilib silently
// replaces NaN and infinite voxels with 0 (fixed only in ITK 6, InsightSoftwareConsortium/ITK
// pull request 6683) and accepts a .nii.gz whose compressed stream ends early, filling the
// rest with zeros. Fabrica reads the voxels through ITK and then checks the file itself.

#include <filesystem>

namespace fabrica::detail {

// For a single-file NIfTI-1 or NIfTI-2 (.nii, .nii.gz): throws Error if the data is shorter
// than the header says, or (`nan_check`, float types only) names the first NaN voxel. Does
// nothing for other files.
void check_nifti_data(const std::filesystem::path& path, bool nan_check);

}  // namespace fabrica::detail
