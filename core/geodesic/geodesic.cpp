// Fast marching with source tracking over a triangulated shell region (see geodesic.h).
#include "core/geodesic/geodesic.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace mw::geodesic {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// How far (fraction of the edge) a straight line may undercut the far end of the edge it
// crosses and still be trusted. Behind an obstacle the undercut grows with the distance from the
// shadow line; on a curved (non-developable) triangulation the unfolding itself drifts a little,
// and rejecting those lines for the edge path costs more than it saves. Measured on the tests'
// meshes: no slack puts the second-order cylinder (its mid-side nodes make the triangulation
// non-developable) 3.8 % off; 1 % gives 0.5 %, 3 % keeps the L-shaped plate exact and brings
// the triangulated saddle from 1.2 % to 0.5 %; 10 % and more: no better anywhere.
constexpr double kUndercut = 0.03;

// This library links nothing of mw_core (mw_core links it), so errors are built here.
Error invalid_argument(std::string message) {
  Error e;
  e.code = ErrorCode::kInvalidArgument;
  e.message = std::move(message);
  return e;
}

Vec3 position(const Nodes& nodes, std::uint32_t i) { return {nodes.x[i], nodes.y[i], nodes.z[i]}; }

// Splits one shell's outline (corners with their mid-side nodes in between, local indices) into
// triangles: corner triangles cut off where both neighbours of a corner are mid-side nodes, the
// rest a triangle, a quad split along its shorter diagonal or a fan.
class Triangulator {
 public:
  Triangulator(const std::vector<Vec3>& pos, std::vector<std::array<std::uint32_t, 3>>& out)
      : pos_(pos), out_(out) {}

  void add(std::span<const std::uint32_t> loop_in, std::span<const bool> mid_in) {
    std::array<std::uint32_t, 8> v{};
    std::array<bool, 8> mid{};
    std::size_t n = 0;
    for (std::size_t i = 0; i < loop_in.size(); ++i) {  // drop repeated corners (degenerate quads)
      if (n > 0 && v[n - 1] == loop_in[i]) continue;
      v[n] = loop_in[i];
      mid[n] = mid_in[i];
      ++n;
    }
    while (n > 1 && v[n - 1] == v[0]) --n;
    if (n < 3) return;
    // Corner ears between two mid-side nodes (second-order shells).
    for (std::size_t i = 0; i < n && n > 3;) {
      const std::size_t p = (i + n - 1) % n, q = (i + 1) % n;
      if (!mid[i] && mid[p] && mid[q]) {
        emit(v[p], v[i], v[q]);
        for (std::size_t k = i; k + 1 < n; ++k) {
          v[k] = v[k + 1];
          mid[k] = mid[k + 1];
        }
        --n;
      } else {
        ++i;
      }
    }
    if (n == 3) {
      emit(v[0], v[1], v[2]);
    } else if (n == 4) {
      if (norm2(pos_[v[0]] - pos_[v[2]]) <= norm2(pos_[v[1]] - pos_[v[3]])) {
        emit(v[0], v[1], v[2]);
        emit(v[0], v[2], v[3]);
      } else {
        emit(v[0], v[1], v[3]);
        emit(v[1], v[2], v[3]);
      }
    } else {
      std::size_t apex = 0;  // a mid-side node if any: its fan avoids slivers along a straight edge
      for (std::size_t i = 0; i < n; ++i)
        if (mid[i]) { apex = i; break; }
      for (std::size_t k = 1; k + 1 < n; ++k) emit(v[apex], v[(apex + k) % n], v[(apex + k + 1) % n]);
    }
  }

 private:
  void emit(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (a == b || b == c || a == c) return;
    out_.push_back({a, b, c});
  }
  const std::vector<Vec3>& pos_;
  std::vector<std::array<std::uint32_t, 3>>& out_;
};

struct QueueEntry {
  double d;
  std::uint32_t node;
};

