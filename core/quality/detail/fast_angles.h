// Branch-free inverse trigonometric functions for the vectorised metric kernel (internal to
// core/quality). std::acos is a library call the compiler cannot vectorise, and the kernel needs
// four angles per shell; these are polynomials plus one square root, written with selects so a
// loop over shells becomes SIMD code. Accuracy: within a few ulp of the libm functions
// (tests/quality compares them over [-1, 1]).
#pragma once

#include <cmath>
#include <numbers>

namespace mw::quality::detail {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kHalfPi = std::numbers::pi / 2;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// asin(x) for |x| <= 1/2: x + x t P(t), t = x^2, P of degree 12 derived by
// core/quality/fit_asin_polynomial.py (Chebyshev interpolation, worst relative error 1.2e-16).
inline double asin_core(double x) {
  const double t = x * x;
  double p = 0.028757851367421566;
  p = p * t - 0.014851887071247204;
  p = p * t + 0.01740087944269402;
  p = p * t + 0.005457506718640358;
  p = p * t + 0.01032281435018578;
  p = p * t + 0.011479177415184906;
  p = p * t + 0.013971212973552933;
  p = p * t + 0.017352392720869973;
  p = p * t + 0.02237217294214989;
  p = p * t + 0.030381944138531247;
  p = p * t + 0.04464285714635543;
  p = p * t + 0.07499999999998433;
  p = p * t + 0.16666666666666669;
  return x + x * t * p;
}

// acos(c) for c in [-1, 1] (clamped). Beyond |c| = 1/2 it uses acos(|c|) = 2 asin(sqrt((1 - |c|) / 2)),
// where 1 - |c| is exact, so angles near 0 and 180 degrees keep their accuracy.
inline double fast_acos(double c) {
  c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
  const double a = std::fabs(c);
  const bool mid = a <= 0.5;
  const double arg = mid ? c : std::sqrt(0.5 * (1.0 - a));
  const double r = asin_core(arg);
  const double outer = c > 0.0 ? 2.0 * r : kPi - 2.0 * r;
  return mid ? kHalfPi - r : outer;
}

// asin(s) for s in [0, 1] (clamped): asin(s) = pi/2 - 2 asin(sqrt((1 - s) / 2)) beyond 1/2.
inline double fast_asin_positive(double s) {
  s = s > 1.0 ? 1.0 : (s < 0.0 ? 0.0 : s);
  const bool low = s <= 0.5;
  const double arg = low ? s : std::sqrt(0.5 * (1.0 - s));
  const double r = asin_core(arg);
  return low ? r : kHalfPi - 2.0 * r;
}

// The angle in [0, pi] whose cosine is c and sine is s >= 0 (c^2 + s^2 = 1 up to rounding).
// Near 0 and pi it works from the sine through the half angle, sin(theta / 2) = s / sqrt(2 (1 + |c|)),
// so an exactly planar pair of normals (s = 0) gives exactly 0.
inline double angle_from_cos_sin(double c, double s) {
  c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
  const double a = std::fabs(c);
  const bool mid = a <= 0.5;
  const double arg = mid ? c : s / std::sqrt(2.0 * (1.0 + a));
  const double r = asin_core(arg);
  const double outer = c > 0.0 ? 2.0 * r : kPi - 2.0 * r;
  return mid ? kHalfPi - r : outer;
}

}  // namespace mw::quality::detail
