// *MAT_... cards read for the explicit time step: fixed, free and long fields, _TITLE
// variants, the Johnson-Cook layout, unknown types (density only), bad fields as warnings,
// part links, real decks, and the lossless round trip with materials present.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "tests/io/lsdyna/lsdyna_test_util.h"

using namespace mw;
using mw::test::lsdyna::read_text;

namespace {

const std::string kMesh =
    "*NODE\n"
    "       1             0.0             0.0             0.0\n"
    "       2             1.0             0.0             0.0\n"
    "       3             1.0             1.0             0.0\n"
    "       4             0.0             1.0             0.0\n"
    "*ELEMENT_SHELL\n"
    "      10       1       1       2       3       4\n"
    "*PART\nplate\n         1                   7\n";  // no secid: no section to define

// The material with this label (REQUIREs that there is one).
std::uint32_t material(const io::Deck& d, Label l) {
  const std::uint32_t m = d.model.materials.find(l);
  REQUIRE(m != kNoIndex);
  return m;
}

bool mentions(const io::Deck& d, const std::string& what, int line) {
  for (const Diagnostic& w : d.warnings)
    if (w.message.find(what) != std::string::npos && w.line == line) return true;
  return false;
}

}  // namespace

TEST_CASE("*MAT_ELASTIC in fixed 10-column fields gives rho, E and nu, and links the part") {
  auto d = read_text("mat_fixed", kMesh +
                                      "*MAT_ELASTIC\n"
                                      "$      mid        ro         e        pr\n"
                                      "         7   7.85E-9  210000.0       0.3\n*END\n");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->warnings.empty());
  const std::uint32_t m = material(*d, 7);
  CHECK(d->model.materials.keyword[m] == "*MAT_ELASTIC");
  CHECK(d->model.materials.density[m] == 7.85e-9);
  CHECK(d->model.materials.youngs_modulus[m] == 210000.0);
  CHECK(d->model.materials.poisson_ratio[m] == 0.3);
  CHECK(d->model.materials.elastic_complete(m));
  REQUIRE(d->model.parts.size() == 1);
  CHECK(d->model.parts[0].material == 7);
  CHECK(d->model.parts[0].material_index == m);
}

TEST_CASE("*MAT cards in free format, long format and with a _TITLE line") {
  SUBCASE("free format (commas)") {
    auto d = read_text("mat_free", kMesh + "*MAT_PLASTIC_KINEMATIC\n7,7.8E-9,2.0E+05,0.28,400.\n*END\n");
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 7);
    CHECK(d->model.materials.density[m] == 7.8e-9);
    CHECK(d->model.materials.youngs_modulus[m] == 2.0e5);
    CHECK(d->model.materials.poisson_ratio[m] == 0.28);
  }
  SUBCASE("long format: 20 columns per field") {
    auto d = read_text("mat_long", kMesh + "*MAT_PIECEWISE_LINEAR_PLASTICITY+\n"
                                           "                   7             2.7E-09             70000.0"
                                           "                0.33\n*END\n");
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    const std::uint32_t m = material(*d, 7);
    CHECK(d->model.materials.density[m] == 2.7e-9);
    CHECK(d->model.materials.youngs_modulus[m] == 70000.0);
    CHECK(d->model.materials.poisson_ratio[m] == 0.33);
  }
  SUBCASE("_TITLE: the title line comes first") {
    auto d = read_text("mat_title", kMesh + "*MAT_RIGID_TITLE\nplaten steel\n"
                                            "         7   7.85E-9  210000.0       0.3\n*END\n");
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 7);
    CHECK(d->model.materials.name[m] == "platen steel");
    CHECK(d->model.materials.keyword[m] == "*MAT_RIGID_TITLE");
    CHECK(d->model.materials.youngs_modulus[m] == 210000.0);
  }
  SUBCASE("numbered alias and a blank PR (the manual's default 0)") {
    auto d = read_text("mat_alias", kMesh + "*MAT_024\n         7   7.85E-9  210000.0\n*END\n");
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 7);
    CHECK(d->model.materials.youngs_modulus[m] == 210000.0);
    CHECK(d->model.materials.poisson_ratio[m] == 0.0);
  }
}

TEST_CASE("*MAT_JOHNSON_COOK has G before E on card 1") {
  auto d = read_text("mat_jc", kMesh + "*MAT_JOHNSON_COOK\n"
                                       "$      mid        ro         g         e        pr\n"
                                       "         7   7.83E-9   80770.0  210000.0       0.3\n*END\n");
  REQUIRE(d.ok());
  const std::uint32_t m = material(*d, 7);
  CHECK(d->model.materials.density[m] == 7.83e-9);
  CHECK(d->model.materials.youngs_modulus[m] == 210000.0);
  CHECK(d->model.materials.poisson_ratio[m] == 0.3);
}

TEST_CASE("an unknown *MAT type keeps its density and leaves E and nu unknown") {
  auto d = read_text("mat_unknown", kMesh + "*MAT_ENHANCED_COMPOSITE_DAMAGE\n"
                                            "         7  1.49E-09    121000      8600      8600\n*END\n");
  REQUIRE(d.ok());
  const std::uint32_t m = material(*d, 7);
  CHECK(d->model.materials.density[m] == 1.49e-9);
  CHECK(std::isnan(d->model.materials.youngs_modulus[m]));
  CHECK(std::isnan(d->model.materials.poisson_ratio[m]));
  CHECK_FALSE(d->model.materials.elastic_complete(m));
}

