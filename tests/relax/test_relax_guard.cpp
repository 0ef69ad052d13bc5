// Issue 13: the guard holds every shell that passed (on the deck as written), the part-wide
// exclusion is opt-in, coarse parts keep their shape (kinks between large shells are features,
// parts with no interior node are held fixed), and the move cap bounds every node's move.
// Real decks from ../shared/models; each case runs in well under a second.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/base/vec3.h"
#include "core/features/features.h"
#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/relax/relax.h"
#include "core/relax/report.h"
#include "core/topology/topology.h"
#include "tests/relax/test_meshes.h"
#include "tests/support/test_paths.h"

namespace {

using mw::Vec3;

std::optional<mw::io::Deck> load(const std::string& rel) {
  auto d = mw::io::read_deck(mw::test::model_path(rel));
  if (!d) {
    MESSAGE("skipped " << rel << ": " << d.error().message);
    return std::nullopt;
  }
  return std::move(*d);
}

std::uint32_t node_index(const mw::Model& m, mw::Label label) {
  for (std::uint32_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes.label[i] == label) return i;
  return mw::kNoIndex;
}

Vec3 at(const mw::Model& m, std::uint32_t i) { return {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; }

struct CliRun {
  int status = -1;
  std::string output;
};

// `meshwright relax DECK ARGS -o OUT`, stdout and stderr captured.
CliRun relax_cli(const std::string& rel, const std::string& args, const std::filesystem::path& out) {
  const std::filesystem::path log = out.parent_path() / (out.filename().string() + ".log");
  const std::string cmd = mw::test::cli_path().string() + " relax " + mw::test::model_path(rel).string() + " " + args +
                          " -o " + out.string() + " > " + log.string() + " 2>&1";
  CliRun r;
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

// Two quads of `size` sharing the edge x = size, the second turned up by `kink_deg` about it:
// a part of two shells with one kink.
mw::Model two_quads(double kink_deg, double size) {
  mw::Model m = mw::test::make_plane(2, 1, size);
  const double c = std::cos(kink_deg * M_PI / 180), s = std::sin(kink_deg * M_PI / 180);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double x = m.nodes.x[i] - size;  // from the shared edge
    if (x > 0) {
      m.nodes.x[i] = size + x * c;
      m.nodes.z[i] = x * s;
    }
  }
  return m;
}

}  // namespace

TEST_CASE("guard: a kink between two large shells is a feature, the in-line rule notwithstanding") {
  for (const double kink : {20.0, 45.0, 90.0}) {
    CAPTURE(kink);
    const mw::Model m = two_quads(kink, 500.0);
    const mw::Topology topo = mw::build_topology(m);
    const mw::features::Features f = mw::features::detect_features(m, topo, {});
    std::size_t creases = 0;
    for (std::uint8_t bits : f.edge_bits) creases += (bits & mw::features::kEdgeCrease) ? 1 : 0;
    CHECK(creases == 1);
    // Both ends of the kink meet the free border there: corners, never moved.
    for (std::uint32_t i = 0; i < m.nodes.size(); ++i)
      if (std::abs(m.nodes.x[i] - 500.0) < 1e-9) CHECK(f.kind[i] == mw::features::NodeKind::kCorner);
  }
  // Below the crease angle the kink stays smooth (the threshold decides, not the mesh size).
  const mw::Model flat = two_quads(10.0, 500.0);
  const mw::features::Features f = mw::features::detect_features(flat, mw::build_topology(flat), {});
  for (std::uint8_t bits : f.edge_bits) CHECK((bits & mw::features::kEdgeCrease) == 0);
}

TEST_CASE("guard: a part of two shells with a kink keeps its kink, even relaxed as a coarse part") {
  // Before the border-to-border rule the kink's two nodes were line nodes on the free border
  // (a 30 degree turn is no corner) and slid along a parabola through the kink.
  const mw::Model m = two_quads(30.0, 500.0);
  const mw::Topology topo = mw::build_topology(m);
  auto relaxed = mw::relax::relax(m, topo, {.relax_coarse_parts = true});
  REQUIRE(relaxed.ok());
  CHECK(relaxed->nodes.empty());
  CHECK(relaxed->stats.corner_nodes == 6);
}

TEST_CASE("guard: a part too coarse to fit a surface to is held fixed by default and named, relaxed on request") {
  // Two quads of 100 mm, the middle nodes pulled 30 mm along the border: every node lies on the
  // free border and each middle node's curve runs through it and two corners only.
  mw::Model m = mw::test::make_plane(2, 1, 100.0);
  m.nodes.x[1] += 30.0;
  m.nodes.x[4] += 30.0;
  const mw::Topology topo = mw::build_topology(m);
  auto held = mw::relax::relax(m, topo, {});
  REQUIRE(held.ok());
  CHECK(held->nodes.empty());
  REQUIRE(held->stats.coarse_parts_held.size() == 1);
  CHECK(held->stats.coarse_parts_held[0] == 0);
  auto relaxed = mw::relax::relax(m, topo, {.relax_coarse_parts = true});
  REQUIRE(relaxed.ok());
  CHECK(relaxed->stats.coarse_parts_held.empty());
  CHECK(!relaxed->nodes.empty());
  // A 5 x 5 plane has interior nodes, a strip of four quads runs of line nodes: not coarse.
  for (const mw::Model& fine : {mw::test::make_plane(5, 5, 100.0), mw::test::make_plane(4, 1, 100.0)}) {
    auto r = mw::relax::relax(fine, mw::build_topology(fine), {});
    REQUIRE(r.ok());
    CHECK(r->stats.coarse_parts_held.empty());
  }
}

TEST_CASE("guard: SEAT_ADYREL part 92 'floor' keeps its shape: held by default, on its plane and capped when relaxed") {
  std::optional<mw::io::Deck> deck = load("radioss/SEAT_ADYREL_0000.rad");
  if (!deck) return;
  const mw::Model& m = deck->model;
  const mw::Topology topo = mw::build_topology(m);
  const std::uint32_t a = node_index(m, 17160), b = node_index(m, 17161);
  REQUIRE(a != mw::kNoIndex);
  REQUIRE(b != mw::kNoIndex);
  // The floor's plane z = -10.00005 (nodes 36, 100) and its ramp meet along 17160-17161.
  const double floor_z = m.nodes.z[node_index(m, 100)];
  std::uint32_t floor_part = mw::kNoIndex;
  for (std::uint32_t p = 0; p < m.parts.size(); ++p)
    if (m.parts[p].label == 92) floor_part = p;
  REQUIRE(floor_part != mw::kNoIndex);
  for (const bool relax_coarse : {false, true}) {
    CAPTURE(relax_coarse);
    auto r = mw::relax::relax(m, topo, {.max_iterations = 300, .relax_coarse_parts = relax_coarse});
    REQUIRE(r.ok());
    const auto& held = r->stats.coarse_parts_held;
    CHECK((std::find(held.begin(), held.end(), floor_part) != held.end()) == !relax_coarse);
    mw::Model after = m;
    mw::relax::apply(after, *r);
    for (const std::uint32_t i : {a, b}) {
      // Held (default): on the floor's plane within 1e-3 mm (the deck's coordinates carry 1e-6
      // mm; relaxed anyway, the 3-degree kink is below the crease angle and the border curve
      // through it sags, which is why the part is held). Either way within the move cap: its
      // mean edge times move_cap * polish_cap.
      if (!relax_coarse) CHECK(std::abs(after.nodes.z[i] - floor_z) < 1e-3);
      double sum = 0;
      const auto row = topo.node_edge_neighbours.row(i);
      for (std::uint32_t j : row) sum += norm(at(m, j) - at(m, i));
      const mw::relax::RelaxParams defaults{};
      CHECK(norm(at(after, i) - at(m, i)) <= defaults.move_cap * defaults.polish_cap * sum / static_cast<double>(row.size()) + 1e-9);
      if (!relax_coarse) CHECK(norm(at(after, i) - at(m, i)) == 0.0);
    }
    CHECK(r->stats.max_move_ratio <= mw::relax::RelaxParams{}.move_cap * mw::relax::RelaxParams{}.polish_cap + 1e-9);
  }
}

TEST_CASE("guard: the part-wide exclusion is off by default and on with the option") {
  // bwb: the wing's skew that most shells of a part fail in the input. Default: no shell that
  // passed fails after (in memory); with the exclusion the guard lets some through, as before.
  std::optional<mw::io::Deck> deck = load("nastran/bwb_saero.bdf");
  if (!deck) return;
  const mw::Model& m = deck->model;
  const mw::Topology topo = mw::build_topology(m);
  const mw::quality::Criteria crash = mw::quality::crash_preset();
  std::size_t newly[2] = {0, 0};
  for (const bool exclusion : {false, true}) {
    auto r = mw::relax::relax(m, topo, {.max_iterations = 200, .guard_ignores_part_wide_failures = exclusion});
    REQUIRE(r.ok());
    mw::Model after = m;
    mw::relax::apply(after, *r);
    newly[exclusion ? 1 : 0] = mw::relax::newly_failing(m, topo, after, topo, crash).count;
  }
  MESSAGE("bwb newly failing: " << newly[0] << " by default, " << newly[1] << " with the exclusion");
  CHECK(newly[0] == 0);
  CHECK(newly[1] > 0);
}

TEST_CASE("guard: meshwright relax ends with no newly failing shell on W1000BOstat, judged on the written deck") {
  // Shell 18034's Jacobian fell 0.655 -> 0.598 once the moved GRIDs were rounded to 8 columns.
  const std::filesystem::path out = mw::test::output_dir("relax_guard");
  const CliRun def = relax_cli("nastran/W1000BOstat.dat", "", out / "W1000BOstat.dat");
  if (def.output.find("error") != std::string::npos && def.status == 2) {
    MESSAGE("skipped: " << def.output);
    return;
  }
  INFO(def.output);
  CHECK(def.output.find("newly failing: 0 ") != std::string::npos);
  CHECK(def.status == 0);
  auto back = mw::io::read_deck(out / "W1000BOstat.dat");
  auto input = load("nastran/W1000BOstat.dat");
  REQUIRE(back.ok());
  REQUIRE(input);
  const mw::Topology tb = mw::build_topology(back->model), ti = mw::build_topology(input->model);
  CHECK(mw::relax::newly_failing(input->model, ti, back->model, tb, mw::quality::crash_preset()).count == 0);
  // Allowed explicitly: the guard undoes folds only, new failures are reported, exit 0.
  const CliRun allowed = relax_cli("nastran/W1000BOstat.dat", "--allow-new-failures", out / "allowed.dat");
  INFO(allowed.output);
  CHECK(allowed.status == 0);
  CHECK(allowed.output.find("newly failing: 0 ") == std::string::npos);
}

TEST_CASE("guard: meshwright relax names the coarse parts it holds") {
  const std::filesystem::path out = mw::test::output_dir("relax_guard_coarse");
  // The floor is in a rigid body too (locked): unlocked, the coarse-part rule holds it.
  const std::filesystem::path report = out / "report.json";
  const CliRun run = relax_cli("radioss/SEAT_ADYREL_0000.rad",
                               "--max-iter 100 --unlock \"part 92\" --report " + report.string(), out / "SEAT_ADYREL_0000.rad");
  INFO(run.output);
  CHECK(run.output.find("too coarse to fit a surface") != std::string::npos);
  CHECK(run.output.find("part 92 'floor'") != std::string::npos);
  CHECK(run.output.find("newly failing: 0 ") != std::string::npos);
  std::ifstream in(report);
  REQUIRE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  REQUIRE(j["coarse_parts_held"].size() == 1);
  CHECK(j["coarse_parts_held"][0]["part"] == 92);
  CHECK(j["coarse_parts_held"][0]["title"] == "floor");
  CHECK(j["deviation"]["move_ratio_bound"].get<double>() == doctest::Approx(0.6));
  CHECK(j["settings"]["relax_coarse_parts"] == false);
}

TEST_CASE("relax --lock holds the nodes its expression names where they are, bit for bit") {
  const std::filesystem::path out = mw::test::output_dir("relax_lock");
  const std::optional<mw::io::Deck> in = load("lsdyna/car6_crash.k");
  if (!in) return;
  const mw::Model& m = in->model;
  auto moved_nodes = [&](const std::filesystem::path& deck) {
    mw::Result<mw::io::Deck> r = mw::io::read_deck(deck);
    REQUIRE(r.ok());
    std::vector<std::uint8_t> moved(m.nodes.size(), 0);
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      moved[i] = r->model.nodes.x[i] != m.nodes.x[i] || r->model.nodes.y[i] != m.nodes.y[i] ||
                 r->model.nodes.z[i] != m.nodes.z[i];
    return moved;
  };
  const CliRun free_run = relax_cli("lsdyna/car6_crash.k", "--max-iter 50", out / "free.k");
  INFO(free_run.output);
  REQUIRE(free_run.status <= 1);
  // The part whose nodes the free run moves most.
  const std::vector<std::uint8_t> moved_free = moved_nodes(out / "free.k");
  std::vector<std::size_t> per_part(m.parts.size(), 0);
  for (std::size_t e = 0; e < m.shells.size(); ++e)
    for (std::uint32_t n : m.shells.nodes[e]) per_part[m.shells.part[e]] += moved_free[n];
  const std::size_t p = std::size_t(std::max_element(per_part.begin(), per_part.end()) - per_part.begin());
  REQUIRE(per_part[p] > 0);
  const CliRun locked = relax_cli("lsdyna/car6_crash.k", "--max-iter 50 --lock \"part " + std::to_string(m.parts[p].label) + "\"",
                                  out / "locked.k");
  INFO(locked.output);
  REQUIRE(locked.status <= 1);
  CHECK(locked.output.find("(--lock)") != std::string::npos);
  const std::vector<std::uint8_t> moved_locked = moved_nodes(out / "locked.k");
  std::size_t moved_of_part = 0, moved_elsewhere = 0;
  for (std::size_t e = 0; e < m.shells.size(); ++e)
    for (std::uint32_t n : m.shells.nodes[e]) (m.shells.part[e] == p ? moved_of_part : moved_elsewhere) += moved_locked[n];
  CHECK(moved_of_part == 0);
  CHECK(moved_elsewhere > 0);
  const CliRun bad = relax_cli("lsdyna/car6_crash.k", "--lock \"part 999999999\"", out / "bad.k");
  CHECK(bad.status == 2);
  CHECK_FALSE(std::filesystem::exists(out / "bad.k"));
}
