// Criteria evaluation, summaries and incremental updates (see evaluator.h for the hierarchy).
#include "core/quality/evaluator.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace mw::quality {
namespace {

// Strictly worse than `threshold` (false for a missing threshold).
inline bool worse(double v, double threshold, bool higher) { return higher ? v > threshold : v < threshold; }

inline void merge_worst(CriterionSummary& into, const CriterionSummary& from, bool higher) {
  if (from.worst_shell == kNoIndex) return;
  if (into.worst_shell == kNoIndex || worse(from.worst, into.worst, higher)) {
    into.worst = from.worst;
    into.worst_shell = from.worst_shell;
  }
}

// higher_is_worse() of every criterion, looked up once (the merges below run per criterion).
const std::array<bool, kCriterionCount>& higher_table() {
  static const std::array<bool, kCriterionCount> table = [] {
    std::array<bool, kCriterionCount> t{};
    for (int k = 0; k < kCriterionCount; ++k) t[k] = higher_is_worse(static_cast<Criterion>(k));
    return t;
  }();
  return table;
}

// Adds the failure and warning counts and the worst shells of `from` (a block or group Level, or
// a PartSummary) into `into`.
template <class Into, class From>
void add_counts(Into& into, const From& from) {
  const auto& higher = higher_table();
  into.failed += from.failed;
  into.warned += from.warned;
  for (int k = 0; k < kCriterionCount; ++k) {
    into.criteria[k].failures += from.criteria[k].failures;
    into.criteria[k].warnings += from.criteria[k].warnings;
    merge_worst(into.criteria[k], from.criteria[k], higher[k]);
  }
}

constexpr bool is_topology_criterion(int k) {
  return k == static_cast<int>(Criterion::kTriangleCluster) || k == static_cast<int>(Criterion::kOrientation);
}

// Largest / smallest of v[0 .. n-1] (n >= 1, no NaN). Eight independent running extremes: one
// dependent compare-and-select per value was the cost of refreshing a block's worst values.
float block_max(const float* v, std::uint32_t n) {
  float m[8];
  for (int j = 0; j < 8; ++j) m[j] = v[0];
  std::uint32_t k = 0;
  for (; k + 8 <= n; k += 8)
    for (int j = 0; j < 8; ++j) m[j] = v[k + j] > m[j] ? v[k + j] : m[j];
  for (; k < n; ++k) m[0] = v[k] > m[0] ? v[k] : m[0];
  for (int j = 1; j < 8; ++j) m[0] = m[j] > m[0] ? m[j] : m[0];
  return m[0];
}
float block_min(const float* v, std::uint32_t n) {
  float m[8];
  for (int j = 0; j < 8; ++j) m[j] = v[0];
  std::uint32_t k = 0;
  for (; k + 8 <= n; k += 8)
    for (int j = 0; j < 8; ++j) m[j] = v[k + j] < m[j] ? v[k + j] : m[j];
  for (; k < n; ++k) m[0] = v[k] < m[0] ? v[k] : m[0];
  for (int j = 1; j < 8; ++j) m[0] = m[j] < m[0] ? m[j] : m[0];
  return m[0];
}

// The first k < n with v[k] == w (n - 1 when none): a minimum over the whole block instead of a
// loop that stops at the match, so the compiler vectorises it and no branch mispredicts at the end.
std::uint32_t first_index_of(const float* v, std::uint32_t n, float w) {
  std::uint32_t k = n;
  for (std::uint32_t j = 0; j < n; ++j) {
    const std::uint32_t c = v[j] == w ? j : n;
    k = c < k ? c : k;
  }
  return k < n ? k : n - 1;
}

// The worst of v[0 .. n-1] (n >= 1) and the first index holding it.
struct Worst {
  float value;
  std::uint32_t index;
};
Worst worst_of(const float* v, std::uint32_t n, bool higher) {
  const float w = higher ? block_max(v, n) : block_min(v, n);
  return Worst{w, first_index_of(v, n, w)};
}

// The largest float <= v (NaN stays NaN): for every float x, x > v exactly when x > float_below(v),
// so the criteria compare stored floats in float (eight per AVX instruction, no conversion).
float float_below(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) > v ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}

