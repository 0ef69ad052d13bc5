// Criteria: the crash preset's values, criteria files (overrides, parts, relative thresholds),
// error messages with file, line, column and JSON path, and the JSON round trip.
#include <doctest/doctest.h>

#include <cmath>

#include "core/quality/criteria.h"
#include "tests/quality/quality_test_support.h"
#include "tests/support/test_paths.h"

using namespace mw;
using namespace mw::quality;

namespace {

const Threshold& th(const Criteria& c, Criterion k) { return c.defaults[k]; }

Model three_parts() {
  Model m = mw::test::model_of({{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}});
  m.parts.clear();
  for (Label l : {101, 102, 103}) m.parts.push_back(Part{l, "p", 1.0, kNoLabel, kNoLabel});
  return m;
}

Error parse_error(const std::string& text) {
  Result<Criteria> r = parse_criteria(text, "inline.json");
  REQUIRE_FALSE(r.ok());
  return r.error();
}

}  // namespace

TEST_CASE("the crash preset holds HyperMesh's crash defaults") {
  const Criteria c = crash_preset();
  auto expect = [&](Criterion k, double warning, double failure, std::uint8_t elements) {
    INFO(criterion_info(k).key);
    CHECK(th(c, k).enabled);
    CHECK(th(c, k).warning == warning);
    CHECK(th(c, k).failure == failure);
    CHECK(th(c, k).elements == elements);
  };
  expect(Criterion::kWarpage, 13, 15, kQuads);
  expect(Criterion::kAspectRatio, 4.4, 5, kAllShells);
  expect(Criterion::kQuadMinAngle, 46, 40, kQuads);
  expect(Criterion::kQuadMaxAngle, 134, 140, kQuads);
  expect(Criterion::kTriaMinAngle, 34, 30, kTrias);
  expect(Criterion::kTriaMaxAngle, 112, 120, kTrias);
  expect(Criterion::kSkew, 34, 40, kAllShells);
  expect(Criterion::kJacobian, 0.7, 0.6, kAllShells);
  expect(Criterion::kTaper, 0.5, 0.6, kQuads);
  CHECK(th(c, Criterion::kMinEdgeLength).relative_to_target);
  CHECK(c.defaults.target_size == 5.0);
  CHECK(c.defaults.triangle_share.warning == 0.10);
  CHECK(c.defaults.triangle_share.failure == 0.15);
  CHECK(th(c, Criterion::kTriangleCluster).failure == 1.0);  // two or more triangle neighbours
  CHECK(th(c, Criterion::kDegenerate).enabled);
  CHECK_FALSE(th(c, Criterion::kTimeStep).enabled);
  CHECK_FALSE(th(c, Criterion::kVerdictScaledJacobian).enabled);

  // Minimum edge length: 3.67 / 3.0 mm at the 5 mm target, scaled by --target-size.
  const Model m = three_parts();
  auto r = resolve_criteria(c, m, nullptr);
  CHECK(r[0].thresholds[static_cast<int>(Criterion::kMinEdgeLength)].warning == doctest::Approx(3.67));
  CHECK(r[0].thresholds[static_cast<int>(Criterion::kMinEdgeLength)].failure == doctest::Approx(3.0));
  Criteria c8 = c;
  set_target_size(c8, 8.0);
  r = resolve_criteria(c8, m, nullptr);
  CHECK(r[0].thresholds[static_cast<int>(Criterion::kMinEdgeLength)].failure == doctest::Approx(4.8));

  const auto orr = preset_criteria("crash-openradioss");
  REQUIRE(orr);
  CHECK(orr->defaults.triangle_share.failure == 0.05);
  CHECK_FALSE(preset_criteria("nonsense"));
}

