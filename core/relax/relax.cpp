// relax(): features, the original surface, the spring system, then the full damped ODE
// (paper, section 4.2) or the hierarchical rings, restricted to the movable nodes.
#include "core/relax/relax.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/features/features.h"
#include "core/relax/detail/acceptance.h"
#include "core/relax/detail/hierarchical.h"
#include "core/relax/midside.h"
#include "core/relax/detail/springs.h"
#include "core/relax/surface.h"

namespace mw::relax {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Status validate(const Model& model, const Topology& topo, const RelaxParams& p) {
  auto bad = [](std::string m) { return Status(make_error(ErrorCode::kInvalidArgument, std::move(m), {}, 0, 0, "relax")); };
  if (!(p.tolerance > 0)) return bad("tolerance must be positive");
  if (!(p.time_step > 0) || !(p.damping >= 0)) return bad("time step must be positive and damping non-negative");
  if (!(p.hierarchical_step > 0 && p.hierarchical_step <= 1)) return bad("hierarchical step must lie in (0, 1]");
  if (!(p.rest_fraction >= 0 && p.rest_fraction <= 1)) return bad("the rest fraction must lie in [0, 1]");
  if (p.max_iterations < 0) return bad("the iteration limit must not be negative");
  if (!(p.min_corner_sine >= 0 && p.min_corner_sine < 1)) return bad("minimum corner sine must lie in [0, 1)");
  if (!(p.move_cap >= 0)) return bad("the move cap must not be negative");
  if (!(p.polish_cap >= 1)) return bad("the polish cap must be at least 1 (times the move cap)");
  if (!(p.move_cap_length >= 0) || !std::isfinite(p.move_cap_length))
    return bad("the absolute move cap must be a finite length, not negative");
  if (!(p.rest_anchor >= 0 && p.rest_anchor <= 1)) return bad("the rest-length anchor must lie in [0, 1]");
  if (!p.movable.empty() && p.movable.size() != model.nodes.size())
    return bad("the movable set has " + std::to_string(p.movable.size()) + " entries, the model " +
               std::to_string(model.nodes.size()) + " nodes");
  if (topo.node_shells.rows() != model.nodes.size() && !model.shells.nodes.empty())
    return bad("the topology was not built from this model (node count differs)");
  if (p.seed != kNoIndex && p.seed >= model.nodes.size()) return bad("the seed is not a node of the model");
  return ok_status();
}

// Nodes that may move: movable, not locked, on a surface or a feature line, not tied to other
// elements when that is asked for.
std::vector<std::uint8_t> movable_nodes(const Model& model, const features::Features& f, const RelaxParams& p) {
  const std::size_t count = model.nodes.size();
  std::vector<std::uint8_t> m(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    const bool kind_moves = f.kind[i] == features::NodeKind::kSurface || f.kind[i] == features::NodeKind::kLine;
    m[i] = kind_moves && (p.movable.empty() || p.movable[i]) && !(model.nodes.flags[i] & kNodeLocked) ? 1 : 0;
  }
  if (p.features.fix_other_element_nodes)
    for (std::uint32_t i : model.others.nodes)
      if (i < count) m[i] = 0;
  return m;
}

// Move cap per active node: move_cap times its mean input edge.
std::vector<float> move_caps(const SpringSystem& sys, const OriginalSurface& os, const Topology& topo, double move_cap) {
  std::vector<float> cap(sys.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sys.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::uint32_t i = sys.node[k];
      double sum = 0;
      const auto row = topo.node_edge_neighbours.row(i);
      for (std::uint32_t j : row) sum += norm(os.origin(j) - os.origin(i));
      cap[k] = row.empty() ? 0.0f : static_cast<float>(move_cap * sum / static_cast<double>(row.size()));
    }
  });
  return cap;
}

