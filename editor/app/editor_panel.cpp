// The editor's ImGui side: the panel (model, fields, toggles, history and compare, save), the
// view labels and the displacement legend, the journal and replace-file dialogs, and mouse and
// keys. What they request runs in editor_actions.cpp. See editor.h.
#include "editor/app/editor.h"

#include <imgui.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/edit/history.h"
#include "core/quality/metrics.h"
#include "engine/legend.h"
#include "engine/pick.h"

namespace mw::editor {


void Editor::draw_view_labels() const {
  if (!ui_.dual || !window_) return;
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const double to_window = fw > 0 ? double(ww) / fw : 1.0;  // ImGui draws in window coordinates
  const int vw = std::max(16, (fw > kPanelWidth ? fw - kPanelWidth : 16) / 2);
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  for (int i = 0; i < 2; ++i) {
    const std::string text = view_label(i);  // "reference   a.k", "step 2 (...)   b.k", "current   b.k
    const ImVec2 at(float((kPanelWidth + i * vw) * to_window + 10), 8.0f);
    const ImVec2 size = ImGui::CalcTextSize(text.c_str());
    dl->AddRectFilled(ImVec2(at.x - 6, at.y - 3), ImVec2(at.x + size.x + 6, at.y + size.y + 3), IM_COL32(255, 255, 255, 220), 4.0f);
    dl->AddText(at, IM_COL32(20, 20, 30, 255), text.c_str());
    // The seam between the two views.
    if (i == 1) {
      const float x = float((kPanelWidth + vw) * to_window);
      dl->AddLine(ImVec2(x, 0), ImVec2(x, float(fh * to_window)), IM_COL32(90, 90, 100, 255), 2.0f);
    }
  }
}

void Editor::pick(double px, double py) {
  for (View& v : views_) {
    if (!v.target) continue;
    const double lx = px - v.x;
    if (lx < 0 || lx >= v.target->width() || py < 0 || py >= v.target->height()) continue;
    const engine::DrawOptions opt = draw_options();
    if (v.renderer->lod_level(camera_, v.target->width(), v.target->height(), opt) > 0) {
      // The level of detail's IDs are approximate: draw the shells under the cursor exactly.
      if (Status s = v.renderer->draw_exact(v.target->view(), camera_, opt, std::uint32_t(lx), std::uint32_t(py), 1, 1); !s) {
        ui_.pick_text = s.error().to_string();
        return;
      }
    }
    auto id = v.target->read_ids(std::uint32_t(lx), std::uint32_t(py), 1, 1);
    if (!id) { ui_.pick_text = id.error().to_string(); return; }
    const std::uint32_t e = engine::element_from_id((*id)[0]);
    if (e == kNoIndex) { ui_.pick_text = "nothing under the cursor"; return; }
    const Model& m = v.shown->model();
    const std::uint32_t n = engine::nearest_node(m, camera_, int(v.target->width()), int(v.target->height()), e, lx, py);
    const auto& q = v.shown->quality();
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "shell %lld (part %lld)\nnearest node %lld\nwarpage %.2f deg, aspect %.2f\nmin/max angle %.1f / %.1f deg\n"
                  "jacobian %.3f, min edge %.3f\nstatus: %s",
                  (long long)m.shells.label[e], (long long)(m.shells.part[e] < m.parts.size() ? m.parts[m.shells.part[e]].label : 0),
                  (long long)(n != kNoIndex ? m.nodes.label[n] : 0), q.metrics().value(quality::Metric::kWarpage, e),
                  q.metrics().value(quality::Metric::kAspectRatio, e), q.metrics().value(quality::Metric::kMinAngle, e),
                  q.metrics().value(quality::Metric::kMaxAngle, e), q.metrics().value(quality::Metric::kJacobian, e),
                  q.metrics().value(quality::Metric::kMinEdgeLength, e),
                  q.status()[e] == quality::ElementStatus::kFailure   ? "failure"
                  : q.status()[e] == quality::ElementStatus::kWarning ? "warning"
                                                                      : "ok");
    ui_.pick_text = buf;
    if (v.shown == &*doc_ && n != kNoIndex) relax_panel_.picked = NodeIndex(n);  // the hierarchical seed
    if (pick_locks_manipulator_ && v.shown == &*doc_ && n != kNoIndex)
      deform_requests_.push_back({.kind = DeformRequest::Kind::kLock, .node = NodeIndex(n)});
    if (compare_.active() && v.shown == &*doc_) ui_.pick_text += "\n(metrics of the current state, not the compared one)";
    return;
  }
}

