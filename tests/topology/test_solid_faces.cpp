// Display geometry of the non-shell elements (core/topology/solid_faces.h): the kind -> class
// table for every format, boundary faces of solids (shared faces dropped, degenerate LS-DYNA
// hexahedra), lines and points, on tiny generated models and on the real decks; and that the
// shell metrics of a mixed deck do not see the solids.
#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <set>

#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/topology/solid_faces.h"
#include "core/topology/topology.h"
#include "tests/support/test_paths.h"

using namespace mw;

namespace {

// A block of nx * ny * nz unit hexahedra of kind `kind` (node order bottom 0-1-2-3, top 4-7).
Model hexa_block(int nx, int ny, int nz, const char* kind = "ELEMENT_SOLID") {
  Model m;
  auto id = [&](int i, int j, int k) { return std::uint32_t((k * (ny + 1) + j) * (nx + 1) + i); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.nodes.add(Label(id(i, j, k) + 1), i, j, k);
  const std::uint16_t kind_idx = m.others.kind_index(kind);
  Label label = 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::uint32_t n[8] = {id(i, j, k),         id(i + 1, j, k),         id(i + 1, j + 1, k),
                                    id(i, j + 1, k),     id(i, j, k + 1),         id(i + 1, j, k + 1),
                                    id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        m.others.add(label++, kind_idx, 0, n);
      }
  return m;
}

std::size_t triangles(const OtherGeometry& g) {
  return std::size_t(std::count_if(g.face_nodes.begin(), g.face_nodes.end(), [](const auto& f) { return f[3] == f[2]; }));
}

}  // namespace

TEST_CASE("a 2x2x2 block of hexahedra has 24 boundary quads, all on the block's surface") {
  const Model m = hexa_block(2, 2, 2);
  const OtherGeometry g = extract_other_geometry(m);
  CHECK(g.solids == 8);
  CHECK(g.solid_faces == 48);
  REQUIRE(g.face_nodes.size() == 24);
  CHECK(triangles(g) == 0);
  std::set<std::array<std::uint32_t, 4>> unique;
  for (std::size_t f = 0; f < g.face_nodes.size(); ++f) {
    const auto& q = g.face_nodes[f];
    // Every corner of a boundary face has a coordinate on the block's outside (0 or 2) in
    // common with the others: the face lies in one of the six outer planes.
    bool on_plane = false;
    for (int axis = 0; axis < 3; ++axis) {
      const std::vector<double>& c = axis == 0 ? m.nodes.x : axis == 1 ? m.nodes.y : m.nodes.z;
      const double v = c[q[0]];
      on_plane = on_plane || ((v == 0 || v == 2) && c[q[1]] == v && c[q[2]] == v && c[q[3]] == v);
    }
    CHECK(on_plane);
    CHECK(g.face_part[f] == 0);
    auto key = q;
    std::sort(key.begin(), key.end());
    unique.insert(key);
  }
  CHECK(unique.size() == 24);
}

TEST_CASE("two tetrahedra sharing a face show six triangles") {
  Model m;
  m.nodes.add(1, 0, 0, 0);
  m.nodes.add(2, 1, 0, 0);
  m.nodes.add(3, 0, 1, 0);
  m.nodes.add(4, 0, 0, 1);
  m.nodes.add(5, 0, 0, -1);
  const std::uint16_t tet = m.others.kind_index("CTETRA");
  const std::uint32_t a[4] = {0, 1, 2, 3}, b[10] = {0, 2, 1, 4, 0, 0, 0, 0, 0, 0};  // 10-node: corners first
  m.others.add(1, tet, kNoIndex, a);
  m.others.add(2, tet, kNoIndex, std::span<const std::uint32_t>(b, 4));
  const OtherGeometry g = extract_other_geometry(m);
  CHECK(g.solids == 2);
  CHECK(g.solid_faces == 8);
  CHECK(g.face_nodes.size() == 6);
  CHECK(triangles(g) == 6);
  for (const auto& f : g.face_nodes) {  // the shared face 0-1-2 is interior
    std::array<std::uint32_t, 3> k{f[0], f[1], f[2]};
    std::sort(k.begin(), k.end());
    CHECK(k != std::array<std::uint32_t, 3>{0, 1, 2});
  }
  CHECK(g.face_part[0] == kNoIndex);
}

TEST_CASE("degenerate LS-DYNA hexahedra are tetrahedra and pentahedra; their faces match true neighbours") {
  SUBCASE("N1 N2 N3 N4 N4 N4 N4 N4 is a tetrahedron") {
    Model m;
    for (int i = 0; i < 4; ++i) m.nodes.add(i + 1, i == 1, i == 2, i == 3);
    const std::uint32_t n[8] = {0, 1, 2, 3, 3, 3, 3, 3};
    m.others.add(1, m.others.kind_index("ELEMENT_SOLID"), 0, n);
    const OtherGeometry g = extract_other_geometry(m);
    CHECK(g.face_nodes.size() == 4);
    CHECK(triangles(g) == 4);
    std::set<std::array<std::uint32_t, 3>> keys;
    for (const auto& f : g.face_nodes) {
      std::array<std::uint32_t, 3> k{f[0], f[1], f[2]};
      std::sort(k.begin(), k.end());
      keys.insert(k);
    }
    CHECK(keys == std::set<std::array<std::uint32_t, 3>>{{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}});
  }
  SUBCASE("N1 N2 N3 N4 N5 N5 N6 N6 is a pentahedron; glued to a hexahedron its shared quad is interior") {
    Model m = hexa_block(1, 1, 1);  // nodes 0..7, hexa on x in [0, 1]
    // Wedge on x in [1, 2]: bottom N1-N4 is the hexa's face x = 1 (nodes 1 5 7 3), its top
    // collapses to the edge a-b at x = 2, z = 0.
    const std::uint32_t a = m.nodes.add(9, 2, 0, 0), b = m.nodes.add(10, 2, 1, 0);
    const std::uint32_t penta[8] = {1, 5, 7, 3, a, a, b, b};
    m.others.add(2, m.others.kind_index("ELEMENT_SOLID"), 0, penta);
    const OtherGeometry g = extract_other_geometry(m);
    CHECK(g.solids == 2);
    CHECK(g.solid_faces == 6 + 5);
    CHECK(g.face_nodes.size() == 5 + 4);  // each loses the shared quad
    CHECK(triangles(g) == 2);
  }
  SUBCASE("a hexahedron kind with four nodes (Radioss BRICK, blank nodes 5-8) is a tetrahedron") {
    Model m;
    for (int i = 0; i < 4; ++i) m.nodes.add(i + 1, i == 1, i == 2, i == 3);
    const std::uint32_t n[4] = {0, 1, 2, 3};
    m.others.add(1, m.others.kind_index("BRICK"), 0, n);
    const OtherGeometry g = extract_other_geometry(m);
    CHECK(g.face_nodes.size() == 4);
    CHECK(triangles(g) == 4);
  }
  SUBCASE("LS-DYNA's 10-node tetrahedron (two-card *ELEMENT_SOLID) shows its four corner faces") {
    Model m;
    for (int i = 0; i < 10; ++i) m.nodes.add(i + 1, i, i * i, i == 3);
    const std::uint32_t n[10] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};  // corners, then mid-side nodes
    m.others.add(1, m.others.kind_index("ELEMENT_SOLID"), 0, n);
    const OtherGeometry g = extract_other_geometry(m);
    REQUIRE(g.face_nodes.size() == 4);
    for (const auto& f : g.face_nodes)
      for (std::uint32_t v : f) CHECK(v < 4);
  }
  SUBCASE("a solid with fewer than four distinct corners is not drawn") {
    Model m;
    for (int i = 0; i < 3; ++i) m.nodes.add(i + 1, i, 0, 0);
    const std::uint32_t n[8] = {0, 1, 2, 2, 2, 2, 2, 2};
    m.others.add(1, m.others.kind_index("ELEMENT_SOLID"), 0, n);
    const OtherGeometry g = extract_other_geometry(m);
    CHECK(g.face_nodes.empty());
    CHECK(g.solids == 0);
    CHECK(g.not_drawn == 1);
  }
}

