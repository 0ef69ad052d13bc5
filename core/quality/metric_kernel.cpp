// The batch metric kernel: shells are processed in blocks of kLanes. Each block gathers its
// corner coordinates into local arrays (structure of arrays); quad_fast_lanes() computes every
// metric of every lane in one straight loop for the common quad and flags the lanes it cannot
// take (degenerate, concave, strongly warped); those are packed into a second block for
// quad_lanes(), the general kernel with selects for every special case, and triangles are packed
// the same way for tria_lanes(). Both quad loops share the sub-expressions (edges, corner
// normals, signed corner areas) and the compiler turns them into SIMD code. The definitions are
// those of metrics_reference.cpp (the scalar twin); tests compare the two. For float results the
// float lanes (metric_kernel_float.cpp) take the place of quad_fast_lanes(), fed by a gather that
// forms their scaled float edges directly (gather_edge_lanes()).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <immintrin.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/cpu_features.h"
#include "core/quality/detail/fast_angles.h"
#include "core/quality/detail/metric_kernel_lanes.h"
#include "core/quality/metrics.h"

namespace mw::quality {
namespace {

using detail::kDegPerRad;
using namespace kernel;

// What the lane loops write, lane by lane (then copied or scattered to the caller's arrays).
// Writing through pointers straight into the caller's arrays defeats GCC 12's vectoriser.
struct BlockOutput {
  alignas(64) double v[kM][kLanes];
  // Shape bits as doubles: a byte array would make the vectoriser pick 32 lanes per iteration
  // (one byte vector) and spill; with doubles every array has the same lane width.
  alignas(64) double shape[kLanes];
  // Quad lanes whose angles need more than the root-free common case: bits 1 min angle, 2 max
  // angle, 4 skew (|cos| > 1/2), 8 a reflex corner; and the arguments to finish them with.
  alignas(64) double fix[kLanes];
  alignas(64) double arg_min[kLanes];
  alignas(64) double arg_max[kLanes];
  alignas(64) double arg_skew[kLanes];
};

// Copies a block of results into the caller's array with non-temporal stores where the target is
// 16-byte aligned: the full pass writes 15 doubles per shell (120 MB per million shells), and
// streaming them past the cache saves the read-for-ownership of every line. Callers issue
// store_fence() before the results are read by another thread.
inline void stream_copy(const double* from, int count, double* to) {
#if defined(__SSE2__)
  if ((reinterpret_cast<std::uintptr_t>(to) & 15) == 0) {
    int i = 0;
    for (; i + 2 <= count; i += 2) _mm_stream_pd(to + i, _mm_load_pd(from + i));
    for (; i < count; ++i) to[i] = from[i];
    return;
  }
#endif
  std::copy(from, from + count, to);
}

inline void store_fence() {
#if defined(__SSE2__)
  _mm_sfence();
#endif
}

inline double min2(double a, double b) { return a < b ? a : b; }
inline double max2(double a, double b) { return a > b ? a : b; }
inline double clamp_half(double v) { return v > 0.5 ? 0.5 : (v < -0.5 ? -0.5 : v); }
// 1 / v for v > 0, else 0: the division always runs (on a safe operand) and a select follows,
// which keeps the lane loops free of branches.
inline double safe_inverse(double v) {
  const bool positive = v > 0.0;
  const double r = 1.0 / (positive ? v : 1.0);
  return positive ? r : 0.0;
}

// Quad metrics of every lane. kGauss: Jacobian at the Gauss points; kDiagonal: characteristic
// length over the longest diagonal (ISDO = 1).
//
// Square roots and divisions are expensive (on the reference machine a 4-wide one costs about as
// much as ten other vector instructions), so the loop shares them: one inverse of the product of
// the four edge lengths gives all four inverse lengths, two more batch inversions cover the other
// denominators, the warpage split is chosen by comparing signed squared cosines (no root), and
// the angle functions assume the common case |cos| <= 1/2, which needs no root; lanes outside it
// are listed in `fix` and finished by fix_angles().
template <bool kGauss, bool kDiagonal>
MW_KERNEL_CLONES void quad_lanes(const BlockInput& in, int n, BlockOutput& out) {
  constexpr double tol = kDegenerateRelTol;
  MW_IVDEP
  for (int i = 0; i < n; ++i) {
    const double x0 = in.x[0][i], x1 = in.x[1][i], x2 = in.x[2][i], x3 = in.x[3][i];
    const double y0 = in.y[0][i], y1 = in.y[1][i], y2 = in.y[2][i], y3 = in.y[3][i];
    const double z0 = in.z[0][i], z1 = in.z[1][i], z2 = in.z[2][i], z3 = in.z[3][i];
    // Edges e_k = p_{k+1} - p_k.
    const double e0x = x1 - x0, e0y = y1 - y0, e0z = z1 - z0;
    const double e1x = x2 - x1, e1y = y2 - y1, e1z = z2 - z1;
    const double e2x = x3 - x2, e2y = y3 - y2, e2z = z3 - z2;
    const double e3x = x0 - x3, e3y = y0 - y3, e3z = z0 - z3;
    const double l0 = std::sqrt(e0x * e0x + e0y * e0y + e0z * e0z);
    const double l1 = std::sqrt(e1x * e1x + e1y * e1y + e1z * e1z);
    const double l2 = std::sqrt(e2x * e2x + e2y * e2y + e2z * e2z);
    const double l3 = std::sqrt(e3x * e3x + e3y * e3y + e3z * e3z);
    const double lmin = min2(min2(l0, l1), min2(l2, l3));
    const double lmax = max2(max2(l0, l1), max2(l2, l3));
    const double p01 = l0 * l1, p23 = l2 * l3;
    const double inv_p = safe_inverse(p01 * p23);  // 0 when an edge vanishes
    const double il0 = l1 * p23 * inv_p, il1 = l0 * p23 * inv_p, il2 = l3 * p01 * inv_p, il3 = l2 * p01 * inv_p;
    // Corner normals c_k = e_{k-1} x e_k and the mean normal N.
    const double c0x = e3y * e0z - e3z * e0y, c0y = e3z * e0x - e3x * e0z, c0z = e3x * e0y - e3y * e0x;
    const double c1x = e0y * e1z - e0z * e1y, c1y = e0z * e1x - e0x * e1z, c1z = e0x * e1y - e0y * e1x;
    const double c2x = e1y * e2z - e1z * e2y, c2y = e1z * e2x - e1x * e2z, c2z = e1x * e2y - e1y * e2x;
    const double c3x = e2y * e3z - e2z * e3y, c3y = e2z * e3x - e2x * e3z, c3z = e2x * e3y - e2y * e3x;
    const double nx = (c0x + c1x) + (c2x + c3x), ny = (c0y + c1y) + (c2y + c3y), nz = (c0z + c1z) + (c2z + c3z);
    const double nlen = std::sqrt(nx * nx + ny * ny + nz * nz);
    // Signed corner areas times |N| (the Jacobian ratio and the reflex test need no scale).
    const double b0 = nx * c0x + ny * c0y + nz * c0z, b1 = nx * c1x + ny * c1y + nz * c1z;
    const double b2 = nx * c2x + ny * c2y + nz * c2z, b3 = nx * c3x + ny * c3y + nz * c3z;
    const double area = 0.25 * nlen;
    const bool degenerate = !(lmin > tol * lmax) | !(area > tol * lmax * lmax);

    // Principal axes X1 = e0 - e2, X2 = e1 - e3 (skew, taper) and H = e0 + e2 (taper).
    const double x1x = e0x - e2x, x1y = e0y - e2y, x1z = e0z - e2z;
    const double x2x = e1x - e3x, x2y = e1y - e3y, x2z = e1z - e3z;
    const double q1 = x1x * x1x + x1y * x1y + x1z * x1z, q2 = x2x * x2x + x2y * x2y + x2z * x2z;
    const double qq = std::sqrt(q1 * q2);
    const double qmin = min2(q1, q2);

    // Jacobian determinants (times 4 |N|) at the corners or the Gauss points.
    double d0 = b0, d1 = b1, d2 = b2, d3 = b3;
    if constexpr (kGauss) {
      constexpr double g = 0.57735026918962576451;  // 1 / sqrt(3)
      constexpr double wn = (1 + g) * (1 + g) / 4, ws = (1 - g * g) / 4, wf = (1 - g) * (1 - g) / 4;
      d0 = wn * b0 + ws * (b1 + b3) + wf * b2;
      d1 = wn * b1 + ws * (b2 + b0) + wf * b3;
      d2 = wn * b2 + ws * (b3 + b1) + wf * b0;
      d3 = wn * b3 + ws * (b0 + b2) + wf * b1;
    }
    const double dmin = min2(min2(d0, d1), min2(d2, d3));
    const double dmax = max2(max2(d0, d1), max2(d2, d3));

    // Warpage split: the one with the larger angle. Below 90 degrees the angles are compared
    // through sin^2 = |u x v|^2 / (|u|^2 |v|^2) (cross-multiplied, no root): a cosine near 1 cannot
    // tell two small warpages apart.
    const double g0 = c0x * c0x + c0y * c0y + c0z * c0z, g1 = c1x * c1x + c1y * c1y + c1z * c1z;
    const double g2 = c2x * c2x + c2y * c2y + c2z * c2z, g3 = c3x * c3x + c3y * c3y + c3z * c3z;
    const double ntol = tol * lmax * lmax;
    const double ntol2 = ntol * ntol;
    const bool ok02 = (g1 > ntol2) & (g3 > ntol2), ok13 = (g0 > ntol2) & (g2 > ntol2);
    const double dot02 = c1x * c3x + c1y * c3y + c1z * c3z, dot13 = c0x * c2x + c0y * c2y + c0z * c2z;
    const double rr02 = g1 * g3, rr13 = g0 * g2;
    const double s02x = c1y * c3z - c1z * c3y, s02y = c1z * c3x - c1x * c3z, s02z = c1x * c3y - c1y * c3x;
    const double s13x = c0y * c2z - c0z * c2y, s13y = c0z * c2x - c0x * c2z, s13z = c0x * c2y - c0y * c2x;
    const double ss02 = s02x * s02x + s02y * s02y + s02z * s02z, ss13 = s13x * s13x + s13y * s13y + s13z * s13z;
    const bool acute02 = dot02 >= 0.0, acute13 = dot13 >= 0.0;
    const bool both_acute = acute02 & acute13;
    const bool larger_sine = ss13 * rr02 > ss02 * rr13;
    const bool smaller_cos = dot13 * std::fabs(dot13) * rr02 < dot02 * std::fabs(dot02) * rr13;
    const bool larger13 = (both_acute & larger_sine) | ((!both_acute) & (!acute13) & (acute02 | smaller_cos));
    const bool use13 = ok13 & ((!ok02) | larger13);
    const double wdot = use13 ? dot13 : dot02;
    const double len_c1 = std::sqrt(g1), len_c3 = std::sqrt(g3);
    const double wr = use13 ? std::sqrt(rr13) : len_c1 * len_c3;  // |u| |v|
    const double s2 = use13 ? ss13 : ss02;             // |u x v|^2
    // (1 - cos) / 2 = |u x v|^2 / (2 |u||v| (|u||v| + u.v)): the half-angle sine without cancellation.
    const double half_den = 2.0 * wr * (wr + std::fabs(wdot));

    // Batch inversions: one division serves several denominators (their product stays in range
    // for element sizes between about 1e-20 and 1e20 length units).
    const double da = nlen > 0.0 ? nlen : 1.0, db = qq > 0.0 ? qq : 1.0, dc = qmin > 0.0 ? qmin : 1.0;
    const double dd = dmax > 0.0 ? dmax : 1.0;
    const double pab = da * db, pcd = dc * dd;
    const double inv4 = 1.0 / (pab * pcd);
    const double inv_n = nlen > 0.0 ? db * pcd * inv4 : 0.0;
    const double inv_qq = qq > 0.0 ? da * pcd * inv4 : 0.0;
    const double inv_qmin = qmin > 0.0 ? dd * pab * inv4 : 0.0;
    const double inv_dmax = dmax > 0.0 ? dc * pab * inv4 : 0.0;
    const double de = wr > 0.0 ? wr : 1.0, df = half_den > 0.0 ? half_den : 1.0;
    const double inv2 = 1.0 / (de * df);
    const double inv_wr = wr > 0.0 ? df * inv2 : 0.0;
    const double inv_half = half_den > 0.0 ? de * inv2 : 0.0;

    out.v[idx(Metric::kArea)][i] = area;
    out.v[idx(Metric::kMinEdgeLength)][i] = lmin;
    // A true division: a 20 x 4 rectangle must report exactly 5 (thresholds are tested exactly).
    out.v[idx(Metric::kAspectRatio)][i] = lmin > 0.0 ? min2(lmax / (lmin > 0.0 ? lmin : 1.0), kHuge) : kHuge;
    // Verdict (VTK 9.1) quad aspect ratio: lmax (l0 + l1 + l2 + l3) / (2 (|c1| + |c3|)).
    const double split_area2 = len_c1 + len_c3;
    const bool aspect_defined = (!degenerate) & (split_area2 > 0.0);
    out.v[idx(Metric::kVerdictAspectRatio)][i] =
        aspect_defined ? min2(0.5 * lmax * ((l0 + l1) + (l2 + l3)) / (aspect_defined ? split_area2 : 1.0), kHuge) : kHuge;

    // Interior angles from the extreme cosines (acos is monotonic). A reflex corner (negative
    // signed area: a concave quad) is rare and left to fix_angles().
    const double cos0 = -(e3x * e0x + e3y * e0y + e3z * e0z) * il3 * il0;
    const double cos1 = -(e0x * e1x + e0y * e1y + e0z * e1z) * il0 * il1;
    const double cos2 = -(e1x * e2x + e1y * e2y + e1z * e2z) * il1 * il2;
    const double cos3 = -(e2x * e3x + e2y * e3y + e2z * e3z) * il2 * il3;
    const bool any_reflex = ((b0 < 0.0) | (b1 < 0.0)) | ((b2 < 0.0) | (b3 < 0.0));
    const double arg_min = max2(max2(cos0, cos1), max2(cos2, cos3));
    const double arg_max = min2(min2(cos0, cos1), min2(cos2, cos3));
    const double theta_min = (detail::kHalfPi - detail::asin_core(clamp_half(arg_min))) * kDegPerRad;
    const double theta_max = (detail::kHalfPi - detail::asin_core(clamp_half(arg_max))) * kDegPerRad;
    out.v[idx(Metric::kMinAngle)][i] = degenerate ? 0.0 : theta_min;
    out.v[idx(Metric::kMaxAngle)][i] = degenerate ? 180.0 : theta_max;

    // Warpage (HyperMesh) and Verdict's warpage (the smaller cosine, cubed).
    const double warp_cos = wdot * inv_wr;
    const bool warp_mid = std::fabs(warp_cos) <= 0.5;
    const double warp_r = detail::asin_core(warp_mid ? warp_cos : std::sqrt(s2 * inv_half));
    const double warp = (warp_mid ? detail::kHalfPi - warp_r : (warp_cos > 0.0 ? 2.0 * warp_r : detail::kPi - 2.0 * warp_r)) *
                        kDegPerRad;
    const bool warp_defined = (!degenerate) & (ok02 | ok13);
    out.v[idx(Metric::kWarpage)][i] = warp_defined ? warp : 0.0;
    out.v[idx(Metric::kVerdictWarpage)][i] = (ok02 & ok13) ? warp_cos * warp_cos * warp_cos : kTiny;

    // Skew (Verdict: |cos| of the axes' angle; HyperMesh: its asin) and Verdict's taper.
    const double skew_cos = min2(1.0, std::fabs(x1x * x2x + x1y * x2y + x1z * x2z) * inv_qq);
    out.v[idx(Metric::kVerdictSkew)][i] = skew_cos;
    out.v[idx(Metric::kSkew)][i] = degenerate ? 90.0 : detail::asin_core(min2(skew_cos, 0.5)) * kDegPerRad;
    const double hx = e0x + e2x, hy = e0y + e2y, hz = e0z + e2z;
    const double taper = std::sqrt((hx * hx + hy * hy + hz * hz) * inv_qmin);
    out.v[idx(Metric::kTaper)][i] = qmin > 0.0 ? min2(taper, kHuge) : kHuge;

    // Jacobian ratio and Verdict's scaled Jacobian (a_k / (|e_{k-1}| |e_k|)).
    const bool jac_defined = (!degenerate) & (dmax > 0.0);
    out.v[idx(Metric::kJacobian)][i] = jac_defined ? max2(-1.0, dmin * inv_dmax) : 0.0;
    const double sj = min2(min2(min2(1.0, b0 * il0 * il3 * inv_n), b1 * il1 * il0 * inv_n),
                           min2(b2 * il2 * il1 * inv_n, b3 * il3 * il2 * inv_n));
    out.v[idx(Metric::kScaledJacobian)][i] = lmin > 0.0 ? sj : 0.0;

    // LS-DYNA characteristic length (beta = 0) and the time step.
    double inv_lden = min2(min2(il0, il1), min2(il2, il3));  // 1 / lmax when no edge vanishes
    if constexpr (kDiagonal) {
      const double d02x = e0x + e1x, d02y = e0y + e1y, d02z = e0z + e1z;
      const double d13x = e1x + e2x, d13y = e1y + e2y, d13z = e1z + e2z;
      inv_lden = safe_inverse(std::sqrt(max2(d02x * d02x + d02y * d02y + d02z * d02z, d13x * d13x + d13y * d13y + d13z * d13z)));
    } else {
      inv_lden = lmin > 0.0 ? inv_lden : safe_inverse(lmax);
    }
    const double lchar = area * inv_lden;
    out.v[idx(Metric::kCharacteristicLength)][i] = lchar;
    out.v[idx(Metric::kTimeStep)][i] = lchar * in.inv_speed[i];

    out.shape[i] = (degenerate ? double{kShapeDegenerate} : 0.0) +
                   ((warp_defined & use13 & (warp > 0.0)) ? double{kShapeWarpDiagonal13} : 0.0);
    // Lanes for fix_angles().
    out.arg_min[i] = arg_min;
    out.arg_max[i] = arg_max;
    out.arg_skew[i] = skew_cos;
    out.fix[i] = degenerate ? 0.0
                            : (std::fabs(arg_min) > 0.5 ? 1.0 : 0.0) + (std::fabs(arg_max) > 0.5 ? 2.0 : 0.0) +
                                  (skew_cos > 0.5 ? 4.0 : 0.0) + (any_reflex ? 8.0 : 0.0);
  }
}

// The common quad with the arithmetic of quad_lanes() and none of its guards: a convex,
// non-degenerate shell (every corner normal above the degenerate tolerance, every signed corner
// area positive) whose two warpage splits both bend by less than 90 degrees and the chosen one by
// at most 60, with edges between 1e-9 and 1e9 length units (the batch inversions below stay in
// the double range). Such a lane needs no select per denominator, no reflex-corner logic and only
// the half-angle warpage formula. Every other lane gets bit kFixGeneral in out.fix and is
// recomputed by quad_lanes() in process_block(); the angle bits (1, 2, 4) are finished by
// fix_angles() as for quad_lanes(). Divisions and square roots are as few as in quad_lanes(): on
// the reference machine each costs as much as about ten other vector instructions.
template <bool kGauss, bool kDiagonal>
MW_KERNEL_CLONES void quad_fast_lanes(const BlockInput& in, BlockOutput& out) {
  constexpr double tol = kDegenerateRelTol;
  MW_IVDEP
  for (int i = 0; i < kLanes; ++i) {
    const double x0 = in.x[0][i], x1 = in.x[1][i], x2 = in.x[2][i], x3 = in.x[3][i];
    const double y0 = in.y[0][i], y1 = in.y[1][i], y2 = in.y[2][i], y3 = in.y[3][i];
    const double z0 = in.z[0][i], z1 = in.z[1][i], z2 = in.z[2][i], z3 = in.z[3][i];
    const double e0x = x1 - x0, e0y = y1 - y0, e0z = z1 - z0;
    const double e1x = x2 - x1, e1y = y2 - y1, e1z = z2 - z1;
    const double e2x = x3 - x2, e2y = y3 - y2, e2z = z3 - z2;
    const double e3x = x0 - x3, e3y = y0 - y3, e3z = z0 - z3;
    const double l0 = std::sqrt(e0x * e0x + e0y * e0y + e0z * e0z);
    const double l1 = std::sqrt(e1x * e1x + e1y * e1y + e1z * e1z);
    const double l2 = std::sqrt(e2x * e2x + e2y * e2y + e2z * e2z);
    const double l3 = std::sqrt(e3x * e3x + e3y * e3y + e3z * e3z);
    const double lmin = min2(min2(l0, l1), min2(l2, l3));
    const double lmax = max2(max2(l0, l1), max2(l2, l3));
    const double p01 = l0 * l1, p23 = l2 * l3;
    const double inv_p = 1.0 / (p01 * p23);
    const double il0 = l1 * p23 * inv_p, il1 = l0 * p23 * inv_p, il2 = l3 * p01 * inv_p, il3 = l2 * p01 * inv_p;
    const double c0x = e3y * e0z - e3z * e0y, c0y = e3z * e0x - e3x * e0z, c0z = e3x * e0y - e3y * e0x;
    const double c1x = e0y * e1z - e0z * e1y, c1y = e0z * e1x - e0x * e1z, c1z = e0x * e1y - e0y * e1x;
    const double c2x = e1y * e2z - e1z * e2y, c2y = e1z * e2x - e1x * e2z, c2z = e1x * e2y - e1y * e2x;
    const double c3x = e2y * e3z - e2z * e3y, c3y = e2z * e3x - e2x * e3z, c3z = e2x * e3y - e2y * e3x;
    const double nx = (c0x + c1x) + (c2x + c3x), ny = (c0y + c1y) + (c2y + c3y), nz = (c0z + c1z) + (c2z + c3z);
    const double nlen = std::sqrt(nx * nx + ny * ny + nz * nz);
    const double b0 = nx * c0x + ny * c0y + nz * c0z, b1 = nx * c1x + ny * c1y + nz * c1z;
    const double b2 = nx * c2x + ny * c2y + nz * c2z, b3 = nx * c3x + ny * c3y + nz * c3z;
    const double area = 0.25 * nlen;

    const double x1x = e0x - e2x, x1y = e0y - e2y, x1z = e0z - e2z;
    const double x2x = e1x - e3x, x2y = e1y - e3y, x2z = e1z - e3z;
    const double q1 = x1x * x1x + x1y * x1y + x1z * x1z, q2 = x2x * x2x + x2y * x2y + x2z * x2z;
    const double qq = std::sqrt(q1 * q2);
    const double qmin = min2(q1, q2);

    double d0 = b0, d1 = b1, d2 = b2, d3 = b3;
    if constexpr (kGauss) {
      constexpr double g = 0.57735026918962576451;  // 1 / sqrt(3)
      constexpr double wn = (1 + g) * (1 + g) / 4, ws = (1 - g * g) / 4, wf = (1 - g) * (1 - g) / 4;
      d0 = wn * b0 + ws * (b1 + b3) + wf * b2;
      d1 = wn * b1 + ws * (b2 + b0) + wf * b3;
      d2 = wn * b2 + ws * (b3 + b1) + wf * b0;
      d3 = wn * b3 + ws * (b0 + b2) + wf * b1;
    }
    const double dmin = min2(min2(d0, d1), min2(d2, d3));
    const double dmax = max2(max2(d0, d1), max2(d2, d3));

    // Warpage: both splits acute (else kFixGeneral), so the larger sine bends most.
    const double g0 = c0x * c0x + c0y * c0y + c0z * c0z, g1 = c1x * c1x + c1y * c1y + c1z * c1z;
    const double g2 = c2x * c2x + c2y * c2y + c2z * c2z, g3 = c3x * c3x + c3y * c3y + c3z * c3z;
    const double dot02 = c1x * c3x + c1y * c3y + c1z * c3z, dot13 = c0x * c2x + c0y * c2y + c0z * c2z;
    const double rr02 = g1 * g3, rr13 = g0 * g2;
    const double s02x = c1y * c3z - c1z * c3y, s02y = c1z * c3x - c1x * c3z, s02z = c1x * c3y - c1y * c3x;
    const double s13x = c0y * c2z - c0z * c2y, s13y = c0z * c2x - c0x * c2z, s13z = c0x * c2y - c0y * c2x;
    const double ss02 = s02x * s02x + s02y * s02y + s02z * s02z, ss13 = s13x * s13x + s13y * s13y + s13z * s13z;
    const bool use13 = ss13 * rr02 > ss02 * rr13;
    const double wdot = use13 ? dot13 : dot02;
    const double len_c1 = std::sqrt(g1), len_c3 = std::sqrt(g3);
    const double wr = use13 ? std::sqrt(rr13) : len_c1 * len_c3;
    const double s2 = use13 ? ss13 : ss02;
    const double half_den = 2.0 * wr * (wr + wdot);

    const double ntol = tol * lmax * lmax;
    const double lmin_ok = max2(tol * lmax, 1e-9), gmin = min2(min2(g0, g1), min2(g2, g3));
    const double bmin = min2(min2(b0, b1), min2(b2, b3)), dot_min = min2(dot02, dot13);
    const bool sized = (lmin > lmin_ok) & (lmax < 1e9) & (area > ntol);
    const bool shaped = (gmin > ntol * ntol) & (bmin > 0.0) & (dot_min >= 0.0) & (wdot >= 0.5 * wr);
    const bool fast = sized & shaped;

    // Batch inversions as in quad_lanes().
    const double pab = nlen * qq, pcd = qmin * dmax;
    const double inv4 = 1.0 / (pab * pcd);
    const double inv_n = qq * pcd * inv4, inv_qq = nlen * pcd * inv4;
    const double inv_qmin = dmax * pab * inv4, inv_dmax = qmin * pab * inv4;
    const double inv2 = 1.0 / (wr * half_den);
    const double inv_wr = half_den * inv2, inv_half = wr * inv2;

    out.v[idx(Metric::kArea)][i] = area;
    out.v[idx(Metric::kMinEdgeLength)][i] = lmin;
    out.v[idx(Metric::kAspectRatio)][i] = lmax / lmin;
    out.v[idx(Metric::kVerdictAspectRatio)][i] = 0.5 * lmax * ((l0 + l1) + (l2 + l3)) / (len_c1 + len_c3);

    const double cos0 = -(e3x * e0x + e3y * e0y + e3z * e0z) * il3 * il0;
    const double cos1 = -(e0x * e1x + e0y * e1y + e0z * e1z) * il0 * il1;
    const double cos2 = -(e1x * e2x + e1y * e2y + e1z * e2z) * il1 * il2;
    const double cos3 = -(e2x * e3x + e2y * e3y + e2z * e3z) * il2 * il3;
    const double arg_min = max2(max2(cos0, cos1), max2(cos2, cos3));
    const double arg_max = min2(min2(cos0, cos1), min2(cos2, cos3));
    out.v[idx(Metric::kMinAngle)][i] = (detail::kHalfPi - detail::asin_core(clamp_half(arg_min))) * kDegPerRad;
    out.v[idx(Metric::kMaxAngle)][i] = (detail::kHalfPi - detail::asin_core(clamp_half(arg_max))) * kDegPerRad;

    const double warp_cos = wdot * inv_wr;
    const double warp = 2.0 * detail::asin_core(std::sqrt(s2 * inv_half)) * kDegPerRad;
    out.v[idx(Metric::kWarpage)][i] = warp;
    out.v[idx(Metric::kVerdictWarpage)][i] = warp_cos * warp_cos * warp_cos;

    const double skew_cos = min2(1.0, std::fabs(x1x * x2x + x1y * x2y + x1z * x2z) * inv_qq);
    out.v[idx(Metric::kVerdictSkew)][i] = skew_cos;
    out.v[idx(Metric::kSkew)][i] = detail::asin_core(min2(skew_cos, 0.5)) * kDegPerRad;
    const double hx = e0x + e2x, hy = e0y + e2y, hz = e0z + e2z;
    out.v[idx(Metric::kTaper)][i] = std::sqrt((hx * hx + hy * hy + hz * hz) * inv_qmin);

    out.v[idx(Metric::kJacobian)][i] = dmin * inv_dmax;
    const double sj = min2(min2(min2(1.0, b0 * il0 * il3 * inv_n), b1 * il1 * il0 * inv_n),
                           min2(b2 * il2 * il1 * inv_n, b3 * il3 * il2 * inv_n));
    out.v[idx(Metric::kScaledJacobian)][i] = sj;

    double inv_lden = min2(min2(il0, il1), min2(il2, il3));  // 1 / lmax
    if constexpr (kDiagonal) {
      const double d02x = e0x + e1x, d02y = e0y + e1y, d02z = e0z + e1z;
      const double d13x = e1x + e2x, d13y = e1y + e2y, d13z = e1z + e2z;
      inv_lden = 1.0 / std::sqrt(max2(d02x * d02x + d02y * d02y + d02z * d02z, d13x * d13x + d13y * d13y + d13z * d13z));
    }
    const double lchar = area * inv_lden;
    out.v[idx(Metric::kCharacteristicLength)][i] = lchar;
    out.v[idx(Metric::kTimeStep)][i] = lchar * in.inv_speed[i];

    out.shape[i] = (use13 & (warp > 0.0)) ? double{kShapeWarpDiagonal13} : 0.0;
    out.arg_min[i] = arg_min;
    out.arg_max[i] = arg_max;
    out.arg_skew[i] = skew_cos;
    out.fix[i] = !fast ? double{kFixGeneral}
                       : (std::fabs(arg_min) > 0.5 ? 1.0 : 0.0) + (std::fabs(arg_max) > 0.5 ? 2.0 : 0.0) +
                             (skew_cos > 0.5 ? 4.0 : 0.0);
  }
}

// Finishes the angles of the lanes quad_lanes() listed: the general fast_acos / fast_asin beyond
// |cos| = 1/2, the reference definition for concave quads (reflex corners).
void fix_angles(int count, const BlockInput& in, const MetricOptions& options, BlockOutput& out) {
  for (int i = 0; i < count; ++i) {
    const int f = static_cast<int>(out.fix[i]);
    if (f == 0 || f >= kFixGeneral) continue;  // kFixGeneral: recomputed by quad_lanes()
    if (f & 8) {
      std::array<std::array<double, 3>, 4> p{};
      for (int k = 0; k < 4; ++k) p[k] = {in.x[k][i], in.y[k][i], in.z[k][i]};
      const ElementMetrics m = compute_element_metrics(p, false, options, 1.0);
      out.v[idx(Metric::kMinAngle)][i] = m[Metric::kMinAngle];
      out.v[idx(Metric::kMaxAngle)][i] = m[Metric::kMaxAngle];
    } else {
      if (f & 1) out.v[idx(Metric::kMinAngle)][i] = detail::fast_acos(out.arg_min[i]) * kDegPerRad;
      if (f & 2) out.v[idx(Metric::kMaxAngle)][i] = detail::fast_acos(out.arg_max[i]) * kDegPerRad;
    }
    if (f & 4) out.v[idx(Metric::kSkew)][i] = detail::fast_asin_positive(out.arg_skew[i]) * kDegPerRad;
  }
}

// Triangle metrics of the first `n` lanes (corners 0..2).
MW_KERNEL_CLONES void tria_lanes(const BlockInput& in, int n, BlockOutput& out) {
  constexpr double tol = kDegenerateRelTol;
  constexpr double kSqrt3 = 1.7320508075688772935;
  MW_IVDEP
  for (int i = 0; i < n; ++i) {
    const double x0 = in.x[0][i], x1 = in.x[1][i], x2 = in.x[2][i];
    const double y0 = in.y[0][i], y1 = in.y[1][i], y2 = in.y[2][i];
    const double z0 = in.z[0][i], z1 = in.z[1][i], z2 = in.z[2][i];
    const double e0x = x1 - x0, e0y = y1 - y0, e0z = z1 - z0;
    const double e1x = x2 - x1, e1y = y2 - y1, e1z = z2 - z1;
    const double e2x = x0 - x2, e2y = y0 - y2, e2z = z0 - z2;
    const double q0 = e0x * e0x + e0y * e0y + e0z * e0z;
    const double q1 = e1x * e1x + e1y * e1y + e1z * e1z;
    const double q2 = e2x * e2x + e2y * e2y + e2z * e2z;
    const double l0 = std::sqrt(q0), l1 = std::sqrt(q1), l2 = std::sqrt(q2);
    const double lmin = min2(min2(l0, l1), l2), lmax = max2(max2(l0, l1), l2);
    const double il0 = safe_inverse(l0), il1 = safe_inverse(l1), il2 = safe_inverse(l2);
    const double nx = e0y * e1z - e0z * e1y, ny = e0z * e1x - e0x * e1z, nz = e0x * e1y - e0y * e1x;
    const double nlen = std::sqrt(nx * nx + ny * ny + nz * nz);
    const double area = 0.5 * nlen;
    const bool degenerate = !(lmin > tol * lmax) | !(area > tol * lmax * lmax);

    out.v[idx(Metric::kArea)][i] = area;
    out.v[idx(Metric::kMinEdgeLength)][i] = lmin;
    out.v[idx(Metric::kAspectRatio)][i] = lmin > 0.0 ? min2(lmax / (lmin > 0.0 ? lmin : 1.0), kHuge) : kHuge;
    const double inv_n = safe_inverse(nlen);
    out.v[idx(Metric::kVerdictAspectRatio)][i] =
        degenerate ? kHuge : min2(kSqrt3 / 6.0 * lmax * (l0 + l1 + l2) * inv_n, kHuge);

    const double cos0 = -(e2x * e0x + e2y * e0y + e2z * e0z) * il2 * il0;
    const double cos1 = -(e0x * e1x + e0y * e1y + e0z * e1z) * il0 * il1;
    const double cos2 = -(e1x * e2x + e1y * e2y + e1z * e2z) * il1 * il2;
    const double min_angle = detail::fast_acos(max2(max2(cos0, cos1), cos2)) * kDegPerRad;
    const double max_angle = detail::fast_acos(min2(min2(cos0, cos1), cos2)) * kDegPerRad;
    out.v[idx(Metric::kMinAngle)][i] = degenerate ? 0.0 : min_angle;
    out.v[idx(Metric::kMaxAngle)][i] = degenerate ? 180.0 : max_angle;
    out.v[idx(Metric::kWarpage)][i] = 0.0;
    out.v[idx(Metric::kVerdictWarpage)][i] = 1.0;
    out.v[idx(Metric::kVerdictSkew)][i] = 0.0;
    out.v[idx(Metric::kTaper)][i] = 0.0;

    // Skew: medians (doubled) m_k = e_k - e_{k-1} against the opposite edge e_{k+1}.
    const double m0x = e0x - e2x, m0y = e0y - e2y, m0z = e0z - e2z;
    const double m1x = e1x - e0x, m1y = e1y - e0y, m1z = e1z - e0z;
    const double m2x = e2x - e1x, m2y = e2y - e1y, m2z = e2z - e1z;
    const double dd0 = std::sqrt((m0x * m0x + m0y * m0y + m0z * m0z) * q1);
    const double dd1 = std::sqrt((m1x * m1x + m1y * m1y + m1z * m1z) * q2);
    const double dd2 = std::sqrt((m2x * m2x + m2y * m2y + m2z * m2z) * q0);
    const double s0 = std::fabs(m0x * e1x + m0y * e1y + m0z * e1z) * safe_inverse(dd0);
    const double s1 = std::fabs(m1x * e2x + m1y * e2y + m1z * e2z) * safe_inverse(dd1);
    const double s2 = std::fabs(m2x * e0x + m2y * e0y + m2z * e0z) * safe_inverse(dd2);
    const double skew = detail::fast_asin_positive(min2(1.0, max2(max2(s0, s1), s2))) * kDegPerRad;
    out.v[idx(Metric::kSkew)][i] = degenerate ? 90.0 : skew;

    out.v[idx(Metric::kJacobian)][i] = degenerate ? 0.0 : 1.0;
    const double pmax = max2(max2(l0 * l1, l1 * l2), l2 * l0);
    out.v[idx(Metric::kScaledJacobian)][i] = 2.0 / kSqrt3 * nlen * safe_inverse(pmax);
    const double lchar = nlen * safe_inverse(lmax);
    out.v[idx(Metric::kCharacteristicLength)][i] = lchar;
    out.v[idx(Metric::kTimeStep)][i] = lchar * in.inv_speed[i];
    out.shape[i] = double{kShapeTriangle} + (degenerate ? double{kShapeDegenerate} : 0.0);
  }
}

struct Context {
  const ShellGeometry& g;
  const MetricOptions& options;
  double default_inv_speed;
  std::span<const double> part_inv_speed;  // 1 / options.part_wave_speed
};

// The caller's arrays, double or float.
template <class T>
struct Output {
  std::array<T*, kM> values;
  std::uint8_t* shape;
};

void run_fast_quads(const Context& c, const BlockInput& in, BlockOutput& out) {
  const bool gauss = c.options.jacobian_sampling == JacobianSampling::kGaussPoints;
  const bool diag = c.options.time_step_length == TimeStepLength::kLongestDiagonal;
  if (gauss) {
    diag ? quad_fast_lanes<true, true>(in, out) : quad_fast_lanes<true, false>(in, out);
  } else {
    diag ? quad_fast_lanes<false, true>(in, out) : quad_fast_lanes<false, false>(in, out);
  }
}

void run_quads(const Context& c, const BlockInput& in, int n, BlockOutput& out) {
  const bool gauss = c.options.jacobian_sampling == JacobianSampling::kGaussPoints;
  const bool diag = c.options.time_step_length == TimeStepLength::kLongestDiagonal;
  if (gauss) {
    diag ? quad_lanes<true, true>(in, n, out) : quad_lanes<true, false>(in, n, out);
  } else {
    diag ? quad_lanes<false, true>(in, n, out) : quad_lanes<false, false>(in, n, out);
  }
}

inline void copy_lane(const BlockInput& from, int i, int corners, BlockInput& to, int j) {
  for (int k = 0; k < corners; ++k) {
    to.x[k][j] = from.x[k][i];
    to.y[k][j] = from.y[k][i];
    to.z[k][j] = from.z[k][i];
  }
  to.inv_speed[j] = from.inv_speed[i];
}

inline void take_lanes(const BlockOutput& from, const int* lane, int n, BlockOutput& to) {
  for (int k = 0; k < n; ++k) {
    const int i = lane[k];
    for (int m = 0; m < kM; ++m) to.v[m][i] = from.v[m][k];
    to.shape[i] = from.shape[k];
  }
}

// Copies `count` results to `to`: non-temporal stores where aligned (see stream_copy).
inline void store_block(const double* from, int count, bool stream, double* to) {
  if (stream) stream_copy(from, count, to);
  else std::copy(from, from + count, to);
}

// Loads from[a] and from[b] into to[0], to[1]. The gather is bound by stores (one per cycle on
// the reference machine): paired lanes halve them.
inline void load_pair(const double* from, std::uint32_t a, std::uint32_t b, double* to) {
#if defined(__SSE2__)
  _mm_store_pd(to, _mm_loadh_pd(_mm_load_sd(from + a), from + b));
#else
  to[0] = from[a];
  to[1] = from[b];
#endif
}

inline double inv_speed_of(const Context& c, std::uint32_t shell) {
  const std::size_t parts = c.part_inv_speed.size();
  return (parts != 0 && c.g.part[shell] < parts) ? c.part_inv_speed[c.g.part[shell]] : c.default_inv_speed;
}

// Corner coordinates and inverse wave speeds of shells shell_of(0 .. count-1) into `in`; unused
// lanes repeat the last shell so the lane loops always run kLanes wide. Returns the triangles
// among the `count` shells, bit i for shell_of(i).
template <class ShellOf>
std::uint64_t gather(const Context& c, int count, ShellOf shell_of, BlockInput& in) {
  static_assert(kLanes % 2 == 0 && kLanes <= 64);
  const double* x = c.g.x.data();
  const double* y = c.g.y.data();
  const double* z = c.g.z.data();
  std::uint64_t tri = 0;
  for (int i = 0; i < kLanes; i += 2) {
    const std::uint32_t ea = shell_of(i < count ? i : count - 1), eb = shell_of(i + 1 < count ? i + 1 : count - 1);
    // Copies: the vector stores below may alias anything, so references would be read again.
    const std::array<std::uint32_t, 4> na = c.g.nodes[ea], nb = c.g.nodes[eb];
    for (int k = 0; k < 4; ++k) {
      load_pair(x, na[k], nb[k], &in.x[k][i]);
      load_pair(y, na[k], nb[k], &in.y[k][i]);
      load_pair(z, na[k], nb[k], &in.z[k][i]);
    }
    in.inv_speed[i] = inv_speed_of(c, ea);
    in.inv_speed[i + 1] = inv_speed_of(c, eb);
    tri |= static_cast<std::uint64_t>((na[3] == na[2]) && i < count) << i;
    tri |= static_cast<std::uint64_t>((nb[3] == nb[2]) && i + 1 < count) << (i + 1);
  }
  return tri;
}

// Corner coordinates and inverse wave speed of one shell into lane j of `to` (the lanes the float
// lanes leave to the double kernels).
inline void gather_lane(const Context& c, std::uint32_t shell, int corners, BlockInput& to, int j) {
  const std::array<std::uint32_t, 4> n = c.g.nodes[shell];
  for (int k = 0; k < corners; ++k) {
    to.x[k][j] = c.g.x[n[k]];
    to.y[k][j] = c.g.y[n[k]];
    to.z[k][j] = c.g.z[n[k]];
  }
  to.inv_speed[j] = inv_speed_of(c, shell);
}

// The float lanes' edges (BlockEdgesF::e, unscale, in_range) for the shells shell[0 .. kLanes-1],
// four lanes at a time: the edges formed in double and rounded to float in pairs of lanes, then
// scaled on the four (edge_scale() on SSE2 vectors). The gather is bound by stores: this stores
// each edge once, as floats, where a gather of the double coordinates would store them, read them
// again to form the edges and store those. An AVX2 clone beside the baseline one: the same SSE2
// code in three-operand form needs no register copies. Returns the triangles, bit i for shell[i].
MW_KERNEL_CLONES std::uint64_t gather_edge_lanes(const double* const (&coord)[3], const std::array<std::uint32_t, 4>* nodes,
                                                  const std::uint32_t* shell, BlockEdgesF& in) {
  static_assert(kLanes % 4 == 0 && kLanes <= 64);
  std::uint64_t tri = 0;
  for (int i = 0; i < kLanes; i += 4) {
    std::array<std::uint32_t, 4> n[4];
    for (int j = 0; j < 4; ++j) {
      n[j] = nodes[shell[i + j]];
      tri |= static_cast<std::uint64_t>(n[j][3] == n[j][2]) << (i + j);
    }
#if defined(__SSE2__)
    __m128 e[4][3];  // edge k, component d, lanes i .. i+3
    for (int d = 0; d < 3; ++d) {
      const double* p = coord[d];
      __m128d a[4], b[4];  // corner k of lanes i, i+1 and of lanes i+2, i+3
      for (int k = 0; k < 4; ++k) {
        a[k] = _mm_loadh_pd(_mm_load_sd(p + n[0][k]), p + n[1][k]);
        b[k] = _mm_loadh_pd(_mm_load_sd(p + n[2][k]), p + n[3][k]);
      }
      for (int k = 0; k < 4; ++k)
        e[k][d] = _mm_movelh_ps(_mm_cvtpd_ps(_mm_sub_pd(a[(k + 1) & 3], a[k])), _mm_cvtpd_ps(_mm_sub_pd(b[(k + 1) & 3], b[k])));
    }
    // edge_scale() on four lanes, the sum in the order of the scalar code.
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    auto f = [&](int k, int d) { return _mm_and_ps(e[k][d], abs_mask); };
    const __m128 sum = _mm_add_ps(
        _mm_add_ps(_mm_add_ps(_mm_add_ps(f(0, 0), f(0, 1)), _mm_add_ps(f(0, 2), f(1, 0))),
                   _mm_add_ps(_mm_add_ps(f(1, 1), f(1, 2)), _mm_add_ps(f(2, 0), f(2, 1)))),
        _mm_add_ps(_mm_add_ps(f(2, 2), f(3, 0)), _mm_add_ps(f(3, 1), f(3, 2))));
    const __m128i ex = _mm_sub_epi32(_mm_srli_epi32(_mm_castps_si128(sum), 23), _mm_set1_epi32(127));
    const __m128i ok = _mm_andnot_si128(_mm_or_si128(_mm_cmplt_epi32(ex, _mm_set1_epi32(-40)), _mm_cmpgt_epi32(ex, _mm_set1_epi32(40))),
                                        _mm_set1_epi32(-1));
    const __m128i k = _mm_and_si128(ok, ex);
    const __m128 scale = _mm_castsi128_ps(_mm_and_si128(ok, _mm_slli_epi32(_mm_sub_epi32(_mm_set1_epi32(127), k), 23)));
    _mm_store_ps(&in.unscale[i], _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(_mm_set1_epi32(127), k), 23)));
    _mm_store_ps(&in.in_range[i], _mm_and_ps(_mm_castsi128_ps(ok), _mm_set1_ps(1.0f)));
    for (int k2 = 0; k2 < 4; ++k2)
      for (int d = 0; d < 3; ++d) _mm_store_ps(&in.e[k2][d][i], _mm_mul_ps(e[k2][d], scale));
#else
    for (int j = 0; j < 4; ++j) {
      float e[4][3];
      float sum[6];
      for (int k = 0; k < 4; ++k)
        for (int d = 0; d < 3; ++d) e[k][d] = static_cast<float>(coord[d][n[j][(k + 1) & 3]] - coord[d][n[j][k]]);
      for (int q = 0; q < 6; ++q) sum[q] = std::fabs(e[(2 * q) / 3][(2 * q) % 3]) + std::fabs(e[(2 * q + 1) / 3][(2 * q + 1) % 3]);
      const EdgeScale s = edge_scale(((sum[0] + sum[1]) + (sum[2] + sum[3])) + (sum[4] + sum[5]));
      for (int k = 0; k < 4; ++k)
        for (int d = 0; d < 3; ++d) in.e[k][d][i + j] = e[k][d] * s.scale;
      in.unscale[i + j] = s.unscale;
      in.in_range[i + j] = s.in_range;
    }
#endif
  }
  return tri;
}

