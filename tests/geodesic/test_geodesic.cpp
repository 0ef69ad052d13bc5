// Geodesic distances over a shell region (core/geodesic) against exact distances on the plane
// and the cylinder, against fine-mesh references on curved surfaces, and on a real deck.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <set>
#include <vector>

#include "core/geodesic/geodesic.h"
#include "core/io/deck_io.h"
#include "core/topology/topology.h"
#include "tests/geodesic/geodesic_meshes.h"
#include "tests/support/test_paths.h"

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

constexpr MeshKind kKinds[] = {MeshKind::kQuad4, MeshKind::kTria3, MeshKind::kQuad8, MeshKind::kTria6};
const char* kind_name(MeshKind k) {
  switch (k) {
    case MeshKind::kQuad4: return "quad4";
    case MeshKind::kTria3: return "tria3";
    case MeshKind::kQuad8: return "quad8";
    case MeshKind::kTria6: return "tria6";
  }
  return "?";
}

TEST_CASE("geodesic: plane at 5 mm, one node source: Euclidean distances within 1 % (quads, triangles, second order)") {
  const double h = 5;
  for (MeshKind kind : kKinds) {
    CAPTURE(kind_name(kind));
    const mw::Model m = make_grid(40, 30, h, kind, plane_map());
    const RegionDistance r = build_all(m);
    CHECK(r.nodes().size() == m.nodes.size());  // mid-side nodes too
    const NodeIndex src(grid_node(40, 12, 9));
    auto d = r.distances(std::span(&src, 1));
    REQUIRE(d.ok());
    const Vec3 ps = node_pos(m, src);
    check_accuracy(measure(r, *d, h, [&](NodeIndex n) { return mw::norm(node_pos(m, n) - ps); }), h);
    // The graph reference overestimates (metrication): never below, and worse somewhere.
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
}

TEST_CASE("geodesic: cylinder at 5 mm, one node source: distances by unrolling within 1 % (quads, triangles, second order)") {
  const double radius = 50, h = 5;
  const int around = static_cast<int>(std::round(2 * std::numbers::pi * radius / h));
  for (MeshKind kind : kKinds) {
    CAPTURE(kind_name(kind));
    const mw::Model m = make_grid(around, 40, h, kind, cylinder_map(radius, around, h), true);
    const RegionDistance r = build_all(m);
    const NodeIndex src(grid_node(around, 5, 20, true));
    auto d = r.distances(std::span(&src, 1));
    REQUIRE(d.ok());
    check_accuracy(measure(r, *d, h, [&](NodeIndex n) { return cylinder_exact(m, radius, src, n); }), h);
  }
}

// The nodes of the region's boundary edges, ascending.
std::vector<NodeIndex> border_nodes(const RegionDistance& r) {
  std::vector<NodeIndex> b;
  for (const auto& e : r.boundary_edges()) {
    b.push_back(e.a);
    b.push_back(e.b);
  }
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

// Region of the grid nodes (i, j) in [i0, i1] x [j0, j1].
std::vector<std::uint8_t> window_mask(const mw::Model& m, int nu, int i0, int i1, int j0, int j1, bool wrap = false) {
  std::vector<std::uint8_t> mask(m.nodes.size(), 0);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) mask[grid_node(nu, i, j, wrap)] = 1;
  return mask;
}

TEST_CASE("geodesic: plane at 5 mm from the border of a selected window: distance to the nearest border node within 1 %") {
  const double h = 5;
  for (MeshKind kind : {MeshKind::kQuad4, MeshKind::kTria3}) {
    CAPTURE(kind_name(kind));
    const mw::Model m = make_grid(40, 30, h, kind, plane_map());
    const mw::Topology topo = mw::build_topology(m);
    auto r = RegionDistance::build(m, topo, window_mask(m, 40, 5, 35, 5, 25));
    REQUIRE(r.ok());
    CHECK(r->boundary_edges().size() == 2 * (30 + 20));
    for (const auto& e : r->boundary_edges()) CHECK(!e.model_free);  // the plate goes on
    const std::vector<NodeIndex> border = border_nodes(*r);
    CHECK(border.size() == 2 * (30 + 20));
    auto d = r->distances(border);
    REQUIRE(d.ok());
    check_accuracy(measure(*r, *d, h, [&](NodeIndex n) {
      double e = 1e300;
      for (NodeIndex b : border) e = std::min(e, mw::norm(node_pos(m, n) - node_pos(m, b)));
      return e;
    }), h);
  }
}

TEST_CASE("geodesic: cylinder at 5 mm from the border of a selected patch: unrolled distance to the nearest border node within 1 %") {
  const double radius = 50, h = 5;
  const int around = static_cast<int>(std::round(2 * std::numbers::pi * radius / h));
  for (MeshKind kind : {MeshKind::kQuad4, MeshKind::kTria3}) {
    CAPTURE(kind_name(kind));
    const mw::Model m = make_grid(around, 40, h, kind, cylinder_map(radius, around, h), true);
    const mw::Topology topo = mw::build_topology(m);
    // 24 elements round (137 degrees), 30 along: the unrolled patch is a rectangle.
    auto r = RegionDistance::build(m, topo, window_mask(m, around, 4, 28, 5, 35, true));
    REQUIRE(r.ok());
    const std::vector<NodeIndex> border = border_nodes(*r);
    CHECK(border.size() == 2 * (24 + 30));
    auto d = r->distances(border);
    REQUIRE(d.ok());
    check_accuracy(measure(*r, *d, h, [&](NodeIndex n) {
      double e = 1e300;
      for (NodeIndex b : border) e = std::min(e, cylinder_exact(m, radius, b, n));
      return e;
    }), h);
  }
}

TEST_CASE("geodesic: start distances shift their source: one source with start s is d + s") {
  const double h = 5;
  const mw::Model m = make_grid(20, 20, h, MeshKind::kQuad4, plane_map());
  const RegionDistance r = build_all(m);
  const NodeIndex src(grid_node(20, 10, 10));
  const double s0 = 7.5;
  auto d0 = r.distances(std::span(&src, 1));
  auto d1 = r.distances(std::span(&src, 1), std::span(&s0, 1));
  REQUIRE((d0.ok() && d1.ok()));
  for (std::size_t i = 0; i < d0->size(); ++i) CHECK((*d1)[i] == doctest::Approx((*d0)[i] + s0).epsilon(1e-12));
  // Two sources, the far one starting late: each node takes the smaller of the two.
  const NodeIndex two[2] = {NodeIndex(grid_node(20, 2, 2)), NodeIndex(grid_node(20, 18, 18))};
  const double starts[2] = {0, 20};
  auto d2 = r.distances(two, starts);
  REQUIRE(d2.ok());
  for (std::size_t i = 0; i < d2->size(); ++i) {
    const Vec3 p = node_pos(m, r.nodes()[i]);
    const double e = std::min(mw::norm(p - node_pos(m, two[0])), mw::norm(p - node_pos(m, two[1])) + 20);
    CHECK(std::abs((*d2)[i] - e) <= kGeodesicRelTol * std::max(e, 2 * h));
  }
}

TEST_CASE("geodesic: plane with irregular nodes (obtuse triangles): Euclidean distances within 1 %") {
  const double h = 5;
  for (MeshKind kind : {MeshKind::kQuad4, MeshKind::kTria3}) {
    CAPTURE(kind_name(kind));
    mw::Model m = make_grid(40, 40, h, kind, plane_map());
    jitter_interior(m, 40, 40, 0.35 * h, 7);
    const RegionDistance r = build_all(m);
    const NodeIndex src(grid_node(40, 20, 20));
    auto d = r.distances(std::span(&src, 1));
    REQUIRE(d.ok());
    const Vec3 ps = node_pos(m, src);
    check_accuracy(measure(r, *d, h, [&](NodeIndex n) { return mw::norm(node_pos(m, n) - ps); }), h);
  }
}

TEST_CASE("geodesic: L-shaped region: the geodesic bends round the re-entrant corner") {
  const double h = 5;
  const mw::Model m = make_grid(40, 40, h, MeshKind::kQuad4, plane_map());
  const mw::Topology topo = mw::build_topology(m);
  std::vector<std::uint8_t> mask(m.nodes.size(), 0);
  for (int j = 0; j <= 40; ++j)
    for (int i = 0; i <= 40; ++i) mask[grid_node(40, i, j)] = i <= 20 || j <= 20;
  auto r = RegionDistance::build(m, topo, mask);
  REQUIRE(r.ok());
  CHECK(r->shell_count() == 3 * 20 * 20);
  const NodeIndex src(grid_node(40, 5, 35));
  auto d = r->distances(std::span(&src, 1));
  REQUIRE(d.ok());
  const Vec3 s = node_pos(m, src), corner{20 * h, 20 * h, 0};
  const auto exact = [&](NodeIndex n) {
    const Vec3 p = node_pos(m, n);
    // Does the segment s -> p pass through the open removed quadrant x > 100, y > 100?
    double t0 = 0, t1 = 1;
    for (int axis = 0; axis < 2; ++axis) {
      const double a = axis == 0 ? s.x : s.y, b = axis == 0 ? p.x : p.y, c = 20 * h;
      if (b - a == 0) {
        if (a <= c) t1 = -1;
      } else {
        const double t = (c - a) / (b - a);
        if (b > a) t0 = std::max(t0, t); else t1 = std::min(t1, t);
      }
    }
    const bool blocked = t1 - t0 > 1e-9;
    return blocked ? mw::norm(corner - s) + mw::norm(p - corner) : mw::norm(p - s);
  };
  check_accuracy(measure(*r, *d, h, exact), h);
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

TEST_CASE("geodesic: sphere patch at 5 mm (R 100, non-developable): great-circle distances within 1 %") {
  const double radius = 100, h = 5;
  const int n = 28;  // 140 mm of arc each way, about +-40 degrees
  const SurfaceMap map = sphere_map(radius, n * h);
  for (MeshKind kind : kKinds) {
    CAPTURE(kind_name(kind));
    const mw::Model m = make_grid(n, n, h, kind, map);
    const RegionDistance r = build_all(m);
    const NodeIndex src(grid_node(n, 9, 12));
    auto d = r.distances(std::span(&src, 1));
    REQUIRE(d.ok());
    const Vec3 ps = node_pos(m, src);
    check_accuracy(measure(r, *d, h, [&](NodeIndex q) {
      const Vec3 pq = node_pos(m, q);
      return radius * std::atan2(mw::norm(mw::cross(ps, pq)), mw::dot(ps, pq));
    }), h);
  }
}

TEST_CASE("geodesic: saddle at 5 mm against Dijkstra on a 4x finer grid with long edges (converged to 0.2 %)") {
  // z = (x^2 - y^2) / 300 over 200 x 200 mm: principal radii 150 mm at the centre.
  const double h = 5;
  const int n = 40, refine = 4;
  const SurfaceMap map = [](double u, double v) {
    const double x = u - 100, y = v - 100;
    return Vec3{x, y, (x * x - y * y) / 300};
  };
  const int si = 14, sj = 22;
  const std::vector<double> ref = fine_grid_dijkstra(map, n * refine, h / refine, si * refine, sj * refine, 8);
  for (MeshKind kind : {MeshKind::kQuad4, MeshKind::kTria3}) {
    CAPTURE(kind_name(kind));
    const mw::Model m = make_grid(n, n, h, kind, map);
    const RegionDistance r = build_all(m);
    const NodeIndex src(grid_node(n, si, sj));
    auto d = r.distances(std::span(&src, 1));
    REQUIRE(d.ok());
    check_accuracy(measure(r, *d, h, [&](NodeIndex q) {
      const int i = static_cast<int>(q.value) % (n + 1), j = static_cast<int>(q.value) / (n + 1);
      return ref[static_cast<std::size_t>(j * refine * (n * refine + 1) + i * refine)];
    }), h);
  }
}

TEST_CASE("geodesic: boundary edges: the selection's border is held, the model's free edges are marked") {
  const mw::Model m = make_grid(10, 10, 5, MeshKind::kQuad4, plane_map());
  const mw::Topology topo = mw::build_topology(m);
  // The window touches the plate's lower edge (j = 0) only.
  auto r = RegionDistance::build(m, topo, window_mask(m, 10, 2, 6, 0, 4));
  REQUIRE(r.ok());
  std::size_t free_edges = 0;
  for (const auto& e : r->boundary_edges()) {
    const bool on_plate_edge = m.nodes.y[e.a.value] == 0 && m.nodes.y[e.b.value] == 0;
    CHECK(e.model_free == on_plate_edge);
    free_edges += e.model_free;
  }
  CHECK(r->boundary_edges().size() == 4 * 4);
  CHECK(free_edges == 4);
  // Deleted shells are not in the region; their edges become region border.
  mw::Model cut = m;
  cut.shells.flags[0] |= mw::kShellDeleted;
  const mw::Topology cut_topo = mw::build_topology(cut);
  auto all = RegionDistance::build(cut, cut_topo, std::vector<std::uint8_t>(cut.nodes.size(), 1));
  REQUIRE(all.ok());
  CHECK(all->shell_count() == 99);
  CHECK(all->boundary_edges().size() == 40);  // the outline goes round the hole at the corner
  for (const auto& e : all->boundary_edges()) CHECK(e.model_free);
}

TEST_CASE("geodesic: real deck (car6_crash_v3.k): region grown round a node, distances finite and 1-Lipschitz along edges") {
  auto deck = mw::io::read_deck(mw::test::model_path("lsdyna/car6_crash_v3.k"));
  REQUIRE(deck.ok());
  const mw::Model& m = deck->model;
  const mw::Topology topo = mw::build_topology(m);
  // Start at the shell node nearest the bounding box centre; grow 25 edge rings.
  const mw::BoundingBox box = m.bounding_box();
  const Vec3 centre{(box.min[0] + box.max[0]) / 2, (box.min[1] + box.max[1]) / 2, (box.min[2] + box.max[2]) / 2};
  std::uint32_t seed = mw::kNoIndex;
  double best = 1e300;
  for (std::uint32_t i = 0; i < m.nodes.size(); ++i) {
    if (topo.node_shells.row(i).empty()) continue;
    const double dist = mw::norm(node_pos(m, NodeIndex(i)) - centre);
    if (dist < best) best = dist, seed = i;
  }
  REQUIRE(seed != mw::kNoIndex);
  std::vector<std::uint8_t> mask(m.nodes.size(), 0);
  std::vector<std::uint32_t> ring{seed};
  mask[seed] = 1;
  for (int k = 0; k < 25; ++k) {
    std::vector<std::uint32_t> next;
    for (std::uint32_t i : ring)
      for (std::uint32_t j : topo.node_edge_neighbours.row(i))
        if (!mask[j]) mask[j] = 1, next.push_back(j);
    ring = std::move(next);
  }
  auto r = RegionDistance::build(m, topo, mask);
  REQUIRE(r.ok());
  CHECK(r->nodes().size() > 800);
  const NodeIndex src(seed);
  auto d = r->distances(std::span(&src, 1));
  auto g = r->edge_graph_distances(std::span(&src, 1));
  REQUIRE((d.ok() && g.ok()));
  const Vec3 ps = node_pos(m, src);
  std::size_t finite = 0;
  for (std::size_t i = 0; i < d->size(); ++i) {
    // Reached exactly where the edge graph reaches; between the chord and the edge path.
    CHECK(std::isfinite((*d)[i]) == std::isfinite((*g)[i]));
    if (!std::isfinite((*d)[i])) continue;
    ++finite;
    CHECK((*d)[i] <= (*g)[i] * (1 + 1e-9));
    CHECK((*d)[i] >= mw::norm(node_pos(m, r->nodes()[i]) - ps) * (1 - 1e-9));
  }
  CHECK(finite > 800);
  // 1-Lipschitz along every shell edge of the region: |d_a - d_b| <= |a - b| (1 + 1e-9).
  std::size_t edges = 0, violations = 0;
  for (std::size_t e = 0; e < topo.edge_count(); ++e) {
    const std::uint32_t la = r->local_index(NodeIndex(topo.edge_nodes[e][0]));
    const std::uint32_t lb = r->local_index(NodeIndex(topo.edge_nodes[e][1]));
    if (la == mw::kNoIndex || lb == mw::kNoIndex || !std::isfinite((*d)[la])) continue;
    const double len = mw::norm(node_pos(m, NodeIndex(topo.edge_nodes[e][0])) - node_pos(m, NodeIndex(topo.edge_nodes[e][1])));
    ++edges;
    violations += std::abs((*d)[la] - (*d)[lb]) > len * (1 + 1e-9);
  }
  CHECK(edges > 1500);
  CHECK(violations == 0);
  // A region border edge is marked free exactly when it is one of the deck's free edges.
  std::set<std::pair<std::uint32_t, std::uint32_t>> free;
  for (std::uint32_t e : topo.boundary_edges) free.insert({topo.edge_nodes[e][0], topo.edge_nodes[e][1]});
  std::size_t marked = 0;
  for (const auto& e : r->boundary_edges()) {
    const auto key = std::minmax(e.a.value, e.b.value);
    CHECK(e.model_free == (free.count(key) == 1));
    marked += e.model_free;
  }
  MESSAGE(r->nodes().size() << " region nodes, " << r->boundary_edges().size() << " border edges, " << marked << " free");
}

TEST_CASE("geodesic: two parts sharing nodes are one surface; the distance runs across the part border") {
  const double h = 5;
  mw::Model m = make_grid(20, 10, h, MeshKind::kQuad4, plane_map());
  m.parts.push_back(mw::Part{.label = 2, .title = "right"});
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (s % 20 >= 10) m.shells.part[s] = 1;
  const RegionDistance r = build_all(m);
  const NodeIndex src(grid_node(20, 2, 5));
  auto d = r.distances(std::span(&src, 1));
  REQUIRE(d.ok());
  const Vec3 ps = node_pos(m, src);
  check_accuracy(measure(r, *d, h, [&](NodeIndex n) { return mw::norm(node_pos(m, n) - ps); }), h);
}

TEST_CASE("geodesic: second-order real deck (dummy_wing_metallic.bdf): mid-side nodes get distances, 1-Lipschitz along half edges") {
  auto deck = mw::io::read_deck(mw::test::model_path("nastran/dummy_wing_metallic.bdf"));
  REQUIRE(deck.ok());
  const mw::Model& m = deck->model;
  REQUIRE(m.shells.midside.size() == m.shells.size());
  const mw::Topology topo = mw::build_topology(m);
  auto r = RegionDistance::build(m, topo, std::vector<std::uint8_t>(m.nodes.size(), 1));
  REQUIRE(r.ok());
  // Start at a corner of the first second-order shell.
  std::size_t first = m.shells.size();
  for (std::size_t s = 0; s < m.shells.size() && first == m.shells.size(); ++s)
    if (m.shells.midside[s][0] != mw::kNoIndex && !(m.shells.flags[s] & mw::kShellDeleted)) first = s;
  REQUIRE(first < m.shells.size());
  const NodeIndex src(m.shells.nodes[first][0]);
  auto d = r->distances(std::span(&src, 1));
  auto g = r->edge_graph_distances(std::span(&src, 1));
  REQUIRE((d.ok() && g.ok()));
  const Vec3 ps = node_pos(m, src);
  double below_chord = 0;
  for (std::size_t i = 0; i < d->size(); ++i) {
    CHECK(std::isfinite((*d)[i]) == std::isfinite((*g)[i]));
    if (!std::isfinite((*d)[i])) continue;
    CHECK((*d)[i] <= (*g)[i] * (1 + 1e-9));
    const double chord = mw::norm(node_pos(m, r->nodes()[i]) - ps);
    below_chord = std::max(below_chord, (chord - (*d)[i]) / chord);
    CHECK((*d)[i] >= chord * (1 - kGeodesicChordSlack));
  }
  // Every mid-side node is a region node; along each half edge corner - mid-side - corner the
  // distance changes by at most the half edge's length.
  std::size_t midside = 0, reached = 0, violations = 0;
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (m.shells.flags[s] & mw::kShellDeleted) continue;
    const int corners = m.shells.is_triangle(s) ? 3 : 4;
    for (int k = 0; k < corners; ++k) {
      const std::uint32_t mid = m.shells.midside[s][k];
      if (mid == mw::kNoIndex) continue;
      ++midside;
      const std::uint32_t lm = r->local_index(NodeIndex(mid));
      REQUIRE(lm != mw::kNoIndex);
      if (!std::isfinite((*d)[lm])) continue;
      ++reached;
      for (std::uint32_t c : {m.shells.nodes[s][k], m.shells.nodes[s][(k + 1) % corners]}) {
        const double len = mw::norm(node_pos(m, NodeIndex(c)) - node_pos(m, NodeIndex(mid)));
        violations += std::abs((*d)[lm] - (*d)[r->local_index(NodeIndex(c))]) > len * (1 + 1e-9);
      }
    }
  }
  MESSAGE(r->nodes().size() << " region nodes, " << midside << " mid-side slots, " << reached << " reached, at most "
                          << below_chord << " below the chord");
  CHECK(midside > 0);
  CHECK(reached > 0);
  CHECK(violations == 0);
}

TEST_CASE("geodesic: a plate folded at 90 degrees, one side's shells flipped: distances by unfolding within 1 %") {
  // u runs across the fold at u = 100: z = 0 before, then up the wall x = 100.
  const double h = 5;
  const SurfaceMap folded = [](double u, double v) { return u <= 100 ? Vec3{u, v, 0} : Vec3{100, v, u - 100}; };
  mw::Model m = make_grid(40, 30, h, MeshKind::kQuad4, folded);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (s % 40 >= 20) std::swap(m.shells.nodes[s][1], m.shells.nodes[s][3]);  // the wall's shells face the other way
  const RegionDistance r = build_all(m);
  const NodeIndex src(grid_node(40, 6, 12));
  auto d = r.distances(std::span(&src, 1));
  REQUIRE(d.ok());
  check_accuracy(measure(r, *d, h, [&](NodeIndex n) {
    const Vec3 p = node_pos(m, n);
    const double u = p.z > 0 ? 100 + p.z : p.x;  // unfolded coordinates (u, y)
    return std::hypot(u - 6 * h, p.y - 12 * h);
  }), h);
}

TEST_CASE("geodesic: three plates on one edge (a T-joint): finite, between the chord and the edge path, the web within 3 % of its unfolding") {
  const double h = 5;
  mw::Model m = make_grid(20, 20, h, MeshKind::kQuad4, plane_map());
  // A web standing on the line x = 50, sharing the plate's nodes along it.
  const std::uint32_t base = static_cast<std::uint32_t>(m.nodes.size());
  for (int j = 0; j <= 20; ++j)
    for (int k = 1; k <= 8; ++k) m.nodes.add(static_cast<mw::Label>(m.nodes.size() + 1), 50, j * h, k * h);
  const auto web = [&](int j, int k) { return k == 0 ? grid_node(20, 10, j) : base + static_cast<std::uint32_t>(j * 8 + k - 1); };
  m.parts.push_back(mw::Part{.label = 2, .title = "web"});
  for (int j = 0; j < 20; ++j)
    for (int k = 0; k < 8; ++k)
      m.shells.add(static_cast<mw::Label>(m.shells.size() + 1), 1, {web(j, k), web(j + 1, k), web(j + 1, k + 1), web(j, k + 1)},
                   mw::ShellType::kQuad4);
  const RegionDistance r = build_all(m);
  const NodeIndex src(grid_node(20, 3, 4));
  auto d = r.distances(std::span(&src, 1));
  auto g = r.edge_graph_distances(std::span(&src, 1));
  REQUIRE((d.ok() && g.ok()));
  const Vec3 ps = node_pos(m, src);
  for (std::size_t i = 0; i < d->size(); ++i) {
    const Vec3 p = node_pos(m, r.nodes()[i]);
    REQUIRE(std::isfinite((*d)[i]));
    CHECK((*d)[i] <= (*g)[i] * (1 + 1e-9));
    CHECK((*d)[i] >= mw::norm(p - ps) * (1 - 1e-9));
  }
  // On the web the geodesic runs over the plate to the foot line, then up: the web unfolded
  // about the foot line. A node's one tangent frame cannot hold the web's two unfoldings (from
  // the plate's left and right halves), so the web is less exact than a fold (kGeodesicJointTol).
  const Accuracy acc = measure(r, *d, h, [&](NodeIndex n) {
    const Vec3 p = node_pos(m, n);
    return p.z > 0 ? std::hypot(50 - ps.x + p.z, p.y - ps.y) : mw::norm(p - ps);
  });
  MESSAGE("T-joint: rel far " << acc.max_rel_far << " abs near " << acc.max_abs_near);
  CHECK(acc.max_rel_far <= kGeodesicJointTol);
  CHECK(acc.max_abs_near <= kGeodesicJointTol * 2 * h);
}

TEST_CASE("geodesic: cone frustum at 5 mm (developable, normals turning about changing axes): unrolled distances within 1 %") {
  // Half-angle 30 degrees: the unrolled frustum is an annular sector of 45 degrees per 90
  // degrees round. u: arc length on the circle at slant distance s0 from the apex, v: slant.
  const double h = 5, sin_a = 0.5, cos_a = std::sqrt(0.75), s0 = 150;
  const SurfaceMap cone = [&](double u, double v) {
    const double s = s0 + v, th = u / (s0 * sin_a);
    return Vec3{s * sin_a * std::cos(th), s * sin_a * std::sin(th), s * cos_a};
  };
  for (MeshKind kind : {MeshKind::kQuad4, MeshKind::kTria3}) {
    CAPTURE(kind_name(kind));
    const mw::Model m = make_grid(24, 20, h, kind, cone);
    const RegionDistance r = build_all(m);
    const NodeIndex src(grid_node(24, 4, 16));
    auto d = r.distances(std::span(&src, 1));
    REQUIRE(d.ok());
    const auto unrolled = [&](NodeIndex n) {
      const Vec3 p = node_pos(m, n);
      const double s = mw::norm(p), phi = std::atan2(p.y, p.x) * sin_a;
      return std::array<double, 2>{s * std::cos(phi), s * std::sin(phi)};
    };
    const auto ps = unrolled(src);
    double worst = 0;
    std::size_t checked = 0;
    for (std::size_t i = 0; i < d->size(); ++i) {
      const auto q = unrolled(r.nodes()[i]);
      const double dx = q[0] - ps[0], dy = q[1] - ps[1], e = std::hypot(dx, dy);
      if (e < 2 * h) continue;
      // Only where the straight line stays on the frustum (off the inner rim s < s0).
      const double t = std::clamp(-(ps[0] * dx + ps[1] * dy) / (e * e), 0.0, 1.0);
      if (std::hypot(ps[0] + t * dx, ps[1] + t * dy) < s0 + 1e-6) continue;
      ++checked;
      worst = std::max(worst, std::abs((*d)[i] - e) / e);
    }
    MESSAGE("cone: rel far " << worst << " over " << checked << " nodes");
    CHECK(checked > 300);
    CHECK(worst <= kGeodesicRelTol);
  }
}
