// Lasso selection and element-ring growth (issue 14), each against its brute-force twin in the
// same run.
//
// Lasso: a wavy quad surface of about 1e4, 1e5 and 1e6 nodes seen from the iso view (perspective,
// 1920 x 1080), star-shaped lassos of 10, 100 and 500 points covering about half the screen.
// Columns: rasterise (rasterise_lasso), test (lasso_nodes_into a reused mask, with a cached
// used-node mask, as the document keeps both; wall and CPU time of all threads), used (used_node_mask, the pass over the shells a call without the cache
// adds), total (lasso_select: a fresh result and no cache), the brute-force reference
// (lasso_select_reference: every node projected and tested against every edge, serial), and the
// nodes on which the two disagree (all within lasso_tolerance_px of an edge). Medians of --runs.
//
// Grow: from the nodes a 100-point lasso took (about 15 % of the model), grow by 1 and 5 rings
// (frontier, TBB) against grow_reference (a full serial pass over the shells per ring), at 1e5
// and 1e6 nodes; shrink likewise.
//
// Each row is printed with one thread and with TBB's default thread count.
// Usage: bench_lasso [--runs N]
#include <tbb/global_control.h>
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

#include "core/camera/camera.h"
#include "core/select/lasso.h"
#include "core/select/sets.h"
#include "core/topology/topology.h"
#include "tests/topology/mesh_builders.h"

namespace {

double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// Median wall time of `runs` calls; `cpu` (if given) gets the median CPU time of all threads,
// the steadier figure on a shared machine.
double median_ms(int runs, const std::function<void()>& work, double* cpu = nullptr) {
  std::vector<double> t, c;
  for (int r = 0; r < runs; ++r) {
    const double c0 = process_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    work();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    c.push_back(process_cpu_ms() - c0);
  }
  std::sort(t.begin(), t.end());
  std::sort(c.begin(), c.end());
  if (cpu) *cpu = c[c.size() / 2];
  return t[t.size() / 2];
}

// side x side quads with a gentle wave in z (so the iso view is not a plane seen at an angle only).
mw::Model wavy_grid(std::uint32_t side) {
  mw::Model m = mw::test::grid_model(side, side);
  const double k = 2 * std::numbers::pi * 3 / side;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) m.nodes.z[i] = 0.05 * side * std::sin(k * m.nodes.x[i]) * std::cos(k * m.nodes.y[i]);
  return m;
}

