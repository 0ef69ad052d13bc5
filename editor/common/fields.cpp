#include "editor/common/fields.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>

#include "core/model/compare.h"
#include "core/contact/penetration_fix.h"
#include "core/relax/distance.h"
#include "core/select/selection.h"

namespace mw::fields {

std::optional<FieldName> parse_field_name(std::string_view name) {
  if (name == "part") return FieldName{FieldKind::kPart};
  if (name == "quality") return FieldName{FieldKind::kQuality};
  if (name == "thickness") return FieldName{FieldKind::kThickness};
  if (name == "displacement") return FieldName{FieldKind::kDisplacement};
  if (name == "distance") return FieldName{FieldKind::kDistance};
  if (name == "part-distance") return FieldName{FieldKind::kPartDistance};
  if (name == "penetration") return FieldName{FieldKind::kPenetration};
  for (int k = 0; k < quality::kMetricCount; ++k)
    if (name == quality::metric_info(quality::Metric(k)).key) return FieldName{FieldKind::kMetric, quality::Metric(k)};
  return std::nullopt;
}

std::string field_names_help() {
  std::string s = "part, quality, thickness, distance, displacement, part-distance, penetration or a metric (";
  for (int k = 0; k < quality::kMetricCount; ++k) s += std::string(k ? ", " : "") + quality::metric_info(quality::Metric(k)).key;
  return s + ")";
}

bool needs_reference(FieldKind kind) { return kind == FieldKind::kDisplacement || kind == FieldKind::kDistance; }

bool needs_quality(FieldKind kind) { return kind == FieldKind::kQuality || kind == FieldKind::kMetric; }

engine::FieldLocation location_of(FieldKind kind) {
  switch (kind) {
    case FieldKind::kPart: return engine::FieldLocation::kNone;
    case FieldKind::kDisplacement:
    case FieldKind::kDistance:
    case FieldKind::kPartDistance:
    case FieldKind::kPenetration: return engine::FieldLocation::kNode;
    default: return engine::FieldLocation::kShell;
  }
}

std::string length_label(const DeckUnits& units, const char* power) {
  if (units.source == UnitSource::kNone) return std::string(" [model length") + power + "]";
  std::string label = std::string(" [") + unit_name(units.length) + power;
  if (units.source == UnitSource::kInferred) label += ", inferred";
  return label + "]";
}

namespace {

// The unit of a metric (quality::MetricInfo::unit) as its legend shows it.
std::string metric_unit_label(const char* unit, const DeckUnits& units) {
  const std::string u = unit;
  if (u == "deg") return " [deg]";
  if (u == "length") return length_label(units);
  if (u == "length^2") return length_label(units, "^2");
  if (u == "s") return " [s]";
  return "";
}

// The default range: min .. max of the finite values (engine::finite_range).
void set_value_range(ScalarField& f) {
  const engine::ValueRange r = engine::finite_range(f.values);
  f.lo = r.lo, f.hi = r.hi;
}

ScalarField titled(FieldKind kind, engine::FieldLocation location, const std::string& name, std::string unit) {
  ScalarField f;
  f.kind = kind;
  f.location = location;
  f.unit = std::move(unit);
  f.title = name + f.unit;
  return f;
}

}  // namespace

ScalarField quality_field(const quality::QualityEvaluator& q, const std::string& criteria_name) {
  ScalarField f = titled(FieldKind::kQuality, engine::FieldLocation::kShell, "quality (" + criteria_name + "), shells", "");
  f.values.reserve(q.status().size());
  for (quality::ElementStatus s : q.status()) f.values.push_back(float(s));
  f.map = engine::ColorMap::kTraffic;
  f.map_fixed = true;
  f.lo = 0, f.hi = 2;
  f.classes = engine::quality_classes(q.status(), f.map);
  return f;
}

ScalarField metric_field(const quality::QualityEvaluator& q, quality::Metric metric, const DeckUnits& units) {
  const quality::MetricInfo& info = quality::metric_info(metric);
  ScalarField f = titled(FieldKind::kMetric, engine::FieldLocation::kShell, info.key, metric_unit_label(info.unit, units));
  const quality::FloatMetricArrays& metrics = q.metrics();
  const std::size_t shells = q.status().size();
  f.values.resize(shells);
  for (std::size_t e = 0; e < shells; ++e) f.values[e] = float(metrics.value(metric, e));
  f.low_is_worse = !info.higher_is_worse;
  set_value_range(f);
  return f;
}

ScalarField thickness_field(const Model& model, const DeckUnits& units) {
  ScalarField f = titled(FieldKind::kThickness, engine::FieldLocation::kShell, "thickness", length_label(units));
  f.undefined_label = "no thickness";
  f.values.resize(model.shells.size());
  const auto& t = model.shells.thickness;
  for (std::size_t e = 0; e < model.shells.size(); ++e) {
    double v = e < t.size() && std::isfinite(t[e][0]) ? 0.25 * (t[e][0] + t[e][1] + t[e][2] + t[e][3]) : std::nan("");
    if (!std::isfinite(v)) {
      const std::uint32_t p = model.shells.part[e];
      v = p < model.parts.size() ? model.parts[p].thickness : std::nan("");
    }
    f.values[e] = float(v);
  }
  set_value_range(f);
  return f;
}

ScalarField displacement_field(const Model& model, const Model& reference, const DeckUnits& units) {
  ScalarField f = titled(FieldKind::kDisplacement, engine::FieldLocation::kNode, "displacement", length_label(units));
  const Displacements d = displacement_by_label(model, reference);
  f.values.assign(model.nodes.size(), 0.0f);
  for (std::size_t i = 0; i < d.value.size() && i < f.values.size(); ++i) f.values[i] = float(d.value[i]);
  if (d.unmatched)
    f.warnings.push_back(std::to_string(d.unmatched) + " nodes have no label in the reference deck (shown as 0)");
  set_value_range(f);
  return f;
}

ScalarField displacement_field(std::size_t nodes, std::span<const double> distance, const DeckUnits& units) {
  ScalarField f = titled(FieldKind::kDisplacement, engine::FieldLocation::kNode, "displacement", length_label(units));
  f.values.assign(nodes, 0.0f);
  double largest = 0;
  for (std::size_t i = 0; i < nodes && i < distance.size(); ++i) {
    f.values[i] = float(distance[i]);
    if (std::isfinite(distance[i])) largest = std::max(largest, distance[i]);
  }
  // From zero: nothing moved is the bottom of the map, however little the rest moved.
  f.lo = 0;
  f.hi = largest > 0 ? float(largest) : 1.0f;
  return f;
}

Result<ScalarField> distance_field(const Model& model, const Model& reference, const DeckUnits& units) {
  ScalarField f = titled(FieldKind::kDistance, engine::FieldLocation::kNode, "distance to reference", length_label(units));
  Result<relax::SurfaceDistance> surface = relax::SurfaceDistance::build(reference);
  if (!surface) return surface.take_error();
  // Searched within the reference's diagonal: every node of an edited copy lies nearer than that.
  const BoundingBox box = reference.bounding_box();
  const double diag = std::sqrt(std::pow(box.max[0] - box.min[0], 2) + std::pow(box.max[1] - box.min[1], 2) +
                                std::pow(box.max[2] - box.min[2], 2));
  std::vector<Vec3> points(model.nodes.size());
  for (std::size_t i = 0; i < points.size(); ++i) points[i] = {model.nodes.x[i], model.nodes.y[i], model.nodes.z[i]};
  std::vector<double> radius(points.size(), diag > 0 ? diag : 1.0), d(points.size());
  surface->distances(points, radius, d);
  f.values.resize(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) f.values[i] = float(d[i]);
  set_value_range(f);
  return f;
}

Result<ScalarField> distance_field(const edit::Document& doc, std::uint64_t state, const std::string& state_name,
                                   const DeckUnits& units) {
  Result<edit::StatePositions> at = doc.positions_at(state);
  if (!at) return at.take_error();
  // Only the nodes and shells matter to the surface: no copy of parts, materials or the rest.
  Model then;
  then.nodes.label = doc.model().nodes.label;
  then.nodes.flags = doc.model().nodes.flags;
  then.shells = doc.model().shells;
  then.nodes.x = std::move(at->x);
  then.nodes.y = std::move(at->y);
  then.nodes.z = std::move(at->z);
  Result<ScalarField> f = distance_field(doc.model(), then, units);
  if (f) f->title = "distance to " + state_name + f->unit;
  return f;
}

Result<ScalarField> part_distance_field(const Model& model, std::span<const contact::PartIndex> from,
                                        std::span<const contact::PartIndex> to, const std::string& to_name,
                                        const DeckUnits& units) {
  ScalarField f = titled(FieldKind::kPartDistance, engine::FieldLocation::kNode, "signed distance to " + to_name,
                         length_label(units));
  f.undefined_label = "not measured (other parts)";
  const BoundingBox box = model.bounding_box();
  const double diag = std::sqrt(std::pow(box.max[0] - box.min[0], 2) + std::pow(box.max[1] - box.min[1], 2) +
                                std::pow(box.max[2] - box.min[2], 2));
  // Within the whole model's diagonal every node finds the target: no "+radius" stand-ins.
  Result<std::vector<float>> d = contact::part_distance(model, from, to, diag > 0 ? 2 * diag : 1.0);
  if (!d) return d.take_error();
  f.values = std::move(*d);
  f.map = engine::ColorMap::kCoolWarm;
  float largest = 0;
  for (float v : f.values)
    if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
  f.lo = largest > 0 ? -largest : -1.0f;
  f.hi = -f.lo;
  return f;
}

ScalarField penetration_field(const Model& model, const contact::PenetrationReport& report, const DeckUnits& units) {
  ScalarField f = titled(FieldKind::kPenetration, engine::FieldLocation::kNode, "penetration depth", length_label(units));
  f.values.assign(model.nodes.size(), 0.0f);
  for (std::size_t i = 0; i < f.values.size() && i < report.node_depth.size(); ++i) f.values[i] = report.node_depth[i];
  float deepest = 0;
  for (float v : f.values) deepest = std::max(deepest, v);
  // Nodes only of parts the check skipped (no thickness): not checked, not "no penetration".
  if (!report.parts_without_thickness.empty()) {
    std::vector<std::uint8_t> skipped(model.parts.size(), 0), checked(model.nodes.size(), 0), unchecked(model.nodes.size(), 0);
    for (contact::PartIndex p : report.parts_without_thickness)
      if (p.value < skipped.size()) skipped[p.value] = 1;
    for (std::size_t s = 0; s < model.shells.size(); ++s) {
      if (model.shells.flags[s] & kShellDeleted) continue;
      const std::uint32_t p = model.shells.part[s];
      std::vector<std::uint8_t>& mark = p < skipped.size() && skipped[p] ? unchecked : checked;
      for (std::uint32_t n : model.shells.nodes[s])
        if (n < mark.size()) mark[n] = 1;
    }
    for (std::size_t i = 0; i < f.values.size(); ++i)
      if (unchecked[i] && !checked[i]) f.values[i] = std::nanf("");
    f.undefined_label = "no thickness, not checked";
  }
  f.alert_marked = true;
  f.alert_label = "perforated";
  for (std::size_t i = 0; i < f.values.size() && i < report.node_perforated.size(); ++i)
    if (report.node_perforated[i]) f.values[i] = kPerforatedValue, ++f.alert_count;
  f.lo = 0;
  f.hi = deepest > 0 ? deepest : 1.0f;
  // Nodes without penetration are drawn plain; the smallest positive depth is coloured.
  f.threshold = std::numeric_limits<float>::min();
  std::size_t penetrating = 0;
  for (float v : report.node_depth) penetrating += v > 0;
  char deepest_text[32];
  std::snprintf(deepest_text, sizeof deepest_text, "%.4g", double(deepest));
  f.summary = std::to_string(penetrating) + " nodes penetrate (deepest " + deepest_text + f.unit + "), " +
              std::to_string(report.perforations.size()) + " perforations (" + std::to_string(f.alert_count) +
              " nodes marked), " + std::to_string(report.pairs.size()) + " part pairs";
  if (!report.parts_without_thickness.empty())
    f.summary += ", " + std::to_string(report.parts_without_thickness.size()) + " parts without thickness not checked";
  return f;
}

Result<ScalarField> penetration_field(const Model& model, const contact::PenetrationOptions& options,
                                      const DeckUnits& units) {
  Result<contact::PenetrationReport> report = contact::check_penetrations(model, options);
  if (!report) return report.take_error();
  return penetration_field(model, *report, units);
}

Result<std::vector<contact::PartIndex>> parts_named(const Model& model, std::string_view expression) {
  Result<std::vector<std::uint8_t>> mask = select::select_nodes(expression, model);
  if (!mask) return mask.take_error();
  // A part is named when every node of its live shells is selected, so "part 3" does not pull
  // in the neighbours that share a flange node with it (as `meshwright penetration` names them).
  std::vector<contact::PartIndex> out = contact::parts_of_nodes(model, *mask);
  if (out.empty())
    return make_error(ErrorCode::kReference, "names no whole part (a part is named when every node of its shells is; "
                                             "e.g. \"part 3\", \"part \\\"RAIL\\\"\")");
  return out;
}

Result<ScalarField> compute_field(const FieldName& name, const FieldInputs& in) {
  assert(in.model);
  const Model& m = *in.model;
  switch (name.kind) {
    case FieldKind::kPart: return titled(FieldKind::kPart, engine::FieldLocation::kNone, "", "");
    case FieldKind::kQuality: assert(in.quality); return quality_field(*in.quality, in.criteria_name);
    case FieldKind::kMetric: assert(in.quality); return metric_field(*in.quality, name.metric, in.units);
    case FieldKind::kThickness: return thickness_field(m, in.units);
    case FieldKind::kDisplacement: assert(in.reference); return displacement_field(m, *in.reference, in.units);
    case FieldKind::kDistance: assert(in.reference); return distance_field(m, *in.reference, in.units);
    case FieldKind::kPartDistance: return part_distance_field(m, in.from_parts, in.to_parts, in.to_name, in.units);
    case FieldKind::kPenetration: return penetration_field(m, in.penetration, in.units);
  }
  return make_error(ErrorCode::kInvalidArgument, "unknown field");
}

void prepare_display(ScalarField& f, const DisplayChoice& choice) {
  if (choice.paper_range && f.kind == FieldKind::kDistance) {  // the paper's threshold and gradient (section 4.2)
    f.lo = 0.05f;
    f.hi = 1.0f;
    f.threshold = 0.05f;
  }
  if (choice.range) f.lo = choice.range->first, f.hi = choice.range->second;
  if (choice.threshold) f.threshold = *choice.threshold;
  if (choice.map) {
    f.map = *choice.map;
    // Discrete classes are the values 0, 1, 2 through the map, as the shader colours them.
    for (std::size_t i = 0; i < f.classes.size(); ++i) f.classes[i].color = engine::map_color(f.map, double(i), 0, 2);
  }
  // Undefined values (unknown thickness) in their own grey, not as the top colour.
  f.undefined = engine::mark_undefined(f.values, f.threshold);
  if (f.undefined > 0 && f.location == engine::FieldLocation::kNode) {
    // Node values are interpolated across each shell: -FLT_MAX there overflows to -inf and NaN
    // (drawn as the map's colours). A stand-in the interpolation keeps finite, and a threshold
    // just above it, so a shell of undefined nodes is the undefined grey.
    for (float& v : f.values)
      if (v == engine::kUndefinedFieldValue) v = kUndefinedNodeValue;
    f.threshold = std::max(f.threshold, kUndefinedNodeValue / 10);
  }
}

engine::FieldDisplay field_display(const ScalarField& f) {
  engine::FieldDisplay d{f.location, f.lo, f.hi, f.threshold};
  d.low_is_worse = f.low_is_worse;
  d.alert_marked = f.alert_marked;
  return d;
}

engine::Legend field_legend(const ScalarField& f) {
  engine::Legend legend;
  if (f.location == engine::FieldLocation::kNone) {
    legend.gradient = false;
  } else if (!f.classes.empty()) {
    legend.title = f.title;
    legend.gradient = false;
    legend.map = f.map;
    legend.classes = f.classes;
  } else {
    legend = {.title = f.title, .range_min = f.lo, .range_max = f.hi, .map = f.map, .threshold = f.threshold,
              .ticks = f.map == engine::ColorMap::kTraffic ? 3 : 5};
  }
  if (f.alert_marked)  // said even when there is none: the reader knows what was looked for
    legend.classes.push_back({engine::kAlertColor, f.alert_label + ", striped", static_cast<long long>(f.alert_count)});
  if (f.undefined > 0)
    legend.classes.push_back({engine::kUndefinedColor, f.undefined_label, static_cast<long long>(f.undefined)});
  if (f.undefined > 0 && f.undefined == f.values.size()) legend.gradient = false;  // no value to scale
  return legend;
}

}  // namespace mw::fields