TEST_CASE("beams, springs and masses become segments and points; rigid links are skipped") {
  Model m;
  for (int i = 0; i < 4; ++i) m.nodes.add(i + 1, i, 0, 0);
  const std::uint32_t beam[3] = {0, 1, 3};  // N3 orients the section
  const std::uint32_t b32[3] = {1, 2, 3};   // end, middle, end
  const std::uint32_t one[1] = {2};
  const std::uint32_t rbe[3] = {0, 1, 2};
  m.others.add(1, m.others.kind_index("ELEMENT_BEAM"), 5, beam);
  m.others.add(2, m.others.kind_index("B32"), kNoIndex, b32);
  m.others.add(3, m.others.kind_index("CONM2"), kNoIndex, one);
  m.others.add(4, m.others.kind_index("CELAS1"), kNoIndex, one);  // grounded spring
  m.others.add(5, m.others.kind_index("RBE2"), kNoIndex, rbe);
  m.others.add(6, m.others.kind_index("CPS4"), kNoIndex, rbe);
  m.others.add(7, m.others.kind_index("NO_SUCH_ELEMENT"), kNoIndex, rbe);
  const OtherGeometry g = extract_other_geometry(m);
  REQUIRE(g.line_nodes.size() == 3);
  CHECK(g.line_nodes[0] == std::array<std::uint32_t, 2>{0, 1});
  CHECK(g.line_part[0] == 5);
  CHECK(g.line_nodes[1] == std::array<std::uint32_t, 2>{1, 2});
  CHECK(g.line_nodes[2] == std::array<std::uint32_t, 2>{2, 3});
  CHECK(g.line_element[2] == 1);
  CHECK(g.lines == 2);
  REQUIRE(g.point_node.size() == 2);
  CHECK(g.point_node[0] == 2);
  CHECK(g.point_element[1] == 3);
  CHECK(g.points == 2);
  CHECK(g.rigid == 1);
  CHECK(g.not_drawn == 2);
  CHECK(g.face_nodes.empty());
}