// The float lanes' input (BlockEdgesF) for shells shell_of(0 .. count-1); unused lanes repeat the
// last shell. Returns the triangles among the `count` shells, bit i for shell_of(i).
template <class ShellOf>
std::uint64_t gather_edges(const Context& c, int count, ShellOf shell_of, BlockEdgesF& in) {
  auto speed_f = [](double inv_speed) { return static_cast<float>(inv_speed < 1e38 ? inv_speed : 1e38); };
  std::uint32_t shell[kLanes];
  for (int i = 0; i < kLanes; ++i) shell[i] = shell_of(i < count ? i : count - 1);
  if (c.part_inv_speed.empty()) {
    const float v = speed_f(c.default_inv_speed);
    for (int i = 0; i < kLanes; ++i) in.inv_speed[i] = v;
  } else {
    for (int i = 0; i < kLanes; ++i) in.inv_speed[i] = speed_f(inv_speed_of(c, shell[i]));
  }
  const double* const coord[3] = {c.g.x.data(), c.g.y.data(), c.g.z.data()};
  const std::uint64_t tri = gather_edge_lanes(coord, c.g.nodes.data(), shell, in);
  return count < 64 ? tri & ((std::uint64_t{1} << count) - 1) : tri;
}

inline void take_lanes(const BlockOutput& from, const int* lane, int n, BlockOutputF& to) {
  for (int k = 0; k < n; ++k) {
    const int i = lane[k];
    for (int m = 0; m < kM; ++m) to.v[m][i] = static_cast<float>(from.v[m][k]);
    to.shape[i] = static_cast<float>(from.shape[k]);
  }
}

