// Undo/redo steps with a memory cap, and the positions of earlier states (history.h).
#include "core/edit/history.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace mw::edit {

namespace {

std::string format_bytes(std::size_t b) {
  char buf[32];
  if (b >= (std::size_t{1} << 30))
    std::snprintf(buf, sizeof buf, "%.1f GiB", static_cast<double>(b) / static_cast<double>(std::size_t{1} << 30));
  else if (b >= (std::size_t{1} << 20))
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(b) / static_cast<double>(std::size_t{1} << 20));
  else
    std::snprintf(buf, sizeof buf, "%zu bytes", b);
  return buf;
}

Status bad(std::string m) { return Status(make_error(ErrorCode::kInvalidArgument, std::move(m), {}, 0, 0, "history")); }

// Node count before (backward) or after (forward) one edit, from `count` on the other side.
std::size_t count_across(const Edit& e, std::size_t count, bool backward) {
  auto step = [&](const Change& c) {
    const auto* a = std::get_if<AppendNodes>(&c);
    if (!a) return;
    const bool adds = a->remove == backward;  // forward add, or backward over a removal
    count = adds ? count + a->label.size() : count - std::min(count, a->label.size());
  };
  if (backward)
    for (auto it = e.changes.rbegin(); it != e.changes.rend(); ++it) step(*it);
  else
    for (const Change& c : e.changes) step(c);
  return count;
}

// Writes the positions one edit leaves (forward: new values; backward: old values) for the
// nodes below x.size(); every change carries absolute values, so the last write wins.
void walk_positions(const Edit& e, bool backward, std::span<double> x, std::span<double> y, std::span<double> z) {
  const std::size_t n = x.size();
  auto step = [&](const Change& c) {
    if (const auto* m = std::get_if<MoveNodes>(&c)) {
      const auto& px = backward ? m->old_x : m->new_x;
      const auto& py = backward ? m->old_y : m->new_y;
      const auto& pz = backward ? m->old_z : m->new_z;
      for (std::size_t k = 0; k < m->nodes.size(); ++k) {
        const std::uint32_t i = m->nodes[k].value;
        if (i >= n) continue;
        x[i] = px[k];
        y[i] = py[k];
        z[i] = pz[k];
      }
    } else if (const auto* a = std::get_if<AppendNodes>(&c)) {
      if (a->remove != backward) return;  // nodes taken off the end: nothing to write
      for (std::size_t k = 0; k < a->label.size(); ++k) {
        const std::size_t i = a->first.value + k;
        if (i >= n) continue;
        x[i] = a->x[k];
        y[i] = a->y[k];
        z[i] = a->z[k];
      }
    }
  };
  if (backward)
    for (auto it = e.changes.rbegin(); it != e.changes.rend(); ++it) step(*it);
  else
    for (const Change& c : e.changes) step(c);
}

}  // namespace

std::string HistoryDrop::message(std::size_t cap) const {
  if (steps == 0) return {};
  std::string m = "history: dropped the " + std::to_string(steps) + " oldest undo step" + (steps == 1 ? "" : "s") + " (" +
                  format_bytes(bytes) + ") to stay within " + format_bytes(cap);
  if (dropped_newest) m += "; the last edit alone is larger and cannot be undone";
  return m;
}

History::History(std::size_t cap_bytes) : cap_(cap_bytes) {}

HistoryDrop History::push(Edit applied) {
  // A new edit discards the redo line.
  while (steps_.size() > cursor_) {
    bytes_ -= steps_.back().bytes;
    steps_.pop_back();
  }
  HistoryStep s;
  s.bytes = edit_bytes(applied);
  s.edit = std::move(applied);
  s.id = next_id_++;
  bytes_ += s.bytes;
  steps_.push_back(std::move(s));
  ++cursor_;
  return trim();
}

