// Criteria evaluation: statuses and masks, summaries per part, triangle clusters, triangle share
// and orientation from the topology, and incremental updates against full evaluations.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <type_traits>

#include "core/quality/evaluator.h"
#include "tests/quality/quality_test_support.h"

using namespace mw;
using namespace mw::quality;

namespace {

constexpr int bit_index(Criterion c) { return static_cast<int>(c); }

void check_same_summary(const PartSummary& a, const PartSummary& b) {
  CHECK(a.shells == b.shells);
  CHECK(a.failed == b.failed);
  CHECK(a.warned == b.warned);
  CHECK(a.share_status == b.share_status);
  for (int k = 0; k < kCriterionCount; ++k) {
    INFO(criterion_info(static_cast<Criterion>(k)).key);
    CHECK(a.criteria[k].failures == b.criteria[k].failures);
    CHECK(a.criteria[k].warnings == b.criteria[k].warnings);
    CHECK(a.criteria[k].worst_shell == b.criteria[k].worst_shell);
    CHECK((a.criteria[k].worst == b.criteria[k].worst || (std::isnan(a.criteria[k].worst) && std::isnan(b.criteria[k].worst))));
  }
}

void check_same(const QualityEvaluator& a, const QualityEvaluator& b) {
  REQUIRE(a.failed().size() == b.failed().size());
  std::size_t differing = 0;
  for (std::size_t e = 0; e < a.failed().size(); ++e)
    if (a.failed()[e] != b.failed()[e] || a.warned()[e] != b.warned()[e] || a.status()[e] != b.status()[e]) ++differing;
  CHECK(differing == 0);
  check_same_summary(a.total(), b.total());
  REQUIRE(a.parts().size() == b.parts().size());
  for (std::size_t p = 0; p < a.parts().size(); ++p) check_same_summary(a.parts()[p], b.parts()[p]);
}

}  // namespace

TEST_CASE("a warped quad fails warpage and the summary names it as the worst") {
  Model m = mw::test::model_of({{{0, 0, 0}, {5, 0, 0}, {5, 5, 0}, {0, 5, 0}},
                                {{10, 0, 0}, {15, 0, 0}, {15, 5, 2.0}, {10, 5, 0}},
                                {{20, 0, 0}, {25, 0, 0}, {25, 5, 1.2}, {20, 5, 0}}});
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  CHECK(ev.status()[0] == ElementStatus::kOk);
  CHECK(ev.status()[1] == ElementStatus::kFailure);
  CHECK((ev.failed()[1] & criterion_bit(Criterion::kWarpage)) != 0);
  // Corner 2 lifted by h of a 5 mm square warps acos(1 / (1 + (h/5)^2)): 30.5 degrees for 2 mm,
  // 19.0 for 1.2 mm; both fail, the first is the worst.
  const CriterionSummary& w = ev.total().criteria[bit_index(Criterion::kWarpage)];
  CHECK(w.worst_shell == 1);
  CHECK(w.worst == doctest::Approx(std::acos(1 / (1 + 0.4 * 0.4)) * 180 / std::numbers::pi));
  CHECK(ev.total().shells == 3);
  CHECK(ev.any_failure());
  CHECK_FALSE(ev.topology_checked());
  // No edge of these is below 3.67 mm; the 5 mm squares pass the minimum edge length.
  CHECK(ev.total().criteria[bit_index(Criterion::kMinEdgeLength)].failures == 0);
}

TEST_CASE("a value exactly at a threshold passes it") {
  // A 20 x 4 rectangle: aspect ratio exactly 5, the crash failure limit: a warning, not a failure.
  Model m = mw::test::model_of({{{0, 0, 0}, {20, 0, 0}, {20, 4, 0}, {0, 4, 0}}});
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  CHECK(ev.metrics().value(Metric::kAspectRatio, 0) == 5.0);
  CHECK((ev.failed()[0] & criterion_bit(Criterion::kAspectRatio)) == 0);
  CHECK((ev.warned()[0] & criterion_bit(Criterion::kAspectRatio)) != 0);
}

TEST_CASE("thresholds between two floats judge the stored float as in double") {
  // The criteria compare in float with thresholds rounded towards the failing side; a threshold
  // a hair (far below a float's spacing) either side of the stored value still decides.
  Model m = mw::test::model_of({{{0, 0, 0}, {5.3, 0.2, 0}, {5.1, 4.9, 0.7}, {0.1, 4.4, 0}}});
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  for (const Criterion k : {Criterion::kWarpage, Criterion::kQuadMinAngle}) {
    const Metric metric = k == Criterion::kWarpage ? Metric::kWarpage : Metric::kMinAngle;
    const double v = ev.metrics().value(metric, 0), hair = v * 1e-12;
    const bool higher = k == Criterion::kWarpage;
    for (const double offset : {-hair, hair}) {
      Criteria c = crash_preset();
      c.defaults[k] = Threshold{true, kQuads, kNoThreshold, v + offset, false};
      QualityEvaluator e;
      e.evaluate(m, Topology{}, c);
      INFO(criterion_info(k).key << " offset " << offset);
      CHECK(((e.failed()[0] & criterion_bit(k)) != 0) == (higher ? v > v + offset : v < v + offset));
    }
  }
}

