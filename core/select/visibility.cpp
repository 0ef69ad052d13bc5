// Visible-only selection: the Embree scene, its ID image and the node tests (visibility.h).
#include "core/select/visibility.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <cmath>
#include <limits>

namespace mw::select {

struct VisibilityScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry geom = nullptr;  // the one quad geometry (kept for refits)
  float* vertices = nullptr;   // Embree's vertex buffer: node positions - centre, as float
  std::size_t node_count = 0;
  std::vector<std::array<std::uint32_t, 4>> prim_nodes;  // corners in the model's order
  std::vector<std::uint32_t> prim_shell;                 // primitive -> shell index
  glm::dvec3 centre{0};
  double diagonal = 0;
  std::uint64_t topology_version = 0, positions_version = 0;
  int packet = 1;  // primary ray packet width Embree runs natively (16, 8, 4 or 1)

  ~Impl() {
    if (geom) rtcReleaseGeometry(geom);
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void write_vertex(const Model& m, std::size_t i) {
    vertices[3 * i] = static_cast<float>(m.nodes.x[i] - centre.x);
    vertices[3 * i + 1] = static_cast<float>(m.nodes.y[i] - centre.y);
    vertices[3 * i + 2] = static_cast<float>(m.nodes.z[i] - centre.z);
  }
};

namespace {

// Occlusion rays carry the node they start from, so the filter can skip its own shells.
struct NodeRayContext {
  RTCIntersectContext ctx;  // first member: Embree hands the filter a pointer to it
  const std::array<std::uint32_t, 4>* prim_nodes = nullptr;
  std::uint32_t node = kNoIndex;  // the ray's node (single rays only)
};

void reject_own_shells(const RTCFilterFunctionNArguments* args) {
  const auto* c = reinterpret_cast<const NodeRayContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const std::uint32_t node = c->node;
    const auto& q = c->prim_nodes[RTCHitN_primID(args->hit, args->N, i)];
    if (q[0] == node || q[1] == node || q[2] == node || q[3] == node) args->valid[i] = 0;
  }
}

Error embree_error(const char* what) { return make_error(ErrorCode::kInternal, what, {}, 0, 0, "visibility"); }

// The camera's maths in the form rays need: the lookAt basis of camera.h's view(), and the
// projection's scales. Pixel (px, py) (y down) <-> ndc = 2 * p / size - 1.
struct Frame {
  bool perspective = true;
  glm::dvec3 eye{0}, forward{0}, right{0}, up{0};
  double sx = 1, sy = 1;  // perspective: view x, y at depth 1 per ndc unit; ortho: world half extents
  double near_plane = 0, far_plane = 0;
  double w = 1, h = 1;
  glm::dmat4 view_proj{1.0};

  explicit Frame(const View& v) {
    const Camera& c = v.camera;
    perspective = c.perspective;
    eye = c.eye();
    forward = glm::normalize(c.target - eye);
    if (!(glm::length(c.target - eye) > 0)) forward = glm::normalize(c.forward);
    right = glm::normalize(glm::cross(forward, c.up));
    up = glm::cross(right, forward);
    w = v.width, h = v.height;
    const double aspect = w / h;
    if (perspective) {
      sy = std::tan(0.5 * c.fov_y);
      sx = sy * aspect;
    } else {
      sy = 0.5 * c.ortho_height;
      sx = sy * aspect;
    }
    near_plane = c.near_plane, far_plane = c.far_plane;
    view_proj = c.view_projection(aspect);
  }

  // Primary ray through pixel centre (px, py): origin, direction with dot(dir, forward) = 1, so
  // the ray parameter is the view depth and near/far bound it directly.
  void pixel_ray(double px, double py, glm::dvec3& org, glm::dvec3& dir) const {
    const double nx = 2 * px / w - 1, ny = 2 * py / h - 1;
    if (perspective) {
      org = eye;
      dir = forward + right * (nx * sx) - up * (ny * sy);
    } else {
      org = eye + right * (nx * sx) - up * (ny * sy);
      dir = forward;
    }
  }
};

// Where a node is on screen and the segment its occlusion ray tests.
struct NodeRay {
  double px = 0, py = 0;  // pixel coordinates (y down)
  glm::dvec3 dir{0};      // unit, towards the eye (perspective) or -forward
  double length = 0;      // from the node to the near plane along dir
  double depth = 0;       // view depth: dot(p - eye, forward)
};

// False when the node is outside the frustum (or its position is not finite).
bool node_ray(const Frame& f, const glm::dvec3& p, NodeRay& r) {
  const double depth = glm::dot(p - f.eye, f.forward);
  if (!(depth >= f.near_plane && depth <= f.far_plane)) return false;
  r.depth = depth;
  const glm::dvec4 clip = f.view_proj * glm::dvec4(p, 1.0);
  if (!(clip.w > 0)) return false;
  r.px = (clip.x / clip.w * 0.5 + 0.5) * f.w;
  r.py = (clip.y / clip.w * 0.5 + 0.5) * f.h;
  if (!(r.px >= 0 && r.px < f.w && r.py >= 0 && r.py < f.h)) return false;
  if (f.perspective) {
    const glm::dvec3 to_eye = f.eye - p;
    const double len = glm::length(to_eye);
    if (!(len > 0)) return false;
    r.dir = to_eye / len;
    r.length = len * (1 - f.near_plane / depth);
  } else {
    r.dir = -f.forward;
    r.length = depth - f.near_plane;
  }
  return true;
}

glm::dvec3 position(const Model& m, std::uint32_t n) { return {m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]}; }

