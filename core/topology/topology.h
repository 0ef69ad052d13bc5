// Mesh topology of the shells in CSR form (offsets + flat lists), rebuilt when
// Model::versions().topology changes. Deleted shells are ignored.
//
// Relaxation needs edge neighbours and quad-diagonal neighbours apart (paper, section 4.2:
// springs along edges and along both quad diagonals, rest lengths weighted differently).
//
// Shell conventions (Shells in model.h): a shell with n[3] == n[2] is a triangle with edges
// 0-1, 1-2, 2-0. Any other repeated corner makes a degenerate quad: its zero-length edges
// are skipped and never paired as diagonals, and each shell appears at most once per row.
//
// Sizes for N nodes, S shells (deleted ones included) and E unique edges: node_* have N
// rows, edge_nodes and edge_shells E rows, shell_edges S entries (deleted shells: all kNoIndex).
// Requires S < 2^30 (halfedges are packed as shell * 4 + slot in 32 bits).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/model/model.h"

namespace mw {

// Compressed rows: row i is items[begin[i] .. begin[i+1]).
struct Csr {
  std::vector<std::uint32_t> begin;  // rows + 1 entries
  std::vector<std::uint32_t> items;

  std::size_t rows() const { return begin.empty() ? 0 : begin.size() - 1; }
  std::span<const std::uint32_t> row(std::size_t i) const {
    return {items.data() + begin[i], items.data() + begin[i + 1]};
  }
  std::size_t memory_bytes() const { return (begin.capacity() + items.capacity()) * sizeof(std::uint32_t); }
};

struct Topology {
  std::uint64_t built_from_version = 0;  // Model::versions().topology at build time

  Csr node_shells;               // node -> shells that use it (sorted)
  Csr node_edge_neighbours;      // node -> nodes sharing a shell edge (sorted, unique)
  Csr node_diagonal_neighbours;  // node -> opposite quad corners that are not edge neighbours

  // Unique edges are sorted by (edge_nodes[e][0], edge_nodes[e][1]); edge_shells rows are
  // sorted and unique.
  std::vector<std::array<std::uint32_t, 2>> edge_nodes;  // unique edges, edge_nodes[e][0] < [1]
  Csr edge_shells;                                       // edge -> shells using it
  std::vector<std::array<std::uint32_t, 4>> shell_edges;  // shell -> its edges in corner order
                                                          // (edge k joins corner k and k+1);
                                                          // triangles: [3] = kNoIndex
  std::vector<std::uint32_t> boundary_edges;      // edges with exactly one shell (free edges)
  std::vector<std::uint32_t> non_manifold_edges;  // edges with three or more shells
  // Manifold edges whose two shells run along them in the same direction (normals flipped
  // relative to each other). An edge with two shells but three or more traversals (a
  // degenerate shell using it twice) is not judged.
  std::vector<std::uint32_t> inconsistent_edges;
  // All three lists are sorted by edge index.

  std::size_t edge_count() const { return edge_nodes.size(); }
  std::size_t memory_bytes() const;
};

// Builds the topology of `model` (TBB-parallel where it pays). Deterministic: the result does
// not depend on the thread count. Precondition: every shell corner is a valid node index and
// the shell arrays have equal sizes. Thread-safe: reads `model` only. The result takes about
// 116 bytes per quad of a regular quad mesh (memory_bytes()); the build needs about 15 bytes
// per shell of temporary memory besides, plus 4 bytes per node for each thread that works on
// it (at most 4 shell parts in the node -> shells sort, and marks in the count pass). Fresh
// arrays of 4 MiB and more are asked for transparent huge pages (madvise), which only changes
// how fast they are first written.
Topology build_topology(const Model& model);

// Same result as build_topology, written into `topo` and reusing its memory. After an edit
// that changes the mesh a little, the arrays keep their pages, which saves the first-touch
// cost of fresh memory (about a fifth of a fresh build). Not thread-safe for one `topo`.
void rebuild_topology(const Model& model, Topology& topo);

// Number of connected shell pieces (shells joined through shared nodes, so two shells that
// touch at one node are one piece). `topo` must be built from `model`. Thread-safe.
std::size_t count_shell_components(const Model& model, const Topology& topo);

// Number of free-edge loops: connected components of the graph of boundary edges. At a pinch
// point, a node where two or more loops touch (e.g. two holes sharing a corner), the loops
// count as one; an open chain (ending at a non-manifold edge) counts as one. This is the
// count ../shared/models/SOURCES.md reports. `node_count` = Model::nodes.size(). Thread-safe.
std::size_t count_boundary_loops(const Topology& topo, std::size_t node_count);

}  // namespace mw
