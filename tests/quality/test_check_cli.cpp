// `meshwright check` run as a user would: exit status 2 on bad input (missing deck, bad criteria
// file, unknown preset, bad options), and on the real decks once their readers are in this branch:
// exit 0 or 1, the JSON report and the CSV with one row per shell.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "core/io/deck_io.h"
#include "tests/support/test_paths.h"

namespace {

struct Run {
  int status = -1;
  std::string output;  // stdout and stderr
};

Run run_check(const std::string& args, const std::string& name) {
  const auto dir = mw::test::output_dir("cli_" + name);
  const auto log = dir / "output.txt";
  const std::string cmd = "\"" + mw::test::cli_path().string() + "\" check " + args + " > \"" + log.string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  Run r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

std::string quoted(const std::filesystem::path& p) { return "\"" + p.string() + "\""; }

// Any existing file serves as the deck for errors found before the deck is read.
std::filesystem::path some_file() { return mw::test::data_dir() / "criteria_custom.json"; }

}  // namespace

TEST_CASE("check exits 2 on bad input") {
  CHECK(run_check("/no/such/deck.k", "missing").status == 2);
  const Run bad = run_check(quoted(some_file()) + " --criteria " + quoted(mw::test::data_dir() / "criteria_unknown_criterion.json"),
                            "bad_criteria");
  CHECK(bad.status == 2);
  // The location, the JSON path and what is wrong, each once.
  CHECK(bad.output.find("criteria_unknown_criterion.json:5:5: error: criteria.warpge: unknown criterion 'warpge'\n") !=
        std::string::npos);
  CHECK(run_check(quoted(some_file()) + " --preset nonsense", "bad_preset").status == 2);
  CHECK(run_check(quoted(some_file()) + " --target-size -3", "bad_target").status == 2);
  CHECK(run_check(quoted(some_file()) + " --preset crash --criteria " + quoted(some_file()), "both").status == 2);
}

TEST_CASE("check on the real decks reports, writes JSON and CSV, and exits 0 or 1") {
  const char* decks[] = {"lsdyna/car6_crash.k", "lsdyna/bracket.k", "radioss/TRITUBV4_0000.rad",
                         "radioss/SEAT_ADYREL_0000.rad", "radioss/BOXBEAM_0000.rad", "nastran/fuselage.bdf",
                         "nastran/dummy_wing_metallic.bdf", "abaqus/edgeload.inp", "abaqus/shell4.inp"};
  for (const char* rel : decks) {
    const auto path = mw::test::model_path(rel);
    if (!std::filesystem::exists(path)) continue;
    mw::Result<mw::io::Deck> deck = mw::io::read_deck(path);
    if (!deck && deck.error().code == mw::ErrorCode::kUnsupported) {
      MESSAGE("skipped " << std::string(rel) << ": its reader is not in this branch yet");
      continue;
    }
    REQUIRE(deck.ok());
    std::string name = rel;
    for (char& ch : name)
      if (ch == '/' || ch == '.') ch = '_';
    const auto dir = mw::test::output_dir("cli_out_" + name);
    const Run r = run_check(quoted(path) + " --json " + quoted(dir / "report.json") + " --metrics-csv " +
                                quoted(dir / "metrics.csv") + " --worst 5",
                            name);
    INFO(r.output);
    CHECK((r.status == 0 || r.status == 1));
    CHECK(r.output.find("criterion") != std::string::npos);
    std::ifstream json(dir / "report.json");
    const nlohmann::json j = nlohmann::json::parse(json);
    CHECK(j["total"]["shells"] == deck->model.quad_count() + deck->model.triangle_count());
    CHECK((j["failed"] == (r.status == 1)));
    std::ifstream csv(dir / "metrics.csv");
    std::size_t lines = 0;
    for (std::string line; std::getline(csv, line);) ++lines;
    CHECK(lines == deck->model.quad_count() + deck->model.triangle_count() + 1);
  }
}

TEST_CASE("check on real decks names the time-step material of each part: deck or criteria") {
  struct Expected {
    const char* rel;
    int deck, criteria;  // parts whose time step uses the deck's material / the criteria's
  };
  // car6_crash.k: 8 *MAT_RIGID / *MAT_PLASTIC_KINEMATIC; input.k: composite materials (no
  // isotropic E), so the criteria; W1000BOstat.dat: MAT1 behind every PSHELL.
  for (const Expected& x : {Expected{"lsdyna/car6_crash.k", 8, 0}, Expected{"lsdyna/input.k", 0, 6},
                            Expected{"nastran/W1000BOstat.dat", 14, 0}}) {
    CAPTURE(x.rel);
    const auto dir = mw::test::output_dir("cli_material_" + std::to_string(x.deck) + "_" + std::to_string(x.criteria));
    const Run r = run_check(quoted(mw::test::model_path(x.rel)) + " --json " + quoted(dir / "report.json"),
                            "material_" + std::to_string(x.deck));
    INFO(r.output);
    CHECK(r.output.find("time-step material: " + std::to_string(x.deck) + " parts from the deck, " +
                        std::to_string(x.criteria) + " from the criteria") != std::string::npos);
    std::ifstream json(dir / "report.json");
    const nlohmann::json j = nlohmann::json::parse(json);
    CHECK(j["time_step_material"]["deck"] == x.deck);
    CHECK(j["time_step_material"]["criteria"] == x.criteria);
    for (const auto& p : j["parts"]) CHECK(p["time_step_material"]["wave_speed"].get<double>() > 0.0);
  }
}