// Mean length of node n's edges (model length unit; 0 when it has none).
double mean_edge(const Model& m, const Topology& topo, std::uint32_t n) {
  double sum = 0;
  std::size_t k = 0;
  if (n < topo.node_edge_neighbours.rows()) {
    const glm::dvec3 p = position(m, n);
    for (std::uint32_t q : topo.node_edge_neighbours.row(n)) {
      const double l = glm::length(position(m, q) - p);
      if (std::isfinite(l)) sum += l, ++k;
    }
  }
  return k ? sum / double(k) : 0.0;
}

// Start offset of node n's ray (visibility.h): kOffsetDiagonal * diagonal + kOffsetEdge * mean edge.
double ray_offset(double mean_edge_length, double diagonal) {
  return kOffsetDiagonal * diagonal + kOffsetEdge * mean_edge_length;
}
double ray_offset(const Model& m, const Topology& topo, std::uint32_t n, double diagonal) {
  return ray_offset(mean_edge(m, topo, n), diagonal);
}

// The reference's test: does the segment [offset, r.length] from p along r.dir cross a shell
// other than n's own? Embree float, centred coordinates.
bool occluded(const VisibilityScene::Impl& s, std::uint32_t n, const glm::dvec3& p, const NodeRay& r, double offset) {
  if (!(r.length > offset)) return false;
  NodeRayContext c;
  rtcInitIntersectContext(&c.ctx);
  c.prim_nodes = s.prim_nodes.data();
  c.node = n;
  const glm::dvec3 o = p + r.dir * offset - s.centre;
  RTCRay ray;
  ray.org_x = float(o.x), ray.org_y = float(o.y), ray.org_z = float(o.z);
  ray.dir_x = float(r.dir.x), ray.dir_y = float(r.dir.y), ray.dir_z = float(r.dir.z);
  ray.tnear = 0.0f;
  ray.tfar = float(r.length - offset);
  ray.time = 0.0f;
  ray.mask = ~0u;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(s.scene, &c.ctx, &ray);
  return ray.tfar < 0;  // Embree marks an occluded ray with tfar = -inf
}

// A proof that triangle (a, b, c) (positions relative to the node) crosses the node's segment:
// the crossing lies at least `margin` (world units, divided by the sine of the ray's angle to
// the plane) inside every edge and inside [offset, length], in double, so Embree's float test
// of the same segment hits too. Moller-Trumbore first (no square root); the margins only for
// a crossing. `offset` is computed on demand (it reads the node's neighbours).
template <class Offset>
bool triangle_hides(const NodeRay& r, const Offset& offset, double margin, const glm::dvec3& a, const glm::dvec3& b,
                    const glm::dvec3& c) {
  const glm::dvec3 e1 = b - a, e2 = c - a;
  const glm::dvec3 pv = glm::cross(r.dir, e2);
  const double det = glm::dot(e1, pv);
  if (!(det != 0)) return false;
  const double inv = 1 / det;
  const glm::dvec3 tv = -a;  // node (origin) - a
  const double u = glm::dot(tv, pv) * inv;
  if (!(u > 0 && u < 1)) return false;
  const glm::dvec3 qv = glm::cross(tv, e1);
  const double v = glm::dot(r.dir, qv) * inv;
  if (!(v > 0 && u + v < 1)) return false;
  const double t = glm::dot(e2, qv) * inv;
  if (!(t > 0 && t < r.length)) return false;
  // det = -dot(dir, e1 x e2): the sine of the ray's angle to the plane is |det| / |e1 x e2|.
  const double twice_area = glm::length(glm::cross(e1, e2));
  const double m = margin * twice_area / std::abs(det);
  if (!(t <= r.length - m)) return false;
  // Distance to an edge = barycentric weight of the opposite corner * that corner's height.
  const double w = 1 - u - v;
  if (!(w * twice_area >= m * glm::length(c - b) && u * twice_area >= m * glm::length(c - a) &&
        v * twice_area >= m * glm::length(b - a)))
    return false;
  return t >= offset() + m;
}

// Shell s (two triangles (0,1,2), (0,2,3), as drawn) proved to hide the node at p. The proof
// runs on the very float positions Embree holds (its vertex buffer, promoted to double: one
// cache line a corner, and exactly the geometry the reference's ray sees).
template <class Offset>
bool shell_hides(const VisibilityScene::Impl& vs, const Model& m, std::uint32_t s, const glm::dvec3& p,
                 const NodeRay& r, const Offset& offset, double margin) {
  if (!vs.vertices) return false;
  const auto& q = m.shells.nodes[s];
  const glm::dvec3 pc = p - vs.centre;
  auto corner = [&](std::uint32_t i) {
    return glm::dvec3(vs.vertices[3 * i], vs.vertices[3 * i + 1], vs.vertices[3 * i + 2]) - pc;
  };
  const glm::dvec3 a = corner(q[0]), c = corner(q[2]);
  if (triangle_hides(r, offset, margin, a, corner(q[1]), c)) return true;
  if (q[3] == q[2]) return false;
  return triangle_hides(r, offset, margin, a, c, corner(q[3]));
}

