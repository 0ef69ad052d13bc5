// Card layouts of the keywords Meshwright reads, and how many cards each element of an
// *ELEMENT_... block spans (per the keyword manual's option rules). The reader groups cards
// into elements with these; the writer uses the same rules to find an element's lines.
// Internal to core/io/lsdyna.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <string_view>
#include <vector>

#include "core/io/lsdyna/lsdyna_cards.h"
#include "core/io/lsdyna/lsdyna_scan.h"

namespace mw::io::lsdyna {

// Standard-format layouts (field_width() derives long and I10 widths).
inline constexpr FieldSpec kNodeCard[] = {{8, true, "nid"}, {16, false, "x"}, {16, false, "y"},
                                          {16, false, "z"}, {8, true, "tc"},  {8, true, "rc"}};
inline constexpr FieldSpec kShellCard[] = {{8, true, "eid"}, {8, true, "pid"}, {8, true, "n1"}, {8, true, "n2"},
                                           {8, true, "n3"},  {8, true, "n4"},  {8, true, "n5"}, {8, true, "n6"},
                                           {8, true, "n7"},  {8, true, "n8"}};
inline constexpr FieldSpec kShellThicknessCard[] = {
    {16, false, "thic1"}, {16, false, "thic2"}, {16, false, "thic3"}, {16, false, "thic4"}, {16, false, "beta"}};
inline constexpr FieldSpec kShellOffsetCard[] = {{16, false, "offset"}};
inline constexpr FieldSpec kPartCard[] = {{10, false, "pid"},  {10, false, "secid"}, {10, false, "mid"},
                                          {10, false, "eosid"}, {10, false, "hgid"}, {10, false, "grav"},
                                          {10, false, "adpopt"}, {10, false, "tmid"}};
inline constexpr FieldSpec kTenFields[] = {{10, false, "f1"}, {10, false, "f2"}, {10, false, "f3"},
                                           {10, false, "f4"}, {10, false, "f5"}, {10, false, "f6"},
                                           {10, false, "f7"}, {10, false, "f8"}};
inline constexpr FieldSpec kSectionShellCard1[] = {{10, false, "secid"}, {10, false, "elform"}, {10, false, "shrf"},
                                                   {10, false, "nip"},   {10, false, "propt"},  {10, false, "qr/irid"},
                                                   {10, false, "icomp"}, {10, false, "setyp"}};
inline constexpr FieldSpec kSectionShellCard2[] = {{10, false, "t1"}, {10, false, "t2"}, {10, false, "t3"},
                                                   {10, false, "t4"}, {10, false, "nloc"}, {10, false, "marea"},
                                                   {10, false, "idof"}, {10, false, "edgset"}};
inline constexpr FieldSpec kParameterCard[] = {{10, false, "prmr1"}, {10, false, "val1"}, {10, false, "prmr2"},
                                               {10, false, "val2"},  {10, false, "prmr3"}, {10, false, "val3"},
                                               {10, false, "prmr4"}, {10, false, "val4"}};

// Fixed-column fast paths for the two cards that fill decks, shared by the reader and the
// writer: false when a card is anything but plain numbers in standard, long or I10 columns
// (the general path then reads it and words any error).
inline std::size_t id_columns(CardFormat f) { return f == CardFormat::kLong ? 20 : f == CardFormat::kI10 ? 10 : 8; }
inline std::size_t real_columns(CardFormat f) { return f == CardFormat::kLong ? 20 : 16; }

// An id field: eight digits at a time where the field is 8 columns.
inline bool fast_id(std::string_view line, std::size_t at, std::size_t w, std::int64_t& v) {
  return (w == 8 && at + 8 <= line.size() && fast_id8(line.data() + at, v)) || fast_int(line.substr(at, w), v);
}

// NID, X, Y, Z of a node card. A comma in the parsed fields fails them; one after them
// would make the card free format.
inline bool fast_node_card(std::string_view line, CardFormat format, std::int64_t& label, double xyz[3]) {
  const std::size_t wi = id_columns(format), wr = real_columns(format), used = wi + 3 * wr;
  if (line.size() < used || has_comma(line.substr(used))) return false;
  if (!fast_id(line, 0, wi, label)) return false;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t at = wi + k * wr;
    if (!(wr == 16 && fast_real16(line.data() + at, xyz[k])) && !fast_real(line.substr(at, wr), xyz[k])) return false;
  }
  return true;
}

