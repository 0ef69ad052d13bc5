// Level of detail for large models (engine/lod.h): the clustering itself, the picture it gives
// against drawing every shell, exact picking through draw_exact, quality markers, and cluster
// means that follow partial uploads.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "core/camera/camera.h"
#include "core/generate/generate.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "engine/context.h"
#include "engine/lod.h"
#include "engine/renderer.h"
#include "engine/target.h"
#include "tests/engine/scene.h"

namespace mw::engine {
namespace {

constexpr std::uint32_t kW = 320, kH = 240;

Model assembly(double noise) {
  generate::Options o;
  o.preset = generate::Preset::kAssembly;
  o.target_elements = 100'000;
  o.noise = noise;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  return std::move(g->model);
}

std::vector<float> float_positions(const Model& m) {
  std::vector<float> p(m.nodes.size() * 3);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    p[3 * i] = float(m.nodes.x[i]);
    p[3 * i + 1] = float(m.nodes.y[i]);
    p[3 * i + 2] = float(m.nodes.z[i]);
  }
  return p;
}

// The free edges as emphasised edges (node a, node b, class, 0), so feature weights are used.
std::vector<std::uint32_t> free_edges(const Model& m) {
  const Topology topo = build_topology(m);
  std::vector<std::uint32_t> f;
  for (std::uint32_t e : topo.boundary_edges) {
    const std::uint32_t v[4] = {topo.edge_nodes[e][0], topo.edge_nodes[e][1], 2, 0};
    f.insert(f.end(), v, v + 4);
  }
  return f;
}

std::vector<std::uint32_t> fill_index(const Model& m) {
  std::vector<std::uint32_t> f;
  for (const auto& n : m.shells.nodes) {
    const std::uint32_t t[6] = {n[0], n[1], n[2], n[0], n[2], n[3]};
    f.insert(f.end(), t, t + 6);
  }
  return f;
}

using test::Scene;

void make_scene(Scene& s) { test::make_scene(s, kW, kH); }

// Pixels that are not the white background.
std::vector<bool> covered(const std::vector<std::uint8_t>& rgba) {
  std::vector<bool> c(rgba.size() / 4);
  for (std::size_t i = 0; i < c.size(); ++i)
    c[i] = !(rgba[4 * i] == 255 && rgba[4 * i + 1] == 255 && rgba[4 * i + 2] == 255);
  return c;
}

TEST_CASE("lod: nested levels, fewer triangles each, every triangle names a real shell") {
  const Model m = assembly(0.0);
  const std::vector<float> p = float_positions(m);
  const std::vector<std::uint32_t> f = fill_index(m);
  const std::vector<std::uint32_t> features = free_edges(m);
  REQUIRE(!features.empty());
  const ShellLod lod = ShellLod::build(p, f, features);
  REQUIRE(lod.levels().size() >= 4);
  CHECK(lod.base_edge() > 0);
  std::size_t below_tris = 2 * m.shells.size(), below_clusters = m.nodes.size();
  for (std::size_t k = 0; k < lod.levels().size(); ++k) {
    const LodLevel& l = lod.levels()[k];
    CAPTURE(k);
    CHECK(l.from_below.size() == below_clusters);
    CHECK(l.clusters() < below_clusters);
    CHECK(l.triangles() < below_tris);
    CHECK(l.tris.size() == 3 * std::size_t(l.triangles()));
    CHECK(std::all_of(l.tris.begin(), l.tris.end(), [&](std::uint32_t c) { return c < l.clusters(); }));
    CHECK(std::all_of(l.tri_shell.begin(), l.tri_shell.end(), [&](std::uint32_t e) { return e < m.shells.size(); }));
    std::size_t members = 0;
    for (std::uint32_t c : l.count) members += c;
    CHECK(members == m.nodes.size());
    if (k > 0) CHECK(l.cell_size > lod.levels()[k - 1].cell_size);
    CHECK(l.features.size() % 4 == 0);
    CHECK(std::all_of(l.features.begin(), l.features.end(), [&](std::uint32_t c) { return c < std::max(l.clusters(), 3u); }));
    below_tris = l.triangles();
    below_clusters = l.clusters();
  }
  // A cluster's mean lies within a few cells of each of its nodes (nested cells, sqrt(2) apart).
  const int top = int(lod.levels().size());
  for (std::uint32_t n = 0; n < m.nodes.size(); n += 97) {
    for (int k = 1; k <= top; ++k) {
      float c[3];
      lod.mean(k, lod.cluster_of(n, k), c);
      const double d = std::hypot(c[0] - p[3 * n], c[1] - p[3 * n + 1], c[2] - p[3 * n + 2]);
      CHECK(d <= 4 * lod.levels()[std::size_t(k - 1)].cell_size);
    }
  }
}

TEST_CASE("lod: moving nodes moves the cluster means as a fresh computation does") {
  const Model m = assembly(0.0);
  std::vector<float> p = float_positions(m);
  ShellLod lod = ShellLod::build(p, fill_index(m), free_edges(m));
  REQUIRE(!lod.levels().empty());
  std::vector<std::uint32_t> moved;
  std::vector<float> old_xyz, new_xyz;
  for (std::uint32_t n = 1000; n < 6000; ++n) {
    moved.push_back(n);
    old_xyz.insert(old_xyz.end(), p.begin() + 3 * n, p.begin() + 3 * n + 3);
    p[3 * n + 2] += 25.0f;
    new_xyz.insert(new_xyz.end(), p.begin() + 3 * n, p.begin() + 3 * n + 3);
  }
  std::vector<std::vector<std::uint32_t>> touched;
  const ShellLod unmoved = lod;
  lod.move_nodes(moved, old_xyz, new_xyz, touched);
  REQUIRE(touched.size() == lod.levels().size());
  ShellLod fresh = lod;
  fresh.compute_positions(p);
  for (std::size_t k = 0; k < lod.levels().size(); ++k) {
    std::size_t lifted = 0;
    for (std::uint32_t c = 0; c < lod.levels()[k].clusters(); c += 7) {
      float a[3], b[3], before[3];
      lod.mean(int(k) + 1, c, a);
      fresh.mean(int(k) + 1, c, b);
      for (int i = 0; i < 3; ++i) CHECK(std::abs(a[i] - b[i]) < 1e-3f);
      unmoved.mean(int(k) + 1, c, before);
      lifted += a[2] > before[2] + 1e-3f;
    }
    CHECK(lifted > 0);  // the means did move
  }
}

TEST_CASE("lod: a far view draws a level of detail that looks like every shell drawn") {
  Scene s;
  make_scene(s);
  const Model m = assembly(0.0);
  const Topology topo = build_topology(m);
  REQUIRE(s.renderer->update(m, topo).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, double(kW) / kH, true);
  DrawOptions full;
  full.lod_pixels = 0;
  DrawOptions lod;
  const int level = s.renderer->lod_level(cam, kW, kH, lod);
  REQUIRE(level > 0);
  CHECK(s.renderer->lod_level(cam, kW, kH, full) == 0);
  // Orthographic, both sides of the switch: shells of 5 pixels are drawn themselves, shells of
  // 0.45 pixels as the level whose cells are at most lod_pixels (4): 2^((k-1)/2) * 0.9 px <= 4.
  const double edge = s.renderer->lod().base_edge();
  Camera ortho = fit_camera(m.bounding_box(), ViewPreset::kIso, double(kW) / kH, false);
  ortho.ortho_height = kH * edge / 5.0;
  CHECK(s.renderer->lod_level(ortho, kW, kH, lod) == 0);
  ortho.ortho_height = kH * edge / 0.45;
  CHECK(s.renderer->lod_level(ortho, kW, kH, lod) == 5);
  REQUIRE(s.renderer->draw(s.target->view(), cam, full).ok());
  auto a = s.target->read_color();
  auto ids_full = s.target->read_ids();
  REQUIRE(s.renderer->draw(s.target->view(), cam, lod).ok());
  auto b = s.target->read_color();
  REQUIRE((a.ok() && b.ok() && ids_full.ok()));
  const std::vector<bool> ca = covered(*a), cb = covered(*b);
  std::size_t on = 0, differ = 0, colour_far = 0;
  for (std::size_t i = 0; i < ca.size(); ++i) {
    on += ca[i];
    differ += ca[i] != cb[i];
    if (ca[i] && cb[i]) {
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int((*a)[4 * i + c]) - int((*b)[4 * i + c])));
      colour_far += d > 48;
    }
  }
  REQUIRE(on > 2000);
  // The silhouette agrees but for the outline pixels, and the colours (part, shading) match.
  CHECK(double(differ) / double(on) < 0.05);
  CHECK(double(colour_far) / double(on) < 0.12);

  SUBCASE("draw_exact gives the IDs of drawing every shell inside the pick rectangle") {
    const std::uint32_t x = kW / 2 - 20, y = kH / 2 - 16, w = 40, h = 32;
    REQUIRE(s.renderer->draw_exact(s.target->view(), cam, lod, x, y, w, h).ok());
    auto exact = s.target->read_ids(x, y, w, h);
    REQUIRE(exact.ok());
    std::size_t same = 0, hit = 0;
    for (std::uint32_t j = 0; j < h; ++j)
      for (std::uint32_t i = 0; i < w; ++i) {
        const std::uint32_t want = (*ids_full)[(y + j) * kW + (x + i)];
        same += (*exact)[j * w + i] == want;
        hit += want != 0;
      }
    CHECK(hit > 0);
    CHECK(same == w * h);
  }
  SUBCASE("the ID image of a level of detail names shells of the part drawn there") {
    auto ids = s.target->read_ids();
    REQUIRE(ids.ok());
    std::size_t both = 0, same_part = 0;
    for (std::size_t i = 0; i < ids->size(); ++i) {
      const std::uint32_t u = (*ids)[i], v = (*ids_full)[i];
      if (u == 0 || v == 0) continue;
      ++both;
      same_part += m.shells.part[u - 1] == m.shells.part[v - 1];
    }
    REQUIRE(both > 1000);
    CHECK(double(same_part) / double(both) > 0.9);
  }
}

