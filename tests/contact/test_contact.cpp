// The penetration check (core/contact) on tiny generated meshes with exact answers, and the
// fast path against the brute-force reference.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>

#include "core/contact/detail/geometry.h"
#include "core/contact/penetration.h"
#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "tests/support/test_paths.h"

using namespace mw;
using namespace mw::contact;

namespace {

constexpr double kDepthTol = 1e-9;  // mm; exact geometry in double

std::uint32_t add_part(Model& m, Label label, double thickness) {
  Part p;
  p.label = label;
  p.title = "part " + std::to_string(label);
  p.thickness = thickness;
  m.parts.push_back(p);
  return static_cast<std::uint32_t>(m.parts.size() - 1);
}

// A flat nx x ny quad plate of `size` cells in the plane z = z0 from (x0, y0), in part `part`.
// Labels continue from the model's counts.
void add_plate(Model& m, std::uint32_t part, int nx, int ny, double size, double x0, double y0, double z0) {
  const auto first = static_cast<std::uint32_t>(m.nodes.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.nodes.add(static_cast<Label>(m.nodes.size() + 1), x0 + i * size, y0 + j * size, z0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const auto at = [&](int a, int b) { return first + static_cast<std::uint32_t>(b * (nx + 1) + a); };
      m.shells.add(static_cast<Label>(m.shells.size() + 1), part, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)},
                   ShellType::kQuad4);
    }
}

// The fast path and the brute-force reference must agree record for record, bit for bit.
void require_same(const PenetrationReport& a, const PenetrationReport& b) {
  REQUIRE(a.nodes.size() == b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    CAPTURE(i);
    CHECK(a.nodes[i].node == b.nodes[i].node);
    CHECK(a.nodes[i].shell == b.nodes[i].shell);
    CHECK(a.nodes[i].shell_part == b.nodes[i].shell_part);
    CHECK(a.nodes[i].depth == b.nodes[i].depth);
    CHECK(a.nodes[i].push.x == b.nodes[i].push.x);
  }
  REQUIRE(a.edges.size() == b.edges.size());
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    CAPTURE(i);
    CHECK(a.edges[i].edge == b.edges[i].edge);
    CHECK(a.edges[i].other_edge == b.edges[i].other_edge);
    CHECK(a.edges[i].shell == b.edges[i].shell);
    CHECK(a.edges[i].depth == b.edges[i].depth);
  }
  REQUIRE(a.perforations.size() == b.perforations.size());
  for (std::size_t i = 0; i < a.perforations.size(); ++i) {
    CAPTURE(i);
    CHECK(a.perforations[i].edge == b.perforations[i].edge);
    CHECK(a.perforations[i].shell == b.perforations[i].shell);
    CHECK(a.perforations[i].edge_shell == b.perforations[i].edge_shell);
  }
  REQUIRE(a.pairs.size() == b.pairs.size());
  for (std::size_t i = 0; i < a.pairs.size(); ++i) {
    CAPTURE(i);
    CHECK(a.pairs[i].part == b.pairs[i].part);
    CHECK(a.pairs[i].other_part == b.pairs[i].other_part);
    CHECK(a.pairs[i].penetrating_nodes == b.pairs[i].penetrating_nodes);
    CHECK(a.pairs[i].edge_contacts == b.pairs[i].edge_contacts);
    CHECK(a.pairs[i].perforations == b.pairs[i].perforations);
    CHECK(a.pairs[i].max_depth == b.pairs[i].max_depth);
    CHECK(a.pairs[i].max_node == b.pairs[i].max_node);
  }
  CHECK(a.node_depth == b.node_depth);
  CHECK(a.node_perforated == b.node_perforated);
  CHECK(a.shell_perforated == b.shell_perforated);
  CHECK(a.parts_without_thickness == b.parts_without_thickness);
  CHECK(a.checked_nodes == b.checked_nodes);
}

// The fast path's report, checked against the reference's.
PenetrationReport check(const Model& m, const PenetrationOptions& o = {}) {
  auto r = check_penetrations(m, o);
  REQUIRE(r.ok());
  auto ref = check_penetrations_reference(m, o);
  REQUIRE(ref.ok());
  require_same(*r, *ref);
  return std::move(r.value());
}

std::vector<PartIndex> part_list(std::initializer_list<std::uint32_t> l) {
  std::vector<PartIndex> out;
  for (const std::uint32_t p : l) out.emplace_back(p);
  return out;
}

}  // namespace

