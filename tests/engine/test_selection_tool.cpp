// The editor's selection tools and part tree without a window (editor/app/selection_tool.h,
// editor/app/part_tree.h): the lasso and box drawn by mouse with the modifier rules against
// core/select called directly, grow / shrink / invert, feature regions, delete, the expression
// history and live count, and the part tree's rows on generated and real decks.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "core/camera/camera.h"
#include "core/edit/document.h"
#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/select/feature_region.h"
#include "core/select/lasso.h"
#include "core/select/sets.h"
#include "editor/app/part_tree.h"
#include "editor/app/selection_tool.h"
#include "engine/renderer.h"

using namespace mw;
using namespace mw::editor;

namespace {

constexpr int kW = 800, kH = 600;

edit::Document generated(generate::Preset preset, double noise = 0.3) {
  generate::Options o;
  o.preset = preset;
  o.noise = noise;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  io::Deck deck;
  deck.model = std::move(g->model);
  return edit::Document(std::move(deck));
}

// The rail from the front (orthographic), fitted to an 800 x 600 view.
SelectContext front_view(const edit::Document& d) {
  SelectContext c;
  c.camera = fit_camera(d.model().bounding_box(), ViewPreset::kFront, double(kW) / kH, false);
  c.width = kW, c.height = kH;
  return c;
}

std::vector<std::uint8_t> bits(std::vector<std::uint8_t> m) {
  for (auto& b : m) b = b ? 1 : 0;
  return m;
}

// Draws `pts` with the mouse in `tool` mode and releases with the modifiers.
std::optional<SelectRequest> draw(DragTool tool, const std::vector<glm::dvec2>& pts, bool shift, bool ctrl) {
  SelectionTool t;
  t.tool = tool;
  REQUIRE(t.press(pts.front()));
  CHECK(t.active());
  for (std::size_t k = 1; k + 1 < pts.size(); ++k) t.move(pts[k]);
  return t.release(pts.back(), shift, ctrl);
}

void apply(edit::Document& d, const SelectRequest& r, const SelectContext& c) {
  Result<edit::Edit> e = selection_edit(d, r, c);
  REQUIRE_MESSAGE(e.ok(), (e.ok() ? std::string() : e.error().to_string()));
  REQUIRE(d.apply_step(std::move(*e)).ok());
}

// A closed polygon as mouse points every ~5 px along its edges (a hand-drawn lasso).
std::vector<glm::dvec2> stroke(const std::vector<glm::dvec2>& corners) {
  std::vector<glm::dvec2> pts;
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const glm::dvec2 a = corners[k], b = corners[(k + 1) % corners.size()];
    const int steps = std::max(1, int(glm::length(b - a) / 5));
    for (int s = 0; s < steps; ++s) pts.push_back(a + (b - a) * (double(s) / steps));
  }
  return pts;
}

}  // namespace

TEST_CASE("selection tool: modifiers: none replaces, Shift adds, Ctrl subtracts, both intersect") {
  CHECK(select_mode_from_modifiers(false, false) == edit::SelectMode::kReplace);
  CHECK(select_mode_from_modifiers(true, false) == edit::SelectMode::kAdd);
  CHECK(select_mode_from_modifiers(false, true) == edit::SelectMode::kSubtract);
  CHECK(select_mode_from_modifiers(true, true) == edit::SelectMode::kIntersect);
}

