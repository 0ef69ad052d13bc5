// The penetration check (contact::check_penetrations, issue 17) on generated assemblies of
// about 1e5, 1e6 and 1e7 shells in 100 parts: 50 stacks of two flat plates (5 mm quads,
// t = 1 mm), the upper plate overlapping half of the lower one at a gap of exactly (t + t)/2
// (touching: every overlapping shell is a candidate pair, none penetrates), its grid shifted
// by half a cell. Planted: single nodes of the upper plates moved down by 0.3 mm, each a node
// penetration of exactly 0.3 mm (the shells around it then tilt, so a few lower-plate nodes
// under them penetrate a little too: reported as "induced"). Reports the scene build and the
// check apart, found vs planted, and the brute-force reference on a subset of parts (one
// stack's two plates against each other and a few plates against all at 1e5) with the number
// of disagreeing records. Usage: bench_penetration [--sizes 1e5,1e6,1e7] [--threads 2]
//                                                  [--runs 3] [--no-reference]
#include <tbb/global_control.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench/support/count_list.h"
#include "core/contact/penetration.h"

namespace {

using namespace mw;
using namespace mw::contact;

constexpr double kCell = 5.0, kThickness = 1.0, kPlanted = 0.3;
constexpr int kStacks = 50;

struct Assembly {
  Model model;
  std::vector<std::uint32_t> planted;  // node indices moved down
};

// One square plate of n x n quads in part `part`, from (x0, y0) at height z.
void add_plate(Model& m, std::uint32_t part, int n, double x0, double y0, double z) {
  const auto first = static_cast<std::uint32_t>(m.nodes.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.nodes.add(static_cast<Label>(m.nodes.size() + 1), x0 + i * kCell, y0 + j * kCell, z);
  const auto at = [&](int i, int j) { return first + static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      m.shells.add(static_cast<Label>(m.shells.size() + 1), part, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)},
                   ShellType::kQuad4);
}

Assembly make_assembly(std::size_t elements, std::size_t bumps) {
  Assembly a;
  const int n = std::max(4, static_cast<int>(std::lround(std::sqrt(static_cast<double>(elements) / (2 * kStacks)))));
  const auto per = static_cast<std::size_t>(n + 1) * static_cast<std::size_t>(n + 1);
  a.model.nodes.reserve(per * 2 * kStacks);
  a.model.shells.reserve(static_cast<std::size_t>(n) * n * 2 * kStacks);
  const double pitch = (2.0 * n + 4) * kCell;  // stacks far apart
  for (int k = 0; k < kStacks; ++k) {
    const double x0 = (k % 10) * pitch, y0 = (k / 10) * pitch;
    for (int q = 0; q < 2; ++q) {
      Part p;
      p.label = 100 + 2 * k + q;
      p.title = q == 0 ? "lower" : "upper";
      p.thickness = kThickness;
      a.model.parts.push_back(p);
    }
    const auto lower = static_cast<std::uint32_t>(2 * k), upper = lower + 1;
    add_plate(a.model, lower, n, x0, y0, 0.0);
    const auto upper_first = static_cast<std::uint32_t>(a.model.nodes.size());
    add_plate(a.model, upper, n, x0 + (n / 2 + 0.5) * kCell, y0 + 0.5 * kCell, kThickness);
    // Bumps in the overlap (upper nodes i < n/2 - 1, away from the plates' edges), spread
    // deterministically, at least two cells apart.
    const std::size_t want = bumps / kStacks + (static_cast<std::size_t>(k) < bumps % kStacks ? 1 : 0);
    std::size_t placed = 0;
    for (int j = 2; j + 2 < n && placed < want; j += 3)
      for (int i = 2; i + 2 < n / 2 - 1 && placed < want; i += 3) {
        const std::uint32_t v = upper_first + static_cast<std::uint32_t>(j * (n + 1) + i);
        a.model.nodes.z[v] -= kPlanted;
        a.planted.push_back(v);
        ++placed;
      }
  }
  return a;
}

// CPU time of the whole process (all threads): on a shared machine the steadier figure.
double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Records of a and b that differ (node, shell, depth bit for bit; edges; perforations).
std::size_t disagreements(const PenetrationReport& a, const PenetrationReport& b) {
  std::size_t bad = 0;
  const std::size_t nn = std::max(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < nn; ++i)
    if (i >= a.nodes.size() || i >= b.nodes.size() || a.nodes[i].node != b.nodes[i].node ||
        a.nodes[i].shell != b.nodes[i].shell || a.nodes[i].depth != b.nodes[i].depth)
      ++bad;
  const std::size_t ne = std::max(a.edges.size(), b.edges.size());
  for (std::size_t i = 0; i < ne; ++i)
    if (i >= a.edges.size() || i >= b.edges.size() || a.edges[i].edge != b.edges[i].edge ||
        a.edges[i].other_edge != b.edges[i].other_edge || a.edges[i].depth != b.edges[i].depth)
      ++bad;
  const std::size_t np = std::max(a.perforations.size(), b.perforations.size());
  for (std::size_t i = 0; i < np; ++i)
    if (i >= a.perforations.size() || i >= b.perforations.size() || a.perforations[i].edge != b.perforations[i].edge ||
        a.perforations[i].shell != b.perforations[i].shell)
      ++bad;
  return bad;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes{100'000, 1'000'000, 10'000'000};
  int threads = 2, runs = 3;
  bool reference = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc) {
      sizes = bench::parse_count_list("bench_penetration", argv[++i]);
    } else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--no-reference")) {
      reference = false;
    } else {
      std::fprintf(stderr, "usage: bench_penetration [--sizes 1e5,1e6,1e7] [--threads N] [--runs N] [--no-reference]\n");
      return 2;
    }
  }
  if (threads < 1) threads = 1;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  std::printf("bench_penetration: %d thread(s), %d stacks (100 parts), 5 mm quads, t = %.1f mm, planted depth %.1f mm\n",
              threads, kStacks, kThickness, kPlanted);
  std::printf("%10s %8s %9s %9s %9s %9s %8s %8s %7s %7s %12s %s\n", "shells", "parts", "build_s", "check_s", "total_s",
              "pairs", "planted", "found", "exact", "induced", "edges/perf", "reference");
  for (const std::size_t size : sizes) {
    const std::size_t bumps = std::max<std::size_t>(50, size / 1000);
    const double g0 = now_s();
    Assembly a = make_assembly(size, bumps);
    const double gen_s = now_s() - g0;
    const Model& m = a.model;
    PenetrationReport best;
    double best_total = 1e300, best_build = 0, best_check = 0, best_cpu = 0;
    for (int r = 0; r < runs; ++r) {
      const double c0 = cpu_s();
      auto rep = check_penetrations(m, {});
      const double cpu = cpu_s() - c0;
      if (!rep) {
        std::fprintf(stderr, "check failed: %s\n", rep.error().to_string().c_str());
        return 1;
      }
      const double total = rep->build_seconds + rep->check_seconds;
      if (total < best_total) {
        best_total = total;
        best_build = rep->build_seconds;
        best_check = rep->check_seconds;
        best_cpu = cpu;
        best = std::move(rep.value());
      }
    }
    // Found vs planted: every planted node with its exact depth.
    std::vector<std::uint8_t> is_planted(m.nodes.size(), 0);
    for (const std::uint32_t v : a.planted) is_planted[v] = 1;
    std::size_t found = 0, exact = 0, induced = 0;
    for (const NodePenetration& n : best.nodes) {
      if (is_planted[n.node.value]) {
        ++found;
        exact += std::abs(n.depth - kPlanted) < 1e-9;
      } else {
        ++induced;
      }
    }
    std::string ref = "skipped";
    if (reference && size <= 2'000'000) {
      // One stack's plates against each other (both ways), and at 1e5 three plates against all.
      PenetrationOptions o;
      o.parts = {PartIndex(0), PartIndex(1)};
      o.against = o.parts;
      const double r0 = now_s();
      auto fast = check_penetrations(m, o);
      auto brute = check_penetrations_reference(m, o);
      std::size_t bad = disagreements(*fast, *brute);
      std::size_t records = fast->nodes.size() + fast->edges.size() + fast->perforations.size();
      if (size <= 200'000) {
        PenetrationOptions w;
        w.parts = {PartIndex(3), PartIndex(20), PartIndex(41)};
        auto f2 = check_penetrations(m, w);
        auto b2 = check_penetrations_reference(m, w);
        bad += disagreements(*f2, *b2);
        records += f2->nodes.size() + f2->edges.size() + f2->perforations.size();
      }
      char buf[160];
      std::snprintf(buf, sizeof buf, "%zu records, %zu disagree (%.1f s)", records, bad, now_s() - r0);
      ref = buf;
    }
    char ep[32];
    std::snprintf(ep, sizeof ep, "%zu/%zu", best.edges.size(), best.perforations.size());
    std::printf("%10zu %8zu %9.3f %9.3f %9.3f %9zu %8zu %8zu %7zu %7zu %12s %s\n", m.shells.size(), m.parts.size(),
                best_build, best_check, best_total, best.candidate_pairs, a.planted.size(), found, exact, induced, ep,
                ref.c_str());
    std::printf("           (CPU of build + check, all threads: %.3f s; generation %.2f s, model %.0f MB, best of %d runs)\n",
                best_cpu, gen_s, static_cast<double>(m.memory_bytes()) / 1e6, runs);
    std::fflush(stdout);
  }
  return 0;
}
