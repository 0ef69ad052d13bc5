// Mesh relaxation that keeps the part's shape (Bidmon, Rose, Ertl, IMR 2004, section 4.2):
// a spring-mass model along every shell edge and both quad diagonals, integrated with damping,
// with nodes on feature lines kept on smooth curves through the original feature nodes,
// corners fixed, and every other node kept on a smooth interpolation of the original surface.
// Hierarchical relaxation (rings around a seed node) and restriction to a node set as in the
// paper. docs/relaxation.md states the model, the corrections to the printed formula, the
// integration scheme and the defaults, and where we deviate from the paper: per-spring rest
// lengths that keep a graded mesh graded, a move cap, a quality polish and an acceptance guard
// (a relaxation never fails a shell that passed the `crash` preset in the input).
//
// The editor and batch scripts call the same function: relax() reads the model and returns
// new positions; apply() writes them (one undoable command in the editor).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "core/base/result.h"
#include "core/features/features.h"
#include "core/model/model.h"
#include "core/relax/defaults.h"
#include "core/topology/topology.h"

namespace mw::quality {
struct Criteria;  // core/quality/criteria.h
}

namespace mw::relax {

enum class Method : std::uint8_t {
  kFull,          // damped spring-mass ODE over every movable node until converged
  kHierarchical,  // rings around a seed node (paper, section 4.2, "hierarchically")
};

// Rest lengths of the springs (docs/relaxation.md, "Rest lengths").
enum class RestLength : std::uint8_t {
  // Per spring, from its own direction: an edge rests at the mean length of its parallel edges
  // (the opposite sides of the quads along it), a quad diagonal at the diagonal of the
  // rectangle with the quad's mean sides; triangle edges at the paper's average. Regular,
  // graded and anisotropic quad grids (and isosceles trapezoid rings around holes) are
  // equilibria, so a good mesh stays where it is while noise is still pulled out.
  kDirectional,
  // The paper's (4.2): every spring at a node rests at the average length of the node's
  // springs (diagonals sqrt2 times it). Evens out element sizes, and with them any grading.
  kAverage,
};

struct RelaxParams {
  features::FeatureParams features = {};
  Method method = Method::kFull;
  RestLength rest_length = RestLength::kDirectional;
  // kDirectional: weight of each spring's rest length in the input mesh, blended into the
  // current one. Parallel edges alone leave the spacing along a row of quads free (any
  // re-spacing of a tensor grid is an equilibrium), so a row would drift under any stray force;
  // the anchor holds it at the input's spacing while the current part still evens out noise.
  double rest_anchor = 0.5;
  // Full method: the anchor's rest lengths are taken after this many unanchored steps (0: from
  // the input), when most noise (the fastest mode) is gone but rows have hardly drifted (the
  // slowest). Measured: 10-40 steps gave noisy parts a better mean minimum angle but failed
  // 44-72 more shells of car6_crash.k, so the default anchors to the input.
  int anchor_after = 0;
  // kDirectional: where the input is nearly uniform, the paper's average is the better rest
  // length (it evens out noise completely). A node whose quads in the input are at most the
  // first ratio anisotropic (mean side over mean side) and graded (size over size) uses the
  // paper's, from the second ratio on the directional ones, a blend in between. {0, 0}:
  // directional everywhere.
  double uniform_ratio[2] = {2.0, 3.0};
  // Hierarchical seed (node index); kNoIndex = a node of the worst element among the movable
  // ones (by the quality module's crash preset: status, then failed criteria, then shape).
  std::uint32_t seed = kNoIndex;
  int max_iterations = 1000;
  // Model length unit (mm in crash decks). Full: converged when no node moves further than this
  // in one step. Hierarchical: the paper's threshold that ends a ring sweep.
  double tolerance = 1e-3;
  // Full method: a node rests (is skipped) once neither it nor a row neighbour moved as far as
  // rest_fraction * tolerance in a step, until a neighbour moves that far again (springs.h).
  // Converged regions then cost nothing per step. 0 (default): every node moves every step.
  // Off by default: on the benchmark's noisy whole parts 0.25 saved 30 % of the node updates
  // at 1e5 elements for 7 % more iterations, but at 1e6 only 18 % for 59 % more iterations
  // (432 -> 686); on a part noisy in one place it saves most of them (docs/relaxation.md).
  double rest_fraction = 0.0;
  // Integration (docs/relaxation.md): unit spring constant, each node's mass its spring count,
  // semi-implicit Euler with implicit damping; beta = 1 / (1 + damping time_step). Linearised,
  // the step is stable while beta time_step^2 lambda_max < 2 (1 + beta), and the mass scaling
  // bounds lambda_max by 2 (Gershgorin): time_step < 1.50 for the default damping. The
  // defaults stay at 87 % of that bound, the fastest convergence on noisy crash parts.
  double time_step = 1.3;
  double damping = 0.2;
  // Hierarchical: fraction of the way each node moves toward its spring equilibrium per visit.
  double hierarchical_step = 0.7;
  // Fold safety: a step is not taken for a node when it would leave a corner of one of its
  // shells with sin(angle) below this (or lower it further when it is already below).
  double min_corner_sine = 0.02;
  // Move cap of the springs: no spring step takes a node further from its input position than
  // this fraction of its mean input edge (0 = no cap). The quality polish may go up to
  // move_cap * polish_cap, so that product is the bound on every node's final move. The issue's
  // noise is 0.3 of the shortest edge; a clean mesh should hardly move at all. Raise it (or 0)
  // to relax large edits.
  double move_cap = 0.5;
  // The quality polish's move cap, times move_cap (at least 1): the polish takes only moves that
  // lower its shells' criteria penalty without failing a passing shell or folding one, around
  // failing shells, so it may go a little further than the springs, which know no criteria
  // (the benchmark's last new failures at 1e6 had a corner held at 0.5; docs/relaxation.md).
  double polish_cap = kDefaultPolishCap;
  // Absolute move cap (model length unit; 0 = off): no node's final move from its input
  // position exceeds it, whatever move_cap and polish_cap allow. Applied with move_cap in the
  // springs (the smaller of the two), in the polish (the smaller of move_cap * polish_cap and
  // this), and before the acceptance guard (whose pull-back toward the input only shortens
  // moves) every node further than this is put back onto the sphere of this radius around its
  // input position. relax-local after a deformation sets it to the deformation's largest
  // displacement, so a relaxation smooths what the push distorted rather than reshaping the part.
  double move_cap_length = 0.0;
  // Acceptance guard: after the run, the nodes of shells that fail the `crash` preset but
  // passed it in the input (criteria that most of a part's shells fail in the input, e.g. the
  // 3 mm minimum edge on a finer mesh, do not count), or that folded, are pulled back toward
  // their input positions (half the way per round, after four halvings all the way) until no
  // shell that passed fails.
  bool guard = true;
  // Guard: off by default, a criterion that most shells of a part fail in the input is still
  // held for that part's other shells. On: it is not (the mesh size, e.g. a fine mesh against
  // the 3 mm minimum edge, is taken to make it meaningless there), and those shells may newly
  // fail (they are counted as such).
  bool guard_ignores_part_wide_failures = false;
  // Guard: a shell that passed in the input never fails after (on: the default). Off (the user
  // allows new failures): the guard undoes folds only.
  bool guard_holds_passing = true;
  // Parts too coarse to fit a surface to (no node of the part is an interior surface node, and
  // no two of its line nodes are neighbours on a line: every curve runs through one node and
  // two corners, e.g. a floor of two large quads) are held fixed unless this is set
  // (docs/relaxation.md, "Coarse parts"); RelaxStats names them.
  bool relax_coarse_parts = false;
  // Quality polish, before the guard: the nodes around shells failing the `crash` preset (two
  // rings of shells) are moved one at a time (on their surface or curve, within move_cap *
  // polish_cap) to nearby positions that lower a penalty of their shells' criteria margins
  // below a small target, never making a passing shell fail (docs/relaxation.md).
  // Marginal elements (a Jacobian of 0.605 against 0.6) cannot be told from noise by springs.
  bool polish = true;
  // The criteria the polish and the guard judge by (and the hierarchical seed's worst element
  // is found by); null = the `crash` preset. Must outlive the call.
  const quality::Criteria* criteria = nullptr;
  // One byte per model node, non-zero = may move; empty = every node. Locked nodes never move.
  std::span<const std::uint8_t> movable = {};
  bool project = true;  // project onto the original surface and feature curves (off: plain springs)
};

// Progress and cancellation for long runs off the UI thread. Both may be empty.
struct RelaxControl {
  std::function<void(int iteration, double max_move)> progress = {};  // called once per iteration
  const std::atomic<bool>* cancel = nullptr;                     // checked once per iteration
};

struct RelaxStats {
  int iterations = 0;
  bool converged = false;
  bool cancelled = false;
  double last_max_move = 0.0;            // largest node move of the last step
  std::uint64_t node_updates = 0;        // node visits summed over all steps (hierarchical cost)
  std::uint64_t inversions_prevented = 0;  // node steps not taken because a shell would fold
  std::size_t polished_nodes = 0;          // nodes the quality polish moved (RelaxParams::polish)
  std::size_t guard_pulled_back = 0;       // nodes the acceptance guard pulled back (RelaxParams::guard)
  std::size_t guard_failures_left = 0;     // shells failing that passed in the input (0 unless the guard gave up)
  double polish_seconds = 0.0;             // wall time of the quality polish
  std::uint32_t seed = kNoIndex;         // hierarchical: the seed used
  std::size_t movable_nodes = 0;         // nodes relaxed (movable, not locked, not corners)
  std::size_t surface_nodes = 0;         // of those, projected onto the surface
  std::size_t line_nodes = 0;            // of those, kept on feature curves
  std::size_t corner_nodes = 0;          // corners found (all fixed)
  std::size_t feature_edges = 0;         // edges on feature lines
  double max_feature_drift = 0.0;        // line nodes: distance to the original feature polyline
  std::vector<std::uint32_t> coarse_parts_held;  // part indices held fixed as too coarse (ascending)
  // Largest final move of a node over its mean input edge (the edges of its shells); bounded by
  // move_cap * polish_cap when move_cap > 0.
  double max_move_ratio = 0.0;
  std::uint32_t max_move_ratio_node = kNoIndex;
  double seconds = 0.0;                  // wall time of relax()
  double seconds_per_iteration = 0.0;    // full method: time of the integration loop / iterations
};

struct RelaxResult {
  std::vector<std::uint32_t> nodes;  // nodes that moved, ascending
  std::vector<double> x, y, z;       // their new positions (parallel to `nodes`)
  RelaxStats stats;
};

struct OriginalSurface;  // core/relax/surface.h

// Features and original surface prepared by the caller instead of found and fitted from the
// model's current positions: the Document keeps them from the positions as opened, so relaxing
// after several edits still projects onto where CAD put the surface. Both must be built on
// `topo` (features.edge_bits per edge, one entry per node; the surface fitted with every
// surface node's patch, surface.walk = &topo.node_edge_neighbours) with the same
// FeatureParams as RelaxParams::features. The move cap of the springs and
// RelaxStats::max_move_ratio are then measured from the surface's original positions (a bound
// on the distance from CAD across any number of relaxations); the polish's cap and the
// acceptance guard still from the model's (the input). Both null: detected and fitted here.
struct PreparedSurface {
  const features::Features* features = nullptr;
  const OriginalSurface* surface = nullptr;
};

// Relaxes the shells of `model` using `topo` (built from the same topology version; topo must
// not be empty). Reads the model only: run it off the UI thread and apply the result as one
// command. Invalid parameters (non-positive tolerance or step, a `movable` span of the wrong
// size, a seed that is no movable node) return kInvalidArgument. TBB-parallel; the result is
// identical for any thread count.
Result<RelaxResult> relax(const Model& model, const Topology& topo, const RelaxParams& params = {},
                          const RelaxControl& control = {}, const PreparedSurface& prepared = {});

// Writes the result's positions into `model` and bumps its position version. The model must
// be the one relax() read (same node count).
void apply(Model& model, const RelaxResult& result);

}  // namespace mw::relax