TEST_CASE("selection tool: a lasso drawn by mouse on the rail, with Shift and Ctrl, selects what core's lasso selects") {
  edit::Document d = generated(generate::Preset::kRail);
  const SelectContext c = front_view(d);
  const Model& m = d.model();
  const std::vector<glm::dvec2> a = stroke({{100, 100}, {420, 80}, {460, 500}, {150, 450}});
  const std::vector<glm::dvec2> b = stroke({{380, 150}, {700, 150}, {700, 520}, {380, 520}});
  const std::vector<glm::dvec2> cut = stroke({{300, 0}, {520, 0}, {520, 600}, {300, 600}});
  auto core = [&](const std::vector<glm::dvec2>& polygon) {
    Result<select::LassoResult> r = select::lasso_select(polygon, m, c.camera, kW, kH);
    REQUIRE(r.ok());
    return bits(r->mask);
  };
  // The tool keeps every point of the stroke (5 px apart) and closes it: core gets the same polygon.
  std::optional<SelectRequest> r = draw(DragTool::kLasso, a, false, false);
  REQUIRE(r);
  CHECK(r->kind == SelectRequest::Kind::kLasso);
  CHECK(r->mode == edit::SelectMode::kReplace);
  CHECK(r->polygon.size() == a.size());
  apply(d, *r, c);
  std::vector<std::uint8_t> want = core(a);
  const std::size_t na = select::mask_count(want);
  CHECK(na > 100);
  CHECK(na < m.nodes.size());
  CHECK(bits(d.node_selection()) == want);
  // The lasso's nodes kept as the named set "lasso", in the same undo step.
  REQUIRE(d.named_set(edit::kLassoSetName) != nullptr);
  CHECK(d.named_set(edit::kLassoSetName)->members == select::mask_indices(want));
  CHECK(d.history().undo_count() == 1);

  // Shift adds the second lasso.
  r = draw(DragTool::kLasso, b, true, false);
  REQUIRE(r);
  CHECK(r->mode == edit::SelectMode::kAdd);
  apply(d, *r, c);
  const std::vector<std::uint8_t> mb = core(b);
  for (std::size_t n = 0; n < want.size(); ++n) want[n] = want[n] | mb[n];
  CHECK(bits(d.node_selection()) == want);
  CHECK(select::mask_count(want) > na);

  // Ctrl subtracts a band across both.
  r = draw(DragTool::kLasso, cut, false, true);
  REQUIRE(r);
  CHECK(r->mode == edit::SelectMode::kSubtract);
  apply(d, *r, c);
  const std::vector<std::uint8_t> mc = core(cut);
  CHECK(select::mask_count(mc) > 0);
  for (std::size_t n = 0; n < want.size(); ++n) want[n] = want[n] && !mc[n];
  CHECK(bits(d.node_selection()) == want);

  // Shift+Ctrl intersects.
  r = draw(DragTool::kLasso, a, true, true);
  REQUIRE(r);
  apply(d, *r, c);
  const std::vector<std::uint8_t> ma = core(a);
  for (std::size_t n = 0; n < want.size(); ++n) want[n] = want[n] && ma[n];
  CHECK(bits(d.node_selection()) == want);

  // Each was one undo step.
  CHECK(d.history().undo_count() == 4);
  REQUIRE(d.undo().ok());
  REQUIRE(d.undo().ok());
  REQUIRE(d.undo().ok());
  CHECK(bits(d.node_selection()) == core(a));
}

TEST_CASE("selection tool: visible only takes the lasso's nodes the document says are visible") {
  edit::Document d = generated(generate::Preset::kRail);
  SelectContext c = front_view(d);
  // A perspective view from above and the side: the webs hide parts of the flanges.
  c.camera = fit_camera(d.model().bounding_box(), ViewPreset::kIso, double(kW) / kH, true);
  c.visible_only = true;
  const std::vector<glm::dvec2> all = {{0, 0}, {kW, 0}, {kW, kH}, {0, kH}};
  SelectRequest r;
  r.kind = SelectRequest::Kind::kLasso;
  r.polygon = all;
  apply(d, r, c);
  Result<std::vector<std::uint8_t>> vis = d.visible_nodes(c.camera, kW, kH);
  REQUIRE(vis.ok());
  Result<select::LassoResult> in = select::lasso_select(all, d.model(), c.camera, kW, kH);
  REQUIRE(in.ok());
  std::vector<std::uint8_t> want = bits(in->mask);
  for (std::size_t n = 0; n < want.size(); ++n) want[n] = want[n] && (*vis)[n];
  CHECK(bits(d.node_selection()) == want);
  CHECK(select::mask_count(want) < select::mask_count(in->mask));  // some are hidden
  CHECK(select::mask_count(want) > 0);
}

