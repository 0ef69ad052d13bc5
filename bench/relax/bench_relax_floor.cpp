// bench_relax_floor: what one Jacobi iteration of the paper's spring model can cost at best on
// this machine. It times bare sweeps on an ideal quad grid (every interior node has 4 edge and
// 4 diagonal springs, nodes numbered row by row), with none of what the real step adds: no
// projection onto the surface or the feature curves, no move cap, no fold safety, no feature
// or rest-length variety. Each sweep reads the current and previous positions and writes the
// next ones, like relax's step.
//
//   stream          read x, y, z and the previous x, y, z, write the next (double): the node
//                   arrays' memory traffic alone
//   laplacian f32   mean of the 8 neighbours in float: the simplest smoother's gather
//   springs/node    the paper's forces per node, its springs in 4-wide SSE groups, offsets
//                   formed in double (the layout of relax's kernel before 2026-12-13)
//   springs/lanes   the same forces with one node per AVX lane, double gather (relax's layout now)
//   springs/lanes f32  the same with float positions (what a float state would allow)
//
// usage: bench_relax_floor [--sizes 10000,100000,1000000] [--threads 2] [--runs 15]
// Elements per size are approximate (a square grid). Prints ms per iteration (best of the runs)
// and ns of one core per node.
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "core/base/cpu_features.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define FLOOR_X86 1
#endif

namespace {

constexpr int kSlots = 8;  // 4 edge springs, then 4 diagonal springs

struct Grid {
  int w = 0, h = 0;
  std::vector<std::uint32_t> interior;  // interior node numbers, ascending
  std::vector<std::uint32_t> row;       // per interior node kSlots neighbours (node-major)
  std::vector<std::uint32_t> lanes;     // per block of 8 interior nodes: slot-major neighbours
  std::vector<double> x, y, z, px, py, pz, nx, ny, nz;
  std::vector<float> fx, fy, fz, fpx, fpy, fpz, fnx, fny, fnz;
};

Grid make_grid(long elements) {
  Grid g;
  g.w = g.h = static_cast<int>(std::sqrt(static_cast<double>(elements))) + 1;
  const std::size_t n = static_cast<std::size_t>(g.w) * g.h;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-1.5, 1.5);  // 0.3 of the 5 mm edge
  g.x.resize(n);
  g.y.resize(n);
  g.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    g.x[i] = 1000.0 + 5.0 * static_cast<double>(i % g.w) + noise(rng);
    g.y[i] = 2000.0 + 5.0 * static_cast<double>(i / g.w) + noise(rng);
    g.z[i] = 300.0 + 0.01 * noise(rng);
  }
  g.px = g.nx = g.x;
  g.py = g.ny = g.y;
  g.pz = g.nz = g.z;
  for (std::size_t i = 0; i < n; ++i) {
    g.fx.push_back(static_cast<float>(g.x[i] - 1000.0));
    g.fy.push_back(static_cast<float>(g.y[i] - 2000.0));
    g.fz.push_back(static_cast<float>(g.z[i] - 300.0));
  }
  g.fpx = g.fnx = g.fx;
  g.fpy = g.fny = g.fy;
  g.fpz = g.fnz = g.fz;
  const auto w = static_cast<std::uint32_t>(g.w);
  for (int j = 1; j + 1 < g.h; ++j)
    for (int i = 1; i + 1 < g.w; ++i) {
      const auto q = static_cast<std::uint32_t>(j * g.w + i);
      g.interior.push_back(q);
      for (std::uint32_t r : {q - 1, q + 1, q - w, q + w, q - w - 1, q - w + 1, q + w - 1, q + w + 1}) g.row.push_back(r);
    }
  const std::size_t m = g.interior.size() / 8 * 8;  // whole blocks only
  g.interior.resize(m);
  g.row.resize(m * kSlots);
  g.lanes.resize(m * kSlots);
  for (std::size_t b = 0; b < m / 8; ++b)
    for (int t = 0; t < 8; ++t)
      for (int s = 0; s < kSlots; ++s) g.lanes[b * 64 + s * 8 + t] = g.row[(b * 8 + t) * kSlots + s];
  return g;
}

