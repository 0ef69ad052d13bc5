// The deformation weights (core/deform/weights.h) against values worked out by hand: equation
// (1), the free-end rule, the one-directional variant, every basis, the plateau, the damping.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/deform/weights.h"

using namespace mw::deform;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-12;
}  // namespace

TEST_CASE("equation (1): d_border / (d_origin + d_border), 0 on the held border, 1 where nothing holds") {
  CHECK(raw_weight(0.0, 10.0) == 1.0);           // the grab point
  CHECK(raw_weight(10.0, 0.0) == 0.0);           // the held border
  CHECK(raw_weight(3.0, 1.0) == doctest::Approx(0.25).epsilon(kTol));
  CHECK(raw_weight(1.0, 3.0) == doctest::Approx(0.75).epsilon(kTol));
  CHECK(raw_weight(0.0, 0.0) == 0.0);            // held wins at a grab on the border
  CHECK(raw_weight(5.0, kInf) == 1.0);           // no held node reachable: rigid
  CHECK(raw_weight(kInf, 4.0) == 0.0);           // not reachable from the grab
}

TEST_CASE("one-directional raw weight: 1 - s / s_end on each side, 1 on a side without a held node") {
  CHECK(raw_weight_1d(0.0, 10.0, -5.0) == 1.0);
  CHECK(raw_weight_1d(2.5, 10.0, -5.0) == doctest::Approx(0.75).epsilon(kTol));
  CHECK(raw_weight_1d(-2.5, 10.0, -5.0) == doctest::Approx(0.5).epsilon(kTol));
  CHECK(raw_weight_1d(12.0, 10.0, -5.0) == 0.0);  // clamped beyond the held extreme
  CHECK(raw_weight_1d(7.0, kInf, -5.0) == 1.0);   // a free end on the + side
  CHECK(raw_weight_1d(-7.0, kInf, -kInf) == 1.0);
}

TEST_CASE("every basis at hand-computed points, f(0) = 0 and f(1) = 1") {
  WeightParams p;
  p.basis = Basis::kLinear;
  CHECK(remap(p, 0.25) == doctest::Approx(0.25).epsilon(kTol));
  p.basis = Basis::kSmoothstep;  // 3 s^2 - 2 s^3 at 1/4: 3/16 - 2/64 = 0.15625
  CHECK(remap(p, 0.25) == doctest::Approx(0.15625).epsilon(kTol));
  CHECK(remap(p, 0.5) == doctest::Approx(0.5).epsilon(kTol));
  p.basis = Basis::kCosine;  // (1 - cos(pi / 4)) / 2 = (1 - 0.70710678...) / 2
  CHECK(remap(p, 0.25) == doctest::Approx(0.1464466094067262).epsilon(kTol));
  CHECK(remap(p, 0.5) == doctest::Approx(0.5).epsilon(kTol));
  p.basis = Basis::kGaussian;
  p.sigma = 0.5;  // (e^-0.5 - e^-2) / (1 - e^-2) = (0.6065306597 - 0.1353352832) / 0.8646647168
  CHECK(remap(p, 0.5) == doctest::Approx(0.5449457660765887).epsilon(1e-10));
  p.basis = Basis::kConstant;
  CHECK(remap(p, 0.0) == 1.0);
  CHECK(remap(p, 0.3) == 1.0);
  for (Basis b : {Basis::kLinear, Basis::kSmoothstep, Basis::kCosine, Basis::kGaussian}) {
    p.basis = b;
    CHECK(remap(p, 0.0) == doctest::Approx(0.0).epsilon(kTol));
    CHECK(remap(p, 1.0) == doctest::Approx(1.0).epsilon(kTol));
    CHECK(remap(p, -1.0) == doctest::Approx(0.0).epsilon(kTol));  // clamped
    CHECK(remap(p, 2.0) == doctest::Approx(1.0).epsilon(kTol));
  }
}