#if defined(MW_HAVE_TARGET_AVX)
// 32-byte non-temporal stores where the CPU has AVX. The float pass writes 61 bytes per shell;
// a stream test on this machine wrote 60 MB in 4 ms of one core with 32-byte stores against
// 9-10 ms with 16-byte ones. `to` is 16-byte aligned (the caller checks).
MW_TARGET_AVX void stream_floats_avx(const float* from, int count, float* to) {
  int i = 0;
  if ((reinterpret_cast<std::uintptr_t>(to) & 31) != 0 && count >= 4) {
    _mm_stream_ps(to, _mm_loadu_ps(from));
    i = 4;
  }
  for (; i + 8 <= count; i += 8) _mm256_stream_ps(to + i, _mm256_loadu_ps(from + i));
  for (; i + 4 <= count; i += 4) _mm_stream_ps(to + i, _mm_loadu_ps(from + i));
  for (; i < count; ++i) to[i] = from[i];
}

#endif

inline void store_block(const float* from, int count, bool stream, float* to) {
#if defined(MW_HAVE_TARGET_AVX)
  if (stream && (reinterpret_cast<std::uintptr_t>(to) & 15) == 0 && cpu_has_avx()) {
    stream_floats_avx(from, count, to);
    return;
  }
#endif
#if defined(__SSE2__)
  if (stream && (reinterpret_cast<std::uintptr_t>(to) & 15) == 0) {
    int i = 0;
    for (; i + 4 <= count; i += 4) _mm_stream_ps(to + i, _mm_load_ps(from + i));
    for (; i < count; ++i) to[i] = from[i];
    return;
  }
#endif
  std::copy(from, from + count, to);
}

