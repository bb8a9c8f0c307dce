#pragma once
// Names of the labels in a label image, from the tables that ship beside atlases and
// segmentations.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fabrica {

struct LabelTable {
  std::filesystem::path source;  // where the names came from
  std::map<std::int64_t, std::string> names;
  // The labels' display colours (sRGB, 0-255), where the table gives them.
  std::map<std::int64_t, std::array<std::uint8_t, 3>> colours;

  // The label of a name: exact match first, then case-insensitive. nullopt if none.
  std::optional<std::int64_t> find(const std::string& name) const;
  // Up to `count` names closest to `name` (edit distance, case-insensitive), best first.
  std::vector<std::string> near(const std::string& name, std::size_t count = 4) const;
  // The name of a label, or "" if the table has none.
  std::string name_of(std::int64_t label) const;
  // The colour of a label, or nullptr if the table has none.
  const std::array<std::uint8_t, 3>* colour_of(std::int64_t label) const;
};

// Reads a label table, detecting its format from its lines:
// - MRIcron's atlas tables (`aal.nii.txt`): "index name [code]" per line (no colours);
// - ITK-SNAP label description files: "index r g b a visible mesh \"name\"";
// - 3D Slicer colour tables (.ctbl, .txt): "index name r g b a", '#' comments (FreeSurfer's
//   FreeSurferColorLUT.txt has the same lines);
// - 3D Slicer 5.6's CSV colour tables: a header naming the columns (LabelValue, Name, Color_R,
//   Color_G, Color_B, ...), then comma-separated fields, those holding a comma quoted.
// Colours are 0-255. Throws Error naming file:line for a line that fits no format, or a colour
// out of 0-255.
LabelTable read_label_table(const std::filesystem::path& path);

// The label table that sits beside a volume, if any: for `aal.nii.gz` it tries
// `aal.nii.txt`, `aal.txt`, `aal.nii.gz.txt`, `aal.label`, `aal.ctbl`, `aal.label.txt`,
// `aal_labels.txt`, `aal.lut.txt`, `aal_ColorTable.csv` (what Slicer exports beside a label map),
// `aal.csv`; for FreeSurfer's .mgz and .mgh also `FreeSurferColorLUT.txt`.
std::optional<std::filesystem::path> find_label_table(const std::filesystem::path& volume);

// The table found beside a volume (find_label_table()), read, with MRIcron's colours where it
// has none of its own: `aal.nii.lut` (or `aal.lut`) beside `aal.nii.gz`, 256 reds, 256 greens
// and 256 blues (a file of another size is not such a table, and is left alone). nullopt
// where no table is beside.
std::optional<LabelTable> label_table_beside(const std::filesystem::path& volume);

// The label table in a NIfTI header extension's XML, as TotalSegmentator writes its multi-label
// files and Connectome Workbench its label volumes (a CaretExtension's LabelTable: <Label
// Key="1" Red="1" Green="0" Blue="0" Alpha="1">spleen</Label>, the colours 0 to 1). nullopt for
// XML that holds no LabelTable; Error naming `source` for XML that does not parse, a Key that
// is not a whole number, a colour outside 0 to 1, or a label named twice.
std::optional<LabelTable> caret_label_table(const std::string& xml,
                                            const std::filesystem::path& source);

// The file name without medical-image extensions: "aal" for "aal.nii.gz" and "a.seg.nrrd".
std::string volume_stem(const std::filesystem::path& volume);

}  // namespace fabrica
