// One relaxation step of one node (paper, section 4.2), the hot kernel: spring forces, damped
// integration, projection onto the original surface or feature curve; the fold check of the
// steps is in fold_guard.cpp.
// The formulas and the corrections to the printed ones are in docs/relaxation.md; at node n
// with edge neighbours e and diagonal neighbours d:
//   l0 = (sum |e - n| + sum |d - n| / sqrt2) / (#e + #d)
//   F  = sum (e - n)(|e - n| - l0) / |e - n| + sum (d - n)(|d - n| - sqrt2 l0) / |d - n|
// (the paper prints l0 / sqrt2 as the diagonal rest length; its own text and the l0 average
// say the diagonal of a square is sqrt2 times the edge, so sqrt2 l0 is used). That is
// RestLength::kAverage; the default kDirectional replaces l0 per spring by the mean length of
// its parallel edges, anchored to the input and blended with l0 where the input is uniform
// (rest_lengths() below; docs/relaxation.md, "Rest lengths", says why).
//
// Spring arithmetic runs in float on neighbour offsets (a few mm, so ~1e-6 mm absolute),
// four neighbours per SSE operation; positions, steps and projections stay double. The scalar
// twin performs the same IEEE operations in the same order lane by lane, so both give the
// same bits (this file is compiled without FMA contraction for that reason).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <numbers>

#include "core/base/compiler.h"
#include "core/base/cpu_features.h"
#include "core/relax/detail/fold_guard.h"
#include "core/relax/detail/springs.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace mw::relax {

namespace {


constexpr float kSqrt2f = static_cast<float>(std::numbers::sqrt2);
constexpr float kInvSqrt2f = static_cast<float>(1.0 / std::numbers::sqrt2);

// Neighbour offsets of one node in float for the springs (padded with zeros to whole groups
// of kLanes).
struct Local {
  alignas(16) float fx[kMaxRow + kLanes];
  alignas(16) float fy[kMaxRow + kLanes];
  alignas(16) float fz[kMaxRow + kLanes];
  alignas(16) float len[kMaxRow + kLanes];
  alignas(16) float rest[kMaxRow + kLanes];
};

struct Force {
  float x, y, z;
  float min_len;  // shortest spring
};

// True where every spring rests at the paper's l0 (diagonals sqrt2 l0): kAverage, and nodes of
// uniform regions (paper_weight 1, most nodes of a generated part), whose directional lengths
// the blend would replace anyway. The force loops then form l0 per lane and skip rest_lengths().
bool paper_rest_only(RestLength model, float paper_weight) {
  return model == RestLength::kAverage || paper_weight >= 1.0f;
}

// kDirectional's rest lengths of one node's springs (docs/relaxation.md, "Rest lengths"): an
// edge's rest length is the mean current length of its parallel edges, the opposite sides of
// the quads along it; a quad diagonal's is the diagonal of the rectangle with the quad's mean
// side lengths, sqrt(a^2 + b^2). Springs with no quad (triangle edges) keep the paper's l0.
// Shared by both twins (plain scalar code), so both round alike. `rest` gets cnt entries and
// zeros up to the next whole group.
void rest_lengths(const Local& l, std::span<const Fan> fans, std::uint32_t cnt, std::uint32_t ne, float l0,
                  const float* anchor, float anchor_weight, float paper_weight, const float* spring_weight,
                  float* rest) {
  float sum[kMaxRow];
  std::uint8_t num[kMaxRow];
  for (std::uint32_t j = 0; j < cnt; ++j) {
    sum[j] = 0.0f;
    num[j] = 0;
  }
  auto side = [&](std::uint8_t a, std::uint8_t b) {
    const float dx = l.fx[a] - l.fx[b], dy = l.fy[a] - l.fy[b], dz = l.fz[a] - l.fz[b];
    return std::sqrt((dx * dx + dy * dy) + dz * dz);
  };
  for (const Fan& f : fans) {
    if (f.opp == kNoSlot) continue;  // a triangle (or an incomplete fan): no parallel sides
    const float far_next = side(f.opp, f.next), far_prev = side(f.opp, f.prev);
    // Edge node-next is parallel to prev-opp, edge node-prev to next-opp.
    sum[f.next] += far_prev;
    ++num[f.next];
    sum[f.prev] += far_next;
    ++num[f.prev];
    if (f.opp >= ne) {
      const float a = 0.5f * (l.len[f.next] + far_prev), b = 0.5f * (l.len[f.prev] + far_next);
      sum[f.opp] += std::sqrt(a * a + b * b);
      ++num[f.opp];
    }
  }
  for (std::uint32_t j = 0; j < cnt; ++j)
    rest[j] = num[j] > 0 ? sum[j] / static_cast<float>(num[j]) : (j < ne ? 1.0f : kSqrt2f) * l0;
  if (anchor != nullptr)
    for (std::uint32_t j = 0; j < cnt; ++j) rest[j] = rest[j] + anchor_weight * (anchor[j] - rest[j]);
  if (spring_weight != nullptr)
    for (std::uint32_t j = 0; j < cnt; ++j)
      rest[j] = rest[j] + spring_weight[j] * ((j < ne ? 1.0f : kSqrt2f) * l0 - rest[j]);
  else if (paper_weight > 0.0f)
    for (std::uint32_t j = 0; j < cnt; ++j) rest[j] = rest[j] + paper_weight * ((j < ne ? 1.0f : kSqrt2f) * l0 - rest[j]);
  for (std::uint32_t j = cnt; j % kLanes != 0; ++j) rest[j] = 0.0f;
}

// Spring force of the paper's model on the offsets in `l` (cnt springs, the first ne along
// edges). Plain scalar reference: lane l of group g is spring 4g + l; lane sums are combined
// as (s0 + s2) + (s1 + s3), the order of the SSE horizontal sum.
Force spring_force_scalar(Local& l, std::span<const Fan> fans, std::uint32_t cnt, std::uint32_t ne, RestLength model,
                          const float* anchor, float anchor_weight, float paper_weight, const float* spring_weight) {
  const std::uint32_t groups = (cnt + kLanes - 1) / kLanes;
  float sum[kLanes] = {0, 0, 0, 0};
  float min_len = INFINITY;
  for (std::uint32_t g = 0; g < groups; ++g)
    for (std::uint32_t lane = 0; lane < kLanes; ++lane) {
      const std::uint32_t j = g * kLanes + lane;
      const float len = std::sqrt((l.fx[j] * l.fx[j] + l.fy[j] * l.fy[j]) + l.fz[j] * l.fz[j]);
      l.len[j] = len;
      sum[lane] += len * (j < ne ? 1.0f : kInvSqrt2f);
      if (j < cnt) min_len = std::min(min_len, len);
    }
  // Rest length at n (paper, 4.2): the average adjacent spring length, diagonals scaled to
  // edge length by 1/sqrt2.
  const float l0 = ((sum[0] + sum[2]) + (sum[1] + sum[3])) / static_cast<float>(cnt);
  const bool uniform = paper_rest_only(model, paper_weight);
  if (!uniform) rest_lengths(l, fans, cnt, ne, l0, anchor, anchor_weight, paper_weight, spring_weight, l.rest);
  float fx[kLanes] = {0, 0, 0, 0}, fy[kLanes] = {0, 0, 0, 0}, fz[kLanes] = {0, 0, 0, 0};
  for (std::uint32_t g = 0; g < groups; ++g)
    for (std::uint32_t lane = 0; lane < kLanes; ++lane) {
      const std::uint32_t j = g * kLanes + lane;
      const float rest = uniform ? (j < ne ? 1.0f : kSqrt2f) * l0 : l.rest[j];
      const float coef = l.len[j] > 0 ? 1.0f - rest / l.len[j] : 0.0f;  // coincident nodes pull nowhere
      fx[lane] += l.fx[j] * coef;
      fy[lane] += l.fy[j] * coef;
      fz[lane] += l.fz[j] * coef;
    }
  return {(fx[0] + fx[2]) + (fx[1] + fx[3]), (fy[0] + fy[2]) + (fy[1] + fy[3]), (fz[0] + fz[2]) + (fz[1] + fz[3]),
          min_len};
}

#if defined(__SSE2__)
MW_ALWAYS_INLINE float hsum(__m128 a) {
  const __m128 t = _mm_add_ps(a, _mm_movehl_ps(a, a));               // (a0 + a2, a1 + a3, ...)
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 0x55)));  // (a0 + a2) + (a1 + a3)
}
MW_ALWAYS_INLINE float hmin(__m128 a) {
  const __m128 t = _mm_min_ps(a, _mm_movehl_ps(a, a));
  return _mm_cvtss_f32(_mm_min_ss(t, _mm_shuffle_ps(t, t, 0x55)));
}
MW_ALWAYS_INLINE __m128 select(__m128 mask, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }

