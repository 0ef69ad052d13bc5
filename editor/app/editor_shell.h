// The application shell's state (editor_shell.cpp): the status bar's measurements, the open
// dialog, the recent files, the unsaved-changes question on quit or open, the "save the
// session's steps as a script" dialog, and what each of the two views shows. Plain data; the
// logic is in session_script.h, recent_files.h and views.h (tested headless).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "editor/app/recent_files.h"
#include "editor/app/session_script.h"
#include "editor/app/views.h"

namespace mw::editor {

struct ShellState {
  // Status bar: the frame time (smoothed), the selection's size as of a selection version.
  std::chrono::steady_clock::time_point last_frame{};
  double frame_ms = 0;
  std::uint64_t selection_version = 0;
  std::size_t selected_nodes = 0;
  // Open dialog (Ctrl+O): a path typed or clicked, the folder listed.
  bool open_dialog = false;
  char open_path[1024] = {};
  std::optional<DirListing> listing;
  std::string listing_error;
  bool show_hidden = false;
  // Recent files ($XDG_CONFIG_HOME/meshwright/recent); not written by --screenshot runs.
  std::vector<std::string> recent;
  bool remember_recent = true;
  // The unsaved-changes question before quitting (window close, Ctrl+Q) or opening another
  // deck: what waits for the answer, and a save started by "Save" (then quit or open once the
  // save went through, give up when it was cancelled or failed).
  enum class Leave : std::uint8_t { kNone, kQuit, kOpen } leave = Leave::kNone;
  std::string leave_open_path;
  bool asking_leave = false, saving_to_leave = false, quit_now = false;
  // The session script dialog.
  bool script_dialog = false;
  char script_path[1024] = {};
  bool script_partial = false;  // write even though steps have no script operation
  std::optional<SessionExport> script_preview;
  // The criteria a script judges with for this deck (the crash preset in its unit), as JSON.
  std::string script_criteria_json;
  // The two views: what each shows (left, right) and their history states' positions.
  ViewState view_state[2] = {{ViewState::Kind::kReference, 0}, {}};
  mutable StateView state_view[2];  // caches: filled by const queries (the camera fit)
};

}  // namespace mw::editor
