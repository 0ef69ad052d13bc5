// Small helpers shared by the topology builder and its counting functions (internal to
// core/topology; not part of the public API).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

namespace mw::detail {

using Corners = std::array<std::uint32_t, 4>;

// Edge slots of a shell: 3 for a triangle (n[3] == n[2]), else 4.
inline int edge_slots(const Corners& c) { return c[3] == c[2] ? 3 : 4; }

// Far end of edge slot k (corner k to the next corner; a triangle closes 2 -> 0).
inline std::uint32_t edge_end(const Corners& c, int slots, int k) {
  return c[static_cast<std::size_t>(k + 1 == slots ? 0 : k + 1)];
}

// Writes the distinct corners of a shell to out (first occurrence order); returns how many.
inline int distinct_corners(const Corners& c, std::uint32_t out[4]) {
  int n = 0;
  for (const std::uint32_t v : c) {
    bool seen = false;
    for (int j = 0; j < n; ++j) seen |= out[j] == v;
    if (!seen) out[n++] = v;
  }
  return n;
}

// Batcher's odd-even merge sort network for n = 2^k items, as (i, j) compare-exchange pairs.
// The pairs do not depend on the data, so sorting with them has no unpredictable branches:
// on short rows that beats insertion sort, whose compares mispredict about half the time.
template <std::size_t kN>
constexpr auto make_sort_network() {
  constexpr std::size_t kPairs = kN == 4 ? 5 : kN == 8 ? 19 : kN == 16 ? 63 : 0;
  static_assert(kPairs > 0);
  std::array<std::array<std::uint8_t, 2>, kPairs> pairs{};
  std::size_t n = 0;
  for (std::size_t p = 1; p < kN; p <<= 1)
    for (std::size_t k = p; k >= 1; k >>= 1)
      for (std::size_t j = k % p; j + k < kN; j += 2 * k)
        for (std::size_t i = 0; i < std::min(k, kN - j - k); ++i)
          if ((i + j) / (2 * p) == (i + j + k) / (2 * p))
            pairs[n++] = {static_cast<std::uint8_t>(i + j), static_cast<std::uint8_t>(i + j + k)};
  return pairs;
}
constexpr auto kSortNetwork4 = make_sort_network<4>();
constexpr auto kSortNetwork8 = make_sort_network<8>();
constexpr auto kSortNetwork16 = make_sort_network<16>();

template <class T>
inline void compare_exchange(T& x, T& y) {
  const T lo = x < y ? x : y;
  const T hi = x < y ? y : x;
  x = lo;
  y = hi;
}

// Unrolled at compile time: fixed indices let the compiler keep the row in registers.
template <class T, const auto& kPairs, std::size_t... kI>
inline void run_network(T* __restrict v, std::index_sequence<kI...>) {
  (compare_exchange(v[kPairs[kI][0]], v[kPairs[kI][1]]), ...);
}

// Sorts first[0..n) for n <= kN; first must have room for kN items (the tail is overwritten).
// In place and element by element: copying through a local array made GCC move it with
// vector loads from scalar stores, which stall store forwarding.
template <std::size_t kN, const auto& kPairs, class T>
void sort_padded(T* __restrict first, std::size_t n) {
  for (std::size_t i = n; i < kN; ++i) first[i] = std::numeric_limits<T>::max();
  run_network<T, kPairs>(first, std::make_index_sequence<kPairs.size()>());
}

// Sorts a short row (most rows hold 2 to 12 items). first must have room for 16 items.
template <class T>
void sort_small(T* first, std::size_t n) {
  if (n <= 1) return;
  if (n <= 4) return sort_padded<4, kSortNetwork4>(first, n);
  if (n <= 8) return sort_padded<8, kSortNetwork8>(first, n);
  if (n <= 16) return sort_padded<16, kSortNetwork16>(first, n);
  std::sort(first, first + n);
}

// True when the sorted row[0..kN) contains d (kN a power of two; rows padded at the end with
// kNoIndex, which is larger than any node). A binary search whose steps are selects, not
// branches: a merge or an early-exit scan mispredicts on every row.
template <std::size_t kN>
inline bool contains_sorted(const std::uint32_t* row, std::uint32_t d) {
  static_assert(kN > 0 && (kN & (kN - 1)) == 0);
  std::size_t pos = 0;
  for (std::size_t step = kN / 2; step > 0; step /= 2) pos += row[pos + step - 1] < d ? step : 0;
  return row[pos] == d;
}

// Union-find over dense indices with path halving. The smaller root wins a union, so the
// forest does not depend on anything but the order of calls.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }

  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  // Joins the sets of a and b; true when they were apart.
  bool unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (a < b) std::swap(a, b);
    parent_[a] = b;
    return true;
  }

 private:
  std::vector<std::uint32_t> parent_;
};

}  // namespace mw::detail
