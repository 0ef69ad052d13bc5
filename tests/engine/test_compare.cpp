// The editor's history panel and compare view (issue #14; editor/app/history_compare.h) without
// a window: the panel's rows, going to a step through undo/redo, the chosen state's positions
// and displacement; and on lavapipe, the renderer showing an earlier state (only the nodes that
// differ rewritten), the displacement field, and the current state again bit for bit.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/edit/document.h"
#include "core/generate/generate.h"
#include "core/io/deck.h"
#include "core/topology/topology.h"
#include "editor/app/history_compare.h"
#include "engine/renderer.h"
#include "tests/engine/scene.h"

namespace mw {
namespace {

using editor::CompareController;
using editor::HistoryRow;
using editor::StateCompare;

Model plate(double element_size) {
  generate::Options o;
  o.preset = generate::Preset::kPlate;
  o.element_size = element_size;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  return std::move(g->model);
}

edit::Document plate_document(double element_size = 25) {
  io::Deck deck;
  deck.model = plate(element_size);
  return edit::Document(std::move(deck));
}

// The nodes whose x lies in [lo, hi) of the bounding box's x extent (fractions) and whose y is
// below the middle: two such bands give two edits that move disjoint nodes.
std::vector<NodeIndex> band(const Model& m, double lo, double hi) {
  const BoundingBox b = m.bounding_box();
  std::vector<NodeIndex> nodes;
  for (std::uint32_t i = 0; i < m.nodes.size(); ++i) {
    const double fx = (m.nodes.x[i] - b.min[0]) / (b.max[0] - b.min[0]);
    const double fy = (m.nodes.y[i] - b.min[1]) / (b.max[1] - b.min[1]);
    if (fx > lo && fx < hi && fy > 0.1 && fy < 0.6) nodes.push_back(NodeIndex(i));
  }
  REQUIRE(!nodes.empty());
  return nodes;
}

// Moves `nodes` in the plate's plane (so a top view shows the edges move) and out of it (so
// the shading changes), as one undo step.
void move_band(edit::Document& doc, const std::vector<NodeIndex>& nodes, double dx, const char* what) {
  const Model& m = doc.model();
  std::vector<double> x, y, z;
  for (NodeIndex n : nodes) {
    x.push_back(m.nodes.x[n.value] + dx);
    y.push_back(m.nodes.y[n.value] + 0.5 * dx);
    z.push_back(m.nodes.z[n.value] + 2 * dx);
  }
  auto e = edit::move_nodes_edit(doc, nodes, x, y, z, what);
  REQUIRE(e.ok());
  REQUIRE(doc.apply_step(std::move(*e)).ok());
}

// A document with two edits: the start (s0), after the first band moved (s1), after the
// second (s2, current).
struct TwoEdits {
  edit::Document doc = plate_document();
  std::vector<NodeIndex> first, second;
  std::uint64_t s0 = 0, s1 = 0, s2 = 0;
  TwoEdits() {
    first = band(doc.model(), 0.05, 0.35);
    second = band(doc.model(), 0.6, 0.9);
    s0 = doc.history().current_state();
    move_band(doc, first, 4.0, "move the first band");
    s1 = doc.history().current_state();
    move_band(doc, second, 6.0, "move the second band");
    s2 = doc.history().current_state();
  }
};

TEST_CASE("history panel: rows of the steps with their nodes moved, the current one marked") {
  TwoEdits t;
  std::vector<HistoryRow> rows = editor::history_rows(t.doc);
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].description == "start");
  CHECK(rows[0].state == t.s0);
  CHECK(rows[1].description.starts_with("move the first band"));
  CHECK(rows[1].nodes_moved == t.first.size());
  CHECK(rows[2].nodes_moved == t.second.size());
  CHECK(rows[2].state == t.s2);
  CHECK(rows[2].current);
  CHECK(!rows[0].current);
  CHECK(!rows[1].current);
  for (const HistoryRow& r : rows) CHECK(!r.undone);
  for (const HistoryRow& r : rows) CHECK(r.comparable);

