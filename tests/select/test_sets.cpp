// Selection sets (core/select/sets.h): conversions and set operations against brute force,
// grow / shrink rings on a grid with exact counts and against the serial twins.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <random>
#include <vector>

#include "core/select/sets.h"
#include "core/topology/topology.h"
#include "tests/topology/mesh_builders.h"

namespace {

using mw::NodeIndex;
using mw::ShellIndex;
using mw::select::NodeMask;
using mw::select::ShellMask;

// Grid with some triangles (quads split), one deleted shell, and a second-order patch: shells
// 0..3 get mid-side nodes (new nodes used by nothing else).
mw::Model mixed_model() {
  mw::Model m = mw::test::grid_model(12, 9);
  m.shells.flags[20] |= mw::kShellDeleted;
  // Split quad 30 into two triangles (the quad's slot becomes the first triangle).
  const auto q = m.shells.nodes[30];
  m.shells.nodes[30] = {q[0], q[1], q[2], q[2]};
  m.shells.type[30] = mw::ShellType::kTria3;
  mw::test::add_tria(m, q[0], q[2], q[3]);
  m.shells.midside.assign(m.shells.size(), {mw::kNoIndex, mw::kNoIndex, mw::kNoIndex, mw::kNoIndex});
  for (std::uint32_t s = 0; s < 4; ++s) {
    m.shells.type[s] = mw::ShellType::kQuad8;
    for (int k = 0; k < 4; ++k) m.shells.midside[s][k] = mw::test::add_node(m, s + 0.5, -1.0 - k);
  }
  m.nodes.add(99999, -5, -5, 0);  // used by no shell
  return m;
}

std::vector<std::uint32_t> shell_nodes(const mw::Model& m, std::size_t s) {
  std::vector<std::uint32_t> v(m.shells.nodes[s].begin(), m.shells.nodes[s].end());
  if (s < m.shells.midside.size())
    for (std::uint32_t u : m.shells.midside[s])
      if (u != mw::kNoIndex) v.push_back(u);
  return v;
}

bool dead(const mw::Model& m, std::size_t s) { return (m.shells.flags[s] & mw::kShellDeleted) != 0; }

template <class M>
M random_mask(std::mt19937& rng, std::size_t n, double p) {
  std::bernoulli_distribution in(p);
  M m(n);
  for (auto& b : m.bytes) b = in(rng) ? 1 : 0;
  return m;
}

}  // namespace

TEST_CASE("sets: lists and masks with typed indices") {
  NodeMask m(10);
  m.set(NodeIndex(3));
  m.set(NodeIndex(7));
  m.set(NodeIndex(42));  // out of range: ignored
  CHECK(mw::select::count(m) == 2);
  CHECK(mw::select::to_list(m) == std::vector<NodeIndex>{NodeIndex(3), NodeIndex(7)});
  CHECK(m.contains(NodeIndex(7)));
  CHECK(!m.contains(NodeIndex(42)));
  CHECK(!m.contains(NodeIndex()));
  const std::vector<ShellIndex> list = {ShellIndex(5), ShellIndex(1), ShellIndex(99)};
  const ShellMask s = mw::select::shell_mask_of(list, 6);
  CHECK(mw::select::to_list(s) == std::vector<ShellIndex>{ShellIndex(1), ShellIndex(5)});
  CHECK(NodeMask(std::vector<std::uint8_t>{0, 7, 1}).bytes == std::vector<std::uint8_t>{0, 1, 1});
  const std::vector<NodeIndex> nodes = {NodeIndex(2), NodeIndex(0)};
  CHECK(mw::select::node_mask_of(nodes, 3).bytes == std::vector<std::uint8_t>{1, 0, 1});
}

