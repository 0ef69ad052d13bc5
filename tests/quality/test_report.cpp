// Reports: the summary over selected parts, the worst-element ranking, the text tables, the JSON
// report and the per-element CSV.
#include <doctest/doctest.h>

#include <sstream>

#include <nlohmann/json.hpp>

#include "core/quality/report.h"
#include "tests/quality/quality_test_support.h"

using namespace mw;
using namespace mw::quality;

namespace {

// Part 100: a good 5 mm quad, a warped quad, a degenerate quad. Part 101: a thin triangle.
Model sample() {
  Model m = mw::test::model_of({{{0, 0, 0}, {5, 0, 0}, {5, 5, 0}, {0, 5, 0}},
                                {{10, 0, 0}, {15, 0, 0}, {15, 5, 2.0}, {10, 5, 0}},
                                {{20, 0, 0}, {25, 0, 0}, {25, 0, 0}, {20, 5, 0}},
                                {{30, 0, 0}, {40, 0, 0}, {35, 1, 0}}});
  m.parts[0].label = 100;
  m.parts.push_back(Part{101, "thin", 1.0, kNoLabel, kNoLabel});
  m.shells.part[3] = 1;
  for (std::size_t s = 0; s < m.shells.size(); ++s) m.shells.label[s] = static_cast<Label>(1000 + s);
  return m;
}

}  // namespace

TEST_CASE("the report ranks degenerate and multiply failing shells first") {
  const Model m = sample();
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  const CheckReport r = make_report(m, ev, "crash", {}, 10);
  CHECK(r.failed);
  CHECK(r.total.shells == 4);
  CHECK(r.total.failed == 3);
  REQUIRE(r.worst.size() == 3);
  CHECK(r.worst[0] == 2);  // degenerate
  CHECK(r.parts.size() == 2);  // no "(no part)" entry without such shells
  // Only part 101.
  const std::vector<std::uint32_t> only = {1};
  const CheckReport r1 = make_report(m, ev, "crash", only, 10);
  CHECK(r1.total.shells == 1);
  REQUIRE(r1.worst.size() == 1);
  CHECK(r1.worst[0] == 3);
  CHECK(make_report(m, ev, "crash", {}, 1).worst.size() == 1);
}

TEST_CASE("the text report has a row per criterion, per part and per worst element") {
  const Model m = sample();
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  std::ostringstream out;
  write_report_text(out, m, ev, make_report(m, ev, "crash", {}, 5));
  const std::string text = out.str();
  INFO(text);
  CHECK(text.find("criteria: crash (target size 5)") != std::string::npos);
  CHECK(text.find("warpage") != std::string::npos);
  CHECK(text.find("part 101 \"thin\"") != std::string::npos);
  CHECK(text.find("worst 3 elements") != std::string::npos);
  CHECK(text.find("1002") != std::string::npos);
  CHECK(text.find("not checked: no topology") != std::string::npos);
}

TEST_CASE("the JSON report carries totals, parts and worst elements with labels") {
  const Model m = sample();
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  const nlohmann::json j = nlohmann::json::parse(report_json(m, ev, make_report(m, ev, "crash", {}, 10)));
  CHECK(j["failed"] == true);
  CHECK(j["total"]["shells"] == 4);
  CHECK(j["total"]["criteria"]["warpage"]["failures"] == 1);
  CHECK(j["total"]["criteria"]["warpage"]["worst_element"] == 1001);
  CHECK(j["parts"].size() == 2);
  CHECK(j["parts"][1]["label"] == 101);
  CHECK(j["worst"][0]["label"] == 1002);
  CHECK(j["worst"][0]["failed"][0] == "aspect_ratio");  // bit order; the degenerate shell fails many
  CHECK(j["worst"][0]["metrics"].contains("time_step"));
}

TEST_CASE("the metrics CSV has one row per shell and every metric") {
  const Model m = sample();
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  std::ostringstream out;
  write_metrics_csv(out, m, ev, {});
  std::istringstream in(out.str());
  std::string header, line;
  std::getline(in, header);
  // A first-order model: every metric but the mid-side offset (listed for second-order decks only).
  CHECK(std::count(header.begin(), header.end(), ',') == 6 + (kMetricCount - 1) + 2 - 1);
  CHECK(header.rfind("label,type,part,status,failed,warned,area,", 0) == 0);
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    CHECK(std::count(line.begin(), line.end(), ',') == 6 + (kMetricCount - 1) + 2 - 1);
  }
  CHECK(rows == 4);
  CHECK(out.str().find("1001,quad,100,failure,warpage") != std::string::npos);
  CHECK(out.str().find("1003,tria,101,") != std::string::npos);
  // Part filter.
  std::ostringstream part;
  const std::vector<std::uint32_t> only = {0};
  write_metrics_csv(part, m, ev, only);
  const std::string text = part.str();
  CHECK(std::count(text.begin(), text.end(), '\n') == 4);
}