// Per active node: how far the input around it is from a uniform mesh, from its quads' mean
// sides a and b (the mean of opposite sides, which halves the noise of single edges): the
// largest of a / b, b / a (anisotropy) and the size ratio sqrt(ab) between its quads
// (grading). The paper's weight is 1 up to `lo`, 0 from `hi`, linear between (docs/relaxation.md,
// "Rest lengths"). Nodes without quads keep the paper's rest length.
std::vector<float> uniform_weights(const Model& model, const SpringSystem& sys, double lo, double hi) {
  std::vector<float> w(sys.size(), 1.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sys.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::uint32_t i = sys.node[k], r0 = sys.row_begin[k];
      auto at = [&](std::uint32_t q) { return Vec3{model.nodes.x[q], model.nodes.y[q], model.nodes.z[q]}; };
      const Vec3 o = at(i);
      double ratio = 1.0, smallest = INFINITY, largest = 0.0;
      for (std::uint32_t f = sys.fan_begin[k]; f < sys.fan_begin[k + 1]; ++f) {
        const Fan& fan = sys.fan[f];
        if (fan.opp == kNoSlot) continue;
        const Vec3 nx = at(sys.nbr[r0 + fan.next]), pv = at(sys.nbr[r0 + fan.prev]), op = at(sys.nbr[r0 + fan.opp]);
        const double a = 0.5 * (norm(nx - o) + norm(op - pv)), b = 0.5 * (norm(pv - o) + norm(op - nx));
        if (!(a > 0 && b > 0)) continue;
        ratio = std::max({ratio, a / b, b / a});
        smallest = std::min(smallest, std::sqrt(a * b));
        largest = std::max(largest, std::sqrt(a * b));
      }
      if (largest > 0) ratio = std::max(ratio, largest / smallest);
      w[k] = static_cast<float>(std::clamp((hi - ratio) / std::max(hi - lo, 1e-9), 0.0, 1.0));
    }
  });
  return w;
}

// Per row slot: the paper's weight of that spring, the same at both of its ends: the smaller of
// the two nodes' weights, so a spring is directional as soon as either end sees a graded or
// anisotropic quad (the larger weight failed 84 instead of 36 shells of car6_crash.k with the
// springs alone). One weight per spring keeps the directional part of the rest length, and with
// it the anchor's fixed input lengths, equal at both ends: with per-node weights the two ends
// of a spring between a blended and a paper node rest at different lengths, the pair pushes the
// part as a whole, and where the constraints leave a rigid motion free (a cylinder turning
// about its axis) nothing balances that push but the damping (docs/relaxation.md, "One blend
// weight per spring"). A neighbour that is not relaxed takes the node's own weight.
std::vector<float> spring_weights(const SpringSystem& sys, std::span<const float> node_weight) {
  std::vector<float> w(sys.nbr.size(), 1.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sys.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k)
      for (std::uint32_t s = sys.row_begin[k]; s < sys.row_begin[k + 1]; ++s) {
        const std::uint32_t q = sys.active_of[sys.nbr[s]];
        w[s] = std::min(node_weight[k], q == kNoIndex ? node_weight[k] : node_weight[q]);
      }
  });
  return w;
}

// Per active node: the smallest weight of its springs (1: every spring rests at the paper's
// length, and the kernel skips the directional rest lengths). Clears `spring_weight` where every
// spring has its node's weight (a mesh uniform or graded throughout): the per-node weights then
// give the same rest lengths, and the kernel needs no per-slot array (a float per row slot less).
std::vector<float> smallest_spring_weights(const SpringSystem& sys, std::vector<float>& spring_weight) {
  std::vector<float> w(sys.size(), 1.0f);
  const bool per_node = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, sys.size()), true,
      [&](const tbb::blocked_range<std::size_t>& r, bool same) {
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
          const std::uint32_t s0 = sys.row_begin[k], s1 = sys.row_begin[k + 1];
          for (std::uint32_t s = s0; s < s1; ++s) w[k] = std::min(w[k], spring_weight[s]);
          for (std::uint32_t s = s0; s < s1 && same; ++s) same = spring_weight[s] == w[k];
        }
        return same;
      },
      [](bool x, bool y) { return x && y; });
  if (per_node) spring_weight = {};
  return w;
}