bool row_contains(std::span<const std::uint32_t> row, std::uint32_t v) {
  for (std::uint32_t x : row)
    if (x == v) return true;
  return false;
}

enum class Decision : std::uint8_t {
  kOutside, kImageVisible, kImageHidden, kRayVisible, kRayHidden, kDepthVisible, kPending
};
constexpr int kDecisionCounts = 6;  // all but kPending

// An occlusion ray the fast path left for a packet: the same segment occluded() tests.
struct PendingRay {
  std::size_t slot;  // where its answer goes
  std::uint32_t node;
  float org[3], dir[3], tfar;
};

void make_pending(const VisibilityScene::Impl& s, std::size_t slot, std::uint32_t n, const glm::dvec3& p,
                  const NodeRay& r, double offset, PendingRay& out) {
  const glm::dvec3 o = p + r.dir * offset - s.centre;
  out.slot = slot;
  out.node = n;
  out.org[0] = float(o.x), out.org[1] = float(o.y), out.org[2] = float(o.z);
  out.dir[0] = float(r.dir.x), out.dir[1] = float(r.dir.y), out.dir[2] = float(r.dir.z);
  out.tfar = r.length > offset ? float(r.length - offset) : -1.0f;  // -1: nothing to test, visible
}

// Traces `rays` one by one with rtcOccluded1, as the reference does, and calls done(ray,
// occluded) for each. Not in packets: Embree's 16-wide packets (rtcOccluded16) answered 2 of
// the real decks' 2.2 million segments otherwise than single rays (a segment grazing a shell
// edge in an axis-aligned orthographic view, where the answer depended on the packet's other
// rays). Single rays cost more here (1e6 sub-pixel shells: 464810 rays, 206 ms in packets,
// 238 ms one by one, the query's CPU time), but a node a ray decides now gets the reference's
// answer by construction.
template <class Done>
void trace_pending(const VisibilityScene::Impl& s, std::span<const PendingRay> rays, const Done& done) {
  NodeRayContext c;
  rtcInitIntersectContext(&c.ctx);
  c.prim_nodes = s.prim_nodes.data();
  for (const PendingRay& pr : rays) {
    if (!(pr.tfar > 0)) {
      done(pr, false);
      continue;
    }
    c.node = pr.node;
    RTCRay ray;
    ray.org_x = pr.org[0], ray.org_y = pr.org[1], ray.org_z = pr.org[2];
    ray.dir_x = pr.dir[0], ray.dir_y = pr.dir[1], ray.dir_z = pr.dir[2];
    ray.tnear = 0.0f, ray.tfar = pr.tfar, ray.time = 0.0f, ray.mask = ~0u, ray.id = 0, ray.flags = 0;
    rtcOccluded1(s.scene, &c.ctx, &ray);
    done(pr, ray.tfar < 0);
  }
}

// Hidden proofs on the 2 x 2 shells only for nodes whose mean edge is at least this many pixel
// footprints at the node (decide()).
constexpr double kProofEdgePixels = 1.0;

struct Tester {
  const VisibilityScene::Impl& s;
  const Model& m;
  const Topology& topo;
  Frame f;
  std::span<const std::uint32_t> ids;
  std::uint32_t w, h;
  double margin;
  std::span<const float> depth = {};  // view depth per pixel, +inf = nothing (optional)

  Decision reference(std::uint32_t n) const {
    const glm::dvec3 p = position(m, n);
    NodeRay r;
    if (!node_ray(f, p, r)) return Decision::kOutside;
    const double off = ray_offset(m, topo, n, s.diagonal);
    return occluded(s, n, p, r, off) ? Decision::kRayHidden : Decision::kRayVisible;
  }

  // The fast path in two steps, so that a batch of nodes can be projected (and their pixels
  // fetched ahead) before any is decided: the ID image reads were a fifth of the time.
  struct Projected {
    std::uint32_t n = 0;
    std::size_t slot = 0;
    bool inside = false;
    glm::dvec3 p{0};
    NodeRay r;
    long x0 = 0, y0 = 0;  // the 2 x 2 pixels whose centres surround the projection start here
  };

  // An image of the wrong size is not read (the rays decide); a precondition, checked anyway.
  bool image_ok() const { return ids.size() == std::size_t(w) * h; }
  bool depth_ok() const { return image_ok() && depth.size() == ids.size(); }

  // World size of a pixel at view depth d (model length unit).
  double footprint(double d) const { return 2 * f.sy * (f.perspective ? d : 1.0) / f.h; }

  // The depth-image decision (visibility.h) on the 2 x 2 pixels at (x0, y0), all inside the
  // image: kDepthVisible or kPending (undecided). `own` are n's shells.
  Decision depth_decide(const NodeRay& r, long x0, long y0, std::span<const std::uint32_t> own) const {
    if (own.empty()) return Decision::kPending;
    const std::size_t at = std::size_t(y0) * w + std::size_t(x0);
    const float* d = depth.data() + at;
    const double z00 = d[0], z10 = d[1], z01 = d[w], z11 = d[w + 1];
    if (!(std::isfinite(z00) && std::isfinite(z10) && std::isfinite(z01) && std::isfinite(z11))) return Decision::kPending;
    const double tol = kDepthFootprint * footprint(r.depth);
    // The four centres on one plane (no silhouette or step between them) ...
    if (!(std::abs(z00 + z11 - z10 - z01) <= kDepthTwist * tol)) return Decision::kPending;
    // ... and the node on it ...
    const double fx = r.px - 0.5 - double(x0), fy = r.py - 0.5 - double(y0);
    const double zi = (z00 * (1 - fx) + z10 * fx) * (1 - fy) + (z01 * (1 - fx) + z11 * fx) * fy;
    if (!(std::abs(r.depth - zi) <= tol)) return Decision::kPending;
    // ... and that plane is a sheet of n's own part (another part lying on it, in contact or a
    // shell thickness away, is within the tolerance: its IDs tell them apart): decide()
    // checks one_part_around() before calling this.
    return Decision::kDepthVisible;
  }

