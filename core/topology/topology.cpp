// Topology builder: one counting sort for node -> shells, then two passes over the nodes
// (count, then fill) that derive everything else from each node's shells.
//
// Why node by node: every output row of node a, and every edge whose smaller node is a, can
// be computed from a's shells alone, so the passes run in parallel without atomics or locks,
// write each output slot exactly once, and give the same bytes whatever the thread count.
// Unique edges come out sorted by (smaller node, larger node) without a global sort or a hash
// map: node a emits the edges to its larger neighbours, in order, at offsets from a prefix sum.
// A first version scattered halfedges into buckets through atomic cursors: on the shared VM
// the atomics nearly doubled its time. Temporaries are kept small (about 15 bytes
// per shell) because first touch of fresh pages is a fifth of the build time on that machine.
// topology_reference.cpp holds the plain twin the tests compare this with.
#include "core/topology/topology.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cassert>

#include "core/base/fresh_storage.h"
#include "core/topology/detail/build_helpers.h"

namespace mw {

namespace {

using Index = std::uint32_t;
using detail::Corners;

// Nodes per TBB task in the node passes: large enough to hide task overhead.
constexpr std::size_t kNodeGrain = 1 << 13;
// Below this many shells one thread does the counting sort (partitioning would cost more).
constexpr std::size_t kSerialShells = 1 << 15;
// At most this many shell parts (each needs a count array of one entry per node).
constexpr std::size_t kMaxShellParts = 4;

bool is_live(const Shells& s, std::size_t e) { return !(s.flags[e] & kShellDeleted); }

std::size_t thread_count() {
  return std::max<std::size_t>(
      1,
      std::min<std::size_t>(static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
                            tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
}

// Counts v[0..n) -> exclusive offsets in place; v[n] becomes the total (v has n + 1 entries).
Index counts_to_offsets(std::vector<Index>& v) {
  Index sum = 0;
  for (Index& c : v) {
    const Index x = c;
    c = sum;
    sum += x;
  }
  return sum;
}

// Per incidence (parallel to node_shells.items): the node's first corner k in the shell, and
// what kind of shell it is, so the node passes need not search the corners again.
enum CornerInfo : std::uint8_t {
  kCornerSlotMask = 3,
  kCornerTriangle = 1u << 2,   // n[3] == n[2], three distinct corners
  kCornerDegenerate = 1u << 3  // any other repeated corner: take the general path
};

inline std::uint8_t shell_kind(const Corners& c) {
  const bool triangle = c[3] == c[2];
  const bool distinct =
      c[0] != c[1] && c[0] != c[2] && c[1] != c[2] && (triangle || (c[0] != c[3] && c[1] != c[3]));
  return !distinct ? kCornerDegenerate : triangle ? kCornerTriangle : 0;
}

// node -> shells by counting sort, plus the CornerInfo of each incidence. The shells are cut
// into a few parts, one per thread (no atomics): each part counts its corners into its own
// count array, one prefix sum over (node, part) turns the counts into the end of each part's
// stretch of each row, and each part scans its shells backwards, filling its stretches from
// their ends. So every row is sorted by shell index whatever the number of parts, part 0's
// counts end up as the row starts, and each thread reads only its own shells (a first
// version gave each thread a range of nodes, and every thread read every shell twice).
void build_node_shells(const Shells& shells, std::size_t node_count, Csr& out,
                       std::vector<std::uint8_t>& info) {
  const std::size_t shell_count = shells.size();
  const std::size_t parts = shell_count < kSerialShells ? 1 : std::min(thread_count(), kMaxShellParts);
  resize_fresh(out.begin, node_count + 1);
  std::vector<std::vector<Index>> more_counts(parts - 1);  // parts 1.. (part 0 counts into out.begin)
  const auto counts_of = [&](std::size_t p) { return p == 0 ? out.begin.data() : more_counts[p - 1].data(); };
  const auto for_part = [&](const auto& body) {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, parts, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t p = r.begin(); p < r.end(); ++p)
            body(p, shell_count * p / parts, shell_count * (p + 1) / parts);
        },
        tbb::simple_partitioner());
  };
  for_part([&](std::size_t p, std::size_t s0, std::size_t s1) {
    // Each part clears its own count array (first touch on its own thread).
    if (p == 0)
      std::fill(out.begin.begin(), out.begin.end(), 0u);
    else
      more_counts[p - 1].assign(node_count, 0);
    Index* const count = counts_of(p);
    for (std::size_t e = s0; e < s1; ++e) {
      if (!is_live(shells, e)) continue;
      const Corners& c = shells.nodes[e];
      if (shell_kind(c) == 0) {
        for (const Index v : c) ++count[v];
        continue;
      }
      Index d[4];
      const int n = detail::distinct_corners(c, d);
      for (int j = 0; j < n; ++j) ++count[d[j]];
    }
  });
  // Inclusive sums in (node, part) order: count[v] = end of the part's stretch of row v,
  // which the backward fill lowers to the stretch's start. In node blocks: each block's
  // total, the blocks' offsets, then each block's sums (a serial pass was 2-4 ms at 1e6).
  const std::size_t blocks = (node_count + kNodeGrain - 1) / kNodeGrain;
  std::vector<Index> block_sum(blocks + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      Index t = 0;
      for (std::size_t p = 0; p < parts; ++p) {
        const Index* c = counts_of(p);
        for (std::size_t a = b * kNodeGrain, a1 = std::min(node_count, a + kNodeGrain); a < a1; ++a) t += c[a];
      }
      block_sum[b + 1] = t;
    }
  });
  for (std::size_t b = 0; b < blocks; ++b) block_sum[b + 1] += block_sum[b];
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      Index sum = block_sum[b];
      for (std::size_t a = b * kNodeGrain, a1 = std::min(node_count, a + kNodeGrain); a < a1; ++a)
        for (std::size_t p = 0; p < parts; ++p) {
          Index& c = counts_of(p)[a];
          c = sum += c;
        }
    }
  });
  const Index sum = block_sum[blocks];
  out.begin[node_count] = sum;
  resize_fresh(out.items, sum);
  resize_fresh(info, sum);
  for_part([&](std::size_t p, std::size_t s0, std::size_t s1) {
    Index* const cursor = counts_of(p);
    for (std::size_t e = s1; e-- > s0;) {
      if (!is_live(shells, e)) continue;
      const Corners& c = shells.nodes[e];
      const std::uint8_t kind = shell_kind(c);
      // Corners in reverse, so a repeated node keeps its first corner.
      for (std::size_t k = 4; k-- > 0;) {
        const Index v = c[k];
        const auto before = c.begin() + static_cast<std::ptrdiff_t>(k);
        if (kind != 0 && std::find(c.begin(), before, v) != before) continue;
        const Index pos = --cursor[v];
        out.items[pos] = static_cast<Index>(e);
        info[pos] = static_cast<std::uint8_t>(kind | k);
      }
    }
  });
}

