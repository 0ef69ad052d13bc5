// Rigid parts and bodies beyond LS-DYNA's *MAT_RIGID: Radioss /RBODY node groups (/GRNOD/NODE,
// /PART, /GRNOD), Radioss rigid materials, and what relax and the editor lock by default.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "core/io/deck_io.h"
#include "core/model/rigid.h"
#include "tests/cli/cli_runner.h"
#include "tests/io/radioss/radioss_test_support.h"
#include "tests/support/test_paths.h"

using namespace mw;
using io::Deck;
namespace fs = std::filesystem;
using mw::test::CliRun;
using mw::test::model_path;
using mw::test::run_cli;
using mw::test::shell_quote;

namespace {

Deck load(const std::string& rel) {
  Result<io::Deck> d = io::read_deck(model_path(rel));
  REQUIRE_MESSAGE(d, rel);
  return std::move(*d);
}

std::size_t count(const std::vector<std::uint8_t>& v) { return static_cast<std::size_t>(std::count(v.begin(), v.end(), 1)); }

}  // namespace

TEST_CASE("Radioss /RBODY: the secondary nodes of its node group are a rigid body") {
  const Deck d = load("radioss/Hybrid_III_05TH_0000.rad");
  const RigidBodies& rb = d.model.rigid_bodies;
  CHECK(rb.size() == 27);
  // /RBODY/15000000 names /GRNOD/GRNOD/15000062; /RBODY/15000001 /GRNOD/NODE/15000004.
  CHECK(rb.name[0].find("/RBODY 15000000") == 0);
  CHECK(rb.name[0].find("H305_RBODY_RG_NECK_SUP") != std::string::npos);
  for (std::size_t b = 0; b < rb.size(); ++b) {
    CAPTURE(rb.name[b]);
    CHECK(rb.node_begin[b + 1] > rb.node_begin[b]);
  }
}

TEST_CASE("Radioss parts wholly inside a rigid body are rigid parts, named with the body") {
  const Deck d = load("radioss/Hybrid_III_05TH_0000.rad");
  const std::vector<std::string> reasons = rigid_reasons(d.model);
  const std::vector<std::uint8_t> parts = rigid_parts(d.model);
  REQUIRE(reasons.size() == d.model.parts.size());
  std::size_t rigid_with_shells = 0;
  for (std::uint32_t p = 0; p < parts.size(); ++p) {
    CHECK(parts[p] == !reasons[p].empty());
    CHECK(reasons[p] == rigid_reason(d.model, p));
    if (parts[p]) ++rigid_with_shells;
  }
  CHECK(rigid_with_shells > 0);
  const std::uint32_t skull = d.model.find_part(15000000);  // H305_PART_HEAD_SKULL_RGBD
  REQUIRE(skull != kNoIndex);
  CHECK(parts[skull] == 1);
  CHECK(reasons[skull].find("in rigid body /RBODY") == 0);
  // Every node of every body is locked, plus the shells of the rigid parts.
  const std::vector<std::uint8_t> nodes = rigid_nodes(d.model, parts);
  for (std::uint32_t n : d.model.rigid_bodies.nodes) CHECK(nodes[n] == 1);
  std::size_t locked = 0;
  const std::vector<std::uint8_t> movable = nodes_outside_rigid(d.model, &locked);
  CHECK(locked == count(nodes));
  CHECK(locked > 0);
  for (std::size_t i = 0; i < movable.size(); ++i) CHECK(movable[i] == !nodes[i]);
}

TEST_CASE("Nastran RBE2 regions are not rigid parts") {
  const Deck d = load("nastran/W1000BOstat.dat");
  CHECK(d.model.rigid_bodies.size() == 0);
  CHECK(count(rigid_parts(d.model)) == 0);
  std::size_t locked = 1;
  nodes_outside_rigid(d.model, &locked);
  CHECK(locked == 0);
}

TEST_CASE("relax locks Radioss rigid bodies and names the rigid parts; --unlock relaxes them") {
  const fs::path deck = model_path("radioss/SEAT_ADYREL_0000.rad");
  const fs::path dir = test::output_dir("rigid_radioss");
  const Deck before = load("radioss/SEAT_ADYREL_0000.rad");
  const std::vector<std::uint8_t> held = rigid_nodes(before.model, rigid_parts(before.model));
  REQUIRE(count(held) > 0);
  auto moved_held = [&](const fs::path& out) {
    Result<io::Deck> d = io::read_deck(out);
    REQUIRE(d);
    std::size_t moved = 0;
    for (std::size_t i = 0; i < held.size(); ++i)
      moved += held[i] && (d->model.nodes.x[i] != before.model.nodes.x[i] || d->model.nodes.y[i] != before.model.nodes.y[i] ||
                           d->model.nodes.z[i] != before.model.nodes.z[i]);
    return moved;
  };
  CliRun r = run_cli("rigid_radioss_locked", "relax " + shell_quote(deck.string()) + " -o " +
                                                 shell_quote((dir / "locked_0000.rad").string()));
  CAPTURE(r.out);
  CAPTURE(r.err);
  CHECK(r.out.find("locked " + std::to_string(count(held)) + " nodes of rigid parts") != std::string::npos);
  CHECK(r.out.find("rigid bodies hold") != std::string::npos);
  CHECK(moved_held(dir / "locked_0000.rad") == 0);
  r = run_cli("rigid_radioss_unlocked", "relax " + shell_quote(deck.string()) + " --unlock all -o " +
                                            shell_quote((dir / "unlocked_0000.rad").string()));
  CAPTURE(r.out);
  CHECK(r.out.find("nodes of rigid parts") == std::string::npos);
}

