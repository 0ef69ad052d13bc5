// Large node selections as point sprites (issue #16): the same nodes, drawn as sprites, cover the
// pixels the octahedra cover, white in front of the surface and see-through behind it.
#include <doctest/doctest.h>

#include <cstdlib>
#include <limits>
#include <vector>

#include "core/camera/camera.h"
#include "core/generate/generate.h"
#include "engine/renderer.h"
#include "tests/engine/scene.h"

namespace mw::engine {
namespace {

constexpr std::uint32_t kSize = 320;

struct Picture {
  std::vector<std::uint8_t> color;
  std::vector<std::uint32_t> ids;
};

Picture draw(test::Scene& s, const Camera& cam, const DrawOptions& opt) {
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto c = s.target->read_color();
  auto i = s.target->read_ids();
  REQUIRE(c.ok());
  REQUIRE(i.ok());
  return {std::move(*c), std::move(*i)};
}

bool differs(const Picture& a, const Picture& b, std::size_t px) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(a.color[4 * px + k]) - int(b.color[4 * px + k])) > 8) return true;
  return false;
}

bool white(const Picture& a, std::size_t px) {
  const int r = a.color[4 * px], g = a.color[4 * px + 1], b = a.color[4 * px + 2];
  return r > 170 && std::abs(r - g) < 12 && std::abs(g - b) < 12;
}

TEST_CASE("selection sprites: above the threshold the nodes cover the octahedra's pixels, seen and see-through") {
  test::Scene s;
  test::make_scene(s, kSize, kSize);
  REQUIRE(s.ctx->large_points());  // lavapipe has it; without it the renderer keeps octahedra
  generate::Options o;
  o.preset = generate::Preset::kRail;
  o.element_size = 12;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const Model& m = g->model;
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  // Every third node: front and back walls of the hat, so some lie behind the surface.
  std::vector<std::uint32_t> sel;
  for (std::uint32_t i = 0; i < m.nodes.size(); i += 3) sel.push_back(i);
  REQUIRE(s.renderer->set_selected_nodes(sel).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, 1.0, true);
  DrawOptions opt;
  opt.edges = false;
  opt.features = false;
  opt.node_radius_pixels = 2.5f;
  opt.selection = false;
  const Picture base = draw(s, cam, opt);
  opt.selection = true;
  opt.node_sprite_threshold = std::numeric_limits<std::uint32_t>::max();
  const Picture octahedra = draw(s, cam, opt);
  opt.node_sprite_threshold = 0;
  const Picture sprites = draw(s, cam, opt);

  std::size_t oct = 0, spr = 0, both = 0, oct_white = 0, spr_white = 0, oct_faint = 0, spr_faint = 0;
  for (std::size_t px = 0; px < std::size_t(kSize) * kSize; ++px) {
    const bool a = differs(octahedra, base, px), b = differs(sprites, base, px);
    oct += a;
    spr += b;
    both += a && b;
    oct_white += a && white(octahedra, px);
    spr_white += b && white(sprites, px);
    oct_faint += a && !white(octahedra, px);  // behind the surface: blended over it
    spr_faint += b && !white(sprites, px);
  }
  CAPTURE(oct);
  CAPTURE(spr);
  CAPTURE(both);
  CAPTURE(oct_white);
  CAPTURE(spr_white);
  CAPTURE(oct_faint);
  CAPTURE(spr_faint);
  MESSAGE("changed pixels: octahedra " << oct << " (white " << oct_white << "), sprites " << spr << " (white "
          << spr_white << "), both " << both << "; see-through: octahedra " << oct_faint << ", sprites " << spr_faint);
  REQUIRE(oct > 500);
  CHECK(double(spr) > 0.7 * double(oct));
  CHECK(double(spr) < 1.3 * double(oct));
  CHECK(double(both) > 0.6 * double(oct));  // where the octahedra were
  CHECK(double(spr_white) > 0.6 * double(oct_white));
  CHECK(double(spr_white) < 1.4 * double(oct_white));
  REQUIRE(oct_faint > 50);
  CHECK(double(spr_faint) > 0.5 * double(oct_faint));
  CHECK(double(spr_faint) < 2.0 * double(oct_faint));
  // Node markers never write the ID image: picks still name the shells.
  CHECK(sprites.ids == base.ids);
  CHECK(octahedra.ids == base.ids);
}

TEST_CASE("selection sprites: below the threshold the octahedra are drawn as before") {
  test::Scene s;
  test::make_scene(s, kSize, kSize);
  generate::Options o;
  o.preset = generate::Preset::kRail;
  o.element_size = 12;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const Model& m = g->model;
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  std::vector<std::uint32_t> sel;
  for (std::uint32_t i = 0; i < m.nodes.size(); i += 3) sel.push_back(i);
  REQUIRE(s.renderer->set_selected_nodes(sel).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, 1.0, true);
  DrawOptions opt;
  opt.node_sprite_threshold = std::numeric_limits<std::uint32_t>::max();
  const Picture octahedra = draw(s, cam, opt);
  opt.node_sprite_threshold = std::uint32_t(sel.size()) + 1;  // just above this selection
  const Picture below = draw(s, cam, opt);
  CHECK(below.color == octahedra.color);
  CHECK(DrawOptions{}.node_sprite_threshold == 4096);
}

}  // namespace
}  // namespace mw::engine
