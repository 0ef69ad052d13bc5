// bench_render: headless frame time per pass (GPU timestamps) of the shell renderer on
// generated assemblies, with quality glyphs from the crash criteria (noisy mesh, so glyphs are
// there), plus glyph generation time, pick read-back latency and the upload after a partial
// edit (1 % of the nodes moved). Prints the median of several frames; --json for machines.
// Usage: bench_render [--elements N ...] [--size WxH] [--frames K] [--no-glyphs] [--noise F]
//                     [--lod-pixels P] [--json]
// (--noise: tangential noise of the generated parts, fraction of the edge length, default 0.15;
// --lod-pixels: DrawOptions::lod_pixels, 0 draws every shell; the exact pick is draw_exact over
// the pick rectangle followed by the read-back)
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/generate/generate.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/camera/camera.h"
#include "engine/context.h"
#include "engine/renderer.h"
#include "engine/target.h"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

double ms_since(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mw;
  std::vector<std::size_t> sizes;
  unsigned w = 1024, h = 768, frames = 5;
  bool json = false, glyphs = true;
  double noise = 0.15;
  float lod_pixels = engine::DrawOptions{}.lod_pixels;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--elements") && i + 1 < argc) sizes.push_back(std::size_t(std::atof(argv[++i])));
    else if (!std::strcmp(argv[i], "--size") && i + 1 < argc) std::sscanf(argv[++i], "%ux%u", &w, &h);
    else if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = unsigned(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--no-glyphs")) glyphs = false;
    else if (!std::strcmp(argv[i], "--noise") && i + 1 < argc) noise = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--lod-pixels") && i + 1 < argc) lod_pixels = float(std::atof(argv[++i]));
    else if (!std::strcmp(argv[i], "--json")) json = true;
    else {
      std::fprintf(stderr, "usage: bench_render [--elements N ...] [--size WxH] [--frames K] [--no-glyphs] [--noise F] "
                           "[--lod-pixels P] [--json]\n");
      return 2;
    }
  }
  if (sizes.empty()) sizes = {100'000, 1'000'000};
  auto ctx = engine::Context::create();
  if (!ctx) { std::fprintf(stderr, "%s\n", ctx.error().to_string().c_str()); return 2; }
  auto pass = engine::create_scene_render_pass(**ctx);
  if (!pass) return 2;
  if (json) std::printf("[\n");
  else std::printf("device %s, %ux%u, CPU threads %d\n", (*ctx)->device_name().c_str(), w, h, tbb::info::default_concurrency());
  int rc = 0;
  for (std::size_t k = 0; k < sizes.size() && rc == 0; ++k) {
    generate::Options o;
    o.preset = generate::Preset::kAssembly;
    o.target_elements = sizes[k];
    o.noise = noise;  // some elements flagged, so the glyph pass has work
    auto g = generate::generate(o);
    if (!g) { std::fprintf(stderr, "%s\n", g.error().to_string().c_str()); rc = 2; break; }
    Model& m = g->model;
    const Topology topo = build_topology(m);
    auto t = engine::OffscreenTarget::create(**ctx, *pass, w, h);
    auto r = engine::Renderer::create(**ctx, *pass);
    if (!t || !r) { rc = 2; break; }
    auto u0 = std::chrono::steady_clock::now();
    if (!(*r)->update(m, topo)) { rc = 2; break; }
    const double upload_ms = ms_since(u0);
    std::size_t flagged = 0;
    if (glyphs) {
      quality::QualityEvaluator q;
      q.evaluate(m, topo, quality::crash_preset());
      if (!(*r)->set_quality(q.failed(), q.warned(), q.metrics().shape)) { rc = 2; break; }
      for (std::size_t e = 0; e < m.shells.size(); ++e) flagged += q.failed()[e] != 0 || q.warned()[e] != 0;
    }
    const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, double(w) / h, true);
    engine::DrawOptions opt;
    opt.lod_pixels = lod_pixels;
    const int level = (*r)->lod_level(cam, w, h, opt);
    const std::size_t lod_tris = level > 0 ? (*r)->lod().levels()[std::size_t(level - 1)].triangles() : 2 * m.shells.size();
    std::vector<double> comp, fill, edge, gl, total, wall;
    for (unsigned f = 0; f < frames + 1; ++f) {
      const auto a = std::chrono::steady_clock::now();
      if (!(*r)->draw((*t)->view(), cam, opt)) { rc = 2; break; }
      const double ms = ms_since(a);
      auto p = (*r)->last_pass_times();
      if (!p) { rc = 2; break; }
      if (f == 0) continue;  // warm-up
      comp.push_back(p->glyph_compute_ms);
      fill.push_back(p->fill_ms);
      edge.push_back(p->edge_ms);
      gl.push_back(p->glyph_ms);
      total.push_back(p->total_ms);
      wall.push_back(ms);
    }
    if (rc) break;
    // Pick read-back: one pixel and a 64x64 rectangle of the ID image.
    std::vector<double> pick1, pick_rect, exact1, exact_rect;
    const std::uint32_t rw = std::min(64u, w), rh = std::min(64u, h), rx = (w - rw) / 2, ry = (h - rh) / 2;
    for (unsigned f = 0; f < frames; ++f) {
      auto a = std::chrono::steady_clock::now();
      auto one = (*t)->read_ids(w / 2, h / 2, 1, 1);
      pick1.push_back(ms_since(a));
      a = std::chrono::steady_clock::now();
      auto rect = (*t)->read_ids(rx, ry, rw, rh);
      pick_rect.push_back(ms_since(a));
      if (!one || !rect) { rc = 2; break; }
    }
    // Exact pick under the level of detail: the culled full-resolution draw plus the read-back.
    for (unsigned f = 0; f < frames && level > 0; ++f) {
      auto a = std::chrono::steady_clock::now();
      if (!(*r)->draw_exact((*t)->view(), cam, opt, w / 2, h / 2, 1, 1)) { rc = 2; break; }
      auto one = (*t)->read_ids(w / 2, h / 2, 1, 1);
      exact1.push_back(ms_since(a));
      a = std::chrono::steady_clock::now();
      if (!(*r)->draw_exact((*t)->view(), cam, opt, rx, ry, rw, rh)) { rc = 2; break; }
      auto rect = (*t)->read_ids(rx, ry, rw, rh);
      exact_rect.push_back(ms_since(a));
      if (!one || !rect) { rc = 2; break; }
    }
    // Partial edit: 1 % of the nodes move (a contiguous block, as a dragged region of one part).
    const std::size_t nn = m.nodes.size(), moved_n = std::max<std::size_t>(1, nn / 100);
    std::vector<std::uint32_t> moved(moved_n);
    for (std::size_t i = 0; i < moved_n; ++i) moved[i] = std::uint32_t(nn / 3 + i);
    for (std::uint32_t i : moved) m.nodes.z[i] += 0.5;
    m.touch_positions();
    u0 = std::chrono::steady_clock::now();
    auto bytes = (*r)->update_moved(m, topo, moved);
    const double partial_ms = ms_since(u0);
    if (!bytes) { rc = 2; break; }
    m.touch_positions();
    u0 = std::chrono::steady_clock::now();
    if (!(*r)->update(m, topo)) { rc = 2; break; }
    const double full_pos_ms = ms_since(u0);
    const std::size_t n = m.shells.size();
    if (json)
      std::printf("  {\"shells\": %zu, \"width\": %u, \"height\": %u, \"device\": \"%s\", \"glyphs\": %u, "
                  "\"glyph_compute_ms\": %.3f, \"fill_ms\": %.3f, \"edge_ms\": %.3f, \"glyph_ms\": %.3f, "
                  "\"frame_gpu_ms\": %.3f, \"frame_wall_ms\": %.3f, \"first_upload_ms\": %.3f, "
                  "\"pick_pixel_ms\": %.3f, \"pick_rect_ms\": %.3f, \"partial_upload_ms\": %.3f, "
                  "\"partial_upload_bytes\": %zu, \"full_position_upload_ms\": %.3f, \"lod_level\": %d, "
                  "\"triangles\": %zu, \"exact_pick_pixel_ms\": %.3f, \"exact_pick_rect_ms\": %.3f}%s\n",
                  n, w, h, (*ctx)->device_name().c_str(), (*r)->last_glyph_count(), median(comp), median(fill),
                  median(edge), median(gl), median(total), median(wall), upload_ms, median(pick1), median(pick_rect),
                  partial_ms, *bytes, full_pos_ms, level, lod_tris, median(exact1), median(exact_rect),
                  k + 1 < sizes.size() ? "," : "");
    else
      std::printf("%9zu shells (%zu flagged, %u glyphs): frame %.1f ms GPU (%.1f wall) = glyph compute %.2f + "
                  "fill %.1f + edges %.1f + glyphs %.2f; first upload %.1f ms; pick pixel %.2f ms, 64x64 %.2f ms; "
                  "1%% nodes moved: %.2f ms (%zu B) vs all positions %.1f ms (median of %u frames)\n"
                  "          level of detail %d (%zu triangles); exact pick pixel %.1f ms, 64x64 %.1f ms\n",
                  n, flagged, (*r)->last_glyph_count(), median(total), median(wall), median(comp), median(fill),
                  median(edge), median(gl), upload_ms, median(pick1), median(pick_rect), partial_ms, *bytes,
                  full_pos_ms, frames, level, lod_tris, median(exact1), median(exact_rect));
  }
  if (json) std::printf("]\n");
  vkDestroyRenderPass((*ctx)->device(), *pass, nullptr);
  return rc;
}