TEST_CASE("a criteria file overrides the base preset, per part too") {
  Result<Criteria> r = load_criteria(mw::test::data_dir() / "criteria_custom.json");
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
  const Criteria& c = *r;
  CHECK(c.name == "custom crash");
  CHECK(c.jacobian_sampling == JacobianSampling::kGaussPoints);
  CHECK(c.time_step_length == TimeStepLength::kLongestDiagonal);
  CHECK(th(c, Criterion::kWarpage).failure == 10);
  CHECK(th(c, Criterion::kWarpage).elements == kQuads);  // kept from the base
  CHECK(th(c, Criterion::kAspectRatio).failure == 5);    // untouched base value
  CHECK(th(c, Criterion::kTimeStep).enabled);
  CHECK_FALSE(th(c, Criterion::kOrientation).enabled);
  CHECK(th(c, Criterion::kVerdictScaledJacobian).elements == kAllShells);
  CHECK(std::isnan(th(c, Criterion::kVerdictScaledJacobian).warning));
  CHECK(c.defaults.material.youngs_modulus == 70000);
  REQUIRE(c.parts.size() == 2);

  Model m = three_parts();
  m.parts.push_back(Part{999, "not in the file", 1.0, kNoLabel, kNoLabel});
  Diagnostics warnings;
  const auto res = resolve_criteria(c, m, &warnings);
  CHECK(warnings.empty());
  const int edge = static_cast<int>(Criterion::kMinEdgeLength), ar = static_cast<int>(Criterion::kAspectRatio);
  CHECK(res[0].thresholds[ar].failure == 8);                          // part 101
  CHECK(res[0].thresholds[edge].warning == doctest::Approx(0.734 * 8));  // its own target size
  CHECK(res[2].thresholds[edge].warning == 1.5);                       // part 103: absolute
  CHECK(std::isnan(res[2].thresholds[edge].failure));
  CHECK(res[2].thresholds[ar].failure == 5);
  CHECK(res[3].thresholds[edge].warning == doctest::Approx(0.734 * 4));  // part 999: the file's defaults
  CHECK(res[0].wave_speed == doctest::Approx(wave_speed(Material{70000, 2.7e-9, 0.33})));
  CHECK(res[0].triangle_share.failure == 0.08);

  Criteria with_missing = c;
  with_missing.parts[0].part_labels.push_back(4711);
  resolve_criteria(with_missing, m, &warnings);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].message.find("4711") != std::string::npos);
}

TEST_CASE("an unknown criterion is reported at its key with the valid names") {
  Result<Criteria> r = load_criteria(mw::test::data_dir() / "criteria_unknown_criterion.json");
  REQUIRE_FALSE(r.ok());
  const Error& e = r.error();
  CHECK(e.line == 5);
  CHECK(e.column == 5);
  CHECK(e.file.find("criteria_unknown_criterion.json") != std::string::npos);
  CHECK(e.message.find("criteria.warpge") != std::string::npos);
  REQUIRE_FALSE(e.details.empty());
  CHECK(e.details[0].find("warpage") != std::string::npos);
}

TEST_CASE("a JSON syntax error names its line and column") {
  Result<Criteria> r = load_criteria(mw::test::data_dir() / "criteria_syntax_error.json");
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().line == 4);
  CHECK(r.error().column > 20);
  CHECK(r.error().message.find("not valid JSON") != std::string::npos);
  CHECK(load_criteria(mw::test::data_dir() / "no_such_file.json").error().code == ErrorCode::kIo);
}

TEST_CASE("a criteria file nested far too deep is an error, not a crash") {
  const std::size_t levels = 300'000;
  const Error e = parse_error("{\"criteria\": " + std::string(levels, '[') + std::string(levels, ']') + "}");
  CHECK(e.code == ErrorCode::kParse);
  CHECK(e.file == "inline.json");
}