constexpr double kBeta = 1.0 / (1.0 + 0.2 * 1.3);

void sweep_stream(Grid& g, std::size_t b, std::size_t e) {
  for (std::size_t t = b; t < e; ++t) {
    const std::uint32_t i = g.interior[t];
    g.nx[i] = g.x[i] + (g.x[i] - g.px[i]) * kBeta;
    g.ny[i] = g.y[i] + (g.y[i] - g.py[i]) * kBeta;
    g.nz[i] = g.z[i] + (g.z[i] - g.pz[i]) * kBeta;
  }
}

void sweep_laplacian(Grid& g, std::size_t b, std::size_t e) {
  for (std::size_t t = b; t < e; ++t) {
    const std::uint32_t* r = g.row.data() + t * kSlots;
    float sx = 0, sy = 0, sz = 0;
    for (int s = 0; s < kSlots; ++s) {
      sx += g.fx[r[s]];
      sy += g.fy[r[s]];
      sz += g.fz[r[s]];
    }
    const std::uint32_t i = g.interior[t];
    g.fnx[i] = sx * 0.125f;
    g.fny[i] = sy * 0.125f;
    g.fnz[i] = sz * 0.125f;
  }
}

#if defined(FLOOR_X86)
constexpr float kInvSqrt2 = 0.70710678f, kSqrt2 = 1.41421356f;
constexpr double kDt2 = 1.3 * 1.3;

// Both spring sweeps are compiled for AVX (relax's per-node kernel ran as its x86-64-v3
// clone, so the comparison is of layouts, not of instruction sets).
__attribute__((target("avx"), always_inline)) inline float hsum4(__m128 a) {
  const __m128 t = _mm_add_ps(a, _mm_movehl_ps(a, a));
  return _mm_cvtss_f32(_mm_add_ss(t, _mm_shuffle_ps(t, t, 0x55)));
}

// One node at a time: its 8 offsets in two 4-wide groups (relax's layout before the lanes).
__attribute__((target("avx"))) void sweep_springs_node(Grid& g, std::size_t b, std::size_t e) {
  const __m128 one = _mm_set1_ps(1.0f), w_diag = _mm_set1_ps(kInvSqrt2);
  for (std::size_t t = b; t < e; ++t) {
    const std::uint32_t i = g.interior[t];
    const std::uint32_t* r = g.row.data() + t * kSlots;
    alignas(16) float ox[kSlots], oy[kSlots], oz[kSlots];
    for (int s = 0; s < kSlots; ++s) {
      ox[s] = static_cast<float>(g.x[r[s]] - g.x[i]);
      oy[s] = static_cast<float>(g.y[r[s]] - g.y[i]);
      oz[s] = static_cast<float>(g.z[r[s]] - g.z[i]);
    }
    __m128 len[2];
    for (int h = 0; h < 2; ++h) {
      const __m128 x = _mm_load_ps(ox + 4 * h), y = _mm_load_ps(oy + 4 * h), z = _mm_load_ps(oz + 4 * h);
      len[h] = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z)));
    }
    const float l0 = hsum4(_mm_add_ps(len[0], _mm_mul_ps(len[1], w_diag))) * (1.0f / kSlots);
    const __m128 rest[2] = {_mm_set1_ps(l0), _mm_set1_ps(l0 * kSqrt2)};
    __m128 f[3] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
    for (int h = 0; h < 2; ++h) {
      const __m128 c = _mm_sub_ps(one, _mm_div_ps(rest[h], len[h]));
      f[0] = _mm_add_ps(f[0], _mm_mul_ps(_mm_load_ps(ox + 4 * h), c));
      f[1] = _mm_add_ps(f[1], _mm_mul_ps(_mm_load_ps(oy + 4 * h), c));
      f[2] = _mm_add_ps(f[2], _mm_mul_ps(_mm_load_ps(oz + 4 * h), c));
    }
    const double k = kDt2 / kSlots;
    g.nx[i] = g.x[i] + ((g.x[i] - g.px[i]) + hsum4(f[0]) * k) * kBeta;
    g.ny[i] = g.y[i] + ((g.y[i] - g.py[i]) + hsum4(f[1]) * k) * kBeta;
    g.nz[i] = g.z[i] + ((g.z[i] - g.pz[i]) + hsum4(f[2]) * k) * kBeta;
  }
}

