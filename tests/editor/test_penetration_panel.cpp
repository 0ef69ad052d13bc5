// The penetration panel (editor/app/penetration_panel.h) with ImGui's null backend on the
// generated overlap sample (the plate penetrates the rail's flanges by 0.2 mm): its check
// button runs the check on the worker, the list per part pair and per worst node, a click on a
// row asks to fly there; the fix runs on the worker and lands as one undo step that leaves
// nothing above the tolerance; a cancelled fix leaves the model bit for bit.
#include <doctest/doctest.h>

#include <atomic>
#include <cstring>
#include <memory>

#include "core/contact/penetration.h"
#include "core/generate/generate.h"
#include "editor/app/penetration_panel.h"
#include "editor/app/worker.h"
#include "editor/common/fields.h"
#include "tests/editor/imgui_null.h"
#include "tests/editor/panel_fixture.h"

using namespace mw;
using namespace mw::editor;

namespace {

edit::Document overlap_document() {
  generate::Options o;
  o.preset = generate::Preset::kOverlap;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  io::Deck deck;
  deck.model = std::move(g->model);
  return edit::Document(std::move(deck));
}

// The editor's side, as editor_penetration.cpp does it.
struct Harness {
  edit::Document doc = overlap_document();
  PenetrationPanel panel;
  ItemProbe probe;
  Worker worker;
  test::ImGuiNull ui;
  std::shared_ptr<const contact::PenetrationReport> report;
  std::vector<NodeIndex> flown_to;
  std::string status;

  Harness() { panel.probe = &probe; }
  void draw() {
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(330, 800));
    ImGui::Begin("Meshwright");
    panel.draw(worker.progress(), "mm");
    ImGui::End();
    for (const PenetrationRequest& r : panel.take_requests()) {
      if (r.kind == PenetrationRequest::Kind::kFlyTo) flown_to.push_back(r.node);
      if (r.kind == PenetrationRequest::Kind::kCancel) worker.cancel();
      if (r.kind == PenetrationRequest::Kind::kCheck) {
        Result<contact::PenetrationOptions> o = penetration_options(doc.model(), panel.settings);
        if (!o) { status = o.error().to_string(); continue; }
        REQUIRE(worker.start("penetration check", penetration_check_job(doc.model(), *o), [this](JobOutcome& out) {
          report = std::any_cast<std::shared_ptr<const contact::PenetrationReport>>(out.result);
          panel.list = penetration_list(doc.model(), *report, "mm");
        }));
      }
      if (r.kind == PenetrationRequest::Kind::kFix) {
        Result<contact::FixParams> p = penetration_fix_params(doc.model(), panel.settings);
        REQUIRE(p.ok());
        REQUIRE(worker.start("penetration fix", penetration_fix_job(doc, *p, quality::crash_preset())));
      }
    }
  }
  std::function<void()> drawer() { return [this] { draw(); }; }
  void click(const std::string& item) {
    ui.frame(drawer());
    const std::optional<ItemRect> r = probe.find(item);
    REQUIRE_MESSAGE(r, item);
    ui.click(r->centre(), drawer());
  }
  std::optional<JobOutcome> finish() {
    worker.wait();
    return worker.poll(&doc);
  }
};

}  // namespace

TEST_CASE("penetration panel: the check lists both part pairs at the planted depth; a row click flies there") {
  Harness h;
  h.click("check");
  REQUIRE(h.worker.busy());
  std::optional<JobOutcome> o = h.finish();
  REQUIRE(o);
  REQUIRE(o->state == JobOutcome::State::kDone);
  CHECK(!o->edit);  // a check changes nothing
  REQUIRE(h.panel.list);
  const PenetrationList& l = *h.panel.list;
  REQUIRE(l.pairs.size() == 2);  // rail nodes into the plate, plate nodes into the rail
  for (const PenetrationPairRow& p : l.pairs) {
    CHECK(p.max_depth == doctest::Approx(0.2).epsilon(1e-6));
    CHECK(p.nodes > 100);
    CHECK(p.perforations == 0);
  }
  CHECK(l.pairs[0].text.find("hat rail") != std::string::npos);
  REQUIRE(!l.worst.empty());
  CHECK(l.worst[0].depth == doctest::Approx(0.2).epsilon(1e-6));
  CHECK(l.summary.find("deepest 0.2 mm") != std::string::npos);
  // The depth field from the same report: the planted depth at the listed node.
  const fields::ScalarField f = fields::penetration_field(h.doc.model(), *h.report, {});
  CHECK(f.values[l.worst[0].node.value] == doctest::Approx(0.2f).epsilon(1e-5));
  h.click("worst 0");
  REQUIRE(h.flown_to.size() == 1);
  CHECK(h.flown_to[0] == l.worst[0].node);
  h.click("pair 1");
  REQUIRE(h.flown_to.size() == 2);
  CHECK(h.flown_to[1] == l.pairs[1].node);
}

TEST_CASE("penetration panel: settings name parts by expression; a bad one is refused naming the box") {
  const edit::Document doc = overlap_document();
  PenetrationSettings s;
  s.parts = "part 2";
  s.against = "part 1";
  Result<contact::PenetrationOptions> o = penetration_options(doc.model(), s);
  REQUIRE(o.ok());
  REQUIRE(o->parts.size() == 1);
  CHECK(o->parts[0].value == 1u);
  s.against = "part 7";
  o = penetration_options(doc.model(), s);
  REQUIRE(!o.ok());
  CHECK(o.error().message.find("penetration against 'part 7'") != std::string::npos);
  s.against.clear();
  s.min_depth = -1;
  CHECK(!penetration_options(doc.model(), s).ok());
}

TEST_CASE("penetration panel: the fix on the worker is one undo step and leaves nothing; undo restores bit for bit") {
  Harness h;
  const test::Positions before(h.doc);
  h.click("fix");
  std::optional<JobOutcome> o = h.finish();
  REQUIRE(o);
  REQUIRE_MESSAGE(o->state == JobOutcome::State::kDone, o->message);
  REQUIRE(o->applied);
  CHECK(h.doc.history().undo_count() == 1);
  CHECK(h.doc.history().undo_step().edit.description.rfind("fix penetrations", 0) == 0);
  const auto r = std::any_cast<std::shared_ptr<const contact::FixResult>>(o->result);
  MESSAGE(fix_summary(*r, "mm"));
  CHECK(r->remaining.empty());
  CHECK(r->stats.newly_failing == 0);
  // Checked again on the document: nothing left.
  Result<contact::PenetrationReport> after = contact::check_penetrations(h.doc.model(), {});
  REQUIRE(after.ok());
  CHECK(after->nodes.empty());
  CHECK(after->perforations.empty());
  REQUIRE(h.doc.undo().ok());
  CHECK(test::Positions(h.doc) == before);
}

TEST_CASE("penetration panel: a cancelled fix changes nothing") {
  edit::Document doc = overlap_document();
  const test::Positions before(doc);
  Result<contact::FixParams> p = penetration_fix_params(doc.model(), {});
  REQUIRE(p.ok());
  Worker worker;
  REQUIRE(worker.start("penetration fix", penetration_fix_job(doc, *p, quality::crash_preset())));
  worker.cancel();
  worker.wait();
  std::optional<JobOutcome> o = worker.poll(&doc);
  REQUIRE(o);
  CHECK(o->state == JobOutcome::State::kCancelled);
  CHECK(!o->applied);
  CHECK(doc.history().undo_count() == 0);
  CHECK(test::Positions(doc) == before);
}
