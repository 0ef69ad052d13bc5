// `--json`, the same in every command: `--json` alone writes one JSON object to stdout (and
// nothing else goes to stdout: the text summary is left out, warnings stay on stderr);
// `--json=PATH` writes it to PATH through the command's output policy (atomic, never over an
// input). `-` is stdout, not a file named "-".
//
// An optional value cannot be parsed from `--json PATH` in general: in `check --json deck.k`
// the token after --json is the deck. So the space form takes the next token only when it
// is `-` or ends in `.json`; any other value needs the `=` form. main() rewrites argv by that
// rule before CLI11 sees it (normalize_json_arguments), so each command declares a plain
// one-value option.
#pragma once

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/io/output_files.h"

namespace mw::cli {

inline constexpr const char* kJsonStdout = "-";

// argv with every bare `--json` turned into `--json=-` unless the next token is `-` or names a
// .json file (case-insensitive); tokens after `--` are left alone.
std::vector<std::string> normalize_json_arguments(int argc, const char* const* argv);

// Registers `--json[=PATH]` on `app`, storing the target ("-" for stdout) in `target`.
CLI::Option* add_json_option(CLI::App* app, std::string& target, const std::string& what);

// Whether the JSON goes to stdout (then the text summary must not).
inline bool json_to_stdout(const std::string& target) { return target == kJsonStdout; }

// Writes `j` (one JSON object, newline-terminated) to stdout or to the file `target` under
// `policy`; prints the error and returns false when the file cannot be written.
bool emit_json(const std::string& target, const nlohmann::ordered_json& j, const io::WritePolicy& policy);
bool emit_json(const std::string& target, const nlohmann::json& j, const io::WritePolicy& policy);
// The same for JSON text already made (a newline is added when it lacks one).
bool emit_json_text(const std::string& target, std::string text, const io::WritePolicy& policy);

// Diagnostics as a JSON array of {severity, file, line, column, keyword, message}.
nlohmann::ordered_json diagnostics_json(const Diagnostics& d);

// Called first by a command with `--json`: when the JSON goes to stdout, std::cout from here on
// drops what is written to it (the text summary), so that stdout carries the one JSON object
// emit_json writes. Warnings and errors go to stderr as always.
void reserve_stdout_for_json(const std::string& json_target);

}  // namespace mw::cli
