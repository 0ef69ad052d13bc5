// Solids, beams, springs and masses on lavapipe (engine/renderer_others.cpp): a solid-only
// model has model pixels, segments and points are drawn in their part colours, a field view
// draws them neutral grey, and the shells' ID image stays exact beside them. And the editor's
// two synchronized views (reference | edited) each fit the whole model (under xvfb-run).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/generate/generate.h"

#include "core/camera/camera.h"
#include "core/io/deck_io.h"
#include "core/topology/topology.h"
#include "engine/pick.h"
#include "tests/engine/scene.h"
#ifdef MW_EDITOR_PATH
#include "tests/engine/editor_session.h"
#endif
#include "tests/support/test_paths.h"

namespace mw::engine {
namespace {

constexpr std::uint32_t kSize = 128;

// Pixels that differ from the white background (any channel below 250 of 255).
std::size_t model_pixels(const std::vector<std::uint8_t>& rgba) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) n += rgba[i] < 250 || rgba[i + 1] < 250 || rgba[i + 2] < 250;
  return n;
}

// Pixels whose colour is near `c` (0..1 RGB, up to `scale` darker) within 12 of 255 a channel.
std::size_t pixels_like(const std::vector<std::uint8_t>& rgba, std::array<float, 4> c, float scale) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) {
    bool near = true;
    for (int k = 0; k < 3; ++k) near = near && std::abs(int(rgba[i + k]) - int(std::lround(c[k] * scale * 255))) <= 12;
    n += near;
  }
  return n;
}

// A unit hexahedron at x in [x0, x0 + 1] (part `part`) appended to `m`.
void add_hexa(Model& m, double x0, std::uint32_t part) {
  std::uint32_t n[8];
  for (int k = 0; k < 8; ++k) {
    const double x = x0 + ((k == 1 || k == 2 || k == 5 || k == 6) ? 1 : 0), y = (k % 4 >= 2) ? 1 : 0, z = k >= 4 ? 1 : 0;
    n[k] = m.nodes.add(Label(m.nodes.size() + 1), x, y, z);
  }
  m.others.add(Label(m.others.size() + 1), m.others.kind_index("ELEMENT_SOLID"), part, n);
}

}  // namespace

TEST_CASE("render: a solid-only deck has model pixels and names no shell in the ID image") {
  auto deck = io::read_deck(mw::test::model_path("lsdyna/EXP_SC_JOINT_SCREW.key"));
  REQUIRE(deck.ok());
  Model m = deck->model;
  m.shells = Shells{};  // the screw's solids alone
  m.touch_topology();
  test::Scene s;
  test::make_scene(s, kSize, kSize);
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  CHECK(s.renderer->shell_count() == 0);
  CHECK(s.renderer->others().face_count() > 0);
  CHECK(s.renderer->others().geometry().solids == 336);
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kIso, 1.0, true);
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  auto color = s.target->read_color();
  auto ids = s.target->read_ids();
  REQUIRE(color.ok());
  REQUIRE(ids.ok());
  CHECK(model_pixels(*color) > kSize * kSize / 20);
  for (std::uint32_t id : *ids) REQUIRE(id == 0);
}

TEST_CASE("render: beams and masses are drawn as segments and points in their part colours") {
  Model m;
  m.parts.resize(3);
  for (int i = 0; i < 4; ++i) m.nodes.add(i + 1, 0, 10.0 * i, 0);
  const std::uint32_t seg[2][3] = {{0, 1, 3}, {1, 2, 3}};  // third node orients the beam
  m.others.add(1, m.others.kind_index("ELEMENT_BEAM"), 1, seg[0]);
  m.others.add(2, m.others.kind_index("ELEMENT_BEAM"), 1, seg[1]);
  const std::uint32_t mass[1] = {3};
  m.others.add(3, m.others.kind_index("ELEMENT_MASS"), 2, mass);
  test::Scene s;
  test::make_scene(s, kSize, kSize);
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  CHECK(s.renderer->others().line_count() == 2);
  CHECK(s.renderer->others().point_count() == 1);
  const Camera cam = fit_camera(m.bounding_box(), ViewPreset::kFront, 1.0, false);
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  auto color = s.target->read_color();
  REQUIRE(color.ok());
  // Segments are 2 pixels wide over about half the image height, darkened part colour 1.
  CHECK(pixels_like(*color, part_color(1), 0.7f) > kSize / 2);
  // The mass is a dot of about 3.5 pixels radius in part colour 2.
  CHECK(pixels_like(*color, part_color(2), 1.0f) >= 8);
}

