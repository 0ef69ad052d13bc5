// Every numeric tolerance the tests use, in one place, with its reason.
#pragma once

namespace mw::test {

// Coordinates written by an exporter read back within this relative error (17 significant
// digits are written where the field allows; fixed 8-column Nastran fields keep fewer).
inline constexpr double kExportRelTol = 1e-12;
// 8-column fields keep about 5-7 significant digits.
inline constexpr double kSmallFieldRelTol = 1e-5;

// Geodesic distances (tests/geodesic): the "within 1 % of the exact geodesic" (relative
// error at nodes two element lengths or more from the sources, absolute error nearer, within 1 %
// of two element lengths).
inline constexpr double kGeodesicRelTol = 0.01;
// Three sheets on one edge (a T-joint): each node keeps one tangent frame, which cannot hold a
// web's unfolding from both sides of the plate it stands on; measured 2.1 % (tests/geodesic).
inline constexpr double kGeodesicJointTol = 0.03;
// Geodesics never run shorter than the straight chord; the march's slack for unfolding drift
// (kUndercut in core/geodesic) lets a line cut past an obstacle by up to 0.09 % below the chord
// on the wing box of dummy_wing_metallic.bdf (ribs and spars on the skins; 2e-6 without slack).
inline constexpr double kGeodesicChordSlack = 2e-3;

// Deformations (tests/deform): a rigid motion keeps pairwise distances to this (deck unit, the
// issue's 1e-9 for a rotation of a fully free selection).
inline constexpr double kRigidDistanceTol = 1e-9;

}  // namespace mw::test
