// Internal to core/edit's journal (journal.h): the byte-level pieces the writer (journal.cpp),
// the codec (journal_codec.cpp) and the reader (journal_read.cpp) share. Format: docs/journal.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "core/base/result.h"
#include "core/edit/edit.h"

namespace mw::edit::detail {

// Records start and end at multiples of 8 bytes.
inline std::uint64_t pad8(std::uint64_t n) { return (n + 7) & ~std::uint64_t{7}; }

// A little-endian value at `p` (the host is little-endian: journal_codec.cpp asserts it).
template <class T>
T get(const std::uint8_t* p) {
  static_assert(std::is_trivially_copyable_v<T>);
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// The bytes of a record as pieces: small fields copied into `small`, large arrays referenced
// where they lie (a 1e6-node move is 52 MB: written straight from the edit's vectors, never
// copied into a buffer first). The referenced arrays must outlive the writer's use.
struct PayloadWriter {
  static constexpr std::size_t kCopyBelow = 4096;
  struct Piece {
    const std::uint8_t* external = nullptr;  // nullptr: bytes [offset, offset + length) of small
    std::size_t offset = 0, length = 0;
  };
  std::vector<std::uint8_t> small;
  std::vector<Piece> pieces;
  std::size_t open_from = 0;  // start of the run of `small` not yet a piece
  std::size_t total = 0;

  void clear() {
    small.clear();
    pieces.clear();
    open_from = total = 0;
  }
  void close_run() {
    if (small.size() > open_from) pieces.push_back({nullptr, open_from, small.size() - open_from});
    open_from = small.size();
  }
  void bytes(const void* p, std::size_t n) {
    if (n == 0) return;
    total += n;
    if (n < kCopyBelow) {
      const auto* c = static_cast<const std::uint8_t*>(p);
      small.insert(small.end(), c, c + n);
      return;
    }
    close_run();
    pieces.push_back({static_cast<const std::uint8_t*>(p), 0, n});
  }
  const std::uint8_t* data(const Piece& q) const { return q.external ? q.external : small.data() + q.offset; }
  // All pieces in order; call close_run() first.
  template <class F>
  void each(F&& f) const {
    for (const Piece& q : pieces) f(data(q), q.length);
  }
};

template <class T>
void put(PayloadWriter& w, T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  w.bytes(&v, sizeof(T));
}

// Whether an edit can be encoded: parallel arrays of one length, bounded texts. kInvalidArgument
// naming the change kind otherwise (no file named: the caller adds its own).
Status check_encodable(const Edit& e);
// Appends the payload of `e` (docs/journal.md, "Edit payload"). Precondition: check_encodable(e).
// Large arrays are referenced, not copied: `e` must outlive `out`'s pieces.
void encode_body(const Edit& e, PayloadWriter& out);

}  // namespace mw::edit::detail