TEST_CASE("selection tool: visible only with a part hidden: the hidden part hides nothing") {
  edit::Document d = generated(generate::Preset::kSample);
  SelectContext c = front_view(d);
  c.camera = fit_camera(d.model().bounding_box(), ViewPreset::kIso, double(kW) / kH, true);
  c.visible_only = true;
  PartVisibility parts;
  parts.reset(3);
  parts.set_shown(0, false);  // the rail, over the closing plate
  c.part_visible = parts.mask();
  SelectRequest r;
  r.kind = SelectRequest::Kind::kBox;
  r.polygon = box_polygon({0, 0}, {kW, kH});
  apply(d, r, c);
  // The reference: the same view of a document whose rail is deleted.
  io::Deck deck;
  deck.model = d.model();
  for (std::size_t s = 0; s < deck.model.shells.size(); ++s)
    if (deck.model.shells.part[s] == 0) deck.model.shells.flags[s] |= kShellDeleted;
  edit::Document without(std::move(deck));
  Result<std::vector<std::uint8_t>> vis = without.visible_nodes(c.camera, kW, kH);
  REQUIRE(vis.ok());
  CHECK(bits(d.node_selection()) == bits(*vis));
  // The rail did hide some of the plate's nodes: without the part tree they would be left out.
  Result<std::vector<std::uint8_t>> all = d.visible_nodes(c.camera, kW, kH);
  REQUIRE(all.ok());
  std::size_t uncovered = 0;
  for (std::size_t n = 0; n < vis->size(); ++n) uncovered += (*vis)[n] && !(*all)[n];
  MESSAGE(uncovered << " nodes visible only with the rail hidden");
  CHECK(uncovered > 0);
}

TEST_CASE("selection tool: a box selects the nodes projected inside it; a click or Esc selects nothing") {
  edit::Document d = generated(generate::Preset::kRail);
  const SelectContext c = front_view(d);
  const Model& m = d.model();
  std::optional<SelectRequest> r = draw(DragTool::kBox, {{500, 420}, {300, 300}, {200.5, 150.5}}, false, false);
  REQUIRE(r);
  CHECK(r->kind == SelectRequest::Kind::kBox);
  REQUIRE(r->polygon.size() == 4);
  CHECK(r->polygon[0] == glm::dvec2(200.5, 150.5));
  CHECK(r->polygon[2] == glm::dvec2(500, 420));
  apply(d, *r, c);
  const std::vector<std::uint8_t> sel = bits(d.node_selection());
  std::size_t inside = 0, checked = 0;
  for (std::uint32_t n = 0; n < m.nodes.size(); ++n) {
    const glm::dvec2 p = project_to_pixel(c.camera, {m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]}, kW, kH);
    // Away from the box's edges (half a pixel), the answer is plain.
    const double margin = std::min({p.x - 200.5, 500 - p.x, p.y - 150.5, 420 - p.y});
    if (std::abs(margin) < 0.5) continue;
    ++checked;
    const bool in = margin > 0;
    inside += in;
    if (bool(sel[n]) != in) FAIL_CHECK("node " << n << " at " << p.x << ", " << p.y);
  }
  CHECK(inside > 50);
  CHECK(checked > m.nodes.size() * 9 / 10);
  // A click is not a box; Esc drops the drawing.
  CHECK_FALSE(draw(DragTool::kBox, {{300, 300}, {301, 301}}, false, false));
  SelectionTool t;
  t.tool = DragTool::kLasso;
  REQUIRE(t.press({10, 10}));
  t.move({100, 10});
  t.move({100, 100});
  CHECK(t.outline().size() == 3);
  t.cancel();
  CHECK_FALSE(t.active());
  CHECK(t.outline().empty());
  CHECK_FALSE(t.release({10, 100}, false, false));
  // Orbit mode leaves the press to the camera.
  t.tool = DragTool::kOrbit;
  CHECK_FALSE(t.press({10, 10}));
}