// Per-lane constants of the group at slot j as one unaligned load instead of lane compares and
// selects: read from kMaxRow - ne + j, the scales are 1 for edges (slots below ne) and 1/sqrt2
// or sqrt2 for diagonals; read from kMaxRow - cnt + j, `valid` is all ones for slots below cnt.
struct LaneTables {
  alignas(16) float inv_scale[2 * kMaxRow + kLanes];  // 1, then 1/sqrt2 (l0's weights)
  alignas(16) float rest_scale[2 * kMaxRow + kLanes];  // 1, then sqrt2 (the paper's rest lengths)
  alignas(16) std::uint32_t valid[2 * kMaxRow + kLanes];
  constexpr LaneTables() : inv_scale(), rest_scale(), valid() {
    for (std::uint32_t t = 0; t < 2 * kMaxRow + kLanes; ++t) {
      inv_scale[t] = t < kMaxRow ? 1.0f : kInvSqrt2f;
      rest_scale[t] = t < kMaxRow ? 1.0f : kSqrt2f;
      valid[t] = t < kMaxRow ? ~0u : 0u;
    }
  }
};
constexpr LaneTables kLaneTables;

// The same arithmetic, four springs per operation (the padding lanes have zero offsets, so
// zero lengths and no force).
MW_ALWAYS_INLINE Force spring_force_simd(Local& l, std::span<const Fan> fans, std::uint32_t cnt, std::uint32_t ne, RestLength model,
                        const float* anchor, float anchor_weight, float paper_weight, const float* spring_weight) {
  const std::uint32_t groups = (cnt + kLanes - 1) / kLanes;
  const float* edge_weight = kLaneTables.inv_scale + (kMaxRow - ne);
  const float* rest_scale = kLaneTables.rest_scale + (kMaxRow - ne);
  const auto* valid_mask = reinterpret_cast<const float*>(kLaneTables.valid + (kMaxRow - cnt));
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 inf = _mm_set1_ps(INFINITY);
  __m128 sum = _mm_setzero_ps(), vmin = inf;
  for (std::uint32_t g = 0; g < groups; ++g) {
    const std::uint32_t j = g * kLanes;
    const __m128 x = _mm_load_ps(l.fx + j), y = _mm_load_ps(l.fy + j), z = _mm_load_ps(l.fz + j);
    const __m128 len = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z)));
    _mm_store_ps(l.len + j, len);
    sum = _mm_add_ps(sum, _mm_mul_ps(len, _mm_loadu_ps(edge_weight + j)));
    vmin = _mm_min_ps(vmin, select(_mm_loadu_ps(valid_mask + j), len, inf));
  }
  const float l0 = hsum(sum) / static_cast<float>(cnt);
  const bool uniform = paper_rest_only(model, paper_weight);
  if (!uniform) rest_lengths(l, fans, cnt, ne, l0, anchor, anchor_weight, paper_weight, spring_weight, l.rest);
  const __m128 zero = _mm_setzero_ps(), vl0 = _mm_set1_ps(l0);
  __m128 fx = zero, fy = zero, fz = zero;
  for (std::uint32_t g = 0; g < groups; ++g) {
    const std::uint32_t j = g * kLanes;
    const __m128 len = _mm_load_ps(l.len + j);
    const __m128 rest = uniform ? _mm_mul_ps(_mm_loadu_ps(rest_scale + j), vl0) : _mm_load_ps(l.rest + j);
    const __m128 coef = _mm_and_ps(_mm_cmpgt_ps(len, zero), _mm_sub_ps(one, _mm_div_ps(rest, len)));
    fx = _mm_add_ps(fx, _mm_mul_ps(_mm_load_ps(l.fx + j), coef));
    fy = _mm_add_ps(fy, _mm_mul_ps(_mm_load_ps(l.fy + j), coef));
    fz = _mm_add_ps(fz, _mm_mul_ps(_mm_load_ps(l.fz + j), coef));
  }
  return {hsum(fx), hsum(fy), hsum(fz), hmin(vmin)};
}
#endif


