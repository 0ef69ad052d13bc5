// Feature-region growth (select::feature_region: lazy crease tests on the edges the growth
// reaches) against the brute-force way (detect_features over the whole model, then a flood fill
// over its feature bits), in the same run on the same models: gently curved plates (the
// generator's plate bent into a shallow wave, well under the crease angle) of about 1e5 and 1e6
// quads, cut into stripe parts so that the region grown from a middle shell (part borders on)
// holds about 1e4, 1e5 or 1e6 shells. Prints medians of several runs; the lazy growth is one
// thread, the feature pass uses TBB's default thread count (printed). Both results are compared
// (shells, nodes, border edges and bits). Usage: bench_region [--runs N]
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <numbers>
#include <vector>

#include "core/features/features.h"
#include "core/generate/generate.h"
#include "core/select/feature_region.h"
#include "core/topology/topology.h"

namespace {

double cpu_ms(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct Timing {
  double wall_ms = 0, cpu_ms = 0;  // medians; cpu: of the whole process (all threads)
};

// On a shared machine the CPU time is the steadier figure: the wall time counts the waits for
// a core that other people's compilers hold.
Timing measure(int runs, const std::function<void()>& work) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < runs; ++r) {
    const double c0 = cpu_ms(CLOCK_PROCESS_CPUTIME_ID);
    const auto t0 = std::chrono::steady_clock::now();
    work();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(cpu_ms(CLOCK_PROCESS_CPUTIME_ID) - c0);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

// A plate of about `target` quads, bent into one shallow wave along x (amplitude a twentieth of
// the side: dihedral angles far below 15 degrees) and cut into `stripes` parts along x.
mw::Model wavy_striped_plate(std::size_t target, int stripes) {
  mw::generate::Options o;
  o.preset = mw::generate::Preset::kPlate;
  o.target_elements = target;
  auto g = mw::generate::generate(o);
  if (!g) {
    std::fprintf(stderr, "generate: %s\n", g.error().to_string().c_str());
    std::exit(1);
  }
  mw::Model m = std::move(g->model);
  const auto [xmin, xmax] = std::minmax_element(m.nodes.x.begin(), m.nodes.x.end());
  const double x0 = *xmin, side = *xmax - *xmin;
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    m.nodes.z[i] += side / 20 * std::sin(2 * std::numbers::pi * (m.nodes.x[i] - x0) / side);
  m.parts.resize(static_cast<std::size_t>(stripes), m.parts.front());
  for (int p = 0; p < stripes; ++p) m.parts[static_cast<std::size_t>(p)].label = p + 1;
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    double cx = 0;
    for (std::uint32_t n : m.shells.nodes[s]) cx += m.nodes.x[n] / 4;
    m.shells.part[s] = static_cast<std::uint32_t>(std::clamp(static_cast<int>((cx - x0) / side * stripes), 0, stripes - 1));
  }
  return m;
}

bool same(const mw::select::FeatureRegion& a, const mw::select::FeatureRegion& b) {
  return a.shells == b.shells && a.nodes == b.nodes && a.border_edges == b.border_edges &&
         a.border_bits == b.border_bits;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  if (argc == 3 && std::strcmp(argv[1], "--runs") == 0) runs = std::max(1, std::atoi(argv[2]));
  const int threads = tbb::info::default_concurrency();
  std::printf("feature region: lazy growth (1 thread) vs detect_features (%d threads) + flood fill; median of %d\n",
              threads, runs);
  std::printf("%9s %9s %8s | %8s %8s %9s | %9s %9s %9s %9s | %7s %s\n", "model", "region", "borders",
              "lazy ms", "lazy cpu", "Mshell/s", "brute ms", "brute cpu", "features", "fill", "speedup", "same");
  struct Case {
    std::size_t target;
    int stripes;
  };
  for (const Case c : {Case{100'000, 10}, Case{100'000, 1}, Case{1'000'000, 100}, Case{1'000'000, 10},
                       Case{1'000'000, 1}}) {
    const mw::Model m = wavy_striped_plate(c.target, c.stripes);
    const mw::Topology topo = mw::build_topology(m);
    const mw::features::FeatureParams params{};  // 15 degrees, part borders on
    // A shell in the middle of the plate (the generator numbers shells row by row).
    const mw::ShellIndex seed{static_cast<std::uint32_t>(m.shells.size() / 2)};

    mw::select::FeatureRegion lazy, brute;
    const Timing l = measure(runs, [&] { lazy = mw::select::feature_region(m, topo, seed, params); });
    mw::features::Features f;
    const Timing feat = measure(runs, [&] { f = mw::features::detect_features(m, topo, params); });
    const Timing fill = measure(runs, [&] { brute = mw::select::feature_region_from_features(m, topo, f, seed); });
    const double brute_ms = feat.wall_ms + fill.wall_ms;
    std::printf("%9zu %9zu %8zu | %8.2f %8.2f %9.2f | %9.2f %9.2f %9.2f %9.2f | %7.1f %s\n", m.shells.size(),
                lazy.shells.size(), lazy.border_edges.size(), l.wall_ms, l.cpu_ms,
                static_cast<double>(lazy.shells.size()) / l.wall_ms / 1e3, brute_ms, feat.cpu_ms + fill.cpu_ms,
                feat.wall_ms, fill.wall_ms, brute_ms / l.wall_ms, same(lazy, brute) ? "yes" : "NO");
  }
  return 0;
}
