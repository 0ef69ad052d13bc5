// The editor's rotation tool end to end (issue #16; paper, Fig. 4(b)): under a virtual X display
// the editor takes a rotation axis through a node of a generated rail along x
// (--actions rotate-axis:N/x), drags the ring (rotate-drag:DEG: the preview drawn, the model
// unchanged), cancels (Esc: the view as before) or releases and saves: the saved deck holds
// exactly DeformTool's rotation for the same parameters, computed here without a window.
// Skipped (with a message) where xvfb-run is not installed.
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

}  // namespace mw
