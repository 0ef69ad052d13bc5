// Visible-only selection (core/select/visibility.h) on generated crash assemblies of about 1e4,
// 1e5 and 1e6 shells, seen from the iso view (perspective) as `render --no-legend` frames it:
// scene build, refit after moving every node, the Embree ID image, the query of all nodes
// (ID image proofs + rays) and its brute-force twin (one occlusion ray per node) in the same
// run, with the nodes where they disagree. Median wall time and median CPU time (all threads)
// of --runs runs, for 1 thread and TBB's default.
// Zoom 4 zooms in 4x on the centre (most nodes then fall outside the view, the shells on
// screen are 4x larger): the editor's close-up.
// Usage: bench_visibility [--sizes 10000,100000,1000000] [--zooms 1,4] [--threads 1,0 (0: TBB's
// default)] [--runs 5] [--size 1280x800] [--json]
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
#include <string>
#include <vector>

#include "bench/visibility/bench_options.h"
#include "core/generate/generate.h"
#include "core/select/visibility.h"
#include "core/topology/topology.h"

namespace {

double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

struct Samples {
  double median_ms = 0, cpu_ms = 0;
};

Samples measure(int runs, const std::function<void()>& work) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < runs; ++r) {
    const double c0 = process_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    work();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(process_cpu_ms() - c0);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

mw::select::View iso_view(const mw::Model& m, std::uint32_t w, std::uint32_t h) {
  glm::dvec3 forward, up;
  mw::preset_axes(mw::ViewPreset::kIso, forward, up);
  const std::vector<glm::dvec3> pts = mw::framing_points(m);
  return {mw::frame_points(pts, forward, up, int(w), int(h), mw::PixelRect{0, 0, double(w), double(h)}, true), w, h};
}

}  // namespace