TEST_CASE("sets: conversions between nodes and shells against brute force") {
  const mw::Model m = mixed_model();
  std::mt19937 rng(1);
  const NodeMask used = mw::select::used_node_mask(m);
  for (std::size_t v = 0; v < m.nodes.size(); ++v) {
    bool u = false;
    for (std::size_t s = 0; s < m.shells.size(); ++s)
      if (!dead(m, s))
        for (std::uint32_t x : shell_nodes(m, s)) u = u || x == v;
    CHECK(used.bytes[v] == (u ? 1 : 0));
  }
  CHECK(used.bytes[m.nodes.size() - 1] == 0);
  CHECK(mw::select::count(mw::select::live_shell_mask(m)) == m.shells.size() - 1);
  for (double p : {0.1, 0.5, 0.9, 1.0}) {
    const ShellMask shells = random_mask<ShellMask>(rng, m.shells.size(), p);
    const NodeMask nodes = mw::select::nodes_of_shells(m, shells);
    NodeMask expect(m.nodes.size());
    for (std::size_t s = 0; s < m.shells.size(); ++s)
      if (shells.bytes[s] && !dead(m, s))
        for (std::uint32_t x : shell_nodes(m, s)) expect.bytes[x] = 1;
    CHECK(nodes == expect);

    const NodeMask sel = random_mask<NodeMask>(rng, m.nodes.size(), p);
    const ShellMask all = mw::select::shells_of_nodes(m, sel, mw::select::ShellRule::kAllNodes);
    const ShellMask any = mw::select::shells_of_nodes(m, sel, mw::select::ShellRule::kAnyNode);
    for (std::size_t s = 0; s < m.shells.size(); ++s) {
      bool a = true, y = false;
      for (std::uint32_t x : shell_nodes(m, s)) a = a && sel.bytes[x], y = y || sel.bytes[x];
      CHECK(all.bytes[s] == (!dead(m, s) && a ? 1 : 0));
      CHECK(any.bytes[s] == (!dead(m, s) && y ? 1 : 0));
    }
  }
  // Round trip: the shells with all nodes of the nodes of S hold S (less deleted shells).
  ShellMask s = random_mask<ShellMask>(rng, m.shells.size(), 0.3);
  s.bytes[20] = 1;
  const ShellMask back = mw::select::shells_of_nodes(m, mw::select::nodes_of_shells(m, s), mw::select::ShellRule::kAllNodes);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.bytes[i] && !dead(m, i)) CHECK(back.bytes[i] == 1);
  CHECK(back.bytes[20] == 0);
}

TEST_CASE("sets: conversions on a model large enough to run in parallel") {
  const mw::Model m = mw::test::grid_model(300, 200);
  std::mt19937 rng(2);
  const ShellMask shells = random_mask<ShellMask>(rng, m.shells.size(), 0.2);
  const NodeMask nodes = mw::select::nodes_of_shells(m, shells);
  NodeMask expect(m.nodes.size());
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (shells.bytes[s])
      for (std::uint32_t x : m.shells.nodes[s]) expect.bytes[x] = 1;
  CHECK(nodes == expect);
  CHECK(mw::select::count(mw::select::used_node_mask(m)) == m.nodes.size());
}

TEST_CASE("sets: add, subtract, intersect and invert against brute force") {
  const mw::Model m = mixed_model();
  std::mt19937 rng(3);
  const NodeMask a = random_mask<NodeMask>(rng, m.nodes.size(), 0.4);
  const NodeMask b = random_mask<NodeMask>(rng, m.nodes.size(), 0.4);
  NodeMask u = a, d = a, x = a;
  mw::select::add(u, b);
  mw::select::subtract(d, b);
  mw::select::intersect(x, b);
  const NodeMask used = mw::select::used_node_mask(m);
  NodeMask inv = a, inv_all = a;
  mw::select::invert(m, inv);
  mw::select::invert(m, inv_all, mw::select::InvertScope::kAll);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    CHECK(u.bytes[i] == (a.bytes[i] || b.bytes[i]));
    CHECK(d.bytes[i] == (a.bytes[i] && !b.bytes[i]));
    CHECK(x.bytes[i] == (a.bytes[i] && b.bytes[i]));
    CHECK(inv.bytes[i] == (used.bytes[i] && !a.bytes[i]));
    CHECK(inv_all.bytes[i] == !a.bytes[i]);
  }
  // Shell sets: invert never takes a deleted shell.
  const ShellMask sa = random_mask<ShellMask>(rng, m.shells.size(), 0.5);
  const ShellMask sb = random_mask<ShellMask>(rng, m.shells.size(), 0.5);
  ShellMask su = sa, sd = sa, sx = sa, si = sa;
  mw::select::add(su, sb);
  mw::select::subtract(sd, sb);
  mw::select::intersect(sx, sb);
  mw::select::invert(m, si);
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    CHECK(su.bytes[s] == (sa.bytes[s] || sb.bytes[s]));
    CHECK(sd.bytes[s] == (sa.bytes[s] && !sb.bytes[s]));
    CHECK(sx.bytes[s] == (sa.bytes[s] && sb.bytes[s]));
    CHECK(si.bytes[s] == (!dead(m, s) && !sa.bytes[s]));
  }
  // Invert twice over the used nodes: back to the used part of the set.
  NodeMask twice = a;
  mw::select::invert(m, twice);
  mw::select::invert(m, twice);
  NodeMask a_used = a;
  mw::select::intersect(a_used, used);
  CHECK(twice == a_used);
}

