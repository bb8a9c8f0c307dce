#pragma once
// label -> set of a LabelSets, as a dense table over the selected labels' range, or a hash map
// where they spread too far for one. Shared by the shell extractor (surface.cpp) and the smooth
// surface (smooth_surface.cpp).

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "fabrica/extract/surface.h"

namespace fabrica::detail {

class SetTable {
 public:
  explicit SetTable(const LabelSets& sets) {
    if (sets.empty()) return;
    lo_ = sets.map().begin()->first;
    const std::int64_t hi = sets.map().rbegin()->first;
    if (hi - lo_ < (std::int64_t{1} << 24)) {
      table_.assign(static_cast<std::size_t>(hi - lo_ + 1), -1);
      for (const auto& [label, set] : sets.map())
        table_[static_cast<std::size_t>(label - lo_)] = set;
    } else {  // labels spread too far for a table: a hash map, slower but exact
      sparse_.insert(sets.map().begin(), sets.map().end());
    }
  }
  // The label's set, -1 for none.
  int set_of(std::int32_t label) const {
    if (!sparse_.empty()) {
      auto it = sparse_.find(label);
      return it == sparse_.end() ? -1 : it->second;
    }
    std::uint64_t off = static_cast<std::uint64_t>(static_cast<std::int64_t>(label) - lo_);
    return off < table_.size() ? table_[off] : -1;
  }

 protected:
  std::int64_t lo_ = 0;
  std::vector<int> table_;
  std::unordered_map<std::int32_t, int> sparse_;
};

}  // namespace fabrica::detail
