// The quality and relaxation panels in the running editor (xvfb-run + lavapipe, --actions):
// the relaxation runs on the worker (a cancel leaves the model as opened, edits are refused while
// it runs), a threshold edit re-evaluates with the counts a direct evaluation gives, fly-worst
// moves the view onto the worst shell, and the distance map after a hierarchical relaxation
// draws its legend.
#include <doctest/doctest.h>

#include "core/quality/evaluator.h"
#include "editor/app/quality_panel.h"
#include "tests/engine/editor_session.h"

using namespace mw;
using namespace mw::test;

TEST_CASE("editor window: relax on the worker, cancel, edits refused meanwhile; thresholds; fly to the worst") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_panels");
  const auto dir = deck.parent_path();
  const EditorRun opened = run_editor(deck, "--recover no", dir / "opened.png");
  REQUIRE_MESSAGE(opened.rc == 0, opened.log);
  const EditorRun r = run_editor(
      deck, "--recover no --actions quality-threshold:skew=36,jobs-hold:on,relax-start,undo,relax-cancel,wait-idle,fly-worst:1,"
      "quality-threshold:skwe=3,fly-worst:0,relax-panel:crease:abc,quality-file:/nonexistent.json",
      dir / "cancelled.png");
  REQUIRE_MESSAGE(r.rc == 0, r.log);
  CHECK_MESSAGE(r.log.find("relax-start: relaxation started") != std::string::npos, r.log);
  CHECK_MESSAGE(r.log.find("undo: relaxation is running") != std::string::npos, r.log);
  CHECK_MESSAGE(r.log.find("relax-cancel: cancelling relaxation") != std::string::npos, r.log);
  CHECK_MESSAGE(r.log.find("wait-idle: relaxation cancelled") != std::string::npos, r.log);
  CHECK_MESSAGE(r.log.find("fly-worst:1: flew to shell") != std::string::npos, r.log);
  const std::vector<std::string> q = r.quality();
  REQUIRE(q.size() == 12);
  // Bad steps: a message each, nothing changed.
  CHECK_MESSAGE(r.log.find("quality-threshold:skwe=3: threshold 'skwe=3': no criterion named 'skwe'") != std::string::npos, r.log);
  CHECK_MESSAGE(r.log.find("fly-worst:0: no worst element 0") != std::string::npos, r.log);
  CHECK_MESSAGE(r.log.find("relax-panel:crease:abc: bad number") != std::string::npos, r.log);
  CHECK_MESSAGE(r.log.find("quality-file:/nonexistent.json: ") != std::string::npos, r.log);
  // The threshold edit, as a direct evaluation of the deck with skew failing above 36 deg.
  Result<io::Deck> d = io::read_deck(deck);
  REQUIRE(d.ok());
  quality::Criteria c = quality::crash_preset();
  REQUIRE(editor::set_threshold_text(c, "skew=36").ok());
  Topology topo = build_topology(d->model);
  quality::QualityEvaluator direct;
  direct.evaluate(d->model, topo, c);
  const std::string want = "quality: " + std::to_string(direct.total().failed) + " shells failed, " +
                           std::to_string(direct.total().warned) + " warned";
  CHECK(q[1] == want);
  CHECK(q[1] != q[0]);
  // Cancelled: every line after as after the threshold edit (nothing relaxed, nothing undone).
  for (std::size_t k = 2; k < q.size(); ++k) CHECK(q[k] == q[1]);
  // Flown: the view shows another picture than the deck as opened.
  CHECK(view_pixels_differing(load_png(dir / "opened.png"), load_png(dir / "cancelled.png")) > 20000);
}

TEST_CASE("editor window: the distance map after a hierarchical relaxation, with its legend") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_panels_map");
  const auto dir = deck.parent_path();
  const EditorRun r = run_editor(
      deck, "--recover no --frames 9 --actions relax-panel:hierarchical,relax,wait-idle,relax-map:distance,show-panel:relax",
      dir / "distance.png");
  REQUIRE_MESSAGE(r.rc == 0, r.log);
  CHECK_MESSAGE(r.log.find("relax: relaxed: ") != std::string::npos, r.log);
  CHECK_MESSAGE(r.log.find("relax-map:distance: distance to the surface before the relaxation") != std::string::npos, r.log);
  const std::vector<std::string> q = r.quality();
  REQUIRE(q.size() == 6);
  CHECK(q[2] != q[0]);  // relaxed
  // The legend at the bottom right of the view: a white box with the colour bar.
  const Image im = load_png(dir / "distance.png");
  const unsigned char white[4] = {255, 255, 255, 255};
  CHECK(pixels_unlike(im, white, im.w - 380, im.w - 10, im.h - 300, im.h - 20) > 3000);
}
