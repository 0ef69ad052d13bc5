#include "editor/app/history_compare.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "core/edit/edit.h"
#include "core/edit/history.h"

namespace mw::editor {
namespace {

Error bad(std::string message) { return make_error(ErrorCode::kInvalidArgument, std::move(message)); }

std::string state_name(std::uint64_t state) { return "state " + std::to_string(state); }

}  // namespace

std::vector<HistoryRow> history_rows(const edit::Document& doc) {
  const edit::History& h = doc.history();
  const std::size_t n = h.steps().size(), cursor = h.cursor();
  // A row is comparable when no step between it and the cursor changes the topology: one pass
  // marks the nearest such step on either side of the cursor.
  std::size_t first_after = n + 1;  // rows at positions >= this lie beyond a mesh change (redo side)
  for (std::size_t k = cursor; k < n && first_after > n; ++k)
    if (edit::changes_topology(h.steps()[k].edit)) first_after = k + 1;
  std::size_t last_before = 0;  // rows at positions < this lie before a mesh change (undo side)
  for (std::size_t k = cursor; k > 0 && last_before == 0; --k)
    if (edit::changes_topology(h.steps()[k - 1].edit)) last_before = k;
  std::vector<HistoryRow> rows;
  rows.reserve(n + 1);
  for (std::size_t pos = 0; pos <= n; ++pos) {
    HistoryRow r;
    r.position = pos;
    r.current = pos == cursor;
    r.undone = pos > cursor;
    r.comparable = pos >= last_before && pos < first_after;
    if (pos == 0) {
      r.state = h.base_state();
      r.description = "start";
    } else {
      const edit::HistoryStep& step = h.steps()[pos - 1];
      r.state = step.id;
      r.description = step.edit.description.empty() ? "edit" : step.edit.description;
      r.nodes_moved = edit::moved_nodes(step.edit).size();
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

Status go_to_state(edit::Document& doc, std::uint64_t state, std::size_t* steps) {
  if (steps) *steps = 0;
  const std::optional<std::size_t> target = doc.history().state_position(state);
  if (!target) return bad(state_name(state) + " is not in the history (dropped, discarded or unknown)");
  while (doc.history().cursor() > *target) {
    if (Status s = doc.undo(); !s) return s;
    if (steps) ++*steps;
  }
  while (doc.history().cursor() < *target) {
    if (Status s = doc.redo(); !s) return s;
    if (steps) ++*steps;
  }
  return ok_status();
}

Status check_comparable(const edit::Document& doc, std::uint64_t state) {
  const edit::History& h = doc.history();
  const std::optional<std::size_t> pos = h.state_position(state);
  if (!pos) return bad(state_name(state) + " is not in the history (dropped, discarded or unknown)");
  const std::size_t lo = std::min(*pos, h.cursor()), hi = std::max(*pos, h.cursor());
  for (std::size_t k = lo; k < hi; ++k)
    if (edit::changes_topology(h.steps()[k].edit))
      return bad("step " + std::to_string(k + 1) + " (" + h.steps()[k].edit.description +
                 ") changes the mesh between the current state and " + state_name(state) +
                 ": its positions cannot be drawn on the current mesh");
  return ok_status();
}

std::uint64_t default_compare_state(const edit::Document& doc) {
  const edit::History& h = doc.history();
  const std::size_t c = h.cursor();
  if (c >= 2) return h.steps()[c - 2].id;
  if (c == 1) return h.base_state();
  if (!h.steps().empty()) return h.steps()[0].id;
  return h.current_state();
}

Result<StateCompare> compare_state(const edit::Document& doc, std::uint64_t state) {
  if (Status s = check_comparable(doc, state); !s) return s.take_error();
  Result<edit::StatePositions> p = doc.positions_at(state);
  if (!p) return p.take_error();
  const Nodes& now = doc.model().nodes;
  if (p->x.size() != now.size())  // check_comparable rules this out; never index past either
    return bad(state_name(state) + " has " + std::to_string(p->x.size()) + " nodes, the model " +
               std::to_string(now.size()));
  StateCompare c;
  c.state = state;
  c.current = doc.history().current_state();
  c.positions_version = doc.versions().positions;
  c.distance.resize(now.size());
  for (std::size_t i = 0; i < now.size(); ++i) {
    const double x = p->x[i], y = p->y[i], z = p->z[i];
    // Bitwise, as the history restores them: a node moved there and back is not rewritten.
    if (std::bit_cast<std::uint64_t>(x) != std::bit_cast<std::uint64_t>(now.x[i]) ||
        std::bit_cast<std::uint64_t>(y) != std::bit_cast<std::uint64_t>(now.y[i]) ||
        std::bit_cast<std::uint64_t>(z) != std::bit_cast<std::uint64_t>(now.z[i]))
      c.differing.push_back(static_cast<std::uint32_t>(i));
    // From the state to the current one, as edit::displacement(state, current).
    const double dx = now.x[i] - x, dy = now.y[i] - y, dz = now.z[i] - z;
    c.distance[i] = std::sqrt(dx * dx + dy * dy + dz * dz);
    c.max_distance = std::max(c.max_distance, c.distance[i]);
    const double q[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
      c.box.min[a] = c.box.empty ? q[a] : std::min(c.box.min[a], q[a]);
      c.box.max[a] = c.box.empty ? q[a] : std::max(c.box.max[a], q[a]);
    }
    c.box.empty = false;
  }
  c.positions = std::move(*p);
  return c;
}

std::uint64_t CompareController::chosen(const edit::Document& doc) const {
  if (chosen_ && check_comparable(doc, *chosen_).ok()) return *chosen_;
  return default_compare_state(doc);
}

Status CompareController::choose(const edit::Document& doc, std::uint64_t state) {
  if (Status s = check_comparable(doc, state); !s) return s;
  chosen_ = state;
  return ok_status();
}

Status CompareController::set_active(const edit::Document& doc, bool on) {
  if (on) {
    Result<const StateCompare*> c = comparison(doc);
    if (!c) return c.take_error();
  }
  active_ = on;
  return ok_status();
}

Result<const StateCompare*> CompareController::comparison(const edit::Document& doc) {
  const std::uint64_t state = chosen(doc);
  if (!cache_ || cache_->state != state || cache_->current != doc.history().current_state() ||
      cache_->positions_version != doc.versions().positions) {
    cache_.reset();
    Result<StateCompare> c = compare_state(doc, state);
    if (!c) return c.take_error();
    cache_.emplace(std::move(*c));
  }
  return &*cache_;
}

const StateCompare* CompareController::shown(const edit::Document& doc) {
  if (!active_) return nullptr;
  Result<const StateCompare*> c = comparison(doc);
  if (!c) {
    active_ = false;
    return nullptr;
  }
  return *c;
}

Status show_in_renderer(engine::Renderer& renderer, const StateCompare* want, std::optional<std::uint64_t>& shown) {
  if (want == nullptr) {
    if (renderer.showing_other_positions())
      if (auto r = renderer.show_model_positions(); !r) return r.take_error();
    shown.reset();
    return ok_status();
  }
  // Shown already, unless the renderer dropped the override with a full upload (a state equal
  // to the current one overrides nothing).
  if (shown == want->state && (want->differing.empty() || renderer.showing_other_positions())) return ok_status();
  if (renderer.showing_other_positions())
    if (auto r = renderer.show_model_positions(); !r) return r.take_error();
  shown.reset();
  if (!want->differing.empty()) {
    const edit::StatePositions& p = want->positions;
    if (auto r = renderer.show_positions(p.x, p.y, p.z, want->differing); !r) return r.take_error();
  }
  shown = want->state;
  return ok_status();
}

}  // namespace mw::editor
