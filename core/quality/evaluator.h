// Evaluation of the criteria on every shell, with summaries per part and for the model, and
// incremental re-evaluation while nodes move (paper, section 4.1: erroneous elements flagged
// during the drag).
//
// Summaries are kept in a hierarchy over the shells sorted by part: blocks of kBlockShells
// shells, groups of kGroupBlocks blocks, parts, the model. Re-evaluating a shell refreshes its
// block, the block's group, the group's part and the total, so an update costs the changed shells
// plus a few hundred entries per level, never a pass over the model.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/model/model.h"
#include "core/quality/criteria.h"
#include "core/quality/metrics.h"
#include "core/quality/midside_metric.h"
#include "core/quality/quality_flags.h"
#include "core/topology/topology.h"

namespace mw::quality {

struct CriterionSummary {
  std::uint32_t failures = 0;  // shells failing this criterion
  std::uint32_t warnings = 0;  // shells at warning level for it (not failing it)
  double worst = std::numeric_limits<double>::quiet_NaN();  // worst metric value among the shells it applies to
  std::uint32_t worst_shell = kNoIndex;                      // the shell with that value
};

struct PartSummary {
  std::uint32_t part = kNoIndex;  // part index; kNoIndex for the model total and for shells without a valid part
  std::uint32_t shells = 0, quads = 0, trias = 0;  // deleted shells are not counted
  std::uint32_t failed = 0, warned = 0;            // shells whose status is failure / warning
  std::array<CriterionSummary, kCriterionCount> criteria{};
  double triangle_share = 0.0;                  // trias / shells
  ElementStatus share_status = ElementStatus::kOk;  // against the part's triangle-share rule
};

// Adds `from`'s counts to `into` and keeps the worse of their worst values per criterion and of
// their triangle-share states (the model total and report totals over parts). triangle_share
// is left to the caller (trias / shells of the sum).
void accumulate(PartSummary& into, const PartSummary& from);

struct UpdateStats {
  std::size_t shells = 0;  // shells re-evaluated
  bool full = false;       // true when the update fell back to a full evaluation
};

// Owns the metrics, per-shell results and summaries of one model. Not thread-safe: one caller at
// a time (the methods use TBB inside).
class QualityEvaluator {
 public:
  static constexpr std::uint32_t kBlockShells = 64;
  static constexpr std::uint32_t kGroupBlocks = 64;

  QualityEvaluator() = default;
  // Not copyable: the per-shell criteria tests hold pointers into this evaluator's metric arrays,
  // so a member-wise copy would judge its shells by the source's values. Nothing needs a copy
  // (evaluate() again). Moves are safe: a moved std::vector hands over its buffer, so the
  // pointers move with it. A moved-from evaluator is only to be evaluated again or destroyed.
  QualityEvaluator(const QualityEvaluator&) = delete;
  QualityEvaluator& operator=(const QualityEvaluator&) = delete;
  QualityEvaluator(QualityEvaluator&&) noexcept = default;
  QualityEvaluator& operator=(QualityEvaluator&&) noexcept = default;

  // Full evaluation: every metric, every criterion, every summary. `topology` supplies triangle
  // clusters, orientation and node -> shell adjacency for update(); an unbuilt topology (no
  // shell_edges) leaves clusters and orientation unchecked (topology_checked() is false).
  // Part labels in `criteria` that the model lacks are reported in `warnings` (may be null).
  void evaluate(const Model& model, const Topology& topology, const Criteria& criteria, Diagnostics* warnings = nullptr);