int main(int argc, char** argv) {
  mw::bench::VisibilityOptions opt;
  if (!mw::bench::parse_visibility_options(
          argc, argv,
          "bench_visibility [--sizes 10000,100000,1000000] [--zooms 1,4] [--threads 1,0] [--runs N] [--size WxH] [--json]",
          true, opt))
    return 2;
  const int runs = opt.runs;
  const std::uint32_t w = opt.width, h = opt.height;
  const bool json = opt.json;
  const int threads = tbb::info::default_concurrency();
  if (!json)
    std::printf("iso view, perspective, %ux%u; median wall ms (cpu ms of all threads) of %d runs\n%9s %9s %4s %3s | %15s %15s %15s %15s %15s | %6s %6s %6s %6s | %8s\n"
                "(second row: ID + depth image; its img %% column is the share the depth image decides)\n",
                w, h, runs, "shells", "nodes", "zoom", "thr", "build", "refit", "id image", "query", "brute force", "out %", "img %",
                "rays %", "vis %", "disagree");
  if (json) std::printf("[");
  bool first = true;
  for (const double size : opt.sizes) {
    const auto target = std::size_t(size);
    mw::generate::Options o;
    o.preset = mw::generate::Preset::kAssembly;
    o.target_elements = target;
    auto g = mw::generate::generate(o);
    if (!g) {
      std::fprintf(stderr, "generate: %s\n", g.error().message.c_str());
      return 1;
    }
    mw::Model& m = g->model;
    const mw::Topology topo = mw::build_topology(m);
    const std::vector<std::uint8_t> all(m.nodes.size(), 1);
    for (const double zoom : opt.zooms)
    for (const double thr : opt.threads) {
      const int t = thr > 0 ? int(thr) : threads;
      mw::select::View view = iso_view(m, w, h);
      mw::zoom(view.camera, zoom);
      mw::fit_depth(view.camera, m.bounding_box());  // the editor's near and far planes after a zoom
      const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(t));
      const Samples build = measure(runs, [&] { (void)mw::select::VisibilityScene::build(m); });
      auto scene = mw::select::VisibilityScene::build(m);
      if (!scene) {
        std::fprintf(stderr, "build: %s\n", scene.error().message.c_str());
        return 1;
      }
      // Refit: every node moves (a small wave), then back, alternately.
      int round = 0;
      const Samples refit = measure(runs, [&] {
        const double s = (round++ % 2) ? -0.5 : 0.5;
        for (std::size_t i = 0; i < m.nodes.size(); ++i) m.nodes.z[i] += s * std::sin(m.nodes.x[i] / 50.0);
        m.touch_positions();
        (void)scene->refit(m);
      });
      if (round % 2) {  // back where the model was
        for (std::size_t i = 0; i < m.nodes.size(); ++i) m.nodes.z[i] -= 0.5 * std::sin(m.nodes.x[i] / 50.0);
        m.touch_positions();
        (void)scene->refit(m);
      }
      std::vector<std::uint32_t> ids(std::size_t(w) * h);
      std::vector<float> depth(ids.size());
      const Samples image = measure(runs, [&] { scene->render_ids(view, ids); });
      const Samples image_depth = measure(runs, [&] { scene->render_ids(view, ids, depth); });
      mw::select::VisibilityStats st, sd;
      std::vector<std::uint8_t> fast, fast_depth, ref;
      const Samples query = measure(runs, [&] { fast = mw::select::visible_nodes(*scene, m, topo, view, ids, all, &st); });
      const Samples query_depth =
          measure(runs, [&] { fast_depth = mw::select::visible_nodes(*scene, m, topo, view, ids, depth, all, &sd); });
      const Samples brute =
          measure(std::min(runs, 3), [&] { ref = mw::select::visible_nodes_reference(*scene, m, topo, view, all); });
      std::size_t disagree = 0, disagree_depth = 0;
      for (std::size_t i = 0; i < fast.size(); ++i) disagree += fast[i] != ref[i];
      for (std::size_t i = 0; i < fast.size(); ++i) disagree_depth += fast_depth[i] != ref[i];
      const double depth_pct = 100.0 * double(sd.depth_visible) / double(std::max<std::size_t>(sd.candidates, 1));
      const double depth_rays_pct = 100.0 * double(sd.rays) / double(std::max<std::size_t>(sd.candidates, 1));
      const double n = double(std::max<std::size_t>(st.candidates, 1));
      const double out = 100.0 * double(st.outside) / n;
      const double img = 100.0 * double(st.image_visible + st.image_hidden) / n, rays = 100.0 * double(st.rays) / n,
                   vis = 100.0 * double(st.visible) / n;
      if (json) {
        std::printf(
            "%s\n{\"shells\": %zu, \"nodes\": %zu, \"zoom\": %g, \"threads\": %d, \"width\": %u, \"height\": %u, \"build_ms\": %.3f, "
            "\"refit_ms\": %.3f, \"id_image_ms\": %.3f, \"query_ms\": %.3f, \"query_cpu_ms\": %.3f, \"brute_force_ms\": %.3f, "
            "\"image_decided\": %zu, \"rays\": %zu, \"outside\": %zu, \"visible\": %zu, \"disagree\": %zu, "
            "\"id_depth_image_ms\": %.3f, \"query_depth_ms\": %.3f, \"query_depth_cpu_ms\": %.3f, "
            "\"depth_decided\": %zu, \"depth_rays\": %zu, \"depth_disagree\": %zu}",
            first ? "" : ",", m.shells.size(), m.nodes.size(), zoom, t, w, h, build.median_ms, refit.median_ms,
            image.median_ms, query.median_ms, query.cpu_ms, brute.median_ms, st.image_visible + st.image_hidden,
            st.rays, st.outside, st.visible, disagree, image_depth.median_ms, query_depth.median_ms,
            query_depth.cpu_ms, sd.depth_visible, sd.rays, disagree_depth);
        first = false;
      } else {
        auto cell = [](const Samples& s) {
          static char buf[4][32];
          static int k = 0;
          char* b = buf[k++ % 4];
          std::snprintf(b, 32, "%7.1f (%6.1f)", s.median_ms, s.cpu_ms);
          return b;
        };
        std::printf("%9zu %9zu %4g %3d | %15s ", m.shells.size(), m.nodes.size(), zoom, t, cell(build));
        std::printf("%15s ", cell(refit));
        std::printf("%15s ", cell(image));
        std::printf("%15s ", cell(query));
        std::printf("%15s | %6.1f %6.1f %6.1f %6.1f | %8zu\n", cell(brute), out, img, rays, vis, disagree);
        std::printf("%9s %9s %4s %3s | %15s %15s %15s %15s %15s | %6s %6.1f %6.1f %6s | %8zu  <- with depth image\n", "", "",
                    "", "", "", "", cell(image_depth), cell(query_depth), "", "", depth_pct, depth_rays_pct, "",
                    disagree_depth);
      }
    }
  }
  if (json) std::printf("\n]\n");
  return 0;
}