// Min-queue of (distance, node) as a 4-ary heap: half the depth of a binary heap, and the four
// children of a slot share a cache line. Stale entries are skipped by the caller.
class MinQueue {
 public:
  void reserve(std::size_t n) { h_.reserve(n); }
  bool empty() const { return h_.empty(); }
  void push(double d, std::uint32_t node) {
    std::size_t i = h_.size();
    h_.push_back({d, node});
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (!(d < h_[parent].d)) break;
      h_[i] = h_[parent];
      i = parent;
    }
    h_[i] = {d, node};
  }
  QueueEntry pop() {
    const QueueEntry top = h_.front();
    const QueueEntry last = h_.back();
    h_.pop_back();
    const std::size_t n = h_.size();
    if (n == 0) return top;
    std::size_t i = 0;
    for (;;) {
      const std::size_t first = 4 * i + 1;
      if (first >= n) break;
      std::size_t best = first;
      const std::size_t end = std::min(first + 4, n);
      for (std::size_t c = first + 1; c < end; ++c)
        if (h_[c].d < h_[best].d) best = c;
      if (!(h_[best].d < last.d)) break;
      h_[i] = h_[best];
      i = best;
    }
    h_[i] = last;
    return top;
  }

 private:
  std::vector<QueueEntry> h_;
};

}  // namespace

