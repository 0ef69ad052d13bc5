// Fold safety of a relaxation step (paper 4.2: relaxation must make elements better, never fold
// them): the guard's bound, the full corner check of a node's step, and the rounds that take
// steps back. spring_step and its scalar twin (step_kernel.cpp) call verify_folds after their
// node sweep. Compiled without FMA contraction like the sweep, so the guard's clones round alike.
#include "core/relax/detail/fold_guard.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/base/compiler.h"
#include "core/base/vec3.h"

namespace mw::relax {

// Node k takes no step this iteration: its next position is its current one.
void stay(const SpringSystem& sys, Buffers& b, std::uint32_t k) {
  const std::uint32_t i = sys.node[k];
  b.nx[i] = b.x[i];
  b.ny[i] = b.y[i];
  b.nz[i] = b.z[i];
  b.step[k] = 0.0f;
  b.node_step[i] = 0.0f;
}

namespace {

// One corner of a shell: edge vectors a, b (squared lengths a2, b2) from the corner about the
// reference normal r. Its signed squared sine sign(A) A^2 / (|a|^2 |b|^2 |r|^2),
// A = (a x b) . r, needs no roots.
MW_ALWAYS_INLINE double signed_sine2(const Vec3& a, const Vec3& b, double a2, double b2, const Vec3& r, double r2) {
  const double area = dot(cross(a, b), r);
  const double l2 = a2 * b2 * r2;
  if (!(l2 > 0)) return -1.0;  // a zero-length edge: as bad as it gets
  return (area >= 0 ? area * area : -area * area) / l2;
}

struct FoldCheck {
  bool ok = true;
  double min_sine2 = 1.0;    // smallest signed squared sine of the checked corners after the move
  double min_edge2 = 1e300;  // shortest edge (squared) of those corners
};

// Offsets of a node's row neighbours from the node, before and after a step.
struct Offsets {
  const double* x;
  const double* y;
  const double* z;
  Vec3 at(std::uint8_t slot) const { return {x[slot], y[slot], z[slot]}; }
};

// Checks a step of a node: every corner of its shells that touches the node (at the node, at
// next, at prev) must keep a sine of at least min(min_sine, its sine before the step). `now`
// and `was` are the row offsets after and before (every node of the row may have moved).
// Corners are measured about the shell's normal before the step, so an inversion (a sign
// change) always fails. The paper asks that relaxation make elements better, never fold them.
MW_ALWAYS_INLINE FoldCheck check_fold(std::span<const Fan> fans, const Offsets& now, const Offsets& was, double min_sine2) {
  FoldCheck out;
  auto visit = [&](const Vec3& a_new, const Vec3& b_new, const Vec3& a_old, const Vec3& b_old, const Vec3& r,
                   double r2) {
    // The squared lengths serve the sine and the guard's shortest edge.
    const double a2 = norm2(a_new), b2 = norm2(b_new);
    const double s_new = signed_sine2(a_new, b_new, a2, b2, r, r2);
    out.min_sine2 = std::min(out.min_sine2, s_new);
    out.min_edge2 = std::min({out.min_edge2, a2, b2});
    if (s_new < min_sine2 && s_new < signed_sine2(a_old, b_old, norm2(a_old), norm2(b_old), r, r2)) out.ok = false;
  };
  const Vec3 zero{};
  for (const Fan& f : fans) {
    const Vec3 nx = now.at(f.next), pv = now.at(f.prev), nx0 = was.at(f.next), pv0 = was.at(f.prev);
    if (f.opp == kNoSlot) {
      // Triangle (node, next, prev) about its normal before the step.
      const Vec3 r = cross(nx0, pv0);
      const double r2 = norm2(r);
      visit(nx, pv, nx0, pv0, r, r2);                                    // at the node
      visit(pv - nx, zero - nx, pv0 - nx0, zero - nx0, r, r2);           // at next
      visit(zero - pv, nx - pv, zero - pv0, nx0 - pv0, r, r2);           // at prev
    } else {
      const Vec3 op = now.at(f.opp), op0 = was.at(f.opp);
      const Vec3 r = cross(op0, pv0 - nx0);  // quad normal from its diagonals
      const double r2 = norm2(r);
      visit(nx, pv, nx0, pv0, r, r2);                                    // at the node
      visit(op - nx, zero - nx, op0 - nx0, zero - nx0, r, r2);           // at next
      visit(zero - pv, op - pv, zero - pv0, op0 - pv0, r, r2);           // at prev
    }
    if (!out.ok) return out;
  }
  return out;
}

// Fold safety, part 2: the full check of node k's step against the new positions of every
// node (all have moved, Jacobi). Returns false when the step must be taken back; updates the
// guard from the exact corner sines otherwise.
MW_ALWAYS_INLINE bool verify_node(const SpringSystem& sys, Buffers& b, double min_sine, std::uint32_t k) {
  const std::uint32_t i = sys.node[k];
  const std::uint32_t r0 = sys.row_begin[k], cnt = sys.row_begin[k + 1] - r0;
  double nx[kMaxRow], ny[kMaxRow], nz[kMaxRow], ox[kMaxRow], oy[kMaxRow], oz[kMaxRow];
  for (std::uint32_t j = 0; j < cnt; ++j) {
    const std::uint32_t q = sys.nbr[r0 + j];
    nx[j] = b.nx[q] - b.nx[i];
    ny[j] = b.ny[q] - b.ny[i];
    nz[j] = b.nz[q] - b.nz[i];
    ox[j] = b.x[q] - b.x[i];
    oy[j] = b.y[q] - b.y[i];
    oz[j] = b.z[q] - b.z[i];
  }
  const std::span<const Fan> fans(sys.fan.data() + sys.fan_begin[k], sys.fan_begin[k + 1] - sys.fan_begin[k]);
  const FoldCheck fc = check_fold(fans, {nx, ny, nz}, {ox, oy, oz}, min_sine * min_sine);
  Guard& g = b.guard[k];
  if (!fc.ok) {
    g = Guard{};  // check in full again next step
    return false;
  }
  const double sine = fc.min_sine2 >= 0 ? std::sqrt(fc.min_sine2) : -std::sqrt(-fc.min_sine2);
  g.sine = static_cast<float>(sine - 1e-6);  // float rounding: stay below the true value
  g.edge = static_cast<float>(std::sqrt(fc.min_edge2) * 0.999);
  return true;
}


bool is_moving(const Buffers& b, std::uint32_t k) { return b.rest.empty() || b.rest[k] >= kMoving; }

// Runs fn(t) for t in [0, n): TBB-parallel or serial (the scalar twin).
template <bool kParallel, class Fn>
void for_each_index(std::size_t n, Fn&& fn) {
  if constexpr (kParallel) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t t = r.begin(); t != r.end(); ++t) fn(t);
    });
  } else {
    for (std::size_t t = 0; t < n; ++t) fn(t);
  }
}

