// A prepared grab (issue #15): the selection's region, its held border and the geodesic
// distances from the grab and from the border, computed once when the user grabs the surface
// and reused by every drag step (weights.h for how they become weights, motion.h for the
// motions). Distances come from geodesic::RegionDistance (fast marching on the region).
//
// Region: the live shells all of whose corners are selected, and their nodes (mid-side nodes
// included). Selected nodes of no such shell (a lone node, a row without its shells) do not
// move. Held nodes (d_border = 0, weight 0): the nodes of the region's boundary edges, less the
// edges on the part's free boundary when free ends are on; and every region node that must not
// move (`fixed`: locked nodes, nodes of rigid parts).
//
// Free ends (free_end()): the held border is split into its connected components B_k (held
// nodes joined by region edges; at most 8, the smallest merged into the 8th). The full-motion
// set F holds the nodes of the grab's part that are, for every k, at least as far from B_k as
// the grab is (within a quarter of the mean edge, for irregular meshes); d_F is the geodesic
// distance from F, and the weights use it in place of d_origin (weights.h). Cost: one more
// march for d_F, plus one per component when there are two or more (run in parallel).
//
// Units: deck length unit. A prepared grab refers to nothing: it copies what it needs.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/base/vec3.h"
#include "core/model/model.h"
#include "core/topology/topology.h"

namespace mw::deform {

// Where the weights are measured from.
struct GrabSpec {
  std::span<const std::uint8_t> selection = {};  // one byte per model node, non-zero = selected
  std::span<const std::uint8_t> fixed = {};      // one byte per model node, non-zero = never moves; may be empty
  // The grab: the node the user grabbed (translate, normal, slide), or for a rotation the
  // nodes along the axis (axis_sources()). Region nodes, not fixed.
  std::vector<NodeIndex> origin = {};
  bool free_ends = true;
};

// Prepared distances of one grab.
class PreparedGrab {
 public:
  // Builds the region, the held border and both distance fields. Errors (kInvalidArgument):
  // masks of the wrong size, no region shell in the selection ("the selection holds no whole
  // shell"), an origin node outside the region, fixed, or on the held border ("nothing would
  // move"), an empty origin. The model's current positions are used.
  static Result<PreparedGrab> prepare(const Model& model, const Topology& topo, const GrabSpec& spec);

  // Region nodes, ascending, and per region node (same order):
  std::span<const NodeIndex> nodes() const { return nodes_; }
  std::span<const double> d_origin() const { return d_origin_; }  // +inf: unreachable from the origin
  std::span<const double> d_border() const { return d_border_; }  // 0: held; +inf: no held node reachable
  std::span<const std::uint8_t> held() const { return held_; }    // 1: never moves
  // The smallest d_border over the origin nodes (> 0; +inf with no held node).
  double d_grab() const { return d_grab_; }
  // Whether the free-end rule applies: free ends on, and a boundary edge of the region that
  // d_origin reaches lies on the part's free boundary.
  bool free_end() const { return free_end_; }
  // The distance equation (1) takes in place of d_origin (weights.h): with free_end() d_F, the
  // distance from the full-motion set F (0 on F, +inf outside the grab's part), else d_origin.
  std::span<const double> d_weight() const { return free_end_ ? std::span<const double>(d_full_) : d_origin(); }
  bool free_ends_requested() const { return free_ends_; }
  // The origin nodes and their mean position (the grab point), and the area-weighted unit
  // normal of the region shells around the origin (current positions; zero when degenerate).
  std::span<const NodeIndex> origin() const { return origin_; }
  Vec3 grab_point() const { return grab_point_; }
  Vec3 grab_normal() const { return grab_normal_; }
  // Per region node: the area-weighted unit normal of the region shells around it.
  std::span<const Vec3> normals() const { return normals_; }
  // Per region node: the position at prepare time.
  std::span<const Vec3> positions() const { return positions_; }
  // Region shells (ascending) and every live shell that uses a region node that may move (the
  // shells whose quality a drag can change), ascending.
  std::span<const std::uint32_t> affected_shells() const { return affected_shells_; }
  // The mean edge length of the region shells (deck unit).
  double mean_edge() const { return mean_edge_; }
  // Counts for messages.
  std::size_t held_count() const;
  std::size_t free_boundary_edges() const { return free_boundary_edges_; }
  std::size_t selected_outside_region() const { return selected_outside_; }
  // Model::versions().positions and .topology at prepare time.
  std::uint64_t positions_version() const { return positions_version_; }
  std::uint64_t topology_version() const { return topology_version_; }

 private:
  std::vector<NodeIndex> nodes_, origin_;
  std::vector<double> d_origin_, d_border_, d_full_;
  std::vector<std::uint8_t> held_;
  std::vector<Vec3> normals_, positions_;
  std::vector<std::uint32_t> affected_shells_;
  Vec3 grab_point_, grab_normal_;
  double d_grab_ = 0.0, mean_edge_ = 0.0;
  bool free_end_ = false, free_ends_ = true;
  std::size_t free_boundary_edges_ = 0, selected_outside_ = 0;
  std::uint64_t positions_version_ = 0, topology_version_ = 0;
};

// The rotation's origin: the selected nodes (non-zero in `selection`, shell nodes) within half a
// mean edge length (`mean_edge`, deck unit) of the nearest one to the axis line through
// `point` along `direction` (non-zero): the row the axis runs along. Never empty when a
// selected shell node exists; ascending.
std::vector<NodeIndex> axis_sources(const Model& model, const Topology& topo, std::span<const std::uint8_t> selection,
                                    std::span<const std::uint8_t> fixed, const Vec3& point, const Vec3& direction,
                                    double mean_edge);

// Mean corner edge length of the live shells all of whose corners are selected (deck unit);
// 0 when there is none.
double mean_selected_edge(const Model& model, const Topology& topo, std::span<const std::uint8_t> selection);

}  // namespace mw::deform
