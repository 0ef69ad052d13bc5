// The float lanes of the batch metric kernel: the fast quad path in single precision, for float
// results (FloatMetricSpans). metric_kernel.cpp gathers the blocks, runs the double kernels on the
// lanes left here, and stores the results.
//
//
// Float storage keeps 24 bits, so the common quad can be computed in float arithmetic: twice the
// lanes per vector instruction and cheaper square roots and divisions than in double. Accuracy
// (docs/quality-metrics.md, "Stored precision"; tests/quality/test_metrics_twin.cpp measures it):
// the edges are formed in double from the double coordinates (no cancellation of large
// coordinates in float), rounded once to float and scaled by a power of two to lengths near 1
// (exact); every metric of such a lane is then within 2e-6 of the double value relatively, or
// 2e-5 of the metric's scale (1 degree, 1) for angles and dimensionless values (kFloatRelTol and
// kFloatAbsTol in tests/quality/quality_test_support.h). Lanes the float path cannot
// take within that bound (degenerate or near-degenerate shapes, aspect ratio above 2^10, areas
// below 2^-10 of the longest edge squared, reflex corners, strongly warped quads, sizes beyond
// 2^+-40) go to the double kernel as before.

#include <cmath>
#include <cstdint>

#include "core/quality/detail/fast_angles.h"
#include "core/quality/detail/metric_kernel_lanes.h"

