// State shared by the LS-DYNA reader's block parsers while one deck is read: the deck being
// filled, parameters, labels awaiting resolution, and problems found (with byte offsets;
// line numbers are worked out once at the end). Internal to core/io/lsdyna.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/io/deck_io.h"
#include "core/io/lsdyna/lsdyna_cards.h"
#include "core/io/lsdyna/lsdyna_parallel.h"
#include "core/io/lsdyna/lsdyna_scan.h"
#include "core/model/labels.h"

namespace mw::io::lsdyna {

// A *PART definition with where its id card is.
struct PartDef {
  Part part;
  std::uint32_t file = 0;
  std::uint64_t offset = 0;
  std::string keyword;
};

// A *SECTION_SHELL with its thickness T1 (NaN when unknown).
struct SectionDef {
  Label secid = 0;
  double t1 = 0;
  std::uint32_t file = 0;
  std::uint64_t offset = 0;
};

// At most this many warnings are kept per block; the rest are counted in one note.
inline constexpr std::size_t kMaxWarningsPerBlock = 20;
// At most this many per deck: a deck of a million small blocks, each warned about, must not
// grow memory with every block. The rest are counted in one note at the end.
inline constexpr std::size_t kMaxWarnings = 1000;

struct ReadContext {
  explicit ReadContext(Deck& d) : deck(d) {}

  Deck& deck;
  bool parallel = true;
  Parameters params;
  std::vector<Issue> warnings;
  std::size_t warnings_left_out = 0;  // past kMaxWarnings
  // Adds a warning unless kMaxWarnings are kept already.
  void warn(Issue&& is) {
    if (warnings.size() < kMaxWarnings)
      warnings.push_back(std::move(is));
    else
      ++warnings_left_out;
  }
  // A *SECTION_SHELL block was read only in part (unknown layout, bad card): parts may name
  // sections that were not collected.
  bool sections_partial = false;

  // Every *NODE block is read before any other block (read_source), so shell cards resolve
  // their node labels through this map as they are parsed: no label copy of the
  // connectivity is kept (on a 1e6-shell deck that was 32 MB to fill and read again).
  LabelMap node_map;
  // Shells naming nodes that no *NODE defines: the first (lowest index) with its labels,
  // and how many; finish() reports them, after the duplicate checks.
  struct MissingNodes {
    std::size_t shell = SIZE_MAX;
    std::array<Label, 4> labels{};
    std::size_t count = 0;
  };
  MissingNodes missing_nodes;
  // Resolves one shell's node labels into `out`; false when one is not defined.
  bool resolve_nodes(const std::array<Label, 4>& labels, std::array<std::uint32_t, 4>& out) const {
    bool ok = true;
    for (std::size_t k = 0; k < 4; ++k) {
      out[k] = node_map.find(labels[k]);
      ok = ok && out[k] != kNoIndex;
    }
    return ok;
  }
  void note_missing(std::size_t shell, const std::array<Label, 4>& labels, std::size_t count) {
    if (count == 0) return;
    if (shell < missing_nodes.shell) {
      missing_nodes.shell = shell;
      missing_nodes.labels = labels;
    }
    missing_nodes.count += count;
  }

  // Per file: the ranges the block parsers hashed while the bytes were in cache (mapped
  // files only); seal() hashes the rest.
  std::vector<std::vector<HashedRange>> hashed;
  bool hashes(std::uint32_t file) const { return file < hashed.size() && deck.source.files[file].mapping; }

  // Shells, in card order; part and mid-side node labels until finish() resolves them.
  std::vector<Label> shell_pid;
  std::vector<std::array<Label, 4>> shell_mid;  // empty until some shell has mid-side nodes
  std::vector<PartDef> parts;
  std::vector<std::string> parts_keyword;  // finish(): the keyword of each part, by index
  std::vector<SectionDef> sections;

  // Other elements: part labels, node labels in CSR (others.node_begin), card places.
  std::vector<Label> other_pid;
  std::vector<Label> other_node_labels;
  std::vector<CardRef> other_cards;
  std::vector<std::string> unread_keywords;  // *ELEMENT_/ *PART_ variants warned about once

  std::string_view text(std::uint32_t file) const { return deck.source.files[file].view(); }
  // Builds an Error for an issue, with the line number.
  Error error(const Issue& issue) const;
  // Adds the warnings of one block, keeping at most kMaxWarningsPerBlock.
  void add_warnings(std::vector<Issue>&& block_warnings);
  // Warns once per keyword name that a block is not read.
  void warn_unread(const Block& b, const std::string& why);
};

// An issue at field k of a card (`line_offset` = the card's first byte): the column is the
// field's first column, or where it would start on a card that ends before it.
// `integer`: the field must hold an integer (for the message).
Issue field_issue(const Block& b, std::uint64_t line_offset, const CardFields& f, CardLayout layout, int k,
                  FieldStatus st, bool integer);

// Block parsers. Each returns an Error for a hard problem and leaves warnings in ctx.
Status read_node_block(ReadContext& ctx, const Block& b);
Status read_shell_block(ReadContext& ctx, const Block& b);
Status read_other_element_block(ReadContext& ctx, const Block& b);
Status read_part_block(ReadContext& ctx, const Block& b);
Status read_section_block(ReadContext& ctx, const Block& b);
// *MAT_... blocks (lsdyna_read_materials.cpp): names starting "MAT_" (upper case, no '*').
bool is_material_keyword(std::string_view name);
Status read_material_block(ReadContext& ctx, const Block& b);


}  // namespace mw::io::lsdyna
