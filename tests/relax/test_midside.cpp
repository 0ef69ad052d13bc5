// Second-order shells under relaxation (issue #13): the mid-side nodes of S6 (abaqus/shell4.inp)
// and CQUAD8 / CTRIA6 (nastran/dummy_wing_metallic.bdf) follow their relaxed edges, plain and
// hierarchical; edges whose corners stayed keep their mid-side node exactly; locked nodes stay.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/quality/midside_metric.h"
#include "core/relax/midside.h"
#include "core/relax/relax.h"
#include "core/select/selection.h"
#include "core/topology/topology.h"
#include "tests/support/test_paths.h"

namespace {

std::optional<mw::io::Deck> load(const std::string& rel) {
  auto d = mw::io::read_deck(mw::test::model_path(rel));
  if (!d) {
    MESSAGE("skipped " << rel << ": " << d.error().message);
    return std::nullopt;
  }
  return std::move(*d);
}

// Bound on every mid-side offset after relaxation (fraction of the edge): the input's own offset
// plus 0.02. Mid-side nodes that stay put while their corners move reach 0.25 - 0.55 (the issue).
constexpr double kOffsetGrowth = 0.02;

struct Outcome {
  double worst_before = 0, worst_after = 0, worst_unplaced = 0;  // unplaced: corners moved, mid-side not
  std::size_t moved_edges = 0, still_edges = 0;
};

// Relaxes `m`, checks the mid-side offsets edge by edge and returns the figures.
Outcome relax_and_check(const mw::Model& m, const mw::relax::RelaxParams& params) {
  const mw::Topology topo = mw::build_topology(m);
  auto r = mw::relax::relax(m, topo, params);
  REQUIRE(r.ok());
  CHECK(std::adjacent_find(r->nodes.begin(), r->nodes.end(), std::greater_equal<>()) == r->nodes.end());  // unique, ascending
  mw::Model after = m, unplaced = m;
  mw::relax::apply(after, *r);
  std::vector<std::uint8_t> moved(m.nodes.size(), 0);
  for (std::size_t k = 0; k < r->nodes.size(); ++k) {
    moved[r->nodes[k]] = 1;
    bool corner = false;  // the old behaviour: only corners move
    for (const auto& q : m.shells.nodes) corner = corner || std::find(q.begin(), q.end(), r->nodes[k]) != q.end();
    if (!corner) continue;
    unplaced.nodes.x[r->nodes[k]] = r->x[k];
    unplaced.nodes.y[r->nodes[k]] = r->y[k];
    unplaced.nodes.z[r->nodes[k]] = r->z[k];
  }
  Outcome o;
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (!mw::quality::has_midside_nodes(m, s)) continue;
    const int corners = m.shells.is_triangle(s) ? 3 : 4;
    for (int j = 0; j < corners; ++j) {
      const std::uint32_t mid = m.shells.midside[s][static_cast<std::size_t>(j)];
      if (mid == mw::kNoIndex) continue;
      const std::uint32_t a = m.shells.nodes[s][static_cast<std::size_t>(j)], b = m.shells.nodes[s][static_cast<std::size_t>((j + 1) % corners)];
      const double before = mw::quality::midside_edge_offset(m, s, j), now = mw::quality::midside_edge_offset(after, s, j);
      o.worst_before = std::max(o.worst_before, before);
      o.worst_after = std::max(o.worst_after, now);
      o.worst_unplaced = std::max(o.worst_unplaced, mw::quality::midside_edge_offset(unplaced, s, j));
      if (moved[a] || moved[b]) {
        ++o.moved_edges;
        INFO("shell " << m.shells.label[s] << " edge " << j);
        CHECK(now <= before + kOffsetGrowth);
      } else {
        ++o.still_edges;
        CHECK(!moved[mid]);
        CHECK(now == before);
      }
    }
  }
  return o;
}

}  // namespace

TEST_CASE("midside: relaxing S6 shells (abaqus/shell4.inp) keeps each mid-side node on its edge") {
  std::optional<mw::io::Deck> deck = load("abaqus/shell4.inp");
  if (!deck) return;
  REQUIRE(mw::quality::has_midside_nodes(deck->model));
  const Outcome o = relax_and_check(deck->model, {.max_iterations = 200});
  MESSAGE("shell4.inp: worst mid-side offset " << o.worst_before << " before, " << o.worst_after << " after relax, "
                                                << o.worst_unplaced << " with the mid-side nodes left behind; "
                                                << o.moved_edges << " edges moved, " << o.still_edges << " still");
  CHECK(o.moved_edges > 0);
  CHECK(o.worst_unplaced > 0.2);  // what relax did before: the corrupted elements of the issue
  CHECK(o.worst_after <= o.worst_before + kOffsetGrowth);
}

