// The application shell (issue #16): the status bar, Ctrl+O's open dialog and the recent
// files, the unsaved-changes question before quitting (window close, Ctrl+Q) or opening another
// deck, the "save the session's steps as a script" dialog, and the two views' states. ImGui
// only here; the logic is in session_script.h, recent_files.h and views.h. See editor.h.
#include "editor/app/editor.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>

#include "core/edit/history.h"

namespace mw::editor {
namespace {

void copy_to(char* dst, std::size_t n, const std::string& s) {
  const std::size_t k = std::min(n - 1, s.size());
  std::memcpy(dst, s.data(), k);
  dst[k] = 0;
}

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

bool is_current(const edit::Document& doc, const ViewState& v) {
  return v.kind == ViewState::Kind::kCurrent ||
         (v.kind == ViewState::Kind::kHistory && v.state == doc.history().current_state());
}

}  // namespace

// --- The two views ---------------------------------------------------------------------------

Shown* Editor::view_shown(int i, int nviews) {
  if (nviews == 2 && shell_.view_state[i].kind == ViewState::Kind::kReference && ref_) return &*ref_;
  return &*doc_;
}

const StateCompare* Editor::view_override(View& v) {
  const int i = &v == &views_[1] ? 1 : 0;
  const bool two = views_[1].target != nullptr;
  if (two && !is_current(doc_->doc, shell_.view_state[i])) {
    std::string error;
    const StateCompare* c = shell_.state_view[i].shown(doc_->doc, shell_.view_state[i], &error);
    if (!c && !error.empty()) ui_.status = "view: " + error;
    return c;
  }
  return compare_.shown(doc_->doc);  // the current state, or the compared one (C)
}

engine::DrawOptions Editor::view_draw_options(const View& v, engine::DrawOptions opt) {
  const int i = &v == &views_[1] ? 1 : 0;
  // The glyphs judge the current state: not drawn over another state's positions.
  if (views_[1].target && shell_.view_state[i].kind == ViewState::Kind::kHistory && !is_current(doc_->doc, shell_.view_state[i]))
    opt.glyphs = false;
  return opt;
}

std::string Editor::view_label(int i) const {
  const ViewState& s = shell_.view_state[i];
  if (s.kind == ViewState::Kind::kReference && ref_) return "reference   " + file_name(ref_->path);
  return view_state_label(doc_->doc, s) + "   " + file_name(doc_->path);
}

bool Editor::views_block_editing() {
  if (!ui_.dual || is_current(doc_->doc, shell_.view_state[1])) return false;
  ui_.status = "the right view shows " + view_state_label(doc_->doc, shell_.view_state[1]) +
               ": set it to \"current\" to edit (Two views)";
  return true;
}

void Editor::extend_depth_box(BoundingBox& box) const {
  auto add = [&](const BoundingBox& b) {
    if (b.empty) return;
    for (int a = 0; a < 3; ++a) {
      box.min[a] = box.empty ? b.min[a] : std::min(box.min[a], b.min[a]);
      box.max[a] = box.empty ? b.max[a] : std::max(box.max[a], b.max[a]);
    }
    box.empty = false;
  };
  if (!ui_.dual) return;
  for (int i = 0; i < 2; ++i) {
    const ViewState& s = shell_.view_state[i];
    if (s.kind == ViewState::Kind::kReference && ref_) add(ref_->model().bounding_box());
    if (s.kind == ViewState::Kind::kHistory && !is_current(doc_->doc, s))
      if (const StateCompare* c = shell_.state_view[i].shown(doc_->doc, s)) add(c->box);
  }
}

// --- Opening, recent files, leaving ----------------------------------------------------------

bool Editor::script_judges_alike(const quality::Criteria* judged_by) const {
  return quality::criteria_to_json(judged_by ? *judged_by : quality::crash_preset()) == shell_.script_criteria_json;
}

void Editor::record_step(std::vector<std::string> ops, const quality::Criteria* judged_by) {
  const bool relaxes = std::any_of(ops.begin(), ops.end(), [](const std::string& op) {
    return op.find("\"op\":\"relax") != std::string::npos;
  });
  if (ops.empty()) {
    session_.refuse(doc_->doc, "no script operation names this region (node labels of 0 or below)");
  } else if (relaxes && !script_judges_alike(judged_by)) {
    session_.refuse(doc_->doc, "its relaxation judged with criteria a script cannot name (\"" +
                                   (judged_by ? judged_by->name : std::string("crash, mm")) +
                                   "\"; a script's preset is scaled to the deck's unit)");
  } else {
    session_.record(doc_->doc, std::move(ops));
  }
}

void Editor::after_open() {
  session_.start(doc_->doc);
  {
    quality::Criteria c = quality::crash_preset();  // what edit::script_criteria gives for "crash"
    quality::scale_lengths(c, 1.0 / mm_per_unit(doc_->units.length));
    shell_.script_criteria_json = quality::criteria_to_json(c);
  }
  shell_.view_state[0] = ref_ ? ViewState{ViewState::Kind::kReference, 0}
                              : ViewState{ViewState::Kind::kHistory, doc_->doc.history().base_state()};
  shell_.view_state[1] = {};
  const std::filesystem::path file = recent_files_path();
  shell_.recent = read_recent(file);
  if (!shell_.remember_recent) return;
  shell_.recent = add_recent(shell_.recent, doc_->path);
  if (Status s = write_recent(file, shell_.recent); !s) std::cerr << "recent files not kept: " << s.error().to_string() << "\n";
}

void Editor::open_deck(const std::string& path) {
  if (worker_.busy()) {
    ui_.status = "not opened: an operation is running (wait for it or cancel it)";
    return;
  }
  if (tool_.dragging()) tool_.cancel();
  Result<edit::Document> d = edit::Document::open(path);
  if (!d) {
    ui_.status = "not opened: " + d.error().to_string();
    return;
  }
  // The old document's journal detached first: it must not record the switch.
  doc_->doc.set_observer(nullptr);
  journal_.reset();
  doc_.emplace(path, std::move(*d));
  tool_.unlock();
  tool_.clear_axis();
  deform_requests_.clear();
  rotate_panel_.picking = 0;
  compare_ = CompareController{};
  relax_maps_.reset();
  relax_panel_.picked.reset();
  rows_.clear();
  for (View& v : views_) v.uploaded = nullptr, v.compare_shown.reset(), v.preview = 0, v.preview_glyphs = false;
  if (ui_.field == FieldChoice::kRelaxMap || ui_.field == FieldChoice::kStateDisplacement) ui_.field = FieldChoice::kPart;
  const Diagnostics& warnings = doc_->doc.deck().warnings;
  ui_.status = "opened " + path + (warnings.empty() ? "" : " (" + std::to_string(warnings.size()) + " reader warnings)");
  // The journal beside it, as at start: a recoverable one is asked about.
  probe_ = edit::probe_recovery(doc_->doc.deck());
  using State = edit::RecoveryProbe::State;
  if (probe_.state == State::kRecoverable || probe_.state == State::kMismatch || probe_.state == State::kUnreadable)
    asking_recovery_ = true;
  else
    start_journal(false);
  after_open();
  camera_ = fit_view(preset_);
  if (window_) glfwSetWindowTitle(window_, ("Meshwright - " + path).c_str());
  dirty_field_ = true;
}

void Editor::request_leave(ShellState::Leave what, const std::string& open_path) {
  shell_.leave = what;
  shell_.leave_open_path = open_path;
  if (doc_->doc.modified()) {
    shell_.asking_leave = true;
    ui_.status = std::string("unsaved changes: save, discard or cancel before ") +
                 (what == ShellState::Leave::kQuit ? "quitting" : "opening " + open_path);
    return;
  }
  if (what == ShellState::Leave::kQuit) shell_.quit_now = true;
  else open_deck(open_path);
  shell_.leave = ShellState::Leave::kNone;
}

bool Editor::quit_requested() {
  if (window_ && glfwWindowShouldClose(window_) && !shell_.quit_now) {
    glfwSetWindowShouldClose(window_, GLFW_FALSE);  // asked first when there are unsaved changes
    if (!shell_.asking_leave) request_leave(ShellState::Leave::kQuit);
  }
  return shell_.quit_now;
}

void Editor::shell_keys() {
  const InputFrame& in = input_;
  if (in.ctrl && in.key_pressed(GLFW_KEY_O)) {
    shell_.open_dialog = true;
    if (!shell_.open_path[0]) copy_to(shell_.open_path, sizeof shell_.open_path, std::filesystem::path(doc_->path).parent_path().string());
    shell_.listing.reset();
  }
  if (in.ctrl && in.key_pressed(GLFW_KEY_Q)) request_leave(ShellState::Leave::kQuit);
}

// --- Panel, status bar, dialogs --------------------------------------------------------------

void Editor::draw_shell_panel() {
  if (ImGui::CollapsingHeader("File", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::Button("open (Ctrl+O)")) {
      shell_.open_dialog = true;
      copy_to(shell_.open_path, sizeof shell_.open_path, std::filesystem::path(doc_->path).parent_path().string());
      shell_.listing.reset();
    }
    ImGui::SameLine();
    if (ImGui::Button("save steps as script")) {
      shell_.script_dialog = true;
      shell_.script_partial = false;
      shell_.script_preview = session_script(doc_->doc, session_);
      if (!shell_.script_path[0]) copy_to(shell_.script_path, sizeof shell_.script_path, doc_->path + ".session.json");
    }
    ImGui::SameLine();
    if (ImGui::Button("quit (Ctrl+Q)")) request_leave(ShellState::Leave::kQuit);
    if (!shell_.recent.empty() && ImGui::TreeNode("recent files")) {
      for (std::size_t i = 0; i < shell_.recent.size(); ++i) {
        ImGui::PushID(int(i));
        if (ImGui::Selectable(file_name(shell_.recent[i]).c_str())) request_leave(ShellState::Leave::kOpen, shell_.recent[i]);
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", shell_.recent[i].c_str());
        ImGui::PopID();
      }
      ImGui::TreePop();
    }
  }
  if (!ImGui::CollapsingHeader("Two views")) return;
  if (ImGui::Checkbox("two views side by side", &ui_.dual)) dirty_field_ = true;
  if (!ui_.dual) return;
  const edit::Document& d = doc_->doc;
  for (int i = 0; i < 2; ++i) {
    ImGui::PushID(i);
    const std::string current = view_state_label(d, shell_.view_state[i]);
    if (ImGui::BeginCombo(i == 0 ? "left" : "right", current.c_str())) {
      std::optional<ViewState> chosen;
      if (ref_ && ImGui::Selectable(("reference " + file_name(ref_->path)).c_str(),
                                    shell_.view_state[i].kind == ViewState::Kind::kReference))
        chosen = ViewState{ViewState::Kind::kReference, 0};
      for (const HistoryRow& r : history_rows(d)) {
        const std::string label = r.position == 0 ? "start" : std::to_string(r.position) + ". " + r.description;
        ImGui::BeginDisabled(!r.comparable);
        if (ImGui::Selectable(label.c_str(), shell_.view_state[i] == ViewState{ViewState::Kind::kHistory, r.state}))
          chosen = ViewState{ViewState::Kind::kHistory, r.state};
        ImGui::EndDisabled();
      }
      if (ImGui::Selectable("current", shell_.view_state[i].kind == ViewState::Kind::kCurrent)) chosen = ViewState{};
      ImGui::EndCombo();
      if (chosen) shell_.view_state[i] = *chosen, dirty_field_ = true;
    }
    ImGui::PopID();
  }
  ImGui::TextDisabled("one camera for both; edits need \"current\" on the right");
}

float Editor::status_bar_height() const { return 2 * ImGui::GetTextLineHeightWithSpacing() + 8; }

void Editor::draw_status_bar() {
  const auto now = std::chrono::steady_clock::now();
  if (shell_.last_frame.time_since_epoch().count() != 0) {
    const double ms = std::chrono::duration<double, std::milli>(now - shell_.last_frame).count();
    shell_.frame_ms = shell_.frame_ms == 0 ? ms : 0.9 * shell_.frame_ms + 0.1 * ms;  // smoothed
  }
  shell_.last_frame = now;
  const edit::Document& d = doc_->doc;
  if (d.versions().selection != shell_.selection_version) {
    shell_.selection_version = d.versions().selection;
    shell_.selected_nodes = 0;
    for (std::uint8_t f : d.model().nodes.flags) shell_.selected_nodes += (f & kNodeSelected) != 0;
  }
  std::string running = "idle";
  if (const std::optional<JobProgress> p = worker_.progress())
    running = p->name + " " + std::to_string(int(p->fraction * 100)) + " %" + (p->cancelling ? " (cancelling)" : "");
  else if (tool_.dragging())
    running = tool_.handle() == Handle::kArc ? "rotating" : "dragging the manipulator";
  char line1[256], line2[256];
  std::snprintf(line1, sizeof line1, "%zu nodes, %zu shells, %zu selected", d.model().nodes.size(), d.model().shells.size(),
                shell_.selected_nodes);
  std::snprintf(line2, sizeof line2, "%.1f ms/frame   %s%s", shell_.frame_ms, running.c_str(), d.modified() ? ", unsaved" : "");
  // Along the bottom of the side panel: the views keep their full size (and the tests that
  // compare the views' pixels see no changing text there).
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float h = status_bar_height();
  ImGui::SetNextWindowPos(ImVec2(0, size.y - h));
  ImGui::SetNextWindowSize(ImVec2(float(kPanelWidth), h));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 4));
  ImGui::PushStyleColor(ImGuiCol_WindowBg, IM_COL32(225, 230, 240, 255));
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus);
  ImGui::TextUnformatted(line1);
  ImGui::TextUnformatted(line2);
  ImGui::End();
  ImGui::PopStyleColor();
  ImGui::PopStyleVar();
}

