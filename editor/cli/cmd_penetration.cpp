// `meshwright penetration DECK [--parts EXPR] [--against EXPR] [--exclude EXPR] [--lock EXPR]
// [--unlock EXPR] [--min-depth L] [--within-part] [--no-edges] [--fix -o OUT [--margin L]
// [--fraction F] [--falloff L] [--max-iterations N] [--allow-worse]] [--report FILE | --json[=FILE]]`:
// the thickness-aware penetration and perforation check between parts (core/contact/
// penetration.h), a table per part pair, and with --fix the automatic removal
// (core/contact/penetration_fix.h) through the document, the deck written as `relax` writes it.
// Exit 0 when nothing is (left) found, 1 when penetrations or perforations remain (or the fix
// made a shell fail that passed), 2 for bad input or usage.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/base/json_text.h"
#include "core/contact/penetration.h"
#include "core/contact/penetration_fix.h"
#include "core/edit/document.h"
#include "core/io/text_fields.h"
#include "core/model/rigid.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/relax/report.h"
#include "core/select/selection.h"
#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"
#include "editor/cli/cli_json.h"
#include "editor/cli/written_guard.h"

namespace mw::cli {

namespace {

struct PenetrationArgs {
  std::string deck, format, parts, against, exclude, lock, unlock, output, report, preset = "crash", unit;
  double min_depth = 0.0, margin = -1.0, fraction = 1.0, falloff = 0.0, target_size = 0.0;
  int max_iterations = 10;
  bool fix = false, allow_worse = false, within_part = false, no_edges = false;
  std::size_t where = 5;  // perforations and remaining items listed in the text summary
};

// Records of one kind listed in the JSON report at most.
constexpr std::size_t kJsonRecords = 1000;

int fail(const Error& e) {
  print_error(e);
  return kExitBadInput;
}

int usage(const std::string& message) {
  std::cerr << "meshwright: error: " << message << "\nrun 'meshwright penetration --help' for the options\n";
  return kExitBadInput;
}

// Parts an option's expression names (every node of their shells); all parts for an empty one.
std::optional<std::vector<contact::PartIndex>> parts_option(const char* option, const std::string& expr, edit::Document& doc) {
  if (expr.empty()) return std::vector<contact::PartIndex>{};
  Result<std::vector<std::uint8_t>> nodes = select::select_nodes(expr, doc.model(), doc.sources());
  if (!nodes) {
    Error e = nodes.error();
    e.message = std::string(option) + ": " + e.message;
    print_error(e);
    return std::nullopt;
  }
  std::vector<contact::PartIndex> parts = contact::parts_of_nodes(doc.model(), *nodes);
  if (parts.empty()) {
    std::cerr << "meshwright: error: " << option << ": " << io::quote_excerpt(expr, 60)
              << " names no whole part (a part is named when every node of its shells is; e.g. \"part 3\", "
                 "\"part \\\"RAIL\\\"\")\n";
    return std::nullopt;
  }
  return parts;
}

std::string part_text(const Model& m, contact::PartIndex p) {
  if (p.value >= m.parts.size()) return "-";
  return std::to_string(m.parts[p.value].label) + " " + io::quote_excerpt(m.parts[p.value].title, 24);
}

// A table cell of `width`: a longer text (a long part title's excerpt) keeps two spaces
// before the next column instead of running into it.
std::string column(std::string text, std::size_t width) {
  if (text.size() >= width) text += "  ";
  return text;
}

double max_depth(const contact::PenetrationReport& r) {
  double d = 0.0;
  for (const contact::PartPairSummary& s : r.pairs) d = std::max(d, s.max_depth);
  return d;
}

// Parts whose thickness is larger than the part itself (the diagonal of its live shells'
// bounding box): almost always a thickness in another unit than the coordinates (0.1 read as
// metres on a 60 mm plate). The check takes the thickness as given, so every node of such a
// part "penetrates" everything within that distance (depths larger than the part, and a check
// that compares nearly every shell pair: minutes instead of a second). Said on stderr before
// the check, so the user knows why the result is absurd or slow; never corrected here.
void warn_implausible_thickness(const Model& m, const char* unit) {
  const contact::Thicknesses t = contact::shell_thicknesses(m);
  const std::size_t parts = m.parts.size();
  std::vector<Vec3> lo(parts, Vec3{1e300, 1e300, 1e300}), hi(parts, Vec3{-1e300, -1e300, -1e300});
  std::vector<double> thickest(parts, 0.0);
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    const std::uint32_t p = m.shells.part[s];
    if (p >= parts || (m.shells.flags[s] & kShellDeleted) || s >= t.shell.size() || !std::isfinite(t.shell[s])) continue;
    thickest[p] = std::max(thickest[p], t.shell[s]);
    for (std::uint32_t n : m.shells.nodes[s]) {
      lo[p] = {std::min(lo[p].x, m.nodes.x[n]), std::min(lo[p].y, m.nodes.y[n]), std::min(lo[p].z, m.nodes.z[n])};
      hi[p] = {std::max(hi[p].x, m.nodes.x[n]), std::max(hi[p].y, m.nodes.y[n]), std::max(hi[p].z, m.nodes.z[n])};
    }
  }
  std::size_t said = 0, more = 0;
  for (std::size_t p = 0; p < parts; ++p) {
    if (!(thickest[p] > 0)) continue;
    const double diagonal = norm(hi[p] - lo[p]);
    if (thickest[p] <= diagonal) continue;
    if (said++ < 5)
      std::cerr << "warning: part " << part_text(m, contact::PartIndex(static_cast<std::uint32_t>(p))) << ": thickness "
                << thickest[p] << " " << unit << " is larger than the part itself (bounding box diagonal " << diagonal << " "
                << unit << "); is the thickness in the deck's length unit? The check takes it as given\n";
    else
      ++more;
  }
  if (more > 0) std::cerr << "warning: " << more << " more parts with a thickness larger than the part\n";
}

std::size_t found(const contact::PenetrationReport& r) { return r.nodes.size() + r.edges.size() + r.perforations.size(); }

// The table per part pair.
void print_pairs(std::ostream& out, const Model& m, const contact::PenetrationReport& r, const char* unit) {
  if (r.pairs.empty()) {
    out << "  no penetrations, edge contacts or perforations\n";
    return;
  }
  out << "  " << std::left << std::setw(32) << "nodes/edges of part" << std::setw(32) << "against part" << std::right
      << std::setw(8) << "nodes" << std::setw(8) << "edges" << std::setw(8) << "perfor." << std::setw(14)
      << (std::string("depth ") + unit) << "  where (deepest)\n";
  for (const contact::PartPairSummary& s : r.pairs) {
    std::ostringstream where;
    if (s.max_node_label != kNoLabel)
      where << "node " << s.max_node_label << " in shell " << s.max_shell_label;
    else if (s.perforations > 0)
      where << "perforated";
    out << "  " << std::left << std::setw(32) << column(part_text(m, s.part), 32) << std::setw(32)
        << column(part_text(m, s.other_part), 32) << std::right << std::setw(8) << s.penetrating_nodes << std::setw(8) << s.edge_contacts << std::setw(8)
        << s.perforations << std::setw(14) << s.max_depth << "  " << where.str() << "\n";
  }
}

void print_perforations(std::ostream& out, const Model& m, const contact::PenetrationReport& r, std::size_t n) {
  for (std::size_t k = 0; k < r.perforations.size() && k < n; ++k) {
    const contact::Perforation& p = r.perforations[k];
    out << "  perforation: edge " << m.nodes.label[p.edge[0].value] << "-" << m.nodes.label[p.edge[1].value] << " (part "
        << part_text(m, p.edge_part) << ") through shell " << m.shells.label[p.shell.value] << " (part "
        << part_text(m, p.shell_part) << ") at (" << p.point.x << ", " << p.point.y << ", " << p.point.z << ")\n";
  }
  if (r.perforations.size() > n) out << "  ... and " << r.perforations.size() - n << " more perforations\n";
}

nlohmann::ordered_json part_json(const Model& m, contact::PartIndex p) {
  if (p.value >= m.parts.size()) return nullptr;
  return {{"part", m.parts[p.value].label}, {"title", m.parts[p.value].title}};
}

nlohmann::ordered_json parts_json(const Model& m, const std::vector<contact::PartIndex>& parts) {
  if (parts.empty()) return "all";
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (contact::PartIndex p : parts) a.push_back(m.parts[p.value].label);
  return a;
}

// What a check found: counts, the pairs, and the first records of each kind.
nlohmann::ordered_json found_json(const Model& m, const contact::PenetrationReport& r) {
  nlohmann::ordered_json j;
  j["penetrating_nodes"] = r.nodes.size();
  j["edge_contacts"] = r.edges.size();
  j["perforations"] = r.perforations.size();
  j["max_depth"] = max_depth(r);
  nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
  for (const contact::PartPairSummary& s : r.pairs)
    pairs.push_back({{"part", part_json(m, s.part)},
                     {"against", part_json(m, s.other_part)},
                     {"penetrating_nodes", s.penetrating_nodes},
                     {"edge_contacts", s.edge_contacts},
                     {"perforations", s.perforations},
                     {"max_depth", s.max_depth},
                     {"node", s.max_node_label == kNoLabel ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s.max_node_label)},
                     {"shell", s.max_shell_label == kNoLabel ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s.max_shell_label)}});
  j["pairs"] = std::move(pairs);
  nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < r.nodes.size() && k < kJsonRecords; ++k) {
    const contact::NodePenetration& p = r.nodes[k];
    nodes.push_back({{"node", m.nodes.label[p.node.value]},
                     {"shell", m.shells.label[p.shell.value]},
                     {"part", m.parts[p.node_part.value].label},
                     {"against", m.parts[p.shell_part.value].label},
                     {"depth", p.depth},
                     {"distance", p.distance}});
  }
  j["nodes"] = std::move(nodes);
  nlohmann::ordered_json perforations = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < r.perforations.size() && k < kJsonRecords; ++k) {
    const contact::Perforation& p = r.perforations[k];
    perforations.push_back({{"edge", {m.nodes.label[p.edge[0].value], m.nodes.label[p.edge[1].value]}},
                            {"shell", m.shells.label[p.shell.value]},
                            {"part", m.parts[p.edge_part.value].label},
                            {"against", m.parts[p.shell_part.value].label},
                            {"point", {p.point.x, p.point.y, p.point.z}}});
  }
  j["perforation_list"] = std::move(perforations);
  // Lists cut at kJsonRecords here, or the check's own record bound reached (PenetrationReport::truncated).
  j["truncated"] = r.nodes.size() > kJsonRecords || r.perforations.size() > kJsonRecords || r.truncated;
  return j;
}

