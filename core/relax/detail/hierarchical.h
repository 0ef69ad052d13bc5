// Hierarchical relaxation (paper, section 4.2): rings of nodes around a seed, each ring moved
// toward its spring equilibrium after the ring inside it, until no node of a new ring moves
// further than the threshold; later iterations restart only from nodes that moved and whose
// neighbours moved. Internal to core/relax.
#pragma once

#include "core/quality/criteria.h"

#include <cstdint>

#include "core/relax/relax.h"
#include "core/relax/detail/springs.h"

namespace mw::relax {

// Active index of a node of the worst shell among the shells touching active nodes: worst by
// the quality module's crash-preset status, then failed criteria, then the smaller of corner
// sine and edge ratio; the node at its worst corner. kNoIndex when nothing is active.
std::uint32_t worst_element_seed(const Model& model, const Topology& topo, const SpringSystem& sys,
                                 const Buffers& b,
                                 const quality::Criteria* criteria = nullptr);

// Runs the ring iterations from active node `seed`; fills iterations, node_updates,
// inversions_prevented, converged, cancelled and last_max_move of `stats`.
void run_hierarchical(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const RelaxParams& params,
                      std::uint32_t seed, const RelaxControl& control, RelaxStats& stats);

}  // namespace mw::relax