constexpr std::size_t kTriangleNext[3] = {1, 2, 0};
constexpr std::size_t kTrianglePrev[3] = {2, 0, 1};

// What node a sees of its shells: the sides that touch it, as (other end << 32) | (shell * 4
// + slot), and its opposite quad corners; both sorted. One per thread, grown to the largest row.
struct NodeView {
  std::vector<std::uint64_t> sides;
  std::vector<Index> diagonals;
  std::vector<Index> neighbours;  // distinct other ends, for the diagonal test
  std::size_t side_count = 0, diagonal_count = 0;

  void gather(const Shells& shells, std::span<const Index> row, const std::uint8_t* info, Index a) {
    // At most four sides and two diagonals per shell; 16 more for the sort's padding.
    if (sides.size() < 4 * row.size() + 16) {
      sides.resize(4 * row.size() + 16);
      diagonals.resize(4 * row.size() + 16);
      neighbours.resize(4 * row.size() + 16);
    }
    std::uint64_t* out = sides.data();
    Index* diag = diagonals.data();
    std::size_t ns = 0, nd = 0;
    for (std::size_t i = 0; i < row.size(); ++i) {
      const Index s = row[i];
      const Corners& c = shells.nodes[s];
      const std::size_t k = info[i] & kCornerSlotMask;
      const Index tag = s * 4;
      if (info[i] == k) {  // quad with four distinct corners
        const std::size_t prev = (k + 3) & 3;
        out[ns++] = (std::uint64_t{c[(k + 1) & 3]} << 32) | (tag + static_cast<Index>(k));
        out[ns++] = (std::uint64_t{c[prev]} << 32) | (tag + static_cast<Index>(prev));
        diag[nd++] = c[k ^ 2];
      } else if (info[i] & kCornerTriangle) {
        const std::size_t prev = kTrianglePrev[k];
        out[ns++] = (std::uint64_t{c[kTriangleNext[k]]} << 32) | (tag + static_cast<Index>(k));
        out[ns++] = (std::uint64_t{c[prev]} << 32) | (tag + static_cast<Index>(prev));
      } else {
        // Degenerate quad: a may sit at several corners; zero-length sides are skipped.
        const int slots = detail::edge_slots(c);
        for (int j = 0; j < slots; ++j) {
          const Index from = c[static_cast<std::size_t>(j)], to = detail::edge_end(c, slots, j);
          if (from == to || (from != a && to != a)) continue;
          out[ns++] = (std::uint64_t{from == a ? to : from} << 32) | (tag + static_cast<Index>(j));
        }
        if (slots == 4)
          for (std::size_t j = 0; j < 4; ++j)
            if (c[j] == a && c[j ^ 2] != a) diag[nd++] = c[j ^ 2];
      }
    }
    detail::sort_small(out, ns);
    detail::sort_small(diag, nd);
    side_count = ns;
    diagonal_count = nd;
  }
};