void Editor::draw_shell_dialogs() {
  // A save started by "Save" in the question: leave once it went through, stay when not.
  if (shell_.saving_to_leave && !pending_save_) {
    shell_.saving_to_leave = false;
    if (!doc_->doc.modified()) {
      if (shell_.leave == ShellState::Leave::kQuit) shell_.quit_now = true;
      else if (shell_.leave == ShellState::Leave::kOpen) open_deck(shell_.leave_open_path);
    }
    shell_.leave = ShellState::Leave::kNone;
  }
  if (shell_.asking_leave) {
    ImGui::OpenPopup("Unsaved changes");
    ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::Text("%s has %zu unsaved steps.", file_name(doc_->path).c_str(), doc_->doc.history().undo_count());
      ImGui::TextUnformatted(shell_.leave == ShellState::Leave::kQuit ? "Save them before quitting?"
                                                                     : ("Save them before opening " + file_name(shell_.leave_open_path) + "?").c_str());
      std::optional<std::string> answer;
      if (ImGui::Button("Save")) answer = "save";
      ImGui::SameLine();
      if (ImGui::Button("Discard")) answer = "discard";
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("the steps and their journal are deleted");
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) answer = "cancel";
      if (answer) run_shell_action("leave-answer:" + *answer);
      if (!shell_.asking_leave) ImGui::CloseCurrentPopup();
      ImGui::EndPopup();
    }
  }
  if (shell_.open_dialog) {
    ImGui::OpenPopup("Open deck");
    ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowSize(ImVec2(640, 460), ImGuiCond_Always);
    if (ImGui::BeginPopupModal("Open deck", nullptr, ImGuiWindowFlags_NoResize)) {
      ImGui::SetNextItemWidth(-1);
      if (ImGui::InputText("##path", shell_.open_path, sizeof shell_.open_path)) shell_.listing.reset();
      // The folder listed: the path itself when it is one, else the folder it lies in.
      std::error_code ec;
      std::filesystem::path typed(shell_.open_path);
      const std::filesystem::path dir = std::filesystem::is_directory(typed, ec) ? typed : typed.parent_path();
      if (!shell_.listing || shell_.listing->dir != std::filesystem::absolute(dir.empty() ? "." : dir, ec).lexically_normal()) {
        Result<DirListing> l = list_directory(dir.empty() ? "." : dir, shell_.show_hidden);
        if (l) shell_.listing = std::move(*l), shell_.listing_error.clear();
        else shell_.listing.reset(), shell_.listing_error = l.error().to_string();
      }
      if (ImGui::Checkbox("hidden files", &shell_.show_hidden)) shell_.listing.reset();
      ImGui::BeginChild("listing", ImVec2(0, 330), true);
      std::optional<std::filesystem::path> go;
      bool open_now = false;
      if (shell_.listing) {
        if (ImGui::Selectable("..")) go = shell_.listing->dir.parent_path();
        for (const DirEntry& e : shell_.listing->entries) {
          const std::string label = e.directory ? e.name + "/" : e.name;
          if (!e.directory && !e.deck) ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
          if (ImGui::Selectable(label.c_str(), false, ImGuiSelectableFlags_AllowDoubleClick)) {
            go = shell_.listing->dir / e.name;
            open_now = !e.directory && ImGui::IsMouseDoubleClicked(0);
          }
          if (!e.directory && !e.deck) ImGui::PopStyleColor();
        }
        if (shell_.listing->truncated) ImGui::TextDisabled("(more than %zu entries: type the name)", kMaxDirectoryEntries);
      } else {
        ImGui::TextWrapped("%s", shell_.listing_error.c_str());
      }
      ImGui::EndChild();
      if (go) {
        std::string p = go->lexically_normal().string();
        if (std::filesystem::is_directory(*go, ec) && !p.ends_with('/')) p += '/';
        copy_to(shell_.open_path, sizeof shell_.open_path, p);
        shell_.listing.reset();
      }
      const bool is_file = std::filesystem::is_regular_file(typed, ec);
      ImGui::BeginDisabled(!is_file);
      if (ImGui::Button("Open") || (open_now && is_file)) {
        shell_.open_dialog = false;
        ImGui::CloseCurrentPopup();
        request_leave(ShellState::Leave::kOpen, typed.string());
      }
      ImGui::EndDisabled();
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) shell_.open_dialog = false, ImGui::CloseCurrentPopup();
      ImGui::EndPopup();
    }
  }
  if (shell_.script_dialog) {
    ImGui::OpenPopup("Save the session's steps as a script");
    ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    if (ImGui::BeginPopupModal("Save the session's steps as a script", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      const SessionExport& e = *shell_.script_preview;
      ImGui::Text("%zu steps as %zu operations of `meshwright edit`", e.steps, e.operations);
      ImGui::TextDisabled("replays on the deck as opened: meshwright edit DECK --script FILE -o OUT");
      if (!e.missing.empty()) {
        ImGui::TextColored(ImVec4(0.75f, 0.1f, 0.1f, 1), "%zu steps have no script operation:", e.missing.size());
        for (std::size_t i = 0; i < e.missing.size() && i < 12; ++i) ImGui::BulletText("%s", e.missing[i].c_str());
        if (e.missing.size() > 12) ImGui::Text("... and %zu more", e.missing.size() - 12);
        ImGui::Checkbox("write the others anyway (the replay will differ)", &shell_.script_partial);
      }
      ImGui::SetNextItemWidth(480);
      ImGui::InputText("file", shell_.script_path, sizeof shell_.script_path);
      ImGui::BeginDisabled(!e.missing.empty() && !shell_.script_partial);
      if (ImGui::Button("Write")) {
        run_shell_action((shell_.script_partial ? "save-script-partial:" : "save-script:") + std::string(shell_.script_path));
        shell_.script_dialog = false;
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndDisabled();
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) shell_.script_dialog = false, ImGui::CloseCurrentPopup();
      ImGui::EndPopup();
    }
  }
}

