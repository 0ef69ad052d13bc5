// Hierarchical relaxation, the paper's interactive variant of section 4.2. Each ring is one
// Jacobi step of its nodes (parallel, deterministic); rings follow each other outward, so a
// ring sees the inner ring's new positions, as the paper's "in circles around that center".
#include "core/relax/detail/hierarchical.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "core/base/vec3.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"

namespace mw::relax {

namespace {

// Shape score of shell s at positions b (1 = square or equilateral, 0 = degenerate): the
// smaller of its smallest corner sine and its shortest-to-longest edge ratio. `worst_corner`
// receives the corner (0..3) with the smallest sine.
double shell_score(const Model& model, const Buffers& b, std::size_t s, int& worst_corner) {
  const auto& q = model.shells.nodes[s];
  const int corners = model.shells.is_triangle(s) ? 3 : 4;
  Vec3 p[4];
  for (int k = 0; k < corners; ++k) {
    const std::uint32_t i = q[static_cast<std::size_t>(k)];
    p[k] = {b.x[i], b.y[i], b.z[i]};
  }
  const Vec3 normal = corners == 3 ? cross(p[1] - p[0], p[2] - p[0]) : cross(p[2] - p[0], p[3] - p[1]);
  const Vec3 n = normalized(normal);
  double min_sine = 1.0, min_edge = std::numeric_limits<double>::max(), max_edge = 0;
  worst_corner = 0;
  for (int k = 0; k < corners; ++k) {
    const Vec3 a = p[(k + 1) % corners] - p[k], c = p[(k + corners - 1) % corners] - p[k];
    const double la = norm(a), lc = norm(c);
    min_edge = std::min(min_edge, la);
    max_edge = std::max(max_edge, la);
    const double sine = la > 0 && lc > 0 ? dot(cross(a, c), n) / (la * lc) : -1.0;
    if (sine < min_sine) {
      min_sine = sine;
      worst_corner = k;
    }
  }
  const double ratio = max_edge > 0 ? min_edge / max_edge : 0.0;
  return std::min(min_sine, ratio);
}

}  // namespace

std::uint32_t worst_element_seed(const Model& model, const Topology& topo, const SpringSystem& sys,
                                 const Buffers& b, const quality::Criteria* criteria) {
  // "Worst" as the engineer sees it: the quality module's status under the crash preset
  // (failure over warning over ok), then the number of failed criteria, then the shape score.
  quality::QualityEvaluator quality;
  quality.evaluate(model, topo, criteria ? *criteria : quality::crash_preset());
  const std::span<const quality::ElementStatus> status = quality.status();
  const std::span<const std::uint32_t> failed = quality.failed();
  struct Rank {
    int status = -1, failed = -1;
    double score = std::numeric_limits<double>::max();
    bool worse_than(const Rank& o) const {
      if (status != o.status) return status > o.status;
      if (failed != o.failed) return failed > o.failed;
      return score < o.score;
    }
  };
  Rank worst;
  std::uint32_t seed = kNoIndex;
  for (std::size_t k = 0; k < sys.size(); ++k) {
    for (std::uint32_t s : topo.node_shells.row(sys.node[k])) {
      int corner = 0;
      const Rank r{static_cast<int>(status[s]), std::popcount(failed[s]), shell_score(model, b, s, corner)};
      if (!r.worse_than(worst)) continue;
      // Seed at the worst corner when it can move, else at this active node.
      const std::uint32_t at = sys.active_of[model.shells.nodes[s][static_cast<std::size_t>(corner)]];
      worst = r;
      seed = at != kNoIndex ? at : static_cast<std::uint32_t>(k);
    }
  }
  return seed;
}

void run_hierarchical(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const RelaxParams& params,
                      std::uint32_t seed, const RelaxControl& control, RelaxStats& stats) {
  const StepParams sp{.rest_length = params.rest_length,
                      .anchor = params.rest_anchor,
                      .dynamic = false,
                      .omega = params.hierarchical_step,
                      .min_corner_sine = params.min_corner_sine,
                      .project = params.project,
                      .use_guard = false};  // rings are small: check every step in full
  const std::size_t n = sys.size();
  // Iteration stamps: when a node was last visited and last moved beyond the threshold.
  std::vector<int> visited(n, 0), moved(n, 0);
  std::vector<std::uint32_t> front = {seed}, next, moved_now, moved_iter;
  for (int it = 1; it <= params.max_iterations; ++it) {
    moved_iter.clear();
    double max_move = 0;
    while (!front.empty()) {
      for (std::uint32_t k : front) visited[k] = it;
      const StepTotals t = spring_step(sys, os, b, sp, front);
      commit(sys, b, front);
      stats.node_updates += t.updates;
      stats.inversions_prevented += t.prevented;
      max_move = std::max(max_move, t.max_move);
      moved_now.clear();
      for (std::uint32_t k : front)
        if (b.step[k] > params.tolerance) moved_now.push_back(k);
      for (std::uint32_t k : moved_now) moved[k] = it;
      moved_iter.insert(moved_iter.end(), moved_now.begin(), moved_now.end());
      // The next ring: neighbours of the nodes that moved, not yet visited in this iteration.
      next.clear();
      for (std::uint32_t k : moved_now)
        for (std::uint32_t r = sys.row_begin[k]; r < sys.row_begin[k + 1]; ++r) {
          const std::uint32_t j = sys.active_of[sys.nbr[r]];
          if (j != kNoIndex && visited[j] != it) {
            visited[j] = it;
            next.push_back(j);
          }
        }
      std::sort(next.begin(), next.end());
      front.swap(next);
    }
    stats.iterations = it;
    stats.last_max_move = max_move;
    if (control.progress) control.progress(it, max_move);
    // The paper: "only nodes which were moved themselves and whose neighbours were displaced
    // in the last iteration are checked for displacement again".
    front.clear();
    for (std::uint32_t k : moved_iter) {
      bool neighbour_moved = false;
      for (std::uint32_t r = sys.row_begin[k]; r < sys.row_begin[k + 1] && !neighbour_moved; ++r) {
        const std::uint32_t j = sys.active_of[sys.nbr[r]];
        neighbour_moved = j != kNoIndex && moved[j] == it;
      }
      if (neighbour_moved) front.push_back(k);
    }
    std::sort(front.begin(), front.end());
    if (front.empty()) {
      stats.converged = true;
      return;
    }
    if (control.cancel && control.cancel->load()) {
      stats.cancelled = true;
      return;
    }
  }
}

}  // namespace mw::relax
