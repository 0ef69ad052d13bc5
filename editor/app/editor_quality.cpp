// The quality panel's side of the frame loop: new criteria given to the documents (their
// quality() re-evaluates), the camera flown to a worst element and the shell picked, the glyphs,
// and the panel's --actions steps. See editor.h and quality_panel.h.
#include "editor/app/editor.h"

#include <imgui.h>

#include <iostream>
#include <string>

#include "core/camera/camera.h"

namespace mw::editor {

void Editor::draw_quality_panel() {
  const double length_factor = 1.0 / mm_per_unit(doc_->units.length);
  quality_panel_.draw(doc_->model(), doc_->quality(), doc_->criteria, length_factor, ui_.glyphs);
  for (QualityRequest& r : quality_panel_.take_requests()) {
    if (r.kind == QualityRequest::Kind::kCriteria) set_criteria(std::move(r.criteria));
    else if (r.kind == QualityRequest::Kind::kFlyTo) fly_to_shell(r.shell);
    else ui_.glyphs = r.on;
  }
}

void Editor::set_criteria(quality::Criteria criteria) {
  // The criteria judge the model, they do not change it: allowed while a job runs.
  if (ref_) ref_->criteria = criteria;  // both views judged alike
  doc_->criteria = std::move(criteria);
  const quality::PartSummary& t = doc_->quality().total();
  ui_.status = "criteria " + doc_->criteria.name + " applied: " + std::to_string(t.failed) + " shells fail, " +
               std::to_string(t.warned) + " warn";
  dirty_field_ = true;
}

void Editor::fly_to_shell(ShellIndex shell) {
  const Model& m = doc_->model();
  if (shell.value >= m.shells.size()) {
    ui_.status = "no such shell";
    return;
  }
  const std::vector<std::array<double, 3>> nb = shell_neighbourhood(m, doc_->doc.topology(), shell);
  std::vector<glm::dvec3> pts;
  for (const auto& p : nb) pts.push_back({p[0], p[1], p[2]});
  const View& v = edited_view();
  const int w = v.target ? int(v.target->width()) : 800, h = v.target ? int(v.target->height()) : 600;
  // The view's direction kept: only target and distance change, framing the shell's first ring.
  const bool perspective = camera_.perspective;
  camera_ = frame_points(pts, camera_.forward, camera_.up, w, h, PixelRect{0, 0, double(w), double(h)}, perspective, 0.3);
  ui_.pick_text = describe_shell(m, doc_->quality(), shell) + "\n(flown to from the worst elements)";
  const std::uint32_t first = m.shells.nodes[shell.value][0];
  if (first < m.nodes.size()) relax_panel_.picked = NodeIndex(first);  // the hierarchical seed
  ui_.status = "flew to " + describe_shell(m, doc_->quality(), shell);
}

bool Editor::run_quality_action(const std::string& action) {
  if (action.starts_with("quality-threshold:")) {
    quality::Criteria c = doc_->criteria;
    if (Status s = set_threshold_text(c, action.substr(18)); !s) ui_.status = s.error().to_string();
    else set_criteria(std::move(c));
  } else if (action.starts_with("quality-preset:")) {
    Result<quality::Criteria> c = preset_for_deck(action.substr(15), 1.0 / mm_per_unit(doc_->units.length));
    if (!c) ui_.status = c.error().to_string();
    else set_criteria(std::move(*c));
  } else if (action.starts_with("quality-file:")) {
    Result<quality::Criteria> c = criteria_from_file(action.substr(13));
    if (!c) ui_.status = c.error().to_string();
    else set_criteria(std::move(*c));
  } else if (action.starts_with("fly-worst:")) {
    const std::string k = action.substr(10);
    const std::vector<ShellIndex> worst = worst_shells(doc_->model(), doc_->quality(), 1000);
    const std::size_t i = k.empty() || k.size() > 4 || k.find_first_not_of("0123456789") != std::string::npos
                              ? 0
                              : std::size_t(std::stoul(k));
    if (i == 0 || i > worst.size()) ui_.status = "no worst element " + k + " (1 = the worst; " + std::to_string(worst.size()) + " listed)";
    else fly_to_shell(worst[i - 1]);
  } else if (action == "show-panel:quality" || action == "show-panel:relax") {
    (action.ends_with("quality") ? quality_panel_.scroll_into_view : relax_panel_.scroll_into_view) = true;
    ui_.status = "side panel scrolled to " + action.substr(11);
  } else if (action == "quality-glyphs:on" || action == "quality-glyphs:off") {
    ui_.glyphs = action.ends_with(":on");
    ui_.status = ui_.glyphs ? "glyphs on" : "glyphs off";
  } else {
    return false;
  }
  return true;
}

}  // namespace mw::editor
