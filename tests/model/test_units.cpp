// The deck's length unit: stated (LS-DYNA *CONTROL_UNITS, Radioss /BEGIN), inferred from the
// median shell edge (Nastran, Abaqus, LS-DYNA without *CONTROL_UNITS), --unit and --target-size;
// the crash preset's lengths scaled by it so that decks in m, in or cm are judged as their mm
// counterparts (issue 13, "Units").
#include <doctest/doctest.h>

#include <chrono>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/model/units.h"
#include "core/quality/criteria.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/test_paths.h"

using namespace mw;
using io::Deck;
using mw::test::CliRun;
using mw::test::model_path;
using mw::test::run_cli;
using mw::test::shell_quote;

namespace {

Deck load(const std::string& rel) {
  Result<io::Deck> d = io::read_deck(model_path(rel));
  REQUIRE_MESSAGE(d, rel);
  return std::move(*d);
}

// A two-shell LS-DYNA deck in metres (edges 0.01), with `units_card` after *KEYWORD.
std::filesystem::path write_lsdyna(const std::string& name, const std::string& units_card) {
  const std::filesystem::path p = test::output_dir(name) / "plate.k";
  std::ofstream f(p);
  f << "*KEYWORD\n" << units_card << "*PART\nplate\n         1         1\n*SECTION_SHELL\n         1\n     0.001\n"
    << "*NODE\n";
  int id = 1;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) f << std::setw(8) << id++ << std::setw(16) << 0.01 * i << std::setw(16) << 0.01 * j
                                  << std::setw(16) << 0.0 << "\n";
  f << "*ELEMENT_SHELL\n       1       1       1       2       5       4\n       2       1       2       3       6       5\n"
    << "*END\n";
  return p;
}

// From `check`'s text: the unit line and the min edge length failures / all shells.
struct CheckLine {
  std::string unit, source;
  double target = 0;
  long edge_failures = -1, shells = -1;
};
CheckLine parse_check(const std::string& out) {
  CheckLine c;
  std::smatch m;
  if (std::regex_search(out, m, std::regex(R"(unit (\w+) \((\w+)[^)]*\), target size ([0-9.e+-]+))"))) {
    c.unit = m[1];
    c.source = m[2];
    c.target = std::stod(m[3]);
  }
  if (std::regex_search(out, m, std::regex(R"(min edge length +(\d+))"))) c.edge_failures = std::stol(m[1]);
  if (std::regex_search(out, m, std::regex(R"(shells (\d+) \()"))) c.shells = std::stol(m[1]);
  return c;
}

}  // namespace

TEST_CASE("length units: names, factors and parsing") {
  CHECK(mm_per_unit(LengthUnit::kMetre) == 1000.0);
  CHECK(mm_per_unit(LengthUnit::kInch) == 25.4);
  CHECK(mm_per_unit(LengthUnit::kCentimetre) == 10.0);
  CHECK(parse_length_unit("INCH") == LengthUnit::kInch);
  CHECK(parse_length_unit(" m ") == LengthUnit::kMetre);
  CHECK(parse_length_unit("metre") == LengthUnit::kMetre);
  CHECK_FALSE(parse_length_unit("km"));
  CHECK_FALSE(parse_length_unit(""));
  CHECK(std::string(unit_name(LengthUnit::kCentimetre)) == "cm");
}

TEST_CASE("scale_lengths scales the target size (and so the minimum edge length), nothing else") {
  quality::Criteria c = quality::crash_preset();
  quality::Criteria scaled = c;
  quality::scale_lengths(scaled, 1.0 / 1000.0);
  CHECK(scaled.defaults.target_size == doctest::Approx(0.005));
  CHECK(scaled.defaults[quality::Criterion::kMinEdgeLength].failure == c.defaults[quality::Criterion::kMinEdgeLength].failure);
  CHECK(scaled.defaults[quality::Criterion::kWarpage].failure == c.defaults[quality::Criterion::kWarpage].failure);
}

