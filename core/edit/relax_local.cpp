// relax_local_edit: relax() on a copy of the shells around a region (relax_local.h says why the
// copy gives relax()'s whole-model result), and folding an edit into the step before it.
#include "core/edit/relax_local.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "core/features/features.h"
#include "core/relax/surface.h"
#include "core/topology/topology.h"

namespace mw::edit {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Element rings: the nodes of the shells of each node of a ring form the next one. What
// relax() reads around a movable node reaches two rings out (a neighbour's feature edges and
// their "in line" neighbours, a neighbour's surface patch), so the local model keeps every
// shell of the nodes up to kContextRings beyond the movable ones.
constexpr int kContextRings = 2;
constexpr std::uint16_t kUnreached = 0xFFFF;
constexpr int kMaxMarginRings = 60000;  // levels fit 16 bits

// Per model node and shell marks, allocated once per call and cleared entry by entry after each
// use, so a region of many pieces costs its pieces, not a model-size fill per piece.
struct Scratch {
  std::vector<std::uint16_t> level;      // per node: ring, kUnreached
  std::vector<std::uint8_t> in_local;    // per node
  std::vector<std::uint32_t> local_of;   // per node: local index, kNoIndex
  std::vector<std::uint8_t> shell_taken; // per shell
  explicit Scratch(const Model& m)
      : level(m.nodes.size(), kUnreached), in_local(m.nodes.size(), 0), local_of(m.nodes.size(), kNoIndex),
        shell_taken(m.shells.size(), 0) {}
};

struct LocalModel {
  Model model;
  std::vector<std::uint32_t> global;    // local node -> model node, ascending
  std::vector<std::uint8_t> movable;    // per local node
  std::uint32_t seed = kNoIndex;        // local index of params.seed
};

// `level` (per model node, kUnreached = not reached) gets the ring of every node up to
// `rings`, starting from the nodes in `start` (ring 0). Returns the reached nodes in ring order.
std::vector<std::uint32_t> rings_from(const Model& m, const Topology& topo, std::vector<std::uint32_t> start, int rings,
                                      std::vector<std::uint16_t>& level) {
  std::vector<std::uint32_t> reached;
  for (std::uint32_t i : start)
    if (level[i] == kUnreached) {
      level[i] = 0;
      reached.push_back(i);
    }
  std::size_t ring_begin = 0;
  for (int r = 1; r <= rings; ++r) {
    const std::size_t ring_end = reached.size();
    for (std::size_t k = ring_begin; k < ring_end; ++k) {
      const std::uint32_t i = reached[k];
      if (i >= topo.node_shells.rows()) continue;
      for (std::uint32_t s : topo.node_shells.row(i))
        for (std::uint32_t j : m.shells.nodes[s])
          if (level[j] == kUnreached) {
            level[j] = static_cast<std::uint16_t>(r);
            reached.push_back(j);
          }
    }
    ring_begin = ring_end;
  }
  return reached;
}

Result<LocalModel> extract(const Model& m, const Topology& topo, std::vector<std::uint32_t> region, int margin,
                           const relax::RelaxParams& params, Scratch& scratch) {
  const std::size_t n = m.nodes.size();
  const int movable_rings = std::min(margin, kMaxMarginRings);  // more rings than that reach every node anyway
  std::vector<std::uint16_t>& level = scratch.level;
  const std::vector<std::uint32_t> reached = rings_from(m, topo, std::move(region), movable_rings + kContextRings, level);
  // Shells of the reached nodes, in the model's order (the order relax() would see them in).
  std::vector<std::uint32_t> shells;
  std::vector<std::uint8_t>& shell_taken = scratch.shell_taken;
  for (std::uint32_t i : reached) {
    if (i >= topo.node_shells.rows()) continue;
    for (std::uint32_t s : topo.node_shells.row(i))
      if (!shell_taken[s]) {
        shell_taken[s] = 1;
        shells.push_back(s);
      }
  }
  std::sort(shells.begin(), shells.end());
  // Local nodes: every node of those shells (corners and mid-side nodes) and the region's own.
  std::vector<std::uint32_t> nodes = reached;
  std::vector<std::uint8_t>& in_local = scratch.in_local;
  for (std::uint32_t i : nodes) in_local[i] = 1;
  auto take = [&](std::uint32_t j) {
    if (j < n && !in_local[j]) {
      in_local[j] = 1;
      nodes.push_back(j);
    }
  };
  for (std::uint32_t s : shells) {
    for (std::uint32_t j : m.shells.nodes[s]) take(j);
    if (!m.shells.midside.empty())
      for (std::uint32_t j : m.shells.midside[s]) take(j);
  }
  std::sort(nodes.begin(), nodes.end());

  LocalModel lm;
  lm.global = nodes;
  std::vector<std::uint32_t>& local_of = scratch.local_of;
  for (std::size_t k = 0; k < nodes.size(); ++k) local_of[nodes[k]] = static_cast<std::uint32_t>(k);
  Model& lo = lm.model;
  lo.parts = m.parts;
  lo.materials = m.materials;
  lo.units = m.units;
  lo.nodes.x.resize(nodes.size());
  lo.nodes.y.resize(nodes.size());
  lo.nodes.z.resize(nodes.size());
  lo.nodes.label.resize(nodes.size());
  lo.nodes.flags.assign(nodes.size(), 0);
  lm.movable.assign(nodes.size(), 0);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const std::uint32_t i = nodes[k];
    lo.nodes.x[k] = m.nodes.x[i];
    lo.nodes.y[k] = m.nodes.y[i];
    lo.nodes.z[k] = m.nodes.z[i];
    lo.nodes.label[k] = m.nodes.label[i];
    if (!m.nodes.flags.empty()) lo.nodes.flags[k] = m.nodes.flags[i];
    lm.movable[k] = level[i] <= movable_rings && (params.movable.empty() || params.movable[i]) ? 1 : 0;
  }
  // Nodes of beams, springs, solids and welds never move (what relax() does with model.others).
  if (params.features.fix_other_element_nodes)
    for (std::uint32_t j : m.others.nodes)
      if (j < n && local_of[j] != kNoIndex) lm.movable[local_of[j]] = 0;
  Shells& ls = lo.shells;
  ls.reserve(shells.size());
  const bool thickness = !m.shells.thickness.empty(), offset = !m.shells.offset.empty(), midside = !m.shells.midside.empty();
  for (std::uint32_t s : shells) {
    std::array<std::uint32_t, 4> q{};
    for (std::size_t c = 0; c < 4; ++c) q[c] = local_of[m.shells.nodes[s][c]];
    ls.nodes.push_back(q);
    ls.label.push_back(m.shells.label[s]);
    ls.part.push_back(m.shells.part[s]);
    ls.type.push_back(m.shells.type[s]);
    ls.flags.push_back(m.shells.flags.empty() ? std::uint8_t{0} : m.shells.flags[s]);
    if (thickness) ls.thickness.push_back(m.shells.thickness[s]);
    if (offset) ls.offset.push_back(m.shells.offset[s]);
    if (midside) {
      std::array<std::uint32_t, 4> ms{};
      for (std::size_t c = 0; c < 4; ++c) {
        const std::uint32_t j = m.shells.midside[s][c];
        ms[c] = j < n ? local_of[j] : kNoIndex;
      }
      ls.midside.push_back(ms);
    }
  }
  if (params.seed != kNoIndex) lm.seed = params.seed < n ? local_of[params.seed] : kNoIndex;
  // The marks go back to unset for the next piece.
  for (std::uint32_t i : nodes) level[i] = kUnreached, in_local[i] = 0, local_of[i] = kNoIndex;
  for (std::uint32_t s : shells) shell_taken[s] = 0;
  if (params.seed != kNoIndex && (lm.seed == kNoIndex || !lm.movable[lm.seed]))
    return make_error(ErrorCode::kInvalidArgument, "the seed node is not in the region or its margin", {}, 0, 0, "relax");
  return lm;
}