__attribute__((target("avx"), always_inline)) inline __m256 offsets8(const double* a, const std::uint32_t* q, __m256d lo, __m256d hi) {
  const __m256d l = _mm256_setr_pd(a[q[0]], a[q[1]], a[q[2]], a[q[3]]), h = _mm256_setr_pd(a[q[4]], a[q[5]], a[q[6]], a[q[7]]);
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(_mm256_sub_pd(l, lo))), _mm256_cvtpd_ps(_mm256_sub_pd(h, hi)), 1);
}
__attribute__((target("avx"), always_inline)) inline __m256 load8(const float* a, const std::uint32_t* q) {
  return _mm256_setr_ps(a[q[0]], a[q[1]], a[q[2]], a[q[3]], a[q[4]], a[q[5]], a[q[6]], a[q[7]]);
}

// Eight nodes side by side, one per lane, over blocks [b, e); kFloat: float positions.
template <bool kFloat>
__attribute__((target("avx"))) void sweep_springs_lanes(Grid& g, std::size_t b, std::size_t e) {
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  for (std::size_t blk = b; blk < e; ++blk) {
    const std::uint32_t* self = g.interior.data() + blk * 8;
    const std::uint32_t* lanes = g.lanes.data() + blk * 64;
    __m256d p[6];
    __m256 pf[3];
    if constexpr (kFloat) {
      pf[0] = load8(g.fx.data(), self);
      pf[1] = load8(g.fy.data(), self);
      pf[2] = load8(g.fz.data(), self);
    } else {
      const double* c[3] = {g.x.data(), g.y.data(), g.z.data()};
      for (int d = 0; d < 3; ++d) {
        p[2 * d] = _mm256_setr_pd(c[d][self[0]], c[d][self[1]], c[d][self[2]], c[d][self[3]]);
        p[2 * d + 1] = _mm256_setr_pd(c[d][self[4]], c[d][self[5]], c[d][self[6]], c[d][self[7]]);
      }
    }
    __m256 ox[kSlots], oy[kSlots], oz[kSlots], len[kSlots];
    __m256 sum = zero;
    for (int s = 0; s < kSlots; ++s) {
      const std::uint32_t* q = lanes + s * 8;
      if constexpr (kFloat) {
        ox[s] = _mm256_sub_ps(load8(g.fx.data(), q), pf[0]);
        oy[s] = _mm256_sub_ps(load8(g.fy.data(), q), pf[1]);
        oz[s] = _mm256_sub_ps(load8(g.fz.data(), q), pf[2]);
      } else {
        ox[s] = offsets8(g.x.data(), q, p[0], p[1]);
        oy[s] = offsets8(g.y.data(), q, p[2], p[3]);
        oz[s] = offsets8(g.z.data(), q, p[4], p[5]);
      }
      len[s] = _mm256_sqrt_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ox[s], ox[s]), _mm256_mul_ps(oy[s], oy[s])),
                                            _mm256_mul_ps(oz[s], oz[s])));
      sum = _mm256_add_ps(sum, _mm256_mul_ps(len[s], _mm256_set1_ps(s < 4 ? 1.0f : kInvSqrt2)));
    }
    const __m256 l0 = _mm256_mul_ps(sum, _mm256_set1_ps(1.0f / kSlots));
    __m256 fx = zero, fy = zero, fz = zero;
    for (int s = 0; s < kSlots; ++s) {
      const __m256 rest = _mm256_mul_ps(l0, _mm256_set1_ps(s < 4 ? 1.0f : kSqrt2));
      const __m256 c = _mm256_sub_ps(one, _mm256_div_ps(rest, len[s]));
      fx = _mm256_add_ps(fx, _mm256_mul_ps(ox[s], c));
      fy = _mm256_add_ps(fy, _mm256_mul_ps(oy[s], c));
      fz = _mm256_add_ps(fz, _mm256_mul_ps(oz[s], c));
    }
    alignas(32) float f[3][8];
    _mm256_store_ps(f[0], fx);
    _mm256_store_ps(f[1], fy);
    _mm256_store_ps(f[2], fz);
    const double k = kDt2 / kSlots;
    for (int t = 0; t < 8; ++t) {
      const std::uint32_t i = self[t];
      if constexpr (kFloat) {
        const auto kf = static_cast<float>(k), bf = static_cast<float>(kBeta);
        g.fnx[i] = g.fx[i] + ((g.fx[i] - g.fpx[i]) + f[0][t] * kf) * bf;
        g.fny[i] = g.fy[i] + ((g.fy[i] - g.fpy[i]) + f[1][t] * kf) * bf;
        g.fnz[i] = g.fz[i] + ((g.fz[i] - g.fpz[i]) + f[2][t] * kf) * bf;
      } else {
        g.nx[i] = g.x[i] + ((g.x[i] - g.px[i]) + f[0][t] * k) * kBeta;
        g.ny[i] = g.y[i] + ((g.y[i] - g.py[i]) + f[1][t] * k) * kBeta;
        g.nz[i] = g.z[i] + ((g.z[i] - g.pz[i]) + f[2][t] * k) * kBeta;
      }
    }
  }
}
#endif