Result<RegionDistance> RegionDistance::build(const Model& model, const Topology& topo,
                                             std::span<const std::uint8_t> region_nodes) {
  const Shells& sh = model.shells;
  const std::size_t node_count = model.nodes.size();
  if (region_nodes.size() != node_count)
    return invalid_argument("geodesic region: the node mask has " + std::to_string(region_nodes.size()) +
                            " entries, the model has " + std::to_string(node_count) + " nodes");
  if (topo.shell_edges.size() != sh.size())
    return invalid_argument("geodesic region: the topology was built for " + std::to_string(topo.shell_edges.size()) +
                            " shells, the model has " + std::to_string(sh.size()));
  const bool has_mid = sh.midside.size() == sh.size();

  RegionDistance r;
  std::vector<Vec3> pos;  // region node positions (local order)
  std::vector<std::uint8_t> in_region(sh.size(), 0);
  std::vector<std::uint32_t> local(node_count, kNoIndex);
  constexpr std::uint32_t kMarked = 0;
  for (std::size_t s = 0; s < sh.size(); ++s) {
    if (sh.flags[s] & kShellDeleted) continue;
    const auto& n = sh.nodes[s];
    const int corners = sh.is_triangle(s) ? 3 : 4;
    bool all = true;
    for (int k = 0; k < corners; ++k) all = all && n[k] < node_count && region_nodes[n[k]] != 0;
    if (!all) continue;
    in_region[s] = 1;
    ++r.shell_count_;
    for (int k = 0; k < corners; ++k) local[n[k]] = kMarked;
    if (has_mid)
      for (int k = 0; k < corners; ++k)
        if (const std::uint32_t m = sh.midside[s][k]; m < node_count) local[m] = kMarked;
  }
  for (std::size_t i = 0; i < node_count; ++i) {
    if (local[i] != kMarked) continue;
    local[i] = static_cast<std::uint32_t>(r.nodes_.size());
    r.nodes_.emplace_back(static_cast<std::uint32_t>(i));
    pos.push_back(position(model.nodes, static_cast<std::uint32_t>(i)));
  }

  Triangulator tri(pos, r.tris_);
  r.tris_.reserve(r.shell_count_ * 2);
  for (std::size_t s = 0; s < sh.size(); ++s) {
    if (!in_region[s]) continue;
    const auto& n = sh.nodes[s];
    const int corners = sh.is_triangle(s) ? 3 : 4;
    std::array<std::uint32_t, 8> loop{};
    std::array<bool, 8> mid{};
    std::size_t len = 0;
    for (int k = 0; k < corners; ++k) {
      loop[len] = local[n[k]];
      mid[len++] = false;
      if (has_mid)
        if (const std::uint32_t m = sh.midside[s][k]; m < node_count) {
          loop[len] = local[m];
          mid[len++] = true;
        }
    }
    tri.add(std::span(loop.data(), len), std::span(mid.data(), len));
  }

  // Triangle planes: unit normal (zero for a sliver, whose area is ~ the rounding of its edge
  // lengths) and e1 along edge 0; the corners in (e1, n x e1), the corner angles. Each pass below
  // writes only its own triangle or node: TBB-parallel, the same result on any thread count.
  const std::size_t tri_count = r.tris_.size();
  const std::size_t local_count = r.nodes_.size();
  r.frames_.resize(tri_count);
  std::vector<Vec3> normal(tri_count), axis(tri_count);
  std::vector<std::array<double, 3>> angle(tri_count);
  const auto triangles = [&](auto&& body) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tri_count, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t t = range.begin(); t != range.end(); ++t) body(t);
    });
  };
  triangles([&](std::size_t t) {
    const auto& v = r.tris_[t];
    const Vec3 e01 = pos[v[1]] - pos[v[0]], e02 = pos[v[2]] - pos[v[0]];
    const Vec3 c = cross(e01, e02);
    Frame& f = r.frames_[t];
    f.len = {norm(e01), norm(pos[v[2]] - pos[v[1]]), norm(e02)};
    if (!(norm(c) > 1e-12 * (norm2(e01) + norm2(e02)))) return;
    normal[t] = normalized(c);
    axis[t] = e01 * (1 / f.len[0]);
    f.x1 = f.len[0];
    f.x2 = dot(e02, axis[t]);
    f.y2 = dot(e02, cross(normal[t], axis[t]));
    const double a0 = std::atan2(f.y2, f.x2), a1 = std::atan2(f.y2, f.x1 - f.x2);
    angle[t] = {a0, a1, std::numbers::pi - a0 - a1};
    for (int k = 0; k < 3; ++k)
      if (angle[t][k] > std::numbers::pi / 2 * (1 + 1e-9)) f.obtuse |= static_cast<std::uint8_t>(1u << k);
  });
  std::vector<std::uint32_t> count(local_count + 1, 0);
  for (std::size_t t = 0; t < tri_count; ++t)
    for (std::uint32_t i : r.tris_[t]) ++count[i + 1];
  for (std::size_t i = 0; i < local_count; ++i) count[i + 1] += count[i];
  r.fan_begin_ = count;
  r.fan_.resize(tri_count * 3);
  r.fan_slot_.resize(tri_count * 3);
  for (std::size_t t = 0; t < tri_count; ++t)
    for (std::uint8_t slot = 0; slot < 3; ++slot) {
      const std::uint32_t i = r.tris_[t][slot];
      r.fan_slot_[count[i]] = slot;
      r.fan_[count[i]++] = static_cast<std::uint32_t>(t);
    }

  // Node tangent frames: the normal is the angle-weighted mean of the fan's normals, each turned
  // to face like the first (shells of two parts may be oriented apart); u along the first
  // triangle's e1. A source direction is kept in its node's frame and mapped into each fan
  // triangle by the minimal rotation between the two normals. On a developable mesh whose
  // normals all turn about one direction (plane, cylinder) these maps compose exactly, so the
  // unfolding stays exact there.
  // Orientation from the topology: across an edge of exactly two triangles the second is
  // oriented against the first (shells of two parts, or one part's flipped shells, may be wound
  // apart). At a fold of 90 degrees and more the normals alone cannot tell which way it turns.
  std::vector<std::int8_t> orient(tri_count, 0);
  std::vector<std::uint32_t> component(tri_count, 0), queue;
  for (std::uint32_t seed = 0; seed < tri_count; ++seed) {
    if (orient[seed] != 0) continue;
    orient[seed] = 1;
    component[seed] = seed;
    queue.assign(1, seed);
    while (!queue.empty()) {
      const std::uint32_t t = queue.back();
      queue.pop_back();
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = r.tris_[t][k], b = r.tris_[t][(k + 1) % 3];
        std::uint32_t other = kNoIndex, found = 0;
        bool same_direction = false;
        for (std::uint32_t j = r.fan_begin_[a]; j < r.fan_begin_[a + 1]; ++j) {
          const std::uint32_t t2 = r.fan_[j];
          const auto& v2 = r.tris_[t2];
          if (t2 == t || (v2[0] != b && v2[1] != b && v2[2] != b)) continue;
          other = t2;
          ++found;
          same_direction = v2[(r.fan_slot_[j] + 1) % 3] == b;
        }
        if (found != 1 || orient[other] != 0) continue;  // a free or non-manifold edge, or known
        orient[other] = static_cast<std::int8_t>(same_direction ? -orient[t] : orient[t]);
        component[other] = component[seed];
        queue.push_back(other);
      }
    }
  }

  // Node tangent frames: the normal is the angle-weighted mean of the fan's oriented normals
  // (triangles of another orientation component, met at a T-joint or a node shared by parts,
  // turned to face like the first); u along the first triangle's e1. A source direction is kept
  // in its node's frame and mapped into each fan triangle by the minimal rotation between the
  // two normals. On a developable mesh whose normals all turn about one direction (plane,
  // cylinder, a straight fold) these maps compose exactly, so the unfolding stays exact there.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, local_count, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      Vec3 ref, sum;
      std::uint32_t first = kNoIndex;
      const auto facing = [&](std::uint32_t t) {
        const double o = orient[t];
        if (component[t] == component[first]) return o;
        return dot(normal[t], ref) * o < 0 ? -o : o;
      };
      for (std::uint32_t k = r.fan_begin_[i]; k < r.fan_begin_[i + 1]; ++k) {
        const std::uint32_t t = r.fan_[k];
        if (r.frames_[t].x1 == 0) continue;
        if (first == kNoIndex) first = t, ref = normal[t] * static_cast<double>(orient[t]);
        sum += normal[t] * (facing(t) * angle[t][r.fan_slot_[k]]);
      }
      if (first == kNoIndex) continue;  // slivers only: edge paths
      Vec3 nv = normalized(sum);
      if (norm2(nv) == 0 || dot(nv, ref) <= 1e-6) nv = ref;  // a fold flat onto itself
      // e1 of the first triangle is not parallel to nv: its plane's normal is within 90 degrees.
      const Vec3 u = normalized(axis[first] - nv * dot(axis[first], nv));
      for (std::uint32_t k = r.fan_begin_[i]; k < r.fan_begin_[i + 1]; ++k) {
        const std::uint32_t t = r.fan_[k];
        Frame& f = r.frames_[t];
        if (f.x1 == 0) continue;
        const int slot = r.fan_slot_[k];
        const double fs = facing(t);
        const Vec3 nt = normal[t] * fs;
        const double c = dot(nv, nt);
        f.mirror[slot] = fs < 0;
        if (1 + c < 1e-6) continue;  // folded back onto itself: no map (cs = sn = 0), edge paths
        const Vec3 w = cross(nv, nt);
        const Vec3 ru = u * c + cross(w, u) + w * (dot(w, u) / (1 + c));  // u turned into t's plane
        f.cs[slot] = dot(ru, axis[t]);
        f.sn[slot] = dot(ru, cross(normal[t], axis[t]));
      }
    }
  });

  for (std::size_t s = 0; s < sh.size(); ++s) {
    if (!in_region[s]) continue;
    const auto& n = sh.nodes[s];
    const int corners = sh.is_triangle(s) ? 3 : 4;
    for (int k = 0; k < corners; ++k) {
      const std::uint32_t e = topo.shell_edges[s][k];
      if (e == kNoIndex || e >= topo.edge_shells.rows()) continue;
      const auto row = topo.edge_shells.row(e);
      std::size_t in = 0;
      for (std::uint32_t t : row) in += t < in_region.size() && in_region[t];
      if (in == 1) {
        const std::uint32_t mid = sh.midside.empty() ? kNoIndex : sh.midside[s][k];
        r.boundary_.push_back({NodeIndex(n[k]), NodeIndex(n[(k + 1) % corners]), row.size() == 1,
                               mid == kNoIndex ? NodeIndex{} : NodeIndex(mid)});
      }
    }
  }
  return r;
}

