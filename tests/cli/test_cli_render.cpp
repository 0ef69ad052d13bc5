// `meshwright render` end to end on lavapipe: fields, glyphs, legend, reference decks, and the
// argument errors (exit 2 with a message naming what is wrong).
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"

namespace mw::test {
namespace {

namespace fs = std::filesystem;

fs::path make_decks() {
  const fs::path dir = output_dir("render_decks");
  const auto clean = run_cli("render_gen_clean", "generate --preset rail -o " + shell_quote((dir / "rail.k").string()));
  REQUIRE(clean.status == 0);
  const auto noisy = run_cli("render_gen_noisy", "generate --preset rail --noise 0.3 --normal-noise 0.05 -o " +
                                                     shell_quote((dir / "rail-noisy.k").string()));
  REQUIRE(noisy.status == 0);
  return dir;
}

TEST_CASE("render: glyphs, metric fields and distance to a reference deck give PNGs") {
  const fs::path dir = make_decks();
  const std::string noisy = shell_quote((dir / "rail-noisy.k").string()), clean = shell_quote((dir / "rail.k").string());
  const fs::path glyphs = dir / "glyphs.png", warp = dir / "warpage.png", dist = dir / "distance.png";
  auto r = run_cli("render_glyphs", "render " + noisy + " --glyphs --size 320x240 -o " + shell_quote(glyphs.string()));
  CHECK_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("quality glyphs") != std::string::npos);
  CHECK(fs::file_size(glyphs) > 1000);
  r = run_cli("render_warpage", "render " + noisy + " --field warpage --range 0 15 --colormap viridis -o " +
                                    shell_quote(warp.string()));
  CHECK_MESSAGE(r.status == 0, r.err);
  CHECK(fs::exists(warp));
  r = run_cli("render_distance", "render " + noisy + " --field distance --reference " + clean + " --view top -o " +
                                     shell_quote(dist.string()));
  CHECK_MESSAGE(r.status == 0, r.err);
  CHECK(fs::exists(dist));
  // The distance field maps the values' range by default (as --help says); --paper-range is the
  // paper's 0.05 .. 1 display, where this small relaxation is all below the threshold.
  const fs::path paper = dir / "distance-paper.png";
  r = run_cli("render_distance_paper", "render " + noisy + " --field distance --reference " + clean +
                                           " --view top --paper-range -o " + shell_quote(paper.string()));
  CHECK_MESSAGE(r.status == 0, r.err);
  CHECK(read_text(paper) != read_text(dist));
  // JPEG by the extension; other extensions refused; the ID image only as PNG.
  const fs::path jpg = dir / "glyphs.jpg";
  r = run_cli("render_jpeg", "render " + noisy + " --size 320x240 -o " + shell_quote(jpg.string()));
  CHECK_MESSAGE(r.status == 0, r.err);
  CHECK(read_text(jpg).substr(0, 3) == "\xff\xd8\xff");
  CHECK(run_cli("render_tiff", "render " + noisy + " -o " + shell_quote((dir / "x.tiff").string())).status == 2);
  CHECK(run_cli("render_ids_jpg", "render " + noisy + " -o " + shell_quote((dir / "y.png").string()) + " --ids " +
                                      shell_quote((dir / "ids.jpg").string()))
            .status == 2);
  CHECK(run_cli("render_same", "render " + noisy + " -o " + shell_quote((dir / "z.png").string()) + " --ids " +
                                   shell_quote((dir / "z.png").string()))
            .status == 2);
  // No temporary file is left beside the pictures.
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().string().find(".tmp-meshwright") == std::string::npos);
}

