// The side panel's selection and part tree sections (editor/app/select_panel.h) under ImGui's
// null backend, against a scripted document: clicks and typing produce the requests, and the
// requests applied as the editor's frame loop applies them give the expected selection edits.
#include <doctest/doctest.h>

#include <string>

#include "core/select/sets.h"
#include "editor/app/select_panel.h"
#include "tests/editor/imgui_null.h"
#include "tests/editor/panel_fixture.h"

using namespace mw;
using namespace mw::editor;

namespace {

struct Harness {
  edit::Document doc = sample();
  SelectUi ui;
  ItemProbe probe;
  test::ImGuiNull imgui;

  static edit::Document sample() {
    generate::Options o;
    o.preset = generate::Preset::kSample;
    auto g = generate::generate(o);
    REQUIRE(g.ok());
    io::Deck deck;
    deck.model = std::move(g->model);
    return edit::Document(std::move(deck));
  }
  void draw() {
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(330, 800));
    ImGui::Begin("Meshwright");
    draw_selection_section(ui, doc, false, false, &probe);
    draw_part_tree_section(ui, doc.model(), "mm", false, &probe);
    ImGui::End();
  }
  std::function<void()> drawer() { return [this] { draw(); }; }
  void click(const std::string& item) {
    imgui.frame(drawer());
    const std::optional<ItemRect> r = probe.find(item);
    REQUIRE_MESSAGE(r, item);
    imgui.click(r->centre(), drawer());
  }
  // What Editor::apply_select_requests does with the requests (no view: lasso and box need none here).
  void apply() {
    for (const PartRequest& r : ui.part_requests) apply_part_request(ui.parts, r);
    ui.part_requests.clear();
    SelectContext c;
    c.target = ui.target;
    c.part_visible = ui.parts.mask();
    for (const SelectRequest& r : ui.requests) {
      Result<edit::Edit> e = selection_edit(doc, r, c);
      REQUIRE(e.ok());
      if (!e->empty()) REQUIRE(doc.apply_step(std::move(*e)).ok());
      if (r.kind == SelectRequest::Kind::kExpression) ui.history.push(r.expression);
    }
    ui.requests.clear();
  }
};

}  // namespace

TEST_CASE("select panel: the expression typed shows its live count; Enter requests it; the edit selects its nodes") {
  Harness h;
  h.click("expression");
  h.imgui.type("part 2", h.drawer());
  REQUIRE(h.ui.requests.size() == 1);
  CHECK(h.ui.requests[0].kind == SelectRequest::Kind::kExpression);
  CHECK(h.ui.requests[0].expression == "part 2");
  CHECK(h.ui.requests[0].mode == edit::SelectMode::kReplace);
  // The live count followed the text.
  CHECK(h.ui.live.ok);
  const Model& m = h.doc.model();
  select::ShellMask plate(m.shells.size());
  for (std::size_t s = 0; s < m.shells.size(); ++s) plate.bytes[s] = m.shells.part[s] == 1;
  const std::size_t plate_nodes = select::count(select::nodes_of_shells(m, plate));
  CHECK(h.ui.live.nodes == plate_nodes);
  h.apply();
  CHECK(select::mask_count(h.doc.node_selection()) == plate_nodes);
  CHECK(h.ui.history.entries() == std::vector<std::string>{"part 2"});
  // A half-typed expression: the error is shown, nothing is requested by typing it.
  h.click("expression");
  h.imgui.type(" and (", h.drawer());
  h.imgui.frame(h.drawer());
  CHECK_FALSE(h.ui.live.ok);
  CHECK(h.ui.live.error.find("column") != std::string::npos);
  h.ui.requests.clear();  // its Enter: the editor reports the error as the status
}

TEST_CASE("select panel: invert, grow, shrink, clear and the modes, clicked") {
  Harness h;
  const std::size_t nodes = h.doc.model().nodes.size();
  h.click("invert");
  REQUIRE(h.ui.requests.size() == 1);
  CHECK(h.ui.requests[0].kind == SelectRequest::Kind::kInvert);
  h.apply();
  CHECK(select::mask_count(h.doc.node_selection()) == nodes);
  h.click("clear");
  h.apply();
  CHECK(select::mask_count(h.doc.node_selection()) == 0);
  h.click("elements");
  CHECK(h.ui.target == SelectTarget::kElements);
  h.click("invert");
  h.apply();
  CHECK(select::mask_count(h.doc.shell_selection()) == h.doc.model().shells.size());
  // A patch of the rail (its first 1000 nodes' shells), then a ring less and a ring more.
  h.click("expression");
  h.imgui.type("part 1 and 1-1000", h.drawer());
  h.apply();
  const std::size_t plate = select::mask_count(h.doc.shell_selection());
  CHECK(plate > 0);
  CHECK(plate < h.doc.model().shells.size());
  h.click("shrink");
  REQUIRE(h.ui.requests.size() == 1);
  CHECK(h.ui.requests[0].kind == SelectRequest::Kind::kShrink);
  CHECK(h.ui.requests[0].rings == 1);
  h.apply();
  CHECK(select::mask_count(h.doc.shell_selection()) < plate);
  h.click("grow");
  CHECK(h.ui.requests.at(0).kind == SelectRequest::Kind::kGrow);
  h.apply();
  CHECK(select::mask_count(h.doc.shell_selection()) > 0);
  h.click("lasso");
  CHECK(h.ui.tool.tool == DragTool::kLasso);
  h.click("box");
  CHECK(h.ui.tool.tool == DragTool::kBox);
  h.click("feature");
  CHECK(h.ui.tool.tool == DragTool::kFeature);
  h.click("orbit");
  CHECK(h.ui.tool.tool == DragTool::kOrbit);
  h.click("visible only");
  CHECK(h.ui.visible_only);
  CHECK(h.doc.history().undo_count() == 6);  // each request one undo step
}

TEST_CASE("select panel: the part tree's rows hide and show parts; show all") {
  Harness h;
  h.imgui.frame(h.drawer());
  REQUIRE(h.ui.rows.size() == 3);
  CHECK(h.ui.rows[1].shells > 0);
  h.click("part 2 shown");
  REQUIRE(h.ui.part_requests.size() == 1);
  CHECK(h.ui.part_requests[0].kind == PartRequest::Kind::kHide);
  CHECK(h.ui.part_requests[0].part == 1);
  h.apply();
  CHECK(h.ui.parts.mask() == std::vector<std::uint8_t>{1, 0, 1});
  h.click("part 2 shown");
  h.apply();
  CHECK(h.ui.parts.all_shown());
  h.click("part 3 shown");
  h.apply();
  CHECK_FALSE(h.ui.parts.shown(2));
  h.click("show all");
  h.apply();
  CHECK(h.ui.parts.all_shown());
}