TEST_CASE("Abaqus *RIGID BODY: ELSET, PIN NSET and REF NODE make rigid bodies; a part wholly inside is rigid") {
  const fs::path p = test::output_dir("rigid_abaqus") / "wall.inp";
  {
    std::ofstream f(p);
    f << "*NODE\n1,0,0,0\n2,1,0,0\n3,2,0,0\n4,0,1,0\n5,1,1,0\n6,2,1,0\n7,3,0,0\n100,5,5,5\n"
         "*ELEMENT, TYPE=S4, ELSET=PLATE\n1,1,2,5,4\n*ELEMENT, TYPE=S4, ELSET=WALL\n2,2,3,6,5\n"
         "*SHELL SECTION, ELSET=PLATE, MATERIAL=STEEL\n1.0\n*SHELL SECTION, ELSET=WALL, MATERIAL=STEEL\n1.0\n"
         "*MATERIAL, NAME=STEEL\n*ELASTIC\n210000, 0.3\n*DENSITY\n7.85e-9\n*NSET, NSET=PINNED\n7\n"
         "*RIGID BODY, ELSET=WALL, REF NODE=100\n*RIGID BODY, PIN NSET=PINNED, REF NODE=100\n"
         "*RIGID BODY, ELSET=NOPE, REF NODE=100\n";
  }
  Result<io::Deck> d = io::read_deck(p);
  REQUIRE(d);
  const Model& m = d->model;
  REQUIRE(m.rigid_bodies.size() == 3);
  CHECK(m.rigid_bodies.name[0] == "*RIGID BODY ELSET=WALL");
  bool warned = false;
  for (const Diagnostic& w : d->warnings) warned = warned || w.message.find("NOPE") != std::string::npos;
  CHECK(warned);
  const std::vector<std::string> reasons = rigid_reasons(m);
  std::uint32_t wall = kNoIndex, plate = kNoIndex;
  for (std::uint32_t i = 0; i < m.parts.size(); ++i) {
    if (m.parts[i].title == "WALL") wall = i;
    if (m.parts[i].title == "PLATE") plate = i;
  }
  REQUIRE(wall != kNoIndex);
  REQUIRE(plate != kNoIndex);
  CHECK(reasons[wall] == "in rigid body *RIGID BODY ELSET=WALL");
  CHECK(reasons[plate].empty());
  const std::vector<std::uint8_t> held = rigid_nodes(m, rigid_parts(m));
  auto is_held = [&](Label l) {
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      if (m.nodes.label[i] == l) return held[i] == 1;
    return false;
  };
  for (Label l : {2, 3, 5, 6, 7, 100}) CHECK_MESSAGE(is_held(l), l);
  for (Label l : {1, 4}) CHECK_FALSE_MESSAGE(is_held(l), l);
}

TEST_CASE("Radioss /RBODY node groups that nest into themselves or are missing: read once, warned") {
  using namespace mw::test::rad;
  const std::string units = real20("kg") + real20("mm") + real20("ms") + "\n";
  const std::string deck = "/BEGIN\nhostile\n" + ints({2022, 0}) + "\n" + units + units + "/NODE\n" +
                           node(1, "0", "0", "0") + "\n" + node(2, "1", "0", "0") + "\n" + node(3, "1", "1", "0") +
                           "\n/SHELL/1\n" + ints({10, 1, 2, 3, 3}) + "\n/RBODY/5\nbody\n" + ints({1, 0, 0, 0}) +
                           real20("0") + ints({7}) + "\n/RBODY/6\nlost\n" + ints({1, 0, 0, 0}) + real20("0") +
                           ints({99}) + "\n/GRNOD/GRNOD/7\nloop\n" + ints({7, 8, 7, 8, 7}) + "\n/GRNOD/NODE/8\nnodes\n" +
                           ints({2, 3, 2}) + "\n/END\n";
  Result<io::Deck> d = read_text(deck);
  REQUIRE(d);
  const RigidBodies& rb = d->model.rigid_bodies;
  REQUIRE(rb.size() == 2);
  CHECK(rb.node_begin[1] - rb.node_begin[0] == 3);  // main node 1, group nodes 2 and 3
  CHECK(rb.node_begin[2] - rb.node_begin[1] == 1);  // only its main node
  bool warned = false;
  for (const Diagnostic& w : d->warnings) warned = warned || w.message.find("node group 99 is not defined") != std::string::npos;
  CHECK(warned);
  CHECK(rigid_reasons(d->model)[0].find("in rigid body /RBODY 5") == 0);
}
