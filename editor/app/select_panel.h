// The side panel's "Selection" and "Parts" sections (ImGui, no window), so that the panel tests
// (tests/editor, ImGui's null backend) click them: the mode and tool radio buttons, visible
// only, the crease angle, the expression box (Enter applies, Up / Down its history, the live
// count or the parse error inline), clear / invert / grow / shrink / delete, and one row per
// part (shown checkbox, colour, label and title, shells, thickness; double-click isolates,
// right click: isolate, hide / show, show all, select it). They only push requests into
// SelectUi::requests and part_requests; the editor's frame loop applies them
// (Editor::apply_select_requests). `shift`, `ctrl`: the modifiers held (the InputFrame's).
// With a probe, the widgets are noted under: "nodes", "elements", "orbit", "lasso", "box",
// "feature", "visible only", "expression", "select", "clear", "invert", "grow", "shrink",
// "delete", "show all", and per part "part LABEL" (its row) and "part LABEL shown" (its checkbox).
#pragma once

#include "core/edit/document.h"
#include "core/model/model.h"
#include "editor/app/editor_select.h"
#include "editor/app/item_probe.h"

namespace mw::editor {

void draw_selection_section(SelectUi& ui, edit::Document& doc, bool shift, bool ctrl, ItemProbe* probe);
// `unit`: the deck's length unit name, for the thickness column.
void draw_part_tree_section(SelectUi& ui, const Model& model, const char* unit, bool shift, ItemProbe* probe);

}  // namespace mw::editor