std::uint32_t RegionDistance::local_index(NodeIndex node) const {
  const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), node);
  return it != nodes_.end() && *it == node ? static_cast<std::uint32_t>(it - nodes_.begin()) : kNoIndex;
}

Status RegionDistance::check_sources(std::span<const NodeIndex> sources, std::span<const double> start) const {
  if (!start.empty() && start.size() != sources.size())
    return invalid_argument("geodesic distances: " + std::to_string(start.size()) + " start distances for " +
                            std::to_string(sources.size()) + " sources");
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (local_index(sources[i]) == kNoIndex)
      return invalid_argument("geodesic distances: source " + std::to_string(i) + " (node index " +
                              std::to_string(sources[i].value) + ") is not a node of the region");
    if (!start.empty() && !(std::isfinite(start[i]) && start[i] >= 0))
      return invalid_argument("geodesic distances: start distance " + std::to_string(i) + " is " +
                              std::to_string(start[i]) + " (must be finite and >= 0)");
  }
  return ok_status();
}

namespace {

struct Point2 {
  double x = 0, y = 0;
};
inline Point2 operator-(Point2 a, Point2 b) { return {a.x - b.x, a.y - b.y}; }
inline Point2 operator+(Point2 a, Point2 b) { return {a.x + b.x, a.y + b.y}; }
inline double cross2(Point2 a, Point2 b) { return a.x * b.y - a.y * b.x; }
inline double length2(Point2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }

// Per-node marching state, kept together.
struct NodeState {
  double d = kInf;
  double off = 0;  // distance already travelled at the virtual source
  Point2 src;      // virtual source - node, in the node's tangent frame
  std::uint8_t popped = 0;   // marched with its current d
  std::uint8_t again = 0;    // lowered after a march: the next march corrects every neighbour
  std::uint8_t touched = 0;  // lowered in this march step, queued at its end
};

}  // namespace

