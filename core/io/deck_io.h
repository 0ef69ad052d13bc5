// Reading and writing decks of every supported format: the one entry point the command
// line, the editor and the tests use. Format-specific code lives in core/io/<format>/.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/io/deck.h"
#include "core/io/input_files.h"
#include "core/io/output_files.h"

namespace mw::io {

struct ReadOptions {
  bool follow_includes = true;  // false: include statements are kept but not opened (fuzzing)
  bool parallel = true;         // TBB-parallel parsing of large blocks
  // LS-DYNA files at least this large are read through a file mapping instead of into
  // memory (see SourceFile in deck.h); 0 maps every file, SIZE_MAX none.
  std::size_t map_min_bytes = std::size_t{1} << 20;
  // The same for Nastran main files (includes are always read into memory): below 16 MiB the
  // copy costs little and owned text is simpler. 0 maps every main file, SIZE_MAX none.
  std::size_t nastran_map_min_bytes = std::size_t{16} << 20;
  // Bounds on the files and bytes one deck may read (input_files.h; the README's limits).
  InputLimits limits{};
  // The running count of this deck's files and bytes against `limits`; read_deck and
  // read_deck_text set it, so the main file and every include draw on one budget.
  std::shared_ptr<InputBudget> budget{};
};

// Reads an include (or the main file) of a deck: a regular file, counted against the deck's
// budget (options.budget, or a budget of its own when none is set), line ends checked.
Result<std::string> read_deck_file(const ReadOptions& options, const std::filesystem::path& path);
// The same, left in a file mapping (`mapped` set, the text empty) when the file has at least
// options.map_min_bytes.
Result<std::string> read_or_map_deck_file(const ReadOptions& options, const std::filesystem::path& path,
                                          std::shared_ptr<MappedText>& mapped);

// Format from the file extension (.k .key .dyn -> LS-DYNA; .rad -> Radioss; .bdf .dat .nas
// .blk .fem .bulk -> Nastran; .inp -> Abaqus); nullopt when the extension says nothing.
std::optional<DeckFormat> format_from_extension(const std::filesystem::path& path);
// Format from the extension, else from the first keywords of the text.
std::optional<DeckFormat> detect_format(const std::filesystem::path& path, std::string_view text);
std::optional<DeckFormat> parse_format_name(std::string_view name);  // "lsdyna", "dyna", "radioss", ...

// Reads a deck and its include files. Hard errors (missing file, bad card, shell naming a
// missing node, duplicate labels) return an Error naming file, line, column and keyword;
// recoverable oddities land in Deck::warnings.
Result<Deck> read_deck(const std::filesystem::path& path, std::optional<DeckFormat> format = {},
                       const ReadOptions& options = {});
// Same, from text already in memory; includes are resolved relative to `path`.
Result<Deck> read_deck_text(const std::filesystem::path& path, std::string text, DeckFormat format,
                            const ReadOptions& options = {});

struct WriteReport {
  std::vector<std::filesystem::path> files_written;
  std::size_t nodes_rewritten = 0;
  std::size_t shells_rewritten = 0;
  std::size_t shells_deleted = 0;
  std::size_t nodes_added = 0;
  std::size_t shells_added = 0;
  Diagnostics warnings;
};

// Lossless write in the deck's own format. With no edits every file is byte-identical to the
// one read. Include files are written beside `main_path` at their place relative to the main
// file (paths normalised); an include outside the main file's folder tree is never written
// beside OUT: unchanged it is left where it is, with edits the write is refused. No file the
// deck was read from is replaced unless policy.in_place (the deck's files are added to
// policy.inputs here). All files are written together through an OutputBatch: all or none.
Result<WriteReport> write_deck(const Deck& deck, const std::filesystem::path& main_path,
                               const WritePolicy& policy = {});
// `policy` with the identities of every file of `src` added to its inputs.
WritePolicy with_deck_inputs(const DeckSource& src, WritePolicy policy);
// Where write_deck(deck, main_path) puts each file of `src`, parallel to src.files: the main
// file at main_path, includes at their place relative to it; empty for an include that lies
// outside the main file's folder tree and stays where it is (the edit journal fingerprints the
// saved deck from these).
std::vector<std::filesystem::path> deck_output_paths(const DeckSource& src, const std::filesystem::path& main_path);

// Seconds from export_deck's start: text handed to the staged file first and last, the sync,
// the rename; the time spent handing text on (the serial write), and the longest pause between
// two pieces (serial work between the pipelines, or a stall).
struct ExportTimings {
  double first_text = 0, last_text = 0, synced = 0, committed = 0;
  double in_write = 0, longest_gap = 0;
  std::size_t pieces = 0;
};

struct ExportOptions {
  std::string title = "Meshwright export";
  // Text appended to the exported deck before its end (e.g. an analysis step for tests).
  std::string trailer;
  // true: nodes and shells through the plain one-card-at-a-time formatter on this thread, the
  // reference the block-parallel fast path must match byte for byte (tests, bench_io).
  bool reference_formatting = false;
  // When set, export_deck records where its wall time went (bench_export prints it).
  ExportTimings* timings = nullptr;
};

// Writes `model` as a fresh deck of another format (conversion). Only what the model holds is
// written: nodes, shells, parts with thickness, and the parts' materials where the target has
// the same model (core/io/export_materials.h). Every loss is a warning in the report, the same
// in every format: parts without shells, other elements, materials not carried or only in part,
// mid-side nodes, offsets or corner thicknesses the target cannot hold. `convert --strict`
// fails on any.
Result<WriteReport> export_deck(const Model& model, DeckFormat format, const std::filesystem::path& path,
                                const ExportOptions& options = {}, const WritePolicy& policy = {});

}  // namespace mw::io