  // The guard of both visible rules (visibility.h): n's own shells are all of one part, each
  // of the 2 x 2 pixels shows a shell of that part, and each of their ring of 12 (all inside
  // the image) that part or nothing. Every sub-pixel occluder of the real decks was a shell of
  // another part, or of the node's part where the node lies on its border with another part;
  // background says nothing about either (and excluding it too cost 3 % more rays at 1e5).
  // (Remembering the IDs already looked up, to save part reads, was slower: 1e5, 9.2 -> 10.4 ms.)
  bool one_part_around(long x0, long y0, std::span<const std::uint32_t> own) const {
    if (own.empty() || x0 < 1 || y0 < 1 || x0 + 2 >= long(w) || y0 + 2 >= long(h)) return false;
    const std::uint32_t part = m.shells.part[own[0]];
    for (std::uint32_t e : own.subspan(1))
      if (m.shells.part[e] != part) return false;
    const std::size_t shells = m.shells.size();
    for (long y = y0 - 1; y <= y0 + 2; ++y) {
      const bool inner_row = y == y0 || y == y0 + 1;
      const std::uint32_t* id = ids.data() + std::size_t(y) * w + std::size_t(x0 - 1);
      for (int k = 0; k < 4; ++k) {
        if (id[k] == 0 && !(inner_row && (k == 1 || k == 2))) continue;  // background in the ring
        if (id[k] == 0 || id[k] > shells || m.shells.part[id[k] - 1] != part) return false;
      }
    }
    return true;
  }

  void project(std::uint32_t n, std::size_t slot, Projected& j) const {
    j.n = n, j.slot = slot;
    j.p = position(m, n);
    j.inside = node_ray(f, j.p, j.r);
    if (!j.inside) return;
    j.x0 = long(std::floor(j.r.px - 0.5)), j.y0 = long(std::floor(j.r.py - 0.5));
    if (image_ok() && j.x0 >= 1 && j.y0 >= 1 && j.x0 + 2 < long(w) && j.y0 + 2 < long(h)) {
      const std::uint32_t* px = ids.data() + std::size_t(j.y0) * w + std::size_t(j.x0);
      __builtin_prefetch(px - w - 1);  // the 4 x 4 block one_part_around() reads
      __builtin_prefetch(px - 1);
      __builtin_prefetch(px + w - 1);
      __builtin_prefetch(px + 2 * w - 1);
      if (depth_ok()) {
        const float* pd = depth.data() + std::size_t(j.y0) * w + std::size_t(j.x0);
        __builtin_prefetch(pd);
        __builtin_prefetch(pd + w);
      }
    }
  }

  Decision fast(std::uint32_t n, std::size_t slot = 0, PendingRay* pending = nullptr) const {
    Projected j;
    project(n, slot, j);
    return decide(j, pending);
  }

