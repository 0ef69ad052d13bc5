// Label -> index maps for nodes, shells and parts. Deck labels are often dense (1..N or a
// few contiguous ranges), so the map needs nothing but the first label when the labels are
// min, min + 1, ... in order (checked for maps of 65536 labels and more, where it pays), uses a direct table when the label range is at most a few
// times the count, and a sorted (label, index) array otherwise.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "core/model/model.h"

namespace mw {

class LabelMap {
 public:
  // Builds the map from labels[i] -> i. Duplicate labels are collected in `duplicates()`
  // (the first occurrence wins); the caller decides whether that is an error.
  void build(std::span<const Label> labels);

  // Index of `label`, or kNoIndex when no entity has it. Thread-safe after build(). Inline
  // for the common case of labels that are the indices plus a constant (a reader resolves
  // four node labels per shell through this).
  std::uint32_t find(Label label) const {
    if (label < min_ || label > max_) return kNoIndex;
    if (consecutive_)
      return static_cast<std::uint32_t>(static_cast<unsigned long long>(label) - static_cast<unsigned long long>(min_));
    return find_listed(label);
  }
  bool contains(Label label) const { return find(label) != kNoIndex; }

  // (label, index of the later duplicate) pairs found by build().
  const std::vector<std::pair<Label, std::uint32_t>>& duplicates() const { return duplicates_; }
  Label max_label() const { return max_; }
  std::size_t memory_bytes() const;

 private:
  std::uint32_t find_listed(Label label) const;  // the table or the sorted array

  // labels[i] == min_ + i for every i: no table at all.
  bool consecutive_ = false;
  bool dense_ = true;
  Label min_ = 0, max_ = 0;
  std::vector<std::uint32_t> table_;                     // dense: index by label - min_
  std::vector<std::pair<Label, std::uint32_t>> sorted_;  // sparse
  std::vector<std::pair<Label, std::uint32_t>> duplicates_;
};

}  // namespace mw
