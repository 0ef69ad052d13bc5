// The command line on hostile values (issue 12): numbers that are NaN, infinite or out of
// range, empty paths, Latin-1 titles in every JSON writer, hostile selection expressions and
// allocation failures all end in exit status 2 (or a valid report), never a crash or a
// silent no-op.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/cli/cli_runner.h"

namespace mw::test {
namespace {

namespace fs = std::filesystem;

// 2 x 2 quads of 5 mm in one part whose title holds Latin-1 bytes (0xFF, 0xE9), free format.
fs::path latin1_deck(const std::string& name) {
  const fs::path p = output_dir(name) / "latin1.k";
  std::ofstream(p, std::ios::binary) << "*KEYWORD\n*PART\nRail \xff caf\xe9\n1,1,1\n*SECTION_SHELL\n1,2\n"
                                        "1.0,1.0,1.0,1.0\n*MAT_ELASTIC\n1,7.85e-9,210000.0,0.3\n*NODE\n"
                                        "1,0,0,0\n2,5,0,0\n3,10,0,0\n4,0,5,0\n5,5,5,0\n6,10,5,0\n7,0,10,0\n"
                                        "8,5,10,0\n9,10,10,0\n*ELEMENT_SHELL\n1,1,1,2,5,4\n2,1,2,3,6,5\n"
                                        "3,1,4,5,8,7\n4,1,5,6,9,8\n*END\n";
  return p;
}

// The replacement character U+FFFD as UTF-8: what every JSON writer puts for a byte that is
// not UTF-8.
const std::string kReplacement = "\xef\xbf\xbd";

TEST_CASE("JSON writers take a Latin-1 part title: check --json, relax --report and info --json") {
  const fs::path deck = latin1_deck("hostile_json");
  const fs::path dir = deck.parent_path();
  const std::string title = "Rail " + kReplacement + " caf" + kReplacement;

  const fs::path json = dir / "check.json";
  auto c = run_cli("hostile_json_check", "check " + shell_quote(deck.string()) + " --json " + shell_quote(json.string()));
  CHECK_MESSAGE(c.status == 0, c.err);
  const std::string report = read_text(json);
  CHECK(report.find("\"title\": \"" + title + "\"") != std::string::npos);

  const fs::path rep = dir / "relax.json";
  auto r = run_cli("hostile_json_relax", "relax " + shell_quote(deck.string()) + " -o " +
                                             shell_quote((dir / "out.k").string()) + " --report " +
                                             shell_quote(rep.string()));
  CHECK_MESSAGE(r.status == 0, r.err);
  const std::string relax_report = read_text(rep);
  CHECK(relax_report.find("\"statistics\"") != std::string::npos);
  CHECK(relax_report.back() == '\n');

  auto i = run_cli("hostile_json_info", "info --json " + shell_quote(deck.string()));
  CHECK_MESSAGE(i.status == 0, i.err);
  CHECK(i.out.find("\"title\": \"" + title + "\"") != std::string::npos);
}

struct BadValue {
  const char* args;      // after the command's fixed arguments
  const char* expected;  // in stderr
};

void check_rejected(const std::string& name, const std::string& command, const BadValue& b) {
  CAPTURE(b.args);
  auto r = run_cli(name, command + " " + b.args);
  CHECK(r.status == 2);
  CHECK_MESSAGE(r.err.find(b.expected) != std::string::npos, r.err);
}

TEST_CASE("relax rejects empty paths and numbers that are NaN, infinite or out of range") {
  const fs::path deck = latin1_deck("hostile_relax");
  const fs::path out = deck.parent_path() / "out.k";
  const std::string cmd = "relax " + shell_quote(deck.string());
  const std::string o = " -o " + shell_quote(out.string());
  for (const BadValue& b : {BadValue{"-o ''", "--output: must not be empty"},
                            BadValue{"--crease nan", "--crease: 'nan' is not a finite number"},
                            BadValue{"--crease 200", "outside [0, 180]"},
                            BadValue{"--corner inf", "--corner: 'inf' is not a finite number"},
                            BadValue{"--tol 0", "--tol: '0' is outside (0, ...]"},
                            BadValue{"--tol nan", "not a finite number"},
                            BadValue{"--move-cap -1", "--move-cap"},
                            BadValue{"--move-cap nan", "not a finite number"},
                            BadValue{"--polish-cap nan", "not a finite number"},
                            BadValue{"--max-iter -1", "--max-iter: '-1' is outside"},
                            BadValue{"--max-iter 99999999999", "--max-iter"},
                            BadValue{"--select ''", "--select: must not be empty"},
                            BadValue{"--report ''", "--report: must not be empty"},
                            BadValue{"--format ''", "--format: must not be empty"}}) {
    const std::string args = std::string(b.args).starts_with("-o") ? b.args : std::string(b.args) + o;
    check_rejected("hostile_relax_args", cmd, {args.c_str(), b.expected});
    CHECK(!fs::exists(out));
  }
}

TEST_CASE("check, generate, convert and info reject empty paths and bad numbers") {
  const fs::path deck = latin1_deck("hostile_other");
  const std::string d = shell_quote(deck.string());
  const std::string g = shell_quote((deck.parent_path() / "g.k").string());
  for (const BadValue& b : {BadValue{"--json ''", "--json: must not be empty"},
                            BadValue{"--metrics-csv ''", "--metrics-csv: must not be empty"},
                            BadValue{"--part ''", "--part: must not be empty"},
                            BadValue{"--target-size inf", "--target-size: 'inf' is not a finite number"},
                            BadValue{"--target-size nan", "not a finite number"},
                            BadValue{"--worst -1", "--worst: '-1' is outside"}})
    check_rejected("hostile_check_args", "check " + d, b);
  for (const BadValue& b : {BadValue{"-o ''", "--output: must not be empty"},
                            BadValue{"--size nan", "--size: 'nan' is not a finite number"},
                            BadValue{"--noise inf", "--noise: 'inf' is not a finite number"},
                            BadValue{"--normal-noise nan", "not a finite number"},
                            BadValue{"--penetration nan", "--penetration: 'nan' is not a finite number"},
                            BadValue{"--length -inf", "not a finite number"},
                            BadValue{"--elements nan", "--elements: 'nan' is not a finite number"},
                            BadValue{"--seed -1", "--seed: '-1' is outside"},
                            BadValue{"--copies 1e9", "--copies: '1e9' is not a whole number"}}) {
    const std::string args = std::string(b.args).starts_with("-o") ? b.args : std::string(b.args) + " -o " + g;
    check_rejected("hostile_generate_args", "generate --preset rail", {args.c_str(), b.expected});
  }
  check_rejected("hostile_convert_args", "convert " + d, {"''", "output: must not be empty"});
  check_rejected("hostile_convert_args", "convert " + d, {(g + " --to ''").c_str(), "--to: must not be empty"});
  check_rejected("hostile_info_args", "info", {"''", "deck: must not be empty"});
}

TEST_CASE("relax --select: a 12000-label list works, deep nesting is an error naming the column") {
  const fs::path deck = latin1_deck("hostile_select");
  const fs::path dir = deck.parent_path();
  // Labels 1..9 repeated: one merged term, every item matches.
  std::string list = "1";
  for (int i = 1; i < 12000; ++i) list += "," + std::to_string(1 + i % 9);
  auto ok = run_cli("hostile_select_list", "relax " + shell_quote(deck.string()) + " -o " +
                                               shell_quote((dir / "a.k").string()) + " --select " + shell_quote(list));
  CHECK_MESSAGE(ok.status == 0, ok.err);
  for (const std::string& deep : {std::string(12000, '(') + "1" + std::string(12000, ')'), std::string(12000, '!') + "1"}) {
    auto r = run_cli("hostile_select_deep", "relax " + shell_quote(deck.string()) + " -o " +
                                                shell_quote((dir / "b.k").string()) + " --select " + shell_quote(deep));
    CHECK(r.status == 2);
    CHECK_MESSAGE(r.err.find("nest deeper than 128 levels (column 129)") != std::string::npos, r.err);
    CHECK(r.err.size() < 600);  // an excerpt, not the 24000 characters
    CHECK(!fs::exists(dir / "b.k"));
  }
}

// AddressSanitizer reserves terabytes of shadow memory at start, so a binary built with it
// cannot start under an address-space limit at all: the case runs in the plain build only.
#if defined(__SANITIZE_ADDRESS__)
#define MW_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MW_TEST_UNDER_ASAN 1
#endif
#endif
#ifndef MW_TEST_UNDER_ASAN
#define MW_TEST_UNDER_ASAN 0
#endif

TEST_CASE("an allocation failure ends the command with exit 2 and names it" * doctest::skip(MW_TEST_UNDER_ASAN != 0)) {
  const fs::path dir = output_dir("hostile_oom");
  // 2e8 elements need tens of GiB; under a 1 GiB address-space limit the first large
  // allocation fails.
  const std::string cmd = "ulimit -v 1000000; " + shell_quote(cli_path().string()) +
                          " generate --preset rail --elements 2e8 -o " + shell_quote((dir / "huge.k").string()) +
                          " 2>" + shell_quote((dir / "err.txt").string());
  const int raw = std::system(("sh -c " + shell_quote(cmd)).c_str());
  REQUIRE(raw != -1);
  REQUIRE(WIFEXITED(raw));
  CHECK(WEXITSTATUS(raw) == 2);
  const std::string err = read_text(dir / "err.txt");
  CHECK_MESSAGE(err.find("out of memory while running 'meshwright generate'") != std::string::npos, err);
  CHECK(!fs::exists(dir / "huge.k"));
}

}  // namespace
}  // namespace mw::test
