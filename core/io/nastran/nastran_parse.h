// Second pass of the Nastran reader: the cards Meshwright understands, read into plain
// records with deck labels (resolved to indices later, in nastran_reader.cpp). Blocks of
// cards are parsed independently, so the reader can run them in parallel and still merge
// them in card order. Internal to core/io/nastran.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <span>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/base/result.h"
#include "core/io/deck.h"
#include "core/io/nastran/nastran_cards.h"
#include "core/io/nastran/nastran_coords.h"
#include "core/io/nastran/nastran_scan.h"

namespace mw::io::nastran {

// How the element id of a card is checked for duplicates: ids must be unique among
// elements, among masses and among rigid elements (three separate tables, as solvers keep).
enum class IdGroup : std::uint8_t { kElement, kMass, kRigid };

// Field layout of the shell cards (data field indices, -1 = the card has no such field).
struct ShellLayout {
  std::string_view name;
  ShellType type;
  int corners;
  int mid_first, mid_count;  // second-order mid-side grids
  int theta, zoffs, tflag, t_first;
};
// The layout of a shell card name (CQUAD4, CTRIA3, CQUADR, CTRIAR, CQUAD8, CTRIA6, CSHEAR), or
// nullptr.
const ShellLayout* shell_layout(std::string_view name);
// The card name the writer uses for a shell type (CQUAD4 ... CTRIA6).
std::string_view shell_card_name(ShellType type);

// Where the blocks put the deck's GRID and shell cards: rows in card order, each block from
// its first row on (ParsedBlock::node_first / shell_first), so blocks parsed in parallel
// write straight into the deck's arrays. Sized by count_mesh_cards.
// A corner label of 32 bits that is none (MeshRows::shell_nodes).
inline constexpr std::uint32_t kWideCorner = 0xFFFFFFFFu;

struct MeshRows {
  // GRID: coordinates in the grid's own CP system; cp == kNoLabel: blank (GRDSET default).
  Label* node_label = nullptr;
  double *node_x = nullptr, *node_y = nullptr, *node_z = nullptr;
  Label* node_cp = nullptr;
  CardRef* node_card = nullptr;
  // Shells: corner labels (a triangle repeats its third), PID, TFLAG == 1. The corners go
  // into the model's own node-index rows, as labels of 32 bits, and are turned into indices
  // there once the GRIDs are known (no 32-byte label row per shell): a shell with a corner
  // label of kWideCorner or more has kWideCorner in all four and its labels in its block's
  // wide_corners.
  Label* shell_label = nullptr;
  Label* shell_pid = nullptr;
  std::array<std::uint32_t, 4>* shell_nodes = nullptr;
  ShellType* shell_type = nullptr;
  std::uint8_t* shell_tflag = nullptr;
  CardRef* shell_card = nullptr;
};

struct ParsedBlock {
  // Rows of MeshRows this block starts at (set before parse_cards) and fills (counts).
  std::size_t node_first = 0, shell_first = 0;
  std::size_t nodes = 0, shells = 0;

  // Shells, rare fields: mid-side labels (0 = none), T1..T4 (NaN = blank), ZOFFS (NaN =
  // blank); empty unless any_mid, any_t, any_zoffs (then one row per shell of the block).
  std::vector<std::array<Label, 4>> shell_mid;
  // Shells whose corner labels do not fit MeshRows::shell_nodes: (row, labels), rows ascending.
  std::vector<std::pair<std::size_t, std::array<Label, 4>>> wide_corners;
  std::vector<std::array<double, 4>> shell_t;
  std::vector<double> shell_zoffs;
  bool any_t = false, any_zoffs = false, any_mid = false;

  // Other elements: card name, id group, node labels (CSR).
  std::vector<Label> other_label;
  std::vector<std::string_view> other_kind;  // points into a static table
  std::vector<IdGroup> other_group;
  std::vector<std::uint32_t> other_begin{0};
  std::vector<Label> other_nodes;
  std::vector<std::uint32_t> other_card;

  struct Property {
    Label pid = 0;
    Label mid = kNoLabel;
    double thickness = 0;
    std::uint32_t card = 0;
  };
  std::vector<Property> properties;  // PSHELL, PCOMP, PCOMPG, PSHEAR

  // MAT1 as written; NaN = blank or unreadable (a warning says which).
  struct Mat1 {
    Label mid = 0;
    double e = 0, g = 0, nu = 0, rho = 0;
  };
  std::vector<Mat1> materials;

  struct Coord {
    Label cid = 0, rid = 0;
    CoordinateSystem::Kind kind = CoordinateSystem::Kind::kRectangular;
    bool by_grids = false;  // CORD1x: origin, z point and x-z point are grids g[0..2]
    Vec3 a{}, b{}, c{};
    Label g[3] = {0, 0, 0};
    std::uint32_t card = 0;
  };
  std::vector<Coord> coords;

  std::vector<std::pair<Label, std::uint32_t>> grdset_cp;  // (CP or 0, card)

  std::optional<Error> error;  // the first hard error of the block, in card order
  std::uint32_t error_card = 0;
  Diagnostics warnings;
};

// Code of a card name the reader understands (GRID, shells, properties, coordinate systems,
// other elements), 0 for any other card; pass to scan_deck.
std::uint16_t card_code(std::string_view name);

// What a card code gives rows of MeshRows for: 1 = a GRID, 2 = a shell, 0 = neither.
int mesh_row_kind(std::uint16_t code);

// GRID and shell cards among cards[begin, end): the rows parse_cards writes for them.
void count_mesh_cards(std::span<const CardSpan> cards, std::size_t begin, std::size_t end, std::size_t& grids,
                      std::size_t& shells);

// Parses cards[begin, end) (their codes from card_code): GRID and shell cards into `rows` from
// out.node_first / out.shell_first on, the others into `out`. Stops at the block's first hard
// error (ParsedBlock::error). Single-line and plainly continued GRID and shell cards take a fast
// lexer (quick_lex); anything it does not take, or a card it finds wrong, goes through
// lex_card, which reports the error.
void parse_cards(const std::vector<SourceFile>& files, std::span<const CardSpan> cards, std::size_t begin,
                 std::size_t end, const MeshRows& rows, ParsedBlock& out);

// Test hook: false makes parse_cards lex every card with lex_card (the reference the fast
// path is compared with). Not thread-safe against a read in progress.
void set_quick_lex(bool enabled);

// An Error located at data field k of a lexed card (file, line, column, card name).
Error field_error(ErrorCode code, const LexedCard& card, const CardSpan& span, const std::string& file,
                  std::size_t k, std::string message);

}  // namespace mw::io::nastran
