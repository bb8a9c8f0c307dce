#pragma once
// Choosing structures in a volume: label numbers, label names, all labels, or an intensity
// threshold.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fabrica/extract/surface.h"
#include "fabrica/extract/volume.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica {

// One structure to extract: its name (for files and provenance) and the labels whose union
// it is.
struct Structure {
  std::string name;
  std::vector<std::int32_t> labels;
  std::int64_t voxels = 0;
};

struct Selection {
  std::vector<std::string> labels;  // numbers or names from the label table; their union
  bool all_labels = false;          // one structure per non-zero label present
  // Where each label was written (a scene's line and column; ObjectSpec::label_locations): a
  // label that names nothing is blamed there, the volume named in the message. Empty: the
  // volume.
  std::vector<FileLoc> where;
};

// Voxel counts of every label value present, in increasing label order.
std::map<std::int32_t, std::int64_t> label_counts(const std::vector<std::int32_t>& labels);
// The same over a volume: over every layer of a layered segmentation (a segment inside another
// keeps all its voxels), else label_counts(volume.labels).
std::map<std::int32_t, std::int64_t> label_counts(const LabelVolume& volume);

// The label map to extract the union of `labels` from: volume.labels itself; for a layered
// segmentation the layer that holds them all, or else each voxel's first of `labels` in any
// layer (0 where it has none), built in `storage`; so segments that overlap each keep all their
// voxels.
const std::vector<std::int32_t>& labels_for(const LabelVolume& volume,
                                            const std::vector<std::int32_t>& labels,
                                            std::vector<std::int32_t>& storage);

// The structures a selection names in a volume, and the LabelSets that extract them (set n
// is structure n). Throws Error for an unknown label name (listing near names), a label
// number that is not an integer, and a selection that matches no voxel.
std::vector<Structure> resolve(const Selection& selection, const LabelVolume& volume,
                               const std::map<std::int32_t, std::int64_t>& counts, LabelSets& sets);

// Voxels with lo <= value <= hi. Throws Error naming the first NaN voxel, and when no voxel
// is in range.
std::vector<std::uint8_t> threshold_mask(const IntensityVolume& volume, double lo, double hi);

// Parses "LO" or "LO:HI" (HI defaults to +infinity). Throws Error.
std::pair<double, double> parse_threshold(const std::string& text);

}  // namespace fabrica
