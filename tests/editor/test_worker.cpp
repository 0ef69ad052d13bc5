// The editor's worker (editor/app/worker.h) and the null-backend harness (imgui_null.h): a relax
// job equals relax_edit bit for bit and is applied by poll() as one undo step; cancelling leaves
// the model bit for bit with no step; a second job is refused while one runs; the load and check
// jobs; a click through ImGui's input reaches a button.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <variant>

#include "core/edit/relax_operation.h"
#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "editor/app/item_probe.h"
#include "editor/app/worker.h"
#include "tests/editor/imgui_null.h"
#include "tests/editor/panel_fixture.h"

using namespace mw;
using namespace mw::editor;

namespace {

const edit::MoveNodes& only_move(const edit::Edit& e) {
  REQUIRE(e.changes.size() == 1);
  REQUIRE(std::holds_alternative<edit::MoveNodes>(e.changes[0]));
  return std::get<edit::MoveNodes>(e.changes[0]);
}

bool same(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace

TEST_CASE("relax job: the edit relax_edit returns, applied once by poll") {
  edit::Document direct = test::noisy_rail();
  edit::Document doc = test::noisy_rail();
  relax::RelaxParams params;
  params.features = doc.feature_params();
  Result<edit::Edit> expected = edit::relax_edit(direct, params);
  REQUIRE(expected.ok());
  const edit::MoveNodes& want = only_move(*expected);
  REQUIRE(!want.nodes.empty());

  Worker w;
  bool finished_called = false;
  REQUIRE(w.start("relax", relax_job(doc, params), [&](JobOutcome& o) { finished_called = o.applied; }));
  CHECK(w.busy());
  CHECK_FALSE(w.start("another", [](JobContext&) { return JobOutcome{}; }));  // one at a time
  w.wait();
  CHECK(doc.history().undo_count() == 0);  // computed, not applied yet
  const std::optional<JobProgress> p = w.progress();  // still shown until poll() takes it
  REQUIRE(p);
  CHECK(p->name == "relax");
  CHECK(p->fraction == 1.0);
  std::optional<JobOutcome> o = w.poll(&doc);
  REQUIRE(o);
  CHECK(o->state == JobOutcome::State::kDone);
  CHECK(o->applied);
  CHECK(finished_called);
  CHECK_FALSE(w.busy());
  CHECK(std::any_cast<relax::RelaxStats>(&o->result) != nullptr);
  REQUIRE(doc.history().undo_count() == 1);
  const edit::MoveNodes& got = only_move(doc.history().undo_step().edit);
  CHECK(got.nodes == want.nodes);
  CHECK(same(got.new_x, want.new_x));
  CHECK(same(got.new_y, want.new_y));
  CHECK(same(got.new_z, want.new_z));
  CHECK_FALSE(w.poll(&doc));  // taken once
}

TEST_CASE("relax job: judged by the criteria given, copied when the job starts") {
  // The editor passes the document's criteria (scaled to the deck's unit); the quality panel may
  // change them while the job runs, so the job must judge by the copy taken at its start.
  edit::Document direct = test::noisy_rail();
  edit::Document doc = test::noisy_rail();
  quality::Criteria strict = quality::crash_preset();
  quality::scale_lengths(strict, 2.0);  // a different guard than relax's default
  relax::RelaxParams params;
  params.features = doc.feature_params();
  params.criteria = &strict;
  Result<edit::Edit> expected = edit::relax_edit(direct, params);
  REQUIRE(expected.ok());
  relax::RelaxParams defaults;
  defaults.features = doc.feature_params();
  Result<edit::Edit> unscaled = edit::relax_edit(direct, defaults);
  REQUIRE(unscaled.ok());
  CHECK_FALSE(same(only_move(*expected).new_x, only_move(*unscaled).new_x));  // the criteria matter here

  auto changing = std::make_unique<quality::Criteria>(strict);
  params.criteria = changing.get();
  Worker w;
  REQUIRE(w.start("relax", relax_job(doc, params)));
  changing.reset();  // the caller's criteria are gone before the job reads them
  w.wait();
  std::optional<JobOutcome> o = w.poll(&doc);
  REQUIRE(o);
  REQUIRE(o->applied);
  const edit::MoveNodes& got = only_move(doc.history().undo_step().edit);
  const edit::MoveNodes& want = only_move(*expected);
  CHECK(got.nodes == want.nodes);
  CHECK(same(got.new_x, want.new_x));
  CHECK(same(got.new_y, want.new_y));
  CHECK(same(got.new_z, want.new_z));
}

TEST_CASE("relax job cancelled: the model bit for bit, no step") {
  edit::Document doc = test::noisy_rail();
  const test::Positions before(doc);
  relax::RelaxParams params;
  params.features = doc.feature_params();
  Worker w;
  REQUIRE(w.start("relax", relax_job(doc, params)));
  w.cancel();
  const std::optional<JobProgress> p = w.progress();
  REQUIRE(p);
  CHECK(p->cancelling);
  w.wait();
  std::optional<JobOutcome> o = w.poll(&doc);
  REQUIRE(o);
  CHECK(o->state == JobOutcome::State::kCancelled);
  CHECK_FALSE(o->applied);
  CHECK(doc.history().undo_count() == 0);
  CHECK(test::Positions(doc) == before);
  // The worker takes the next job afterwards.
  CHECK(w.start("again", [](JobContext&) { return JobOutcome{}; }));
  w.wait();
  CHECK(w.poll(&doc));
}

TEST_CASE("a job's edit that no longer applies is refused, the document unchanged") {
  edit::Document doc = test::noisy_rail();
  relax::RelaxParams params;
  params.features = doc.feature_params();
  Worker w;
  REQUIRE(w.start("relax", relax_job(doc, params)));
  w.wait();
  // The editor never edits while a job runs; should something do so, the stale edit is refused.
  edit::Document other = test::noisy_rail(0.1);
  std::optional<JobOutcome> o = w.poll(&other);
  REQUIRE(o);
  CHECK_FALSE(o->applied);
  CHECK_FALSE(o->apply_error.empty());
  CHECK(other.history().undo_count() == 0);
}

TEST_CASE("load and check jobs") {
  edit::Document doc = test::noisy_rail();
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / "worker";
  std::filesystem::create_directories(dir);
  const auto path = dir / "rail.k";
  REQUIRE(io::export_deck(doc.model(), io::DeckFormat::kLsDyna, path).ok());
  Worker w;
  REQUIRE(w.start("load", load_job(path.string())));
  w.wait();
  std::optional<JobOutcome> o = w.poll(nullptr);
  REQUIRE(o);
  REQUIRE(o->state == JobOutcome::State::kDone);
  auto loaded = std::any_cast<std::shared_ptr<edit::Document>>(o->result);
  REQUIRE(loaded);
  CHECK(loaded->model().shells.size() == doc.model().shells.size());

  REQUIRE(w.start("load", load_job((dir / "missing.k").string())));
  w.wait();
  o = w.poll(nullptr);
  REQUIRE(o);
  CHECK(o->state == JobOutcome::State::kFailed);
  CHECK(o->message.find("missing.k") != std::string::npos);

  const quality::Criteria criteria = quality::crash_preset();
  REQUIRE(w.start("check", check_job(doc.model(), doc.topology(), criteria)));
  w.wait();
  o = w.poll(&doc);
  REQUIRE(o);
  auto q = std::any_cast<std::shared_ptr<quality::QualityEvaluator>>(o->result);
  REQUIRE(q);
  CHECK(q->total().failed == doc.quality(criteria).total().failed);
  CHECK(q->total().warned == doc.quality(criteria).total().warned);
}

TEST_CASE("null backend: a click through ImGui's input presses a button") {
  test::ImGuiNull ui;
  ItemProbe probe;
  int clicks = 0;
  auto draw = [&] {
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(300, 400));
    ImGui::Begin("panel");
    if (ImGui::Button("press me")) ++clicks;
    note_item(&probe, "press me");
    ImGui::End();
  };
  ui.frame(draw);
  REQUIRE(probe.find("press me"));
  CHECK(clicks == 0);
  ui.click(probe.find("press me")->centre(), draw);
  CHECK(clicks == 1);
  ui.click(ImVec2(250, 380), draw);  // beside it
  CHECK(clicks == 1);
}
