// Geodesic distances over a region of the shell surface, for the deformation weights of the
// paper's equation (1) (Bidmon, Rose, Ertl, IMR 2013, section 3): w = d_border / (d_origin +
// d_border), with d_origin the distance from the grab point and d_border the distance from the
// selection's border, both measured over the surface.
//
// Method: fast marching with source tracking on a triangulation of the region (quads split
// along their shorter diagonal, second-order shells through their mid-side nodes). Each node
// carries the position of its (virtual) source, unfolded, in its own tangent frame, and the
// distance travelled before that source (a source's start distance, or the distance to a node
// where the path bends). When the later of the two ends of a triangle edge is marched, the
// straight line from either end's source (turned into the triangle's plane) to the opposite
// corner gives that corner its distance where the line enters the triangle through the edge;
// the edge path is offered always, and where it wins, the node it comes from becomes the new
// virtual source (the path bends round it: a hole's rim, a re-entrant corner of the region).
// A line that runs much shorter to the edge's far end than that end's own distance crosses an
// obstacle and is not used. The march is label-correcting (a node whose distance drops later is
// marched again), which covers obtuse triangles.
//
// Accuracy (tests/geodesic, 5 mm meshes): exact up to rounding on the plane (also jittered:
// 5e-5) and within 5e-4 on the cylinder (the chords of the meshed tube) for quads and
// triangles; second-order meshes are not developable between their mid-side nodes: 0.4 % on
// the cylinder; a cone frustum within 1.4e-4 of its unrolling; a sphere patch (R 100 mm) within
// 0.06 % of great circles; a saddle (radii 150 mm) within 0.6 % of a converged fine-grid
// reference; a 90-degree fold with one side's shells flipped exact (orientation comes from the
// topology). Known limits: at a T-joint (three sheets on an edge) a node's one tangent frame
// cannot unfold the web from both sides: 2 %; the slack that absorbs unfolding drift on curved
// meshes lets a line cut past an obstacle by a little (a wing box deck: up to 0.09 % below the
// straight chord). Speed: bench/geodesic.
//
// Units: the model's length unit (deck unit; crash decks mm). Thread safety: a built
// RegionDistance is immutable; distances() may run on many threads at once.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/base/vec3.h"
#include "core/model/model.h"
#include "core/topology/topology.h"

namespace mw::geodesic {

// Distances over the surface of a region of the mesh (deck length unit), for the deformation
// weights of the paper's equation (1): prepared once per selection, reused between drags.
class RegionDistance {
 public:
  // The region: the live shells all of whose corner nodes are non-zero in `region_nodes` (one byte
  // per model node), triangulated for the computation only (quads split; second-order shells
  // through their mid-side nodes so those get distances too). Across part borders only where
  // parts share nodes (that is automatic on shared nodes). kInvalidArgument: wrong mask size, or
  // `topo` not built from this model's shells. The model is copied from (positions at build
  // time): the result does not refer to `model` or `topo` afterwards.
  static Result<RegionDistance> build(const Model& model, const Topology& topo,
                                      std::span<const std::uint8_t> region_nodes);

  // The region's nodes (nodes of at least one region shell), ascending.
  std::span<const NodeIndex> nodes() const { return nodes_; }
  // Position of a model node in nodes(); kNoIndex when it is not in the region.
  std::uint32_t local_index(NodeIndex node) const;

  // Distance from the nearest source (region nodes, each with a start distance >= 0, default 0)
  // to every node of nodes(), in that order; +infinity where no path in the region leads.
  // `start` is empty or has one entry per source; a node given twice keeps its smallest start.
  // kInvalidArgument: a source outside the region, a negative or non-finite start, or a start
  // span of another size than `sources`.
  Result<std::vector<double>> distances(std::span<const NodeIndex> sources,
                                        std::span<const double> start = {}) const;

  // Reference: shortest paths along the edges of the same triangulation (Dijkstra), same
  // arguments, errors and output. Graph distances overestimate the geodesic (up to ~8 % on a
  // structured quad mesh, whatever the element size); benchmarks and tests compare against it.
  Result<std::vector<double>> edge_graph_distances(std::span<const NodeIndex> sources,
                                                   std::span<const double> start = {}) const;

  // Region boundary edges (edges of exactly one region shell), as node pairs, and for each
  // whether it is also a free edge of the whole model (one live shell in the model): the
  // deformation holds the selection's border but not its free ends (paper section 3).
  // Corner edges of the shells (a second-order edge is its two corners), in the order of the
  // shells, a -> b as the shell runs; `mid` is the edge's mid-side node on a second-order shell
  // (invalid otherwise), so that a held border holds its mid-side nodes too.
  struct BoundaryEdge {
    NodeIndex a, b;
    bool model_free;
    NodeIndex mid = {};
  };
  std::span<const BoundaryEdge> boundary_edges() const { return boundary_; }

  // Number of region shells and of the triangles they were split into.
  std::size_t shell_count() const { return shell_count_; }
  std::size_t triangle_count() const { return tris_.size(); }

 private:
  RegionDistance() = default;
  Status check_sources(std::span<const NodeIndex> sources, std::span<const double> start) const;

  std::vector<NodeIndex> nodes_;                 // region nodes, ascending
  std::vector<std::array<std::uint32_t, 3>> tris_;  // local node indices
  // Each triangle in its own plane: corners (0, 0), (x1, 0), (x2, y2) (x1 = 0: a sliver, edge
  // paths only), edge lengths (edge k joins corner k and k + 1), and per corner the map from
  // that node's tangent frame into this frame: the minimal rotation taking the node's normal to
  // the triangle's, as (cos, sin) of the in-plane angle, mirrored where the triangle faces the
  // other way (mirror[k]; one byte each, as the nodes' frames are built in parallel).
  struct Frame {
    double x1 = 0, x2 = 0, y2 = 0;
    std::array<double, 3> len{};
    std::array<double, 3> cs{}, sn{};
    std::array<std::uint8_t, 3> mirror{};
    std::uint8_t obtuse = 0;  // bit k: the angle at corner k exceeds 90 degrees
  };
  std::vector<Frame> frames_;
  std::vector<std::uint32_t> fan_begin_;         // local node -> triangles (CSR offsets)
  std::vector<std::uint32_t> fan_;               // triangle indices
  std::vector<std::uint8_t> fan_slot_;           // the node's corner in each (0, 1, 2)
  std::vector<BoundaryEdge> boundary_;
  std::size_t shell_count_ = 0;
};

}  // namespace mw::geodesic
