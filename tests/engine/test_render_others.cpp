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
}  // namespace mw::engine
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>
#pragma GCC diagnostic pop
namespace mw::engine {

TEST_CASE("editor: the two views (reference | edited) each show the whole rail, labelled") {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
    MESSAGE("xvfb-run not installed: editor window test skipped");
    return;
  }
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / "editor_views";
  std::filesystem::create_directories(dir);
  generate::Options o;
  o.preset = generate::Preset::kRail;  // long and thin: a view fitted to the full width clips it
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const auto deck = dir / "rail.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck).ok());
  const auto shot = dir / "views.png";
  std::filesystem::remove(shot);
  const std::string cmd = "VK_ICD_FILENAMES=" MW_LVP_ICD " xvfb-run -a -s '-screen 0 1400x820x24' '" MW_EDITOR_PATH
                          "' '" + deck.string() + "' --reference '" + deck.string() + "' --screenshot '" +
                          shot.string() + "' --frames 4 > '" + (dir / "editor.log").string() + "' 2>&1";
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "see " << (dir / "editor.log").string());
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(shot.string().c_str(), &w, &h, &n, 4);
  REQUIRE(px != nullptr);
  REQUIRE(w == 1400);
  constexpr int kPanel = 330;  // editor_main.cpp kPanelWidth
  const int vw = (w - kPanel) / 2;
  const unsigned char* bg = px + 4 * (std::size_t(h - 1) * std::size_t(w) + std::size_t(w - 1));
  auto differs = [&](int x0, int x1, int y0, int y1) {
    std::size_t k = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const unsigned char* p = px + 4 * (std::size_t(y) * std::size_t(w) + std::size_t(x));
        k += std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 30;
      }
    return k;
  };
  for (int v = 0; v < 2; ++v) {
    INFO("view " << v);
    const int x0 = kPanel + v * vw, x1 = x0 + vw;
    CHECK(differs(x0, x1, 0, h) > 20000);  // the rail
    // Nothing of the model at the view's left and right borders (below the label): it is not clipped.
    CHECK(differs(x0 + 4, x0 + 10, 40, h) == 0);
    CHECK(differs(x1 - 10, x1 - 4, 40, h) == 0);
    CHECK(differs(x0 + 4, x0 + 80, 4, 28) > 40);  // the label's text
  }
  stbi_image_free(px);
}
#endif

}  // namespace mw::engine
