// Line, keyword and field syntax of Abaqus / CalculiX input files, shared by the reader, the
// lossless writer and the exporter. Internal to core/io/abaqus.
//
// An input file is a sequence of lines of three kinds: keyword lines ("*NODE, NSET=ALL"),
// comment lines ("**" in the first non-blank columns) and data lines (comma-separated fields).
// A keyword line that ends with a comma continues on the next line. Keyword and parameter
// names are case-insensitive and blanks inside them do not count ("*Shell Section" and
// "*SHELLSECTION" are the same keyword).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/base/result.h"
#include "core/io/text_lines.h"
#include "core/model/model.h"

namespace mw::io::abaqus {

enum class LineKind : std::uint8_t { kBlank, kComment, kKeyword, kData };

// Lines: io::LineSpan and io::line_at (core/io/text_lines.h).
LineKind classify_line(std::string_view line);
// Start of the first keyword line at or after `pos` (a line start), or text.size(). Jumps from
// '*' to '*' with memchr, so big data blocks cost next to nothing to skip.
std::uint64_t next_keyword_line(std::string_view text, std::uint64_t pos);
// True when the line's last non-blank character is a comma (a continued record).
bool ends_with_comma(std::string_view line);

struct Param {
  std::string name;   // upper case, blanks removed ("ELSET")
  std::string value;  // blanks trimmed, surrounding double quotes removed; empty if none
  bool has_value = false;
  int column = 0;     // 1-based column of the parameter in its line (for messages)
  int line_delta = 0; // 0: on the keyword's first line, 1: on its first continuation line ...
};

struct Keyword {
  std::string name;     // upper case, blanks removed: "SHELLSECTION"
  std::string display;  // as written, for messages: "*Shell Section"
  std::vector<Param> params;
  std::uint64_t begin = 0;  // offset of the keyword line
  std::uint64_t end = 0;    // first byte after the keyword line and its continuation lines

  const Param* find(std::string_view upper_name) const;
  bool has(std::string_view upper_name) const { return find(upper_name) != nullptr; }
  // Value of the parameter, or "" when it is absent.
  std::string_view value(std::string_view upper_name) const;
};

// Parses the keyword line that starts at `begin` (a line classified kKeyword) and its
// continuation lines. Fails (kParse) on an unbalanced quote; `file` names the file in errors.
Result<Keyword> parse_keyword(std::string_view text, std::uint64_t begin, const std::string& file);

// Upper-cases ASCII and removes blanks: how Abaqus compares keyword, parameter and set names.
std::string normalize_name(std::string_view s);

// Splits a data line at commas. Fields are trimmed; a trailing comma yields a last empty
// field. Positions are byte offsets of each trimmed field inside `line`.
struct Field {
  std::string_view text;
  std::uint32_t pos = 0;
};
void split_fields(std::string_view line, std::vector<Field>& out);

// A number read from a data field: the value, or why it is not one.
bool parse_label(std::string_view field, Label& out);  // positive 32-bit integer
bool parse_finite_real(std::string_view field, double& out);
// Why parse_label refused a field, for a message after the quoted field: "is out of range
// (labels are positive 32-bit integers)" or "is not a positive 32-bit integer".
std::string label_problem(std::string_view field);
// The field quoted (quote_excerpt) and why parse_finite_real refused it: "'1e400' is out of range".
std::string real_problem(std::string_view field);

// What the reader needs to know about an element type.
struct ElementTypeInfo {
  int nodes = 0;         // nodes per element; 0 = unknown (a trailing comma continues the record)
  bool shell = false;    // read into Model::shells
  ShellType shell_type = ShellType::kQuad4;
  int corners = 0;       // shells: 3 or 4; the remaining nodes are mid-side nodes
  bool optional_nodes = false;  // a record may stop short (a connector grounded at its end)
};
// Upper-case TYPE= value -> info. Unknown types are "other" elements of unknown node count.
ElementTypeInfo element_type_info(std::string_view upper_type);
// The Abaqus type name Meshwright writes for a new shell of this type.
const char* default_type_name(ShellType t);

// 1-based line and column of byte offsets, cheap when asked in increasing order (the reader
// and writer walk each file front to back).
class LineCounter {
 public:
  explicit LineCounter(std::string_view text) : text_(text) {}
  int line_at(std::uint64_t offset);
  int column_at(std::uint64_t offset) const;

 private:
  std::string_view text_;
  std::uint64_t pos_ = 0;
  int line_ = 1;
};

// Error at a byte offset of a file: computes line and column.
Error error_at(ErrorCode code, std::string message, const std::string& file, std::string_view text,
               std::uint64_t offset, std::string keyword);

// Quotes a name for a keyword parameter when Abaqus needs it (blanks, commas, '=').
std::string quote_name_if_needed(std::string_view name);

// CalculiX reads numeric fields through a 20-column Fortran format; longer ones fail.
inline constexpr int kMaxRealChars = 20;
// Shortest text that reads back as exactly `v` ("1.5", "-2e-07", "1234.5678"); when that needs
// more than kMaxRealChars characters (rare: negative, 17 digits and an exponent), the closest
// value that fits.
std::string shortest_real(double v);
// shortest_real(v) and std::to_string(v) appended to `out` without a temporary string.
void append_real(std::string& out, double v);
void append_int(std::string& out, std::int64_t v);

}  // namespace mw::io::abaqus
