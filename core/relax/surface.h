// The original surface and feature curves that relaxed nodes are projected onto (paper,
// section 4.2: "we interpolate the original surface and the surface feature lines onto which
// we project the nodes").
//
// Surface: one local quadric height field per original node (a "patch"), fitted by weighted
// least squares to its edge and diagonal neighbours in a frame whose normal is refined by the
// fit's own slope. A node is projected onto the patch of its host, the nearest original node,
// found by walking from the previous host (coherence: hosts change rarely). A quadric has the
// curvature the flat facets lack: on a cylinder of radius 50 mm meshed at 5 mm its error is
// about 1e-4 mm where the facets sag 0.06 mm (see docs/relaxation.md for the choice).
//
// Feature lines: per line node a parabola through the node and its two line neighbours; a point
// between line nodes f and g lies on the blend (1 - t) P_f + t P_g of their parabolas, t the
// chord parameter: an interpolating C1 curve (parabolic blending, as in Catmull-Rom splines).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/base/compiler.h"
#include "core/base/vec3.h"
#include "core/features/features.h"

namespace mw::relax {

// One original surface node's patch, one cache line: the height field
// h(u, v) = c[0] u^2 + c[1] u v + c[2] v^2 along n, where (u, v) are the coordinates along t and
// n x t from the original position o. The frame is tilted at fit time until the slope at the
// node vanishes, so no linear terms are needed. Frame and coefficients are floats (they need
// ~1e-7 relative precision); the origin stays double.
struct alignas(64) SurfaceFrame {
  double o[3] = {0, 0, 0};
  float n[3] = {0, 0, 0};
  float t[3] = {0, 0, 0};
  float c[3] = {0, 0, 0};
  float reach2 = -1;  // squared distance beyond which a nearer host is looked for; < 0: no patch
};
static_assert(sizeof(SurfaceFrame) == 64);

// Parabola h(s) = alpha s^2 + beta s along `normal`, s along `tangent`, through the line node
// and its two line neighbours `prev`, `next` (kNoIndex for an end of the line).
struct CurvePiece {
  float tangent[3] = {0, 0, 0};
  float normal[3] = {0, 0, 0};
  float alpha = 0, beta = 0;
  std::uint32_t prev = kNoIndex, next = kNoIndex;
};

struct OriginalSurface {
  std::vector<double> x, y, z;             // original positions, all nodes
  std::vector<SurfaceFrame> frame;         // per node; a patch where reach2 >= 0
  std::vector<CurvePiece> curve;           // per node; valid for NodeKind::kLine and kCorner
  std::vector<features::NodeKind> kind;              // per node (copy of Features::kind)
  const Csr* walk = nullptr;               // node -> edge neighbours, for host walks

  Vec3 origin(std::uint32_t i) const { return {x[i], y[i], z[i]}; }
  bool has_patch(std::uint32_t i) const { return frame[i].reach2 >= 0; }
};

// Copies the original positions and fits a patch for every surface node whose byte in
// `want_patch` is set (one byte per node; empty = every surface node) and a curve piece for
// every line and corner node. TBB-parallel per node; deterministic.
OriginalSurface fit_original_surface(const Model& model, const Topology& topo, const features::Features& features,
                                     std::span<const std::uint8_t> want_patch = {});

// Inline and forced so: the step kernel's sweeps (step_kernel.cpp) compile them into each of
// their target clones. Left to the inliner, one of the two projections was called out of line
// (1e4 benchmark, callgrind: 9 % more instructions per step).
namespace detail {

inline constexpr int kMaxWalkSteps = 8;  // host walks are short: nodes move a fraction of an edge per step

inline Vec3 to_vec(const float v[3]) { return {v[0], v[1], v[2]}; }

// Point of node f's parabola at the parameter of c.
MW_ALWAYS_INLINE Vec3 eval_parabola(const OriginalSurface& os, std::uint32_t f, const Vec3& c) {
  const CurvePiece& cp = os.curve[f];
  const Vec3 o = os.origin(f), t = to_vec(cp.tangent), n = to_vec(cp.normal);
  const double s = dot(c - o, t);
  return o + t * s + n * ((static_cast<double>(cp.alpha) * s + cp.beta) * s);
}

}  // namespace detail

// The point of the host's patch above or below p (along the patch normal). `host` is updated
// by a walk to the nearest original surface node when p has left the host's reach. Reads
// `s` only: safe to call from many threads.
MW_ALWAYS_INLINE Vec3 project_to_surface(const OriginalSurface& s, std::uint32_t& host, const Vec3& p) {
  std::uint32_t h = host;
  auto origin = [&](std::uint32_t j) {
    const SurfaceFrame& f = s.frame[j];
    return Vec3{f.o[0], f.o[1], f.o[2]};
  };
  for (int step = 0; step < detail::kMaxWalkSteps; ++step) {
    double best = norm2(p - origin(h));
    if (best <= s.frame[h].reach2) break;
    std::uint32_t next = h;
    for (std::uint32_t j : s.walk->row(h)) {
      if (!s.has_patch(j)) continue;
      const double dj = norm2(p - origin(j));
      if (dj < best) {
        best = dj;
        next = j;
      }
    }
    if (next == h) break;
    h = next;
  }
  host = h;
  const SurfaceFrame& f = s.frame[h];
  const Vec3 o = origin(h), n = detail::to_vec(f.n), t = detail::to_vec(f.t), b = cross(n, t);
  const Vec3 d = p - o;
  const double u = dot(d, t), v = dot(d, b);
  const double w = (f.c[0] * u + f.c[1] * v) * u + f.c[2] * v * v;
  return o + t * u + b * v + n * w;
}

// The point of the feature curve through host and its line neighbours nearest p along the
// chord; `host` follows p along the line (never onto a corner). Thread-safe like the above.
MW_ALWAYS_INLINE Vec3 project_to_curve(const OriginalSurface& s, std::uint32_t& host, const Vec3& p) {
  std::uint32_t f = host, g = kNoIndex;
  double t = 0;
  for (int step = 0; step < detail::kMaxWalkSteps; ++step) {
    const CurvePiece& cp = s.curve[f];
    g = kNoIndex;
    t = -1e300;
    for (std::uint32_t cand : {cp.prev, cp.next}) {
      if (cand == kNoIndex) continue;
      const Vec3 chord = s.origin(cand) - s.origin(f);
      const double tc = dot(p - s.origin(f), chord) / std::max(norm2(chord), 1e-300);
      if (tc > t) {
        t = tc;
        g = cand;
      }
    }
    if (g == kNoIndex) return s.origin(f);
    if (t > 1.0 && s.kind[g] == features::NodeKind::kLine) {
      f = g;  // p has passed g: g becomes the host
      continue;
    }
    break;
  }
  host = f;
  t = std::clamp(t, 0.0, 1.0);
  const Vec3 c = s.origin(f) + (s.origin(g) - s.origin(f)) * t;
  const Vec3 pf = detail::eval_parabola(s, f, c);
  if (s.kind[g] != features::NodeKind::kLine) return pf;  // g ends the line: f's parabola runs through it
  return pf * (1.0 - t) + detail::eval_parabola(s, g, c) * t;
}

// Distance from p to the original feature polyline segments at `host` (its two line segments).
double distance_to_feature_polyline(const OriginalSurface& s, std::uint32_t host, const Vec3& p);

}  // namespace mw::relax
