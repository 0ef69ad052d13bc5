// Thickness-aware penetration and perforation check between shell parts (issue 17), and the
// per-node signed distance from some parts to the surface of others (the renderer's
// part-distance field). Units: every length (thickness, offset, distance, depth, min_depth,
// radius, points) is in the model's own length unit (crash decks: mm); nothing is rescaled.
//
// Definitions (what crash contact checks):
// - Thickness of a shell corner: Shells::thickness[s][k] when finite (element override),
//   else Part::thickness. A shell's thickness t(s) is the mean of its distinct corners.
//   A node's thickness t(n) is the MAX over its live shells of their thickness at that
//   corner: conservative, so a node where a thick and a thin sheet meet never hides a
//   penetration the thicker one makes (crash tools take the node's largest shell, too).
// - A part without a thickness (Part::thickness not finite and > 0, and some live shell of
//   it without a complete finite element override) is listed in
//   PenetrationReport::parts_without_thickness and all its shells and nodes are skipped:
//   a thickness is never guessed.
// - Offsets: a shell with a finite Shells::offset[s] has its mid-surface moved by offset times
//   its unit normal (quads: cross product of the diagonals, LS-DYNA's normal; triangles: of
//   two edges). A checked node is moved by the mean of the offset vectors of its live shells
//   (shells without an offset count as zero), so a node of uniformly offset sheet sits on
//   its offset surface.
// - Quads are split into the triangles (0,1,3) and (2,3,1), as Embree and relax/distance do.
// - Node penetration: node n (part P) penetrates shell s (part Q) when Q != P (or
//   within_part), s does not use n, and dist(n, mid-surface of s) < (t(n) + t(s)) / 2;
//   depth = (t(n) + t(s)) / 2 - dist. A node belongs to every part whose live shells use
//   it; shells of any of them are "its own part". It is reported under its first checked
//   part (the part of its lowest-index live shell among the checked parts). One record per (node, shell part): the deepest
//   shell of that part (ties: the lowest shell index).
// - Edge-to-edge contact: a shell edge of P and one of Q (no shared node) whose
//   segment-segment distance is < (t(e_P) + t(e_Q)) / 2, with t(e) the largest thickness of
//   the shells using the edge. Rule against double counting: the pair is NOT reported when
//   it is explained by a node penetration at an end node, i.e. an end node of e_P is within
//   its node-penetration distance of a shell using e_Q, or (only when Q's nodes are checked
//   against P) an end node of e_Q is within it of a shell using e_P. What remains are the
//   crossing edges that no node sees (two strips edge over edge). One record per unordered
//   edge pair. An edge belongs to the part of its owner, the lowest-index shell using it.
// - Perforation: the mid-surfaces cross: an edge of one shell passes through the other shell
//   (its end points strictly on opposite sides of a triangle's plane and the crossing point
//   in the closed triangle), for both shells of a pair. One record per (edge, shell). The
//   nodes of the crossing edge and of the crossed shell, and both shells, are marked
//   (node_perforated, shell_perforated): the alerting region.
// - Within one part (within_part): also shells of the node's own part, except those that
//   touch the node's neighbourhood of `within_part_rings` shell rings (ring 1: the shells
//   using the node; ring k+1: the shells sharing a node with ring k); edges and perforations
//   likewise, from the edge's end nodes.
// - Edge contacts and perforations belong to an unordered part pair; when both (P, Q) and
//   (Q, P) are checked they are reported once, under the pair with the smaller part index
//   first.
//
// Threads: TBB, as the rest of core; limit with tbb::global_control or a task_arena. The
// result does not depend on the thread count (records are sorted).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/base/vec3.h"
#include "core/model/model.h"

