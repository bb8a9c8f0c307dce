#pragma once
// ITK as the tests' oracle and file writer. Grids are Fabrica's (RAS); ITK's LPS is handled
// inside.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "fabrica/extract/volume.h"

namespace fabrica::test {

// S - erode(S) for S = (labels == label), by itk::BinaryErodeImageFilter with a 3x3x3 box
// (boundary not foreground) and itk::SubtractImageFilter: linear indices, increasing.
std::vector<std::int64_t> itk_shell(const std::vector<std::int32_t>& labels, const Grid& grid,
                                    std::int32_t label);

// Writes a label volume with ITK in the format the extension names (.nii.gz, .nrrd, .mha),
// with `metadata` as key-value pairs in the header where the format keeps them.
void itk_write(const std::vector<std::int32_t>& labels, const Grid& grid,
               const std::filesystem::path& path,
               const std::map<std::string, std::string>& metadata = {});
// The same as float intensities.
void itk_write_float(const std::vector<float>& values, const Grid& grid,
                     const std::filesystem::path& path);
// A DICOM series of int16 slices, one file per k, into `folder`.
void itk_write_dicom(const std::vector<std::int32_t>& labels, const Grid& grid,
                     const std::filesystem::path& folder);

}  // namespace fabrica::test