namespace mw::quality::kernel {
namespace {

using detail::kDegPerRad;

inline float min2f(float a, float b) { return a < b ? a : b; }
inline float max2f(float a, float b) { return a > b ? a : b; }
inline float clamp_halff(float v) { return v > 0.5f ? 0.5f : (v < -0.5f ? -0.5f : v); }

// asin(x) in degrees for |x| <= 1/2 in float: x Q(t), t = x^2, Q of degree 4, the Chebyshev
// interpolant of (180 / pi) asin(sqrt(t)) / sqrt(t) on [0, 1/4] (fit_asin_polynomial.py --float),
// rounded to float; worst relative error 1.7e-7 in float arithmetic (4e-6 degrees at 30). The
// factor to degrees is in the coefficients, so the polynomial costs six multiplications.
inline float asin_deg_f(float x) {
  const float t = x * x;
  float q = 2.8852828f;
  q = q * t + 2.2800536f;
  q = q * t + 4.3231645f;
  q = q * t + 9.5484676f;
  q = q * t + 57.295784f;
  return x * q;
}

// quad_fast_lanes() in float on scaled edges, with the stricter shape conditions above.
template <bool kGauss, bool kDiagonal>
MW_KERNEL_CLONES void quad_float_lanes(const BlockEdgesF& in, BlockOutputF& out) {
  constexpr float kMinRatio = 1.0f / 1024.0f;  // lmin / lmax and area / lmax^2 at least this
  MW_IVDEP
  for (int i = 0; i < kLanes; ++i) {
    const float e0x = in.e[0][0][i], e0y = in.e[0][1][i], e0z = in.e[0][2][i];
    const float e1x = in.e[1][0][i], e1y = in.e[1][1][i], e1z = in.e[1][2][i];
    const float e2x = in.e[2][0][i], e2y = in.e[2][1][i], e2z = in.e[2][2][i];
    const float e3x = in.e[3][0][i], e3y = in.e[3][1][i], e3z = in.e[3][2][i];
    const float l0 = std::sqrt(e0x * e0x + e0y * e0y + e0z * e0z);
    const float l1 = std::sqrt(e1x * e1x + e1y * e1y + e1z * e1z);
    const float l2 = std::sqrt(e2x * e2x + e2y * e2y + e2z * e2z);
    const float l3 = std::sqrt(e3x * e3x + e3y * e3y + e3z * e3z);
    const float lmin = min2f(min2f(l0, l1), min2f(l2, l3));
    const float lmax = max2f(max2f(l0, l1), max2f(l2, l3));
    const float p01 = l0 * l1, p12 = l1 * l2, p23 = l2 * l3, p30 = l3 * l0;
    const float pl = p01 * p23;
    // One division for r_k = 1 / (l_{k-1} l_k), the corners' length products, and 1 / lmax
    // (pl lmax within 2^-55 .. 2^5 on the fast lanes).
    const float inv_pl = 1.0f / (pl * lmax);
    const float inv_p = lmax * inv_pl;
    const float r0 = p12 * inv_p, r1 = p23 * inv_p, r2 = p30 * inv_p, r3 = p01 * inv_p;
    const float c0x = e3y * e0z - e3z * e0y, c0y = e3z * e0x - e3x * e0z, c0z = e3x * e0y - e3y * e0x;
    const float c1x = e0y * e1z - e0z * e1y, c1y = e0z * e1x - e0x * e1z, c1z = e0x * e1y - e0y * e1x;
    const float c2x = e1y * e2z - e1z * e2y, c2y = e1z * e2x - e1x * e2z, c2z = e1x * e2y - e1y * e2x;
    const float c3x = e2y * e3z - e2z * e3y, c3y = e2z * e3x - e2x * e3z, c3z = e2x * e3y - e2y * e3x;
    const float nx = (c0x + c1x) + (c2x + c3x), ny = (c0y + c1y) + (c2y + c3y), nz = (c0z + c1z) + (c2z + c3z);
    const float nlen = std::sqrt(nx * nx + ny * ny + nz * nz);
    const float b0 = nx * c0x + ny * c0y + nz * c0z, b1 = nx * c1x + ny * c1y + nz * c1z;
    const float b2 = nx * c2x + ny * c2y + nz * c2z, b3 = nx * c3x + ny * c3y + nz * c3z;
    const float area = 0.25f * nlen;

    const float x1x = e0x - e2x, x1y = e0y - e2y, x1z = e0z - e2z;
    const float x2x = e1x - e3x, x2y = e1y - e3y, x2z = e1z - e3z;
    const float q1 = x1x * x1x + x1y * x1y + x1z * x1z, q2 = x2x * x2x + x2y * x2y + x2z * x2z;
    const float qq = std::sqrt(q1 * q2);
    const float qmin = min2f(q1, q2);

    float d0 = b0, d1 = b1, d2 = b2, d3 = b3;
    if constexpr (kGauss) {
      constexpr float g = 0.57735026918962576451f;
      constexpr float wn = (1 + g) * (1 + g) / 4, ws = (1 - g * g) / 4, wf = (1 - g) * (1 - g) / 4;
      d0 = wn * b0 + ws * (b1 + b3) + wf * b2;
      d1 = wn * b1 + ws * (b2 + b0) + wf * b3;
      d2 = wn * b2 + ws * (b3 + b1) + wf * b0;
      d3 = wn * b3 + ws * (b0 + b2) + wf * b1;
    }
    const float dmin = min2f(min2f(d0, d1), min2f(d2, d3));
    const float dmax = max2f(max2f(d0, d1), max2f(d2, d3));

    const float g0 = c0x * c0x + c0y * c0y + c0z * c0z, g1 = c1x * c1x + c1y * c1y + c1z * c1z;
    const float g2 = c2x * c2x + c2y * c2y + c2z * c2z, g3 = c3x * c3x + c3y * c3y + c3z * c3z;
    const float dot02 = c1x * c3x + c1y * c3y + c1z * c3z, dot13 = c0x * c2x + c0y * c2y + c0z * c2z;
    const float rr02 = g1 * g3, rr13 = g0 * g2;
    const float s02x = c1y * c3z - c1z * c3y, s02y = c1z * c3x - c1x * c3z, s02z = c1x * c3y - c1y * c3x;
    const float s13x = c0y * c2z - c0z * c2y, s13y = c0z * c2x - c0x * c2z, s13z = c0x * c2y - c0y * c2x;
    const float ss02 = s02x * s02x + s02y * s02y + s02z * s02z, ss13 = s13x * s13x + s13y * s13y + s13z * s13z;
    const bool use13 = ss13 * rr02 > ss02 * rr13;
    const float wdot = use13 ? dot13 : dot02;
    const float len_c1 = std::sqrt(g1), len_c3 = std::sqrt(g3);
    const float wr = use13 ? std::sqrt(rr13) : len_c1 * len_c3;
    const float s2 = use13 ? ss13 : ss02;
    const float half_den = 2.0f * wr * (wr + wdot);

    // Shape conditions (see above); with lmax in [1/8, 2] after scaling they also keep every
    // product below in the float range.
    const float lmax2 = lmax * lmax;
    const float gmin = min2f(min2f(g0, g1), min2f(g2, g3));
    const float bmin = min2f(min2f(b0, b1), min2f(b2, b3)), dot_min = min2f(dot02, dot13);
    const bool sized = (in.in_range[i] > 0.0f) & (lmin > kMinRatio * lmax) & (area > kMinRatio * lmax2);
    const bool shaped = (gmin > kMinRatio * kMinRatio * lmax2 * lmax2) & (bmin > 0.0f) & (dot_min >= 0.0f) &
                        (wdot >= 0.5f * wr);
    const bool fast = sized & shaped;

    const float pab = nlen * qq, pcd = qmin * dmax;
    // One division for both pairs: pab * pcd stays within 2^-90 .. 2^18 on the fast lanes
    // (qq >= |X1 x X2| = nlen >= 2^-14, qmin >= nlen^2 / qmax, dmax >= nlen^2 / 4).
    const float inv_abcd = 1.0f / (pab * pcd);
    const float inv_ab = pcd * inv_abcd, inv_cd = pab * inv_abcd;
    const float inv_n = qq * inv_ab, inv_qq = nlen * inv_ab;
    const float inv_qmin = dmax * inv_cd, inv_dmax = qmin * inv_cd;
    const float inv2 = 1.0f / (wr * half_den);
    const float inv_wr = half_den * inv2, inv_half = wr * inv2;

    const float u = in.unscale[i];
    out.v[idx(Metric::kArea)][i] = area * (u * u);
    out.v[idx(Metric::kMinEdgeLength)][i] = lmin * u;
    // The ratios are divisions, correctly rounded: a 20 x 4 rectangle's aspect ratio is 5, not a
    // float beside it.
    out.v[idx(Metric::kAspectRatio)][i] = lmax / lmin;
    out.v[idx(Metric::kVerdictAspectRatio)][i] = 0.5f * lmax * ((l0 + l1) + (l2 + l3)) / (len_c1 + len_c3);

    const float cos0 = -(e3x * e0x + e3y * e0y + e3z * e0z) * r0;
    const float cos1 = -(e0x * e1x + e0y * e1y + e0z * e1z) * r1;
    const float cos2 = -(e1x * e2x + e1y * e2y + e1z * e2z) * r2;
    const float cos3 = -(e2x * e3x + e2y * e3y + e2z * e3z) * r3;
    const float arg_min = max2f(max2f(cos0, cos1), max2f(cos2, cos3));
    const float arg_max = min2f(min2f(cos0, cos1), min2f(cos2, cos3));
    // The corners of those cosines: beyond |cos| = 1/2 fix_angles_float finishes the angle there
    // from the edges, in double.
    const float hi01 = cos0 >= cos1 ? 0.0f : 1.0f, hi23 = cos2 >= cos3 ? 2.0f : 3.0f;
    const float lo01 = cos0 <= cos1 ? 0.0f : 1.0f, lo23 = cos2 <= cos3 ? 2.0f : 3.0f;
    const float corner_min = max2f(cos0, cos1) >= max2f(cos2, cos3) ? hi01 : hi23;
    const float corner_max = min2f(cos0, cos1) <= min2f(cos2, cos3) ? lo01 : lo23;
    out.v[idx(Metric::kMinAngle)][i] = 90.0f - asin_deg_f(clamp_halff(arg_min));
    out.v[idx(Metric::kMaxAngle)][i] = 90.0f - asin_deg_f(clamp_halff(arg_max));

    const float warp_cos = wdot * inv_wr;
    const float warp = 2.0f * asin_deg_f(std::sqrt(s2 * inv_half));
    out.v[idx(Metric::kWarpage)][i] = warp;
    out.v[idx(Metric::kVerdictWarpage)][i] = warp_cos * warp_cos * warp_cos;

    const float skew_cos = min2f(1.0f, std::fabs(x1x * x2x + x1y * x2y + x1z * x2z) * inv_qq);
    out.v[idx(Metric::kVerdictSkew)][i] = skew_cos;
    out.v[idx(Metric::kSkew)][i] = asin_deg_f(min2f(skew_cos, 0.5f));
    const float hx = e0x + e2x, hy = e0y + e2y, hz = e0z + e2z;
    out.v[idx(Metric::kTaper)][i] = std::sqrt((hx * hx + hy * hy + hz * hz) * inv_qmin);

    out.v[idx(Metric::kJacobian)][i] = dmin * inv_dmax;
    const float sj = min2f(1.0f, min2f(min2f(b0 * r0, b1 * r1), min2f(b2 * r2, b3 * r3)) * inv_n);
    out.v[idx(Metric::kScaledJacobian)][i] = sj;

    float inv_lden = pl * inv_pl;  // 1 / lmax
    if constexpr (kDiagonal) {
      const float d02x = e0x + e1x, d02y = e0y + e1y, d02z = e0z + e1z;
      const float d13x = e1x + e2x, d13y = e1y + e2y, d13z = e1z + e2z;
      inv_lden = 1.0f / std::sqrt(max2f(d02x * d02x + d02y * d02y + d02z * d02z, d13x * d13x + d13y * d13y + d13z * d13z));
    }
    const float lchar = area * inv_lden * u;
    out.v[idx(Metric::kCharacteristicLength)][i] = lchar;
    out.v[idx(Metric::kTimeStep)][i] = lchar * in.inv_speed[i];

    out.shape[i] = (use13 & (warp > 0.0f)) ? float{kShapeWarpDiagonal13} : 0.0f;
    out.corner[i] = corner_min + 4.0f * corner_max;
    out.fix[i] = !fast ? float{kFixGeneral}
                       : (std::fabs(arg_min) > 0.5f ? 1.0f : 0.0f) + (std::fabs(arg_max) > 0.5f ? 2.0f : 0.0f) +
                             (skew_cos > 0.5f ? 4.0f : 0.0f);
  }
}

// The angle at corner k of a float lane, in double from its scaled edges e_{k-1}, e_k: cosine
// and sine from their dot and cross products, the angle by angle_from_cos_sin (the half-angle
// form beyond |cos| = 1/2, so a 3 or 177 degree corner is as accurate as a 90 degree one).
double corner_angle(const BlockEdgesF& in, int i, int k) {
  const int j = (k + 3) & 3;
  const double ax = in.e[j][0][i], ay = in.e[j][1][i], az = in.e[j][2][i];
  const double bx = in.e[k][0][i], by = in.e[k][1][i], bz = in.e[k][2][i];
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  const double inv_l = 1.0 / std::sqrt((ax * ax + ay * ay + az * az) * (bx * bx + by * by + bz * bz));
  return detail::angle_from_cos_sin(-(ax * bx + ay * by + az * bz) * inv_l, std::sqrt(cx * cx + cy * cy + cz * cz) * inv_l);
}

// fix_angles() for the float lanes, in double (only bits 1, 2 and 4 occur): the extreme angles
// at their corners from the edges, the skew from its cosine (the Verdict skew).
// Returns how many of the lanes are marked kFixGeneral.
int fix_angles_float(int count, const BlockEdgesF& in, BlockOutputF& out) {
  // Most blocks have no lane to finish: a vectorised scan says so without the lane loop below
  // (a float-to-int conversion and two branches per lane).
  int any = 0;
  for (int i = 0; i < kLanes; ++i) any |= out.fix[i] != 0.0f;
  if (any == 0) return 0;
  int general = 0;
  for (int i = 0; i < count; ++i) {
    const int f = static_cast<int>(out.fix[i]);
    general += f >= kFixGeneral;
    if (f == 0 || f >= kFixGeneral) continue;
    const int corner = static_cast<int>(out.corner[i]);
    if (f & 1) out.v[idx(Metric::kMinAngle)][i] = static_cast<float>(corner_angle(in, i, corner & 3) * kDegPerRad);
    if (f & 2) out.v[idx(Metric::kMaxAngle)][i] = static_cast<float>(corner_angle(in, i, corner >> 2) * kDegPerRad);
    if (f & 4)
      out.v[idx(Metric::kSkew)][i] =
          static_cast<float>(detail::fast_asin_positive(out.v[idx(Metric::kVerdictSkew)][i]) * kDegPerRad);
  }
  return general;
}

}  // namespace

int float_quad_lanes(const BlockEdgesF& edges, int count, const MetricOptions& options, BlockOutputF& out) {
  const bool gauss = options.jacobian_sampling == JacobianSampling::kGaussPoints;
  const bool diag = options.time_step_length == TimeStepLength::kLongestDiagonal;
  if (gauss) {
    diag ? quad_float_lanes<true, true>(edges, out) : quad_float_lanes<true, false>(edges, out);
  } else {
    diag ? quad_float_lanes<false, true>(edges, out) : quad_float_lanes<false, false>(edges, out);
  }
  return fix_angles_float(count, edges, out);
}

}  // namespace mw::quality::kernel
