// The editor's selection tools and part tree, ImGui side (the panel sections are
// select_panel.cpp): the lasso and box under the mouse and their outline over the view, the
// feature click, the keys, --actions' select-* and part-* steps, and once per frame the
// requests applied through the document and the selection and part visibility brought into
// the renderers. The logic is selection_tool.h and part_tree.h; see editor.h for the keys.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "core/select/sets.h"
#include "editor/app/editor.h"
#include "editor/app/select_panel.h"
#include "engine/pick.h"

namespace mw::editor {
namespace {

std::optional<Label> parse_label(std::string_view s) {
  if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789-") != std::string_view::npos ||
      s.find('-', 1) != std::string_view::npos || s == "-")
    return std::nullopt;
  return Label(std::stoll(std::string(s)));
}

}  // namespace

// The edited view's size in pixels, also before its target exists (the first frame's actions).
static void edited_view_size(const View& v, const engine::Swapchain* sc, bool two, int& w, int& h) {
  if (v.target) {
    w = int(v.target->width()), h = int(v.target->height());
    return;
  }
  const int fw = sc ? int(sc->width()) : 1400, fh = sc ? int(sc->height()) : 820;
  w = std::max(16, (fw > kPanelWidth ? fw - kPanelWidth : 16) / (two ? 2 : 1));
  h = std::max(fh, 16);
}

void Editor::apply_select_requests() {
  // The part tree's requests first: a lasso in the same frame sees the parts as shown.
  for (const PartRequest& r : select_.part_requests) {
    const bool changed = apply_part_request(select_.parts, r);
    const std::string what = r.kind == PartRequest::Kind::kShowAll ? std::string("all parts") :
                             r.part < doc_->model().parts.size() ? "part " + std::to_string(doc_->model().parts[r.part].label)
                                                                 : std::string("no such part");
    const char* verb = r.kind == PartRequest::Kind::kShow ? "shown: " : r.kind == PartRequest::Kind::kHide ? "hidden: "
                       : r.kind == PartRequest::Kind::kIsolate ? "isolated: " : "shown: ";
    ui_.status = std::string(verb) + what + (changed ? "" : " (no change)") + "; " +
                 std::to_string(select_.parts.shown_count()) + " of " + std::to_string(select_.parts.mask().size()) +
                 " parts shown";
  }
  select_.part_requests.clear();
  if (select_.requests.empty()) return;
  std::vector<SelectRequest> requests = std::move(select_.requests);
  select_.requests.clear();
  if (editing_blocked()) return;
  edit::Document& d = doc_->doc;
  View& v = edited_view();
  SelectContext c;
  c.target = select_.target;
  c.visible_only = select_.visible_only;
  c.camera = camera_;
  edited_view_size(v, swapchain_.get(), ui_.dual && ref_, c.width, c.height);
  c.part_visible = select_.parts.mask();
  for (const SelectRequest& r : requests) {
    Result<edit::Edit> e = selection_edit(d, r, c);
    if (!e) { ui_.status = e.error().to_string(); continue; }
    if (e->empty()) { ui_.status = e->description + ": nothing changed"; continue; }
    const std::string what = e->description;
    const bool topology = edit::changes_topology(*e);
    Result<edit::ApplyReport> applied = d.apply_step(std::move(*e));
    if (!applied) { ui_.status = applied.error().to_string(); continue; }
    const std::size_t nodes = select::mask_count(d.node_selection()), shells = select::mask_count(d.shell_selection());
    ui_.status = what + "; " + std::to_string(nodes) + " nodes, " + std::to_string(shells) + " shells selected (Ctrl+Z undoes)";
    if (!applied->message.empty()) ui_.status += "\n" + applied->message;
    if (r.kind == SelectRequest::Kind::kExpression) select_.history.push(r.expression);
    if (topology) dirty_field_ = true;
  }
}

