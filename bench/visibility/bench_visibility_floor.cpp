// bench_visibility_floor: the least time an exact visible-only query of this design (ID image
// decisions, then Embree occlusion rays for the rest) can take on this machine, for the
// generated crash assembly that bench_visibility measures, iso view (perspective).
//
// 1. Rays. The very segments the reference tests (select::occlusion_segments, own shells
//    rejected by a filter function, as the product does), traced with Embree in several
//    scene set-ups and ways, best of --runs, ns of one core per ray and ms at --threads:
//      scenes  today: dynamic + robust, LOW quality, geometry REFIT (what VisibilityScene builds,
//              so that refits are cheap); robust MEDIUM, HIGH, HIGH + COMPACT; HIGH as two
//              triangles a quad; HIGH without the robust flag (faster, not watertight: shown
//              for what robustness costs, not usable)
//      orders  node order (the model's numbering) and screen order (8 x 8 pixel tiles in
//              Morton order, Morton order of the pixels inside a tile): coherent packets
//      kernels rtcOccluded1, rtcOccluded4/8/16 packets, rtcOccluded1M streams (coherent flag)
//    Each scene's answers are checked against the product's brute force (0 disagreements
//    expected: the same segments on the same vertices; a non-robust scene may differ).
// 2. Image decisions: of the nodes in view, the share the ID image (and depth image) can decide
//    with each rule, each checked against the brute force, and what no ID rule can reach:
//      2x2 own / 3x3 own   every pixel centre of the 2 x 2 around the projection (3 x 3 around
//                          its pixel) shows one of the node's own shells: visible
//      any own in 2x2      at least one does (not a proof: its errors are counted)
//      occluder in 2x2/3x3 a hidden node whose segment crosses a shell shown there (double, no
//                          margin): the most that proofs on those shells can decide
//      occluder reuse      a hidden node whose first occluder (rtcIntersect1 from the node, own
//                          shells rejected) is the previous hidden node's (screen order) or
//                          shares a corner with it: a per-thread cache could prove it
//      no own in 3x3       a visible node none of whose shells is shown in the 3 x 3: nothing
//                          in the ID image speaks for it, only a ray (or an unproved rule) can
//    and the product's own figures (select::visible_nodes' stats, with and without depth).
// 3. The image pass alone: project every node (double), read its 2 x 2 IDs, compare with its
//    own shells: ns per node.
// Floor = (nodes * image pass + rays left * best ray) / threads, against the 20 ms goal.
//
// usage: bench_visibility_floor [--sizes 1000000] [--zooms 1] [--threads 2] [--runs 3] [--size 1280x800]
// (each size x zoom x thread count in turn; bench_visibility's options)
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "bench/visibility/bench_options.h"
#include "core/generate/generate.h"
#include "core/select/visibility.h"
#include "core/topology/topology.h"

