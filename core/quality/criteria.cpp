// Criterion table, the crash presets, and resolution of criteria per part.
#include "core/quality/criteria.h"

#include <cassert>
#include <cmath>
#include <unordered_map>

namespace mw::quality {

const CriterionInfo& criterion_info(Criterion c) {
  static constexpr CriterionInfo kInfo[kCriterionCount] = {
      {"warpage", Metric::kWarpage, kQuads, "warpage"},
      {"aspect_ratio", Metric::kAspectRatio, kAllShells, "aspect ratio"},
      {"min_angle_quad", Metric::kMinAngle, kQuads, "min angle (quad)"},
      {"max_angle_quad", Metric::kMaxAngle, kQuads, "max angle (quad)"},
      {"min_angle_tria", Metric::kMinAngle, kTrias, "min angle (tria)"},
      {"max_angle_tria", Metric::kMaxAngle, kTrias, "max angle (tria)"},
      {"skew", Metric::kSkew, kAllShells, "skew"},
      {"jacobian", Metric::kJacobian, kAllShells, "jacobian"},
      {"taper", Metric::kTaper, kQuads, "taper"},
      {"min_edge_length", Metric::kMinEdgeLength, kAllShells, "min edge length"},
      {"time_step", Metric::kTimeStep, kAllShells, "time step"},
      {"triangle_cluster", Metric::kTriangleNeighbours, kTrias, "triangle cluster"},
      {"orientation", Metric::kInconsistentEdges, kAllShells, "orientation"},
      {"degenerate", Metric::kCount, kAllShells, "degenerate"},
      {"verdict_aspect_ratio", Metric::kVerdictAspectRatio, kAllShells, "Verdict aspect ratio"},
      {"verdict_scaled_jacobian", Metric::kScaledJacobian, kAllShells, "Verdict scaled jacobian"},
      {"verdict_warpage", Metric::kVerdictWarpage, kQuads, "Verdict warpage"},
      {"verdict_skew", Metric::kVerdictSkew, kQuads, "Verdict skew"},
      {"midside_offset", Metric::kMidsideOffset, kAllShells, "mid-side offset"},
  };
  assert(static_cast<int>(c) < kCriterionCount);
  return kInfo[static_cast<int>(c)];
}

std::optional<Criterion> find_criterion(std::string_view key) {
  for (int k = 0; k < kCriterionCount; ++k)
    if (key == criterion_info(static_cast<Criterion>(k)).key) return static_cast<Criterion>(k);
  return std::nullopt;
}

bool higher_is_worse(Criterion c) {
  const Metric m = criterion_info(c).metric;
  return m == Metric::kCount ? true : metric_info(m).higher_is_worse;
}

namespace {

Threshold limits(std::uint8_t elements, double warning, double failure) {
  return Threshold{true, elements, warning, failure, false};
}

}  // namespace

CriteriaSet empty_criteria_set() {
  CriteriaSet s;
  for (int k = 0; k < kCriterionCount; ++k) s.thresholds[k].elements = criterion_info(static_cast<Criterion>(k)).default_elements;
  s[Criterion::kDegenerate] = limits(kAllShells, kNoThreshold, 0.0);
  return s;
}

// HyperMesh's default 2D criteria for crash meshes (warning / failure); the minimum edge length
// as factors of the target size. Each value's source is listed in docs/quality-metrics.md.
Criteria crash_preset(double target_size) {
  Criteria c;
  c.name = "crash";
  c.defaults = empty_criteria_set();
  CriteriaSet& s = c.defaults;
  s.target_size = target_size;
  s[Criterion::kWarpage] = limits(kQuads, 13.0, 15.0);
  s[Criterion::kAspectRatio] = limits(kAllShells, 4.4, 5.0);
  s[Criterion::kQuadMinAngle] = limits(kQuads, 46.0, 40.0);
  s[Criterion::kQuadMaxAngle] = limits(kQuads, 134.0, 140.0);
  s[Criterion::kTriaMinAngle] = limits(kTrias, 34.0, 30.0);
  s[Criterion::kTriaMaxAngle] = limits(kTrias, 112.0, 120.0);
  s[Criterion::kSkew] = limits(kAllShells, 34.0, 40.0);
  s[Criterion::kJacobian] = limits(kAllShells, 0.7, 0.6);
  s[Criterion::kTaper] = limits(kQuads, 0.5, 0.6);
  // 3.67 / 3.0 mm at the 5 mm default target: factors 0.734 and 0.6 (the "0.73" rounds
  // 0.734; 0.73 x 5 would give 3.65 mm).
  s[Criterion::kMinEdgeLength] = Threshold{true, kAllShells, 0.734, 0.6, true};
  // A triangle with two or more triangle edge neighbours is a cluster (paper, section 4.1).
  s[Criterion::kTriangleCluster] = limits(kTrias, kNoThreshold, 1.0);
  // Normals that flip across an edge: reported, the solver's contact treatment decides.
  s[Criterion::kOrientation] = limits(kAllShells, 0.0, kNoThreshold);
  // Second-order shells only (others have offset 0): a mid-side node more than a tenth of its
  // edge from the edge's midpoint fails, a twentieth warns. A circular edge has offset
  // tan(arc / 4) / 2, so 0.05 / 0.1 are edges turning by 23 / 46 degrees, coarser than any crash
  // mesh resolves a radius; a node slid a quarter of the edge makes the element singular.
  s[Criterion::kMidsideOffset] = limits(kAllShells, 0.05, 0.1);
  s.triangle_share = TriangleShareRule{true, 0.10, 0.15};
  return c;
}

std::optional<Criteria> preset_criteria(std::string_view name, double target_size) {
  if (name == "crash") return crash_preset(target_size);
  if (name == "crash-openradioss") {
    Criteria c = crash_preset(target_size);
    c.name = "crash-openradioss";
    c.defaults.triangle_share = TriangleShareRule{true, 0.05, 0.05};
    return c;
  }
  return std::nullopt;
}

void set_target_size(Criteria& criteria, double target_size) {
  assert(target_size > 0.0);
  criteria.defaults.target_size = target_size;
  for (PartCriteria& p : criteria.parts) p.set.target_size = target_size;
}

void scale_lengths(Criteria& criteria, double factor) {
  assert(factor > 0.0);
  auto scale_set = [factor](CriteriaSet& s) {
    s.target_size *= factor;
    Threshold& edge = s[Criterion::kMinEdgeLength];
    if (!edge.relative_to_target) {  // an absolute length; a relative one follows the target size
      edge.warning *= factor;
      edge.failure *= factor;
    }
  };
  scale_set(criteria.defaults);
  for (PartCriteria& p : criteria.parts) scale_set(p.set);
}

namespace {

ResolvedCriteria resolve_set(const CriteriaSet& s) {
  ResolvedCriteria r;
  for (int k = 0; k < kCriterionCount; ++k) {
    const Criterion c = static_cast<Criterion>(k);
    const Threshold& t = s.thresholds[k];
    ResolvedThreshold& o = r.thresholds[k];
    o.enabled = t.enabled;
    o.quads = (t.elements & kQuads) != 0;
    o.trias = (t.elements & kTrias) != 0;
    o.higher_is_worse = higher_is_worse(c);
    o.metric = criterion_info(c).metric;
    const double scale = t.relative_to_target ? s.target_size : 1.0;
    o.warning = t.warning * scale;
    o.failure = t.failure * scale;
  }
  r.triangle_share = s.triangle_share;
  r.wave_speed = wave_speed(s.material);
  r.target_size = s.target_size;
  return r;
}

}  // namespace

std::vector<ResolvedCriteria> resolve_criteria(const Criteria& criteria, const Model& model, Diagnostics* warnings) {
  std::vector<ResolvedCriteria> out(model.parts.size() + 1, resolve_set(criteria.defaults));
  std::unordered_map<Label, std::uint32_t> part_index;
  for (std::uint32_t p = 0; p < model.parts.size(); ++p) part_index.emplace(model.parts[p].label, p);
  for (const PartCriteria& pc : criteria.parts) {
    const ResolvedCriteria r = resolve_set(pc.set);
    for (Label l : pc.part_labels) {
      const auto it = part_index.find(l);
      if (it == part_index.end()) {
        if (warnings)
          warnings->push_back(Diagnostic{Severity::kWarning, criteria.name, 0, 0, "parts",
                                         "criteria for part " + std::to_string(l) + ", which the model does not have"});
        continue;
      }
      out[it->second] = r;
      if (pc.set.material_override) out[it->second].material_source = TimeStepMaterial::kCriteriaPart;
    }
  }
  // The deck's material is what the solver uses, so it wins over the criteria's fallback.
  const Materials& mats = model.materials;
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    const std::uint32_t m = model.parts[p].material_index;
    if (out[p].material_source == TimeStepMaterial::kCriteriaPart || !mats.elastic_complete(m)) continue;
    out[p].wave_speed = wave_speed(Material{mats.youngs_modulus[m], mats.density[m], mats.poisson_ratio[m]});
    out[p].material_source = TimeStepMaterial::kDeck;
  }
  return out;
}

const char* time_step_material_name(TimeStepMaterial m) {
  switch (m) {
    case TimeStepMaterial::kDeck: return "deck";
    case TimeStepMaterial::kCriteriaPart: return "criteria part";
    case TimeStepMaterial::kCriteria: return "criteria";
  }
  return "criteria";
}

}  // namespace mw::quality
