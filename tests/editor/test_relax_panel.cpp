// The relaxation panel (editor/app/relax_panel.h) with ImGui's null backend against a scripted
// document: its settings clicked, its start request run as the editor's frame loop runs it (the
// worker, then the document) and compared with relax_edit called directly; restricted to the
// selection only selected nodes move; cancel (a click while the job runs) leaves the model bit
// for bit; the colour maps after a relaxation.
#include <doctest/doctest.h>

#include <cstring>
#include <variant>

#include "core/edit/relax_operation.h"
#include "editor/app/relax_panel.h"
#include "editor/app/worker.h"
#include "tests/editor/imgui_null.h"
#include "tests/editor/panel_fixture.h"

using namespace mw;
using namespace mw::editor;

namespace {

// The editor's side of the panel, as editor_jobs.cpp does it: requests taken after the frame,
// a start run on the worker with relax_setup's parameters, the outcome applied by poll().
struct Harness {
  edit::Document doc = test::noisy_rail();
  RelaxPanel panel;
  ItemProbe probe;
  Worker worker;
  test::ImGuiNull ui;
  std::string status;
  bool cancel_seen = false;

  Harness() { panel.probe = &probe; }
  void draw() {
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(330, 800));
    ImGui::Begin("Meshwright");
    panel.draw(worker.progress(), nullptr, "mm");
    ImGui::End();
    for (const RelaxRequest& r : panel.take_requests()) {
      if (r.kind == RelaxRequest::Kind::kCancel) worker.cancel(), cancel_seen = true;
      if (r.kind != RelaxRequest::Kind::kStart) continue;
      Result<RelaxSetup> s = relax_setup(doc, panel.settings, panel.picked);
      if (!s) { status = s.error().to_string(); continue; }
      REQUIRE(worker.start(s->label, relax_job(doc, s->params)));
    }
  }
  std::function<void()> drawer() { return [this] { draw(); }; }
  void click(const char* item) {
    ui.settle(drawer());
    const std::optional<ItemRect> r = probe.find(item);
    REQUIRE_MESSAGE(r, item);
    ui.click(r->centre(), drawer());
  }
  std::optional<JobOutcome> finish() {
    worker.wait();
    return worker.poll(&doc);
  }
};

const edit::MoveNodes& last_move(const edit::Document& d) {
  const edit::Edit& e = d.history().undo_step().edit;
  REQUIRE(e.changes.size() == 1);
  REQUIRE(std::holds_alternative<edit::MoveNodes>(e.changes[0]));
  return std::get<edit::MoveNodes>(e.changes[0]);
}