namespace {

using Quad = std::array<std::uint32_t, 4>;

struct Options {
  std::size_t shells = 1'000'000;
  double zoom = 1;
  std::uint32_t w = 1280, h = 800;
  int threads = 2;
  int runs = 3;
};

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

// CPU time of the work's tasks, summed over the threads that ran them (what the work costs, not
// what the cores' other users took): each parallel body adds its own thread's CPU time here.
std::atomic<double> g_task_cpu_ms{0};
struct TaskClock {
  double t0 = thread_cpu_ms();
  ~TaskClock() {
    const double d = thread_cpu_ms() - t0;
    double cur = g_task_cpu_ms.load();
    while (!g_task_cpu_ms.compare_exchange_weak(cur, cur + d)) {}
  }
};

struct Timing {
  double wall_ms = std::numeric_limits<double>::infinity(), cpu_ms = std::numeric_limits<double>::infinity();
};

// Best of `runs`: the least wall time and the least task CPU time.
Timing best_of(int runs, const std::function<void()>& work) {
  Timing best;
  for (int r = 0; r < runs; ++r) {
    g_task_cpu_ms = 0;
    const auto t0 = std::chrono::steady_clock::now();
    work();
    best.wall_ms = std::min(best.wall_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    best.cpu_ms = std::min(best.cpu_ms, g_task_cpu_ms.load());
  }
  return best;
}

double best_ms(int runs, const std::function<void()>& work) { return best_of(runs, work).wall_ms; }

// Geometry user data for the own-shell filter: primitive -> shell corners.
struct FilterData {
  const Quad* corners = nullptr;
  int prims_per_shell_log2 = 0;  // 0: quads, 1: two triangles a shell
};

// The product's filter: a hit on one of the ray's own node's shells does not count. The ray id
// is the node.
void reject_own(const RTCFilterFunctionNArguments* args) {
  const auto* fd = static_cast<const FilterData*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const std::uint32_t node = RTCRayN_id(args->ray, args->N, i);
    const Quad& q = fd->corners[RTCHitN_primID(args->hit, args->N, i) >> fd->prims_per_shell_log2];
    if (q[0] == node || q[1] == node || q[2] == node || q[3] == node) args->valid[i] = 0;
  }
}

struct SceneKind {
  const char* name;
  RTCSceneFlags flags;
  RTCBuildQuality quality;
  bool triangles;
};

struct FloorScene {
  RTCScene scene = nullptr;
  RTCGeometry geom = nullptr;
  FilterData fd;
  double build_ms = 0;
  ~FloorScene() {
    if (geom) rtcReleaseGeometry(geom);
    if (scene) rtcReleaseScene(scene);
  }
};

// The scene VisibilityScene builds (float vertices relative to the box centre, quads starting at
// corner 1 so Embree's diagonal is the renderer's 0 - 2), in the set-up `k`.
void build_scene(RTCDevice dev, const SceneKind& k, const mw::Model& m, const glm::dvec3& centre,
                 const std::vector<Quad>& corners, FloorScene& fs) {
  fs.scene = rtcNewScene(dev);
  rtcSetSceneFlags(fs.scene, k.flags);
  rtcSetSceneBuildQuality(fs.scene, k.quality);
  const std::size_t nn = m.nodes.size();
  fs.geom = rtcNewGeometry(dev, k.triangles ? RTC_GEOMETRY_TYPE_TRIANGLE : RTC_GEOMETRY_TYPE_QUAD);
  rtcSetGeometryBuildQuality(fs.geom, k.quality == RTC_BUILD_QUALITY_LOW ? RTC_BUILD_QUALITY_REFIT : k.quality);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(fs.geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nn));
  for (std::size_t i = 0; i < nn; ++i) {
    v[3 * i] = float(m.nodes.x[i] - centre.x);
    v[3 * i + 1] = float(m.nodes.y[i] - centre.y);
    v[3 * i + 2] = float(m.nodes.z[i] - centre.z);
  }
  if (k.triangles) {
    auto* ix = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
        fs.geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), 2 * corners.size()));
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const Quad& q = corners[i];
      const std::uint32_t t[6] = {q[0], q[1], q[2], q[0], q[2], q[3]};  // a triangle: (0,1,2), (0,2,2)
      std::copy(t, t + 6, ix + 6 * i);
    }
    fs.fd.prims_per_shell_log2 = 1;
  } else {
    auto* ix = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(fs.geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4,
                                                                   4 * sizeof(std::uint32_t), corners.size()));
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const Quad& q = corners[i];
      const Quad r = q[3] == q[2] ? q : Quad{q[1], q[2], q[3], q[0]};
      std::copy(r.begin(), r.end(), ix + 4 * i);
    }
  }
  fs.fd.corners = corners.data();
  rtcSetGeometryUserData(fs.geom, &fs.fd);
  rtcSetGeometryOccludedFilterFunction(fs.geom, reject_own);
  rtcSetGeometryIntersectFilterFunction(fs.geom, reject_own);
  rtcCommitGeometry(fs.geom);
  rtcAttachGeometry(fs.scene, fs.geom);
  const auto t0 = std::chrono::steady_clock::now();
  rtcCommitScene(fs.scene);
  fs.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::uint32_t spread_bits(std::uint32_t v) {  // 16 bits -> every other bit
  v &= 0xFFFF;
  v = (v | (v << 8)) & 0x00FF00FF;
  v = (v | (v << 4)) & 0x0F0F0F0F;
  v = (v | (v << 2)) & 0x33333333;
  v = (v | (v << 1)) & 0x55555555;
  return v;
}
std::uint32_t morton(std::uint32_t x, std::uint32_t y) { return spread_bits(x) | (spread_bits(y) << 1); }

// Screen order: 8 x 8 tiles in Morton order, pixels in Morton order inside a tile.
std::uint64_t screen_key(const mw::select::OcclusionSegment& s) {
  const auto x = std::uint32_t(s.px), y = std::uint32_t(s.py);
  return (std::uint64_t(morton(x >> 3, y >> 3)) << 6) | morton(x & 7, y & 7);
}

void fill_ray(const mw::select::OcclusionSegment& s, RTCRay& r) {
  r.org_x = s.org[0], r.org_y = s.org[1], r.org_z = s.org[2];
  r.dir_x = s.dir[0], r.dir_y = s.dir[1], r.dir_z = s.dir[2];
  r.tnear = 0, r.tfar = s.tfar, r.time = 0, r.mask = ~0u, r.id = s.node, r.flags = 0;
}