TEST_CASE("sets: grow and shrink node rings on a grid, exact counts") {
  const mw::Model m = mw::test::grid_model(20, 20);  // 21 x 21 nodes
  const mw::Topology topo = mw::build_topology(m);
  auto node = [](std::uint32_t i, std::uint32_t j) { return NodeIndex(j * 21 + i); };
  for (int rings = 0; rings <= 12; ++rings) {
    CAPTURE(rings);
    NodeMask s(m.nodes.size());
    s.set(node(10, 10));
    mw::select::grow(m, topo, s, rings);
    const std::size_t side = std::min(2 * rings + 1, 21);
    CHECK(mw::select::count(s) == side * side);
    CHECK(s.contains(node(10 + std::min(rings, 10), 10)));
  }
  // A corner node grows into a quarter: (rings + 1)^2.
  NodeMask corner(m.nodes.size());
  corner.set(node(0, 0));
  mw::select::grow(m, topo, corner, 3);
  CHECK(mw::select::count(corner) == 16);
  // Shrink a 9 x 9 block: 7 x 7, 5 x 5, ... then nothing.
  for (int rings = 0; rings <= 6; ++rings) {
    CAPTURE(rings);
    NodeMask s(m.nodes.size());
    for (std::uint32_t j = 6; j <= 14; ++j)
      for (std::uint32_t i = 6; i <= 14; ++i) s.set(node(i, j));
    mw::select::shrink(m, topo, s, rings);
    const int side = std::max(9 - 2 * rings, 0);
    CHECK(mw::select::count(s) == std::size_t(side * side));
  }
  // The whole model has no node outside it: shrinking removes nothing (nor anything at the
  // border, which no outside node touches).
  NodeMask all(m.nodes.size(), true);
  mw::select::shrink(m, topo, all, 3);
  CHECK(mw::select::count(all) == m.nodes.size());
  // Grow then shrink a block returns the block.
  NodeMask block(m.nodes.size());
  for (std::uint32_t j = 5; j <= 9; ++j)
    for (std::uint32_t i = 4; i <= 12; ++i) block.set(node(i, j));
  NodeMask gs = block;
  mw::select::grow(m, topo, gs, 2);
  CHECK(mw::select::count(gs) == 9u * 13u);
  mw::select::shrink(m, topo, gs, 2);
  CHECK(gs == block);
}

TEST_CASE("sets: grow and shrink shell rings on a grid, exact counts") {
  const mw::Model m = mw::test::grid_model(20, 20);
  const mw::Topology topo = mw::build_topology(m);
  auto shell = [](std::uint32_t i, std::uint32_t j) { return ShellIndex(j * 20 + i); };
  for (int rings = 0; rings <= 4; ++rings) {
    CAPTURE(rings);
    ShellMask s(m.shells.size());
    s.set(shell(10, 10));
    mw::select::grow(m, topo, s, rings);
    CHECK(mw::select::count(s) == std::size_t((2 * rings + 1) * (2 * rings + 1)));
  }
  for (int rings = 0; rings <= 5; ++rings) {
    CAPTURE(rings);
    ShellMask s(m.shells.size());
    for (std::uint32_t j = 5; j <= 13; ++j)
      for (std::uint32_t i = 5; i <= 13; ++i) s.set(shell(i, j));
    mw::select::shrink(m, topo, s, rings);
    const int side = std::max(9 - 2 * rings, 0);
    CHECK(mw::select::count(s) == std::size_t(side * side));
  }
  // Shells of the border of the model that touch no outside shell stay.
  ShellMask all(m.shells.size(), true);
  mw::select::shrink(m, topo, all, 2);
  CHECK(mw::select::count(all) == m.shells.size());
  // A deleted shell never enters or stays.
  mw::Model md = m;
  md.shells.flags[shell(11, 10).value] |= mw::kShellDeleted;
  const mw::Topology topo_d = mw::build_topology(md);
  ShellMask s(md.shells.size());
  s.set(shell(10, 10));
  s.set(shell(11, 10));
  mw::select::grow(md, topo_d, s, 1);
  CHECK(!s.contains(shell(11, 10)));
  CHECK(mw::select::count(s) == 8);
}

