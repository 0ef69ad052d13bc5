// Quality reports for people and tools: summary tables per criterion and per part, the worst
// elements, a JSON report and a CSV of every metric per element (what `meshwright check` prints
// and writes). Labels are deck labels; values in the model's units (angles in degrees).
#pragma once

#include <cstdint>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "core/model/model.h"
#include "core/quality/evaluator.h"

namespace mw::quality {

struct CheckReport {
  std::string criteria_name;
  double target_size = 0.0;          // of the default criteria
  bool topology_checked = false;
  PartSummary total;                 // over the parts in the report
  std::vector<PartSummary> parts;    // the parts in the report (index order)
  std::vector<std::uint32_t> worst;  // shell indices, worst first
  bool failed = false;               // a shell fails or a part fails its triangle-share rule
};

// Builds the report of an evaluated model over the parts with these indices (empty: every part
// and the shells without a valid part). Worst elements: failures before warnings, then more
// failed criteria, more warnings, the larger relative excess over a failure threshold, the lower
// shell index. At most `worst_count` of them; only shells with a warning or failure are listed.
CheckReport make_report(const Model& model, const QualityEvaluator& evaluator, const std::string& criteria_name,
                        std::span<const std::uint32_t> part_indices, std::size_t worst_count);

// The tables and the worst-element list as text.
void write_report_text(std::ostream& out, const Model& model, const QualityEvaluator& evaluator, const CheckReport& report);
// The report as JSON (summary per criterion for the model and each part, worst elements).
std::string report_json(const Model& model, const QualityEvaluator& evaluator, const CheckReport& report);
// One CSV row per shell of the listed parts (empty: all): label, type, part label, status, the
// failed and warned criteria, every metric (17 significant digits; midside_offset only for decks with
// mid-side nodes, empty for first-order shells), the diagonal that bends most (n1-n3 or
// n2-n4 in the deck card's node order; empty for triangles), whether the shell is degenerate.
void write_metrics_csv(std::ostream& out, const Model& model, const QualityEvaluator& evaluator,
                       std::span<const std::uint32_t> part_indices);

}  // namespace mw::quality
