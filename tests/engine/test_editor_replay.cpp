// The editor driven end to end by an input replay (issue #16; docs/editor-replay.md): under a
// virtual X display with lavapipe, the editor opens a generated rail and plays a lasso drawn
// through points placed at a node (L, a press, moves, the release), a click that places the
// manipulator, a click on the panel's "relax on release" checkbox (ImGui sees replayed events),
// a drag of the manipulator's arrow, R (a relax on the worker, waited for), Ctrl+Z, Ctrl+S and
// a click on the replace question's button, then quits. The saved deck must be exactly the
// deformation of the lasso's nodes recomputed here without a window (DeformTool::move_exactly,
// i.e. deform_edit, with the drag's distance the editor printed): every byte the same, the
// moved nodes' lines the only ones that differ from the deck as opened, each moved node moved
// along the grab's normal. Screenshots at three steps are compared with baselines.
// Skipped (with a message) where xvfb-run is not installed. Run time: some 30 s here, six editor
// starts of 3 to 5 s each on lavapipe (the session itself about 12 s of 45 frames).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/edit/document.h"
#include "core/model/units.h"
#include "core/quality/criteria.h"
#include "editor/app/deform_tool.h"
#include "tests/engine/editor_session.h"
#include "tests/engine/image_compare.h"

namespace mw {
namespace {

constexpr const char* kNode = "2988";  // a node on the rail's side wall, in the middle

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The text after `prefix` up to the end of its line in the editor's log ("" when absent).
std::string after(const std::string& log, const std::string& prefix) {
  const std::size_t at = log.find(prefix);
  if (at == std::string::npos) return {};
  const std::size_t b = at + prefix.size();
  return log.substr(b, log.find('\n', b) - b);
}

// The edited view (right of the panel, whose widgets others keep adding) of a screenshot, at
// half resolution (2 x 2 pixels averaged): baselines a quarter the size, the same rule.
std::vector<std::uint8_t> view_of(const test::Image& im, int& w, int& h) {
  w = (im.w - test::kEditorPanel) / 2, h = im.h / 2;
  std::vector<std::uint8_t> px(std::size_t(w) * std::size_t(h) * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 4; ++c) {
        int sum = 0;
        for (int k = 0; k < 4; ++k) sum += im.at(test::kEditorPanel + 2 * x + (k & 1), 2 * y + (k >> 1))[c];
        px[4 * (std::size_t(y) * std::size_t(w) + std::size_t(x)) + std::size_t(c)] = std::uint8_t((sum + 2) / 4);
      }
  return px;
}

// Baseline tolerances (see image_compare.h for the per-channel and pixel-fraction rule): the
// screenshots are lavapipe's rendering of the deck plus ImGui's overlay over the view (the
// lasso outline, the manipulator), deterministic on one machine except for overlapping quality
// glyphs, which the compute pass appends in a varying order (up to ~50 pixels, see
// test_editor.cpp). The image_compare defaults (8 of 255 per channel, 0.5 % of the pixels, i.e.
// some 1100 of the half-resolution view's 219,350) take that and LLVM's edge differences, and
// still fail on a moved region (the drag changes thousands of them) or a lost selection.
constexpr int kChannel = test::kChannelTolerance;
constexpr double kFraction = test::kPixelFraction;

}  // namespace

TEST_CASE("editor replay: lasso, arrow drag, relax, undo and save by replayed mouse and keys; the saved deck exactly the drag") {
  if (!test::have_xvfb()) return;
  const auto deck = test::rail_deck("editor_replay");
  const auto dir = deck.parent_path();
  const auto original = dir / "rail.original.k";
  std::filesystem::copy_file(deck, original, std::filesystem::copy_options::overwrite_existing);
  const auto selection = dir / "selection.txt";
  std::filesystem::remove(selection);
  for (const char* png : {"lasso.png", "dragged.png", "relaxed.png", "undone.png"}) std::filesystem::remove(dir / png);
  const std::string n = kNode;
  const std::string replay =
      "# tests/engine/test_editor_replay.cpp\n"
      "f3 key l                               # the lasso tool\n"
      "+1 press left node " + n + " -70 -45   # a lasso around the node, closed on release\n"
      "+1 move node " + n + " 70 -45\n"
      "+1 move node " + n + " 70 45\n"
      "+1 move node " + n + " -70 45\n"
      "+1 release left\n"
      "+1 key l                               # back to orbit and pick\n"
      "+1 action replay-dump-selection:" + selection.string() + "\n"
      "+1 screenshot " + (dir / "lasso.png").string() + "\n"
      "+1 click left node " + n + "           # pick: the manipulator on the node\n"
      "+2 click left widget \"relax on release\"  # the panel's checkbox: off\n"
      "+2 drag left arrow by 0 -40 steps 8    # the arrow, up the screen: into the rail\n"
      "+1 move 700 790                        # the cursor off the widget (no hover colour)\n"
      "+1 screenshot " + (dir / "dragged.png").string() + "\n"
      "key r                                  # relax the whole model (the worker)\n"
      "wait-idle 120\n"
      "+1 screenshot " + (dir / "relaxed.png").string() + "\n"
      "key ctrl+z                             # undo the relax\n"
      "+1 screenshot " + (dir / "undone.png").string() + "\n"
      "key ctrl+s                             # save: the deck exists, so it asks\n"
      "click left widget \"Replace\"\n"
      "+2 quit\n";
  const auto replay_file = dir / "session.replay";
  { std::ofstream(replay_file) << replay; }
  const auto frames = dir / "frames.txt";
  const test::EditorRun run = test::run_editor(
      deck, "--recover no --replay '" + replay_file.string() + "' --frame-log '" + frames.string() + "'", dir / "final.png");
  REQUIRE_MESSAGE(run.rc == 0, run.log);
  INFO(run.log);
  CHECK(run.log.find("status: lasso (replace): select nodes") != std::string::npos);
  CHECK(run.log.find("manipulator: manipulator on node " + n) != std::string::npos);
  CHECK(run.log.find("status: deformed: ") != std::string::npos);
  CHECK(run.log.find("status: relaxed: ") != std::string::npos);
  CHECK(run.log.find("status: undone: relax") != std::string::npos);
  CHECK(run.log.find("status: saved " + deck.string()) != std::string::npos);
  // The frame log: a line per frame, the drag's preview frames and the release that moved the model.
  const std::string log = read_text(frames);
  CHECK(log.find(" first") != std::string::npos);
  CHECK(log.find("move preview") != std::string::npos);
  CHECK(log.find("release:left model") != std::string::npos);

  // The drag as the editor applied it: the arrow's distance (deck unit), the lasso's nodes.
  const std::string motion = after(run.log, "replay: drag ended after the motion normal ");
  REQUIRE_MESSAGE(!motion.empty(), run.log);
  const double distance = std::stod(motion);
  CHECK(distance < -20);  // 40 pixels up the screen: some 40 mm into the rail
  CHECK(distance > -80);
  const std::vector<std::string> labels = lines_of(read_text(selection));
  REQUIRE(labels.size() > 100);
  CHECK(std::find(labels.begin(), labels.end(), n) != labels.end());

  // The same edit without a window: the lasso's nodes selected, the manipulator on the node,
  // relax on release off, the arrow moved by the same distance, saved through the same writer.
  Result<edit::Document> expected = edit::Document::open(original);
  REQUIRE(expected.ok());
  const Model& m = expected->model();
  std::vector<std::uint8_t> mask(m.nodes.size(), 0);
  const std::set<std::string> chosen(labels.begin(), labels.end());
  std::size_t node = m.nodes.size();
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const std::string label = std::to_string(m.nodes.label[i]);
    mask[i] = chosen.count(label) > 0;
    if (label == n) node = i;
  }
  REQUIRE(node < m.nodes.size());
  Result<edit::Edit> select = edit::select_nodes_edit(*expected, mask, edit::SelectMode::kReplace);
  REQUIRE(select.ok());
  REQUIRE(expected->apply_step(std::move(*select)).ok());
  editor::DeformTool tool;
  REQUIRE(tool.lock(*expected, NodeIndex(std::uint32_t(node))).ok());
  const Vec3 normal = editor::node_normal(*expected, NodeIndex(std::uint32_t(node)));
  editor::DeformPanel panel;
  panel.relax_on_release = false;
  quality::Criteria criteria = quality::crash_preset();
  quality::scale_lengths(criteria, 1.0 / mm_per_unit(resolve_length_unit(m, std::nullopt).length));
  Result<editor::ReleaseReport> r = tool.move_exactly(*expected, editor::Handle::kArrow, {distance, 0, 0}, panel, criteria);
  REQUIRE(r.ok());
  const auto reference = dir / "expected.k";
  std::filesystem::remove(reference);
  REQUIRE(expected->save(reference).ok());
  const std::string saved = read_text(deck), want = read_text(reference), before = read_text(original);
  CHECK_MESSAGE(saved == want, "the saved deck differs from the drag recomputed headless");