  REQUIRE(t.doc.undo().ok());
  rows = editor::history_rows(t.doc);
  CHECK(rows[1].current);
  CHECK(rows[2].undone);
  CHECK(!rows[2].current);
}

TEST_CASE("history panel: clicking a step undoes or redoes to it through the document") {
  TwoEdits t;
  auto at_s0 = t.doc.positions_at(t.s0);
  auto at_s2 = t.doc.positions_at(t.s2);
  REQUIRE(at_s0.ok());
  REQUIRE(at_s2.ok());
  std::size_t steps = 0;
  REQUIRE(editor::go_to_state(t.doc, t.s0, &steps).ok());
  CHECK(steps == 2);
  CHECK(t.doc.history().current_state() == t.s0);
  CHECK(t.doc.model().nodes.x == at_s0->x);
  CHECK(t.doc.model().nodes.z == at_s0->z);
  REQUIRE(editor::go_to_state(t.doc, t.s2, &steps).ok());
  CHECK(steps == 2);
  CHECK(t.doc.model().nodes.x == at_s2->x);
  CHECK(t.doc.model().nodes.y == at_s2->y);
  REQUIRE(editor::go_to_state(t.doc, t.s1, &steps).ok());
  CHECK(steps == 1);
  CHECK(t.doc.can_redo());
  // Going to the current state does nothing; an unknown one is an error and changes nothing.
  REQUIRE(editor::go_to_state(t.doc, t.s1, &steps).ok());
  CHECK(steps == 0);
  const Status bad = editor::go_to_state(t.doc, 987654321, &steps);
  CHECK(!bad.ok());
  CHECK(bad.error().to_string().find("not in the history") != std::string::npos);
  CHECK(t.doc.history().current_state() == t.s1);
}

TEST_CASE("compare: the chosen state's positions, the nodes that differ and the displacement field") {
  TwoEdits t;
  CHECK(editor::default_compare_state(t.doc) == t.s1);  // one undo back
  auto c = editor::compare_state(t.doc, t.s0);
  REQUIRE(c.ok());
  auto expected = t.doc.positions_at(t.s0);
  REQUIRE(expected.ok());
  CHECK(c->positions.x == expected->x);
  CHECK(c->positions.z == expected->z);
  std::vector<std::uint32_t> both;
  for (NodeIndex n : t.first) both.push_back(n.value);
  for (NodeIndex n : t.second) both.push_back(n.value);
  std::sort(both.begin(), both.end());
  CHECK(c->differing == both);
  // The field is Document::displacement(state, current), value for value.
  auto d = t.doc.displacement(t.s0, t.s2);
  REQUIRE(d.ok());
  CHECK(c->distance == *d);
  CHECK(c->max_distance == *std::max_element(d->begin(), d->end()));
  CHECK(c->max_distance > 6.0);
  // Against the previous state only the second band differs.
  auto c1 = editor::compare_state(t.doc, t.s1);
  REQUIRE(c1.ok());
  CHECK(c1->differing.size() == t.second.size());
  CHECK(!editor::compare_state(t.doc, 987654321).ok());
}

TEST_CASE("compare: the controller keeps its choice while it is kept, else falls back to one undo back") {
  TwoEdits t;
  CompareController cmp;
  CHECK(cmp.chosen(t.doc) == t.s1);
  REQUIRE(cmp.choose(t.doc, t.s0).ok());
  CHECK(cmp.chosen(t.doc) == t.s0);
  CHECK(!cmp.choose(t.doc, 987654321).ok());
  CHECK(cmp.chosen(t.doc) == t.s0);
  CHECK(cmp.shown(t.doc) == nullptr);  // not toggled on
  REQUIRE(cmp.set_active(t.doc, true).ok());
  const StateCompare* shown = cmp.shown(t.doc);
  REQUIRE(shown != nullptr);
  CHECK(shown->state == t.s0);
  REQUIRE(cmp.set_active(t.doc, false).ok());
  // Undo and a new edit discard s2; a choice of s2 then falls back to the default.
  REQUIRE(cmp.choose(t.doc, t.s2).ok());
  REQUIRE(t.doc.undo().ok());
  move_band(t.doc, t.second, -3.0, "another move");
  CHECK(!t.doc.history().state_position(t.s2));
  CHECK(cmp.chosen(t.doc) == t.s1);
  auto c = cmp.comparison(t.doc);
  REQUIRE(c.ok());
  CHECK((*c)->state == t.s1);
  CHECK((*c)->current == t.doc.history().current_state());
}