// Occlusion of segments [b, e) into hidden[] (1 = occluded), in packets of N (1: single rays,
// 0: one rtcOccluded1M stream).
template <int N, class RayN>
void trace_range(RTCScene scene, const std::vector<mw::select::OcclusionSegment>& segs, std::size_t b, std::size_t e,
                 std::uint8_t* hidden) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  if constexpr (N == 0) {
    std::vector<RTCRay> rays(e - b);
    for (std::size_t i = b; i < e; ++i) fill_ray(segs[i], rays[i - b]);
    rtcOccluded1M(scene, &ctx, rays.data(), unsigned(e - b), sizeof(RTCRay));
    for (std::size_t i = b; i < e; ++i) hidden[i] = segs[i].tfar > 0 && rays[i - b].tfar < 0;
  } else if constexpr (N == 1) {
    for (std::size_t i = b; i < e; ++i) {
      RTCRay r;
      fill_ray(segs[i], r);
      if (!(r.tfar > 0)) {
        hidden[i] = 0;
        continue;
      }
      rtcOccluded1(scene, &ctx, &r);
      hidden[i] = r.tfar < 0;
    }
  } else {
    for (std::size_t p = b; p < e; p += N) {
      alignas(64) RayN r;
      alignas(64) int valid[N];
      for (int k = 0; k < N; ++k) {
        const auto& s = segs[std::min(p + std::size_t(k), e - 1)];
        valid[k] = p + std::size_t(k) < e && s.tfar > 0 ? -1 : 0;
        r.org_x[k] = s.org[0], r.org_y[k] = s.org[1], r.org_z[k] = s.org[2];
        r.dir_x[k] = s.dir[0], r.dir_y[k] = s.dir[1], r.dir_z[k] = s.dir[2];
        r.tnear[k] = 0, r.tfar[k] = std::max(s.tfar, 0.0f), r.time[k] = 0, r.mask[k] = ~0u, r.id[k] = s.node;
        r.flags[k] = 0;
      }
      if constexpr (N == 4) rtcOccluded4(valid, scene, &ctx, &r);
      else if constexpr (N == 8) rtcOccluded8(valid, scene, &ctx, &r);
      else rtcOccluded16(valid, scene, &ctx, &r);
      for (int k = 0; k < N && p + std::size_t(k) < e; ++k) hidden[p + std::size_t(k)] = valid[k] != 0 && r.tfar[k] < 0;
    }
  }
}

// The same segment traced from its far end (the near plane, on the way to the eye) towards
// the node: rays of one view then share their origin (perspective), as primary rays do.
mw::select::OcclusionSegment reversed(const mw::select::OcclusionSegment& s) {
  mw::select::OcclusionSegment r = s;
  for (int k = 0; k < 3; ++k) r.org[k] = s.org[k] + s.dir[k] * std::max(s.tfar, 0.0f), r.dir[k] = -s.dir[k];
  return r;
}

using TraceFn = void (*)(RTCScene, const std::vector<mw::select::OcclusionSegment>&, std::size_t, std::size_t,
                         std::uint8_t*);

void trace_all(TraceFn fn, RTCScene scene, const std::vector<mw::select::OcclusionSegment>& segs, std::uint8_t* hidden) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, segs.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    const TaskClock clock;
    fn(scene, segs, r.begin(), r.end(), hidden);
  });
}

// First occluder of each segment (shell index, kNone when none): rtcIntersect1, own shells
// rejected.
constexpr std::uint32_t kNone = 0xFFFFFFFFu;
std::vector<std::uint32_t> first_occluders(RTCScene scene, const std::vector<mw::select::OcclusionSegment>& segs,
                                           const std::vector<std::uint32_t>& prim_shell, int log2) {
  std::vector<std::uint32_t> out(segs.size(), kNone);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, segs.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (!(segs[i].tfar > 0)) continue;
      RTCRayHit rh;
      fill_ray(segs[i], rh.ray);
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) out[i] = prim_shell[rh.hit.primID >> log2];
    }
  });
  return out;
}

// Does the segment cross shell e (triangles (0,1,2), (0,2,3), as drawn)? Double precision, no
// margin: an upper bound of what a proof on that shell can show.
bool crosses(const mw::Model& m, const glm::dvec3& centre, const mw::select::OcclusionSegment& s, std::uint32_t e) {
  const glm::dvec3 o = glm::dvec3(s.org[0], s.org[1], s.org[2]) + centre, d(s.dir[0], s.dir[1], s.dir[2]);
  const Quad& q = m.shells.nodes[e];
  auto p = [&](int k) { return glm::dvec3(m.nodes.x[q[k]], m.nodes.y[q[k]], m.nodes.z[q[k]]); };
  auto tri = [&](const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (det == 0) return false;
    const glm::dvec3 tv = o - a;
    const double u = glm::dot(tv, pv) / det;
    if (!(u >= 0 && u <= 1)) return false;
    const glm::dvec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(d, qv) / det, t = glm::dot(e2, qv) / det;
    return v >= 0 && u + v <= 1 && t > 0 && t < double(s.tfar);
  };
  return tri(p(0), p(1), p(2)) || (q[3] != q[2] && tri(p(0), p(2), p(3)));
}

bool contains(std::span<const std::uint32_t> row, std::uint32_t v) { return std::find(row.begin(), row.end(), v) != row.end(); }