// Star-shaped lasso of n points around the screen centre (radii 0.25 .. 0.45 of the height).
std::vector<glm::dvec2> star(int n, int w, int h) {
  std::vector<glm::dvec2> p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    const double r = h * (0.35 + 0.1 * std::sin(7.0 * a + 0.3 * i));
    p.push_back({0.5 * w + r * std::cos(a), 0.5 * h + r * std::sin(a)});
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 7;
  if (argc == 3 && std::strcmp(argv[1], "--runs") == 0) runs = std::max(1, std::atoi(argv[2]));
  const int threads = tbb::info::default_concurrency();
  const int w = 1920, h = 1080;
  std::printf("lasso: %d x %d viewport, iso view, %d subsamples per pixel side, medians of %d runs\n", w, h,
              mw::select::kDefaultLassoSubsamples, runs);
  std::printf("%9s %6s %7s | %9s %9s %9s %9s %9s | %10s %8s | %8s %9s\n", "nodes", "points", "threads", "raster ms",
              "test ms", "test cpu", "used ms", "total ms", "brute ms", "speedup", "inside", "disagree");
  struct Sized {
    std::uint32_t side;
    mw::Model model;
  };
  std::vector<Sized> models;
  for (std::uint32_t side : {99u, 315u, 999u}) models.push_back({side, wavy_grid(side)});
  for (const Sized& sm : models) {
    const mw::Model& m = sm.model;
    const std::vector<glm::dvec3> pts = mw::framing_points(m);
    glm::dvec3 forward, up;
    mw::preset_axes(mw::ViewPreset::kIso, forward, up);
    const mw::Camera cam = mw::frame_points(pts, forward, up, w, h, {0, 0, double(w), double(h)}, true);
    for (int n : {10, 100, 500}) {
      const std::vector<glm::dvec2> poly = star(n, w, h);
      // The reference once per size and lasso (it is slow), serial.
      std::vector<std::uint8_t> ref;
      const double brute = median_ms(1, [&] { ref = mw::select::lasso_select_reference(poly, m, cam, w, h); });
      for (int t : {1, threads}) {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(t));
        const mw::select::NodeMask used = mw::select::used_node_mask(m);
        mw::select::LassoRaster raster = *mw::select::rasterise_lasso(poly, w, h);
        std::vector<std::uint8_t> mask(m.nodes.size(), 0);
        std::size_t inside = 0;
        double test_cpu = 0;
        const double raster_ms = median_ms(runs, [&] { raster = *mw::select::rasterise_lasso(poly, w, h); });
        const double test_ms = median_ms(
            runs, [&] { inside = *mw::select::lasso_nodes_into(raster, m, cam, w, h, {.used_nodes = used.bytes}, mask); },
            &test_cpu);
        const double used_ms = median_ms(runs, [&] { (void)mw::select::used_node_mask(m); });
        const double total_ms = median_ms(runs, [&] { (void)mw::select::lasso_select(poly, m, cam, w, h); });
        std::size_t disagree = 0;
        for (std::size_t i = 0; i < ref.size(); ++i) disagree += mask[i] != ref[i];
        std::printf("%9zu %6d %7d | %9.3f %9.3f %9.3f %9.3f %9.3f | %10.1f %8.0f | %8zu %9zu\n", m.nodes.size(), n, t,
                    raster_ms, test_ms, test_cpu, used_ms, total_ms, brute, brute / (raster_ms + test_ms), inside,
                    disagree);
      }
    }
  }

  std::printf("\ngrow / shrink by element rings from a 100-point lasso's nodes, medians of %d runs\n", runs);
  std::printf("%9s %6s %7s %9s | %9s %9s %8s | %9s %9s %8s | %s\n", "nodes", "rings", "threads", "start", "grow ms",
              "brute ms", "speedup", "shrink ms", "brute ms", "speedup", "same");
  for (const Sized& sm : models) {
    if (sm.side < 300) continue;
    const mw::Model& m = sm.model;
    const mw::Topology topo = mw::build_topology(m);
    const std::vector<glm::dvec3> pts = mw::framing_points(m);
    glm::dvec3 forward, up;
    mw::preset_axes(mw::ViewPreset::kIso, forward, up);
    const mw::Camera cam = mw::frame_points(pts, forward, up, w, h, {0, 0, double(w), double(h)}, true);
    // A smaller lasso (a fifth of the height) so that five rings still grow.
    std::vector<glm::dvec2> poly = star(100, w, h);
    for (glm::dvec2& p : poly) p = glm::dvec2(0.5 * w, 0.5 * h) + 0.5 * (p - glm::dvec2(0.5 * w, 0.5 * h));
    const mw::select::NodeMask start(mw::select::lasso_select(poly, m, cam, w, h)->mask);
    for (int rings : {1, 5}) {
      mw::select::NodeMask gr = start, sr = start;
      const double grow_brute = median_ms(1, [&] { mw::select::grow_reference(m, gr, rings); });
      const double shrink_brute = median_ms(1, [&] { mw::select::shrink_reference(m, sr, rings); });
      for (int t : {1, threads}) {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(t));
        mw::select::NodeMask g, s;
        const double grow_ms = median_ms(runs, [&] {
          g = start;
          mw::select::grow(m, topo, g, rings);
        });
        const double shrink_ms = median_ms(runs, [&] {
          s = start;
          mw::select::shrink(m, topo, s, rings);
        });
        std::printf("%9zu %6d %7d %9zu | %9.3f %9.1f %8.1f | %9.3f %9.1f %8.1f | %s\n", m.nodes.size(), rings, t,
                    mw::select::count(start), grow_ms, grow_brute, grow_brute / grow_ms, shrink_ms, shrink_brute,
                    shrink_brute / shrink_ms, (g == gr && s == sr) ? "yes" : "NO");
      }
    }
  }
  std::printf("\n(threads: TBB default concurrency %d on this machine)\n", threads);
  return 0;
}
