// The hot kernel against its scalar twin, and determinism of relax() on 1 and 2 threads.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "core/features/features.h"
#include "core/relax/relax.h"
#include "core/relax/detail/springs.h"
#include "core/relax/surface.h"
#include "tests/relax/test_meshes.h"
#include "core/topology/topology.h"

namespace {

using namespace mw::features;
using namespace mw::relax;

// A 40 x 40 plate with a bump (curved, so projections matter), triangles in one corner, and
// in-plane noise on every node.
mw::Model noisy_plate() {
  mw::Model m = mw::test::make_plane(40, 40, 2.0);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double dx = m.nodes.x[i] - 40, dy = m.nodes.y[i] - 40;
    m.nodes.z[i] = 10.0 * std::exp(-(dx * dx + dy * dy) / 400.0);
  }
  // Split the first 30 quads into triangles (a mixed mesh exercises both fan kinds).
  const std::size_t quads = m.shells.size();
  for (std::size_t s = 0; s < 30; ++s) {
    auto q = m.shells.nodes[s];
    m.shells.nodes[s] = {q[0], q[1], q[2], q[2]};
    m.shells.type[s] = mw::ShellType::kTria3;
    m.shells.add(static_cast<mw::Label>(quads + s + 1), 0, {q[0], q[2], q[3], q[3]}, mw::ShellType::kTria3);
  }
  mw::test::jitter(m, std::vector<std::uint8_t>(m.nodes.size(), 1), 0.5, {true, true, false});
  return m;
}

// One byte per node: surface and line nodes move.
std::vector<std::uint8_t> movable(const Features& f) {
  std::vector<std::uint8_t> active(f.kind.size());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = f.kind[i] == NodeKind::kSurface || f.kind[i] == NodeKind::kLine;
  return active;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("relax kernel: the parallel SIMD step equals its scalar twin bit for bit") {
  const mw::Model m = noisy_plate();
  const mw::Topology topo = mw::build_topology(m);
  const Features f = detect_features(m, topo, {});
  std::vector<std::uint8_t> active = movable(f);
  const OriginalSurface os = fit_original_surface(m, topo, f);
  const SpringSystem sys = build_spring_system(m, topo, f.kind, active);
  REQUIRE(sys.size() > 1000);
  // Per row slot: input rest lengths near the spring lengths and blend weights, as relax()
  // fills them for graded meshes (the plain buffers leave that path of rest_lengths unused).
  std::vector<float> rest0(sys.nbr.size()), spring_weight(sys.nbr.size()), paper_weight(sys.size(), 1.0f);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::size_t s = 0; s < rest0.size(); ++s) {
    rest0[s] = 0.5f + u(rng);
    spring_weight[s] = u(rng) < 0.3f ? 1.0f : u(rng);  // some nodes keep the all-paper fast path
  }
  for (std::uint32_t k = 0; k < sys.size(); ++k)
    for (std::uint32_t s = sys.row_begin[k]; s < sys.row_begin[k + 1]; ++s) paper_weight[k] = std::min(paper_weight[k], spring_weight[s]);
  // Variants: 0-3 directional rest lengths (non-uniform nodes take the per-node force code),
  // plain or blended, dynamic or static; 4-7 uniform nodes (the paper's average, or
  // directional at paper weight 1), which the plain sweep computes eight lanes at a time,
  // with and without a move cap (a tight one sends most lanes back to node_move); 8 one blend
  // weight per node and no per-slot weights (what relax() leaves when they would all agree).
  for (int variant = 0; variant < 9; ++variant) {
    CAPTURE(variant);
    const bool blended = variant == 2 || variant == 3, dynamic = variant % 2 == 0 || variant >= 4;
    Buffers a = make_buffers(m, sys), b = make_buffers(m, sys);
    StepParams p{.dynamic = dynamic};
    if (variant >= 4 && variant <= 6) p.rest_length = RestLength::kAverage;
    for (Buffers* buf : {&a, &b}) {
      if (blended) {
        buf->rest0 = rest0;
        buf->spring_weight = spring_weight;
        buf->paper_weight = paper_weight;
      }
      if (variant == 5 || variant == 6) buf->cap.assign(sys.size(), variant == 5 ? 0.3f : 0.05f);
      if (variant == 7) buf->paper_weight.assign(sys.size(), 1.0f);
      if (variant == 8) {
        buf->paper_weight.assign(sys.size(), 0.5f);
        buf->rest0 = rest0;
      }
    }
    if (blended || variant == 8) p.anchor = 0.5;
    for (int it = 0; it < 25; ++it) {
      const StepTotals ta = spring_step(sys, os, a, p);
      const StepTotals tb = spring_step_scalar(sys, os, b, p);
      commit(sys, a);
      commit(sys, b);
      CHECK(ta.max_move == tb.max_move);
      CHECK(ta.prevented == tb.prevented);
      CHECK(ta.full_checks == tb.full_checks);
      CHECK(ta.updates == tb.updates);
    }
    CHECK(same_bits(a.x, b.x));
    CHECK(same_bits(a.y, b.y));
    CHECK(same_bits(a.z, b.z));
    CHECK(a.host == b.host);
    CHECK(std::memcmp(a.step.data(), b.step.data(), a.step.size() * sizeof(float)) == 0);
    CHECK(std::memcmp(a.guard.data(), b.guard.data(), a.guard.size() * sizeof(Guard)) == 0);
    CHECK_FALSE(same_bits(a.x, make_buffers(m, sys).x));  // the nodes did move
  }
}

