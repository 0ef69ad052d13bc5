// ID-buffer pick pass on lavapipe: probe pixels decode to the elements drawn there.
#include <doctest/doctest.h>

#include <glm/glm.hpp>

#include "core/generate/generate.h"
#include "core/camera/camera.h"
#include "engine/context.h"
#include "engine/pick.h"
#include "engine/renderer.h"
#include "engine/target.h"
#include "tests/engine/scene.h"

namespace mw::engine {
namespace {

constexpr std::uint32_t kSize = 128;

using test::Scene;

void make_scene(Scene& s) { test::make_scene(s, kSize, kSize); }

Model plate() {
  generate::Options o;
  o.preset = generate::Preset::kPlate;
  o.element_size = 25;  // 8 x 8 shells on the 200 mm plate: each about 15 pixels wide
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  return std::move(g->model);
}

TEST_CASE("pick: element centroids seen from the top decode to their element label") {
  Scene s;
  make_scene(s);
  const Model m = plate();
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kTop, 1.0, false);
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  auto ids = s.target->read_ids();
  REQUIRE(ids.ok());
  std::size_t checked = 0;
  for (std::uint32_t e = 0; e < m.shells.size(); ++e) {
    glm::dvec3 c(0);
    for (std::uint32_t n : m.shells.nodes[e]) c += glm::dvec3(m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]);
    c *= 0.25;
    const glm::dvec2 p = project_to_pixel(cam, c, kSize, kSize);
    const auto px = static_cast<std::uint32_t>(p.x), py = static_cast<std::uint32_t>(p.y);
    REQUIRE(px < kSize);
    REQUIRE(py < kSize);
    const std::uint32_t got = element_from_id((*ids)[py * kSize + px]);
    REQUIRE(got != kNoIndex);
    CHECK(m.shells.label[got] == m.shells.label[e]);
    ++checked;
  }
  CHECK(checked == m.shells.size());
  // Corners of the image lie outside the plate's bounding sphere fit: nothing drawn there.
  CHECK((*ids)[0] == 0);
}

TEST_CASE("pick: a rectangle read-back equals the same pixels of the full ID image") {
  Scene s;
  make_scene(s);
  const Model m = plate();
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, 1.0, true);
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  auto all = s.target->read_ids();
  auto rect = s.target->read_ids(40, 50, 17, 9);
  REQUIRE(all.ok());
  REQUIRE(rect.ok());
  for (std::uint32_t y = 0; y < 9; ++y)
    for (std::uint32_t x = 0; x < 17; ++x) CHECK((*rect)[y * 17 + x] == (*all)[(50 + y) * kSize + 40 + x]);
}

TEST_CASE("pick: the nearest node of a picked element is the corner closest on screen") {
  Scene s;
  make_scene(s);
  const Model m = plate();
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kTop, 1.0, false);
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  const std::uint32_t e = 27;
  const std::uint32_t n0 = m.shells.nodes[e][0], n2 = m.shells.nodes[e][2];
  // A pixel a quarter of the way from corner 0 to corner 2.
  const glm::dvec2 a = project_to_pixel(cam, {m.nodes.x[n0], m.nodes.y[n0], m.nodes.z[n0]}, kSize, kSize);
  const glm::dvec2 b = project_to_pixel(cam, {m.nodes.x[n2], m.nodes.y[n2], m.nodes.z[n2]}, kSize, kSize);
  const glm::dvec2 p = a + 0.25 * (b - a);
  auto id = s.target->read_ids(std::uint32_t(p.x), std::uint32_t(p.y), 1, 1);
  REQUIRE(id.ok());
  const std::uint32_t picked = element_from_id((*id)[0]);
  REQUIRE(picked == e);
  CHECK(nearest_node(m, cam, kSize, kSize, picked, p.x, p.y) == n0);
}

TEST_CASE("partial upload: moving some nodes draws the same IDs as a full upload") {
  Scene s;
  make_scene(s);
  Model m = plate();
  const Topology topo = build_topology(m);
  REQUIRE(s.renderer->update(m, topo).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kTop, 1.0, false);
  // Drag a block of nodes sideways by half an element: the picture must change.
  std::vector<std::uint32_t> moved;
  for (std::uint32_t i = 0; i < m.nodes.size(); i += 3) moved.push_back(i);
  for (std::uint32_t i : moved) m.nodes.x[i] += 6.0;
  m.touch_positions();
  auto bytes = s.renderer->update_moved(m, topo, moved);
  REQUIRE(bytes.ok());
  CHECK(*bytes == moved.size() * 3 * sizeof(float));
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  auto partial = s.target->read_ids();
  REQUIRE(partial.ok());
  // Nothing changed since: nothing is uploaded again.
  auto again = s.renderer->update_moved(m, topo, moved);
  REQUIRE(again.ok());
  CHECK(*again == 0);
  Scene fresh;
  make_scene(fresh);
  REQUIRE(fresh.renderer->update(m, topo).ok());
  REQUIRE(fresh.renderer->draw(fresh.target->view(), cam).ok());
  auto full = fresh.target->read_ids();
  REQUIRE(full.ok());
  CHECK(*partial == *full);
}

TEST_CASE("selection: selected nodes are white octahedra, over the surface and through it") {
  Scene s;
  make_scene(s);
  const Model m = plate();
  const Topology topo = build_topology(m);
  REQUIRE(s.renderer->update(m, topo).ok());
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kTop, 1.0, false);
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  auto ids_before = s.target->read_ids();
  REQUIRE(ids_before.ok());
  // Every fifth interior node (corners of four shells, away from the frame).
  std::vector<std::uint32_t> sel;
  for (std::uint32_t i = 0; i < m.nodes.size(); i += 5) {
    const glm::dvec2 p = project_to_pixel(cam, {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}, kSize, kSize);
    if (p.x > 8 && p.y > 8 && p.x < kSize - 8 && p.y < kSize - 8) sel.push_back(i);
  }
  REQUIRE(sel.size() > 5);
  REQUIRE(s.renderer->set_selected_nodes(sel).ok());
  DrawOptions opt;
  opt.edges = false;
  opt.features = false;
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto color = s.target->read_color();
  auto ids = s.target->read_ids();
  REQUIRE(color.ok());
  REQUIRE(ids.ok());
  for (std::uint32_t i : sel) {
    const glm::dvec2 p = project_to_pixel(cam, {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}, kSize, kSize);
    // One pixel off the exact centre: the octahedron's facets meet there.
    const std::size_t px = std::size_t(p.y + 1) * kSize + std::size_t(p.x + 1);
    const int r = (*color)[4 * px], g = (*color)[4 * px + 1], b = (*color)[4 * px + 2];
    CHECK(r > 170);
    CHECK(std::abs(r - g) < 12);
    CHECK(std::abs(g - b) < 12);
  }
  // Node glyphs never write the ID image: picks still name the shells.
  CHECK(*ids == *ids_before);
}

}  // namespace
}  // namespace mw::engine