TEST_CASE("two parallel plates at a known gap: every node of the smaller plate penetrates by the exact depth") {
  for (const double gap : {0.3, 1.0, 1.4}) {
    CAPTURE(gap);
    Model m;
    const std::uint32_t a = add_part(m, 10, 1.2), b = add_part(m, 20, 2.0);
    add_plate(m, a, 10, 10, 5.0, 0, 0, 0);
    add_plate(m, b, 4, 4, 5.0, 10, 10, gap);  // fully over plate a
    PenetrationOptions o;
    o.parts = {PartIndex(b)};
    o.against = {PartIndex(a)};
    const PenetrationReport r = check(m, o);
    const double expected = (1.2 + 2.0) / 2 - gap;
    CHECK(r.nodes.size() == 25);
    for (const NodePenetration& n : r.nodes) {
      CHECK(n.node_part.value == b);
      CHECK(n.shell_part.value == a);
      CHECK(std::abs(n.depth - expected) < kDepthTol);
      CHECK(std::abs(n.distance - gap) < kDepthTol);
      CHECK(std::abs(n.push.z - 1.0) < 1e-12);
    }
    REQUIRE(r.pairs.size() == 1);
    CHECK(r.pairs[0].penetrating_nodes == 25);
    CHECK(std::abs(r.pairs[0].max_depth - expected) < kDepthTol);
    CHECK(r.perforations.empty());
    CHECK(r.edges.empty());  // every close edge pair is explained by its end nodes
  }
}

TEST_CASE("a plate crossing another: perforations found at the exact crossing points, region marked") {
  Model m;
  const std::uint32_t a = add_part(m, 1, 1.0), b = add_part(m, 2, 1.0);
  add_plate(m, a, 10, 10, 5.0, 0, 0, 0);  // z = 0, x, y in [0, 50]
  // A vertical plate in the plane x = 22.5: nodes at y = 12.5 + 5j, z = -7.5 + 5k (none on z = 0).
  const auto first = static_cast<std::uint32_t>(m.nodes.size());
  for (int k = 0; k <= 3; ++k)
    for (int j = 0; j <= 4; ++j) m.nodes.add(static_cast<Label>(1000 + k * 5 + j), 22.5, 12.5 + 5 * j, -7.5 + 5 * k);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j) {
      const auto at = [&](int jj, int kk) { return first + static_cast<std::uint32_t>(kk * 5 + jj); };
      m.shells.add(static_cast<Label>(2000 + k * 4 + j), b, {at(j, k), at(j + 1, k), at(j + 1, k + 1), at(j, k + 1)},
                   ShellType::kQuad4);
    }
  const PenetrationReport r = check(m);
  // b's five vertical edges between z = -2.5 and 2.5 pass through a; a's four edges along x
  // at y = 15 .. 30 between x = 20 and 25 pass through b.
  REQUIRE(r.perforations.size() == 9);
  int through_a = 0;
  for (const Perforation& f : r.perforations) {
    CHECK(std::abs(f.point.x - 22.5) < 1e-12);
    CHECK(std::abs(f.point.z) < 1e-12);
    const double y = f.point.y;
    if (f.edge_part.value == b) {
      ++through_a;
      CHECK(std::abs(std::fmod(y - 12.5, 5.0)) < 1e-12);
    } else {
      CHECK(std::abs(std::fmod(y, 5.0)) < 1e-12);
    }
    CHECK(r.node_perforated[f.edge[0].value] == 1);
    CHECK(r.shell_perforated[f.shell.value] == 1);
  }
  CHECK(through_a == 5);
  REQUIRE(r.pairs.size() == 1);  // reported once, under the smaller part first
  CHECK(r.pairs[0].part.value == a);
  CHECK(r.pairs[0].perforations == 9);
  CHECK(r.nodes.empty());  // nodes lie 2.5 from the other plate: no penetration (t = 1)
  // Nodes far from the crossing are not marked.
  CHECK(r.node_perforated[0] == 0);
}

