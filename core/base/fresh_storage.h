// Large arrays that are written front to back right after they are allocated (a deck's
// node and shell arrays, the topology's CSR rows). On the development VM the 4 KiB page
// faults of their first touch were a fifth to a quarter of loading a deck: where such an
// array must grow, its new storage is asked for transparent huge pages before anything is
// written. Only 2 MiB ranges wholly inside the array are advised, so the resident size
// stays that of the array; reused storage keeps its pages.
#pragma once

#include <cstddef>
#include <algorithm>
#include <vector>

namespace mw {

// madvise(MADV_HUGEPAGE) over the whole 2 MiB pages of [data, data + bytes) when bytes is
// at least 4 MiB; a hint, so errors (or no such call on the platform) are ignored.
void advise_huge_pages(const void* data, std::size_t bytes);

// Resizes v to n items. When v must grow, its old items are dropped (the caller overwrites
// every item) and the new storage is advised before it is first touched.
template <class T>
void resize_fresh(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

// Same, filled with `value` (one pass over fresh storage).
template <class T>
void assign_fresh(std::vector<T>& v, std::size_t n, const T& value) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.assign(n, value);
}

// Resizes v to n items keeping the items it has (new ones are `value`), growing like
// std::vector (at least doubling) into advised storage.
template <class T>
void grow_fresh(std::vector<T>& v, std::size_t n, const T& value = T()) {
  if (v.capacity() < n) {
    std::vector<T> w;
    const std::size_t cap = std::max(n, 2 * v.capacity());
    w.reserve(cap);
    advise_huge_pages(w.data(), cap * sizeof(T));
    w.assign(v.begin(), v.end());
    v.swap(w);
  }
  v.resize(n, value);
}

}  // namespace mw
