// The mid-side offset of second-order shells (issue #13): its definition on a tiny S8R / S6 pair,
// the crash preset's criterion, incremental updates when only a mid-side node moves, `meshwright
// check` on shell4.inp with one mid-side node moved by 40 % of its edge, and a first-order deck's
// report without it.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/quality/midside_metric.h"
#include "core/quality/report.h"
#include "core/topology/topology.h"
#include "tests/support/test_paths.h"

namespace {

using mw::quality::Criterion;
using mw::quality::Metric;

// A 10 x 10 quad8 (corners 0-3, mid-side nodes 4-7 at the edge midpoints) and a triangle6 on its
// right edge (corners 1, 8, 2; mid-side nodes 5 (shared), 9, 10). Deck length unit.
mw::Model quad8_and_tria6() {
  mw::Model m;
  const double p[][3] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}, {5, 0, 0}, {10, 5, 0},
                         {5, 10, 0}, {0, 5, 0},  {20, 5, 0},  {15, 2.5, 0}, {15, 7.5, 0}};
  for (int i = 0; i < 11; ++i) m.nodes.add(i + 1, p[i][0], p[i][1], p[i][2]);
  m.parts.push_back(mw::Part{.label = 1, .title = "plate", .thickness = 1.0});
  m.shells.add(1, 0, {0, 1, 2, 3}, mw::ShellType::kQuad8);
  m.shells.add(2, 0, {1, 8, 2, 2}, mw::ShellType::kTria6);
  m.shells.midside = {{4, 5, 6, 7}, {9, 10, 5, mw::kNoIndex}};
  return m;
}

struct Run {
  int status = -1;
  std::string output;
};

Run run_cli(const std::string& args, const std::filesystem::path& dir) {
  const auto log = dir / "output.txt";
  const std::string cmd = "\"" + mw::test::cli_path().string() + "\" " + args + " > \"" + log.string() + "\" 2>&1";
  const int rc = std::system(cmd.c_str());
  Run r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string q(const std::filesystem::path& p) { return "\"" + p.string() + "\""; }

}  // namespace

TEST_CASE("midside metric: offset from the edge midpoint over the edge length, worst edge") {
  mw::Model m = quad8_and_tria6();
  CHECK(mw::quality::has_midside_nodes(m));
  CHECK(mw::quality::midside_offset(m, 0) == 0.0);
  // The tria6's straight edges: 1 -> 8 has its mid-side node 9 at its midpoint (15, 2.5).
  CHECK(mw::quality::midside_offset(m, 1) == doctest::Approx(0.0));
  m.nodes.x[4] = 7.0;  // node 5 slides 2 mm along the 10 mm edge 0-1
  CHECK(mw::quality::midside_edge_offset(m, 0, 0) == doctest::Approx(0.2));
  m.nodes.z[6] = 4.0;  // node 7 bulges 4 mm off edge 2-3
  CHECK(mw::quality::midside_offset(m, 0) == doctest::Approx(0.4));
  // A zero-length edge: no NaN, the worst value.
  m.nodes.x[1] = 0.0;
  m.nodes.y[1] = 0.0;
  CHECK(mw::quality::midside_edge_offset(m, 0, 0) == mw::quality::kHuge);
  // Shells without mid-side nodes: 0.
  mw::Model first = quad8_and_tria6();
  first.shells.midside.clear();
  CHECK(!mw::quality::has_midside_nodes(first));
  CHECK(mw::quality::midside_offset(first, 0) == 0.0);
}

TEST_CASE("midside metric: the crash preset fails a shell beyond 0.1 of the edge, warns beyond 0.05") {
  mw::Model m = quad8_and_tria6();
  const mw::quality::Criteria crash = mw::quality::crash_preset();
  const mw::quality::Threshold& t = crash.defaults[Criterion::kMidsideOffset];
  CHECK(t.enabled);
  CHECK(t.warning == 0.05);
  CHECK(t.failure == 0.1);
  const mw::Topology topo = mw::build_topology(m);
  mw::quality::QualityEvaluator ev;
  ev.evaluate(m, topo, crash);
  const std::uint32_t bit = mw::quality::criterion_bit(Criterion::kMidsideOffset);
  CHECK((ev.failed()[0] & bit) == 0);
  CHECK((ev.warned()[0] & bit) == 0);
  // Move only the shared mid-side node 6 (index 5) by 0.4 of its edge: both shells fail, and an
  // incremental update sees it although the node is no corner.
  m.nodes.x[5] += 4.0;
  m.touch_positions();
  const std::uint32_t changed[] = {5};
  ev.update(m, topo, changed);
  CHECK(ev.metrics().value(Metric::kMidsideOffset, 0) == doctest::Approx(0.4));
  CHECK((ev.failed()[0] & bit) != 0);
  CHECK((ev.failed()[1] & bit) != 0);
  CHECK(ev.total().criteria[static_cast<int>(Criterion::kMidsideOffset)].failures == 2);
  // 0.07 of the edge: a warning only.
  m.nodes.x[5] = 10.7;
  m.touch_positions();
  ev.update(m, topo, changed);
  CHECK((ev.failed()[0] & bit) == 0);
  CHECK((ev.warned()[0] & bit) != 0);
  // The same as a full evaluation.
  mw::quality::QualityEvaluator full;
  full.evaluate(m, topo, crash);
  CHECK(full.metrics().values[static_cast<int>(Metric::kMidsideOffset)] == ev.metrics().values[static_cast<int>(Metric::kMidsideOffset)]);
}

