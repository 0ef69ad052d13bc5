// Feature detection (paper, section 4.2): crease angle with the "in line" rule, borders,
// corners; and the fold safety of the relaxation.
#include <doctest/doctest.h>

#include "core/features/features.h"
#include "core/relax/relax.h"
#include "tests/relax/test_meshes.h"
#include "core/topology/topology.h"

namespace {

using namespace mw::features;
using namespace mw::relax;

std::size_t count_bits(const Features& f, std::uint8_t bit) {
  std::size_t n = 0;
  for (std::uint8_t b : f.edge_bits) n += (b & bit) ? 1 : 0;
  return n;
}

// Index of the topology edge joining a and b.
std::size_t edge_of(const mw::Topology& t, std::uint32_t a, std::uint32_t b) {
  for (std::size_t e = 0; e < t.edge_nodes.size(); ++e)
    if ((t.edge_nodes[e][0] == std::min(a, b)) && (t.edge_nodes[e][1] == std::max(a, b))) return e;
  return t.edge_nodes.size();
}

}  // namespace

TEST_CASE("features: a flat plate has its border as lines and its four corners") {
  const mw::Model m = mw::test::make_plane(6, 4, 1.0);
  const mw::Topology t = mw::build_topology(m);
  const Features f = detect_features(m, t, {});
  CHECK(count_bits(f, kEdgeBoundary) == 2 * (6 + 4));
  CHECK(count_bits(f, kEdgeCreaseCandidate) == 0);
  CHECK(f.corners == 4);
  CHECK(f.line_nodes == 2 * (5 + 3));
  CHECK(f.kind[0] == NodeKind::kCorner);
  CHECK(f.kind[1] == NodeKind::kLine);
  CHECK(f.kind[8] == NodeKind::kSurface);
}

TEST_CASE("features: a fold along a line is a crease; its ends on the border are corners") {
  // 6 x 4 plate folded 60 degrees along x = 3.
  mw::Model m = mw::test::make_plane(6, 4, 1.0);
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes.x[i] > 3) {
      const double d = m.nodes.x[i] - 3;
      m.nodes.x[i] = 3 + d * 0.5;
      m.nodes.z[i] = d * std::sqrt(3.0) / 2;
    }
  const mw::Topology t = mw::build_topology(m);
  const Features f = detect_features(m, t, {});
  CHECK(count_bits(f, kEdgeCrease) == 4);
  CHECK(f.kind[3] == NodeKind::kCorner);       // (3, 0): crease meets the border
  CHECK(f.kind[7 + 3] == NodeKind::kLine);     // (3, 1): on the crease
  CHECK(f.kind[4 * 7 + 3] == NodeKind::kCorner);
  // A larger crease angle than the fold: no crease.
  const Features g = detect_features(m, t, {.crease_angle_deg = 70});
  CHECK(count_bits(g, kEdgeCrease) == 0);
}

TEST_CASE("features: a single sharp edge without an in-line partner is not a visible edge") {
  // Lift the far side of one quad of a plate by 0.7: the edge it hinges on bends by
  // atan(0.7) = 35 degrees, the edges continuing it by atan(0.7 / sqrt2) = 26 degrees only.
  mw::Model m = mw::test::make_plane(6, 6, 1.0);
  // Quad (2..3, 2..3); hinge edge (2,2)-(3,2); lift nodes (2,3) and (3,3).
  auto id = [](int i, int j) { return static_cast<std::uint32_t>(j * 7 + i); };
  m.nodes.z[id(2, 3)] = 0.7;
  m.nodes.z[id(3, 3)] = 0.7;
  const mw::Topology t = mw::build_topology(m);
  const Features f = detect_features(m, t, {.crease_angle_deg = 30});
  const std::size_t hinge = edge_of(t, id(2, 2), id(3, 2));
  REQUIRE(hinge < t.edge_nodes.size());
  CHECK((f.edge_bits[hinge] & kEdgeCreaseCandidate) != 0);
  CHECK((f.edge_bits[hinge] & kEdgeCrease) == 0);
  CHECK(f.kind[id(2, 2)] == NodeKind::kSurface);
}

TEST_CASE("features: part borders are lines unless switched off") {
  mw::Model m = mw::test::make_plane(4, 2, 1.0);
  m.parts.push_back(mw::Part{.label = 2, .title = "second"});
  for (std::size_t s = 4; s < 8; ++s) m.shells.part[s] = 1;  // upper row of quads
  const mw::Topology t = mw::build_topology(m);
  CHECK(count_bits(detect_features(m, t, {}), kEdgePartBorder) == 4);
  CHECK(detect_features(m, t, {}).kind[5 + 2] == NodeKind::kLine);  // (2, 1) on the border
  CHECK(count_bits(detect_features(m, t, {.part_borders = false}), kEdgePartBorder) == 0);
}

TEST_CASE("relax: steps that would fold an element are refused and counted") {
  // Heavy noise and an overshooting step: without the check, elements fold.
  mw::Model m = mw::test::make_plane(20, 20, 1.0);
  std::vector<std::uint8_t> inner(m.nodes.size(), 0);
  for (int j = 1; j < 20; ++j)
    for (int i = 1; i < 20; ++i) inner[static_cast<std::size_t>(j * 21 + i)] = 1;
  mw::test::jitter(m, inner, 0.3, {true, true, false});
  const mw::Topology t = mw::build_topology(m);
  auto inverted = [&](const mw::Model& mm) {
    int bad = 0;
    for (const auto& q : mm.shells.nodes)
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t a = q[static_cast<std::size_t>(k)], b = q[static_cast<std::size_t>((k + 1) % 4)],
                            c = q[static_cast<std::size_t>((k + 3) % 4)];
        const double cz = (mm.nodes.x[b] - mm.nodes.x[a]) * (mm.nodes.y[c] - mm.nodes.y[a]) -
                          (mm.nodes.y[b] - mm.nodes.y[a]) * (mm.nodes.x[c] - mm.nodes.x[a]);
        bad += cz <= 0 ? 1 : 0;
      }
    return bad;
  };
  REQUIRE(inverted(m) == 0);
  const RelaxParams params{.max_iterations = 60, .time_step = 1.9, .damping = 0.0, .move_cap = 0};  // no cap: let it overshoot
  auto r = relax(m, t, params);
  REQUIRE(r.ok());
  CHECK(r->stats.inversions_prevented > 0);
  mw::Model after = m;
  apply(after, *r);
  CHECK(inverted(after) == 0);
  MESSAGE("prevented " << r->stats.inversions_prevented << " steps");
}