TEST_CASE("wrong values in a criteria file say which key and why") {
  struct Case {
    const char* text;
    const char* path;
    int line;
  };
  const Case cases[] = {
      {"{\n  \"criteria\": {\"warpage\": {\"failure\": \"ten\"}}\n}", "criteria.warpage.failure", 2},
      {"{\"criteria\": {\"warpage\": {\"warning\": 20, \"failure\": 15}}}", "criteria.warpage", 1},
      {"{\"criteria\": {\"jacobian\": {\"warning\": 0.5, \"failure\": 0.6}}}", "criteria.jacobian", 1},
      {"{\"criterias\": {}}", "criterias", 1},
      {"{\"criteria\": {\"skew\": {\"elements\": [\"hexa\"]}}}", "criteria.skew.elements[0]", 1},
      {"{\"criteria\": {\"skew\": {\"limit\": 3}}}", "criteria.skew.limit", 1},
      {"{\"parts\": [{\"labels\": [1, \"two\"]}]}", "parts[0].labels[1]", 1},
      {"{\"parts\": [{\"criteria\": {}}]}", "parts[0]", 1},
      {"{\"target_size\": -5}", "target_size", 1},
      {"{\"material\": {\"poisson_ratio\": 0.7}}", "material.poisson_ratio", 1},
      {"{\"base\": \"hypermesh\"}", "base", 1},
      {"{\"jacobian_at\": \"centre\"}", "jacobian_at", 1},
      {"{\"criteria\": {\"min_edge_length\": {\"warning\": 3, \"failure_factor\": 0.5}}}", "criteria.min_edge_length", 1},
      {"{\"triangle_share\": {\"failure\": 15}}", "triangle_share", 1},
      {"[1, 2]", "criteria", 1},
  };
  for (const Case& c : cases) {
    const Error e = parse_error(c.text);
    INFO(c.text << " -> " << e.to_string());
    CHECK(e.message.find(c.path) != std::string::npos);
    CHECK(e.code == ErrorCode::kParse);
    CHECK(e.file == "inline.json");
    if (std::string(c.path) != "criteria") CHECK(e.line == c.line);
  }
  // The column points at the key.
  const Error e = parse_error("{\"criteria\": {\"warpage\": {\"failure\": \"ten\"}}}");
  CHECK(e.column == 27);
}

TEST_CASE("criteria written as JSON read back the same") {
  Criteria c = crash_preset(6.0);
  c.parts.push_back(PartCriteria{{7, 8}, c.defaults});
  c.parts[0].set[Criterion::kWarpage].failure = 20;
  c.parts[0].set.material.density = 2.7e-9;
  const std::string text = criteria_to_json(c);
  Result<Criteria> r = parse_criteria(text, "round-trip.json");
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
  auto same_set = [](const CriteriaSet& a, const CriteriaSet& b) {
    for (int k = 0; k < kCriterionCount; ++k) {
      const Threshold &x = a.thresholds[k], &y = b.thresholds[k];
      INFO(criterion_info(static_cast<Criterion>(k)).key);
      CHECK(x.enabled == y.enabled);
      CHECK(x.elements == y.elements);
      CHECK(x.relative_to_target == y.relative_to_target);
      CHECK((x.warning == y.warning || (std::isnan(x.warning) && std::isnan(y.warning))));
      CHECK((x.failure == y.failure || (std::isnan(x.failure) && std::isnan(y.failure))));
    }
    CHECK(a.target_size == b.target_size);
    CHECK(a.material.density == b.material.density);
    CHECK(a.triangle_share.failure == b.triangle_share.failure);
  };
  same_set(c.defaults, r->defaults);
  REQUIRE(r->parts.size() == 1);
  CHECK(r->parts[0].part_labels == std::vector<Label>{7, 8});
  same_set(c.parts[0].set, r->parts[0].set);
}

TEST_CASE("a criteria file error says file, line, JSON path and what is wrong, with no repeated prefix") {
  // The file names the criteria file; the JSON path is where in it.
  CHECK(parse_error("[1, 2]").to_string() == "inline.json:1:1: expected a JSON object at the top level of the criteria file");
  CHECK(parse_error("{\n  \"target_size\": -5\n}").to_string() == "inline.json:2:3: target_size: must be positive");
  Result<Criteria> r = load_criteria(mw::test::data_dir() / "criteria_unknown_criterion.json");
  REQUIRE_FALSE(r.ok());
  const std::string text = r.error().to_string();
  const std::string first_line = text.substr(0, text.find('\n'));
  CHECK(first_line == (mw::test::data_dir() / "criteria_unknown_criterion.json").string() +
                          ":5:5: criteria.warpge: unknown criterion 'warpge'");
  CHECK(text.find("\n  valid criteria: warpage") != std::string::npos);
  for (const char* bad : {"{\"criteria\": {\"warpage\": {\"failure\": \"ten\"}}}", "{\"criterias\": {}}", "\"x\"",
                          "{\"parts\": [{\"labels\": [1, \"two\"]}]}", "{\"criteria\": 3}"}) {
    const Error e = parse_error(bad);
    INFO(std::string(bad) << " -> " << e.to_string());
    CHECK(e.to_string().find("criteria: criteria") == std::string::npos);
    CHECK(e.keyword.empty());
  }
}
