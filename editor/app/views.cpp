// The two views' states. See views.h.
#include "editor/app/views.h"

#include "core/edit/history.h"

namespace mw::editor {

std::string view_state_label(const edit::Document& doc, const ViewState& v) {
  if (v.kind == ViewState::Kind::kReference) return "reference";
  const edit::History& h = doc.history();
  if (v.kind == ViewState::Kind::kCurrent) return "current";
  const std::optional<std::size_t> pos = h.state_position(v.state);
  if (!pos) return "a state no longer kept";
  const std::string now = v.state == h.current_state() ? " = current" : "";
  if (*pos == 0) return "start" + now;
  return "step " + std::to_string(*pos) + " (" + h.steps()[*pos - 1].edit.description + ")" + now;
}

Result<ViewState> parse_view_state(const edit::Document& doc, bool has_reference, const std::string& text) {
  ViewState v;
  if (text == "current") return v;
  if (text == "reference") {
    if (!has_reference) return make_error(ErrorCode::kInvalidArgument, "view state \"reference\": no reference deck (--reference)");
    v.kind = ViewState::Kind::kReference;
    return v;
  }
  const std::vector<HistoryRow> rows = history_rows(doc);
  std::size_t k = 0;
  if (text == "start") {
    k = 0;
  } else if (!text.empty() && text.size() <= 9 && text.find_first_not_of("0123456789") == std::string::npos) {
    k = std::stoul(text);
    if (k >= rows.size())
      return make_error(ErrorCode::kInvalidArgument, "view state " + text + ": the history has rows 0 to " +
                                                         std::to_string(rows.size() - 1));
  } else {
    return make_error(ErrorCode::kInvalidArgument,
                      "view state \"" + text + "\": expected current, start, reference or a history row number");
  }
  v.kind = ViewState::Kind::kHistory;
  v.state = rows[k].state;
  if (Status s = check_view_state(doc, has_reference, v); !s) return s.error();
  return v;
}

Status check_view_state(const edit::Document& doc, bool has_reference, const ViewState& v) {
  switch (v.kind) {
    case ViewState::Kind::kCurrent: return ok_status();
    case ViewState::Kind::kReference:
      return has_reference ? ok_status() : make_error(ErrorCode::kInvalidArgument, "no reference deck (--reference)");
    case ViewState::Kind::kHistory: return check_comparable(doc, v.state);
  }
  return ok_status();
}

const StateCompare* StateView::shown(const edit::Document& doc, const ViewState& v, std::string* error) {
  if (v.kind != ViewState::Kind::kHistory || v.state == doc.history().current_state()) return nullptr;
  const std::uint64_t current = doc.history().current_state(), positions = doc.versions().positions;
  if (cache_ && cache_->state == v.state && cache_->current == current && cache_->positions_version == positions)
    return &*cache_;
  cache_.reset();
  Result<StateCompare> c = compare_state(doc, v.state);
  if (!c) {
    if (error) *error = c.error().to_string();
    return nullptr;
  }
  cache_ = std::move(*c);
  return &*cache_;
}

}  // namespace mw::editor
