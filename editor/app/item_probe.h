// Where a panel drew its named widgets, for the panel tests (tests/editor/imgui_null.h): a panel
// given an ItemProbe notes the rectangle of each widget it names right after drawing it, and a
// test clicks there through ImGui's input (a real click, not a call of the panel's handler).
// Without a probe (the editor) note() costs a null test.
#pragma once

#include <imgui.h>

#include <map>
#include <optional>
#include <string>

namespace mw::editor {

struct ItemRect {
  ImVec2 min, max;
  ImVec2 centre() const { return ImVec2(0.5f * (min.x + max.x), 0.5f * (min.y + max.y)); }
};

struct ItemProbe {
  std::map<std::string, ItemRect> items;  // as of the last frame that drew them
  std::optional<ItemRect> find(const std::string& name) const {
    const auto it = items.find(name);
    return it == items.end() ? std::nullopt : std::optional<ItemRect>(it->second);
  }
};

// Notes the last ImGui item (just drawn) under `name`.
inline void note_item(ItemProbe* probe, const char* name) {
  if (probe) probe->items[name] = ItemRect{ImGui::GetItemRectMin(), ImGui::GetItemRectMax()};
}

}  // namespace mw::editor
