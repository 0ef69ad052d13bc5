// Block-parallel text of the exporters' node and shell cards. The items are cut into blocks
// of a fixed size (never dependent on the thread count); each block is formatted on a TBB
// worker into its own buffer and the buffers are appended in order, so the text is the same as
// a plain loop's on any machine (tests/io/test_export_identity.cpp compares the two).
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/base/fresh_storage.h"
#include "core/model/model.h"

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

// ---- the exporters' preparation on all cores ----------------------------------------------
// Labels, checks, counts and part groups over a million nodes and shells, done before (and
// between) the card pipelines: one thread for them left the other core idle for a sixth of an
// export. Every result is the plain loop's (max, min, sum, or; numbering and grouping in
// index order), on any number of threads.

// Rows per task of the passes below.
inline constexpr std::size_t kPrepRows = std::size_t{1} << 14;

// fn(i0, i1, acc) -> acc over the chunks of [0, n) on all cores, joined by `join`; `identity`
// must be join's identity (0 for a sum or a max of non-negative values, n for a min index).
template <class T, class Fn, class Join>
T reduce_rows(std::size_t n, T identity, const Fn& fn, const Join& join) {
  if (n <= kPrepRows) return fn(std::size_t{0}, n, identity);
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, kPrepRows), identity,
      [&](const tbb::blocked_range<std::size_t>& r, T acc) { return fn(r.begin(), r.end(), acc); }, join);
}

// The first i in [0, n) with pred(i), or n: where a check fails, so that its error names the
// same entity as the plain loop's.
template <class Pred>
std::size_t first_row(std::size_t n, const Pred& pred) {
  return reduce_rows(
      n, n,
      [&](std::size_t i0, std::size_t i1, std::size_t found) {
        if (found < i0) return found;  // an earlier row failed already
        for (std::size_t i = i0; i < i1; ++i)
          if (pred(i)) return std::min(found, i);
        return found;
      },
      [](std::size_t a, std::size_t b) { return std::min(a, b); });
}

// How many i in [0, n) have pred(i).
template <class Pred>
std::size_t count_rows(std::size_t n, const Pred& pred) {
  return reduce_rows(
      n, std::size_t{0},
      [&](std::size_t i0, std::size_t i1, std::size_t c) {
        for (std::size_t i = i0; i < i1; ++i) c += pred(i) ? 1 : 0;
        return c;
      },
      [](std::size_t a, std::size_t b) { return a + b; });
}

// The labels an export writes for n entities: own[i], except where fresh(i), which are
// numbered last + 1, last + 2, ... in index order. Where no entity needs a fresh label the
// model's own array is used as it is: a copy costs a pass over fresh memory, a page fault
// per 4 KiB, for nothing.
class ExportLabels {
 public:
  ExportLabels() = default;
  ExportLabels(ExportLabels&&) = default;  // the moved vector keeps its storage: data_ stays valid
  ExportLabels& operator=(ExportLabels&&) = default;
  ExportLabels(const ExportLabels&) = delete;
  ExportLabels& operator=(const ExportLabels&) = delete;

  // `last` is the number before the first fresh label; it ends as the last one given.
  template <class FreshFn>
  static ExportLabels number(std::span<const Label> own, Label& last, const FreshFn& fresh) {
    ExportLabels out;
    out.data_ = own.data();
    out.size_ = own.size();
    const std::size_t n = own.size(), chunks = (n + kPrepRows - 1) / kPrepRows;
    std::vector<std::size_t> before(chunks + 1, 0);  // fresh labels in the chunks before
    tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
      std::size_t k = 0;
      for (std::size_t i = c * kPrepRows, end = std::min(n, i + kPrepRows); i < end; ++i) k += fresh(i) ? 1 : 0;
      before[c + 1] = k;
    });
    for (std::size_t c = 0; c < chunks; ++c) before[c + 1] += before[c];
    if (before[chunks] == 0) return out;
    resize_fresh(out.owned_, n);
    tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
      Label next = last + static_cast<Label>(before[c]);
      for (std::size_t i = c * kPrepRows, end = std::min(n, i + kPrepRows); i < end; ++i)
        out.owned_[i] = fresh(i) ? ++next : own[i];
    });
    last += static_cast<Label>(before[chunks]);
    out.data_ = out.owned_.data();
    return out;
  }

  Label operator[](std::size_t i) const { return data_[i]; }
  std::size_t size() const { return size_; }
  std::span<const Label> span() const { return {data_, size_}; }

 private:
  const Label* data_ = nullptr;
  std::size_t size_ = 0;
  std::vector<Label> owned_;
};

// The largest of f(i) over [0, n) and `floor` (f returns `floor` or less for items it skips).
template <class Fn>
Label max_label(std::size_t n, Label floor, const Fn& f) {
  return reduce_rows(
      n, floor,
      [&](std::size_t i0, std::size_t i1, Label m) {
        for (std::size_t i = i0; i < i1; ++i) m = std::max(m, f(i));
        return m;
      },
      [](Label a, Label b) { return std::max(a, b); });
}

