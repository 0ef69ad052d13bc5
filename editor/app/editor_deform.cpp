// The manipulator in the editor (issue #16; paper, Fig. 3): the deformation panel (requests
// only), the mouse on the widget (requests only), the requests carried out once per frame
// through the document, the drag preview in the edited view's renderer and the widget drawn
// over the view. The logic itself is editor/app/deform_tool.h (tested headless). See editor.h.
#include "editor/app/editor.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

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
  note_widget("relax on release");  // replays click widgets by name (input.h)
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
  draw_rotate_panel();
  ImGui::TextWrapped("%s", deform_text_.c_str());
}

void Editor::draw_rotate_panel() {
  ImGui::Separator();
  if (ImGui::Checkbox("rotate (the ring replaces arrow and disk)", &rotate_panel_.active) && tool_.dragging())
    deform_requests_.push_back({.kind = DeformRequest::Kind::kCancel});
  if (!rotate_panel_.active) return;
  const char* dirs[] = {"second node", "normal", "x", "y", "z", "typed"};
  int dir = static_cast<int>(rotate_panel_.direction);
  ImGui::SetNextItemWidth(120);
  if (ImGui::Combo("axis towards", &dir, dirs, 6)) rotate_panel_.direction = AxisDirection(dir), rotate_panel_.picking = 0;
  if (rotate_panel_.direction == AxisDirection::kTyped) ImGui::InputFloat3("direction##axis", rotate_panel_.typed, "%.4g");
  ImGui::BeginDisabled(tool_.dragging());
  if (ImGui::Button(rotate_panel_.picking ? "picking ... (click the model)" : "pick the axis")) {
    rotate_panel_.picking = 1;
    pick_locks_manipulator_ = true;  // the click's node arrives as the manipulator's request
  }
  ImGui::SameLine();
  // A typed direction changed after the pick: applied to the same first node.
  if (tool_.axis_spec() && ImGui::Button("apply direction")) {
    AxisSpec spec = *tool_.axis_spec();
    spec.direction = rotate_panel_.direction;
    spec.typed = {rotate_panel_.typed[0], rotate_panel_.typed[1], rotate_panel_.typed[2]};
    if (spec.direction != AxisDirection::kSecondNode || spec.second.valid())
      deform_requests_.push_back({.kind = DeformRequest::Kind::kSetAxis, .axis = spec});
  }
  ImGui::EndDisabled();
  if (tool_.axis_spec()) ImGui::TextWrapped("axis %s", describe_axis(doc_->doc, *tool_.axis_spec()).c_str());
  else ImGui::TextDisabled(rotate_panel_.direction == AxisDirection::kSecondNode ? "pick two nodes for the axis"
                                                                                 : "pick the axis node");
  ImGui::BeginDisabled(!tool_.axis_spec() || tool_.dragging());
  ImGui::SetNextItemWidth(110);
  ImGui::InputFloat("##angle", &rotate_panel_.exact_angle, 0, 0, "%.4g");
  ImGui::SameLine();
  if (ImGui::Button("rotate by [deg]"))
    deform_requests_.push_back(
        {.kind = DeformRequest::Kind::kExact, .handle = Handle::kArc, .amount = {rotate_panel_.exact_angle, 0, 0}});
  ImGui::EndDisabled();
}

bool Editor::rotate_pick(NodeIndex node) {
  if (!rotate_panel_.active || rotate_panel_.picking == 0) return false;
  const Model& m = doc_->model();
  if (rotate_panel_.picking == 1 && rotate_panel_.direction == AxisDirection::kSecondNode) {
    rotate_panel_.first = node;
    rotate_panel_.picking = 2;
    deform_text_ = "axis from node " + std::to_string(m.nodes.label[node.value]) + ": pick its second node";
    return true;
  }
  AxisSpec spec;
  spec.first = rotate_panel_.picking == 2 ? rotate_panel_.first : node;
  spec.second = node;
  spec.direction = rotate_panel_.direction;
  spec.typed = {rotate_panel_.typed[0], rotate_panel_.typed[1], rotate_panel_.typed[2]};
  rotate_panel_.picking = 0;
  deform_requests_.push_back({.kind = DeformRequest::Kind::kSetAxis, .axis = spec});
  return true;
}