TEST_CASE("shells sharing a node are never penetrations of each other; the next ring is") {
  for (const double t : {2.0, 6.0}) {
    CAPTURE(t);
    Model m;
    const std::uint32_t a = add_part(m, 1, t), b = add_part(m, 2, t);
    add_plate(m, a, 10, 10, 5.0, 0, 0, 0);
    // b continues a in its plane from x = 50, sharing a's last node column.
    const auto first = static_cast<std::uint32_t>(m.nodes.size());
    for (int j = 0; j <= 10; ++j)
      for (int i = 1; i <= 10; ++i) m.nodes.add(static_cast<Label>(5000 + j * 10 + i), 50 + 5 * i, 5 * j, 0);
    const auto at = [&](int i, int j) {
      return i == 0 ? static_cast<std::uint32_t>(j * 11 + 10) : first + static_cast<std::uint32_t>(j * 10 + i - 1);
    };
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i)
        m.shells.add(static_cast<Label>(9000 + j * 10 + i), b, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)},
                     ShellType::kQuad4);
    PenetrationOptions o;
    o.parts = part_list({a});
    o.against = part_list({b});
    o.edge_to_edge = false;
    const PenetrationReport r = check(m, o);
    if (t == 2.0) {
      CHECK(r.nodes.empty());
    } else {
      // t = 6: the column x = 45 lies 5 from b's first column, which shares none of its nodes.
      CHECK(r.nodes.size() == 11);
      for (const NodePenetration& n : r.nodes) {
        CHECK(m.nodes.x[n.node.value] == 45.0);
        CHECK(std::abs(n.depth - 1.0) < kDepthTol);
      }
    }
  }
}

TEST_CASE("shell offsets move the mid-surfaces along the shell normal") {
  for (const double offset : {-0.4, -0.2}) {
    CAPTURE(offset);
    Model m;
    const std::uint32_t a = add_part(m, 1, 1.0), b = add_part(m, 2, 1.0);
    add_plate(m, a, 6, 6, 5.0, 0, 0, 0);
    add_plate(m, b, 2, 2, 5.0, 10, 10, 1.5);  // gap 1.5 > 1: no contact without offsets
    m.shells.offset.assign(m.shells.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t s = 0; s < m.shells.size(); ++s)
      if (m.shells.part[s] == a) m.shells.offset[s] = 0.8;  // a's surface at z = 0.8 (normal +z)
    for (std::size_t s = 0; s < m.shells.size(); ++s)
      if (m.shells.part[s] == b) m.shells.offset[s] = offset;
    PenetrationOptions o;
    o.parts = part_list({b});
    o.against = part_list({a});
    const PenetrationReport r = check(m, o);
    const double gap = 1.5 + offset - 0.8;
    REQUIRE(r.nodes.size() == 9);
    for (const NodePenetration& n : r.nodes) {
      CHECK(std::abs(n.distance - gap) < kDepthTol);
      CHECK(std::abs(n.depth - (1.0 - gap)) < kDepthTol);
      CHECK(std::abs(n.closest.z - 0.8) < kDepthTol);
    }
  }
}

TEST_CASE("a part without thickness is reported and skipped; element thickness overrides the part's") {
  Model m;
  const std::uint32_t a = add_part(m, 1, 1.0), b = add_part(m, 2, std::numeric_limits<double>::quiet_NaN());
  const std::uint32_t c = add_part(m, 3, std::numeric_limits<double>::quiet_NaN());
  add_plate(m, a, 6, 6, 5.0, 0, 0, 0);
  add_plate(m, b, 2, 2, 5.0, 10, 10, 0.5);
  add_plate(m, c, 2, 2, 5.0, 10, 10, -0.5);
  // c's shells all carry an element thickness (2.0): c is checked with it; b is not.
  m.shells.thickness.assign(m.shells.size(), {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                                              std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()});
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == c) m.shells.thickness[s] = {2.0, 2.0, 2.0, 2.0};
  PenetrationOptions o;
  o.against = part_list({a});
  const PenetrationReport r = check(m, o);
  REQUIRE(r.parts_without_thickness.size() == 1);
  CHECK(r.parts_without_thickness[0].value == b);
  REQUIRE(r.nodes.size() == 9);  // c's nodes only
  for (const NodePenetration& n : r.nodes) {
    CHECK(n.node_part.value == c);
    CHECK(std::abs(n.depth - ((1.0 + 2.0) / 2 - 0.5)) < kDepthTol);
    CHECK(n.push.z < 0);  // c lies below a: pushed down
  }
}