// EID, PID, N1-N8 of a shell card (N1-N4 present and plain, N5-N8 plain or blank = 0).
inline bool fast_shell_card(std::string_view line, CardFormat format, std::int64_t v[10]) {
  const std::size_t w = id_columns(format);
  if (line.size() < 6 * w || (line.size() > 10 * w && has_comma(line.substr(10 * w)))) return false;
  for (std::size_t k = 0; k < 6; ++k)
    if (!fast_id(line, k * w, w, v[k])) return false;
  for (std::size_t k = 6; k < 10; ++k) {
    v[k] = 0;
    if (k * w >= line.size()) continue;
    const std::string_view field = line.substr(k * w, w);
    if (fast_id(line, k * w, w, v[k])) continue;
    if (!trim_field(field).empty()) return false;
    v[k] = 0;
  }
  return true;
}

// What an *ELEMENT_SHELL keyword's options add after card 1 of each element.
struct ShellOptions {
  bool thickness = false;  // _THICKNESS, _BETA, _MCID: THIC1-4 (+ BETA/MCID) card
  bool offset = false;     // _OFFSET card
  bool dof = false;        // _DOF: scalar-node card
  bool composite = false;  // _COMPOSITE(_LONG): ply cards until the next element card
  bool known = true;       // false: an option Meshwright does not know (block kept as text)
};
ShellOptions parse_shell_options(std::string_view name);

// Cards that follow card 1 of one element, composite plies not counted. `card1` is card 1
// split with kShellCard: 8-node shells (N5-N8 given) carry a second thickness card.
int shell_extra_cards(const ShellOptions& o, const CardFields& card1);

// True when `line` reads as a shell element card (EID, PID, N1-N3 positive integers):
// tells the next element's card 1 from composite ply cards, which have none of that shape.
bool looks_like_shell_card(std::string_view line, CardFormat format);

// The non-comment card lines of [begin, end): offsets of their first byte. Blank lines
// are cards (all fields default), except trailing ones unless `keep_trailing_blank`.
std::vector<std::uint64_t> card_lines(std::string_view text, std::uint64_t begin, std::uint64_t end,
                                      bool keep_trailing_blank = false);

// Groups the card lines of an *ELEMENT_SHELL block into elements: element i has cards
// [first[i], first[i + 1]) (first.back() == cards.size()). An element short of its cards
// at the end of the block keeps what is there; the parser reports it. A blank line where
// an element would start is spacing, not an element.
std::vector<std::uint32_t> group_shell_cards(std::string_view text, const std::vector<std::uint64_t>& cards,
                                             const ShellOptions& o, CardFormat format);

// The card lines of the element whose card 1 starts at `card1` in `block`: [begin, end)
// spans from card 1 to the line break of its last card.
struct ElementExtent {
  std::uint64_t begin = 0;
  std::uint64_t end = 0;
  int cards = 0;
};
ElementExtent shell_extent(std::string_view text, const Block& block, std::uint64_t card1);

// How an element family other than shells is read: the first card's layout, which fields
// hold the label, part and nodes, and how many more cards each element has.
struct OtherSpec {
  const char* kind = "";  // kind name for OtherElements (the keyword without options)
  CardLayout card;
  int label_field = 0;
  int pid_field = -1;                    // -1: no part on the card
  std::array<std::int8_t, 10> nodes{};  // node fields of the first card
  int node_count = 0;
  int extra_cards = 0;
  bool solid_two_card = false;  // nodes may be on a second card (N1-N10) when card 1 has none
};
// The spec for an *ELEMENT_... keyword other than shells, or nullopt when Meshwright does
// not read it (the block stays text).
std::optional<OtherSpec> other_element_spec(std::string_view name);
inline constexpr FieldSpec kSolidNodeCard[] = {{8, true, "n1"}, {8, true, "n2"}, {8, true, "n3"}, {8, true, "n4"},
                                               {8, true, "n5"}, {8, true, "n6"}, {8, true, "n7"}, {8, true, "n8"},
                                               {8, true, "n9"}, {8, true, "n10"}};

}  // namespace mw::io::lsdyna
