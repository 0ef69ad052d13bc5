// Keeping the shape (paper, section 4.2; issue #4): curved surfaces stay on the analytic
// surface within the tolerance, creases and corners of a hat section stay exactly.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "core/relax/relax.h"
#include "tests/relax/relax_tolerances.h"
#include "tests/relax/test_meshes.h"
#include "core/topology/topology.h"

namespace {

constexpr double kR = 50.0;  // mm
constexpr double kH = 5.0;   // mm, element size

double radial_error(const mw::Model& m, std::size_t i, bool cylinder) {
  const double x = m.nodes.x[i], y = m.nodes.y[i], z = m.nodes.z[i];
  return std::abs(std::sqrt(x * x + y * y + (cylinder ? 0.0 : z * z)) - kR);
}

// Random tangential noise that keeps nodes exactly on the cylinder: angle and height.
void perturb_on_cylinder(mw::Model& m, double amount, bool ends_too) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-amount, amount);
  const double zmax = *std::max_element(m.nodes.z.begin(), m.nodes.z.end());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double da = u(rng) / kR, dz = u(rng);
    const bool end = m.nodes.z[i] == 0.0 || m.nodes.z[i] == zmax;
    if (end && !ends_too) continue;
    const double a = std::atan2(m.nodes.y[i], m.nodes.x[i]) + da;
    m.nodes.x[i] = kR * std::cos(a);
    m.nodes.y[i] = kR * std::sin(a);
    if (!end) m.nodes.z[i] += dz;
  }
}

}  // namespace

TEST_CASE("relax: a perturbed cylinder R 50 meshed at 5 mm stays within 0.01 mm of the cylinder") {
  const int around = static_cast<int>(std::lround(2 * std::numbers::pi * kR / kH));  // 63
  mw::Model m = mw::test::make_cylinder(kR, around, 20, kH);
  // The flat facets sag by R (1 - cos(pi / around)) between nodes: the error a facet-based
  // projection would make.
  const double sag = kR * (1 - std::cos(std::numbers::pi / around));
  CHECK(sag > 0.06);
  perturb_on_cylinder(m, 0.3 * kH, true);
  const mw::Topology topo = mw::build_topology(m);
  auto r = mw::relax::relax(m, topo, {.max_iterations = 2000, .tolerance = 1e-4});
  REQUIRE(r.ok());
  CHECK(r->stats.converged);
  CHECK(r->stats.corner_nodes == 0);  // the end circles turn 5.7 degrees per node: lines
  CHECK(r->stats.line_nodes == 2u * around);
  MESSAGE("cylinder: " << r->stats.iterations << " iterations, " << r->nodes.size() << " nodes moved");
  mw::relax::apply(m, *r);
  double worst = 0, worst_end = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double e = radial_error(m, i, true);
    worst = std::max(worst, e);
    if (i < static_cast<std::size_t>(around)) worst_end = std::max(worst_end, e);
  }
  MESSAGE("largest distance from the cylinder " << worst << " mm (end circle " << worst_end << " mm)");
  CHECK(worst <= mw::test::kCylinderTol);
  CHECK(worst_end <= mw::test::kFeatureTol);
  CHECK(worst <= mw::test::kCylinderPatchTol);
  CHECK(worst_end <= mw::test::kCylinderPatchTol);
}

// A cylinder whose end circles are feature lines without corners may turn about its axis: no
// constraint holds that rigid motion, so any net torque of the springs keeps it turning. With
// per-node blend weights of the paper's rest length, the ends of a spring between a blended and
// a paper node rested at different lengths; the cylinder turned by up to 3.5e-4 mm per step
// and only the move cap stopped it (0.5: 1621 iterations; 0.6: 3010; no cap: never).
TEST_CASE("relax: a perturbed cylinder comes to rest instead of turning about its axis, with or without the move cap") {
  const int around = static_cast<int>(std::lround(2 * std::numbers::pi * kR / kH));
  mw::Model m0 = mw::test::make_cylinder(kR, around, 20, kH);
  perturb_on_cylinder(m0, 0.3 * kH, true);
  const mw::Topology topo = mw::build_topology(m0);
  for (const double cap : {0.5, 0.6, 0.0}) {
    INFO("move cap " << cap);
    auto r = mw::relax::relax(m0, topo, {.max_iterations = 2000, .tolerance = 1e-4, .move_cap = cap});
    REQUIRE(r.ok());
    CHECK(r->stats.converged);
    CHECK(r->stats.iterations <= mw::test::kCylinderRestIterations);
    mw::Model m = m0;
    mw::relax::apply(m, *r);
    double turn = 0;  // mean move along the circumference (a rigid turn moves every node alike)
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      turn += std::remainder(std::atan2(m.nodes.y[i], m.nodes.x[i]) - std::atan2(m0.nodes.y[i], m0.nodes.x[i]),
                             2 * std::numbers::pi) * kR;
    turn /= static_cast<double>(m.nodes.size());
    MESSAGE("cap " << cap << ": " << r->stats.iterations << " iterations, mean turn " << turn << " mm");
    CHECK(std::abs(turn) <= mw::test::kCylinderTurnTol);
  }
}