TEST_CASE("render: bad arguments exit 2 and say what is wrong") {
  const fs::path dir = make_decks();
  const std::string deck = shell_quote((dir / "rail.k").string()), out = shell_quote((dir / "bad.png").string());
  auto r = run_cli("render_bad_field", "render " + deck + " --field nonsense -o " + out);
  CHECK(r.status == 2);
  CHECK(r.err.find("--field") != std::string::npos);
  r = run_cli("render_no_reference", "render " + deck + " --field distance -o " + out);
  CHECK(r.status == 2);
  CHECK(r.err.find("--reference") != std::string::npos);
  r = run_cli("render_bad_range", "render " + deck + " --field warpage --range 5 1 -o " + out);
  CHECK(r.status == 2);
  CHECK(r.err.find("--range") != std::string::npos);
  r = run_cli("render_bad_size", "render " + deck + " --size 0x10 -o " + out);
  CHECK(r.status == 2);
  r = run_cli("render_missing_deck", "render " + shell_quote((dir / "missing.k").string()) + " -o " + out);
  CHECK(r.status == 2);
  CHECK(!fs::exists(dir / "bad.png"));
}

TEST_CASE("render: sizes are WxH strictly, within the side limit and the pixel budget; values finite") {
  const fs::path dir = output_dir("render_hostile_values");
  const auto gen = run_cli("render_hostile_gen", "generate --preset rail -o " + shell_quote((dir / "rail.k").string()));
  REQUIRE(gen.status == 0);
  const std::string deck = shell_quote((dir / "rail.k").string());
  const std::string png = shell_quote((dir / "bad.png").string());
  struct Case {
    const char* args;
    const char* expected;
  };
  for (const Case& c : {Case{"--size 16384x16384", "pixels (64 Mpixel"},  // 16 GiB of images: refused up front
                        Case{"--size 4294967297x1", "each side must be from 1 to 16384"},  // no 32-bit wrap to 1x1
                        Case{"--size 16385x1", "each side must be from 1 to 16384"},
                        Case{"--size 10x10x10", "must be WxH"},
                        Case{"--size 10x", "must be WxH"},
                        Case{"--size x10", "must be WxH"},
                        Case{"--size ' 10x10'", "must be WxH"},
                        Case{"--size +10x10", "must be WxH"},
                        Case{"--size 0x10", "each side must be from 1"},
                        Case{"--range -inf inf", "--range: '-inf' is not a finite number"},
                        Case{"--range 0 nan", "--range: 'nan' is not a finite number"},
                        Case{"--range 1 1", "--range needs two finite values A < B"},
                        Case{"--range 0 1e300", "--range needs two finite values"},  // infinite as a float
                        Case{"--threshold nan", "--threshold: 'nan' is not a finite number"},
                        Case{"--lod-pixels nan", "--lod-pixels: 'nan' is not a finite number"},
                        Case{"--lod-pixels 65", "outside [0, 64]"},
                        Case{"--crease nan", "--crease: 'nan' is not a finite number"},
                        Case{"--target-size -1", "--target-size"},
                        Case{"--ids ''", "--ids: must not be empty"},
                        Case{"--select ''", "--select: must not be empty"}}) {
    CAPTURE(c.args);
    auto r = run_cli("render_hostile", "render " + deck + " " + c.args + " -o " + png);
    CHECK(r.status == 2);
    CHECK_MESSAGE(r.err.find(c.expected) != std::string::npos, r.err);
    CHECK(!fs::exists(dir / "bad.png"));
  }
  auto empty = run_cli("render_hostile_empty", "render " + deck + " -o ''");
  CHECK(empty.status == 2);
  CHECK(empty.err.find("--output: must not be empty") != std::string::npos);
  auto ok = run_cli("render_hostile_ok", "render " + deck + " --size 64X48 -o " + shell_quote((dir / "ok.png").string()));
  CHECK_MESSAGE(ok.status == 0, ok.err);
  CHECK(ok.out.find("64x48") != std::string::npos);
}

}  // namespace
TEST_CASE("render --json: alone, one JSON object on stdout with the legend's rows and counts") {
  const fs::path dir = make_decks();
  const std::string noisy = shell_quote((dir / "rail-noisy.k").string());
  const auto r = run_cli("render_json", "render " + noisy + " --field quality --size 320x240 -o " +
                                            shell_quote((dir / "q.png").string()) + " --json");
  REQUIRE_MESSAGE(r.status == 0, r.err);
  nlohmann::json j;
  REQUIRE_NOTHROW(j = nlohmann::json::parse(r.out));  // nothing but the object on stdout
  CHECK(j["command"] == "render");
  CHECK(j["width"] == 320);
  CHECK(j["units"]["length"] == "mm");
  long long sum = 0;
  for (const auto& c : j["legend"]["classes"]) sum += c.value("count", 0LL);
  CHECK(sum == j["shells"].get<long long>());  // passed + warning + failed = every shell
  CHECK(fs::exists(dir / "q.png"));
  // To a file: the text summary stays on stdout.
  const auto f = run_cli("render_json_file", "render " + noisy + " --size 320x240 -o " + shell_quote((dir / "p.png").string()) +
                                                 " --json=" + shell_quote((dir / "p.txt").string()));
  REQUIRE_MESSAGE(f.status == 0, f.err);
  CHECK(f.out.find("rendered") != std::string::npos);
  CHECK(nlohmann::json::parse(read_text(dir / "p.txt"))["field"] == "part");
}

