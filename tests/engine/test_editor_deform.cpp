// The editor's manipulator end to end (issue #16): under a virtual X display the editor places
// the manipulator on a node of a generated rail (--actions lock:NODE), drags its arrow
// (drag-normal:D: the preview drawn, the model unchanged), releases (one undo step, relaxed in
// the same step when relax on release is on) or cancels (Esc: the view as before, up to the glyphs' drawing order), and
// saves: the saved deck holds exactly DeformTool's move for the same parameters, computed here
// without a window. Skipped (with a message) where xvfb-run is not installed.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/edit/document.h"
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

constexpr const char* kNode = "2988";  // a node on the rail's side wall, in the middle

// Pixels of the view in the manipulator's active colour (editor_deform.cpp: orange 255,140,0).
std::size_t active_pixels(const Image& im) {
  std::size_t k = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = test::kEditorPanel; x < im.w; ++x) {
      const unsigned char* p = im.at(x, y);
      k += std::abs(p[0] - 255) + std::abs(p[1] - 140) + std::abs(p[2] - 0) < 40;
    }
  return k;
}

}  // namespace

TEST_CASE("editor: the manipulator's arrow drag previews, Esc leaves the view as before, release is one step saved exactly") {
  if (!test::have_xvfb()) return;
  const auto deck = test::rail_deck("editor_deform");
  const auto dir = deck.parent_path();
  const std::string lock = std::string("--recover no --actions lock:") + kNode;

  const EditorRun locked = run_editor(deck, lock, dir / "locked.png");
  REQUIRE_MESSAGE(locked.rc == 0, locked.log);
  REQUIRE_MESSAGE(locked.log.find("manipulator on node " + std::string(kNode)) != std::string::npos, locked.log);

  // The preview: the region drawn moved, the widget's arrow active, the model unchanged.
  const EditorRun preview = run_editor(deck, lock + ",drag-normal:15", dir / "preview.png");
  REQUIRE_MESSAGE(preview.rc == 0, preview.log);
  CHECK_MESSAGE(preview.log.find("drag-normal:15: preview: 15 mm along the normal") != std::string::npos, preview.log);
  REQUIRE(preview.quality().size() == 3);
  CHECK(preview.quality()[2] == preview.quality()[0]);
  const Image im_locked = load_png(dir / "locked.png"), im_preview = load_png(dir / "preview.png");
  CHECK(test::view_pixels_differing(im_locked, im_preview) > 2000);
  CHECK(active_pixels(im_preview) > 30);
  CHECK(active_pixels(im_locked) < active_pixels(im_preview));

  // Esc: the same picture as before the drag. Overlapping glyphs are drawn in the order the
  // compute pass appends them, which varies from run to run (test_editor.cpp: a few pixels of
  // the same state differ; 2 to 6 seen here): the same bound as undo's there. The positions
  // themselves come back bit for bit (test_editor_deform_tool, Renderer::show_model_positions).
  constexpr std::size_t kSameState = 50;
  const EditorRun cancelled = run_editor(deck, lock + ",drag-normal:15,cancel", dir / "cancelled.png");
  REQUIRE_MESSAGE(cancelled.rc == 0, cancelled.log);
  CHECK_MESSAGE(cancelled.log.find("cancel: drag cancelled: the model is unchanged") != std::string::npos, cancelled.log);
  const std::size_t after_esc = test::view_pixels_differing(im_locked, load_png(dir / "cancelled.png"));
  MESSAGE("view pixels differing after Esc: " << after_esc);
  CHECK(after_esc <= kSameState);

  // Other edits wait for the drag's end (its session holds the grabbed positions).
  const EditorRun blocked = run_editor(deck, lock + ",drag-normal:5,undo,relax,release", dir / "blocked.png");
  REQUIRE_MESSAGE(blocked.rc == 0, blocked.log);
  CHECK_MESSAGE(blocked.log.find("undo: finish the manipulator's drag (release) or cancel it (Esc) first") != std::string::npos,
                blocked.log);
  CHECK_MESSAGE(blocked.log.find("relax: finish the manipulator's drag") != std::string::npos, blocked.log);
  CHECK_MESSAGE(blocked.log.find("release: deformed: ") != std::string::npos, blocked.log);

  // Release without relaxation, saved: exactly the tool's move computed here on the same deck.
  const auto out = dir / "deformed.k";
  std::filesystem::remove(out);
  const EditorRun saved =
      run_editor(deck, lock + ",relax-on-release:off,drag-normal:15,release,save-as:" + out.string(), dir / "released.png");
  REQUIRE_MESSAGE(saved.rc == 0, saved.log);
  CHECK_MESSAGE(saved.log.find("release: deformed: ") != std::string::npos, saved.log);
  Result<edit::Document> expected = edit::Document::open(deck);
  REQUIRE(expected.ok());
  const Model& m = expected->model();
  const auto it = std::find(m.nodes.label.begin(), m.nodes.label.end(), Label(std::stoll(kNode)));
  REQUIRE(it != m.nodes.label.end());
  editor::DeformTool tool;
  REQUIRE(tool.lock(*expected, NodeIndex(std::uint32_t(it - m.nodes.label.begin()))).ok());
  editor::DeformPanel panel;
  panel.relax_on_release = false;
  quality::Criteria criteria = quality::crash_preset();
  quality::scale_lengths(criteria, 1.0 / mm_per_unit(resolve_length_unit(m, std::nullopt).length));
  Result<editor::ReleaseReport> r = tool.move_exactly(*expected, editor::Handle::kArrow, {15.0, 0, 0}, panel, criteria);
  REQUIRE(r.ok());
  CHECK(r->deform.nodes_moved > 100);
  // The deck format rounds moved positions (16-character fields, ~1e-13 mm here): the reference
  // goes through the same writer, so the two decks must read back bit for bit.
  const auto reference = dir / "expected.k";
  std::filesystem::remove(reference);
  REQUIRE(expected->save(reference).ok());
  Result<edit::Document> got = edit::Document::open(out), want = edit::Document::open(reference);
  REQUIRE(got.ok());
  REQUIRE(want.ok());
  const Model& g = got->model();
  const Model& w = want->model();
  REQUIRE(g.nodes.size() == w.nodes.size());
  auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
  };
  CHECK(same(g.nodes.x, w.nodes.x));
  CHECK(same(g.nodes.y, w.nodes.y));
  CHECK(same(g.nodes.z, w.nodes.z));
  // And the change is the move: the other nodes as read, the moved ones where the tool put them.
  Result<edit::Document> original = edit::Document::open(deck);
  REQUIRE(original.ok());
  std::size_t changed = 0;
  double worst = 0;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const bool moved = g.nodes.x[i] != original->model().nodes.x[i] || g.nodes.y[i] != original->model().nodes.y[i] ||
                       g.nodes.z[i] != original->model().nodes.z[i];
    changed += moved;
    worst = std::max({worst, std::abs(g.nodes.x[i] - m.nodes.x[i]), std::abs(g.nodes.y[i] - m.nodes.y[i]),
                      std::abs(g.nodes.z[i] - m.nodes.z[i])});
  }
  CHECK(changed == r->deform.nodes_moved);
  CHECK(worst < 1e-9);

  // Relax on release (the default): one step, undone by one undo to the quality as opened.
  const EditorRun relaxed = run_editor(deck, lock + ",drag-normal:15,release,undo", dir / "relaxed_undone.png");
  REQUIRE_MESSAGE(relaxed.rc == 0, relaxed.log);
  CHECK_MESSAGE(relaxed.log.find("nodes in the same step (Ctrl+Z undoes)") != std::string::npos, relaxed.log);
  CHECK_MESSAGE(relaxed.log.find(" + relax") != std::string::npos, relaxed.log);  // the undone step: deform + relax
  REQUIRE(relaxed.quality().size() == 5);
  CHECK(relaxed.quality()[4] == relaxed.quality()[0]);
  CHECK(relaxed.quality()[3] != relaxed.quality()[0]);
}

}  // namespace mw
