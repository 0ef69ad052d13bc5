// Internals of the batch metric kernel shared by metric_kernel.cpp (blocks, gathers, the double
// lanes, stores) and metric_kernel_float.cpp (the float lanes). Private to core/quality.
#pragma once

#include <bit>
#include <cstdint>

#include "core/base/compiler.h"
#include "core/quality/metrics.h"

namespace mw::quality::kernel {

// The lane loops (MW_KERNEL_CLONES) get an AVX2 + FMA clone beside the baseline one: the baseline
// SSE2 build cannot vectorise the quad loop's selects. They carry no dependences between lanes
// (MW_IVDEP).

constexpr int kLanes = 64;
constexpr int kM = kGeometricMetricCount;
constexpr int idx(Metric m) { return static_cast<int>(m); }

// Corner coordinates of a block of shells (structure of arrays) and their inverse wave speeds.
struct BlockInput {
  alignas(64) double x[4][kLanes];
  alignas(64) double y[4][kLanes];
  alignas(64) double z[4][kLanes];
  alignas(64) double inv_speed[kLanes];
};

// The float lanes' input, made by the float gather (metric_kernel.cpp): the edges p_{k+1} - p_k of
// every lane formed in double from the double coordinates (no cancellation of large coordinates
// in float), rounded once to float and scaled by a power of two that brings the sum of their
// absolute components into [1, 2] (edge_scale()). Rounding first and scaling after gives the same
// floats as scaling in double (a power of two is exact in both) except for components below
// 2^-126 (float subnormals: an error below 2^-109 of the shell's size).
struct BlockEdgesF {
  alignas(64) float e[4][3][kLanes];  // edge k, component x/y/z, times 2^-scale
  alignas(64) float unscale[kLanes];  // 2^scale: lengths times it are in the model's unit
  alignas(64) float inv_speed[kLanes];  // clamped to the float range
  alignas(64) float in_range[kLanes];  // 1 where the scale is within 2^+-40, else 0
};

// The scale of one lane from the sum `a` of its edges' absolute components (>= 0 or NaN).
struct EdgeScale {
  float scale;     // 2^-k; 0 for lanes out of range (the double kernel takes them): edges stay finite
  float unscale;   // 2^k
  float in_range;  // 1 or 0
};
inline EdgeScale edge_scale(float a) {
  // a's biased exponent; NaN and infinity (edges beyond the float range) give 255, zero and
  // subnormals <= 0.
  const std::int32_t ex = static_cast<std::int32_t>(std::bit_cast<std::uint32_t>(a) >> 23) - 127;
  const bool ok = (ex >= -40) & (ex <= 40);
  const std::int32_t k = ok ? ex : 0;
  return {ok ? std::bit_cast<float>(static_cast<std::uint32_t>(127 - k) << 23) : 0.0f,
          std::bit_cast<float>(static_cast<std::uint32_t>(127 + k) << 23), ok ? 1.0f : 0.0f};
}

// A quad lane the fast paths cannot take: computed again by the general double kernel.
constexpr int kFixGeneral = 16;

// What the float lanes write, lane by lane.
struct BlockOutputF {
  alignas(64) float v[kM][kLanes];
  alignas(64) float shape[kLanes];
  alignas(64) float fix[kLanes];  // as BlockOutput::fix
  // The corners of the smallest and largest angle, k_min + 4 k_max: where fix says so, the angle
  // is finished there from the edges.
  alignas(64) float corner[kLanes];
};

// The float lanes (metric_kernel_float.cpp) on every lane of `in` (every lane filled): common quads in float arithmetic,
// each other lane marked kFixGeneral in out.fix; the angles beyond |cos| = 1/2 of the first
// `count` lanes are finished in double. Returns how many of those lanes are marked kFixGeneral.
// Thread-safe.
int float_quad_lanes(const BlockEdgesF& in, int count, const MetricOptions& options, BlockOutputF& out);

}  // namespace mw::quality::kernel