bool same_features(const features::FeatureParams& a, const features::FeatureParams& b) {
  return a.crease_angle_deg == b.crease_angle_deg && a.in_line_turn_deg == b.in_line_turn_deg &&
         a.corner_angle_deg == b.corner_angle_deg && a.part_borders == b.part_borders &&
         a.fix_other_element_nodes == b.fix_other_element_nodes;
}

// The document's features and surface (built on `topo`) for the local model: per local edge the
// bits of its model edge, per local node its kind, line neighbours, patch and curve piece, the
// curve's neighbours outside the copy cut off (only a walk past two fixed rings would reach them).
void map_prepared(const features::Features& gf, const relax::OriginalSurface& gs, const Topology& topo, const LocalModel& lm,
                  const Topology& local_topo, features::Features& f, relax::OriginalSurface& s) {
  const std::size_t n = lm.global.size();
  auto local_of = [&](std::uint32_t g) {
    const auto it = std::lower_bound(lm.global.begin(), lm.global.end(), g);
    return it != lm.global.end() && *it == g ? static_cast<std::uint32_t>(it - lm.global.begin()) : kNoIndex;
  };
  constexpr std::uint8_t kFeatureMask =
      features::kEdgeBoundary | features::kEdgeNonManifold | features::kEdgePartBorder | features::kEdgeCrease;
  f.edge_bits.assign(local_topo.edge_count(), 0);
  for (std::size_t e = 0; e < local_topo.edge_count(); ++e) {
    // Local order is the model's order, so a local edge's ends ascend in the model too.
    const std::array<std::uint32_t, 2> key = {lm.global[local_topo.edge_nodes[e][0]], lm.global[local_topo.edge_nodes[e][1]]};
    const auto it = std::lower_bound(topo.edge_nodes.begin(), topo.edge_nodes.end(), key);
    if (it != topo.edge_nodes.end() && *it == key) f.edge_bits[e] = gf.edge_bits[static_cast<std::size_t>(it - topo.edge_nodes.begin())];
    if (f.edge_bits[e] & kFeatureMask) ++f.feature_edges;
  }
  f.kind.resize(n);
  f.line_neighbours.begin.assign(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t g = lm.global[k];
    f.kind[k] = gf.kind[g];
    f.corners += f.kind[k] == features::NodeKind::kCorner;
    f.line_nodes += f.kind[k] == features::NodeKind::kLine;
    for (std::uint32_t j : gf.line_neighbours.row(g))
      if (const std::uint32_t l = local_of(j); l != kNoIndex) f.line_neighbours.items.push_back(l);
    f.line_neighbours.begin[k + 1] = static_cast<std::uint32_t>(f.line_neighbours.items.size());
  }
  s.x.resize(n), s.y.resize(n), s.z.resize(n), s.frame.resize(n), s.curve.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t g = lm.global[k];
    s.x[k] = gs.x[g], s.y[k] = gs.y[g], s.z[k] = gs.z[g];
    s.frame[k] = gs.frame[g];
    s.curve[k] = gs.curve[g];
    if (s.curve[k].prev != kNoIndex) s.curve[k].prev = local_of(s.curve[k].prev);
    if (s.curve[k].next != kNoIndex) s.curve[k].next = local_of(s.curve[k].next);
  }
  s.kind = f.kind;
  s.walk = &local_topo.node_edge_neighbours;
}