Result<std::vector<double>> RegionDistance::distances(std::span<const NodeIndex> sources,
                                                      std::span<const double> start) const {
  if (Status st = check_sources(sources, start); !st) return st.take_error();
  const std::size_t n = nodes_.size();
  std::vector<NodeState> state(n);
  MinQueue heap;
  heap.reserve(n + sources.size());
  const auto push = [&](double v, std::uint32_t i) { heap.push(v, i); };
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const std::uint32_t l = local_index(sources[i]);
    const double s0 = start.empty() ? 0.0 : start[i];
    if (s0 < state[l].d) {
      state[l].d = state[l].off = s0;
      push(s0, l);
    }
  }

  // Label-correcting: a node whose distance drops after it was marched is marched again. Each
  // drop is by more than a relative 1e-12, so this ends; the bound below only guards against
  // rounding games on hostile geometry (past it, a marched node is final, as in Dijkstra).
  const std::size_t pop_limit = 64 * n + 1024;
  std::size_t pops = 0;
  bool frozen_mode = false;
  std::vector<std::uint32_t> touched;
  // Offers `value` to corner `slot` of triangle t, its source at `s` (t's frame) with `s_off`.
  const auto offer = [&](const std::array<std::uint32_t, 3>& v, const Frame& f, int slot,
                         double value, Point2 s, double s_off) {
    NodeState& st = state[v[slot]];
    if (!(value < st.d * (1 - 1e-12)) || (frozen_mode && st.popped)) return;
    st.d = value;
    st.off = s_off;
    st.again |= st.popped;  // marched before: marched again with this value, correcting all
    st.popped = 0;
    if (!st.touched) {  // queued once per step, at its lowest value (fewer stale entries)
      st.touched = 1;
      touched.push_back(v[slot]);
    }
    if (f.x1 == 0) {  // no plane to carry a direction through: the node becomes its own source
      st.src = {};
      st.off = value;
    } else {
      const Point2 w = s - Point2{slot == 0 ? 0 : (slot == 1 ? f.x1 : f.x2), slot == 2 ? f.y2 : 0};
      const double c = f.cs[slot], sn = f.sn[slot], m = f.mirror[slot] ? -1.0 : 1.0;
      st.src = {c * w.x + sn * w.y, m * (c * w.y - sn * w.x)};
    }
  };
  while (!heap.empty()) {
    const QueueEntry top = heap.pop();
    const std::uint32_t a = top.node;
    if (top.d > state[a].d) continue;  // stale entry
    frozen_mode = ++pops > pop_limit;
    state[a].popped = 1;
    const bool again = state[a].again != 0;
    state[a].again = 0;
    const double da = state[a].d;
    for (std::uint32_t k = fan_begin_[a]; k < fan_begin_[a + 1]; ++k) {
      const std::uint32_t t = fan_[k];
      const auto& v = tris_[t];
      const Frame& f = frames_[t];
      const int ia = fan_slot_[k], ib = ia == 2 ? 0 : ia + 1, ic = ia == 0 ? 2 : ia - 1;
      const Point2 corner[3] = {{0, 0}, {f.x1, 0}, {f.x2, f.y2}};
      // Along the edge: a becomes the neighbour's virtual source (the path may bend at a).
      offer(v, f, ib, da + f.len[ia], corner[ia], da);
      offer(v, f, ic, da + f.len[ic], corner[ia], da);
      if (f.x1 == 0) continue;
      const bool b_final = state[v[ib]].popped != 0, c_final = state[v[ic]].popped != 0;
      if (!b_final && !c_final) continue;

      // A corner's source in t's frame.
      // A corner's source in t's frame: out of the node's tangent frame.
      const auto source_2d = [&](int slot) {
        const Point2 w = state[v[slot]].src;
        const double c = f.cs[slot], sn = f.sn[slot], m = f.mirror[slot] ? -1.0 : 1.0;
        return corner[slot] + Point2{c * w.x - sn * m * w.y, sn * w.x + c * m * w.y};
      };
      const Point2 sa = source_2d(ia);
      // Triangle t = (p, q, target), p and q marched: the straight line from p's source (then
      // from q's) to the target, where it enters t through the edge p-q. Only the later of p
      // and q to be marched tries it, so both ends are final (a node marched again tries again).
      // The line is trusted only where it does not undercut the edge's far end: a straight path
      // to the far end shorter than that end's distance means something (a hole, the region's
      // border) lies between, as at a re-entrant corner, where the edge path makes the corner
      // the new source.
      const auto through_edge = [&](int it, int ip, int iq, Point2 sp, Point2 sq) {
        const Point2 pt = corner[it], pp = corner[ip], pq = corner[iq];
        const Point2 u = pq - pp;
        const double l_pq = f.len[ip == (iq + 1) % 3 ? iq : ip];
        const double side_t = cross2(u, pt - pp);
        // Both ends carrying the same source (to a thousandth of the edge) give one line.
        const Point2 dq = sq - sp;
        const double tol = 1e-3 * l_pq;
        const bool one_source = dq.x * dq.x + dq.y * dq.y <= tol * tol &&
                                std::abs(state[v[ip]].off - state[v[iq]].off) <= tol;
        for (int k2 = 0; k2 < (one_source ? 1 : 2); ++k2) {
          const int io = k2 == 0 ? ip : iq, iother = k2 == 0 ? iq : ip;
          const Point2 s = k2 == 0 ? sp : sq;
          const NodeState& owner = state[v[io]];
          if (!(cross2(u, s - pp) * side_t < 0)) continue;  // source and target on either side of p-q
          const Point2 st = pt - s;
          const double den = cross2(u, st);
          if (den == 0) continue;
          const double lambda = cross2(s - pp, st) / den;
          if (lambda < -1e-9 || lambda > 1 + 1e-9) continue;  // the line misses the edge
          const double value = owner.off + length2(st);
          if (!(value < state[v[it]].d * (1 - 1e-12))) continue;
          const double to_other = owner.off + length2(corner[iother] - s);
          if (to_other < state[v[iother]].d * (1 - 1e-9) - kUndercut * l_pq) continue;
          // |d_target - d_p| <= |p - target| on the mesh: a smaller value is an unfolding artefact.
          const double l_pt = f.len[ip == (it + 1) % 3 ? it : ip], l_qt = f.len[iq == (it + 1) % 3 ? it : iq];
          if (value < std::max(state[v[ip]].d - l_pt, state[v[iq]].d - l_qt) - 1e-9 * (l_pt + l_qt)) continue;
          offer(v, f, it, value, s, owner.off);
        }
      };
      // A target marched already has its final distance, unless its angle is obtuse: only
      // then can the line through the opposite edge reach it before both ends are marched.
      if (b_final && (!c_final || again || (f.obtuse >> ic) & 1u)) through_edge(ic, ia, ib, sa, source_2d(ib));
      if (c_final && (!b_final || again || (f.obtuse >> ib) & 1u)) through_edge(ib, ia, ic, sa, source_2d(ic));
    }
    for (std::uint32_t i : touched) {
      state[i].touched = 0;
      push(state[i].d, i);
    }
    touched.clear();
  }
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = state[i].d;
  return d;
}

