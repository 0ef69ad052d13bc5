// MAT1 read for the explicit time step: small, large and free fields, continuations, the
// E/G/NU completion of the MAT1 remarks, bad fields as warnings, PSHELL MID1 links, real decks
// and the lossless round trip.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/io/deck_io.h"
#include "tests/io/nastran/nastran_test_util.h"

using namespace mw;
using mw::test::nastran::read_text;
using mw::test::nastran::row16;
using mw::test::nastran::row8;

namespace {

std::string mesh() {
  return row8({"GRID", "1", "", "0.", "0.", "0."}) + row8({"GRID", "2", "", "1.", "0.", "0."}) +
         row8({"GRID", "3", "", "1.", "1.", "0."}) + row8({"GRID", "4", "", "0.", "1.", "0."}) +
         row8({"CQUAD4", "10", "5", "1", "2", "3", "4"}) + row8({"PSHELL", "5", "7", "1.2"});
}

std::uint32_t material(const io::Deck& d, Label l) {
  const std::uint32_t m = d.model.materials.find(l);
  REQUIRE(m != kNoIndex);
  return m;
}

}  // namespace

TEST_CASE("MAT1 in small fields gives E, nu and rho, and PSHELL MID1 links the part") {
  auto d = read_text(mesh() + row8({"MAT1", "7", "210000.", "80769.", ".3", "7.85-9"}));
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->warnings.empty());
  const std::uint32_t m = material(*d, 7);
  CHECK(d->model.materials.keyword[m] == "MAT1");
  CHECK(d->model.materials.youngs_modulus[m] == 210000.0);
  CHECK(d->model.materials.poisson_ratio[m] == 0.3);
  CHECK(d->model.materials.density[m] == 7.85e-9);
  REQUIRE(d->model.parts.size() == 1);
  CHECK(d->model.parts[0].material == 7);
  CHECK(d->model.parts[0].material_index == m);
}

TEST_CASE("MAT1 in large and free fields, with a continuation") {
  SUBCASE("large field: RHO on the continuation") {
    auto d = read_text(mesh() + row16("MAT1*", {"7", "70000.", "26315.8", "0.33"}) + row16("*", {"2.7E-9"}));
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    const std::uint32_t m = material(*d, 7);
    CHECK(d->model.materials.youngs_modulus[m] == 70000.0);
    CHECK(d->model.materials.poisson_ratio[m] == 0.33);
    CHECK(d->model.materials.density[m] == 2.7e-9);
  }
  SUBCASE("free field") {
    auto d = read_text(mesh() + "MAT1,7,2.1+5,,0.3,7.85-9\n");
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 7);
    CHECK(d->model.materials.youngs_modulus[m] == 210000.0);
    CHECK(d->model.materials.density[m] == 7.85e-9);
  }
  SUBCASE("small field with a continuation line after RHO") {
    auto d = read_text(mesh() + row8({"MAT1", "7", "210000.", "", ".3", "7.85-9", "0.", "0.", "", "+M1"}) +
                       row8({"+M1", "250.", "250."}));
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    CHECK(d->model.materials.density[material(*d, 7)] == 7.85e-9);
  }
}

TEST_CASE("MAT1 completes a blank E or NU from E = 2 (1 + NU) G") {
  SUBCASE("NU blank") {
    auto d = read_text(mesh() + row8({"MAT1", "7", "200000.", "80000.", "", "7.85-9"}));
    REQUIRE(d.ok());
    CHECK(d->model.materials.poisson_ratio[material(*d, 7)] == doctest::Approx(0.25).epsilon(1e-15));
  }
  SUBCASE("E blank") {
    auto d = read_text(mesh() + row8({"MAT1", "7", "", "80000.", ".25", "7.85-9"}));
    REQUIRE(d.ok());
    CHECK(d->model.materials.youngs_modulus[material(*d, 7)] == doctest::Approx(200000.0).epsilon(1e-15));
  }
  SUBCASE("only E: NU is 0") {
    auto d = read_text(mesh() + row8({"MAT1", "7", "200000.", "", "", "7.85-9"}));
    REQUIRE(d.ok());
    CHECK(d->model.materials.poisson_ratio[material(*d, 7)] == 0.0);
  }
  SUBCASE("RHO blank: unknown, so no wave speed from the deck") {
    auto d = read_text(mesh() + row8({"MAT1", "7", "200000.", "", ".3"}));
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 7);
    CHECK(std::isnan(d->model.materials.density[m]));
    CHECK_FALSE(d->model.materials.elastic_complete(m));
  }
}