namespace mw::contact {

// An index into Model::parts.
using PartIndex = TypedIndex<struct PartIndexTag>;

struct PenetrationOptions {
  std::vector<PartIndex> parts;     // whose nodes and edges are checked; empty = all parts
  std::vector<PartIndex> against;   // whose shells they are checked against; empty = all parts
  std::vector<PartIndex> excluded;  // never checked nor checked against (rigid walls, dummies)
  bool within_part = false;         // also between non-neighbouring shells of one part
  int within_part_rings = 2;        // shell rings round a node that within_part never counts (>= 1)
  double min_depth = 0;             // only depths above this are reported (length unit)
  bool edge_to_edge = true;         // also edge-to-edge contacts
  // Bound on edge contacts and on perforations each thread collects (memory stays bounded on
  // nonsense input such as a thickness larger than the model); beyond it `truncated` is set.
  std::size_t max_records = 10'000'000;
  // Work budget of the fast path: shell pairs handed to the exact tests. 0 = automatic,
  // 200 per usable shell plus 1e6 (real decks test ~10-30). Beyond it the check stops with
  // kInvalidArgument naming the likely cause (a thickness or length unit off by orders), so a
  // hostile deck never runs for hours.
  std::size_t max_candidate_pairs = 0;
};

// One penetrating node against the deepest shell of one part.
struct NodePenetration {
  NodeIndex node;
  ShellIndex shell;
  PartIndex node_part, shell_part;
  double depth = 0;     // (t(n) + t(s)) / 2 - distance, > 0
  double distance = 0;  // from the (offset) node to the (offset) mid-surface of the shell
  Vec3 closest;         // closest point on the shell's (offset) mid-surface
  // Unit vector from the closest point to the node: the way out. At distance ~0 (below 1e-12
  // of the threshold) the shell's normal, turned to the side the node's own shells' normal
  // points to (the +normal when that is undecided).
  Vec3 push;
};

struct EdgeContact {
  std::array<NodeIndex, 2> edge;        // the edge of the first part, node indices ascending
  std::array<NodeIndex, 2> other_edge;  // the edge of the second part
  ShellIndex shell, other_shell;        // each edge's owner: the lowest-index shell using it
  PartIndex part, other_part;
  double depth = 0;     // (t(e) + t(e')) / 2 - distance, > 0
  double distance = 0;  // segment-segment distance of the (offset) edges
  Vec3 point, other_point;  // closest points on each edge
};

struct Perforation {
  std::array<NodeIndex, 2> edge;  // the crossing edge, node indices ascending
  ShellIndex edge_shell;          // the edge's owner: the lowest-index shell using it
  ShellIndex shell;               // the shell it passes through
  PartIndex edge_part, shell_part;
  Vec3 point;  // where the edge crosses the shell's (offset) mid-surface
};

// Per ordered part pair (nodes of `part` against shells of `other_part`); pairs with nothing
// found are left out.
struct PartPairSummary {
  PartIndex part, other_part;
  std::size_t penetrating_nodes = 0;
  std::size_t edge_contacts = 0;
  std::size_t perforations = 0;
  double max_depth = 0;  // over node penetrations and edge contacts; 0 when none
  NodeIndex max_node;    // where: the node (an edge contact: its edge's first node)
  ShellIndex max_shell;  // and the shell it penetrates
  Label max_node_label = kNoLabel, max_shell_label = kNoLabel;
};

struct PenetrationReport {
  std::vector<NodePenetration> nodes;      // sorted by (node, shell part)
  std::vector<EdgeContact> edges;          // sorted by (edge, other edge)
  std::vector<Perforation> perforations;   // sorted by (edge, shell)
  std::vector<PartPairSummary> pairs;      // sorted by (part, other part)
  std::vector<PartIndex> parts_without_thickness;  // skipped; sorted
  // Suspicious input found up front, one line each, in part order: a part whose thickness is
  // larger than 10x its median edge length (the thickness or the length unit is probably wrong;
  // the check then tests many shell pairs per shell).
  std::vector<std::string> warnings;
  // Per model node: the largest depth of its node penetrations and of the edge contacts whose
  // edges (either side) end at it, 0 where none (float: a colour-map field).
  std::vector<float> node_depth;
  std::vector<std::uint8_t> node_perforated;   // per model node: 1 = in a perforated region
  std::vector<std::uint8_t> shell_perforated;  // per model shell: 1 = crosses or is crossed
  bool truncated = false;            // max_records was reached: edges/perforations incomplete
  std::size_t checked_nodes = 0;     // nodes of the checked parts
  std::size_t candidate_pairs = 0;   // shell pairs the narrow phase tested
  double build_seconds = 0;          // search structures (fast path; 0 for the reference)
  double check_seconds = 0;          // the queries and the result
};

// The check, fast path: a bounding-volume hierarchy per part (Embree user geometry, each
// shell's box grown by half its largest thickness), candidate shell pairs from a box query of
// each shell into the parts whose boxes meet its part's, TBB-parallel exact tests in double. Cost: the scenes, plus
// the shell pairs closer than their thicknesses (on nonsense input where a thickness dwarfs
// the mesh, every pair: quadratic, though memory stays bounded; the work budget
// max_candidate_pairs stops it with an error first). Errors: kInvalidArgument for a part index out of
// range or within_part_rings < 1, or the work budget exceeded; kInternal when Embree fails.
Result<PenetrationReport> check_penetrations(const Model& model, const PenetrationOptions& options);

// The same result by brute force over all shell pairs (a bounding-sphere reject, then the
// same exact tests): O(checked shells x target shells). The reference for tests and bench.
Result<PenetrationReport> check_penetrations_reference(const Model& model, const PenetrationOptions& options);

// Thicknesses as the check uses them (see above): per node (NaN for nodes of no live shell,
// or only of parts without thickness) and per shell (NaN when unknown).
struct Thicknesses {
  std::vector<double> node, shell;
  std::vector<PartIndex> parts_without_thickness;
};
Thicknesses shell_thicknesses(const Model& model);

// Signed distance from every node of `from_parts`' live shells to the surface of `to_parts`'
// live shells (plain mid-surfaces, no offsets), searched within `radius` (> 0): positive on
// the side the closest shell's normal points to. One value per model node: NaN for nodes not
// in `from_parts`; +radius when nothing of the target lies within radius (a node that the
// target's shells use itself measures 0). Embree point queries over a scene of the target
// shells only (relax::SurfaceDistance over a subset), TBB-parallel. Errors: kInvalidArgument
// (part out of range, radius not finite > 0), kInternal (Embree).
Result<std::vector<float>> part_distance(const Model& model, std::span<const PartIndex> from_parts,
                                         std::span<const PartIndex> to_parts, double radius);

}  // namespace mw::contact
