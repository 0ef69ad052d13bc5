// Building the spring system of the paper's section 4.2 (edge and diagonal springs per node,
// fans for the fold check) and the working buffers. The per-node step is in step_kernel.cpp.
#include "core/relax/detail/springs.h"

#include <tbb/parallel_for.h>

#include <algorithm>

namespace mw::relax {

namespace {

// Slot of model node q in the row, or kNoSlot.
std::uint8_t find_slot(std::span<const std::uint32_t> row, std::uint32_t q) {
  for (std::size_t j = 0; j < row.size(); ++j)
    if (row[j] == q) return static_cast<std::uint8_t>(j);
  return kNoSlot;
}

// SpringSystem's block layout of the rows (one node per lane of the force pass).
void build_lane_blocks(SpringSystem& sys) {
  const std::size_t n = sys.size(), blocks = (n + kBlockLanes - 1) / kBlockLanes;
  sys.block_begin.assign(blocks + 1, 0);
  for (std::size_t g = 0; g < blocks; ++g) {
    std::uint32_t slots = 0;
    for (std::size_t k = g * kBlockLanes; k < std::min(n, (g + 1) * kBlockLanes); ++k)
      slots = std::max(slots, sys.row_begin[k + 1] - sys.row_begin[k]);
    sys.block_begin[g + 1] = sys.block_begin[g] + slots * kBlockLanes;
  }
  sys.block_nbr.resize(sys.block_begin[blocks]);
  sys.lane_node.resize(blocks * kBlockLanes);
  sys.lane_springs.assign(blocks * kBlockLanes, 1.0f);
  sys.lane_edges.assign(blocks * kBlockLanes, 0.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t g = r.begin(); g != r.end(); ++g) {
      const std::uint32_t slots = (sys.block_begin[g + 1] - sys.block_begin[g]) / kBlockLanes;
      for (std::uint32_t t = 0; t < kBlockLanes; ++t) {
        const std::size_t k = g * kBlockLanes + t;
        // A padding lane repeats the block's first node (any valid node would do).
        const std::size_t real = k < n ? k : g * kBlockLanes;
        const std::uint32_t self = sys.node[real], r0 = sys.row_begin[real], cnt = sys.row_begin[real + 1] - r0;
        sys.lane_node[k] = self;
        if (k < n) {
          sys.lane_springs[k] = static_cast<float>(cnt);
          sys.lane_edges[k] = static_cast<float>(sys.edge_count[k]);
        }
        for (std::uint32_t j = 0; j < slots; ++j)
          sys.block_nbr[sys.block_begin[g] + j * kBlockLanes + t] = k < n && j < cnt ? sys.nbr[r0 + j] : self;
      }
    }
  });
}

}  // namespace

SpringSystem build_spring_system(const Model& model, const Topology& topo, std::span<const features::NodeKind> kind,
                                 std::span<const std::uint8_t> active) {
  const std::size_t count = model.nodes.size();
  SpringSystem sys;
  sys.active_of.assign(count, kNoIndex);
  for (std::uint32_t i = 0; i < count; ++i) {
    if (!active[i]) continue;
    const std::size_t row = topo.node_edge_neighbours.row(i).size() + topo.node_diagonal_neighbours.row(i).size();
    if (row == 0 || row > kMaxRow) continue;
    sys.active_of[i] = static_cast<std::uint32_t>(sys.node.size());
    sys.node.push_back(i);
  }
  const std::size_t n = sys.node.size();
  sys.row_begin.assign(n + 1, 0);
  sys.fan_begin.assign(n + 1, 0);
  sys.edge_count.assign(n, 0);
  sys.kind.assign(n, features::NodeKind::kSurface);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = sys.node[k];
    sys.row_begin[k + 1] = sys.row_begin[k] + static_cast<std::uint32_t>(topo.node_edge_neighbours.row(i).size() +
                                                                         topo.node_diagonal_neighbours.row(i).size());
    sys.fan_begin[k + 1] = sys.fan_begin[k] + static_cast<std::uint32_t>(topo.node_shells.row(i).size());
    sys.kind[k] = kind[i];
  }
  // kLanes spare entries: the SIMD force loop reads whole groups of kLanes past a row's end.
  sys.nbr.assign(sys.row_begin[n] + kLanes, 0);
  sys.fan.resize(sys.fan_begin[n]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::uint32_t i = sys.node[k];
      std::uint32_t w = sys.row_begin[k];
      for (std::uint32_t q : topo.node_edge_neighbours.row(i)) sys.nbr[w++] = q;
      sys.edge_count[k] = static_cast<std::uint8_t>(w - sys.row_begin[k]);
      for (std::uint32_t q : topo.node_diagonal_neighbours.row(i)) sys.nbr[w++] = q;
      const std::span<const std::uint32_t> row(sys.nbr.data() + sys.row_begin[k], w - sys.row_begin[k]);
      std::uint32_t f = sys.fan_begin[k];
      for (std::uint32_t s : topo.node_shells.row(i)) {
        const auto& q = model.shells.nodes[s];
        const int corners = model.shells.is_triangle(s) ? 3 : 4;
        int at = 0;
        while (at < corners && q[static_cast<std::size_t>(at)] != i) ++at;
        Fan fan;
        auto corner = [&](int off) { return q[static_cast<std::size_t>((at + off) % corners)]; };
        fan.next = find_slot(row, corner(1));
        fan.prev = find_slot(row, corner(corners - 1));
        if (corners == 4) fan.opp = find_slot(row, corner(2));
        // A shell whose corners are not all in the row (degenerate input) cannot be checked.
        const bool complete = fan.next != kNoSlot && fan.prev != kNoSlot && (corners == 3 || fan.opp != kNoSlot);
        if (!complete) fan = Fan{0, kNoSlot, 0, 0};  // checks a zero corner: never blocks, never passes worse
        sys.fan[f++] = fan;
      }
    }
  });
  build_lane_blocks(sys);
  return sys;
}

Buffers make_buffers(const Model& model, const SpringSystem& sys) {
  Buffers b;
  b.x = b.nx = model.nodes.x;
  b.y = b.ny = model.nodes.y;
  b.z = b.nz = model.nodes.z;
  const std::size_t n = sys.size();
  b.step.assign(n, 0.0f);
  b.node_step.assign(model.nodes.size(), 0.0f);
  b.guard.assign(n, Guard{});
  b.check.assign(n, 0);
  b.host = sys.node;
  return b;
}

void commit(const SpringSystem& sys, Buffers& b, std::span<const std::uint32_t> list) {
  if (list.empty()) {
    std::swap(b.x, b.nx);
    std::swap(b.y, b.ny);
    std::swap(b.z, b.nz);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const std::uint32_t i = sys.node[list[t]];
      b.x[i] = b.nx[i];
      b.y[i] = b.ny[i];
      b.z[i] = b.nz[i];
    }
  });
}

}  // namespace mw::relax