TEST_CASE("min_depth filters shallow penetrations; excluded parts are never checked") {
  Model m;
  const std::uint32_t a = add_part(m, 1, 1.0), b = add_part(m, 2, 1.0), c = add_part(m, 3, 1.0);
  add_plate(m, a, 12, 6, 5.0, 0, 0, 0);
  add_plate(m, b, 2, 2, 5.0, 5, 5, 0.9);    // depth 0.1
  add_plate(m, c, 2, 2, 5.0, 35, 5, -0.4);  // depth 0.6
  PenetrationOptions o;
  o.against = part_list({a});
  CHECK(check(m, o).nodes.size() == 18);
  o.min_depth = 0.3;
  PenetrationReport r = check(m, o);
  REQUIRE(r.nodes.size() == 9);
  CHECK(r.nodes[0].node_part.value == c);
  REQUIRE(r.pairs.size() == 1);
  CHECK(std::abs(r.pairs[0].max_depth - 0.6) < kDepthTol);
  CHECK(r.pairs[0].max_node_label == m.nodes.label[r.pairs[0].max_node.value]);
  o.excluded = part_list({c});
  CHECK(check(m, o).nodes.empty());
  o.min_depth = 0;
  o.excluded = part_list({a});
  CHECK(check(m, o).nodes.empty());
}

TEST_CASE("edge-to-edge contact of two perpendicular strips that no node sees") {
  Model m;
  const std::uint32_t a = add_part(m, 1, 1.0), b = add_part(m, 2, 1.0);
  // a: vertical strip in the plane y = 0 along x, top edge z = 0.
  for (int k = 0; k <= 1; ++k)
    for (int i = 0; i <= 4; ++i) m.nodes.add(static_cast<Label>(100 + k * 5 + i), 5.0 * i, 0, -5.0 + 5 * k);
  for (int i = 0; i < 4; ++i) {
    const auto i0 = static_cast<std::uint32_t>(i);
    m.shells.add(static_cast<Label>(10 + i), a, {i0, i0 + 1, i0 + 6, i0 + 5}, ShellType::kQuad4);
  }
  // b: vertical strip in the plane x = 12.5 along y, bottom edge z = 0.5, nodes off y = 0.
  const auto first = static_cast<std::uint32_t>(m.nodes.size());
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= 5; ++j) m.nodes.add(static_cast<Label>(200 + k * 6 + j), 12.5, -12.5 + 5 * j, 0.5 + 5 * k);
  for (int j = 0; j < 5; ++j) {
    const std::uint32_t j0 = first + static_cast<std::uint32_t>(j);
    m.shells.add(static_cast<Label>(20 + j), b, {j0, j0 + 1, j0 + 7, j0 + 6}, ShellType::kQuad4);
  }
  PenetrationReport r = check(m);
  CHECK(r.nodes.empty());
  CHECK(r.perforations.empty());
  REQUIRE(r.edges.size() == 1);
  const EdgeContact& e = r.edges[0];
  CHECK(e.part.value == a);
  CHECK(std::abs(e.distance - 0.5) < kDepthTol);
  CHECK(std::abs(e.depth - 0.5) < kDepthTol);
  CHECK(std::abs(e.point.x - 12.5) < 1e-12);
  CHECK(std::abs(e.point.z) < 1e-12);
  CHECK(std::abs(e.other_point.z - 0.5) < 1e-12);
  CHECK(r.node_depth[e.edge[0].value] == static_cast<float>(e.depth));
  PenetrationOptions off;
  off.edge_to_edge = false;
  CHECK(check(m, off).edges.empty());
}

TEST_CASE("within one part: a folded-over hem penetrates its own part; neighbours never count") {
  Model m;
  const std::uint32_t a = add_part(m, 1, 1.0);
  add_plate(m, a, 10, 4, 5.0, 0, 0, 0);
  add_plate(m, a, 4, 4, 5.0, 10, 0, 0.6);  // same part, separate sheet over it
  PenetrationOptions o;
  CHECK(check(m, o).nodes.empty());
  o.within_part = true;
  const PenetrationReport r = check(m, o);
  // Both sheets' overlapping nodes: 25 of the upper, 25 of the lower one.
  CHECK(r.nodes.size() == 50);
  for (const NodePenetration& n : r.nodes) CHECK(std::abs(n.depth - 0.4) < kDepthTol);
}