TEST_CASE("sets: grow and shrink agree with the serial twins on random sets") {
  for (bool big : {false, true}) {
    CAPTURE(big);
    mw::Model m = big ? mw::test::grid_model(300, 250) : mixed_model();
    std::mt19937 rng(big ? 9 : 4);
    if (big)
      for (std::size_t s = 0; s < m.shells.size(); s += 97) m.shells.flags[s] |= mw::kShellDeleted;
    const mw::Topology topo = mw::build_topology(m);
    for (double p : {0.01, 0.3, 0.8}) {
      for (int rings : {1, 2, 5}) {
        CAPTURE(p);
        CAPTURE(rings);
        const NodeMask start = random_mask<NodeMask>(rng, m.nodes.size(), p);
        NodeMask g = start, gr = start, s = start, sr = start;
        mw::select::grow(m, topo, g, rings);
        mw::select::grow_reference(m, gr, rings);
        CHECK(g == gr);
        mw::select::shrink(m, topo, s, rings);
        mw::select::shrink_reference(m, sr, rings);
        CHECK(s == sr);
        if (big) {  // threading off gives the same sets
          const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
          NodeMask g1 = start, s1 = start;
          mw::select::grow(m, topo, g1, rings);
          mw::select::shrink(m, topo, s1, rings);
          CHECK(g1 == g);
          CHECK(s1 == s);
        }
      }
    }
  }
}

TEST_CASE("sets: grow of a set holding only a mid-side node takes its shell") {
  const mw::Model m = mixed_model();
  const mw::Topology topo = mw::build_topology(m);
  NodeMask s(m.nodes.size());
  s.set(NodeIndex(m.shells.midside[2][1]));
  mw::select::grow(m, topo, s, 1);
  NodeMask expect(m.nodes.size());
  for (std::uint32_t v : shell_nodes(m, 2)) expect.bytes[v] = 1;
  CHECK(s == expect);
}

TEST_CASE("sets: shell rings agree with brute force on random sets") {
  for (bool big : {false, true}) {
    CAPTURE(big);
    mw::Model m = big ? mw::test::grid_model(250, 200) : mixed_model();
    if (big)
      for (std::size_t s = 0; s < m.shells.size(); s += 89) m.shells.flags[s] |= mw::kShellDeleted;
    const mw::Topology topo = mw::build_topology(m);
    std::mt19937 rng(big ? 12 : 13);
    // One ring by brute force: node -> is used by a set shell / a live non-set shell.
    auto ring = [&](const ShellMask& set, bool grow) {
      std::vector<std::uint8_t> by_in(m.nodes.size(), 0), by_out(m.nodes.size(), 0);
      for (std::size_t s = 0; s < m.shells.size(); ++s) {
        if (dead(m, s)) continue;
        for (std::uint32_t v : m.shells.nodes[s]) (set.bytes[s] ? by_in : by_out)[v] = 1;
      }
      ShellMask next = set;
      for (std::size_t s = 0; s < m.shells.size(); ++s) {
        if (dead(m, s)) {
          next.bytes[s] = 0;
          continue;
        }
        bool touch_in = false, touch_out = false;
        for (std::uint32_t v : m.shells.nodes[s]) touch_in = touch_in || by_in[v], touch_out = touch_out || by_out[v];
        if (grow && touch_in) next.bytes[s] = 1;
        if (!grow && set.bytes[s] && touch_out) next.bytes[s] = 0;
      }
      return next;
    };
    for (double p : {0.02, 0.4}) {
      for (int rings : {1, 3}) {
        CAPTURE(p);
        CAPTURE(rings);
        const ShellMask start = random_mask<ShellMask>(rng, m.shells.size(), p);
        ShellMask g = start, s = start, gr = start, sr = start;
        mw::select::grow(m, topo, g, rings);
        mw::select::shrink(m, topo, s, rings);
        for (int k = 0; k < rings; ++k) gr = ring(gr, true), sr = ring(sr, false);
        CHECK(g == gr);
        CHECK(s == sr);
      }
    }
  }
}
