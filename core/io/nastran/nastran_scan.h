// First pass of the Nastran reader: splits the main file and its includes into bulk data
// cards. Executive and case control (before BEGIN BULK) and everything after ENDDATA are
// not cards; they stay in the source text verbatim. Internal to core/io/nastran.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/base/result.h"
#include "core/io/deck.h"
#include "core/io/deck_io.h"
#include "core/io/mapped_text.h"

namespace mw::io::nastran {

inline constexpr int kMaxIncludeDepth = 32;

// Where one bulk data card lies: bytes [begin, end()) of files[file], first line `line`.
// 24 bytes: one per card read, so the size counts for decks of short cards.
struct CardSpan {
  std::uint64_t begin = 0;
  std::uint32_t length = 0;  // bytes; a longer card is refused by scan_deck
  std::uint32_t file = 0;
  std::uint32_t line = 0;  // 1-based
  std::uint16_t code = 0;  // from the classifier given to scan_deck; 0 = not a card read

  std::uint64_t end() const { return begin + length; }
};
static_assert(sizeof(CardSpan) == 24);

// The cards of a scan: grows like a vector, but room taken for many cards at once is left
// unwritten until it is filled (the pieces of a parallel scan copy their cards into their
// room on TBB workers: the fresh pages are faulted and copied into in parallel, not in one
// serial copy).
class CardBuffer {
 public:
  CardBuffer() = default;
  CardBuffer(const CardBuffer&) = delete;
  CardBuffer& operator=(const CardBuffer&) = delete;
  ~CardBuffer();

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const CardSpan& operator[](std::size_t i) const { return data_[i]; }
  CardSpan& operator[](std::size_t i) { return data_[i]; }
  std::span<const CardSpan> view() const { return {data_, size_}; }
  void push_back(const CardSpan& c) {
    if (size_ == capacity_) grow(size_ + 1);
    data_[size_++] = c;
  }
  // Makes room for n more cards at the end and returns the index of the first (unwritten
  // until the caller fills it; a later growth moves the room with the rest).
  std::size_t extend(std::size_t n);
  void reserve(std::size_t n) {
    if (n > capacity_) grow(n);
  }
  // Takes storage from ::operator new holding `size` cards (room for `capacity`); what the
  // buffer held is dropped.
  void adopt(CardSpan* data, std::size_t size, std::size_t capacity);

 private:
  void grow(std::size_t at_least);
  CardSpan* data_ = nullptr;
  std::size_t size_ = 0, capacity_ = 0;
};

// Maps an upper-case card name to a small code (0: a card the reader keeps verbatim).
using CardClassifier = std::uint16_t (*)(std::string_view name);

// Scans files[0] (already loaded) and, with options.follow_includes, every INCLUDE it names
// (appended to `files` in the order met, relative to the including file). Cards come in
// reading order, includes spliced in at their statement; with a classifier, only cards it
// gives a code other than 0 are listed (the others stay in the text untouched). Warnings:
// continuation lines without a card, a main file with case control but no ENDDATA (truncated).
// Errors: missing include (kIo), include cycle or nesting deeper than kMaxIncludeDepth,
// unterminated quoted name (kParse). `hashed`: when given and files[0] is mapped, gets the
// range_hash of each piece of it scanned in parallel (for MappedText::seal).
Status scan_deck(std::vector<SourceFile>& files, const ReadOptions& options, std::vector<CardSpan>& cards,
                 Diagnostics& warnings, CardClassifier classify = nullptr, std::vector<HashedRange>* hashed = nullptr);
// The same into a CardBuffer (the reader's list: no copy into a vector).
Status scan_deck(std::vector<SourceFile>& files, const ReadOptions& options, CardBuffer& cards,
                 Diagnostics& warnings, CardClassifier classify = nullptr, std::vector<HashedRange>* hashed = nullptr);

// True when the line (leading blanks allowed) is BEGIN BULK or BEGIN SUPER=...
bool is_begin_bulk(std::string_view line);

// True when the line is ENDDATA (the end of the bulk data).
bool is_enddata(std::string_view line);

}  // namespace mw::io::nastran
