// Exact (double) primitives of the penetration check: segment-segment closest points and
// segment-triangle crossing. Header-only so the narrow phase inlines them; tests use them too.
#pragma once

#include <algorithm>
#include <optional>

#include "core/base/vec3.h"

namespace mw::contact::detail {

struct SegmentClosest {
  double distance = 0;
  Vec3 p, q;  // closest points on the first and the second segment
};

// Closest points of segments [p0, p1] and [q0, q1] (Ericson, Real-Time Collision Detection,
// 5.1.9); degenerate (zero-length) segments are points. Parallel segments: one of the closest
// pairs (the distance is unique).
inline SegmentClosest closest_segment_segment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
  double s = 0, t = 0;
  constexpr double kTiny = 1e-300;
  if (a <= kTiny && e <= kTiny) {
    s = t = 0;
  } else if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = dot(d1, r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = dot(d1, d2);
      const double denom = a * e - b * b;
      // Parallel (denom ~ 0): any s; take 0 and clamp the rest.
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  SegmentClosest out;
  out.p = p0 + d1 * s;
  out.q = q0 + d2 * t;
  out.distance = norm(out.p - out.q);
  return out;
}

// Where segment [x, y] passes through triangle (a, b, c): its end points strictly on opposite
// sides of the triangle's plane and the crossing point inside the closed triangle. A segment
// that only touches the plane, or a degenerate triangle, does not cross.
inline std::optional<Vec3> segment_crosses_triangle(const Vec3& x, const Vec3& y, const Vec3& a, const Vec3& b,
                                                    const Vec3& c) {
  const Vec3 n = cross(b - a, c - a);
  const double sx = dot(n, x - a), sy = dot(n, y - a);
  if (!((sx > 0 && sy < 0) || (sx < 0 && sy > 0))) return std::nullopt;
  // Signed volumes of the segment's line against each triangle edge: all of one sign (or
  // zero) when the line passes through the closed triangle.
  const Vec3 d = y - x;
  const double u = dot(cross(a - x, b - x), d), v = dot(cross(b - x, c - x), d), w = dot(cross(c - x, a - x), d);
  const bool inside = (u >= 0 && v >= 0 && w >= 0) || (u <= 0 && v <= 0 && w <= 0);
  if (!inside) return std::nullopt;
  return x + d * (sx / (sx - sy));
}

}  // namespace mw::contact::detail