Result<std::vector<double>> RegionDistance::edge_graph_distances(std::span<const NodeIndex> sources,
                                                                 std::span<const double> start) const {
  if (Status st = check_sources(sources, start); !st) return st.take_error();
  const std::size_t n = nodes_.size();
  std::vector<double> d(n, kInf);
  MinQueue heap;
  heap.reserve(n + sources.size());
  const auto push = [&](double v, std::uint32_t i) { heap.push(v, i); };
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const std::uint32_t l = local_index(sources[i]);
    const double s0 = start.empty() ? 0.0 : start[i];
    if (s0 < d[l]) {
      d[l] = s0;
      push(s0, l);
    }
  }
  while (!heap.empty()) {
    const QueueEntry top = heap.pop();
    if (top.d > d[top.node]) continue;
    for (std::uint32_t k = fan_begin_[top.node]; k < fan_begin_[top.node + 1]; ++k) {
      const auto& v = tris_[fan_[k]];
      const Frame& f = frames_[fan_[k]];
      const int ia = fan_slot_[k];
      // The two edges at the node: ia -> ia + 1 and ia + 2 -> ia.
      const std::uint32_t nb[2] = {v[(ia + 1) % 3], v[(ia + 2) % 3]};
      const double len[2] = {f.len[ia], f.len[(ia + 2) % 3]};
      for (int j = 0; j < 2; ++j) {
        const double nd = top.d + len[j];
        if (nd < d[nb[j]]) {
          d[nb[j]] = nd;
          push(nd, nb[j]);
        }
      }
    }
  }
  return d;
}

}  // namespace mw::geodesic
