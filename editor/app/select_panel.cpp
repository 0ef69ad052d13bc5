// The side panel's selection and part tree sections (select_panel.h).
#include "editor/app/select_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include "core/select/sets.h"

namespace mw::editor {

void draw_selection_section(SelectUi& ui, edit::Document& d, bool shift, bool ctrl, ItemProbe* probe) {
  if (!ImGui::CollapsingHeader("Selection", ImGuiTreeNodeFlags_DefaultOpen)) return;
  int target = int(ui.target);
  ImGui::RadioButton("nodes", &target, 0);
  note_item(probe, "nodes");
  ImGui::SameLine();
  ImGui::RadioButton("elements", &target, 1);
  note_item(probe, "elements");
  ui.target = SelectTarget(target);
  int tool = int(ui.tool.tool);
  ImGui::RadioButton("orbit", &tool, 0);
  note_item(probe, "orbit");
  ImGui::SameLine();
  ImGui::RadioButton("lasso (L)", &tool, 1);
  note_item(probe, "lasso");
  ImGui::SameLine();
  ImGui::RadioButton("box (B)", &tool, 2);
  note_item(probe, "box");
  ImGui::SameLine();
  ImGui::RadioButton("feature", &tool, 3);
  note_item(probe, "feature");
  if (tool != int(ui.tool.tool)) ui.tool.cancel(), ui.tool.tool = DragTool(tool);
  ImGui::Checkbox("visible only", &ui.visible_only);
  note_item(probe, "visible only");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110);
  ImGui::SliderFloat("crease", &ui.crease_deg, 1.0f, 179.0f, "%.0f deg");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("feature region: the crease angle that stops the growth");
  // The expression box: Enter applies, Up / Down walk the history, the count follows the text.
  auto history = [](ImGuiInputTextCallbackData* data) -> int {
    auto* s = static_cast<SelectUi*>(data->UserData);
    std::optional<std::string> text = data->EventKey == ImGuiKey_UpArrow ? s->history.older(data->Buf) : s->history.newer();
    if (text) {
      data->DeleteChars(0, data->BufTextLen);
      data->InsertChars(0, text->c_str());
    }
    return 0;
  };
  ImGui::SetNextItemWidth(-60);
  const bool enter = ImGui::InputTextWithHint("##expr", "1000-1500 | part 3 except lasso", ui.expression,
                                              sizeof ui.expression,
                                              ImGuiInputTextFlags_EnterReturnsTrue | ImGuiInputTextFlags_CallbackHistory,
                                              history, &ui);
  note_item(probe, "expression");
  ImGui::SameLine();
  const bool run = ImGui::Button("select");
  note_item(probe, "select");
  if ((enter || run) && ui.expression[0] != 0) {
    SelectRequest r;
    r.kind = SelectRequest::Kind::kExpression;
    r.expression = ui.expression;
    r.mode = select_mode_from_modifiers(shift, ctrl);
    ui.requests.push_back(std::move(r));
  }
  const std::uint64_t stamp = d.versions().selection;
  if (ui.live_text != ui.expression || ui.live_stamp != stamp || ui.live_target != ui.target) {
    ui.live_text = ui.expression, ui.live_stamp = stamp, ui.live_target = ui.target;
    ui.live = count_expression(d, ui.live_text, ui.target);
  }
  if (ui.live.ok) {
    if (ui.target == SelectTarget::kElements) ImGui::Text("%zu nodes, %zu shells", ui.live.nodes, ui.live.shells);
    else ImGui::Text("%zu nodes", ui.live.nodes);
  } else if (ui.expression[0] != 0) {
    ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(190, 30, 30, 255));
    ImGui::TextWrapped("%s", ui.live.error.c_str());
    ImGui::PopStyleColor();
  }
  auto push = [&](SelectRequest::Kind k) { ui.requests.push_back({.kind = k, .rings = ui.rings}); };
  if (ImGui::Button("clear")) push(SelectRequest::Kind::kClear);
  note_item(probe, "clear");
  ImGui::SameLine();
  if (ImGui::Button("invert")) push(SelectRequest::Kind::kInvert);
  note_item(probe, "invert");
  ImGui::SameLine();
  if (ImGui::Button("grow")) push(SelectRequest::Kind::kGrow);
  note_item(probe, "grow");
  ImGui::SameLine();
  if (ImGui::Button("shrink")) push(SelectRequest::Kind::kShrink);
  note_item(probe, "shrink");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(60);
  ImGui::InputInt("rings", &ui.rings, 0);
  ui.rings = std::clamp(ui.rings, 1, 100);
  if (ImGui::Button("delete selected elements (Del)")) push(SelectRequest::Kind::kDeleteElements);
  note_item(probe, "delete");
  ImGui::Text("%zu nodes, %zu shells selected", select::mask_count(d.node_selection()), select::mask_count(d.shell_selection()));
}

