// Rigid parts: parts a crash solver treats as rigid bodies (LS-DYNA *MAT_RIGID / *MAT_020).
// Relaxing or deforming them changes a certified or deliberately simple geometry (a platen, a
// rigid wall, a dummy's rigid segments) for nothing the solver would use, so operations lock
// their nodes by default and say so.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/model/model.h"

namespace mw {

// Why part p is rigid ("*MAT_RIGID (material 8)"), or empty when it is not (as far as the deck
// says: its material's keyword is read; Radioss rigid bodies and Abaqus *RIGID BODY are not
// read yet).
std::string rigid_reason(const Model& model, std::uint32_t part);

// Per part: 1 when rigid_reason() is not empty.
std::vector<std::uint8_t> rigid_parts(const Model& model);

// Per node: 1 when a shell of a rigid part uses it (a node shared with a deformable part is
// locked too: moving it would move the rigid part's surface).
std::vector<std::uint8_t> rigid_nodes(const Model& model, const std::vector<std::uint8_t>& rigid_part_mask);

}  // namespace mw
