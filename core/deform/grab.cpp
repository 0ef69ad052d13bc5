// The prepared grab (grab.h): region, held border, geodesic distances, normals.
#include "core/deform/grab.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "core/geodesic/geodesic.h"

namespace mw::deform {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3 node_position(const Model& m, std::uint32_t i) { return {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; }

// Area-weighted normal of a shell (twice the area for a triangle, the cross product of the
// diagonals for a quad: both point along the shell's orientation).
Vec3 shell_area_normal(const Model& m, std::uint32_t s) {
  const auto& n = m.shells.nodes[s];
  const Vec3 p0 = node_position(m, n[0]), p1 = node_position(m, n[1]), p2 = node_position(m, n[2]);
  if (m.shells.is_triangle(s)) return cross(p1 - p0, p2 - p0);
  const Vec3 p3 = node_position(m, n[3]);
  return cross(p2 - p0, p3 - p1);
}

bool region_shell(const Model& m, std::uint32_t s, std::span<const std::uint8_t> selection) {
  if (m.shells.flags[s] & kShellDeleted) return false;
  for (std::uint32_t c : m.shells.nodes[s])
    if (!selection[c]) return false;
  return true;
}

// The held border's connected components (held nodes joined by region edges between two held
// nodes, which includes the held boundary edges and their mid-side nodes), largest first, the
// components beyond kMaxHeldComponents - 1 merged into the last one: each component costs a
// march. Merging only adds nodes to the full-motion set (a node level with the grab for the
// merged border may be nearer to one of its parts), so a selection held at many separate spots
// (scattered locked nodes) may get a plateau between those spots, as the earlier rule had.
constexpr std::size_t kMaxHeldComponents = 8;

std::vector<std::vector<NodeIndex>> held_components(const geodesic::RegionDistance& region, const Topology& topo,
                                                    std::span<const std::uint8_t> held) {
  const std::size_t n = held.size();
  std::vector<std::uint32_t> parent(n);
  for (std::uint32_t k = 0; k < n; ++k) parent[k] = k;
  auto find = [&](std::uint32_t k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  auto join = [&](std::uint32_t a, std::uint32_t b) {
    if (a == kNoIndex || b == kNoIndex || !held[a] || !held[b]) return;
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (const geodesic::RegionDistance::BoundaryEdge& e : region.boundary_edges()) {
    const std::uint32_t a = region.local_index(e.a), b = region.local_index(e.b);
    join(a, b);
    if (e.mid.valid()) join(a, region.local_index(e.mid));
  }
  const std::span<const NodeIndex> nodes = region.nodes();
  for (std::uint32_t k = 0; k < n; ++k) {
    if (!held[k]) continue;
    for (std::uint32_t j : topo.node_edge_neighbours.row(nodes[k].value)) join(k, region.local_index(NodeIndex(j)));
  }
  std::vector<std::uint32_t> slot(n, kNoIndex);
  std::vector<std::vector<NodeIndex>> out;
  for (std::uint32_t k = 0; k < n; ++k) {
    if (!held[k]) continue;
    const std::uint32_t r = find(k);
    if (slot[r] == kNoIndex) {
      slot[r] = std::uint32_t(out.size());
      out.emplace_back();
    }
    out[slot[r]].push_back(nodes[k]);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  if (out.size() > kMaxHeldComponents) {
    std::vector<NodeIndex>& last = out[kMaxHeldComponents - 1];
    for (std::size_t c = kMaxHeldComponents; c < out.size(); ++c) last.insert(last.end(), out[c].begin(), out[c].end());
    out.resize(kMaxHeldComponents);
  }
  return out;
}

// The free-end rule's distance field d_F (grab.h): the full-motion set F holds the region nodes
// of the grab's part that no held component is nearer to than to the grab, d_F the distance
// from F. A node counts as level with the grab within kLevelTolerance mean edges: on an
// irregular mesh no node lies exactly on the grab's level of a cut, and a strict test kept only
// part of the grab's cross-section in F (0.84 at some of its nodes on a band with 0.3-edge
// jitter, test_deform). A quarter edge takes that row in and no row an edge away; a node a
// distance e <= a quarter edge before the grab towards a held end then gets 1, not 1 - e / g.
Result<std::vector<double>> full_motion_distances(const geodesic::RegionDistance& region, const Topology& topo,
                                                  std::span<const NodeIndex> origin, std::span<const std::uint8_t> held,
                                                  std::span<const double> d_origin, std::span<const double> d_border,
                                                  double mean_edge, std::span<const NodeIndex> held_nodes) {
  constexpr double kLevelTolerance = 0.25;
  const std::size_t n = held.size();
  const std::span<const NodeIndex> nodes = region.nodes();
  std::vector<std::uint8_t> in_full(n, 0);
  for (std::size_t k = 0; k < n; ++k) in_full[k] = d_origin[k] < kInf;  // the grab's connected part
  if (!held_nodes.empty()) {
    const std::vector<std::vector<NodeIndex>> components = held_components(region, topo, held);
    std::vector<std::uint32_t> origin_local;
    for (NodeIndex o : origin) origin_local.push_back(region.local_index(o));
    const double tol = kLevelTolerance * mean_edge;
    // Per component: the nodes at least as far from it as the grab. One held component is the
    // whole border, whose field d_border already is.
    std::vector<std::vector<std::uint8_t>> not_nearer(components.size());
    std::vector<std::optional<Error>> errors(components.size());
    auto one = [&](std::size_t c) {
      std::vector<double> local;
      std::span<const double> d;
      if (components.size() == 1) {
        d = d_border;
      } else {
        Result<std::vector<double>> r = region.distances(components[c]);
        if (!r) {
          errors[c] = r.error();
          return;
        }
        local = std::move(*r);
        d = local;
      }
      double level = kInf;
      for (std::uint32_t o : origin_local) level = std::min(level, d[o]);
      std::vector<std::uint8_t>& mask = not_nearer[c];
      mask.resize(n);
      for (std::size_t k = 0; k < n; ++k) mask[k] = d[k] >= level - tol;
    };
    tbb::parallel_for(std::size_t(0), components.size(), one);
    for (const std::optional<Error>& e : errors)
      if (e) return *e;
    for (const std::vector<std::uint8_t>& mask : not_nearer)
      for (std::size_t k = 0; k < n; ++k) in_full[k] &= mask[k];
  }
  std::vector<NodeIndex> sources;
  for (std::size_t k = 0; k < n; ++k)
    if (in_full[k]) sources.push_back(nodes[k]);
  return region.distances(sources);  // never empty: the grab is level with itself
}

}  // namespace

double mean_selected_edge(const Model& model, const Topology& topo, std::span<const std::uint8_t> selection) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t e = 0; e < topo.edge_nodes.size(); ++e) {
    const auto [a, b] = topo.edge_nodes[e];
    if (!selection[a] || !selection[b]) continue;
    bool in_region = false;
    for (std::uint32_t s : topo.edge_shells.row(e)) in_region = in_region || region_shell(model, s, selection);
    if (!in_region) continue;
    sum += norm(node_position(model, a) - node_position(model, b));
    ++count;
  }
  return count ? sum / double(count) : 0.0;
}

std::vector<NodeIndex> axis_sources(const Model& model, const Topology& topo, std::span<const std::uint8_t> selection,
                                    std::span<const std::uint8_t> fixed, const Vec3& point, const Vec3& direction,
                                    double mean_edge) {
  const Vec3 u = normalized(direction);
  std::vector<double> dist(model.nodes.size(), kInf);
  double nearest = kInf;
  for (std::uint32_t i = 0; i < model.nodes.size(); ++i) {
    if (!selection[i] || (!fixed.empty() && fixed[i]) || topo.node_shells.row(i).empty()) continue;
    const Vec3 d = node_position(model, i) - point;
    const Vec3 across = d - u * dot(d, u);
    dist[i] = norm(across);
    nearest = std::min(nearest, dist[i]);
  }
  std::vector<NodeIndex> out;
  if (nearest == kInf) return out;
  const double reach = nearest + 0.5 * mean_edge;
  for (std::uint32_t i = 0; i < model.nodes.size(); ++i)
    if (dist[i] <= reach) out.push_back(NodeIndex(i));
  return out;
}

std::size_t PreparedGrab::held_count() const {
  std::size_t n = 0;
  for (std::uint8_t h : held_) n += h != 0;
  return n;
}

Result<PreparedGrab> PreparedGrab::prepare(const Model& model, const Topology& topo, const GrabSpec& spec) {
  const std::size_t n_nodes = model.nodes.size();
  if (spec.selection.size() != n_nodes)
    return make_error(ErrorCode::kInvalidArgument, "deform: the selection mask has " + std::to_string(spec.selection.size()) +
                                                       " entries for " + std::to_string(n_nodes) + " nodes");
  if (!spec.fixed.empty() && spec.fixed.size() != n_nodes)
    return make_error(ErrorCode::kInvalidArgument, "deform: the fixed-node mask has " + std::to_string(spec.fixed.size()) +
                                                       " entries for " + std::to_string(n_nodes) + " nodes");
  if (spec.origin.empty()) return make_error(ErrorCode::kInvalidArgument, "deform: no grab node");

  Result<geodesic::RegionDistance> region = geodesic::RegionDistance::build(model, topo, spec.selection);
  if (!region) return region.take_error();
  if (region->nodes().empty())
    return make_error(ErrorCode::kInvalidArgument,
                      "deform: the selection holds no whole shell (a shell moves only when all its corners are selected)");

  PreparedGrab g;
  g.free_ends_ = spec.free_ends;
  g.positions_version_ = model.versions().positions;
  g.topology_version_ = model.versions().topology;
  g.nodes_.assign(region->nodes().begin(), region->nodes().end());
  const std::size_t n = g.nodes_.size();
  g.held_.assign(n, 0);
  if (!spec.fixed.empty())
    for (std::size_t k = 0; k < n; ++k) g.held_[k] = spec.fixed[g.nodes_[k].value] ? 1 : 0;
  for (std::uint32_t i = 0; i < n_nodes; ++i)
    if (spec.selection[i] && region->local_index(NodeIndex(i)) == kNoIndex) ++g.selected_outside_;

  // The held border: boundary edges that hold (all of them without free ends).
  std::vector<std::uint8_t> free_node(n, 0);
  // A second-order edge's mid-side node goes with its corners: a held edge stays straight.
  for (const geodesic::RegionDistance::BoundaryEdge& e : region->boundary_edges()) {
    const std::uint32_t a = region->local_index(e.a), b = region->local_index(e.b);
    const std::uint32_t mid = e.mid.valid() ? region->local_index(e.mid) : kNoIndex;
    if (e.model_free && spec.free_ends) {
      ++g.free_boundary_edges_;
      free_node[a] = free_node[b] = 1;
      if (mid != kNoIndex) free_node[mid] = 1;
      continue;
    }
    g.held_[a] = g.held_[b] = 1;
    if (mid != kNoIndex) g.held_[mid] = 1;
  }

  // A rotation's axis row may cross the held border: its held or outside nodes are left out,
  // as long as one remains.
  // A hinge: the whole axis row on the held border, with free ends (a flange bent about its
  // fold line). Every node is then at least as far from the border as the axis, so the free-end
  // rule gives the whole selection the full turn; the held row stays (it lies on the axis).
  std::vector<NodeIndex> origin = spec.origin;
  bool hinge = false;
  if (origin.size() > 1) {
    std::erase_if(origin, [&](NodeIndex o) {
      const std::uint32_t k = o.value < n_nodes ? region->local_index(o) : kNoIndex;
      return k == kNoIndex || g.held_[k];
    });
    if (origin.empty() && spec.free_ends && g.free_boundary_edges_ > 0) {
      for (NodeIndex o : spec.origin)
        if (o.value < n_nodes && region->local_index(o) != kNoIndex && !(!spec.fixed.empty() && spec.fixed[o.value]))
          origin.push_back(o);
      hinge = !origin.empty();
    }
    if (origin.empty()) origin.push_back(spec.origin.front());  // reported below
  }
  for (NodeIndex o : origin) {
    const std::uint32_t k = o.value < n_nodes ? region->local_index(o) : kNoIndex;
    const std::string label = o.value < n_nodes ? std::to_string(model.nodes.label[o.value]) : std::to_string(o.value);
    if (k == kNoIndex)
      return make_error(ErrorCode::kInvalidArgument,
                        "deform: grab node " + label + " is not on a selected shell (select the shells around it)");
    if (!spec.fixed.empty() && spec.fixed[o.value])
      return make_error(ErrorCode::kInvalidArgument, "deform: grab node " + label + " is locked or on a rigid part");
    if (g.held_[k] && !hinge)
      return make_error(ErrorCode::kInvalidArgument,
                        "deform: grab node " + label + " lies on the held border of the selection: nothing would move");
  }
  g.origin_ = std::move(origin);

  std::vector<NodeIndex> held_nodes;
  for (std::size_t k = 0; k < n; ++k)
    if (g.held_[k]) held_nodes.push_back(g.nodes_[k]);
  // The two fields are independent marches over the same immutable region: run them together.
  std::optional<Result<std::vector<double>>> d_origin, d_border;
  tbb::parallel_invoke([&] { d_origin.emplace(region->distances(g.origin_)); },
                       [&] {
                         if (!held_nodes.empty()) d_border.emplace(region->distances(held_nodes));
                       });
  if (!*d_origin) return d_origin->take_error();
  g.d_origin_ = std::move(**d_origin);
  if (!d_border) {
    g.d_border_.assign(n, kInf);
  } else {
    if (!*d_border) return d_border->take_error();
    g.d_border_ = std::move(**d_border);
  }
  g.d_grab_ = kInf;
  for (NodeIndex o : g.origin_) g.d_grab_ = std::min(g.d_grab_, g.d_border_[region->local_index(o)]);
  // The free-end rule only where the grab's part of the region reaches a free end.
  if (spec.free_ends)
    for (std::size_t k = 0; k < n && !g.free_end_; ++k) g.free_end_ = free_node[k] && g.d_origin_[k] < kInf;

  // Positions, normals, the grab point and the affected shells.
  g.positions_.resize(n);
  g.normals_.assign(n, Vec3{});
  for (std::size_t k = 0; k < n; ++k) g.positions_[k] = node_position(model, g.nodes_[k].value);
  std::vector<std::uint32_t> shells;
  double edge_sum = 0.0;
  std::size_t edge_count = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = g.nodes_[k].value;
    Vec3 normal;
    for (std::uint32_t s : topo.node_shells.row(i)) {
      if (model.shells.flags[s] & kShellDeleted) continue;
      if (!g.held_[k]) shells.push_back(s);
      if (!region_shell(model, s, spec.selection)) continue;
      normal += shell_area_normal(model, s);
    }
    g.normals_[k] = normalized(normal);
    for (std::uint32_t j : topo.node_edge_neighbours.row(i))
      if (j > i && region->local_index(NodeIndex(j)) != kNoIndex) {
        edge_sum += norm(node_position(model, i) - node_position(model, j));
        ++edge_count;
      }
  }
  std::sort(shells.begin(), shells.end());
  shells.erase(std::unique(shells.begin(), shells.end()), shells.end());
  g.affected_shells_ = std::move(shells);
  g.mean_edge_ = edge_count ? edge_sum / double(edge_count) : 0.0;

  Vec3 sum, normal;
  for (NodeIndex o : g.origin_) {
    const std::uint32_t k = region->local_index(o);
    sum += g.positions_[k];
    normal += g.normals_[k];
  }
  g.grab_point_ = sum * (1.0 / double(g.origin_.size()));
  g.grab_normal_ = normalized(normal);

  if (g.free_end_) {
    Result<std::vector<double>> d_full = full_motion_distances(*region, topo, g.origin_, g.held_, g.d_origin_,
                                                               g.d_border_, g.mean_edge_, held_nodes);
    if (!d_full) return d_full.take_error();
    g.d_full_ = std::move(*d_full);
  }
  return g;
}

}  // namespace mw::deform
