// Pictures that read (issue #13): the model is framed in the space the legend leaves and fills
// it, a flat wing is not seen edge-on, the quality legend lists its three states with counts,
// undefined thickness has its own colour, and glyphs keep a size in pixels. Real decks of
// ../shared/models at the CLI's default 1024x768 on lavapipe.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/camera/camera.h"
#include "core/features/features.h"
#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "engine/legend.h"
#include "tests/engine/scene.h"
#include "tests/support/test_paths.h"

namespace mw::engine {
namespace {

constexpr std::uint32_t kW = 1024, kH = 768;

struct Drawn {
  std::size_t pixels = 0;              // pixels showing the model (not the white background)
  int x0 = kW, y0 = kH, x1 = -1, y1 = -1;  // their bounds (inclusive)
  std::size_t in_panel = 0;            // of them inside the legend's column
};

// The colour image, not the ID image: solids, beams and springs are drawn too but name no shell.
Drawn drawn_pixels(const std::vector<std::uint8_t>& rgba, const LegendRect& panel) {
  Drawn d;
  for (int y = 0; y < int(kH); ++y)
    for (int x = 0; x < int(kW); ++x) {
      const std::uint8_t* p = &rgba[4 * (std::size_t(y) * kW + std::size_t(x))];
      if (p[0] == 255 && p[1] == 255 && p[2] == 255) continue;
      ++d.pixels;
      d.x0 = std::min(d.x0, x), d.x1 = std::max(d.x1, x), d.y0 = std::min(d.y0, y), d.y1 = std::max(d.y1, y);
      d.in_panel += panel.contains(x, y);
    }
  return d;
}

// The legend `meshwright render` lays out for part colours (the default picture) or the quality
// field, with the edge key it always has.
Legend picture_legend(const Model& m, const Topology& topo, bool quality_field) {
  Legend legend;
  legend.gradient = false;
  if (quality_field) {
    quality::QualityEvaluator q;
    q.evaluate(m, topo, quality::crash_preset());
    legend.title = "quality (crash), shells";
    legend.classes = quality_classes(q.status(), ColorMap::kTraffic);
  } else {
    legend.keys.push_back(part_key(m));
  }
  const features::Features f = features::detect_features(m, topo, {});
  legend.keys.push_back(edge_key(f.edge_bits, 15.0));
  return legend;
}

// Draw options with the level of detail off: the ID image names every shell.
DrawOptions every_shell() {
  DrawOptions opt;
  opt.lod_pixels = 0;
  return opt;
}

std::optional<io::Deck> read_model(const char* rel) {
  const auto path = mw::test::model_path(rel);
  if (!std::filesystem::exists(path)) {
    MESSAGE("skipped " << rel << ": not in ../shared/models");
    return std::nullopt;
  }
  auto deck = io::read_deck(path);
  REQUIRE_MESSAGE(deck.ok(), (deck.ok() ? "" : deck.error().to_string()));
  return std::move(*deck);
}

TEST_CASE("pictures: real decks are framed beside the legend and fill the space it leaves") {
  const char* decks[] = {"nastran/dummy_wing_metallic.bdf", "radioss/Hybrid_III_05TH_0000.rad", "lsdyna/car6_crash.k",
                         "abaqus/shell4.inp"};
  for (const char* rel : decks) {
    auto deck = read_model(rel);
    if (!deck) continue;
    const Model& m = deck->model;
    const Topology topo = build_topology(m);
    // A scene per deck: the renderer knows a model by its address and version stamps, and the
    // next deck may be read into the same place.
    test::Scene s;
    test::make_scene(s, kW, kH);
    REQUIRE(s.renderer->update(m, topo).ok());
    for (bool quality_field : {false, true}) {
      const std::string deck_name = rel;
      CAPTURE(deck_name);
      CAPTURE(quality_field);
      const Legend legend = picture_legend(m, topo, quality_field);
      const LegendLayout lay = layout_legend(legend, kW, kH);
      REQUIRE(!lay.panel.empty());
      const PixelRect region = model_region(lay, kW, kH);
      CHECK(region.x1 <= lay.panel.x0);
      const std::vector<glm::dvec3> pts = framing_points(m);
      const Camera cam = frame_default_view(pts, int(kW), int(kH), region, true);
      REQUIRE(s.renderer->draw(s.target->view(), cam, every_shell()).ok());
      auto color = s.target->read_color();
      REQUIRE(color.ok());
      const Drawn d = drawn_pixels(*color, lay.panel);
      REQUIRE(d.pixels > 0);
      // No shell under the legend, and the model's picture inside the region left for it.
      CHECK(d.in_panel == 0);
      CHECK(d.x1 < int(region.x1));
      // Its projected bounds fill the region (to the margin) in one direction, and are centred.
      const double fill_w = double(d.x1 - d.x0 + 1) / region.width(), fill_h = double(d.y1 - d.y0 + 1) / region.height();
      CHECK(std::max(fill_w, fill_h) > 0.9);
      CHECK(std::abs(0.5 * (d.x0 + d.x1 + 1) - 0.5 * (region.x0 + region.x1)) < 0.03 * region.width());
      CHECK(std::abs(0.5 * (d.y0 + d.y1 + 1) - 0.5 * (region.y0 + region.y1)) < 0.03 * region.height());
    }
  }
}

TEST_CASE("pictures: a flat model is seen from its normal by default, not edge-on from the iso view") {
  // A square plate turned so that the iso view direction lies in its plane: edge-on from iso.
  generate::Options o;
  o.preset = generate::Preset::kPlate;
  o.element_size = 20;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  Model m = g->model;
  glm::dvec3 iso_forward, iso_up;
  preset_axes(ViewPreset::kIso, iso_forward, iso_up);
  const glm::dvec3 in_plane = glm::normalize(glm::dvec3(1, -1, 0));  // across the iso direction
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const glm::dvec3 p = m.nodes.x[i] * iso_forward + m.nodes.y[i] * in_plane;
    m.nodes.x[i] = p.x, m.nodes.y[i] = p.y, m.nodes.z[i] = p.z;
  }
  m.touch_positions();
  const Topology topo = build_topology(m);
  test::Scene s;
  test::make_scene(s, kW, kH);
  REQUIRE(s.renderer->update(m, topo).ok());
  const LegendLayout lay = layout_legend(picture_legend(m, topo, false), kW, kH);
  const PixelRect region = model_region(lay, kW, kH);
  const std::vector<glm::dvec3> pts = framing_points(m);
  auto area = [&](const Camera& cam) {
    REQUIRE(s.renderer->draw(s.target->view(), cam, every_shell()).ok());
    auto color = s.target->read_color();
    REQUIRE(color.ok());
    const Drawn d = drawn_pixels(*color, lay.panel);
    CHECK(d.in_panel == 0);
    return double(d.pixels) / (region.width() * region.height());
  };
  const double iso_area = area(frame_points(pts, iso_forward, iso_up, int(kW), int(kH), region, true));
  const double default_area = area(frame_default_view(pts, int(kW), int(kH), region, true));
  MESSAGE("turned plate, drawn share of the free region: default view " << default_area << ", iso " << iso_area);
  CHECK(iso_area < 0.05);      // edge-on
  CHECK(default_area > 0.4);   // its plan, tilted 25 degrees (0.5 here)
}

TEST_CASE("pictures: the flat dummy wing is seen from within 30 degrees of its normal, a dummy from the iso view") {
  auto deck = read_model("nastran/dummy_wing_metallic.bdf");
  if (!deck) return;
  const std::vector<glm::dvec3> pts = framing_points(deck->model);
  glm::dvec3 forward, up, spread;
  const std::array<glm::dvec3, 3> axes = principal_axes(pts, spread);
  const glm::dvec3 ext = extents_along(pts, axes);
  MESSAGE("wing extents along its principal axes: " << ext.x << ", " << ext.y << ", " << ext.z);
  CHECK(shape_view_axes(pts, forward, up));  // found flat
  CHECK(std::abs(glm::dot(forward, axes[2])) > std::cos(glm::radians(30.0)));
  glm::dvec3 iso_forward, iso_up;
  preset_axes(ViewPreset::kIso, iso_forward, iso_up);
  CHECK(std::abs(glm::dot(iso_forward, axes[2])) < std::cos(glm::radians(30.0)));  // iso saw it obliquely
  auto dummy = read_model("radioss/Hybrid_III_05TH_0000.rad");
  if (dummy) CHECK_FALSE(shape_view_axes(framing_points(dummy->model), forward, up));
  auto car = read_model("lsdyna/car6_crash.k");
  if (car) CHECK_FALSE(shape_view_axes(framing_points(car->model), forward, up));
}

TEST_CASE("pictures: the quality legend is three swatches whose counts sum to the shell count") {
  auto deck = read_model("lsdyna/car6_crash.k");
  if (!deck) return;
  const Model& m = deck->model;
  const Topology topo = build_topology(m);
  quality::QualityEvaluator q;
  q.evaluate(m, topo, quality::crash_preset());
  const std::vector<LegendEntry> classes = quality_classes(q.status(), ColorMap::kTraffic);
  REQUIRE(classes.size() == 3);
  CHECK(classes[0].label == "passed");
  CHECK(classes[1].label == "warning");
  CHECK(classes[2].label == "failed");
  long long sum = 0;
  for (const LegendEntry& e : classes) sum += e.count;
  CHECK(sum == static_cast<long long>(m.shells.size()));
  CHECK(classes[2].count > 0);  // car6 has failures (check finds them)
  // The swatches are the colours the traffic map gives the states 0, 1, 2 (green, yellow, red).
  CHECK(classes[0].color[1] > classes[0].color[0]);
  CHECK(classes[2].color[0] > 2 * classes[2].color[1]);
  Legend legend{.title = "quality (crash), shells", .gradient = false, .classes = classes};
  const LegendLayout lay = layout_legend(legend, kW, kH);
  CHECK(lay.bar.empty());  // no continuous 0 .. 2 bar
  REQUIRE(lay.class_marks.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const LegendRect& r = lay.class_marks[i];
    CHECK(!r.empty());
    CHECK(r.x0 >= lay.panel.x0);
    CHECK(r.y1 <= lay.panel.y1);
    if (i > 0) CHECK(r.y0 >= lay.class_marks[i - 1].y1);  // one below the other
    // Each row's text carries its count.
    const std::string want = classes[i].label + ": " + std::to_string(classes[i].count);
    CHECK(std::any_of(lay.texts.begin(), lay.texts.end(), [&](const LegendLayout::Text& t) { return t.text == want; }));
  }
}

TEST_CASE("pictures: the part key lists the largest parts and how many more there are") {
  auto deck = read_model("radioss/Hybrid_III_05TH_0000.rad");
  if (!deck) return;
  const Model& m = deck->model;
  const LegendKey key = part_key(m, 8);
  REQUIRE(key.entries.size() == 9);  // eight parts and "+N more"
  long long sum = 0;
  for (std::size_t i = 0; i < key.entries.size(); ++i) {
    sum += key.entries[i].count;
    if (i > 0 && i < 8) CHECK(key.entries[i].count <= key.entries[i - 1].count);
  }
  CHECK(sum == static_cast<long long>(m.shells.size()));
  CHECK(key.entries[8].mark == LegendMark::kNone);
  CHECK(key.entries[8].label.rfind("+", 0) == 0);
}

TEST_CASE("pictures: undefined thickness is drawn in the undefined grey, not as the largest thickness") {
  // Unknown thickness on a real deck: fuselage.bdf has no PSHELL for its properties.
  if (auto deck = read_model("nastran/fuselage.bdf")) {
    const Part& p = deck->model.parts.front();
    CHECK(std::isnan(p.thickness));
  }
  generate::Options o;
  o.preset = generate::Preset::kPlate;
  o.element_size = 20;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const Model& m = g->model;
  // Half the shells have a thickness (1 .. 2), the other half none.
  std::vector<float> thickness(m.shells.size());
  std::size_t nan_count = 0;
  for (std::size_t e = 0; e < thickness.size(); ++e) {
    thickness[e] = e % 2 ? std::nanf("") : 1.0f + float(e) / float(thickness.size());
    nan_count += e % 2;
  }
  float threshold = -std::numeric_limits<float>::infinity();
  CHECK(mark_undefined(thickness, threshold) == nan_count);
  test::Scene s;
  test::make_scene(s, 256, 256);
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  REQUIRE(s.renderer->set_field(thickness).ok());
  DrawOptions opt = every_shell();
  opt.field = {.location = FieldLocation::kShell, .range_min = 1, .range_max = 2, .threshold = threshold};
  opt.edges = false, opt.features = false;
  glm::dvec3 forward, up;
  preset_axes(ViewPreset::kTop, forward, up);
  const std::vector<glm::dvec3> pts = framing_points(m);
  const Camera cam = frame_points(pts, forward, up, 256, 256, {0, 0, 256, 256}, false);
  REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
  auto color = s.target->read_color();
  auto ids = s.target->read_ids();
  REQUIRE(color.ok());
  REQUIRE(ids.ok());
  std::size_t grey_undefined = 0, undefined_px = 0, grey_defined = 0, defined_px = 0;
  for (std::size_t i = 0; i < ids->size(); ++i) {
    if ((*ids)[i] == 0) continue;
    const std::size_t e = (*ids)[i] - 1;
    const int r = (*color)[4 * i], gg = (*color)[4 * i + 1], b = (*color)[4 * i + 2];
    // The undefined grey, lit: channels nearly equal, blue a touch higher (209, 209, 214 unlit).
    const bool grey = std::abs(r - gg) <= 3 && b >= gg && b - gg <= 8 && r > 60;
    (e % 2 ? undefined_px : defined_px) += 1;
    (e % 2 ? grey_undefined : grey_defined) += grey;
  }
  REQUIRE(undefined_px > 0);
  REQUIRE(defined_px > 0);
  CHECK(grey_undefined == undefined_px);  // every undefined shell pixel is grey
  CHECK(grey_defined == 0);               // no defined one is
  // The legend says so, with the count, beside the colour bar.
  Legend legend{.title = "thickness [model length]", .range_min = 1, .range_max = 2, .threshold = threshold};
  legend.classes.push_back({kUndefinedColor, "undefined (no section), shells", static_cast<long long>(nan_count)});
  const LegendLayout lay = layout_legend(legend, kW, kH);
  CHECK(!lay.bar.empty());
  REQUIRE(lay.class_marks.size() == 1);
  CHECK(lay.class_marks[0].y0 >= lay.bar.y1);
}

TEST_CASE("pictures: glyphs of small elements keep the minimum size in pixels at 1024x768") {
  generate::Options o;
  o.preset = generate::Preset::kPlate;
  o.element_size = 1.0;  // 200 x 200 shells over 200 mm: about 3.6 pixels each across the frame
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const Model& m = g->model;
  test::Scene s;
  test::make_scene(s, kW, kH);
  REQUIRE(s.renderer->update(m, build_topology(m)).ok());
  // The middle shell fails warpage (criterion 0): its glyph is a diagonal.
  std::vector<std::uint32_t> failed(m.shells.size(), 0), warned(m.shells.size(), 0);
  failed[m.shells.size() / 2] = 1u;
  REQUIRE(s.renderer->set_quality(failed, warned).ok());
  glm::dvec3 forward, up;
  preset_axes(ViewPreset::kTop, forward, up);
  const Camera cam = frame_points(framing_points(m), forward, up, int(kW), int(kH), {0, 0, double(kW), double(kH)}, false);
  // The glyph's length on screen: the largest distance between two of its red pixels (centres).
  auto glyph_extent = [&](float min_pixels) {
    DrawOptions opt = every_shell();
    opt.edges = false, opt.features = false;
    opt.glyph_min_pixels = min_pixels;
    REQUIRE(s.renderer->draw(s.target->view(), cam, opt).ok());
    auto color = s.target->read_color();
    REQUIRE(color.ok());
    std::vector<glm::dvec2> red;
    for (int y = 0; y < int(kH); ++y)
      for (int x = 0; x < int(kW); ++x) {
        const std::uint8_t* p = &(*color)[4 * (std::size_t(y) * kW + std::size_t(x))];
        if (p[0] > 200 && p[1] < 40 && p[2] < 40) red.push_back({x, y});
      }
    double longest = 0;
    for (const glm::dvec2& a : red)
      for (const glm::dvec2& b : red) longest = std::max(longest, glm::length(a - b));
    return red.empty() ? 0.0 : longest + 1.0;  // pixel centres to pixel edges
  };
  const float min_px = DrawOptions{}.glyph_min_pixels;
  const double plain = glyph_extent(0.0f), sized = glyph_extent(min_px);
  MESSAGE("warpage glyph extent: " << plain << " px as the element, " << sized << " px with the minimum " << min_px);
  CHECK(plain > 0);
  CHECK(plain < min_px);         // the element alone is smaller than the minimum
  CHECK(sized >= min_px - 1.0);  // the glyph is not (to a pixel of rasterisation)
  CHECK(sized > 1.3 * plain);
  CHECK(sized < 2 * min_px);
}

}  // namespace
}  // namespace mw::engine