TEST_CASE("selection tool: a lasso keeps points kMinStep apart and at most kMaxPoints") {
  SelectionTool t;
  t.tool = DragTool::kLasso;
  REQUIRE(t.press({0, 0}));
  t.move({0.5, 0.5});  // under kMinStep: not kept
  t.move({10, 0});
  CHECK(t.outline().size() == 2);
  for (std::size_t k = 0; k < SelectionTool::kMaxPoints + 100; ++k) t.move({10 + 3.0 * double(k), double(k % 50)});
  CHECK(t.outline().size() == SelectionTool::kMaxPoints);
  t.move({1e300 * 10, 0});  // infinite: ignored
  CHECK(t.outline().size() == SelectionTool::kMaxPoints);
}

TEST_CASE("selection tool: grow, shrink, invert and clear by element rings, in node and element mode") {
  edit::Document d = generated(generate::Preset::kRail, 0.0);
  SelectContext c = front_view(d);
  const Model& m = d.model();
  // An interior node of the top face: the one nearest the middle of the model's box.
  const BoundingBox box = m.bounding_box();
  const Topology& topo = d.topology();
  std::uint32_t seed = 0;
  double best = 1e300;
  for (std::uint32_t n = 0; n < m.nodes.size(); ++n) {
    if (topo.node_shells.row(n).size() != 4) continue;
    const double dx = m.nodes.x[n] - 0.5 * (box.min[0] + box.max[0]), dz = m.nodes.z[n] - box.max[2];
    if (dx * dx + dz * dz < best) best = dx * dx + dz * dz, seed = n;
  }
  SelectRequest r;
  r.kind = SelectRequest::Kind::kExpression;
  r.expression = std::to_string(m.nodes.label[seed]);
  apply(d, r, c);
  CHECK(select::mask_count(d.node_selection()) == 1);
  apply(d, {.kind = SelectRequest::Kind::kGrow, .rings = 1}, c);
  // One ring: every node of the shells around the seed (a 3 x 3 patch of quads).
  std::vector<std::uint8_t> ring(m.nodes.size(), 0);
  for (std::uint32_t s : topo.node_shells.row(seed))
    for (std::uint32_t n : m.shells.nodes[s]) ring[n] = 1;
  CHECK(bits(d.node_selection()) == ring);
  CHECK(select::mask_count(ring) == 9);
  apply(d, {.kind = SelectRequest::Kind::kShrink, .rings = 1}, c);
  CHECK(select::mask_count(d.node_selection()) == 1);
  CHECK(d.node_selection()[seed] != 0);
  apply(d, {.kind = SelectRequest::Kind::kInvert}, c);
  CHECK(select::mask_count(d.node_selection()) == m.nodes.size() - 1);
  CHECK(d.node_selection()[seed] == 0);
  apply(d, {.kind = SelectRequest::Kind::kClear}, c);
  CHECK(select::mask_count(d.node_selection()) == 0);

  // Element mode: the expression takes the shells whose nodes are all in; grow adds a ring.
  c.target = SelectTarget::kElements;
  r.expression = "shell " + std::to_string(m.shells.label[topo.node_shells.row(seed)[0]]);
  apply(d, r, c);
  CHECK(select::mask_count(d.shell_selection()) == 1);
  apply(d, {.kind = SelectRequest::Kind::kGrow, .rings = 1}, c);
  CHECK(select::mask_count(d.shell_selection()) == 9);  // the quads sharing a corner, and itself
  apply(d, {.kind = SelectRequest::Kind::kShrink, .rings = 1}, c);
  CHECK(select::mask_count(d.shell_selection()) == 1);
  apply(d, {.kind = SelectRequest::Kind::kInvert}, c);
  CHECK(select::mask_count(d.shell_selection()) == m.shells.size() - 1);
  // Nothing to change: an empty edit, not an error.
  Result<edit::Edit> again = selection_edit(d, {.kind = SelectRequest::Kind::kGrow, .rings = 0}, c);
  REQUIRE(again.ok());
}