inline Index side_node(std::uint64_t side) { return static_cast<Index>(side >> 32); }
inline Index side_shell(std::uint64_t side) { return static_cast<Index>(side) >> 2; }
inline std::size_t side_slot(std::uint64_t side) { return static_cast<std::size_t>(side & 3u); }

enum EdgeClass : std::uint8_t { kInterior, kBoundary, kNonManifold, kInconsistent };

// Per-node counts from the first pass; the second pass turns them into offsets and fills.
struct NodeCounts {
  std::vector<Index> edges;  // edges whose smaller node is this one
  std::vector<Index> edge_shell_items;
  std::vector<std::uint8_t> corner_info;  // CornerInfo per node_shells item
};

// Corner after / before slot k, indexed by CornerInfo & 7 (triangle bit | k).
constexpr std::size_t kNextCorner[8] = {1, 2, 3, 0, 1, 2, 0, 0};
constexpr std::size_t kPrevCorner[8] = {3, 0, 1, 2, 2, 0, 1, 0};

// The count pass for a node whose shells all have distinct corners (nearly every node of a
// real deck). Such a shell touches a with two sides to two different nodes, so the other ends
// alone give every count: no (node, shell, slot) keys to sort and no per-edge walk. Distinct
// nodes are found with `mark` (one entry per node, this thread's): mark[b] == a once node a
// has seen b. That costs a load and a store per side instead of sorting the row, whose
// network's stores the following scan and searches then wait on. Returns false when the
// node needs the general path (its counts are then written there; marks left do no harm,
// as no other node compares them with a).
bool count_regular_node(const Shells& shells, std::span<const Index> row, const std::uint8_t* info, Index a,
                        Topology& t, NodeCounts& counts, Index* __restrict mark) {
  std::uint8_t kinds = 0;
  Index neighbours = 0, edges = 0, items = 0;
  for (std::size_t i = 0; i < row.size(); ++i) {
    const std::uint8_t f = info[i];
    kinds |= f;
    const Corners& c = shells.nodes[row[i]];
    for (const Index b : {c[kNextCorner[f & 7]], c[kPrevCorner[f & 7]]}) {
      const bool fresh = mark[b] != a;
      const bool up = b > a;
      mark[b] = a;
      neighbours += fresh;
      edges += fresh & up;
      items += up;
    }
  }
  if (kinds & kCornerDegenerate) return false;
  // Opposite corners after all other ends are marked: a repeat, or one that is also an edge
  // neighbour, finds its mark set.
  Index diagonals = 0;
  for (std::size_t i = 0; i < row.size(); ++i) {
    const std::uint8_t f = info[i];
    if (f & kCornerTriangle) continue;
    const Index o = shells.nodes[row[i]][(f & kCornerSlotMask) ^ 2];
    diagonals += mark[o] != a;
    mark[o] = a;
  }
  t.node_edge_neighbours.begin[a] = neighbours;
  t.node_diagonal_neighbours.begin[a] = diagonals;
  counts.edges[a] = edges;
  counts.edge_shell_items[a] = items;
  return true;
}

