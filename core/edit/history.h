// Unlimited undo and redo of Edits (issue #14), bounded by memory: each step keeps the edit as
// applied (both sides of every change, so undo applies it backwards and redo forwards; no
// second copy for the inverse). A moved node costs 52 bytes per step (edit.h: a 4-byte index
// and the old and new positions); bytes() sums edit_bytes() of the kept steps. Past the cap
// (default kDefaultHistoryBytes) the oldest steps are dropped and the caller is told how many
// (HistoryDrop::message(), which the CLI and the editor print).
//
// States: each step has a unique id (never reused, also not after undo and a new edit); the
// state "after step k" is named by step k's id, the state before the oldest kept step by
// base_state(). current_state() names the model as it is. The compare functions below rebuild
// the positions of any kept state from the current model without changing it.
//
// Not thread-safe; the Document owns one and is the only writer.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/edit/edit.h"
#include "core/model/model.h"

namespace mw::edit {

inline constexpr std::size_t kDefaultHistoryBytes = std::size_t{1} << 30;  // 1 GiB

struct HistoryStep {
  Edit edit;               // as applied (forward)
  std::uint64_t id = 0;    // state id after this step
  std::size_t bytes = 0;   // edit_bytes(edit)
};

// What the history dropped to stay within its cap.
struct HistoryDrop {
  std::size_t steps = 0;
  std::size_t bytes = 0;
  bool dropped_newest = false;  // the step just pushed was larger than the cap itself: it cannot be undone
  // "history: dropped the 3 oldest undo steps (1.2 GiB) to stay within 1.0 GiB"; empty when nothing was dropped.
  std::string message(std::size_t cap) const;
};

class History {
 public:
  explicit History(std::size_t cap_bytes = kDefaultHistoryBytes);

  // Records `applied` (already applied to the model) as the step after the current one: the
  // redo steps are discarded, then the oldest steps while bytes() exceeds the cap (the new step
  // last of all, should it alone exceed the cap).
  HistoryDrop push(Edit applied);

  bool can_undo() const { return cursor_ > 0; }
  bool can_redo() const { return cursor_ < steps_.size(); }
  std::size_t undo_count() const { return cursor_; }
  std::size_t redo_count() const { return steps_.size() - cursor_; }
  // The step undo() would apply backwards / redo() forwards; precondition can_undo / can_redo.
  const HistoryStep& undo_step() const { return steps_[cursor_ - 1]; }
  const HistoryStep& redo_step() const { return steps_[cursor_]; }
  // Moves the cursor after the document applied undo_step() backwards / redo_step() forwards.
  void step_back() { --cursor_; }
  void step_forward() { ++cursor_; }
  // Forgets every step (e.g. after a reload); the current state becomes the base.
  void clear();

  std::size_t bytes() const { return bytes_; }
  std::size_t cap() const { return cap_; }
  // Sets the cap; drops the oldest steps (undo side first, then the redo side's farthest) as needed.
  HistoryDrop set_cap(std::size_t cap_bytes);

  std::uint64_t current_state() const { return cursor_ == 0 ? base_id_ : steps_[cursor_ - 1].id; }
  std::uint64_t base_state() const { return base_id_; }
  const std::deque<HistoryStep>& steps() const { return steps_; }
  std::size_t cursor() const { return cursor_; }  // steps_[0 .. cursor) are applied
  // Position of a state on the current line: 0 = base, k = after steps()[k - 1]; nullopt when
  // the id is not kept (dropped, discarded with the redo list, or never existed).
  std::optional<std::size_t> state_position(std::uint64_t state) const;

 private:
  HistoryDrop trim();

  std::deque<HistoryStep> steps_;
  std::size_t cursor_ = 0;
  std::size_t bytes_ = 0;
  std::size_t cap_;
  std::uint64_t base_id_ = 0;
  std::uint64_t next_id_ = 1;
};

// Node count of `model` (the current state of `history`) at a kept state; nullopt when the
// state is not kept.
std::optional<std::size_t> node_count_at(const Model& model, const History& history, std::uint64_t state);

// Positions at a kept state, rebuilt from the current model by walking the steps between (back
// through undo steps, forward through redo steps) without changing anything. Spans sized
// node_count_at(state) (deck length unit). Errors: kInvalidArgument for a state not kept or
// spans of the wrong size. Cost: a copy of the positions plus the moved nodes of the steps walked.
Status positions_at(const Model& model, const History& history, std::uint64_t state, std::span<double> x,
                    std::span<double> y, std::span<double> z);

struct StatePositions {
  std::vector<double> x, y, z;
};
Result<StatePositions> positions_at(const Model& model, const History& history, std::uint64_t state);

// Per node, the distance between its positions in states `a` and `b` (deck length unit), for
// the nodes that exist in both (indices below the smaller node count).
Result<std::vector<double>> displacement(const Model& model, const History& history, std::uint64_t a, std::uint64_t b);

}  // namespace mw::edit
