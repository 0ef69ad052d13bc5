// What a relaxation did, for the command line's --report, the editor's summary and the
// renderer's colour maps (paper, section 4.2 and Fig. 11: node displacement and distance to
// the originally modelled surface).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <vector>

#include "core/base/result.h"
#include "core/model/model.h"
#include "core/quality/criteria.h"
#include "core/relax/distance.h"
#include "core/relax/relax.h"

namespace mw::relax {

// One entry per model node: what the colour maps show.
struct NodeFields {
  std::vector<double> displacement;  // |new - old| (model length unit); 0 where nothing moved
  std::vector<double> distance;      // new position to the original surface; 0 where nothing moved
};

// Fields of `result` applied to `before` (the model relax() read, not yet changed). Distances
// are exact point-to-surface distances through `original` (built from `before`), each query
// bounded by the node's displacement (its old position lies on the original surface).
NodeFields node_fields(const SurfaceDistance& original, const Model& before, const RelaxResult& result);

struct Deviation {
  std::size_t moved = 0;
  double max_distance = 0, mean_distance = 0;          // over the moved nodes
  double max_displacement = 0, mean_displacement = 0;  // over the moved nodes
  std::uint32_t max_distance_node = kNoIndex, max_displacement_node = kNoIndex;
};
Deviation summarize(const NodeFields& fields, const RelaxResult& result);

// Criteria failures from the quality module (issue #3), filled by the caller where available.
struct CriteriaCounts {
  bool available = false;
  std::size_t failures = 0;  // shells failing at least one criterion
  std::size_t warnings = 0;  // shells with a warning and no failure
  std::string preset;        // e.g. "crash"
};

// Counts of the quality module's evaluation of `model` under `criteria` (crash preset by
// default) at its current positions. `topo` built from the model. Not thread-safe with
// respect to the model (reads it).
CriteriaCounts criteria_counts(const Model& model, const Topology& topo, const quality::Criteria& criteria);

// Shells that passed every criterion before and fail one after (matched by shell label, so
// `after` may be the written deck read back, in any format): how many, and the first few with
// the criteria they newly fail (criterion_bit() masks).
struct NewlyFailing {
  std::size_t count = 0;
  std::vector<std::pair<Label, std::uint32_t>> first;  // shell label, criteria newly failed
};
NewlyFailing newly_failing(const Model& before, const Topology& before_topo, const Model& after,
                           const Topology& after_topo, const quality::Criteria& criteria, std::size_t keep = 10);
// The guard's last step, on the deck as written: coordinates rounded to the deck's field width
// (8 columns in small-field Nastran) can fail a shell that the positions in memory passed.
// Takes every node of the shells in `newly` (all of them: call newly_failing with keep = all)
// out of `result`, so it stays at its input position, whose card is written unchanged; returns
// how many nodes. Repeated until nothing newly fails, this ends: a shell whose nodes are all
// back is its input shell, which passed.
std::size_t restore_newly_failing(const Model& before, const NewlyFailing& newly, RelaxResult& result);

// "skew, jacobian": the criteria of a mask, for messages.
std::string criteria_names(std::uint32_t mask);

struct ReportInput {
  const Model& before;
  const RelaxParams& params;
  const RelaxResult& result;
  const NodeFields& fields;
  CriteriaCounts quality_before = {};
  CriteriaCounts quality_after = {};
  bool per_node = true;  // list every moved node (label, displacement, distance)
  const NewlyFailing* newly_failing = nullptr;  // when known: listed under criteria.newly_failing
  std::size_t restored_after_rounding = 0;      // nodes put back where the written deck's rounding failed a shell
};

// The --report JSON: settings, statistics, deviation summary, criteria before/after and,
// optionally, one record per moved node. Labels are deck labels.
nlohmann::json report_json(const ReportInput& in);

}  // namespace mw::relax