struct NodeStep {
  double move2 = 0;
};


// What a sweep of node updates reads and writes, as plain pointers and the step's constants,
// formed once per range: the compiler then keeps them in registers instead of reloading the
// vectors' pointers and re-deriving the constants at every node (a double store might alias
// StepParams' doubles). Empty vectors give null pointers.
struct Sweep {
  const std::uint32_t* node;
  const std::uint32_t* row_begin;
  const std::uint32_t* nbr;
  const std::uint8_t* edge_count;
  const std::uint32_t* fan_begin;
  const Fan* fan;
  const features::NodeKind* kind;
  const double *x, *y, *z;
  double *nx, *ny, *nz;
  std::uint32_t* host;
  Guard* guard;
  float* step;
  float* node_step;
  const float* cap;
  const float* rest0;
  const float* paper_weight;
  const float* spring_weight;
  const std::uint32_t* block_begin;
  const std::uint32_t* block_nbr;
  const std::uint32_t* lane_node;
  const float* lane_springs;
  const float* lane_edges;
  const OriginalSurface* os;
  RestLength rest_length;
  float anchor;
  bool dynamic, project;
  double beta, dt2, omega;
};

template <class T>
const T* data_or_null(const std::vector<T>& v) {
  return v.empty() ? nullptr : v.data();
}

Sweep make_sweep(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const StepParams& p) {
  return {.node = sys.node.data(),
          .row_begin = sys.row_begin.data(),
          .nbr = sys.nbr.data(),
          .edge_count = sys.edge_count.data(),
          .fan_begin = sys.fan_begin.data(),
          .fan = sys.fan.data(),
          .kind = sys.kind.data(),
          .x = b.x.data(),
          .y = b.y.data(),
          .z = b.z.data(),
          .nx = b.nx.data(),
          .ny = b.ny.data(),
          .nz = b.nz.data(),
          .host = b.host.data(),
          .guard = b.guard.data(),
          .step = b.step.data(),
          .node_step = b.node_step.data(),
          .cap = data_or_null(b.cap),
          .rest0 = data_or_null(b.rest0),
          .paper_weight = data_or_null(b.paper_weight),
          .spring_weight = data_or_null(b.spring_weight),
          .block_begin = sys.block_begin.data(),
          .block_nbr = sys.block_nbr.data(),
          .lane_node = sys.lane_node.data(),
          .lane_springs = sys.lane_springs.data(),
          .lane_edges = sys.lane_edges.data(),
          .os = &os,
          .rest_length = p.rest_length,
          .anchor = static_cast<float>(p.anchor),
          .dynamic = p.dynamic,
          .project = p.project,
          .beta = 1.0 / (1.0 + p.damping * p.time_step),
          .dt2 = p.time_step * p.time_step,
          .omega = p.omega};
}

#if defined(__SSE2__)
// Float offsets of the row's neighbours four at a time: two neighbours per double pair (the
// same subtraction and rounding as the scalar loop, so the same bits), with the indices read
// as scalars (the compiler's own vectorisation extracts them from a vector, which costs more).
// Returns the first slot it did not fill.
MW_ALWAYS_INLINE std::uint32_t gather_pairs(const std::uint32_t* row, std::uint32_t cnt, const Sweep& s, const Vec3& pos,
                                           Local& l) {
  const __m128d px = _mm_set1_pd(pos.x), py = _mm_set1_pd(pos.y), pz = _mm_set1_pd(pos.z);
  const double *x = s.x, *y = s.y, *z = s.z;
  auto pair = [](const double* a, std::uint32_t q0, std::uint32_t q1, __m128d p) {
    return _mm_cvtpd_ps(_mm_sub_pd(_mm_loadh_pd(_mm_load_sd(a + q0), a + q1), p));
  };
  std::uint32_t j = 0;
  for (; j + kLanes <= cnt; j += kLanes) {
    const std::uint32_t q0 = row[j], q1 = row[j + 1], q2 = row[j + 2], q3 = row[j + 3];
    _mm_store_ps(l.fx + j, _mm_movelh_ps(pair(x, q0, q1, px), pair(x, q2, q3, px)));
    _mm_store_ps(l.fy + j, _mm_movelh_ps(pair(y, q0, q1, py), pair(y, q2, q3, py)));
    _mm_store_ps(l.fz + j, _mm_movelh_ps(pair(z, q0, q1, pz), pair(z, q2, q3, pz)));
  }
  return j;
}
#endif

// 1 / n for the spring counts of a row (the same IEEE division, done once).
struct InverseCounts {
  double v[kMaxRow + 1];
  constexpr InverseCounts() : v() {
    for (std::uint32_t n = 1; n <= kMaxRow; ++n) v[n] = 1.0 / n;
  }
};
constexpr InverseCounts kInverseCounts;

// Part 1 of a node update: the spring force at node k (reads the current positions only).
template <bool kSimd>
MW_ALWAYS_INLINE Force node_force(const Sweep& s, std::uint32_t k) {
  const std::uint32_t i = s.node[k];
  const Vec3 pos{s.x[i], s.y[i], s.z[i]};
  const std::uint32_t r0 = s.row_begin[k], cnt = s.row_begin[k + 1] - r0;
  const std::uint32_t ne = s.edge_count[k];
  Local l;  // deliberately uninitialised: the first cnt entries (and the padding) are written
  std::uint32_t j = 0;
#if defined(__SSE2__)
  if constexpr (kSimd) j = gather_pairs(s.nbr + r0, cnt, s, pos, l);
#endif
  for (; j < cnt; ++j) {
    const std::uint32_t q = s.nbr[r0 + j];
    l.fx[j] = static_cast<float>(s.x[q] - pos.x);
    l.fy[j] = static_cast<float>(s.y[q] - pos.y);
    l.fz[j] = static_cast<float>(s.z[q] - pos.z);
  }
  for (j = cnt; j % kLanes != 0; ++j) l.fx[j] = l.fy[j] = l.fz[j] = 0.0f;
  const std::span<const Fan> fans(s.fan + s.fan_begin[k], s.fan_begin[k + 1] - s.fan_begin[k]);
  const float* anchor = s.rest0 == nullptr ? nullptr : s.rest0 + r0;
  const float pw = s.paper_weight == nullptr ? 0.0f : s.paper_weight[k];
  const float* sw = s.spring_weight == nullptr ? nullptr : s.spring_weight + r0;
#if defined(__SSE2__)
  const Force f = kSimd ? spring_force_simd(l, fans, cnt, ne, s.rest_length, anchor, s.anchor, pw, sw)
                        : spring_force_scalar(l, fans, cnt, ne, s.rest_length, anchor, s.anchor, pw, sw);
#else
  const Force f = spring_force_scalar(l, fans, cnt, ne, s.rest_length, anchor, s.anchor, pw, sw);
#endif
  return f;
}

