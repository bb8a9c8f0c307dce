#pragma once
// FreeSurfer's MGH volumes (.mgh, and .mgz: the same gzipped), the format of aseg.mgz and every
// volume FreeSurfer writes, read by Fabrica itself (ITK 5.2 has no MGH reader). Private to
// extract/: volume_io.cpp hands such files here.

#include <filesystem>

#include "fabrica/extract/volume.h"

namespace fabrica::detail {

// A name ending in .mgh or .mgz (any case).
bool is_mgh(const std::filesystem::path& path);

ImageInfo read_mgh_info(const std::filesystem::path& path);
LabelVolume read_mgh_labels(const std::filesystem::path& path, const ReadOptions& options);
IntensityVolume read_mgh_intensities(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace fabrica::detail
