// What the panel, the keys and --actions request of the edited document: relax, undo and redo,
// history steps and compare, save, and the journal at open. Edits go through the document
// (apply_step, undo, redo, save); none is made while comparing. See editor.h.
#include "editor/app/editor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/edit/history.h"
#include "core/edit/journal.h"
#include "core/edit/relax_operation.h"
#include "core/io/deck_io.h"
#include "core/io/output_files.h"
#include "core/model/rigid.h"
#include "core/relax/relax.h"

namespace mw::editor {


bool Editor::editing_blocked() {
  if (job_blocks_editing()) return true;  // the job reads the document: editing waits (editor_jobs.cpp)
  if (views_block_editing()) return true;  // the right view shows another state (editor_shell.cpp)
  if (tool_.dragging()) {
    // The drag's session holds the positions it grabbed: another edit now would void its release.
    ui_.status = "finish the manipulator's drag (release) or cancel it (Esc) first";
    return true;
  }
  if (compare_.active()) {
    // Refused rather than leaving compare: the edit would start from a state the view does not show.
    ui_.status = "comparing with " + state_label(compare_.chosen(doc_->doc)) +
                 ": press C (or untick compare) to return to the current state before editing";
    return true;
  }
  if (!asking_recovery_) return false;
  ui_.status = "answer the journal question first";
  return true;
}

std::string Editor::state_label(std::uint64_t state) const {
  const edit::History& h = doc_->doc.history();
  const std::optional<std::size_t> pos = h.state_position(state);
  if (!pos) return "a state no longer kept";
  if (*pos == 0) return "the start";
  return "step " + std::to_string(*pos) + " (" + h.steps()[*pos - 1].edit.description + ")";
}

void Editor::toggle_compare() {
  if (asking_recovery_) {  // recovering would change the document under the compared view
    ui_.status = "answer the journal question first";
    return;
  }
  edit::Document& d = doc_->doc;
  if (Status s = compare_.set_active(d, !compare_.active()); !s) {
    ui_.status = "compare: " + s.error().to_string();
    return;
  }
  if (compare_.active()) {
    Result<const StateCompare*> c = compare_.comparison(d);
    ui_.status = "comparing: showing " + state_label(compare_.chosen(d)) + ", " +
                 std::to_string(c ? (*c)->differing.size() : 0) + " nodes where they were" +
                 " (C shows the current state again; edits are refused meanwhile)";
  } else {
    ui_.status = "showing the current state";
  }
  dirty_field_ = true;
}

void Editor::choose_compare_state(std::uint64_t state) {
  if (Status s = compare_.choose(doc_->doc, state); !s) {
    ui_.status = "compare: " + s.error().to_string();
    return;
  }
  ui_.status = "compare with " + state_label(state) + (compare_.active() ? " (shown)" : " (C shows it)");
  dirty_field_ = true;
}

void Editor::go_to_step(std::uint64_t state) {
  if (editing_blocked()) return;
  const std::string what = state_label(state);
  std::size_t steps = 0;
  const Status s = go_to_state(doc_->doc, state, &steps);
  ui_.status = s ? "went to " + what + " (" + std::to_string(steps) + " steps undone or redone)" : s.error().to_string();
  dirty_field_ = true;
}

void Editor::request_save(const std::string& target_in) {
  if (asking_recovery_) { ui_.status = "answer the journal question first"; return; }
  const std::string target = target_in.empty() ? doc_->path : target_in;
  // The document writes its own format losslessly; another extension would be misleading.
  if (const std::optional<io::DeckFormat> f = io::format_from_extension(target);
      f && *f != doc_->doc.deck().source.format) {
    ui_.status = std::string("not saved: ") + target + " names a " + io::format_name(*f) + " deck, this one is " +
                 io::format_name(doc_->doc.deck().source.format) + " (use `meshwright convert` afterwards)";
    return;
  }
  // The live journal beside the deck holds the unsaved steps: writing the deck over it and then
  // clearing the journal (Document::save's on_saved) would leave neither.
  const std::filesystem::path journal = edit::journal_path_for(doc_->path);
  const std::optional<io::FileId> t = io::file_id(target), read = io::file_id(doc_->path);
  if (std::filesystem::path(target).lexically_normal() == journal.lexically_normal() ||
      (t && t == io::file_id(journal))) {
    ui_.status = "not saved: " + target + " is this document's journal of unsaved steps";
    return;
  }
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(target, ec);
  if (std::filesystem::exists(st)) {
    // Asking "replace?" about a directory, FIFO or device would be pointless: write_deck refuses them.
    if (!std::filesystem::is_regular_file(st)) {
      ui_.status = "not saved: " + target + " exists and is not a regular file";
      return;
    }
    pending_save_ = target;
    ui_.status = "replace " + target + (t && t == read ? " (this document's deck)" : "") + "? waiting for the confirmation";
    return;
  }
  save_now(target);
}

void Editor::save_now(std::string target) {
  pending_save_.reset();
  io::WritePolicy policy;
  // Only the deck itself is replaced in place, and only after the user said so; an include or
  // another file read stays refused by write_deck.
  const std::optional<io::FileId> t = io::file_id(target), read = io::file_id(doc_->path);
  policy.in_place = t && t == read;
  Result<io::WriteReport> written = doc_->doc.save(target, policy);
  if (!written) {
    ui_.status = "not saved: " + written.error().to_string();
    return;
  }
  doc_->path = target;
  ui_.status = "saved " + target + (compare_.active() ? " (the current state, not the compared one)" : "");
  for (const Diagnostic& w : written->warnings) ui_.status += "\n" + w.to_string();
}

void Editor::undo() {
  if (editing_blocked()) return;
  edit::Document& d = doc_->doc;
  if (!d.can_undo()) { ui_.status = "nothing to undo"; return; }
  const std::string what = d.history().undo_step().edit.description;
  if (Status s = d.undo(); !s) { ui_.status = s.error().to_string(); return; }
  ui_.status = "undone: " + what;
  dirty_field_ = true;
}

void Editor::redo() {
  if (editing_blocked()) return;
  edit::Document& d = doc_->doc;
  if (!d.can_redo()) { ui_.status = "nothing to redo"; return; }
  const std::string what = d.history().redo_step().edit.description;
  if (Status s = d.redo(); !s) { ui_.status = s.error().to_string(); return; }
  ui_.status = "redone: " + what;
  dirty_field_ = true;
}

bool Editor::run_action(const std::string& action) {
  // goto:K and compare-with:K name a row of the history panel (0 = start, K = after step K).
  auto row_state = [&](std::string_view prefix) -> std::optional<std::uint64_t> {
    const std::string k = action.substr(prefix.size());
    if (k.empty() || k.size() > 9 || k.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    const std::vector<HistoryRow> rows = history_rows(doc_->doc);
    const std::size_t pos = std::stoul(k);
    if (pos >= rows.size()) return std::nullopt;
    return rows[pos].state;
  };
  if (action == "relax") start_relax(true);  // started on the worker, waited for and applied
  else if (run_relax_action(action)) {}
  else if (run_quality_action(action)) {}
  else if (run_penetration_action(action)) {}
  else if (action == "undo") undo();
  else if (action == "redo") redo();
  else if (action == "compare") toggle_compare();
  else if (action == "save") request_save("");
  else if (action.starts_with("save-as:") && action.size() > 8) request_save(action.substr(8));
  else if (action == "confirm-save" || action == "cancel-save") {
    if (!pending_save_) ui_.status = "no save is waiting for a confirmation";
    else if (action == "confirm-save") save_now(*pending_save_);
    else pending_save_.reset(), ui_.status = "not saved";
  }
  else if (action.starts_with("lock:")) {
    const std::string k = action.substr(5);
    const Model& m = doc_->model();
    const auto it = k.empty() || k.size() > 18 || k.find_first_not_of("0123456789") != std::string::npos
                        ? m.nodes.label.end()
                        : std::find(m.nodes.label.begin(), m.nodes.label.end(), Label(std::stoll(k)));
    if (it == m.nodes.label.end()) ui_.status = "no node labelled " + k;
    else deform_requests_.push_back({.kind = DeformRequest::Kind::kLock,
                                     .node = NodeIndex(std::uint32_t(it - m.nodes.label.begin()))});
    apply_deform_requests();
    if (it != m.nodes.label.end()) ui_.status = deform_text_;
  }
  else if (action.starts_with("drag-normal:") || action.starts_with("drag-slide:") || action.starts_with("move-normal:")) {
    // A number, or three separated by '/': deck length unit.
    const std::string v = action.substr(action.find(':') + 1);
    std::vector<double> a;
    bool bad = false;
    for (std::size_t b = 0; b <= v.size() && a.size() <= 3;) {
      const std::size_t e = std::min(v.find('/', b), v.size());
      const std::string part = v.substr(b, e - b);
      char* end = nullptr;
      const double x = std::strtod(part.c_str(), &end);
      bad = bad || part.empty() || end != part.c_str() + part.size() || !std::isfinite(x);
      a.push_back(x);
      b = e + 1;
    }
    const std::size_t k = bad ? 0 : a.size();
    a.resize(3, 0.0);
    const bool slide = action.starts_with("drag-slide:");
    if (k != (slide ? 3u : 1u)) {
      ui_.status = "bad amount in " + action + (slide ? " (X/Y/Z)" : " (a number)");
    } else if (action.starts_with("move-normal:")) {
      deform_requests_.push_back({.kind = DeformRequest::Kind::kExact, .handle = Handle::kArrow, .amount = {a[0], 0, 0}});
    } else {
      deform_requests_.push_back({.kind = DeformRequest::Kind::kPress, .handle = slide ? Handle::kDisk : Handle::kArrow});
      deform_requests_.push_back({.kind = DeformRequest::Kind::kDrag, .amount = {a[0], a[1], a[2]}});
    }
    apply_deform_requests();
    if (tool_.has_preview()) ui_.status = deform_text_;
  }
  else if (action == "release" || action == "cancel") {
    deform_requests_.push_back({.kind = action == "release" ? DeformRequest::Kind::kRelease : DeformRequest::Kind::kCancel});
    if (!tool_.dragging()) ui_.status = "no drag to " + action;
    apply_deform_requests();
  }
  else if (action == "relax-on-release:on" || action == "relax-on-release:off") {
    deform_panel_.relax_on_release = action.ends_with(":on");
    ui_.status = std::string("relax on release ") + (deform_panel_.relax_on_release ? "on" : "off");
  }
  else if (run_rotate_action(action)) {}
  else if (action.starts_with("replay-dump-selection:") && action.size() > 22) replay_dump_selection(action.substr(22));
  else if (run_shell_action(action)) {}
  else if (action == "glyphs") ui_.glyphs = !ui_.glyphs, ui_.status = ui_.glyphs ? "glyphs on" : "glyphs off";
  else if (action == "field:state-displacement") {
    ui_.field = FieldChoice::kStateDisplacement;
    dirty_field_ = true;
    ui_.status = "field: displacement from " + state_label(compare_.chosen(doc_->doc));
  } else if (action == "field:thickness" || action == "field:distance") {  // editor/common/fields.h
    ui_.field = action == "field:thickness" ? FieldChoice::kThickness : FieldChoice::kDistance;
    dirty_field_ = true;
    ui_.status = action;
  } else if (action.starts_with("field:part-distance:")) {  // FROM;TO, selection expressions
    const std::string spec = action.substr(20);
    const std::size_t semi = spec.find(';');
    if (semi == std::string::npos || semi >= sizeof ui_.distance_from || spec.size() - semi - 1 >= sizeof ui_.distance_to) {
      ui_.status = "field:part-distance: give FROM;TO (selection expressions, each under 256 characters)";
    } else {
      std::snprintf(ui_.distance_from, sizeof ui_.distance_from, "%s", spec.substr(0, semi).c_str());
      std::snprintf(ui_.distance_to, sizeof ui_.distance_to, "%s", spec.substr(semi + 1).c_str());
      ui_.field = FieldChoice::kPartDistance;
      ui_.color_map = 2;  // coolwarm: the two sides of the target read apart
      dirty_field_ = true;
      ui_.status = "field: distance from " + spec.substr(0, semi) + " to " + spec.substr(semi + 1);
    }
  } else if (action.starts_with("field-range:")) {  // LO/HI: a fixed colour range (auto range off)
    float lo = 0, hi = 0;
    char tail = 0;
    if (std::sscanf(action.c_str() + 12, "%f/%f%c", &lo, &hi, &tail) != 2 || !std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
      ui_.status = "field-range: give LO/HI, finite, LO < HI";
    } else {
      ui_.auto_range = false, ui_.range[0] = lo, ui_.range[1] = hi;
      dirty_field_ = true;
      ui_.status = "field range " + action.substr(12);
    }
  } else if (action.starts_with("goto:") || action.starts_with("compare-with:")) {
    const bool go = action.starts_with("goto:");
    const std::optional<std::uint64_t> state = row_state(go ? "goto:" : "compare-with:");
    if (!state) ui_.status = "no such history row: " + action;
    else if (go) go_to_step(*state);
    else choose_compare_state(*state);
  } else if (!run_select_action(action)) {
    return false;
  }
  std::cout << action << ": " << ui_.status << "\n" << quality_line() << "\n";
  return true;
}

std::string Editor::quality_line() {
  const quality::PartSummary& total = doc_->quality().total();
  return "quality: " + std::to_string(total.failed) + " shells failed, " + std::to_string(total.warned) + " warned";
}

void Editor::start_journal(bool recover) {
  asking_recovery_ = false;
  edit::Document& d = doc_->doc;
  const std::filesystem::path path = probe_.journal.empty() ? edit::journal_path_for(doc_->path) : probe_.journal;
  // The default place is left to the journal, so that after "save as" it moves beside the new deck.
  const std::optional<std::filesystem::path> explicit_path =
      path == edit::journal_path_for(doc_->path) ? std::nullopt : std::optional<std::filesystem::path>(path);
  using State = edit::RecoveryProbe::State;
  if ((probe_.state == State::kMismatch || probe_.state == State::kUnreadable) && !recover) {
    // The user keeps the old file: edits are not journaled this session.
    ui_.status = "edits are not journaled (the journal " + path.string() + " was kept): " + probe_.message;
    return;
  }
  // Otherwise a journal that cannot be recovered is replaced, as the user agreed.
  Result<std::unique_ptr<edit::DocumentJournal>> journal = make_error(ErrorCode::kInternal, "no journal");
  if (recover && probe_.state == State::kRecoverable) {
    edit::JournalSummary replayed;
    journal = edit::DocumentJournal::recover(d, explicit_path, &replayed);
    if (!journal) {
      // The document may be partly replayed: open the deck again, as it is on disk, and keep
      // the journal file for another try.
      ui_.status = "recovery failed, the deck is shown as saved and edits are not journaled: " + journal.error().to_string();
      if (std::optional<Shown> fresh = load(doc_->path)) doc_.emplace(std::move(*fresh));
      for (View& v : views_) v.uploaded = nullptr;
      dirty_field_ = true;
      return;
    }
    ui_.status = "recovered " + std::to_string(probe_.steps) + " journaled steps from " + path.string() +
                 (replayed.torn_tail_dropped ? " (an incomplete last step was dropped)" : "");
    dirty_field_ = true;
  } else {
    if (probe_.state == State::kRecoverable) ui_.status = "the journal's " + std::to_string(probe_.steps) + " steps were discarded";
    journal = edit::DocumentJournal::start(d, explicit_path);
    if (!journal) {
      ui_.status += (ui_.status.empty() ? "" : "\n") + std::string("edits are not journaled: ") + journal.error().to_string();
      return;
    }
  }
  journal_ = std::move(*journal);
}

}  // namespace mw::editor
