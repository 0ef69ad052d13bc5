// The manipulator in the editor (issue #16; paper, Fig. 3): the deformation panel (requests
// only), the mouse on the widget (requests only), the requests carried out once per frame
// through the document, the drag preview in the edited view's renderer and the widget drawn
// over the view. The logic itself is editor/app/deform_tool.h (tested headless). See editor.h.
#include "editor/app/editor.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/deform/weights.h"

namespace mw::editor {
namespace {

std::string report_line(const edit::DeformReport& r, const char* unit) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%zu nodes moved (max %.3g %s), %zu shells affected: %zu failing, %zu newly failing, %zu newly passing",
                r.nodes_moved, r.max_displacement, unit, r.affected_shells, r.failing_after, r.newly_failing,
                r.newly_passing);
  return buf;
}

}  // namespace

void Editor::draw_deform_panel() {
  if (!ImGui::CollapsingHeader("Deformation (manipulator)", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::Checkbox("a click places the manipulator", &pick_locks_manipulator_);
  if (tool_.locked()) {
    ImGui::SameLine();
    if (ImGui::SmallButton("remove")) deform_requests_.push_back({.kind = DeformRequest::Kind::kUnlock});
  }
  const char* bases[] = {"constant", "linear", "smoothstep", "cosine", "gaussian"};
  int basis = static_cast<int>(deform_panel_.weights.basis);
  if (ImGui::Combo("basis", &basis, bases, 5)) deform_panel_.weights.basis = deform::Basis(basis);
  float plateau = float(deform_panel_.weights.plateau);
  if (ImGui::SliderFloat("plateau", &plateau, 0.0f, 0.95f, "%.2f")) deform_panel_.weights.plateau = plateau;
  if (deform_panel_.weights.basis == deform::Basis::kGaussian) {
    float sigma = float(deform_panel_.weights.sigma);
    if (ImGui::SliderFloat("sigma", &sigma, 0.05f, 2.0f, "%.2f")) deform_panel_.weights.sigma = sigma;
  }
  float damping = float(deform_panel_.weights.damping_width);
  const std::string unit = unit_name(doc_->units.length);
  if (ImGui::InputFloat(("damping [" + unit + "]").c_str(), &damping, 0, 0, "%.3g"))
    deform_panel_.weights.damping_width = std::max(0.0f, damping);
  ImGui::Checkbox("one-directional", &deform_panel_.one_directional);
  if (deform_panel_.one_directional) {
    float dir[3] = {float(deform_panel_.direction.x), float(deform_panel_.direction.y), float(deform_panel_.direction.z)};
    if (ImGui::InputFloat3("direction", dir) && (dir[0] != 0 || dir[1] != 0 || dir[2] != 0))
      deform_panel_.direction = {dir[0], dir[1], dir[2]};
  }
  ImGui::Checkbox("free ends", &deform_panel_.free_ends);
  ImGui::SameLine();
  ImGui::Checkbox("relax on release", &deform_panel_.relax_on_release);
  float radius = float(deform_panel_.region_radius);
  if (ImGui::InputFloat(("radius [" + unit + "]").c_str(), &radius, 0, 0, "%.3g"))
    deform_panel_.region_radius = std::max(0.0f, radius);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("region: the selected nodes; with none, the nodes within this distance of the manipulator\n(0: a tenth of the model's size)");
  // Numeric entry: the same drag, by an exact amount.
  ImGui::BeginDisabled(!tool_.locked() || tool_.dragging());
  ImGui::SetNextItemWidth(110);
  ImGui::InputFloat("##along", &exact_distance_, 0, 0, "%.4g");
  ImGui::SameLine();
  if (ImGui::Button("move along normal"))
    deform_requests_.push_back({.kind = DeformRequest::Kind::kExact, .handle = Handle::kArrow, .amount = {exact_distance_, 0, 0}});
  ImGui::SetNextItemWidth(170);
  ImGui::InputFloat3("##slide", exact_slide_, "%.4g");
  ImGui::SameLine();
  if (ImGui::Button("slide by"))
    deform_requests_.push_back({.kind = DeformRequest::Kind::kExact, .handle = Handle::kDisk,
                                .amount = {exact_slide_[0], exact_slide_[1], exact_slide_[2]}});
  ImGui::EndDisabled();
  ImGui::TextWrapped("%s", deform_text_.c_str());
}

bool Editor::deform_input(double x, double y, bool left, bool pressed_now) {
  View& v = edited_view();
  if (!v.target || !tool_.locked() || compare_.active()) {
    hover_ = Handle::kNone;
    tool_mouse_ = false;
    return false;
  }
  const int w = int(v.target->width()), h = int(v.target->height());
  const glm::dvec2 at(x - v.x, y);
  if (tool_mouse_) {
    if (!left) {
      tool_mouse_ = false;
      deform_requests_.push_back({.kind = DeformRequest::Kind::kRelease});
      return true;
    }
    if (!tool_.dragging()) return true;  // the press was refused: the button is still the tool's
    // The widget as it was grabbed: the document does not change during the drag.
    std::optional<ManipulatorFrame> f = tool_.frame(doc_->doc);
    if (!f) return true;
    fit_to_screen(*f, camera_, h);
    const glm::dvec2 from(tool_press_x_, tool_press_y_);
    if (tool_.handle() == Handle::kArrow) {
      if (const std::optional<double> d = arrow_distance(*f, camera_, w, h, from, at))
        deform_requests_.push_back({.kind = DeformRequest::Kind::kDrag, .amount = {*d, 0, 0}});
    } else if (const std::optional<Vec3> t = disk_vector(*f, camera_, w, h, from, at)) {
      deform_requests_.push_back({.kind = DeformRequest::Kind::kDrag, .amount = *t});
    }
    return true;
  }
  hover_ = Handle::kNone;
  if (at.x < 0 || at.x >= w || at.y < 0 || at.y >= h) return false;
  std::optional<ManipulatorFrame> f = tool_.frame(doc_->doc);
  if (!f) return false;
  fit_to_screen(*f, camera_, h);
  hover_ = hit_test(project_manipulator(*f, camera_, w, h), at);
  if (!pressed_now || hover_ == Handle::kNone) return false;
  tool_mouse_ = true;
  tool_press_x_ = at.x, tool_press_y_ = at.y;
  deform_requests_.push_back({.kind = DeformRequest::Kind::kPress, .handle = hover_});
  return true;
}

void Editor::apply_deform_requests() {
  const std::vector<DeformRequest> requests = std::move(deform_requests_);
  deform_requests_.clear();
  edit::Document& d = doc_->doc;
  const char* unit = unit_name(doc_->units.length);
  auto released = [&](const Result<ReleaseReport>& r) {
    dirty_field_ = true;
    if (!r) {
      ui_.status = "deformation not applied: " + r.error().to_string();
      return;
    }
    if (r->deform.nodes_moved == 0) {
      ui_.status = "nothing moved";
      return;
    }
    ui_.status = "deformed: " + report_line(r->deform, unit) +
                 (r->relaxed ? "; relaxed " + std::to_string(r->relaxed_nodes) + " nodes in the same step" : "") +
                 " (Ctrl+Z undoes)";
    if (!r->message.empty()) ui_.status += "\n" + r->message;
    deform_text_ = "manipulator on node " + std::to_string(d.model().nodes.label[tool_.locked()->value]);
  };
  for (const DeformRequest& q : requests) {
    using K = DeformRequest::Kind;
    switch (q.kind) {
      case K::kLock:
        if (tool_.dragging()) break;
        if (Status s = tool_.lock(d, q.node); !s) deform_text_ = s.error().to_string();
        else deform_text_ = "manipulator on node " + std::to_string(d.model().nodes.label[q.node.value]) +
                            ": drag the arrow (along the normal) or the disk (along the surface); Esc cancels";
        break;
      case K::kUnlock:
        tool_.unlock();
        deform_text_ = "click a node to place the manipulator";
        break;
      case K::kPress:
        if (editing_blocked()) break;
        if (Status s = tool_.press(d, q.handle, deform_panel_, doc_->criteria); !s) {
          ui_.status = "cannot deform: " + s.error().to_string();
          break;
        }
        deform_text_ = std::string("dragging the ") + (q.handle == Handle::kArrow ? "arrow" : "disk") + ": " +
                       std::to_string(tool_.session().grab().nodes().size()) + " nodes in the region";
        break;
      case K::kDrag:
        if (!tool_.dragging()) break;
        if (Status s = tool_.drag(q.amount); !s) {
          deform_text_ = s.error().to_string();
          break;
        }
        ++preview_generation_;
        {
          char buf[96];
          if (tool_.handle() == Handle::kArrow) std::snprintf(buf, sizeof buf, "preview: %.4g %s along the normal; ", q.amount.x, unit);
          else std::snprintf(buf, sizeof buf, "preview: slide (%.3g, %.3g, %.3g) %s; ", q.amount.x, q.amount.y, q.amount.z, unit);
          deform_text_ = buf + report_line(tool_.session().report(), unit);
        }
        break;
      case K::kRelease: {
        if (!tool_.dragging()) break;
        // The preview's nodes back to the model's first: then the upload after the step writes
        // the moved nodes only (with the override still on, a model change uploads every node).
        View& v = edited_view();
        if (v.renderer && v.renderer->showing_other_positions())
          if (auto back = v.renderer->show_model_positions(); !back) ui_.status = back.error().to_string();
        released(tool_.release(d));
        break;
      }
      case K::kCancel:
        if (!tool_.dragging()) break;
        tool_.cancel();
        ui_.status = "drag cancelled: the model is unchanged";
        break;
      case K::kExact:
        if (editing_blocked() || tool_.dragging()) break;
        released(tool_.move_exactly(d, q.handle, q.amount, deform_panel_, doc_->criteria));
        break;
    }
  }
}

Status Editor::sync_preview(View& v) {
  if (!v.renderer || !doc_ || v.shown != &*doc_) return ok_status();
  if (tool_.has_preview()) {
    if (v.preview == preview_generation_) return ok_status();
    // Only the region's nodes differ from the model: the rest of the buffers stay as they are.
    if (auto r = v.renderer->show_positions(tool_.preview_x(), tool_.preview_y(), tool_.preview_z(), tool_.preview_nodes()); !r)
      return r.take_error();
    const quality::QualityEvaluator& q = tool_.session().preview_quality();
    if (Status s = v.renderer->set_quality(q.failed(), q.warned(), q.metrics().shape); !s) return s;
    v.preview = preview_generation_;
    v.preview_glyphs = true;
    return ok_status();
  }
  if (v.preview == 0) return ok_status();
  // The drag ended: released (the model moved, the renderer uploaded it) or cancelled.
  if (v.renderer->showing_other_positions())
    if (auto r = v.renderer->show_model_positions(); !r) return r.take_error();
  const quality::QualityEvaluator& q = doc_->quality();
  if (Status s = v.renderer->set_quality(q.failed(), q.warned(), q.metrics().shape); !s) return s;
  v.quality = q.positions_version();
  v.preview = 0;
  v.preview_glyphs = false;
  return ok_status();
}

void Editor::draw_manipulator() {
  View& v = edited_view();
  if (!v.target || !window_ || compare_.active()) return;
  std::optional<ManipulatorFrame> f = tool_.frame(doc_->doc);
  if (!f) return;
  if (tool_.has_preview()) {  // the widget follows the grabbed node
    const std::uint32_t i = tool_.locked()->value;
    f->origin = {tool_.preview_x()[i], tool_.preview_y()[i], tool_.preview_z()[i]};
  }
  fit_to_screen(*f, camera_, int(v.target->height()));
  const ScreenManipulator s = project_manipulator(*f, camera_, int(v.target->width()), int(v.target->height()));
  if (!s.visible) return;
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const float to_window = fw > 0 ? float(ww) / float(fw) : 1.0f;  // ImGui draws in window coordinates
  auto win = [&](glm::dvec2 p) { return ImVec2(float(p.x + v.x) * to_window, float(p.y) * to_window); };
  const Handle active = tool_.dragging() ? tool_.handle() : hover_;
  const ImU32 hot = IM_COL32(255, 140, 0, 255);
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  std::array<ImVec2, 32> rim;
  for (std::size_t k = 0; k < rim.size(); ++k) rim[k] = win(s.disk[k]);
  const bool disk_hot = active == Handle::kDisk;
  dl->AddConvexPolyFilled(rim.data(), int(rim.size()), disk_hot ? IM_COL32(255, 170, 40, 110) : IM_COL32(40, 170, 90, 80));
  dl->AddPolyline(rim.data(), int(rim.size()), disk_hot ? hot : IM_COL32(20, 120, 60, 255), ImDrawFlags_Closed, disk_hot ? 3.0f : 2.0f);
  const ImVec2 o = win(s.origin), t = win(s.tip);
  const bool arrow_hot = active == Handle::kArrow;
  const ImU32 arrow = arrow_hot ? hot : IM_COL32(30, 80, 220, 255);
  const float dx = t.x - o.x, dy = t.y - o.y, len = std::sqrt(dx * dx + dy * dy);
  if (len > 1) {
    const float ux = dx / len, uy = dy / len, head = std::min(16.0f, 0.4f * len);
    const ImVec2 base(t.x - ux * head, t.y - uy * head);
    dl->AddLine(o, base, arrow, arrow_hot ? 4.0f : 3.0f);
    dl->AddTriangleFilled(t, ImVec2(base.x - uy * head * 0.45f, base.y + ux * head * 0.45f),
                          ImVec2(base.x + uy * head * 0.45f, base.y - ux * head * 0.45f), arrow);
  }
  dl->AddCircleFilled(o, 4.0f, IM_COL32(20, 20, 30, 255));
  if (tool_.has_preview()) {
    char buf[96];
    const deform::Motion& m = tool_.motion();
    if (m.kind == deform::MotionKind::kNormal) std::snprintf(buf, sizeof buf, "%+.4g %s", m.distance, unit_name(doc_->units.length));
    else std::snprintf(buf, sizeof buf, "%.4g %s", norm(m.vector), unit_name(doc_->units.length));
    dl->AddText(ImVec2(t.x + 8, t.y - 8), IM_COL32(20, 20, 30, 255), buf);
  }
}

}  // namespace mw::editor