// Largest step of node k's row neighbours (maxima: order-free, so four at a time, which
// halves the loop's instructions on the usual eight-slot row).
MW_ALWAYS_INLINE float row_max_step(const SpringSystem& sys, const Buffers& b, std::uint32_t k) {
  const std::uint32_t* row = sys.nbr.data() + sys.row_begin[k];
  const std::uint32_t cnt = sys.row_begin[k + 1] - sys.row_begin[k];
  const float* step = b.node_step.data();
  float m = 0;
  const std::uint32_t* r = row;
  for (const std::uint32_t* end = row + (cnt & ~3u); r != end; r += 4)
    m = std::max(m, std::max(std::max(step[r[0]], step[r[1]]), std::max(step[r[2]], step[r[3]])));
  for (const std::uint32_t* end = row + cnt; r != end; ++r) m = std::max(m, step[*r]);
  return m;
}

// Per-range counts of the guard pass, summed afterwards (integer sums: the order does not
// matter); a shared atomic would bounce between the cores on every full check.
struct Counts {
  std::uint64_t checks = 0, failed = 0;
};

// The guard pass of verify_folds over positions [begin, end) (see there).
// kPlain: every active node, none resting (the full method's usual sweep), so no list lookup
// or rest test per node.
template <bool kPlain>
MW_ALWAYS_INLINE Counts guard_nodes(const SpringSystem& sys, Buffers& b, const StepParams& p,
                                   std::span<const std::uint32_t> list, std::size_t begin, std::size_t end) {
  Counts c;
  Guard* guard = b.guard.data();
  const float* step = b.step.data();
  const bool use_guard = p.use_guard;
  const double min_sine = p.min_corner_sine;
  for (std::size_t t = begin; t < end; ++t) {
    const std::uint32_t k = kPlain ? static_cast<std::uint32_t>(t) : (list.empty() ? static_cast<std::uint32_t>(t) : list[t]);
    if (!kPlain && !is_moving(b, k)) continue;  // took no step
    Guard& g = guard[k];
    const float m_nb = row_max_step(sys, b, k);
    const double lower = g.sine - (2.0 * step[k] + 4.0 * m_nb) / std::max(static_cast<double>(g.edge), 1e-300);
    if (use_guard && lower >= min_sine) {
      g.sine = static_cast<float>(lower);
      continue;
    }
    ++c.checks;
    if (!verify_node(sys, b, min_sine, k)) {
      b.check[k] = 2;  // take back
      ++c.failed;
    }
  }
  return c;
}