TEST_CASE("bad MAT1 fields are warnings with the line, never errors") {
  SUBCASE("bad E") {
    auto d = read_text(mesh() + row8({"MAT1", "7", "2.1x5", "", ".3", "7.85-9"}));
    REQUIRE(d.ok());
    REQUIRE(d->warnings.size() == 1);
    CHECK(d->warnings[0].line == 7);
    CHECK(d->warnings[0].column == 17);
    CHECK(d->warnings[0].message.find("has no E") != std::string::npos);
    CHECK(std::isnan(d->model.materials.youngs_modulus[material(*d, 7)]));
  }
  SUBCASE("bad MID: not read") {
    auto d = read_text(mesh() + row8({"MAT1", "x7", "210000.", "", ".3", "7.85-9"}));
    REQUIRE(d.ok());
    REQUIRE(d->warnings.size() == 1);
    CHECK(d->warnings[0].line == 7);
    CHECK(d->model.materials.size() == 0);
    CHECK(d->model.parts[0].material_index == kNoIndex);
  }
}

TEST_CASE("a Nastran deck with MAT1 writes back byte for byte") {
  const std::string text = mesh() + row8({"MAT1", "7", "210000.", "80769.", ".3", "7.85-9"}) + "ENDDATA\n";
  const std::filesystem::path dir = mw::test::output_dir("nastran_mat_roundtrip");
  auto d = read_text(text, dir / "in.bdf");
  REQUIRE(d.ok());
  auto w = io::write_deck(*d, dir / "out.bdf");
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(mw::test::nastran::slurp(dir / "out.bdf") == text);
}

TEST_CASE("real Nastran decks: MAT1 values") {
  SUBCASE("W1000BOstat.dat: small field, G given") {
    auto d = io::read_deck(mw::test::model_path("nastran/W1000BOstat.dat"));
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 1);
    CHECK(d->model.materials.youngs_modulus[m] == 65000.0);
    CHECK(d->model.materials.poisson_ratio[m] == 0.3);
    CHECK(d->model.materials.density[m] == 2.78e-9);
    CHECK(d->model.materials.youngs_modulus[material(*d, 2)] == 200000.0);
    CHECK(d->model.materials.density[material(*d, 2)] == 2.6e-8);
    for (const Part& p : d->model.parts)
      if (p.material == 1) CHECK(p.material_index == m);
  }
  SUBCASE("Bulk_DFEM.bdf: MID right-aligned against E (\"       270000.0\" is MID 2, E 70000.)") {
    auto d = io::read_deck(mw::test::model_path("nastran/Bulk_DFEM.bdf"));
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 2);
    CHECK(d->model.materials.youngs_modulus[m] == 70000.0);
    CHECK(d->model.materials.poisson_ratio[m] == 0.3);
    CHECK(d->model.materials.density[m] == 2.7e-9);
    const std::uint32_t m1 = material(*d, 1);
    CHECK(d->model.materials.youngs_modulus[m1] == 80000.0);
    CHECK(d->model.materials.density[m1] == 2.63e-9);
  }
  SUBCASE("battery_pack.bdf: 8-column fields with a continuation, SI units") {
    auto d = io::read_deck(mw::test::model_path("nastran/battery_pack.bdf"));
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 1);
    CHECK(d->model.materials.youngs_modulus[m] == 7.0e10);
    CHECK(d->model.materials.poisson_ratio[m] == 0.3);
    CHECK(d->model.materials.density[m] == 2780.0);
  }
}