TEST_CASE("selection tool: a feature click selects core's feature region; Delete deletes the selected shells, undo restores") {
  edit::Document d = generated(generate::Preset::kRail, 0.0);
  SelectContext c = front_view(d);
  const Model& m = d.model();
  SelectRequest r;
  r.kind = SelectRequest::Kind::kFeature;
  r.seed = ShellIndex(0);
  r.crease_deg = 30;
  apply(d, r, c);
  features::FeatureParams params = d.feature_params();
  params.crease_angle_deg = 30;
  const select::FeatureRegion region = select::feature_region(m, d.topology(), ShellIndex(0), params);
  CHECK(region.shells.size() > 10);
  CHECK(region.shells.size() < m.shells.size());
  CHECK(select::to_list(select::NodeMask(d.node_selection())) == region.nodes);
  // Element mode: the region's shells.
  c.target = SelectTarget::kElements;
  apply(d, r, c);
  CHECK(select::to_list(select::ShellMask(d.shell_selection())) == region.shells);
  // A bad seed or angle is an error, not a crash.
  r.seed = ShellIndex(std::uint32_t(m.shells.size()));
  CHECK_FALSE(selection_edit(d, r, c).ok());
  r.seed = ShellIndex(0);
  r.crease_deg = std::nan("");
  CHECK_FALSE(selection_edit(d, r, c).ok());

  const std::size_t live = select::count(select::live_shell_mask(m));
  apply(d, {.kind = SelectRequest::Kind::kDeleteElements}, c);
  CHECK(select::count(select::live_shell_mask(d.model())) == live - region.shells.size());
  for (ShellIndex s : region.shells) CHECK((d.model().shells.flags[s.value] & kShellDeleted) != 0);
  REQUIRE(d.undo().ok());
  CHECK(select::count(select::live_shell_mask(d.model())) == live);
  // Node mode deletes the shells whose nodes are all selected.
  c.target = SelectTarget::kNodes;
  SelectRequest e;
  e.kind = SelectRequest::Kind::kExpression;
  e.expression = "shell " + std::to_string(m.shells.label[5]);
  apply(d, e, c);
  apply(d, {.kind = SelectRequest::Kind::kDeleteElements}, c);
  CHECK(select::count(select::live_shell_mask(d.model())) == live - 1);
  CHECK((d.model().shells.flags[5] & kShellDeleted) != 0);
}

TEST_CASE("selection tool: the lasso leaves out hidden parts' nodes") {
  edit::Document d = generated(generate::Preset::kSample);
  SelectContext c = front_view(d);
  const Model& m = d.model();
  REQUIRE(m.parts.size() == 3);
  PartVisibility parts;
  parts.reset(m.parts.size());
  parts.set_shown(2, false);  // the pillar
  c.part_visible = parts.mask();
  SelectRequest r;
  r.kind = SelectRequest::Kind::kBox;
  r.polygon = box_polygon({0, 0}, {kW, kH});
  apply(d, r, c);
  // Every node of the rail and plate is in the view; none of the pillar's alone.
  select::ShellMask shown = select::live_shell_mask(m);
  for (std::size_t s = 0; s < shown.bytes.size(); ++s) shown.bytes[s] = m.shells.part[s] != 2;
  CHECK(bits(d.node_selection()) == select::nodes_of_shells(m, shown).bytes);
  // Element mode: the shown parts' shells only.
  c.target = SelectTarget::kElements;
  apply(d, r, c);
  CHECK(bits(d.shell_selection()) == shown.bytes);
}