// Asked before a save replaces an existing file.
void Editor::draw_save_question() {
  if (!pending_save_) return;
  ImGui::OpenPopup("Replace file?");
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal("Replace file?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  const std::optional<io::FileId> t = io::file_id(*pending_save_), read = io::file_id(doc_->path);
  ImGui::Text("%s exists%s.", pending_save_->c_str(), t && t == read ? " (this document's deck)" : "");
  ImGui::TextUnformatted("Replace it with the current state?");
  if (ImGui::Button("Replace")) save_now(*pending_save_);
  note_widget("Replace");  // replays click widgets by these names (input.h)
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) pending_save_.reset(), ui_.status = "not saved";
  note_widget("Cancel");
  if (!pending_save_) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

void Editor::draw_history() {
  const edit::Document& d = doc_->doc;
  const edit::History& h = d.history();
  // The rows change only with the history (steps, cursor, the oldest kept state).
  const std::array<std::uint64_t, 4> key{h.current_state(), h.base_state(), h.steps().size(),
                                         h.steps().empty() ? 0 : h.steps().back().id};
  bool scroll = false;  // after a change, the current state is scrolled into view
  if (rows_.empty() || key != rows_key_) rows_ = history_rows(d), rows_key_ = key, scroll = true;
  if (!ImGui::CollapsingHeader("History and compare", ImGuiTreeNodeFlags_DefaultOpen)) return;
  bool on = compare_.active();
  if (ImGui::Checkbox("compare with the chosen state (C)", &on)) toggle_compare();
  ImGui::TextDisabled("circle: compare with; click: undo/redo to");
  const float line = ImGui::GetFrameHeightWithSpacing();
  ImGui::BeginChild("history", ImVec2(0, std::min(200.0f, line * float(rows_.size() + 1) + 12)), true);
  const float count_x = ImGui::GetContentRegionAvail().x - 64;  // the "nodes moved" column
  ImGui::TextDisabled("step");
  ImGui::SameLine(count_x);
  ImGui::TextDisabled("moved");
  const std::uint64_t chosen = compare_.chosen(d);
  std::optional<std::uint64_t> choose, go;
  if (scroll)
    ImGui::SetScrollY(std::max(0.0f, line * float(h.cursor() + 1) - 0.5f * ImGui::GetWindowHeight()));
  // Only the visible rows are laid out: the history is unlimited.
  ImGuiListClipper clipper;
  clipper.Begin(int(rows_.size()));
  while (clipper.Step()) {
    for (std::size_t i = std::size_t(clipper.DisplayStart); i < std::size_t(clipper.DisplayEnd); ++i) {
      const HistoryRow& r = rows_[i];
      ImGui::PushID(int(i));
      ImGui::BeginDisabled(!r.comparable);
      if (ImGui::RadioButton("##compare", r.state == chosen)) choose = r.state;
      ImGui::EndDisabled();
      if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
        ImGui::SetTooltip(r.comparable ? "compare with this state" : "a mesh change lies between: cannot be compared");
      ImGui::SameLine();
      // The current state marked (">" and highlighted), redo steps greyed.
      const std::string label = (r.current ? "> " : "  ") +
                                (r.position == 0 ? std::string("start") : std::to_string(r.position) + ". " + r.description);
      if (r.undone) ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
      const float w = std::max(40.0f, count_x - ImGui::GetCursorPosX() - 4);
      if (ImGui::Selectable(label.c_str(), r.current, 0, ImVec2(w, 0)) && !r.current) go = r.state;
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s\n%zu nodes moved%s", label.c_str() + 2, r.nodes_moved,
                          r.current ? " (the current state)" : r.undone ? "; click: redo to here" : "; click: undo to here");
      ImGui::SameLine(count_x);
      if (r.position > 0) ImGui::Text("%zu", r.nodes_moved);
      else ImGui::TextUnformatted("");
      if (r.undone) ImGui::PopStyleColor();
      ImGui::PopID();
    }
  }
  ImGui::EndChild();
  if (choose) choose_compare_state(*choose);
  if (go) go_to_step(*go);
}