// The pieces of region + margin that the springs couple: movable nodes (within `margin` rings,
// allowed by params.movable, not locked, not other elements' nodes) joined when they share a
// shell, each in ascending order, the pieces by their first node. One hierarchical seed reaches
// only its own piece (its rings grow through moved neighbours), so each piece gets its own.
std::vector<std::vector<std::uint32_t>> movable_pieces(const Model& m, const Topology& topo, const std::vector<std::uint32_t>& region,
                                                       int margin, const relax::RelaxParams& params, Scratch& scratch) {
  std::vector<std::uint16_t>& level = scratch.level;
  const std::vector<std::uint32_t> reached = rings_from(m, topo, region, std::min(margin, kMaxMarginRings), level);
  std::vector<std::uint8_t>& movable = scratch.in_local;  // borrowed, cleared below
  for (std::uint32_t i : reached)
    movable[i] = (params.movable.empty() || params.movable[i]) && !(!m.nodes.flags.empty() && (m.nodes.flags[i] & kNodeLocked));
  if (params.features.fix_other_element_nodes)
    for (std::uint32_t j : m.others.nodes)
      if (j < movable.size() && level[j] != kUnreached) movable[j] = 0;
  std::vector<std::uint32_t> order = reached;
  std::sort(order.begin(), order.end());
  std::vector<std::vector<std::uint32_t>> pieces;
  std::vector<std::uint32_t> stack;
  for (std::uint32_t start : order) {
    if (movable[start] != 1) continue;
    std::vector<std::uint32_t> piece;
    movable[start] = 2;  // taken
    stack.assign(1, start);
    while (!stack.empty()) {
      const std::uint32_t i = stack.back();
      stack.pop_back();
      piece.push_back(i);
      if (i >= topo.node_shells.rows()) continue;
      for (std::uint32_t s : topo.node_shells.row(i)) {
        for (std::uint32_t j : m.shells.nodes[s])
          if (movable[j] == 1) movable[j] = 2, stack.push_back(j);
        if (!m.shells.midside.empty())  // mid-side nodes follow their shell's corners: the same piece
          for (std::uint32_t j : m.shells.midside[s])
            if (j < movable.size() && movable[j] == 1) movable[j] = 2, stack.push_back(j);
      }
    }
    std::sort(piece.begin(), piece.end());
    pieces.push_back(std::move(piece));
  }
  for (std::uint32_t i : reached) level[i] = kUnreached, movable[i] = 0;
  return pieces;
}

