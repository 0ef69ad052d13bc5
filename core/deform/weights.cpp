// Deformation weights (weights.h): equation (1), the free-end rule, the one-directional
// variant, the basis functions and the border damping.
#include "core/deform/weights.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/parallel_for.h>

namespace mw::deform {

namespace {

constexpr const char* kBasisNames[] = {"constant", "linear", "smoothstep", "cosine", "gaussian"};
constexpr std::size_t kParallelGrain = 4096;

double smoothstep(double s) { return s * s * (3.0 - 2.0 * s); }

}  // namespace

std::string_view basis_name(Basis b) { return kBasisNames[static_cast<int>(b)]; }

std::optional<Basis> parse_basis(std::string_view name) {
  for (int i = 0; i < 5; ++i)
    if (name == kBasisNames[i]) return Basis(i);
  return std::nullopt;
}

bool valid(const WeightParams& p) {
  return p.plateau >= 0.0 && p.plateau < 1.0 && p.sigma > 0.0 && p.sigma <= 10.0 && std::isfinite(p.damping_width) &&
         p.damping_width >= 0.0 && static_cast<int>(p.basis) <= static_cast<int>(Basis::kGaussian);
}

double remap(const WeightParams& p, double raw) {
  if (p.basis == Basis::kConstant) return 1.0;
  const double s = std::clamp(raw / (1.0 - p.plateau), 0.0, 1.0);
  switch (p.basis) {
    case Basis::kConstant: return 1.0;
    case Basis::kLinear: return s;
    case Basis::kSmoothstep: return smoothstep(s);
    case Basis::kCosine: return 0.5 * (1.0 - std::cos(std::numbers::pi * s));
    case Basis::kGaussian: {
      const double k = 1.0 / (2.0 * p.sigma * p.sigma);
      const double g0 = std::exp(-k);
      const double g = std::exp(-k * (1.0 - s) * (1.0 - s));
      // s = 1 exactly gives 1 (g = 1); s = 0 exactly 0.
      return (g - g0) / (1.0 - g0);
    }
  }
  return s;
}

double damping(const WeightParams& p, double d_border) {
  if (!(p.damping_width > 0.0) || !(d_border < p.damping_width)) return 1.0;  // +inf and NaN-free: >= width
  return smoothstep(std::max(d_border, 0.0) / p.damping_width);
}

double raw_weight(double d_origin, double d_border) {
  if (!(d_border > 0.0)) return 0.0;
  if (d_border == std::numeric_limits<double>::infinity()) return 1.0;
  if (d_origin == std::numeric_limits<double>::infinity()) return 0.0;
  return d_border / (d_origin + d_border);
}

double raw_weight_1d(double s, double s_end_pos, double s_end_neg) {
  const double end = s >= 0.0 ? s_end_pos : s_end_neg;
  if (std::isinf(end)) return 1.0;  // no held node on this side: a free end
  if (end == 0.0) return 0.0;
  return std::clamp(1.0 - s / end, 0.0, 1.0);
}

void compute_weights(const WeightParams& p, std::span<const double> d_origin, std::span<const double> d_border,
                     std::span<double> out) {
  assert(d_origin.size() == out.size() && d_border.size() == out.size());
  auto one = [&](std::size_t i) {
    out[i] = final_weight(p, raw_weight(d_origin[i], d_border[i]), d_border[i]);
  };
  if (out.size() < 2 * kParallelGrain) {
    for (std::size_t i = 0; i < out.size(); ++i) one(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.size(), kParallelGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) one(i);
  });
}

void compute_weights_1d(const WeightParams& p, std::span<const double> s, std::span<const double> d_border,
                        double s_end_pos, double s_end_neg, std::span<double> out) {
  assert(s.size() == out.size() && d_border.size() == out.size());
  auto one = [&](std::size_t i) {
    // A held node is held whatever its coordinate along the direction.
    const double raw = d_border[i] > 0.0 ? raw_weight_1d(s[i], s_end_pos, s_end_neg) : 0.0;
    out[i] = final_weight(p, raw, d_border[i]);
  };
  if (out.size() < 2 * kParallelGrain) {
    for (std::size_t i = 0; i < out.size(); ++i) one(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.size(), kParallelGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) one(i);
  });
}

}  // namespace mw::deform
