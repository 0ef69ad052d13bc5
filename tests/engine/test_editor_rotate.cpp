// The editor's rotation tool end to end (issue #16; paper, Fig. 4(b)): under a virtual X display
// the editor takes a rotation axis through a node of a generated rail along x
// (--actions rotate-axis:N/x), drags the ring (rotate-drag:DEG: the preview drawn, the model
// unchanged), cancels (Esc: the view as before) or releases and saves: the saved deck holds
// exactly DeformTool's rotation for the same parameters, computed here without a window. Then
// the two views of chosen states (view-state:start/current), the session's steps saved as a
// script that replays (run_script, as `meshwright edit`) to the deck the editor saved, bit for
// bit, and quitting with unsaved changes asked first. Skipped (with a message) where xvfb-run is
// not installed.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/edit/document.h"
#include "core/edit/script.h"
#include "core/model/units.h"
#include "core/quality/criteria.h"
#include "editor/app/deform_tool.h"
#include "tests/engine/editor_session.h"

namespace mw {
namespace {

using test::EditorRun;
using test::Image;
using test::load_png;
using test::run_editor;

constexpr const char* kNode = "2988";  // a node on the rail's top, in the middle

// Pixels of the view in the ring's active colour (editor_deform.cpp: orange 255,140,0).
std::size_t active_pixels(const Image& im) {
  std::size_t k = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = test::kEditorPanel; x < im.w; ++x) {
      const unsigned char* p = im.at(x, y);
      k += std::abs(p[0] - 255) + std::abs(p[1] - 140) + std::abs(p[2] - 0) < 40;
    }
  return k;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("editor: the rotation's ring drag previews, Esc leaves the view as before, release is one step saved exactly") {
  if (!test::have_xvfb()) return;
  const auto deck = test::rail_deck("editor_rotate");
  const auto dir = deck.parent_path();
  const std::string axis = std::string("--recover no --actions rotate-axis:") + kNode + "/x";

  const EditorRun placed = run_editor(deck, axis, dir / "axis.png");
  REQUIRE_MESSAGE(placed.rc == 0, placed.log);
  REQUIRE_MESSAGE(placed.log.find("rotation axis through node " + std::string(kNode) + " along x") != std::string::npos,
                  placed.log);

  const EditorRun preview = run_editor(deck, axis + ",rotate-drag:25", dir / "rotate_preview.png");
  REQUIRE_MESSAGE(preview.rc == 0, preview.log);
  CHECK_MESSAGE(preview.log.find("rotate-drag:25: preview: rotated +25 deg") != std::string::npos, preview.log);
  REQUIRE(preview.quality().size() == 3);
  CHECK(preview.quality()[2] == preview.quality()[0]);  // the model is unchanged
  const Image im_axis = load_png(dir / "axis.png"), im_preview = load_png(dir / "rotate_preview.png");
  CHECK(test::view_pixels_differing(im_axis, im_preview) > 1000);
  CHECK(active_pixels(im_preview) > 100);  // the ring highlighted while dragged
  CHECK(active_pixels(im_axis) < active_pixels(im_preview));

  // Esc: the picture before the drag (up to the glyphs' drawing order, see test_editor_deform.cpp).
  const EditorRun cancelled = run_editor(deck, axis + ",rotate-drag:25,cancel", dir / "rotate_cancelled.png");
  REQUIRE_MESSAGE(cancelled.rc == 0, cancelled.log);
  CHECK_MESSAGE(cancelled.log.find("cancel: drag cancelled: the model is unchanged") != std::string::npos, cancelled.log);
  CHECK(test::view_pixels_differing(im_axis, load_png(dir / "rotate_cancelled.png")) <= 50);

  // Released without relaxation and saved: the tool's rotation computed here on the same deck;
  // rotate-exact gives the same deck.
  const auto out = dir / "rotated.k", exact = dir / "rotated_exact.k";
  std::filesystem::remove(out);
  std::filesystem::remove(exact);
  const EditorRun saved =
      run_editor(deck, axis + ",relax-on-release:off,rotate-drag:25,release,save-as:" + out.string(), dir / "rotated.png");
  REQUIRE_MESSAGE(saved.rc == 0, saved.log);
  CHECK_MESSAGE(saved.log.find("release: deformed: ") != std::string::npos, saved.log);
  const EditorRun saved_exact =
      run_editor(deck, axis + ",relax-on-release:off,rotate-exact:25,save-as:" + exact.string(), dir / "rotated_exact.png");
  REQUIRE_MESSAGE(saved_exact.rc == 0, saved_exact.log);

  Result<edit::Document> expected = edit::Document::open(deck);
  REQUIRE(expected.ok());
  const Model& m = expected->model();
  const auto it = std::find(m.nodes.label.begin(), m.nodes.label.end(), Label(std::stoll(kNode)));
  REQUIRE(it != m.nodes.label.end());
  editor::DeformTool tool;
  editor::AxisSpec spec;
  spec.first = NodeIndex(std::uint32_t(it - m.nodes.label.begin()));
  spec.direction = editor::AxisDirection::kX;
  REQUIRE(tool.set_axis(*expected, spec).ok());
  editor::DeformPanel panel;
  panel.relax_on_release = false;
  quality::Criteria criteria = quality::crash_preset();
  quality::scale_lengths(criteria, 1.0 / mm_per_unit(resolve_length_unit(m, std::nullopt).length));
  Result<editor::ReleaseReport> r = tool.move_exactly(*expected, editor::Handle::kArc, {25.0, 0, 0}, panel, criteria);
  REQUIRE(r.ok());
  CHECK(r->deform.nodes_moved > 100);
  const auto reference = dir / "rotated_expected.k";
  std::filesystem::remove(reference);
  REQUIRE(expected->save(reference).ok());
  Result<edit::Document> got = edit::Document::open(out), got_exact = edit::Document::open(exact),
                         want = edit::Document::open(reference);
  REQUIRE(got.ok());
  REQUIRE(got_exact.ok());
  REQUIRE(want.ok());
  for (const edit::Document* g : {&*got, &*got_exact}) {
    CHECK(same_bits(g->model().nodes.x, want->model().nodes.x));
    CHECK(same_bits(g->model().nodes.y, want->model().nodes.y));
    CHECK(same_bits(g->model().nodes.z, want->model().nodes.z));
  }
}

TEST_CASE("editor: two views of chosen states; the session script replays to the saved deck; quit asks first") {
  if (!test::have_xvfb()) return;
  const auto deck = test::rail_deck("editor_views");
  const auto dir = deck.parent_path();
  const auto script = dir / "session.json", out = dir / "edited.k";
  std::filesystem::remove(script);
  std::filesystem::remove(out);
  // A rotation by the ring with relax on release (deform + relax-local in one step), an exact
  // one without, then start | current side by side.
  const std::string actions = std::string("--recover no --actions rotate-axis:") + kNode +
                              "/x,rotate-drag:25,release,relax-on-release:off,rotate-axis:" + kNode +
                              "/0/1/1,rotate-exact:-12,view-state:start/current,save-script:" + script.string() +
                              ",save-as:" + out.string();
  const EditorRun run = run_editor(deck, actions, dir / "views.png");
  REQUIRE_MESSAGE(run.rc == 0, run.log);
  CHECK_MESSAGE(run.log.find("view-state:start/current: views: start | current") != std::string::npos, run.log);
  CHECK_MESSAGE(run.log.find("script written: " + script.string() + " (2 steps, 3 operations)") != std::string::npos, run.log);
  CHECK_MESSAGE(run.log.find("saved " + out.string()) != std::string::npos, run.log);

  // Both halves draw the rail; they differ (the start has no rotation and no glyphs).
  const Image im = load_png(dir / "views.png");
  const int half = (im.w - test::kEditorPanel) / 2;
  const unsigned char* bg = im.at(test::kEditorPanel + 5, im.h / 2);
  const std::size_t left = test::pixels_unlike(im, bg, test::kEditorPanel, test::kEditorPanel + half, 30, im.h - 40);
  const std::size_t right = test::pixels_unlike(im, bg, test::kEditorPanel + half, im.w, 30, im.h - 40);
  MESSAGE("model pixels: left " << left << ", right " << right);
  CHECK(left > 20000);
  CHECK(right > 20000);
  std::size_t differing = 0;
  for (int y = 30; y < im.h - 40; ++y)
    for (int x = 0; x < half; ++x)
      differing += test::unlike(im.at(test::kEditorPanel + x, y), im.at(test::kEditorPanel + half + x, y));
  CHECK(differing > 5000);

  // The script, run on the deck as opened through meshwright edit's runner, saved through the
  // same writer: the editor's deck bit for bit.
  Result<edit::Script> s = edit::load_script(script);
  REQUIRE_MESSAGE(s.ok(), (s.ok() ? std::string() : s.error().to_string()));
  Result<edit::Document> replay = edit::Document::open(deck);
  REQUIRE(replay.ok());
  REQUIRE(edit::validate_script(*s, replay->model()).ok());
  std::optional<quality::Criteria> criteria =
      edit::script_criteria(s->preset, s->target_size, resolve_length_unit(replay->model(), s->unit));
  REQUIRE(criteria.has_value());
  Result<edit::ScriptRun> ran = edit::run_script(*replay, *s, *criteria);
  REQUIRE_MESSAGE(ran.ok(), (ran.ok() ? std::string() : ran.error().to_string()));
  const auto replayed = dir / "replayed.k";
  std::filesystem::remove(replayed);
  REQUIRE(replay->save(replayed).ok());
  Result<edit::Document> a = edit::Document::open(out), b = edit::Document::open(replayed);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(same_bits(a->model().nodes.x, b->model().nodes.x));
  CHECK(same_bits(a->model().nodes.y, b->model().nodes.y));
  CHECK(same_bits(a->model().nodes.z, b->model().nodes.z));

  // Open another deck (Ctrl+O's path): at once without unsaved steps, asked first with them.
  const auto other = dir / "other.k";
  std::filesystem::copy_file(deck, other, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::remove(dir / "other.k.mwjournal");
  const EditorRun opened = run_editor(deck, "--recover no --actions open:" + other.string(), dir / "opened.png");
  REQUIRE_MESSAGE(opened.rc == 0, opened.log);
  CHECK_MESSAGE(opened.log.find("open:" + other.string() + ": opened " + other.string()) != std::string::npos, opened.log);
  const EditorRun open_asked = run_editor(
      deck, "--recover no --actions rotate-axis:" + std::string(kNode) + "/x,rotate-exact:10,open:" + other.string() +
                ",leave-answer:cancel",
      dir / "open_asked.png");
  REQUIRE_MESSAGE(open_asked.rc == 0, open_asked.log);
  CHECK_MESSAGE(open_asked.log.find("unsaved changes: save, discard or cancel before opening " + other.string()) !=
                    std::string::npos,
                open_asked.log);
  CHECK_MESSAGE(open_asked.log.find("leave-answer:cancel: stayed") != std::string::npos, open_asked.log);

  // Quit with unsaved changes: asked (the window stays, the screenshot is taken); discarded: the
  // editor ends at once, the journal of the discarded steps deleted. Without changes: at once.
  const auto journal = dir / "rail.k.mwjournal";
  const EditorRun asked = run_editor(deck, "--recover no --actions rotate-axis:" + std::string(kNode) + "/x,rotate-exact:10,quit",
                                     dir / "quit_asked.png");
  REQUIRE_MESSAGE(asked.rc == 0, asked.log);
  CHECK_MESSAGE(asked.log.find("quit: unsaved changes: save, discard or cancel before quitting") != std::string::npos, asked.log);
  CHECK(std::filesystem::exists(dir / "quit_asked.png"));
  CHECK(std::filesystem::exists(journal));
  const EditorRun discarded = run_editor(
      deck, "--recover no --actions rotate-axis:" + std::string(kNode) + "/x,rotate-exact:10,quit,leave-answer:discard",
      dir / "quit_discarded.png");
  REQUIRE_MESSAGE(discarded.rc == 0, discarded.log);
  CHECK_MESSAGE(discarded.log.find("leave-answer:discard: unsaved steps discarded") != std::string::npos, discarded.log);
  CHECK_FALSE(std::filesystem::exists(dir / "quit_discarded.png"));
  CHECK_FALSE(std::filesystem::exists(journal));
  const EditorRun clean = run_editor(deck, "--recover no --actions quit", dir / "quit_clean.png");
  REQUIRE_MESSAGE(clean.rc == 0, clean.log);
  CHECK_FALSE(std::filesystem::exists(dir / "quit_clean.png"));
}

}  // namespace mw