MW_KERNEL_CLONES Counts guard_range(const SpringSystem& sys, Buffers& b, const StepParams& p,
                                   std::span<const std::uint32_t> list, std::size_t begin, std::size_t end) {
  return plain_sweep(b, list) ? guard_nodes<true>(sys, b, p, list, begin, end)
                                        : guard_nodes<false>(sys, b, p, list, begin, end);
}

// Fold safety over a whole step (part 2): full checks where part 1 asked for one or where the
// guard does not cover the neighbours' actual moves, then steps taken back until no check
// fails (taking a step back changes its neighbours' shells, so they are checked again).
// Reads and writes per-node state only: deterministic for any thread count.
template <bool kParallel>
std::uint64_t verify_folds_impl(const SpringSystem& sys, Buffers& b, const StepParams& p,
                                std::span<const std::uint32_t> list, std::uint64_t& full_checks) {
  const std::size_t n = list.empty() ? sys.size() : list.size();
  auto node_at = [&](std::size_t t) { return list.empty() ? static_cast<std::uint32_t>(t) : list[t]; };
  // The guard (a lower bound of the smallest corner sine this node's steps can change, from
  // the last full check minus every change since) skips the full check while it proves the
  // check would pass: a corner's sine changes by at most its angle change, and moving an end
  // of an edge of length L by m turns the edge by at most m / L. Per step the corners at the
  // node change by at most 2 m_own + 2 m_nb over L, those at its neighbours by m_own + 3 m_nb,
  // m_nb the largest step of the row's nodes in this very step.
  Counts counts;
  if constexpr (kParallel) {
    counts = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, 1024), Counts{},
        [&](const tbb::blocked_range<std::size_t>& r, Counts c) {
          const Counts d = guard_range(sys, b, p, list, r.begin(), r.end());
          return Counts{c.checks + d.checks, c.failed + d.failed};
        },
        [](const Counts& a, const Counts& c) { return Counts{a.checks + c.checks, a.failed + c.failed}; });
  } else {
    counts = guard_range(sys, b, p, list, 0, n);
  }
  full_checks = counts.checks;
  if (counts.failed == 0) return 0;  // the usual case: check[] is still all zero
  // Steps to take back (rare): collected in order, so the rounds below are deterministic.
  std::vector<std::uint32_t> back, again, touched;
  for (std::size_t t = 0; t < n; ++t)
    if (b.check[node_at(t)] == 2) back.push_back(node_at(t));
  std::uint64_t taken_back = 0;
  while (!back.empty()) {
    taken_back += back.size();
    for (std::uint32_t k : back) {
      stay(sys, b, k);
      b.check[k] = 3;  // taken back: stays
      touched.push_back(k);
    }
    again.clear();
    for (std::uint32_t k : back)
      for (std::uint32_t r = sys.row_begin[k]; r < sys.row_begin[k + 1]; ++r) {
        const std::uint32_t j = sys.active_of[sys.nbr[r]];
        if (j != kNoIndex && b.check[j] != 3 && b.step[j] > 0) again.push_back(j);
      }
    std::sort(again.begin(), again.end());
    again.erase(std::unique(again.begin(), again.end()), again.end());
    for_each_index<kParallel>(again.size(), [&](std::size_t t) {
      const std::uint32_t k = again[t];
      b.check[k] = verify_node(sys, b, p.min_corner_sine, k) ? 0 : 2;
    });
    full_checks += again.size();
    back.clear();
    for (std::uint32_t k : again)
      if (b.check[k] == 2) back.push_back(k);
  }
  for (std::uint32_t k : touched) b.check[k] = 0;
  return taken_back;
}

}  // namespace

std::uint64_t verify_folds(const SpringSystem& sys, Buffers& b, const StepParams& p, std::span<const std::uint32_t> list,
                           bool parallel, std::uint64_t& full_checks) {
  return parallel ? verify_folds_impl<true>(sys, b, p, list, full_checks) : verify_folds_impl<false>(sys, b, p, list, full_checks);
}

}  // namespace mw::relax