Result<Edit> relax_local(Document& doc, std::vector<std::uint32_t> region, int margin_rings, const relax::RelaxParams& params,
                         LocalRelaxStats* stats, const relax::RelaxControl& control, LocalSurface surface) {
  const Clock::time_point start = Clock::now();
  const Model& m = doc.model();
  auto bad = [](std::string msg) { return make_error(ErrorCode::kInvalidArgument, std::move(msg), {}, 0, 0, "relax-local"); };
  if (margin_rings < 0) return bad("the margin must not be negative (element rings)");
  if (region.empty()) return bad("the region has no node");
  if (!params.movable.empty() && params.movable.size() != m.nodes.size())
    return bad("the movable set has " + std::to_string(params.movable.size()) + " entries, the model " +
               std::to_string(m.nodes.size()) + " nodes");
  for (std::uint32_t i : region)
    if (i >= m.nodes.size()) return bad("node index " + std::to_string(i) + " is not in the model");
  if (surface == LocalSurface::kOriginal && !same_features(params.features, doc.feature_params()))
    return bad("the document's surface was found with other feature settings (crease, corner, part borders) than asked for");
  // The document's features and surface first: they may refresh the topology referred to below.
  const features::Features* original_features = surface == LocalSurface::kOriginal ? &doc.features() : nullptr;
  const relax::OriginalSurface* original_surface = surface == LocalSurface::kOriginal ? &doc.original_surface() : nullptr;
  LocalRelaxStats local;
  const Topology& topo = doc.topology();
  std::sort(region.begin(), region.end());
  region.erase(std::unique(region.begin(), region.end()), region.end());
  local.region_nodes = region.size();
  Scratch scratch(m);
  // The hierarchical method without a given seed: one run per piece the springs couple, each
  // seeded at its own worst shell. Otherwise one run over region + margin.
  std::vector<std::vector<std::uint32_t>> pieces;
  int piece_margin = margin_rings;
  if (params.method == relax::Method::kHierarchical && params.seed == kNoIndex) {
    pieces = movable_pieces(m, topo, region, margin_rings, params, scratch);
    piece_margin = 0;
  }
  if (pieces.empty()) pieces.push_back(std::move(region));
  local.pieces = pieces.size();
  local.extract_seconds = seconds_since(start);

  struct Moved {
    std::uint32_t node;
    double x, y, z;
  };
  std::vector<Moved> moved;
  relax::RelaxStats& total = local.relax;
  for (std::size_t piece = 0; piece < pieces.size(); ++piece) {
    if (piece > 0 && control.cancel && control.cancel->load()) {
      total.cancelled = true;
      break;
    }
    const Clock::time_point t_extract = Clock::now();
    Result<LocalModel> lm = extract(m, topo, std::move(pieces[piece]), piece_margin, params, scratch);
    if (!lm) return lm.take_error();
    local.local_nodes += lm->global.size();
    local.local_shells += lm->model.shells.size();
    for (std::uint8_t b : lm->movable) local.movable_nodes += b;
    local.extract_seconds += seconds_since(t_extract);

    const Clock::time_point t_topo = Clock::now();
    const Topology local_topo = build_topology(lm->model);
    local.topology_seconds += seconds_since(t_topo);

    relax::RelaxParams p = params;
    p.movable = lm->movable;
    p.seed = lm->seed;
    const Clock::time_point t_relax = Clock::now();
    features::Features mapped_features;
    relax::OriginalSurface mapped_surface;
    relax::PreparedSurface prepared;
    if (original_features) {
      map_prepared(*original_features, *original_surface, topo, *lm, local_topo, mapped_features, mapped_surface);
      prepared = {&mapped_features, &mapped_surface};
    }
    Result<relax::RelaxResult> r = relax::relax(lm->model, local_topo, p, control, prepared);
    if (!r) return r.take_error();
    local.relax_seconds += seconds_since(t_relax);

    relax::RelaxStats st = r->stats;
    auto to_global = [&](std::uint32_t k) { return k == kNoIndex ? kNoIndex : lm->global[k]; };
    st.seed = to_global(st.seed);
    st.max_move_ratio_node = to_global(st.max_move_ratio_node);
    if (piece == 0) {
      total = st;
    } else {  // the pieces' statistics together: sums, the largest, all converged
      total.iterations = std::max(total.iterations, st.iterations);
      total.converged = total.converged && st.converged;
      total.cancelled = total.cancelled || st.cancelled;
      total.last_max_move = std::max(total.last_max_move, st.last_max_move);
      total.node_updates += st.node_updates;
      total.inversions_prevented += st.inversions_prevented;
      total.polished_nodes += st.polished_nodes;
      total.guard_pulled_back += st.guard_pulled_back;
      total.guard_failures_left += st.guard_failures_left;
      total.polish_seconds += st.polish_seconds;
      total.movable_nodes += st.movable_nodes;
      total.surface_nodes += st.surface_nodes;
      total.line_nodes += st.line_nodes;
      total.corner_nodes += st.corner_nodes;
      total.feature_edges += st.feature_edges;
      total.max_feature_drift = std::max(total.max_feature_drift, st.max_feature_drift);
      total.coarse_parts_held.insert(total.coarse_parts_held.end(), st.coarse_parts_held.begin(), st.coarse_parts_held.end());
      if (st.max_move_ratio > total.max_move_ratio) {
        total.max_move_ratio = st.max_move_ratio;
        total.max_move_ratio_node = st.max_move_ratio_node;
      }
      total.seconds += st.seconds;
      total.seconds_per_iteration = 0;  // per piece only
    }
    for (std::size_t k = 0; k < r->nodes.size(); ++k) {
      assert(lm->movable[r->nodes[k]]);  // relax() moves movable nodes only (mid-side nodes too: place_midside_nodes)
      moved.push_back({lm->global[r->nodes[k]], r->x[k], r->y[k], r->z[k]});
    }
  }
  std::sort(total.coarse_parts_held.begin(), total.coarse_parts_held.end());
  total.coarse_parts_held.erase(std::unique(total.coarse_parts_held.begin(), total.coarse_parts_held.end()),
                                total.coarse_parts_held.end());
  std::sort(moved.begin(), moved.end(), [](const Moved& a, const Moved& b) { return a.node < b.node; });
  std::vector<NodeIndex> nodes;
  std::vector<double> x, y, z;
  nodes.reserve(moved.size()), x.reserve(moved.size()), y.reserve(moved.size()), z.reserve(moved.size());
  for (const Moved& mv : moved) nodes.push_back(NodeIndex(mv.node)), x.push_back(mv.x), y.push_back(mv.y), z.push_back(mv.z);
  Result<Edit> e = move_nodes_edit(doc, nodes, x, y, z, "relax-local");
  local.seconds = seconds_since(start);
  if (stats) *stats = local;
  return e;
}

}  // namespace

