// `meshwright penetration` (issue 17): the check's exit codes, table and report; --fix -o with
// its report and a written deck that checks clean; usage errors that write nothing; real
// multi-part decks run without a crash; the fix_penetrations operation of `meshwright edit`.
#include <doctest/doctest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "core/io/deck_io.h"
#include "tests/cli/cli_runner.h"

using namespace mw;
using namespace mw::test;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return shell_quote(p.string()); }

// The generated sample (rail, closing plate penetrating its flanges by 0.2 mm, pillar), written once.
fs::path sample() {
  static const fs::path path = [] {
    const fs::path p = output_dir("penetration_sample") / "sample.k";
    const CliRun r = run_cli("penetration_sample_generate", "generate --preset sample -o " + q(p));
    REQUIRE(r.status == 0);
    return p;
  }();
  return path;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("penetration: the check alone prints a table per part pair, exits 1 and writes its report") {
  const fs::path dir = output_dir("penetration_check");
  const fs::path report = dir / "report.json";
  const CliRun r = run_cli("penetration_check_run", "penetration " + q(sample()) + " --report " + q(report));
  INFO(r.out);
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK(r.out.find("unit mm") != std::string::npos);
  CHECK(r.out.find("928 penetrating nodes") != std::string::npos);
  CHECK(r.out.find("1 'hat rail'") != std::string::npos);
  CHECK(r.out.find("2 'closing plate'") != std::string::npos);
  CHECK(r.out.find("depth mm") != std::string::npos);
  CHECK(r.out.find("node ") != std::string::npos);
  CHECK(r.out.find(" in shell ") != std::string::npos);
  const nlohmann::json j = read_json(report);
  CHECK(j["command"] == "penetration");
  CHECK(j["units"]["length"] == "mm");
  CHECK(j["settings"]["fix"] == false);
  CHECK(j["settings"]["parts"] == "all");
  CHECK(j["found"]["penetrating_nodes"].get<int>() == 928);
  CHECK(j["found"]["perforations"].get<int>() == 0);
  CHECK(std::abs(j["found"]["max_depth"].get<double>() - 0.2) < 1e-6);
  REQUIRE(j["found"]["pairs"].size() == 2);
  CHECK(j["found"]["pairs"][0]["part"]["part"] == 1);
  CHECK(j["found"]["pairs"][0]["against"]["part"] == 2);
  CHECK(j["found"]["pairs"][0]["node"].is_number());
  CHECK(j["criteria"]["before"]["preset"] == "crash");
  CHECK(j["criteria"]["after"].is_null());
  CHECK(j["statistics"].contains("check_seconds"));
  CHECK(j["parts_without_thickness"].empty());
  CHECK(j["found"]["truncated"] == false);

  // One direction only: the plate's nodes against the rail.
  const CliRun one = run_cli("penetration_check_one", "penetration " + q(sample()) + " --parts 'part 2' --against 'part 1'");
  CHECK(one.status == 1);
  CHECK(one.out.find("440 penetrating nodes") != std::string::npos);
  // Deeper than the planted 0.2 mm: nothing, exit 0.
  const CliRun deep = run_cli("penetration_check_deep", "penetration " + q(sample()) + " --min-depth 0.3");
  CHECK(deep.status == 0);
  CHECK(deep.out.find("no penetrations") != std::string::npos);
  // --json alone: one JSON object on stdout, nothing else.
  const CliRun js = run_cli("penetration_check_json", "penetration " + q(sample()) + " --json");
  CHECK(js.status == 1);
  CHECK(nlohmann::json::parse(js.out)["found"]["penetrating_nodes"].get<int>() == 928);
}

TEST_CASE("penetration --fix -o: removes the sample's flange penetration, no shell newly fails, the output checks clean") {
  const fs::path dir = output_dir("penetration_fix");
  const fs::path out = dir / "fixed.k", report = dir / "report.json";
  const CliRun r = run_cli("penetration_fix_run", "penetration " + q(sample()) + " --fix -o " + q(out) + " --report " + q(report));
  INFO(r.out);
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(r.out.find("stopped: clean") != std::string::npos);
  CHECK(r.out.find("after: 0 penetrating nodes") != std::string::npos);
  CHECK(r.out.find("newly failing: 0") != std::string::npos);
  REQUIRE(fs::exists(out));
  const nlohmann::json j = read_json(report);
  CHECK(j["settings"]["fix"] == true);
  CHECK(j["settings"]["margin"] == "default");
  CHECK(j["statistics"]["stop"] == "clean");
  CHECK(j["statistics"]["nodes_moved"].get<int>() > 0);
  CHECK(j["statistics"]["max_displacement"].get<double>() < 1.0);
  CHECK(j["before"]["penetrating_nodes"].get<int>() == 928);
  CHECK(j["after"]["penetrating_nodes"].get<int>() == 0);
  CHECK(j["remaining"]["count"].get<int>() == 0);
  CHECK(j["criteria"]["after"]["newly_failing"].get<int>() == 0);
  CHECK(j["criteria"]["after"]["failed_shells"].get<int>() <= j["criteria"]["before"]["failed_shells"].get<int>());
  CHECK(j["written"].size() == 1);
  // The written deck, checked again: clean.
  const CliRun again = run_cli("penetration_fix_again", "penetration " + q(out));
  CHECK(again.status == 0);
  // Another extension exports (Abaqus), as relax does.
  const fs::path inp = dir / "fixed.inp";
  const CliRun exported = run_cli("penetration_fix_export", "penetration " + q(sample()) + " --fix -o " + q(inp));
  CHECK(exported.status == 0);
  CHECK(exported.err.find("exported") != std::string::npos);
  CHECK(io::read_deck(inp).ok());
}

TEST_CASE("penetration --fix: with both parts locked it stops, writes the deck unchanged and says why (exit 1)") {
  const fs::path dir = output_dir("penetration_locked");
  const fs::path out = dir / "fixed.k", report = dir / "report.json";
  const CliRun r = run_cli("penetration_locked_run", "penetration " + q(sample()) + " --fix --lock 'part 1 2' -o " + q(out) +
                                                         " --report " + q(report));
  INFO(r.out);
  CHECK(r.status == 1);
  CHECK(r.out.find("stopped: no progress") != std::string::npos);
  CHECK(r.out.find("locked on both sides") != std::string::npos);
  const nlohmann::json j = read_json(report);
  CHECK(j["remaining"]["count"].get<int>() == 928);
  CHECK(j["remaining"]["by_reason"]["locked_both_sides"].get<int>() == 928);
  CHECK(j["remaining"]["first"][0]["reason"] == "locked_both_sides");
  CHECK(j["statistics"]["nodes_moved"].get<int>() == 0);
}

TEST_CASE("penetration: usage errors exit 2 and write nothing") {
  const fs::path dir = output_dir("penetration_usage");
  const fs::path out = dir / "out.k", report = dir / "report.json";
  struct Case {
    const char* name;
    std::string args;
    const char* says;
  };
  const std::vector<Case> cases = {
      {"fix_no_output", "--fix", "--fix needs -o"},
      {"output_no_fix", "-o " + q(out), "give --fix as well"},
      {"margin_no_fix", "--margin 0.1", "--margin only goes with --fix"},
      {"lock_no_fix", "--lock 'part 1'", "--lock only goes with --fix"},
      {"unlock_no_fix", "--unlock 'part 1'", "--unlock only goes with --fix"},
      {"unknown_part", "--parts 'part 99'", "--parts"},
      {"no_whole_part", "--parts 'node 1'", "names no whole part"},
      {"bad_expression", "--against 'part ('", "--against"},
      {"negative_depth", "--min-depth -1", "--min-depth"},
      {"fraction_zero", "--fix -o " + q(out) + " --fraction 0", "--fraction"},
      {"unknown_option", "--bogus", "--bogus"},
  };
  for (const Case& c : cases) {
    const CliRun r = run_cli(std::string("penetration_usage_") + c.name,
                             "penetration " + q(sample()) + " " + c.args + " --report " + q(report));
    INFO(std::string(c.name));
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find(c.says) != std::string::npos);
    CHECK(r.err.find("meshwright: error:") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(report));
  }
  const CliRun same = run_cli("penetration_usage_same", "penetration " + q(sample()) + " --fix -o " + q(out) + " --report " + q(out));
  CHECK(same.status == 2);
  CHECK(same.err.find("same file") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  const CliRun missing = run_cli("penetration_usage_missing", "penetration " + q(dir / "nope.k"));
  CHECK(missing.status == 2);
}

TEST_CASE("penetration: real multi-part decks are checked and fixed without a crash") {
  for (const char* rel : {"lsdyna/car6_crash.k", "lsdyna/belted_dummy.k", "radioss/CRA2AV4_0000.rad"}) {
    const fs::path deck = model_path(rel);
    const std::string name = fs::path(rel).stem().string();
    const fs::path dir = output_dir("penetration_real_" + name);
    const fs::path report = dir / "check.json", out = dir / ("fixed" + deck.extension().string()), fixed_report = dir / "fix.json";
    const CliRun r = run_cli("penetration_real_check_" + name, "penetration " + q(deck) + " --report " + q(report));
    INFO(rel);
    INFO(r.err);
    CHECK((r.status == 0 || r.status == 1));
    const nlohmann::json j = read_json(report);
    CHECK(j["found"]["penetrating_nodes"].is_number());
    CHECK(j["parts_without_thickness"].is_array());
    CHECK((r.status == 1) == (j["found"]["penetrating_nodes"].get<int>() + j["found"]["edge_contacts"].get<int>() +
                                  j["found"]["perforations"].get<int>() > 0));
    const CliRun f = run_cli("penetration_real_fix_" + name,
                             "penetration " + q(deck) + " --fix -o " + q(out) + " --report " + q(fixed_report));
    INFO(f.out);
    CHECK((f.status == 0 || f.status == 1));
    REQUIRE(fs::exists(out));
    CHECK(io::read_deck(out).ok());
    const nlohmann::json fj = read_json(fixed_report);
    CHECK(fj["criteria"]["after"]["newly_failing"].get<int>() == 0);
    CHECK(fj["after"]["penetrating_nodes"].get<int>() <= fj["before"]["penetrating_nodes"].get<int>());
    // Rigid parts are held by default and named with the reason (car6: the pole and ground).
    if (name == "car6_crash") {
      CHECK(f.out.find("nodes of rigid parts") != std::string::npos);
      CHECK(f.out.find("    rigid part ") != std::string::npos);
      CHECK(f.out.find("*MAT_RIGID") != std::string::npos);
    }
  }
}

TEST_CASE("edit: the fix_penetrations operation fixes the sample as one step") {
  const fs::path dir = output_dir("penetration_edit");
  const fs::path script = dir / "ops.json", out = dir / "out.k", report = dir / "report.json";
  std::ofstream(script) << R"({"operations": [{"op": "fix_penetrations", "parts": "part 1 2"}, {"op": "undo"}, {"op": "redo"}]})";
  const CliRun r = run_cli("penetration_edit_run", "edit " + q(sample()) + " --script " + q(script) + " -o " + q(out) +
                                                       " --report " + q(report));
  INFO(r.out);
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(r.out.find("fix_penetrations:") != std::string::npos);
  const nlohmann::json j = read_json(report);
  REQUIRE(j["steps"].size() == 3);
  const nlohmann::json& p = j["steps"][0]["penetration"];
  CHECK(p["before"]["penetrating_nodes"].get<int>() == 928);
  CHECK(p["after"]["penetrating_nodes"].get<int>() == 0);
  CHECK(p["stop"] == "clean");
  CHECK(p["newly_failing"].get<int>() == 0);
  CHECK(j["steps"][0]["nodes_moved"].get<int>() > 0);
  CHECK(j["quality_after"]["newly_failing"].get<int>() == 0);
  const CliRun again = run_cli("penetration_edit_again", "penetration " + q(out));
  CHECK(again.status == 0);
}

TEST_CASE("penetration: a thickness larger than its part is named on stderr before the check") {
  // Two 2 x 2 mm plates 1 mm apart, each with a 100 mm thickness (a deck that mixes units):
  // the check takes it as given, so each penetrates the other, and the warning says why.
  const fs::path dir = output_dir("penetration_thick");
  const fs::path deck = dir / "thick.k";
  {
    std::ofstream out(deck);
    out << "*KEYWORD\n*PART\nplate a\n         1         1         1\n*SECTION_SHELL\n         1\n"
           "     100.0     100.0     100.0     100.0\n*PART\nplate b\n         2         2         1\n*SECTION_SHELL\n"
           "         2\n       1.0       1.0       1.0       1.0\n*NODE\n"
           "       1             0.0             0.0             0.0\n"
           "       2             2.0             0.0             0.0\n"
           "       3             2.0             2.0             0.0\n"
           "       4             0.0             2.0             0.0\n"
           "       5             0.0             0.0             1.0\n"
           "       6             2.0             0.0             1.0\n"
           "       7             2.0             2.0             1.0\n"
           "       8             0.0             2.0             1.0\n"
           "*ELEMENT_SHELL\n       1       1       1       2       3       4\n       2       2       5       6       7       8\n*END\n";
  }
  const CliRun r = run_cli("penetration_thick_run", "penetration " + q(deck));
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK(r.err.find("warning: part 1 'plate a': thickness 100 mm is larger than the part itself") != std::string::npos);
  CHECK(r.err.find("part 2 'plate b'") == std::string::npos);  // 1 mm on a 2.8 mm plate is plausible
}