  // And what changed is the drag only: the lines of the moved nodes, moved along the normal.
  Result<edit::Document> got = edit::Document::open(deck), was = edit::Document::open(original);
  REQUIRE(got.ok());
  REQUIRE(was.ok());
  const Model& g = got->model();
  const Model& o = was->model();
  REQUIRE(g.nodes.size() == o.nodes.size());
  std::set<std::string> moved;
  double worst_off_normal = 0, longest = 0;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const Vec3 d{g.nodes.x[i] - o.nodes.x[i], g.nodes.y[i] - o.nodes.y[i], g.nodes.z[i] - o.nodes.z[i]};
    if (d.x == 0 && d.y == 0 && d.z == 0) continue;
    moved.insert(std::to_string(g.nodes.label[i]));
    const double along = d.x * normal.x + d.y * normal.y + d.z * normal.z;
    const Vec3 off{d.x - along * normal.x, d.y - along * normal.y, d.z - along * normal.z};
    worst_off_normal = std::max(worst_off_normal, std::sqrt(off.x * off.x + off.y * off.y + off.z * off.z));
    longest = std::max(longest, std::abs(along));
    CHECK(along * distance >= 0);  // the drag's way
    CHECK(mask[i] == 1);           // only the lasso's nodes
  }
  CHECK(moved.size() == r->deform.nodes_moved);
  CHECK(moved.size() > 100);
  CHECK(worst_off_normal < 1e-6);  // along the grab's normal (the deck's 16-character fields round ~1e-13)
  CHECK(longest <= std::abs(distance) + 1e-9);
  CHECK(longest > 0.9 * std::abs(distance));  // the grabbed node itself goes the whole way
  const std::vector<std::string> a = lines_of(before), b = lines_of(saved);
  REQUIRE(a.size() == b.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) continue;
    ++differing;
    CHECK(moved.count(std::to_string(std::stoll(b[i].substr(0, 8)))) == 1);  // a *NODE line of a moved node
  }
  CHECK(differing == moved.size());

  // The screenshots: the view (the panel left out) against the baselines.
  for (const char* png : {"lasso.png", "dragged.png"}) {  // undone: against dragged, below
    CAPTURE(png);
    const test::Image im = test::load_png(dir / png);
    REQUIRE(im.w == 1400);
    int w = 0, h = 0;
    const std::vector<std::uint8_t> view = view_of(im, w, h);
    const test::CompareResult c =
        test::compare_with_baseline(view, w, h, std::string("editor_replay_") + png, dir, kChannel, kFraction);
    CHECK_MESSAGE(c.ok, c.message);
  }
  // Undoing the relax shows the dragged state again; the relax itself shows.
  const test::Image dragged = test::load_png(dir / "dragged.png"), undone = test::load_png(dir / "undone.png");
  const test::Image relaxed = test::load_png(dir / "relaxed.png"), lasso = test::load_png(dir / "lasso.png");
  CHECK(test::view_pixels_differing(dragged, undone) <= 50);
  CHECK(test::view_pixels_differing(dragged, relaxed) > 2000);
  CHECK(test::view_pixels_differing(lasso, dragged) > 2000);
}

