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

// Where finished export text goes while later blocks are still being formatted: export_deck
// hands it to the staged output file (core/io/output_files.h), so the file write overlaps the
// formatting instead of following it, and the deck is never held whole in memory. Without one
// (export_text into a string) everything is appended to `out`.
class TextStream {
 public:
  virtual ~TextStream() = default;
  // Takes the bytes of `text` in order; leaves `text` cleared (its capacity kept, for reuse).
  // After a failure it drops what follows; failed() says so and the owner reports the error.
  virtual void write(std::string& text) = 0;
  virtual bool failed() const = 0;
};

// Text gathered in `out` before it is handed on: small enough to stay in cache, large enough
// that a write call per piece costs nothing.
inline constexpr std::size_t kStreamFlushBytes = std::size_t{1} << 20;

// Hands `out` to `stream` (when there is one and `out` holds at least `min_bytes`).
inline void flush_text(std::string& out, TextStream* stream, std::size_t min_bytes = 0) {
  if (stream == nullptr || out.empty() || out.size() < min_bytes) return;
  stream->write(out);
  out.clear();
}

// Items per block: enough work to hide a task's overhead, small enough to balance 2 cores.
inline constexpr std::size_t kExportItemsPerBlock = 8192;

// Appends card(text, i) for every item i in [0, n) to `out`, or, with a `stream`, hands `out`
// and then each finished block to the stream. Blocks go through a TBB pipeline: formatted in
// parallel into a ring of buffers that are reused (fresh memory costs a page fault per 4 KiB,
// more than the formatting), passed on in block order. Without a stream reserve `out` for the
// whole deck first: growing it copies what it holds. parallel = false: a plain loop.
template <class CardFn>
void append_in_blocks(std::string& out, std::size_t n, std::size_t bytes_per_item, const CardFn& card,
                      bool parallel = true, TextStream* stream = nullptr) {
  const std::size_t blocks = (n + kExportItemsPerBlock - 1) / kExportItemsPerBlock;
  if (blocks <= 1 || !parallel) {
    if (stream == nullptr) reserve_text(out, n * bytes_per_item);
    for (std::size_t i = 0; i < n; ++i) {
      card(out, i);
      if ((i & 1023) == 1023) flush_text(out, stream, kStreamFlushBytes);
    }
    return;
  }
  if (stream == nullptr) reserve_text(out, n * bytes_per_item);
  flush_text(out, stream);
  // At most `slots` blocks are in flight and they leave in order, so block b + slots starts
  // only after block b has been passed on: its buffer is free.
  const std::size_t slots = 2 * static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency())) + 2;
  std::vector<std::string> ring(slots);
  std::size_t next = 0;
  tbb::parallel_pipeline(
      slots,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next == blocks || (stream != nullptr && stream->failed())) {
                                              fc.stop();
                                              return 0;
                                            }
                                            return next++;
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
          tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, [&](std::size_t b) {
            std::string& s = ring[b % slots];
            if (stream != nullptr) stream->write(s);
            else out += s;
          }));
}

// A run of items written under one header: `header` comes right before the group's first item
// (or, for an empty group, before the next group's header).
struct TextGroup {
  std::string header;
  std::size_t count = 0;
};

// append_in_blocks over the items of all `groups` in turn, each group's header before its
// first item: card(text, g, j) for item j of group g. The blocks are cut over all items
// together, so many small groups (an exporter's shells per part) still format in parallel;
// the text is the same as the plain loop's: header, items, next header ...
template <class CardFn>
void append_groups_in_blocks(std::string& out, const std::vector<TextGroup>& groups, std::size_t bytes_per_item,
                             const CardFn& card, bool parallel = true, TextStream* stream = nullptr) {
  // first[g]: global index of group g's first item. Headers of empty groups ride on the next
  // non-empty group's first item (pending), or follow the last item.
  std::vector<std::size_t> first(groups.size() + 1, 0);
  for (std::size_t g = 0; g < groups.size(); ++g) first[g + 1] = first[g] + groups[g].count;
  std::vector<std::string> lead(groups.size());
  std::string pending;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    pending += groups[g].header;
    if (groups[g].count == 0) continue;
    lead[g].swap(pending);
    pending.clear();
  }
  const std::size_t n = first.back();
  if (n > 0) {
    append_in_blocks(out, n, bytes_per_item, [&](std::string& text, std::size_t i) {
      // The last group starting at or before i: it holds i (first[g + 1] > i), so it is not empty.
      const std::size_t g =
          static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), i) - first.begin()) - 1;
      const std::size_t j = i - first[g];
      if (j == 0) text += lead[g];
      card(text, g, j);
    }, parallel, stream);
  }
  out += pending;
}

}  // namespace mw::io
