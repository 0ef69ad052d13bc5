// The block structure of an OpenRadioss starter deck across its include files, found by one
// sequential pass over the lines (internal to core/io/radioss). The reader uses it to parse
// blocks in parallel; the writer uses it to find which block a card belongs to.
//
// "#include" is a textual inclusion: the block in force continues into the included file and,
// after it, back in the including file. "#enddata" ends an include file. "/END" ends the main
// file; in an include it ends that file only (dummy and sub-model includes carry their own
// /BEGIN ... /END pair, which must not end the including deck).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/base/result.h"
#include "core/io/deck.h"
#include "core/io/radioss/radioss_cards.h"

namespace mw::io::radioss {

enum class BlockKind : std::uint8_t {
  kOther,    // kept verbatim, not read
  kBegin,    // /BEGIN: run name, version, unit systems
  kEnd,      // /END
  kNode,     // /NODE[/unit_ID]
  kShell,    // /SHELL/part_ID[/unit_ID]
  kSh3n,     // /SH3N/part_ID[/unit_ID]
  kElement,  // other element families (see ElementFamily)
  kRigid,    // /RBODY, /RBE2, /RBE3
  kPart,     // /PART/part_ID[/unit_ID]
  kProp,     // /PROP/type/prop_ID[/unit_ID]
  kUnit,     // /UNIT/unit_ID
  kMaterial,  // /MAT/law/mat_ID[/unit_ID]; id kNoLabel when mat_ID is not a positive integer
  kNodeGroup,  // /GRNOD/type/grnod_ID (the node sets of rigid bodies); family: kGroupNode, ...
};

// /GRNOD types the reader resolves (Block::family of a kNodeGroup); -1 for any other type.
inline constexpr std::int16_t kGroupNode = 0;   // /GRNOD/NODE: node ids
inline constexpr std::int16_t kGroupPart = 1;   // /GRNOD/PART: the nodes of these parts
inline constexpr std::int16_t kGroupGrnod = 2;  // /GRNOD/GRNOD: the union of these groups

struct Block {
  BlockKind kind = BlockKind::kOther;
  std::uint32_t file = 0;
  std::uint64_t header = 0;         // offset of the keyword line in its file
  std::uint32_t first_segment = 0;  // data segments of the block, contiguous in Layout::segments
  std::uint32_t segment_count = 0;
  Label id = kNoLabel;          // part_ID of element blocks; id of PART, PROP, UNIT, RBODY ...
  Label unit = kNoLabel;        // optional unit_ID of the keyword
  std::int16_t family = -1;     // element or rigid family index
  bool shell_property = false;  // a /PROP type with Thick on its third card
  std::int16_t material_law = -1;  // /MAT: index into the reader's law table, -1 = not known
};

// Data lines of one block inside one file: bytes [begin, end), comments included.
struct Segment {
  std::uint32_t block = 0;
  std::uint32_t file = 0;
  std::uint64_t begin = 0;
  std::uint64_t end = 0;
};

struct Layout {
  std::vector<Block> blocks;           // every block of the deck in reading order
  std::vector<Segment> segments;       // data segments of the blocks Meshwright reads, in order
  std::uint64_t main_end = kNoOffset;  // offset of the main file's /END line
};

// Called for each "#include" line: returns the index in `files` of the file to scan in its
// place, or -1 to skip it. May append to `files` (the reader opens the file there).
using IncludeHandler =
    std::function<Result<int>(std::uint32_t parent, std::string_view name, int line, int column)>;

// Scans files[0] and, through `on_include`, its includes. Errors name the file, line and
// column of a keyword that cannot be read (a /SHELL without part id, a non-numeric id).
Status scan_layout(const std::vector<SourceFile>& files, const IncludeHandler& on_include, Layout& out);

// The keyword line of a block as written (trailing blanks removed), for messages; a line
// longer than 80 characters or with control or non-ASCII bytes is quoted by quote_excerpt.
std::string block_keyword(const std::vector<SourceFile>& files, const Block& b);
// The same for a keyword line's text.
std::string keyword_text(std::string_view line);

// Walks the data lines of one block in order across its segments, skipping comments and
// keeping blank lines (a blank card reads as all defaults).
class CardCursor {
 public:
  CardCursor(const std::vector<SourceFile>& files, const Layout& layout, const Block& block);
  // Next data line; false at the end of the block.
  bool next(std::uint32_t& file, Line& line);

 private:
  const std::vector<SourceFile>& files_;
  const Layout& layout_;
  std::uint32_t seg_, seg_end_;
  std::uint64_t pos_ = 0;
  bool started_ = false;
};

// Local unit systems (/UNIT) relative to the input units of /BEGIN, for lengths only: node
// coordinates and thicknesses given in a block with a unit_ID are scaled to the deck's input
// length unit, and scaled back when written.
struct LengthUnits {
  double input_metres = 1.0;                           // one input length unit in metres
  std::vector<std::pair<Label, double>> local_metres;  // unit_ID -> one local length unit in metres

  // Factor from a block's unit to the input unit; 1 for no unit. `known` is false when the
  // unit id is not defined or its length is not understood (the factor is then 1).
  double factor(Label unit, bool& known) const;
};

// Reads /BEGIN and /UNIT blocks. Unknown unit codes add a warning to `warnings` when given.
LengthUnits read_length_units(const std::vector<SourceFile>& files, const Layout& layout,
                              Diagnostics* warnings);

// One length unit in metres for a /BEGIN or /UNIT field: a real factor or a code such as
// "mm", "m", "in"; false when not understood.
bool length_unit_metres(std::string_view field, double& metres);

// Segment indices per file, in offset order (for find_segment).
std::vector<std::vector<std::uint32_t>> index_segments_by_file(const Layout& layout, std::size_t file_count);
// Index of the segment holding byte `offset` of `file`, or -1.
int find_segment(const Layout& layout, const std::vector<std::vector<std::uint32_t>>& by_file,
                 std::uint32_t file, std::uint64_t offset);

// "file:line" of an offset, for messages that name a second place.
std::string place(const std::vector<SourceFile>& files, std::uint32_t file, std::uint64_t offset);
// An Error at a byte offset of a file (line and column computed from the text).
Error error_at(ErrorCode code, const std::vector<SourceFile>& files, std::uint32_t file, std::uint64_t offset,
               std::string keyword, std::string message);

}  // namespace mw::io::radioss