TEST_CASE("lod: flagged shells show as compute-shader markers, one per flagged cluster; none once cleared") {
  Scene s;
  make_scene(s);
  const Model m = assembly(0.3);
  const Topology topo = build_topology(m);
  REQUIRE(s.renderer->update(m, topo).ok());
  quality::QualityEvaluator q;
  q.evaluate(m, topo, quality::crash_preset());
  std::size_t flagged = 0;
  for (std::size_t e = 0; e < m.shells.size(); ++e) flagged += (q.failed()[e] | q.warned()[e]) != 0;
  REQUIRE(flagged > 100);
  REQUIRE(s.renderer->set_quality(q.failed(), q.warned(), q.metrics().shape).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, double(kW) / kH, true);
  DrawOptions opt;
  REQUIRE(s.renderer->lod_level(cam, kW, kH, opt) > 0);
  auto count_red = [&]() {
    auto rgba = s.target->read_color();
    REQUIRE(rgba.ok());
    std::size_t red = 0;
    for (std::size_t i = 0; i < rgba->size(); i += 4) red += (*rgba)[i] > 200 && (*rgba)[i + 1] < 40 && (*rgba)[i + 2] < 40;
    return red;
  };
  const int level = s.renderer->lod_level(cam, kW, kH, opt);
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  // The compute pass wrote one marker per cluster that holds a flagged shell (a shell belongs
  // to the cluster of its first node), counted here on the CPU.
  std::vector<bool> marked(s.renderer->lod().levels()[std::size_t(level - 1)].clusters(), false);
  for (std::size_t e = 0; e < m.shells.size(); ++e)
    if ((q.failed()[e] | q.warned()[e]) != 0) marked[s.renderer->lod().cluster_of(m.shells.nodes[e][0], level)] = true;
  const std::uint32_t markers = s.renderer->last_glyph_count();
  CHECK(markers == std::size_t(std::count(marked.begin(), marked.end(), true)));
  CHECK(markers > 0);
  CHECK(markers <= flagged);
  CHECK(count_red() > 20);
  s.renderer->clear_quality();
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  CHECK(s.renderer->last_glyph_count() == 0);
  CHECK(count_red() == 0);
}

