// `--json` is the same in every command (issue 13): alone, one JSON object on stdout and
// nothing else there; `--json=PATH` (or `--json PATH.json`) writes that file and leaves the
// text summary on stdout; `-` is stdout, never a file named "-".
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "tests/cli/cli_runner.h"
#include "tests/support/test_paths.h"

using namespace mw::test;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return shell_quote(p.string()); }

// stdout parsed as exactly one JSON object (throws, failing the test, on anything else).
nlohmann::json stdout_json(const CliRun& r) {
  INFO("stdout: " << r.out.substr(0, 300));
  INFO("stderr: " << r.err.substr(0, 300));
  REQUIRE(!r.out.empty());
  nlohmann::json j;
  REQUIRE_NOTHROW(j = nlohmann::json::parse(r.out));
  REQUIRE(j.is_object());
  return j;
}

fs::path rail(const std::string& name) {
  const fs::path dir = output_dir(name);
  const CliRun g = run_cli(name + "_gen", "generate --preset rail --noise 0.3 -o " + q(dir / "rail.k"));
  REQUIRE_MESSAGE(g.status == 0, g.err);
  return dir / "rail.k";
}

}  // namespace

TEST_CASE("--json alone writes one JSON object to stdout in every command") {
  const fs::path deck = rail("json_stdout");
  const fs::path dir = deck.parent_path();

  const nlohmann::json g = stdout_json(run_cli("json_gen", "generate --preset rail -o " + q(dir / "g.k") + " --json"));
  CHECK(g["command"] == "generate");
  CHECK(g["elements"].get<int>() > 0);
  CHECK(g["files_written"].size() == 1);

  // Before the deck argument and after it: the deck is never taken as the JSON's path.
  const nlohmann::json i = stdout_json(run_cli("json_info", "info --json " + q(deck)));
  CHECK(i.contains("nodes"));
  const CliRun c = run_cli("json_check", "check " + q(deck) + " --json");
  CHECK(c.status <= 1);
  CHECK(stdout_json(c).contains("criteria"));
  CHECK(stdout_json(run_cli("json_check2", "check --json " + q(deck))).contains("criteria"));

  const nlohmann::json v = stdout_json(run_cli("json_convert", "convert " + q(deck) + " " + q(dir / "c.inp") + " --json"));
  CHECK(v["mode"] == "export");
  CHECK(v["to"] == "abaqus");
  CHECK(fs::exists(dir / "c.inp"));

  const CliRun r = run_cli("json_relax", "relax " + q(deck) + " -o " + q(dir / "relaxed.k") + " --json");
  CHECK(r.status <= 1);
  CHECK(stdout_json(r).contains("criteria"));
  CHECK(fs::exists(dir / "relaxed.k"));
}

TEST_CASE("--json=PATH and --json PATH.json write the file and keep the text summary") {
  const fs::path deck = rail("json_file");
  const fs::path dir = deck.parent_path();
  CliRun c = run_cli("json_check_eq", "check " + q(deck) + " --json=" + q(dir / "report.txt"));
  CHECK(c.status <= 1);
  CHECK(c.out.find("rail.k") != std::string::npos);  // the text summary is still on stdout
  CHECK(nlohmann::json::parse(read_text(dir / "report.txt")).contains("criteria"));
  c = run_cli("json_check_space", "check " + q(deck) + " --json " + q(dir / "report.json"));
  CHECK(c.status <= 1);
  CHECK(nlohmann::json::parse(read_text(dir / "report.json")).contains("criteria"));
  // relax: --json FILE.json and its older spelling --report FILE are the same output.
  const CliRun r = run_cli("json_relax_file", "relax " + q(deck) + " -o " + q(dir / "r.k") + " --json " + q(dir / "r.json"));
  CHECK(r.status <= 1);
  CHECK(r.out.find("relaxed") != std::string::npos);
  CHECK(nlohmann::json::parse(read_text(dir / "r.json")).contains("criteria"));
  CHECK(run_cli("json_relax_both", "relax " + q(deck) + " -o " + q(dir / "r2.k") + " --json " + q(dir / "a.json") +
                                       " --report " + q(dir / "b.json"))
            .status == 2);
}

TEST_CASE("--json - is stdout, not a file named -; the JSON file is an output like any other") {
  const fs::path deck = rail("json_dash");
  const fs::path dir = deck.parent_path();
  const fs::path dash = fs::current_path() / "-";
  fs::remove(dash);
  const nlohmann::json i = stdout_json(run_cli("json_dash_info", "info " + q(deck) + " --json -"));
  CHECK(i.contains("nodes"));
  CHECK_FALSE(fs::exists(dash));
  // Never over the deck read, never over the deck written.
  CliRun c = run_cli("json_over_input", "info " + q(deck) + " --json=" + q(deck));
  CHECK(c.status == 2);
  CHECK(fs::file_size(deck) > 0);
  c = run_cli("json_over_output", "convert " + q(deck) + " " + q(dir / "x.k") + " --json=" + q(dir / "x.k"));
  CHECK(c.status == 2);
  CHECK(c.err.find("name the same file") != std::string::npos);
}
