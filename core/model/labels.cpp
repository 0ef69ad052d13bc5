#include "core/model/labels.h"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "core/base/fresh_storage.h"

namespace mw {

namespace {

// Below this many labels one thread builds the map.
constexpr std::size_t kParallelLabels = std::size_t{1} << 16;

// True when labels rise strictly (no duplicates possible), checked on all cores.
bool strictly_increasing(std::span<const Label> labels) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(1, labels.size(), kParallelLabels / 4), true,
      [&](const tbb::blocked_range<std::size_t>& r, bool ok) {
        for (std::size_t i = r.begin(); ok && i != r.end(); ++i) ok = labels[i - 1] < labels[i];
        return ok;
      },
      [](bool a, bool b) { return a && b; });
}

}  // namespace

void LabelMap::build(std::span<const Label> labels) {
  table_.clear();
  sorted_.clear();
  duplicates_.clear();
  consecutive_ = false;
  if (labels.empty()) {
    dense_ = true;
    min_ = max_ = 0;
    return;
  }
  // Most decks number their nodes and shells in rising order: then there are no duplicates
  // to find, and every label owns the table slots up to the next one, so the map is filled
  // in one parallel pass that writes each slot once.
  if (labels.size() >= kParallelLabels && strictly_increasing(labels)) {
    const std::size_t n = labels.size();
    min_ = labels.front();
    max_ = labels.back();
    const unsigned long long range = static_cast<unsigned long long>(max_) - static_cast<unsigned long long>(min_) + 1;
    dense_ = range != 0 && range <= 4ull * n + 1024 && range < (1ull << 32);
    // Rising strictly and n labels in a range of n: exactly min_, min_ + 1, ...
    consecutive_ = dense_ && range == n;
    if (consecutive_) return;
    const auto slot = [&](std::size_t i) {
      return static_cast<std::size_t>(static_cast<unsigned long long>(labels[i]) - static_cast<unsigned long long>(min_));
    };
    if (dense_) {
      resize_fresh(table_, static_cast<std::size_t>(range));
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kParallelLabels / 4),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                            const std::size_t s = slot(i), next = i + 1 < n ? slot(i + 1) : s + 1;
                            table_[s] = static_cast<std::uint32_t>(i);
                            std::fill(table_.begin() + static_cast<std::ptrdiff_t>(s + 1),
                                      table_.begin() + static_cast<std::ptrdiff_t>(next), kNoIndex);
                          }
                        });
    } else {
      resize_fresh(sorted_, n);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kParallelLabels / 4),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                            sorted_[i] = {labels[i], static_cast<std::uint32_t>(i)};
                        });
    }
    return;
  }
  const auto [mn, mx] = std::minmax_element(labels.begin(), labels.end());
  min_ = *mn;
  max_ = *mx;
  // Dense when the table costs at most ~4 entries per label (and stays addressable).
  // Unsigned difference: labels at the ends of the 64-bit range must not overflow.
  const unsigned long long range = static_cast<unsigned long long>(max_) - static_cast<unsigned long long>(min_) + 1;
  dense_ = range != 0 && range <= 4ull * labels.size() + 1024 && range < (1ull << 32);
  if (dense_) {
    assign_fresh(table_, static_cast<std::size_t>(range), kNoIndex);
    for (std::size_t i = 0; i < labels.size(); ++i) {
      std::uint32_t& slot = table_[static_cast<std::size_t>(static_cast<unsigned long long>(labels[i]) - static_cast<unsigned long long>(min_))];
      if (slot == kNoIndex)
        slot = static_cast<std::uint32_t>(i);
      else
        duplicates_.emplace_back(labels[i], static_cast<std::uint32_t>(i));
    }
    return;
  }
  sorted_.resize(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i)
    sorted_[i] = {labels[i], static_cast<std::uint32_t>(i)};
  std::sort(sorted_.begin(), sorted_.end());
  std::size_t w = 0;
  for (std::size_t r = 0; r < sorted_.size(); ++r) {
    if (w > 0 && sorted_[w - 1].first == sorted_[r].first) {
      duplicates_.push_back(sorted_[r]);
      continue;
    }
    sorted_[w++] = sorted_[r];
  }
  sorted_.resize(w);
}

std::uint32_t LabelMap::find_listed(Label label) const {
  if (dense_) return table_.empty() ? kNoIndex
                          : table_[static_cast<std::size_t>(static_cast<unsigned long long>(label) -
                                                            static_cast<unsigned long long>(min_))];
  auto it = std::lower_bound(sorted_.begin(), sorted_.end(), std::pair<Label, std::uint32_t>{label, 0});
  return (it != sorted_.end() && it->first == label) ? it->second : kNoIndex;
}

std::size_t LabelMap::memory_bytes() const {
  return table_.capacity() * sizeof(std::uint32_t) +
         sorted_.capacity() * sizeof(std::pair<Label, std::uint32_t>);
}

}  // namespace mw