TEST_CASE("LS-DYNA *CONTROL_UNITS states the length unit; an unknown LENGTH warns and is inferred") {
  Result<io::Deck> d = io::read_deck(write_lsdyna("units_control", "*CONTROL_UNITS\n         m         s        kg\n"));
  REQUIRE(d);
  CHECK(d->model.units.source == UnitSource::kStated);
  CHECK(d->model.units.length == LengthUnit::kMetre);
  CHECK(d->model.units.where.find("plate.k:3") != std::string::npos);

  Result<io::Deck> inch = io::read_deck(write_lsdyna("units_control_inch", "*CONTROL_UNITS\n$ length\n      inch\n"));
  REQUIRE(inch);
  CHECK(inch->model.units.length == LengthUnit::kInch);

  Result<io::Deck> bad = io::read_deck(write_lsdyna("units_control_bad", "*CONTROL_UNITS\n   furlong\n"));
  REQUIRE(bad);
  CHECK(bad->model.units.source == UnitSource::kNone);
  bool warned = false;
  for (const Diagnostic& w : bad->warnings) warned = warned || w.message.find("furlong") != std::string::npos;
  CHECK(warned);
  // Without a statement: inferred from the 0.01 edges.
  CHECK(infer_length_unit(bad->model).length == LengthUnit::kMetre);
}

TEST_CASE("Radioss /BEGIN states the unit by code; a factor such as 1 states none") {
  CHECK(load("radioss/TRITUBV4_0000.rad").model.units.length == LengthUnit::kMetre);
  CHECK(load("radioss/TRITUBV4_0000.rad").model.units.source == UnitSource::kStated);
  const Deck bumper = load("radioss/Bumper_Beam_AP_meshed_0000.rad");
  CHECK(bumper.model.units.length == LengthUnit::kMillimetre);
  CHECK(bumper.model.units.source == UnitSource::kStated);
  CHECK(bumper.model.units.where.find("Bumper_Beam_AP_meshed_0000.rad:9") != std::string::npos);
  const Deck box = load("radioss/BOXBEAM_0000.rad");  // "1 1 1"
  CHECK(box.model.units.source == UnitSource::kNone);
  CHECK(resolve_length_unit(box.model, std::nullopt).length == LengthUnit::kMillimetre);
  // The sled's own /BEGIN (mm) is read, not the included dummy's.
  CHECK(load("radioss/example_h305_sled_0000.rad").model.units.where.find("example_h305_sled_0000.rad") !=
        std::string::npos);
}

TEST_CASE("the unit is inferred from the median shell edge where the deck states none") {
  struct Case {
    const char* deck;
    LengthUnit unit;
  };
  // Evidence besides the mesh: belted_dummy has 4.5 kg segments at 0.65 from the origin (kg, m,
  // s); fuselage's coordinates are feet converted to metres (0.3048, 5.4864); battery_pack is a
  // 0.062 x 0.062 plate at z = 0.001 (a 62 mm cell layout in m); the mm decks are car parts with
  // 0.9-2.5 thickness.
  for (const Case& c : {Case{"lsdyna/belted_dummy.k", LengthUnit::kMetre}, Case{"nastran/fuselage.bdf", LengthUnit::kMetre},
                        Case{"nastran/wingbox-L2-Order2.bdf", LengthUnit::kMetre},
                        Case{"nastran/battery_pack.bdf", LengthUnit::kMetre},
                        Case{"lsdyna/car6_crash.k", LengthUnit::kMillimetre}, Case{"lsdyna/bracket.k", LengthUnit::kMillimetre},
                        Case{"nastran/W1000BOstat.dat", LengthUnit::kMillimetre},
                        Case{"abaqus/shell4.inp", LengthUnit::kMillimetre}}) {
    CAPTURE(c.deck);
    const Deck d = load(c.deck);
    CHECK(d.model.units.source == UnitSource::kNone);
    const DeckUnits u = infer_length_unit(d.model);
    CHECK(u.source == UnitSource::kInferred);
    CHECK(std::string(unit_name(u.length)) == unit_name(c.unit));
  }
  CHECK(infer_length_unit(Model{}).source == UnitSource::kNone);  // no shell: the mm default
}

