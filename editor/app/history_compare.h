// The editor's history panel and compare view (issue #14) without a window or ImGui, so tests
// drive them headless: the rows the panel lists, going to a step through the document's undo
// and redo, an earlier (or redo) state's positions and displacement against the current
// state, and bringing a renderer to show either state incrementally.
//
// Compare never changes the document: the renderer draws Document::positions_at(state) in place
// of the model's positions (Renderer::show_positions, only the nodes that differ) and goes back
// with show_model_positions(). The editor refuses edits while it compares (see editor_main.cpp).
//
// Units: the deck's length unit (positions, distances). Single-threaded (the UI thread).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/model/model.h"
#include "engine/renderer.h"

namespace mw::editor {

// One line of the history panel: the start of the kept history, then one per step.
struct HistoryRow {
  std::uint64_t state = 0;    // the state after the step (the start row: History::base_state())
  std::size_t position = 0;   // History::state_position: 0 = start, k = after steps()[k - 1]
  std::string description;    // the step's Edit::description; "start" for the first row
  std::size_t nodes_moved = 0;
  bool current = false;       // the model is in this state
  bool undone = false;        // after the current state: reached by redo
  bool comparable = true;     // check_comparable(): drawable on the current topology
};
std::vector<HistoryRow> history_rows(const edit::Document& doc);

// Undoes or redoes, one step at a time through the document (each step journaled like Ctrl+Z /
// Ctrl+Y), until the current state is `state`. `steps` (optional) gets the steps applied.
// kInvalidArgument for a state the history does not keep; a failing step stops the walk and
// its error is returned (the document is then at the state before that step).
Status go_to_state(edit::Document& doc, std::uint64_t state, std::size_t* steps = nullptr);

// Whether the positions of `state` can be drawn on the current mesh: the state is kept and no
// step between it and the current state changes the topology (edit::changes_topology).
// kInvalidArgument naming the state or the step otherwise.
Status check_comparable(const edit::Document& doc, std::uint64_t state);

// The state the compare view starts with: one undo back, else the first redo state, else the
// current state itself (an empty history).
std::uint64_t default_compare_state(const edit::Document& doc);

// A kept state against the current one.
struct StateCompare {
  std::uint64_t state = 0;              // compared state (history id)
  std::uint64_t current = 0;            // the document's current state when computed
  std::uint64_t positions_version = 0;  // the model's positions version when computed
  edit::StatePositions positions;       // at `state`: one entry per node (deck unit)
  // Nodes whose position at `state` differs bit for bit from the current model, ascending:
  // what the renderer rewrites to show the state, and to show the current one again.
  std::vector<std::uint32_t> differing;
  // Per node, the distance between the two states (deck unit), as
  // Document::displacement(state, current) computes it; and its largest value.
  std::vector<double> distance;
  double max_distance = 0;
  BoundingBox box;  // of the positions at `state`
};
// Errors of check_comparable.
Result<StateCompare> compare_state(const edit::Document& doc, std::uint64_t state);

// What the editor compares: the chosen state (the default until one is chosen, and again when
// the chosen one is no longer kept or comparable), whether the view shows it (the toggle), and
// the comparison, computed when first asked and again after the document changed.
class CompareController {
 public:
  std::uint64_t chosen(const edit::Document& doc) const;
  // kInvalidArgument (check_comparable) leaves the choice as it was.
  Status choose(const edit::Document& doc, std::uint64_t state);
  bool active() const { return active_; }
  // Turning on checks the chosen state (nothing changes on an error); turning off always works.
  Status set_active(const edit::Document& doc, bool on);
  // The chosen state against the current one (the reference stays valid until the next call).
  Result<const StateCompare*> comparison(const edit::Document& doc);
  // What the view shows instead of the model's positions: comparison() when active, else
  // nullptr (also when the comparison cannot be computed: then the toggle goes off).
  const StateCompare* shown(const edit::Document& doc);

 private:
  std::optional<std::uint64_t> chosen_;
  bool active_ = false;
  std::optional<StateCompare> cache_;
};

// Brings `renderer`, which draws the document's model (update()/update_moved() done first), to
// show `want`'s positions (nullptr: the model's), writing only the nodes that differ.
// `shown` is the caller's record of the state the renderer shows (nullopt: the model's); it is
// reset when the renderer dropped the override itself (a full upload after a model change).
Status show_in_renderer(engine::Renderer& renderer, const StateCompare* want, std::optional<std::uint64_t>& shown);

}  // namespace mw::editor