TEST_CASE("compare: states across a mesh change are not comparable; the rest are") {
  TwoEdits t;
  const Model& m = t.doc.model();
  edit::AppendNodes a;
  a.first = NodeIndex(static_cast<std::uint32_t>(m.nodes.size()));
  a.label = {*std::max_element(m.nodes.label.begin(), m.nodes.label.end()) + 1};
  a.x = {0};
  a.y = {0};
  a.z = {0};
  a.flags = {0};
  REQUIRE(t.doc.apply(edit::Edit{"add a node", {a}}).ok());
  move_band(t.doc, t.first, 1.0, "after the mesh change");
  const std::uint64_t s4 = t.doc.history().current_state();
  const std::vector<HistoryRow> rows = editor::history_rows(t.doc);
  REQUIRE(rows.size() == 5);
  CHECK(!rows[0].comparable);
  CHECK(!rows[2].comparable);
  CHECK(rows[3].comparable);  // after the node was added
  CHECK(rows[4].comparable);
  const Status s = editor::check_comparable(t.doc, t.s1);
  CHECK(!s.ok());
  CHECK(s.error().to_string().find("add a node") != std::string::npos);
  CompareController cmp;
  CHECK(!cmp.choose(t.doc, t.s1).ok());
  CHECK(cmp.chosen(t.doc) == rows[3].state);
  // From the undo side: the redo states beyond the mesh change are not comparable either.
  REQUIRE(editor::go_to_state(t.doc, t.s2).ok());
  const std::vector<HistoryRow> back = editor::history_rows(t.doc);
  CHECK(back[0].comparable);
  CHECK(back[2].current);
  CHECK(!back[3].comparable);
  CHECK(!back[4].comparable);
  CHECK(!editor::check_comparable(t.doc, s4).ok());
}

// --- The renderer (lavapipe)

constexpr std::uint32_t kW = 200, kH = 160;

using Rgba = std::vector<std::uint8_t>;

Rgba render(engine::test::Scene& s, const Camera& cam, const engine::DrawOptions& opt) {
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto c = s.target->read_color();
  REQUIRE(c.ok());
  return std::move(*c);
}

// Pixels near the projection of the shells that use any node of `nodes`, at either positions:
// where two pictures of the states may differ.
std::vector<std::uint8_t> moved_region(const Model& m, const edit::StatePositions& other, const Camera& cam,
                                       const std::vector<std::uint32_t>& nodes) {
  std::vector<std::uint8_t> node_moved(m.nodes.size(), 0), mask(std::size_t(kW) * kH, 0);
  for (std::uint32_t n : nodes) node_moved[n] = 1;
  for (std::size_t e = 0; e < m.shells.size(); ++e) {
    bool any = false;
    for (std::uint32_t n : m.shells.nodes[e]) any = any || node_moved[n];
    if (!any) continue;
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    for (std::uint32_t n : m.shells.nodes[e])
      for (const glm::dvec3 p : {glm::dvec3(m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]),
                                 glm::dvec3(other.x[n], other.y[n], other.z[n])}) {
        const glm::dvec2 q = project_to_pixel(cam, p, int(kW), int(kH));
        x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
      }
    constexpr int kMargin = 3;  // edge lines and their anti-aliasing reach past the shell
    for (int y = std::max(0, int(y0) - kMargin); y <= std::min(int(kH) - 1, int(y1) + kMargin); ++y)
      for (int x = std::max(0, int(x0) - kMargin); x <= std::min(int(kW) - 1, int(x1) + kMargin); ++x)
        mask[std::size_t(y) * kW + std::size_t(x)] = 1;
  }
  return mask;
}