TEST_CASE("midside metric: meshwright check fails the S6 shell of shell4.inp whose mid-side node moved 40 % of its edge") {
  auto deck = mw::io::read_deck(mw::test::model_path("abaqus/shell4.inp"));
  if (!deck) {
    MESSAGE("skipped: " << deck.error().message);
    return;
  }
  mw::Model& m = deck->model;
  REQUIRE(mw::quality::has_midside_nodes(m));
  // The first shell's first mid-side node, moved across its edge (in the shell's plane) by 0.4
  // of the edge length.
  const std::size_t s = 0;
  const std::uint32_t a = m.shells.nodes[s][0], b = m.shells.nodes[s][1], mid = m.shells.midside[s][0];
  REQUIRE(mid != mw::kNoIndex);
  const double before = mw::quality::midside_offset(m, s);
  CHECK(before < 0.05);
  const double ex = m.nodes.x[b] - m.nodes.x[a], ey = m.nodes.y[b] - m.nodes.y[a], ez = m.nodes.z[b] - m.nodes.z[a];
  m.nodes.x[mid] += 0.4 * ex;  // along the edge: the midpoint measure sees a slide as well as a bulge
  m.nodes.y[mid] += 0.4 * ey;
  m.nodes.z[mid] += 0.4 * ez;
  m.touch_positions();
  CHECK(mw::quality::midside_edge_offset(m, s, 0) == doctest::Approx(0.4).epsilon(0.1));
  const auto dir = mw::test::output_dir("midside_check");
  const auto moved = dir / "shell4_moved.inp";
  REQUIRE(mw::io::write_deck(*deck, moved).ok());
  const auto json = dir / "report.json", csv = dir / "metrics.csv";
  const Run r = run_cli("check " + q(moved) + " --json " + q(json) + " --metrics-csv " + q(csv), dir);
  INFO(r.output);
  CHECK(r.status == 1);
  CHECK(r.output.find("mid-side offset") != std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(read_file(json));
  CHECK(j["total"]["criteria"]["midside_offset"]["failures"].get<int>() >= 1);
  CHECK(j["total"]["criteria"]["midside_offset"]["worst_element"].get<long long>() == m.shells.label[s]);
  bool listed = false;
  for (const auto& w : j["worst"])
    if (w["label"].get<long long>() == m.shells.label[s]) {
      listed = true;
      CHECK(w["status"] == "failure");
      CHECK(std::find(w["failed"].begin(), w["failed"].end(), "midside_offset") != w["failed"].end());
      CHECK(w["metrics"]["midside_offset"].get<double>() == doctest::Approx(0.4).epsilon(0.1));
    }
  CHECK(listed);
  const std::string table = read_file(csv);
  CHECK(table.substr(0, table.find('\n')).find(",midside_offset,") != std::string::npos);
}

TEST_CASE("midside metric: a first-order deck's check report has no mid-side offset") {
  auto deck = mw::io::read_deck(mw::test::model_path("lsdyna/bracket.k"));
  if (!deck) {
    MESSAGE("skipped: " << deck.error().message);
    return;
  }
  CHECK(!mw::quality::has_midside_nodes(deck->model));
  const auto dir = mw::test::output_dir("midside_first_order");
  const auto json = dir / "report.json", csv = dir / "metrics.csv";
  const Run r = run_cli("check " + q(mw::test::model_path("lsdyna/bracket.k")) + " --json " + q(json) + " --metrics-csv " + q(csv), dir);
  INFO(r.output);
  CHECK((r.status == 0 || r.status == 1));
  CHECK(r.output.find("mid-side") == std::string::npos);
  const std::string report = read_file(json), table = read_file(csv);
  CHECK(report.find("midside") == std::string::npos);
  // The CSV's metric columns are the first-order metrics, as before the mid-side offset existed.
  std::string expected = "label,type,part,status,failed,warned";
  for (int k = 0; k < mw::quality::kMetricCount; ++k)
    if (static_cast<Metric>(k) != Metric::kMidsideOffset) expected += std::string(",") + mw::quality::metric_info(static_cast<Metric>(k)).key;
  expected += ",warp_diagonal,degenerate";
  CHECK(table.substr(0, table.find('\n')) == expected);
  // And the evaluator's value is 0 for every shell, so no first-order shell is judged by it.
  const mw::Topology topo = mw::build_topology(deck->model);
  mw::quality::QualityEvaluator ev;
  ev.evaluate(deck->model, topo, mw::quality::crash_preset());
  for (float v : ev.metrics().values[static_cast<int>(Metric::kMidsideOffset)]) CHECK(v == 0.0f);
  CHECK(ev.total().criteria[static_cast<int>(Criterion::kMidsideOffset)].failures == 0);
}