void Editor::draw_field_legend() {
  const bool relax_map = ui_.field == FieldChoice::kRelaxMap;  // the relaxation panel's maps
  // Other continuous fields: the title and rows of editor/common/fields.h (quality is discrete).
  const bool module_field = ui_.field != FieldChoice::kStateDisplacement && !relax_map &&
                            ui_.field != FieldChoice::kPart && ui_.field != FieldChoice::kQuality &&
                            field_shown_.location != engine::FieldLocation::kNone;
  if ((ui_.field != FieldChoice::kStateDisplacement && !relax_map && !module_field) || !window_) return;
  const View& edited = views_[1].target ? views_[1] : views_[0];
  if (!edited.target) return;
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const float to_window = fw > 0 ? float(ww) / float(fw) : 1.0f;  // ImGui draws in window coordinates
  const engine::ColorMap maps[] = {engine::ColorMap::kRainbow, engine::ColorMap::kViridis, engine::ColorMap::kCoolWarm,
                                   engine::ColorMap::kGray};
  const engine::ColorMap map = maps[ui_.color_map];
  const float lo = relax_map ? relax_panel_.range[0] : ui_.range[0], hi = relax_map ? relax_panel_.range[1] : ui_.range[1];
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  const std::string title = module_field ? field_legend_.title
                            : relax_map ? relax_map_title()
                                        : "displacement from " + state_label(compare_.chosen(doc_->doc)) + " [" +
                                              unit_name(doc_->units.length) + "]";
  const float right = float(edited.x + int(edited.target->width())) * to_window - 16;
  const float bar_w = 18, bar_h = std::min(240.0f, float(edited.target->height()) * to_window * 0.45f);
  const ImVec2 size = ImGui::CalcTextSize(title.c_str());
  // At the bottom right, where the standard views of a part usually leave room.
  const float x0 = right - std::max(size.x, bar_w + 70);
  const float y0 = float(edited.target->height()) * to_window - (size.y + bar_h + 20) - 16;
  dl->AddRectFilled(ImVec2(x0 - 8, y0 - 6), ImVec2(right + 8, y0 + size.y + bar_h + 20), IM_COL32(255, 255, 255, 225), 4.0f);
  dl->AddText(ImVec2(x0, y0), IM_COL32(20, 20, 30, 255), title.c_str());
  const float by = y0 + size.y + 8;
  constexpr int kSteps = 64;  // the bar top (hi) to bottom (lo), as the shader samples the map
  for (int k = 0; k < kSteps; ++k) {
    const double v = hi - (hi - lo) * (k + 0.5) / kSteps;
    const std::array<std::uint8_t, 4> c = engine::map_color(map, v, lo, hi);
    dl->AddRectFilled(ImVec2(x0, by + bar_h * float(k) / kSteps), ImVec2(x0 + bar_w, by + bar_h * float(k + 1) / kSteps),
                      IM_COL32(c[0], c[1], c[2], 255));
  }
  dl->AddRect(ImVec2(x0, by), ImVec2(x0 + bar_w, by + bar_h), IM_COL32(60, 60, 70, 255));
  constexpr int kTicks = 5;
  for (int k = 0; k < kTicks; ++k) {
    const float y = by + bar_h * float(k) / (kTicks - 1);
    const std::string text = engine::legend_label(hi - (double(hi) - lo) * k / (kTicks - 1));
    dl->AddLine(ImVec2(x0 + bar_w, y), ImVec2(x0 + bar_w + 5, y), IM_COL32(60, 60, 70, 255));
    dl->AddText(ImVec2(x0 + bar_w + 8, y - size.y * 0.5f), IM_COL32(20, 20, 30, 255), text.c_str());
  }
  if (!module_field) return;
  // The module's rows (perforated, undefined) with their counts, above the box.
  float ry = y0 - 8;
  for (const engine::LegendEntry& e : field_legend_.classes) {
    const std::string row = e.label + ": " + std::to_string(e.count);
    ry -= size.y + 4;
    dl->AddRectFilled(ImVec2(x0 - 8, ry - 2), ImVec2(right + 8, ry + size.y + 2), IM_COL32(255, 255, 255, 225));
    dl->AddRectFilled(ImVec2(x0, ry + 2), ImVec2(x0 + size.y - 4, ry + size.y - 2),
                      IM_COL32(e.color[0], e.color[1], e.color[2], 255));
    dl->AddText(ImVec2(x0 + size.y + 2, ry), IM_COL32(20, 20, 30, 255), row.c_str());
  }
}

