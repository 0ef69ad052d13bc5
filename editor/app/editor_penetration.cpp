// The penetration panel's side of the frame loop (editor/app/penetration_panel.h): the check and
// the fix started on the worker, their outcome (the report behind the list and the depth colour
// map; the fix's edit, applied by poll_worker as one undo step, then a fresh check), the view
// flown to a listed node, and the --actions steps pen-*. See editor.h.
#include "editor/app/editor.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace mw::editor {

void Editor::start_penetration_check() {
  if (worker_.busy()) {
    ui_.status = "penetration check: wait for the running operation or cancel it";
    return;
  }
  Result<contact::PenetrationOptions> options = penetration_options(doc_->model(), penetration_panel_.settings);
  if (!options) {
    ui_.status = options.error().to_string();
    return;
  }
  const std::uint64_t state = doc_->doc.history().current_state();
  auto finished = [this, state](JobOutcome& o) {
    if (o.state != JobOutcome::State::kDone) {
      ui_.status = o.message;
      return;
    }
    penetration_report_ = std::any_cast<std::shared_ptr<const contact::PenetrationReport>>(o.result);
    penetration_state_ = state;
    const char* unit = unit_name(doc_->units.length);
    penetration_panel_.list = penetration_list(doc_->model(), *penetration_report_, unit);
    penetration_panel_.stale = false;
    ui_.status = "penetrations: " + penetration_panel_.list->summary;
    penetration_panel_.map_shown = true;
    ui_.field = FieldChoice::kPenetration;
    dirty_field_ = true;
  };
  worker_.start("penetration check", penetration_check_job(doc_->model(), std::move(*options)), finished);
}

void Editor::start_penetration_fix() {
  if (editing_blocked()) return;
  if (worker_.busy()) {
    ui_.status = "penetration fix: wait for the running operation or cancel it";
    return;
  }
  Result<contact::FixParams> params = penetration_fix_params(doc_->model(), penetration_panel_.settings);
  if (!params) {
    ui_.status = params.error().to_string();
    return;
  }
  auto finished = [this](JobOutcome& o) {
    if (o.state != JobOutcome::State::kDone || !o.apply_error.empty()) {
      ui_.status = o.state == JobOutcome::State::kDone ? "not applied: " + o.apply_error : o.message;
      return;
    }
    const auto r = std::any_cast<std::shared_ptr<const contact::FixResult>>(o.result);
    ui_.status = fix_summary(*r, unit_name(doc_->units.length)) + (o.applied ? " (Ctrl+Z undoes)" : "");
    // The list and the map show the fixed state: the fix's own check of its result.
    penetration_report_ = std::make_shared<const contact::PenetrationReport>(r->after);
    penetration_state_ = doc_->doc.history().current_state();
    penetration_panel_.list = penetration_list(doc_->model(), *penetration_report_, unit_name(doc_->units.length));
    penetration_panel_.stale = false;
    dirty_field_ = true;
  };
  worker_.start("penetration fix", penetration_fix_job(doc_->doc, std::move(*params), doc_->criteria), finished);
}

void Editor::fly_to_node(NodeIndex node) {
  const Model& m = doc_->model();
  if (node.value >= m.nodes.size()) return;
  // Centred on the node, the viewing direction kept, about 30 mean element sizes across.
  const double size = std::max(median_shell_edge(m), 1e-9);
  camera_.target = {m.nodes.x[node.value], m.nodes.y[node.value], m.nodes.z[node.value]};
  const double across = 30 * size;
  camera_.distance = across / (2 * std::tan(camera_.fov_y / 2));
  camera_.ortho_height = across;
  ui_.status = "view at node " + std::to_string(m.nodes.label[node.value]);
}

void Editor::draw_penetration_panel() {
  penetration_panel_.stale = penetration_panel_.list && doc_->doc.history().current_state() != penetration_state_;
  penetration_panel_.draw(worker_.progress(), unit_name(doc_->units.length));
  for (const PenetrationRequest& r : penetration_panel_.take_requests()) {
    switch (r.kind) {
      case PenetrationRequest::Kind::kCheck: start_penetration_check(); break;
      case PenetrationRequest::Kind::kFix: start_penetration_fix(); break;
      case PenetrationRequest::Kind::kCancel: worker_.cancel(); break;
      case PenetrationRequest::Kind::kFlyTo: fly_to_node(r.node); break;
      case PenetrationRequest::Kind::kShowMap:
        ui_.field = r.show ? FieldChoice::kPenetration : FieldChoice::kPart;
        dirty_field_ = true;
        break;
    }
  }
}

fields::ScalarField Editor::penetration_field_of(const Shown& shown) const {
  // The report belongs to the state it was checked at; elsewhere (undone, edited) no map.
  if (&shown != &*doc_ || !penetration_report_ || doc_->doc.history().current_state() != penetration_state_) {
    fields::ScalarField none = fields::displacement_field(shown.model().nodes.size(), {}, shown.units);
    none.title = "penetration depth (check again)";
    return none;
  }
  return fields::penetration_field(shown.model(), *penetration_report_, shown.units);
}

bool Editor::run_penetration_action(const std::string& action) {
  PenetrationSettings& s = penetration_panel_.settings;
  if (action == "pen-check") {
    start_penetration_check();
  } else if (action == "pen-fix") {
    start_penetration_fix();
  } else if (action.starts_with("pen-parts:")) {
    s.parts = action.substr(10), ui_.status = "penetration parts: " + s.parts;
  } else if (action.starts_with("pen-against:")) {
    s.against = action.substr(12), ui_.status = "penetration against: " + s.against;
  } else if (action.starts_with("pen-fly:")) {
    // Row K of the worst nodes (0 = the worst).
    const std::string k = action.substr(8);
    const bool digits = !k.empty() && k.size() < 9 && std::all_of(k.begin(), k.end(), [](char c) { return c >= '0' && c <= '9'; });
    const std::size_t row = digits ? std::stoul(k) : ~std::size_t(0);
    if (!penetration_panel_.list || row >= penetration_panel_.list->worst.size()) ui_.status = "no such row: " + action;
    else fly_to_node(penetration_panel_.list->worst[row].node);
  } else if (action == "pen-map:off") {
    penetration_panel_.map_shown = false;
    ui_.field = FieldChoice::kPart, dirty_field_ = true;
  } else {
    return false;
  }
  return true;
}

}  // namespace mw::editor
