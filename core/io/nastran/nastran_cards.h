// Nastran bulk data cards as text: where a card ends (its continuation lines) and its data
// fields in small (8-column), large (16-column, name with '*') or free (comma) format.
// Internal to core/io/nastran; the reader and the writer share it so both see one card the
// same way.
//
// Field numbering: data field k (0-based) is Nastran field (k % 8) + 2 of logical line k / 8;
// a large-field logical line spans two physical lines of four fields each.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/text_lines.h"

namespace mw::io::nastran {

enum class FieldFormat : std::uint8_t { kSmall, kLarge, kFree };

inline constexpr std::uint32_t kNoLine = ~0u;
inline constexpr std::size_t kFixedColumns = 80;  // fixed-format text beyond column 80 is ignored

// One physical line of text without its line end.
struct TextLine {
  std::string_view text;    // without "\n" / "\r\n"
  std::uint64_t begin = 0;  // byte offset of the line in the file
  std::uint64_t next = 0;   // byte offset of the following line
};

// The line starting at byte `pos` (pos < text.size()). Inline: the scan and the lexers split
// every line of a deck with it.
inline TextLine line_at(std::string_view text, std::uint64_t pos) {
  const io::LineSpan s = io::line_at(text, pos);
  return {text.substr(s.begin, s.end - s.begin), s.begin, s.next};
}

enum class LineKind : std::uint8_t {
  kBlank,         // empty, blanks only, or a '$' comment
  kContinuation,  // starts with '+', '*', ',' or a blank followed by data
  kStart,         // starts with a card name (or INCLUDE / ENDDATA / BEGIN ...)
};
LineKind classify_line(std::string_view line);

// Old-style continuation: `line` (a start line) repeats in field 1 the field-10 marker of
// `prev`, the card's last line with fields.
bool continues_by_marker(std::string_view prev, std::string_view line);

// End of the card whose first line starts at `begin`: after the last continuation line
// (comment and blank lines between continuation lines belong to the card). `lines` gets the
// number of physical lines of the card. Continuation lines start with '+', '*', ',' or a
// blank, or repeat the previous line's field-10 marker.
std::uint64_t card_end(std::string_view text, std::uint64_t begin, std::uint32_t* lines = nullptr);

// card_end plus where the scan goes on: the first line after the card that is not blank or a
// comment (text.size() at the end), `skipped` = physical lines from the card's first line to it.
struct CardExtent {
  std::uint64_t end = 0;
  std::uint32_t lines = 1;
  std::uint64_t next = 0;
  std::uint32_t skipped = 1;
};
CardExtent card_extent(std::string_view text, std::uint64_t begin);
// The same from the card's first line, already split; `after` (when given and the card is not
// the text's last) gets the line at `next`.
CardExtent card_extent(std::string_view text, const TextLine& first, TextLine* after = nullptr);

// A physical line of a card that holds fields.
struct CardLine {
  std::uint64_t begin = 0;         // byte offset in the file
  std::uint32_t length = 0;        // bytes before the line end
  std::uint32_t line_in_card = 0;  // physical line index from the card's first line
  FieldFormat format = FieldFormat::kSmall;
  bool tabs = false;                // tabs were expanded (columns below count tab stops of 8)
  std::uint32_t comment = kNoLine;  // byte column of an inline '$' comment, if any
};

struct Field {
  std::string_view text;          // raw text (fixed: the column slice; free: between separators)
  std::string_view value;         // text without surrounding blanks
  std::uint32_t line = kNoLine;   // index into LexedCard::lines; kNoLine: not on any line
  std::uint32_t column = 0;       // 0-based column of the field start in that line
  std::uint32_t byte_column = 0;  // 0-based byte column in the original line (differs with tabs)
  std::uint8_t width = 0;         // 8 or 16 (fixed); free: 0
  bool present = false;           // false: the line ends before this field
};

struct LexedCard {
  char name_buf[16] = {};  // upper-case card name without '*'
  std::uint8_t name_len = 0;
  bool large = false;                        // name written with '*'
  FieldFormat format = FieldFormat::kSmall;  // of the first line
  std::uint64_t begin = 0, end = 0;
  std::vector<Field> fields;
  std::vector<CardLine> lines;
  std::deque<std::string> expanded;  // tab-expanded copies of lines (stable addresses)

  std::string_view name() const { return {name_buf, name_len}; }
  // Data field k without surrounding blanks, empty when blank or absent.
  std::string_view field(std::size_t k) const {
    return k < fields.size() ? fields[k].value : std::string_view();
  }
  void clear();
};

// Lexes the card occupying [begin, end) of `text` (from card_end). Never fails: malformed text
// gives blank or odd fields that the card readers reject with a located error.
void lex_card(std::string_view text, std::uint64_t begin, std::uint64_t end, LexedCard& out);

// The data fields of a card as lex_card gives them (values only), for the cards that need
// none of its care: no tab and no '$' on any line, no blank or comment line inside the card,
// at most kQuickFields fields. quick_lex returns false for any other card (then use lex_card);
// where it returns true, field(k) equals lex_card's LexedCard::field(k) for every k.
inline constexpr std::size_t kQuickFields = 24;
struct QuickFields {
  std::string_view value[kQuickFields];
  std::size_t count = 0;  // LexedCard::fields.size()
  std::string_view field(std::size_t k) const { return k < count ? value[k] : std::string_view(); }
};
bool quick_lex(std::string_view text, std::uint64_t begin, std::uint64_t end, QuickFields& out);

// Upper-case card name of a start line (without '*'), for dispatch before lexing.
std::string_view card_name_of(std::string_view line, char (&buf)[16], bool* large = nullptr);

// Copy of `src` with tabs expanded to stops every 8 columns.
void expand_tabs(std::string_view src, std::string& out);

// Nastran field number (2..9) and logical line (0 = first) of data field k, for messages.
std::string describe_field(std::size_t k, const char* what);

}  // namespace mw::io::nastran