// Shape bits (small whole numbers held as V) to bytes; sixteen at a time for floats (a lane
// loop converts and stores them one by one).
template <class V>
inline void store_shape(const V* from, int count, std::uint8_t* to) {
  int i = 0;
#if defined(__SSE2__)
  if constexpr (std::is_same_v<V, float>) {
    for (; i + 16 <= count; i += 16) {
      const __m128i a = _mm_packs_epi32(_mm_cvttps_epi32(_mm_loadu_ps(from + i)), _mm_cvttps_epi32(_mm_loadu_ps(from + i + 4)));
      const __m128i b = _mm_packs_epi32(_mm_cvttps_epi32(_mm_loadu_ps(from + i + 8)), _mm_cvttps_epi32(_mm_loadu_ps(from + i + 12)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(to + i), _mm_packus_epi16(a, b));
    }
  }
#endif
  for (; i < count; ++i) to[i] = static_cast<std::uint8_t>(from[i]);
}

// Writes a block's results (kind V, the caller's arrays' kind) with one copy per run of
// consecutive shells: the whole block when `first` >= 0 (the full pass, non-temporal when
// `stream`), else the runs of the list (a sorted list's blocks hold a few, e.g. two rows of a
// drag), so no metric is scattered value by value.
template <class V, class ShellOf>
void store_runs(const V (&v)[kM][kLanes], const V* shape, const Output<V>& dst, int count, std::int64_t first, bool stream,
                ShellOf shell_of) {
  int begin[kLanes + 1];
  int runs = 0;
  if (first >= 0) {
    begin[runs++] = 0;
  } else {
    for (int i = 0; i < count; ++i)
      if (i == 0 || shell_of(i) != shell_of(i - 1) + 1) begin[runs++] = i;
  }
  begin[runs] = count;
  for (int r = 0; r < runs; ++r) {
    const int s = begin[r], len = begin[r + 1] - s;
    const std::size_t to = first >= 0 ? static_cast<std::size_t>(first) : shell_of(s);
    for (int m = 0; m < kM; ++m) store_block(v[m] + s, len, stream && first >= 0, dst.values[m] + to);
    store_shape(shape + s, len, dst.shape + to);
  }
}

// The block for float results: quads on the float lanes (metric_kernel_float.cpp), the lanes they
// leave and the triangles in double as in process_block_double(), rounded once.
template <class ShellOf>
void process_block_float(const Context& c, const Output<float>& dst, int count, std::int64_t first, bool stream,
                         ShellOf shell_of) {
  BlockEdgesF in;
  const std::uint64_t tri = gather_edges(c, count, shell_of, in);
  BlockOutputF out;
  // Most blocks have no lane for the double kernels: then no lane list is made.
  if (float_quad_lanes(in, count, c.options, out) > 0 || tri != 0) {
    // The lanes for the double kernels, listed without a branch per lane.
    int quad_lane[kLanes], tri_lane[kLanes];
    int nq = 0, nt = 0;
    for (int i = 0; i < count; ++i) {
      const bool t = (tri >> i) & 1;
      quad_lane[nq] = i;
      tri_lane[nt] = i;
      nq += (out.fix[i] >= float{kFixGeneral}) & !t;
      nt += t;
    }
    BlockInput sub_in;
    BlockOutput sub_out;
    if (nq > 0) {
      for (int k = 0; k < nq; ++k) gather_lane(c, shell_of(quad_lane[k]), 4, sub_in, k);
      run_quads(c, sub_in, nq, sub_out);
      fix_angles(nq, sub_in, c.options, sub_out);
      take_lanes(sub_out, quad_lane, nq, out);
    }
    if (nt > 0) {
      for (int k = 0; k < nt; ++k) gather_lane(c, shell_of(tri_lane[k]), 3, sub_in, k);
      tria_lanes(sub_in, nt, sub_out);
      take_lanes(sub_out, tri_lane, nt, out);
    }
  }
  store_runs(out.v, out.shape, dst, count, first, stream, shell_of);
}

// Computes shells shell_of(0 .. count-1) (count <= kLanes) and writes their entries. `first`:
// the index of shell_of(0) when the shells are known to be consecutive (the full pass), else -1
// (a list: see store_runs). Every quad lane takes quad_fast_lanes(); the lanes
// it leaves (out.fix) and the triangles are packed into a second block for quad_lanes() and
// tria_lanes().
template <class ShellOf>
void process_block_double(const Context& c, const Output<double>& dst, int count, std::int64_t first, bool stream, ShellOf shell_of) {
  BlockInput in;
  BlockOutput out;
  BlockInput sub_in;
  BlockOutput sub_out;
  int sub_lane[kLanes];
  const std::uint64_t tri = gather(c, count, shell_of, in);
  run_fast_quads(c, in, out);
  fix_angles(count, in, c.options, out);
  int n = 0;
  for (int i = 0; i < count; ++i)
    if (out.fix[i] >= kFixGeneral && !((tri >> i) & 1)) {
      copy_lane(in, i, 4, sub_in, n);
      sub_lane[n++] = i;
    }
  if (n > 0) {
    run_quads(c, sub_in, n, sub_out);
    fix_angles(n, sub_in, c.options, sub_out);
    take_lanes(sub_out, sub_lane, n, out);
  }
  n = 0;
  for (int i = 0; i < count; ++i)
    if ((tri >> i) & 1) {
      copy_lane(in, i, 3, sub_in, n);
      sub_lane[n++] = i;
    }
  if (n > 0) {
    tria_lanes(sub_in, n, sub_out);
    take_lanes(sub_out, sub_lane, n, out);
  }
  store_runs(out.v, out.shape, dst, count, first, stream, shell_of);
}

template <class T, class ShellOf>
void process_block(const Context& c, const Output<T>& dst, int count, std::int64_t first, bool stream, ShellOf shell_of) {
  if constexpr (std::is_same_v<T, float>) {
    process_block_float(c, dst, count, first, stream, shell_of);
  } else {
    process_block_double(c, dst, count, first, stream, shell_of);
  }
}

double default_inv_speed(const MetricOptions& options) {
  return 1.0 / (options.wave_speed > 0.0 ? options.wave_speed : wave_speed(Material{}));
}

template <class Spans>
auto output_of(const Spans& spans) {
  using T = typename std::remove_cvref_t<decltype(spans.values[0])>::value_type;
  Output<T> o{};
  for (int m = 0; m < kM; ++m) o.values[m] = spans.values[m].data();
  o.shape = spans.shape.data();
  return o;
}

template <class Spans>
void compute_all(const ShellGeometry& g, const MetricOptions& options, const Spans& spans) {
  const std::size_t n = g.nodes.size();
  std::vector<double> inv_speed(g.part.empty() ? 0 : options.part_wave_speed.size());
  for (std::size_t p = 0; p < inv_speed.size(); ++p) inv_speed[p] = 1.0 / options.part_wave_speed[p];
  const Context c{g, options, default_inv_speed(options), inv_speed};
  const auto out = output_of(spans);
  const std::size_t blocks = (n + kLanes - 1) / kLanes;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const std::size_t first = b * kLanes;
      const int count = static_cast<int>(std::min<std::size_t>(kLanes, n - first));
      process_block(c, out, count, static_cast<std::int64_t>(first), true,
                    [first](int i) { return static_cast<std::uint32_t>(first + i); });
    }
    store_fence();
  });
}

