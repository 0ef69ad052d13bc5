// The quality polish and the acceptance guard that follow the spring relaxation. The springs
// know shapes, not the criteria: they cannot tell a marginal element of a good mesh (a Jacobian
// of 0.605 against the 0.6 limit) from noise, so these two steps judge every result by the
// criteria themselves, but only where a shell fails, which keeps them cheap.
#include "core/relax/detail/acceptance.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iterator>
#include <numbers>
#include <vector>

#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/quality/metrics.h"

namespace mw::relax {

namespace {

// The failure test of the crash preset on one shell in double precision, and its margin: the
// smallest distance of any metric to its failure threshold, relative to the threshold (> 0
// passes, < 0 fails by that fraction).
struct ShellScore {
  std::uint32_t failed = 0;
  double margin = INFINITY;
};

constexpr std::uint32_t kFoldBit = 1u << 31;  // no criterion's bit
static_assert(quality::kCriterionCount <= 31, "the fold bit must not be a criterion's");
constexpr double kFoldMargin = 1e3;

class ShellJudge {
 public:
  // `base`: the input's failure bits per shell (the evaluator's). With `ignore_part_wide`
  // (opt-in, RelaxParams::guard_ignores_part_wide_failures), a criterion that most shells of a
  // part fail in the input is taken to say something about the mesh size (unit-edge test
  // meshes, fine meshes against a 3 mm minimum edge), not about where the nodes are, and the
  // judge ignores it for that part. Off by default: the shells of such a part that passed it
  // then newly fail unseen (bwb shell 2962: skew 17.8 -> 42.1 degrees).
  ShellJudge(const Model& model, const quality::Criteria& criteria, std::span<const std::uint32_t> base, bool ignore_part_wide)
      : model_(model), resolved_(quality::resolve_criteria(criteria, model, nullptr)) {
    options_.time_step_length = criteria.time_step_length;
    options_.jacobian_sampling = criteria.jacobian_sampling;
    const std::size_t buckets = model.parts.size() + 1;
    std::vector<std::uint32_t> shells(buckets, 0);
    std::vector<std::array<std::uint32_t, quality::kCriterionCount>> fails(buckets);
    for (std::size_t s = 0; s < base.size(); ++s) {
      if (!model.shells.flags.empty() && (model.shells.flags[s] & kShellDeleted)) continue;
      const std::size_t b = bucket(static_cast<std::uint32_t>(s));
      ++shells[b];
      for (int c = 0; c < quality::kCriterionCount; ++c) fails[b][static_cast<std::size_t>(c)] += (base[s] >> c) & 1u;
    }
    ignored_.assign(buckets, 0);
    if (!ignore_part_wide) return;
    for (std::size_t b = 0; b < buckets; ++b)
      for (int c = 0; c < quality::kCriterionCount; ++c)
        if (2 * fails[b][static_cast<std::size_t>(c)] > shells[b]) ignored_[b] |= 1u << c;
  }

  // The input's failure bits that count (those of ignored criteria cleared). Never the mid-side
  // offset: mid-side nodes are placed on their edges after the guard (midside.h), so here they
  // still sit where the corners left them and would pull back every second-order shell's move.
  std::uint32_t counted(std::uint32_t s, std::uint32_t bits) const {
    return bits & ~ignored_[bucket(s)] & ~quality::criterion_bit(quality::Criterion::kMidsideOffset);
  }

  // True when a corner of shell s at the positions x, y, z turns against the shell's normal in
  // the input (the criteria alone miss a flipped triangle: its metrics are those of its mirror).
  bool folded(std::uint32_t s, std::span<const double> x, std::span<const double> y, std::span<const double> z) const {
    const auto& q = model_.shells.nodes[s];
    const int n = model_.shells.is_triangle(s) ? 3 : 4;
    auto at = [&](std::span<const double> px, std::span<const double> py, std::span<const double> pz, int c) {
      const std::uint32_t i = q[static_cast<std::size_t>(c)];
      return Vec3{px[i], py[i], pz[i]};
    };
    const std::span<const double> ox = model_.nodes.x, oy = model_.nodes.y, oz = model_.nodes.z;
    const Vec3 ref = n == 3 ? cross(at(ox, oy, oz, 1) - at(ox, oy, oz, 0), at(ox, oy, oz, 2) - at(ox, oy, oz, 0))
                            : cross(at(ox, oy, oz, 2) - at(ox, oy, oz, 0), at(ox, oy, oz, 3) - at(ox, oy, oz, 1));
    for (int c = 0; c < n; ++c) {
      const Vec3 p = at(x, y, z, c);
      if (dot(cross(at(x, y, z, (c + 1) % n) - p, at(x, y, z, (c + n - 1) % n) - p), ref) <= 0) return true;
    }
    return false;
  }