void draw_part_tree_section(SelectUi& ui, const Model& m, const char* unit, bool shift, ItemProbe* probe) {
  if (ui.rows_of != &m || ui.rows_topology != m.versions().topology)
    ui.rows = part_rows(m), ui.rows_topology = m.versions().topology, ui.rows_of = &m;
  ui.parts.reset(m.parts.size());
  const std::string title = "Parts (" + std::to_string(ui.parts.shown_count()) + " of " + std::to_string(m.parts.size()) +
                            " shown)###parts";
  if (!ImGui::CollapsingHeader(title.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) return;
  if (ImGui::Button("show all")) ui.part_requests.push_back({.kind = PartRequest::Kind::kShowAll});
  note_item(probe, "show all");
  ImGui::SameLine();
  ImGui::TextDisabled("thickness [%s]", unit);
  const float line = ImGui::GetFrameHeightWithSpacing();
  ImGui::BeginChild("parts", ImVec2(0, std::min(220.0f, line * float(ui.rows.size() + 1) + 12)), true);
  ImGuiListClipper clipper;  // decks carry thousands of parts
  clipper.Begin(int(ui.rows.size()));
  while (clipper.Step()) {
    for (int i = clipper.DisplayStart; i < clipper.DisplayEnd; ++i) {
      const PartRow& r = ui.rows[std::size_t(i)];
      ImGui::PushID(i);
      bool shown = ui.parts.shown(r.index);
      if (ImGui::Checkbox("##shown", &shown))
        ui.part_requests.push_back({.kind = shown ? PartRequest::Kind::kShow : PartRequest::Kind::kHide, .part = r.index});
      const std::string name = "part " + std::to_string(r.label);
      note_item(probe, (name + " shown").c_str());
      ImGui::SameLine();
      ImGui::ColorButton("##colour", ImVec4(r.color[0], r.color[1], r.color[2], 1.0f), ImGuiColorEditFlags_NoTooltip,
                         ImVec2(14, 14));
      ImGui::SameLine();
      char text[160];
      std::snprintf(text, sizeof text, "%lld %s", (long long)r.label, r.title.substr(0, 40).c_str());
      ImGui::Selectable(text, false, 0, ImVec2(std::max(40.0f, ImGui::GetContentRegionAvail().x - 70), 0));
      note_item(probe, name.c_str());
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("part %lld \"%s\"\n%zu shells, thickness %s %s\nmaterial %s%s%s\ndouble-click: isolate; right click: more",
                          (long long)r.label, r.title.c_str(), r.shells, thickness_text(r).c_str(), unit,
                          r.material == kNoLabel ? "-" : std::to_string(r.material).c_str(), r.material_name.empty() ? "" : " ",
                          r.material_name.c_str());
      if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left))
        ui.part_requests.push_back({.kind = PartRequest::Kind::kIsolate, .part = r.index});
      if (ImGui::BeginPopupContextItem("##part")) {  // right click
        if (ImGui::MenuItem("isolate")) ui.part_requests.push_back({.kind = PartRequest::Kind::kIsolate, .part = r.index});
        if (ImGui::MenuItem(shown ? "hide" : "show"))
          ui.part_requests.push_back({.kind = shown ? PartRequest::Kind::kHide : PartRequest::Kind::kShow, .part = r.index});
        if (ImGui::MenuItem("show all")) ui.part_requests.push_back({.kind = PartRequest::Kind::kShowAll});
        if (ImGui::MenuItem("select it (Shift: add)")) {
          ui.requests.push_back({.kind = SelectRequest::Kind::kExpression,
                                      .mode = shift ? edit::SelectMode::kAdd : edit::SelectMode::kReplace,
                                      .expression = "part " + std::to_string(r.label)});
        }
        ImGui::EndPopup();
      }
      ImGui::SameLine();
      ImGui::Text("%zu", r.shells);
      ImGui::SameLine();
      ImGui::TextDisabled("%s", thickness_text(r).c_str());
      ImGui::PopID();
    }
  }
  ImGui::EndChild();
}

}  // namespace mw::editor