TEST_CASE("segment primitives: closest points and crossings") {
  const auto c = detail::closest_segment_segment({0, 0, 0}, {2, 0, 0}, {1, -1, 1}, {1, 1, 1});
  CHECK(c.distance == doctest::Approx(1.0));
  CHECK(c.p.x == doctest::Approx(1.0));
  const auto par = detail::closest_segment_segment({0, 0, 0}, {2, 0, 0}, {1, 0, 3}, {5, 0, 3});
  CHECK(par.distance == doctest::Approx(3.0));
  CHECK(detail::segment_crosses_triangle({0.2, 0.2, -1}, {0.2, 0.2, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).has_value());
  CHECK_FALSE(detail::segment_crosses_triangle({0.2, 0.2, 0}, {0.2, 0.2, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).has_value());
  CHECK_FALSE(detail::segment_crosses_triangle({0.8, 0.8, -1}, {0.8, 0.8, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).has_value());
}

TEST_CASE("the bundled overlap sample: the plate penetrates the rail's flanges by exactly the planted depth") {
  for (const double depth : {0.2, 0.5}) {
    CAPTURE(depth);
    auto g = generate::generate({.preset = generate::Preset::kOverlap, .overlap = {.penetration = depth}});
    REQUIRE(g.ok());
    const Model& m = g->model;
    REQUIRE(m.parts.size() == 2);
    PenetrationOptions o;
    o.parts = part_list({1});    // the closing plate
    o.against = part_list({0});  // the hat rail
    const PenetrationReport r = check(m, o);
    // Every plate node over a flange (the plate stops 2 mm inside the flanges' outer edges;
    // between them it spans the open section, far from the rail) penetrates by `depth`.
    std::size_t exact = 0;
    for (const NodePenetration& n : r.nodes) {
      CHECK(n.depth <= depth + 1e-9);
      if (std::abs(n.depth - depth) < 1e-9) ++exact;
    }
    CHECK(exact > 500);
    // The few others lie just past a flange's edge, off its mid-surface's plane.
    CHECK(r.nodes.size() - exact < 20);
    CHECK(r.perforations.empty());
    REQUIRE(r.pairs.size() == 1);
    CHECK(std::abs(r.pairs[0].max_depth - depth) < 1e-9);
  }
}

// Real decks of several formats: the fast path against the reference on a subset of parts.
TEST_CASE("real multi-part decks: the fast path finds exactly what the brute-force reference finds") {
  for (const char* rel : {"lsdyna/car6_crash_v3.k", "radioss/Bumper_Beam_AP_meshed_0000.rad", "nastran/W1000BOstat.dat",
                          "radioss/SEAT_ADYREL_0000.rad"}) {
    const std::string name = rel;
    CAPTURE(name);
    auto d = io::read_deck(test::model_path(rel));
    REQUIRE(d.ok());
    const Model& m = d->model;
    REQUIRE(m.parts.size() > 2);
    // Every second part with shells against all, and all within themselves too.
    std::vector<std::uint8_t> has_shells(m.parts.size(), 0);
    for (std::size_t s = 0; s < m.shells.size(); ++s) has_shells[m.shells.part[s]] = 1;
    PenetrationOptions o;
    bool take = true;
    for (std::uint32_t p = 0; p < m.parts.size(); ++p)
      if (has_shells[p]) {
        if (take) o.parts.emplace_back(p);
        take = !take;
      }
    const PenetrationReport r = check(m, o);
    MESSAGE(name << ": " << r.nodes.size() << " nodes, " << r.edges.size() << " edge contacts, " << r.perforations.size()
                << " perforations, " << r.candidate_pairs << " candidate pairs, " << r.parts_without_thickness.size()
                << " parts without thickness");
    o.within_part = true;
    const PenetrationReport w = check(m, o);
    MESSAGE(name << " within parts: " << w.nodes.size() << " nodes, " << w.edges.size() << " edge contacts, "
                 << w.perforations.size() << " perforations");
  }
}

TEST_CASE("part_distance: signed along the target's normal, over the target parts only") {
  Model m;
  const std::uint32_t a = add_part(m, 1, 1.0), b = add_part(m, 2, 1.0), c = add_part(m, 3, 1.0);
  add_plate(m, a, 4, 4, 5.0, 0, 0, 0);
  add_plate(m, b, 2, 2, 5.0, 5, 5, 2.0);
  add_plate(m, c, 2, 2, 5.0, 5, 5, -3.0);
  const std::vector<PartIndex> from = part_list({b, c}), to = part_list({a});
  auto d = part_distance(m, from, to, 10.0);
  REQUIRE(d.ok());
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    const float v = (*d)[n];
    if (n < 25) {
      CHECK(std::isnan(v));  // a's own nodes are not measured
    } else {
      CHECK(v == doctest::Approx(m.nodes.z[n]).epsilon(1e-6));
    }
  }
  auto near = part_distance(m, from, to, 2.5);
  REQUIRE(near.ok());
  CHECK((*near)[m.nodes.size() - 1] == 2.5f);  // c at 3 > radius: the radius
  CHECK_FALSE(part_distance(m, part_list({7}), to, 1.0).ok());
  CHECK_FALSE(part_distance(m, from, to, 0.0).ok());
}

TEST_CASE("one thread or many, deleted shells skipped, bad options refused") {
  Model m;
  const std::uint32_t a = add_part(m, 1, 1.0), b = add_part(m, 2, 1.0);
  add_plate(m, a, 20, 20, 5.0, 0, 0, 0);
  add_plate(m, b, 8, 8, 5.0, 12.5, 12.5, 0.8);
  for (std::size_t n = 0; n < m.nodes.size(); n += 7) m.nodes.z[n] += 0.05 * static_cast<double>(n % 5);
  const PenetrationReport many = check(m);
  PenetrationReport one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = check(m);
  }
  require_same(many, one);
  CHECK_FALSE(many.nodes.empty());
  // A non-finite coordinate (hostile input) finds nothing there, in both paths alike.
  {
    Model bad_node = m;
    bad_node.nodes.z[bad_node.shells.nodes[bad_node.shells.size() - 1][0]] = std::numeric_limits<double>::quiet_NaN();
    bad_node.nodes.x[0] = std::numeric_limits<double>::infinity();
    const PenetrationReport r = check(bad_node);
    CHECK(r.nodes.size() <= many.nodes.size());
  }
  // Deleting b's shells leaves nothing to find.
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == b) m.shells.flags[s] |= kShellDeleted;
  CHECK(check(m).nodes.empty());
  PenetrationOptions bad;
  bad.parts = part_list({5});
  CHECK(check_penetrations(m, bad).error().code == ErrorCode::kInvalidArgument);
  PenetrationOptions rings;
  rings.within_part_rings = 0;
  CHECK_FALSE(check_penetrations(m, rings).ok());
  PenetrationOptions depth;
  depth.min_depth = -1;
  CHECK_FALSE(check_penetrations_reference(m, depth).ok());
}