Status Editor::sync_selection() {
  select_.parts.reset(doc_->model().parts.size());
  for (std::size_t i = 0; i < 2; ++i) {
    View& v = views_[i];
    SelectUi::Synced& s = select_.synced[i];
    if (!v.target || !v.renderer || !v.shown) continue;
    Shown& d = *v.shown;
    const bool edited = &d == &*doc_;
    const std::uint64_t parts = edited ? select_.parts.generation() : 0;
    if (s.renderer != v.renderer.get() || s.shown != &d || s.parts != parts) {
      // Hidden parts: the renderer uploads its topology again at the next update.
      const std::vector<std::uint8_t> none;
      v.renderer->set_part_visibility(edited ? std::span<const std::uint8_t>(select_.parts.mask()) : none);
      v.uploaded = nullptr;
      if (Status st = upload(v); !st) return st;
      s = {};
      s.renderer = v.renderer.get(), s.shown = &d, s.parts = parts;
    }
    const Versions now = d.doc.versions();
    if (s.selection == now.selection && s.topology == now.topology && s.target == select_.target) continue;
    std::vector<std::uint8_t> mask = select_.target == SelectTarget::kNodes || !edited
                                         ? d.doc.node_selection()
                                         // element mode: the selected shells shown by their nodes
                                         : select::nodes_of_shells(d.model(), select::ShellMask(d.doc.shell_selection())).bytes;
    if (edited && !select_.parts.all_shown()) {
      // Nodes only hidden parts use are not drawn: they would float where nothing is shown.
      const Model& m = d.model();
      select::ShellMask shown = select::live_shell_mask(m);
      for (std::size_t e = 0; e < shown.bytes.size(); ++e)
        if (e < m.shells.part.size() && !select_.parts.shown(m.shells.part[e])) shown.bytes[e] = 0;
      const select::NodeMask used = select::nodes_of_shells(m, shown);
      for (std::size_t n = 0; n < mask.size() && n < used.bytes.size(); ++n) mask[n] = mask[n] && used.bytes[n];
    }
    const std::vector<std::uint32_t> nodes = select::mask_indices(mask);
    if (Status st = v.renderer->set_selected_nodes(nodes); !st) return st;
    s.selection = now.selection, s.topology = now.topology, s.target = select_.target;
  }
  return ok_status();
}

bool Editor::select_input(double x, double y, bool left, bool pressed_now) {
  View& v = edited_view();
  const glm::dvec2 p(x - v.x, y);
  const InputFrame& in = input_;
  SelectionTool& t = select_.tool;
  if (t.active()) {
    if (left) {
      t.move(p);
    } else if (std::optional<SelectRequest> r = t.release(p, in.shift, in.ctrl)) {
      select_.requests.push_back(std::move(*r));
    }
    return true;
  }
  if (select_.feature_press) {
    if (left) return true;
    select_.feature_press = false;
    if (std::abs(x - select_.press_x) + std::abs(y - select_.press_y) > 3) return true;  // a drag, not a click
    if (std::optional<ShellIndex> s = shell_under(x, y)) {
      SelectRequest r;
      r.kind = SelectRequest::Kind::kFeature;
      r.seed = *s;
      r.crease_deg = select_.crease_deg;
      r.mode = select_mode_from_modifiers(in.shift, in.ctrl);
      select_.requests.push_back(std::move(r));
    } else {
      ui_.status = "feature region: no shell under the cursor";
    }
    return true;
  }
  if (!pressed_now || !v.target || p.x < 0 || p.x >= v.target->width()) return false;
  if (t.tool == DragTool::kFeature) {
    select_.feature_press = true;
    select_.press_x = x, select_.press_y = y;
    return true;
  }
  return t.press(p);
}

std::optional<ShellIndex> Editor::shell_under(double px, double py) {
  View& v = edited_view();
  if (!v.target) return std::nullopt;
  const double lx = px - v.x;
  if (lx < 0 || lx >= v.target->width() || py < 0 || py >= v.target->height()) return std::nullopt;
  const engine::DrawOptions opt = draw_options();
  if (v.renderer->lod_level(camera_, v.target->width(), v.target->height(), opt) > 0) {
    // The level of detail's IDs are approximate: the shells under the cursor drawn exactly.
    if (Status s = v.renderer->draw_exact(v.target->view(), camera_, opt, std::uint32_t(lx), std::uint32_t(py), 1, 1); !s)
      return std::nullopt;
  }
  auto id = v.target->read_ids(std::uint32_t(lx), std::uint32_t(py), 1, 1);
  if (!id) return std::nullopt;
  const std::uint32_t e = engine::element_from_id((*id)[0]);
  if (e == kNoIndex || e >= doc_->model().shells.size()) return std::nullopt;
  return ShellIndex(e);
}

