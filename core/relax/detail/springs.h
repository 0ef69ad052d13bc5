// The spring-mass model of the paper's section 4.2 over the movable nodes, in flat arrays:
// one CSR row per movable node listing its edge neighbours and then its quad-diagonal
// neighbours, and per shell around the node a "fan" (which row slots are its corners) for the
// fold check. The per-node update kernel exists twice: TBB-parallel and a plain serial twin
// the tests compare with. Both are Jacobi updates (read the current buffer, write the next), so
// results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/features/features.h"
#include "core/model/model.h"
#include "core/relax/relax.h"
#include "core/relax/surface.h"
#include "core/topology/topology.h"

namespace mw::relax {

inline constexpr std::uint8_t kNoSlot = 0xFF;
inline constexpr std::uint32_t kMaxRow = 64;  // neighbours per node; a node with more stays fixed
inline constexpr std::uint32_t kLanes = 4;    // float lanes of the SIMD force loop
inline constexpr std::uint32_t kBlockLanes = 8;  // nodes per block of the across-nodes force pass

// A shell around a node: its corners as slots of the node's neighbour row. Quad corners in the
// shell's order: node, next, opp, prev; a triangle has opp = kNoSlot.
struct Fan {
  std::uint8_t next = kNoSlot, opp = kNoSlot, prev = kNoSlot, pad = 0;
};

struct SpringSystem {
  std::vector<std::uint32_t> node;       // active index -> model node, ascending
  std::vector<std::uint32_t> active_of;  // model node -> active index, or kNoIndex
  std::vector<std::uint32_t> row_begin;  // size() + 1 offsets into nbr
  std::vector<std::uint32_t> nbr;        // edge neighbours, then diagonal neighbours
  std::vector<std::uint8_t> edge_count;  // edge neighbours per row
  std::vector<std::uint32_t> fan_begin;  // size() + 1 offsets into fan
  std::vector<Fan> fan;
  std::vector<features::NodeKind> kind;            // kSurface or kLine per active node
  // The rows again, by blocks of kBlockLanes consecutive active nodes and slot-major, for the
  // force pass that puts one node in each vector lane (step_kernel.cpp): slot j of lane t of
  // block g is block_nbr[block_begin[g] + j * kBlockLanes + t], the block's slot count being
  // that of its longest row. Slots past a row's end (and the lanes past the last node) hold
  // the lane's own node, whose offset is zero. Per lane (active index, padded to whole blocks):
  // the spring and edge counts as floats, to compare with the slot number in a vector.
  std::vector<std::uint32_t> block_begin;  // blocks + 1 offsets into block_nbr
  std::vector<std::uint32_t> block_nbr;
  std::vector<std::uint32_t> lane_node;    // model node of each lane
  std::vector<float> lane_springs;         // springs of each lane (1 for the padding lanes)
  std::vector<float> lane_edges;           // edge springs of each lane