TEST_CASE("editor replay: a bad replay is refused with file:line before the window opens, a bad position when it plays") {
  if (!test::have_xvfb()) return;
  const auto deck = test::rail_deck("editor_replay_bad");
  const auto dir = deck.parent_path();
  const auto bad = dir / "bad.replay";
  { std::ofstream(bad) << "f1 move 10 10\nf2 jump 3\n"; }
  const test::EditorRun parse = test::run_editor(deck, "--recover no --replay '" + bad.string() + "'", dir / "bad.png");
  CHECK(parse.rc != 0);
  CHECK_MESSAGE(parse.log.find(bad.string() + ":2: unknown event 'jump'") != std::string::npos, parse.log);
  CHECK(parse.log.find("opened:") == std::string::npos);  // refused before the deck and the window
  { std::ofstream(bad) << "f2 click left node 99999999\n+1 quit\n"; }
  const test::EditorRun play = test::run_editor(deck, "--recover no --replay '" + bad.string() + "'", dir / "bad.png");
  CHECK(play.rc != 0);
  CHECK_MESSAGE(play.log.find(bad.string() + ":1: no node labelled 99999999") != std::string::npos, play.log);
  // (A position that cannot be resolved, e.g. the arrow with no manipulator: test_replay_format.)
}

TEST_CASE("editor replay: --record writes the replayed session's events, which replay to the same picture") {
  if (!test::have_xvfb()) return;
  const auto deck = test::rail_deck("editor_replay_record");
  const auto dir = deck.parent_path();
  const auto script = dir / "orbit.replay", recorded = dir / "recorded.replay";
  std::filesystem::remove(recorded);
  // An orbit (left drag on the model), a zoom and a pan: the camera only.
  { std::ofstream(script) << "f2 drag left view 500 400 by 120 -60 steps 6\n+1 wheel 2\n+1 drag right view 500 400 by -50 30 steps 3\n+2 quit\n"; }
  const test::EditorRun first = test::run_editor(
      deck, "--recover no --replay '" + script.string() + "' --record '" + recorded.string() + "'", dir / "first.png");
  REQUIRE_MESSAGE(first.rc == 0, first.log);
  const std::string text = read_text(recorded);
  CHECK(text.find("press left") != std::string::npos);
  CHECK(text.find("release right") != std::string::npos);
  CHECK(text.find("wheel 2") != std::string::npos);
  // The recording has no quit (the replay's quit is not an input event): one is appended.
  { std::ofstream(recorded, std::ios::app) << "+2 quit\n"; }
  const test::EditorRun again = test::run_editor(deck, "--recover no --replay '" + recorded.string() + "'", dir / "again.png");
  REQUIRE_MESSAGE(again.rc == 0, again.log);
  const test::EditorRun still = test::run_editor(deck, "--recover no --frames 3", dir / "opened.png");
  REQUIRE_MESSAGE(still.rc == 0, still.log);
  const test::Image a = test::load_png(dir / "first.png"), b = test::load_png(dir / "again.png");
  CHECK(test::view_pixels_differing(a, test::load_png(dir / "opened.png")) > 2000);  // the camera moved
  CHECK(test::view_pixels_differing(a, b) <= 50);                                     // the same way twice
}

}  // namespace mw
