// Fast marching with source tracking over a triangulated shell region (see geodesic.h).
#include "core/geodesic/geodesic.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>

namespace mw::geodesic {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// How far (fraction of the edge) a straight line may undercut the far end of the edge it
// crosses and still be trusted. Behind an obstacle the undercut grows with the distance from the
// shadow line; on a curved (non-developable) triangulation the unfolding itself is off by a
// little, and rejecting those lines for the edge path costs more than it saves. 1 % of the edge:
// the L-shaped plate stays exact, the second-order cylinder (mid-side nodes make its
// triangulation non-developable) goes from 3.8 % (no slack) to 0.5 %.
constexpr double kUndercut = 0.01;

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
  bool operator>(const QueueEntry& o) const { return d > o.d; }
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
    r.pos_.push_back(position(model.nodes, static_cast<std::uint32_t>(i)));
  }

  Triangulator tri(r.pos_, r.tris_);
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

  r.tri_normal_.resize(r.tris_.size());
  std::vector<std::uint32_t> count(r.nodes_.size() + 1, 0);
  for (std::size_t t = 0; t < r.tris_.size(); ++t) {
    const auto& v = r.tris_[t];
    const Vec3 e1 = r.pos_[v[1]] - r.pos_[v[0]], e2 = r.pos_[v[2]] - r.pos_[v[0]];
    const Vec3 c = cross(e1, e2);
    // A sliver (area ~ rounding of its edge lengths) has no usable plane: edge paths only.
    r.tri_normal_[t] = norm(c) > 1e-12 * (norm2(e1) + norm2(e2)) ? normalized(c) : Vec3{};
    for (std::uint32_t i : v) ++count[i + 1];
  }
  for (std::size_t i = 0; i < r.nodes_.size(); ++i) count[i + 1] += count[i];
  r.fan_begin_ = count;
  r.fan_.resize(r.tris_.size() * 3);
  for (std::size_t t = 0; t < r.tris_.size(); ++t)
    for (std::uint32_t i : r.tris_[t]) r.fan_[count[i]++] = static_cast<std::uint32_t>(t);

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
      if (in == 1)
        r.boundary_.push_back({NodeIndex(n[k]), NodeIndex(n[(k + 1) % corners]), row.size() == 1});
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

