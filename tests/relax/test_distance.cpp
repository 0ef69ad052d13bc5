// Point-to-surface distances through Embree against brute force, and the report fields.
#include <doctest/doctest.h>

#include <random>

#include "core/relax/distance.h"
#include "core/relax/report.h"
#include "tests/relax/test_meshes.h"
#include "core/topology/topology.h"

namespace {

using mw::Vec3;

double brute_force(const mw::Model& m, const Vec3& p) {
  double best = 1e300;
  auto at = [&](std::uint32_t i) { return Vec3{m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; };
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    const auto& q = m.shells.nodes[s];
    const Vec3 c1 = mw::relax::closest_point_on_triangle(p, at(q[0]), at(q[1]), at(q[3]));
    const Vec3 c2 = mw::relax::closest_point_on_triangle(p, at(q[2]), at(q[3]), at(q[1]));
    best = std::min({best, mw::norm(c1 - p), mw::norm(c2 - p)});
  }
  return best;
}

}  // namespace

TEST_CASE("distance: closest points on a triangle in every Voronoi region") {
  const Vec3 a{0, 0, 0}, b{2, 0, 0}, c{0, 2, 0};
  auto cp = [&](Vec3 p) { return mw::relax::closest_point_on_triangle(p, a, b, c); };
  CHECK(mw::norm(cp({0.5, 0.5, 3}) - Vec3{0.5, 0.5, 0}) < 1e-15);  // face
  CHECK(mw::norm(cp({-1, -1, 0}) - a) < 1e-15);                    // vertex a
  CHECK(mw::norm(cp({3, -1, 1}) - b) < 1e-15);                     // vertex b
  CHECK(mw::norm(cp({1, -2, 0}) - Vec3{1, 0, 0}) < 1e-15);         // edge ab
  CHECK(mw::norm(cp({2, 2, 0}) - Vec3{1, 1, 0}) < 1e-15);          // edge bc
}

TEST_CASE("distance: Embree point queries agree with brute force on a curved mesh far from the origin") {
  mw::Model m = mw::test::make_cylinder(50.0, 40, 10, 5.0);
  for (double& x : m.nodes.x) x += 3000.0;  // deck coordinates of a car: metres from the origin
  auto sd = mw::relax::SurfaceDistance::build(m);
  REQUIRE(sd.ok());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-60, 60), h(-5, 55);
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const Vec3 p{3000 + u(rng), u(rng), h(rng)};
    const double exact = brute_force(m, p);
    const double got = sd->distance(p, exact * 1.01 + 1e-3);
    worst = std::max(worst, std::abs(got - exact));
  }
  CHECK(worst < 1e-9);
  // The search radius bounds the answer.
  CHECK(sd->distance({3000, 0, 25}, 1.0) == doctest::Approx(1.0));
}

TEST_CASE("report: displacement and distance per node, summary and JSON") {
  mw::Model m = mw::test::make_plane(4, 4, 1.0);
  mw::relax::RelaxResult r;
  r.nodes = {6, 7};
  r.x = {m.nodes.x[6] + 0.1, m.nodes.x[7]};
  r.y = {m.nodes.y[6], m.nodes.y[7]};
  r.z = {0.0, 0.2};  // node 7 lifted off the plane by 0.2
  auto sd = mw::relax::SurfaceDistance::build(m);
  REQUIRE(sd.ok());
  const mw::relax::NodeFields f = mw::relax::node_fields(*sd, m, r);
  CHECK(f.displacement[6] == doctest::Approx(0.1));
  CHECK(f.distance[6] == doctest::Approx(0.0));
  CHECK(f.distance[7] == doctest::Approx(0.2));
  CHECK(f.displacement[0] == 0.0);
  const mw::relax::Deviation d = mw::relax::summarize(f, r);
  CHECK(d.max_distance == doctest::Approx(0.2));
  CHECK(d.max_distance_node == 7);
  CHECK(d.mean_displacement == doctest::Approx(0.15));
  const mw::relax::RelaxParams params;
  const nlohmann::json j = mw::relax::report_json({.before = m, .params = params, .result = r, .fields = f});
  CHECK(j["deviation"]["max_distance_node"] == 8);  // label of node index 7
  CHECK(j["per_node"].size() == 2);
  CHECK(j["criteria"]["before"].is_null());
}
