#pragma once
// DICOM Segmentation objects (the Segmentation SOP class, 1.2.840.10008.5.1.4.1.1.66.4), as
// OHIF, 3D Slicer (dcmqi), highdicom and TotalSegmentator write them, read through DCMTK's
// dcmseg. Private to extract/: volume_io.cpp hands such files (and folders holding one) here.

#include <filesystem>
#include <optional>

#include "fabrica/extract/volume.h"

namespace fabrica::detail {

// The SEG that `path` names: the file itself when it is a DICOM file of the Segmentation SOP
// class, or the one such file directly in a folder (a SEG beside the series it segments).
// nullopt otherwise. Throws Error for a folder holding two or more SEGs.
std::optional<std::filesystem::path> dicom_seg(const std::filesystem::path& path);

// A SEG's segments as labels: segment n is label n, named by its Segment Label and coloured by
// its Recommended Display CIELab Value; frames placed by their Plane Position (Patient) and the
// Plane Orientation (Patient); fractional frames inside at half their maximum or more.
// Overlapping segments go to layers (LabelVolume::layers), each segment whole in one. Throws
// Error naming `seg` for anything it cannot place.
LabelVolume read_dicom_seg_labels(const std::filesystem::path& seg, const ReadOptions& options);
ImageInfo read_dicom_seg_info(const std::filesystem::path& seg);

}  // namespace fabrica::detail