TEST_CASE("the plateau maps the top share of the raw weight to 1: s = min(1, raw / (1 - plateau))") {
  WeightParams p;
  p.plateau = 0.5;
  p.basis = Basis::kLinear;
  CHECK(remap(p, 0.25) == doctest::Approx(0.5).epsilon(kTol));
  CHECK(remap(p, 0.5) == 1.0);
  CHECK(remap(p, 0.8) == 1.0);
  p.basis = Basis::kGaussian;  // the paper's flattened Gaussian
  p.sigma = 0.5;
  CHECK(remap(p, 0.25) == doctest::Approx(0.5449457660765887).epsilon(1e-10));
  CHECK(remap(p, 0.6) == 1.0);
  p.basis = Basis::kSmoothstep;
  p.plateau = 0.75;  // raw 1/16 -> s = 1/4
  CHECK(remap(p, 0.0625) == doctest::Approx(0.15625).epsilon(kTol));
}

TEST_CASE("border damping: smoothstep(d_border / width), 1 beyond the width, none at width 0") {
  WeightParams p;
  CHECK(damping(p, 0.5) == 1.0);  // no damping
  p.damping_width = 4.0;
  CHECK(damping(p, 0.0) == 0.0);
  CHECK(damping(p, 1.0) == doctest::Approx(0.15625).epsilon(kTol));  // smoothstep(1/4)
  CHECK(damping(p, 2.0) == doctest::Approx(0.5).epsilon(kTol));
  CHECK(damping(p, 4.0) == 1.0);
  CHECK(damping(p, 9.0) == 1.0);
  CHECK(damping(p, kInf) == 1.0);
  // Multiplied in: linear raw 0.75 at d_border 2 -> 0.75 * 0.5.
  CHECK(final_weight(p, 0.75, 2.0) == doctest::Approx(0.375).epsilon(kTol));
  // The constant basis with damping: the paper's bulge by a parallel translation.
  p.basis = Basis::kConstant;
  CHECK(final_weight(p, 0.1, 1.0) == doctest::Approx(0.15625).epsilon(kTol));
  CHECK(final_weight(p, 0.1, 0.0) == 0.0);  // the held border holds whatever the basis
  p.damping_width = 0.0;
  CHECK(final_weight(p, 0.0, 0.0) == 0.0);
}

TEST_CASE("batch weights equal the per-node formula, serial and parallel lengths") {
  WeightParams p;
  p.basis = Basis::kCosine;
  p.plateau = 0.2;
  p.damping_width = 3.0;
  for (std::size_t n : {std::size_t{7}, std::size_t{50000}}) {
    std::vector<double> d_o(n), d_b(n), s(n), w(n), w1(n);
    for (std::size_t i = 0; i < n; ++i) {
      d_o[i] = double(i % 97) * 0.37;
      d_b[i] = i % 13 == 0 ? 0.0 : double(i % 89) * 0.21;
      s[i] = double(int(i % 41) - 20);
    }
    compute_weights(p, d_o, d_b, w);
    for (std::size_t i = 0; i < n; ++i) REQUIRE(w[i] == final_weight(p, raw_weight(d_o[i], d_b[i]), d_b[i]));
    compute_weights_1d(p, s, d_b, 15.0, -kInf, w1);
    for (std::size_t i = 0; i < n; ++i)
      REQUIRE(w1[i] == (d_b[i] > 0 ? final_weight(p, raw_weight_1d(s[i], 15.0, -kInf), d_b[i]) : 0.0));
  }
}

TEST_CASE("parameters are checked and basis names read back") {
  CHECK(valid(WeightParams{}));
  CHECK_FALSE(valid(WeightParams{.plateau = 1.0}));
  CHECK_FALSE(valid(WeightParams{.plateau = -0.1}));
  CHECK_FALSE(valid(WeightParams{.sigma = 0.0}));
  CHECK_FALSE(valid(WeightParams{.damping_width = -1.0}));
  CHECK_FALSE(valid(WeightParams{.damping_width = kInf}));
  for (Basis b : {Basis::kConstant, Basis::kLinear, Basis::kSmoothstep, Basis::kCosine, Basis::kGaussian})
    CHECK(parse_basis(basis_name(b)) == b);
  CHECK_FALSE(parse_basis("gauss"));
}
