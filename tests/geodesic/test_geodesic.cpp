// Geodesic distances over a shell region (core/geodesic) against exact distances on the plane
// and the cylinder, against fine-mesh references on curved surfaces, and on a real deck.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "core/geodesic/geodesic.h"
#include "core/topology/topology.h"
#include "tests/geodesic/geodesic_meshes.h"

namespace {

using mw::NodeIndex;
using mw::Vec3;
using mw::geodesic::RegionDistance;
using namespace mw::test;

RegionDistance build_all(const mw::Model& m) {
  const mw::Topology topo = mw::build_topology(m);
  std::vector<std::uint8_t> mask(m.nodes.size(), 1);
  auto r = RegionDistance::build(m, topo, mask);
  REQUIRE(r.ok());
  return std::move(r).value();
}

// Accuracy as the issue states it ("within 1 % of the exact geodesic"): relative error at
// nodes at least two element lengths from the nearest source, absolute error nearer, at most
// 1 % of two element lengths.
struct Accuracy {
  double max_rel_far = 0;   // over nodes with exact >= 2 h
  double max_abs_near = 0;  // over nodes with exact < 2 h
};

Accuracy measure(const RegionDistance& r, const std::vector<double>& d, double h,
                 const std::function<double(NodeIndex)>& exact) {
  Accuracy acc;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double e = exact(r.nodes()[i]);
    const double err = std::abs(d[i] - e);
    if (e >= 2 * h)
      acc.max_rel_far = std::max(acc.max_rel_far, err / e);
    else
      acc.max_abs_near = std::max(acc.max_abs_near, err);
  }
  return acc;
}

void check_accuracy(const Accuracy& acc, double h) {
  CAPTURE(acc.max_rel_far);
  CAPTURE(acc.max_abs_near);
  MESSAGE("rel far " << acc.max_rel_far << " abs near " << acc.max_abs_near);
  CHECK(acc.max_rel_far <= kGeodesicRelTol);
  CHECK(acc.max_abs_near <= kGeodesicRelTol * 2 * h);
}

}  // namespace

TEST_CASE("geodesic: plane of quads at 5 mm, one node source: Euclidean distances within 1 %") {
  const double h = 5;
  const mw::Model m = make_grid(40, 30, h, MeshKind::kQuad4, plane_map());
  const RegionDistance r = build_all(m);
  CHECK(r.nodes().size() == m.nodes.size());
  const NodeIndex src(grid_node(40, 12, 9));
  auto d = r.distances(std::span(&src, 1));
  REQUIRE(d.ok());
  const Vec3 ps = node_pos(m, src);
  check_accuracy(measure(r, *d, h, [&](NodeIndex n) { return mw::norm(node_pos(m, n) - ps); }), h);
  // The graph reference overestimates (metrication): it must be no better, and worse somewhere.
  auto g = r.edge_graph_distances(std::span(&src, 1));
  REQUIRE(g.ok());
  double worst_graph = 0;
  for (std::size_t i = 0; i < g->size(); ++i) {
    const double e = mw::norm(node_pos(m, r.nodes()[i]) - ps);
    CHECK((*g)[i] >= e - 1e-9);
    if (e > 2 * h) worst_graph = std::max(worst_graph, ((*g)[i] - e) / e);
  }
  CHECK(worst_graph > 0.02);
}

TEST_CASE("geodesic: cylinder at 5 mm, one node source: distances by unrolling within 1 %") {
  const double radius = 50, h = 5;
  const int around = static_cast<int>(std::round(2 * std::numbers::pi * radius / h));
  const mw::Model m = make_grid(around, 40, h, MeshKind::kQuad4, cylinder_map(radius, around, h), true);
  const RegionDistance r = build_all(m);
  const NodeIndex src(grid_node(around, 5, 20, true));
  auto d = r.distances(std::span(&src, 1));
  REQUIRE(d.ok());
  check_accuracy(measure(r, *d, h, [&](NodeIndex n) { return cylinder_exact(m, radius, src, n); }), h);
}

TEST_CASE("geodesic: two components: the one without a source is unreachable (+inf)") {
  // Two plates side by side, not sharing nodes.
  mw::Model m = make_grid(10, 10, 5, MeshKind::kQuad4, plane_map());
  append_grid(m, 10, 10, 5, MeshKind::kQuad4, [](double u, double v) { return Vec3{u + 100, v, 0}; });
  const RegionDistance r = build_all(m);
  const NodeIndex src(0);
  auto d = r.distances(std::span(&src, 1));
  REQUIRE(d.ok());
  const std::size_t first = 11 * 11;
  for (std::size_t i = 0; i < d->size(); ++i) {
    if (r.nodes()[i].value < first)
      CHECK(std::isfinite((*d)[i]));
    else
      CHECK((*d)[i] == std::numeric_limits<double>::infinity());
  }
}

TEST_CASE("geodesic: sources outside the region, bad starts and a wrong mask size are errors") {
  const mw::Model m = make_grid(10, 10, 5, MeshKind::kQuad4, plane_map());
  const mw::Topology topo = mw::build_topology(m);
  std::vector<std::uint8_t> mask(m.nodes.size(), 0);
  for (int j = 0; j <= 5; ++j)
    for (int i = 0; i <= 5; ++i) mask[grid_node(10, i, j)] = 1;
  {
    std::vector<std::uint8_t> short_mask(m.nodes.size() - 1, 1);
    auto bad = RegionDistance::build(m, topo, short_mask);
    REQUIRE(!bad.ok());
    CHECK(bad.error().code == mw::ErrorCode::kInvalidArgument);
  }
  auto r = RegionDistance::build(m, topo, mask);
  REQUIRE(r.ok());
  CHECK(r->nodes().size() == 36);
  CHECK(r->shell_count() == 25);
  const NodeIndex outside(grid_node(10, 8, 8));
  auto e1 = r->distances(std::span(&outside, 1));
  REQUIRE(!e1.ok());
  CHECK(e1.error().code == mw::ErrorCode::kInvalidArgument);
  CHECK(e1.error().message.find("not a node of the region") != std::string::npos);
  const NodeIndex inside(grid_node(10, 2, 2));
  for (double bad_start : {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    auto e2 = r->distances(std::span(&inside, 1), std::span(&bad_start, 1));
    CHECK(!e2.ok());
  }
  const double two[2] = {0, 1};
  CHECK(!r->distances(std::span(&inside, 1), std::span(two, 2)).ok());
  // A node of the mask whose shells are not all in the mask is still a region node when one
  // region shell uses it; a model node beyond the region has no local index.
  CHECK(r->local_index(outside) == mw::kNoIndex);
  CHECK(r->local_index(inside) != mw::kNoIndex);
}
