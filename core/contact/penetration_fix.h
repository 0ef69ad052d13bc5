// Automatic removal of penetrations and perforations between shell parts (issue 17, "Automatic
// fix"; paper, sections 1 and 5: "as long as the penetrating area is well-defined ... the
// perforation can be solved automatically"). The check is core/contact/penetration.h; this
// moves nodes until it finds nothing, as an edit of the document (undoable, journaled).
//
// Each iteration checks the current positions (check_penetrations with FixParams::check), then:
//
// 1. Perforations first, while the check finds any: the nodes of a crossing edge that lie on
//    the wrong side of the crossed shell go back to their side, at the contact distance
//    (t + t') / 2 plus the margin from the crossed shell's plane. Which side is "theirs": the
//    side most of the surrounding nodes of the same part lie on (the part's nodes within
//    kSideRings edge rings of the crossing edge that are in no perforated region, each counted
//    by the sign of its distance to the crossed shell's plane); when none of them decides (a
//    tie, or every neighbour perforated too), the side most of that part's penetrating nodes
//    lie on against the other part (the majority of the part); when that does not decide
//    either, the side of the edge's end that reaches further from the plane (the shorter
//    stub is the one that went through).
// 2. Then penetrations: a penetrating node is pushed along the check's push direction (from
//    the closest point of the shell to the node) by fraction * depth + margin; an edge-to-edge
//    contact pushes both edges apart along the line between their closest points, the same.
//
// Which part moves (every request, perforation or penetration, has two sides: the node or edge,
// and the shell or other edge it meets): the side that may move takes the whole push; when both
// may, each takes half, in opposite directions, so the gap opens by the whole amount and neither
// part is favoured; when neither may, the request is left and reported as locked on both sides.
// A side may move when none of its nodes is held. Held nodes never move: nodes flagged
// kNodeLocked, FixParams::lock, and the nodes of rigid parts and rigid bodies
// (core/model/rigid.h, the rule relax and deform follow) unless FixParams::unlock names them.
// A node asked to move several ways keeps the largest push.
//
// Fall-off: the pushes are spread over the neighbourhood with the deformation's weights
// (core/deform/weights.h, the paper's equation (1)) on geodesic distances over the surface
// (core/geodesic): the region is every node within `falloff` (a Euclidean ball, grown through
// the mesh from the pushed nodes, so other parts are reached only through shared nodes),
// d_origin the geodesic distance from the pushed nodes, d_border the distance to the region's
// held border: min(falloff - d_origin, geodesic distance from the held nodes inside it), and
// w = smoothstep(d_border / (d_origin + d_border)): 1 at a pushed node, 0 with zero slope at the
// fall-off radius and at held nodes. A node of the fall-off moves w times the push of the nearest
// pushed node (carried outward in order of d_origin, each node averaging the pushes of its
// neighbours nearer the pushed nodes). Mid-side nodes of second-order shells that are not
// pushed themselves move with the mean of their edge's corners.
//
// Quality guard: the crash criteria (FixParams::criteria) are evaluated once on the input and
// then incrementally (quality::QualityEvaluator::update) at each iteration's candidate
// positions. A shell that passed in the input and fails there, or any shell that folds over
// (a corner turning against its normal in the input), has its nodes' moves of that iteration
// halved, and after kGuardHalvings halvings taken back, until no such shell is left. So no shell
// that passed fails after unless allow_worse (then only folds are held back). A penetration
// whose push the guard held back and that remains is reported as "would make elements fail".
//
// Stopping: when the check finds nothing above min_depth (FixParams::check.min_depth, the
// tolerance; perforations always count), when an iteration moves no node (every push held:
// locked or held back by the guard), at max_iterations, or when cancelled. Except when
// cancelled, the result is the best state any check saw (fewest perforations, then fewest
// penetrations and edge contacts; the input counts): a fix whose pushes made new crossings
// goes back to it (FixStop::kKeptBest). What remains is listed with its reason.
//
// Units: the model's length unit throughout (depths, margin, falloff, displacements).
// Threads: the check, the quality evaluation and the geodesic march use TBB; the result does
// not depend on the thread count.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/contact/penetration.h"
#include "core/edit/document.h"
#include "core/edit/edit.h"
#include "core/model/model.h"
#include "core/quality/criteria.h"
#include "core/topology/topology.h"