TEST_CASE("selection tool: the expression box's history walks up and down; the live count reports errors inline") {
  ExpressionHistory h;
  CHECK_FALSE(h.older("x"));
  CHECK_FALSE(h.newer());
  h.push("part 1");
  h.push("part 2");
  h.push("part 2");  // a repeat in a row is kept once
  h.push("");
  h.push("1-10");
  CHECK(h.entries() == std::vector<std::string>{"part 1", "part 2", "1-10"});
  CHECK(h.older("typing") == std::optional<std::string>("1-10"));
  CHECK(h.older("1-10") == std::optional<std::string>("part 2"));
  CHECK(h.older("part 2") == std::optional<std::string>("part 1"));
  CHECK_FALSE(h.older("part 1"));
  CHECK(h.newer() == std::optional<std::string>("part 2"));
  CHECK(h.newer() == std::optional<std::string>("1-10"));
  CHECK(h.newer() == std::optional<std::string>("typing"));  // back to what was typed
  CHECK_FALSE(h.newer());
  for (int k = 0; k < int(ExpressionHistory::kMaxEntries) + 20; ++k) h.push(std::to_string(k));
  CHECK(h.entries().size() == ExpressionHistory::kMaxEntries);

  edit::Document d = generated(generate::Preset::kSample);
  const Model& m = d.model();
  LiveCount lc = count_expression(d, "part 2", SelectTarget::kNodes);
  REQUIRE(lc.ok);
  select::ShellMask plate(m.shells.size());
  for (std::size_t s = 0; s < m.shells.size(); ++s) plate.bytes[s] = m.shells.part[s] == 1;
  CHECK(lc.nodes == select::count(select::nodes_of_shells(m, plate)));
  lc = count_expression(d, "part 2", SelectTarget::kElements);
  REQUIRE(lc.ok);
  CHECK(lc.shells == select::count(plate));
  // Half-typed and wrong texts: an error to show, never a crash.
  for (const char* bad : {"part 2 and (", "part 99", "1-", "((((", "lasso", "feature:999999", "\"", "shell", "not"}) {
    lc = count_expression(d, bad, SelectTarget::kNodes);
    CHECK_FALSE(lc.ok);
    CHECK_FALSE(lc.error.empty());
  }
  CHECK_FALSE(count_expression(d, "  ", SelectTarget::kNodes).ok);
}

TEST_CASE("selection tool: --actions' pixel points") {
  auto p = parse_pixel_points("1/2;3.5/-4;5e1/6", 3);
  REQUIRE(p);
  CHECK(p->size() == 3);
  CHECK((*p)[1] == glm::dvec2(3.5, -4));
  CHECK((*p)[2] == glm::dvec2(50, 6));
  CHECK_FALSE(parse_pixel_points("1/2;3/4", 3));
  CHECK_FALSE(parse_pixel_points("1/2;3/4;5", 2));
  CHECK_FALSE(parse_pixel_points("1/2;;3/4", 2));
  CHECK_FALSE(parse_pixel_points("1/2;x/4;5/6", 2));
  CHECK_FALSE(parse_pixel_points("1/2;inf/4;5/6", 2));
  CHECK_FALSE(parse_pixel_points("", 1));
}

