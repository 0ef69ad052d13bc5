// Feature regions (core/select/feature_region.h): growth from a clicked shell stops at creases
// (crease angle with the paper's in-line rule), free borders, part borders and non-manifold
// edges; the lazy growth equals a full detect_features pass followed by a flood fill, on
// generated parts and on real decks; the `feature:N` name.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/features/features.h"
#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/select/feature_region.h"
#include "core/topology/topology.h"
#include "tests/features/features_tolerances.h"
#include "tests/relax/test_meshes.h"
#include "tests/support/test_paths.h"

namespace {

using namespace mw;
using features::FeatureParams;
using select::FeatureRegion;

constexpr std::uint8_t kFeatureBits =
    features::kEdgeBoundary | features::kEdgeNonManifold | features::kEdgePartBorder | features::kEdgeCrease;

Model generated(generate::Options o) {
  auto g = generate::generate(o);
  REQUIRE_MESSAGE(g, (g ? "" : g.error().to_string()));
  return std::move(g->model);
}

generate::Options rail_options(double kink_deg) {
  generate::Options o;
  o.preset = generate::Preset::kRail;
  o.rail.kink_deg = kink_deg;
  return o;
}

Vec3 normal_of(const Model& m, std::uint32_t s) { return features::shell_normal(m, m.nodes.x, m.nodes.y, m.nodes.z, s); }

// Shells whose corners all lie at height z (mm).
std::vector<ShellIndex> shells_at_height(const Model& m, double z) {
  std::vector<ShellIndex> out;
  for (std::uint32_t s = 0; s < m.shells.size(); ++s) {
    bool at = true;
    for (std::uint32_t n : m.shells.nodes[s]) at = at && std::abs(m.nodes.z[n] - z) < test::kOnPlaneTol;
    if (at) out.push_back(ShellIndex{s});
  }
  return out;
}

// Every region of the model: grown from the first shell not yet covered, until all are.
std::vector<FeatureRegion> partition(const Model& m, const Topology& t, const FeatureParams& p) {
  std::vector<FeatureRegion> regions;
  std::vector<std::uint8_t> covered(m.shells.size(), 0);
  for (std::uint32_t s = 0; s < m.shells.size(); ++s) {
    if (covered[s] || (m.shells.flags[s] & kShellDeleted)) continue;
    FeatureRegion r = select::feature_region(m, t, ShellIndex{s}, p);
    for (ShellIndex x : r.shells) covered[x.value] = 1;
    regions.push_back(std::move(r));
  }
  return regions;
}

// A flood fill written here, independent of the library's: shells joined across two-shell
// edges for which `stops(e)` is false.
template <class Stops>
std::vector<ShellIndex> flood(const Model& m, const Topology& t, std::uint32_t seed, Stops stops) {
  std::vector<std::uint8_t> seen(m.shells.size(), 0);
  std::vector<std::uint32_t> todo{seed};
  seen[seed] = 1;
  std::vector<ShellIndex> out;
  while (!todo.empty()) {
    const std::uint32_t s = todo.back();
    todo.pop_back();
    out.push_back(ShellIndex{s});
    for (std::uint32_t e : t.shell_edges[s]) {
      if (e == kNoIndex) continue;
      const auto row = t.edge_shells.row(e);
      if (row.size() != 2 || stops(e)) continue;
      const std::uint32_t o = row[0] == s ? row[1] : row[0];
      if (!seen[o]) {
        seen[o] = 1;
        todo.push_back(o);
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Lazy regions equal the brute-force ones (full pass + the library's fill, and the fill above)
// for every region of the model: shells, nodes, border edges and their bits.
void check_lazy_equals_brute_force(const Model& m, const Topology& t, const FeatureParams& p) {
  const features::Features f = features::detect_features(m, t, p);
  const std::vector<FeatureRegion> regions = partition(m, t, p);
  std::size_t shells = 0;
  for (const FeatureRegion& r : regions) {
    REQUIRE(!r.shells.empty());
    const ShellIndex seed = r.shells[r.shells.size() / 2];  // any shell of the region grows it
    const FeatureRegion lazy = select::feature_region(m, t, seed, p);
    const FeatureRegion brute = select::feature_region_from_features(m, t, f, seed);
    CHECK(lazy.shells == r.shells);
    CHECK(lazy.shells == brute.shells);
    CHECK(lazy.nodes == brute.nodes);
    CHECK(lazy.border_edges == brute.border_edges);
    CHECK(lazy.border_bits == brute.border_bits);
    CHECK(lazy.shells == flood(m, t, seed.value, [&](std::uint32_t e) { return (f.edge_bits[e] & kFeatureBits) != 0; }));
    shells += r.shells.size();
  }
  std::size_t live = 0;
  for (std::uint8_t fl : m.shells.flags) live += !(fl & kShellDeleted);
  CHECK(shells == live);  // the regions partition the live shells
}

}  // namespace

TEST_CASE("feature region: the faces of a hat-section rail stop at its bends") {
  const Model m = generated(rail_options(0));
  const Topology t = build_topology(m);
  const std::vector<FeatureRegion> regions = partition(m, t, {});
  // Flange, web, top, web, flange.
  REQUIRE(regions.size() == 5);
  for (const FeatureRegion& r : regions) {
    const Vec3 n0 = normal_of(m, r.shells.front().value);
    for (ShellIndex s : r.shells) CHECK(dot(normal_of(m, s.value), n0) > 1 - test::kCoplanarDotTol);
    for (std::uint8_t b : r.border_bits) CHECK((b & (features::kEdgeBoundary | features::kEdgeCrease)) != 0);
  }
  // The top (z = height, with its holes inside O-grid rings) is one region, rims included.
  const std::vector<ShellIndex> top = shells_at_height(m, generate::RailOptions{}.height);
  REQUIRE(!top.empty());
  const FeatureRegion r = select::feature_region(m, t, top[top.size() / 2], {});
  CHECK(r.shells == top);
  const auto rims = std::count_if(r.border_bits.begin(), r.border_bits.end(),
                                  [](std::uint8_t b) { return (b & features::kEdgeBoundary) != 0; });
  CHECK(rims > 0);
  // Nodes: exactly the corners of the region's shells.
  std::vector<NodeIndex> corners;
  for (ShellIndex s : r.shells)
    for (std::uint32_t n : m.shells.nodes[s.value]) corners.push_back(NodeIndex{n});
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  CHECK(r.nodes == corners);
}

TEST_CASE("feature region: a 20-degree kink is a border at a 15-degree crease angle, not at 25") {
  const Model m = generated(rail_options(20));
  const Topology t = build_topology(m);
  const std::vector<ShellIndex> before_kink = shells_at_height(m, generate::RailOptions{}.height);
  REQUIRE(!before_kink.empty());
  const ShellIndex seed = before_kink.front();
  const FeatureRegion at15 = select::feature_region(m, t, seed, {.crease_angle_deg = 15});
  CHECK(at15.shells == before_kink);
  CHECK(std::any_of(at15.border_bits.begin(), at15.border_bits.end(),
                    [](std::uint8_t b) { return (b & features::kEdgeCrease) != 0; }));
  const FeatureRegion at25 = select::feature_region(m, t, seed, {.crease_angle_deg = 25});
  CHECK(at25.shells.size() > before_kink.size());
  CHECK(std::includes(at25.shells.begin(), at25.shells.end(), before_kink.begin(), before_kink.end()));
  // At 25 degrees the top continues past the kink: the other half rises above the top plane.
  const double height = generate::RailOptions{}.height;
  CHECK(std::any_of(at25.shells.begin(), at25.shells.end(), [&](ShellIndex s) {
    const auto& n = m.shells.nodes[s.value];
    return std::all_of(n.begin(), n.end(), [&](std::uint32_t i) { return m.nodes.z[i] > height + 1; });
  }));
}

TEST_CASE("feature region: noise in the normals does not cut a region (in-line rule)") {
  // Random node offsets along the normals (15% of the shortest edge) make crease candidates all
  // over the rail's flat faces. Grown with the in-line rule, every face keeps exactly its shells
  // of the clean model; a fill that stopped at every candidate would cut some off.
  const generate::Options clean_options = rail_options(30);
  const Model clean = generated(clean_options);
  const Topology t = build_topology(clean);  // noise never changes connectivity
  const std::vector<FeatureRegion> faces = partition(clean, t, {});
  REQUIRE(faces.size() == 8);  // flange, web, top, web, flange with top and flanges kinked
  std::size_t rejected_candidates = 0, cut_without_rule = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    generate::Options o = clean_options;
    o.normal_noise = 0.15;
    o.seed = seed;
    const Model noisy = generated(o);
    const features::Features f = features::detect_features(noisy, t, {});
    for (std::uint8_t b : f.edge_bits)
      rejected_candidates += (b & features::kEdgeCreaseCandidate) && !(b & features::kEdgeCrease);
    for (const FeatureRegion& face : faces) {
      const ShellIndex s = face.shells[face.shells.size() / 2];
      CHECK(select::feature_region(noisy, t, s, {}).shells == face.shells);
      const auto naive = flood(noisy, t, s.value, [&](std::uint32_t e) {
        return (f.edge_bits[e] & (kFeatureBits | features::kEdgeCreaseCandidate)) != 0;
      });
      cut_without_rule += naive.size() < face.shells.size();
    }
  }
  CHECK(rejected_candidates > 100);
  CHECK(cut_without_rule > 0);
}

TEST_CASE("feature region: free borders bound a plate, and a slit is walked around") {
  const Model plate = test::make_plane(10, 6, 1.0);
  const Topology t = build_topology(plate);
  const FeatureRegion all = select::feature_region(plate, t, ShellIndex{0}, {});
  CHECK(all.shells.size() == 60);
  CHECK(all.nodes.size() == 77);
  CHECK(all.border_edges == t.boundary_edges);
  for (std::uint8_t b : all.border_bits) CHECK(b == features::kEdgeBoundary);

  // Cut along x = 5 from y = 0 up to y = rows: the shells right of the cut get their own copies
  // of the cut's nodes (the slit's tip, at y = rows, stays shared unless the cut goes through).
  auto slit = [](int rows) {
    Model m = test::make_plane(10, 6, 1.0);
    const int nx = 10;
    for (int j = 0; j <= rows && j <= 6; ++j) {
      if (j == rows && rows < 6) break;  // the tip
      const std::uint32_t old_node = static_cast<std::uint32_t>(j * (nx + 1) + 5);
      const std::uint32_t copy = m.nodes.add(1000 + j, m.nodes.x[old_node], m.nodes.y[old_node], 0.0);
      for (int row : {j - 1, j}) {
        if (row < 0 || row >= 6) continue;
        auto& q = m.shells.nodes[static_cast<std::size_t>(row * nx + 5)];  // the shell right of x = 5
        for (auto& n : q)
          if (n == old_node) n = copy;
      }
    }
    return m;
  };
  const Model partial = slit(3);
  const Topology tp = build_topology(partial);
  const FeatureRegion around = select::feature_region(partial, tp, ShellIndex{0}, {});
  CHECK(around.shells.size() == 60);
  CHECK(around.border_edges.size() == t.boundary_edges.size() + 6);  // both lips of 3 slit edges

  const Model through = slit(6);
  const Topology tt = build_topology(through);
  const FeatureRegion left = select::feature_region(through, tt, ShellIndex{0}, {});
  CHECK(left.shells.size() == 30);
  for (ShellIndex s : left.shells) CHECK(s.value % 10 < 5);
}

TEST_CASE("feature region: part borders stop the growth unless turned off") {
  Model m = test::make_plane(10, 6, 1.0);
  m.parts.push_back(Part{.label = 2, .title = "right"});
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (s % 10 >= 5) m.shells.part[s] = 1;
  const Topology t = build_topology(m);
  const FeatureRegion left = select::feature_region(m, t, ShellIndex{0}, {.part_borders = true});
  CHECK(left.shells.size() == 30);
  CHECK(std::count(left.border_bits.begin(), left.border_bits.end(), features::kEdgePartBorder) == 6);
  const FeatureRegion all = select::feature_region(m, t, ShellIndex{0}, {.part_borders = false});
  CHECK(all.shells.size() == 60);
  CHECK(std::count(all.border_bits.begin(), all.border_bits.end(), features::kEdgePartBorder) == 0);
}

TEST_CASE("feature region: non-manifold edges stop the growth") {
  // A 6 x 4 plate with a vertical fin standing on the line y = 2: the six edges under the fin
  // have three shells each. Nothing else stops (crease angle 179 degrees, one part).
  Model m = test::make_plane(6, 4, 1.0);
  std::vector<std::uint32_t> top;
  for (int i = 0; i <= 6; ++i) top.push_back(m.nodes.add(500 + i, i, 2.0, 1.0));
  for (int i = 0; i < 6; ++i) {
    const std::uint32_t a = static_cast<std::uint32_t>(2 * 7 + i), b = a + 1;
    m.shells.add(500 + i, 0, {a, b, top[static_cast<std::size_t>(i) + 1], top[static_cast<std::size_t>(i)]},
                 ShellType::kQuad4);
  }
  const Topology t = build_topology(m);
  REQUIRE(t.non_manifold_edges.size() == 6);
  const FeatureParams p{.crease_angle_deg = 179, .part_borders = false};
  const FeatureRegion below = select::feature_region(m, t, ShellIndex{0}, p);
  CHECK(below.shells.size() == 12);  // rows y in [0, 2]
  CHECK(std::count(below.border_bits.begin(), below.border_bits.end(), features::kEdgeNonManifold) == 6);
  const FeatureRegion fin = select::feature_region(m, t, ShellIndex{24}, p);
  CHECK(fin.shells.size() == 6);
  CHECK(fin.shells.front() == ShellIndex{24});
}

TEST_CASE("feature region: lazy growth equals a full feature pass and a flood fill on generated parts") {
  generate::Options sample;  // rail, closing plate and pillar (triangles where the crown narrows)
  generate::Options noisy = rail_options(20);
  noisy.normal_noise = 0.2;  // so noisy that the in-line rule confirms many creases
  for (const Model& m : {generated(sample), generated(noisy)}) {
    const Topology t = build_topology(m);
    for (double angle : {5.0, 15.0, 25.0, 45.0})
      for (bool part_borders : {true, false}) {
        CAPTURE(angle);
        CAPTURE(part_borders);
        check_lazy_equals_brute_force(m, t, {.crease_angle_deg = angle, .part_borders = part_borders});
      }
    check_lazy_equals_brute_force(m, t, {.crease_angle_deg = 15, .in_line_turn_deg = 20});
  }
}

TEST_CASE("feature region: lazy growth equals a full feature pass on real decks") {
  // LS-DYNA decks with non-manifold edges and flipped neighbours, one with triangles; Nastran
  // decks with many parts, triangles and second-order shells.
  for (const char* rel : {"lsdyna/car6_crash.k", "lsdyna/bracket.k", "nastran/dummy_wing_metallic.bdf",
                          "nastran/fuselage.bdf"}) {
    CAPTURE(rel);
    auto deck = io::read_deck(test::model_path(rel));
    REQUIRE_MESSAGE(deck, (deck ? "" : deck.error().to_string()));
    const Model& m = deck->model;
    const Topology t = build_topology(m);
    for (double angle : {15.0, 30.0}) {
      CAPTURE(angle);
      check_lazy_equals_brute_force(m, t, {.crease_angle_deg = angle});
    }
    check_lazy_equals_brute_force(m, t, {.crease_angle_deg = 15, .part_borders = false});
  }
}

TEST_CASE("feature region: a deleted or missing seed gives an empty region") {
  Model m = test::make_plane(3, 3, 1.0);
  m.shells.flags[4] |= kShellDeleted;
  const Topology t = build_topology(m);
  CHECK(select::feature_region(m, t, ShellIndex{4}, {}).shells.empty());
  CHECK(select::feature_region(m, t, ShellIndex{9}, {}).shells.empty());
  CHECK(select::feature_region(m, t, ShellIndex{}, {}).shells.empty());
  // A topology built before a shell was added is stale: nothing is read past the model.
  Model grown = m;
  grown.shells.add(100, 0, {0, 1, 5, 4}, ShellType::kQuad4);
  CHECK(select::feature_region(grown, build_topology(m), ShellIndex{0}, {}).shells.empty());
  const FeatureRegion ring = select::feature_region(m, t, ShellIndex{0}, {});
  CHECK(ring.shells.size() == 8);  // around the hole the deleted shell left
  CHECK(std::count(ring.border_bits.begin(), ring.border_bits.end(), features::kEdgeBoundary) == 12 + 4);
}

TEST_CASE("feature region: the name feature:N is the region of the shell labelled N") {
  CHECK(select::parse_feature_region_name("feature:12") == Label{12});
  CHECK(select::parse_feature_region_name("FEATURE:007") == Label{7});
  CHECK(!select::parse_feature_region_name("feature:"));
  CHECK(!select::parse_feature_region_name("feature:1x"));
  CHECK(!select::parse_feature_region_name("feature:-1"));
  CHECK(!select::parse_feature_region_name("features:1"));
  CHECK(!select::parse_feature_region_name("feature:1234567890123456789"));  // 19 digits

  Model m = test::make_plane(10, 6, 1.0);  // shells labelled 1.. row by row
  m.parts.push_back(Part{.label = 2, .title = "right"});
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (s % 10 >= 5) m.shells.part[s] = 1;
  const Topology t = build_topology(m);
  auto mask = select::feature_region_node_mask(m, t, "feature:10", {});  // shell 10: top right of row 0
  REQUIRE(mask);
  const std::vector<NodeIndex> nodes = select::feature_region_nodes(m, t, ShellIndex{9}, {});
  CHECK(nodes.size() == 6 * 7);  // x in [5, 10], y in [0, 6]
  std::size_t set = 0;
  for (std::size_t i = 0; i < mask->size(); ++i) set += (*mask)[i];
  CHECK(set == nodes.size());
  for (NodeIndex n : nodes) CHECK((*mask)[n.value] == 1);

  auto bad = select::feature_region_node_mask(m, t, "feature:x", {});
  REQUIRE(!bad);
  CHECK(bad.error().code == ErrorCode::kParse);
  auto missing = select::feature_region_node_mask(m, t, "feature:999", {});
  REQUIRE(!missing);
  CHECK(missing.error().code == ErrorCode::kReference);
  CHECK(missing.error().message.find("999") != std::string::npos);

  // As a name resolver: other names are left to other resolvers, feature names resolve.
  auto other = select::resolve_feature_region_name(m, t, "doors", {});
  REQUIRE(other);
  CHECK(!other->has_value());
  auto resolved = select::resolve_feature_region_name(m, t, "feature:10", {});
  REQUIRE(resolved);
  REQUIRE(resolved->has_value());
  CHECK(**resolved == *mask);
  CHECK(!select::resolve_feature_region_name(m, t, "feature:999", {}));
}
