// `meshwright render --field penetration | part-distance` end to end on lavapipe (issue 17), on
// the generated overlap sample: its closing plate (part 2) penetrates the rail's flanges (part
// 1) by 0.2 mm. The pictures are read back and their colours counted.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/io/deck_io.h"
#include "tests/cli/cli_runner.h"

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

namespace mw::test {
namespace {

namespace fs = std::filesystem;

struct Counts {
  std::size_t red = 0;      // the rainbow map's top (deepest penetration), lit
  std::size_t magenta = 0;  // the alerting pattern's bright stripe (unlit 255, 0, 217)
  std::size_t dark = 0;     // its dark stripe (41, 0, 36)
  std::size_t saturated = 0;  // any strongly coloured pixel (not grey, white or black)
};

Counts count_colours(const fs::path& png) {
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(png.string().c_str(), &w, &h, &n, 4);
  REQUIRE_MESSAGE(px != nullptr, png.string());
  Counts c;
  for (int i = 0; i < w * h; ++i) {
    const int r = px[4 * i], g = px[4 * i + 1], b = px[4 * i + 2];
    c.red += r > 110 && g < 40 && b < 40;
    c.magenta += r == 255 && g == 0 && b == 217;
    c.dark += r == 41 && g == 0 && b == 36;
    c.saturated += std::max({r, g, b}) - std::min({r, g, b}) > 60;
  }
  stbi_image_free(px);
  return c;
}

// The overlap sample, and a copy whose plate is lifted 2.5 mm through the flanges over x in
// [100, 140] (the mid-surfaces cross: perforations).
fs::path make_overlap_decks() {
  const fs::path dir = output_dir("render_contact_decks");
  const auto gen = run_cli("render_contact_gen", "generate --preset overlap -o " + shell_quote((dir / "overlap.k").string()));
  REQUIRE_MESSAGE(gen.status == 0, gen.err);
  auto deck = io::read_deck(dir / "overlap.k");
  REQUIRE(deck.ok());
  Model& m = deck->model;
  std::vector<std::uint8_t> lifted(m.nodes.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (m.shells.part[s] != 1) continue;  // the plate
    for (std::uint32_t n : m.shells.nodes[s])
      if (!lifted[n] && m.nodes.x[n] >= 100 && m.nodes.x[n] <= 140) m.nodes.z[n] += 2.5, lifted[n] = 1;
  }
  REQUIRE(io::export_deck(m, io::DeckFormat::kLsDyna, dir / "perforated.k").ok());
  return dir;
}

TEST_CASE("render --field penetration: the flanges in the deepest colour, perforations striped, the legend says so") {
  const fs::path dir = make_overlap_decks();
  const std::string deck = shell_quote((dir / "overlap.k").string());
  const std::string size = " --size 640x480 --no-legend --no-edges -o ";
  auto r = run_cli("render_penetration", "render " + deck + " --field penetration" + size +
                                             shell_quote((dir / "pen.png").string()));
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK_MESSAGE(r.out.find("nodes penetrate (deepest 0.2 [mm, inferred]), 0 perforations") != std::string::npos, r.out);
  // Nothing deeper than 0.25: the same view, plain.
  r = run_cli("render_penetration_min", "render " + deck + " --field penetration --min-depth 0.25" + size +
                                            shell_quote((dir / "pen-none.png").string()));
  REQUIRE_MESSAGE(r.status == 0, r.err);
  const Counts pen = count_colours(dir / "pen.png"), none = count_colours(dir / "pen-none.png");
  MESSAGE("deepest-colour pixels: " << pen.red << " (none above 0.25 mm: " << none.red << ")");
  CHECK(pen.red > 2000);  // both flanges along the rail
  CHECK(none.red < 20);
  CHECK(pen.magenta == 0);
  // Perforated: the crossing region in the alerting stripes, both stripes present.
  r = run_cli("render_perforation", "render " + shell_quote((dir / "perforated.k").string()) + " --field penetration" +
                                        size + shell_quote((dir / "perf.png").string()));
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find(" 0 perforations") == std::string::npos);
  const Counts perf = count_colours(dir / "perf.png");
  MESSAGE("alerting stripes: " << perf.magenta << " bright, " << perf.dark << " dark pixels");
  CHECK(perf.magenta > 100);
  CHECK(perf.dark > 100);
  // The legend: depth in the deck's unit over 0 .. the deepest, and the perforated row with its count.
  r = run_cli("render_perforation_json", "render " + shell_quote((dir / "perforated.k").string()) +
                                             " --field penetration --size 320x240 -o " +
                                             shell_quote((dir / "perf-small.png").string()) + " --json");
  REQUIRE_MESSAGE(r.status == 0, r.err);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["legend"]["title"] == "penetration depth [mm, inferred]");
  CHECK(j["range"][0] == 0.0);
  REQUIRE(j["legend"]["classes"].size() >= 1);
  CHECK(j["legend"]["classes"][0]["label"] == "perforated, striped");
  CHECK(j["legend"]["classes"][0]["count"].get<long long>() > 0);
  CHECK(j["summary"].get<std::string>().find("perforations") != std::string::npos);
}