nlohmann::ordered_json criteria_json(const std::string& preset, std::size_t failed, std::size_t warned) {
  return {{"preset", preset}, {"failed_shells", failed}, {"warned_shells", warned}};
}

const char* kind_name(contact::RemainKind k) {
  switch (k) {
    case contact::RemainKind::kNode: return "node";
    case contact::RemainKind::kEdge: return "edge";
    case contact::RemainKind::kPerforation: return "perforation";
  }
  return "node";
}

// `fix_option_given`: the first option given that only the fix uses ("--lock"), empty when none.
int run_penetration(const PenetrationArgs& a, const std::string& fix_option_given) {
  reserve_stdout_for_json(a.report);
  if (a.fix && a.output.empty()) return usage("--fix needs -o OUT (the fixed deck)");
  if (!a.fix && !a.output.empty()) return usage("-o is the fixed deck: give --fix as well (without it the command only checks)");
  // --lock and --unlock say what the fix may move; a check alone would ignore them silently.
  if (!a.fix && !fix_option_given.empty())
    return usage(fix_option_given + " only goes with --fix (without --fix the command only checks and moves nothing)");
  if (!distinct_outputs({{"-o", a.output}, {"--report", json_to_stdout(a.report) ? std::string() : a.report}}))
    return kExitBadInput;

  std::optional<edit::Document> doc = open_document(a.deck, a.format);
  if (!doc) return kExitBadInput;
  print_warnings(doc->deck().warnings);
  const Model& model = doc->model();
  std::optional<quality::Criteria> criteria = quality::preset_criteria(a.preset);
  if (!criteria)
    return fail(make_error(ErrorCode::kInvalidArgument, "unknown criteria preset '" + a.preset + "' (crash, crash-openradioss)"));
  const DeckUnits units = apply_units(model, a.unit, true, a.target_size, *criteria);
  if (a.target_size > 0.0) quality::set_target_size(*criteria, a.target_size);
  const char* unit = unit_name(units.length);

  contact::FixParams params;
  std::optional<std::vector<contact::PartIndex>> parts = parts_option("--parts", a.parts, *doc);
  if (!parts) return kExitBadInput;
  std::optional<std::vector<contact::PartIndex>> against = parts_option("--against", a.against, *doc);
  if (!against) return kExitBadInput;
  std::optional<std::vector<contact::PartIndex>> excluded = parts_option("--exclude", a.exclude, *doc);
  if (!excluded) return kExitBadInput;
  params.check.parts = std::move(*parts);
  params.check.against = std::move(*against);
  params.check.excluded = std::move(*excluded);
  params.check.min_depth = a.min_depth;
  params.check.within_part = a.within_part;
  params.check.edge_to_edge = !a.no_edges;
  std::vector<std::uint8_t> lock, unlock;
  for (auto [option, expr, mask] : {std::tuple{"--lock", &a.lock, &lock}, std::tuple{"--unlock", &a.unlock, &unlock}}) {
    if (expr->empty()) continue;
    Result<std::vector<std::uint8_t>> nodes = select::select_nodes(*expr, model, doc->sources());
    if (!nodes) {
      Error e = nodes.error();
      e.message = std::string(option) + ": " + e.message;
      return fail(e);
    }
    *mask = std::move(*nodes);
  }
  params.lock = lock;
  params.unlock = unlock;
  params.margin = a.margin;
  params.fraction = a.fraction;
  params.falloff = a.falloff;
  params.max_iterations = a.max_iterations;
  params.allow_worse = a.allow_worse;
  params.criteria = &*criteria;

  const io::WritePolicy policy = output_policy({&doc->deck()});
  // Outputs that may not be written are said before the work.
  for (const std::string& target : {a.output, json_to_stdout(a.report) ? std::string() : a.report})
    if (!target.empty())
      if (Result<std::filesystem::path> t = io::OutputBatch(policy).check_target(target); !t) return fail(t.error());
  const io::DeckFormat out_format =
      a.output.empty() ? doc->deck().source.format : io::format_from_extension(a.output).value_or(doc->deck().source.format);

  std::cout << a.deck << "\n" << units_line(units, criteria->defaults.target_size) << "\n";
  std::cout << "lengths (thickness, depth, distance) in " << unit << "; min depth " << a.min_depth << " " << unit << "\n";
  warn_implausible_thickness(model, unit);
  const quality::QualityEvaluator& q0 = doc->quality(*criteria);
  const std::size_t failed_before = q0.total().failed, warned_before = q0.total().warned;

  nlohmann::ordered_json j;
  j["command"] = "penetration";
  j["deck"] = a.deck;
  if (a.fix) j["output"] = a.output;
  j["units"] = units_json(units, criteria->defaults.target_size);
  nlohmann::ordered_json settings = {{"parts", parts_json(model, params.check.parts)},
                                     {"against", parts_json(model, params.check.against)},
                                     {"excluded", params.check.excluded.empty() ? nlohmann::ordered_json::array()
                                                                               : parts_json(model, params.check.excluded)},
                                     {"min_depth", a.min_depth},
                                     {"within_part", a.within_part},
                                     {"edge_to_edge", !a.no_edges},
                                     {"fix", a.fix},
                                     {"preset", a.preset}};

  int status = kExitOk;
  if (!a.fix) {
    Result<contact::PenetrationReport> r = contact::check_penetrations(model, params.check);
    if (!r) return fail(r.error());
    std::cout << "check: " << r->nodes.size() << " penetrating nodes, " << r->edges.size() << " edge contacts, "
              << r->perforations.size() << " perforations; max depth " << max_depth(*r) << " " << unit << "\n";
    print_pairs(std::cout, model, *r, unit);
    print_perforations(std::cout, model, *r, a.where);
    for (const std::string& w : r->warnings) std::cout << "  warning: " << w << "\n";
    if (!r->parts_without_thickness.empty()) {
      std::cout << "  not checked, no thickness (section, property or element values):";
      for (std::size_t k = 0; k < r->parts_without_thickness.size(); ++k)
        std::cout << (k ? "; " : " ") << "part " << part_text(model, r->parts_without_thickness[k]);
      std::cout << "\n";
    }
    j["settings"] = std::move(settings);
    j["statistics"] = {{"checked_nodes", r->checked_nodes},
                       {"candidate_pairs", r->candidate_pairs},
                       {"build_seconds", r->build_seconds},
                       {"check_seconds", r->check_seconds}};
    j["found"] = found_json(model, *r);
    j["criteria"] = {{"before", criteria_json(a.preset, failed_before, warned_before)}, {"after", nullptr}};
    nlohmann::ordered_json without = nlohmann::ordered_json::array();
    for (contact::PartIndex p : r->parts_without_thickness) without.push_back(part_json(model, p));
    j["parts_without_thickness"] = std::move(without);
    j["warnings"] = r->warnings;
    status = found(*r) > 0 ? kExitProblem : kExitOk;
  } else {
    const Model before = model;
    const std::size_t held_locked = [&] {
      std::size_t n = 0;
      for (std::uint8_t b : lock) n += b != 0;
      return n;
    }();
    contact::FixResult fixed;
    Result<edit::Edit> e = contact::fix_penetrations_edit(*doc, params, &fixed);
    if (!e) return fail(e.error());
    if (Result<edit::ApplyReport> applied = doc->apply_step(std::move(*e)); !applied) return fail(applied.error());
    if (out_format != doc->deck().source.format)
      std::cerr << "note: " << a.output << " names " << io::format_name(out_format) << ", the deck is "
                << io::format_name(doc->deck().source.format)
                << ": the fixed model is exported (nodes, shells, parts; not a lossless copy)\n";
    Result<io::WriteReport> written = out_format == doc->deck().source.format
                                          ? doc->save(a.output, policy)
                                          : io::export_deck(doc->model(), out_format, a.output, {}, policy);
    if (!written) return fail(written.error());
    print_warnings(written->warnings);
    // The guard on the deck as written (relax's): coordinates rounded to the cards' widths must
    // not fail a shell the positions in memory passed.
    relax::RelaxResult moved;
    moved.nodes = fixed.nodes, moved.x = fixed.x, moved.y = fixed.y, moved.z = fixed.z;
    const Topology& topo = doc->topology();
    const bool hold = !a.allow_worse && out_format == doc->deck().source.format;
    Result<WrittenJudgement> judged =
        judge_written(*doc, before, topo, moved, relax::RelaxParams{}, *criteria, a.output, policy, hold, *written);
    if (!judged) return fail(judged.error());
    contact::PenetrationReport after = std::move(fixed.after);
    if (judged->restored > 0) {  // nodes went back: check again what is left
      Result<contact::PenetrationReport> again = contact::check_penetrations(doc->model(), params.check);
      if (!again) return fail(again.error());
      after = std::move(*again);
    }
    const contact::FixStats& s = fixed.stats;
    const std::size_t failed_after = judged->known ? judged->quality_after.failures : s.failed_after;
    const std::size_t warned_after = judged->known ? judged->quality_after.warnings : s.warned_after;
    const std::size_t newly = judged->known ? judged->newly.count : s.newly_failing;

    std::cout << "before: " << fixed.before.nodes.size() << " penetrating nodes, " << fixed.before.edges.size()
              << " edge contacts, " << fixed.before.perforations.size() << " perforations; max depth "
              << max_depth(fixed.before) << " " << unit << "\n";
    print_pairs(std::cout, before, fixed.before, unit);
    print_perforations(std::cout, before, fixed.before, a.where);
    std::cout << "fix: " << s.iterations << " iterations (" << s.perforation_iterations << " on perforations), stopped: "
              << contact::fix_stop_name(s.stop) << "; pushed " << s.pushed_nodes << " nodes, moved " << s.nodes_moved
              << " (max displacement " << s.max_displacement << " " << unit << ", fall-off radius " << s.falloff << " "
              << unit << ", margin " << s.margin << " " << unit << ")\n";
    if (s.rigid_held > 0) {
      std::cout << "  held " << s.rigid_held << " nodes of rigid parts (move them with --unlock EXPR)\n";
      // Which parts, and why the deck makes them rigid: the engineer checks that a wall or
      // dummy and not a deformable part was held.
      const std::vector<std::string> why = rigid_reasons(before);
      std::size_t named = 0, rigid = 0;
      for (std::size_t p = 0; p < why.size(); ++p) {
        if (why[p].empty()) continue;
        if (rigid++ < a.where)
          std::cout << "    rigid part " << part_text(before, contact::PartIndex(static_cast<std::uint32_t>(p))) << ": "
                    << why[p] << "\n",
              ++named;
      }
      if (rigid > named) std::cout << "    ... and " << rigid - named << " more rigid parts\n";
    }
    if (held_locked > 0) std::cout << "  held " << held_locked << " nodes (--lock)\n";
    std::cout << "  the quality guard held back " << s.guard_pulled_back << " nodes"
              << (judged->restored > 0 ? ", and put back " + std::to_string(judged->restored) +
                                             " where rounding to the deck's field width failed a shell"
                                       : std::string())
              << "\n";
    std::cout << "after: " << after.nodes.size() << " penetrating nodes, " << after.edges.size() << " edge contacts, "
              << after.perforations.size() << " perforations; max depth " << max_depth(after) << " " << unit << "\n";
    if (found(after) > 0) {
      print_pairs(std::cout, doc->model(), after, unit);
      // The reasons are the fix's own, before the written-deck guard put nodes back.
      std::cout << "  left" << (judged->restored > 0 ? " (as the fix ended, before the rounding guard put nodes back)" : "")
                << ": " << fixed.remaining_by_reason[0] << " locked on both sides, " << fixed.remaining_by_reason[1]
                << " would make elements fail, " << fixed.remaining_by_reason[2] << " at the iteration limit\n";
      for (std::size_t k = 0; k < fixed.remaining.size() && k < a.where; ++k) {
        const contact::RemainingItem& r = fixed.remaining[k];
        std::cout << "    " << kind_name(r.kind) << " " << model.nodes.label[r.node.value];
        if (r.other_node.valid()) std::cout << "-" << model.nodes.label[r.other_node.value];
        std::cout << " against shell " << model.shells.label[r.shell.value] << " (parts " << part_text(model, r.part)
                  << " / " << part_text(model, r.other_part) << ")";
        if (r.kind != contact::RemainKind::kPerforation) std::cout << ", depth " << r.depth << " " << unit;
        std::cout << ": " << contact::remain_reason_name(r.reason) << "\n";
      }
    }
    std::cout << "  criteria " << a.preset << ": failed shells " << failed_before << " -> " << failed_after << ", warned "
              << warned_before << " -> " << warned_after << "; newly failing: " << newly << " shells that passed before\n";
    for (const auto& f : written->files_written) std::cout << "  wrote " << f.string() << "\n";

    settings["margin"] = a.margin >= 0 ? nlohmann::ordered_json(a.margin) : nlohmann::ordered_json("default");
    settings["fraction"] = a.fraction;
    settings["falloff"] = a.falloff > 0 ? nlohmann::ordered_json(a.falloff) : nlohmann::ordered_json("default");
    settings["max_iterations"] = a.max_iterations;
    settings["allow_worse"] = a.allow_worse;
    j["settings"] = std::move(settings);
    j["statistics"] = {{"iterations", s.iterations},
                       {"perforation_iterations", s.perforation_iterations},
                       {"stop", contact::fix_stop_name(s.stop)},
                       {"pushed_nodes", s.pushed_nodes},
                       {"nodes_moved", s.nodes_moved},
                       {"max_displacement", s.max_displacement},
                       {"falloff", s.falloff},
                       {"margin", s.margin},
                       {"guard_pulled_back", s.guard_pulled_back},
                       {"restored_after_rounding", judged->restored},
                       {"held_nodes", s.held_nodes},
                       {"rigid_held", s.rigid_held},
                       {"check_seconds", s.check_seconds},
                       {"seconds", s.seconds}};
    j["before"] = found_json(before, fixed.before);
    j["after"] = found_json(doc->model(), after);
    nlohmann::ordered_json first = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < fixed.remaining.size() && k < kJsonRecords; ++k) {
      const contact::RemainingItem& r = fixed.remaining[k];
      first.push_back({{"kind", kind_name(r.kind)},
                       {"node", model.nodes.label[r.node.value]},
                       {"other_node", r.other_node.valid() ? nlohmann::ordered_json(model.nodes.label[r.other_node.value])
                                                           : nlohmann::ordered_json(nullptr)},
                       {"shell", model.shells.label[r.shell.value]},
                       {"part", part_json(model, r.part)},
                       {"against", part_json(model, r.other_part)},
                       {"depth", r.depth},
                       {"reason", contact::remain_reason_key(r.reason)}});
    }
    j["remaining"] = {{"count", found(after)},
                      {"by_reason",
                       {{"locked_both_sides", fixed.remaining_by_reason[0]},
                        {"would_fail", fixed.remaining_by_reason[1]},
                        {"iteration_limit", fixed.remaining_by_reason[2]}}},
                      {"first", std::move(first)}};
    nlohmann::ordered_json crit_after = criteria_json(a.preset, failed_after, warned_after);
    crit_after["newly_failing"] = newly;
    j["criteria"] = {{"before", criteria_json(a.preset, failed_before, warned_before)}, {"after", std::move(crit_after)}};
    nlohmann::ordered_json without = nlohmann::ordered_json::array();
    for (contact::PartIndex p : fixed.before.parts_without_thickness) without.push_back(part_json(model, p));
    j["parts_without_thickness"] = std::move(without);
    j["written"] = nlohmann::ordered_json::array();
    for (const auto& f : written->files_written) j["written"].push_back(f.string());
    const bool worse = failed_after > failed_before || (newly > 0 && !a.allow_worse);
    status = found(after) > 0 || worse ? kExitProblem : kExitOk;
    if (!a.report.empty()) {
      io::WritePolicy report_policy = policy;  // nor over a file of the deck just written
      for (const std::filesystem::path& f : written->files_written)
        if (std::optional<io::FileId> id = io::file_id(f)) report_policy.inputs.push_back(*id);
      if (!emit_json_text(a.report, json_text(j, 1), report_policy)) return kExitBadInput;
      if (!json_to_stdout(a.report)) std::cout << "  wrote " << a.report << "\n";
    }
    return status;
  }
  if (!a.report.empty()) {
    if (!emit_json_text(a.report, json_text(j, 1), policy)) return kExitBadInput;
    if (!json_to_stdout(a.report)) std::cout << "  wrote " << a.report << "\n";
  }
  return status;
}

}  // namespace

