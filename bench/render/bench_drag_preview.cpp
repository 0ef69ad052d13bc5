// The editor's manipulator drag at scale (issue #16): what one frame of an arrow drag costs with
// a 50,000-node region in a generated assembly (default 1e6 elements), headless on the
// renderer the editor uses: DeformTool::drag (positions + incremental preview quality), the
// preview drawn (Renderer::show_positions of the region, set_quality of the preview's glyph
// masks, one draw), and the release (one undo step without relaxation, the document's quality
// updated, the renderer's moved nodes and glyphs uploaded). Median of the drag steps.
//
// --selected N also selects the N nodes nearest the grab (Renderer::set_selected_nodes), as the
// editor does for a region picked with the selection tool, so their markers are drawn each frame.
//
// Usage: bench_drag_preview [--elements N] [--size WxH] [--steps K] [--selected N]
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/camera/camera.h"
#include "core/edit/document.h"
#include "core/generate/generate.h"
#include "core/quality/criteria.h"
#include "editor/app/deform_tool.h"
#include "engine/context.h"
#include "engine/renderer.h"
#include "engine/target.h"

using namespace mw;

namespace {

double ms_since(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  double elements = 1e6;
  unsigned w = 1070, h = 820, steps = 9;  // the editor's view beside its panel
  std::size_t selected = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--elements") && i + 1 < argc) elements = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--size") && i + 1 < argc) std::sscanf(argv[++i], "%ux%u", &w, &h);
    else if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) steps = unsigned(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--selected") && i + 1 < argc) selected = std::size_t(std::atoll(argv[++i]));
    else {
      std::fprintf(stderr, "usage: bench_drag_preview [--elements N] [--size WxH] [--steps K] [--selected N]\n");
      return 2;
    }
  }
  auto ctx = engine::Context::create();
  if (!ctx) { std::fprintf(stderr, "%s\n", ctx.error().to_string().c_str()); return 2; }
  auto pass = engine::create_scene_render_pass(**ctx);
  if (!pass) return 2;
  generate::Options o;
  o.preset = generate::Preset::kAssembly;
  o.target_elements = elements;
  o.noise = 0.3;
  auto g = generate::generate(o);
  if (!g) { std::fprintf(stderr, "%s\n", g.error().to_string().c_str()); return 2; }
  io::Deck deck;
  deck.model = std::move(g->model);
  edit::Document doc(std::move(deck));
  const Model& m = doc.model();
  quality::Criteria criteria = quality::crash_preset();
  // The grab: a corner of the middle shell; the region: its 50,000 nearest nodes (a radius).
  const std::uint32_t grab = m.shells.nodes[m.shells.size() / 2][0];
  std::vector<double> d2(m.nodes.size());
  for (std::size_t i = 0; i < d2.size(); ++i) {
    const double dx = m.nodes.x[i] - m.nodes.x[grab], dy = m.nodes.y[i] - m.nodes.y[grab], dz = m.nodes.z[i] - m.nodes.z[grab];
    d2[i] = dx * dx + dy * dy + dz * dz;
  }
  std::vector<double> sorted = d2;
  const std::size_t want = std::min<std::size_t>(50'000, sorted.size() - 1);
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(want), sorted.end());
  editor::DeformPanel panel;
  panel.region_radius = std::sqrt(sorted[want]);
  panel.relax_on_release = false;
  panel.weights.basis = deform::Basis::kCosine;

  auto t = engine::OffscreenTarget::create(**ctx, *pass, w, h);
  auto r = engine::Renderer::create(**ctx, *pass);
  if (!t || !r) return 2;
  if (!(*r)->update(m, doc.topology(), doc.features().edge_bits)) return 2;
  if (selected > 0) {
    std::vector<std::uint32_t> order(m.nodes.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::uint32_t(i);
    selected = std::min(selected, order.size());
    std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(selected - 1), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return d2[a] < d2[b]; });
    order.resize(selected);
    std::sort(order.begin(), order.end());
    if (!(*r)->set_selected_nodes(order)) return 2;
  }
  {
    const quality::QualityEvaluator& q = doc.quality(criteria);
    if (!(*r)->set_quality(q.failed(), q.warned(), q.metrics().shape)) return 2;
  }
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, double(w) / h, true);
  engine::DrawOptions opt;
  if (!(*r)->draw((*t)->view(), cam, opt)) return 2;  // warm-up

  editor::DeformTool tool;
  if (Status s = tool.lock(doc, NodeIndex(grab)); !s) { std::fprintf(stderr, "%s\n", s.error().to_string().c_str()); return 2; }
  auto a = std::chrono::steady_clock::now();
  if (Status s = tool.press(doc, editor::Handle::kArrow, panel, criteria); !s) {
    std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
    return 2;
  }
  const double press_ms = ms_since(a);
  const double size = std::sqrt(sorted[want]) * 0.2;
  std::vector<double> drag_ms, show_ms, glyph_ms, draw_ms, frame_ms;
  for (unsigned k = 1; k <= steps; ++k) {
    const auto f0 = std::chrono::steady_clock::now();
    if (!tool.drag({size * k / steps, 0, 0})) return 2;
    drag_ms.push_back(ms_since(f0));
    auto b = std::chrono::steady_clock::now();
    if (!(*r)->show_positions(tool.preview_x(), tool.preview_y(), tool.preview_z(), tool.preview_nodes())) return 2;
    show_ms.push_back(ms_since(b));
    b = std::chrono::steady_clock::now();
    const quality::QualityEvaluator& q = tool.session().preview_quality();
    if (!(*r)->set_quality(q.failed(), q.warned(), q.metrics().shape)) return 2;
    glyph_ms.push_back(ms_since(b));
    b = std::chrono::steady_clock::now();
    if (!(*r)->draw((*t)->view(), cam, opt)) return 2;
    draw_ms.push_back(ms_since(b));
    frame_ms.push_back(ms_since(f0));
  }
  // Release: the step applied, the document's quality updated, the renderer brought up to date
  // the way the editor's upload does it (moved nodes, glyphs).
  const std::uint64_t before = doc.versions().positions;
  a = std::chrono::steady_clock::now();
  // As the editor does: the preview's nodes back first, so the upload writes the moved ones only.
  if (!(*r)->show_model_positions()) return 2;
  Result<editor::ReleaseReport> rel = tool.release(doc);
  if (!rel) { std::fprintf(stderr, "%s\n", rel.error().to_string().c_str()); return 2; }
  const double apply_ms = ms_since(a);  // with the override's end
  const quality::QualityEvaluator& q = doc.quality(criteria);
  const double quality_ms = ms_since(a) - apply_ms;
  const std::optional<std::vector<std::uint32_t>> moved = doc.nodes_moved_since(before);
  if (!moved || !(*r)->update_moved(m, doc.topology(), *moved)) return 2;
  if (!(*r)->set_quality(q.failed(), q.warned(), q.metrics().shape)) return 2;
  if (!(*r)->draw((*t)->view(), cam, opt)) return 2;
  const double release_ms = ms_since(a);
  std::printf("device %s, %ux%u, CPU threads %d; %zu shells, %zu nodes, %zu selected, region %zu nodes, %zu moved\n",
              (*ctx)->device_name().c_str(), w, h, tbb::info::default_concurrency(), m.shells.size(), m.nodes.size(),
              selected,
              tool.region().empty() ? std::size_t(0) : std::size_t(std::count(tool.region().begin(), tool.region().end(), 1)),
              rel->deform.nodes_moved);
  std::printf("press (grab + weights + position copy) %.1f ms\n", press_ms);
  std::printf("drag frame (median of %u): %.1f ms = drag %.1f + show_positions %.1f + set_quality %.1f + draw %.1f\n", steps,
              median(frame_ms), median(drag_ms), median(show_ms), median(glyph_ms), median(draw_ms));
  std::printf("release to updated model and view: %.1f ms (apply %.1f, quality %.1f, upload + draw %.1f)\n", release_ms,
              apply_ms, quality_ms, release_ms - apply_ms - quality_ms);
  return 0;
}
