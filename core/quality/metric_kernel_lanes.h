// Internals of the batch metric kernel shared by metric_kernel.cpp (blocks, gathers, the double
// lanes, stores) and metric_kernel_float.cpp (the float lanes). Private to core/quality.
#pragma once

#include "core/quality/metrics.h"

namespace mw::quality::kernel {

// x86-64: an AVX2 + FMA clone of the lane loops beside the baseline one, chosen at load time (the
// baseline SSE2 build cannot vectorise the quad loop's selects).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define MW_QUALITY_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define MW_QUALITY_CLONES
#endif
// The lane loops carry no dependences between lanes. (clang: no pragma; its vectorize(enable)
// turns into an error where the loop cannot vectorise, as under the sanitizers.)
#if defined(__GNUC__) && !defined(__clang__)
#define MW_IVDEP _Pragma("GCC ivdep")
#else
#define MW_IVDEP
#endif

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

// A quad lane the fast paths cannot take: computed again by the general double kernel.
constexpr int kFixGeneral = 16;

// What the float lanes write, lane by lane.
struct BlockOutputF {
  alignas(64) float v[kM][kLanes];
  alignas(64) float shape[kLanes];
  alignas(64) float fix[kLanes];  // as BlockOutput::fix
  alignas(64) float arg_min[kLanes];
  alignas(64) float arg_max[kLanes];
  alignas(64) float sin2_min[kLanes];  // squared sines of the corners of arg_min and arg_max
  alignas(64) float sin2_max[kLanes];
  alignas(64) float arg_skew[kLanes];
};

// The float lanes (metric_kernel_float.cpp) on every lane of `in`: common quads in float arithmetic,
// each other lane marked kFixGeneral in out.fix; the angles beyond |cos| = 1/2 of the first
// `count` lanes are finished in double. Returns how many of those lanes are marked kFixGeneral.
// Thread-safe.
int float_quad_lanes(const BlockInput& in, int count, const MetricOptions& options, BlockOutputF& out);

}  // namespace mw::quality::kernel