Result<Edit> relax_local_edit(Document& doc, std::span<const NodeIndex> region, int margin_rings,
                              const relax::RelaxParams& params, LocalRelaxStats* stats, const relax::RelaxControl& control,
                              LocalSurface surface) {
  std::vector<std::uint32_t> nodes;
  nodes.reserve(region.size());
  for (NodeIndex i : region) nodes.push_back(i.value);
  return relax_local(doc, std::move(nodes), margin_rings, params, stats, control, surface);
}

Result<Edit> relax_local_edit(Document& doc, std::span<const std::uint8_t> region_mask, int margin_rings,
                              const relax::RelaxParams& params, LocalRelaxStats* stats, const relax::RelaxControl& control,
                              LocalSurface surface) {
  if (region_mask.size() != doc.model().nodes.size())
    return make_error(ErrorCode::kInvalidArgument,
                      "the region mask has " + std::to_string(region_mask.size()) + " entries, the model " +
                          std::to_string(doc.model().nodes.size()) + " nodes",
                      {}, 0, 0, "relax-local");
  std::vector<std::uint32_t> nodes;
  for (std::size_t i = 0; i < region_mask.size(); ++i)
    if (region_mask[i]) nodes.push_back(static_cast<std::uint32_t>(i));
  return relax_local(doc, std::move(nodes), margin_rings, params, stats, control, surface);
}