// Parts too coarse to fit a surface to: the surface is interpolated per interior node (a
// quadric through its ring of neighbours) and a feature curve per line node (a parabola through
// it and its two line neighbours, blended with theirs). A part with no interior surface node
// has no surface fit, and where no two of its line nodes are neighbours on a line, every
// curve is the one parabola through a node and the two corners beside it: three points, so
// nothing checks the guess between them (SEAT_ADYREL part 92, two quads: the nodes on the
// floor's 3-degree kink slid 88 mm and sagged 2.4 mm below the floor's plane). Such a part with
// a node that could move is held fixed (its nodes cleared in `active`); returns those parts,
// ascending. A strip of shells has runs of line nodes along its borders and is relaxed.
std::vector<std::uint32_t> hold_coarse_parts(const Model& model, const features::Features& f, std::vector<std::uint8_t>& active) {
  const std::size_t parts = model.parts.size();
  std::vector<std::uint8_t> has_interior(parts, 0), has_active(parts, 0);
  auto in_line_run = [&](std::uint32_t i) {
    if (f.kind[i] != features::NodeKind::kLine) return false;
    for (std::uint32_t j : f.line_neighbours.row(i))
      if (f.kind[j] == features::NodeKind::kLine) return true;
    return false;
  };
  for (std::size_t s = 0; s < model.shells.size(); ++s) {
    if (!model.shells.flags.empty() && (model.shells.flags[s] & kShellDeleted)) continue;
    const std::uint32_t part = model.shells.part[s];
    if (part >= parts) continue;
    const int corners = model.shells.is_triangle(s) ? 3 : 4;
    for (int c = 0; c < corners; ++c) {
      const std::uint32_t i = model.shells.nodes[s][static_cast<std::size_t>(c)];
      if (f.kind[i] == features::NodeKind::kSurface || in_line_run(i)) has_interior[part] = 1;
      if (active[i]) has_active[part] = 1;
    }
  }
  std::vector<std::uint32_t> held;
  for (std::uint32_t part = 0; part < parts; ++part)
    if (has_active[part] && !has_interior[part]) held.push_back(part);
  if (held.empty()) return held;
  std::vector<std::uint8_t> coarse(parts, 0);
  for (std::uint32_t part : held) coarse[part] = 1;
  for (std::size_t s = 0; s < model.shells.size(); ++s) {
    const std::uint32_t part = model.shells.part[s];
    if (part >= parts || !coarse[part]) continue;
    for (std::uint32_t i : model.shells.nodes[s]) active[i] = 0;
  }
  return held;
}

}  // namespace

