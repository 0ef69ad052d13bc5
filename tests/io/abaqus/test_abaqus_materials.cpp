// *MATERIAL with *DENSITY and isotropic *ELASTIC read for the explicit time step, linked to
// parts through *SHELL SECTION, MATERIAL=; other elastic types, bad numbers, real decks and
// the lossless round trip.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/io/deck_io.h"
#include "tests/io/abaqus/abaqus_test_util.h"

using namespace mw;
using mw::test::has_warning;
using mw::test::read_abaqus;

namespace {

const std::string kMesh =
    "*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 1., 1., 0.\n4, 0., 1., 0.\n"
    "*ELEMENT, TYPE=S4R, ELSET=PLATE\n10, 1, 2, 3, 4\n"
    "*SHELL SECTION, ELSET=PLATE, MATERIAL=Steel\n1.5\n";  // lines 1-9

}  // namespace

TEST_CASE("*MATERIAL with *ELASTIC and *DENSITY gives E, nu, rho; *SHELL SECTION links the part") {
  auto d = read_abaqus(kMesh + "*MATERIAL, NAME=STEEL\n*ELASTIC\n210000., 0.3\n*PLASTIC\n250., 0.\n"
                               "*DENSITY\n7.85e-9,\n",
                       "abaqus_mat_basic");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Materials& mats = d->model.materials;
  REQUIRE(mats.size() == 1);
  CHECK(mats.name[0] == "STEEL");
  CHECK(mats.label[0] == kNoLabel);
  CHECK(mats.youngs_modulus[0] == 210000.0);
  CHECK(mats.poisson_ratio[0] == 0.3);
  CHECK(mats.density[0] == 7.85e-9);
  REQUIRE(d->model.parts.size() == 1);
  CHECK(d->model.parts[0].material_index == 0);
  CHECK(mats.elastic_complete(0));
}

TEST_CASE("Abaqus materials: TYPE=ISO, temperature tables, options that end the material") {
  SUBCASE("TYPE=ISO and a temperature table: the first line") {
    auto d = read_abaqus(kMesh + "*MATERIAL, NAME=Steel\n*DENSITY\n7.85e-9\n*ELASTIC, TYPE=ISO\n"
                                 "210000., 0.3, 20.\n190000., 0.3, 400.\n",
                         "abaqus_mat_iso");
    REQUIRE(d.ok());
    CHECK(d->model.materials.youngs_modulus[0] == 210000.0);
  }
  SUBCASE("a *DENSITY after another keyword belongs to no material") {
    auto d = read_abaqus(kMesh + "*MATERIAL, NAME=Steel\n*ELASTIC\n210000., 0.3\n*STEP\n*DENSITY\n7.85e-9\n",
                         "abaqus_mat_end");
    REQUIRE(d.ok());
    CHECK(std::isnan(d->model.materials.density[0]));
    CHECK_FALSE(d->model.materials.elastic_complete(0));
  }
  SUBCASE("TYPE=ENGINEERING CONSTANTS is not read, with a warning") {
    auto d = read_abaqus(kMesh + "*MATERIAL, NAME=Steel\n*ELASTIC, TYPE=ENGINEERING CONSTANTS\n"
                                 "181000,10300,10300,0.28,0.28,0.4,7150,7150\n7150\n*DENSITY\n1.6e-9\n",
                         "abaqus_mat_ortho");
    REQUIRE(d.ok());
    CHECK(has_warning(*d, "is not read for the time step"));
    CHECK(d->model.materials.density[0] == 1.6e-9);
    CHECK(std::isnan(d->model.materials.youngs_modulus[0]));
  }
}

TEST_CASE("a bad Abaqus material number is a warning naming the line") {
  auto d = read_abaqus(kMesh + "*MATERIAL, NAME=Steel\n*ELASTIC\n2.1e5x, 0.3\n*DENSITY\n7.85e-9\n", "abaqus_mat_bad");
  REQUIRE(d.ok());
  CHECK(has_warning(*d, ":12:"));
  CHECK(has_warning(*d, "has no E"));
  CHECK(std::isnan(d->model.materials.youngs_modulus[0]));
  CHECK(d->model.materials.density[0] == 7.85e-9);
}

TEST_CASE("an Abaqus deck with materials writes back byte for byte") {
  const std::string text = kMesh + "*MATERIAL, NAME=Steel\n*ELASTIC\n210000., 0.3\n*DENSITY\n7.85e-9\n";
  auto d = read_abaqus(text, "abaqus_mat_roundtrip");
  REQUIRE(d.ok());
  const std::filesystem::path out = mw::test::output_dir("abaqus_mat_roundtrip_out") / "out.inp";
  auto w = io::write_deck(*d, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(mw::test::read_text(out) == text);
}

TEST_CASE("real Abaqus decks: material values") {
  SUBCASE("edgeload.inp: *ELASTIC, TYPE=ISO without a density") {
    auto d = io::read_deck(mw::test::model_path("abaqus/edgeload.inp"));
    REQUIRE(d.ok());
    REQUIRE(d->model.materials.size() == 1);
    CHECK(d->model.materials.name[0] == "A");
    CHECK(d->model.materials.youngs_modulus[0] == 10e6);
    CHECK(d->model.materials.poisson_ratio[0] == 0.3);
    CHECK(std::isnan(d->model.materials.density[0]));
    for (const Part& p : d->model.parts)
      if (p.title == "PLATE") CHECK(p.material_index == 0);
  }
  SUBCASE("shell4.inp: engineering constants are not read") {
    auto d = io::read_deck(mw::test::model_path("abaqus/shell4.inp"));
    REQUIRE(d.ok());
    REQUIRE(d->model.materials.size() >= 1);
    CHECK(std::isnan(d->model.materials.youngs_modulus[0]));
  }
}