HistoryDrop History::trim() {
  HistoryDrop d;
  while (bytes_ > cap_ && !steps_.empty()) {
    if (cursor_ > 0) {
      // The oldest undo step: the state after it becomes the base.
      if (cursor_ == 1 && steps_.size() == 1) d.dropped_newest = true;
      base_id_ = steps_.front().id;
      d.bytes += steps_.front().bytes;
      bytes_ -= steps_.front().bytes;
      steps_.pop_front();
      --cursor_;
    } else {
      // Only redo steps left: drop the farthest.
      d.bytes += steps_.back().bytes;
      bytes_ -= steps_.back().bytes;
      steps_.pop_back();
    }
    ++d.steps;
  }
  return d;
}

void History::clear() {
  steps_.clear();
  cursor_ = 0;
  bytes_ = 0;
  // A fresh id, so a state id taken before the clear never names the new base by accident.
  base_id_ = next_id_++;
}

HistoryDrop History::set_cap(std::size_t cap_bytes) {
  cap_ = cap_bytes;
  return trim();
}

std::optional<std::size_t> History::state_position(std::uint64_t state) const {
  if (state == base_id_) return 0;
  for (std::size_t k = 0; k < steps_.size(); ++k)
    if (steps_[k].id == state) return k + 1;
  return std::nullopt;
}

std::optional<std::size_t> node_count_at(const Model& model, const History& history, std::uint64_t state) {
  const std::optional<std::size_t> pos = history.state_position(state);
  if (!pos) return std::nullopt;
  std::size_t count = model.nodes.size();
  const std::size_t cur = history.cursor();
  for (std::size_t k = cur; k > *pos; --k) count = count_across(history.steps()[k - 1].edit, count, true);
  for (std::size_t k = cur; k < *pos; ++k) count = count_across(history.steps()[k].edit, count, false);
  return count;
}

Status positions_at(const Model& model, const History& history, std::uint64_t state, std::span<double> x,
                    std::span<double> y, std::span<double> z) {
  const std::optional<std::size_t> pos = history.state_position(state);
  if (!pos) return bad("state " + std::to_string(state) + " is not in the history (dropped, discarded or unknown)");
  const std::optional<std::size_t> count = node_count_at(model, history, state);
  if (x.size() != *count || y.size() != *count || z.size() != *count)
    return bad("position spans of " + std::to_string(x.size()) + " entries for a state with " + std::to_string(*count) +
               " nodes");
  // Nodes that exist now start from their current positions; the rest are written by the walk
  // (an append between here and there carries their positions).
  const std::size_t keep = std::min(*count, model.nodes.size());
  std::copy_n(model.nodes.x.begin(), keep, x.begin());
  std::copy_n(model.nodes.y.begin(), keep, y.begin());
  std::copy_n(model.nodes.z.begin(), keep, z.begin());
  const std::size_t cur = history.cursor();
  for (std::size_t k = cur; k > *pos; --k) walk_positions(history.steps()[k - 1].edit, true, x, y, z);
  for (std::size_t k = cur; k < *pos; ++k) walk_positions(history.steps()[k].edit, false, x, y, z);
  return ok_status();
}

Result<StatePositions> positions_at(const Model& model, const History& history, std::uint64_t state) {
  const std::optional<std::size_t> count = node_count_at(model, history, state);
  if (!count) return bad("state " + std::to_string(state) + " is not in the history (dropped, discarded or unknown)").take_error();
  StatePositions p;
  p.x.resize(*count);
  p.y.resize(*count);
  p.z.resize(*count);
  if (Status s = positions_at(model, history, state, p.x, p.y, p.z); !s) return s.take_error();
  return p;
}

Result<std::vector<double>> displacement(const Model& model, const History& history, std::uint64_t a, std::uint64_t b) {
  Result<StatePositions> pa = positions_at(model, history, a);
  if (!pa) return pa.take_error();
  Result<StatePositions> pb = positions_at(model, history, b);
  if (!pb) return pb.take_error();
  const std::size_t n = std::min(pa->x.size(), pb->x.size());
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = pb->x[i] - pa->x[i], dy = pb->y[i] - pa->y[i], dz = pb->z[i] - pa->z[i];
    d[i] = std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return d;
}

}  // namespace mw::edit
