// The editor's selection tools and part tree state (select_panel.cpp draws their panel sections,
// editor_select.cpp the rest and applies their requests; the logic is selection_tool.h and
// part_tree.h, tested headless).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "editor/app/part_tree.h"
#include "editor/app/selection_tool.h"

namespace mw::editor {

struct Shown;

struct SelectUi {
  SelectionTool tool;
  SelectTarget target = SelectTarget::kNodes;
  bool visible_only = false;
  float crease_deg = 30.0f;
  int rings = 1;
  // The modifiers --actions' select-with: sets for the following steps (as if held).
  bool action_shift = false, action_ctrl = false;
  char expression[1024] = {};
  ExpressionHistory history;
  LiveCount live;
  std::string live_text;        // the text `live` was counted for
  std::uint64_t live_stamp = 0; // and the selection version (expressions may say "selected", "lasso")
  SelectTarget live_target = SelectTarget::kNodes;
  bool feature_press = false;    // the left button went down in feature mode and is held
  double press_x = 0, press_y = 0;
  std::vector<SelectRequest> requests;  // applied once per frame (Editor::apply_select_requests)

  PartVisibility parts;
  std::vector<PartRow> rows;   // the part tree's rows as of rows_topology
  std::uint64_t rows_topology = 0;
  const Model* rows_of = nullptr;
  std::vector<PartRequest> part_requests;

  // What each view's renderer was given: the parts shown and the selection drawn.
  struct Synced {
    const Shown* shown = nullptr;
    std::uint64_t parts = ~std::uint64_t(0), selection = 0, topology = 0;
    SelectTarget target = SelectTarget::kNodes;
    const void* renderer = nullptr;
  };
  std::array<Synced, 2> synced;
};

}  // namespace mw::editor