std::vector<NodeIndex> nodes_moved_by_last_step(const Document& doc) {
  std::vector<NodeIndex> out;
  if (!doc.can_undo()) return out;
  for (std::uint32_t i : moved_nodes(doc.history().undo_step().edit)) out.push_back(NodeIndex(i));
  return out;
}

namespace {

struct Position {
  double x, y, z;
};

double distance(const Position& a, const Position& b) { return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z); }

// Corner angle at b between a and c (radians); 0 for a degenerate corner.
double corner_angle(const Position& a, const Position& b, const Position& c) {
  const double ux = a.x - b.x, uy = a.y - b.y, uz = a.z - b.z, vx = c.x - b.x, vy = c.y - b.y, vz = c.z - b.z;
  const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  return std::atan2(std::hypot(cx, cy, cz), ux * vx + uy * vy + uz * vz);
}

}  // namespace

DeformedRegion deformed_region(Document& doc, std::span<const NodeIndex> moved, std::span<const double> before_x,
                               std::span<const double> before_y, std::span<const double> before_z, double tolerance) {
  DeformedRegion out;
  const Model& m = doc.model();
  const std::size_t n = m.nodes.size();
  const std::size_t count = std::min({moved.size(), before_x.size(), before_y.size(), before_z.size()});
  // Before-positions of the moved nodes, the first entry of each.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> index;  // node, entry
  index.reserve(count);
  for (std::size_t k = 0; k < count; ++k)
    if (moved[k].value < n) index.emplace_back(moved[k].value, static_cast<std::uint32_t>(k));
  std::stable_sort(index.begin(), index.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  index.erase(std::unique(index.begin(), index.end(), [](const auto& a, const auto& b) { return a.first == b.first; }), index.end());
  out.moved = index.size();
  auto now = [&](std::uint32_t i) { return Position{m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; };
  auto before = [&](std::uint32_t i) {
    const auto it = std::lower_bound(index.begin(), index.end(), std::pair<std::uint32_t, std::uint32_t>{i, 0});
    if (it == index.end() || it->first != i) return now(i);
    return Position{before_x[it->second], before_y[it->second], before_z[it->second]};
  };
  for (const auto& entry : index)
    out.max_displacement = std::max(out.max_displacement, distance(now(entry.first), before(entry.first)));
  if (index.empty()) return out;
  const Topology& topo = doc.topology();
  std::vector<std::uint32_t> shells;
  for (const auto& entry : index)
    if (entry.first < topo.node_shells.rows())
      for (std::uint32_t s : topo.node_shells.row(entry.first)) shells.push_back(s);
  std::sort(shells.begin(), shells.end());
  shells.erase(std::unique(shells.begin(), shells.end()), shells.end());
  std::vector<std::uint32_t> nodes;
  for (std::uint32_t s : shells) {
    const auto& q = m.shells.nodes[s];
    const std::size_t corners = q[3] == q[2] ? 3 : 4;  // a triangle repeats its third node
    std::array<Position, 4> b{}, a{};
    for (std::size_t c = 0; c < corners; ++c) b[c] = before(q[c]), a[c] = now(q[c]);
    double longest = 0;
    for (std::size_t c = 0; c < corners; ++c) longest = std::max(longest, distance(b[c], b[(c + 1) % corners]));
    bool changed = false;
    for (std::size_t c = 0; c < corners && !changed; ++c) {
      const std::size_t next = (c + 1) % corners, prev = (c + corners - 1) % corners;
      changed = std::abs(distance(a[c], a[next]) - distance(b[c], b[next])) > tolerance * longest ||
                std::abs(corner_angle(a[prev], a[c], a[next]) - corner_angle(b[prev], b[c], b[next])) > tolerance;
    }
    if (!changed) continue;
    ++out.shells;
    for (std::size_t c = 0; c < corners; ++c) nodes.push_back(q[c]);
    if (!m.shells.midside.empty())
      for (std::uint32_t j : m.shells.midside[s])
        if (j < n) nodes.push_back(j);
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  out.nodes.reserve(nodes.size());
  for (std::uint32_t i : nodes) out.nodes.push_back(NodeIndex(i));
  return out;
}

DeformedRegion deformed_region_of_last_step(Document& doc, double tolerance) {
  if (!doc.can_undo()) return {};
  std::vector<NodeIndex> nodes;
  std::vector<double> x, y, z;
  for (const Change& c : doc.history().undo_step().edit.changes)
    if (const auto* mv = std::get_if<MoveNodes>(&c)) {
      const std::size_t k_end = std::min({mv->nodes.size(), mv->old_x.size(), mv->old_y.size(), mv->old_z.size()});
      for (std::size_t k = 0; k < k_end; ++k)
        nodes.push_back(mv->nodes[k]), x.push_back(mv->old_x[k]), y.push_back(mv->old_y[k]), z.push_back(mv->old_z[k]);
    }
  return deformed_region(doc, nodes, x, y, z, tolerance);
}

Result<ApplyReport> fold_into_last_step(Document& doc, Edit e) {
  if (e.empty()) return ApplyReport{};
  if (!doc.can_undo())
    return make_error(ErrorCode::kInvalidArgument, "there is no step to fold \"" + e.description + "\" into", {}, 0, 0, "merge");
  // e's moves must start where the step left the nodes: merged into the step's moves, their
  // old sides are never compared with the model again.
  const Nodes& now = doc.model().nodes;
  auto same = [](double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); };
  for (const Change& c : e.changes)
    if (const auto* mv = std::get_if<MoveNodes>(&c))
      for (std::size_t k = 0; k < mv->nodes.size(); ++k) {
        const std::uint32_t i = mv->nodes[k].value;
        if (i >= now.size() || k >= mv->old_x.size() || k >= mv->old_y.size() || k >= mv->old_z.size() ||
            k >= mv->new_x.size() || k >= mv->new_y.size() || k >= mv->new_z.size() || !same(mv->old_x[k], now.x[i]) ||
            !same(mv->old_y[k], now.y[i]) || !same(mv->old_z[k], now.z[i]))
          return make_error(ErrorCode::kInvalidArgument,
                            "\"" + e.description + "\" was not built on the document as it is: node index " + std::to_string(i) +
                                " is not where its move starts",
                            {}, 0, 0, "merge");
      }
  Edit merged = doc.history().undo_step().edit;  // a copy: undo() keeps the step on the redo side
  for (Change& c : e.changes) {
    MoveNodes* last = merged.changes.empty() ? nullptr : std::get_if<MoveNodes>(&merged.changes.back());
    const MoveNodes* add = std::get_if<MoveNodes>(&c);
    if (!last || !add) {
      merged.changes.push_back(std::move(c));
      continue;
    }
    // The step's last change is a move: e's moves continue it. A node both move keeps the
    // step's old side and takes e's new one; e's other nodes come after (their old side is
    // where the step left them, which is where they were before it).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> index;
    index.reserve(last->nodes.size());
    for (std::size_t k = 0; k < last->nodes.size(); ++k) index.emplace_back(last->nodes[k].value, static_cast<std::uint32_t>(k));
    std::sort(index.begin(), index.end());
    for (std::size_t k = 0; k < add->nodes.size(); ++k) {
      const std::uint32_t i = add->nodes[k].value;
      const auto it = std::lower_bound(index.begin(), index.end(), std::pair<std::uint32_t, std::uint32_t>{i, 0});
      if (it != index.end() && it->first == i) {
        last->new_x[it->second] = add->new_x[k];
        last->new_y[it->second] = add->new_y[k];
        last->new_z[it->second] = add->new_z[k];
        continue;
      }
      last->nodes.push_back(add->nodes[k]);
      last->old_x.push_back(add->old_x[k]);
      last->old_y.push_back(add->old_y[k]);
      last->old_z.push_back(add->old_z[k]);
      last->new_x.push_back(add->new_x[k]);
      last->new_y.push_back(add->new_y[k]);
      last->new_z.push_back(add->new_z[k]);
    }
  }
  merged.description += " + " + e.description;
  if (Status s = doc.undo(); !s) return s.take_error();
  Result<ApplyReport> applied = doc.apply_step(std::move(merged));
  if (!applied) {
    // The merged edit did not validate (e was not built after the step): the step comes back.
    if (Status s = doc.redo(); !s) return s.take_error();
    return applied.take_error();
  }
  return applied;
}

}  // namespace mw::edit
