// Feature lines and corners of a shell mesh (paper, section 4.2): free boundaries, part
// borders, non-manifold edges and visible edges (creases) found with the crease angle and the
// "in line" neighbour rule. Nodes where two or more feature lines meet, where a line ends or
// where it turns sharply are corners. Relaxation, the renderer and selection (feature regions)
// share them.
#pragma once

#include <cstdint>
#include <vector>

#include "core/base/vec3.h"
#include "core/model/model.h"
#include "core/topology/topology.h"

namespace mw::features {

// How feature lines and corners are found (paper, section 4.2: crease angle with the "in line"
// neighbour rule; borders are feature lines; where lines meet, corners).
struct FeatureParams {
  // An edge is a crease candidate when the normals of its two shells differ by more than this.
  // 15 degrees: crash parts carry kinks and character lines from about 15-20 degrees (the
  // generated rail's kink is 20), while a smooth surface meshed at 5 mm turns by less unless
  // its radius is under ~19 mm, i.e. a fillet, whose element rows then stay rows.
  double crease_angle_deg = 15.0;
  // A crease candidate is a visible edge only if a neighbouring edge that continues it within
  // this turn angle is a candidate too (the paper's "in line" check).
  double in_line_turn_deg = 60.0;
  // A feature-line node whose two feature edges turn by more than this is a corner (fixed).
  // 45 degrees pins holes of eight or fewer segments; finer holes slide along their curve.
  double corner_angle_deg = 45.0;
  bool part_borders = true;             // edges between shells of different parts are feature lines
  bool fix_other_element_nodes = true;  // nodes of beams, springs, solids, welds never move
};

enum class NodeKind : std::uint8_t {
  kUnused,   // no shell uses the node
  kSurface,  // inside a smooth sheet: stays on the interpolated surface
  kLine,     // on exactly one feature line: stays on its curve
  kCorner,   // lines meet, end or turn sharply: never moves
};

// Why an edge is a feature line (bits).
enum FeatureEdge : std::uint8_t {
  kEdgeBoundary = 1u << 0,     // one shell (free edge)
  kEdgeNonManifold = 1u << 1,  // three or more shells
  kEdgePartBorder = 1u << 2,   // two shells of different parts
  kEdgeCrease = 1u << 3,       // visible edge: crease angle exceeded, confirmed in line
  kEdgeCreaseCandidate = 1u << 4,  // crease angle exceeded (feature only with kEdgeCrease)
};

struct Features {
  std::vector<std::uint8_t> edge_bits;  // per topology edge: FeatureEdge bits
  std::vector<NodeKind> kind;           // per node
  Csr line_neighbours;                  // per node: other ends of its feature edges (sorted)
  std::size_t feature_edges = 0;        // edges with a feature bit other than the candidate bit
  std::size_t corners = 0;
  std::size_t line_nodes = 0;
};

// Unit normal of shell `s` from the positions (x, y, z): for a quad the cross product of the
// diagonals, for a triangle of two edges; zero for a degenerate shell.
Vec3 shell_normal(const Model& model, std::span<const double> x, std::span<const double> y,
                  std::span<const double> z, std::size_t s);

// cos(crease_angle_deg) and cos(in_line_turn_deg), computed as detect_features computes them
// (lazy callers that compare with a full pass must use the same cosines).
double crease_cosine(const FeatureParams& params);
double in_line_cosine(const FeatureParams& params);

// The crease-candidate test of one topology edge alone, the arithmetic of detect_features'
// first pass (a lazy caller gets its answer bit for bit): the edge has exactly two shells,
// both normals are non-zero and, compared as if both shells ran the same way round, their dot
// product is below `cos_crease` (crease_cosine()). `topo` must be built from the model.
bool is_crease_candidate(const Model& model, const Topology& topo, std::size_t edge, double cos_crease);
// The same test with the normals of the edge's two shells given (shell_normal() of
// edge_shells.row(edge)[0] and [1], in that order), for callers that have them already.
bool is_crease_candidate(const Model& model, const Topology& topo, std::size_t edge, double cos_crease,
                         const Vec3& normal0, const Vec3& normal1);

// Finds the features of `model`'s shells at their current positions. `topo` must be built
// from the model. TBB-parallel per edge and node; deterministic.
Features detect_features(const Model& model, const Topology& topo, const FeatureParams& params);

}  // namespace mw::features
