// Shared pieces of the `meshwright` subcommands: exit codes, error printing, deck loading.
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/io/deck_io.h"
#include "core/model/units.h"
#include "core/quality/criteria.h"

namespace mw::cli {

// Exit status of every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitProblem = 1;   // the command ran and reports a problem (e.g. failed elements)
inline constexpr int kExitBadInput = 2;  // unreadable or invalid input, bad arguments

// Prints "file:line:col: error: message" to stderr.
void print_error(const Error& e);
// Prints every warning to stderr in file:line:col form.
void print_warnings(const Diagnostics& d);

// Options several subcommands share. One subcommand runs per process, so one set of values.
struct CommonOptions {
  bool in_place = false;  // --in-place: outputs may replace the files read
  bool force = false;     // --force: outputs may replace read-only files
  bool make_folders = false;  // --mkdir / -p: create a missing output folder
  io::InputLimits limits;  // --max-files, --max-input-gib
  double max_input_gib = 8.0;
};
CommonOptions& common_options();
// --max-files N and --max-input-gib G (the README's input limits) for a command that reads decks.
void add_input_options(CLI::App* app);
// --in-place and --force for a command that writes files.
void add_output_options(CLI::App* app);
// The policy every output of a command follows: no file of `decks_read` is replaced unless
// --in-place, no read-only file unless --force, only regular files (core/io/output_files.h).
io::WritePolicy output_policy(std::initializer_list<const io::Deck*> decks_read,
                              std::initializer_list<std::string> other_files_read = {});
// Exit 2 with a message when two outputs of one command name the same file (they are written
// one after the other, so the second would replace the first); empty paths are skipped.
bool distinct_outputs(std::initializer_list<std::pair<const char*, std::string>> outputs);
// Writes a report or any other single output file through that policy; prints the error and
// returns false on failure.
bool write_output(const std::filesystem::path& path, std::string_view text, const io::WritePolicy& policy);

// The format a deck output is written in: `named` (--to / --format) when given, else the
// output's extension, else `fallback`. An unknown name, a name the extension disagrees with
// (`out.k --to nastran`) or no way to tell is an error: printed, nullopt returned.
std::optional<io::DeckFormat> output_format(const std::string& output, const std::string& named,
                                            std::optional<io::DeckFormat> fallback, const char* option = "--to");

// Loads a deck for a subcommand, within the input limits: prints the error and returns
// nullopt on failure.
std::optional<io::Deck> load_deck(const std::filesystem::path& path, const std::string& format_name);
// The same deck opened as a document (core/edit/document.h), which every command reads its
// derived data from (topology, features, quality): the editor's path.
std::optional<edit::Document> open_document(const std::filesystem::path& path, const std::string& format_name,
                                            const edit::DocumentOptions& options = {});

// The criteria of --criteria FILE, else of --preset NAME (empty: "crash"), with --target-size
// applied when non-zero. Prints the error and returns nullopt on a bad file, an unknown preset
// or a size that is not positive.
std::optional<quality::Criteria> criteria_from_args(const std::string& preset, const std::string& criteria_file,
                                                    double target_size);

// --unit mm|cm|m|in|ft (the deck's length unit, overriding what the deck states or what is
// inferred), stored in `unit`.
void add_unit_option(CLI::App* app, std::string& unit);
// The deck's length unit for a command that judges lengths: --unit when given, else what the deck
// states, else inferred from its shell edges (core/model/units.h). Criteria from a preset
// (`from_preset`) without --target-size (`target_size_option` 0) have their mm lengths scaled to
// that unit; a criteria file and --target-size are taken as given, in the deck's unit.
DeckUnits apply_units(const Model& model, const std::string& unit_option, bool from_preset,
                      double target_size_option, quality::Criteria& criteria);
// "unit m (stated: /BEGIN, deck.rad:24), target size 0.005 m": what a summary prints (no target
// size when target_size <= 0).
std::string units_line(const DeckUnits& units, double target_size);
// {"length": "m", "source": "stated", "where": ..., "mm_per_unit": 1000, "target_size": 0.005}.
nlohmann::ordered_json units_json(const DeckUnits& units, double target_size);

// Each subcommand registers itself; `run` is set to the function main calls when it is chosen.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};
Command add_info_command(CLI::App& root);
Command add_convert_command(CLI::App& root);
Command add_generate_command(CLI::App& root);
Command add_check_command(CLI::App& root);
Command add_relax_command(CLI::App& root);
Command add_render_command(CLI::App& root);
Command add_edit_command(CLI::App& root);
Command add_penetration_command(CLI::App& root);

}  // namespace mw::cli