bool same(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace

TEST_CASE("relax panel: hierarchical with its settings equals relax_edit called directly") {
  Harness h;
  h.click("hierarchical");
  CHECK(h.panel.settings.method == relax::Method::kHierarchical);
  h.panel.settings.crease_angle_deg = 40;  // typed into the drag field in the editor
  h.panel.settings.max_iterations = 300;
  h.click("start");
  REQUIRE(h.worker.busy());
  std::optional<JobOutcome> o = h.finish();
  REQUIRE(o);
  REQUIRE(o->applied);
  REQUIRE(h.doc.history().undo_count() == 1);

  edit::Document direct = test::noisy_rail();
  relax::RelaxParams p;
  p.features = direct.feature_params();
  p.features.crease_angle_deg = 40;
  p.method = relax::Method::kHierarchical;
  p.max_iterations = 300;
  relax::RelaxStats stats;
  Result<edit::Edit> want = edit::relax_edit(direct, p, {}, &stats);
  REQUIRE(want.ok());
  const edit::MoveNodes& w = std::get<edit::MoveNodes>(want->changes.at(0));
  const edit::MoveNodes& g = last_move(h.doc);
  CHECK(g.nodes == w.nodes);
  CHECK(same(g.new_x, w.new_x));
  CHECK(same(g.new_y, w.new_y));
  CHECK(same(g.new_z, w.new_z));
  CHECK(std::any_cast<relax::RelaxStats>(o->result).seed == stats.seed);
  CHECK(stats.iterations <= 300);
}

TEST_CASE("relax panel: the picked node seeds the hierarchical relaxation") {
  Harness h;
  h.panel.settings.method = relax::Method::kHierarchical;
  // A movable node: one the full relaxation moves.
  edit::Document probe_doc = test::noisy_rail();
  relax::RelaxParams full;
  full.features = probe_doc.feature_params();
  Result<edit::Edit> f = edit::relax_edit(probe_doc, full);
  REQUIRE(f.ok());
  const NodeIndex seed = std::get<edit::MoveNodes>(f->changes.at(0)).nodes.at(10);
  h.panel.picked = seed;
  h.click("start");
  std::optional<JobOutcome> o = h.finish();
  REQUIRE(o);
  REQUIRE(o->applied);
  CHECK(std::any_cast<relax::RelaxStats>(o->result).seed == seed.value);
  // Not movable: refused with a message, nothing started.
  Harness r;
  r.panel.settings.method = relax::Method::kHierarchical;
  r.panel.settings.selection_only = true;
  std::vector<std::uint8_t> mask(r.doc.model().nodes.size(), 0);
  mask[0] = 1;
  Result<edit::Edit> sel = edit::select_nodes_edit(r.doc, mask, edit::SelectMode::kReplace);
  REQUIRE(sel.ok());
  REQUIRE(r.doc.apply_step(std::move(*sel)).ok());
  r.panel.picked = NodeIndex(1);
  r.click("start");
  CHECK_FALSE(r.worker.busy());
  CHECK(r.status.find("picked node") != std::string::npos);
}

TEST_CASE("relax panel: restricted to the selection, only selected nodes move") {
  Harness h;
  const Model& m = h.doc.model();
  std::vector<std::uint8_t> mask(m.nodes.size(), 0);
  std::size_t selected = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = m.nodes.x[i] < 60 ? (++selected, 1) : 0;
  REQUIRE(selected > 50);
  REQUIRE(selected < mask.size() / 2);
  // Nothing selected yet: refused.
  h.click("selected nodes only");
  CHECK(h.panel.settings.selection_only);
  h.click("start");
  CHECK_FALSE(h.worker.busy());
  CHECK(h.status.find("nothing is selected") != std::string::npos);

  Result<edit::Edit> sel = edit::select_nodes_edit(h.doc, mask, edit::SelectMode::kReplace);
  REQUIRE(sel.ok());
  REQUIRE(h.doc.apply_step(std::move(*sel)).ok());
  h.click("start");
  std::optional<JobOutcome> o = h.finish();
  REQUIRE(o);
  REQUIRE(o->applied);
  const edit::MoveNodes& g = last_move(h.doc);
  REQUIRE(!g.nodes.empty());
  for (NodeIndex n : g.nodes) CHECK(mask[n.value] == 1);

  // The same as relax_edit with the selection as the movable mask.
  edit::Document direct = test::noisy_rail();
  relax::RelaxParams p;
  p.features = direct.feature_params();
  p.movable = mask;
  Result<edit::Edit> want = edit::relax_edit(direct, p);
  REQUIRE(want.ok());
  const edit::MoveNodes& w = std::get<edit::MoveNodes>(want->changes.at(0));
  CHECK(g.nodes == w.nodes);
  CHECK(same(g.new_x, w.new_x));
}

TEST_CASE("relax panel: cancel while the job runs leaves the model bit for bit") {
  Harness h;
  const test::Positions before(h.doc);
  h.click("start");
  REQUIRE(h.worker.busy());
  // The cancel button is there while the job runs (or waits to be applied).
  h.ui.frame(h.drawer());
  REQUIRE(h.probe.find("cancel"));
  h.ui.click(h.probe.find("cancel")->centre(), h.drawer());
  CHECK(h.cancel_seen);
  std::optional<JobOutcome> o = h.finish();
  REQUIRE(o);
  CHECK(o->state == JobOutcome::State::kCancelled);
  CHECK_FALSE(o->applied);
  CHECK(h.doc.history().undo_count() == 0);
  CHECK(test::Positions(h.doc) == before);
}

TEST_CASE("relax panel: the displacement and distance maps of a relaxation") {
  Harness h;
  h.click("start");
  std::optional<JobOutcome> o = h.finish();
  REQUIRE(o);
  REQUIRE(o->applied);
  const edit::Edit& step = h.doc.history().undo_step().edit;
  float top = 0;
  const std::vector<float> disp = displacement_map(step, h.doc.model().nodes.size(), &top);
  const edit::MoveNodes& g = last_move(h.doc);
  REQUIRE(top > 0);
  const std::size_t k = g.nodes.size() / 2;
  const double dx = g.new_x[k] - g.old_x[k], dy = g.new_y[k] - g.old_y[k], dz = g.new_z[k] - g.old_z[k];
  CHECK(disp[g.nodes[k].value] == doctest::Approx(std::sqrt(dx * dx + dy * dy + dz * dz)));
  // The distances to the surface before: each at most the node's displacement, some well below.
  Model old = h.doc.model();
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    old.nodes.x[g.nodes[i].value] = g.old_x[i];
    old.nodes.y[g.nodes[i].value] = g.old_y[i];
    old.nodes.z[g.nodes[i].value] = g.old_z[i];
  }
  const Nodes& now = h.doc.model().nodes;
  REQUIRE(h.worker.start("distance", distance_job(old, now.x, now.y, now.z, disp), {}, false));
  CHECK_FALSE(h.worker.blocks_edits());
  h.worker.wait();
  std::optional<JobOutcome> d = h.worker.poll(&h.doc);
  REQUIRE(d);
  const auto* dist = std::any_cast<std::vector<float>>(&d->result);
  REQUIRE(dist);
  REQUIRE(dist->size() == disp.size());
  std::size_t below = 0;
  for (std::size_t i = 0; i < disp.size(); ++i) {
    CHECK((*dist)[i] <= disp[i] * 1.001f + 1e-6f);
    below += (*dist)[i] < 0.5f * disp[i] ? 1 : 0;
  }
  CHECK(below > g.nodes.size() / 2);  // tangential noise relaxed along the surface: mostly on it
}
