// /MAT blocks read for the explicit time step: laws with "E nu" on their third card, other
// laws (density only), bad fields and ids as warnings, unit systems, /PART links, real decks
// and the lossless round trip.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/io/deck_io.h"
#include "tests/io/radioss/radioss_test_support.h"

using namespace mw;
using namespace mw::test::rad;

namespace {

const std::string kBegin =
    "#RADIOSS STARTER\n/BEGIN\nrun\n      2022         0\n"
    "                  Mg                  mm                   s\n"
    "                  Mg                  mm                   s\n";

// A unit square of one part (7) with property 3 and material 9; `extra` starts at line 20.
std::string square_deck(const std::string& extra) {
  return kBegin + "/NODE\n" + node(1, "0", "0", "0") + "\n" + node(2, "1", "0", "0") + "\n" +
         node(3, "1", "1", "0") + "\n" + node(4, "0", "1", "0") + "\n/PART/7\nplate\n" + ints({3, 9}) +
         "\n/PROP/SHELL/3\nprop\n" + ints({24, 0}) + "\n\n" + ints({5, 0}) + real20("1.5") + "\n" + extra +
         "/SHELL/7\n" + ints({1, 1, 2, 3, 4}) + "\n/END\n";
}

std::string material(const std::string& keyword, const std::string& rho, const std::string& e,
                     const std::string& nu) {
  return keyword + "\nsteel\n#              RHO_I\n" + real20(rho) + "\n#                  E                  nu\n" +
         real20(e) + real20(nu) + "\n";
}

std::uint32_t find(const io::Deck& d, Label l) {
  const std::uint32_t m = d.model.materials.find(l);
  REQUIRE(m != kNoIndex);
  return m;
}

}  // namespace

TEST_CASE("/MAT/ELAST gives rho, E and nu; /PART's mat_ID links the part") {
  auto d = read_text(square_deck(material("/MAT/ELAST/9", "7.85E-9", "210000", ".3")));
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->warnings.empty());
  const std::uint32_t m = find(*d, 9);
  CHECK(d->model.materials.keyword[m] == "/MAT/ELAST");
  CHECK(d->model.materials.name[m] == "steel");
  CHECK(d->model.materials.density[m] == 7.85e-9);
  CHECK(d->model.materials.youngs_modulus[m] == 210000.0);
  CHECK(d->model.materials.poisson_ratio[m] == 0.3);
  REQUIRE(d->model.parts.size() == 1);
  CHECK(d->model.parts[0].material_index == m);
}

TEST_CASE("/MAT law names and numbers with the E nu card, and laws read for density only") {
  for (const char* kw : {"/MAT/LAW1/9", "/MAT/LAW2/9", "/MAT/PLAS_JOHNS/9", "/MAT/LAW36/9", "/MAT/plas_tab/9",
                         "/MAT/COWPER/9", "/MAT/LAW13/9"}) {
    CAPTURE(kw);
    auto d = read_text(square_deck(material(kw, "2.7E-9", "70000", ".33")));
    REQUIRE(d.ok());
    const std::uint32_t m = find(*d, 9);
    CHECK(d->model.materials.youngs_modulus[m] == 70000.0);
    CHECK(d->model.materials.poisson_ratio[m] == 0.33);
    CHECK(d->model.materials.elastic_complete(m));
  }
  auto d = read_text(square_deck(material("/MAT/FOAM_VISC/9", "1E-10", "3", ".1")));
  REQUIRE(d.ok());
  const std::uint32_t m = find(*d, 9);
  CHECK(d->model.materials.density[m] == 1e-10);
  CHECK(std::isnan(d->model.materials.youngs_modulus[m]));
  CHECK_FALSE(d->model.materials.elastic_complete(m));
}

TEST_CASE("bad /MAT fields and ids are warnings naming the line") {
  SUBCASE("bad E") {
    auto d = read_text(square_deck(material("/MAT/ELAST/9", "7.85E-9", "21O000", ".3")));
    REQUIRE(d.ok());
    REQUIRE(d->warnings.size() == 1);
    CHECK(d->warnings[0].line == 25);
    CHECK(d->warnings[0].message.find("has no E") != std::string::npos);
    CHECK(std::isnan(d->model.materials.youngs_modulus[find(*d, 9)]));
  }
  SUBCASE("bad density") {
    auto d = read_text(square_deck(material("/MAT/ELAST/9", "7.85E-9x", "210000", ".3")));
    REQUIRE(d.ok());
    REQUIRE(d->warnings.size() == 1);
    CHECK(d->warnings[0].line == 23);
    CHECK(std::isnan(d->model.materials.density[find(*d, 9)]));
  }
  SUBCASE("bad mat_ID") {
    auto d = read_text(square_deck(material("/MAT/ELAST/x9", "7.85E-9", "210000", ".3")));
    REQUIRE(d.ok());
    REQUIRE(d->warnings.size() == 1);
    CHECK(d->warnings[0].line == 20);
    CHECK(d->model.materials.size() == 0);
    CHECK(d->model.parts[0].material_index == kNoIndex);
  }
  SUBCASE("no E nu card") {
    auto d = read_text(square_deck("/MAT/ELAST/9\nsteel\n" + real20("7.85E-9") + "\n"));
    REQUIRE(d.ok());
    REQUIRE(d->warnings.size() == 1);
    CHECK(d->warnings[0].message.find("no card with E and nu") != std::string::npos);
  }
  SUBCASE("a local unit system: values are not converted, so they stay unknown") {
    auto d = read_text(square_deck(material("/MAT/ELAST/9/1", "7.85E-9", "210000", ".3")));
    REQUIRE(d.ok());
    CHECK_FALSE(d->model.materials.elastic_complete(find(*d, 9)));
  }
}

TEST_CASE("a Radioss deck with /MAT writes back byte for byte") {
  const std::string text = square_deck(material("/MAT/ELAST/9", "7.85E-9", "210000", ".3"));
  const std::filesystem::path dir = mw::test::output_dir("radioss_mat_roundtrip");
  auto d = read_text(text, dir / "in_0000.rad");
  REQUIRE(d.ok());
  auto w = io::write_deck(*d, dir / "out_0000.rad");
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(slurp(dir / "out_0000.rad") == text);
}

TEST_CASE("real Radioss decks: /MAT values") {
  SUBCASE("BOXBEAM_0000.rad: /MAT/PLAS_JOHNS/2") {
    auto d = io::read_deck(mw::test::model_path("radioss/BOXBEAM_0000.rad"));
    REQUIRE(d.ok());
    const std::uint32_t m = find(*d, 2);
    CHECK(d->model.materials.name[m] == "NASTRAN_MID_2");
    CHECK(d->model.materials.density[m] == .00779999979);
    CHECK(d->model.materials.youngs_modulus[m] == 210000.0);
    CHECK(d->model.materials.poisson_ratio[m] == .300000012);
    for (const Part& p : d->model.parts)
      if (p.material == 2) CHECK(p.material_index == m);
  }
  SUBCASE("CRA2AV4_0000.rad: three PLAS_JOHNS, every part linked") {
    auto d = io::read_deck(mw::test::model_path("radioss/CRA2AV4_0000.rad"));
    REQUIRE(d.ok());
    CHECK(d->model.materials.size() == 3);
    const std::uint32_t m = find(*d, 1);
    CHECK(d->model.materials.density[m] == .0079);
    CHECK(d->model.materials.youngs_modulus[m] == 199355.0);
    for (const Part& p : d->model.parts) CHECK(p.material_index != kNoIndex);
  }
}