// The same force with one node per vector lane, for the plain sweep over every node of
// uniform rest lengths (paper_rest_only; the other nodes take node_force). A node's own
// update is a chain of roots and divisions over its row that a per-node loop cannot widen
// past its eight springs, and whose horizontal sums and gathers cost more than the springs;
// eight nodes side by side need neither (bench_relax --floor measures the two layouts).
// Per lane the arithmetic is node_force's with the sums taken slot by slot in row order:
//   l0 = (sum_j |o_j| w_j) / cnt,  w_j = 1 (edge) or 1/sqrt2 (diagonal)
//   F  = sum_j o_j (1 - r_j l0 / |o_j|),  r_j = 1 or sqrt2,  a zero-length spring pulls nowhere
// over the block's slots (padding slots have zero offsets and add zeros). lane_force is the
// plain scalar form of one lane, the reference the vector form must match bit for bit.
MW_ALWAYS_INLINE bool uniform_node(const Sweep& s, std::uint32_t k) {
  return paper_rest_only(s.rest_length, s.paper_weight == nullptr ? 0.0f : s.paper_weight[k]);
}

MW_ALWAYS_INLINE Force lane_force(const Sweep& s, std::uint32_t k) {
  const std::uint32_t g = k / kBlockLanes, t = k % kBlockLanes;
  const std::uint32_t* row = s.block_nbr + s.block_begin[g] + t;
  const std::uint32_t slots = (s.block_begin[g + 1] - s.block_begin[g]) / kBlockLanes;
  const std::uint32_t i = s.lane_node[k];
  const double px = s.x[i], py = s.y[i], pz = s.z[i];
  const float cnt = s.lane_springs[k], ne = s.lane_edges[k];
  float ox[kMaxRow], oy[kMaxRow], oz[kMaxRow], len[kMaxRow];
  float sum = 0.0f, min_len = INFINITY;
  for (std::uint32_t j = 0; j < slots; ++j) {
    const std::uint32_t q = row[j * kBlockLanes];
    ox[j] = static_cast<float>(s.x[q] - px);
    oy[j] = static_cast<float>(s.y[q] - py);
    oz[j] = static_cast<float>(s.z[q] - pz);
    len[j] = std::sqrt((ox[j] * ox[j] + oy[j] * oy[j]) + oz[j] * oz[j]);
    const bool edge = static_cast<float>(j) < ne;
    sum = sum + len[j] * (edge ? 1.0f : kInvSqrt2f);
    if (static_cast<float>(j) < cnt) min_len = std::min(len[j], min_len);
  }
  const float l0 = sum / cnt;
  float fx = 0.0f, fy = 0.0f, fz = 0.0f;
  for (std::uint32_t j = 0; j < slots; ++j) {
    const float rest = (static_cast<float>(j) < ne ? 1.0f : kSqrt2f) * l0;
    const float coef = len[j] > 0.0f ? 1.0f - rest / len[j] : 0.0f;
    fx = fx + ox[j] * coef;
    fy = fy + oy[j] * coef;
    fz = fz + oz[j] * coef;
  }
  return {fx, fy, fz, min_len};
}

#if defined(MW_HAVE_TARGET_AVX)
#define MW_RELAX_HAVE_AVX_BLOCK 1
// One block, eight lanes in AVX (chosen at run time, cpu_has_avx). The offsets are formed in
// double and rounded, as in lane_force; no FMA (the file is compiled without contraction and
// the target is plain AVX), so every lane rounds like lane_force.
struct Double8 {
  __m256d lo, hi;
};
MW_TARGET_AVX_INLINE Double8 gather8(const double* a, const std::uint32_t* q) {
  return {_mm256_setr_pd(a[q[0]], a[q[1]], a[q[2]], a[q[3]]), _mm256_setr_pd(a[q[4]], a[q[5]], a[q[6]], a[q[7]])};
}
// float(q - p) per lane.
MW_TARGET_AVX_INLINE __m256 offset8(const Double8& q, const Double8& p) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(_mm256_sub_pd(q.lo, p.lo))),
                              _mm256_cvtpd_ps(_mm256_sub_pd(q.hi, p.hi)), 1);
}

// mask ? a : b with bitwise operations (GCC turned blendv into per-lane branches here).
MW_TARGET_AVX_INLINE __m256 select8(__m256 mask, __m256 a, __m256 b) {
  return _mm256_or_ps(_mm256_and_ps(mask, a), _mm256_andnot_ps(mask, b));
}