Command add_penetration_command(CLI::App& root) {
  auto args = std::make_shared<PenetrationArgs>();
  Command c;
  c.app = root.add_subcommand("penetration",
                              "Check penetrations and perforations between parts (thickness-aware); --fix removes them "
                              "(exit 1 when some remain)");
  c.app->add_option("deck", args->deck, "Input deck")->required()->check(CLI::ExistingFile);
  c.app->add_option("--format", args->format, "Input format (default: from extension or content)")->check(non_empty());
  c.app->add_option("--parts", args->parts,
                    "Check the nodes and edges of these parts (the selection language: \"part 3 4\", \"part \\\"RAIL\\\"\"; "
                    "default all)")
      ->check(non_empty());
  c.app->add_option("--against", args->against, "Against the shells of these parts (default all)")->check(non_empty());
  c.app->add_option("--exclude", args->exclude, "Never check these parts nor against them (rigid walls, dummies)")
      ->check(non_empty());
  c.app->add_option("--min-depth", args->min_depth,
                    "Report (and fix) only depths above this, in the deck's length unit (default 0)")
      ->check(finite_in(0.0, 1e12));
  c.app->add_flag("--within-part", args->within_part, "Also between shells of one part that are not neighbours");
  c.app->add_flag("--no-edges", args->no_edges, "Skip the edge-to-edge contacts");
  c.app->add_flag("--fix", args->fix,
                  "Remove what is found: perforations first, then penetrations, moving nodes with a smooth fall-off "
                  "(needs -o)");
  c.app->add_option("-o,--output", args->output,
                    "The fixed deck (with --fix): the deck's own format is written losslessly; another extension "
                    "exports")
      ->check(non_empty());
  std::vector<CLI::Option*> fix_only = {
      c.app->add_option("--lock", args->lock, "With --fix: hold these nodes where they are (rigid parts are held anyway)")
          ->check(non_empty()),
      c.app->add_option("--unlock", args->unlock, "With --fix: nodes of rigid parts that may move")->check(non_empty()),
      c.app->add_option("--margin", args->margin,
                        "Clearance beyond the contact distance (t + t') / 2, deck length unit (default 2 % of it)")
          ->check(finite_in(0.0, 1e12)),
      c.app->add_option("--fraction", args->fraction, "Share of each depth removed per iteration (default 1)")
          ->check(finite_in(0.0, 1.0, true)),
      c.app->add_option("--falloff", args->falloff,
                        "Radius of the smooth fall-off around pushed nodes, deck length unit (default 3 mean edges)")
          ->check(finite_in(0.0, 1e12)),
      c.app->add_option("--max-iterations", args->max_iterations, "Iteration limit (default 10)")
          ->check(whole_in(0, contact::kMaxFixIterations)),
      c.app->add_flag("--allow-worse", args->allow_worse,
                      "Let shells that passed the criteria fail (they are still reported; folds are always held back)"),
  };
  CLI::Option* json = add_json_option(c.app, args->report, "the report (settings, statistics, what was found, criteria)");
  c.app->add_option("--report", args->report, "The same as --json=FILE")->check(non_empty())->excludes(json);
  c.app->add_option("--preset", args->preset, "Criteria the fix must not make fail (crash, crash-openradioss)")
      ->check(non_empty());
  c.app->add_option("--target-size", args->target_size,
                    "Target element size for the criteria, deck length unit (default 5 mm in that unit)")
      ->check(finite_positive());
  c.app->add_option("--where", args->where, "Perforations and remaining items listed (default 5)")
      ->check(whole_in(0, 1'000'000));
  add_unit_option(c.app, args->unit);
  add_input_options(c.app);
  add_output_options(c.app);
  c.run = [args, fix_only] {
    std::string given;
    for (CLI::Option* o : fix_only)
      if (given.empty() && o->count() > 0) given = o->get_name();
    return run_penetration(*args, given);
  };
  return c;
}

}  // namespace mw::cli
