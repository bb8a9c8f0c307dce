#include "fabrica/extract/selection.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/memory.h"
#include "voxel_values.h"

namespace fabrica {
namespace {

std::optional<std::int64_t> as_integer(const std::string& s) {
  std::int64_t v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

std::map<std::int32_t, std::int64_t> label_counts(const std::vector<std::int32_t>& labels) {
  std::map<std::int32_t, std::int64_t> counts;
  // Runs of equal labels are the common case; count them without a map lookup per voxel.
  std::size_t n = 0;
  while (n < labels.size()) {
    std::size_t m = n + 1;
    while (m < labels.size() && labels[m] == labels[n]) ++m;
    counts[labels[n]] += static_cast<std::int64_t>(m - n);
    n = m;
  }
  return counts;
}

std::map<std::int32_t, std::int64_t> label_counts(const LabelVolume& volume) {
  if (volume.layers.empty()) return label_counts(volume.labels);
  std::map<std::int32_t, std::int64_t> counts;
  for (const auto& layer : volume.layers)
    for (const auto& [label, count] : label_counts(layer))
      if (label != 0) counts[label] += count;
  // Background: the voxels in no segment at all.
  if (const auto none = std::count(volume.labels.begin(), volume.labels.end(), 0))
    counts[0] = static_cast<std::int64_t>(none);
  return counts;
}

const std::vector<std::int32_t>& labels_for(const LabelVolume& volume,
                                            const std::vector<std::int32_t>& labels,
                                            std::vector<std::int32_t>& storage) {
  if (volume.layers.empty()) return volume.labels;
  // All of them in one layer: that layer is their map.
  auto layer_of = [](std::int32_t label) { return label / kLayerStride; };
  if (!labels.empty() && std::all_of(labels.begin(), labels.end(), [&](std::int32_t l) {
        return l > 0 && layer_of(l) == layer_of(labels.front()) &&
               static_cast<std::size_t>(layer_of(l)) < volume.layers.size();
      }))
    return volume.layers[static_cast<std::size_t>(layer_of(labels.front()))];
  std::vector<std::int32_t> wanted(labels.begin(), labels.end());
  std::sort(wanted.begin(), wanted.end());
  storage = detail::huge_vector<std::int32_t>(volume.labels.size());
  std::fill(storage.begin(), storage.end(), 0);
  for (const auto& layer : volume.layers)
    for (std::size_t v = 0; v < layer.size(); ++v)
      if (layer[v] != 0 && storage[v] == 0 &&
          std::binary_search(wanted.begin(), wanted.end(), layer[v]))
        storage[v] = layer[v];
  return storage;
}

std::vector<Structure> resolve(const Selection& selection, const LabelVolume& volume,
                               const std::map<std::int32_t, std::int64_t>& counts,
                               LabelSets& sets) {
  const FileLoc where(volume.path);
  std::vector<Structure> out;
  auto name_of = [&](std::int32_t label) {
    std::string n = volume.table ? volume.table->name_of(label) : std::string();
    return n.empty() ? "label_" + std::to_string(label) : n;
  };
  if (selection.all_labels) {
    if (!selection.labels.empty())
      throw Error(where, "--all-labels cannot be combined with --label");
    for (const auto& [label, count] : counts) {
      if (label == 0) continue;
      sets.add(label, static_cast<int>(out.size()));
      out.push_back({name_of(label), {label}, count});
    }
    if (out.empty()) throw Error(where, "volume has no non-zero label");
    return out;
  }
  if (selection.labels.empty())
    throw Error(where, "no structure selected: give --label, --all-labels or --threshold");
  Structure s;
  for (std::size_t n = 0; n < selection.labels.size(); ++n) {
    const std::string& text = selection.labels[n];
    // A label written in a scene is blamed where it is written, and the volume named.
    const bool written = n < selection.where.size() && !selection.where[n].file.empty();
    const FileLoc at = written ? selection.where[n] : where;
    const std::string in = written ? " in " + volume.path.string() : "";
    std::int32_t label = 0;
    if (auto v = as_integer(text)) {
      if (*v < std::numeric_limits<std::int32_t>::min() ||
          *v > std::numeric_limits<std::int32_t>::max())
        throw Error(at, "label " + text + " is out of range" + in);
      label = static_cast<std::int32_t>(*v);
    } else {
      if (!volume.table)
        throw Error(at, "label '" + text +
                            "' is a name, but no label table was found beside the volume" + in);
      auto found = volume.table->find(text);
      if (!found) {
        std::string msg = "no label named '" + text + "' in " + volume.table->source.string();
        auto near = volume.table->near(text);
        if (!near.empty()) {
          msg += "; did you mean ";
          for (std::size_t n = 0; n < near.size(); ++n) msg += (n ? ", " : "") + near[n];
          msg += "?";
        }
        throw Error(at, msg);
      }
      label = static_cast<std::int32_t>(*found);
    }
    auto it = counts.find(label);
    if (it == counts.end() || it->second == 0)
      throw Error(at,
                  "selection matches nothing: label " + std::to_string(label) +
                      (name_of(label).rfind("label_", 0) == 0 ? "" : " (" + name_of(label) + ")") +
                      " has no voxels" + in);
    if (sets.set_of(label) >= 0) continue;
    sets.add(label, 0);
    s.labels.push_back(label);
    s.voxels += it->second;
    s.name += (s.name.empty() ? "" : "+") + name_of(label);
  }
  out.push_back(std::move(s));
  return out;
}

std::vector<std::uint8_t> threshold_mask(const IntensityVolume& volume, double lo, double hi) {
  std::vector<std::uint8_t> mask(volume.values.size());
  std::size_t inside = 0;
  for (std::size_t n = 0; n < volume.values.size(); ++n) {
    const float v = volume.values[n];
    if (std::isnan(v))
      throw Error(FileLoc(volume.path),
                  "NaN intensity at voxel " +
                      detail::voxel_string(volume.grid, static_cast<std::int64_t>(n)));
    mask[n] = (v >= lo) & (v <= hi);
    inside += mask[n];
  }
  if (inside == 0)
    throw Error(FileLoc(volume.path), "selection matches nothing: no voxel in [" +
                                          std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return mask;
}

std::pair<double, double> parse_threshold(const std::string& text) {
  auto number = [&](const std::string& s) {
    try {
      std::size_t used = 0;
      double v = std::stod(s, &used);
      if (used != s.size() || std::isnan(v)) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      throw Error(FileLoc("--threshold"), "expected LO or LO:HI with numbers, got '" + text + "'");
    }
  };
  std::size_t colon = text.find(':');
  double lo = number(text.substr(0, colon));
  double hi = colon == std::string::npos ? std::numeric_limits<double>::infinity()
                                         : number(text.substr(colon + 1));
  if (hi < lo) throw Error(FileLoc("--threshold"), "HI is below LO in '" + text + "'");
  return {lo, hi};
}

}  // namespace fabrica
