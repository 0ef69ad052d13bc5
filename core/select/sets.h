// Selection sets (issue #14): node and shell sets as masks, conversions between them, set
// operations and growing / shrinking by element rings.
//
// A set is a mask of one byte per node (NodeMask) or per shell (ShellMask), 1 = in the set.
// The two are distinct types so that a shell set can never be passed where a node set is meant
// (the typed indices of core/base/index.h, for whole sets); `bytes` is the raw mask that the
// expression language (selection.h) and the lasso (lasso.h) produce.
//
// Conventions:
// - A shell's nodes are its corners and, for second-order shells, its mid-side nodes.
// - Deleted shells (kShellDeleted) are never in a shell set that these functions produce, and
//   their nodes are not "used" (a node only a deleted shell uses is not in used_node_mask).
// - Masks of the wrong size are programmer errors (asserted); in release builds the functions
//   then work on the common prefix and never read or write out of range.
// - Topology arguments come from build_topology(model) (core/topology/topology.h), whose
//   node_shells lists only non-deleted shells. A stale topology gives wrong rings, never an
//   access out of range.
// - Results are deterministic (independent of the thread count). Functions read their inputs
//   only; those that take a mask by non-const reference change it in place.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/base/index.h"
#include "core/model/model.h"
#include "core/topology/topology.h"

namespace mw::select {

template <class Index>
struct IndexMask {
  std::vector<std::uint8_t> bytes;  // one per node (shell), 1 = in the set

  IndexMask() = default;
  explicit IndexMask(std::size_t size, bool in = false) : bytes(size, in ? 1 : 0) {}
  // Takes a raw mask (non-zero = in the set; stored as 0 / 1).
  explicit IndexMask(std::vector<std::uint8_t> raw) : bytes(std::move(raw)) {
    for (std::uint8_t& b : bytes) b = b ? 1 : 0;
  }

  std::size_t size() const { return bytes.size(); }
  bool contains(Index i) const { return i.value < bytes.size() && bytes[i.value] != 0; }
  void set(Index i, bool in = true) {
    if (i.value < bytes.size()) bytes[i.value] = in ? 1 : 0;
  }
  std::span<const std::uint8_t> span() const { return bytes; }
  friend bool operator==(const IndexMask&, const IndexMask&) = default;
};

using NodeMask = IndexMask<NodeIndex>;
using ShellMask = IndexMask<ShellIndex>;

// ---- lists and masks ----

// Number of members.
std::size_t count(const NodeMask& m);
std::size_t count(const ShellMask& m);
// Members in ascending order.
std::vector<NodeIndex> to_list(const NodeMask& m);
std::vector<ShellIndex> to_list(const ShellMask& m);
// A mask of `size` entries holding `list` (entries out of range are ignored).
NodeMask node_mask_of(std::span<const NodeIndex> list, std::size_t size);
ShellMask shell_mask_of(std::span<const ShellIndex> list, std::size_t size);

// Nodes that non-deleted shells use (corners and mid-side nodes).
NodeMask used_node_mask(const Model& model);
// The same into a caller's buffer of one byte per node (every byte written; a buffer of another
// size is asserted and only its common prefix written).
void used_node_mask_into(const Model& model, std::span<std::uint8_t> out);
// Shells not deleted.
ShellMask live_shell_mask(const Model& model);

// ---- conversions ----

// All nodes of the selected (non-deleted) shells.
NodeMask nodes_of_shells(const Model& model, const ShellMask& shells);

enum class ShellRule : std::uint8_t {
  kAllNodes,  // shells whose nodes are all in the set
  kAnyNode,   // shells with at least one node in the set
};
// The non-deleted shells whose nodes (corners and mid-side) satisfy `rule` with `nodes`.
ShellMask shells_of_nodes(const Model& model, const NodeMask& nodes, ShellRule rule);

// ---- set operations (in place on `a`; `a` and `b` of one size) ----

void add(NodeMask& a, const NodeMask& b);        // a = a | b
void subtract(NodeMask& a, const NodeMask& b);   // a = a \ b
void intersect(NodeMask& a, const NodeMask& b);  // a = a & b
void add(ShellMask& a, const ShellMask& b);
void subtract(ShellMask& a, const ShellMask& b);
void intersect(ShellMask& a, const ShellMask& b);

enum class InvertScope : std::uint8_t {
  kUsedByShells,  // nodes: invert only over used_node_mask; the others end up out of the set
  kAll,           // every node
};
// The complement of a node set (over the used nodes by default).
void invert(const Model& model, NodeMask& a, InvertScope scope = InvertScope::kUsedByShells);
// The complement of a shell set over the non-deleted shells (deleted shells end up out).
void invert(const Model& model, ShellMask& a);

// ---- rings ----
// An element ring: the shells that share a node with the set.
//
// grow (nodes): `rings` times, add every node of every shell that has a node in the set.
// shrink (nodes): `rings` times, remove the set's boundary ring: the nodes that belong to a shell
//   having a node outside the set. Nodes of the set that no shell uses stay.
// grow (shells): `rings` times, add every shell that shares a corner node with a shell of the
//   set (mid-side nodes are shared only along shared edges, so corners suffice).
// shrink (shells): `rings` times, remove every shell of the set that shares a corner node with
//   a non-deleted shell outside it.
// Each ring costs O(members touched x shells per node), not a pass over the model: a frontier of
// the last ring's changes drives the next. Parallel (TBB) over the frontier when it is large.
// rings <= 0 leaves the set as it is; growth stops early once a ring adds nothing.
void grow(const Model& model, const Topology& topo, NodeMask& set, int rings = 1);
void shrink(const Model& model, const Topology& topo, NodeMask& set, int rings = 1);
void grow(const Model& model, const Topology& topo, ShellMask& set, int rings = 1);
void shrink(const Model& model, const Topology& topo, ShellMask& set, int rings = 1);

// Brute-force twins (one full pass over the shells per ring, serial), for tests and benchmarks.
void grow_reference(const Model& model, NodeMask& set, int rings);
void shrink_reference(const Model& model, NodeMask& set, int rings);

}  // namespace mw::select
