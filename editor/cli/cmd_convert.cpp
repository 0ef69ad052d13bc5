// `meshwright convert IN OUT`: the same format is a lossless copy (byte-identical when
// nothing was edited, include files written beside OUT); another format is an export of the
// model (nodes, shells, parts, thickness), reporting what the target does not receive.
#include <iostream>

#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"
#include "editor/cli/cli_json.h"

namespace mw::cli {

namespace {

struct ConvertArgs {
  std::string input, output, from, to, json;
  bool strict = false;
};

int run_convert(const ConvertArgs& a) {
  reserve_stdout_for_json(a.json);
  // The output's extension decides the format; --to must agree with it. Said before the load.
  const std::optional<io::DeckFormat> target = output_format(a.output, a.to, std::nullopt);
  if (!target) return kExitBadInput;
  if (!distinct_outputs({{"OUT", a.output}, {"--json", json_to_stdout(a.json) ? std::string() : a.json}}))
    return kExitBadInput;
  std::optional<io::Deck> deck = load_deck(a.input, a.from);
  if (!deck) return kExitBadInput;
  print_warnings(deck->warnings);

  const bool same = *target == deck->source.format;
  const io::WritePolicy policy = output_policy({&*deck});
  Result<io::WriteReport> written = same ? io::write_deck(*deck, a.output, policy)
                                         : io::export_deck(deck->model, *target, a.output, {}, policy);
  if (!written) {
    print_error(written.error());
    return kExitBadInput;
  }
  print_warnings(written->warnings);
  const bool strict_failed = a.strict && !written->warnings.empty();
  if (!a.json.empty()) {
    nlohmann::ordered_json j;
    j["command"] = "convert";
    j["input"] = a.input;
    j["output"] = a.output;
    j["from"] = io::format_name(deck->source.format);
    j["to"] = io::format_name(*target);
    j["mode"] = same ? "lossless copy" : "export";
    j["nodes"] = deck->model.nodes.size();
    j["quads"] = deck->model.quad_count();
    j["triangles"] = deck->model.triangle_count();
    j["parts"] = deck->model.parts.size();
    nlohmann::ordered_json files = nlohmann::ordered_json::array();
    for (const auto& f : written->files_written) files.push_back(f.string());
    j["files_written"] = std::move(files);
    j["read_warnings"] = diagnostics_json(deck->warnings);
    j["write_warnings"] = diagnostics_json(written->warnings);  // what the target did not receive
    j["strict_failed"] = strict_failed;
    io::WritePolicy json_policy = policy;  // nor over a file just written
    for (const auto& f : written->files_written)
      if (std::optional<io::FileId> id = io::file_id(f)) json_policy.inputs.push_back(*id);
    if (!emit_json(a.json, j, json_policy)) return kExitBadInput;
  }
  std::cout << (same ? "copied " : "exported ") << io::format_name(deck->source.format) << " -> "
            << io::format_name(*target) << ": " << deck->model.nodes.size() << " nodes, "
            << deck->model.quad_count() << " quads, " << deck->model.triangle_count() << " triangles\n";
  for (const auto& f : written->files_written) std::cout << "  wrote " << f.string() << "\n";
  if (strict_failed) {
    // Every loss is one of the warnings above: parts or elements dropped, materials not
    // carried or only their elastic part, anything else the target cannot hold.
    std::cerr << "meshwright: error: --strict: the " << (same ? "copy" : "export") << " lost or approximated what the "
              << written->warnings.size() << " warning(s) above name\n";
    return kExitProblem;
  }
  return kExitOk;
}

}  // namespace

Command add_convert_command(CLI::App& root) {
  auto args = std::make_shared<ConvertArgs>();
  Command c;
  c.app = root.add_subcommand("convert", "Copy a deck losslessly or convert it to another format");
  c.app->add_option("input", args->input, "Input deck")->required()->check(CLI::ExistingFile);
  c.app->add_option("output", args->output, "Output deck (format from the extension unless --to)")
      ->required()
      ->check(non_empty());
  c.app->add_option("--format", args->from, "Input format (default: from extension or content)")->check(non_empty());
  c.app->add_option("--to", args->to, "Target format: lsdyna, radioss, nastran, abaqus")->check(non_empty());
  c.app->add_flag("--strict", args->strict, "Exit 1 on any loss (each is a warning): parts or elements dropped, materials not carried or only in part");
  add_json_option(c.app, args->json, "what was written and what the target did not receive");
  add_input_options(c.app);
  add_output_options(c.app);
  c.run = [args] { return run_convert(*args); };
  return c;
}

}  // namespace mw::cli