TEST_CASE("relax: a perturbed quad sphere R 50 stays within 0.01 mm of the sphere") {
  mw::Model m = mw::test::make_sphere(kR, 16);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.3 * kH, 0.3 * kH);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double x = m.nodes.x[i] + u(rng), y = m.nodes.y[i] + u(rng), z = m.nodes.z[i] + u(rng);
    const double s = kR / std::sqrt(x * x + y * y + z * z);  // back onto the sphere
    m.nodes.x[i] = x * s;
    m.nodes.y[i] = y * s;
    m.nodes.z[i] = z * s;
  }
  const mw::Topology topo = mw::build_topology(m);
  auto r = mw::relax::relax(m, topo, {.max_iterations = 3000, .tolerance = 1e-4});
  REQUIRE(r.ok());
  CHECK(r->stats.converged);
  CHECK(r->stats.line_nodes == 0);
  mw::relax::apply(m, *r);
  double worst = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) worst = std::max(worst, radial_error(m, i, false));
  MESSAGE("sphere: " << r->stats.iterations << " iterations, largest distance " << worst << " mm");
  CHECK(worst <= mw::test::kCylinderTol);
}

TEST_CASE("relax: a hat section keeps its creases and corners exactly") {
  constexpr int kAlong = 16, kPer = 4;
  mw::Model m = mw::test::make_hat(kAlong, kPer, kH);
  const mw::Model original = m;
  const int ns = 6 * kPer + 1;  // nodes per cross-section
  // Crease rows k = per, 2 per, 4 per, 5 per (sharp bends); boundary rows k = 0, ns - 1 and
  // sections i = 0, kAlong. Noise along x for crease and boundary rows (stays on the line),
  // in the strip's plane for the rest.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3 * kH, 0.3 * kH);
  auto crease_row = [&](int k) { return k == kPer || k == 2 * kPer || k == 4 * kPer || k == 5 * kPer; };
  for (int i = 1; i < kAlong; ++i)
    for (int k = 0; k < ns; ++k) {
      const std::size_t n = static_cast<std::size_t>(i * ns + k);
      m.nodes.x[n] += u(rng);
      if (crease_row(k) || k == 0 || k == ns - 1) continue;
      const double t = u(rng);
      // Strip direction in the (y, z) section: flange/top along y, walls along z.
      const bool wall = (k > kPer && k < 2 * kPer) || (k > 4 * kPer && k < 5 * kPer);
      (wall ? m.nodes.z[n] : m.nodes.y[n]) += t;
    }
  const mw::Model perturbed = m;
  const mw::Topology topo = mw::build_topology(m);
  // The paper's rest length restores the regular grid; the default directional one holds part
  // of the noise along the creases (their parallel rows are noisy too, and the anchor keeps some
  // of the input), but must still remove most of it.
  for (const bool paper : {true, false}) {
  const std::string label = paper ? "paper's rest length" : "directional rest lengths";
  INFO(label);
  m = perturbed;
  mw::relax::RelaxParams params{.max_iterations = 3000, .tolerance = 1e-5};
  if (paper) params.rest_length = mw::relax::RestLength::kAverage;
  auto r = mw::relax::relax(m, topo, params);
  REQUIRE(r.ok());
  CHECK(r->stats.converged);
  // Corners: where the 4 creases and 2 flange borders meet the two end sections, plus the 4
  // section corners of the end borders: 2 * 6 = 12 nodes.
  CHECK(r->stats.corner_nodes == 12);
  mw::relax::apply(m, *r);
  double crease_off = 0, surface_off = 0, grid_err = 0;
  for (int i = 0; i <= kAlong; ++i)
    for (int k = 0; k < ns; ++k) {
      const std::size_t n = static_cast<std::size_t>(i * ns + k);
      const bool end = i == 0 || i == kAlong;
      if (end && (crease_row(k) || k == 0 || k == ns - 1)) {
        CHECK(m.nodes.x[n] == perturbed.nodes.x[n]);  // corners never move
        CHECK(m.nodes.y[n] == perturbed.nodes.y[n]);
        CHECK(m.nodes.z[n] == perturbed.nodes.z[n]);
      }
      if (crease_row(k) || k == 0 || k == ns - 1)
        crease_off = std::max({crease_off, std::abs(m.nodes.y[n] - original.nodes.y[n]),
                               std::abs(m.nodes.z[n] - original.nodes.z[n])});
      const bool wall = (k > kPer && k < 2 * kPer) || (k > 4 * kPer && k < 5 * kPer);
      if (!crease_row(k))
        surface_off = std::max(surface_off, std::abs(wall ? m.nodes.y[n] - original.nodes.y[n]
                                                          : m.nodes.z[n] - original.nodes.z[n]));
      grid_err = std::max(grid_err, std::abs(m.nodes.x[n] - original.nodes.x[n]));
    }
  MESSAGE("hat: crease nodes off their lines " << crease_off << ", surface nodes off their planes " << surface_off
                                               << ", largest x distance from the regular grid " << grid_err);
  CHECK(crease_off < 1e-9);
  CHECK(surface_off < 1e-6);
  CHECK(grid_err < (paper ? 1e-3 : mw::test::kHatDirectionalGridTol * kH));
  }
}