struct Diff {
  std::size_t inside = 0, outside = 0;  // pixels that differ in / out of the region
};
Diff diff(const Rgba& a, const Rgba& b, const std::vector<std::uint8_t>& region) {
  REQUIRE(a.size() == b.size());
  Diff d;
  for (std::size_t p = 0; p < region.size(); ++p) {
    const bool same = std::equal(a.begin() + std::ptrdiff_t(4 * p), a.begin() + std::ptrdiff_t(4 * p + 4),
                                 b.begin() + std::ptrdiff_t(4 * p));
    if (!same) (region[p] ? d.inside : d.outside)++;
  }
  return d;
}

TEST_CASE("compare view: the earlier state drawn where its nodes differ, the displacement field, and back bit for bit") {
  TwoEdits t;
  const Model& m = t.doc.model();
  engine::test::Scene s;
  engine::test::make_scene(s, kW, kH);
  const Topology& topo = t.doc.topology();
  REQUIRE(s.renderer->update(m, topo, t.doc.features().edge_bits).ok());
  Camera cam = fit_camera(m.bounding_box(), ViewPreset::kTop, double(kW) / kH, false);
  fit_depth(cam, m.bounding_box());
  engine::DrawOptions opt;
  opt.glyphs = false;
  const Rgba current = render(s, cam, opt);

  // The earlier state s1: only the second band's nodes are rewritten.
  CompareController cmp;
  REQUIRE(cmp.choose(t.doc, t.s1).ok());
  REQUIRE(cmp.set_active(t.doc, true).ok());
  const StateCompare* want = cmp.shown(t.doc);
  REQUIRE(want != nullptr);
  std::optional<std::uint64_t> shown;
  REQUIRE(editor::show_in_renderer(*s.renderer, want, shown).ok());
  CHECK(shown == t.s1);
  CHECK(s.renderer->showing_other_positions());
  const Rgba earlier = render(s, cam, opt);
  const Diff d1 = diff(current, earlier, moved_region(m, want->positions, cam, want->differing));
  MESSAGE("earlier vs current: " << d1.inside << " pixels differ where the nodes moved, " << d1.outside << " elsewhere");
  CHECK(d1.inside > 200);
  CHECK(d1.outside == 0);
  // The model itself did not change.
  CHECK(t.doc.history().current_state() == t.s2);

  // The same as a renderer given a model at s1's positions from scratch.
  {
    Model at_s1 = m;
    at_s1.nodes.x = want->positions.x, at_s1.nodes.y = want->positions.y, at_s1.nodes.z = want->positions.z;
    engine::test::Scene fresh;
    engine::test::make_scene(fresh, kW, kH);
    REQUIRE(fresh.renderer->update(at_s1, build_topology(at_s1), t.doc.features().edge_bits).ok());
    CHECK(render(fresh, cam, opt) == earlier);
  }

  // Calling again for the same state writes nothing; choosing s0 switches over.
  REQUIRE(editor::show_in_renderer(*s.renderer, want, shown).ok());
  CHECK(render(s, cam, opt) == earlier);
  REQUIRE(cmp.choose(t.doc, t.s0).ok());
  const StateCompare* start = cmp.shown(t.doc);
  REQUIRE(start != nullptr);
  REQUIRE(editor::show_in_renderer(*s.renderer, start, shown).ok());
  CHECK(shown == t.s0);
  const Rgba at_start = render(s, cam, opt);
  const Diff d0 = diff(current, at_start, moved_region(m, start->positions, cam, start->differing));
  CHECK(d0.inside > d1.inside);
  CHECK(d0.outside == 0);

  // The displacement field between s0 and the current state, drawn on the current positions.
  REQUIRE(editor::show_in_renderer(*s.renderer, nullptr, shown).ok());
  CHECK(!shown);
  CHECK(render(s, cam, opt) == current);  // toggled back: bit for bit as before
  std::vector<float> field(start->distance.begin(), start->distance.end());
  REQUIRE(s.renderer->set_field(field).ok());
  engine::DrawOptions fopt = opt;
  fopt.field.location = engine::FieldLocation::kNode;
  fopt.field.range_min = 0;
  fopt.field.range_max = float(start->max_distance);
  const Rgba with_field = render(s, cam, fopt);
  std::fill(field.begin(), field.end(), 0.0f);
  REQUIRE(s.renderer->set_field(field).ok());
  const Rgba zero_field = render(s, cam, fopt);
  // Nodes with displacement 0 draw the map's first colour either way; shells of moved nodes not.
  const std::vector<std::uint32_t> none;
  const Diff df = diff(zero_field, with_field, moved_region(m, start->positions, cam, start->differing));
  MESSAGE("displacement field vs zero field: " << df.inside << " pixels differ where the nodes moved, " << df.outside
                                               << " elsewhere");
  CHECK(df.inside > 500);
  CHECK(df.outside == 0);
  CHECK(zero_field != current);  // the field colours the shells (not the part colours)
}