  Decision decide(const Projected& j, PendingRay* pending) const {
    if (!j.inside) return Decision::kOutside;
    const std::uint32_t n = j.n;
    const std::size_t slot = j.slot;
    const glm::dvec3& p = j.p;
    const NodeRay& r = j.r;
    const long x0 = j.x0, y0 = j.y0;
    const std::span<const std::uint32_t> own =
        n < topo.node_shells.rows() ? topo.node_shells.row(n) : std::span<const std::uint32_t>();
    const bool image = image_ok();
    const bool inner_inside = image && x0 >= 0 && y0 >= 0 && x0 + 1 < long(w) && y0 + 1 < long(h);
    std::uint32_t others[4];  // shells seen at those pixels that are not n's own
    int n_others = 0;
    auto consider = [&](long x, long y) {
      if (!image || x < 0 || y < 0 || x >= long(w) || y >= long(h)) return false;
      const std::uint32_t id = ids[std::size_t(y) * w + std::size_t(x)];
      if (id == 0 || id > m.shells.size()) return false;
      if (row_contains(own, id - 1)) return true;
      if (std::find(others, others + n_others, id - 1) == others + n_others) others[n_others++] = id - 1;
      return false;
    };
    int own_inner = 0;
    for (long dy = 0; dy <= 1; ++dy)
      for (long dx = 0; dx <= 1; ++dx) own_inner += consider(x0 + dx, y0 + dy);
    // Both visible rules only where one_part_around() holds (tried once, lazily).
    int one_part = -1;
    auto guarded = [&] {
      if (one_part < 0) one_part = one_part_around(x0, y0, own);
      return one_part == 1;
    };
    if (inner_inside && own_inner == 4 && guarded()) return Decision::kImageVisible;
    if (inner_inside && depth_ok()) {
      const Decision d = depth_decide(r, x0, y0, own);  // before the guard: it reads less
      if (d != Decision::kPending && guarded()) return d;
    }
    double edge = -1;  // n's mean edge, read on demand (its neighbours' positions)
    auto offset = [&] {
      if (edge < 0) edge = mean_edge(m, topo, n);
      return ray_offset(edge, s.diagonal);
    };
    // Hidden proofs on the shells of those pixels, where n's own edges are a pixel footprint
    // or longer (kProofEdgePixels). Where shells are smaller than a pixel, the shell a pixel
    // centre shows rarely covers the node, and the proofs cost more than the rays they save:
    // 1e6 shells at zoom 1 (edges under a pixel), ID + depth image, 1 thread, A/B in one
    // process: with them 238 ms CPU (21 % of the nodes proved hidden), without 196 ms; at
    // zoom 2, 92 vs 87 ms with the threshold at 1 pixel, 98 at 1.5; 1e5 shells and zoom 4
    // within noise.
    // (The ring of 12 pixels around them as well proved 0.7 % more of the real decks' nodes at
    // twice the cost of the query. A walk of up to 4 shells across edges towards the crossing
    // proves nearly every hidden node of 1e6 sub-pixel shells the 2 x 2 leaves
    // (bench_visibility_floor), but measured again on 2026-12-25 (plane steps, nearest first
    // with a depth image, one proof at the end, shell corners packed in one cache line): rays
    // 45 -> 22 % of the nodes, the query 20 % slower: each walk costs what the ray it saves
    // does. Nearest first without walks, and no proofs on shells seen behind the node: 10 %
    // slower. All left out.)
    if (n_others > 0) {
      offset();  // reads `edge`
      if (edge < kProofEdgePixels * footprint(r.depth)) n_others = 0;
    }
    for (int k = 0; k < n_others; ++k) {
      const std::uint32_t shell = others[k];
      if (shell < m.shells.flags.size() && (m.shells.flags[shell] & kShellDeleted)) continue;
      if (shell_hides(s, m, shell, p, r, offset, margin)) return Decision::kImageHidden;
    }
    // `pending`: where a node the image leaves undecided gets its ray (kPending), instead of
    // tracing it at once.
    if (pending) {
      make_pending(s, slot, n, p, r, offset(), *pending);
      return Decision::kPending;
    }
    return occluded(s, n, p, r, offset()) ? Decision::kRayHidden : Decision::kRayVisible;
  }
};

constexpr int kBatch = 32;  // nodes projected ahead of their decisions

bool is_visible(Decision d) {
  return d == Decision::kImageVisible || d == Decision::kRayVisible || d == Decision::kDepthVisible;
}

struct Counts {
  std::atomic<std::size_t> c[kDecisionCounts] = {};
  void add(const std::size_t (&local)[kDecisionCounts]) {
    for (int k = 0; k < kDecisionCounts; ++k) c[k].fetch_add(local[k], std::memory_order_relaxed);
  }
  void fill(VisibilityStats* st, std::size_t candidates) const {
    if (!st) return;
    st->candidates = candidates;
    st->outside = c[0];
    st->image_visible = c[1];
    st->image_hidden = c[2];
    st->rays = c[3] + c[4];
    st->depth_visible = c[5];
    st->visible = c[1] + c[3] + c[5];
  }
};

void check_inputs(const VisibilityScene& scene, const Model& model, const Topology& topo, const View& view,
                  std::span<const std::uint32_t> ids) {
  (void)scene, (void)model, (void)topo, (void)view, (void)ids;
  assert(scene.topology_version() == model.versions().topology);
  assert(scene.positions_version() == model.versions().positions);
  assert(topo.built_from_version == model.versions().topology);
}

}  // namespace

VisibilityScene::VisibilityScene(std::unique_ptr<Impl> s) : impl_(std::move(s)) {}
VisibilityScene::VisibilityScene(VisibilityScene&&) noexcept = default;
VisibilityScene& VisibilityScene::operator=(VisibilityScene&&) noexcept = default;
VisibilityScene::~VisibilityScene() = default;

