// Report fields and JSON of a relaxation.
#include "core/relax/report.h"

#include <unordered_map>

#include <cmath>

#include "core/quality/evaluator.h"

namespace mw::relax {

NodeFields node_fields(const SurfaceDistance& original, const Model& before, const RelaxResult& result) {
  const std::size_t count = before.nodes.size();
  NodeFields f;
  f.displacement.assign(count, 0.0);
  f.distance.assign(count, 0.0);
  const std::size_t moved = result.nodes.size();
  std::vector<Vec3> points(moved);
  std::vector<double> radius(moved), dist(moved);
  for (std::size_t k = 0; k < moved; ++k) {
    const std::uint32_t i = result.nodes[k];
    points[k] = {result.x[k], result.y[k], result.z[k]};
    radius[k] = norm(points[k] - Vec3{before.nodes.x[i], before.nodes.y[i], before.nodes.z[i]});
    f.displacement[i] = radius[k];
  }
  original.distances(points, radius, dist);
  for (std::size_t k = 0; k < moved; ++k) f.distance[result.nodes[k]] = dist[k];
  return f;
}

Deviation summarize(const NodeFields& fields, const RelaxResult& result) {
  Deviation d;
  d.moved = result.nodes.size();
  for (std::uint32_t i : result.nodes) {
    d.mean_distance += fields.distance[i];
    d.mean_displacement += fields.displacement[i];
    if (d.max_distance_node == kNoIndex || fields.distance[i] > d.max_distance) {
      d.max_distance = fields.distance[i];
      d.max_distance_node = i;
    }
    if (d.max_displacement_node == kNoIndex || fields.displacement[i] > d.max_displacement) {
      d.max_displacement = fields.displacement[i];
      d.max_displacement_node = i;
    }
  }
  if (d.moved > 0) {
    d.mean_distance /= static_cast<double>(d.moved);
    d.mean_displacement /= static_cast<double>(d.moved);
  }
  return d;
}

CriteriaCounts criteria_counts(const Model& model, const Topology& topo, const quality::Criteria& criteria) {
  quality::QualityEvaluator evaluator;
  evaluator.evaluate(model, topo, criteria);
  const quality::PartSummary& total = evaluator.total();
  return {.available = true, .failures = total.failed, .warnings = total.warned, .preset = criteria.name};
}

NewlyFailing newly_failing(const Model& before, const Topology& before_topo, const Model& after,
                           const Topology& after_topo, const quality::Criteria& criteria, std::size_t keep) {
  quality::QualityEvaluator eb, ea;
  eb.evaluate(before, before_topo, criteria);
  ea.evaluate(after, after_topo, criteria);
  std::unordered_map<Label, std::uint32_t> failed_before;
  failed_before.reserve(before.shells.size());
  for (std::size_t s = 0; s < before.shells.size(); ++s) failed_before[before.shells.label[s]] = eb.failed()[s];
  NewlyFailing out;
  for (std::size_t s = 0; s < after.shells.size(); ++s) {
    const std::uint32_t now = ea.failed()[s];
    if (now == 0) continue;
    const auto it = failed_before.find(after.shells.label[s]);
    if (it == failed_before.end() || it->second != 0) continue;  // new shell, or failing already
    ++out.count;
    if (out.first.size() < keep) out.first.emplace_back(after.shells.label[s], now);
  }
  return out;
}

std::size_t restore_newly_failing(const Model& before, const NewlyFailing& newly, RelaxResult& result) {
  std::unordered_map<Label, std::uint32_t> shell_of;
  shell_of.reserve(before.shells.size());
  for (std::size_t s = 0; s < before.shells.size(); ++s) shell_of.emplace(before.shells.label[s], static_cast<std::uint32_t>(s));
  std::vector<std::uint8_t> restore(before.nodes.size(), 0);
  for (const auto& entry : newly.first) {
    const auto it = shell_of.find(entry.first);
    if (it == shell_of.end()) continue;
    for (std::uint32_t i : before.shells.nodes[it->second])
      if (i < restore.size()) restore[i] = 1;
  }
  std::size_t kept = 0, restored = 0;
  for (std::size_t k = 0; k < result.nodes.size(); ++k) {
    if (restore[result.nodes[k]]) {
      ++restored;
      continue;
    }
    result.nodes[kept] = result.nodes[k];
    result.x[kept] = result.x[k];
    result.y[kept] = result.y[k];
    result.z[kept] = result.z[k];
    ++kept;
  }
  result.nodes.resize(kept);
  result.x.resize(kept);
  result.y.resize(kept);
  result.z.resize(kept);
  return restored;
}

std::string criteria_names(std::uint32_t mask) {
  std::string s;
  for (int k = 0; k < quality::kCriterionCount; ++k)
    if (mask & quality::criterion_bit(static_cast<quality::Criterion>(k)))
      s += (s.empty() ? "" : ", ") + std::string(quality::criterion_info(static_cast<quality::Criterion>(k)).label);
  return s;
}

namespace {

nlohmann::json label_or_null(const Model& m, std::uint32_t i) {
  return i == kNoIndex ? nlohmann::json(nullptr) : nlohmann::json(m.nodes.label[i]);
}

nlohmann::json criteria_json(const CriteriaCounts& c) {
  if (!c.available) return nullptr;
  return {{"preset", c.preset}, {"failed_shells", c.failures}, {"warned_shells", c.warnings}};
}

}  // namespace

nlohmann::json report_json(const ReportInput& in) {
  const RelaxStats& s = in.result.stats;
  const Deviation d = summarize(in.fields, in.result);
  nlohmann::json j;
  j["settings"] = {
      {"method", in.params.method == Method::kHierarchical ? "hierarchical" : "full"},
      {"crease_angle_deg", in.params.features.crease_angle_deg},
      {"corner_angle_deg", in.params.features.corner_angle_deg},
      {"max_iterations", in.params.max_iterations},
      {"tolerance", in.params.tolerance},
      {"time_step", in.params.time_step},
      {"damping", in.params.damping},
      {"min_corner_sine", in.params.min_corner_sine},
      {"restricted", !in.params.movable.empty()},
      {"move_cap", in.params.move_cap},
      {"polish_cap", in.params.polish_cap},
      {"guard", in.params.guard},
      {"guard_holds_passing", in.params.guard_holds_passing},
      {"guard_ignores_part_wide_failures", in.params.guard_ignores_part_wide_failures},
      {"relax_coarse_parts", in.params.relax_coarse_parts},
  };
  j["statistics"] = {
      {"converged", s.converged},
      {"cancelled", s.cancelled},
      {"iterations", s.iterations},
      {"last_max_move", s.last_max_move},
      {"node_updates", s.node_updates},
      {"inversions_prevented", s.inversions_prevented},
      {"seconds", s.seconds},
      {"seconds_per_iteration", s.seconds_per_iteration},
      {"seed", label_or_null(in.before, s.seed)},
      {"restored_after_rounding", in.restored_after_rounding},
  };
  // Parts held fixed as too coarse to fit a surface to (RelaxParams::relax_coarse_parts).
  nlohmann::json coarse = nlohmann::json::array();
  for (std::uint32_t p : s.coarse_parts_held)
    if (p < in.before.parts.size()) coarse.push_back({{"part", in.before.parts[p].label}, {"title", in.before.parts[p].title}});
  j["coarse_parts_held"] = std::move(coarse);
  j["nodes"] = {
      {"movable", s.movable_nodes}, {"surface", s.surface_nodes}, {"line", s.line_nodes},
      {"corner", s.corner_nodes},   {"moved", d.moved},           {"feature_edges", s.feature_edges},
  };
  j["deviation"] = {
      {"max_distance", d.max_distance},
      {"max_distance_node", label_or_null(in.before, d.max_distance_node)},
      {"mean_distance", d.mean_distance},
      {"max_displacement", d.max_displacement},
      {"max_displacement_node", label_or_null(in.before, d.max_displacement_node)},
      {"mean_displacement", d.mean_displacement},
      {"max_feature_drift", s.max_feature_drift},
      // The largest move over the node's mean input edge, and its bound (null: no move cap).
      {"max_move_ratio", s.max_move_ratio},
      {"max_move_ratio_node", label_or_null(in.before, s.max_move_ratio_node)},
      {"move_ratio_bound", in.params.move_cap > 0 ? nlohmann::json(in.params.move_cap * in.params.polish_cap) : nlohmann::json(nullptr)},
  };
  j["criteria"] = {{"before", criteria_json(in.quality_before)}, {"after", criteria_json(in.quality_after)}};
  if (in.newly_failing) {
    nlohmann::json shells = nlohmann::json::array();
    for (const auto& [label, mask] : in.newly_failing->first)
      shells.push_back({{"shell", label}, {"criteria", criteria_names(mask)}});
    j["criteria"]["newly_failing"] = {{"count", in.newly_failing->count}, {"first", shells}};
  }
  if (in.per_node) {
    nlohmann::json nodes = nlohmann::json::array();
    for (std::uint32_t i : in.result.nodes)
      nodes.push_back({{"label", in.before.nodes.label[i]},
                       {"displacement", in.fields.displacement[i]},
                       {"distance", in.fields.distance[i]}});
    j["per_node"] = std::move(nodes);
  }
  return j;
}

}  // namespace mw::relax
