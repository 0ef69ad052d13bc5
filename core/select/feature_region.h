// Feature regions (issue #14, "Feature region"): from a clicked shell, the smooth patch around
// it, grown across shared edges that are not feature edges. An edge stops the growth when it is
// a free border (one shell), a non-manifold edge (three or more shells), a part border (two
// shells of different parts, when FeatureParams::part_borders) or a crease: the two shells'
// normals differ by more than the crease angle *and* the paper's "in line" rule confirms it
// (section 4.2; core/features/features.h): a neighbouring edge continuing it within
// in_line_turn_deg is a candidate too, or both its ends lie on topological borders. The rule is
// what keeps noise in the normals from cutting a region: a single sharp edge made by a badly
// placed node is not a border.
//
// The crease test is evaluated lazily on the edges the growth reaches, so there is no
// whole-model feature pass and the angle may change per call: the cost is about the region's
// size (plus one bit per model shell and per model node for the marks). The result is the same
// as a full detect_features() pass followed by a flood fill (feature_region_from_features,
// the brute-force twin that tests and the benchmark compare with).
//
// The expression language names a region `feature:N`, where N is the deck label of the clicked
// shell: "feature:1234" = the nodes of the feature region grown from shell 1234 with the
// caller's FeatureParams (the document's current ones). The name is stable for the deck's
// lifetime and reads the same in the editor, a script and the command line.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/features/features.h"
#include "core/model/model.h"
#include "core/topology/topology.h"

namespace mw::select {

struct FeatureRegion {
  std::vector<ShellIndex> shells;  // the region, sorted ascending; the seed is one of them
  std::vector<NodeIndex> nodes;    // every corner node of those shells, sorted, unique
  // The edges that stopped the growth: every topology edge of a region shell that may not be
  // crossed (free borders included), sorted and unique. This includes a crease that ends
  // inside the region (region shells on both sides, reached around its end).
  std::vector<std::uint32_t> border_edges;
  // Per border edge: its features::FeatureEdge bits, equal to detect_features()' edge_bits for
  // that edge with the same params (kEdgeCrease comes with kEdgeCreaseCandidate).
  std::vector<std::uint8_t> border_bits;
};

// Grows the feature region of `seed` with `params` (crease_angle_deg, in_line_turn_deg,
// part_borders; the corner angle does not matter here). `topo` must be built from `model`'s
// current topology; positions are read as they are now. A seed out of range or deleted, or a
// topology of another shell count (stale), gives an empty region. Single-threaded, reads the model only: safe to call from several threads.
FeatureRegion feature_region(const Model& model, const Topology& topo, ShellIndex seed,
                             const features::FeatureParams& params);

// The same region from a full feature pass `f` = detect_features(model, topo, params): a flood
// fill across edges without feature bits. The brute-force twin of feature_region(), and the
// cheaper call when such a pass exists already at the wanted params.
FeatureRegion feature_region_from_features(const Model& model, const Topology& topo, const features::Features& f,
                                           ShellIndex seed);

// The region's nodes only (sorted), what a selection source needs.
std::vector<NodeIndex> feature_region_nodes(const Model& model, const Topology& topo, ShellIndex seed,
                                            const features::FeatureParams& params);

// "feature:N" -> N (the clicked shell's label); nullopt when `name` is not of that form
// (case-insensitive prefix, N decimal digits only, at most 18 of them).
std::optional<Label> parse_feature_region_name(std::string_view name);

// Resolves the expression name "feature:N" to a node mask (one byte per node, 1 = in the
// region), for select::Sources. Errors: kParse when `name` is not "feature:N", kReference when
// no live shell has label N (finding it is a scan of the shell labels).
Result<std::vector<std::uint8_t>> feature_region_node_mask(const Model& model, const Topology& topo,
                                                           std::string_view name,
                                                           const features::FeatureParams& params);

// The same as a select::NameResolver step (selection.h): std::nullopt when `name` is not of the
// form "feature:N" (another resolver may know it), else the mask or the kReference error.
// A Sources::resolve can try it first: [&](std::string_view n) { return
// resolve_feature_region_name(model, topo, n, params); }.
Result<std::optional<std::vector<std::uint8_t>>> resolve_feature_region_name(const Model& model, const Topology& topo,
                                                                            std::string_view name,
                                                                            const features::FeatureParams& params);

}  // namespace mw::select