  // Re-evaluates the shells that use any node in `changed_nodes` (after their positions moved)
  // and brings every summary up to date. Preconditions: evaluate() ran on this model, whose
  // topology is unchanged since (same Model::versions().topology) and given again here; node
  // indices < node count. Without topology.node_shells it falls back to a full evaluation.
  UpdateStats update(const Model& model, const Topology& topology, std::span<const std::uint32_t> changed_nodes);
  // Both with the node positions read from `positions` (node count entries each) instead of
  // model.nodes: candidate positions (relax's acceptance guard) are judged without a copy of the
  // model. Same results as a model holding those positions. positions_version() is then the
  // model's (the spans carry no version); the spans are read during the call only.
  void evaluate(const Model& model, NodePositions positions, const Topology& topology, const Criteria& criteria,
                Diagnostics* warnings = nullptr);
  UpdateStats update(const Model& model, NodePositions positions, const Topology& topology,
                     std::span<const std::uint32_t> changed_nodes);
  // Same for an explicit list of shells (indices < shell count; duplicates allowed).
  UpdateStats update_shells(const Model& model, std::span<const std::uint32_t> shells);

  // Per-shell metrics as stored: float, within the float tolerance of the double values (metrics.h,
  // FloatMetricArrays). Criteria test these values, so a status always matches the value shown.
  const FloatMetricArrays& metrics() const { return metrics_; }
  // The options the metrics were computed with (for full-precision recomputation, e.g. the CSV).
  const MetricOptions& metric_options() const { return metric_options_; }
  std::span<const std::uint32_t> failed() const { return failed_; }   // per shell, criterion_bit() mask
  std::span<const std::uint32_t> warned() const { return warned_; }   // per shell; bits not also in failed()
  std::span<const ElementStatus> status() const { return status_; }  // per shell
  const PartSummary& total() const { return total_; }
  // One entry per part index, then one for shells without a valid part (size parts + 1).
  std::span<const PartSummary> parts() const { return part_summary_; }
  const std::vector<ResolvedCriteria>& resolved() const { return resolved_; }
  bool topology_checked() const { return topology_checked_; }
  // Model::versions().positions when the results were last brought up to date (evaluate or
  // update): derived views (glyphs, GPU buffers) compare it with their own stamp.
  std::uint64_t positions_version() const { return positions_version_; }
  // True when a shell fails a criterion or a part fails its triangle-share rule.
  bool any_failure() const;

 private:
  struct Level {  // one summary row per criterion plus shell counts, for a block or a group
    std::array<CriterionSummary, kCriterionCount> criteria{};
    std::uint32_t failed = 0, warned = 0;
  };

  // An enabled criterion of a part, ready for the per-shell test.
  struct ActiveCriterion {
    std::uint32_t bit = 0;
    std::uint8_t index = 0;
    std::uint8_t types = 0;  // 1 quads, 2 triangles
    bool degenerate = false;  // tests the shape bit, not a value
    bool higher = true;
    const float* values = nullptr;  // the metric's array in metrics_ (why the class is not copyable)
    double warning = 0.0, failure = 0.0;
  };

  // One per-shell test of an ActiveCriterion with a metric: "sign v > threshold" on the stored
  // float v, with the thresholds multiplied by `sign` and rounded down to float (the same verdict
  // as the comparison with the double threshold).
  struct ShellTest {
    const float* values = nullptr;  // into metrics_, as ActiveCriterion::values
    float sign = 1.0f;  // +1 higher is worse, -1 lower is worse
    float failure = 0.0f, warning = 0.0f;
    std::uint32_t bit = 0;
  };

  void build_order(const Model& model);
  void build_active();
  void evaluate_shell(const Model& model, std::uint32_t shell);
  void evaluate_shells(const Model& model, std::span<const std::uint32_t> shells);
  void refresh_block(std::uint32_t block);
  // After re-evaluating `listed` (the block's shells in the update list, increasing), brings the
  // block's worst values up to date, reading only those shells where the block's shells are
  // consecutive, of one type, and its worst shell did not get better; else as refresh_block().
  // Counts are not touched. Returns the bits of the criteria whose worst changed.
  std::uint32_t update_block_worst(std::uint32_t block, std::span<const std::uint32_t> listed);
  void refresh_group(std::uint32_t group);
  void refresh_group_worst(std::uint32_t group, std::uint32_t criteria);  // worst values of those criterion bits
  void refresh_part(std::uint32_t bucket);
  void refresh_total();
  void refresh_all(const Model& model);
  std::uint32_t bucket_of(const Model& model, std::uint32_t shell) const;
  UpdateStats update_list(const Model& model, NodePositions positions, std::span<const std::uint32_t> shells);