// Asked once at open when a journal lies beside the deck: recover its steps, or start afresh.
void Editor::draw_recovery_question() {
  if (!asking_recovery_) return;
  ImGui::OpenPopup("Journal found");
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal("Journal found", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  const bool recoverable = probe_.state == edit::RecoveryProbe::State::kRecoverable;
  ImGui::TextUnformatted(probe_.message.c_str());
  if (recoverable) {
    ImGui::TextUnformatted("Recover the edits made after the deck was last saved?");
    if (ImGui::Button("Recover")) start_journal(true);
    ImGui::SameLine();
    if (ImGui::Button("Discard them")) start_journal(false);
  } else {
    ImGui::TextUnformatted("It cannot be applied to this deck.");
    if (ImGui::Button("Replace it with a new journal")) start_journal(true);
    ImGui::SameLine();
    if (ImGui::Button("Keep it; edit without a journal")) start_journal(false);
  }
  if (!asking_recovery_) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

void Editor::draw_panel() {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(float(kPanelWidth), ImGui::GetIO().DisplaySize.y - status_bar_height()));
  ImGui::Begin("Meshwright", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  const Model& m = doc_->model();
  ImGui::TextWrapped("%s", doc_->path.c_str());
  ImGui::Text("%zu nodes, %zu shells, %zu parts", m.nodes.size(), m.shells.size(), m.parts.size());
  const View& edited = views_[1].target ? views_[1] : views_[0];
  if (edited.renderer && m.others.size() > 0) {  // drawn, but never in the shell quality check
    const OtherGeometry& g = edited.renderer->others().geometry();
    ImGui::TextWrapped("%zu solids, %zu beams/springs, %zu masses drawn (not judged)", g.solids, g.lines, g.points);
  }
  const auto& total = doc_->quality().total();
  ImGui::TextWrapped("%s criteria (unit %s %s, target size %g): %u shells failed, %u warned", doc_->criteria.name.c_str(),
                     unit_name(doc_->units.length), unit_source_name(doc_->units.source),
                     doc_->criteria.defaults.target_size, unsigned(total.failed), unsigned(total.warned));
  // What the reader noticed (missing sections, truncated files, unread keywords): kept in view,
  // not only on the terminal.
  const Diagnostics& warnings = doc_->doc.deck().warnings;
  if (!warnings.empty()) {
    const std::string title = "Reader warnings (" + std::to_string(warnings.size()) + ")";
    if (ImGui::CollapsingHeader(title.c_str())) {
      ImGui::BeginChild("warnings", ImVec2(0, 160), true, ImGuiWindowFlags_HorizontalScrollbar);
      for (std::size_t i = 0; i < warnings.size() && i < 500; ++i) ImGui::TextUnformatted(warnings[i].to_string().c_str());
      if (warnings.size() > 500) ImGui::Text("... and %zu more", warnings.size() - 500);
      ImGui::EndChild();
    }
  }
  ImGui::Separator();
  // The reference's displacement is offered only with a reference deck.
  std::vector<const char*> fields = {"part colours", "quality status", "quality metric"};
  std::vector<FieldChoice> choices = {FieldChoice::kPart, FieldChoice::kQuality, FieldChoice::kMetric};
  fields.push_back("thickness"), choices.push_back(FieldChoice::kThickness);
  if (ref_) fields.push_back("displacement (vs reference)"), choices.push_back(FieldChoice::kDisplacement);
  fields.push_back("displacement (chosen state)"), choices.push_back(FieldChoice::kStateDisplacement);
  fields.push_back(ref_ ? "distance to reference" : "distance to opened deck"), choices.push_back(FieldChoice::kDistance);
  if (relax_maps_) fields.push_back("relaxation map (panel)"), choices.push_back(FieldChoice::kRelaxMap);
  if (penetration_report_) fields.push_back("penetration depth (panel)"), choices.push_back(FieldChoice::kPenetration);
  fields.push_back("distance between parts"), choices.push_back(FieldChoice::kPartDistance);
  int f = int(std::find(choices.begin(), choices.end(), ui_.field) - choices.begin());
  if (ImGui::Combo("field", &f, fields.data(), int(fields.size()))) { ui_.field = choices[std::size_t(f)]; dirty_field_ = true; }
  if (ui_.field == FieldChoice::kMetric) {
    std::vector<const char*> names;
    for (int k = 0; k < quality::kMetricCount; ++k) names.push_back(quality::metric_info(quality::Metric(k)).key);
    if (ImGui::Combo("metric", &ui_.metric, names.data(), int(names.size()))) dirty_field_ = true;
  }
  if (ui_.field == FieldChoice::kPartDistance) {  // signed, along the target's normal; Enter recomputes
    const ImGuiInputTextFlags enter = ImGuiInputTextFlags_EnterReturnsTrue;
    if (ImGui::InputText("from parts", ui_.distance_from, sizeof ui_.distance_from, enter)) dirty_field_ = true;
    if (ImGui::InputText("to parts", ui_.distance_to, sizeof ui_.distance_to, enter)) dirty_field_ = true;
  }
  if (ui_.field != FieldChoice::kPart && ui_.field != FieldChoice::kQuality) {
    const char* maps[] = {"rainbow", "viridis", "coolwarm", "gray"};
    if (ImGui::Combo("colour map", &ui_.color_map, maps, 4)) dirty_field_ = true;
    if (ImGui::Checkbox("auto range", &ui_.auto_range)) dirty_field_ = true;
    ImGui::InputFloat2("range", ui_.range);
  }
  ImGui::Separator();
  ImGui::Checkbox("quality glyphs (G)", &ui_.glyphs);
  ImGui::Checkbox("element edges (E)", &ui_.edges);
  ImGui::Checkbox("feature lines, free edges", &ui_.features);
  ImGui::Checkbox("level of detail in far views", &ui_.lod);
  if (ImGui::Checkbox("perspective (P)", &ui_.perspective)) camera_.perspective = ui_.perspective;
  if (ImGui::Button("iso")) camera_ = fit_view(preset_ = ViewPreset::kIso);
  ImGui::SameLine();
  if (ImGui::Button("front")) camera_ = fit_view(preset_ = ViewPreset::kFront);
  ImGui::SameLine();
  if (ImGui::Button("top")) camera_ = fit_view(preset_ = ViewPreset::kTop);
  ImGui::SameLine();
  if (ImGui::Button("side")) camera_ = fit_view(preset_ = ViewPreset::kSide);
  const edit::Document& d = doc_->doc;
  ImGui::BeginDisabled(!d.can_undo());
  if (ImGui::Button("undo (Ctrl+Z)")) undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!d.can_redo());
  if (ImGui::Button("redo (Ctrl+Y)")) redo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::Text("%zu / %zu steps", d.history().undo_count(), d.history().undo_count() + d.history().redo_count());
  if (journal_) ImGui::TextWrapped("journal: %s", journal_->journal().path().filename().string().c_str());
  draw_shell_panel();  // file (open, recent, session script, quit) and the two views
  draw_history();
  draw_deform_panel();
  draw_relax_panel();
  draw_penetration_panel();
  draw_select_panel();
  draw_quality_panel();
  ImGui::Separator();
  if (ImGui::Button("save (Ctrl+S)")) request_save("");
  note_widget("save");
  ImGui::SameLine();
  ImGui::TextDisabled(d.modified() ? "unsaved changes" : "saved");
  ImGui::SetNextItemWidth(200);
  ImGui::InputTextWithHint("##saveas", "other path", save_as_, sizeof save_as_);
  ImGui::SameLine();
  ImGui::BeginDisabled(save_as_[0] == 0);
  if (ImGui::Button("save as")) request_save(save_as_);
  ImGui::EndDisabled();
  ImGui::Separator();
  ImGui::TextWrapped("%s", ui_.pick_text.c_str());
  if (!ui_.status.empty()) ImGui::TextWrapped("%s", ui_.status.c_str());
  ImGui::Separator();
  ImGui::TextWrapped("left drag orbit, right drag pan, wheel zoom, click pick (and place the manipulator: drag its "
                     "arrow or disk, Esc cancels); F fit, 1-4 views");
  ImGui::End();
}

void Editor::handle_input() {
  ImGuiIO& io = ImGui::GetIO();
  const InputFrame& in = input_;
  double x = in.x, y = in.y;
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const double sx = ww > 0 ? double(fw) / ww : 1.0, sy = wh > 0 ? double(fh) / wh : 1.0;
  x *= sx, y *= sy;
  if (!io.WantCaptureMouse) {
    const bool left = in.held(kLeft);
    const bool right = in.held(kRight) || in.held(kMiddle);
    // The manipulator first: a press on its arrow or disk drags it instead of the camera.
    const bool tool = !dragging_ && (deform_input(x, y, left, in.pressed[kLeft]) ||
                                     select_input(x, y, left, in.pressed[kLeft]));
    if (tool) {
    } else if ((left || right) && !dragging_) {
      dragging_ = true, moved_ = false;
      press_x_ = last_x_ = x, press_y_ = last_y_ = y;
    } else if (dragging_ && (left || right)) {
      const double dx = x - last_x_, dy = y - last_y_;
      if (std::abs(x - press_x_) + std::abs(y - press_y_) > 3) moved_ = true;
      if (moved_ && left) orbit(camera_, -dx * 0.008, -dy * 0.008);
      if (moved_ && right) pan(camera_, dx, dy, fh);
      last_x_ = x, last_y_ = y;
    } else if (dragging_) {
      if (!moved_) pick(x, y);
      dragging_ = false;
    }
    if (in.wheel != 0) zoom(camera_, std::pow(1.15, in.wheel));
  }
  if (!io.WantCaptureKeyboard) {
    shell_keys();  // Ctrl+O, Ctrl+Q
    if (in.key_pressed(GLFW_KEY_F)) camera_ = fit_view(preset_);
    if (in.key_pressed(GLFW_KEY_1)) camera_ = fit_view(preset_ = ViewPreset::kIso);
    if (in.key_pressed(GLFW_KEY_2)) camera_ = fit_view(preset_ = ViewPreset::kFront);
    if (in.key_pressed(GLFW_KEY_3)) camera_ = fit_view(preset_ = ViewPreset::kTop);
    if (in.key_pressed(GLFW_KEY_4)) camera_ = fit_view(preset_ = ViewPreset::kSide);
    if (in.key_pressed(GLFW_KEY_P)) camera_.perspective = ui_.perspective = !ui_.perspective;
    if (in.key_pressed(GLFW_KEY_G)) ui_.glyphs = !ui_.glyphs;
    if (in.key_pressed(GLFW_KEY_E)) ui_.edges = !ui_.edges;
    if (in.key_pressed(GLFW_KEY_C) && !in.ctrl) toggle_compare();
    if (in.key_pressed(GLFW_KEY_R) && !in.ctrl) start_relax(false);
    if (in.ctrl && in.key_pressed(GLFW_KEY_Z)) in.shift ? redo() : undo();
    if (in.ctrl && in.key_pressed(GLFW_KEY_Y)) redo();
    if (in.ctrl && in.key_pressed(GLFW_KEY_S)) request_save("");
    if (in.key_pressed(GLFW_KEY_ESCAPE)) deform_requests_.push_back({.kind = DeformRequest::Kind::kCancel});
    select_keys();
  }
}

}  // namespace mw::editor
