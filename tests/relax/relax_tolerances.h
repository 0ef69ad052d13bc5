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
// The perturbed cylinder comes to rest: measured 172, 187 and 188 iterations for move caps 0.5,
// 0.6 and none, against 1621, 3010 and no convergence in 2000 while it turned about its axis.
inline constexpr int kCylinderRestIterations = 400;
// ...and barely turns: a mean move along the circumference of 0.002, -0.009 and -0.010 mm,
// against -0.54, -1.05 and -1.49 mm while it turned.
inline constexpr double kCylinderTurnTol = 0.05;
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
// further from where it was than RelaxParams::move_cap (0.5) of its mean edge times
// RelaxParams::polish_cap (1.2), the room the quality polish has beyond the springs' cap; the
// margin covers the projection back onto the surface after the cap (measured 0.5996 on
// car6_crash.k, where the polish moves a few nodes past the springs' 0.5; 0.25 on the bumper beam).
inline constexpr double kCleanMoveFraction = 0.61;
// The same with RelaxParams::polish_cap = 1: the springs' cap of 0.5 is then a hard limit for
// every node (measured 0.5 on car6_crash.k), so a regression that let the springs or the
// polish past it fails here.
inline constexpr double kCleanSpringCapFraction = 0.51;
// The same with the spring model alone (no cap, no polish, no guard): the directional rest
// lengths fail a few more shells (measured: car6_crash.k 36 of 1534 with one blend weight per
// spring, 28 with per-node weights, which turned closed parts; the bumper beam 0), the paper's
// average rest length failed 184 more of car6_crash.k; the safeguards take them to 0.
inline constexpr std::size_t kCleanNewFailuresSpringsOnly = 40;

}  // namespace mw::test
