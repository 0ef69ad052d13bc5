// The quality panel (editor/app/quality_panel.h) with ImGui's null backend against a scripted
// document: a threshold typed into the table re-evaluates, with the counts a direct evaluation
// gives; presets and criteria files; per-criterion counts as the evaluator's; histograms over the
// judged shells with the thresholds; the worst list (a click asks to fly to that shell).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "core/quality/evaluator.h"
#include "core/quality/report.h"
#include "editor/app/quality_panel.h"
#include "tests/editor/imgui_null.h"
#include "tests/editor/panel_fixture.h"

using namespace mw;
using namespace mw::editor;
using quality::Criterion;

namespace {

// The editor's side: the panel drawn over the document's evaluation, its criteria requests
// given to the document (editor_quality.cpp set_criteria).
struct Harness {
  edit::Document doc = test::noisy_rail();
  quality::Criteria criteria = quality::crash_preset();
  QualityPanel panel;
  ItemProbe probe;
  test::ImGuiNull ui{1400, 3000};  // as tall as the window: ImGui hovers only within the display
  std::vector<ShellIndex> flown;
  bool glyphs = true;

  Harness() { panel.probe = &probe; }
  void draw() {
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(330, 3000));  // tall: every row on screen, none clipped
    ImGui::Begin("Meshwright");
    panel.draw(doc.model(), doc.quality(criteria), criteria, 1.0, glyphs);
    ImGui::End();
    for (QualityRequest& r : panel.take_requests()) {
      if (r.kind == QualityRequest::Kind::kCriteria) criteria = std::move(r.criteria);
      else if (r.kind == QualityRequest::Kind::kFlyTo) flown.push_back(r.shell);
      else glyphs = r.on;
    }
  }
  std::function<void()> drawer() { return [this] { draw(); }; }
  ItemRect item(const std::string& name) {
    ui.settle(drawer());
    const std::optional<ItemRect> r = probe.find(name);
    REQUIRE_MESSAGE(r, name);
    return *r;
  }
};

quality::PartSummary direct_total(edit::Document& doc, const quality::Criteria& c) {
  quality::QualityEvaluator q;
  q.evaluate(doc.model(), doc.topology(), c);
  return q.total();
}

}  // namespace

TEST_CASE("quality panel: a threshold typed into the table changes the counts as a direct evaluation does") {
  Harness h;
  const quality::PartSummary before = h.doc.quality(h.criteria).total();
  const std::uint32_t skew_fail_before = before.criteria[std::size_t(Criterion::kSkew)].failures;
  REQUIRE(skew_fail_before > 0);
  // The skew failure threshold, 40 deg in the crash preset (warning 34), typed as 36.
  const ItemRect field = h.item("skew.failure");
  h.ui.click(field.centre(), h.drawer());
  h.ui.type("36", h.drawer());
  CHECK(h.criteria.defaults[Criterion::kSkew].failure == 36.0);
  const quality::PartSummary after = h.doc.quality(h.criteria).total();
  const quality::PartSummary direct = direct_total(h.doc, h.criteria);
  CHECK(after.failed == direct.failed);
  CHECK(after.warned == direct.warned);
  CHECK(after.criteria[std::size_t(Criterion::kSkew)].failures == direct.criteria[std::size_t(Criterion::kSkew)].failures);
  CHECK(after.criteria[std::size_t(Criterion::kSkew)].failures > skew_fail_before);
  CHECK(after.failed >= before.failed);
  // Emptied, the warning level is unset: no shell warns for skew any more.
  h.ui.click(h.item("skew.warning").centre(), h.drawer());
  h.ui.press(ImGuiKey_Backspace, h.drawer());
  h.ui.press(ImGuiKey_Enter, h.drawer());
  CHECK(std::isnan(h.criteria.defaults[Criterion::kSkew].warning));
  CHECK(h.doc.quality(h.criteria).total().criteria[std::size_t(Criterion::kSkew)].warnings == 0);
  // Not a number: refused with a message, the criteria as they were.
  h.ui.click(h.item("skew.failure").centre(), h.drawer());
  h.ui.type("1e", h.drawer());
  CHECK(h.criteria.defaults[Criterion::kSkew].failure == 36.0);
  CHECK(h.panel.message().find("skew") != std::string::npos);
  // The model was only judged, never changed.
  CHECK(h.doc.history().undo_count() == 0);
}