TEST_CASE("relax: the result is identical on 1 and 2 threads") {
  const mw::Model m = noisy_plate();
  const mw::Topology topo = mw::build_topology(m);
  for (int variant = 0; variant < 3; ++variant) {
    CAPTURE(variant);  // full, full with resting nodes, hierarchical
    const RelaxParams params{.method = variant == 2 ? Method::kHierarchical : Method::kFull,
                             .max_iterations = 200,
                             .rest_fraction = variant == 1 ? 0.25 : 0.0};
    auto run = [&](int threads) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      return relax(m, topo, params);
    };
    auto one = run(1), two = run(2);
    REQUIRE(one.ok());
    REQUIRE(two.ok());
    CHECK(one->nodes == two->nodes);
    CHECK(same_bits(one->x, two->x));
    CHECK(same_bits(one->y, two->y));
    CHECK(same_bits(one->z, two->z));
    CHECK(one->stats.iterations == two->stats.iterations);
    CHECK(one->stats.inversions_prevented == two->stats.inversions_prevented);
  }
}

TEST_CASE("relax kernel: the rows by blocks of eight lanes match the CSR rows") {
  // The plate's rows differ in length (borders, corners, the triangles), so blocks get padded
  // slots; its node count is not a multiple of eight, so the last block has padding lanes.
  const mw::Model m = noisy_plate();
  const mw::Topology topo = mw::build_topology(m);
  const Features f = detect_features(m, topo, {});
  std::vector<std::uint8_t> active = movable(f);
  SpringSystem sys = build_spring_system(m, topo, f.kind, active);
  if (sys.size() % kBlockLanes == 0) {  // one node fewer
    active[sys.node.back()] = 0;
    sys = build_spring_system(m, topo, f.kind, active);
  }
  REQUIRE(sys.size() % kBlockLanes != 0);
  const std::size_t n = sys.size();
  REQUIRE(sys.blocks() == (n + kBlockLanes - 1) / kBlockLanes);
  REQUIRE(sys.lane_node.size() == sys.blocks() * kBlockLanes);
  bool padded_slots = false;
  for (std::size_t g = 0; g < sys.blocks(); ++g) {
    const std::uint32_t slots = (sys.block_begin[g + 1] - sys.block_begin[g]) / kBlockLanes;
    std::uint32_t longest = 0;
    for (std::uint32_t t = 0; t < kBlockLanes; ++t) {
      const std::size_t k = g * kBlockLanes + t;
      const std::uint32_t self = sys.lane_node[k];
      if (k >= n) {  // a padding lane: no springs, every slot its own node
        CHECK(sys.lane_springs[k] == 1.0f);
        CHECK(sys.lane_edges[k] == 0.0f);
        for (std::uint32_t j = 0; j < slots; ++j) CHECK(sys.block_nbr[sys.block_begin[g] + j * kBlockLanes + t] == self);
        continue;
      }
      const std::uint32_t r0 = sys.row_begin[k], cnt = sys.row_begin[k + 1] - r0;
      longest = std::max(longest, cnt);
      CHECK(self == sys.node[k]);
      CHECK(sys.lane_springs[k] == static_cast<float>(cnt));
      CHECK(sys.lane_edges[k] == static_cast<float>(sys.edge_count[k]));
      for (std::uint32_t j = 0; j < slots; ++j) {
        const std::uint32_t q = sys.block_nbr[sys.block_begin[g] + j * kBlockLanes + t];
        if (j < cnt) {
          CHECK(q == sys.nbr[r0 + j]);
        } else {
          CHECK(q == self);  // zero offset: no length, no force
          padded_slots = true;
        }
      }
    }
    CHECK(slots == longest);
  }
  CHECK(padded_slots);
}
