// First pass of the Nastran reader: splits the main file and its includes into bulk data
// cards. Executive and case control (before BEGIN BULK) and everything after ENDDATA are
// not cards; they stay in the source text verbatim. Internal to core/io/nastran.
#pragma once

#include <cstdint>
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

// True when the line (leading blanks allowed) is BEGIN BULK or BEGIN SUPER=...
bool is_begin_bulk(std::string_view line);

// True when the line is ENDDATA (the end of the bulk data).
bool is_enddata(std::string_view line);

}  // namespace mw::io::nastran