TEST_CASE("midside: hierarchical relaxation places the mid-side nodes too") {
  std::optional<mw::io::Deck> deck = load("abaqus/shell4.inp");
  if (!deck) return;
  mw::Model m = deck->model;
  // shell4.inp is a clean mesh the rings leave alone: displace the seed a fifth of an edge toward
  // a neighbour (its edges' mid-side nodes half that, so they stay at their edges' midpoints).
  const mw::Topology topo = mw::build_topology(m);
  auto probe = mw::relax::relax(m, topo, {.method = mw::relax::Method::kHierarchical, .max_iterations = 200});
  REQUIRE(probe.ok());
  const std::uint32_t seed = probe->stats.seed;
  REQUIRE(seed != mw::kNoIndex);
  const std::uint32_t toward = topo.node_edge_neighbours.row(seed)[0];
  const double dx = 0.2 * (m.nodes.x[toward] - m.nodes.x[seed]), dy = 0.2 * (m.nodes.y[toward] - m.nodes.y[seed]),
               dz = 0.2 * (m.nodes.z[toward] - m.nodes.z[seed]);
  std::vector<std::uint8_t> shifted(m.nodes.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    const int corners = m.shells.is_triangle(s) ? 3 : 4;
    for (int j = 0; j < corners; ++j) {
      const std::uint32_t mid = m.shells.midside[s][static_cast<std::size_t>(j)];
      const bool on_edge = m.shells.nodes[s][static_cast<std::size_t>(j)] == seed ||
                           m.shells.nodes[s][static_cast<std::size_t>((j + 1) % corners)] == seed;
      if (mid == mw::kNoIndex || !on_edge || shifted[mid]) continue;
      shifted[mid] = 1;
      m.nodes.x[mid] += 0.5 * dx;
      m.nodes.y[mid] += 0.5 * dy;
      m.nodes.z[mid] += 0.5 * dz;
    }
  }
  m.nodes.x[seed] += dx;
  m.nodes.y[seed] += dy;
  m.nodes.z[seed] += dz;
  const Outcome o = relax_and_check(m, {.method = mw::relax::Method::kHierarchical, .seed = seed, .max_iterations = 200});
  CHECK(o.moved_edges > 0);
  CHECK(o.worst_unplaced > 0.02);
  CHECK(o.worst_after <= o.worst_before + kOffsetGrowth);
}

TEST_CASE("midside: relaxing CQUAD8 / CTRIA6 shells (nastran/dummy_wing_metallic.bdf) keeps each mid-side node on its edge") {
  std::optional<mw::io::Deck> deck = load("nastran/dummy_wing_metallic.bdf");
  if (!deck) return;
  const mw::Model& m = deck->model;
  REQUIRE(mw::quality::has_midside_nodes(m));
  bool quad8 = false, tria6 = false;
  for (mw::ShellType t : m.shells.type) {
    quad8 = quad8 || t == mw::ShellType::kQuad8;
    tria6 = tria6 || t == mw::ShellType::kTria6;
  }
  CHECK(quad8);
  CHECK(tria6);
  // Its second-order shells lie in narrow parts (ribs, spars) that relax holds as too coarse by
  // default; relax them as --relax-coarse-parts does.
  const Outcome o = relax_and_check(m, {.max_iterations = 100, .relax_coarse_parts = true});
  MESSAGE("dummy_wing_metallic.bdf: worst mid-side offset " << o.worst_before << " before, " << o.worst_after << " after relax, "
                                                             << o.worst_unplaced << " with the mid-side nodes left behind");
  CHECK(o.moved_edges > 0);
  CHECK(o.worst_after <= o.worst_before + kOffsetGrowth);
}

TEST_CASE("midside: a locked mid-side node stays while its corners move") {
  std::optional<mw::io::Deck> deck = load("abaqus/shell4.inp");
  if (!deck) return;
  mw::Model m = deck->model;
  const mw::Topology topo = mw::build_topology(m);
  auto free_run = mw::relax::relax(m, topo, {.max_iterations = 200});
  REQUIRE(free_run.ok());
  // Lock every mid-side node relax placed in the free run: the same corners move, none of them.
  std::vector<std::uint8_t> is_mid(m.nodes.size(), 0);
  for (const auto& mid : m.shells.midside)
    for (std::uint32_t i : mid)
      if (i != mw::kNoIndex) is_mid[i] = 1;
  std::size_t locked = 0;
  for (std::uint32_t i : free_run->nodes)
    if (is_mid[i]) {
      m.nodes.flags[i] |= mw::kNodeLocked;
      ++locked;
    }
  REQUIRE(locked > 0);
  auto held = mw::relax::relax(m, topo, {.max_iterations = 200});
  REQUIRE(held.ok());
  std::size_t corners_moved = 0;
  for (std::uint32_t i : held->nodes) {
    CHECK(!is_mid[i]);
    corners_moved += is_mid[i] ? 0 : 1;
  }
  CHECK(corners_moved > 0);
  // The same through `movable` (how rigid parts and --select hold nodes): a mid-side node it
  // excludes stays.
  mw::Model unlocked = deck->model;
  std::vector<std::uint8_t> movable(m.nodes.size(), 1);
  for (std::size_t i = 0; i < movable.size(); ++i) movable[i] = is_mid[i] ? 0 : 1;
  auto excluded = mw::relax::relax(unlocked, topo, {.max_iterations = 200, .movable = movable});
  REQUIRE(excluded.ok());
  for (std::uint32_t i : excluded->nodes) CHECK(!is_mid[i]);
}

