// Rigid parts and bodies: what a crash solver treats as rigid. Parts by material (LS-DYNA
// *MAT_RIGID / *MAT_020, Radioss /MAT/RIGID = /MAT/LAW13) and node sets the deck makes one rigid
// body (Model::rigid_bodies: Radioss /RBODY, Abaqus *RIGID BODY). Relaxing or deforming them
// changes a certified or deliberately simple geometry (a platen, a rigid wall, a dummy's rigid
// segments) for nothing the solver would use, so operations lock their nodes by default and say
// so. Nastran RBE2 regions are constraints between nodes, not parts: they are not locked.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/model/model.h"

namespace mw {

// Why part p is rigid, or empty when it is not: its material ("*MAT_RIGID (material 8)",
// "/MAT/RIGID (material 3)"), else the rigid body holding every node of its shells
// ("in rigid body /RBODY 15000000 \"H305_RBODY_RG_NECK_SUP\""). O(shells of the model).
std::string rigid_reason(const Model& model, std::uint32_t part);

// rigid_reason() of every part at once (O(shells + rigid body nodes)).
std::vector<std::string> rigid_reasons(const Model& model);

// Per part: 1 when rigid_reason() is not empty. O(shells + rigid body nodes).
std::vector<std::uint8_t> rigid_parts(const Model& model);

// Per node: 1 when a shell of a rigid part or a rigid body uses it (a node shared with a
// deformable part is locked too: moving it would move the rigid part's surface).
std::vector<std::uint8_t> rigid_nodes(const Model& model, const std::vector<std::uint8_t>& rigid_part_mask);

// Per node: 1 unless a rigid part or body holds it (rigid_nodes of rigid_parts), the movable
// mask relax gets by default in the command line and the editor; `locked_count` (may be null)
// receives the number of nodes held.
std::vector<std::uint8_t> nodes_outside_rigid(const Model& model, std::size_t* locked_count);

// Per node: the index of the first rigid body holding it, or kNoIndex.
std::vector<std::uint32_t> rigid_body_of_nodes(const Model& model);

}  // namespace mw
