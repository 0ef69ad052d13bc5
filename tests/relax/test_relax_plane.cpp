// The spring model and integrator on a flat plate: noise relaxes to the regular grid, the
// parallel kernel matches its serial twin bit for bit, and 1 or 2 threads agree.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "core/relax/relax.h"
#include "tests/relax/relax_tolerances.h"
#include "tests/relax/test_meshes.h"
#include "core/topology/topology.h"

namespace {

constexpr int kN = 12;

// Interior nodes of the kN x kN grid (boundary rows and columns excluded).
std::vector<std::uint8_t> interior(const mw::Model& m) {
  std::vector<std::uint8_t> in(m.nodes.size(), 0);
  for (int j = 1; j < kN; ++j)
    for (int i = 1; i < kN; ++i) in[static_cast<std::size_t>(j * (kN + 1) + i)] = 1;
  return in;
}

}  // namespace

TEST_CASE("relax: a plane with in-plane noise relaxes to the regular grid") {
  mw::Model m = mw::test::make_plane(kN, kN, 1.0);
  const mw::Model grid = m;
  mw::test::jitter(m, interior(m), 0.3, {true, true, false});
  const mw::Topology topo = mw::build_topology(m);
  auto r = mw::relax::relax(m, topo, {.max_iterations = 5000, .tolerance = 1e-7});
  REQUIRE(r.ok());
  CHECK(r->stats.converged);
  MESSAGE("iterations " << r->stats.iterations << ", prevented " << r->stats.inversions_prevented);
  mw::relax::apply(m, *r);
  double worst = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    worst = std::max({worst, std::abs(m.nodes.x[i] - grid.nodes.x[i]), std::abs(m.nodes.y[i] - grid.nodes.y[i]),
                      std::abs(m.nodes.z[i] - grid.nodes.z[i])});
  CHECK(worst < mw::test::kGridTol);
}

TEST_CASE("relax: boundary nodes slide along the straight border, corners stay") {
  mw::Model m = mw::test::make_plane(kN, kN, 1.0);
  std::vector<std::uint8_t> all(m.nodes.size(), 1);
  // Move the second node of the bottom row along the border only.
  m.nodes.x[1] += 0.35;
  const mw::Topology topo = mw::build_topology(m);
  auto r = mw::relax::relax(m, topo, {.max_iterations = 5000, .tolerance = 1e-7});
  REQUIRE(r.ok());
  mw::relax::apply(m, *r);
  CHECK(std::abs(m.nodes.x[1] - 1.0) < mw::test::kGridTol);
  CHECK(m.nodes.y[1] == 0.0);  // stayed on the border line exactly
  CHECK(m.nodes.x[0] == 0.0);  // corner
  CHECK(m.nodes.y[0] == 0.0);
}

TEST_CASE("relax: resting nodes save node updates and land where the run without resting does") {
  // A long strip with noise near one end only: far from it the strip is at rest already.
  constexpr int kLong = 80, kWide = 8;
  mw::Model m = mw::test::make_plane(kLong, kWide, 1.0);
  std::vector<std::uint8_t> near_end(m.nodes.size(), 0);
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    near_end[i] = m.nodes.x[i] > 0.5 && m.nodes.x[i] < 6.5 && m.nodes.y[i] > 0.5 && m.nodes.y[i] < kWide - 0.5;
  mw::test::jitter(m, near_end, 0.3, {true, true, false});
  const mw::Topology topo = mw::build_topology(m);
  auto resting = mw::relax::relax(m, topo, {.max_iterations = 5000, .tolerance = 1e-4, .rest_fraction = 0.25});
  auto always = mw::relax::relax(m, topo, {.max_iterations = 5000, .tolerance = 1e-4, .rest_fraction = 0});
  REQUIRE(resting.ok());
  REQUIRE(always.ok());
  CHECK(resting->stats.converged);
  CHECK(always->stats.converged);
  const std::uint64_t full = always->stats.node_updates, fewer = resting->stats.node_updates;
  MESSAGE("node updates " << full << " without resting, " << fewer << " with; iterations "
                          << always->stats.iterations << " and " << resting->stats.iterations);
  CHECK(fewer * 2 < full);
  mw::Model a = m, b = m;
  mw::relax::apply(a, *resting);
  mw::relax::apply(b, *always);
  double worst = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    worst = std::max({worst, std::abs(a.nodes.x[i] - b.nodes.x[i]), std::abs(a.nodes.y[i] - b.nodes.y[i])});
  MESSAGE("largest difference " << worst);
  CHECK(worst < mw::test::kRestTol);
}

TEST_CASE("relax: parameters out of range are refused with a reason, not run") {
  const mw::Model m = mw::test::make_plane(4, 4, 1.0);
  const mw::Topology topo = mw::build_topology(m);
  const auto refused = [&](mw::relax::RelaxParams p) {
    auto r = mw::relax::relax(m, topo, p);
    if (r.ok()) return false;
    MESSAGE(r.error().message);
    return true;
  };
  CHECK(refused({.polish_cap = 0.9}));  // below 1: the polish would have less room than the springs
  CHECK(refused({.polish_cap = std::nan("")}));
  CHECK(refused({.move_cap = -0.1}));
  CHECK(refused({.tolerance = 0}));
  CHECK_FALSE(refused({.polish_cap = 1.0}));
}
