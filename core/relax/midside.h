// Mid-side nodes of second-order shells (CQUAD8 / CTRIA6, Abaqus S8R / S6) follow their edges
// after relaxation. The springs, the projection and the guard move corners only (mid-side nodes
// are no corners, so the topology does not see them); left where they were, a mid-side node
// ends up to half an edge away from its moved edge and the element is corrupted.
#pragma once

#include <cstddef>

#include "core/model/model.h"
#include "core/relax/relax.h"

namespace mw::relax {

// Adds to `result` (corner moves of relax() on `model`, ascending) the new position of every
// mid-side node on an edge with a moved corner, keeping `result.nodes` ascending. The node keeps
// its offset from the edge's midpoint in a frame that follows the edge (its direction, the
// shell's normal and their cross product): along the edge and across it in the surface scaled by
// the edge's length change, along the normal by its square, which keeps the edge's curvature
// (a circular arc's sagitta over its chord squared). A mid-side node shared by two shells is placed
// once (from the first shell in index order); one whose corners did not move, a locked node
// (kNodeLocked), one that params.movable excludes (unselected, or of a rigid part), a node of
// another element when params.features.fix_other_element_nodes, and a node that is also some
// shell's corner (relax() moved or held it) stay as they are. Returns the number placed.
std::size_t place_midside_nodes(const Model& model, const RelaxParams& params, RelaxResult& result);

// After corners were taken out of a result again (cmd_relax puts back the corners of shells that
// the deck's field-width rounding made fail): drops the result's mid-side nodes and places them
// anew for the corners that remain moved, so none is left at an edge that went back. Returns the
// number placed.
std::size_t refresh_midside_nodes(const Model& model, const RelaxParams& params, RelaxResult& result);

}  // namespace mw::relax