namespace mw::contact {

// Share of the contact thickness (t + t') / 2 added as clearance when FixParams::margin < 0.
inline constexpr double kDefaultMarginShare = 0.02;
// Fall-off radius in mean edge lengths around the pushed nodes when FixParams::falloff is 0,
// and at least this many times the largest push (the slope of the moved surface stays below
// 1 / kFalloffPerPush).
inline constexpr double kFalloffEdges = 3.0;
inline constexpr double kFalloffPerPush = 4.0;
// Edge rings of neighbours that decide a perforated part's side.
inline constexpr int kSideRings = 3;
// Halvings of a move before the guard takes it back entirely.
inline constexpr int kGuardHalvings = 4;
inline constexpr int kMaxFixIterations = 10000;

struct FixParams {
  // What is checked: parts, against, excluded, within_part, edge_to_edge; min_depth is the
  // tolerance the fix stops at (deck length unit).
  PenetrationOptions check = {};
  // One byte per node, non-zero = held where it is (besides kNodeLocked and rigid parts);
  // empty = none.
  std::span<const std::uint8_t> lock = {};
  // One byte per node, non-zero = may move although a rigid part holds it; empty = none.
  std::span<const std::uint8_t> unlock = {};
  double fraction = 1.0;  // share of each penetration's depth removed per iteration, (0, 1]
  double margin = -1.0;   // clearance beyond the contact distance (deck unit); < 0: kDefaultMarginShare of it
  double falloff = 0.0;   // fall-off radius (deck unit); 0: kFalloffEdges mean edges (see above)
  int max_iterations = 10;  // 0..kMaxFixIterations (0: only the check)
  bool allow_worse = false;  // let shells that passed fail (folds are still held back)
  // The criteria the guard judges by; null = the crash preset (mm lengths: pass the preset
  // scaled to the deck's unit, as the command line does).
  const quality::Criteria* criteria = nullptr;
};

// Progress and cancellation (the editor's fix button). Both may be empty.
struct FixControl {
  std::function<void(int iteration, std::size_t remaining)> progress = {};  // after each check
  const std::atomic<bool>* cancel = nullptr;                                 // checked once per iteration
};

enum class FixStop : std::uint8_t {
  kClean,           // nothing above the tolerance is left
  kNoProgress,      // an iteration moved no node: every push is locked or held back by the guard
  kIterationLimit,  // max_iterations reached with something left
  kCancelled,
  // At the iteration limit or without progress, the last check found more than an earlier one
  // (more perforations, or as many and more penetrations and edge contacts: pushes out of one
  // crossing made others, as on decks whose stiffeners cross the skin by design); the
  // positions of the best check are kept, so the fix never ends worse than it found the model.
  kKeptBest,
};
std::string_view fix_stop_name(FixStop s);  // "clean", "no progress", "iteration limit", "cancelled", "kept the best state"

// Why something is left after the fix.
enum class RemainReason : std::uint8_t {
  kLockedBothSides,  // neither side may move (locked, --lock, rigid)
  kWouldFail,        // the guard held the push back: moving further would make a shell fail (or fold)
  kIterationLimit,   // still being removed when the fix stopped (raise max_iterations)
};
inline constexpr int kRemainReasonCount = 3;
std::string_view remain_reason_name(RemainReason r);  // "locked on both sides", "would make elements fail", "iteration limit"
std::string_view remain_reason_key(RemainReason r);   // "locked_both_sides", "would_fail", "iteration_limit"

enum class RemainKind : std::uint8_t { kNode, kEdge, kPerforation };

struct RemainingItem {
  RemainKind kind = RemainKind::kNode;
  NodeIndex node;        // kNode: the node; kEdge, kPerforation: the edge's first node
  NodeIndex other_node;  // kEdge, kPerforation: the edge's second node
  ShellIndex shell;      // the shell penetrated or crossed (kEdge: the other edge's shell)
  PartIndex part, other_part;
  double depth = 0.0;    // deck length unit; kPerforation: 0
  RemainReason reason = RemainReason::kIterationLimit;
};

struct FixStats {
  int iterations = 0;              // iterations that pushed (each after a check)
  int perforation_iterations = 0;  // of those, spent on perforations
  FixStop stop = FixStop::kClean;
  std::size_t pushed_nodes = 0;       // distinct nodes pushed directly, over all iterations
  std::size_t nodes_moved = 0;        // distinct nodes whose position changed (pushed and fall-off)
  double max_displacement = 0.0;      // largest distance a node moved from the input (deck unit)
  std::size_t guard_pulled_back = 0;  // distinct nodes whose move the guard reduced at least once
  std::size_t held_nodes = 0;         // nodes that never move (locked, lock, rigid)
  std::size_t rigid_held = 0;         // of those, held because of a rigid part or body
  std::size_t newly_failing = 0;      // shells passing in the input that fail after (0 unless allow_worse)
  std::size_t failed_before = 0, failed_after = 0;  // shells failing the criteria
  std::size_t warned_before = 0, warned_after = 0;  // shells warned (not failing)
  double falloff = 0.0;               // the fall-off radius of the last push (deck unit)
  double margin = 0.0;                // FixParams::margin, or the largest default margin used
  double check_seconds = 0.0;         // in check_penetrations
  double seconds = 0.0;               // the whole call
};

struct FixResult {
  std::vector<std::uint32_t> nodes;  // nodes that moved, ascending
  std::vector<double> x, y, z;       // their new positions (parallel; deck length unit)
  PenetrationReport before, after;   // the check on the input and on the result
  std::vector<RemainingItem> remaining;  // after's penetrations, edge contacts and perforations, with reasons
  std::array<std::size_t, kRemainReasonCount> remaining_by_reason{};
  FixStats stats;
};

// Removes the penetrations and perforations the check finds on `model` (see above). Reads the
// model only (a copy is moved); `topo` built from it. Errors: kInvalidArgument for parameters
// out of range (fraction outside (0, 1], margin or falloff not finite, max_iterations outside
// 0..kMaxFixIterations, a mask of the wrong size), the check's errors. A cancelled run returns
// what it did so far (stats.stop = kCancelled).
Result<FixResult> fix_penetrations(const Model& model, const Topology& topo, const FixParams& params,
                                   const FixControl& control = {});

// The same on the document: a MoveNodes edit ("fix penetrations") of the nodes that moved, old =
// the current positions; the caller applies it (Document::apply_step): one undo step,
// journaled. `result` (may be null) receives the whole result.
Result<edit::Edit> fix_penetrations_edit(edit::Document& doc, const FixParams& params, FixResult* result = nullptr,
                                         const FixControl& control = {});

// Parts named by a node mask (one byte per node, the selection language's result): those with
// live shells, every node of which is in the mask, ascending. "part 3" names part 3 and not
// its neighbours that share a few nodes with it. A mask of the wrong size names nothing.
std::vector<PartIndex> parts_of_nodes(const Model& model, std::span<const std::uint8_t> node_mask);

}  // namespace mw::contact