// Whether some v[0 .. n-1] is worse than w, or equal to it when `or_equal` (no branch per value:
// the compiler vectorises both loops).
bool any_beats(const float* v, std::uint32_t n, float w, bool higher, bool or_equal) {
  const float sign = higher ? 1.0f : -1.0f, sw = sign * w;
  int any = 0;
  if (or_equal) {
    for (std::uint32_t j = 0; j < n; ++j) any |= sign * v[j] >= sw;
  } else {
    for (std::uint32_t j = 0; j < n; ++j) any |= sign * v[j] > sw;
  }
  return any != 0;
}

// Adds one shell's failure and warning masks to the counts of a Level (one = 1) or takes them
// away (one = ~0u: unsigned arithmetic wraps to the difference).
template <class L>
void count_shell(L& level, std::uint32_t f, std::uint32_t w, std::uint32_t one) {
  level.failed += f ? one : 0u;
  level.warned += (!f && w) ? one : 0u;
  for (std::uint32_t m = f; m; m &= m - 1) level.criteria[std::countr_zero(m)].failures += one;
  for (std::uint32_t m = w & ~f; m; m &= m - 1) level.criteria[std::countr_zero(m)].warnings += one;
}

// Lists below this length are evaluated on the calling thread (an interactive drag).
constexpr std::size_t kParallelShells = 4096;

template <class F>
void for_each_index(std::size_t n, bool parallel, F f) {
  if (!parallel) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
  });
}

}  // namespace

bool compute_topology_metrics(const Model& model, const Topology& topo, std::span<float> triangle_neighbours,
                              std::span<float> inconsistent_edges) {
  const std::size_t n = model.shells.size();
  assert(triangle_neighbours.size() == n && inconsistent_edges.size() == n);
  std::fill(triangle_neighbours.begin(), triangle_neighbours.end(), 0.0f);
  std::fill(inconsistent_edges.begin(), inconsistent_edges.end(), 0.0f);
  if (n == 0) return true;
  if (topo.shell_edges.size() != n || topo.edge_shells.rows() != topo.edge_nodes.size()) return false;
  const Shells& sh = model.shells;
  auto live_triangle = [&sh](std::uint32_t s) { return sh.is_triangle(s) && !(sh.flags[s] & kShellDeleted); };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t e = r.begin(); e != r.end(); ++e) {
      if (!live_triangle(static_cast<std::uint32_t>(e))) continue;
      int count = 0;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t edge = topo.shell_edges[e][k];
        if (edge == kNoIndex || edge >= topo.edge_shells.rows()) continue;
        for (std::uint32_t s : topo.edge_shells.row(edge))
          if (s != e && live_triangle(s)) ++count;
      }
      triangle_neighbours[e] = static_cast<float>(count);
    }
  });
  for (std::uint32_t edge : topo.inconsistent_edges) {
    if (edge >= topo.edge_shells.rows()) continue;
    for (std::uint32_t s : topo.edge_shells.row(edge)) inconsistent_edges[s] += 1.0f;
  }
  return true;
}

std::uint32_t QualityEvaluator::bucket_of(const Model& model, std::uint32_t shell) const {
  const std::uint32_t p = model.shells.part.empty() ? kNoIndex : model.shells.part[shell];
  const auto parts = static_cast<std::uint32_t>(model.parts.size());
  return p < parts ? p : parts;
}