// A walk over shell e's surface towards the segment's crossing of it: across the edge the
// crossing of e's plane lies beyond, up to max_steps shells. The number of shells visited
// when one is crossed, else 0 (the plane's crossing is behind the node or past the segment's
// end, a free border, or too many steps). Double, no margin: an upper bound of a proof.
int walk_crossing(const mw::Model& m, const mw::Topology& topo, const glm::dvec3& centre,
                  const mw::select::OcclusionSegment& s, std::uint32_t e, int max_steps) {
  const glm::dvec3 o = glm::dvec3(s.org[0], s.org[1], s.org[2]) + centre, d(s.dir[0], s.dir[1], s.dir[2]);
  for (int step = 1; step <= max_steps; ++step) {
    if (crosses(m, centre, s, e)) return step;
    const Quad& q = m.shells.nodes[e];
    const int nc = q[3] == q[2] ? 3 : 4;
    glm::dvec3 p[4], c(0);
    for (int k = 0; k < nc; ++k) p[k] = {m.nodes.x[q[k]], m.nodes.y[q[k]], m.nodes.z[q[k]]}, c += p[k] / double(nc);
    const glm::dvec3 n = nc == 4 ? glm::cross(p[2] - p[0], p[3] - p[1]) : glm::cross(p[1] - p[0], p[2] - p[0]);
    const double dn = glm::dot(d, n);
    if (dn == 0) return 0;
    const double t = glm::dot(c - o, n) / dn;
    if (!(t > 0 && t < double(s.tfar))) return 0;
    const glm::dvec3 x = o + d * t;
    int exit = -1;
    double worst = 0;
    for (int k = 0; k < nc; ++k) {
      const glm::dvec3 a = p[k], b = p[(k + 1) % nc];
      const double side = glm::dot(glm::cross(b - a, x - a), n) / std::max(glm::length(b - a), 1e-300);
      if (side < worst) worst = side, exit = k;
    }
    if (exit < 0) return 0;
    const std::uint32_t edge = topo.shell_edges[e][std::size_t(exit)];
    if (edge == mw::kNoIndex) return 0;
    std::uint32_t next = kNone;
    for (std::uint32_t f : topo.edge_shells.row(edge))
      if (f != e) next = f;
    if (next == kNone) return 0;
    e = next;
  }
  return 0;
}

}  // namespace