// Items of [0, n) grouped by key(i) in [0, keys) (kSkipItem: not written), each group in index
// order: the stable counting sort behind the exporters' per-part groups. Group k is
// at(begin[k]) ... at(begin[k + 1] - 1). Where the keys already rise in index order and none
// is skipped (most decks: a part's shells together), there is no order array at all.
struct GroupedItems {
  std::vector<std::size_t> begin;    // keys + 1 offsets
  std::vector<std::uint32_t> order;  // item at each position; empty: position == item
  std::size_t at(std::size_t j) const { return order.empty() ? j : order[j]; }
};
inline constexpr std::size_t kSkipItem = SIZE_MAX;

template <class KeyFn>
GroupedItems group_items(std::size_t n, std::size_t keys, const KeyFn& key) {
  // Chunks of items, each counted on its own: `chunks` histograms of `keys` counters, few
  // enough that they cost less than the items.
  const std::size_t chunks = std::clamp<std::size_t>(n / std::max(kPrepRows, 8 * keys), 1, 64);
  const std::size_t per = (n + chunks - 1) / chunks;
  std::vector<std::size_t> count(chunks * keys, 0);
  std::vector<std::uint8_t> rising(chunks, 1);
  std::vector<std::size_t> first_key(chunks, 0), last_key(chunks, 0);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    std::size_t* h = count.data() + c * keys;
    const std::size_t i0 = std::min(n, c * per), i1 = std::min(n, i0 + per);
    std::size_t prev = 0;
    bool up = true;
    for (std::size_t i = i0; i < i1; ++i) {
      const std::size_t k = key(i);
      if (k == kSkipItem) {
        up = false;
        continue;
      }
      ++h[k];
      if (i == i0) first_key[c] = k;
      up = up && k >= prev;
      prev = k;
    }
    rising[c] = up;
    last_key[c] = prev;
  });
  GroupedItems g;
  g.begin.assign(keys + 1, 0);
  bool identity = true;
  for (std::size_t c = 0; c < chunks; ++c) {
    identity = identity && rising[c];
    const std::size_t i0 = std::min(n, c * per);
    if (c > 0 && i0 < n && first_key[c] < last_key[c - 1]) identity = false;
  }
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::size_t k = 0; k < keys; ++k) g.begin[k + 1] += count[c * keys + k];
  for (std::size_t k = 0; k < keys; ++k) g.begin[k + 1] += g.begin[k];
  if (identity) return g;
  // Where each chunk's items of each key go: after the key's earlier groups and the same
  // key's items of the chunks before.
  for (std::size_t k = 0; k < keys; ++k) {
    std::size_t at = g.begin[k];
    for (std::size_t c = 0; c < chunks; ++c) {
      const std::size_t here = count[c * keys + k];
      count[c * keys + k] = at;
      at += here;
    }
  }
  resize_fresh(g.order, g.begin[keys]);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    std::size_t* at = count.data() + c * keys;
    const std::size_t i0 = std::min(n, c * per), i1 = std::min(n, i0 + per);
    for (std::size_t i = i0; i < i1; ++i) {
      const std::size_t k = key(i);
      if (k != kSkipItem) g.order[at[k]++] = static_cast<std::uint32_t>(i);
    }
  });
  return g;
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

// Appends the cards of every item in [0, n) to `out`, block(text, i0, i1) appending those of
// items i0 .. i1 - 1, or, with a `stream`, hands `out` and then each finished block to the
// stream. Blocks go through a TBB pipeline: formatted in parallel into a ring of buffers that
// are reused (fresh memory costs a page fault per 4 KiB, more than the formatting), passed on
// in block order. Without a stream reserve `out` for the whole deck first: growing it copies
// what it holds. parallel = false: a plain loop on this thread.
template <class BlockFn>
void append_item_blocks(std::string& out, std::size_t n, std::size_t bytes_per_item, const BlockFn& block,
                        bool parallel = true, TextStream* stream = nullptr) {
  const std::size_t blocks = (n + kExportItemsPerBlock - 1) / kExportItemsPerBlock;
  if (blocks <= 1 || !parallel) {
    if (stream == nullptr) reserve_text(out, n * bytes_per_item);
    for (std::size_t i0 = 0; i0 < n; i0 += 1024) {
      block(out, i0, std::min(n, i0 + 1024));
      flush_text(out, stream, kStreamFlushBytes);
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
                                                       block(s, i0, i1);
                                                       return b;
                                                     }) &
          tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, [&](std::size_t b) {
            std::string& s = ring[b % slots];
            if (stream != nullptr) stream->write(s);
            else out += s;
          }));
}

// append_item_blocks with card(text, i) for each item.
template <class CardFn>
void append_in_blocks(std::string& out, std::size_t n, std::size_t bytes_per_item, const CardFn& card,
                      bool parallel = true, TextStream* stream = nullptr) {
  append_item_blocks(out, n, bytes_per_item, [&](std::string& text, std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) card(text, i);
  }, parallel, stream);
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
    append_item_blocks(out, n, bytes_per_item, [&](std::string& text, std::size_t i0, std::size_t i1) {
      // The last group starting at or before i0 holds it (first[g + 1] > i0), so it is not
      // empty; later items step on past the groups that end before them (empty ones too).
      std::size_t g =
          static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), i0) - first.begin()) - 1;
      for (std::size_t i = i0; i < i1; ++i) {
        while (i >= first[g + 1]) ++g;
        if (i == first[g]) text += lead[g];
        card(text, g, i - first[g]);
      }
    }, parallel, stream);
  }
  out += pending;
}

}  // namespace mw::io
