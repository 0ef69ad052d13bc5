// Tolerances of the relaxation tests, each with its reason (kept beside the tests until the
// shared tests/support/tolerances.h takes them).
#pragma once

#include <cstddef>

namespace mw::test {

// A relaxed noisy plane reaches the regular grid within this (model units, edge 1): the
// iteration stops when steps fall below 1e-7, so nodes sit within ~1e-5 of equilibrium.
inline constexpr double kGridTol = 1e-4;
// Issue #4: after relaxing a perturbed cylinder R = 50 mm meshed at 5 mm, every node stays
// within 0.01 mm of the true cylinder (the facets sag 0.0625 mm there).
inline constexpr double kCylinderTol = 0.01;
// What the quadric patches achieve there (measured 2.5e-4 mm, end circles 1e-4 mm), with a
// margin of 4: a regression toward facet projection (0.06 mm) fails it by a factor of 60.
inline constexpr double kCylinderPatchTol = 0.001;
// Resting nodes (RelaxParams::rest_fraction) change the result by far less than an edge: on an
// 80 x 8 strip of unit edges, noisy near one end and relaxed to 1e-4, every node lands within
// this of the run without resting (measured 1.7e-4: resting regions stop where the other run
// still creeps by less than the rest tolerance per step).
inline constexpr double kRestTol = 1e-3;
// Feature nodes stay within this of their original curves (issue #4: 0.01 mm).
inline constexpr double kFeatureTol = 0.01;

// The hat section with noise of up to 0.3 of an element along its creases: the directional rest
// lengths leave at most this fraction of an element of it (measured 0.066 mm = 0.013 of the
// 5 mm element), the paper's none.
inline constexpr double kHatDirectionalGridTol = 0.03;
// Relaxing a good real mesh without noise (car6_crash.k, the bumper beam): no node ends
// further from where it was than RelaxParams::move_cap (0.5) of its mean edge; the margin
// covers the projection back onto the surface after the cap (measured 0.500 on car6_crash.k, 0.25 on the bumper beam).
inline constexpr double kCleanMoveFraction = 0.51;
// The same with the spring model alone (no cap, no polish, no guard): the directional rest
// lengths fail a few more shells (measured: car6_crash.k 28 of 1534, the bumper beam 0), the
// paper's average rest length failed 184 more of car6_crash.k; the safeguards take them to 0.
inline constexpr std::size_t kCleanNewFailuresSpringsOnly = 32;

}  // namespace mw::test