TEST_CASE("part tree: rows, visibility and requests on the generated sample") {
  edit::Document d = generated(generate::Preset::kSample);
  const Model& m = d.model();
  const std::vector<PartRow> rows = part_rows(m);
  REQUIRE(rows.size() == 3);
  std::size_t total = 0;
  for (const PartRow& r : rows) {
    std::size_t k = 0;
    for (std::size_t s = 0; s < m.shells.size(); ++s) k += m.shells.part[s] == r.index;
    CHECK(r.shells == k);
    CHECK(r.label == m.parts[r.index].label);
    CHECK(r.title == m.parts[r.index].title);
    CHECK(r.color == engine::part_color(r.index));
    total += r.shells;
  }
  CHECK(total == m.shells.size());
  // generate's thicknesses: rail 1.5, closing plate 1.2, pillar 1.8 (mm, the deck unit).
  CHECK(rows[0].thickness == doctest::Approx(1.5));
  CHECK(rows[1].thickness == doctest::Approx(1.2));
  CHECK(rows[2].thickness == doctest::Approx(1.8));
  CHECK(thickness_text(rows[0]) == "1.5");
  CHECK(part_by_label(m, m.parts[2].label) == std::optional<std::uint32_t>(2));
  CHECK_FALSE(part_by_label(m, 12345));

  PartVisibility v;
  v.reset(3);
  const std::uint64_t g0 = v.generation();
  CHECK(v.all_shown());
  CHECK(apply_part_request(v, {.kind = PartRequest::Kind::kIsolate, .part = 1}));
  CHECK(v.mask() == std::vector<std::uint8_t>{0, 1, 0});
  CHECK_FALSE(apply_part_request(v, {.kind = PartRequest::Kind::kIsolate, .part = 1}));  // no change
  CHECK(apply_part_request(v, {.kind = PartRequest::Kind::kShow, .part = 2}));
  CHECK(apply_part_request(v, {.kind = PartRequest::Kind::kHide, .part = 1}));
  CHECK(v.mask() == std::vector<std::uint8_t>{0, 0, 1});
  CHECK(v.shown_count() == 1);
  CHECK_FALSE(apply_part_request(v, {.kind = PartRequest::Kind::kHide, .part = 3}));  // out of range
  CHECK(apply_part_request(v, {.kind = PartRequest::Kind::kShowAll}));
  CHECK(v.all_shown());
  CHECK(v.generation() > g0);
  v.reset(3);  // the same model: kept
  CHECK(v.all_shown());

  // A deleted shell no longer counts.
  edit::SetShellFlags del;
  del.shells = {ShellIndex(0)};
  del.old_flags = {m.shells.flags[0]};
  del.new_flags = {std::uint8_t(m.shells.flags[0] | kShellDeleted)};
  edit::Edit e;
  e.description = "delete one";
  e.changes.push_back(del);
  REQUIRE(d.apply_step(std::move(e)).ok());
  CHECK(part_rows(d.model())[m.shells.part[0]].shells == rows[m.shells.part[0]].shells - 1);
}

TEST_CASE("part tree: rows of a real deck (car6_crash.k: 8 parts, thicknesses from *SECTION_SHELL)") {
  const std::filesystem::path deck = std::filesystem::path(MW_MODELS_DIR) / "lsdyna" / "car6_crash.k";
  if (!std::filesystem::exists(deck)) {
    MESSAGE("no " << deck.string() << ": real-deck part tree test skipped");
    return;
  }
  Result<edit::Document> d = edit::Document::open(deck);
  REQUIRE(d.ok());
  const Model& m = d->model();
  const std::vector<PartRow> rows = part_rows(m);
  REQUIRE(rows.size() == 8);
  std::size_t total = 0;
  for (const PartRow& r : rows) total += r.shells;
  CHECK(total == 1534);  // `meshwright info` of the deck
  auto row = [&](Label label) -> const PartRow& {
    const auto p = part_by_label(m, label);
    REQUIRE(p);
    return rows[*p];
  };
  CHECK(row(1).shells == 420);
  CHECK(row(1).thickness == doctest::Approx(2.0));
  CHECK(row(5).shells == 112);
  CHECK(row(5).thickness == doctest::Approx(5.0));
  CHECK(row(8).shells == 590);
  for (const PartRow& r : rows) {
    CHECK(r.material == m.parts[r.index].material);
    if (m.parts[r.index].material_index < m.materials.name.size())
      CHECK(r.material_name == m.materials.name[m.parts[r.index].material_index]);
  }
}