bool Editor::deform_input(double x, double y, bool left, bool pressed_now) {
  View& v = edited_view();
  const bool ring = rotate_panel_.active && tool_.axis_spec().has_value();
  if (!v.target || !(ring || (!rotate_panel_.active && tool_.locked())) || compare_.active()) {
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
    const glm::dvec2 from(tool_press_x_, tool_press_y_);
    if (tool_.handle() == Handle::kArc) {
      // The ring as it was grabbed; the angle unwrapped so that a drag past half a turn goes on.
      std::optional<RingFrame> r = tool_.ring(doc_->doc);
      if (!r) return true;
      fit_ring_to_screen(*r, camera_, h);
      if (const std::optional<double> a = arc_angle(*r, camera_, w, h, from, at)) {
        rotate_panel_.drag_angle = unwrap_angle(rotate_panel_.drag_angle, *a);
        deform_requests_.push_back({.kind = DeformRequest::Kind::kDrag, .amount = {rotate_panel_.drag_angle, 0, 0}});
      }
      return true;
    }
    // The widget as it was grabbed: the document does not change during the drag.
    std::optional<ManipulatorFrame> f = tool_.frame(doc_->doc);
    if (!f) return true;
    fit_to_screen(*f, camera_, h);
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
  if (ring) {
    std::optional<RingFrame> r = tool_.ring(doc_->doc);
    if (!r) return false;
    fit_ring_to_screen(*r, camera_, h);
    hover_ = hit_ring(project_ring(*r, camera_, w, h), at) ? Handle::kArc : Handle::kNone;
    if (!pressed_now || hover_ == Handle::kNone) return false;
    tool_mouse_ = true;
    tool_press_x_ = at.x, tool_press_y_ = at.y;
    rotate_panel_.drag_angle = 0;
    deform_requests_.push_back({.kind = DeformRequest::Kind::kPress, .handle = Handle::kArc});
    return true;
  }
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
    if (r->recipe.applied) record_step(release_ops(d, *r), &doc_->criteria);  // the session script's deform (+ relax-local)
    if (r->deform.nodes_moved == 0) {
      ui_.status = "nothing moved";
      return;
    }
    ui_.status = "deformed: " + report_line(r->deform, unit) +
                 (r->relaxed ? "; relaxed " + std::to_string(r->relaxed_nodes) + " nodes in the same step" : "") +
                 " (Ctrl+Z undoes)";
    if (!r->message.empty()) ui_.status += "\n" + r->message;
    if (tool_.locked()) deform_text_ = "manipulator on node " + std::to_string(d.model().nodes.label[tool_.locked()->value]);
    else if (tool_.axis_spec()) deform_text_ = "rotation axis " + describe_axis(d, *tool_.axis_spec());
  };
  for (const DeformRequest& q : requests) {
    using K = DeformRequest::Kind;
    switch (q.kind) {
      case K::kLock:
        if (tool_.dragging()) break;
        if (rotate_pick(q.node)) break;  // an axis node, not the manipulator's
        if (Status s = tool_.lock(d, q.node); !s) deform_text_ = s.error().to_string();
        else deform_text_ = "manipulator on node " + std::to_string(d.model().nodes.label[q.node.value]) +
                            ": drag the arrow (along the normal) or the disk (along the surface); Esc cancels";
        break;
      case K::kSetAxis:
        if (tool_.dragging()) break;
        if (Status s = tool_.set_axis(d, q.axis); !s) deform_text_ = s.error().to_string();
        else deform_text_ = "rotation axis " + describe_axis(d, q.axis) + ": drag the ring (an arc turns the region); Esc cancels";
        break;
      case K::kClearAxis:
        tool_.clear_axis();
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
        deform_text_ = std::string("dragging the ") + (q.handle == Handle::kArrow ? "arrow" : q.handle == Handle::kArc ? "ring" : "disk") + ": " +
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
          else if (tool_.handle() == Handle::kArc) std::snprintf(buf, sizeof buf, "preview: rotated %+.4g deg; ", q.amount.x);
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
  if (rotate_panel_.active) {
    draw_ring();
    return;
  }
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

namespace mw::editor {

void Editor::draw_ring() {
  View& v = edited_view();
  std::optional<RingFrame> r = tool_.ring(doc_->doc);
  if (!r) return;
  fit_ring_to_screen(*r, camera_, int(v.target->height()));
  const ScreenRing s = project_ring(*r, camera_, int(v.target->width()), int(v.target->height()));
  if (!s.visible) return;
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const float to_window = fw > 0 ? float(ww) / float(fw) : 1.0f;  // ImGui draws in window coordinates
  auto win = [&](glm::dvec2 p) { return ImVec2(float(p.x + v.x) * to_window, float(p.y) * to_window); };
  const bool hot = (tool_.dragging() && tool_.handle() == Handle::kArc) || hover_ == Handle::kArc;
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  // The axis, then the ring; while dragging, the swept arc from the press filled.
  dl->AddLine(win(s.axis_a), win(s.axis_b), IM_COL32(200, 30, 40, 255), 2.0f);
  std::array<ImVec2, s.rim.size()> rim;
  for (std::size_t k = 0; k < rim.size(); ++k) rim[k] = win(s.rim[k]);
  dl->AddPolyline(rim.data(), int(rim.size()), hot ? IM_COL32(255, 140, 0, 255) : IM_COL32(140, 40, 160, 255),
                  ImDrawFlags_Closed, hot ? 4.0f : 2.5f);
  dl->AddCircleFilled(win(s.center), 4.0f, IM_COL32(20, 20, 30, 255));
  if (tool_.has_preview() && tool_.handle() == Handle::kArc) {
    const double angle = tool_.motion().angle_deg;
    // The arc from the ring's u direction, as far as the angle turns (capped at a full turn).
    const int n = std::clamp(int(std::abs(angle) / 5.0) + 2, 2, 73);
    std::vector<ImVec2> arc;
    arc.push_back(win(s.center));
    for (int k = 0; k < n; ++k) {
      const double a = std::clamp(angle, -360.0, 360.0) * std::numbers::pi / 180 * k / (n - 1);
      const Vec3 p = r->center + (r->u * std::cos(a) + r->v * std::sin(a)) * r->radius;
      arc.push_back(win(project_to_pixel(camera_, {p.x, p.y, p.z}, int(v.target->width()), int(v.target->height()))));
    }
    for (std::size_t k = 1; k + 1 < arc.size(); ++k)
      dl->AddTriangleFilled(arc[0], arc[k], arc[k + 1], IM_COL32(255, 160, 40, 90));
    char buf[48];
    std::snprintf(buf, sizeof buf, "%+.4g deg", angle);
    const ImVec2 at = rim[0];
    dl->AddRectFilled(ImVec2(at.x + 6, at.y - 10), ImVec2(at.x + 14 + ImGui::CalcTextSize(buf).x, at.y + 8),
                      IM_COL32(255, 255, 255, 220), 3.0f);
    dl->AddText(ImVec2(at.x + 10, at.y - 8), IM_COL32(20, 20, 30, 255), buf);
  }
}

bool Editor::run_rotate_action(const std::string& action) {
  const Model& m = doc_->model();
  auto node_of = [&](const std::string& k) -> std::optional<NodeIndex> {
    if (k.empty() || k.size() > 18 || k.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    const auto it = std::find(m.nodes.label.begin(), m.nodes.label.end(), Label(std::stoll(k)));
    if (it == m.nodes.label.end()) return std::nullopt;
    return NodeIndex(std::uint32_t(it - m.nodes.label.begin()));
  };
  auto number = [](const std::string& t) -> std::optional<double> {
    char* end = nullptr;
    const double x = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(x)) return std::nullopt;
    return x;
  };
  if (action.starts_with("rotate-axis:")) {
    // N1/N2, N/normal|x|y|z, N/DX/DY/DZ (node labels; a typed direction in deck space).
    std::vector<std::string> parts;
    const std::string v = action.substr(12);
    for (std::size_t b = 0; b <= v.size() && parts.size() <= 4;) {
      const std::size_t e = std::min(v.find('/', b), v.size());
      parts.push_back(v.substr(b, e - b));
      b = e + 1;
    }
    rotate_panel_.active = true;
    const std::optional<NodeIndex> first = parts.empty() ? std::nullopt : node_of(parts[0]);
    AxisSpec spec;
    if (!first) {
      ui_.status = "rotate-axis: no node labelled " + (parts.empty() ? std::string() : parts[0]);
      return true;
    }
    spec.first = *first;
    const std::string dir = parts.size() > 1 ? parts[1] : "";
    if (parts.size() == 2 && (dir == "normal" || dir == "x" || dir == "y" || dir == "z")) {
      spec.direction = dir == "normal" ? AxisDirection::kNormal : dir == "x" ? AxisDirection::kX
                       : dir == "y"    ? AxisDirection::kY      : AxisDirection::kZ;
    } else if (parts.size() == 2) {
      const std::optional<NodeIndex> second = node_of(dir);
      if (!second) {
        ui_.status = "rotate-axis: no node labelled " + dir + " (or give normal, x, y, z, or DX/DY/DZ)";
        return true;
      }
      spec.second = *second;
      spec.direction = AxisDirection::kSecondNode;
    } else if (parts.size() == 4) {
      const std::optional<double> x = number(parts[1]), y = number(parts[2]), z = number(parts[3]);
      if (!x || !y || !z) {
        ui_.status = "rotate-axis: bad direction in " + action;
        return true;
      }
      spec.direction = AxisDirection::kTyped;
      spec.typed = {*x, *y, *z};
    } else {
      ui_.status = "rotate-axis: expected N1/N2, N/normal|x|y|z or N/DX/DY/DZ in " + action;
      return true;
    }
    rotate_panel_.direction = spec.direction;  // the panel shows what the action chose
    deform_requests_.push_back({.kind = DeformRequest::Kind::kSetAxis, .axis = spec});
    apply_deform_requests();
    ui_.status = deform_text_;
    return true;
  }
  if (action.starts_with("rotate-drag:") || action.starts_with("rotate-exact:")) {
    const std::optional<double> deg = number(action.substr(action.find(':') + 1));
    if (!deg) {
      ui_.status = "bad angle in " + action + " (degrees)";
      return true;
    }
    if (action.starts_with("rotate-exact:")) {
      deform_requests_.push_back({.kind = DeformRequest::Kind::kExact, .handle = Handle::kArc, .amount = {*deg, 0, 0}});
    } else {
      deform_requests_.push_back({.kind = DeformRequest::Kind::kPress, .handle = Handle::kArc});
      deform_requests_.push_back({.kind = DeformRequest::Kind::kDrag, .amount = {*deg, 0, 0}});
    }
    apply_deform_requests();
    if (tool_.has_preview()) ui_.status = deform_text_;
    return true;
  }
  return false;
}

}  // namespace mw::editor