  std::size_t size() const { return node.size(); }
  std::size_t blocks() const { return block_begin.empty() ? 0 : block_begin.size() - 1; }
};

// Builds the system for the nodes whose `active` byte is set (one byte per model node); only
// surface and line nodes should be active. Nodes with more than kMaxRow neighbours are left out.
SpringSystem build_spring_system(const Model& model, const Topology& topo, std::span<const features::NodeKind> kind,
                                 std::span<const std::uint8_t> active);

// Fold-check guard of one node: a lower bound of the smallest corner sine its steps can
// change, and the shortest edge of those corners (step_kernel.cpp explains the bound).
struct Guard {
  float sine = -1.0f;  // < min sine: check in full at the next step
  float edge = 0.0f;
};

// Working state of a relaxation. Positions are double, all nodes, two buffers (Jacobi); the
// inactive entries of both buffers are always equal. In the full method the next buffer holds
// the positions before the current ones until a step overwrites them: x - nx is the velocity
// times the step (heavy-ball form), so no velocity array is stored or streamed.
struct Buffers {
  std::vector<double> x, y, z;      // current positions
  std::vector<double> nx, ny, nz;   // next (and, in the full method, previous) positions
  std::vector<std::uint32_t> host;  // per active node: patch or curve host (an original node)
  std::vector<float> step;          // per active node: length of its last step
  std::vector<float> node_step;     // per model node: the same (0 for nodes that never move)
  std::vector<Guard> guard;         // per active node
  std::vector<std::uint8_t> check;  // per active node: scratch of the fold check (0 between steps)
  std::vector<float> cap;           // per active node: largest distance from its original position (empty: none)
  // Per row slot (parallel to SpringSystem::nbr): the directional rest length at the input
  // positions, which StepParams::anchor blends in (empty: no anchor).
  std::vector<float> rest0;
  // Per active node: the smallest of its springs' weights below (1: every spring rests at the
  // paper's length, the kernel's fast path). Without spring weights: the weight of every spring
  // of the node (empty: 0).
  std::vector<float> paper_weight;
  // Per row slot (parallel to SpringSystem::nbr): the same weight for that spring, equal at its
  // two ends (empty: paper_weight for every spring of the node).
  std::vector<float> spring_weight;
  // Resting nodes (full method only; empty = every node moves every step). Per active node a
  // RestState (or kMoving + quiet steps), and a scratch byte set for nodes a moving node wakes (0 between steps).
  std::vector<std::uint8_t> rest;
  std::vector<std::uint8_t> wake;
};

// A node rests when, in one step, neither it nor any node of its row moved as far as the rest
// tolerance: it is skipped (no read of its row, no projection, no fold check) until a row
// neighbour moves that far again. Its velocity is dropped when it comes to rest, so both
// buffers hold its position while it rests.
// A moving node comes to rest after kQuietSteps consecutive quiet steps (neither it nor its
// row moving as far as the rest tolerance). Measured: waiting 3 steps did not pay (more
// iterations for the same work).
enum RestState : std::uint8_t {
  kResting = 0,
  kComingToRest = 1,  // the next step drops its velocity (next buffer := current), then kResting
  kMoving = 2,        // kMoving + q: moving, quiet for the last q steps
};
inline constexpr std::uint8_t kQuietSteps = 1;

// The directional rest length of every spring (per row slot, parallel to sys.nbr) at the
// positions x, y, z (all nodes): RestLength::kDirectional's rule at those positions.
std::vector<float> directional_rest_lengths(const SpringSystem& sys, std::span<const double> x, std::span<const double> y,
                                            std::span<const double> z);

// Fresh buffers: positions from the model (both buffers: zero velocity), every node its own host.
Buffers make_buffers(const Model& model, const SpringSystem& sys);

struct StepParams {
  RestLength rest_length = RestLength::kDirectional;
  double anchor = 0.0;       // kDirectional with Buffers::rest0: weight of the input's rest lengths
  bool dynamic = true;       // true: damped ODE step; false: move `omega` of the way to equilibrium
  double time_step = 1.3;    // dynamic
  double damping = 0.2;      // dynamic: gamma
  double omega = 0.7;        // static (hierarchical)
  double min_corner_sine = 0.02;
  bool project = true;
  // Skip the full fold check while the guard bound proves it passes (results differ from the
  // always-checked run only where a check would have failed, which the bound excludes).
  bool use_guard = true;
};

struct StepTotals {
  double max_move = 0;            // largest |step| (model length unit)
  std::uint64_t prevented = 0;    // node steps taken back by the fold check
  std::uint64_t updates = 0;      // nodes visited
  std::uint64_t full_checks = 0;  // visits that ran the full fold check (the guard did not suffice)
};

// One Jacobi step of every active node (list empty) or of the active indices in `list`:
// reads b.x/y/z (and, dynamic, b.nx/ny/nz as the previous positions), writes b.nx/ny/nz of
// the visited nodes and their host, guard and step; with b.rest allocated, resting nodes are
// skipped. Steps that would fold a shell, judged
// with every visited node at its new position, are taken back (StepTotals::prevented). Parallel over nodes with SIMD spring
// forces; spring_step_scalar is the serial, scalar twin and gives identical bits (both use
// IEEE float roots and divisions in the same order).
StepTotals spring_step(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const StepParams& p,
                       std::span<const std::uint32_t> list = {});
StepTotals spring_step_scalar(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const StepParams& p,
                              std::span<const std::uint32_t> list = {});

// After a step and its commit: nodes that moved at least `rest_tolerance` and their row
// neighbours keep moving; other moving nodes come to rest. Returns the number of nodes moving
// in the next step. A no-op when b.rest is empty. Deterministic (every writer of a wake byte
// stores the same value).
std::size_t update_rest(const SpringSystem& sys, Buffers& b, double rest_tolerance);

// Makes the next positions current: swaps the buffers after a step of every active node, or
// copies the visited nodes of `list` (then both buffers agree again).
void commit(const SpringSystem& sys, Buffers& b, std::span<const std::uint32_t> list = {});

}  // namespace mw::relax