TEST_CASE("render --field part-distance: signed, coolwarm over a user range; parts by expression") {
  const fs::path dir = make_overlap_decks();
  const std::string deck = shell_quote((dir / "overlap.k").string());
  const std::string size = " --size 640x480 --no-legend --no-edges -o ";
  // The rail's distance to the plate: its flanges 1.15 mm off, coloured; with the plate's nodes
  // measured instead, the visible rail is not measured (grey) and the plate hides under it.
  auto r = run_cli("render_part_distance", "render " + deck + " --field part-distance --parts 'part 1' --to 'part 2' "
                                               "--range -2 2" + size + shell_quote((dir / "rail-to-plate.png").string()));
  REQUIRE_MESSAGE(r.status == 0, r.err);
  r = run_cli("render_part_distance_plate", "render " + deck + " --field part-distance --parts 'part 2' --to 'part 1'" +
                                                size + shell_quote((dir / "plate-to-rail.png").string()));
  REQUIRE_MESSAGE(r.status == 0, r.err);
  const Counts rail = count_colours(dir / "rail-to-plate.png"), plate = count_colours(dir / "plate-to-rail.png");
  MESSAGE("coloured pixels: rail measured " << rail.saturated << ", plate measured " << plate.saturated);
  CHECK(rail.saturated > 20000);
  CHECK(plate.saturated < rail.saturated / 4);
  r = run_cli("render_part_distance_json", "render " + deck + " --field part-distance --parts 'part 1' --to 'part 2' "
                                                "--size 320x240 -o " + shell_quote((dir / "pd.png").string()) + " --json");
  REQUIRE_MESSAGE(r.status == 0, r.err);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["legend"]["title"] == "signed distance to 'part 2' [mm, inferred]");
  CHECK(j["range"][0].get<double>() == -j["range"][1].get<double>());
  // Errors name the option.
  struct Case {
    const char* args;
    const char* expected;
  };
  for (const Case& c : {Case{"--field part-distance --parts 'part 1'", "needs --parts EXPR"},
                        Case{"--field part-distance --parts 'part 9' --to 'part 1'", "--parts 'part 9'"},
                        Case{"--field part-distance --parts '1-3' --to 'part 1'", "names no whole part"},
                        Case{"--field thickness --to 'part 1'", "--to is for --field part-distance"},
                        Case{"--field part --min-depth 1", "--min-depth are for --field penetration"},
                        Case{"--field penetration --min-depth -1", "--min-depth"}}) {
    CAPTURE(c.args);
    r = run_cli("render_contact_bad", "render " + deck + " " + c.args + " -o " + shell_quote((dir / "bad.png").string()));
    CHECK(r.status == 2);
    CHECK_MESSAGE(r.err.find(c.expected) != std::string::npos, r.err);
  }
  CHECK(!fs::exists(dir / "bad.png"));
}

}  // namespace
}  // namespace mw::test
