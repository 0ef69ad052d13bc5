// Point-to-surface distances with Embree 3 point queries. The BVH (float, centred) only culls;
// each candidate triangle's closest point is computed in double from the original positions,
// so the distance is exact up to double rounding.
#include "core/relax/distance.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mw::relax {

struct SurfaceDistance::Scene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Vec3> points;                         // double positions of the used nodes
  std::vector<std::array<std::uint32_t, 3>> tris;   // into points
  std::vector<std::uint32_t> tri_shell;             // the model shell of each triangle
  Vec3 centre;                                      // float copies are relative to this

  ~Scene() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

struct QueryState {
  const SurfaceDistance::Scene* s;
  Vec3 p;
  double best2;
  std::uint32_t best_tri = kNoIndex;
  Vec3 best_point;
};

bool query_triangle(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<QueryState*>(args->userPtr);
  const auto& t = q->s->tris[args->primID];
  const Vec3 c = closest_point_on_triangle(q->p, q->s->points[t[0]], q->s->points[t[1]], q->s->points[t[2]]);
  const double d2 = norm2(c - q->p);
  if (d2 >= q->best2) return false;
  q->best2 = d2;
  q->best_tri = args->primID;
  q->best_point = c;
  // Shrink the search sphere, rounded up so float rounding never drops a closer triangle.
  args->query->radius = static_cast<float>(std::sqrt(d2) * (1 + 1e-6)) + 1e-6f;
  return true;
}

}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Find the Voronoi region of p (a vertex, an edge, or the face) from barycentric signs.
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return a;  // degenerate triangle: any corner is as good
  const double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

SurfaceDistance::SurfaceDistance(std::unique_ptr<Scene> s) : scene_(std::move(s)) {}
SurfaceDistance::SurfaceDistance(SurfaceDistance&&) noexcept = default;
SurfaceDistance& SurfaceDistance::operator=(SurfaceDistance&&) noexcept = default;
SurfaceDistance::~SurfaceDistance() = default;

Result<SurfaceDistance> SurfaceDistance::build(const Model& model) {
  std::vector<std::uint32_t> all(model.shells.size());
  for (std::size_t e = 0; e < all.size(); ++e) all[e] = static_cast<std::uint32_t>(e);
  return build(model, all);
}

Result<SurfaceDistance> SurfaceDistance::build(const Model& model, std::span<const std::uint32_t> shells) {
  auto s = std::make_unique<Scene>();
  // Only the nodes shells use, renumbered densely.
  std::vector<std::uint32_t> remap(model.nodes.size(), kNoIndex);
  auto use = [&](std::uint32_t i) {
    if (remap[i] == kNoIndex) {
      remap[i] = static_cast<std::uint32_t>(s->points.size());
      s->points.push_back({model.nodes.x[i], model.nodes.y[i], model.nodes.z[i]});
    }
    return remap[i];
  };
  for (const std::uint32_t e : shells) {
    assert(e < model.shells.size());
    if (model.shells.flags[e] & kShellDeleted) continue;
    const auto& q = model.shells.nodes[e];
    if (model.shells.is_triangle(e)) {
      s->tris.push_back({use(q[0]), use(q[1]), use(q[2])});
      s->tri_shell.push_back(e);
    } else {
      s->tris.push_back({use(q[0]), use(q[1]), use(q[3])});
      s->tris.push_back({use(q[2]), use(q[3]), use(q[1])});
      s->tri_shell.push_back(e);
      s->tri_shell.push_back(e);
    }
  }
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : s->points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  s->centre = s->points.empty() ? Vec3{} : (lo + hi) * 0.5;

  s->device = rtcNewDevice(nullptr);
  if (!s->device) return make_error(ErrorCode::kInternal, "Embree device could not be created", {}, 0, 0, "relax");
  s->scene = rtcNewScene(s->device);
  if (!s->tris.empty()) {
    RTCGeometry geom = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), s->points.size()));
    auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), s->tris.size()));
    if (!v || !ix) {
      rtcReleaseGeometry(geom);
      return make_error(ErrorCode::kInternal, "Embree could not allocate the distance scene", {}, 0, 0, "relax");
    }
    for (std::size_t i = 0; i < s->points.size(); ++i) {
      const Vec3 d = s->points[i] - s->centre;
      v[3 * i] = static_cast<float>(d.x);
      v[3 * i + 1] = static_cast<float>(d.y);
      v[3 * i + 2] = static_cast<float>(d.z);
    }
    for (std::size_t t = 0; t < s->tris.size(); ++t)
      for (int k = 0; k < 3; ++k) ix[3 * t + static_cast<std::size_t>(k)] = s->tris[t][static_cast<std::size_t>(k)];
    rtcCommitGeometry(geom);
    rtcAttachGeometry(s->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(s->scene);
  if (rtcGetDeviceError(s->device) != RTC_ERROR_NONE)
    return make_error(ErrorCode::kInternal, "Embree failed to build the distance scene", {}, 0, 0, "relax");
  return SurfaceDistance(std::move(s));
}

double SurfaceDistance::distance(const Vec3& p, double radius) const {
  if (!(radius > 0) || scene_->tris.empty()) return 0.0;
  return closest(p, radius).distance;
}

SurfaceDistance::Closest SurfaceDistance::closest(const Vec3& p, double radius) const {
  Closest out;
  out.distance = radius > 0 ? radius : 0.0;
  if (!(radius > 0) || scene_->tris.empty()) return out;
  QueryState state{scene_.get(), p, radius * radius * (1 + 1e-9), kNoIndex, {}};
  RTCPointQuery q;
  const Vec3 rel = p - scene_->centre;
  q.x = static_cast<float>(rel.x);
  q.y = static_cast<float>(rel.y);
  q.z = static_cast<float>(rel.z);
  q.time = 0.0f;
  // Float rounding of the centred point: widen the sphere by a few float ulps of its size.
  const double slack = 4e-7 * (std::abs(rel.x) + std::abs(rel.y) + std::abs(rel.z)) + 1e-6;
  q.radius = static_cast<float>(radius + slack);
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(scene_->scene, &q, &ctx, query_triangle, &state);
  out.distance = std::min(std::sqrt(state.best2), radius);
  if (state.best_tri != kNoIndex) {
    const auto& t = scene_->tris[state.best_tri];
    const auto& pts = scene_->points;
    out.point = state.best_point;
    out.normal = normalized(cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]));
    out.shell = scene_->tri_shell[state.best_tri];
  }
  return out;
}

void SurfaceDistance::distances(std::span<const Vec3> points, std::span<const double> radius,
                                std::span<double> out) const {
  assert(points.size() == radius.size() && points.size() == out.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = distance(points[i], radius[i]);
                    });
}

}  // namespace mw::relax
