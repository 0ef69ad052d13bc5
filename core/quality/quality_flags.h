// The quality bits per shell element that the renderer's glyphs are made from: one bit per
// criterion in the failure and warning masks, the element status, and the shape bits (which
// diagonal bends most, degenerate). Self-contained on purpose (only <cstdint>) so the engine can
// include it without the rest of core/quality; the numbers are part of the contract, keep them.
#pragma once

#include <cstdint>

namespace mw::quality {

// One bit per element criterion (bit index = enum value). Stable: the renderer and saved
// sessions use these numbers, so new criteria go at the end.
enum class Criterion : std::uint8_t {
  kWarpage = 0,             // warpage angle, HyperMesh convention (degrees)
  kAspectRatio = 1,         // longest / shortest edge
  kQuadMinAngle = 2,        // smallest interior angle of a quad (degrees)
  kQuadMaxAngle = 3,        // largest interior angle of a quad (degrees)
  kTriaMinAngle = 4,        // smallest interior angle of a triangle (degrees)
  kTriaMaxAngle = 5,        // largest interior angle of a triangle (degrees)
  kSkew = 6,                // skew angle, HyperMesh convention (degrees)
  kJacobian = 7,            // min / max isoparametric Jacobian determinant
  kTaper = 8,               // Verdict taper
  kMinEdgeLength = 9,       // shortest edge (model length unit)
  kTimeStep = 10,           // explicit time step of the shell (s)
  kTriangleCluster = 11,    // triangle with too many triangle edge neighbours
  kOrientation = 12,        // normal inconsistent with an edge neighbour
  kDegenerate = 13,         // zero-length edge, coincident or collinear nodes
  kVerdictAspectRatio = 14,
  kVerdictScaledJacobian = 15,
  kVerdictWarpage = 16,
  kVerdictSkew = 17,
  kMidsideOffset = 18,      // second-order shells: mid-side node off its edge's midpoint
  kCount = 19,
};
inline constexpr int kCriterionCount = static_cast<int>(Criterion::kCount);
static_assert(kCriterionCount <= 32, "criteria must fit the uint32 masks");

// Bit of `c` in a failure or warning mask.
constexpr std::uint32_t criterion_bit(Criterion c) { return 1u << static_cast<unsigned>(c); }

// Element status: the worst level of any criterion it violates.
enum class ElementStatus : std::uint8_t { kOk = 0, kWarning = 1, kFailure = 2 };

// Shape bits written by the metric kernel, one byte per shell.
inline constexpr std::uint8_t kShapeWarpDiagonal13 = 1u << 0;  // the quad bends most about the
                                                               // diagonal of corners 1-3 (0-based);
                                                               // clear: about corners 0-2
inline constexpr std::uint8_t kShapeDegenerate = 1u << 1;      // metrics hold defined fallbacks
inline constexpr std::uint8_t kShapeTriangle = 1u << 2;        // nodes[3] == nodes[2]

}  // namespace mw::quality