Result<VisibilityScene> VisibilityScene::build(const Model& model) {
  auto s = std::make_unique<Impl>();
  const std::size_t ns = model.shells.size(), nn = model.nodes.size();
  s->prim_nodes.reserve(ns);
  s->prim_shell.reserve(ns);
  for (std::size_t e = 0; e < ns; ++e) {
    if (e < model.shells.flags.size() && (model.shells.flags[e] & kShellDeleted)) continue;
    const auto& q = model.shells.nodes[e];
    if (q[0] >= nn || q[1] >= nn || q[2] >= nn || q[3] >= nn) continue;  // not a valid shell
    s->prim_nodes.push_back(q);
    s->prim_shell.push_back(static_cast<std::uint32_t>(e));
  }
  const BoundingBox box = model.bounding_box();
  if (!box.empty) {
    s->centre = {0.5 * (box.min[0] + box.max[0]), 0.5 * (box.min[1] + box.max[1]), 0.5 * (box.min[2] + box.max[2])};
    s->diagonal = std::hypot(box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]);
  }
  if (!std::isfinite(s->diagonal)) s->diagonal = 0;
  s->node_count = nn;
  s->topology_version = model.versions().topology;
  s->positions_version = model.versions().positions;

  s->device = rtcNewDevice(nullptr);
  if (!s->device) return embree_error("Embree device could not be created");
  if (rtcGetDeviceProperty(s->device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) s->packet = 16;
  else if (rtcGetDeviceProperty(s->device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)) s->packet = 8;
  else if (rtcGetDeviceProperty(s->device, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED)) s->packet = 4;
  s->scene = rtcNewScene(s->device);
  if (!s->scene) return embree_error("Embree scene could not be created");
  // Watertight ray tests: a ray through a shared edge or corner (a symmetric view of a regular
  // grid hits them exactly) finds one of the shells there instead of slipping between them.
  // Embree honours the geometry's RTC_BUILD_QUALITY_REFIT (a refit instead of a rebuild after
  // vertex updates) only in a dynamic scene of low build quality (its two-level structure):
  // measured on 1e6 quads, a refit then takes 1/20 of a build, else about as long as one.
  rtcSetSceneFlags(s->scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(s->scene, RTC_BUILD_QUALITY_LOW);
  if (!s->prim_nodes.empty()) {
    s->geom = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_QUAD);
    if (!s->geom) return embree_error("Embree geometry could not be created");
    rtcSetGeometryBuildQuality(s->geom, RTC_BUILD_QUALITY_REFIT);
    s->vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(s->geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nn));
    auto* ix = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(s->geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4,
                                                                   4 * sizeof(std::uint32_t), s->prim_nodes.size()));
    if (!s->vertices || !ix) return embree_error("Embree could not allocate the visibility scene");
    Impl* sp = s.get();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nn, 16384), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) sp->write_vertex(model, i);
    });
    // Embree splits quad (v0, v1, v2, v3) into (v0, v1, v3) and (v2, v3, v1): starting at
    // corner 1 makes that diagonal the renderer's 0 - 2. A triangle (n3 == n2) stays as it is:
    // (n0, n1, n2) and a degenerate one.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sp->prim_nodes.size(), 16384),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) {
                          const auto& q = sp->prim_nodes[i];
                          const std::array<std::uint32_t, 4> v =
                              q[3] == q[2] ? q : std::array<std::uint32_t, 4>{q[1], q[2], q[3], q[0]};
                          std::copy(v.begin(), v.end(), ix + 4 * i);
                        }
                      });
    rtcSetGeometryOccludedFilterFunction(s->geom, reject_own_shells);
    rtcCommitGeometry(s->geom);
    rtcAttachGeometry(s->scene, s->geom);
  }
  rtcCommitScene(s->scene);
  if (rtcGetDeviceError(s->device) != RTC_ERROR_NONE) return embree_error("Embree failed to build the visibility scene");
  return VisibilityScene(std::move(s));
}

Status VisibilityScene::refit(const Model& model, std::span<const NodeIndex> moved) {
  Impl& s = *impl_;
  if (model.versions().topology != s.topology_version || model.nodes.size() != s.node_count)
    return make_error(ErrorCode::kInvalidArgument, "the model's topology changed since the visibility scene was built",
                      {}, 0, 0, "visibility");
  for (NodeIndex n : moved)
    if (n.value >= s.node_count)
      return make_error(ErrorCode::kInvalidArgument, "moved node index out of range", {}, 0, 0, "visibility");
  if (s.geom) {
    if (moved.empty()) {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.node_count, 16384),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) s.write_vertex(model, i);
                        });
    } else {
      for (NodeIndex n : moved) s.write_vertex(model, n.value);
    }
    rtcUpdateGeometryBuffer(s.geom, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(s.geom);
    rtcCommitScene(s.scene);
    if (rtcGetDeviceError(s.device) != RTC_ERROR_NONE) return embree_error("Embree failed to refit the visibility scene");
  }
  s.positions_version = model.versions().positions;
  return ok_status();
}

Status VisibilityScene::update(const Model& model) {
  if (model.versions().topology != impl_->topology_version || model.nodes.size() != impl_->node_count) {
    Result<VisibilityScene> fresh = build(model);
    if (!fresh) return fresh.error();
    *this = std::move(*fresh);
    return ok_status();
  }
  if (model.versions().positions == impl_->positions_version) return ok_status();
  return refit(model);
}

std::uint64_t VisibilityScene::topology_version() const { return impl_->topology_version; }
std::uint64_t VisibilityScene::positions_version() const { return impl_->positions_version; }
std::size_t VisibilityScene::primitive_count() const { return impl_->prim_shell.size(); }
ShellIndex VisibilityScene::shell_of_primitive(std::uint32_t prim) const {
  return prim < impl_->prim_shell.size() ? ShellIndex(impl_->prim_shell[prim]) : ShellIndex();
}
double VisibilityScene::diagonal() const { return impl_->diagonal; }
glm::dvec3 VisibilityScene::centre() const { return impl_->centre; }