MW_TARGET_AVX void block_force_avx(const Sweep& s, std::uint32_t g, Force* out) {
  const std::uint32_t* row = s.block_nbr + s.block_begin[g];
  const std::uint32_t slots = (s.block_begin[g + 1] - s.block_begin[g]) / kBlockLanes;
  const std::uint32_t* self = s.lane_node + g * kBlockLanes;
  const double *x = s.x, *y = s.y, *z = s.z;
  const Double8 px = gather8(x, self), py = gather8(y, self), pz = gather8(z, self);
  const __m256 cnt = _mm256_loadu_ps(s.lane_springs + g * kBlockLanes);
  const __m256 ne = _mm256_loadu_ps(s.lane_edges + g * kBlockLanes);
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps(), inf = _mm256_set1_ps(INFINITY);
  const __m256 inv_sqrt2 = _mm256_set1_ps(kInvSqrt2f), sqrt2 = _mm256_set1_ps(kSqrt2f);
  alignas(32) float ox[kMaxRow][kBlockLanes], oy[kMaxRow][kBlockLanes], oz[kMaxRow][kBlockLanes], len[kMaxRow][kBlockLanes];
  __m256 sum = zero, vmin = inf;
  for (std::uint32_t j = 0; j < slots; ++j) {
    const std::uint32_t* q = row + j * kBlockLanes;
    const __m256 dx = offset8(gather8(x, q), px), dy = offset8(gather8(y, q), py), dz = offset8(gather8(z, q), pz);
    const __m256 l = _mm256_sqrt_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz)));
    const __m256 jv = _mm256_set1_ps(static_cast<float>(j));
    const __m256 edge = _mm256_cmp_ps(jv, ne, _CMP_LT_OQ);
    sum = _mm256_add_ps(sum, _mm256_mul_ps(l, select8(edge, one, inv_sqrt2)));
    // lane_force's std::min(len, min_len) is min_len < len ? min_len : len, which is
    // _mm256_min_ps(vmin, l) (the same answer for a NaN length too), kept where the slot is valid.
    vmin = select8(_mm256_cmp_ps(jv, cnt, _CMP_LT_OQ), _mm256_min_ps(vmin, l), vmin);
    _mm256_store_ps(ox[j], dx);
    _mm256_store_ps(oy[j], dy);
    _mm256_store_ps(oz[j], dz);
    _mm256_store_ps(len[j], l);
  }
  const __m256 l0 = _mm256_div_ps(sum, cnt);
  __m256 fx = zero, fy = zero, fz = zero;
  for (std::uint32_t j = 0; j < slots; ++j) {
    const __m256 edge = _mm256_cmp_ps(_mm256_set1_ps(static_cast<float>(j)), ne, _CMP_LT_OQ);
    const __m256 rest = _mm256_mul_ps(select8(edge, one, sqrt2), l0);
    const __m256 l = _mm256_load_ps(len[j]);
    const __m256 coef = _mm256_and_ps(_mm256_cmp_ps(l, zero, _CMP_GT_OQ), _mm256_sub_ps(one, _mm256_div_ps(rest, l)));
    fx = _mm256_add_ps(fx, _mm256_mul_ps(_mm256_load_ps(ox[j]), coef));
    fy = _mm256_add_ps(fy, _mm256_mul_ps(_mm256_load_ps(oy[j]), coef));
    fz = _mm256_add_ps(fz, _mm256_mul_ps(_mm256_load_ps(oz[j]), coef));
  }
  alignas(32) float rx[kBlockLanes], ry[kBlockLanes], rz[kBlockLanes], rm[kBlockLanes];
  _mm256_store_ps(rx, fx);
  _mm256_store_ps(ry, fy);
  _mm256_store_ps(rz, fz);
  _mm256_store_ps(rm, vmin);
  for (std::uint32_t t = 0; t < kBlockLanes; ++t) out[t] = {rx[t], ry[t], rz[t], rm[t]};
}
#endif

// Forces of the nodes [g * kBlockLanes, end) of block g in the plain sweep: eight lanes at once
// where the CPU has AVX (the same bits as lane_force), node_force for non-uniform nodes.
MW_ALWAYS_INLINE void block_forces(const Sweep& s, std::uint32_t g, std::uint32_t end, bool avx, Force* out) {
  const std::uint32_t k0 = g * kBlockLanes;
  unsigned uniform = 0;  // bit t: lane t has uniform rest lengths
  for (std::uint32_t k = k0; k < end; ++k) uniform |= (uniform_node(s, k) ? 1u : 0u) << (k - k0);
#if defined(MW_RELAX_HAVE_AVX_BLOCK)
  if (avx && uniform != 0) {
    block_force_avx(s, g, out);
    for (std::uint32_t k = k0; k < end; ++k)
      if (!(uniform >> (k - k0) & 1u)) out[k - k0] = node_force<true>(s, k);
    return;
  }
#else
  (void)avx;
#endif
  for (std::uint32_t k = k0; k < end; ++k) out[k - k0] = uniform >> (k - k0) & 1u ? lane_force(s, k) : node_force<true>(s, k);
}

// Part 2: integration, projection, move cap and the stores of node k's step under force f.
MW_ALWAYS_INLINE NodeStep node_move(const Sweep& s, std::uint32_t k, const Force& f) {
  const std::uint32_t i = s.node[k];
  const Vec3 pos{s.x[i], s.y[i], s.z[i]};
  const std::uint32_t cnt = s.row_begin[k + 1] - s.row_begin[k];
  // Unit spring constant; each node's mass is its spring count (mass scaling: the stable step
  // does not depend on the valence, docs/relaxation.md).
  const double inv_mass = kInverseCounts.v[cnt];
  const Vec3 accel{f.x * inv_mass, f.y * inv_mass, f.z * inv_mass};
  Vec3 target;
  if (s.dynamic) {
    // Semi-implicit Euler with implicit damping, v' = (v + dt a) / (1 + gamma dt), x' = x + dt v',
    // written with v dt = x - x_prev: x' = x + beta ((x - x_prev) + dt^2 a).
    const Vec3 prev{s.nx[i], s.ny[i], s.nz[i]};
    target = pos + ((pos - prev) + accel * s.dt2) * s.beta;
  } else {
    target = pos + accel * s.omega;
  }
  std::uint32_t host = s.host[k];
  const bool line = s.kind[k] == features::NodeKind::kLine;
  auto project = [&](const Vec3& t) MW_ALWAYS_INLINE_LAMBDA { return line ? project_to_curve(*s.os, host, t) : project_to_surface(*s.os, host, t); };
  if (s.project) target = project(target);
  if (s.cap != nullptr) {
    // Move cap (RelaxParams::move_cap): back onto the sphere of the cap around the original
    // position, then onto the surface again (which moves it by far less than the cap).
    const Vec3 o = s.os->origin(i);
    const Vec3 d = target - o;
    const double d2 = norm2(d), cap = s.cap[k];
    if (d2 > cap * cap) {
      target = o + d * (cap / std::sqrt(d2));
      if (s.project) target = project(target);
    }
  }
  Vec3 delta = target - pos;
  // Fold safety is checked once every node has moved (verify_folds); here the step is only
  // recorded, with the shortest spring for the guard's bound.
  const double move = norm(delta);
  Guard g = s.guard[k];
  g.edge = std::min(g.edge, f.min_len * 0.999f);
  s.nx[i] = pos.x + delta.x;
  s.ny[i] = pos.y + delta.y;
  s.nz[i] = pos.z + delta.z;
  s.host[k] = host;
  s.guard[k] = g;
  s.step[k] = static_cast<float>(move);
  s.node_step[i] = static_cast<float>(move);
  return {move * move};
}


