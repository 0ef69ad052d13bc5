// Keyword-block scanning of LS-DYNA decks: finds every keyword line of a file with a cheap
// byte scan, classifies the keywords Meshwright reads, tracks the deck-wide field format
// (*KEYWORD LONG=/I10=, per-keyword '+', '-', '%') and descends into *INCLUDE files in
// reading order. The reader and the writer share it, so both see the same blocks with the
// same field formats. Internal to core/io/lsdyna.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/base/result.h"
#include "core/io/deck.h"
#include "core/io/lsdyna/lsdyna_cards.h"

namespace mw::io::lsdyna {

enum class BlockKind : std::uint8_t {
  kOther,              // not read: stays in the text untouched
  kKeyword,            // *KEYWORD
  kEnd,                // *END: the rest of its file is not read
  kInclude,            // *INCLUDE (followed)
  kIncludePath,        // *INCLUDE_PATH(_RELATIVE): extra folders for include names
  kParameter,          // *PARAMETER(_LOCAL/_GLOBAL/_NOECHO)
  kParameterExpression,
  kParameterDuplication,
  kNode,
  kElementShell,
  kElementOther,       // every other *ELEMENT_... family
  kPart,
  kSectionShell,
};

// One keyword block: the keyword line and the cards up to the next keyword line.
struct Block {
  std::uint32_t file = 0;
  std::uint64_t keyword = 0;  // offset of the '*'
  std::uint64_t body = 0;     // first byte after the keyword line
  std::uint64_t end = 0;      // first byte of the next keyword line, or the end of the text
  CardFormat format = CardFormat::kStandard;      // field format of this block's cards
  CardFormat deck_format = CardFormat::kStandard;  // the deck-wide format here (no suffix)
  BlockKind kind = BlockKind::kOther;
  std::string name;  // upper case, without '*' and format suffix: "ELEMENT_SHELL_THICKNESS"
};

// "*" + name, for messages.
inline std::string keyword_label(const Block& b) { return "*" + b.name; }

// What an include statement asks for, handed to the opener.
struct IncludeRequest {
  std::uint32_t parent = 0;         // file index of the including file
  std::string name;                 // file name as written (continuations joined)
  int line = 0;                     // 1-based line of the file name card
  std::uint64_t offset = 0;         // byte offset of that card
  std::span<const std::uint32_t> chain;  // files from the main file down to `parent`
  std::span<const std::filesystem::path> search_dirs;  // from *INCLUDE_PATH
};

// Returns the index of the include's SourceFile (which the opener may append to `files`),
// -1 to leave the include unopened, or an Error (missing file, cycle).
using IncludeOpener = std::function<Result<int>(const IncludeRequest&)>;

inline constexpr int kMaxIncludeDepth = 32;
inline constexpr std::size_t kMaxEmptyListed = 1000;

// What the scan saw besides the blocks it lists.
struct ScanSummary {
  bool main_end = false;                             // the main file has its *END
  CardFormat main_format = CardFormat::kStandard;    // deck-wide format at the main file's *END or end
  bool unread_includes = false;  // an *INCLUDE left unopened, or an include variant not followed
};

// Scans files[0] and, through `open`, every include in reading order. `files` may grow
// while scanning (the opener may append to it); blocks refer to files by index.
// Listed are *END and the blocks the reader parses (nodes, elements, parts, sections,
// parameters, *MAT_...) that hold at least one card (a line neither blank nor a comment),
// and the first kMaxEmptyListed empty *MAT_ blocks (the reader warns about them): unread
// keywords and empty blocks are left out, so memory does not grow with them.
// An *INCLUDE whose first card is blank is an error naming its line.
Result<std::vector<Block>> scan_deck(const std::vector<SourceFile>& files, const IncludeOpener& open,
                                     Diagnostics& warnings, ScanSummary* summary = nullptr);

// A problem at a place in one file: an error (code used) or a warning. Line numbers are
// worked out from the offset only when reported.
struct Issue {
  std::uint32_t file = 0;
  std::uint64_t offset = 0;  // byte offset of the card (line start)
  std::uint32_t column = 1;
  ErrorCode code = ErrorCode::kParse;
  std::string keyword;
  std::string message;
  std::vector<std::string> details;
};

// The *PARAMETER values of a deck (all blocks, *PARAMETER_DUPLICATION honoured), so fields
// anywhere may refer to them. Character parameters and expressions are kept by name only.
void collect_parameters(const std::vector<SourceFile>& files, const std::vector<Block>& blocks, Parameters& params,
                        std::vector<Issue>& warnings);

// The file names of an *INCLUDE block with the offset of each name's first card: names
// longer than a card continue on the next card after a trailing " +".
struct IncludeName {
  std::string name;
  std::uint64_t offset = 0;
};
std::vector<IncludeName> include_names(std::string_view text, const Block& block);

// True when `name` (upper case) is `base` or `base` followed by "_" options.
bool keyword_is(std::string_view name, std::string_view base);

}  // namespace mw::io::lsdyna
