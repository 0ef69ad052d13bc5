// The quality polish and the acceptance guard (core/relax/detail/acceptance.h), driven directly on
// hand-made "relaxed" positions.
#include <doctest/doctest.h>

#include "core/features/features.h"
#include "core/quality/criteria.h"
#include "core/relax/detail/acceptance.h"
#include "core/relax/report.h"
#include "core/relax/detail/springs.h"
#include "core/relax/surface.h"
#include "core/topology/topology.h"
#include "tests/relax/test_meshes.h"

namespace {

using namespace mw;

// One row of six quads 5 mm high: every edge is a border, so the nodes slide along straight
// lines only. The bottom edges are 3.05 mm, which leaves each 0.05 mm of slack against the
// crash preset's 3 mm minimum edge; the top edges 3.6 mm. Bottom nodes are 0..6, top nodes 7..13.
constexpr double kPitch = 3.05;
Model strip() {
  Model m = test::make_plane(6, 1, 1.0);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double column = m.nodes.x[i];
    m.nodes.x[i] = m.nodes.y[i] == 0 ? kPitch * column : 3 * kPitch + 3.6 * (column - 3);
    m.nodes.y[i] *= 5.0;
  }
  return m;
}

}  // namespace

TEST_CASE("the polish lifts a short edge that only moving two nodes together can lengthen") {
  const Model m = strip();
  const Topology topo = build_topology(m);
  const features::Features f = features::detect_features(m, topo, {});
  std::vector<std::uint8_t> active(m.nodes.size(), 0);
  for (std::size_t i = 0; i < active.size(); ++i)
    active[i] = f.kind[i] == features::NodeKind::kSurface || f.kind[i] == features::NodeKind::kLine ? 1 : 0;
  const relax::OriginalSurface os = relax::fit_original_surface(m, topo, f);
  const relax::SpringSystem sys = relax::build_spring_system(m, topo, f.kind, active);
  relax::Buffers b = relax::make_buffers(m, sys);
  // As a relaxation might leave it: bottom edges 3.05, 3.05, 2.85 (failing), 3.00, 3.30, 3.05.
  // Node 3 cannot move right alone (edge 3-4 would fail) and node 2 is not the relaxation's to
  // move (its shell 0-1 was left alone): node 4 must first give way.
  b.x[3] = b.nx[3] = 3 * kPitch - 0.2;
  b.x[4] = b.nx[4] = 4 * kPitch - 0.25;
  const relax::AcceptanceStats st = relax::accept(m, topo, sys, os, b, {.guard = false});
  CHECK(st.polished_nodes >= 2);
  Model after = m;
  after.nodes.x = b.x;
  after.nodes.y = b.y;
  after.nodes.z = b.z;
  CHECK(relax::criteria_counts(after, topo, quality::crash_preset()).failures == 0);
  for (std::uint32_t i = 0; i < m.nodes.size(); ++i) {
    CAPTURE(i);
    CHECK(b.y[i] == m.nodes.y[i]);  // on its straight border
    CHECK(b.z[i] == m.nodes.z[i]);
    if (i != 3 && i != 4 && i != 10 && i != 11) CHECK(b.x[i] == m.nodes.x[i]);  // only nodes whose shells all moved
  }
}
