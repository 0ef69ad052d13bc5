// `meshwright relax DECK [--select EXPR] [--lock EXPR] [--crease DEG] [--hierarchical] [--seed LABEL] [--max-iter N]
// [--tol MM] [--move-cap F] [--polish-cap F] [--paper-rest-length] [--no-polish] [--no-guard] [--allow-new-failures] [--ignore-part-wide-failures] [--relax-coarse-parts] [--report FILE] -o OUT`: relaxes the shells (paper, section 4.2) and writes the
// deck losslessly: only the moved nodes' cards change. The same mw::relax::relax() call the
// editor makes, with the same parameters. Exit 1 when more shells fail the criteria after.
#include <chrono>
#include <fstream>
#include <iostream>

#include "core/base/json_text.h"
#include "core/quality/criteria.h"
#include "core/relax/midside.h"
#include "core/edit/document.h"
#include "core/edit/relax_operation.h"
#include "core/edit/script.h"
#include "core/relax/relax.h"
#include "core/relax/report.h"
#include "editor/cli/cli_json.h"
#include "core/select/selection.h"
#include "core/io/text_fields.h"
#include "core/model/rigid.h"
#include "core/topology/topology.h"
#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"
#include "editor/cli/written_guard.h"

namespace mw::cli {

namespace {

struct RelaxArgs {
  std::string input, output, format, select, unlock, lock, report, preset = "crash", unit;
  double target_size = 0.0;  // --target-size, deck length unit; 0 = the preset's 5 mm in that unit
  double crease = features::FeatureParams{}.crease_angle_deg;
  double corner = features::FeatureParams{}.corner_angle_deg;
  bool hierarchical = false;
  std::string seed;  // node label, empty = the worst element's node
  int max_iter = relax::RelaxParams{}.max_iterations;
  double tol = relax::RelaxParams{}.tolerance;
  bool no_part_borders = false;
  bool per_node = true;
  double move_cap = relax::RelaxParams{}.move_cap;
  double polish_cap = relax::RelaxParams{}.polish_cap;
  bool paper_rest_length = false, no_polish = false, no_guard = false;
  bool ignore_part_wide_failures = false, allow_new_failures = false, relax_coarse_parts = false;
};

int fail(const Error& e) {
  print_error(e);
  return kExitBadInput;
}

int run_relax(const RelaxArgs& a) {
  reserve_stdout_for_json(a.report);  // --json alone: the report is stdout's one JSON object
  // The report and the deck are two outputs: one must not replace the other.
  if (!a.report.empty() && std::filesystem::absolute(a.report).lexically_normal() ==
                               std::filesystem::absolute(a.output).lexically_normal())
    return fail(make_error(ErrorCode::kInvalidArgument, "--report names the output deck; give the report its own file",
                           a.report));
  // The flags as an edit script's relax step: the same parameters through the same function.
  edit::RelaxOp op;
  op.crease = a.crease, op.corner = a.corner, op.hierarchical = a.hierarchical, op.max_iter = a.max_iter, op.tol = a.tol;
  op.move_cap = a.move_cap, op.polish_cap = a.polish_cap, op.no_part_borders = a.no_part_borders;
  op.paper_rest_length = a.paper_rest_length, op.no_polish = a.no_polish, op.no_guard = a.no_guard;
  op.allow_new_failures = a.allow_new_failures, op.ignore_part_wide_failures = a.ignore_part_wide_failures;
  op.relax_coarse_parts = a.relax_coarse_parts;
  relax::RelaxParams params = edit::relax_params(op);
  // The document's features and original surface are the ones relax projects onto.
  edit::DocumentOptions document_options;
  document_options.features = params.features;
  std::optional<edit::Document> doc = open_document(a.input, a.format, document_options);
  if (!doc) return kExitBadInput;
  print_warnings(doc->deck().warnings);
  const io::Deck* deck = &doc->deck();
  const Model& model = doc->model();

  const Topology& topo = doc->topology();
  if (topo.node_shells.rows() != model.nodes.size() && model.shells.size() > 0)
    return fail(make_error(ErrorCode::kInternal, "topology could not be built for this deck", a.input));

  std::vector<std::uint8_t> movable;
  if (!a.select.empty()) {
    Result<std::vector<std::uint8_t>> sel = select::select_nodes(a.select, model);
    if (!sel) return fail(sel.error());
    movable = std::move(*sel);
  }
  // Rigid parts keep their shape unless --unlock names them: their nodes are not movable.
  const std::vector<std::uint8_t> rigid = rigid_parts(model);
  std::vector<std::uint8_t> locked = rigid_nodes(model, rigid);
  if (!a.unlock.empty()) {
    Result<std::vector<std::uint8_t>> un = select::select_nodes(a.unlock, model);
    if (!un) return fail(un.error());
    for (std::size_t i = 0; i < locked.size(); ++i) locked[i] = locked[i] && !(*un)[i];
  }
  std::size_t locked_count = 0;
  for (std::uint8_t l : locked) locked_count += l;
  if (locked_count > 0) {
    if (movable.empty()) movable.assign(model.nodes.size(), 1);
    for (std::size_t i = 0; i < locked.size(); ++i)
      if (locked[i]) movable[i] = 0;
    std::cout << "locked " << locked_count << " nodes of rigid parts (relax them with --unlock EXPR):";
    const std::vector<std::string> reasons = rigid_reasons(model);
    constexpr std::size_t kPartsNamed = 10;
    std::size_t named = 0, rigid_count = 0;
    for (std::uint32_t p = 0; p < model.parts.size(); ++p) {
      if (!rigid[p]) continue;
      if (++rigid_count > kPartsNamed) continue;
      std::cout << " part " << model.parts[p].label << " " << io::quote_excerpt(model.parts[p].title, 40) << " "
                << reasons[p] << ";";
      ++named;
    }
    if (rigid_count > named) std::cout << " and " << rigid_count - named << " more rigid parts;";
    // Rigid bodies also hold nodes of parts they cover only in part.
    if (model.rigid_bodies.size() > 0) {
      std::size_t body_nodes = 0;
      for (std::uint32_t b : rigid_body_of_nodes(model)) body_nodes += b != kNoIndex;
      std::cout << " the deck's " << model.rigid_bodies.size() << " rigid bodies hold " << body_nodes << " nodes;";
    }
    std::cout << "\n";
  }
  if (!a.lock.empty()) {
    // Held where they are: a lock edit on the document, which relax honours (kNodeLocked).
    Result<std::vector<std::uint8_t>> held = select::select_nodes(a.lock, model, doc->sources());
    if (!held) return fail(held.error());
    Result<edit::Edit> lock = edit::lock_nodes_edit(*doc, *held, true);
    if (!lock) return fail(lock.error());
    if (Result<edit::ApplyReport> applied = doc->apply_step(std::move(*lock)); !applied) return fail(applied.error());
    std::cout << "locked " << select::mask_count(*held) << " nodes (--lock)\n";
  }
  if (!movable.empty()) params.movable = movable;
  if (!a.seed.empty()) {
    // A well-formed label the deck does not have is named as such, not as a syntax problem.
    std::int64_t label = 0;
    if (!io::parse_int(a.seed, label) || label <= 0)
      return fail(make_error(ErrorCode::kInvalidArgument,
                             "--seed must be one node label (a positive whole number), got " + io::quote_excerpt(a.seed)));
    std::uint32_t index = kNoIndex;
    for (std::size_t i = 0; i < model.nodes.size() && index == kNoIndex; ++i)
      if (static_cast<std::int64_t>(model.nodes.label[i]) == label) index = static_cast<std::uint32_t>(i);
    if (index == kNoIndex)
      return fail(make_error(ErrorCode::kInvalidArgument, "--seed: node " + std::to_string(label) + " is not in the deck",
                             a.input));
    params.seed = index;
  }

  std::optional<quality::Criteria> criteria = quality::preset_criteria(a.preset);
  if (!criteria)
    return fail(make_error(ErrorCode::kInvalidArgument, "unknown criteria preset '" + a.preset + "' (crash, crash-openradioss)"));
  // The preset's lengths are in mm: scaled to the deck's unit (stated, inferred or --unit).
  const DeckUnits units = apply_units(model, a.unit, true, a.target_size, *criteria);
  if (a.target_size > 0.0) quality::set_target_size(*criteria, a.target_size);
  std::cout << units_line(units, criteria->defaults.target_size) << "\n";
  const relax::CriteriaCounts quality_before = relax::criteria_counts(model, topo, *criteria);

  params.criteria = &*criteria;  // the guard and the polish judge by the preset asked for
  // The relaxation as one edit of the document (the editor's path), read back as the result the
  // report and the rounding guard below work on.
  relax::RelaxStats relax_stats;
  Result<edit::Edit> relaxed = edit::relax_edit(*doc, params, {}, &relax_stats);
  if (!relaxed) return fail(relaxed.error());
  std::optional<relax::RelaxResult> result(relax::RelaxResult{});
  result->stats = relax_stats;
  for (const edit::Change& ch : relaxed->changes)
    if (const auto* mv = std::get_if<edit::MoveNodes>(&ch))
      for (std::size_t k = 0; k < mv->nodes.size(); ++k) {
        result->nodes.push_back(mv->nodes[k].value);
        result->x.push_back(mv->new_x[k]);
        result->y.push_back(mv->new_y[k]);
        result->z.push_back(mv->new_z[k]);
      }

  // Distances need the original surface: measure before applying.
  Result<relax::SurfaceDistance> original = relax::SurfaceDistance::build(model);
  if (!original) return fail(original.error());
  relax::NodeFields fields = relax::node_fields(*original, model, *result);
  relax::Deviation dev = relax::summarize(fields, *result);
  const Model before = model;
  if (Result<edit::ApplyReport> applied = doc->apply_step(std::move(*relaxed)); !applied) return fail(applied.error());
  relax::CriteriaCounts quality_after = relax::criteria_counts(model, topo, *criteria);
  // The output's extension decides the format: the deck's own is a lossless write, another
  // one an export of the relaxed model (what convert does).
  const io::DeckFormat out_format = io::format_from_extension(a.output).value_or(deck->source.format);
  const io::WritePolicy policy = output_policy({&*deck});
  if (out_format != deck->source.format)
    std::cerr << "note: " << a.output << " names " << io::format_name(out_format) << ", the deck is "
              << io::format_name(deck->source.format)
              << ": the relaxed model is exported (nodes, shells, parts; not a lossless copy)\n";
  if (!a.report.empty() && !json_to_stdout(a.report))  // an unwritable report is said before the deck is written
    if (Result<std::filesystem::path> t = io::OutputBatch(policy).check_target(a.report); !t) return fail(t.error());
  Result<io::WriteReport> written = out_format == deck->source.format
                                        ? doc->save(a.output, policy)
                                        : io::export_deck(model, out_format, a.output, {}, policy);
  if (!written) return fail(written.error());
  print_warnings(written->warnings);
  // Judge what was written: coordinates rounded to the deck's field widths (8 columns in small
  // field Nastran) can fail a shell the positions in memory passed, and `check` on the output
  // must agree with this summary.
  // The guard holds on the written deck too: nodes of shells that the rounding newly failed go
  // back to their input positions (written unchanged) and the deck is written again, until
  // none is left (each round puts at least one node back; a shell all of whose nodes are back
  // is its input shell). Only in the deck's own format: an export rewrites every coordinate.
  const bool hold_written = params.guard && params.guard_holds_passing && out_format == deck->source.format;
  Result<WrittenJudgement> judged =
      judge_written(*doc, before, topo, *result, params, *criteria, a.output, policy, hold_written, *written);
  if (!judged) return fail(judged.error());
  relax::NewlyFailing newly = std::move(judged->newly);
  const bool newly_known = judged->known;
  const std::size_t restored_after_rounding = judged->restored;
  if (newly_known) quality_after = judged->quality_after;
  if (newly.first.size() > 10) newly.first.resize(10);
  if (restored_after_rounding > 0) {
    fields = relax::node_fields(*original, before, *result);
    dev = relax::summarize(fields, *result);
  }
  nlohmann::json report;
  if (!a.report.empty())
    report = relax::report_json({.before = before,
                                 .params = params,
                                 .result = *result,
                                 .fields = fields,
                                 .quality_before = quality_before,
                                 .quality_after = quality_after,
                                 .per_node = a.per_node,
                                 .newly_failing = newly_known ? &newly : nullptr,
                                 .restored_after_rounding = restored_after_rounding});
  if (!a.report.empty()) report["units"] = nlohmann::json(units_json(units, criteria->defaults.target_size));

  const relax::RelaxStats& s = result->stats;
  std::cout << "relaxed " << s.movable_nodes << " movable nodes (" << s.surface_nodes << " on the surface, "
            << s.line_nodes << " on feature lines; " << s.corner_nodes << " corners fixed): " << s.iterations
            << (s.converged ? " iterations, converged" : " iterations, NOT converged") << " in " << s.seconds << " s\n"
            << "  moved " << dev.moved << " nodes, max displacement " << dev.max_displacement
            << ", max distance to the original surface " << dev.max_distance << " (mean " << dev.mean_distance
            << "), max feature drift " << s.max_feature_drift << "; " << s.inversions_prevented
            << " node steps held back because a shell would have folded over"
            << "\n"
            << "  largest move " << s.max_move_ratio << " of the node's mean edge (bound: --move-cap " << params.move_cap
            << " x --polish-cap " << params.polish_cap << (params.move_cap > 0 ? "" : ", no bound") << ")\n"
            << "  polish moved " << s.polished_nodes << " nodes, the guard pulled back " << s.guard_pulled_back
            << (restored_after_rounding > 0
                    ? ", and " + std::to_string(restored_after_rounding) +
                          " more to their input positions where rounding to the deck's field width failed a shell"
                    : std::string())
            << "\n"
            << "  criteria " << a.preset << ": failed shells " << quality_before.failures << " -> "
            << quality_after.failures << ", warned " << quality_before.warnings << " -> " << quality_after.warnings
            << "\n";
  // Fewer failures in total can still hide shells that passed before and fail now.
  if (newly_known) {
    std::cout << "  newly failing: " << newly.count << " shells that passed before";
    for (std::size_t i = 0; i < newly.first.size() && i < 5; ++i)
      std::cout << (i == 0 ? " (" : "; ") << "shell " << newly.first[i].first << ": "
                << relax::criteria_names(newly.first[i].second);
    std::cout << (newly.first.empty() ? "" : newly.count > 5 ? "; ...)" : ")") << "\n";
  }
  if (!s.coarse_parts_held.empty()) {
    std::cout << "warning: held fixed " << s.coarse_parts_held.size()
              << " parts too coarse to fit a surface to (no interior node, no two neighbouring line nodes; relax them "
                 "with --relax-coarse-parts):";
    for (std::size_t k = 0; k < s.coarse_parts_held.size(); ++k) {
      if (k == 10) {
        std::cout << " ...";
        break;
      }
      const Part& part = model.parts[s.coarse_parts_held[k]];
      std::cout << " part " << part.label << " " << io::quote_excerpt(part.title, 40) << (k + 1 < s.coarse_parts_held.size() ? ";" : "");
    }
    std::cout << "\n";
  }
  if (!s.converged)
    std::cerr << "warning: relaxation stopped at the iteration limit (last largest step " << s.last_max_move
              << "); raise --max-iter or --tol\n";
  for (const auto& f : written->files_written) std::cout << "  wrote " << f.string() << "\n";
  if (!a.report.empty()) {
    io::WritePolicy report_policy = policy;  // nor over a file of the deck just written
    for (const std::filesystem::path& f : written->files_written)
      if (std::optional<io::FileId> id = io::file_id(f)) report_policy.inputs.push_back(*id);
    if (!emit_json_text(a.report, json_text(report, 1), report_policy)) return kExitBadInput;
    if (!json_to_stdout(a.report)) std::cout << "  wrote " << a.report << "\n";
  }
  // A relaxation that leaves more shells failing than before, or any shell failing that
  // passed before, is a problem to report.
  // --allow-new-failures: the user accepts them (they are still reported).
  return quality_after.failures > quality_before.failures || (newly.count > 0 && !a.allow_new_failures) ? kExitProblem
                                                                                                         : kExitOk;
}

}  // namespace

Command add_relax_command(CLI::App& root) {
  auto args = std::make_shared<RelaxArgs>();
  Command c;
  c.app = root.add_subcommand("relax", "Relax shells keeping the part's shape (springs, feature lines, surface)");
  c.app->add_option("deck", args->input, "Input deck")->required()->check(CLI::ExistingFile);
  c.app->add_option("-o,--output", args->output,
                    "Output deck: the deck's own format is written losslessly; another extension (.inp, .bdf, ...) "
                    "exports the relaxed model")
      ->required()
      ->check(non_empty());
  c.app->add_option("--format", args->format, "Input format (default: from extension or content)")->check(non_empty());
  c.app->add_option("--unlock", args->unlock,
                    "Relax these nodes of rigid parts too (rigid parts, e.g. *MAT_RIGID, are locked by default), e.g. "
                    "\"part 8\"")
      ->check(non_empty());
  c.app->add_option("--lock", args->lock, "Hold these nodes where they are, e.g. \"part 3 4\" (the selection language)")
      ->check(non_empty());
  c.app->add_option("--select", args->select, "Relax only these nodes, e.g. \"1000-1500, 2001, part 3\"")
      ->check(non_empty());
  c.app->add_option("--crease", args->crease, "Crease angle in degrees (default 15)")->check(finite_in(0.0, 180.0));
  c.app->add_option("--corner", args->corner, "Feature-line turn in degrees that makes a corner (default 45)")
      ->check(finite_in(0.0, 180.0));
  c.app->add_flag("--hierarchical", args->hierarchical,
                  "Relax in rings from a seed node (the paper's hierarchical method; seed: --seed, default the worst "
                  "element's node)");
  c.app->add_option("--seed", args->seed, "Node label the hierarchical relaxation starts from (implies --hierarchical)")
      ->check(non_empty());
  c.app->add_option("--max-iter", args->max_iter, "Iteration limit (default 1000)")
      ->check(whole_in(0, std::numeric_limits<int>::max()));
  c.app->add_option("--tol", args->tol, "Converged when no node moves further in a step (model unit, default 0.001)")
      ->check(finite_positive());
  CLI::Option* json = add_json_option(c.app, args->report, "the report (statistics, deviation, per-node fields)");
  c.app->add_option("--report", args->report, "The same as --json=FILE")->check(non_empty())->excludes(json);
  c.app->add_option("--preset", args->preset, "Criteria preset counted before and after, and judged by the polish and the guard (crash, crash-openradioss)")
      ->check(non_empty());
  c.app->add_option("--target-size", args->target_size,
                    "Target element size for the criteria, in the deck's length unit (default 5 mm in that unit)")
      ->check(finite_positive());
  add_unit_option(c.app, args->unit);
  c.app->add_flag("--no-part-borders", args->no_part_borders, "Let nodes cross part borders (not feature lines)");
  c.app->add_option("--move-cap", args->move_cap,
                    "Largest move of a node by the springs, in its mean edge lengths (default 0.5; 0 = none, for large "
                    "edits); the quality polish may go up to this times --polish-cap")
      ->check(finite_in(0.0, 1e6));
  c.app->add_option("--polish-cap", args->polish_cap,
                    "How much further than the move cap the quality polish may move a node (factor, default 1.2; "
                    "1 = the move cap is a hard limit for every node)")
      ->check(finite_in(1.0, 100.0));
  c.app->add_flag("--paper-rest-length", args->paper_rest_length, "The paper's average rest length (evens out grading)");
  c.app->add_flag("--no-polish", args->no_polish, "Skip the quality polish of failing shells");
  c.app->add_flag("--no-guard", args->no_guard, "Skip the guard that pulls back nodes of newly failing shells");
  c.app->add_flag("--allow-new-failures", args->allow_new_failures,
                  "Let shells that passed before fail after (the guard then undoes folds only; they are still "
                  "reported, and do not make the exit status 1)");
  c.app->add_flag("--ignore-part-wide-failures", args->ignore_part_wide_failures,
                  "The guard ignores a criterion for a part when most of its shells fail it in the input (e.g. the "
                  "minimum edge on a fine mesh); those shells may newly fail (off by default)");
  c.app->add_flag("--relax-coarse-parts", args->relax_coarse_parts,
                  "Relax parts too coarse to fit a surface to (no interior node, no two neighbouring line nodes), held "
                  "fixed by default");
  add_input_options(c.app);
  add_output_options(c.app);
  c.run = [args, app = c.app] {
    if (!args->seed.empty()) args->hierarchical = true;
    return run_relax(*args);
  };
  return c;
}

}  // namespace mw::cli