Result<std::vector<double>> RegionDistance::distances(std::span<const NodeIndex> sources,
                                                      std::span<const double> start) const {
  if (Status st = check_sources(sources, start); !st) return st.take_error();
  const std::size_t n = nodes_.size();
  std::vector<double> d(n, kInf);
  std::vector<double> off(n, 0);             // distance already travelled at the virtual source
  std::vector<Vec3> src(n);                  // virtual source, in the plane of triangle plane[i]
  std::vector<std::uint32_t> plane(n, kNoIndex);
  std::vector<std::uint8_t> popped(n, 0);
  std::vector<QueueEntry> heap;
  heap.reserve(n);
  const auto push = [&](double v, std::uint32_t i) {
    heap.push_back({v, i});
    std::push_heap(heap.begin(), heap.end(), std::greater<>{});
  };
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const std::uint32_t l = local_index(sources[i]);
    const double s0 = start.empty() ? 0.0 : start[i];
    if (s0 < d[l]) {
      d[l] = off[l] = s0;
      src[l] = pos_[l];
      push(s0, l);
    }
  }

  // Label-correcting: a node whose distance drops after it was marched is marched again. Each
  // drop is by more than a relative 1e-12, so this ends; the bound below only guards against
  // rounding games on hostile geometry (past it, a marched node is final, as in Dijkstra).
  const std::size_t pop_limit = 64 * n + 1024;
  std::size_t pops = 0;
  bool frozen_mode = false;
  const auto offer = [&](std::uint32_t target, double value, const Vec3& s, double s_off, std::uint32_t t) {
    if (!(value < d[target] * (1 - 1e-12)) || (frozen_mode && popped[target])) return;
    d[target] = value;
    src[target] = s;
    off[target] = s_off;
    plane[target] = norm2(tri_normal_[t]) > 0 ? t : kNoIndex;
    push(value, target);
  };
  // Source of node `owner` turned into the plane of triangle t about the node (the minimal
  // rotation taking the plane it was reached through to t's plane; across a shared edge that is
  // the unfolding about the edge). Orientation-free: a flipped neighbour normal is turned back.
  const auto source_in = [&](std::uint32_t owner, std::uint32_t t) {
    const Vec3 v = src[owner] - pos_[owner];
    if (plane[owner] == kNoIndex) return pos_[owner] + v;
    const Vec3& n2 = tri_normal_[t];
    Vec3 n1 = tri_normal_[plane[owner]];
    if (dot(n1, n2) < 0) n1 = n1 * -1.0;
    const double c = dot(n1, n2);
    const Vec3 w = cross(n1, n2);
    return pos_[owner] + v * c + cross(w, v) + w * (dot(w, v) / (1 + c));
  };
  // Triangle t = (p, q, target) with p and q reached: the straight line from p's source (then
  // from q's) to the target, where it enters t through the edge p-q. The line is trusted only
  // where it does not undercut the other end of the edge: a straight path to q shorter than q's
  // distance means something (a hole, the region's border) lies between, as at a re-entrant
  // corner, where the edge path makes the corner the new source instead.
  const auto through_edge = [&](std::uint32_t target, std::uint32_t p, std::uint32_t q, std::uint32_t t) {
    const Vec3& nt = tri_normal_[t];
    if (norm2(nt) == 0) return;
    const Vec3 pq = pos_[q] - pos_[p];
    const double l_pq = norm(pq);
    if (l_pq == 0) return;
    const Vec3 e1 = pq * (1 / l_pq), e2 = cross(nt, e1);
    const Vec3 pt = pos_[target] - pos_[p];
    const double c1 = dot(pt, e1), c2 = dot(pt, e2);
    const double l_pt = norm(pt), l_qt = norm(pos_[target] - pos_[q]);
    const double floor = std::max(d[p] - l_pt, d[q] - l_qt) - 1e-9 * (l_pt + l_qt);
    for (int k = 0; k < 2; ++k) {
      const std::uint32_t owner = k == 0 ? p : q, other = k == 0 ? q : p;
      const Vec3 rs = source_in(owner, t) - pos_[p];
      const double v1 = dot(rs, e1), v2 = dot(rs, e2);
      if (!(v2 * c2 < 0)) continue;  // source and target must lie on either side of p-q
      const double x = v1 + (c1 - v1) * (v2 / (v2 - c2));
      if (x < -1e-9 * l_pq || x > l_pq * (1 + 1e-9)) continue;  // the line misses the edge
      const double to_other = off[owner] + std::hypot((other == q ? l_pq : 0) - v1, v2);
      if (to_other < d[other] * (1 - 1e-9) - kUndercut * l_pq) continue;
      const double value = off[owner] + std::hypot(c1 - v1, c2 - v2);
      // |d_target - d_p| <= |p - target| on the mesh: a smaller value is an unfolding artefact.
      if (value < floor) continue;
      offer(target, value, pos_[p] + e1 * v1 + e2 * v2, off[owner], t);
    }
  };
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), std::greater<>{});
    const QueueEntry top = heap.back();
    heap.pop_back();
    const std::uint32_t a = top.node;
    if (top.d > d[a]) continue;  // stale entry
    frozen_mode = ++pops > pop_limit;
    popped[a] = 1;
    const double da = d[a];
    const Vec3 pa = pos_[a];
    for (std::uint32_t k = fan_begin_[a]; k < fan_begin_[a + 1]; ++k) {
      const std::uint32_t t = fan_[k];
      const auto& v = tris_[t];
      const std::uint32_t b = v[0] == a ? v[1] : v[0];
      const std::uint32_t c = v[0] == a || v[1] == a ? v[2] : v[1];
      // Along the edge: a becomes the neighbour's virtual source (the path may bend at a).
      offer(b, da + norm(pos_[b] - pa), pa, da, t);
      offer(c, da + norm(pos_[c] - pa), pa, da, t);
      if (d[b] < kInf) through_edge(c, a, b, t);
      if (d[c] < kInf) through_edge(b, a, c, t);
    }
  }
  return d;
}

Result<std::vector<double>> RegionDistance::edge_graph_distances(std::span<const NodeIndex> sources,
                                                                 std::span<const double> start) const {
  if (Status st = check_sources(sources, start); !st) return st.take_error();
  const std::size_t n = nodes_.size();
  std::vector<double> d(n, kInf);
  std::vector<QueueEntry> heap;
  const auto push = [&](double v, std::uint32_t i) {
    heap.push_back({v, i});
    std::push_heap(heap.begin(), heap.end(), std::greater<>{});
  };
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const std::uint32_t l = local_index(sources[i]);
    const double s0 = start.empty() ? 0.0 : start[i];
    if (s0 < d[l]) {
      d[l] = s0;
      push(s0, l);
    }
  }
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), std::greater<>{});
    const QueueEntry top = heap.back();
    heap.pop_back();
    if (top.d > d[top.node]) continue;
    const Vec3 pa = pos_[top.node];
    for (std::uint32_t k = fan_begin_[top.node]; k < fan_begin_[top.node + 1]; ++k)
      for (std::uint32_t v : tris_[fan_[k]]) {
        const double nd = top.d + norm(pos_[v] - pa);
        if (nd < d[v]) {
          d[v] = nd;
          push(nd, v);
        }
      }
  }
  return d;
}

}  // namespace mw::geodesic
