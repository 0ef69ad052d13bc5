// Restriction to a node set and hierarchical relaxation (paper, section 4.2).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "core/relax/relax.h"
#include "core/select/selection.h"
#include "tests/relax/test_meshes.h"
#include "core/topology/topology.h"

namespace {

constexpr int kN = 60;

// Mean over quads of the largest deviation of a corner angle from 90 degrees.
double mean_angle_error(const mw::Model& m) {
  double sum = 0;
  for (const auto& q : m.shells.nodes) {
    double worst = 0;
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t a = q[static_cast<std::size_t>(k)], b = q[static_cast<std::size_t>((k + 1) % 4)],
                          c = q[static_cast<std::size_t>((k + 3) % 4)];
      const double ux = m.nodes.x[b] - m.nodes.x[a], uy = m.nodes.y[b] - m.nodes.y[a];
      const double vx = m.nodes.x[c] - m.nodes.x[a], vy = m.nodes.y[c] - m.nodes.y[a];
      const double ang = std::acos((ux * vx + uy * vy) / std::hypot(ux, uy) / std::hypot(vx, vy));
      worst = std::max(worst, std::abs(ang * 180 / std::numbers::pi - 90));
    }
    sum += worst;
  }
  return sum / static_cast<double>(m.shells.size());
}

// A local edit: nodes within 6 elements of the centre of a kN x kN plate moved in-plane.
mw::Model locally_edited_plate() {
  mw::Model m = mw::test::make_plane(kN, kN, 1.0);
  std::vector<std::uint8_t> disc(m.nodes.size(), 0);
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    disc[i] = std::hypot(m.nodes.x[i] - kN / 2.0, m.nodes.y[i] - kN / 2.0) < 6.0 ? 1 : 0;
  mw::test::jitter(m, disc, 0.3, {true, true, false});
  return m;
}

}  // namespace

TEST_CASE("relax: nodes outside the movable set never move") {
  mw::Model m = mw::test::make_plane(20, 20, 1.0);
  mw::test::jitter(m, std::vector<std::uint8_t>(m.nodes.size(), 1), 0.25, {true, true, false});
  const mw::Topology topo = mw::build_topology(m);
  // Nodes of the lower half (labels 1..210: rows 0..9), without one column.
  auto sel = mw::select::select_nodes("1-210 except 5-200", m);
  REQUIRE(sel.ok());
  const std::size_t selected = mw::select::mask_count(*sel);
  auto r = mw::relax::relax(m, topo, {.movable = *sel});
  REQUIRE(r.ok());
  CHECK(r->stats.movable_nodes <= selected);
  CHECK(!r->nodes.empty());
  for (std::uint32_t i : r->nodes) CHECK((*sel)[i] != 0);
  // Locked nodes do not move either.
  mw::Model locked = m;
  for (std::size_t i = 0; i < locked.nodes.size(); ++i) locked.nodes.flags[i] |= mw::kNodeLocked;
  auto none = mw::relax::relax(locked, topo, {});
  REQUIRE(none.ok());
  CHECK(none->nodes.empty());
}

TEST_CASE("relax: hierarchical relaxation of a local edit nearly matches the full one at a fraction of the updates") {
  const mw::Model m = locally_edited_plate();
  const mw::Topology topo = mw::build_topology(m);
  const double before = mean_angle_error(m);
  auto full = mw::relax::relax(m, topo, {.tolerance = 1e-4});
  auto hier = mw::relax::relax(m, topo, {.method = mw::relax::Method::kHierarchical, .tolerance = 1e-4});
  REQUIRE(full.ok());
  REQUIRE(hier.ok());
  mw::Model a = m, b = m;
  mw::relax::apply(a, *full);
  mw::relax::apply(b, *hier);
  const double gain_full = before - mean_angle_error(a), gain_hier = before - mean_angle_error(b);
  MESSAGE("angle error before " << before << ", full gain " << gain_full << " in " << full->stats.node_updates
                                << " updates, hierarchical gain " << gain_hier << " in " << hier->stats.node_updates
                                << " updates (" << hier->stats.iterations << " iterations, seed "
                                << m.nodes.label[hier->stats.seed] << ")");
  CHECK(gain_full > 0);
  CHECK(gain_hier >= 0.9 * gain_full);
  CHECK(hier->stats.node_updates <= full->stats.node_updates / 5);
}

TEST_CASE("relax: a hierarchical seed must be movable") {
  const mw::Model m = locally_edited_plate();
  const mw::Topology topo = mw::build_topology(m);
  auto bad = mw::relax::relax(m, topo, {.method = mw::relax::Method::kHierarchical, .seed = 0});  // a corner
  CHECK(!bad.ok());
  auto good = mw::relax::relax(m, topo, {.method = mw::relax::Method::kHierarchical, .seed = 30 * 61 + 30});
  REQUIRE(good.ok());
  CHECK(good->stats.seed == 30u * 61 + 30);
}

TEST_CASE("relax: the quality polish of a local relaxation stays where the relaxation moved nodes") {
  // A 5 mm plate (passes the crash preset's minimum edge), noisy around its centre, with a few
  // badly skewed shells in a far corner that fail in the input. Relaxing from the centre must
  // not touch the far corner: the polish works only on shells with a node the springs moved.
  constexpr int n = 60;
  constexpr double h = 5.0;
  mw::Model m = mw::test::make_plane(n, n, h);
  std::vector<std::uint8_t> disc(m.nodes.size(), 0), corner(m.nodes.size(), 0);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    disc[i] = std::hypot(m.nodes.x[i] - n * h / 2, m.nodes.y[i] - n * h / 2) < 6 * h ? 1 : 0;
    corner[i] = m.nodes.x[i] > (n - 4) * h && m.nodes.x[i] < n * h && m.nodes.y[i] > (n - 4) * h && m.nodes.y[i] < n * h;
  }
  mw::test::jitter(m, disc, 0.3, {true, true, false});
  std::size_t shifted = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (corner[i] && (std::lround(m.nodes.x[i] / h) + std::lround(m.nodes.y[i] / h)) % 3 == 0) {
      m.nodes.x[i] += 0.4 * h;  // in-plane: corner angles far below the minimum, fixable in-plane
      m.nodes.y[i] += 0.4 * h;
      ++shifted;
    }
  REQUIRE(shifted > 2);
  const mw::Topology topo = mw::build_topology(m);
  const std::uint32_t seed = std::uint32_t((n / 2) * (n + 1) + n / 2);
  auto r = mw::relax::relax(m, topo, {.method = mw::relax::Method::kHierarchical, .seed = seed, .tolerance = 1e-4});
  REQUIRE(r.ok());
  CHECK(!r->nodes.empty());
  std::size_t far_moved = 0;
  for (std::uint32_t i : r->nodes) far_moved += corner[i];
  CHECK(far_moved == 0);
  // The full relaxation, for contrast, does reach and polish the corner.
  auto full = mw::relax::relax(m, topo, {});
  REQUIRE(full.ok());
  std::size_t full_far = 0;
  for (std::uint32_t i : full->nodes) full_far += corner[i];
  CHECK(full_far > 0);
}