// One node of a pass. kFill = false: counts into t's begin arrays and `counts`. kFill = true:
// `counts` and the begin arrays hold offsets; writes the rows, the node's edges and their
// entries in shell_edges (each slot has exactly one writer: the smaller end of its edge).
template <bool kFill>
void visit_node(const Shells& shells, Index a, NodeView& v, Topology& t, NodeCounts& counts,
                std::vector<std::uint8_t>& edge_class, Index* mark) {
  const std::uint8_t* info = counts.corner_info.data() + t.node_shells.begin[a];
  if (!kFill && count_regular_node(shells, t.node_shells.row(a), info, a, t, counts, mark)) return;
  v.gather(shells, t.node_shells.row(a), info, a);
  const std::uint64_t* sides = v.sides.data();
  const std::size_t ns = v.side_count;

  Index neighbours = 0, edges = 0, items = 0;
  Index* nb_out = kFill ? t.node_edge_neighbours.items.data() + t.node_edge_neighbours.begin[a] : nullptr;
  Index edge = kFill ? counts.edges[a] : 0;
  Index item = kFill ? counts.edge_shell_items[a] : 0;
  for (std::size_t i = 0; i < ns;) {
    const Index b = side_node(sides[i]);
    const std::size_t group = i;
    if (kFill) nb_out[neighbours] = b;
    v.neighbours[neighbours] = b;
    ++neighbours;
    if (b < a) {
      while (i < ns && side_node(sides[i]) == b) ++i;
      continue;
    }
    // Edge (a, b): its sides are sorted by shell, so repeats of one shell are adjacent.
    if (kFill) {
      t.edge_nodes[edge] = {a, b};
      t.edge_shells.begin[edge] = item;
    }
    Index shells_here = 0, prev_shell = kNoIndex;
    for (; i < ns && side_node(sides[i]) == b; ++i) {
      const Index s = side_shell(sides[i]);
      if (s != prev_shell) {
        if (kFill) t.edge_shells.items[item] = s;
        ++item;
        ++shells_here;
        prev_shell = s;
      }
      if (kFill) t.shell_edges[s][side_slot(sides[i])] = edge;
    }
    if (kFill) {
      std::uint8_t cls = kInterior;
      if (shells_here == 1) {
        cls = kBoundary;
      } else if (shells_here >= 3) {
        cls = kNonManifold;
      } else if (i - group == 2) {
        // Two shells, one traversal each: consistent when they run along it in opposite directions.
        const auto forward = [&](std::uint64_t side) {
          return shells.nodes[side_shell(side)][side_slot(side)] == a;
        };
        if (forward(sides[group]) == forward(sides[group + 1])) cls = kInconsistent;
      }
      edge_class[edge] = cls;
    }
    ++edge;
    ++edges;
  }
  items = kFill ? 0 : item;

  // Diagonals: drop repeats (sorted) and edge neighbours. The neighbour list is padded with
  // kNoIndex to a fixed length, so the membership test is a fixed loop without early exits.
  Index* nb = v.neighbours.data();
  const std::size_t padded = neighbours <= 8 ? 8 : neighbours <= 16 ? 16 : neighbours;
  std::fill(nb + neighbours, nb + padded, kNoIndex);
  Index diagonals = 0;
  Index* diag_out =
      kFill ? t.node_diagonal_neighbours.items.data() + t.node_diagonal_neighbours.begin[a] : nullptr;
  for (std::size_t k = 0; k < v.diagonal_count; ++k) {
    const Index d = v.diagonals[k];
    if (k > 0 && d == v.diagonals[k - 1]) continue;
    const bool is_neighbour = padded == 8    ? detail::contains_sorted<8>(nb, d)
                              : padded == 16 ? detail::contains_sorted<16>(nb, d)
                                             : std::binary_search(nb, nb + neighbours, d);
    if (is_neighbour) continue;
    if (kFill) diag_out[diagonals] = d;
    ++diagonals;
  }

  if (!kFill) {
    t.node_edge_neighbours.begin[a] = neighbours;
    t.node_diagonal_neighbours.begin[a] = diagonals;
    counts.edges[a] = edges;
    counts.edge_shell_items[a] = items;
  }
}