template <class Spans>
void compute_list(const ShellGeometry& g, std::span<const std::uint32_t> shells, const MetricOptions& options,
                  const Spans& spans) {
  const std::size_t n = shells.size();
  std::vector<double> inv_speed(g.part.empty() ? 0 : options.part_wave_speed.size());
  for (std::size_t p = 0; p < inv_speed.size(); ++p) inv_speed[p] = 1.0 / options.part_wave_speed[p];
  const Context c{g, options, default_inv_speed(options), inv_speed};
  const auto out = output_of(spans);
  const std::size_t blocks = (n + kLanes - 1) / kLanes;
  const std::uint32_t* list = shells.data();
  auto body = [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b != r.end(); ++b) {
      const std::size_t first = b * kLanes;
      const int count = static_cast<int>(std::min<std::size_t>(kLanes, n - first));
      process_block(c, out, count, -1, false, [list, first](int i) { return list[first + i]; });
    }
  };
  // Short lists (an interactive drag) are cheaper on the calling thread than handed to TBB.
  constexpr std::size_t kParallelBlocks = 64;
  if (blocks < kParallelBlocks) {
    body(tbb::blocked_range<std::size_t>(0, blocks));
  } else {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 16), body);
  }
}

}  // namespace

void compute_metrics(const ShellGeometry& g, const MetricOptions& options, const MetricSpans& out) {
  compute_all(g, options, out);
}

void compute_metrics(const ShellGeometry& g, const MetricOptions& options, const FloatMetricSpans& out) {
  compute_all(g, options, out);
}

void compute_metrics(const ShellGeometry& g, std::span<const std::uint32_t> shells, const MetricOptions& options,
                     const MetricSpans& out) {
  compute_list(g, shells, options, out);
}

void compute_metrics(const ShellGeometry& g, std::span<const std::uint32_t> shells, const MetricOptions& options,
                     const FloatMetricSpans& out) {
  compute_list(g, shells, options, out);
}

}  // namespace mw::quality
