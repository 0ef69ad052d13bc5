// The selection edits of the document (document.h, "Edits that change selections"): free
// functions over the Document's public API that build SetNodeFlags / SetShellFlags /
// SetNamedSet / MoveNodes edits; the document applies them like any other edit.
#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

#include "core/edit/document.h"
#include "core/select/sets.h"

namespace mw::edit {

namespace {
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
}  // namespace

// --- selection edits

namespace {

Status mask_size_error(const char* what, std::size_t got, std::size_t want) {
  return Status(make_error(ErrorCode::kInvalidArgument,
                           std::string(what) + " mask has " + std::to_string(got) + " entries, the model " + std::to_string(want),
                           {}, 0, 0, "select"));
}

bool selected_after(bool cur, bool in_mask, SelectMode mode) {
  switch (mode) {
    case SelectMode::kReplace: return in_mask;
    case SelectMode::kAdd: return cur || in_mask;
    case SelectMode::kSubtract: return cur && !in_mask;
    case SelectMode::kIntersect: return cur && in_mask;
  }
  return cur;
}

template <class Index, class FlagChange>
void flag_changes(const std::vector<std::uint8_t>& flags, std::uint8_t bit, const auto& want, std::vector<Index>& idx, FlagChange& c) {
  for (std::size_t i = 0; i < flags.size(); ++i) {
    const bool on = want(i);
    if (on == ((flags[i] & bit) != 0)) continue;
    idx.push_back(Index(static_cast<std::uint32_t>(i)));
    c.old_flags.push_back(flags[i]);
    c.new_flags.push_back(static_cast<std::uint8_t>(on ? flags[i] | bit : flags[i] & ~bit));
  }
}

Edit node_flag_edit(const Document& doc, std::uint8_t bit, const auto& want, std::string description) {
  SetNodeFlags c;
  flag_changes(doc.model().nodes.flags, bit, want, c.nodes, c);
  Edit e;
  e.description = std::move(description) + " (" + std::to_string(c.nodes.size()) + " nodes changed)";
  if (!c.nodes.empty()) e.changes.push_back(std::move(c));
  return e;
}

Edit shell_flag_edit(const Document& doc, std::uint8_t bit, const auto& want, std::string description) {
  SetShellFlags c;
  flag_changes(doc.model().shells.flags, bit, want, c.shells, c);
  Edit e;
  e.description = std::move(description) + " (" + std::to_string(c.shells.size()) + " shells changed)";
  if (!c.shells.empty()) e.changes.push_back(std::move(c));
  return e;
}

const char* mode_name(SelectMode mode) {
  switch (mode) {
    case SelectMode::kReplace: return "select";
    case SelectMode::kAdd: return "add to selection";
    case SelectMode::kSubtract: return "remove from selection";
    case SelectMode::kIntersect: return "intersect selection";
  }
  return "select";
}

}  // namespace

Result<Edit> select_nodes_edit(const Document& doc, std::span<const std::uint8_t> mask, SelectMode mode) {
  const auto& flags = doc.model().nodes.flags;
  if (mask.size() != flags.size()) return mask_size_error("node", mask.size(), flags.size()).take_error();
  return node_flag_edit(
      doc, kNodeSelected, [&](std::size_t i) { return selected_after(flags[i] & kNodeSelected, mask[i] != 0, mode); },
      std::string(mode_name(mode)) + " nodes");
}

Result<Edit> select_shells_edit(const Document& doc, std::span<const std::uint8_t> mask, SelectMode mode) {
  const auto& flags = doc.model().shells.flags;
  if (mask.size() != flags.size()) return mask_size_error("shell", mask.size(), flags.size()).take_error();
  return shell_flag_edit(
      doc, kShellSelected, [&](std::size_t i) { return selected_after(flags[i] & kShellSelected, mask[i] != 0, mode); },
      std::string(mode_name(mode)) + " shells");
}

Edit invert_node_selection_edit(const Document& doc) {
  const auto& flags = doc.model().nodes.flags;
  return node_flag_edit(doc, kNodeSelected, [&](std::size_t i) { return !(flags[i] & kNodeSelected); }, "invert node selection");
}

Edit invert_shell_selection_edit(const Document& doc) {
  const auto& flags = doc.model().shells.flags;
  return shell_flag_edit(doc, kShellSelected, [&](std::size_t i) { return !(flags[i] & kShellSelected); }, "invert shell selection");
}

Result<Edit> lock_nodes_edit(const Document& doc, std::span<const std::uint8_t> mask, bool lock) {
  const auto& flags = doc.model().nodes.flags;
  if (mask.size() != flags.size()) return mask_size_error("node", mask.size(), flags.size()).take_error();
  return node_flag_edit(
      doc, kNodeLocked, [&](std::size_t i) { return mask[i] ? lock : (flags[i] & kNodeLocked) != 0; },
      lock ? "lock nodes" : "unlock nodes");
}

Result<Edit> set_named_set_edit(const Document& doc, std::string name, SetKind kind, std::span<const std::uint32_t> members) {
  if (!valid_set_name(name))
    return make_error(ErrorCode::kInvalidArgument, "\"" + name.substr(0, 80) + "\" is not a valid set name", {}, 0, 0, "set");
  const std::size_t limit = kind == SetKind::kNodes ? doc.model().nodes.size() : doc.model().shells.size();
  std::vector<std::uint32_t> sorted(members.begin(), members.end());
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  if (!sorted.empty() && sorted.back() >= limit)
    return make_error(ErrorCode::kInvalidArgument, "set \"" + name + "\": member " + std::to_string(sorted.back()) + " out of range",
                      {}, 0, 0, "set");
  SetNamedSet c;
  c.name = name;
  c.kind = kind;
  c.exists_after = true;
  if (const NamedSelection* cur = doc.named_set(name)) {
    c.existed_before = true;
    if (cur->kind != kind) {
      // A set changing kind: delete and create, one step.
      SetNamedSet del;
      del.name = name;
      del.kind = cur->kind;
      del.existed_before = true;
      del.old_members = cur->members;
      Edit e;
      e.description = "set " + name;
      e.changes.push_back(std::move(del));
      c.existed_before = false;
      c.new_members = std::move(sorted);
      e.changes.push_back(std::move(c));
      return e;
    }
    if (cur->members == sorted) return Edit{"set " + name + " (unchanged)", {}};
    c.old_members = cur->members;
  }
  c.new_members = std::move(sorted);
  Edit e;
  e.description = "set " + name + " (" + std::to_string(c.new_members.size()) + (kind == SetKind::kNodes ? " nodes)" : " shells)");
  e.changes.push_back(std::move(c));
  return e;
}

Result<Edit> delete_named_set_edit(const Document& doc, std::string_view name) {
  const NamedSelection* cur = doc.named_set(name);
  if (!cur) return make_error(ErrorCode::kReference, "no set named \"" + std::string(name.substr(0, 80)) + "\"", {}, 0, 0, "set");
  SetNamedSet c;
  c.name = std::string(name);
  c.kind = cur->kind;
  c.existed_before = true;
  c.old_members = cur->members;
  Edit e;
  e.description = "delete set " + c.name;
  e.changes.push_back(std::move(c));
  return e;
}

namespace {

Result<Edit> tool_set_edit(const Document& doc, std::string_view name, std::span<const std::uint8_t> mask) {
  const std::size_t n = doc.model().nodes.size();
  if (mask.size() != n) return mask_size_error("node", mask.size(), n).take_error();
  const std::vector<std::uint32_t> members = select::mask_indices(mask);
  return set_named_set_edit(doc, std::string(name), SetKind::kNodes, members);
}

}  // namespace

Result<Edit> lasso_set_edit(const Document& doc, std::span<const std::uint8_t> mask) {
  return tool_set_edit(doc, kLassoSetName, mask);
}

Result<Edit> visible_set_edit(const Document& doc, std::span<const std::uint8_t> mask) {
  return tool_set_edit(doc, kVisibleSetName, mask);
}

namespace {

Edit ring_edit(Document& doc, SetKind target, int rings, bool shrink) {
  const Model& m = doc.model();
  const Topology& topo = doc.topology();
  const std::string what = std::string(shrink ? "shrink " : "grow ") + (target == SetKind::kNodes ? "node" : "shell") +
                           " selection by " + std::to_string(rings) + (rings == 1 ? " ring" : " rings");
  if (target == SetKind::kNodes) {
    select::NodeMask set(doc.node_selection());
    shrink ? select::shrink(m, topo, set, rings) : select::grow(m, topo, set, rings);
    return node_flag_edit(doc, kNodeSelected, [&](std::size_t i) { return set.bytes[i] != 0; }, what);
  }
  select::ShellMask set(doc.shell_selection());
  shrink ? select::shrink(m, topo, set, rings) : select::grow(m, topo, set, rings);
  return shell_flag_edit(doc, kShellSelected, [&](std::size_t i) { return set.bytes[i] != 0; }, what);
}

}  // namespace

Edit grow_selection_edit(Document& doc, SetKind target, int rings) { return ring_edit(doc, target, rings, false); }
Edit shrink_selection_edit(Document& doc, SetKind target, int rings) { return ring_edit(doc, target, rings, true); }

Edit shells_from_node_selection_edit(const Document& doc, select::ShellRule rule, SelectMode mode) {
  const select::ShellMask shells = select::shells_of_nodes(doc.model(), select::NodeMask(doc.node_selection()), rule);
  const auto& flags = doc.model().shells.flags;
  return shell_flag_edit(
      doc, kShellSelected, [&](std::size_t i) { return selected_after(flags[i] & kShellSelected, shells.bytes[i] != 0, mode); },
      std::string(mode_name(mode)) + (rule == select::ShellRule::kAllNodes ? " shells with all nodes selected"
                                                                           : " shells with a selected node"));
}

Edit nodes_from_shell_selection_edit(const Document& doc, SelectMode mode) {
  const select::NodeMask nodes = select::nodes_of_shells(doc.model(), select::ShellMask(doc.shell_selection()));
  const auto& flags = doc.model().nodes.flags;
  return node_flag_edit(
      doc, kNodeSelected, [&](std::size_t i) { return selected_after(flags[i] & kNodeSelected, nodes.bytes[i] != 0, mode); },
      std::string(mode_name(mode)) + " nodes of the selected shells");
}

Result<Edit> move_nodes_edit(const Document& doc, std::span<const NodeIndex> nodes, std::span<const double> x,
                             std::span<const double> y, std::span<const double> z, std::string description) {
  const Nodes& n = doc.model().nodes;
  if (x.size() != nodes.size() || y.size() != nodes.size() || z.size() != nodes.size())
    return make_error(ErrorCode::kInvalidArgument, "positions not parallel to the nodes", {}, 0, 0, "move");
  MoveNodes m;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const std::uint32_t i = nodes[k].value;
    if (i >= n.size())
      return make_error(ErrorCode::kInvalidArgument, "node index " + std::to_string(i) + " out of range", {}, 0, 0, "move");
    if (same_bits(n.x[i], x[k]) && same_bits(n.y[i], y[k]) && same_bits(n.z[i], z[k])) continue;
    m.nodes.push_back(nodes[k]);
    m.old_x.push_back(n.x[i]);
    m.old_y.push_back(n.y[i]);
    m.old_z.push_back(n.z[i]);
    m.new_x.push_back(x[k]);
    m.new_y.push_back(y[k]);
    m.new_z.push_back(z[k]);
  }
  Edit e;
  e.description = std::move(description) + " (" + std::to_string(m.nodes.size()) + " nodes)";
  if (!m.nodes.empty()) e.changes.push_back(std::move(m));
  return e;
}

}  // namespace mw::edit