Result<RelaxResult> relax(const Model& model, const Topology& topo, const RelaxParams& params,
                          const RelaxControl& control, const PreparedSurface& prepared) {
  if (Status s = validate(model, topo, params); !s) return s.take_error();
  if ((prepared.features == nullptr) != (prepared.surface == nullptr))
    return make_error(ErrorCode::kInvalidArgument, "a prepared surface needs its features and the other way round", {}, 0, 0,
                      "relax");
  if (prepared.features && (prepared.features->kind.size() != model.nodes.size() ||
                            prepared.features->edge_bits.size() != topo.edge_count() ||
                            prepared.surface->x.size() != model.nodes.size() || prepared.surface->frame.size() != model.nodes.size() ||
                            prepared.surface->walk != &topo.node_edge_neighbours))
    return make_error(ErrorCode::kInvalidArgument, "the prepared features and surface were not built on this model's topology", {},
                      0, 0, "relax");
  const Clock::time_point start = Clock::now();
  RelaxResult result;
  RelaxStats& stats = result.stats;

  std::optional<features::Features> own_features;
  const features::Features& features =
      prepared.features ? *prepared.features : own_features.emplace(features::detect_features(model, topo, params.features));
  std::vector<std::uint8_t> active = movable_nodes(model, features, params);
  if (!params.relax_coarse_parts) stats.coarse_parts_held = hold_coarse_parts(model, features, active);
  std::optional<OriginalSurface> own_surface;
  if (!prepared.surface) {
    // Patches are needed where active surface nodes are and where their hosts may walk to.
    std::vector<std::uint8_t> want_patch(model.nodes.size(), 0);
    for (std::size_t i = 0; i < active.size(); ++i) {
      if (!active[i] || features.kind[i] != features::NodeKind::kSurface) continue;
      want_patch[i] = 1;
      for (std::uint32_t j : topo.node_edge_neighbours.row(i)) want_patch[j] = 1;
    }
    own_surface.emplace(fit_original_surface(model, topo, features, want_patch));
  }
  const OriginalSurface& surface = prepared.surface ? *prepared.surface : *own_surface;
  for (std::size_t i = 0; i < active.size(); ++i)
    if (active[i] && features.kind[i] == features::NodeKind::kSurface && !surface.has_patch(static_cast<std::uint32_t>(i))) active[i] = 0;
  const SpringSystem sys = build_spring_system(model, topo, features.kind, active);
  Buffers buffers = make_buffers(model, sys);
  if (params.move_cap > 0) buffers.cap = move_caps(sys, surface, topo, params.move_cap);
  if (params.move_cap_length > 0) {
    // The absolute cap: the smaller of the two per node (the float may round above it; the
    // clamp before the guard below makes the bound exact).
    const float length_cap = static_cast<float>(params.move_cap_length);
    if (buffers.cap.empty()) buffers.cap.assign(sys.size(), length_cap);
    else
      for (float& c : buffers.cap) c = std::min(c, length_cap);
  }
  const bool anchored = params.rest_length == RestLength::kDirectional && params.rest_anchor > 0;
  if (params.rest_length == RestLength::kDirectional && params.uniform_ratio[1] > 1.0) {
    buffers.spring_weight = spring_weights(sys, uniform_weights(model, sys, params.uniform_ratio[0], params.uniform_ratio[1]));
    buffers.paper_weight = smallest_spring_weights(sys, buffers.spring_weight);
  }
  if (anchored && params.anchor_after == 0)
    buffers.rest0 = directional_rest_lengths(sys, model.nodes.x, model.nodes.y, model.nodes.z);

  stats.movable_nodes = sys.size();
  for (features::NodeKind k : sys.kind) (k == features::NodeKind::kLine ? stats.line_nodes : stats.surface_nodes) += 1;
  stats.corner_nodes = features.corners;
  stats.feature_edges = features.feature_edges;

  if (params.method == Method::kHierarchical && sys.size() > 0) {
    std::uint32_t seed = params.seed != kNoIndex ? sys.active_of[params.seed] : worst_element_seed(model, topo, sys, buffers, params.criteria);
    if (seed == kNoIndex)
      return make_error(ErrorCode::kInvalidArgument,
                        "the hierarchical seed node is not movable (fixed, locked, a corner, unselected or in a part held "
                        "as too coarse)",
                        {}, 0, 0, "relax");
    stats.seed = sys.node[seed];
    run_hierarchical(sys, surface, buffers, params, seed, control, stats);
  } else if (sys.size() > 0) {
    StepParams sp{.rest_length = params.rest_length,
                  .anchor = params.rest_anchor,
                  .dynamic = true,
                        .time_step = params.time_step,
                        .damping = params.damping,
                        .min_corner_sine = params.min_corner_sine,
                        .project = params.project};
    if (params.rest_fraction > 0) {
      buffers.rest.assign(sys.size(), kMoving);
      buffers.wake.assign(sys.size(), 0);
    }
    const double rest_tolerance = params.rest_fraction * params.tolerance;
    const Clock::time_point loop = Clock::now();
    for (int it = 1; it <= params.max_iterations; ++it) {
      if (anchored && it == params.anchor_after + 1 && params.anchor_after > 0)
        buffers.rest0 = directional_rest_lengths(sys, buffers.x, buffers.y, buffers.z);
      const StepTotals t = spring_step(sys, surface, buffers, sp);
      commit(sys, buffers);
      const std::size_t moving = update_rest(sys, buffers, rest_tolerance);
      stats.iterations = it;
      stats.node_updates += t.updates;
      stats.inversions_prevented += t.prevented;
      stats.last_max_move = t.max_move;
      if (control.progress) control.progress(it, t.max_move);
      if (t.max_move < params.tolerance || moving == 0) {
        stats.converged = true;
        break;
      }
      if (control.cancel && control.cancel->load()) {
        stats.cancelled = true;
        break;
      }
    }
    if (stats.iterations > 0) stats.seconds_per_iteration = seconds_since(loop) / stats.iterations;
  } else {
    stats.converged = true;  // nothing may move
  }

  // The absolute cap from the input position (the springs measured theirs from the surface's
  // original positions, and in float): a node beyond it goes straight back onto its sphere.
  // The guard below still judges the result (and only pulls nodes further back).
  // A hair inside the cap (the springs' nodes pressed against it lie on it), so that the
  // distance measured another way (hypot, not the root of the squared norm) stays within it.
  if (const double inner = params.move_cap_length * (1 - 1e-12); params.move_cap_length > 0)
    for (std::uint32_t i : sys.node) {
      const Vec3 in{model.nodes.x[i], model.nodes.y[i], model.nodes.z[i]};
      const Vec3 d = Vec3{buffers.x[i], buffers.y[i], buffers.z[i]} - in;
      const double len = norm(d);
      if (len <= inner) continue;
      const Vec3 p = in + d * (inner / len);
      buffers.x[i] = buffers.nx[i] = p.x;
      buffers.y[i] = buffers.ny[i] = p.y;
      buffers.z[i] = buffers.nz[i] = p.z;
    }
  // Also after a cancelled run: the partial positions it returns must not fail a passing shell.
  if ((params.guard || params.polish) && sys.size() > 0) {
    const AcceptanceStats a =
        accept(model, topo, sys, surface, buffers,
               {.polish = params.polish && !stats.cancelled, .guard = params.guard, .project = params.project,
                .polish_cap = params.polish_cap, .cap_length = params.move_cap_length,
                .ignore_part_wide_failures = params.guard_ignores_part_wide_failures,
                .hold_passing = params.guard_holds_passing, .criteria = params.criteria});
    stats.polished_nodes = a.polished_nodes;
    stats.guard_pulled_back = a.pulled_back;
    stats.guard_failures_left = a.failures_left;
    stats.polish_seconds = a.polish_seconds;
  }
  for (std::size_t k = 0; k < sys.size(); ++k) {
    if (sys.kind[k] != features::NodeKind::kLine) continue;
    const std::uint32_t i = sys.node[k];
    const double drift = distance_to_feature_polyline(surface, buffers.host[k], {buffers.x[i], buffers.y[i], buffers.z[i]});
    stats.max_feature_drift = std::max(stats.max_feature_drift, drift);
  }
  for (std::uint32_t i : sys.node) {
    if (buffers.x[i] == model.nodes.x[i] && buffers.y[i] == model.nodes.y[i] && buffers.z[i] == model.nodes.z[i])
      continue;
    // The move against the node's mean input edge: what the move cap bounds.
    const auto row = topo.node_edge_neighbours.row(i);
    double edge_sum = 0;
    for (std::uint32_t j : row) edge_sum += norm(surface.origin(j) - surface.origin(i));
    const double move = norm(Vec3{buffers.x[i], buffers.y[i], buffers.z[i]} - surface.origin(i));
    if (!row.empty() && edge_sum > 0 && move / (edge_sum / static_cast<double>(row.size())) > stats.max_move_ratio) {
      stats.max_move_ratio = move / (edge_sum / static_cast<double>(row.size()));
      stats.max_move_ratio_node = i;
    }
    result.nodes.push_back(i);
    result.x.push_back(buffers.x[i]);
    result.y.push_back(buffers.y[i]);
    result.z.push_back(buffers.z[i]);
  }
  place_midside_nodes(model, params, result);  // second-order shells: mid-side nodes follow their moved edges
  stats.seconds = seconds_since(start);
  return result;
}

void apply(Model& model, const RelaxResult& result) {
  assert(result.nodes.empty() || result.nodes.back() < model.nodes.size());
  for (std::size_t k = 0; k < result.nodes.size(); ++k) {
    const std::uint32_t i = result.nodes[k];
    model.nodes.x[i] = result.x[k];
    model.nodes.y[i] = result.y[k];
    model.nodes.z[i] = result.z[k];
  }
  if (!result.nodes.empty()) model.touch_positions();
}

}  // namespace mw::relax