bool Editor::run_shell_action(const std::string& action) {
  if (action.starts_with("open:") && action.size() > 5) {
    request_leave(ShellState::Leave::kOpen, action.substr(5));
  } else if (action == "quit") {
    request_leave(ShellState::Leave::kQuit);
    if (shell_.quit_now) ui_.status = "quitting";
  } else if (action.starts_with("leave-answer:")) {
    const std::string a = action.substr(13);
    if (!shell_.asking_leave) {
      ui_.status = "no unsaved-changes question is open";
    } else if (a == "save") {
      shell_.asking_leave = false;
      shell_.saving_to_leave = true;
      request_save("");  // the replace question follows for the deck itself
    } else if (a == "discard") {
      shell_.asking_leave = false;
      if (journal_) {
        const std::filesystem::path j = journal_->journal().path();
        doc_->doc.set_observer(nullptr);
        journal_.reset();
        std::error_code ec;
        std::filesystem::remove(j, ec);
      }
      ui_.status = "unsaved steps discarded";
      if (shell_.leave == ShellState::Leave::kQuit) shell_.quit_now = true;
      else if (shell_.leave == ShellState::Leave::kOpen) {
        // Opened afresh even when it is the same deck: the discarded steps are gone.
        open_deck(shell_.leave_open_path);
      }
      shell_.leave = ShellState::Leave::kNone;
    } else if (a == "cancel") {
      shell_.asking_leave = false;
      shell_.leave = ShellState::Leave::kNone;
      ui_.status = "stayed";
    } else {
      ui_.status = "leave-answer: expected save, discard or cancel";
    }
  } else if (action.starts_with("save-script:") || action.starts_with("save-script-partial:")) {
    const bool partial = action.starts_with("save-script-partial:");
    const std::string path = action.substr(action.find(':') + 1);
    const SessionExport e = session_script(doc_->doc, session_);
    if (!e.missing.empty() && !partial) {
      ui_.status = "script not written: " + std::to_string(e.missing.size()) + " steps have no script operation:";
      for (const std::string& m : e.missing) ui_.status += "\n  " + m;
    } else if (Status s = write_session_script(doc_->doc, path, e.text); !s) {
      ui_.status = "script not written: " + s.error().to_string();
    } else {
      ui_.status = "script written: " + path + " (" + std::to_string(e.steps) + " steps, " + std::to_string(e.operations) +
                   " operations" + (e.missing.empty() ? "" : ", " + std::to_string(e.missing.size()) + " steps left out") + ")";
    }
  } else if (action.starts_with("view-state:")) {
    const std::string v = action.substr(11);
    const std::size_t slash = v.find('/');
    if (slash == std::string::npos) {
      ui_.status = "view-state: expected LEFT/RIGHT (current, start, reference or a history row)";
    } else {
      Result<ViewState> l = parse_view_state(doc_->doc, ref_.has_value(), v.substr(0, slash));
      Result<ViewState> r = parse_view_state(doc_->doc, ref_.has_value(), v.substr(slash + 1));
      if (!l || !r) {
        ui_.status = "view-state: " + (!l ? l.error() : r.error()).to_string();
      } else {
        shell_.view_state[0] = *l, shell_.view_state[1] = *r;
        ui_.dual = true;
        dirty_field_ = true;
        ui_.status = "views: " + view_state_label(doc_->doc, *l) + " | " + view_state_label(doc_->doc, *r);
      }
    }
  } else {
    return false;
  }
  return true;
}

}  // namespace mw::editor
