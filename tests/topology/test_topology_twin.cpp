// The fast topology builder against its scalar twin (topology_reference.h), on random and
// structured meshes, with TBB limited to one thread and with every thread TBB offers.
#include <doctest/doctest.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <random>

#include "core/topology/topology.h"
#include "core/topology/detail/build_helpers.h"
#include "core/topology/topology_reference.h"
#include "tests/topology/mesh_builders.h"

using namespace mw;

namespace {

void check_same(const Topology& a, const Topology& b) {
  CHECK(a.built_from_version == b.built_from_version);
  CHECK(a.node_shells.begin == b.node_shells.begin);
  CHECK(a.node_shells.items == b.node_shells.items);
  CHECK(a.node_edge_neighbours.begin == b.node_edge_neighbours.begin);
  CHECK(a.node_edge_neighbours.items == b.node_edge_neighbours.items);
  CHECK(a.node_diagonal_neighbours.begin == b.node_diagonal_neighbours.begin);
  CHECK(a.node_diagonal_neighbours.items == b.node_diagonal_neighbours.items);
  CHECK(a.edge_nodes == b.edge_nodes);
  CHECK(a.edge_shells.begin == b.edge_shells.begin);
  CHECK(a.edge_shells.items == b.edge_shells.items);
  CHECK(a.shell_edges == b.shell_edges);
  CHECK(a.boundary_edges == b.boundary_edges);
  CHECK(a.non_manifold_edges == b.non_manifold_edges);
  CHECK(a.inconsistent_edges == b.inconsistent_edges);
}

// Builds with one thread and with all threads; both must equal the twin.
void check_against_twin(const Model& m) {
  const Topology reference = build_topology_reference(m);
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    check_same(build_topology(m), reference);
  }
  check_same(build_topology(m), reference);
}

// Shells with random corners over few nodes: many repeats, non-manifold edges, folds.
Model random_soup(std::uint32_t nodes, std::uint32_t shells, std::mt19937& rng) {
  Model m;
  for (std::uint32_t i = 0; i < nodes; ++i) mw::test::add_node(m, i, 0);
  std::uniform_int_distribution<std::uint32_t> node(0, nodes - 1);
  std::uniform_int_distribution<int> kind(0, 9);
  for (std::uint32_t e = 0; e < shells; ++e) {
    const int k = kind(rng);
    const std::uint32_t a = node(rng), b = node(rng), c = node(rng), d = node(rng);
    const std::uint32_t s = k < 3 ? mw::test::add_tria(m, a, b, c) : mw::test::add_quad(m, a, b, c, d);
    if (k == 9) m.shells.flags[s] |= kShellDeleted;
  }
  return m;
}

// A grid with flipped, deleted, split and collapsed elements and duplicated (stacked) quads.
Model perturbed_grid(std::uint32_t nx, std::uint32_t ny, std::mt19937& rng) {
  Model m = mw::test::grid_model(nx, ny);
  std::uniform_int_distribution<int> pick(0, 99);
  const std::size_t count = m.shells.size();
  for (std::size_t e = 0; e < count; ++e) {
    // A copy: adding shells below may move the array.
    std::array<std::uint32_t, 4> n = m.shells.nodes[e];
    const int p = pick(rng);
    if (p < 3) {
      std::reverse(n.begin(), n.end());
    } else if (p < 5) {
      m.shells.flags[e] |= kShellDeleted;
    } else if (p < 7) {  // split into two triangles
      mw::test::add_tria(m, n[0], n[2], n[3]);
      n[3] = n[2];
    } else if (p < 8) {  // collapsed edge
      n[1] = n[0];
    } else if (p < 9) {  // stacked duplicate: three or four shells on its edges
      mw::test::add_quad(m, n[0], n[1], n[2], n[3]);
    }
    m.shells.nodes[e] = n;
  }
  return m;
}

// Connected components of the graph on `node_count` nodes given by `links`, counting only
// nodes that some link touches: a plain breadth-first search.
std::size_t count_components_bfs(std::size_t node_count,
                                 const std::vector<std::pair<std::uint32_t, std::uint32_t>>& links) {
  std::vector<std::vector<std::uint32_t>> adj(node_count);
  std::vector<char> touched(node_count, 0), seen(node_count, 0);
  for (const auto& [a, b] : links) {
    adj[a].push_back(b);
    adj[b].push_back(a);
    touched[a] = touched[b] = 1;
  }
  std::size_t count = 0;
  for (std::uint32_t start = 0; start < node_count; ++start) {
    if (!touched[start] || seen[start]) continue;
    ++count;
    std::vector<std::uint32_t> queue{start};
    seen[start] = 1;
    while (!queue.empty()) {
      const std::uint32_t n = queue.back();
      queue.pop_back();
      for (const std::uint32_t m : adj[n]) {
        if (seen[m]) continue;
        seen[m] = 1;
        queue.push_back(m);
      }
    }
  }
  return count;
}

}  // namespace