  // Shell s with its corners read from x, y, z (all nodes). A fold counts as the worst failure.
  ShellScore score(std::uint32_t s, const Buffers& b) const {
    const auto& q = model_.shells.nodes[s];
    std::array<std::array<double, 3>, 4> p{};
    for (std::size_t c = 0; c < 4; ++c) p[c] = {b.x[q[c]], b.y[q[c]], b.z[q[c]]};
    const bool triangle = model_.shells.is_triangle(s);
    if (folded(s, b.x, b.y, b.z)) return {kFoldBit, -kFoldMargin};
    const std::size_t bk = bucket(s);
    const quality::ResolvedCriteria& rc = resolved_[bk];
    const quality::ElementMetrics em = quality::compute_element_metrics(p, triangle, options_, rc.wave_speed);
    ShellScore out;
    for (int c = 0; c < quality::kCriterionCount; ++c) {
      const quality::ResolvedThreshold& t = rc.thresholds[static_cast<std::size_t>(c)];
      if (!t.enabled || !(triangle ? t.trias : t.quads) || (ignored_[bk] >> c) & 1u) continue;
      const auto bit = quality::criterion_bit(static_cast<quality::Criterion>(c));
      if (static_cast<quality::Criterion>(c) == quality::Criterion::kDegenerate) {
        if (em.shape & quality::kShapeDegenerate) {
          out.failed |= bit;
          out.margin = -1.0;
        }
        continue;
      }
      if (static_cast<int>(t.metric) >= quality::kGeometricMetricCount || std::isnan(t.failure)) continue;
      const double v = em[t.metric];
      const double scale = std::max(std::abs(t.failure), 1e-30);
      const double m = (t.higher_is_worse ? t.failure - v : v - t.failure) / scale;
      if (!(m >= 0)) out.failed |= bit;  // NaN fails
      out.margin = std::isnan(m) ? std::min(out.margin, -1.0) : std::min(out.margin, m);
    }
    return out;
  }

 private:
  std::size_t bucket(std::uint32_t s) const {
    const std::uint32_t part = model_.shells.part[s];
    return part < model_.parts.size() ? part : model_.parts.size();
  }