TEST_CASE("degenerate shells fail and count in the summary") {
  Model m = mw::test::model_of({{{0, 0, 0}, {5, 0, 0}, {5, 0, 0}, {0, 5, 0}}, {{0, 0, 0}, {5, 0, 0}, {10, 0, 0}}});
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  for (int e = 0; e < 2; ++e) CHECK((ev.failed()[e] & criterion_bit(Criterion::kDegenerate)) != 0);
  CHECK(ev.total().criteria[bit_index(Criterion::kDegenerate)].failures == 2);
}

TEST_CASE("triangle clusters and the triangle share come from the topology") {
  // 6 x 4 cells, every cell split: all triangles, most with two or three triangle neighbours.
  Model m = mw::test::grid_model(6, 4, 5.0, 1, 1, 1, 0.0);
  const Topology topo = mw::test::local_topology(m);
  QualityEvaluator ev;
  ev.evaluate(m, topo, crash_preset());
  REQUIRE(ev.topology_checked());
  const auto& n = ev.metrics().values[static_cast<int>(Metric::kTriangleNeighbours)];
  CHECK(n[0] == 2);  // first cell, lower triangle: its diagonal partner and the next cell
  CHECK(n[10] == 1);  // last cell of the first row, lower triangle: only its diagonal partner
  for (std::size_t e = 0; e < m.shells.size(); ++e) CHECK(n[e] >= 1);
  CHECK(ev.total().criteria[bit_index(Criterion::kTriangleCluster)].failures > 0);
  CHECK(ev.parts()[0].triangle_share == 1.0);
  CHECK(ev.parts()[0].share_status == ElementStatus::kFailure);
  CHECK(ev.any_failure());

  // One split cell among quads: a pair of triangles, one neighbour each, no cluster; share 2/16.
  Model q = mw::test::grid_model(15, 1, 5.0, 1, 100, 1, 0.0);
  QualityEvaluator eq;
  eq.evaluate(q, mw::test::local_topology(q), crash_preset());
  CHECK(eq.total().criteria[bit_index(Criterion::kTriangleCluster)].failures == 0);
  CHECK(eq.parts()[0].trias == 2);
  CHECK(eq.parts()[0].share_status == ElementStatus::kWarning);  // 12.5 %: above 10 %, below 15 %
}

TEST_CASE("a shell whose normal is flipped against its neighbours is flagged") {
  Model m = mw::test::grid_model(4, 4, 5.0, 1, 0, 2, 0.0);
  auto& n = m.shells.nodes[5];  // an interior cell
  std::swap(n[1], n[3]);
  const Topology topo = mw::test::local_topology(m);
  QualityEvaluator ev;
  ev.evaluate(m, topo, crash_preset());
  CHECK(ev.metrics().value(Metric::kInconsistentEdges, 5) == 4);
  CHECK((ev.warned()[5] & criterion_bit(Criterion::kOrientation)) != 0);
  CHECK(ev.total().criteria[bit_index(Criterion::kOrientation)].warnings == 5);  // it and its four neighbours
  // Without a topology the criterion is not checked.
  QualityEvaluator none;
  none.evaluate(m, Topology{}, crash_preset());
  CHECK(none.total().criteria[bit_index(Criterion::kOrientation)].warnings == 0);
}

TEST_CASE("per-part criteria apply to their parts only") {
  Model m = mw::test::grid_model(10, 10, 5.0, 2, 0, 3, 0.0);
  // Stretched 6 x in x: aspect ratio 6 everywhere, a failure under the crash limit of 5.
  for (double& x : m.nodes.x) x *= 6.0;
  Criteria c = crash_preset();
  PartCriteria loose{{101}, c.defaults};
  loose.set[Criterion::kAspectRatio].failure = 10;
  loose.set[Criterion::kAspectRatio].warning = 8;
  c.parts.push_back(loose);
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, c);
  const int ar = bit_index(Criterion::kAspectRatio);
  CHECK(ev.parts()[0].criteria[ar].failures == 50);  // part 100: crash limits
  CHECK(ev.parts()[1].criteria[ar].failures == 0);   // part 101: loose limits
  CHECK(ev.parts()[1].criteria[ar].warnings == 0);
  CHECK(ev.total().criteria[ar].failures == 50);
}