TEST_CASE("Short-row sort (sorting networks) agrees with std::sort for every length up to 40") {
  std::mt19937 rng(31);
  for (std::size_t n = 0; n <= 40; ++n) {
    for (int round = 0; round < 50; ++round) {
      // Few distinct values, so repeats are common; room for the networks' padding.
      std::uniform_int_distribution<std::uint64_t> value(0, round % 2 ? 5 : ~std::uint64_t{0});
      std::vector<std::uint64_t> keys(n + 16);
      for (std::uint64_t& k : keys) k = value(rng);
      std::vector<std::uint32_t> small(keys.begin(), keys.end());
      std::vector<std::uint64_t> want(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(n));
      std::vector<std::uint32_t> want_small(small.begin(), small.begin() + static_cast<std::ptrdiff_t>(n));
      std::sort(want.begin(), want.end());
      std::sort(want_small.begin(), want_small.end());
      mw::detail::sort_small(keys.data(), n);
      mw::detail::sort_small(small.data(), n);
      CAPTURE(n);
      CHECK(std::equal(want.begin(), want.end(), keys.begin()));
      CHECK(std::equal(want_small.begin(), want_small.end(), small.begin()));
    }
  }
}

TEST_CASE("Branch-free membership test agrees with std::binary_search on padded rows") {
  std::mt19937 rng(77);
  std::uniform_int_distribution<std::uint32_t> value(0, 20);
  for (std::size_t n = 0; n <= 16; ++n) {
    for (int round = 0; round < 200; ++round) {
      std::vector<std::uint32_t> row(16, kNoIndex);
      for (std::size_t i = 0; i < n; ++i) row[i] = value(rng);
      std::sort(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(n));
      for (std::uint32_t d = 0; d <= 21; ++d) {
        const bool want = std::binary_search(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(n), d);
        CAPTURE(n);
        CAPTURE(d);
        if (n <= 8) CHECK(mw::detail::contains_sorted<8>(row.data(), d) == want);
        CHECK(mw::detail::contains_sorted<16>(row.data(), d) == want);
      }
    }
  }
}

TEST_CASE("Pieces and boundary loops agree with a breadth-first search") {
  std::mt19937 rng(4242);
  for (int round = 0; round < 6; ++round) {
    const Model m = round % 2 ? random_soup(200, 60, rng) : perturbed_grid(30, 20, rng);
    const Topology t = build_topology(m);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> shell_links, boundary_links;
    for (std::size_t e = 0; e < m.shells.size(); ++e) {
      if (m.shells.flags[e] & kShellDeleted) continue;
      const auto& n = m.shells.nodes[e];
      for (std::size_t k = 0; k < 4; ++k) shell_links.emplace_back(n[0], n[k]);
    }
    for (const std::uint32_t e : t.boundary_edges)
      boundary_links.emplace_back(t.edge_nodes[e][0], t.edge_nodes[e][1]);
    CHECK(count_shell_components(m, t) == count_components_bfs(m.nodes.size(), shell_links));
    CHECK(count_boundary_loops(t, m.nodes.size()) == count_components_bfs(m.nodes.size(), boundary_links));
  }
}

TEST_CASE("Fast builder equals its scalar twin on random shell soups") {
  std::mt19937 rng(12345);
  // Few nodes for many shells: repeated corners, folds and edges with many shells; the last
  // has rows of about 70 shells, beyond the sorting networks' sizes.
  for (const std::pair<std::uint32_t, std::uint32_t>& size :
       {std::pair{4u, 6u}, std::pair{12u, 40u}, std::pair{60u, 300u}, std::pair{3000u, 50000u}}) {
    CAPTURE(size.first);
    CAPTURE(size.second);
    check_against_twin(random_soup(size.first, size.second, rng));
  }
}

TEST_CASE("Fast builder equals its scalar twin on clean and perturbed grids") {
  std::mt19937 rng(777);
  check_against_twin(mw::test::grid_model(1, 1));
  check_against_twin(mw::test::grid_model(37, 11));
  check_against_twin(perturbed_grid(20, 30, rng));
  // Large enough for many TBB tasks per pass, so concurrent scatters really interleave.
  check_against_twin(perturbed_grid(400, 300, rng));
}

TEST_CASE("Rebuilding into a used Topology gives the fresh result") {
  std::mt19937 rng(5);
  const Model big = perturbed_grid(60, 50, rng), small = random_soup(40, 120, rng);
  for (const Model* first : {&big, &small}) {
    const Model& second = first == &big ? small : big;
    Topology t = build_topology(*first);
    rebuild_topology(second, t);
    check_same(t, build_topology(second));
  }
}

TEST_CASE("Builds with different thread counts are identical") {
  std::mt19937 rng(99);
  const Model m = perturbed_grid(500, 400, rng);
  Topology serial;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = build_topology(m);
  }
  CAPTURE(tbb::info::default_concurrency());
  for (int run = 0; run < 3; ++run) check_same(build_topology(m), serial);
}
