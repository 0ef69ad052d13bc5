// The renderer's ID image (lavapipe) and the Embree one of core/select/visibility.h are
// interchangeable: the same shell at nearly every pixel, and the visible-only query gives the
// brute-force answer from either.
#include <doctest/doctest.h>

#include <string>

#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/select/visibility.h"
#include "core/topology/topology.h"
#include "tests/engine/scene.h"
#include "tests/support/test_paths.h"
#include "tests/visibility/visibility_support.h"

namespace mw::engine {
namespace {

constexpr std::uint32_t kW = 320, kH = 240;

// Whether `v` appears in `img` within `r` pixels of (x, y).
bool near_value(const std::vector<std::uint32_t>& img, long x, long y, int r, std::uint32_t v) {
  for (long dy = -r; dy <= r; ++dy)
    for (long dx = -r; dx <= r; ++dx) {
      const long xx = x + dx, yy = y + dy;
      if (xx >= 0 && yy >= 0 && xx < long(kW) && yy < long(kH) && img[std::size_t(yy) * kW + std::size_t(xx)] == v)
        return true;
    }
  return false;
}

// Whether ID values a and b name two shells with a common corner (the edge between them runs
// by the pixel centre).
bool adjacent(const Model& m, std::uint32_t a, std::uint32_t b) {
  if (a == 0 || b == 0) return false;
  for (std::uint32_t p : m.shells.nodes[a - 1])
    for (std::uint32_t q : m.shells.nodes[b - 1])
      if (p == q) return true;
  return false;
}

void compare_on(const Model& m, const char* what) {
  test::Scene s;
  test::make_scene(s, kW, kH);
  const Topology topo = build_topology(m);
  REQUIRE(s.renderer->update(m, topo).ok());
  auto vis = select::VisibilityScene::build(m);
  REQUIRE(vis.ok());
  const std::vector<std::uint8_t> all(m.nodes.size(), 1);
  for (ViewPreset v : {ViewPreset::kIso, ViewPreset::kFront, ViewPreset::kTop, ViewPreset::kSide})
    for (bool perspective : {true, false}) {
      CAPTURE(std::string(what));
      INFO(what);
      CAPTURE(int(v));
      CAPTURE(perspective);
      const select::View view = mw::test::render_view(m, v, kW, kH, perspective);
      DrawOptions opt;
      opt.lod_pixels = 0;  // every shell: exact IDs
      REQUIRE(s.renderer->draw(s.target->view(), view.camera, opt).ok());
      auto gpu = s.target->read_ids();
      REQUIRE(gpu.ok());
      const std::vector<std::uint32_t> cpu = vis->render_ids(view);
      std::size_t differ = 0, far = 0, drawn = 0;
      for (long y = 0; y < long(kH); ++y)
        for (long x = 0; x < long(kW); ++x) {
          const std::size_t i = std::size_t(y) * kW + std::size_t(x);
          drawn += (*gpu)[i] != 0;
          if ((*gpu)[i] == cpu[i]) continue;
          ++differ;
          const bool f = !adjacent(m, (*gpu)[i], cpu[i]) &&
                         (!near_value(cpu, x, y, mw::test::kIdEdgePixels, (*gpu)[i]) ||
                          !near_value(*gpu, x, y, mw::test::kIdEdgePixels, cpu[i]));
          far += f;
        }
      MESSAGE(std::string(what) << " view " << int(v) << (perspective ? " persp" : " ortho") << ": " << differ << " of "
                   << drawn << " drawn pixels differ, " << far << " not at a shell edge");
      CHECK(drawn > kW * kH / 20);
      CHECK(double(differ) <= mw::test::kIdDifferShare * double(drawn));
      CHECK(double(far) <= mw::test::kIdSliverShare * double(drawn));
      // The query from the renderer's image: the brute-force answer but for the known class.
      const std::vector<std::uint8_t> fast = select::visible_nodes(*vis, m, topo, view, *gpu, all);
      const std::vector<std::uint8_t> ref = select::visible_nodes_reference(*vis, m, topo, view, all);
      std::size_t disagree = 0;
      for (std::size_t i = 0; i < fast.size(); ++i) {
        if (fast[i] == ref[i]) continue;
        ++disagree;
        CHECK(fast[i] == 1);
      }
      CHECK(disagree <= mw::test::kMaxDisagreeAbs);
    }
}

TEST_CASE("visibility IDs: the renderer and Embree name the same shells on the generated sample") {
  generate::Options o;
  o.preset = generate::Preset::kSample;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  compare_on(g->model, "sample");
}

TEST_CASE("visibility IDs: the renderer and Embree name the same shells on a real deck") {
  auto deck = io::read_deck(mw::test::model_path("lsdyna/car6_crash_v3.k"));
  if (!deck) {
    MESSAGE("skipped: " << deck.error().message);
    return;
  }
  compare_on(deck->model, "car6_crash_v3");
}

}  // namespace
}  // namespace mw::engine
