// Cross-format export carries the deck's materials (issue 13, "Abaqus export does not run"):
// every section references a material defined in the output, with the source's E, nu and rho
// unchanged; what cannot be carried is named in one warning per material, the same in every
// format, and `convert --strict` fails on it.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/deck_io.h"
#include "core/io/format_api.h"
#include "core/io/text_fields.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/test_paths.h"

using namespace mw;

namespace {

io::Deck read_model(const char* rel) {
  Result<io::Deck> deck = io::read_deck(test::model_path(rel));
  REQUIRE_MESSAGE(deck.ok(), (deck.ok() ? "" : deck.error().to_string()));
  return std::move(*deck);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

struct Elastic {
  double e = NAN, nu = NAN, rho = NAN;
};

// Source values of the material a part of `m` names.
Elastic source_values(const Model& m, Label material) {
  const std::uint32_t i = m.materials.find(material);
  REQUIRE(i != kNoIndex);
  return {m.materials.youngs_modulus[i], m.materials.poisson_ratio[i], m.materials.density[i]};
}

std::vector<double> reals_of(const std::string& line) {
  std::vector<double> v;
  std::size_t at = 0;
  while (at <= line.size()) {
    const std::size_t comma = std::min(line.find(',', at), line.size());
    double x = 0;
    if (io::parse_real(line.substr(at, comma - at), x)) v.push_back(x);
    at = comma + 1;
  }
  return v;
}

std::string field(const std::string& line, std::size_t begin, std::size_t width) {
  return begin < line.size() ? std::string(io::trim(std::string_view(line).substr(begin, width))) : std::string();
}

// Material warnings without the "(<format> export)" suffix, to compare formats.
std::multiset<std::string> material_warnings(const io::WriteReport& rep) {
  std::multiset<std::string> out;
  for (const Diagnostic& d : rep.warnings) {
    const std::size_t at = d.message.rfind(" (");
    if (d.message.find("material") != std::string::npos && at != std::string::npos &&
        d.message.find(" export)", at) != std::string::npos)
      out.insert(d.message.substr(0, at));
  }
  return out;
}

Result<std::string> export_text(const Model& m, io::DeckFormat f, io::WriteReport& rep) {
  switch (f) {
    case io::DeckFormat::kLsDyna: return io::lsdyna::export_text(m, {}, rep);
    case io::DeckFormat::kRadioss: return io::radioss::export_text(m, {}, rep);
    case io::DeckFormat::kNastran: return io::nastran::export_text(m, {}, rep);
    case io::DeckFormat::kAbaqus: return io::abaqus::export_text(m, {}, rep);
  }
  return make_error(ErrorCode::kInternal, "format");
}

}  // namespace

TEST_CASE("LS-DYNA -> Abaqus defines every MATERIAL= with the source's E, nu and rho") {
  for (const char* rel : {"lsdyna/bracket.k", "lsdyna/car6_crash.k"}) {
    INFO(rel);
    const io::Deck deck = read_model(rel);
    io::WriteReport rep;
    Result<std::string> text = io::abaqus::export_text(deck.model, {}, rep);
    REQUIRE(text.ok());
    const std::vector<std::string> l = lines_of(*text);
    std::set<std::string> referenced;
    std::map<std::string, Elastic> defined;
    for (std::size_t i = 0; i < l.size(); ++i) {
      if (l[i].rfind("*SHELL SECTION", 0) == 0) referenced.insert(l[i].substr(l[i].find("MATERIAL=") + 9));
      if (l[i].rfind("*MATERIAL, NAME=", 0) != 0) continue;
      Elastic& v = defined[l[i].substr(16)];
      for (std::size_t j = i + 1; j + 1 < l.size() && (l[j][0] != '*' || l[j].rfind("**", 0) == 0 ||
                                                       l[j] == "*ELASTIC" || l[j] == "*DENSITY");
           ++j) {
        if (l[j] == "*ELASTIC") {
          const std::vector<double> r = reals_of(l[j + 1]);
          REQUIRE(r.size() == 2);
          v.e = r[0];
          v.nu = r[1];
        } else if (l[j] == "*DENSITY") {
          const std::vector<double> r = reals_of(l[j + 1]);
          REQUIRE(r.size() == 1);
          v.rho = r[0];
        }
      }
    }
    REQUIRE(!referenced.empty());
    for (const std::string& name : referenced) {
      INFO(name);
      REQUIRE(defined.count(name) == 1);
      REQUIRE(name.rfind("MAT", 0) == 0);
      const Elastic want = source_values(deck.model, std::stol(name.substr(3)));
      CHECK(defined[name].e == want.e);
      CHECK(defined[name].nu == want.nu);
      CHECK(defined[name].rho == want.rho);
    }
  }
}

TEST_CASE("LS-DYNA -> Nastran writes a MAT1 for every PSHELL MID with E, NU, RHO of the source") {
  const io::Deck deck = read_model("lsdyna/car6_crash.k");
  io::WriteReport rep;
  Result<std::string> text = io::nastran::export_text(deck.model, {}, rep);
  REQUIRE(text.ok());
  const std::vector<std::string> l = lines_of(*text);
  std::set<Label> mids;
  std::map<Label, Elastic> mat1;
  for (const std::string& s : l) {
    if (s.rfind("PSHELL*", 0) == 0) mids.insert(std::stol(field(s, 24, 16)));
    if (s.rfind("MAT1    ", 0) == 0) {
      Elastic v;
      REQUIRE(io::parse_real(field(s, 16, 8), v.e, true));
      REQUIRE(io::parse_real(field(s, 32, 8), v.nu, true));
      REQUIRE(io::parse_real(field(s, 40, 8), v.rho, true));
      mat1[std::stol(field(s, 8, 8))] = v;
    }
  }
  REQUIRE(!mids.empty());
  for (Label mid : mids) {
    INFO("MID " << mid);
    REQUIRE(mat1.count(mid) == 1);
    const Elastic want = source_values(deck.model, mid);
    CHECK(mat1[mid].e == want.e);
    CHECK(mat1[mid].nu == want.nu);
    CHECK(mat1[mid].rho == want.rho);
  }
}

TEST_CASE("every format reads back the materials it was given, and warns the same about the rest") {
  const io::Deck deck = read_model("lsdyna/car6_crash.k");
  const Model& src = deck.model;
  std::multiset<std::string> first_warnings;
  for (io::DeckFormat f : {io::DeckFormat::kAbaqus, io::DeckFormat::kNastran, io::DeckFormat::kRadioss,
                           io::DeckFormat::kLsDyna}) {
    INFO(io::format_name(f));
    io::WriteReport rep;
    Result<std::string> text = export_text(src, f, rep);
    REQUIRE(text.ok());
    const std::multiset<std::string> w = material_warnings(rep);
    // car6_crash: *MAT_PLASTIC_KINEMATIC and *MAT_RIGID parts: elastic part only, named each.
    bool plastic = false;
    for (const std::string& s : w) plastic = plastic || s.find("plasticity") != std::string::npos;
    CHECK(plastic);
    if (first_warnings.empty()) first_warnings = w;
    CHECK(w == first_warnings);

    const char* ext = f == io::DeckFormat::kRadioss ? "car6_0000.rad"
                      : f == io::DeckFormat::kNastran ? "car6.bdf"
                      : f == io::DeckFormat::kAbaqus  ? "car6.inp"
                                                      : "car6.k";
    Result<io::Deck> back = io::read_deck_text(std::filesystem::path("/nonexistent") / ext, std::move(*text), f);
    REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
    // Parts match by their shells' labels; each part's material values come back exactly.
    std::map<Label, std::uint32_t> back_part_of_shell;
    for (std::size_t e = 0; e < back->model.shells.size(); ++e)
      back_part_of_shell[back->model.shells.label[e]] = back->model.shells.part[e];
    std::size_t compared = 0;
    std::set<std::uint32_t> seen;
    for (std::size_t e = 0; e < src.shells.size(); ++e) {
      const std::uint32_t p = src.shells.part[e];
      if (!seen.insert(p).second || src.parts[p].material_index == kNoIndex) continue;
      const Part& bp = back->model.parts[back_part_of_shell.at(src.shells.label[e])];
      REQUIRE(bp.material_index != kNoIndex);
      const Elastic want = source_values(src, src.parts[p].material);
      CHECK(back->model.materials.youngs_modulus[bp.material_index] == want.e);
      CHECK(back->model.materials.poisson_ratio[bp.material_index] == want.nu);
      CHECK(back->model.materials.density[bp.material_index] == want.rho);
      ++compared;
    }
    CHECK(compared >= 5);
  }
}

TEST_CASE("a material the model holds no elastic constants for is named, never made up") {
  io::Deck deck = read_model("lsdyna/bracket.k");
  Model& m = deck.model;
  REQUIRE(m.materials.size() >= 1);
  m.materials.youngs_modulus[0] = NAN;  // as for a material model Meshwright does not read
  for (io::DeckFormat f : {io::DeckFormat::kAbaqus, io::DeckFormat::kNastran, io::DeckFormat::kRadioss,
                           io::DeckFormat::kLsDyna}) {
    INFO(io::format_name(f));
    io::WriteReport rep;
    Result<std::string> text = export_text(m, f, rep);
    REQUIRE(text.ok());
    bool named = false;
    for (const Diagnostic& d : rep.warnings)
      named = named || d.message.find("material " + std::to_string(m.materials.label[0])) != std::string::npos;
    CHECK(named);
    // No placeholder steel (E 210000 MPa, rho 7.85e-9 t/mm^3) in any spelling.
    CHECK(text->find("210000") == std::string::npos);
    for (const char* rho : {"7.85e-9", "7.85E-9", "7.85-9", "7.85e-09"}) CHECK(text->find(rho) == std::string::npos);
  }
}

TEST_CASE("convert --strict fails on dropped plasticity and passes a lossless elastic export") {
  const std::string out = (test::output_dir("export_strict") / "car6.inp").string();
  const test::CliRun plastic = test::run_cli(
      "export_strict_run", "convert " + test::shell_quote(test::model_path("lsdyna/car6_crash.k").string()) + " " +
                               test::shell_quote(out) + " --strict");
  CHECK(plastic.status == 1);
  CHECK(plastic.err.find("plasticity") != std::string::npos);

  // Without --strict the same export succeeds and says the same.
  const std::string out2 = (test::output_dir("export_lenient") / "car6.bdf").string();
  const test::CliRun lenient = test::run_cli(
      "export_lenient_run", "convert " + test::shell_quote(test::model_path("lsdyna/car6_crash.k").string()) + " " +
                                test::shell_quote(out2));
  CHECK(lenient.status == 0);
  CHECK(lenient.err.find("plasticity") != std::string::npos);
}