int run_floor(const Options& o) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(o.threads));

  mw::generate::Options g;
  g.preset = mw::generate::Preset::kAssembly;
  g.target_elements = o.shells;
  auto gen = mw::generate::generate(g);
  if (!gen) {
    std::fprintf(stderr, "generate: %s\n", gen.error().message.c_str());
    return 1;
  }
  const mw::Model& m = gen->model;
  const mw::Topology topo = mw::build_topology(m);
  mw::select::View view;
  {
    glm::dvec3 forward, up;
    mw::preset_axes(mw::ViewPreset::kIso, forward, up);
    const std::vector<glm::dvec3> pts = mw::framing_points(m);
    view = {mw::frame_points(pts, forward, up, int(o.w), int(o.h), mw::PixelRect{0, 0, double(o.w), double(o.h)}, true),
            o.w, o.h};
    mw::zoom(view.camera, o.zoom);
    mw::fit_depth(view.camera, m.bounding_box());
  }
  auto product = mw::select::VisibilityScene::build(m);
  if (!product) {
    std::fprintf(stderr, "build: %s\n", product.error().message.c_str());
    return 1;
  }
  const std::vector<std::uint8_t> all(m.nodes.size(), 1);
  const std::vector<std::uint8_t> ref = mw::select::visible_nodes_reference(*product, m, topo, view, all);
  std::vector<mw::select::OcclusionSegment> segs = mw::select::occlusion_segments(*product, m, topo, view, all);
  std::vector<std::uint32_t> ids(std::size_t(o.w) * o.h);
  std::vector<float> depth(ids.size());
  product->render_ids(view, ids, depth);
  const std::size_t n_view = segs.size();
  std::printf("bench_visibility_floor: %zu shells, %zu nodes, %zu in view; iso, perspective, %ux%u, zoom %g; %d thread(s), best of %d\n",
              m.shells.size(), m.nodes.size(), n_view, o.w, o.h, o.zoom, o.threads, o.runs);

  // The product's query, for reference (its own figures, same run).
  mw::select::VisibilityStats st, sd;
  const double q_ids = best_ms(o.runs, [&] { (void)mw::select::visible_nodes(*product, m, topo, view, ids, all, &st); });
  const double q_depth =
      best_ms(o.runs, [&] { (void)mw::select::visible_nodes(*product, m, topo, view, ids, depth, all, &sd); });
  const double q_ref = best_ms(1, [&] { (void)mw::select::visible_nodes_reference(*product, m, topo, view, all); });
  auto pct = [&](std::size_t k) { return 100.0 * double(k) / double(std::max<std::size_t>(n_view, 1)); };
  std::printf("\nproduct: query ID image %.1f ms (rays %.1f %%), ID + depth %.1f ms (rays %.1f %%), brute force %.1f ms\n", q_ids,
              pct(st.rays), q_depth, pct(sd.rays), q_ref);

  // 1. Rays.
  std::vector<Quad> corners;
  std::vector<std::uint32_t> prim_shell;
  for (std::size_t e = 0; e < m.shells.size(); ++e) {
    if (m.shells.flags[e] & mw::kShellDeleted) continue;
    corners.push_back(m.shells.nodes[e]);
    prim_shell.push_back(std::uint32_t(e));
  }
  std::vector<mw::select::OcclusionSegment> screen = segs;
  std::sort(screen.begin(), screen.end(), [](const auto& a, const auto& b) { return screen_key(a) < screen_key(b); });
  RTCDevice dev = rtcNewDevice(nullptr);
  const SceneKind kinds[] = {
      {"today: dynamic robust LOW/REFIT", RTCSceneFlags(RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST), RTC_BUILD_QUALITY_LOW, false},
      {"robust MEDIUM", RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_MEDIUM, false},
      {"robust HIGH", RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_HIGH, false},
      {"robust compact HIGH", RTCSceneFlags(RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT), RTC_BUILD_QUALITY_HIGH, false},
      {"robust HIGH triangles", RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_HIGH, true},
      {"HIGH, not robust (info)", RTC_SCENE_FLAG_NONE, RTC_BUILD_QUALITY_HIGH, false},
  };
  std::vector<mw::select::OcclusionSegment> from_eye(screen.size());
  std::transform(screen.begin(), screen.end(), from_eye.begin(), reversed);
  enum Order { kNodeOrder, kScreen, kFromEye };
  struct Way {
    const char* name;
    TraceFn fn;
    Order order;
  };
  const Way ways[] = {
      {"1 node order", trace_range<1, RTCRay>, kNodeOrder}, {"16 node order", trace_range<16, RTCRay16>, kNodeOrder},
      {"1 screen", trace_range<1, RTCRay>, kScreen},        {"4 screen", trace_range<4, RTCRay4>, kScreen},
      {"8 screen", trace_range<8, RTCRay8>, kScreen},       {"16 screen", trace_range<16, RTCRay16>, kScreen},
      {"1M stream screen", trace_range<0, RTCRay>, kScreen}, {"1 from eye", trace_range<1, RTCRay>, kFromEye},
      {"16 from eye", trace_range<16, RTCRay16>, kFromEye},
  };
  std::printf("\n1. occlusion rays, all %zu nodes in view: ns of CPU per ray (wall ms for all at %d threads)\n", n_view,
              o.threads);
  std::printf("%-32s %8s", "scene", "build ms");
  for (const Way& w : ways) std::printf(" %17s", w.name);
  std::printf(" | disagree\n");
  std::vector<std::uint8_t> hidden(n_view);
  double best_ray_ns = std::numeric_limits<double>::infinity();
  std::string best_ray_what;
  for (const SceneKind& k : kinds) {
    FloorScene fs;
    build_scene(dev, k, m, product->centre(), corners, fs);
    std::printf("%-32s %8.0f", k.name, fs.build_ms);
    std::size_t disagree = 0, disagree_eye = 0;
    for (const Way& w : ways) {
      const auto& order = w.order == kNodeOrder ? segs : w.order == kScreen ? screen : from_eye;
      const Timing t = best_of(o.runs, [&] { trace_all(w.fn, fs.scene, order, hidden.data()); });
      std::size_t d = 0;
      for (std::size_t i = 0; i < n_view; ++i) d += hidden[i] == ref[order[i].node];  // hidden == visible
      if (w.order == kFromEye) disagree_eye += d;
      else disagree += d;
      const double ns = t.cpu_ms * 1e6 / double(std::max<std::size_t>(n_view, 1));
      std::printf(" %7.0f (%7.1f)", ns, t.wall_ms);
      // The best of the ways that give the reference's answers (robust, same direction).
      if (ns < best_ray_ns && k.flags & RTC_SCENE_FLAG_ROBUST && w.order != kFromEye && d == 0)
        best_ray_ns = ns, best_ray_what = std::string(k.name) + ", " + w.name;
    }
    std::printf(" | %zu, from eye %zu\n", disagree, disagree_eye);
  }
  double answer_ns[2] = {0, 0};  // per ray of the visible, of the hidden nodes
  {
    FloorScene fs;
    build_scene(dev, kinds[0], m, product->centre(), corners, fs);
    for (int want_hidden = 0; want_hidden < 2; ++want_hidden) {
      std::vector<mw::select::OcclusionSegment> part;
      for (const auto& sg : screen)
        if ((ref[sg.node] == 0) == bool(want_hidden)) part.push_back(sg);
      const Timing t = best_of(o.runs, [&] { trace_all(trace_range<16, RTCRay16>, fs.scene, part, hidden.data()); });
      answer_ns[want_hidden] = t.cpu_ms * 1e6 / double(std::max<std::size_t>(part.size(), 1));
      std::printf("   %s nodes only (today's scene, 16 screen): %.0f ns per ray\n", want_hidden ? "hidden" : "visible",
                  answer_ns[want_hidden]);
    }
  }
  const double today_ray_ns = [&] {
    FloorScene fs;
    build_scene(dev, kinds[0], m, product->centre(), corners, fs);
    const Timing t = best_of(o.runs, [&] { trace_all(trace_range<16, RTCRay16>, fs.scene, segs, hidden.data()); });
    return t.cpu_ms * 1e6 / double(std::max<std::size_t>(n_view, 1));
  }();

  // 2. Image decisions.
  FloorScene occ;
  build_scene(dev, kinds[2], m, product->centre(), corners, occ);
  const std::vector<std::uint32_t> occluder = first_occluders(occ.scene, screen, prim_shell, 0);
  std::size_t own2_all = 0, own2_all_err = 0, own3_all = 0, own3_all_err = 0, own2_any = 0, own2_any_err = 0;
  std::size_t occ2 = 0, occ3 = 0, reuse = 0, no_own3_visible = 0, n_hidden = 0, n_visible = 0;
  std::uint32_t prev_occ = kNone;
  const long W = long(o.w), H = long(o.h);
  constexpr int kWalkSteps[] = {2, 4, 8};
  std::size_t walked[3] = {};  // hidden, not proved by a 2x2 shell, proved by a walk of <= kWalkSteps
  // Visible by "each centre shows an own shell, nothing, or a surface at least k pixel
  // footprints behind the node"; with the product's rules (2x2 own, depth rule) or not.
  constexpr double kBehind[] = {0.25, 1, 4};
  std::size_t behind[3] = {}, behind_err[3] = {}, behind_new[3] = {}, depth_rule = 0, depth_rule_err = 0;
  std::size_t own2_guard = 0, own2_guard_err = 0, depth_guard = 0, depth_guard_err = 0;  // with the guard
  const mw::Camera& cam = view.camera;
  const glm::dvec3 eye = cam.eye(), fwd = glm::normalize(cam.target - eye);
  const double tan_half = std::tan(0.5 * cam.fov_y);
  auto id_at = [&](long x, long y) -> std::uint32_t {
    if (x < 0 || y < 0 || x >= W || y >= H) return 0;
    return ids[std::size_t(y) * std::size_t(W) + std::size_t(x)];
  };
  for (std::size_t i = 0; i < screen.size(); ++i) {
    const auto& s = screen[i];
    const bool vis = ref[s.node] != 0;
    const auto own = topo.node_shells.row(s.node);
    const long x0 = long(std::floor(s.px - 0.5f)), y0 = long(std::floor(s.py - 0.5f));
    const long cx = long(s.px), cy = long(s.py);
    int own2 = 0, own3 = 0;
    bool occ_in2 = false, occ_in3 = false;
    for (long dy = 0; dy <= 1; ++dy)
      for (long dx = 0; dx <= 1; ++dx) {
        const std::uint32_t id = id_at(x0 + dx, y0 + dy);
        own2 += id != 0 && contains(own, id - 1);
        occ_in2 |= !vis && id != 0 && !contains(own, id - 1) && crosses(m, product->centre(), s, id - 1);
      }
    for (long dy = -1; dy <= 1; ++dy)
      for (long dx = -1; dx <= 1; ++dx) {
        const std::uint32_t id = id_at(cx + dx, cy + dy);
        own3 += id != 0 && contains(own, id - 1);
        occ_in3 |= !vis && id != 0 && !contains(own, id - 1) && crosses(m, product->centre(), s, id - 1);
      }
    if (own2 == 4) ++own2_all, own2_all_err += !vis;
    // The guard of the product's visible rules (visibility.h): own shells of one part, the
    // 2 x 2 that part, their ring of 12 that part or nothing.
    bool guard = !own.empty() && x0 >= 1 && y0 >= 1 && x0 + 2 < W && y0 + 2 < H;
    if (guard) {
      const std::uint32_t part = m.shells.part[own[0]];
      for (std::uint32_t e : own) guard = guard && m.shells.part[e] == part;
      for (long dy = -1; dy <= 2; ++dy)
        for (long dx = -1; dx <= 2; ++dx) {
          const std::uint32_t id = id_at(x0 + dx, y0 + dy);
          const bool inner = dx >= 0 && dx <= 1 && dy >= 0 && dy <= 1;
          guard = guard && (id == 0 ? !inner : m.shells.part[id - 1] == part);
        }
    }
    if (own2 == 4 && guard) ++own2_guard, own2_guard_err += !vis;
    // The depth rule (visibility.h) and the own-or-behind rule, on the 2 x 2.
    if (x0 >= 0 && y0 >= 0 && x0 + 1 < W && y0 + 1 < H) {
      const glm::dvec3 p(m.nodes.x[s.node], m.nodes.y[s.node], m.nodes.z[s.node]);
      const double nd = glm::dot(p - eye, fwd), foot = 2 * tan_half * nd / double(o.h);
      const std::size_t at = std::size_t(y0) * o.w + std::size_t(x0);
      const std::size_t cs[4] = {at, at + 1, at + o.w, at + o.w + 1};
      bool dr = own2 < 4 && !own.empty();
      if (dr) {
        const double z00 = depth[cs[0]], z10 = depth[cs[1]], z01 = depth[cs[2]], z11 = depth[cs[3]];
        const double tol = mw::select::kDepthFootprint * foot;
        const double fx = s.px - 0.5 - double(x0), fy = s.py - 0.5 - double(y0);
        const double zi = (z00 * (1 - fx) + z10 * fx) * (1 - fy) + (z01 * (1 - fx) + z11 * fx) * fy;
        dr = std::isfinite(z00 + z10 + z01 + z11) && std::abs(z00 + z11 - z10 - z01) <= mw::select::kDepthTwist * tol &&
             std::abs(nd - zi) <= tol;
        for (std::size_t c : cs) dr = dr && ids[c] != 0 && m.shells.part[ids[c] - 1] == m.shells.part[own[0]];
      }
      depth_rule += dr, depth_rule_err += dr && !vis;
      depth_guard += dr && guard, depth_guard_err += dr && guard && !vis;
      for (int k = 0; k < 3; ++k) {
        bool ok = true;
        for (std::size_t c : cs)
          ok = ok && (ids[c] == 0 || contains(own, ids[c] - 1) || double(depth[c]) >= nd + kBehind[k] * foot);
        behind[k] += ok, behind_err[k] += ok && !vis, behind_new[k] += ok && own2 < 4 && !dr;
      }
    }
    if (own3 == 9) ++own3_all, own3_all_err += !vis;
    if (own2 > 0) ++own2_any, own2_any_err += !vis;
    if (vis) {
      ++n_visible;
      no_own3_visible += own3 == 0;
    } else {
      ++n_hidden;
      occ2 += occ_in2, occ3 += occ_in3;
      if (prev_occ != kNone && occluder[i] != kNone) {
        const Quad& a = m.shells.nodes[prev_occ];
        const Quad& b = m.shells.nodes[occluder[i]];
        bool share = false;
        for (std::uint32_t u : a)
          for (std::uint32_t v : b) share |= u == v;
        reuse += share;
      }
      if (occluder[i] != kNone) prev_occ = occluder[i];
      if (!occ_in2) {
        int best = 0;
        for (long dy = 0; dy <= 1; ++dy)
          for (long dx = 0; dx <= 1; ++dx) {
            const std::uint32_t id = id_at(x0 + dx, y0 + dy);
            if (id == 0 || contains(own, id - 1)) continue;
            const int steps = walk_crossing(m, topo, product->centre(), s, id - 1, kWalkSteps[2]);
            if (steps > 0 && (best == 0 || steps < best)) best = steps;
          }
        for (int k = 0; k < 3; ++k) walked[k] += best > 0 && best <= kWalkSteps[k];
      }
    }
  }
  std::printf("\n2. image decisions, share of the %zu nodes in view (errors against the brute force)\n", n_view);
  std::printf("   visible %.1f %%, hidden %.1f %%\n", pct(n_visible), pct(n_hidden));
  std::printf("   2x2 own -> visible       %5.1f %%  (%zu wrong)   [product: ID image decides %.1f %%, depth rule %.1f %% more]\n",
              pct(own2_all), own2_all_err, pct(st.image_visible + st.image_hidden), pct(sd.depth_visible));
  std::printf("   2x2 own and the guard (the product's rule)  %5.1f %%  (%zu wrong)\n", pct(own2_guard), own2_guard_err);
  std::printf("   3x3 own -> visible       %5.1f %%  (%zu wrong)\n", pct(own3_all), own3_all_err);
  std::printf("   any own in 2x2 (no proof) %5.1f %%  (%zu wrong)\n", pct(own2_any), own2_any_err);
  std::printf("   hidden, a shell shown in the 2x2 crosses its segment %5.1f %%  [product proves %.1f %%]; in the 3x3 %.1f %%\n", pct(occ2),
              pct(st.image_hidden), pct(occ3));
  std::printf("   hidden, occluder touches the previous one (screen order) %5.1f %%\n", pct(reuse));
  std::printf("   visible, no own shell in the 3x3 (only a ray)            %5.1f %%\n", pct(no_own3_visible));
  std::printf("   depth rule without the guard               %5.1f %%  (%zu wrong)\n", pct(depth_rule), depth_rule_err);
  std::printf("   depth rule and the guard (as visible_nodes has it) %5.1f %%  (%zu wrong)\n", pct(depth_guard), depth_guard_err);
  for (int k = 0; k < 3; ++k)
    std::printf("   own, nothing or >= %4.2f footprints behind at each 2x2 centre: %5.1f %% (%zu wrong), %5.1f %% beyond 2x2 own + depth rule\n",
                kBehind[k], pct(behind[k]), behind_err[k], pct(behind_new[k]));
  for (int k = 0; k < 3; ++k)
    std::printf("   hidden, not by a 2x2 shell, by a walk over a 2x2 shell's surface of <= %d shells: %5.1f %%\n",
                kWalkSteps[k], pct(walked[k]));

  // 3. The image pass alone.
  const glm::dmat4 vp = view.camera.view_projection(double(o.w) / double(o.h));
  std::vector<std::uint8_t> dummy(m.nodes.size());
  const Timing img = best_of(o.runs, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.nodes.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      const TaskClock clock;
      for (std::size_t n = r.begin(); n != r.end(); ++n) {
        const glm::dvec4 c = vp * glm::dvec4(m.nodes.x[n], m.nodes.y[n], m.nodes.z[n], 1.0);
        const double px = (c.x / c.w * 0.5 + 0.5) * o.w, py = (c.y / c.w * 0.5 + 0.5) * o.h;
        const long x0 = long(std::floor(px - 0.5)), y0 = long(std::floor(py - 0.5));
        if (!(c.w > 0) || x0 < 0 || y0 < 0 || x0 + 1 >= W || y0 + 1 >= H) {
          dummy[n] = 0;
          continue;
        }
        const auto own = topo.node_shells.row(std::uint32_t(n));
        const std::uint32_t* p = ids.data() + std::size_t(y0) * o.w + std::size_t(x0);
        int k = 0;
        for (std::uint32_t id : {p[0], p[1], p[o.w], p[o.w + 1]}) k += id != 0 && contains(own, id - 1);
        dummy[n] = std::uint8_t(k == 4);
      }
    });
  });
  const double img_ns = img.cpu_ms * 1e6 / double(m.nodes.size());
  std::printf("\n3. image pass (project, 2x2 IDs, own shells): %.1f ms at %d threads, %.0f ns per node of one core\n",
              img.wall_ms, o.threads, img_ns);

  // The floor: the image pass for every node, and a ray (at its answer's cost) for each node no
  // rule decides.
  const double visible_left = std::max(0.0, double(n_visible) - double(own2_guard) - double(sd.depth_visible));
  const double hidden_left = std::max(0.0, double(n_hidden) - double(occ2));  // every crossing shell of the 2x2 proved
  auto floor_ms = [&](double vis_rays, double hid_rays) {
    return (double(m.nodes.size()) * img_ns + vis_rays * answer_ns[0] + hid_rays * answer_ns[1]) * 1e-6 / o.threads;
  };
  std::printf("\nfloor at %d threads: (nodes x image pass + rays x their cost) / threads\n", o.threads);
  std::printf("   best ray of all %.0f ns (%s); today's 16 node order %.0f ns\n", best_ray_ns, best_ray_what.c_str(),
              today_ray_ns);
  std::printf("   rules as they are (2x2 own, depth rule) and every hidden node a shell of its 2x2 crosses proved:\n"
              "     rays for %.1f %% visible + %.1f %% hidden nodes -> %.1f ms\n",
              pct(std::size_t(visible_left)), pct(std::size_t(hidden_left)), floor_ms(visible_left, hidden_left));
  std::printf("   every hidden node proved without a ray (an oracle), visible as the rules decide: %.1f ms\n",
              floor_ms(visible_left, 0));
  std::printf("   every visible node decided by the image (an oracle), hidden as above: %.1f ms\n", floor_ms(0, hidden_left));
  std::printf("   no ray at all (the image pass alone): %.1f ms\n", floor_ms(0, 0));
  std::printf("   goal 20 ms: %s\n", floor_ms(visible_left, hidden_left) <= 20 ? "within the floor"
                                      : floor_ms(visible_left, 0) <= 20 ? "only if hidden nodes are proved without rays"
                                                                         : "below the floor of this design");
  rtcReleaseDevice(dev);
  return 0;
}

int main(int argc, char** argv) {
  mw::bench::VisibilityOptions opt;
  opt.sizes = {1'000'000};
  opt.zooms = {1};
  opt.threads = {2};
  opt.runs = 3;
  if (!mw::bench::parse_visibility_options(
          argc, argv, "bench_visibility_floor [--sizes N,..] [--zooms Z,..] [--threads T,..] [--runs R] [--size WxH]", false,
          opt))
    return 2;
  for (const double size : opt.sizes)
    for (const double zoom : opt.zooms)
      for (const double threads : opt.threads) {
        Options o;
        o.shells = std::size_t(size), o.zoom = zoom, o.w = opt.width, o.h = opt.height, o.runs = opt.runs;
        o.threads = threads > 0 ? int(threads) : tbb::info::default_concurrency();
        if (const int rc = run_floor(o); rc != 0) return rc;
        std::printf("\n");
      }
  return 0;
}
