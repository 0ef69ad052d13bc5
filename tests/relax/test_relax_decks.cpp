// Relaxation on the real decks of ../shared/models: no shell inverted, restriction to a part,
// and `meshwright relax` end to end (lossless output, JSON report). Decks whose reader has not
// landed yet are skipped with a message.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/base/vec3.h"
#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/relax/relax.h"
#include "core/select/selection.h"
#include "core/topology/topology.h"
#include "tests/relax/relax_tolerances.h"
#include "tests/support/test_paths.h"

namespace {

using mw::Vec3;

const char* const kDecks[] = {
    "lsdyna/car6_crash.k",          "lsdyna/bracket.k",        "lsdyna/wheel.k",
    "lsdyna/EXP_SC_JOINT_SCREW.key", "lsdyna/input.k",          "radioss/BOXBEAM_0000.rad",
    "radioss/TRITUBV4_0000.rad",    "radioss/CRA2AV4_0000.rad", "radioss/Bumper_Beam_AP_meshed_0000.rad",
    "radioss/SEAT_ADYREL_0000.rad", "nastran/fuselage.bdf",    "nastran/battery_pack.bdf",
    "nastran/dummy_wing_metallic.bdf", "abaqus/shell4.inp",    "abaqus/edgeload.inp",
};

// Shell corners turned against the shell's reference normal (taken from `ref`).
std::size_t inverted_corners(const mw::Model& m, const mw::Model& ref) {
  std::size_t bad = 0;
  auto at = [](const mw::Model& mm, std::uint32_t i) { return Vec3{mm.nodes.x[i], mm.nodes.y[i], mm.nodes.z[i]}; };
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (m.shells.flags[s] & mw::kShellDeleted) continue;
    const auto& q = m.shells.nodes[s];
    const int c = m.shells.is_triangle(s) ? 3 : 4;
    const Vec3 n = c == 3 ? cross(at(ref, q[1]) - at(ref, q[0]), at(ref, q[2]) - at(ref, q[0]))
                          : cross(at(ref, q[2]) - at(ref, q[0]), at(ref, q[3]) - at(ref, q[1]));
    for (int k = 0; k < c; ++k) {
      const Vec3 p = at(m, q[static_cast<std::size_t>(k)]);
      const Vec3 a = at(m, q[static_cast<std::size_t>((k + 1) % c)]) - p, b = at(m, q[static_cast<std::size_t>((k + c - 1) % c)]) - p;
      bad += dot(cross(a, b), n) <= 0 ? 1 : 0;
    }
  }
  return bad;
}

std::optional<mw::io::Deck> load(const std::string& rel) {
  auto d = mw::io::read_deck(mw::test::model_path(rel));
  if (!d) {
    MESSAGE("skipped " << rel << ": " << d.error().message);
    return std::nullopt;
  }
  return std::move(*d);
}

}  // namespace

TEST_CASE("relax decks: relaxing a real deck inverts no shell and keeps unselected nodes") {
  int relaxed = 0;
  for (const char* rel : kDecks) {
    INFO(std::string(rel));
    std::optional<mw::io::Deck> deck = load(rel);
    if (!deck || deck->model.shells.size() == 0) continue;
    const mw::Model& m = deck->model;
    const mw::Topology topo = mw::build_topology(m);
    auto r = mw::relax::relax(m, topo, {.max_iterations = 150, .tolerance = 1e-3});
    REQUIRE(r.ok());
    mw::Model after = m;
    mw::relax::apply(after, *r);
    CHECK(inverted_corners(after, m) <= inverted_corners(m, m));
    // Restriction: only the first shell part's nodes may move.
    const std::string expr = "part " + std::to_string(m.parts[m.shells.part[0]].label);
    auto sel = mw::select::select_nodes(expr, m);
    REQUIRE(sel.ok());
    auto rs = mw::relax::relax(m, topo, {.max_iterations = 50, .movable = *sel});
    REQUIRE(rs.ok());
    for (std::uint32_t i : rs->nodes) CHECK((*sel)[i] != 0);
    MESSAGE(std::string(rel) << ": " << r->stats.iterations << " iterations, " << r->nodes.size() << " nodes moved, "
                << r->stats.inversions_prevented << " steps refused, " << r->stats.corner_nodes << " corners");
    ++relaxed;
  }
  MESSAGE(relaxed << " decks relaxed");
}

TEST_CASE("relax decks: meshwright relax writes the deck losslessly and a JSON report") {
  std::optional<mw::io::Deck> deck = load("radioss/CRA2AV4_0000.rad");
  if (!deck) return;
  const std::filesystem::path out = mw::test::output_dir("relax_cli");
  const std::filesystem::path deck_out = out / "CRA2AV4_0000.rad", report = out / "report.json";
  const std::string part = std::to_string(deck->model.parts[deck->model.shells.part[0]].label);
  const std::string cmd = mw::test::cli_path().string() + " relax " + mw::test::model_path("radioss/CRA2AV4_0000.rad").string() +
                          " --select \"part " + part + "\" --max-iter 100 --report " + report.string() + " -o " +
                          deck_out.string() + " > " + (out / "stdout.txt").string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream rin(report);
  const nlohmann::json j = nlohmann::json::parse(rin);
  CHECK(j["settings"]["restricted"] == true);
  CHECK(j["nodes"]["moved"].get<std::size_t>() == j["per_node"].size());
  // Only moved nodes' cards change: the output reads back with the same shells and the
  // unmoved nodes bit for bit.
  auto back = mw::io::read_deck(deck_out);
  REQUIRE(back.ok());
  REQUIRE(back->model.nodes.size() == deck->model.nodes.size());
  CHECK(back->model.shells.nodes == deck->model.shells.nodes);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < back->model.nodes.size(); ++i)
    changed += (back->model.nodes.x[i] != deck->model.nodes.x[i] || back->model.nodes.y[i] != deck->model.nodes.y[i] ||
                back->model.nodes.z[i] != deck->model.nodes.z[i])
                   ? 1
                   : 0;
  CHECK(changed <= j["nodes"]["moved"].get<std::size_t>());
  CHECK(changed > 0);
}