// Best wall time of `runs` parallel sweeps over [0, n) in ms, after one untimed sweep (thread
// start-up, first touch). Every run repeats the same sweep: the same work each time.
template <class Fn>
double best_ms(std::size_t n, std::size_t grain, int runs, Fn&& body) {
  double best = 1e300;
  for (int r = -1; r < runs; ++r) {
    if (r < 0) {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                        [&](const tbb::blocked_range<std::size_t>& range) { body(range.begin(), range.end()); });
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                      [&](const tbb::blocked_range<std::size_t>& range) { body(range.begin(), range.end()); });
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes = {10000, 100000, 1000000};
  int threads = 2, runs = 15;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "bench_relax_floor: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (arg == "--sizes") {
      sizes.clear();
      const std::string list = next();
      for (std::size_t at = 0; at < list.size();) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        sizes.push_back(std::atol(list.substr(at, comma - at).c_str()));
        at = comma + 1;
      }
    } else if (arg == "--threads") {
      threads = std::max(1, std::atoi(next().c_str()));
    } else if (arg == "--runs") {
      runs = std::max(1, std::atoi(next().c_str()));
    } else {
      std::fprintf(stderr, "usage: bench_relax_floor [--sizes N,N] [--threads N] [--runs N]\n");
      return 2;
    }
  }
  for (long s : sizes)
    if (s < 64) {
      std::fprintf(stderr, "bench_relax_floor: size %ld is too small (at least 64 elements)\n", s);
      return 2;
    }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  std::printf("bare Jacobi sweeps on an ideal quad grid (8 springs per node), %d threads, best of %d\n", threads, runs);
  std::printf("| sweep               |  elements |   ms/iter | ns/node/core |\n");
  std::printf("|---------------------|----------:|----------:|-------------:|\n");
  for (long size : sizes) {
    Grid g = make_grid(size);
    const std::size_t n = g.interior.size(), elements = static_cast<std::size_t>(g.w - 1) * (g.h - 1);
    auto row = [&](const char* name, double ms) {
      std::printf("| %-19s | %9zu | %9.3f | %12.1f |\n", name, elements, ms, ms * 1e6 * threads / static_cast<double>(n));
    };
    row("stream", best_ms(n, 1024, runs, [&](std::size_t b, std::size_t e) { sweep_stream(g, b, e); }));
    row("laplacian f32", best_ms(n, 1024, runs, [&](std::size_t b, std::size_t e) { sweep_laplacian(g, b, e); }));
#if defined(FLOOR_X86)
    row("springs/node", best_ms(n, 1024, runs, [&](std::size_t b, std::size_t e) { sweep_springs_node(g, b, e); }));
    if (mw::cpu_has_avx()) {
      row("springs/lanes", best_ms(n / 8, 128, runs, [&](std::size_t b, std::size_t e) { sweep_springs_lanes<false>(g, b, e); }));
      row("springs/lanes f32", best_ms(n / 8, 128, runs, [&](std::size_t b, std::size_t e) { sweep_springs_lanes<true>(g, b, e); }));
    }
#endif
  }
  return 0;
}