TEST_CASE("the kind table classifies the element kinds of all four formats") {
  // LS-DYNA
  CHECK(classify_other_kind("ELEMENT_SOLID") == OtherClass::kSolidHexa);
  CHECK(classify_other_kind("ELEMENT_TSHELL") == OtherClass::kSolidHexa);
  CHECK(classify_other_kind("ELEMENT_BEAM") == OtherClass::kLine);
  CHECK(classify_other_kind("ELEMENT_DISCRETE") == OtherClass::kLine);
  CHECK(classify_other_kind("ELEMENT_SEATBELT") == OtherClass::kLine);
  CHECK(classify_other_kind("ELEMENT_MASS") == OtherClass::kPoint);
  CHECK(classify_other_kind("ELEMENT_SPH") == OtherClass::kPoint);
  // Radioss
  CHECK(classify_other_kind("BRICK") == OtherClass::kSolidHexa);
  CHECK(classify_other_kind("TETRA10") == OtherClass::kSolidTetra);
  CHECK(classify_other_kind("PENTA6") == OtherClass::kSolidPenta);
  CHECK(classify_other_kind("SPRING") == OtherClass::kLine);
  CHECK(classify_other_kind("TRUSS") == OtherClass::kLine);
  CHECK(classify_other_kind("RBODY") == OtherClass::kRigid);
  // Nastran
  CHECK(classify_other_kind("CHEXA") == OtherClass::kSolidHexa);
  CHECK(classify_other_kind("CPYRAM") == OtherClass::kSolidPyramid);
  CHECK(classify_other_kind("CBAR") == OtherClass::kLine);
  CHECK(classify_other_kind("CELAS2") == OtherClass::kLine);
  CHECK(classify_other_kind("CONM2") == OtherClass::kPoint);
  CHECK(classify_other_kind("RBE2") == OtherClass::kRigid);
  CHECK(classify_other_kind("RBE3") == OtherClass::kRigid);
  // Abaqus (type names are case-insensitive there)
  CHECK(classify_other_kind("C3D8R") == OtherClass::kSolidHexa);
  CHECK(classify_other_kind("c3d10m") == OtherClass::kSolidTetra);
  CHECK(classify_other_kind("C3D6") == OtherClass::kSolidPenta);
  CHECK(classify_other_kind("B32") == OtherClass::kLineQuadratic);
  CHECK(classify_other_kind("SPRINGA") == OtherClass::kLine);
  CHECK(classify_other_kind("MASS") == OtherClass::kPoint);
  CHECK(classify_other_kind("R3D4") == OtherClass::kRigid);
  CHECK(classify_other_kind("CPS4") == OtherClass::kPlanar);
  CHECK(classify_other_kind("ELEMENT_UNHEARD_OF") == OtherClass::kUnknown);
}