namespace {

// Shells failing the crash preset at the model's positions.
std::vector<std::uint8_t> crash_failures(const mw::Model& m, const mw::Topology& topo) {
  mw::quality::QualityEvaluator q;
  q.evaluate(m, topo, mw::quality::crash_preset());
  std::vector<std::uint8_t> f(m.shells.size());
  for (std::size_t s = 0; s < f.size(); ++s) f[s] = q.status()[s] == mw::quality::ElementStatus::kFailure ? 1 : 0;
  return f;
}

// Largest node move of `after` against `before`, over the node's mean edge in `before`.
double max_relative_move(const mw::Model& before, const mw::Model& after, const mw::Topology& topo) {
  auto at = [](const mw::Model& mm, std::uint32_t i) { return Vec3{mm.nodes.x[i], mm.nodes.y[i], mm.nodes.z[i]}; };
  double worst = 0;
  for (std::uint32_t i = 0; i < before.nodes.size(); ++i) {
    const double move = norm(at(after, i) - at(before, i));
    if (move == 0) continue;
    double sum = 0;
    const auto row = topo.node_edge_neighbours.row(i);
    for (std::uint32_t j : row) sum += norm(at(before, j) - at(before, i));
    worst = std::max(worst, move * static_cast<double>(row.size()) / sum);
  }
  return worst;
}

}  // namespace

TEST_CASE("relax decks: relaxing a good real mesh without noise fails no new shell and keeps every node within its caps") {
  // car6_crash.k: a coarse, strongly graded full car (quads of 100-420 mm, rows of long thin
  // ones), where the paper's average rest length failed 184 more shells and moved nodes by up
  // to ten times their shortest edge (docs/relaxation.md, "Rest lengths").
  for (const char* rel : {"lsdyna/car6_crash.k", "radioss/Bumper_Beam_AP_meshed_0000.rad"}) {
    const std::string name = rel;
    INFO(name);
    std::optional<mw::io::Deck> deck = load(rel);
    if (!deck || deck->model.shells.size() == 0) continue;
    const mw::Model& m = deck->model;
    const mw::Topology topo = mw::build_topology(m);
    const std::vector<std::uint8_t> before = crash_failures(m, topo);
    // The spring model alone (no cap, polish or guard), the product's defaults, and the
    // defaults with the move cap a hard limit for the polish too (polish cap 1).
    for (const int mode_index : {0, 1, 2}) {
      const bool safeguards = mode_index > 0;
      const std::string mode = mode_index == 0 ? "springs only" : mode_index == 1 ? "defaults" : "polish cap 1";
      INFO(mode);
      mw::relax::RelaxParams p{};
      if (!safeguards) {
        p.guard = false;
        p.polish = false;
        p.move_cap = 0;
      }
      if (mode_index == 2) p.polish_cap = 1;
      auto r = mw::relax::relax(m, topo, p);
      REQUIRE(r.ok());
      mw::Model after = m;
      mw::relax::apply(after, *r);
      const std::vector<std::uint8_t> now = crash_failures(after, topo);
      std::size_t added = 0;
      for (std::size_t s = 0; s < now.size(); ++s) added += now[s] && !before[s] ? 1 : 0;
      const double move = max_relative_move(m, after, topo);
      MESSAGE(name << " (" << mode << "): " << r->stats.iterations << " iterations, "
                  << added << " new failures, largest move " << move << " of the mean edge, " << r->stats.guard_pulled_back
                  << " nodes pulled back");
      if (safeguards) {
        CHECK(added == 0);
        CHECK(r->stats.guard_failures_left == 0);
        CHECK(move <= (mode_index == 2 ? mw::test::kCleanSpringCapFraction : mw::test::kCleanMoveFraction));
      } else {
        CHECK(added <= mw::test::kCleanNewFailuresSpringsOnly);
        // The defect this guards against: the paper's rest length on the same mesh.
        p.rest_length = mw::relax::RestLength::kAverage;
        auto paper = mw::relax::relax(m, topo, p);
        REQUIRE(paper.ok());
        mw::Model paper_after = m;
        mw::relax::apply(paper_after, *paper);
        const std::vector<std::uint8_t> paper_now = crash_failures(paper_after, topo);
        std::size_t paper_added = 0;
        for (std::size_t s = 0; s < now.size(); ++s) paper_added += paper_now[s] && !before[s] ? 1 : 0;
        MESSAGE(name << " (paper's rest length, springs only): " << paper_added << " new failures");
        CHECK(added <= paper_added);
      }
    }
  }
}