namespace {

// Two 12 x 12 plates of 1 mm cells, 0.5 apart, with a thickness 20x the element size: every
// node penetrates the other plate, every shell box meets ~hundreds of the other's.
Model thick_plates(double thickness) {
  Model m;
  const std::uint32_t a = add_part(m, 1, thickness), b = add_part(m, 2, thickness);
  add_plate(m, a, 12, 12, 1.0, 0, 0, 0);
  add_plate(m, b, 12, 12, 1.0, 0.3, 0.2, 0.5);
  return m;
}

}  // namespace

TEST_CASE("a thickness 20x the element size: fast path equals the reference, and the report warns") {
  const Model m = thick_plates(20.0);
  const PenetrationReport r = check(m);
  CHECK(r.nodes.size() == 2 * 13 * 13);  // each node against the other plate's deepest shell
  REQUIRE(r.warnings.size() == 2);
  CHECK(r.warnings[0] ==
        "part 1 'part 1': thickness 20 is larger than 10x its median edge length 1; the thickness or the length unit "
        "is probably wrong");
  auto ref = check_penetrations_reference(m, {});
  REQUIRE(ref.ok());
  CHECK(ref->warnings == r.warnings);
  // A sane thickness warns of nothing.
  CHECK(check(thick_plates(0.8)).warnings.empty());
}

TEST_CASE("the work budget stops a check that would test too many shell pairs, naming the cause") {
  const Model m = thick_plates(20.0);
  PenetrationOptions o;
  o.max_candidate_pairs = 100;  // the model has ~20000 candidate pairs
  auto r = check_penetrations(m, o);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::kInvalidArgument);
  const std::string message = r.error().message;
  CAPTURE(message);
  CHECK(message.find("work budget") != std::string::npos);
  CHECK(message.find("part 1 'part 1': thickness 20 is larger than 10x its median edge length 1") != std::string::npos);
  o.max_candidate_pairs = 1'000'000;
  CHECK(check_penetrations(m, o).ok());
}

TEST_CASE("the battery pack deck (thickness 0.1 on 0.0006 edges): stopped by the work budget in seconds, cause named") {
  auto d = io::read_deck(test::model_path("nastran/battery_pack.bdf"));
  REQUIRE(d.ok());
  auto r = check_penetrations(d->model, {});
  REQUIRE_FALSE(r.ok());
  const std::string message = r.error().message;
  CAPTURE(message);
  CHECK(message.find("work budget, 200 per shell") != std::string::npos);
  CHECK(message.find("'Battery.00': thickness 0.1 is larger than 10x its median edge length") != std::string::npos);
}