TEST_CASE("quality panel: set_threshold_text, presets and criteria files") {
  quality::Criteria c = quality::crash_preset();
  CHECK(set_threshold_text(c, "warpage.warning=7.5").ok());
  CHECK(c.defaults[Criterion::kWarpage].warning == 7.5);
  CHECK(set_threshold_text(c, "warpage=12").ok());
  CHECK(c.defaults[Criterion::kWarpage].failure == 12.0);
  CHECK_FALSE(set_threshold_text(c, "warpage=5").ok());  // below its warning level
  const Status bad_name = set_threshold_text(c, "warpedness=3");
  REQUIRE_FALSE(bad_name.ok());
  CHECK(bad_name.error().to_string().find("warpedness") != std::string::npos);
  CHECK_FALSE(set_threshold_text(c, "warpage=abc").ok());
  CHECK_FALSE(set_threshold_text(c, "warpage").ok());
  CHECK_FALSE(set_threshold_text(c, "warpage=inf").ok());
  CHECK(set_threshold_text(c, "warpage.warning=nan").ok());  // unset: no warning level
  CHECK(std::isnan(c.defaults[Criterion::kWarpage].warning));
  CHECK_FALSE(set_threshold_text(c, "degenerate=1").ok());

  Result<quality::Criteria> m = preset_for_deck("crash", 0.001);  // a deck in metres
  REQUIRE(m.ok());
  CHECK(m->defaults.target_size == doctest::Approx(0.005));
  CHECK_FALSE(preset_for_deck("nope", 1.0).ok());

  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / "quality_panel";
  std::filesystem::create_directories(dir);
  quality::Criteria strict = quality::crash_preset();
  strict.name = "strict";
  // A failure threshold better than the warning one is refused (as a criteria file's would be).
  const Status inverted = set_threshold(strict, Criterion::kAspectRatio, Level::kFailure, 1.5);
  REQUIRE_FALSE(inverted.ok());
  CHECK(inverted.error().to_string().find("warning") != std::string::npos);
  CHECK(strict.defaults[Criterion::kAspectRatio].failure == 5.0);
  REQUIRE(set_threshold(strict, Criterion::kAspectRatio, Level::kWarning, 1.2).ok());
  REQUIRE(set_threshold(strict, Criterion::kAspectRatio, Level::kFailure, 1.5).ok());
  { std::ofstream(dir / "strict.json") << quality::criteria_to_json(strict); }
  Result<quality::Criteria> f = criteria_from_file((dir / "strict.json").string());
  REQUIRE_MESSAGE(f.ok(), f.error().to_string());
  CHECK(f->defaults[Criterion::kAspectRatio].failure == 1.5);
  { std::ofstream(dir / "broken.json") << "{ \"criteria\": { \"warpage\": { \"failure\": \"x\" } } }"; }
  Result<quality::Criteria> broken = criteria_from_file((dir / "broken.json").string());
  REQUIRE_FALSE(broken.ok());
  CHECK(broken.error().to_string().find("broken.json") != std::string::npos);
  CHECK_FALSE(criteria_from_file((dir / "missing.json").string()).ok());
  CHECK_FALSE(criteria_from_file(dir.string()).ok());  // a directory

  // The preset buttons request the preset's criteria.
  Harness h;
  h.criteria = *f;
  h.ui.click(h.item("crash-openradioss").centre(), h.drawer());
  CHECK(h.criteria.name == "crash-openradioss");
}

TEST_CASE("quality panel: histograms over the judged shells, thresholds marked") {
  edit::Document doc = test::noisy_rail();
  const quality::Criteria c = quality::crash_preset();
  const quality::QualityEvaluator& q = doc.quality(c);
  const std::vector<quality::Metric> metrics = judged_metrics(c);
  REQUIRE(!metrics.empty());
  CHECK(std::find(metrics.begin(), metrics.end(), quality::Metric::kWarpage) != metrics.end());
  const MetricHistogram h = metric_histogram(doc.model(), q, c, quality::Metric::kSkew, 30);
  REQUIRE(h.counts.size() == 30);
  CHECK(std::accumulate(h.counts.begin(), h.counts.end(), 0.0) == doctest::Approx(double(h.shells)));
  CHECK(h.shells == doc.model().shells.size());  // all quads, none deleted
  REQUIRE(!h.marks.empty());
  for (const MetricHistogram::Mark& m : h.marks) CHECK((m.value >= h.lo && m.value <= h.hi));
  // The failure line at the preset's skew failure threshold; the shells above it fail skew.
  const auto fail = std::find_if(h.marks.begin(), h.marks.end(), [](const auto& m) { return m.failure; });
  REQUIRE(fail != h.marks.end());
  CHECK(fail->value == c.defaults[Criterion::kSkew].failure);
  // Bins entirely above the failure line hold only failing shells: at most skew's failures.
  const double width = (h.hi - h.lo) / 30;
  double above = 0;
  for (int b = 0; b < 30; ++b)
    if (h.lo + b * width > fail->value) above += h.counts[std::size_t(b)];
  CHECK(above <= double(q.total().criteria[std::size_t(Criterion::kSkew)].failures));
}

TEST_CASE("quality panel: the worst list, a click asks to fly there; the counts per criterion") {
  Harness h;
  const quality::QualityEvaluator& q = h.doc.quality(h.criteria);
  const quality::CheckReport report = quality::make_report(h.doc.model(), q, "crash", {}, 20);
  REQUIRE(report.worst.size() >= 2);
  const std::vector<ShellIndex> worst = worst_shells(h.doc.model(), q, 20);
  REQUIRE(worst.size() == report.worst.size());
  CHECK(worst[1].value == report.worst[1]);
  const ItemRect w2 = h.item("worst 2");
  // Near its left end: the row is as wide as its text, wider than the panel (scrolled sideways).
  h.ui.click(ImVec2(w2.min.x + 30, w2.centre().y), h.drawer());
  REQUIRE(h.flown.size() == 1);
  CHECK(h.flown[0].value == report.worst[1]);
  CHECK(describe_shell(h.doc.model(), q, worst[0]).find("failed") != std::string::npos);
  // The neighbourhood to frame: the shell's nodes and more.
  const auto pts = shell_neighbourhood(h.doc.model(), h.doc.topology(), worst[0]);
  CHECK(pts.size() > 4 * 4);
  const std::uint32_t n0 = h.doc.model().shells.nodes[worst[0].value][0];
  CHECK(std::find(pts.begin(), pts.end(), std::array<double, 3>{h.doc.model().nodes.x[n0], h.doc.model().nodes.y[n0],
                                                                 h.doc.model().nodes.z[n0]}) != pts.end());
  // Glyphs off by the checkbox.
  h.ui.click(h.item("glyphs").centre(), h.drawer());
  CHECK_FALSE(h.glyphs);
}