TEST_CASE("render: shell IDs stay exact beside a solid, and a field view draws the solid neutral") {
  Model shells_only;
  shells_only.parts.resize(2);
  const std::uint32_t a = shells_only.nodes.add(1, -2, 0, 0.5), b = shells_only.nodes.add(2, -1, 0, 0.5),
                      c = shells_only.nodes.add(3, -1, 1, 0.5), d = shells_only.nodes.add(4, -2, 1, 0.5);
  shells_only.shells.add(1, 0, {a, b, c, d}, ShellType::kQuad4);
  Model mixed = shells_only;
  add_hexa(mixed, 0.5, 1);
  const Camera cam = fit_camera(mixed.bounding_box(), ViewPreset::kTop, 1.0, false);

  test::Scene s;
  test::make_scene(s, kSize, kSize);
  REQUIRE(s.renderer->update(shells_only, build_topology(shells_only)).ok());
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  auto ids_shells = s.target->read_ids();
  REQUIRE(ids_shells.ok());
  REQUIRE(s.renderer->update(mixed, build_topology(mixed)).ok());
  REQUIRE(s.renderer->others().face_count() == 6);
  REQUIRE(s.renderer->draw(s.target->view(), cam).ok());
  auto ids_mixed = s.target->read_ids();
  auto color = s.target->read_color();
  REQUIRE(ids_mixed.ok());
  REQUIRE(color.ok());
  CHECK(*ids_mixed == *ids_shells);
  std::size_t shell_pixels = 0;
  for (std::uint32_t id : *ids_mixed) shell_pixels += element_from_id(id) == 0;
  CHECK(shell_pixels > 100);
  // The hexa's top face, in part colour 1 and lit, fills about a quarter of the image.
  const std::size_t colored = model_pixels(*color);
  CHECK(colored > shell_pixels + 300);

  // A shell field: the solid turns neutral grey (equal channels), the shell takes the map.
  const std::vector<float> field{1.0f};
  REQUIRE(s.renderer->set_field(field).ok());
  DrawOptions opt;
  opt.field = {FieldLocation::kShell, 0.0f, 2.0f};
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto field_color = s.target->read_color();
  REQUIRE(field_color.ok());
  std::size_t grey = 0;
  for (std::size_t i = 0; i < field_color->size(); i += 4) {
    const int r = (*field_color)[i], g = (*field_color)[i + 1], bl = (*field_color)[i + 2];
    grey += r < 240 && std::abs(r - g) <= 6 && std::abs(g - bl) <= 8 && (*ids_mixed)[i / 4] == 0;
  }
  CHECK(grey > 300);
}

#ifdef MW_EDITOR_PATH
TEST_CASE("editor: the two views (reference | edited) each show the whole rail, labelled") {
  if (!mw::test::have_xvfb()) return;
  // Long and thin (no noise): a view fitted to the full width clips it.
  const auto deck = mw::test::rail_deck("editor_views", generate::Options{}.noise);
  const auto shot = deck.parent_path() / "views.png";
  const mw::test::EditorRun run = mw::test::run_editor(deck, "--reference '" + deck.string() + "' --frames 4", shot);
  REQUIRE_MESSAGE(run.rc == 0, run.log);
  const mw::test::Image im = mw::test::load_png(shot);
  REQUIRE(im.w == 1400);
  const int vw = (im.w - mw::test::kEditorPanel) / 2;
  const unsigned char* bg = im.at(im.w - 1, im.h - 1);
  auto differs = [&](int x0, int x1, int y0, int y1) { return mw::test::pixels_unlike(im, bg, x0, x1, y0, y1); };
  for (int v = 0; v < 2; ++v) {
    INFO("view " << v);
    const int x0 = mw::test::kEditorPanel + v * vw, x1 = x0 + vw;
    CHECK(differs(x0, x1, 0, im.h) > 20000);  // the rail
    // Nothing of the model at the view's left and right borders (below the label): it is not clipped.
    CHECK(differs(x0 + 4, x0 + 10, 40, im.h) == 0);
    CHECK(differs(x1 - 10, x1 - 4, 40, im.h) == 0);
    CHECK(differs(x0 + 4, x0 + 80, 4, 28) > 40);  // the label's text
  }
}
#endif

}  // namespace mw::engine