TEST_CASE("every element kind in the real decks is classified, and solids, lines and points come out") {
  struct Expect {
    const char* deck;
    std::size_t solids, lines, points, rigid;
  };
  // Counts from `meshwright info` (other elements by kind) of each deck.
  const Expect decks[] = {
      {"radioss/Hybrid_III_05TH_0000.rad", 2001, 84 + 38, 0, 27},  // BRICK, TRUSS + SPRING, RBODY
      {"lsdyna/EXP_SC_JOINT_SCREW.key", 336, 0, 0, 0},             // ELEMENT_SOLID
      {"lsdyna/belted_dummy.k", 0, 108, 0, 0},                     // ELEMENT_DISCRETE
      {"nastran/W1000BOstat.dat", 0, 12 + 1 + 508, 5, 15},         // CBAR CONROD CELAS2, CONM2, RBE2/3
      {"abaqus/edgeload.inp", 0, 8, 0, 0},                         // SPRINGA
  };
  for (const Expect& e : decks) {
    INFO(e.deck);
    auto deck = io::read_deck(test::model_path(e.deck));
    REQUIRE_MESSAGE(deck.ok(), (deck.ok() ? "" : deck.error().to_string()));
    const Model& m = deck->model;
    for (const std::string& k : m.others.kind_names) {
      INFO(k);
      CHECK(classify_other_kind(k) != OtherClass::kUnknown);
    }
    const OtherGeometry g = extract_other_geometry(m);
    // A grounded spring (one grid) counts as a point, so lines + points is what is firm.
    CHECK(g.solids == e.solids);
    CHECK(g.lines + g.points == e.lines + e.points);
    CHECK(g.rigid == e.rigid);
    CHECK(g.not_drawn == 0);
    CHECK(g.face_nodes.size() <= g.solid_faces);
    if (e.solids > 0) {
      // A connected solid mesh shows a fraction of its faces: at least one, never all.
      CHECK(!g.face_nodes.empty());
      CHECK(g.face_nodes.size() < g.solid_faces);
    }
    for (std::size_t f = 0; f < g.face_nodes.size(); ++f) {
      for (std::uint32_t n : g.face_nodes[f]) REQUIRE(n < m.nodes.size());
      const std::uint32_t p = g.face_part[f];
      CHECK((p == kNoIndex || p < m.parts.size()));
    }
    for (const auto& l : g.line_nodes) CHECK((l[0] < m.nodes.size() && l[1] < m.nodes.size() && l[0] != l[1]));
  }
}

TEST_CASE("the shell metrics of a mixed deck do not see its solids, beams and springs") {
  auto deck = io::read_deck(test::model_path("radioss/Hybrid_III_05TH_0000.rad"));
  REQUIRE(deck.ok());
  const Model& mixed = deck->model;
  REQUIRE(mixed.others.size() > 2000);
  Model shells_only = mixed;
  shells_only.others = OtherElements{};
  const quality::Criteria criteria = quality::crash_preset();
  quality::QualityEvaluator a, b;
  a.evaluate(mixed, build_topology(mixed), criteria);
  b.evaluate(shells_only, build_topology(shells_only), criteria);
  REQUIRE(a.status().size() == mixed.shells.size());
  REQUIRE(b.status().size() == mixed.shells.size());
  CHECK(a.total().shells == b.total().shells);
  CHECK(a.total().failed == b.total().failed);
  CHECK(a.total().warned == b.total().warned);
  CHECK(std::equal(a.failed().begin(), a.failed().end(), b.failed().begin()));
  CHECK(std::equal(a.warned().begin(), a.warned().end(), b.warned().begin()));
  // Extracting the display geometry leaves the model as it was.
  const Versions before = mixed.versions();
  (void)extract_other_geometry(mixed);
  CHECK(mixed.versions().topology == before.topology);
  CHECK(mixed.versions().positions == before.positions);
}