// Resting nodes (springs.h): true when node k takes no step now. A node coming to rest drops
// its velocity here (its next position is its current one) and will be checked in full when
// it moves again (its guard stopped following its neighbours' moves).
MW_ALWAYS_INLINE bool skip_resting(const SpringSystem& sys, Buffers& b, std::uint32_t k) {
  if (b.rest.empty() || b.rest[k] >= kMoving) return false;
  if (b.rest[k] == kComingToRest) {
    stay(sys, b, k);
    b.guard[k] = Guard{};
    b.rest[k] = kResting;
  }
  return true;
}


struct Acc {
  double max_move2 = 0;
  std::uint64_t prevented = 0;
  std::uint64_t updates = 0;
  void add(const NodeStep& s) {
    max_move2 = std::max(max_move2, s.move2);
    ++updates;
  }
  void join(const Acc& o) {
    max_move2 = std::max(max_move2, o.max_move2);  // max and integer sums: order-independent

    prevented += o.prevented;
    updates += o.updates;
  }
  StepTotals totals() const { return {std::sqrt(max_move2), prevented, updates, 0}; }
};


// Largest step of the visited nodes after steps were taken back.
double max_step(const Buffers& b, std::span<const std::uint32_t> list, std::size_t n) {
  float m = 0;
  for (std::size_t t = 0; t < n; ++t) m = std::max(m, b.step[list.empty() ? t : list[t]]);
  return m;
}

}  // namespace

std::vector<float> directional_rest_lengths(const SpringSystem& sys, std::span<const double> x, std::span<const double> y,
                                            std::span<const double> z) {
  std::vector<float> out(sys.nbr.size(), 0.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sys.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::uint32_t i = sys.node[k];
      const std::uint32_t r0 = sys.row_begin[k], cnt = sys.row_begin[k + 1] - r0;
      Local l;
      for (std::uint32_t j = 0; j < cnt; ++j) {
        const std::uint32_t q = sys.nbr[r0 + j];
        l.fx[j] = static_cast<float>(x[q] - x[i]);
        l.fy[j] = static_cast<float>(y[q] - y[i]);
        l.fz[j] = static_cast<float>(z[q] - z[i]);
      }
      for (std::uint32_t j = cnt; j % kLanes != 0; ++j) l.fx[j] = l.fy[j] = l.fz[j] = 0.0f;
      const std::span<const Fan> fans(sys.fan.data() + sys.fan_begin[k], sys.fan_begin[k + 1] - sys.fan_begin[k]);
      spring_force_scalar(l, fans, cnt, sys.edge_count[k], RestLength::kDirectional, nullptr, 0.0f, 0.0f, nullptr);
      std::copy(l.rest, l.rest + cnt, out.begin() + r0);
    }
  });
  return out;
}

namespace {

// The node updates of positions [begin, end) of the sweep (spring_step's parallel body).
// Nodes per batch of update_range: the forces of a batch first, then their moves. Each part is
// a dependent chain (roots and divisions, then the integration and projection) short enough
// for the out-of-order window to overlap consecutive nodes; one node's whole update is not.
constexpr std::size_t kBatch = 8;

MW_KERNEL_CLONES Acc update_range(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const StepParams& p,
                                 std::span<const std::uint32_t> list, std::size_t begin, std::size_t end, Acc a) {
  const Sweep s = make_sweep(sys, os, b, p);
  std::uint32_t nodes[kBatch];
  Force forces[kBatch];
  for (std::size_t t = begin; t < end;) {
    std::size_t m = 0;
    for (; m < kBatch && t < end; ++t) {
      const std::uint32_t k = list.empty() ? static_cast<std::uint32_t>(t) : list[t];
      if (!skip_resting(sys, b, k)) nodes[m++] = k;
    }
    for (std::size_t j = 0; j < m; ++j) forces[j] = node_force<true>(s, nodes[j]);
    for (std::size_t j = 0; j < m; ++j) a.add(node_move(s, nodes[j], forces[j]));
  }
  return a;
}

#if defined(MW_RELAX_HAVE_AVX_BLOCK)
// node_move for four lanes of a block at once (AVX doubles): the dynamic step of surface nodes
// whose target stays within its host's reach and within the move cap, the usual case. The
// arithmetic is node_move's, operation for operation (no FMA), so a lane gets the same bits;
// lanes that need more (a line node, a host walk, the cap's pull-back) are marked in `other`
// and left to node_move, and nothing is stored for them here.
struct MoveLanes {
  double move2[4];
  bool other[4];
};

MW_TARGET_AVX_INLINE __m256d gather4(const double* a, const std::uint32_t* q) {
  return _mm256_setr_pd(a[q[0]], a[q[1]], a[q[2]], a[q[3]]);
}
// The float field at byte offset `at` of four SurfaceFrames, widened to double.
MW_TARGET_AVX_INLINE __m256d frame_field(const SurfaceFrame* f, const std::uint32_t* h,
                                                                          std::size_t at) {
  auto get = [&](std::uint32_t q) MW_ALWAYS_INLINE_LAMBDA {
    float v;
    std::memcpy(&v, reinterpret_cast<const char*>(f + q) + at, sizeof v);
    return v;
  };
  return _mm256_cvtps_pd(_mm_setr_ps(get(h[0]), get(h[1]), get(h[2]), get(h[3])));
}

MW_TARGET_AVX_INLINE __m256d dot4x3(__m256d a0, __m256d a1, __m256d a2, __m256d b0, __m256d b1, __m256d b2) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a0, b0), _mm256_mul_pd(a1, b1)), _mm256_mul_pd(a2, b2));
}
// p + ((p - q) + a dt^2) beta: node_move's dynamic step, q the previous position.
MW_TARGET_AVX_INLINE __m256d integrate4(__m256d p, __m256d q, __m256d a, __m256d dt2, __m256d beta) {
  return _mm256_add_pd(p, _mm256_mul_pd(_mm256_add_pd(_mm256_sub_pd(p, q), _mm256_mul_pd(a, dt2)), beta));
}
// o + t u + b v + n w, left to right (project_to_surface's point).
MW_TARGET_AVX_INLINE __m256d patch_point4(__m256d o, __m256d t, __m256d b, __m256d n, __m256d u, __m256d v, __m256d w) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(o, _mm256_mul_pd(t, u)), _mm256_mul_pd(b, v)), _mm256_mul_pd(n, w));
}