void QualityEvaluator::build_order(const Model& model) {
  const auto n = static_cast<std::uint32_t>(model.shells.size());
  const auto buckets = static_cast<std::uint32_t>(model.parts.size() + 1);
  // Counting sort by part (stable: shell index order within a part).
  std::vector<std::uint32_t> start(buckets + 1, 0);
  for (std::uint32_t e = 0; e < n; ++e) ++start[bucket_of(model, e) + 1];
  for (std::uint32_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  order_.assign(n, 0);
  {
    std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
    for (std::uint32_t e = 0; e < n; ++e) order_[next[bucket_of(model, e)]++] = e;
  }
  block_begin_.clear();
  block_group_.clear();
  group_begin_.clear();
  group_bucket_.clear();
  bucket_group_begin_.assign(buckets + 1, 0);
  block_of_shell_.assign(n, 0);
  for (std::uint32_t b = 0; b < buckets; ++b) {
    bucket_group_begin_[b] = static_cast<std::uint32_t>(group_begin_.size());
    std::uint32_t blocks_in_bucket = 0;
    for (std::uint32_t pos = start[b]; pos < start[b + 1]; pos += kBlockShells, ++blocks_in_bucket) {
      if (blocks_in_bucket % kGroupBlocks == 0) {
        group_begin_.push_back(static_cast<std::uint32_t>(block_begin_.size()));
        group_bucket_.push_back(b);
      }
      const auto block = static_cast<std::uint32_t>(block_begin_.size());
      block_begin_.push_back(pos);
      block_group_.push_back(static_cast<std::uint32_t>(group_begin_.size() - 1));
      for (std::uint32_t q = pos; q < std::min(pos + kBlockShells, start[b + 1]); ++q) block_of_shell_[order_[q]] = block;
    }
  }
  bucket_group_begin_[buckets] = static_cast<std::uint32_t>(group_begin_.size());
  block_begin_.push_back(n);
  group_begin_.push_back(static_cast<std::uint32_t>(block_group_.size()));
  blocks_.assign(block_group_.size(), Level{});
  groups_.assign(group_bucket_.size(), Level{});
  block_dirty_.assign(blocks_.size(), 0);
  group_dirty_.assign(groups_.size(), 0);
  group_worst_.assign(groups_.size(), 0);
  block_uniform_.assign(blocks_.size(), 0);
  for (std::uint32_t b = 0; b < blocks_.size(); ++b) {
    const std::uint32_t first = block_begin_[b], len = block_begin_[b + 1] - first, e0 = order_[first];
    if (order_[first + len - 1] != e0 + len - 1) continue;
    bool live = true, same = true;
    for (std::uint32_t e = e0; e < e0 + len; ++e) {
      live = live && counted_[e];
      same = same && shape_triangle_[e] == shape_triangle_[e0];
    }
    if (live && same) block_uniform_[b] = shape_triangle_[e0] ? 2 : 1;
  }
  bucket_dirty_.assign(buckets, 0);

  // Shell counts and triangle shares per part do not change with node positions.
  part_summary_.assign(buckets, PartSummary{});
  for (std::uint32_t b = 0; b < buckets; ++b) part_summary_[b].part = b + 1 < buckets ? b : kNoIndex;
  for (std::uint32_t e = 0; e < n; ++e) {
    if (!counted_[e]) continue;
    PartSummary& p = part_summary_[bucket_of(model, e)];
    ++p.shells;
    ++(model.shells.is_triangle(e) ? p.trias : p.quads);
  }
  for (std::uint32_t b = 0; b < buckets; ++b) {
    PartSummary& p = part_summary_[b];
    p.triangle_share = p.shells ? static_cast<double>(p.trias) / p.shells : 0.0;
    const TriangleShareRule& rule = resolved_[b].triangle_share;
    p.share_status = ElementStatus::kOk;
    if (rule.enabled && p.shells) {
      if (worse(p.triangle_share, rule.failure, true)) p.share_status = ElementStatus::kFailure;
      else if (worse(p.triangle_share, rule.warning, true)) p.share_status = ElementStatus::kWarning;
    }
  }
}

void QualityEvaluator::build_active() {
  const std::size_t buckets = resolved_.size();
  active_begin_.assign(buckets + 1, 0);
  active_.clear();
  for (std::size_t b = 0; b < buckets; ++b) {
    active_begin_[b] = static_cast<std::uint32_t>(active_.size());
    for (int k = 0; k < kCriterionCount; ++k) {
      const ResolvedThreshold& t = resolved_[b].thresholds[k];
      if (!t.enabled || !(t.quads || t.trias)) continue;
      if (is_topology_criterion(k) && !topology_checked_) continue;
      ActiveCriterion a;
      a.bit = 1u << k;
      a.index = static_cast<std::uint8_t>(k);
      a.types = static_cast<std::uint8_t>((t.quads ? 1 : 0) | (t.trias ? 2 : 0));
      a.degenerate = t.metric == Metric::kCount;
      a.higher = t.higher_is_worse;
      a.values = a.degenerate ? nullptr : metrics_.values[static_cast<int>(t.metric)].data();
      a.warning = t.warning;
      a.failure = t.failure;
      active_.push_back(a);
    }
  }
  active_begin_[buckets] = static_cast<std::uint32_t>(active_.size());

  // The per-shell tests, per (bucket, type), signed so that every test reads "s v > s threshold"
  // (exact: negation is) and the loop in evaluate_shell() has no branch per criterion.
  tests_.clear();
  tests_begin_.assign(2 * buckets + 1, 0);
  degenerate_bit_.assign(2 * buckets, 0);
  for (std::size_t key = 0; key < 2 * buckets; ++key) {
    tests_begin_[key] = static_cast<std::uint32_t>(tests_.size());
    const std::size_t b = key / 2;
    const std::uint8_t type = key % 2 ? 2 : 1;
    for (std::uint32_t i = active_begin_[b]; i < active_begin_[b + 1]; ++i) {
      const ActiveCriterion& a = active_[i];
      if (!(a.types & type)) continue;
      if (a.degenerate) {
        degenerate_bit_[key] |= a.bit;
        continue;
      }
      const double sign = a.higher ? 1.0 : -1.0;
      // A missing threshold is NaN: every comparison with it is false.
      tests_.push_back(ShellTest{a.values, static_cast<float>(sign), float_below(sign * a.failure),
                                 float_below(sign * a.warning), a.bit});
    }
  }
  tests_begin_[2 * buckets] = static_cast<std::uint32_t>(tests_.size());
}

void QualityEvaluator::evaluate_shell(const Model& model, std::uint32_t e) {
  if (!counted_[e]) {
    failed_[e] = warned_[e] = 0;
    status_[e] = ElementStatus::kOk;
    return;
  }
  const std::uint32_t key = 2 * bucket_of(model, e) + shape_triangle_[e];
  std::uint32_t f = (metrics_.shape[e] & kShapeDegenerate) ? degenerate_bit_[key] : 0, w = 0;
  for (std::uint32_t i = tests_begin_[key]; i < tests_begin_[key + 1]; ++i) {
    const ShellTest& t = tests_[i];
    const float v = t.sign * t.values[e];
    const bool fails = v > t.failure;
    f |= fails ? t.bit : 0u;
    w |= (!fails && v > t.warning) ? t.bit : 0u;
  }
  failed_[e] = f;
  warned_[e] = w;
  status_[e] = f ? ElementStatus::kFailure : (w ? ElementStatus::kWarning : ElementStatus::kOk);
}

void QualityEvaluator::evaluate_shells(const Model& model, std::span<const std::uint32_t> shells) {
  // Criterion by criterion over the list when its shells share part and type (a drag's usually
  // do): the test's parameters stay in registers and the loop has no branch. Else shell by shell.
  constexpr std::size_t kMax = 512;
  if (shells.size() > kMax) {
    for (std::size_t first = 0; first < shells.size(); first += kMax)
      evaluate_shells(model, shells.subspan(first, std::min(kMax, shells.size() - first)));
    return;
  }
  const std::size_t n = shells.size();
  if (n == 0) return;
  const std::uint32_t key = 2 * bucket_of(model, shells[0]) + shape_triangle_[shells[0]];
  bool uniform = true;
  for (std::size_t k = 1; k < n && uniform; ++k)
    uniform = 2 * bucket_of(model, shells[k]) + shape_triangle_[shells[k]] == key;
  if (!uniform) {
    for (std::uint32_t e : shells) evaluate_shell(model, e);
    return;
  }
  std::uint32_t f[kMax], w[kMax];
  const std::uint32_t degenerate = degenerate_bit_[key];
  for (std::size_t k = 0; k < n; ++k) {
    f[k] = (metrics_.shape[shells[k]] & kShapeDegenerate) ? degenerate : 0u;
    w[k] = 0;
  }
  // Runs of consecutive shells (a sorted drag list is mostly runs): each test reads a run's values
  // contiguously, a loop the compiler vectorises.
  std::uint32_t run_begin[kMax + 1];
  std::size_t runs = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (k == 0 || shells[k] != shells[k - 1] + 1) run_begin[runs++] = static_cast<std::uint32_t>(k);
  run_begin[runs] = static_cast<std::uint32_t>(n);
  for (std::uint32_t i = tests_begin_[key]; i < tests_begin_[key + 1]; ++i) {
    const ShellTest t = tests_[i];
    for (std::size_t r = 0; r < runs; ++r) {
      const std::uint32_t k0 = run_begin[r], len = run_begin[r + 1] - k0;
      const float* values = t.values + shells[k0];
      std::uint32_t* fr = f + k0;
      std::uint32_t* wr = w + k0;
      for (std::uint32_t j = 0; j < len; ++j) {  // no && (a branch): the compiler vectorises it
        const float v = t.sign * values[j];
        const std::uint32_t fails = v > t.failure ? t.bit : 0u, warns = v > t.warning ? t.bit : 0u;
        fr[j] |= fails;
        wr[j] |= warns & ~fails;
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t e = shells[k];
    const bool counts = counted_[e] != 0;
    failed_[e] = counts ? f[k] : 0u;
    warned_[e] = counts ? w[k] : 0u;
    status_[e] = !counts ? ElementStatus::kOk
                         : (f[k] ? ElementStatus::kFailure : (w[k] ? ElementStatus::kWarning : ElementStatus::kOk));
  }
}

void QualityEvaluator::refresh_block(std::uint32_t block) {
  Level level;
  const std::uint32_t first = block_begin_[block], last = block_begin_[block + 1];
  const std::uint32_t bucket = group_bucket_[block_group_[block]];
  // The block's live shells by type, and the counts from the masks.
  std::uint32_t shells[2][kBlockShells];
  std::uint32_t count[2] = {0, 0};
  for (std::uint32_t pos = first; pos < last; ++pos) {
    const std::uint32_t e = order_[pos];
    if (!counted_[e]) continue;
    const int t = shape_triangle_[e];
    shells[t][count[t]++] = e;
    count_shell(level, failed_[e], warned_[e], 1u);
  }
  // Worst values, criterion by criterion (the part is the same for the whole block). Ties keep
  // the lower shell index, so the result does not depend on the order of the two type lists.
  // The common block (consecutive live shells of one type) scans a contiguous run of values.
  const std::uint32_t e0 = order_[first], n = last - first;
  const int uniform_type = block_uniform_[block];
  for (std::uint32_t i = active_begin_[bucket]; i < active_begin_[bucket + 1]; ++i) {
    const ActiveCriterion& a = active_[i];
    if (a.degenerate) continue;
    if (uniform_type != 0) {
      if (!(a.types & uniform_type)) continue;  // worst stays NaN / kNoIndex
      const Worst w = worst_of(a.values + e0, n, a.higher);
      level.criteria[a.index].worst = w.value;
      level.criteria[a.index].worst_shell = e0 + w.index;
      continue;
    }
    double worst = 0.0;
    std::uint32_t worst_shell = kNoIndex;
    for (int t = 0; t < 2; ++t) {
      if (!(a.types & (t ? 2 : 1))) continue;
      for (std::uint32_t k = 0; k < count[t]; ++k) {
        const std::uint32_t e = shells[t][k];
        const double v = a.values[e];
        if (worst_shell == kNoIndex || worse(v, worst, a.higher) || (v == worst && e < worst_shell)) {
          worst = v;
          worst_shell = e;
        }
      }
    }
    level.criteria[a.index].worst = worst_shell == kNoIndex ? std::numeric_limits<double>::quiet_NaN() : worst;
    level.criteria[a.index].worst_shell = worst_shell;
  }
  blocks_[block] = level;
}

std::uint32_t QualityEvaluator::update_block_worst(std::uint32_t block, std::span<const std::uint32_t> listed) {
  const int type = block_uniform_[block];
  if (type == 0 || listed.back() - listed.front() + 1 != listed.size()) {
    const Level before = blocks_[block];
    refresh_block(block);
    std::uint32_t changed = 0;
    for (int k = 0; k < kCriterionCount; ++k) {
      const CriterionSummary &b = before.criteria[k], &a = blocks_[block].criteria[k];
      if (a.worst_shell != b.worst_shell || !(a.worst == b.worst || (std::isnan(a.worst) && std::isnan(b.worst))))
        changed |= 1u << k;
    }
    return changed;
  }
  // The listed shells are the run a0 .. a0 + len - 1 of the block's consecutive shells e0 .. e0 + n - 1.
  const std::uint32_t first = block_begin_[block], n = block_begin_[block + 1] - first, e0 = order_[first];
  const std::uint32_t a0 = listed.front(), len = static_cast<std::uint32_t>(listed.size());
  const std::uint32_t bucket = group_bucket_[block_group_[block]];
  std::uint32_t changed = 0;
  for (std::uint32_t i = active_begin_[bucket]; i < active_begin_[bucket + 1]; ++i) {
    const ActiveCriterion& a = active_[i];
    if (a.degenerate || !(a.types & type)) continue;
    CriterionSummary& c = blocks_[block].criteria[a.index];
    const std::uint32_t s = c.worst_shell;
    Worst w;
    if (s - a0 >= len) {
      // The worst shell is outside the run and unchanged: only a run shell that beats it (ties
      // go to the lower index) takes its place.
      if (!any_beats(a.values + a0, len, static_cast<float>(c.worst), a.higher, s > a0)) continue;
      w = worst_of(a.values + a0, len, a.higher);
      w.index += a0;
    } else if (worse(c.worst, a.values[s], a.higher)) {
      // The worst shell got better: any shell of the block may be the worst now.
      w = worst_of(a.values + e0, n, a.higher);
      w.index += e0;
    } else {
      // The run holds the worst: the shells outside it are no worse than the old worst value,
      // which the run's worst shell reaches or beats (outside shells with a tying value come
      // after the old worst shell, so after the run's first worst one).
      w = worst_of(a.values + a0, len, a.higher);
      w.index += a0;
    }
    if (w.value != c.worst || w.index != s) changed |= a.bit;
    c.worst = w.value;
    c.worst_shell = w.index;
  }
  return changed;
}

void QualityEvaluator::refresh_group(std::uint32_t group) {
  Level level;
  for (std::uint32_t b = group_begin_[group]; b < group_begin_[group + 1]; ++b) add_counts(level, blocks_[b]);
  groups_[group] = level;
}

void QualityEvaluator::refresh_group_worst(std::uint32_t group, std::uint32_t criteria) {
  const auto& higher = higher_table();
  for (std::uint32_t m = criteria; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    CriterionSummary worst;
    for (std::uint32_t b = group_begin_[group]; b < group_begin_[group + 1]; ++b) merge_worst(worst, blocks_[b].criteria[k], higher[k]);
    groups_[group].criteria[k].worst = worst.worst;
    groups_[group].criteria[k].worst_shell = worst.worst_shell;
  }
}

void QualityEvaluator::refresh_part(std::uint32_t bucket) {
  PartSummary& p = part_summary_[bucket];
  p.failed = p.warned = 0;
  p.criteria = {};
  for (std::uint32_t g = bucket_group_begin_[bucket]; g < bucket_group_begin_[bucket + 1]; ++g) add_counts(p, groups_[g]);
}

void accumulate(PartSummary& into, const PartSummary& from) {
  into.shells += from.shells;
  into.quads += from.quads;
  into.trias += from.trias;
  add_counts(into, from);
  into.share_status = std::max(into.share_status, from.share_status);
}

void QualityEvaluator::refresh_total() {
  PartSummary t;
  for (const PartSummary& p : part_summary_) accumulate(t, p);
  t.triangle_share = t.shells ? static_cast<double>(t.trias) / t.shells : 0.0;
  total_ = t;
}

void QualityEvaluator::evaluate(const Model& model, const Topology& topology, const Criteria& criteria,
                                Diagnostics* warnings) {
  evaluate(model, NodePositions{}, topology, criteria, warnings);
}

void QualityEvaluator::evaluate(const Model& model, NodePositions positions, const Topology& topology, const Criteria& criteria,
                                Diagnostics* warnings) {
  const auto n = static_cast<std::uint32_t>(model.shells.size());
  resolved_ = resolve_criteria(criteria, model, warnings);
  part_wave_speed_.resize(model.parts.size());
  for (std::size_t p = 0; p < model.parts.size(); ++p) part_wave_speed_[p] = resolved_[p].wave_speed;
  metric_options_ = MetricOptions{criteria.time_step_length, criteria.jacobian_sampling, resolved_.back().wave_speed,
                                  part_wave_speed_};
  topology_version_ = model.versions().topology;
  positions_version_ = model.versions().positions;

  counted_.assign(n, 0);
  shape_triangle_.assign(n, 0);
  for (std::uint32_t e = 0; e < n; ++e) {
    counted_[e] = (model.shells.flags.empty() || !(model.shells.flags[e] & kShellDeleted)) ? 1 : 0;
    shape_triangle_[e] = model.shells.is_triangle(e) ? 1 : 0;
  }
  metrics_.resize(n);
  failed_.assign(n, 0);
  warned_.assign(n, 0);
  status_.assign(n, ElementStatus::kOk);
  marked_.assign((n + 63) / 64, 0);
  marked_min_ = std::numeric_limits<std::uint32_t>::max();
  marked_max_ = 0;

  compute_metrics(shell_geometry(model, positions), metric_options_, metrics_.spans());
  topology_checked_ = compute_topology_metrics(model, topology, metrics_.values[static_cast<int>(Metric::kTriangleNeighbours)],
                                               metrics_.values[static_cast<int>(Metric::kInconsistentEdges)]);
  compute_midside_offsets(model, positions, metrics_.values[static_cast<int>(Metric::kMidsideOffset)]);
  midside_shells_ = midside_shells(model);
  build_order(model);
  build_active();
  refresh_all(model);
}

void QualityEvaluator::refresh_all(const Model& model) {
  const auto n = static_cast<std::uint32_t>(model.shells.size());
  for_each_index(n, true, [&](std::size_t e) { evaluate_shell(model, static_cast<std::uint32_t>(e)); });
  for_each_index(blocks_.size(), true, [&](std::size_t b) { refresh_block(static_cast<std::uint32_t>(b)); });
  for_each_index(groups_.size(), true, [&](std::size_t g) { refresh_group(static_cast<std::uint32_t>(g)); });
  for (std::uint32_t b = 0; b < part_summary_.size(); ++b) refresh_part(b);
  refresh_total();
}

UpdateStats QualityEvaluator::update(const Model& model, const Topology& topology, std::span<const std::uint32_t> changed_nodes) {
  return update(model, NodePositions{}, topology, changed_nodes);
}

UpdateStats QualityEvaluator::update(const Model& model, NodePositions positions, const Topology& topology,
                                     std::span<const std::uint32_t> changed_nodes) {
  assert(model.shells.size() == order_.size() && model.versions().topology == topology_version_);
  if (topology.node_shells.rows() != model.nodes.size()) {
    // No node -> shell adjacency: recompute everything (still correct, not incremental).
    compute_metrics(shell_geometry(model, positions), metric_options_, metrics_.spans());
    compute_midside_offsets(model, positions, metrics_.values[static_cast<int>(Metric::kMidsideOffset)]);
    refresh_all(model);
    positions_version_ = model.versions().positions;
    return UpdateStats{model.shells.size(), true};
  }
  for (std::uint32_t node : changed_nodes) {
    assert(node < model.nodes.size());
    for (std::uint32_t s : topology.node_shells.row(node)) mark(s);
    // Mid-side nodes are no corners, so the topology does not know their shells.
    if (!midside_shells_.empty())
      for (std::uint32_t k = midside_shells_.begin[node]; k < midside_shells_.begin[node + 1]; ++k) mark(midside_shells_.shells[k]);
  }
  take_marked(scratch_shells_);
  return update_list(model, positions, scratch_shells_);
}

UpdateStats QualityEvaluator::update_shells(const Model& model, std::span<const std::uint32_t> shells) {
  assert(model.shells.size() == order_.size());
  for (std::uint32_t s : shells) {
    assert(s < model.shells.size());
    mark(s);
  }
  take_marked(scratch_shells_);
  return update_list(model, NodePositions{}, scratch_shells_);
}

void QualityEvaluator::mark(std::uint32_t shell) {
  const std::uint32_t w = shell >> 6;
  marked_[w] |= std::uint64_t{1} << (shell & 63);
  marked_min_ = std::min(marked_min_, w);
  marked_max_ = std::max(marked_max_, w);
}

// The marked shells in increasing order (unique), clearing the marks. Sorted lists let the metric
// kernel take runs of consecutive shells as whole blocks and keep the summaries' accesses local.
void QualityEvaluator::take_marked(std::vector<std::uint32_t>& out) {
  out.clear();
  for (std::uint32_t w = marked_min_; w <= marked_max_ && w < marked_.size(); ++w) {
    for (std::uint64_t bits = marked_[w]; bits; bits &= bits - 1)
      out.push_back((w << 6) + static_cast<std::uint32_t>(std::countr_zero(bits)));
    marked_[w] = 0;
  }
  marked_min_ = std::numeric_limits<std::uint32_t>::max();
  marked_max_ = 0;
}

UpdateStats QualityEvaluator::update_list(const Model& model, NodePositions positions, std::span<const std::uint32_t> shells) {
  // Metrics and criteria chunk by chunk, while a chunk's values are still in cache.
  const ShellGeometry geometry = shell_geometry(model, positions);
  const FloatMetricSpans spans = metrics_.spans();
  old_failed_.resize(shells.size());
  old_warned_.resize(shells.size());
  auto chunk = [&](std::size_t begin, std::size_t end) {
    const std::span<const std::uint32_t> part = shells.subspan(begin, end - begin);
    for (std::size_t k = begin; k < end; ++k) {
      old_failed_[k] = failed_[shells[k]];
      old_warned_[k] = warned_[shells[k]];
    }
    compute_metrics(geometry, part, metric_options_, spans);
    if (!midside_shells_.empty())
      compute_midside_offsets(model, positions, part, spans.values[static_cast<int>(Metric::kMidsideOffset)]);
    evaluate_shells(model, part);
  };
  if (shells.size() < kParallelShells) {
    chunk(0, shells.size());
  } else {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, shells.size(), 512),
                      [&](const tbb::blocked_range<std::size_t>& r) { chunk(r.begin(), r.end()); });
  }

  // Block and group counts by difference: only the shells whose masks changed (few, in a drag)
  // touch them. Each block's listed shells are noted (where they are a run of the list) for its
  // worst values.
  dirty_blocks_.clear();
  dirty_first_.clear();
  dirty_count_.clear();
  for (std::size_t k = 0; k < shells.size(); ++k) {
    const std::uint32_t s = shells[k], b = block_of_shell_[s];
    if (!block_dirty_[b]) {
      dirty_blocks_.push_back(b);
      dirty_first_.push_back(static_cast<std::uint32_t>(k));
      dirty_count_.push_back(0);
      block_dirty_[b] = static_cast<std::uint32_t>(dirty_blocks_.size());
    }
    ++dirty_count_[block_dirty_[b] - 1];
    const std::uint32_t f0 = old_failed_[k], w0 = old_warned_[k], f1 = failed_[s], w1 = warned_[s];
    if (f0 == f1 && w0 == w1) continue;
    Level& group = groups_[block_group_[b]];
    count_shell(blocks_[b], f0, w0, ~0u);
    count_shell(blocks_[b], f1, w1, 1u);
    count_shell(group, f0, w0, ~0u);
    count_shell(group, f1, w1, 1u);
  }
  dirty_worst_.resize(dirty_blocks_.size());
  for_each_index(dirty_blocks_.size(), dirty_blocks_.size() * kBlockShells >= kParallelShells, [&](std::size_t i) {
    dirty_worst_[i] = update_block_worst(dirty_blocks_[i], shells.subspan(dirty_first_[i], dirty_count_[i]));
  });
  dirty_groups_.clear();
  for (std::size_t i = 0; i < dirty_blocks_.size(); ++i) {
    const std::uint32_t b = dirty_blocks_[i];
    block_dirty_[b] = 0;
    const std::uint32_t g = block_group_[b];
    if (!group_dirty_[g]) {
      group_dirty_[g] = 1;
      dirty_groups_.push_back(g);
    }
    group_worst_[g] |= dirty_worst_[i];
  }
  for (std::uint32_t g : dirty_groups_) {
    refresh_group_worst(g, group_worst_[g]);
    group_worst_[g] = 0;
  }
  dirty_buckets_.clear();
  for (std::uint32_t g : dirty_groups_) {
    group_dirty_[g] = 0;
    const std::uint32_t b = group_bucket_[g];
    if (!bucket_dirty_[b]) {
      bucket_dirty_[b] = 1;
      dirty_buckets_.push_back(b);
    }
  }
  for (std::uint32_t b : dirty_buckets_) {
    bucket_dirty_[b] = 0;
    refresh_part(b);
  }
  refresh_total();
  positions_version_ = model.versions().positions;
  return UpdateStats{shells.size(), false};
}

bool QualityEvaluator::any_failure() const {
  if (total_.failed > 0) return true;
  for (const PartSummary& p : part_summary_)
    if (p.share_status == ElementStatus::kFailure) return true;
  return false;
}

}  // namespace mw::quality