  const Model& model_;
  std::vector<quality::ResolvedCriteria> resolved_;
  quality::MetricOptions options_;
  std::vector<std::uint32_t> ignored_;  // per part bucket: criteria bits the judge ignores
};

void place(Buffers& b, std::uint32_t i, const Vec3& p) {
  b.x[i] = b.nx[i] = p.x;
  b.y[i] = b.ny[i] = p.y;
  b.z[i] = b.nz[i] = p.z;
}

// The relaxation's input position of node i: where the guard pulls back to and what the polish's
// cap is measured from (the model as relax() read it; the original surface may be older, e.g.
// the document's, fitted when the deck was opened).
Vec3 input_position(const Model& model, std::uint32_t i) { return {model.nodes.x[i], model.nodes.y[i], model.nodes.z[i]}; }

// The evaluator reads the candidate positions straight from the buffers: no copy of the model.
quality::NodePositions candidate(const Buffers& b) { return {b.x, b.y, b.z}; }

Vec3 project_node(const SpringSystem& sys, const OriginalSurface& os, std::uint32_t k, std::uint32_t& host, const Vec3& p,
                  bool project) {
  if (!project) return p;
  return sys.kind[k] == features::NodeKind::kLine ? project_to_curve(os, host, p) : project_to_surface(os, host, p);
}

// Penalty of a shell for the polish: how far its margin lies below kTargetMargin, squared.
// Shells that pass by less than the target count too, so a node next to a failing shell can
// first give its marginal shells slack, and the failing shell's own nodes can then use it.
constexpr double kTargetMargin = 0.03;
double penalty(double margin) {
  const double d = kTargetMargin - margin;
  return d > 0 ? d * d : 0.0;
}

// Quality polish: Gauss-Seidel coordinate descent on the summed penalty of the shells around
// the failing ones. The patch is every node that shares a shell with a node of a failing
// shell (two rings of shells), provided all its shells have a node the relaxation moved
// (`touched`), so the polish changes no shell the relaxation left alone. Each node of the patch
// whose shells carry a penalty tries steps of 1/5 to 1/40 of its shortest edge in eight
// tangent directions (two along a feature curve), each put back onto its surface or curve and
// inside the move cap times params.polish_cap (put back only where params.project), and takes the one that most lowers its shells' penalty, provided none of
// its passing shells then fails (folds count as failures). A node that moved queues the patch
// nodes of its shells for the next sweep. Nodes whose `frozen` byte is set (per active node;
// empty: none) stay. Returns the model nodes moved, ascending.
std::vector<std::uint32_t> polish(const Model& model, const Topology& topo, const SpringSystem& sys, const OriginalSurface& os,
                                  Buffers& b, const ShellJudge& judge, std::span<const std::uint32_t> failing,
                                  std::span<const std::uint8_t> touched, std::span<const std::uint8_t> frozen,
                                  const AcceptanceParams& params) {
  const bool project = params.project;
  const double cap_factor = params.polish_cap;
  constexpr int kSweeps = 30;
  constexpr double kSteps[] = {0.2, 0.1, 0.05, 0.025};
  auto may_move = [&](std::uint32_t i) {
    if (sys.active_of[i] == kNoIndex || (!frozen.empty() && frozen[sys.active_of[i]])) return false;
    for (std::uint32_t s : topo.node_shells.row(i))
      if (!touched[s]) return false;
    return true;
  };
  std::vector<std::uint8_t> in_patch(sys.size(), 0), queued(sys.size(), 0), moved(sys.size(), 0);
  std::vector<std::uint32_t> list;
  for (std::uint32_t s : failing)
    for (std::uint32_t i : model.shells.nodes[s])
      for (std::uint32_t s2 : topo.node_shells.row(i))
        for (std::uint32_t j : model.shells.nodes[s2]) {
          if (!may_move(j) || in_patch[sys.active_of[j]]) continue;
          in_patch[sys.active_of[j]] = 1;
          list.push_back(sys.active_of[j]);
        }
  std::sort(list.begin(), list.end());
  for (std::uint32_t k : list) queued[k] = 1;
  // Patch nodes that share a shell depend on each other, others never: the connected
  // components are polished in parallel, each in index order, which gives the serial result.
  std::vector<std::uint32_t> root(sys.size());
  auto find = [&](std::uint32_t k) {
    while (root[k] != k) k = root[k] = root[root[k]];
    return k;
  };
  for (std::uint32_t k : list) root[k] = k;
  for (std::uint32_t k : list)
    for (std::uint32_t s : topo.node_shells.row(sys.node[k]))
      for (std::uint32_t j : model.shells.nodes[s]) {
        const std::uint32_t kj = sys.active_of[j];
        if (kj == kNoIndex || !in_patch[kj]) continue;
        const std::uint32_t a = find(k), c = find(kj);
        if (a != c) root[std::max(a, c)] = std::min(a, c);  // the smallest member is the root
      }
  std::vector<std::uint32_t> comp_begin, comp_nodes(list.size());
  {
    // Counting sort by root; roots ascend with their smallest member, members stay sorted.
    std::vector<std::uint32_t> slot(sys.size(), kNoIndex), count;
    for (std::uint32_t k : list) {
      const std::uint32_t r = find(k);
      if (slot[r] == kNoIndex) {
        slot[r] = static_cast<std::uint32_t>(count.size());
        count.push_back(0);
      }
      ++count[slot[r]];
    }
    comp_begin.assign(count.size() + 1, 0);
    for (std::size_t c = 0; c < count.size(); ++c) comp_begin[c + 1] = comp_begin[c] + count[c];
    std::vector<std::uint32_t> fill(comp_begin.begin(), comp_begin.end() - 1);
    for (std::uint32_t k : list) comp_nodes[fill[slot[find(k)]]++] = k;
  }
  const std::size_t comps = comp_begin.size() - 1;
  std::vector<std::vector<std::uint32_t>> moved_in(comps);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, comps), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<ShellScore> now;
    std::vector<std::uint32_t> work, next;
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      std::vector<std::uint32_t>& out = moved_in[c];
      work.assign(comp_nodes.begin() + comp_begin[c], comp_nodes.begin() + comp_begin[c + 1]);
      for (int sweep = 0; sweep < kSweeps && !work.empty(); ++sweep) {
        next.clear();
        for (std::uint32_t k : work) {
          queued[k] = 0;
          const std::uint32_t i = sys.node[k];
          const auto shells = topo.node_shells.row(i);
          now.clear();
          double energy = 0;
          for (std::uint32_t s : shells) {
            now.push_back(judge.score(s, b));
            energy += penalty(now.back().margin);
          }
          if (energy == 0) continue;  // its shells pass with the target margin
          const Vec3 pos{b.x[i], b.y[i], b.z[i]};
          double shortest = INFINITY;
          for (std::uint32_t j : topo.node_edge_neighbours.row(i)) shortest = std::min(shortest, norm(Vec3{b.x[j], b.y[j], b.z[j]} - pos));
          if (!std::isfinite(shortest)) continue;
          // Tangent directions: along the curve, or around the patch normal.
          std::array<Vec3, 8> dirs{};
          int dir_count = 0;
          const std::uint32_t host0 = b.host[k];
          if (sys.kind[k] == features::NodeKind::kLine) {
            const float* t = os.curve[host0].tangent;
            dirs[0] = normalized(Vec3{t[0], t[1], t[2]});
            dirs[1] = dirs[0] * -1.0;
            dir_count = 2;
          } else {
            const float* nf = os.frame[host0].n;
            const Vec3 n = normalized(Vec3{nf[0], nf[1], nf[2]});
            const Vec3 t1 = normalized(std::abs(n.x) < 0.9 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0}));
            const Vec3 t2 = cross(n, t1);
            for (int a = 0; a < 8; ++a) {
              const double phi = a * std::numbers::pi / 4;
              dirs[static_cast<std::size_t>(a)] = t1 * std::cos(phi) + t2 * std::sin(phi);
            }
            dir_count = 8;
          }
          const Vec3 origin = input_position(model, i);
          double cap = b.cap.empty() ? INFINITY : b.cap[k] * cap_factor;
          // A hair inside the absolute cap, as relax()'s clamp: the distance measured another
          // way (hypot, not the squared norm) must not come out an ulp beyond it.
          if (params.cap_length > 0) cap = std::min(cap, params.cap_length * (1 - 1e-12));
          Vec3 best = pos;
          std::uint32_t best_host = host0;
          double best_energy = energy;
          for (double step : kSteps)
            for (int a = 0; a < dir_count; ++a) {
              std::uint32_t host = host0;
              const Vec3 cand = project_node(sys, os, k, host, pos + dirs[static_cast<std::size_t>(a)] * (step * shortest), project);
              if (norm2(cand - origin) > cap * cap) continue;
              b.x[i] = cand.x;
              b.y[i] = cand.y;
              b.z[i] = cand.z;
              // Relative decrease: tiny gains would only keep the sweeps going. Penalties are not
              // negative, so a candidate is dropped as soon as its partial sum reaches the bar.
              const double bar = best_energy - 1e-6 * energy;
              double e = 0;
              bool ok = true;
              for (std::size_t t = 0; t < shells.size() && ok; ++t) {
                const ShellScore sc = judge.score(shells[t], b);
                e += penalty(sc.margin);
                // A passing shell keeps passing; a failing one may not fold (a move that unfolds
                // one shell must not fold another).
                ok = (now[t].failed != 0 || sc.failed == 0) && !((sc.failed & kFoldBit) && !(now[t].failed & kFoldBit)) &&
                     e < bar;
              }
              if (ok) {
                best = cand;
                best_host = host;
                best_energy = e;
              }
            }
          b.x[i] = pos.x;
          b.y[i] = pos.y;
          b.z[i] = pos.z;
          if (best_energy == energy) continue;
          place(b, i, best);
          b.host[k] = best_host;
          if (!moved[k]) out.push_back(i);
          moved[k] = 1;
          for (std::uint32_t s : shells)
            for (std::uint32_t j : model.shells.nodes[s]) {
              const std::uint32_t kj = sys.active_of[j];
              if (kj == kNoIndex || !in_patch[kj] || queued[kj]) continue;
              queued[kj] = 1;
              next.push_back(kj);
            }
        }
        std::sort(next.begin(), next.end());
        work.swap(next);
      }
    }
  });
  std::vector<std::uint32_t> out;
  for (const auto& m : moved_in) out.insert(out.end(), m.begin(), m.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

AcceptanceStats accept(const Model& model, const Topology& topo, const SpringSystem& sys, const OriginalSurface& os, Buffers& b,
                       const AcceptanceParams& p) {
  AcceptanceStats stats;
  quality::Criteria criteria = p.criteria ? *p.criteria : quality::crash_preset();
  // Mid-side nodes follow their edges after the guard (midside.h): judged here, before they
  // are placed, they would sit off every moved edge and the guard would pull the corners back.
  // The written deck, mid-side nodes placed, is judged by every criterion (cmd_relax).
  criteria.defaults[quality::Criterion::kMidsideOffset].enabled = false;
  for (quality::PartCriteria& pc : criteria.parts) pc.set[quality::Criterion::kMidsideOffset].enabled = false;
  quality::QualityEvaluator q;
  q.evaluate(model, topo, criteria);
  const std::vector<std::uint32_t> base(q.failed().begin(), q.failed().end());
  q.evaluate(model, candidate(b), topo, criteria);
  const ShellJudge judge(model, criteria, base, p.ignore_part_wide_failures);
  auto fails = [&](std::uint32_t s, std::uint32_t bits) { return judge.counted(s, bits) != 0; };
  // Shells the guard holds: failing now, passing in the input. Without hold_passing (the user
  // allows new failures) the guard undoes folds only.
  auto newly_fails = [&](std::uint32_t s) { return p.hold_passing && fails(s, q.failed()[s]) && !fails(s, base[s]); };
  // Shells with a node the relaxation moved: a local (hierarchical or selected) relaxation
  // must not polish the rest of the model.
  auto touched = [&](std::uint32_t s) {
    for (std::uint32_t i : model.shells.nodes[s])
      if (b.x[i] != model.nodes.x[i] || b.y[i] != model.nodes.y[i] || b.z[i] != model.nodes.z[i]) return true;
    return false;
  };
  auto folded_now = [&](std::uint32_t s) {
    return judge.folded(s, b.x, b.y, b.z) && !judge.folded(s, model.nodes.x, model.nodes.y, model.nodes.z);
  };
  auto seconds_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  std::vector<std::uint8_t> touched_shell;
  std::vector<std::uint32_t> polished;
  if (p.polish) {
    const auto start = std::chrono::steady_clock::now();
    touched_shell.assign(base.size(), 0);
    std::vector<std::uint32_t> failing;
    for (std::uint32_t s = 0; s < base.size(); ++s) {
      touched_shell[s] = touched(s) ? 1 : 0;
      if (fails(s, q.failed()[s]) && touched_shell[s]) failing.push_back(s);
    }
    polished = polish(model, topo, sys, os, b, judge, failing, touched_shell, {}, p);
    stats.polished_nodes = polished.size();
    stats.polish_seconds = seconds_since(start);
    if (!polished.empty()) q.update(model, candidate(b), topo, polished);
  }
  if (!p.guard) return stats;
  // Acceptance guard: shells that fail now and passed in the input, or that folded, have their
  // moved nodes pulled back toward their input positions, half the way per round (back onto
  // the surface or curve), all the way after kHalvings rounds, until no such shell is left.
  // Only the pulled nodes' shells are evaluated again. Bounded: a node is pulled at most
  // kHalvings + 1 times, after which it sits at its input position, and a shell whose nodes are
  // all back has its input metrics bit for bit; kMaxRounds caps the rounds as well
  // (failures_left then says what is left).
  constexpr int kHalvings = 4;
  constexpr int kMaxRounds = 200;
  std::vector<std::uint32_t> bad;
  for (std::uint32_t s = 0; s < base.size(); ++s)
    if (newly_fails(s) || (touched(s) && folded_now(s))) bad.push_back(s);
  std::vector<std::uint8_t> level(sys.size(), 0), pulled(sys.size(), 0);
  std::vector<std::uint32_t> pull, changed;
  for (int round = 0; round < kMaxRounds && !bad.empty(); ++round) {
    pull.clear();
    for (std::uint32_t s : bad)
      for (std::uint32_t i : model.shells.nodes[s]) {
        const std::uint32_t k = sys.active_of[i];
        if (k != kNoIndex && level[k] <= kHalvings) pull.push_back(k);
      }
    std::sort(pull.begin(), pull.end());
    pull.erase(std::unique(pull.begin(), pull.end()), pull.end());
    if (pull.empty()) break;
    changed.clear();
    for (std::uint32_t k : pull) {
      const std::uint32_t i = sys.node[k];
      const Vec3 o = input_position(model, i);
      Vec3 pos{b.x[i], b.y[i], b.z[i]};
      if (++level[k] > kHalvings) {
        pos = o;
        b.host[k] = i;
      } else {
        std::uint32_t host = b.host[k];
        pos = project_node(sys, os, k, host, o + (pos - o) * 0.5, p.project);
        b.host[k] = host;
      }
      place(b, i, pos);
      stats.pulled_back += pulled[k] ? 0 : 1;
      pulled[k] = 1;
      changed.push_back(i);
    }
    q.update(model, candidate(b), topo, changed);
    bad.clear();
    for (std::uint32_t i : changed)
      for (std::uint32_t s : topo.node_shells.row(i))
        if (newly_fails(s) || folded_now(s)) bad.push_back(s);
    std::sort(bad.begin(), bad.end());
    bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
  }
  stats.failures_left = bad.size();
  // A pull can fail a shell that failed in the input as well, which the guard does not watch
  // (at 1e5 on the benchmark: 1 shell that passed before the noise). The failing shells within
  // two rings of the pulled nodes are polished once more, the pulled nodes held where the
  // guard left them. The polish judges in double, the guard by the evaluator's stored floats:
  // near a threshold they can disagree, so the evaluator checks the result, and should any
  // shell then newly fail or fold, this second polish is undone as a whole.
  if (p.polish && stats.pulled_back > 0) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::uint32_t> failing;
    for (std::uint32_t k = 0; k < sys.size(); ++k) {
      if (!pulled[k]) continue;
      for (std::uint32_t s : topo.node_shells.row(sys.node[k]))
        for (std::uint32_t j : model.shells.nodes[s])
          for (std::uint32_t s2 : topo.node_shells.row(j))
            if (touched_shell[s2] && fails(s2, q.failed()[s2])) failing.push_back(s2);
    }
    std::sort(failing.begin(), failing.end());
    failing.erase(std::unique(failing.begin(), failing.end()), failing.end());
    std::vector<Vec3> before(model.nodes.size());
    for (std::uint32_t k = 0; k < sys.size(); ++k) before[sys.node[k]] = {b.x[sys.node[k]], b.y[sys.node[k]], b.z[sys.node[k]]};
    std::vector<std::uint32_t> host_before(b.host.begin(), b.host.end());
    std::vector<std::uint32_t> again = polish(model, topo, sys, os, b, judge, failing, touched_shell, pulled, p);
    if (!again.empty()) {
      q.update(model, candidate(b), topo, again);
      bool worse = false;
      for (std::uint32_t i : again)
        for (std::uint32_t s : topo.node_shells.row(i))
          worse = worse || newly_fails(s) || folded_now(s);
      if (worse) {
        for (std::uint32_t i : again) place(b, i, before[i]);
        std::copy(host_before.begin(), host_before.end(), b.host.begin());
        q.update(model, candidate(b), topo, again);
        again.clear();
        stats.second_polish_undone = true;
      }
    }
    std::vector<std::uint32_t> fresh;
    std::set_difference(again.begin(), again.end(), polished.begin(), polished.end(), std::back_inserter(fresh));
    stats.polished_nodes += fresh.size();
    stats.polish_seconds += seconds_since(start);
  }
  return stats;
}

}  // namespace mw::relax