MW_TARGET_AVX MoveLanes move_lanes_avx(const Sweep& s, std::uint32_t k0, const Force* f) {
  MoveLanes out{};
  const std::uint32_t* i = s.lane_node + k0;
  const std::uint32_t* h = s.host + k0;
  const OriginalSurface& os = *s.os;
  const SurfaceFrame* fr = os.frame.data();
  const __m256d px = gather4(s.x, i), py = gather4(s.y, i), pz = gather4(s.z, i);
  const __m256d qx = gather4(s.nx, i), qy = gather4(s.ny, i), qz = gather4(s.nz, i);
  // Rows are never empty (build_spring_system leaves such nodes out): no 1/0 here.
  const __m256d inv_mass = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_cvtps_pd(_mm_loadu_ps(s.lane_springs + k0)));
  const __m256d ax = _mm256_mul_pd(_mm256_setr_pd(f[0].x, f[1].x, f[2].x, f[3].x), inv_mass);
  const __m256d ay = _mm256_mul_pd(_mm256_setr_pd(f[0].y, f[1].y, f[2].y, f[3].y), inv_mass);
  const __m256d az = _mm256_mul_pd(_mm256_setr_pd(f[0].z, f[1].z, f[2].z, f[3].z), inv_mass);
  const __m256d dt2 = _mm256_set1_pd(s.dt2), beta = _mm256_set1_pd(s.beta);
  const __m256d tx = integrate4(px, qx, ax, dt2, beta), ty = integrate4(py, qy, ay, dt2, beta),
                tz = integrate4(pz, qz, az, dt2, beta);
  // The host's patch (project_to_surface without a walk).
  const __m256d ox = _mm256_setr_pd(fr[h[0]].o[0], fr[h[1]].o[0], fr[h[2]].o[0], fr[h[3]].o[0]);
  const __m256d oy = _mm256_setr_pd(fr[h[0]].o[1], fr[h[1]].o[1], fr[h[2]].o[1], fr[h[3]].o[1]);
  const __m256d oz = _mm256_setr_pd(fr[h[0]].o[2], fr[h[1]].o[2], fr[h[2]].o[2], fr[h[3]].o[2]);
  const __m256d dx = _mm256_sub_pd(tx, ox), dy = _mm256_sub_pd(ty, oy), dz = _mm256_sub_pd(tz, oz);
  const __m256d best = dot4x3(dx, dy, dz, dx, dy, dz);
  const __m256d reach2 = frame_field(fr, h, offsetof(SurfaceFrame, reach2));
  __m256d fast = _mm256_cmp_pd(best, reach2, _CMP_LE_OQ);
  const __m256d nx = frame_field(fr, h, offsetof(SurfaceFrame, n)), ny = frame_field(fr, h, offsetof(SurfaceFrame, n) + 4),
                nz = frame_field(fr, h, offsetof(SurfaceFrame, n) + 8);
  const __m256d ux = frame_field(fr, h, offsetof(SurfaceFrame, t)), uy = frame_field(fr, h, offsetof(SurfaceFrame, t) + 4),
                uz = frame_field(fr, h, offsetof(SurfaceFrame, t) + 8);
  const __m256d c0 = frame_field(fr, h, offsetof(SurfaceFrame, c)), c1 = frame_field(fr, h, offsetof(SurfaceFrame, c) + 4),
                c2 = frame_field(fr, h, offsetof(SurfaceFrame, c) + 8);
  // b = n x t
  const __m256d bx = _mm256_sub_pd(_mm256_mul_pd(ny, uz), _mm256_mul_pd(nz, uy));
  const __m256d by = _mm256_sub_pd(_mm256_mul_pd(nz, ux), _mm256_mul_pd(nx, uz));
  const __m256d bz = _mm256_sub_pd(_mm256_mul_pd(nx, uy), _mm256_mul_pd(ny, ux));
  const __m256d u = dot4x3(dx, dy, dz, ux, uy, uz), v = dot4x3(dx, dy, dz, bx, by, bz);
  const __m256d w = _mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(c0, u), _mm256_mul_pd(c1, v)), u),
                                  _mm256_mul_pd(_mm256_mul_pd(c2, v), v));
  const __m256d sx = patch_point4(ox, ux, bx, nx, u, v, w), sy = patch_point4(oy, uy, by, ny, u, v, w),
                sz = patch_point4(oz, uz, bz, nz, u, v, w);
  if (s.cap != nullptr) {
    const __m256d ex = _mm256_sub_pd(sx, gather4(os.x.data(), i)), ey = _mm256_sub_pd(sy, gather4(os.y.data(), i)),
                  ez = _mm256_sub_pd(sz, gather4(os.z.data(), i));
    const __m256d d2 = dot4x3(ex, ey, ez, ex, ey, ez);
    const __m256d cap = _mm256_cvtps_pd(_mm_loadu_ps(s.cap + k0));
    fast = _mm256_and_pd(fast, _mm256_cmp_pd(d2, _mm256_mul_pd(cap, cap), _CMP_LE_OQ));
  }
  const __m256d mx = _mm256_sub_pd(sx, px), my = _mm256_sub_pd(sy, py), mz = _mm256_sub_pd(sz, pz);
  const __m256d m2 = dot4x3(mx, my, mz, mx, my, mz);
  const __m256d move = _mm256_sqrt_pd(m2);
  alignas(32) double nxs[4], nys[4], nzs[4], moves[4], m2s[4];
  _mm256_store_pd(nxs, _mm256_add_pd(px, mx));
  _mm256_store_pd(nys, _mm256_add_pd(py, my));
  _mm256_store_pd(nzs, _mm256_add_pd(pz, mz));
  _mm256_store_pd(moves, move);
  _mm256_store_pd(m2s, _mm256_mul_pd(move, move));
  const int fast_mask = _mm256_movemask_pd(fast);
  for (std::uint32_t t = 0; t < 4; ++t) {
    const std::uint32_t k = k0 + t;
    out.other[t] = !(fast_mask >> t & 1) || s.kind[k] == features::NodeKind::kLine;
    if (out.other[t]) continue;
    const std::uint32_t node = i[t];
    s.nx[node] = nxs[t];
    s.ny[node] = nys[t];
    s.nz[node] = nzs[t];
    Guard& g = s.guard[k];
    g.edge = std::min(g.edge, f[t].min_len * 0.999f);
    s.step[k] = static_cast<float>(moves[t]);
    s.node_step[node] = static_cast<float>(moves[t]);
    out.move2[t] = m2s[t];
  }
  return out;
}
#endif