TEST_CASE("lod: a far view shows a shell field by the worst shells, either way round") {
  Scene s;
  make_scene(s);
  const Model m = assembly(0.0);
  const Topology topo = build_topology(m);
  REQUIRE(s.renderer->update(m, topo).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, double(kW) / kH, true);
  DrawOptions opt;
  REQUIRE(s.renderer->lod_level(cam, kW, kH, opt) > 0);
  opt.field = {FieldLocation::kShell, 0.0f, 1.0f, 0.5f};
  // Every 500th shell is bad (1), the rest good (0, drawn plain grey below the threshold).
  std::vector<float> v(m.shells.size(), 0.0f);
  for (std::size_t e = 0; e < v.size(); e += 500) v[e] = 1.0f;
  auto coloured = [&]() {
    auto rgba = s.target->read_color();
    REQUIRE(rgba.ok());
    std::size_t n = 0;  // pixels not grey-shaded and not background: the colour map's top (red)
    for (std::size_t i = 0; i < rgba->size(); i += 4)
      n += (*rgba)[i] > (*rgba)[i + 2] + 40 && (*rgba)[i] > (*rgba)[i + 1] + 40;
    return n;
  };
  REQUIRE(s.renderer->set_field(v).ok());
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  const std::size_t high_worst = coloured();
  CHECK(high_worst > 100);
  // The same field read as "low is worse": the bad shells are the good ones now, no red.
  opt.field.low_is_worse = true;
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  CHECK(coloured() * 10 < high_worst);
  // Inverted values with low_is_worse: every 500th shell low (0) again shows.
  for (float& x : v) x = 1.0f - x;
  opt.field = {FieldLocation::kShell, 0.0f, 1.0f, -std::numeric_limits<float>::infinity()};
  opt.field.low_is_worse = true;
  REQUIRE(s.renderer->set_field(v).ok());
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto rgba = s.target->read_color();
  REQUIRE(rgba.ok());
  std::size_t blue = 0;  // the colour map's bottom
  for (std::size_t i = 0; i < rgba->size(); i += 4) blue += (*rgba)[i + 2] > (*rgba)[i] + 60 && (*rgba)[i + 2] > (*rgba)[i + 1] + 60;
  CHECK(blue > 100);
}

