// Tolerances of the feature tests, each with its reason.
#pragma once

namespace mw::test {

// The generator places the nodes of a flat face on the plane up to rounding of a few
// operations on millimetre coordinates of a few hundred: far below this (mm).
inline constexpr double kOnPlaneTol = 1e-9;
// Shells of one flat generated face have equal unit normals up to rounding (dot product).
inline constexpr double kCoplanarDotTol = 1e-9;

}  // namespace mw::test