template <bool kFill>
void node_pass(const Shells& shells, Topology& t, NodeCounts& counts, std::vector<std::uint8_t>& edge_class) {
  const std::size_t node_count = t.node_shells.rows();
  // The count pass's marks: one array per thread, for this pass only (kNoIndex: no node).
  tbb::enumerable_thread_specific<std::vector<Index>> marks;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, node_count, kNodeGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      thread_local NodeView view;
                      Index* mark = nullptr;
                      if (!kFill) {
                        std::vector<Index>& m = marks.local();
                        if (m.empty()) m.assign(node_count, kNoIndex);
                        mark = m.data();
                      }
                      for (std::size_t a = r.begin(); a < r.end(); ++a)
                        visit_node<kFill>(shells, static_cast<Index>(a), view, t, counts, edge_class, mark);
                    });
}

// Edges per task when the class lists are gathered.
constexpr std::size_t kEdgeGrain = 1 << 16;

// The boundary, non-manifold and inconsistent lists from the per-edge classes, in edge order
// and sized exactly (so a fresh build carries no spare capacity): count per block of edges,
// then each block fills its own stretch of every list.
void collect_edge_classes(const std::vector<std::uint8_t>& edge_class, Topology& t) {
  const std::size_t n = edge_class.size();
  const std::size_t blocks = (n + kEdgeGrain - 1) / kEdgeGrain;
  std::vector<std::array<Index, 4>> at(blocks + 1, {0, 0, 0, 0});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) {
      std::array<Index, 4> c = {0, 0, 0, 0};
      for (std::size_t e = b * kEdgeGrain; e < std::min(n, (b + 1) * kEdgeGrain); ++e) ++c[edge_class[e]];
      at[b + 1] = c;
    }
  });
  for (std::size_t b = 0; b < blocks; ++b)
    for (std::size_t c = 0; c < 4; ++c) at[b + 1][c] += at[b][c];
  std::vector<Index>* lists[4] = {nullptr, &t.boundary_edges, &t.non_manifold_edges, &t.inconsistent_edges};
  for (std::size_t c = 1; c < 4; ++c) {
    if (lists[c]->capacity() != at[blocks][c]) std::vector<Index>().swap(*lists[c]);
    lists[c]->resize(at[blocks][c]);
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) {
      std::array<Index*, 4> out{};
      for (std::size_t c = 1; c < 4; ++c) out[c] = lists[c]->data() + at[b][c];
      for (std::size_t e = b * kEdgeGrain; e < std::min(n, (b + 1) * kEdgeGrain); ++e)
        if (const std::uint8_t c = edge_class[e]; c != kInterior) *out[c]++ = static_cast<Index>(e);
    }
  });
}

}  // namespace

std::size_t Topology::memory_bytes() const {
  return node_shells.memory_bytes() + node_edge_neighbours.memory_bytes() +
         node_diagonal_neighbours.memory_bytes() + edge_nodes.capacity() * sizeof(edge_nodes[0]) +
         edge_shells.memory_bytes() + shell_edges.capacity() * sizeof(shell_edges[0]) +
         (boundary_edges.capacity() + non_manifold_edges.capacity() + inconsistent_edges.capacity()) * 4;
}