namespace {

// One packet of up to N primary rays (N = 1, 4, 8 or 16), pixels (x0 + k, y) for k < count.
template <int N, class RayHitN>
void trace_row(const VisibilityScene::Impl& s, const Frame& f, std::uint32_t x0, std::uint32_t y, int count,
               std::span<std::uint32_t> out, std::span<float> depth, std::uint32_t w) {
  alignas(64) RayHitN rh;
  alignas(64) int valid[N];
  for (int k = 0; k < N; ++k) {
    valid[k] = k < count ? -1 : 0;
    glm::dvec3 o, d;
    f.pixel_ray(double(x0 + std::uint32_t(std::min(k, count - 1))) + 0.5, double(y) + 0.5, o, d);
    o -= s.centre;
    rh.ray.org_x[k] = float(o.x), rh.ray.org_y[k] = float(o.y), rh.ray.org_z[k] = float(o.z);
    rh.ray.dir_x[k] = float(d.x), rh.ray.dir_y[k] = float(d.y), rh.ray.dir_z[k] = float(d.z);
    rh.ray.tnear[k] = float(f.near_plane);
    rh.ray.tfar[k] = float(f.far_plane);
    rh.ray.time[k] = 0.0f;
    rh.ray.mask[k] = ~0u;
    rh.ray.id[k] = unsigned(k);
    rh.ray.flags[k] = 0;
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  if constexpr (N == 16) rtcIntersect16(valid, s.scene, &ctx, &rh);
  else if constexpr (N == 8) rtcIntersect8(valid, s.scene, &ctx, &rh);
  else rtcIntersect4(valid, s.scene, &ctx, &rh);
  for (int k = 0; k < count; ++k) {
    const std::size_t at = std::size_t(y) * w + x0 + std::uint32_t(k);
    const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
    out[at] = hit ? s.prim_shell[rh.hit.primID[k]] + 1 : 0u;
    if (!depth.empty()) depth[at] = hit ? rh.ray.tfar[k] : std::numeric_limits<float>::infinity();
  }
}

void trace_single(const VisibilityScene::Impl& s, const Frame& f, std::uint32_t x, std::uint32_t y,
                  std::span<std::uint32_t> out, std::span<float> depth, std::uint32_t w) {
  glm::dvec3 o, d;
  f.pixel_ray(double(x) + 0.5, double(y) + 0.5, o, d);
  o -= s.centre;
  RTCRayHit rh;
  rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(d.x), rh.ray.dir_y = float(d.y), rh.ray.dir_z = float(d.z);
  rh.ray.tnear = float(f.near_plane);
  rh.ray.tfar = float(f.far_plane);
  rh.ray.time = 0.0f;
  rh.ray.mask = ~0u;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect1(s.scene, &ctx, &rh);
  const bool hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  out[std::size_t(y) * w + x] = hit ? s.prim_shell[rh.hit.primID] + 1 : 0u;
  if (!depth.empty()) depth[std::size_t(y) * w + x] = hit ? rh.ray.tfar : std::numeric_limits<float>::infinity();
}

}  // namespace

void VisibilityScene::render_ids(const View& view, std::span<std::uint32_t> out) const {
  render_ids(view, out, {});
}

void VisibilityScene::render_ids(const View& view, std::span<std::uint32_t> out, std::span<float> depth) const {
  const std::uint32_t w = view.width, h = view.height;
  assert(out.size() == std::size_t(w) * h);
  assert(depth.empty() || depth.size() == out.size());
  const Impl& s = *impl_;
  if (depth.size() != out.size()) depth = {};
  if (!s.geom || out.size() != std::size_t(w) * h) {
    std::fill(out.begin(), out.end(), 0u);
    std::fill(depth.begin(), depth.end(), std::numeric_limits<float>::infinity());
    return;
  }
  const Frame f(view);
  constexpr std::uint32_t kTile = 8;
  tbb::parallel_for(tbb::blocked_range2d<std::uint32_t>(0, h, kTile, 0, w, kTile),
                    [&](const tbb::blocked_range2d<std::uint32_t>& r) {
                      for (std::uint32_t y = r.rows().begin(); y != r.rows().end(); ++y) {
                        for (std::uint32_t x = r.cols().begin(); x < r.cols().end();) {
                          const int count = int(std::min<std::uint32_t>(r.cols().end() - x, std::uint32_t(s.packet)));
                          if (s.packet == 16) trace_row<16, RTCRayHit16>(s, f, x, y, count, out, depth, w);
                          else if (s.packet == 8) trace_row<8, RTCRayHit8>(s, f, x, y, count, out, depth, w);
                          else if (s.packet == 4) trace_row<4, RTCRayHit4>(s, f, x, y, count, out, depth, w);
                          else trace_single(s, f, x, y, out, depth, w);
                          x += std::uint32_t(count);
                        }
                      }
                    });
}

std::vector<std::uint32_t> VisibilityScene::render_ids(const View& view) const {
  std::vector<std::uint32_t> out(std::size_t(view.width) * view.height);
  render_ids(view, out);
  return out;
}

std::vector<std::uint8_t> visible_nodes(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                        const View& view, std::span<const std::uint32_t> ids,
                                        std::span<const std::uint8_t> candidates, VisibilityStats* stats) {
  return visible_nodes(scene, model, topo, view, ids, {}, candidates, stats);
}

std::vector<NodeIndex> visible_nodes(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                     const View& view, std::span<const std::uint32_t> ids,
                                     std::span<const NodeIndex> candidates, VisibilityStats* stats) {
  return visible_nodes(scene, model, topo, view, ids, {}, candidates, stats);
}

namespace {

// The query both visible_nodes forms run: slots [0, count), node_of(slot) the node to test
// there (kNoIndex: none), done(slot, visible) the answer. Nodes are projected in batches (their
// pixels fetched ahead), decided by the image where it can, and the rest traced in packets at
// the end of each range. Returns the number of nodes tested.
template <class NodeOf, class Done>
std::size_t run_query(const Tester& t, std::size_t count, const NodeOf& node_of, const Done& done, Counts& counts) {
  std::atomic<std::size_t> tested{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    std::size_t local[kDecisionCounts] = {}, n_tested = 0;
    std::vector<PendingRay> pending;
    PendingRay pr;
    Tester::Projected batch[kBatch];
    int nb = 0;
    auto flush = [&] {
      for (int k = 0; k < nb; ++k) {
        const Decision d = t.decide(batch[k], &pr);
        if (d == Decision::kPending) {
          pending.push_back(pr);
          continue;
        }
        ++local[int(d)];
        done(batch[k].slot, is_visible(d));
      }
      nb = 0;
    };
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::uint32_t n = node_of(i);
      if (n == kNoIndex) continue;
      ++n_tested;
      t.project(n, i, batch[nb++]);
      if (nb == kBatch) flush();
    }
    flush();
    trace_pending(t.s, pending, [&](const PendingRay& q, bool hidden) {
      ++local[int(hidden ? Decision::kRayHidden : Decision::kRayVisible)];
      done(q.slot, !hidden);
    });
    counts.add(local);
    tested.fetch_add(n_tested, std::memory_order_relaxed);
  });
  return tested;
}