// The moves of block g's nodes [k0, k1) under their forces: four lanes at a time where the
// CPU has AVX (move_lanes_avx), node_move for the lanes it leaves and for the rest.
// Returns the block's largest squared move (every node of the block is updated). The caller
// keeps its totals in registers: accumulated through Acc in memory, every update waited for
// the last one's store (store forwarding).
MW_ALWAYS_INLINE double block_moves(const Sweep& s, std::uint32_t k0, std::uint32_t k1, bool avx, const Force* f) {
  double max2 = 0;
  std::uint32_t k = k0;
#if defined(MW_RELAX_HAVE_AVX_BLOCK)
  if (avx && s.dynamic && s.project)
    for (; k + 4 <= k1; k += 4) {
      const MoveLanes m = move_lanes_avx(s, k, f + (k - k0));
      for (std::uint32_t t = 0; t < 4; ++t)
        max2 = std::max(max2, m.other[t] ? node_move(s, k + t, f[k - k0 + t]).move2 : m.move2[t]);
    }
#else
  (void)avx;
#endif
  for (; k < k1; ++k) max2 = std::max(max2, node_move(s, k, f[k - k0]).move2);
  return max2;
}

// The plain sweep (every active node, none resting) over blocks [begin, end): the forces of a
// block with one node per lane (block_forces), then the block's moves.
MW_KERNEL_CLONES Acc update_blocks(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const StepParams& p,
                                  std::size_t begin, std::size_t end, bool avx, Acc a) {
  const Sweep s = make_sweep(sys, os, b, p);
  const auto n = static_cast<std::uint32_t>(sys.size());
  Force forces[kBlockLanes];
  double max2 = a.max_move2;
  std::uint64_t updates = a.updates;
  for (std::size_t g = begin; g < end; ++g) {
    const auto k0 = static_cast<std::uint32_t>(g * kBlockLanes);
    const std::uint32_t k1 = std::min(n, k0 + kBlockLanes);
    block_forces(s, static_cast<std::uint32_t>(g), k1, avx, forces);
    max2 = std::max(max2, block_moves(s, k0, k1, avx, forces));
    updates += k1 - k0;
  }
  a.max_move2 = max2;
  a.updates = updates;
  return a;
}


}  // namespace

StepTotals spring_step(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const StepParams& p,
                       std::span<const std::uint32_t> list) {
  const std::size_t n = list.empty() ? sys.size() : list.size();
  auto join = [](Acc a, const Acc& o) {
    a.join(o);
    return a;
  };
  const bool avx = cpu_has_avx();
  const Acc acc =
      plain_sweep(b, list)
          ? tbb::parallel_reduce(
                tbb::blocked_range<std::size_t>(0, sys.blocks(), 128), Acc{},
                [&](const tbb::blocked_range<std::size_t>& r, Acc a) { return update_blocks(sys, os, b, p, r.begin(), r.end(), avx, a); },
                join)
          : tbb::parallel_reduce(
                tbb::blocked_range<std::size_t>(0, n, 1024), Acc{},
                [&](const tbb::blocked_range<std::size_t>& r, Acc a) { return update_range(sys, os, b, p, list, r.begin(), r.end(), a); },
                join);
  StepTotals t = acc.totals();
  t.prevented = verify_folds(sys, b, p, list, true, t.full_checks);
  if (t.prevented > 0) t.max_move = max_step(b, list, n);
  return t;
}

StepTotals spring_step_scalar(const SpringSystem& sys, const OriginalSurface& os, Buffers& b, const StepParams& p,
                              std::span<const std::uint32_t> list) {
  Acc acc;
  const std::size_t n = list.empty() ? sys.size() : list.size();
  const Sweep s = make_sweep(sys, os, b, p);
  const bool plain = plain_sweep(b, list);
  for (std::size_t t = 0; t < n; ++t) {
    const std::uint32_t k = list.empty() ? static_cast<std::uint32_t>(t) : list[t];
    if (skip_resting(sys, b, k)) continue;
    acc.add(node_move(s, k, plain && uniform_node(s, k) ? lane_force(s, k) : node_force<false>(s, k)));
  }
  StepTotals t = acc.totals();
  t.prevented = verify_folds(sys, b, p, list, false, t.full_checks);
  if (t.prevented > 0) t.max_move = max_step(b, list, n);
  return t;
}

std::size_t update_rest(const SpringSystem& sys, Buffers& b, double rest_tolerance) {
  if (b.rest.empty()) return sys.size();
  const std::size_t n = sys.size();
  const auto tol = static_cast<float>(rest_tolerance);
  // Pass 1: a node that moved far enough keeps itself and its row moving. Several nodes may
  // wake one neighbour; all store the same 1.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      if (b.rest[k] < kMoving || !(b.step[k] >= tol)) continue;
      std::atomic_ref<std::uint8_t>(b.wake[k]).store(1, std::memory_order_relaxed);
      for (std::uint32_t q = sys.row_begin[k]; q < sys.row_begin[k + 1]; ++q) {
        const std::uint32_t j = sys.active_of[sys.nbr[q]];
        if (j != kNoIndex) std::atomic_ref<std::uint8_t>(b.wake[j]).store(1, std::memory_order_relaxed);
      }
    }
  });
  // Pass 2: the new states (integer sum: order-independent).
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 4096), std::size_t{0},
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t moving) {
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
          if (b.wake[k]) {
            b.wake[k] = 0;
            b.rest[k] = kMoving;
            ++moving;
          } else if (b.rest[k] >= kMoving) {
            const int quiet = b.rest[k] - kMoving + 1;
            b.rest[k] = quiet >= kQuietSteps ? std::uint8_t{kComingToRest} : static_cast<std::uint8_t>(kMoving + quiet);
            moving += quiet >= kQuietSteps ? 0 : 1;
          }
        }
        return moving;
      },
      std::plus<>());
}

}  // namespace mw::relax