TEST_CASE("compare view: under a level of detail the current state comes back bit for bit") {
  edit::Document doc = plate_document(0.5);
  const std::vector<NodeIndex> nodes = band(doc.model(), 0.2, 0.7);
  const std::uint64_t s0 = doc.history().current_state();
  move_band(doc, nodes, 3.0, "move a band");
  const Model& m = doc.model();
  engine::test::Scene s;
  engine::test::make_scene(s, kW, kH);
  REQUIRE(s.renderer->update(m, doc.topology()).ok());
  Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, double(kW) / kH, true);
  fit_depth(cam, m.bounding_box());
  engine::DrawOptions opt;
  opt.glyphs = false;
  REQUIRE(s.renderer->lod_level(cam, kW, kH, opt) > 0);
  const Rgba current = render(s, cam, opt);
  auto c = editor::compare_state(doc, s0);
  REQUIRE(c.ok());
  std::optional<std::uint64_t> shown;
  REQUIRE(editor::show_in_renderer(*s.renderer, &*c, shown).ok());
  const Rgba earlier = render(s, cam, opt);
  CHECK(earlier != current);
  REQUIRE(editor::show_in_renderer(*s.renderer, nullptr, shown).ok());
  CHECK(render(s, cam, opt) == current);
  // A second round trip too (the saved cluster sums are taken once per override).
  REQUIRE(editor::show_in_renderer(*s.renderer, &*c, shown).ok());
  CHECK(render(s, cam, opt) == earlier);
  REQUIRE(editor::show_in_renderer(*s.renderer, nullptr, shown).ok());
  CHECK(render(s, cam, opt) == current);
}

TEST_CASE("compare view: a change of the model's positions ends the override with a full upload") {
  TwoEdits t;
  engine::test::Scene s;
  engine::test::make_scene(s, kW, kH);
  REQUIRE(s.renderer->update(t.doc.model(), t.doc.topology()).ok());
  auto c = editor::compare_state(t.doc, t.s0);
  REQUIRE(c.ok());
  REQUIRE(s.renderer->show_positions(c->positions.x, c->positions.y, c->positions.z, c->differing).ok());
  CHECK(s.renderer->showing_other_positions());
  // Unchanged model: the override stays.
  REQUIRE(s.renderer->update(t.doc.model(), t.doc.topology()).ok());
  CHECK(s.renderer->showing_other_positions());
  const std::uint64_t before = t.doc.versions().positions;
  REQUIRE(t.doc.undo().ok());
  auto moved = t.doc.nodes_moved_since(before);
  REQUIRE(moved.has_value());
  auto r = s.renderer->update_moved(t.doc.model(), t.doc.topology(), *moved);
  REQUIRE(r.ok());
  CHECK(!s.renderer->showing_other_positions());
  CHECK(*r == t.doc.model().nodes.size() * 3 * sizeof(float));  // every position
  // Spans of another size are refused.
  std::vector<double> short_x(3);
  CHECK(!s.renderer->show_positions(short_x, short_x, short_x, c->differing).ok());
}

}  // namespace
}  // namespace mw