Tester make_tester(const VisibilityScene& scene, const Model& model, const Topology& topo, const View& view,
                   std::span<const std::uint32_t> ids, std::span<const float> depth) {
  check_inputs(scene, model, topo, view, ids);
  return Tester{scene.impl(), model,        topo, Frame(view), ids, view.width, view.height,
                kProofMargin * std::max(scene.diagonal(), 1e-300), depth};
}

}  // namespace

std::vector<std::uint8_t> visible_nodes(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                        const View& view, std::span<const std::uint32_t> ids,
                                        std::span<const float> depth, std::span<const std::uint8_t> candidates,
                                        VisibilityStats* stats) {
  const Tester t = make_tester(scene, model, topo, view, ids, depth);
  std::vector<std::uint8_t> out(model.nodes.size(), 0);
  Counts counts;
  const std::size_t tested = run_query(
      t, std::min(model.nodes.size(), candidates.size()),
      [&](std::size_t i) { return candidates[i] ? std::uint32_t(i) : kNoIndex; },
      [&](std::size_t i, bool visible) { out[i] = visible; }, counts);
  counts.fill(stats, tested);
  return out;
}

std::vector<NodeIndex> visible_nodes(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                     const View& view, std::span<const std::uint32_t> ids,
                                     std::span<const float> depth, std::span<const NodeIndex> candidates,
                                     VisibilityStats* stats) {
  const Tester t = make_tester(scene, model, topo, view, ids, depth);
  std::vector<NodeIndex> list;
  list.reserve(candidates.size());
  for (NodeIndex n : candidates)
    if (n.value < model.nodes.size()) list.push_back(n);
  std::sort(list.begin(), list.end());
  list.erase(std::unique(list.begin(), list.end()), list.end());
  std::vector<std::uint8_t> keep(list.size(), 0);
  Counts counts;
  const std::size_t tested = run_query(
      t, list.size(), [&](std::size_t i) { return list[i].value; },
      [&](std::size_t i, bool visible) { keep[i] = visible; }, counts);
  counts.fill(stats, tested);
  std::vector<NodeIndex> out;
  for (std::size_t i = 0; i < list.size(); ++i)
    if (keep[i]) out.push_back(list[i]);
  return out;
}

std::vector<OcclusionSegment> occlusion_segments(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                                 const View& view, std::span<const std::uint8_t> candidates) {
  assert(topo.built_from_version == model.versions().topology);
  const Frame f(view);
  std::vector<OcclusionSegment> out;
  const VisibilityScene::Impl& s = scene.impl();
  for (std::size_t i = 0; i < std::min(model.nodes.size(), candidates.size()); ++i) {
    if (!candidates[i]) continue;
    const std::uint32_t n = std::uint32_t(i);
    const glm::dvec3 p = position(model, n);
    NodeRay r;
    if (!node_ray(f, p, r)) continue;
    PendingRay pr;
    make_pending(s, 0, n, p, r, ray_offset(model, topo, n, s.diagonal), pr);
    OcclusionSegment& o = out.emplace_back();
    o.node = n, o.px = float(r.px), o.py = float(r.py), o.tfar = pr.tfar;
    std::copy(pr.org, pr.org + 3, o.org);
    std::copy(pr.dir, pr.dir + 3, o.dir);
  }
  return out;
}

std::vector<std::uint8_t> visible_nodes_reference(const VisibilityScene& scene, const Model& model,
                                                  const Topology& topo, const View& view,
                                                  std::span<const std::uint8_t> candidates) {
  assert(topo.built_from_version == model.versions().topology);
  const Tester t{scene.impl(), model, topo, Frame(view), {}, view.width, view.height, 0.0};
  std::vector<std::uint8_t> out(model.nodes.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, std::min(model.nodes.size(), candidates.size()), 1024),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        if (candidates[i]) out[i] = is_visible(t.reference(std::uint32_t(i)));
                    });
  return out;
}

}  // namespace mw::select