TEST_CASE("bad *MAT fields are warnings naming the line, never errors") {
  SUBCASE("a bad E: the material is kept without E") {
    auto d = read_text("mat_bad_e", kMesh + "*MAT_ELASTIC\n         7   7.85E-9    2.1e5x       0.3\n*END\n");
    REQUIRE(d.ok());
    CHECK(mentions(*d, "has no E", 12));
    const std::uint32_t m = material(*d, 7);
    CHECK(std::isnan(d->model.materials.youngs_modulus[m]));
    CHECK_FALSE(d->model.materials.elastic_complete(m));
  }
  SUBCASE("a bad mid: the material is not read") {
    auto d = read_text("mat_bad_mid", kMesh + "*MAT_ELASTIC\n       abc   7.85E-9  210000.0       0.3\n*END\n");
    REQUIRE(d.ok());
    CHECK(mentions(*d, "is not read", 12));
    CHECK(d->model.materials.size() == 0);
    CHECK(d->model.parts[0].material_index == kNoIndex);
  }
  SUBCASE("no card at all") {
    auto d = read_text("mat_empty", kMesh + "*MAT_ELASTIC\n*END\n");
    REQUIRE(d.ok());
    CHECK(mentions(*d, "no card", 11));
    CHECK(d->model.materials.size() == 0);
  }
  SUBCASE("a part naming a material the deck does not define") {
    auto d = read_text("mat_missing", kMesh + "*MAT_ELASTIC\n         8   7.85E-9  210000.0       0.3\n*END\n");
    REQUIRE(d.ok());
    CHECK(d->model.parts[0].material_index == kNoIndex);
  }
}

TEST_CASE("a deck with *MAT cards writes back byte for byte") {
  const std::string text = kMesh + "*MAT_ELASTIC_TITLE\nsteel\n         7   7.85E-9  210000.0       0.3\n*END\n";
  auto d = read_text("mat_roundtrip", text);
  REQUIRE(d.ok());
  const std::filesystem::path out = mw::test::output_dir("lsdyna_mat_roundtrip_out") / "out.k";
  auto w = io::write_deck(*d, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(mw::test::lsdyna::slurp(out) == text);
}

TEST_CASE("real LS-DYNA decks: the *MAT values of their cards") {
  SUBCASE("wheel.k: *MAT_ELASTIC_TITLE") {
    auto d = io::read_deck(mw::test::model_path("lsdyna/wheel.k"));
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 1);
    CHECK(d->model.materials.name[m] == "MATL1_2000646");
    CHECK(d->model.materials.density[m] == 1.42e-8);
    CHECK(d->model.materials.youngs_modulus[m] == 2.1e5);
    CHECK(d->model.materials.poisson_ratio[m] == 0.3);
    for (const Part& p : d->model.parts)
      if (p.material == 1) CHECK(p.material_index == m);
  }
  SUBCASE("bracket.k: *MAT_ELASTIC in fixed columns (g, mm, ms units)") {
    auto d = io::read_deck(mw::test::model_path("lsdyna/bracket.k"));
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 4204);
    CHECK(d->model.materials.density[m] == 2.8e-6);
    CHECK(d->model.materials.youngs_modulus[m] == 72.4);
    CHECK(d->model.materials.poisson_ratio[m] == 0.33);
  }
  SUBCASE("car6_crash.k: free-format *MAT_RIGID and *MAT_PLASTIC_KINEMATIC, every part linked") {
    auto d = io::read_deck(mw::test::model_path("lsdyna/car6_crash.k"));
    REQUIRE(d.ok());
    CHECK(d->model.materials.size() == 8);
    const std::uint32_t m = material(*d, 8);
    CHECK(d->model.materials.keyword[m] == "*MAT_RIGID");
    CHECK(d->model.materials.density[m] == 7.8e-8);
    CHECK(d->model.materials.youngs_modulus[m] == 2.0e5);
    CHECK(d->model.materials.density[material(*d, 1)] == 1.0e-7);
    for (const Part& p : d->model.parts) CHECK(p.material_index != kNoIndex);
  }
  SUBCASE("input.k: *MAT_ENHANCED_COMPOSITE_DAMAGE keeps only its density") {
    auto d = io::read_deck(mw::test::model_path("lsdyna/input.k"));
    REQUIRE(d.ok());
    const std::uint32_t m = material(*d, 1);
    CHECK(d->model.materials.density[m] == 1.49e-9);
    CHECK_FALSE(d->model.materials.elastic_complete(m));
  }
}

TEST_CASE("*MAT_ADD_EROSION and *MAT_THERMAL_ cards are not materials of a part") {
  auto d = read_text("mat_add", kMesh + "*MAT_ADD_EROSION\n         7       1.0\n"
                                        "*MAT_THERMAL_ISOTROPIC\n         7     1.0e3\n"
                                        "*MAT_ELASTIC\n         7   7.85E-9  210000.0       0.3\n*END\n");
  REQUIRE(d.ok());
  REQUIRE(d->model.materials.size() == 1);
  CHECK(d->model.materials.density[material(*d, 7)] == 7.85e-9);
}