void Editor::select_keys() {
  const InputFrame& in = input_;
  auto toggle = [&](DragTool t, const char* name) {
    select_.tool.cancel();
    select_.tool.tool = select_.tool.tool == t ? DragTool::kOrbit : t;
    ui_.status = select_.tool.tool == t ? std::string(name) + " tool (Shift adds, Ctrl subtracts; the key again: orbit)"
                                        : "orbit";
  };
  if (in.key_pressed(GLFW_KEY_L) && !in.ctrl) toggle(DragTool::kLasso, "lasso");
  if (in.key_pressed(GLFW_KEY_B) && !in.ctrl) toggle(DragTool::kBox, "box");
  if (in.key_pressed(GLFW_KEY_ESCAPE) && select_.tool.active()) {
    select_.tool.cancel();
    ui_.status = "lasso cancelled";
  }
  if (in.key_pressed(GLFW_KEY_DELETE)) select_.requests.push_back({.kind = SelectRequest::Kind::kDeleteElements});
}

void Editor::draw_selection_overlay() {
  const std::vector<glm::dvec2> pts = select_.tool.outline();
  if (pts.size() < 2 || !window_) return;
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const float to_window = fw > 0 ? float(ww) / float(fw) : 1.0f;  // ImGui draws in window coordinates
  const float x0 = float(edited_view().x);
  std::vector<ImVec2> line;
  line.reserve(pts.size());
  for (const glm::dvec2& p : pts) line.emplace_back((x0 + float(p.x)) * to_window, float(p.y) * to_window);
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  // Dark under light, so the outline reads on any part colour; closed, as the selection will be.
  dl->AddPolyline(line.data(), int(line.size()), IM_COL32(20, 20, 30, 230), ImDrawFlags_Closed, 3.0f);
  dl->AddPolyline(line.data(), int(line.size()), IM_COL32(255, 230, 60, 255), ImDrawFlags_Closed, 1.5f);
}

void Editor::draw_select_panel() {
  draw_selection_section(select_, doc_->doc, input_.shift, input_.ctrl, nullptr);
  draw_part_tree_section(select_, doc_->model(), unit_name(doc_->units.length), input_.shift, nullptr);
}

