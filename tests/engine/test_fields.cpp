// The scalar-field module shared by `meshwright render` and the editor (editor/common/fields.h):
// values with hand-known answers, their unit, default range, legend title and undefined rows.
#include <doctest/doctest.h>

#include <cmath>
#include <utility>

#include "core/edit/document.h"
#include "core/generate/generate.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/topology/topology.h"
#include "editor/common/fields.h"

namespace mw::fields {
namespace {

Model plate(double element_size = 25) {
  generate::Options o;
  o.preset = generate::Preset::kPlate;
  o.element_size = element_size;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  return std::move(g->model);
}

DeckUnits inferred_mm() {
  DeckUnits u;
  u.source = UnitSource::kInferred;  // mm
  return u;
}

TEST_CASE("fields: names parse to kinds, metrics by their key; unknown names are refused") {
  CHECK(parse_field_name("part")->kind == FieldKind::kPart);
  CHECK(parse_field_name("thickness")->kind == FieldKind::kThickness);
  CHECK(parse_field_name("distance")->kind == FieldKind::kDistance);
  const auto warp = parse_field_name("warpage");
  REQUIRE(warp);
  CHECK(warp->kind == FieldKind::kMetric);
  CHECK(warp->metric == quality::Metric::kWarpage);
  CHECK(!parse_field_name("nonsense"));
  CHECK(!parse_field_name(""));
  CHECK(field_names_help().find("min_angle") != std::string::npos);
  CHECK(needs_reference(FieldKind::kDistance));
  CHECK(!needs_reference(FieldKind::kThickness));
  CHECK(location_of(FieldKind::kDisplacement) == engine::FieldLocation::kNode);
  CHECK(location_of(FieldKind::kThickness) == engine::FieldLocation::kShell);
}

TEST_CASE("fields: thickness per shell from corners, else the part; unknown is undefined with its own legend row") {
  Model m = plate();
  REQUIRE(m.parts.size() == 1);
  const std::size_t n = m.shells.size();
  REQUIRE(n >= 4);
  m.parts[0].thickness = std::nan("");
  m.shells.thickness.assign(n, {std::nan(""), 0, 0, 0});
  m.shells.thickness[0] = {1, 2, 3, 4};  // mean 2.5
  m.shells.thickness[1] = {1.5, 1.5, 1.5, 1.5};
  ScalarField f = thickness_field(m, inferred_mm());
  CHECK(f.location == engine::FieldLocation::kShell);
  CHECK(f.title == "thickness [mm, inferred]");
  REQUIRE(f.values.size() == n);
  CHECK(f.values[0] == 2.5f);
  CHECK(f.values[1] == 1.5f);
  CHECK(std::isnan(f.values[2]));
  CHECK(f.lo == 1.5f);  // the finite values' range, undefined ones left out
  CHECK(f.hi == 2.5f);
  prepare_display(f);
  CHECK(f.undefined == n - 2);
  CHECK(f.values[2] == engine::kUndefinedFieldValue);
  CHECK(f.threshold > engine::kUndefinedFieldValue);  // below it: the undefined grey
  CHECK(f.threshold < -1e37f);                        // and no defined value is hidden
  const engine::Legend legend = field_legend(f);
  CHECK(legend.gradient);
  CHECK(legend.range_min == 1.5f);
  REQUIRE(legend.classes.size() == 1);
  CHECK(legend.classes[0].label == "no thickness");
  CHECK(legend.classes[0].count == static_cast<long long>(n - 2));
  // The part's thickness where the shell has none; nothing defined at all: no bar to scale.
  m.parts[0].thickness = 1.2;
  CHECK(thickness_field(m, inferred_mm()).values[5] == 1.2f);
  m.parts[0].thickness = std::nan("");
  m.shells.thickness.clear();
  ScalarField none = thickness_field(m, {});
  CHECK(none.title == "thickness [model length]");
  prepare_display(none);
  CHECK(!field_legend(none).gradient);
}

TEST_CASE("fields: quality classes sum to the shells, traffic map over 0 .. 2; a metric in its unit") {
  const Model m = plate(10);
  const Topology topo = build_topology(m);
  quality::QualityEvaluator q;
  q.evaluate(m, topo, quality::crash_preset());
  ScalarField f = quality_field(q, "crash");
  CHECK(f.map == engine::ColorMap::kTraffic);
  CHECK(f.map_fixed);
  CHECK(f.lo == 0);
  CHECK(f.hi == 2);
  CHECK(f.title == "quality (crash), shells");
  REQUIRE(f.classes.size() == 3);
  CHECK(f.classes[0].count + f.classes[1].count + f.classes[2].count == static_cast<long long>(m.shells.size()));
  prepare_display(f);
  CHECK(!field_legend(f).gradient);
  ScalarField angle = metric_field(q, quality::Metric::kMinAngle, inferred_mm());
  CHECK(angle.title == "min_angle [deg]");
  CHECK(angle.low_is_worse);
  CHECK(angle.values.size() == m.shells.size());
  CHECK(angle.values[0] == doctest::Approx(90).epsilon(1e-4));  // the plate's squares
  ScalarField edge = metric_field(q, quality::Metric::kMinEdgeLength, inferred_mm());
  CHECK(edge.title == "min_edge_length [mm, inferred]");
  CHECK(edge.values[0] == doctest::Approx(10).epsilon(1e-4));
}

TEST_CASE("fields: displacement by label and distance to a reference surface, with exact answers") {
  const Model ref = plate();
  Model moved = ref;
  // One node lifted off the plane by 3: moved 3, 3 from the reference's (plane) surface.
  const std::size_t k = moved.nodes.size() / 2;
  moved.nodes.z[k] += 3.0;
  ScalarField d = displacement_field(moved, ref, inferred_mm());
  CHECK(d.location == engine::FieldLocation::kNode);
  CHECK(d.title == "displacement [mm, inferred]");
  CHECK(d.values[k] == 3.0f);
  CHECK(d.values[0] == 0.0f);
  CHECK(d.lo == 0.0f);
  CHECK(d.hi == 3.0f);
  CHECK(d.warnings.empty());
  Result<ScalarField> s = distance_field(moved, ref, inferred_mm());
  REQUIRE(s.ok());
  CHECK(s->title == "distance to reference [mm, inferred]");
  CHECK(s->values[k] == doctest::Approx(3.0).epsilon(1e-6));
  CHECK(s->values[0] == doctest::Approx(0.0));
  // Labels the reference lacks: 0, and a warning that says how many.
  moved.nodes.label[0] = 999999;
  CHECK(displacement_field(moved, ref, inferred_mm()).warnings.size() == 1);
  // The paper's range is the distance's option only.
  ScalarField paper = *s;
  prepare_display(paper, {.paper_range = true});
  CHECK(paper.lo == 0.05f);
  CHECK(paper.hi == 1.0f);
  CHECK(paper.threshold == 0.05f);
  prepare_display(d, {.range = std::pair{1.0f, 2.0f}, .paper_range = true});
  CHECK(d.lo == 1.0f);
  CHECK(d.threshold < -1e30f);
}

TEST_CASE("fields: displacement between history states from zero, distance to the deck as opened") {
  io::Deck deck;
  deck.model = plate();
  edit::Document doc(std::move(deck));
  const std::uint64_t opened = doc.history().current_state();
  const std::size_t k = doc.model().nodes.size() / 2;
  edit::MoveNodes mv;
  mv.nodes = {NodeIndex{std::uint32_t(k)}};
  mv.old_x = {doc.model().nodes.x[k]}, mv.old_y = {doc.model().nodes.y[k]}, mv.old_z = {doc.model().nodes.z[k]};
  mv.new_x = mv.old_x, mv.new_y = mv.old_y, mv.new_z = {mv.old_z[0] - 2.0};
  REQUIRE(doc.apply(edit::Edit{.description = "push", .changes = {mv}}).ok());
  Result<ScalarField> s = distance_field(doc, opened, "opened deck", inferred_mm());
  REQUIRE(s.ok());
  CHECK(s->title == "distance to opened deck [mm, inferred]");
  CHECK(s->values[k] == doctest::Approx(2.0).epsilon(1e-6));
  Result<std::vector<double>> moved = doc.displacement(opened, doc.history().current_state());
  REQUIRE(moved.ok());
  const ScalarField d = displacement_field(doc.model().nodes.size(), *moved, inferred_mm());
  CHECK(d.values[k] == 2.0f);
  CHECK(d.lo == 0.0f);
  CHECK(d.hi == 2.0f);
  // Nothing moved: still a range to draw over.
  const ScalarField still = displacement_field(4, {}, inferred_mm());
  CHECK(still.values == std::vector<float>(4, 0.0f));
  CHECK(still.hi == 1.0f);
}

// The generated overlap sample: the closing plate (part 2, t 1.2) under the rail's flanges
// (part 1, t 1.5), mid-surfaces 1.15 apart: it penetrates them by 0.2 mm.
Model overlap() {
  generate::Options o;
  o.preset = generate::Preset::kOverlap;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  REQUIRE(g->penetration == 0.2);
  return std::move(g->model);
}

// Lifts the plate's nodes with x in [x0, x1] by dz: through the flanges (perforations).
void lift_plate(Model& m, double x0, double x1, double dz) {
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (m.shells.part[s] != 1) continue;
    for (std::uint32_t n : m.shells.nodes[s])
      if (m.nodes.x[n] >= x0 && m.nodes.x[n] <= x1 && m.nodes.z[n] < -1.0) m.nodes.z[n] += dz;  // once per node
  }
}

TEST_CASE("fields: penetration depth of the overlap sample is the planted 0.2 mm; no perforation") {
  const Model m = overlap();
  ScalarField f = *penetration_field(m, contact::PenetrationOptions{}, inferred_mm());
  CHECK(f.kind == FieldKind::kPenetration);
  CHECK(f.location == engine::FieldLocation::kNode);
  CHECK(f.title == "penetration depth [mm, inferred]");
  REQUIRE(f.values.size() == m.nodes.size());
  std::size_t at_depth = 0, rail = 0, plate = 0;
  std::vector<std::uint8_t> of_part(m.nodes.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    for (std::uint32_t n : m.shells.nodes[s]) of_part[n] |= std::uint8_t(1u << m.shells.part[s]);
  for (std::size_t i = 0; i < f.values.size(); ++i) {
    CHECK(f.values[i] >= 0.0f);
    CHECK(f.values[i] <= 0.2f + 1e-6f);
    if (std::abs(f.values[i] - 0.2f) < 1e-5f) ++at_depth, rail += of_part[i] == 1, plate += of_part[i] == 2;
  }
  MESSAGE("nodes at the planted depth: " << rail << " of the rail, " << plate << " of the plate");
  CHECK(rail > 100);   // the flanges over the plate
  CHECK(plate > 100);  // and the plate under them
  CHECK(f.hi == doctest::Approx(0.2).epsilon(1e-6));
  CHECK(f.lo == 0.0f);
  CHECK(f.alert_marked);
  CHECK(f.alert_count == 0);
  CHECK(f.summary.find("0 perforations") != std::string::npos);
  prepare_display(f);
  const engine::Legend legend = field_legend(f);
  CHECK(legend.gradient);
  REQUIRE(legend.classes.size() == 1);  // "perforated, striped: 0": said even when there is none
  CHECK(legend.classes[0].count == 0);
  CHECK(field_display(f).alert_marked);
  // A minimum depth above the planted one: nothing left.
  contact::PenetrationOptions deeper;
  deeper.min_depth = 0.25;
  const ScalarField none = *penetration_field(m, deeper, inferred_mm());
  for (float v : none.values) CHECK(v == 0.0f);
}

TEST_CASE("fields: a plate lifted through the flanges is marked perforated, above any range") {
  Model m = overlap();
  lift_plate(m, 100, 140, 2.5);
  ScalarField f = *penetration_field(m, contact::PenetrationOptions{}, inferred_mm());
  CHECK(f.alert_count > 0);
  std::size_t marked = 0;
  for (float v : f.values) marked += v == kPerforatedValue;
  CHECK(marked == f.alert_count);
  CHECK(f.hi < 2.0f);  // the stand-ins are not in the default range
  CHECK(f.summary.find(" 0 perforations") == std::string::npos);
  prepare_display(f, {.range = std::pair{0.0f, 0.1f}});
  for (float v : f.values) CHECK((v == kPerforatedValue || v <= 2.0f));  // a user range changes no value
}

TEST_CASE("fields: part-distance of the plate to the rail is signed, 1.15 under the flanges, NaN elsewhere") {
  const Model m = overlap();
  const Result<std::vector<contact::PartIndex>> plate = parts_named(m, "part 2"), rail = parts_named(m, "part 1");
  REQUIRE(plate.ok());
  REQUIRE(rail.ok());
  REQUIRE(plate->size() == 1);
  CHECK((*plate)[0].value == 1u);
  ScalarField f = *part_distance_field(m, *plate, *rail, "part 1", inferred_mm());
  CHECK(f.title == "signed distance to part 1 [mm, inferred]");
  CHECK(f.map == engine::ColorMap::kCoolWarm);
  CHECK(f.lo == -f.hi);  // symmetric about 0: the diverging map's middle is "touching"
  std::size_t flange = 0, undefined = 0;
  for (std::size_t i = 0; i < f.values.size(); ++i) {
    if (std::isnan(f.values[i])) { ++undefined; continue; }
    if (std::abs(std::abs(f.values[i]) - 1.15f) < 1e-4f) ++flange;
  }
  CHECK(flange > 100);
  prepare_display(f, {.range = std::pair{-2.0f, 2.0f}});
  CHECK(f.undefined == undefined);  // the rail's own nodes: not measured
  CHECK(f.undefined > 1000);
  for (float v : f.values) CHECK(std::isfinite(v));  // a node field's stand-in stays finite
  CHECK(f.threshold > kUndefinedNodeValue);
  CHECK(f.threshold < -1e20f);
  // Expressions that name no whole part, or nothing at all, are errors.
  CHECK(!parts_named(m, "1-5").ok());
  CHECK(!parts_named(m, "part 99").ok());
  CHECK(parts_named(m, "all")->size() == 2);
}

}  // namespace
}  // namespace mw::fields
