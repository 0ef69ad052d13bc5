// The motions of a deformation (motion.h).
#include "core/deform/motion.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include <tbb/parallel_for.h>

#include "core/relax/surface.h"

namespace mw::deform {

namespace {

constexpr const char* kMotionNames[] = {"translate", "normal", "slide", "rotate"};
constexpr std::size_t kGrain = 2048;
constexpr int kMaxSlideSteps = 64;

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

template <class F>
void for_each_node(std::size_t n, const F& f) {
  if (n < 2 * kGrain) {
    for (std::size_t k = 0; k < n; ++k) f(k);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const auto& r) {
    for (std::size_t k = r.begin(); k < r.end(); ++k) f(k);
  });
}

// One node slid by `step` in its tangent plane and put back onto the original surface.
Vec3 slide_node(const relax::OriginalSurface& s, std::uint32_t node, const Vec3& start, const Vec3& step, double mean_edge) {
  const features::NodeKind kind = node < s.kind.size() ? s.kind[node] : features::NodeKind::kUnused;
  if (kind == features::NodeKind::kCorner) return start;
  const bool on_curve = kind == features::NodeKind::kLine;
  const bool on_patch = kind == features::NodeKind::kSurface && s.has_patch(node);
  if (!on_curve && !on_patch) return start + step;  // nothing to project onto
  const double length = norm(step);
  const int steps = std::clamp(int(std::ceil(length / std::max(2.0 * mean_edge, 1e-300))), 1, kMaxSlideSteps);
  const Vec3 part = step * (1.0 / steps);
  std::uint32_t host = node;
  Vec3 p = start;
  for (int k = 0; k < steps; ++k) {
    p += part;
    p = on_curve ? relax::project_to_curve(s, host, p) : relax::project_to_surface(s, host, p);
  }
  return p;
}

}  // namespace

std::string_view motion_name(MotionKind k) { return kMotionNames[static_cast<int>(k)]; }

std::optional<MotionKind> parse_motion(std::string_view name) {
  for (int i = 0; i < 4; ++i)
    if (name == kMotionNames[i]) return MotionKind(i);
  return std::nullopt;
}

bool valid(const Motion& m) {
  switch (m.kind) {
    case MotionKind::kTranslate:
    case MotionKind::kSlide: return finite(m.vector);
    case MotionKind::kNormal: return std::isfinite(m.distance);
    case MotionKind::kRotate:
      return finite(m.axis_point) && finite(m.axis_direction) && norm(m.axis_direction) > 0.0 && std::isfinite(m.angle_deg);
  }
  return false;
}

void displace(const PreparedGrab& grab, std::span<const double> weights, const Motion& motion,
              const relax::OriginalSurface* surface, std::span<double> x, std::span<double> y, std::span<double> z) {
  const std::size_t n = grab.nodes().size();
  assert(weights.size() == n && x.size() == n && y.size() == n && z.size() == n);
  assert(valid(motion));
  assert(motion.kind != MotionKind::kSlide || surface != nullptr);
  const std::span<const Vec3> pos = grab.positions();
  auto keep = [&](std::size_t k) {
    x[k] = pos[k].x, y[k] = pos[k].y, z[k] = pos[k].z;
  };
  auto put = [&](std::size_t k, const Vec3& p) {
    x[k] = p.x, y[k] = p.y, z[k] = p.z;
  };
  switch (motion.kind) {
    case MotionKind::kTranslate:
    case MotionKind::kNormal: {
      const Vec3 v = motion.kind == MotionKind::kTranslate ? motion.vector : grab.grab_normal() * motion.distance;
      for_each_node(n, [&](std::size_t k) {
        if (!(weights[k] > 0.0)) return keep(k);
        put(k, pos[k] + v * weights[k]);
      });
      return;
    }
    case MotionKind::kSlide: {
      const Vec3 ng = grab.grab_normal();
      const Vec3 t = motion.vector - ng * dot(motion.vector, ng);
      const std::span<const Vec3> normals = grab.normals();
      const double h = grab.mean_edge();
      for_each_node(n, [&](std::size_t k) {
        if (!(weights[k] > 0.0)) return keep(k);
        const Vec3 tk = t - normals[k] * dot(t, normals[k]);
        put(k, slide_node(*surface, grab.nodes()[k].value, pos[k], tk * weights[k], h));
      });
      return;
    }
    case MotionKind::kRotate: {
      const Vec3 a = normalized(motion.axis_direction), c = motion.axis_point;
      const double theta = motion.angle_deg * std::numbers::pi / 180.0;
      for_each_node(n, [&](std::size_t k) {
        if (!(weights[k] > 0.0)) return keep(k);
        const double phi = theta * weights[k];
        const double cs = std::cos(phi), sn = std::sin(phi);
        const Vec3 d = pos[k] - c;
        put(k, c + d * cs + cross(a, d) * sn + a * (dot(a, d) * (1.0 - cs)));
      });
      return;
    }
  }
}

}  // namespace mw::deform