bool Editor::run_select_action(const std::string& action) {
  using Kind = SelectRequest::Kind;
  auto after = [&](std::string_view prefix) { return action.substr(prefix.size()); };
  const edit::SelectMode mode = select_mode_from_modifiers(select_.action_shift, select_.action_ctrl);
  if (action.starts_with("select-expr:")) {
    select_.requests.push_back({.kind = Kind::kExpression, .mode = mode, .expression = after("select-expr:")});
  } else if (action.starts_with("select-lasso:") || action.starts_with("select-box:")) {
    const bool lasso = action.starts_with("select-lasso:");
    std::optional<std::vector<glm::dvec2>> pts = parse_pixel_points(after(lasso ? "select-lasso:" : "select-box:"), lasso ? 3 : 2);
    if (!pts || (!lasso && pts->size() != 2)) {
      ui_.status = "bad points in " + action + (lasso ? " (x1/y1;x2/y2;x3/y3...)" : " (x1/y1;x2/y2)");
    } else {
      // As the mouse draws it: pressed at the first point, moved through the others, released.
      SelectionTool t;
      t.tool = lasso ? DragTool::kLasso : DragTool::kBox;
      t.press(pts->front());
      for (std::size_t k = 1; k + 1 < pts->size(); ++k) t.move((*pts)[k]);
      std::optional<SelectRequest> r = t.release(pts->back(), select_.action_shift, select_.action_ctrl);
      if (r) select_.requests.push_back(std::move(*r));
      else ui_.status = "the " + std::string(lasso ? "lasso" : "box") + " encloses no area";
    }
  } else if (action.starts_with("select-feature:")) {
    const std::string v = after("select-feature:");
    const std::size_t slash = v.find('/');
    const std::optional<Label> label = parse_label(v.substr(0, slash));
    double angle = select_.crease_deg;
    bool ok = label.has_value();
    if (ok && slash != std::string::npos) {
      const std::string a = v.substr(slash + 1);
      char* end = nullptr;
      angle = std::strtod(a.c_str(), &end);
      ok = !a.empty() && end == a.c_str() + a.size() && std::isfinite(angle);
    }
    const auto& labels = doc_->model().shells.label;
    const auto it = ok ? std::find(labels.begin(), labels.end(), *label) : labels.end();
    if (it == labels.end()) {
      ui_.status = "select-feature: no shell " + v.substr(0, slash) + " (SHELL_LABEL/ANGLE)";
    } else {
      select_.requests.push_back({.kind = Kind::kFeature, .mode = mode, .seed = ShellIndex(std::uint32_t(it - labels.begin())),
                                  .crease_deg = angle});
    }
  } else if (action == "select-clear" || action == "select-invert" || action == "select-delete") {
    select_.requests.push_back({.kind = action == "select-clear" ? Kind::kClear : action == "select-invert" ? Kind::kInvert
                                                                                                           : Kind::kDeleteElements});
  } else if (action.starts_with("select-grow") || action.starts_with("select-shrink")) {
    const bool grow = action.starts_with("select-grow");
    const std::string rest = after(grow ? "select-grow" : "select-shrink");
    int rings = 1;
    if (!rest.empty()) {
      if (rest[0] != ':' || rest.size() < 2 || rest.size() > 4 || rest.find_first_not_of("0123456789", 1) != std::string::npos)
        return false;
      rings = std::stoi(rest.substr(1));
    }
    select_.requests.push_back({.kind = grow ? Kind::kGrow : Kind::kShrink, .rings = rings});
  } else if (action.starts_with("select-with:")) {
    const std::string v = after("select-with:");
    if (v != "none" && v != "shift" && v != "ctrl" && v != "shift+ctrl") return false;
    select_.action_shift = v == "shift" || v == "shift+ctrl";
    select_.action_ctrl = v == "ctrl" || v == "shift+ctrl";
    ui_.status = "the following selection steps as with " + v + " held (" +
                 select_mode_name(select_mode_from_modifiers(select_.action_shift, select_.action_ctrl)) + ")";
  } else if (action == "select-mode:nodes" || action == "select-mode:elements") {
    select_.target = action.ends_with("nodes") ? SelectTarget::kNodes : SelectTarget::kElements;
    ui_.status = "selecting " + after("select-mode:");
  } else if (action == "select-visible-only:on" || action == "select-visible-only:off") {
    select_.visible_only = action.ends_with(":on");
    ui_.status = std::string("visible only ") + (select_.visible_only ? "on" : "off");
  } else if (action.starts_with("part-show:") || action.starts_with("part-hide:") || action.starts_with("part-isolate:")) {
    const std::size_t colon = action.find(':');
    const std::optional<Label> label = parse_label(std::string_view(action).substr(colon + 1));
    const std::optional<std::uint32_t> p = label ? part_by_label(doc_->model(), *label) : std::nullopt;
    if (!p) {
      ui_.status = "no part labelled " + action.substr(colon + 1);
    } else {
      const PartRequest::Kind k = action.starts_with("part-show:") ? PartRequest::Kind::kShow
                                  : action.starts_with("part-hide:") ? PartRequest::Kind::kHide
                                                                     : PartRequest::Kind::kIsolate;
      select_.parts.reset(doc_->model().parts.size());
      select_.part_requests.push_back({.kind = k, .part = *p});
    }
  } else if (action == "select-report") {
    // For tests and replays: the selection now and the step that made it.
    const edit::Document& d = doc_->doc;
    ui_.status = "selection: " + std::to_string(select::mask_count(d.node_selection())) + " nodes, " +
                 std::to_string(select::mask_count(d.shell_selection())) + " shells; last step: " +
                 (d.can_undo() ? d.history().undo_step().edit.description : std::string("none"));
    return true;
  } else if (action == "part-show-all") {
    select_.part_requests.push_back({.kind = PartRequest::Kind::kShowAll});
  } else {
    return false;
  }
  apply_select_requests();
  return true;
}

}  // namespace mw::editor
