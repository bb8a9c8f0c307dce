#pragma once
// INRIMAGE volumes (.inr, .inr.gz: CGAL's image format, the one its demo data ships in), read
// through CGAL's ImageIO. Private to extract/: volume_io.cpp hands such files here.

#include <filesystem>

#include "fabrica/extract/volume.h"

namespace fabrica::detail {

// A name ending in .inr or .inr.gz (any case).
bool is_inr(const std::filesystem::path& path);

ImageInfo read_inr_info(const std::filesystem::path& path);
LabelVolume read_inr_labels(const std::filesystem::path& path, const ReadOptions& options);
IntensityVolume read_inr_intensities(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace fabrica::detail
