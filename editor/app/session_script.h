// The session's steps as a `meshwright edit` script (issue #16; docs/edit-scripts.md), so that
// what an engineer did by hand replays in batch: `meshwright edit DECK --script S.json -o OUT`
// on the deck as opened gives the same model bit for bit.
//
// An Edit (positions and flags) does not say how it was made, so each tool records, when it
// applies a step, the script operations that make that step again (SessionRecorder::record,
// keyed by the history step's id). Writing walks the document's history from its start to the
// current state (undone steps left out) and concatenates the steps' operations. A step nobody
// recorded operations for (a journal's recovered steps, a tool without a script op yet) is
// listed by name in SessionExport::missing, and the script is written only when the caller
// accepts that it leaves them out: nothing is dropped silently.
//
// What maps to what (the editor's tools, and the ops the script runs through the same code):
//   manipulator release (arrow, disk, ring)  deform {select: the region's node labels, grab,
//                                            motion, weights, free_ends}, and with relax on
//                                            release relax-local {merge: true, margin}
//   relaxation panel, R                      relax {select: "all" or "selected", crease, corner,
//                                            hierarchical, seed, max_iter}
//   a step of node flags only, unrecorded   select {expr: the node selection after it, by
//   (the selection tools, lock)              labels}, lock / unlock {expr: the nodes it locked,
//                                            unlocked}: derived from the history at writing
//                                            (the named sets lasso / visible are not remade)
//   anything else unrecorded                 named in `missing` (shell selection, deletion,
//                                            recovered moves, penetration fixes, ...)
// Units: the deck's length unit (as the script's), angles in degrees. No ImGui; tested headless
// (tests/edit_script/test_session_script.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/relax/relax.h"
#include "editor/app/deform_tool.h"

namespace mw::editor {

class SessionRecorder {
 public:
  // Called once the document is open (or reopened): the history's start as the script's start.
  void start(const edit::Document& doc);
  // The operations (each one JSON object's text, as the builders below make them) of the step
  // the document just applied (its History::undo_step()). Ignored when there is no step.
  void record(const edit::Document& doc, std::vector<std::string> ops);
  // The step just applied has no exact script operation, and why (named in `missing`).
  void refuse(const edit::Document& doc, std::string reason);
  const std::string* refusal_of(std::uint64_t step_id) const;
  const std::vector<std::string>* ops_of(std::uint64_t step_id) const;
  std::uint64_t start_state() const { return start_state_; }

 private:
  std::uint64_t start_state_ = 0;
  bool started_ = false;
  std::map<std::uint64_t, std::vector<std::string>> ops_;
  std::map<std::uint64_t, std::string> refusals_;
};

struct SessionExport {
  std::string text;                  // the script (JSON), ending in a newline
  std::size_t steps = 0;             // history steps written
  std::size_t operations = 0;        // script operations written
  std::vector<std::string> missing;  // "step 3 (lasso 120 nodes): no script operation recorded", ...
};
// The script of the document's history from the recorder's start to the current state. Steps
// before the start (or a start no longer kept: the history's oldest steps were dropped) are
// named in `missing` too.
SessionExport session_script(const edit::Document& doc, const SessionRecorder& recorder);

// Writes `text` to `path` atomically (a temporary beside it, then a rename); never over the
// document's deck or its journal (kInvalidArgument), nor a directory.
Status write_session_script(const edit::Document& doc, const std::filesystem::path& path, const std::string& text);

// --- The operations' JSON (one object each, numbers in full precision: they replay bit for bit).

// The manipulator's release: deform (+ relax-local merged when it relaxed). Empty when the
// release made no step.
std::vector<std::string> release_ops(const edit::Document& doc, const ReleaseReport& r);
// A relaxation (the relaxation panel's, R): relax with `params`' features (crease, corner, part
// borders), method, seed and iteration limit, over the selected nodes (`selection_only`) or all.
// nullopt, with `why`, for settings no relax field states (another in-line angle, projection off).
std::optional<std::string> relax_op_json(const edit::Document& doc, const relax::RelaxParams& params, bool selection_only,
                                         std::string* why = nullptr);
// A select op with an expression (the selection language, core/select/selection.h); mode
// "replace", "add", "subtract", "intersect"; target "nodes" or "shells".
std::string select_op_json(const std::string& expression, const std::string& mode = "replace",
                           const std::string& target = "nodes");
// "12-40, 57, 90-93": the labels of the non-zero entries of `mask` (one byte per node), runs of
// consecutive labels as ranges. nullopt when a label is negative or zero (no range syntax for it).
std::optional<std::string> node_label_expression(const Model& model, std::span<const std::uint8_t> mask);

}  // namespace mw::editor