  MetricOptions metric_options_;
  std::vector<double> part_wave_speed_;
  std::vector<ResolvedCriteria> resolved_;
  std::vector<ActiveCriterion> active_;       // per bucket, the enabled criteria
  std::vector<std::uint32_t> active_begin_;   // bucket -> first entry (buckets + 1 entries)
  std::vector<ShellTest> tests_;               // per (bucket, type): the metric tests
  std::vector<std::uint32_t> tests_begin_;     // 2 bucket + triangle -> first test (2 buckets + 1 entries)
  std::vector<std::uint32_t> degenerate_bit_;  // 2 bucket + triangle -> the degenerate criterion's bit or 0
  FloatMetricArrays metrics_;
  std::vector<std::uint32_t> failed_, warned_;
  std::vector<ElementStatus> status_;
  std::vector<std::uint8_t> counted_;         // 1 when the shell counts (not deleted)
  std::vector<std::uint8_t> shape_triangle_;  // 1 for triangles

  // Shells in part order and the hierarchy over it.
  std::vector<std::uint32_t> order_;          // position -> shell
  std::vector<std::uint32_t> block_of_shell_; // shell -> block
  std::vector<std::uint32_t> block_begin_;    // block -> first position (blocks + 1 entries)
  std::vector<std::uint32_t> block_group_;    // block -> group
  std::vector<std::uint8_t> block_uniform_;   // block -> 1 (2) when its shells are consecutive live quads (triangles), else 0
  std::vector<std::uint32_t> group_begin_;    // group -> first block (groups + 1 entries)
  std::vector<std::uint32_t> group_bucket_;   // group -> part bucket
  std::vector<std::uint32_t> bucket_group_begin_;  // bucket -> first group (buckets + 1 entries)
  std::vector<Level> blocks_, groups_;
  std::vector<PartSummary> part_summary_;
  PartSummary total_;

  void mark(std::uint32_t shell);
  void take_marked(std::vector<std::uint32_t>& out);
  std::vector<std::uint64_t> marked_;  // one bit per shell: to be re-evaluated
  std::uint32_t marked_min_ = 0, marked_max_ = 0;  // range of words with bits set
  std::vector<std::uint32_t> scratch_shells_, dirty_blocks_, dirty_groups_, dirty_buckets_;
  std::vector<std::uint32_t> old_failed_, old_warned_;  // per update-list position: the masks before it
  std::vector<std::uint32_t> dirty_first_, dirty_count_, dirty_worst_;  // per dirty block: its list run, criteria whose worst changed
  std::vector<std::uint32_t> block_dirty_;  // block -> 1 + its index in dirty_blocks_, 0 when clean
  std::vector<std::uint32_t> group_worst_;  // group -> criterion bits whose worst is to be refreshed
  std::vector<std::uint8_t> group_dirty_, bucket_dirty_;
  MidsideShells midside_shells_;  // mid-side node -> shells; empty for first-order models
  std::uint64_t topology_version_ = 0;
  std::uint64_t positions_version_ = 0;
  bool topology_checked_ = false;
};

// Triangle clusters and orientation from the topology: per shell, the number of triangles that
// share an edge with it (written for triangles; quads get 0) and the number of its edges listed in
// topology.inconsistent_edges. Spans sized to the shell count. Returns false (and writes zeros)
// when the topology is not built for this model (shell_edges.size() != shell count).
bool compute_topology_metrics(const Model& model, const Topology& topology, std::span<float> triangle_neighbours,
                              std::span<float> inconsistent_edges);

}  // namespace mw::quality
