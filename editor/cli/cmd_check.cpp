// `meshwright check DECK`: element quality against crash criteria (a preset or a criteria file):
// a table per criterion and per part, the worst elements, optional JSON report and per-element
// metrics CSV. Exit 0 when nothing fails, 1 when a shell or a part's triangle share fails, 2 on
// bad input.
#include <charconv>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/quality/report.h"
#include "editor/cli/cli_json.h"
#include "core/edit/document.h"
#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"

namespace mw::cli {

namespace {

struct CheckArgs {
  std::string deck, format, preset, criteria_file, parts, json_file, csv_file, unit;
  double target_size = 0.0;
  std::size_t worst = 10;
};

// "10,12,20-25" -> labels; false on a malformed list.
bool parse_labels(const std::string& text, std::vector<Label>& out) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find(',', pos);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(pos, end - pos);
    const std::size_t dash = item.find('-', 1);
    Label a = 0, b = 0;
    const std::string first = item.substr(0, dash), second = dash == std::string::npos ? first : item.substr(dash + 1);
    auto ra = std::from_chars(first.data(), first.data() + first.size(), a);
    auto rb = std::from_chars(second.data(), second.data() + second.size(), b);
    if (first.empty() || ra.ec != std::errc() || ra.ptr != first.data() + first.size() || rb.ec != std::errc() ||
        rb.ptr != second.data() + second.size() || b < a || b - a > 10'000'000)
      return false;
    for (Label l = a; l <= b; ++l) out.push_back(l);
    pos = end + 1;
  }
  return !out.empty();
}

// The report with the length unit and target size it was judged with.
nlohmann::ordered_json with_units(const std::string& report_text, const DeckUnits& units,
                                  const quality::Criteria& criteria) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(report_text);
  j["units"] = units_json(units, criteria.defaults.target_size);
  return j;
}

int run_check(const CheckArgs& a) {
  reserve_stdout_for_json(a.json_file);
  // Criteria first: a bad criteria file is reported before a long deck load.
  if (!distinct_outputs({{"--json", json_to_stdout(a.json_file) ? std::string() : a.json_file},
                         {"--metrics-csv", a.csv_file}}))
    return kExitBadInput;
  std::optional<quality::Criteria> loaded = criteria_from_args(a.preset, a.criteria_file, a.target_size);
  if (!loaded) return kExitBadInput;
  quality::Criteria criteria = std::move(*loaded);

  std::optional<edit::Document> doc = open_document(a.deck, a.format);
  if (!doc) return kExitBadInput;
  print_warnings(doc->deck().warnings);
  const Model& model = doc->model();
  // The preset's lengths are in mm: scaled to the deck's unit (stated, inferred or --unit).
  const DeckUnits units = apply_units(model, a.unit, a.criteria_file.empty(), a.target_size, criteria);

  std::vector<std::uint32_t> part_indices;
  if (!a.parts.empty()) {
    std::vector<Label> labels;
    if (!parse_labels(a.parts, labels)) {
      std::cerr << "meshwright: error: --part: expected part labels like 10,12,20-25, got '" << a.parts << "'\n";
      return kExitBadInput;
    }
    for (Label l : labels) {
      const std::uint32_t p = model.find_part(l);
      if (p == kNoIndex) {
        std::cerr << "meshwright: error: --part: the deck has no part " << l << "\n";
        return kExitBadInput;
      }
      part_indices.push_back(p);
    }
  }

  const quality::QualityEvaluator& evaluator = doc->quality(criteria);
  print_warnings(doc->quality_warnings());
  const quality::CheckReport report = quality::make_report(model, evaluator, criteria.name, part_indices, a.worst);

  std::cout << a.deck << "\n" << units_line(units, criteria.defaults.target_size) << "\n";
  quality::write_report_text(std::cout, model, evaluator, report);

  // Reports are built in memory and written atomically (never a truncated report), under the
  // rules of every output: not over the deck read, a device or a read-only file.
  const io::WritePolicy policy = output_policy({&doc->deck()}, {a.criteria_file});
  if (!a.json_file.empty() && !emit_json(a.json_file, with_units(quality::report_json(model, evaluator, report), units, criteria), policy))
    return kExitBadInput;
  if (!a.csv_file.empty()) {
    std::ostringstream out;
    quality::write_metrics_csv(out, model, evaluator, part_indices);
    if (!write_output(a.csv_file, out.str(), policy)) return kExitBadInput;
  }
  return report.failed ? kExitProblem : kExitOk;
}

}  // namespace

Command add_check_command(CLI::App& root) {
  auto args = std::make_shared<CheckArgs>();
  Command c;
  c.app = root.add_subcommand("check", "Check element quality against crash criteria (exit 1 when something fails)");
  c.app->add_option("deck", args->deck, "Input deck")->required()->check(CLI::ExistingFile);
  c.app->add_option("--format", args->format, "Input format (default: from extension or content)")->check(non_empty());
  auto* preset = c.app->add_option("--preset", args->preset, "Built-in criteria: crash (default), crash-openradioss")
                     ->check(non_empty());
  c.app->add_option("--criteria", args->criteria_file, "Criteria file (JSON, see docs/quality-metrics.md)")
      ->check(CLI::ExistingFile)
      ->excludes(preset);
  c.app->add_option("--target-size", args->target_size, "Target element size in the deck's length unit (default 5 mm in that unit)")
      ->check(finite_positive());
  c.app->add_option("--part", args->parts, "Check only these part labels, e.g. 10,12,20-25")->check(non_empty());
  add_json_option(c.app, args->json_file, "the report");
  c.app->add_option("--metrics-csv", args->csv_file, "Write every metric of every element to this CSV file")
      ->check(non_empty());
  c.app->add_option("--worst", args->worst, "List the N worst elements (default 10)")->check(whole_in(0, 1'000'000));
  add_unit_option(c.app, args->unit);
  add_input_options(c.app);
  add_output_options(c.app);
  c.run = [args] { return run_check(*args); };
  return c;
}

}  // namespace mw::cli
