// relax_edit: relax() over the document's derived data, its result as a MoveNodes edit.
#include "core/edit/relax_operation.h"

#include <string>

#include "core/relax/surface.h"

namespace mw::edit {

namespace {

bool same_features(const features::FeatureParams& a, const features::FeatureParams& b) {
  return a.crease_angle_deg == b.crease_angle_deg && a.in_line_turn_deg == b.in_line_turn_deg &&
         a.corner_angle_deg == b.corner_angle_deg && a.part_borders == b.part_borders &&
         a.fix_other_element_nodes == b.fix_other_element_nodes;
}

}  // namespace

Result<Edit> relax_edit(Document& doc, const relax::RelaxParams& params, const relax::RelaxControl& control,
                        relax::RelaxStats* stats) {
  const Topology& topo = doc.topology();
  relax::PreparedSurface prepared;
  // The document's surface is kept from the positions as opened only when it is asked to;
  // otherwise relax fits one from the current positions itself, as the relax command does.
  if (doc.options().keep_original_surface && same_features(params.features, doc.feature_params())) {
    prepared.features = &doc.features();
    prepared.surface = &doc.original_surface();
  }
  Result<relax::RelaxResult> r = relax::relax(doc.model(), topo, params, control, prepared);
  if (!r) return r.take_error();
  if (stats) *stats = r->stats;
  std::vector<NodeIndex> nodes;
  nodes.reserve(r->nodes.size());
  for (std::uint32_t i : r->nodes) nodes.push_back(NodeIndex(i));
  return move_nodes_edit(doc, nodes, r->x, r->y, r->z, "relax");
}

}  // namespace mw::edit
