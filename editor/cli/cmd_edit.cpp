// `meshwright edit DECK --script OPS.json -o OUT [--report FILE | --json[=FILE]] [--recover]`:
// runs an edit script (docs/edit-scripts.md, core/edit/script.h) on the deck through the
// document, as the editor would, and saves the deck losslessly. The script is checked in full
// before the deck is touched; any error, in the script or while it runs, writes nothing (exit 2).
// Exit 1 when the written deck has more failed shells than the input, or shells fail that
// passed before (unless a relax step allowed new failures).
#include <iostream>
#include <sstream>

#include "core/base/json_text.h"
#include "core/edit/document.h"
#include "core/edit/journal.h"
#include "core/edit/script.h"
#include "core/io/text_fields.h"
#include "core/quality/evaluator.h"
#include "core/relax/report.h"
#include "editor/cli/written_guard.h"
#include "core/topology/topology.h"
#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"
#include "editor/cli/cli_json.h"

namespace mw::cli {

namespace {

struct EditArgs {
  std::string deck, format, script, output, report;
  bool recover = false;
};

int fail(const Error& e) {
  print_error(e);
  return kExitBadInput;
}

nlohmann::ordered_json counts_json(const edit::QualityCounts& c) {
  return nlohmann::ordered_json{{"failed", c.failed}, {"warned", c.warned}};
}

nlohmann::ordered_json step_json(const edit::StepReport& r) {
  nlohmann::ordered_json j;
  j["index"] = r.index;
  j["op"] = r.op;
  j["line"] = r.line;
  j["changed"] = r.changed;
  if (r.op == "select" || r.op == "lock" || r.op == "unlock") j["source_count"] = r.source_nodes;
  j["selected_nodes"] = r.selected_nodes;
  j["selected_shells"] = r.selected_shells;
  j["locked_nodes"] = r.locked_nodes;
  j["named_sets"] = r.named_sets;
  j["nodes_moved"] = r.nodes_moved;
  j["max_displacement"] = r.max_displacement;
  if (r.moved)
    j["quality"] = {{"failed_before", r.quality_before.failed},
                    {"failed_after", r.quality_after.failed},
                    {"warned_before", r.quality_before.warned},
                    {"warned_after", r.quality_after.warned}};
  if (r.relax) {
    const relax::RelaxStats& s = *r.relax;
    j["relax"] = {{"iterations", s.iterations},
                  {"converged", s.converged},
                  {"movable_nodes", s.movable_nodes},
                  {"surface_nodes", s.surface_nodes},
                  {"line_nodes", s.line_nodes},
                  {"corner_nodes", s.corner_nodes},
                  {"polished_nodes", s.polished_nodes},
                  {"guard_pulled_back", s.guard_pulled_back},
                  {"max_move_ratio", s.max_move_ratio},
                  {"max_feature_drift", s.max_feature_drift},
                  {"seconds", s.seconds}};
    if (r.op == "relax-local") {
      j["relax"]["region_nodes"] = r.region_nodes;
      j["relax"]["region_and_margin_nodes"] = r.margin_nodes;
      j["relax"]["merged"] = r.merged;
    }
  }
  if (r.deform) {
    const edit::DeformReport& d = *r.deform;
    nlohmann::ordered_json worst = nlohmann::ordered_json::object();
    for (int c = 0; c < quality::kCriterionCount; ++c) {
      const edit::CriterionWorst& w = d.worst[c];
      if (!w.applies) continue;
      worst[quality::criterion_info(quality::Criterion(c)).key] = {{"before", w.before}, {"after", w.after}};
    }
    j["deform"] = {{"region_nodes", d.region_nodes},     {"held_nodes", d.held_nodes},
                   {"nodes_moved", d.nodes_moved},       {"max_displacement", d.max_displacement},
                   {"affected_shells", d.affected_shells}, {"newly_failing", d.newly_failing},
                   {"newly_passing", d.newly_passing},   {"failing_after", d.failing_after},
                   {"free_end", d.free_end},             {"worst", worst}};
  }
  if (r.penetration) {
    const edit::PenetrationFixSummary& p = *r.penetration;
    j["penetration"] = {{"before", {{"penetrating_nodes", p.nodes_before}, {"edge_contacts", p.edges_before},
                                    {"perforations", p.perforations_before}, {"max_depth", p.max_depth_before}}},
                        {"after", {{"penetrating_nodes", p.nodes_after}, {"edge_contacts", p.edges_after},
                                   {"perforations", p.perforations_after}, {"max_depth", p.max_depth_after}}},
                        {"iterations", p.iterations},
                        {"stop", p.stop},
                        {"remaining", {{"locked_both_sides", p.locked_both_sides}, {"would_fail", p.would_fail},
                                       {"iteration_limit", p.iteration_limit}}},
                        {"guard_pulled_back", p.guard_pulled_back},
                        {"newly_failing", p.newly_failing}};
  }
  if (!r.notes.empty()) j["notes"] = r.notes;
  return j;
}

// One line of the text summary per step.
std::string step_line(const edit::StepReport& r, const char* unit) {
  std::ostringstream s;
  s << "  " << r.index << " " << r.op << ":";
  if (r.op == "select" || r.op == "lock" || r.op == "unlock") s << " " << r.source_nodes << " from the source;";
  s << " " << r.selected_nodes << " nodes and " << r.selected_shells << " shells selected, " << r.locked_nodes
    << " locked";
  if (r.moved)
    s << "; moved " << r.nodes_moved << " nodes (max " << r.max_displacement << " " << unit << "), failed shells "
      << r.quality_before.failed << " -> " << r.quality_after.failed << ", warned " << r.quality_before.warned << " -> "
      << r.quality_after.warned;
  if (r.deform)
    s << "; of its " << r.deform->affected_shells << " shells " << r.deform->newly_failing << " newly failing, "
      << r.deform->newly_passing << " newly passing";
  if (r.penetration)
    s << "; penetrating nodes " << r.penetration->nodes_before << " -> " << r.penetration->nodes_after << ", perforations "
      << r.penetration->perforations_before << " -> " << r.penetration->perforations_after << ", max depth "
      << r.penetration->max_depth_before << " -> " << r.penetration->max_depth_after << " " << unit << " ("
      << r.penetration->iterations << " iterations, " << r.penetration->stop << ")";
  if (r.relax)
    s << "; " << r.relax->iterations << (r.relax->converged ? " iterations, converged" : " iterations, NOT converged");
  if (r.op == "relax-local")
    s << " (region " << r.region_nodes << " nodes, with the margin " << r.margin_nodes << (r.merged ? "; merged into the step before)" : ")");
  if (!r.changed) s << " (no change)";
  for (const std::string& n : r.notes) s << "; " << n;
  return s.str();
}

int run_edit(const EditArgs& a) {
  reserve_stdout_for_json(a.report);
  if (!distinct_outputs({{"-o", a.output}, {"--report", json_to_stdout(a.report) ? std::string() : a.report}}))
    return kExitBadInput;
  // The script first: a malformed one is reported before a long deck load, and nothing runs.
  Result<edit::Script> script = edit::load_script(a.script);
  if (!script) return fail(script.error());

  std::optional<io::Deck> deck = load_deck(a.deck, a.format);
  if (!deck) return kExitBadInput;
  print_warnings(deck->warnings);
  // The document saves losslessly in the deck's own format; another extension is refused here
  // rather than found after the work (convert the result afterwards).
  if (const std::optional<io::DeckFormat> f = io::format_from_extension(a.output); f && *f != deck->source.format)
    return fail(make_error(ErrorCode::kInvalidArgument,
                           "-o names a " + std::string(io::format_name(*f)) + " deck, the input is " +
                               io::format_name(deck->source.format) +
                               ": edit writes the deck's own format losslessly (convert the result afterwards)",
                           a.output));
  if (Status v = edit::validate_script(*script, deck->model); !v) return fail(v.error());
  // Outputs that may not be written are said before anything runs.
  const io::WritePolicy policy = output_policy({&*deck}, {a.script});
  for (const std::string& target : {a.output, json_to_stdout(a.report) ? std::string() : a.report})
    if (!target.empty())
      if (Result<std::filesystem::path> t = io::OutputBatch(policy).check_target(target); !t) return fail(t.error());

  const DeckUnits units = resolve_length_unit(deck->model, script->unit);
  std::optional<quality::Criteria> criteria = edit::script_criteria(script->preset, script->target_size, units);
  if (!criteria) return fail(make_error(ErrorCode::kInvalidArgument, "unknown preset " + script->preset, a.script));
  const char* unit = unit_name(units.length);
  std::cout << a.deck << "\n" << units_line(units, criteria->defaults.target_size) << "\n";

  edit::Document doc(std::move(*deck));
  // The input as read: what the output is compared with.
  std::vector<quality::ElementStatus> status_before;
  edit::QualityCounts input_counts;
  {
    const quality::QualityEvaluator& q = doc.quality(*criteria);
    status_before.assign(q.status().begin(), q.status().end());
    input_counts = {q.total().failed, q.total().warned};
  }
  const std::uint64_t input_state = doc.history().current_state();
  const Model input_model = doc.model();  // what the written deck is judged against (and put back to)

  // --recover: the committed steps of an earlier session's journal come first.
  std::optional<std::uint64_t> recovered;
  if (a.recover) {
    const edit::RecoveryProbe probe = edit::probe_recovery(doc.deck());
    switch (probe.state) {
      case edit::RecoveryProbe::State::kNone:
      case edit::RecoveryProbe::State::kEmpty:
        std::cout << "recover: " << (probe.message.empty() ? "no journal steps to recover" : probe.message) << "\n";
        recovered = 0;
        break;
      case edit::RecoveryProbe::State::kRecoverable: {
        Result<edit::JournalSummary> r = edit::replay(doc, probe.journal, edit::fingerprint(doc.deck().source));
        if (!r) return fail(r.error());
        recovered = r->steps();
        std::cout << "recover: replayed " << r->steps() << " committed steps of " << probe.journal.string()
                  << (r->torn_tail_dropped ? " (a torn last record was dropped)" : "") << "\n";
        break;
      }
      case edit::RecoveryProbe::State::kMismatch:
      case edit::RecoveryProbe::State::kUnreadable:
        return fail(make_error(ErrorCode::kInvalidArgument, "--recover: " + probe.message, probe.journal.string()));
    }
  }

  std::cout << "script " << a.script << ": " << script->steps.size() << " operations\n";
  Result<edit::ScriptRun> run = edit::run_script(
      doc, *script, *criteria, [&](const edit::StepReport& r) { std::cout << step_line(r, unit) << "\n"; });
  if (!run) {
    print_error(run.error());
    std::cerr << "nothing written\n";
    return kExitBadInput;
  }
  // Displacement of the output against the input, over every step (undo included).
  std::size_t total_moved = 0;
  double total_max = 0.0;
  if (Result<std::vector<double>> d = doc.displacement(input_state, doc.history().current_state()); d)
    for (double v : *d)
      if (v > 0) ++total_moved, total_max = std::max(total_max, v);

  Result<io::WriteReport> written = doc.save(a.output, policy);
  if (!written) return fail(written.error());
  print_warnings(written->warnings);
  // The relax command's guard on the written deck (written_guard.h): when a relax step ran with
  // its guard and nothing allowed new failures, nodes of shells that rounding to the cards'
  // field widths made fail go back to their input positions and the deck is written again.
  // Shells failing already in memory (a deformation's) are not the rounding's: left as they are.
  std::size_t restored_after_rounding = 0;
  const bool guarded = std::any_of(script->steps.begin(), script->steps.end(), [](const edit::ScriptStep& st) {
    if (const auto* r = std::get_if<edit::RelaxOp>(&st.op)) return !r->no_guard;
    if (const auto* r = std::get_if<edit::RelaxLocalOp>(&st.op)) return !r->relax.no_guard;
    if (const auto* r = std::get_if<edit::FixPenetrationsOp>(&st.op)) return !r->allow_worse;
    return false;
  });
  if (guarded && !run->new_failures_allowed && input_model.nodes.size() == doc.model().nodes.size()) {
    relax::RelaxResult moved;  // the script's net moves against the input
    const Model& m = doc.model();
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      if (m.nodes.x[i] != input_model.nodes.x[i] || m.nodes.y[i] != input_model.nodes.y[i] || m.nodes.z[i] != input_model.nodes.z[i]) {
        moved.nodes.push_back(static_cast<std::uint32_t>(i));
        moved.x.push_back(m.nodes.x[i]), moved.y.push_back(m.nodes.y[i]), moved.z.push_back(m.nodes.z[i]);
      }
    std::vector<std::uint8_t> fails_in_memory;
    for (quality::ElementStatus st : doc.quality(*criteria).status())
      fails_in_memory.push_back(st == quality::ElementStatus::kFailure ? 1 : 0);
    const Topology& topo = doc.topology();
    Result<WrittenJudgement> judged = judge_written(doc, input_model, topo, moved, relax::RelaxParams{}, *criteria, a.output,
                                                    policy, true, *written, fails_in_memory);
    if (!judged) return fail(judged.error());
    restored_after_rounding = judged->restored;
  }

  // Judge what was written (coordinates rounded to the cards' field widths), as relax does:
  // `check` on the output must agree with this summary.
  edit::QualityCounts output_counts = run->quality_after;
  std::optional<std::size_t> newly;
  if (Result<io::Deck> back = io::read_deck(a.output); back) {
    const Topology topo = build_topology(back->model);
    quality::QualityEvaluator q;
    q.evaluate(back->model, topo, *criteria);
    output_counts = {q.total().failed, q.total().warned};
    if (q.status().size() == status_before.size()) {  // lossless: the same shells in the same order
      newly = 0;
      for (std::size_t e = 0; e < status_before.size(); ++e)
        *newly += status_before[e] != quality::ElementStatus::kFailure && q.status()[e] == quality::ElementStatus::kFailure;
    }
  } else {
    std::cerr << "warning: the written deck could not be read back to judge it: " << back.error().to_string() << "\n";
  }
  std::cout << "  criteria " << script->preset << ": failed shells " << input_counts.failed << " -> "
            << output_counts.failed << ", warned " << input_counts.warned << " -> " << output_counts.warned;
  if (newly) std::cout << "; newly failing: " << *newly << " shells that passed before";
  if (restored_after_rounding > 0)
    std::cout << "; " << restored_after_rounding
              << " nodes put back to their input positions where rounding to the deck's field width failed a shell";
  std::cout << "\n  moved " << total_moved << " nodes in all, max displacement " << total_max << " " << unit << "\n";
  for (const auto& f : written->files_written) std::cout << "  wrote " << f.string() << "\n";

  if (!a.report.empty()) {
    nlohmann::ordered_json j;
    j["command"] = "edit";
    j["deck"] = a.deck;
    j["script"] = a.script;
    j["output"] = a.output;
    j["units"] = units_json(units, criteria->defaults.target_size);
    j["preset"] = script->preset;
    if (recovered) j["recovered_steps"] = *recovered;
    j["quality_before"] = counts_json(input_counts);
    j["steps"] = nlohmann::ordered_json::array();
    for (const edit::StepReport& r : run->steps) j["steps"].push_back(step_json(r));
    nlohmann::ordered_json after = counts_json(output_counts);
    if (newly) after["newly_failing"] = *newly;
    after["restored_after_rounding"] = restored_after_rounding;
    j["quality_after"] = std::move(after);
    j["nodes_moved"] = total_moved;
    j["max_displacement"] = total_max;
    j["written"] = nlohmann::ordered_json::array();
    for (const auto& f : written->files_written) j["written"].push_back(f.string());
    io::WritePolicy report_policy = policy;  // nor over a file of the deck just written
    for (const std::filesystem::path& f : written->files_written)
      if (std::optional<io::FileId> id = io::file_id(f)) report_policy.inputs.push_back(*id);
    if (!emit_json_text(a.report, json_text(j, 1), report_policy)) return kExitBadInput;
    if (!json_to_stdout(a.report)) std::cout << "  wrote " << a.report << "\n";
  }
  const bool worse = output_counts.failed > input_counts.failed || (newly && *newly > 0 && !run->new_failures_allowed);
  return worse ? kExitProblem : kExitOk;
}

}  // namespace

Command add_edit_command(CLI::App& root) {
  auto args = std::make_shared<EditArgs>();
  Command c;
  c.app = root.add_subcommand("edit", "Run an edit script (select, lock, relax, undo, ...; docs/edit-scripts.md) on a deck");
  c.app->add_option("deck", args->deck, "Input deck")->required()->check(CLI::ExistingFile);
  c.app->add_option("--script", args->script, "The operations, a JSON file (docs/edit-scripts.md)")
      ->required()
      ->check(non_empty());
  c.app->add_option("-o,--output", args->output, "Output deck, in the deck's own format (written losslessly)")
      ->required()
      ->check(non_empty());
  c.app->add_option("--format", args->format, "Input format (default: from extension or content)")->check(non_empty());
  CLI::Option* json = add_json_option(c.app, args->report, "the report (what each step changed, quality before and after)");
  c.app->add_option("--report", args->report, "The same as --json=FILE")->check(non_empty())->excludes(json);
  c.app->add_flag("--recover", args->recover,
                  "Replay the committed steps of the journal beside the deck (DECK.mwjournal, left by a session that "
                  "did not save) before the script");
  add_input_options(c.app);
  add_output_options(c.app);
  c.run = [args] { return run_edit(*args); };
  return c;
}

}  // namespace mw::cli
