// The explicit time step uses the deck's material: c = sqrt(E / (rho (1 - nu^2))) per part,
// precedence over the criteria file's material, the source in the check report.
#include <doctest/doctest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "core/io/deck_io.h"
#include "core/quality/evaluator.h"
#include "core/quality/report.h"
#include "core/topology/topology.h"
#include "tests/quality/quality_test_support.h"
#include "tests/support/test_paths.h"

using namespace mw;
using namespace mw::quality;

namespace {

// Two 10 mm squares: shell 0 in part 1 (material 5), shell 1 in part 2 (material 6).
Model two_parts(double e6 = 70000.0) {
  Model m = mw::test::model_of({{{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}},
                                {{20, 0, 0}, {30, 0, 0}, {30, 10, 0}, {20, 10, 0}}});
  m.parts[0].material = 5;
  m.parts.push_back(Part{2, "second", 1.0, kNoLabel, 6});
  m.shells.part[1] = 1;
  std::uint32_t a = m.materials.add(5, "*MAT_ELASTIC");
  m.materials.density[a] = 2.7e-9;  // aluminium in t, mm, s
  m.materials.youngs_modulus[a] = 70000.0;
  m.materials.poisson_ratio[a] = 0.33;
  std::uint32_t b = m.materials.add(6, "*MAT_ELASTIC");
  m.materials.density[b] = 7.85e-9;
  m.materials.youngs_modulus[b] = e6;
  m.materials.poisson_ratio[b] = 0.3;
  link_part_materials(m);
  return m;
}

double time_step(const Model& m, const Criteria& c, std::uint32_t shell) {
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, c);
  return ev.metrics().value(Metric::kTimeStep, shell);
}

}  // namespace

TEST_CASE("the time step of a square of a deck material equals L / c worked out by hand") {
  const Model m = two_parts();
  // Aluminium: 1 - nu^2 = 0.8911, rho (1 - nu^2) = 2.40597e-9, E / that = 2.909429e13 mm^2/s^2,
  // c = 5.393912e6 mm/s; a 10 mm square has L = 10 mm, so dt = 1.853942e-6 s.
  const double c = std::sqrt(70000.0 / (2.7e-9 * (1.0 - 0.33 * 0.33)));
  CHECK(c == doctest::Approx(5.393912e6).epsilon(1e-6));
  CHECK(time_step(m, crash_preset(), 0) == doctest::Approx(10.0 / c).epsilon(1e-12));
  CHECK(time_step(m, crash_preset(), 0) == doctest::Approx(1.853942e-6).epsilon(1e-6));
  // Steel from the deck in part 2.
  CHECK(time_step(m, crash_preset(), 1) == doctest::Approx(10.0 / std::sqrt(70000.0 / (7.85e-9 * 0.91))).epsilon(1e-12));
}

TEST_CASE("precedence: a part override naming a material, then the deck, then the criteria") {
  SUBCASE("the deck's material wins over the criteria defaults") {
    Criteria c = crash_preset();
    c.defaults.material = Material{1000.0, 1e-9, 0.0};
    const auto r = resolve_criteria(c, two_parts(), nullptr);
    CHECK(r[0].material_source == TimeStepMaterial::kDeck);
    CHECK(r[0].wave_speed == doctest::Approx(std::sqrt(70000.0 / (2.7e-9 * (1.0 - 0.33 * 0.33)))));
    CHECK(r.back().material_source == TimeStepMaterial::kCriteria);  // shells without a part
  }
  SUBCASE("a part override without a material keeps the deck's") {
    auto c = parse_criteria(R"({"base": "crash", "parts": [{"labels": [1], "target_size": 8}]})", "c.json");
    REQUIRE_MESSAGE(c.ok(), (c.ok() ? "" : c.error().to_string()));
    const auto r = resolve_criteria(*c, two_parts(), nullptr);
    CHECK(r[0].material_source == TimeStepMaterial::kDeck);
  }
  SUBCASE("a part override naming a material wins for its parts only") {
    auto c = parse_criteria(R"({"base": "crash", "parts": [{"labels": [1], "material":
        {"youngs_modulus": 200000, "density": 8e-9, "poisson_ratio": 0.3}}]})",
                            "c.json");
    REQUIRE_MESSAGE(c.ok(), (c.ok() ? "" : c.error().to_string()));
    const Model m = two_parts();
    const auto r = resolve_criteria(*c, m, nullptr);
    CHECK(r[0].material_source == TimeStepMaterial::kCriteriaPart);
    CHECK(r[0].wave_speed == doctest::Approx(wave_speed(Material{200000, 8e-9, 0.3})));
    CHECK(r[1].material_source == TimeStepMaterial::kDeck);
    // The override survives a round trip through criteria_to_json; parts without one stay without.
    auto again = parse_criteria(criteria_to_json(*c), "again.json");
    REQUIRE(again.ok());
    CHECK(again->parts[0].set.material_override);
    CHECK_FALSE(again->defaults.material_override);
  }
  SUBCASE("an incomplete deck material (no E) falls back to the criteria") {
    const Model m = two_parts(std::numeric_limits<double>::quiet_NaN());
    const auto r = resolve_criteria(crash_preset(), m, nullptr);
    CHECK(r[1].material_source == TimeStepMaterial::kCriteria);
    CHECK(r[1].wave_speed == doctest::Approx(wave_speed(Material{})));
    CHECK(time_step(m, crash_preset(), 1) == doctest::Approx(10.0 / wave_speed(Material{})).epsilon(1e-12));
  }
}

TEST_CASE("the check report says which material each part's time step used") {
  const Model m = two_parts(std::numeric_limits<double>::quiet_NaN());
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  const CheckReport r = make_report(m, ev, "crash", {}, 5);
  std::ostringstream text;
  write_report_text(text, m, ev, r);
  CHECK(text.str().find("time-step material: 1 parts from the deck, ") != std::string::npos);
  CHECK(text.str().find("time-step material: deck *MAT_ELASTIC 5") != std::string::npos);
  const std::string json = report_json(m, ev, r);
  CHECK(json.find("\"time_step_material\": {\n    \"deck\": 1,") != std::string::npos);
  CHECK(json.find("\"source\": \"deck\"") != std::string::npos);
}

TEST_CASE("real deck: wheel.k's *MAT_ELASTIC_TITLE sets the time step of its part") {
  auto d = io::read_deck(mw::test::model_path("lsdyna/wheel.k"));
  REQUIRE(d.ok());
  QualityEvaluator ev;
  ev.evaluate(d->model, Topology{}, crash_preset());
  // MID 1: RO 1.42e-8, E 2.1e5, PR 0.3 (t, mm, s).
  const double c = std::sqrt(2.1e5 / (1.42e-8 * (1.0 - 0.09)));
  bool any = false;
  for (std::size_t p = 0; p < d->model.parts.size(); ++p) {
    if (d->model.parts[p].material != 1) continue;
    any = true;
    CHECK(ev.resolved()[p].material_source == TimeStepMaterial::kDeck);
    CHECK(ev.resolved()[p].wave_speed == doctest::Approx(c).epsilon(1e-12));
  }
  CHECK(any);
  const std::uint32_t e = 0;
  const double l = ev.metrics().value(Metric::kCharacteristicLength, e);
  CHECK(ev.metrics().value(Metric::kTimeStep, e) == doctest::Approx(l / c).epsilon(1e-12));
}