TEST_CASE("midside: selecting a part's shells selects their mid-side nodes, which relax then moves") {
  std::optional<mw::io::Deck> deck = load("abaqus/shell4.inp");
  if (!deck) return;
  const mw::Model& m = deck->model;
  auto sel = mw::select::select_nodes("part " + std::to_string(m.parts[m.shells.part[0]].label), m);
  REQUIRE(sel.ok());
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == m.shells.part[0])
      for (std::uint32_t i : m.shells.midside[s])
        if (i != mw::kNoIndex) CHECK((*sel)[i] != 0);
  const Outcome o = relax_and_check(m, {.max_iterations = 200, .movable = *sel});
  CHECK(o.moved_edges > 0);
  CHECK(o.worst_after <= o.worst_before + kOffsetGrowth);
}

TEST_CASE("midside: corners put back after relaxation take their edges' mid-side nodes back with them") {
  std::optional<mw::io::Deck> deck = load("abaqus/shell4.inp");
  if (!deck) return;
  const mw::Model& m = deck->model;
  const mw::Topology topo = mw::build_topology(m);
  auto r = mw::relax::relax(m, topo, {.max_iterations = 200});
  REQUIRE(r.ok());
  // Put every other moved corner back (as cmd_relax does for shells the rounding failed).
  std::vector<std::uint8_t> corner(m.nodes.size(), 0);
  for (const auto& q : m.shells.nodes)
    for (std::uint32_t i : q) corner[i] = 1;
  mw::relax::RelaxResult back = *r;
  std::size_t kept = 0, seen = 0;
  for (std::size_t k = 0; k < back.nodes.size(); ++k) {
    if (corner[back.nodes[k]] && seen++ % 2 == 0) continue;
    back.nodes[kept] = back.nodes[k];
    back.x[kept] = back.x[k];
    back.y[kept] = back.y[k];
    back.z[kept] = back.z[k];
    ++kept;
  }
  back.nodes.resize(kept);
  back.x.resize(kept);
  back.y.resize(kept);
  back.z.resize(kept);
  REQUIRE(mw::relax::refresh_midside_nodes(m, {}, back) > 0);
  std::vector<std::uint8_t> moved(m.nodes.size(), 0);
  for (std::uint32_t i : back.nodes) moved[i] = 1;
  mw::Model after = m;
  mw::relax::apply(after, back);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    for (int j = 0; j < 3; ++j) {
      const std::uint32_t a = m.shells.nodes[s][static_cast<std::size_t>(j)], b = m.shells.nodes[s][static_cast<std::size_t>((j + 1) % 3)];
      const double before = mw::quality::midside_edge_offset(m, s, j), now = mw::quality::midside_edge_offset(after, s, j);
      CHECK(now <= before + kOffsetGrowth);
      if (!moved[a] && !moved[b]) CHECK(!moved[m.shells.midside[s][static_cast<std::size_t>(j)]]);
    }
}

TEST_CASE("midside: the acceptance guard does not pull corners back for mid-side nodes it has not placed yet") {
  std::optional<mw::io::Deck> deck = load("nastran/dummy_wing_metallic.bdf");
  if (!deck) return;
  const mw::Model& m = deck->model;
  const mw::Topology topo = mw::build_topology(m);
  // The guard runs before the mid-side nodes follow their edges: with the mid-side criterion on
  // (the preset) or off it must decide alike.
  const mw::quality::Criteria with = mw::quality::crash_preset();
  mw::quality::Criteria without = with;
  without.defaults[mw::quality::Criterion::kMidsideOffset].enabled = false;
  auto a = mw::relax::relax(m, topo, {.max_iterations = 100, .relax_coarse_parts = true, .criteria = &with});
  auto b = mw::relax::relax(m, topo, {.max_iterations = 100, .relax_coarse_parts = true, .criteria = &without});
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a->stats.guard_pulled_back == b->stats.guard_pulled_back);
  CHECK(a->nodes == b->nodes);
  CHECK(a->x == b->x);
}