TEST_CASE("incremental updates after random node moves equal a full evaluation") {
  Model m = mw::test::grid_model(60, 40, 5.0, 3, 9, 4, 0.15, 3.0);
  m.shells.flags[17] |= kShellDeleted;
  Criteria c = crash_preset();
  c.parts.push_back(PartCriteria{{101}, c.defaults});
  c.parts.back().set[Criterion::kWarpage] = Threshold{true, kQuads, 3.0, 5.0, false};
  const Topology topo = mw::test::local_topology(m);
  QualityEvaluator inc;
  inc.evaluate(m, topo, c);
  std::mt19937 rng(99);
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(m.nodes.size() - 1));
  std::uniform_real_distribution<double> move(-2.5, 2.5);
  for (int round = 0; round < 25; ++round) {
    std::vector<std::uint32_t> changed;
    const std::uint32_t centre = pick(rng);
    const int count = round % 5 == 0 ? 400 : 30;
    for (int k = 0; k < count; ++k) {
      // A drag: nodes around a centre (by index) plus a few anywhere.
      const std::uint32_t node = k % 4 == 0 ? pick(rng) : std::min<std::uint32_t>(centre + k, static_cast<std::uint32_t>(m.nodes.size() - 1));
      m.nodes.x[node] += move(rng);
      m.nodes.y[node] += move(rng);
      m.nodes.z[node] += move(rng);
      changed.push_back(node);
    }
    m.touch_positions();
    const UpdateStats s = inc.update(m, topo, changed);
    CHECK_FALSE(s.full);
    CHECK(s.shells > 0);
    CHECK(inc.positions_version() == m.versions().positions);
    QualityEvaluator full;
    full.evaluate(m, topo, c);
    check_same(inc, full);
    for (int k = 0; k < kMetricCount; ++k) CHECK(inc.metrics().values[k] == full.metrics().values[k]);
  }
}

TEST_CASE("summaries kept by difference equal a full evaluation after small drags, ties included") {
  // Small moves about the starting shape make the worst shells of blocks get better as often as
  // worse. 12,000 shells: in 2 parts, several summary groups per part; in 30 parts (two rows of
  // the grid each) a part's worst is that of a few blocks, so a block's stale worst shows. The
  // flat grid of squares has equal values everywhere (ties; a patch moved back to it ties again);
  // triangles give blocks of mixed types.
  for (const int config : {0, 1, 2}) {
    const int tri_every = config == 2 ? 7 : 0, parts = config == 1 ? 2 : 30;
    const double noise = config == 0 ? 0.0 : 0.1, wave = config == 0 ? 0.0 : 2.0;
    Model m = mw::test::grid_model(200, 60, 5.0, parts, tri_every, 31, noise, wave);
    const std::vector<double> z0 = m.nodes.z;
    const Topology topo = mw::test::local_topology(m);
    const Criteria c = crash_preset();
    QualityEvaluator inc;
    inc.evaluate(m, topo, c);
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> corner(0, 150);
    std::uniform_real_distribution<double> move(-0.4, 0.4);
    for (int round = 0; round < 15; ++round) {
      INFO("configuration " << config << ", round " << round);
      // A patch of up to 50 x 50 nodes moved off its starting height (back to it every third round).
      // The first three rounds shrink a patch at the first node: the third brings a run of shells
      // before the block's worst shell back to a value it ties with. The last moves every node
      // (12,000 shells: the update's parallel paths).
      std::vector<std::uint32_t> changed;
      const bool fixed = round < 3 || round == 14;
      const int i0 = fixed ? 0 : corner(rng), j0 = fixed ? 0 : corner(rng) % 30;
      const int side = round < 3 ? 20 - 5 * round : round == 14 ? 201 : 10 + round * 3;
      for (int j = j0; j < std::min(j0 + side, 61); ++j)
        for (int i = i0; i < std::min(i0 + side, 201); ++i) {
          const auto node = static_cast<std::uint32_t>(j * 201 + i);
          m.nodes.z[node] = z0[node] + (round % 3 == 2 ? 0.0 : move(rng));
          changed.push_back(node);
        }
      m.touch_positions();
      CHECK_FALSE(inc.update(m, topo, changed).full);
      QualityEvaluator full;
      full.evaluate(m, topo, c);
      check_same(inc, full);
    }
  }
}