TEST_CASE("render: a length field's legend names the deck's unit, and says when it was inferred") {
  const fs::path dir = make_decks();
  const std::string noisy = shell_quote((dir / "rail-noisy.k").string()), clean = shell_quote((dir / "rail.k").string());
  const auto title = [&](const std::string& name, const std::string& deck, const std::string& args) {
    const auto r = run_cli(name, "render " + deck + " " + args + " --size 160x120 -o " +
                                     shell_quote((dir / (name + ".png")).string()) + " --json");
    REQUIRE_MESSAGE(r.status == 0, r.err);
    return nlohmann::json::parse(r.out)["legend"]["title"].get<std::string>();
  };
  // The generated rail states no unit: mm from its element sizes, and the legend says so.
  CHECK(title("legend_thickness", noisy, "--field thickness") == "thickness [mm, inferred]");
  CHECK(title("legend_displacement", noisy, "--field displacement --reference " + clean) ==
        "displacement [mm, inferred]");
  CHECK(title("legend_distance", noisy, "--field distance --reference " + clean) ==
        "distance to reference [mm, inferred]");
  CHECK(title("legend_metric", noisy, "--field min_edge_length") == "min_edge_length [mm, inferred]");
  CHECK(title("legend_user", noisy, "--field thickness --unit in") == "thickness [in]");
  CHECK(title("legend_angle", noisy, "--field min_angle") == "min_angle [deg]");
  // Stated by *CONTROL_UNITS: the unit alone.
  std::string text = read_text(dir / "rail.k");
  const std::size_t keyword = text.find("*KEYWORD\n");
  REQUIRE(keyword != std::string::npos);
  text.insert(keyword + 9, "*CONTROL_UNITS\n         m         s        kg\n");
  const fs::path stated = dir / "rail-metre.k";
  { std::ofstream(stated) << text; }
  CHECK(title("legend_stated", shell_quote(stated.string()), "--field thickness") == "thickness [m]");
  // No shell to infer from and nothing stated: the unit is unknown, and the legend says only that.
  const fs::path no_shells = dir / "nodes-only.k";
  { std::ofstream(no_shells) << "*KEYWORD\n*NODE\n       1             0.0             0.0             0.0\n*END\n"; }
  CHECK(title("legend_unknown", shell_quote(no_shells.string()), "--field thickness") == "thickness [model length]");
  // Text output: the unit line names the source (as check and relax print it).
  const auto r = run_cli("legend_text", "render " + noisy + " --field thickness --size 160x120 -o " +
                                            shell_quote((dir / "legend_text.png").string()));
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(r.out.find("unit mm (inferred") != std::string::npos);
}

}  // namespace mw::test