Topology build_topology(const Model& model) {
  Topology t;
  rebuild_topology(model, t);
  return t;
}

void rebuild_topology(const Model& model, Topology& t) {
  const Shells& shells = model.shells;
  const std::size_t node_count = model.nodes.size();
  assert(shells.size() < (std::size_t{1} << 30));
  assert(shells.flags.size() == shells.nodes.size());
  assert(node_count < kNoIndex);
  assert(std::all_of(shells.nodes.begin(), shells.nodes.end(), [&](const Corners& c) {
    return std::all_of(c.begin(), c.end(), [&](Index n) { return n < node_count; });
  }));

  // Every array below is either assigned in full or resized and then overwritten in full, so
  // reusing t's storage needs no clearing beyond what is written here.
  //
  // First touch of the fresh arrays (the zero-fill of resize) is much of a fresh build and
  // would run on one thread: arrays whose sizes are known are grown in tasks of their own,
  // beside other work (TBB balances; the bytes written do not depend on the schedule).
  t.built_from_version = model.versions().topology;
  NodeCounts counts;
  tbb::parallel_invoke(
      [&] { build_node_shells(shells, node_count, t.node_shells, counts.corner_info); },
      [&] {
        // The count pass sets entries 0..node_count-1; the last must be 0 for counts_to_offsets.
        for (std::vector<Index>* v : {&counts.edges, &counts.edge_shell_items, &t.node_edge_neighbours.begin,
                                      &t.node_diagonal_neighbours.begin}) {
          resize_fresh(*v, node_count + 1);
          v->back() = 0;
        }
      },
      [&] { assign_fresh(t.shell_edges, shells.size(), Corners{kNoIndex, kNoIndex, kNoIndex, kNoIndex}); });
  std::vector<std::uint8_t> edge_class;
  node_pass<false>(shells, t, counts, edge_class);

  Index edge_count = 0, item_count = 0;
  tbb::parallel_invoke(
      [&] { resize_fresh(t.node_edge_neighbours.items, counts_to_offsets(t.node_edge_neighbours.begin)); },
      [&] { resize_fresh(t.node_diagonal_neighbours.items, counts_to_offsets(t.node_diagonal_neighbours.begin)); },
      [&] {
        edge_count = counts_to_offsets(counts.edges);
        resize_fresh(t.edge_nodes, edge_count);
        resize_fresh(edge_class, edge_count);
        resize_fresh(t.edge_shells.begin, std::size_t{edge_count} + 1);
      },
      [&] {
        item_count = counts_to_offsets(counts.edge_shell_items);
        resize_fresh(t.edge_shells.items, item_count);
      });
  t.edge_shells.begin[edge_count] = item_count;
  node_pass<true>(shells, t, counts, edge_class);
  collect_edge_classes(edge_class, t);
}

std::size_t count_shell_components(const Model& model, const Topology& topo) {
  const std::size_t node_count = model.nodes.size();
  assert(topo.node_shells.rows() == node_count);
  detail::DisjointSets sets(node_count);
  std::size_t used = 0, merges = 0;
  for (std::size_t n = 0; n < node_count; ++n) used += !topo.node_shells.row(n).empty();
  for (std::size_t e = 0; e < model.shells.size(); ++e) {
    if (!is_live(model.shells, e)) continue;
    const Corners& c = model.shells.nodes[e];
    for (std::size_t k = 1; k < 4; ++k) merges += sets.unite(c[0], c[k]);
  }
  return used - merges;
}

std::size_t count_boundary_loops(const Topology& topo, std::size_t node_count) {
  detail::DisjointSets sets(node_count);
  std::vector<std::uint8_t> touched(node_count, 0);
  std::size_t nodes = 0, merges = 0;
  for (const Index e : topo.boundary_edges) {
    const auto [a, b] = topo.edge_nodes[e];
    assert(a < node_count && b < node_count);
    for (const Index n : {a, b}) {
      nodes += !touched[n];
      touched[n] = 1;
    }
    merges += sets.unite(a, b);
  }
  return nodes - merges;
}

}  // namespace mw
