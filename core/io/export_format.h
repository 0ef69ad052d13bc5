// Block-parallel text of the exporters' node and shell cards. The items are cut into blocks
// of a fixed size (never dependent on the thread count); each block is formatted on a TBB
// worker into its own buffer and the buffers are appended in order, so the text is the same as
// a plain loop's on any machine (tests/io/test_export_identity.cpp compares the two).
#pragma once

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mw::io {

// Reserves `out` for `bytes` more and asks the kernel to back the fresh part with huge pages
// (Linux transparent huge pages in "madvise" mode): an export touches every byte of its text
// once, and a 4 KiB page fault per page cost more than formatting the bytes in it. A hint only:
// where it is refused, nothing changes.
inline void reserve_text(std::string& out, std::size_t bytes) {
  if (out.capacity() >= out.size() + bytes) return;
  out.reserve(out.size() + bytes);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(out.data() + out.size());
  const auto end = reinterpret_cast<std::uintptr_t>(out.data() + out.capacity());
  const std::uintptr_t b = (begin + kHuge - 1) & ~(kHuge - 1), e = end & ~(kHuge - 1);
  if (e > b) madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
#endif
}

// Items per block: enough work to hide a task's overhead, small enough to balance 2 cores.
inline constexpr std::size_t kExportItemsPerBlock = 8192;

// Appends card(text, i) for every item i in [0, n) to `out`. Blocks go through a TBB pipeline:
// formatted in parallel into a ring of buffers that are reused (fresh memory costs a page fault
// per 4 KiB, more than the formatting), appended to `out` in block order. Reserve `out` for the
// whole deck first: growing it copies what it holds. parallel = false: a plain loop.
template <class CardFn>
void append_in_blocks(std::string& out, std::size_t n, std::size_t bytes_per_item, const CardFn& card,
                      bool parallel = true) {
  const std::size_t blocks = (n + kExportItemsPerBlock - 1) / kExportItemsPerBlock;
  reserve_text(out, n * bytes_per_item);
  if (blocks <= 1 || !parallel) {
    for (std::size_t i = 0; i < n; ++i) card(out, i);
    return;
  }
  // At most `slots` blocks are in flight and they leave in order, so block b + slots starts
  // only after block b has been appended: its buffer is free.
  const std::size_t slots = 2 * static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency())) + 2;
  std::vector<std::string> ring(slots);
  std::size_t next = 0;
  tbb::parallel_pipeline(
      slots,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next == blocks) fc.stop();
                                            return next < blocks ? next++ : 0;
                                          }) &
          tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel,
                                                     [&](std::size_t b) {
                                                       std::string& s = ring[b % slots];
                                                       s.clear();
                                                       const std::size_t i0 = b * kExportItemsPerBlock;
                                                       const std::size_t i1 = std::min(n, i0 + kExportItemsPerBlock);
                                                       s.reserve((i1 - i0) * bytes_per_item);
                                                       for (std::size_t i = i0; i < i1; ++i) card(s, i);
                                                       return b;
                                                     }) &
          tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order,
                                              [&](std::size_t b) { out += ring[b % slots]; }));
}

}  // namespace mw::io