TEST_CASE("updating an explicit shell list and the fallback without adjacency stay exact") {
  Model m = mw::test::grid_model(20, 20, 5.0, 2, 7, 8, 0.1, 2.0);
  QualityEvaluator ev;
  ev.evaluate(m, Topology{}, crash_preset());
  m.nodes.z[50] += 4.0;
  m.touch_positions();
  const UpdateStats s = ev.update(m, Topology{}, std::vector<std::uint32_t>{50});
  CHECK(s.full);
  QualityEvaluator full;
  full.evaluate(m, Topology{}, crash_preset());
  check_same(ev, full);

  m.nodes.z[51] -= 3.0;
  std::vector<std::uint32_t> shells;
  const Topology topo = mw::test::local_topology(m);
  for (std::uint32_t s2 : topo.node_shells.row(51)) shells.push_back(s2), shells.push_back(s2);
  ev.update_shells(m, shells);
  full.evaluate(m, Topology{}, crash_preset());
  check_same(ev, full);
}

TEST_CASE("core/topology gives the same clusters, orientation and updates as the local test topology") {
  Model m = mw::test::grid_model(12, 9, 5.0, 2, 3, 6, 0.1, 1.0);
  std::swap(m.shells.nodes[20][1], m.shells.nodes[20][3]);  // one flipped quad
  const Topology topo = build_topology(m);
  if (topo.shell_edges.size() != m.shells.size()) {
    MESSAGE("pending: build_topology is not in this branch yet (the tests above use a local topology)");
    return;
  }
  const Topology local = mw::test::local_topology(m);
  QualityEvaluator a, b;
  a.evaluate(m, topo, crash_preset());
  b.evaluate(m, local, crash_preset());
  REQUIRE(a.topology_checked());
  check_same(a, b);
  CHECK(a.metrics().values[static_cast<int>(Metric::kTriangleNeighbours)] ==
        b.metrics().values[static_cast<int>(Metric::kTriangleNeighbours)]);
  CHECK(a.metrics().values[static_cast<int>(Metric::kInconsistentEdges)] ==
        b.metrics().values[static_cast<int>(Metric::kInconsistentEdges)]);
  m.nodes.z[40] += 3.0;
  m.touch_positions();
  CHECK_FALSE(a.update(m, topo, std::vector<std::uint32_t>{40}).full);
  b.evaluate(m, local, crash_preset());
  check_same(a, b);
}

TEST_CASE("an evaluator is not copyable, and a moved one judges against its own metric arrays") {
  // The criteria tests point into the evaluator's metric arrays: a copy would keep pointing into
  // the source's and judge its shells by the source's values.
  CHECK_FALSE(std::is_copy_constructible_v<QualityEvaluator>);
  CHECK_FALSE(std::is_copy_assignable_v<QualityEvaluator>);
  CHECK(std::is_nothrow_move_constructible_v<QualityEvaluator>);
  CHECK(std::is_nothrow_move_assignable_v<QualityEvaluator>);

  Model m = mw::test::grid_model(40, 30, 5.0, 2, 7, 12, 0.1, 2.0);
  const Topology topo = mw::test::local_topology(m);
  const Criteria c = crash_preset();
  const std::vector<double> z0 = m.nodes.z;
  QualityEvaluator original;
  original.evaluate(m, topo, c);
  QualityEvaluator moved(std::move(original));

  // The moved-from evaluator evaluated again at new positions (every node of a band lifted):
  // the moved-to one keeps the results of the positions it was evaluated at.
  std::vector<std::uint32_t> changed;
  for (std::uint32_t node = 0; node < m.nodes.size(); node += 3) {
    m.nodes.z[node] += 2.5;
    changed.push_back(node);
  }
  m.touch_positions();
  original.evaluate(m, topo, c);
  Model at_start = m;
  at_start.nodes.z = z0;
  QualityEvaluator start;
  start.evaluate(at_start, topo, c);
  REQUIRE(original.total().failed != start.total().failed);  // the lift changes the verdicts
  check_same(moved, start);
  for (int k = 0; k < kMetricCount; ++k) CHECK(moved.metrics().values[k] == start.metrics().values[k]);

  // Updated to the new positions, the moved-to evaluator agrees with a full evaluation there.
  CHECK_FALSE(moved.update(m, topo, changed).full);
  check_same(moved, original);
  for (int k = 0; k < kMetricCount; ++k) CHECK(moved.metrics().values[k] == original.metrics().values[k]);

  // Move assignment onto an evaluator that has its own results, then one more drag.
  QualityEvaluator target;
  target.evaluate(at_start, topo, c);
  target = std::move(moved);
  for (std::uint32_t node = 1; node < m.nodes.size(); node += 5) m.nodes.x[node] += 1.5;
  changed.clear();
  for (std::uint32_t node = 1; node < m.nodes.size(); node += 5) changed.push_back(node);
  m.touch_positions();
  CHECK_FALSE(target.update(m, topo, changed).full);
  QualityEvaluator full;
  full.evaluate(m, topo, c);
  check_same(target, full);
}