TEST_CASE("check on the non-mm decks: the unit printed, no deck fails every shell for edge length") {
  struct Case {
    const char* deck;
    const char* unit;  // empty: no evidence besides the mesh
    const char* source;
    double fine_mesh = 0;  // a mesh finer than any crash target (deck unit): --target-size it
  };
  for (const Case& c : {Case{"radioss/TRITUBV4_0000.rad", "m", "stated"}, Case{"lsdyna/belted_dummy.k", "m", "inferred"},
                        Case{"nastran/fuselage.bdf", "m", "inferred"}, Case{"nastran/wingbox-L2-Order2.bdf", "m", "inferred"},
                        Case{"nastran/battery_pack.bdf", "m", "inferred", 0.0006}, Case{"nastran/blade_2dv.bdf", "", "inferred"},
                        Case{"lsdyna/airbag_deploy.k", "", "inferred"}, Case{"abaqus/edgeload.inp", "", "inferred"},
                        Case{"nastran/bwb_saero.bdf", "", "inferred"}, Case{"nastran/bwb_geom.blk", "", "inferred"}}) {
    CAPTURE(c.deck);
    // battery_pack's shells are 0.6 mm: they fail a 5 mm crash target in any unit, so its own
    // element size is given (and the unit is still the one inferred).
    const std::string target = c.fine_mesh > 0 ? " --target-size " + std::to_string(c.fine_mesh) : std::string();
    const CliRun r = run_cli("units_check", "check " + shell_quote(model_path(c.deck).string()) + " --worst 0" + target);
    CAPTURE(r.out);
    CHECK((r.status == 0 || r.status == 1));
    const CheckLine line = parse_check(r.out);
    if (*c.unit) CHECK(line.unit == c.unit);
    CHECK(line.source == c.source);
    const std::optional<LengthUnit> u = parse_length_unit(line.unit);
    REQUIRE(u);
    CHECK(line.target == doctest::Approx(c.fine_mesh > 0 ? c.fine_mesh : 5.0 / mm_per_unit(*u)));
    REQUIRE(line.shells > 0);
    CHECK(line.edge_failures < line.shells / 2);
  }
}

TEST_CASE("--unit and --target-size override; --json carries the unit") {
  const std::string deck = shell_quote(model_path("nastran/fuselage.bdf").string());
  CliRun r = run_cli("units_override", "check " + deck + " --worst 0 --unit mm");
  CheckLine line = parse_check(r.out);
  CHECK(line.unit == "mm");
  CHECK(line.source == "user");
  CHECK(line.edge_failures == line.shells);  // what every shell failed before the unit was known

  r = run_cli("units_target", "check " + deck + " --worst 0 --target-size 0.02");
  line = parse_check(r.out);
  CHECK(line.unit == "m");
  CHECK(line.target == doctest::Approx(0.02));

  const std::filesystem::path json = test::output_dir("units_json") / "report.json";
  r = run_cli("units_json_run", "check " + deck + " --worst 0 --json=" + shell_quote(json.string()));
  REQUIRE((r.status == 0 || r.status == 1));
  const nlohmann::json j = nlohmann::json::parse(test::read_text(json));
  CHECK(j["units"]["length"] == "m");
  CHECK(j["units"]["source"] == "inferred");
  CHECK(j["units"]["target_size"].get<double>() == doctest::Approx(0.005));

  r = run_cli("units_bad", "check " + deck + " --unit furlong");
  CHECK(r.status == 2);
  CHECK(r.err.find("furlong") != std::string::npos);
}

TEST_CASE("relax prints the unit and target size it judged with, also in its report") {
  const std::filesystem::path dir = test::output_dir("units_relax");
  const CliRun r = run_cli("units_relax_run", "relax " + shell_quote(model_path("radioss/TRITUBV4_0000.rad").string()) +
                                                  " --max-iter 5 -o " + shell_quote((dir / "out_0000.rad").string()) +
                                                  " --report " + shell_quote((dir / "report.json").string()));
  CAPTURE(r.out);
  CAPTURE(r.err);
  CHECK(r.out.find("unit m (stated: /BEGIN") != std::string::npos);
  CHECK(r.out.find("target size 0.005 m") != std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(test::read_text(dir / "report.json"));
  CHECK(j["units"]["length"] == "m");
}

TEST_CASE("the unit of a 1e6-shell model is inferred from a sample, in milliseconds") {
  generate::Options o;
  o.preset = generate::Preset::kPlate;
  o.target_elements = 1'000'000;
  o.length = 10'000.0;  // a 10 m plate in mm: 10 mm shells
  Result<generate::Generated> g = generate::generate(o);
  REQUIRE(g);
  Model& m = g->model;
  REQUIRE(m.shells.size() > 900'000);
  CHECK(infer_length_unit(m).length == LengthUnit::kMillimetre);
  for (double& x : m.nodes.x) x /= 1000.0;  // the same plate in metres
  for (double& y : m.nodes.y) y /= 1000.0;
  for (double& z : m.nodes.z) z /= 1000.0;
  const auto t0 = std::chrono::steady_clock::now();
  const DeckUnits u = infer_length_unit(m);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE("inferred ", std::string(unit_name(u.length)), " for ", m.shells.size(), " shells in ", ms, " ms (", u.where, ")");
  CHECK(u.length == LengthUnit::kMetre);
}
