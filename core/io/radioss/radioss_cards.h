// Card layouts of the OpenRadioss starter block format, shared by the reader, the lossless
// writer and the exporter (internal to core/io/radioss).
//
// Every data line is fixed-format: integer fields are 10 columns wide, real fields 20, a line
// holds at most 100 columns. A line with '#' or '$' in column 1 is a comment, except the
// directives "#include <file>" and "#enddata"; a line with '/' in column 1 starts a block.
// Only the layouts Meshwright reads are described here; all other text is kept verbatim.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/io/text_lines.h"
#include "core/model/model.h"

namespace mw::io::radioss {

inline constexpr std::size_t kIntWidth = 10;
inline constexpr std::size_t kRealWidth = 20;
inline constexpr std::uint64_t kNoOffset = ~0ull;

// /NODE: node_ID (1-10), Xc (11-30), Yc (31-50), Zc (51-70).
inline constexpr std::size_t kNodeCoordColumn = 10;
// /SHELL and /SH3N: shell_ID, then 4 (or 3) node_IDs; phi at 61-80 and Thick at 81-100 on both.
inline constexpr std::size_t kShellPhiColumn = 60;
inline constexpr std::size_t kShellThickColumn = 80;

// One line of a source text, and the line that starts at an offset: io::LineSpan and
// io::line_at (core/io/text_lines.h).
using Line = LineSpan;
inline std::string_view line_text(std::string_view text, const Line& l) {
  return text.substr(l.begin, l.end - l.begin);
}

enum class LineKind : std::uint8_t { kData, kBlank, kComment, kKeyword, kInclude, kEndData };
LineKind classify_line(std::string_view line);

// The file named by an "#include" line (surrounding blanks and quotes removed); `column` is
// its 0-based start in the line.
std::string_view include_target(std::string_view line, std::size_t& column);

// A problem in one card: 0-based column in the line and a reason naming the field.
struct CardError {
  std::size_t column = 0;
  std::string message;
};

// The characters of columns [col, col + width) the line holds; `present` is false when the
// line ends before the field starts (a truncated card).
struct Field {
  std::string_view text;
  bool present = false;
};
Field fixed_field(std::string_view line, std::size_t col, std::size_t width);

// True when the line holds only blanks.
bool blank_line(std::string_view line);

// A required positive integer id (node, element, part ...) in a 10-column field.
bool read_id_field(std::string_view line, std::size_t col, const char* name, Label& out, CardError& err);
// An optional integer field: blank or absent reads as 0.
bool read_optional_int(std::string_view line, std::size_t col, const char* name, Label& out, CardError& err);
// A real field: blank or absent reads as 0 (the Radioss default); garbage or a non-finite
// value is an error. `required` makes an absent (truncated) field an error.
bool read_real_field(std::string_view line, std::size_t col, const char* name, bool required, double& out,
                     CardError& err);

struct NodeCard {
  Label label = 0;
  double xyz[3] = {0, 0, 0};
};
bool parse_node_card(std::string_view line, NodeCard& out, CardError& err);

struct ShellCard {
  Label label = 0;
  Label nodes[4] = {0, 0, 0, 0};
  double thick = 0;  // 0 = from the property
};
// `tria`: a /SH3N card (3 nodes). For a triangle nodes[3] repeats nodes[2].
bool parse_shell_card(std::string_view line, bool tria, ShellCard& out, CardError& err);

// Element families other than shells whose node ids Meshwright reads, so that those nodes
// count as used. Each card is element id + node fields in 10-column fields; TETRA10 puts the
// id on its own card and the ten nodes on the next one.
struct ElementFamily {
  std::string_view keyword;  // as written after '/': "BRICK"
  std::uint8_t node_fields;  // node fields after the id
  std::uint8_t required;     // leading node fields that must be given
  bool id_card_first;        // the id is alone on the first card (TETRA10)
  enum class Group : std::uint8_t { kSolid, kBeam, kSpring, kTruss, k2d, kRigid } group;
};
// Index into element_families() for a keyword name, or -1.
int find_element_family(std::string_view name);

// Material laws whose cards are title, "rho_i ...", "E nu ..." (Radioss Starter input: /MAT/LAW1
// ELAST, LAW2 PLAS_JOHNS and PLAS_ZERIL, LAW4 HYD_JCOOK, LAW13 RIGID, LAW27 PLAS_BRIT, LAW36
// PLAS_TAB, LAW44 COWPER, LAW60 PLAS_T3). Index of the law named by the keyword's second part
// ("LAW2" or "PLAS_JOHNS", any case), or -1.
int find_material_law(std::string_view name);
// The law's "LAWn" name, for messages.
std::string_view material_law_name(int law);
const ElementFamily& element_family(int index);

// Rigid connections (/RBODY, /RBE2, /RBE3): a title card, then a card whose first field is
// the main (or dependent) node. Their other nodes come from node groups, which are not read.
int find_rigid_family(std::string_view name);
std::string_view rigid_family_name(int index);

// Node ids of one element card (after the id field when `skip_id`): positive ids in order,
// blank or 0 fields skipped after the required ones; `count` says how many went to `out`.
bool parse_element_nodes(std::string_view line, bool skip_id, const ElementFamily& family, Label* out,
                         int& count, CardError& err);

// Writes `value` right-aligned in columns [col, col + width) of `line`, padding with blanks;
// false when it does not fit the field.
bool put_int(std::string& line, std::size_t col, std::size_t width, Label value);
// Writes `value` right-aligned in a 20-column real field, as the shortest text that reads
// back as `value` (or the closest that fits).
void put_real(std::string& line, std::size_t col, double value);

}  // namespace mw::io::radioss
