// Edits as values (issue #14): every change to a document's model is an Edit, a list of
// changes applied in order as one undo step. Each change records both sides (old and new
// values), so its inverse is the same change with the sides swapped and the order reversed:
// apply(document, edit) returns that inverse, and applying it restores the model bit for bit
// (positions, flags, topology, named sets).
//
// Operations (relax, deform, the penetration fix in core/contact/penetration_fix.h; repair
// later) read the document and return an Edit; they never write the model themselves. The journal (journal.h) writes Edits to disk
// in the same shape.
//
// Memory per moved node: a 4-byte index and the old and new positions (2 x 3 doubles), 52
// bytes in all (History::bytes() counts these).
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/base/index.h"
#include "core/model/model.h"

namespace mw::edit {

// Positions of some nodes: `nodes` unique (any order), the old and new coordinates parallel
// (deck length unit).
struct MoveNodes {
  std::vector<NodeIndex> nodes;
  std::vector<double> old_x, old_y, old_z;
  std::vector<double> new_x, new_y, new_z;
};

// Node flag bytes (NodeFlag bits: selection, lock): old and new parallel to `nodes`.
struct SetNodeFlags {
  std::vector<NodeIndex> nodes;
  std::vector<std::uint8_t> old_flags, new_flags;
};

// Shell flag bytes (ShellFlag bits: selection, deletion). Setting or clearing kShellDeleted
// removes or restores a shell: the topology changes.
struct SetShellFlags {
  std::vector<ShellIndex> shells;
  std::vector<std::uint8_t> old_flags, new_flags;
};

// Nodes appended at the end of the node arrays (`first` must be the node count when added), or,
// with `remove`, the same nodes taken off the end again (the inverse). The data is kept both ways.
struct AppendNodes {
  NodeIndex first;
  bool remove = false;
  std::vector<Label> label;
  std::vector<double> x, y, z;
  std::vector<std::uint8_t> flags;
};

// Shells appended at the end of the shell arrays, or with `remove` taken off the end again.
// Optional per-shell arrays (thickness, offset, midside) are given when the model has them.
struct AppendShells {
  ShellIndex first;
  bool remove = false;
  std::vector<std::array<std::uint32_t, 4>> nodes;
  std::vector<Label> label;
  std::vector<std::uint32_t> part;
  std::vector<ShellType> type;
  std::vector<std::uint8_t> flags;
  std::vector<std::array<double, 4>> thickness;       // empty, or one per shell
  std::vector<double> offset;                         // empty, or one per shell
  std::vector<std::array<std::uint32_t, 4>> midside;  // empty, or one per shell
};

enum class SetKind : std::uint8_t { kNodes, kShells };

// A named selection set created, changed or deleted: members as sorted unique indices.
struct SetNamedSet {
  std::string name;
  SetKind kind = SetKind::kNodes;
  bool existed_before = false, exists_after = false;
  std::vector<std::uint32_t> old_members, new_members;
};

using Change = std::variant<MoveNodes, SetNodeFlags, SetShellFlags, AppendNodes, AppendShells, SetNamedSet>;

struct Edit {
  std::string description;  // what the user did, e.g. "relax 1234 nodes"; shown in the history
  std::vector<Change> changes;

  bool empty() const { return changes.empty(); }
};

// The inverse of `e`: each change's sides swapped, in reverse order. Pure (no model needed).
Edit inverse(const Edit& e);

// Bytes the edit holds in memory (vectors' sizes, not capacities).
std::size_t edit_bytes(const Edit& e);

// Nodes whose positions the edit changes, ascending and unique (for incremental refresh).
std::vector<std::uint32_t> moved_nodes(const Edit& e);

// Whether the edit changes the topology (shells added, removed, deleted or restored).
bool changes_topology(const Edit& e);

}  // namespace mw::edit
