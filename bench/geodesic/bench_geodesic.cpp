// Geodesic distances over a selection (geodesic::RegionDistance, issue 15): build (per
// selection) and distances() from one grab node (d_origin) and from all border nodes in one call
// (d_border), against Dijkstra over the same triangulation's edges in the same run. The model is
// the generator's plate of about 1e6 quads at 5 mm, bent into a shallow wave (a curved surface);
// the regions grow by edge rings round the middle node to about 1e4, 5e4, 1e5 and 1e6 nodes.
// The build runs on 1 and on 2 threads (TBB), the marching on one (it is sequential). Prints
// medians of several runs, wall and CPU time (CPU: all threads of the process).
// Usage: bench_geodesic [--runs N] [--json]
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <numbers>
#include <optional>
#include <vector>

#include "core/generate/generate.h"
#include "core/geodesic/geodesic.h"
#include "core/topology/topology.h"

namespace {

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct Timing {
  double wall_ms = 0, cpu_ms = 0;  // medians
};

// On a shared machine the CPU time is the steadier figure: the wall time counts the waits for a
// core that other people's compilers hold.
Timing measure(int runs, const std::function<void()>& work) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < runs; ++r) {
    const double c0 = cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    work();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(cpu_ms() - c0);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

mw::Model wavy_plate(std::size_t target) {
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
  return m;
}

// Node mask of the edge rings round `seed` until at least `count` nodes (or all) are in.
std::vector<std::uint8_t> grow(const mw::Topology& topo, std::size_t node_count, std::uint32_t seed, std::size_t count) {
  std::vector<std::uint8_t> mask(node_count, 0);
  std::vector<std::uint32_t> ring{seed}, next;
  mask[seed] = 1;
  std::size_t in = 1;
  while (in < count && !ring.empty()) {
    next.clear();
    for (std::uint32_t i : ring)
      for (std::uint32_t j : topo.node_edge_neighbours.row(i))
        if (!mask[j]) mask[j] = 1, next.push_back(j), ++in;
    ring.swap(next);
  }
  return mask;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--json") == 0) json = true;
  }
  const mw::Model m = wavy_plate(1'000'000);
  const mw::Topology topo = mw::build_topology(m);
  // The plate's middle node (the generator numbers nodes row by row).
  const auto side = static_cast<std::uint32_t>(std::lround(std::sqrt(static_cast<double>(m.nodes.size()))));
  const std::uint32_t seed = side / 2 * side + side / 2;
  if (!json) {
    std::printf("geodesic distances on a wavy plate of %zu quads (%zu nodes): build on 1 and 2 threads, the march on 1;\n"
                "median of %d (wall / cpu ms)\n", m.shells.size(), m.nodes.size(), runs);
    std::printf("%8s %6s | %15s %15s | %15s %15s | %15s %15s | %s\n", "region", "border", "build 1 thread",
                "build 2 threads", "fmm grab", "dijkstra grab", "fmm border", "dijkstra border", "fmm<=dijkstra");
  }
  for (std::size_t target : {std::size_t{10'000}, std::size_t{50'000}, std::size_t{100'000}, std::size_t{1'000'000}}) {
    const std::vector<std::uint8_t> mask = grow(topo, m.nodes.size(), seed, target);
    std::optional<mw::geodesic::RegionDistance> region;
    Timing build[2];
    for (int threads = 1; threads <= 2; ++threads) {
      const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      build[threads - 1] = measure(runs, [&] {
        auto r = mw::geodesic::RegionDistance::build(m, topo, mask);
        if (!r) std::exit(1);
        region.emplace(std::move(r).value());
      });
    }
    const mw::geodesic::RegionDistance& r = *region;
    std::vector<mw::NodeIndex> border;
    for (const auto& e : r.boundary_edges()) border.push_back(e.a), border.push_back(e.b);
    std::sort(border.begin(), border.end());
    border.erase(std::unique(border.begin(), border.end()), border.end());
    const mw::NodeIndex grab(seed);
    std::vector<double> fg, dg, fb, db;
    const Timing t_fg = measure(runs, [&] { fg = std::move(r.distances(std::span(&grab, 1))).value(); });
    const Timing t_dg = measure(runs, [&] { dg = std::move(r.edge_graph_distances(std::span(&grab, 1))).value(); });
    const Timing t_fb = measure(runs, [&] { fb = std::move(r.distances(border)).value(); });
    const Timing t_db = measure(runs, [&] { db = std::move(r.edge_graph_distances(border)).value(); });
    bool below = true;  // the geodesic is never longer than an edge path
    for (std::size_t i = 0; i < fg.size(); ++i) below = below && fg[i] <= dg[i] * (1 + 1e-9) && fb[i] <= db[i] * (1 + 1e-9);
    if (json) {
      std::printf("{\"region_nodes\":%zu,\"border_nodes\":%zu,\"build_1t_ms\":%.3f,\"build_1t_cpu_ms\":%.3f,"
                  "\"build_2t_ms\":%.3f,\"build_2t_cpu_ms\":%.3f,"
                  "\"grab_ms\":%.3f,\"grab_cpu_ms\":%.3f,\"dijkstra_grab_ms\":%.3f,\"border_ms\":%.3f,"
                  "\"border_cpu_ms\":%.3f,\"dijkstra_border_ms\":%.3f,\"below_dijkstra\":%s}\n",
                  r.nodes().size(), border.size(), build[0].wall_ms, build[0].cpu_ms, build[1].wall_ms, build[1].cpu_ms, t_fg.wall_ms, t_fg.cpu_ms, t_dg.wall_ms,
                  t_fb.wall_ms, t_fb.cpu_ms, t_db.wall_ms, below ? "true" : "false");
    } else {
      std::printf("%8zu %6zu | %7.2f %7.2f %7.2f %7.2f | %7.2f %7.2f %7.2f %7.2f | %7.2f %7.2f %7.2f %7.2f | %s\n",
                  r.nodes().size(), border.size(), build[0].wall_ms, build[0].cpu_ms, build[1].wall_ms, build[1].cpu_ms, t_fg.wall_ms, t_fg.cpu_ms, t_dg.wall_ms, t_dg.cpu_ms,
                  t_fb.wall_ms, t_fb.cpu_ms, t_db.wall_ms, t_db.cpu_ms, below ? "yes" : "NO");
    }
  }
  return 0;
}
