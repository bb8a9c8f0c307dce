#pragma once
// A folder of binary masks as one label volume: TotalSegmentator's default output (liver.nii.gz,
// spleen.nii.gz, ... one file a structure, on one grid), and any folder of masks like it. Private
// to extract/: volume_io.cpp hands such folders here.

#include <filesystem>
#include <vector>

#include "fabrica/extract/volume.h"

namespace fabrica::detail {

// The volume files in `folder` (NIfTI, NRRD, MetaImage, MGH), sorted by name: none for a file,
// a DICOM series' folder or an empty one.
std::vector<std::filesystem::path> mask_files(const std::filesystem::path& folder);

// The masks of `files` as labels 1, 2, ... in that order, each named by its file name without
// its extensions; a voxel in several masks is kept in the first (one warning line says how many).
// Throws Error naming the file whose grid differs from the first's, or which is not a mask's
// (labels other than 0 and one value).
LabelVolume read_mask_folder(const std::filesystem::path& folder,
                             const std::vector<std::filesystem::path>& files,
                             const ReadOptions& options,
                             LabelVolume (*read)(const std::filesystem::path&, const ReadOptions&));

}  // namespace fabrica::detail
