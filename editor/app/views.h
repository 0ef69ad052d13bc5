// The two synchronized views (issue #16: "two synchronized views side by side (any two states,
// labelled, each fitted to its half)") without ImGui: what each view shows, its label, and the
// positions of a chosen history state kept for its renderer. The camera is shared (one
// Camera for both); the editor fits it to a half's aspect ratio over the boxes of both states.
//
// A view shows the edited document's current state, one of its kept history states (the
// start, or the state after step k: drawn with Renderer::show_positions over the current mesh,
// as compare does, so only states with no mesh change in between), or the reference deck
// (--reference). Units: the deck's length unit. Single-threaded (the UI thread).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/base/result.h"
#include "core/edit/document.h"
#include "editor/app/history_compare.h"

namespace mw::editor {

struct ViewState {
  enum class Kind : std::uint8_t { kCurrent, kHistory, kReference };
  Kind kind = Kind::kCurrent;
  std::uint64_t state = 0;  // kHistory: a history state id (History::base_state() = the start)
  bool operator==(const ViewState&) const = default;
};

// "current", "start", "step 3 (deform rotate)", "reference"; a history state no longer kept:
// "a state no longer kept".
std::string view_state_label(const edit::Document& doc, const ViewState& v);

// The text of --actions view-state: "current", "start", "reference", or K (the history row K:
// 0 = start, K = after step K). kInvalidArgument naming the text (and "no reference deck" when
// there is none).
Result<ViewState> parse_view_state(const edit::Document& doc, bool has_reference, const std::string& text);

// Whether the view can show `v` now: a kept state drawable on the current mesh
// (check_comparable), the reference only when there is one. kInvalidArgument otherwise.
Status check_view_state(const edit::Document& doc, bool has_reference, const ViewState& v);

// The positions of a view's history state, computed when first asked and again after the
// document changed (its state or positions), or when the state chosen changes.
class StateView {
 public:
  // nullptr for the current state (and the reference: it has its own document) or when the
  // state cannot be shown (then `error` says why, when given).
  const StateCompare* shown(const edit::Document& doc, const ViewState& v, std::string* error = nullptr);

 private:
  std::optional<StateCompare> cache_;
};

}  // namespace mw::editor