TEST_CASE("lod: a partial upload moves the level of detail like a full one") {
  Scene s;
  make_scene(s);
  Model m = assembly(0.0);
  const Topology topo = build_topology(m);
  REQUIRE(s.renderer->update(m, topo).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, double(kW) / kH, true);
  DrawOptions opt;
  REQUIRE(s.renderer->lod_level(cam, kW, kH, opt) > 0);
  // Lift part 0's nodes by 40 mm (a drag), uploaded as moved nodes.
  std::vector<std::uint32_t> moved;
  std::vector<bool> seen(m.nodes.size(), false);
  for (std::size_t e = 0; e < m.shells.size(); ++e)
    if (m.shells.part[e] == 0)
      for (std::uint32_t n : m.shells.nodes[e])
        if (!seen[n]) {
          seen[n] = true;
          moved.push_back(n);
        }
  REQUIRE(!moved.empty());
  for (std::uint32_t n : moved) m.nodes.z[n] += 40.0;
  m.touch_positions();
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto before = s.target->read_color();
  REQUIRE(s.renderer->update_moved(m, topo, moved).ok());
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto partial = s.target->read_color();
  m.touch_positions();  // the same positions, uploaded whole: the cluster means from scratch
  REQUIRE(s.renderer->update(m, topo).ok());
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto full = s.target->read_color();
  REQUIRE((before.ok() && partial.ok() && full.ok()));
  std::size_t differ = 0, moved_pixels = 0;
  for (std::size_t i = 0; i < full->size(); i += 4) {
    bool d = false, b = false;
    for (int c = 0; c < 3; ++c) {
      d |= std::abs(int((*partial)[i + c]) - int((*full)[i + c])) > 8;
      b |= (*before)[i + c] != (*full)[i + c];
    }
    differ += d;
    moved_pixels += b;
  }
  CHECK(moved_pixels > 200);  // the lift shows
  CHECK(differ <= 2);         // and the partial upload drew it as a full one does
}

}  // namespace
}  // namespace mw::engine
