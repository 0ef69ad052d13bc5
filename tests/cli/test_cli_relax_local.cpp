// The `relax-local` operation of `meshwright edit` (issue 15, docs/edit-scripts.md): parsed with
// its defaults, errors naming the operation's index and field with nothing written, and end to
// end on a real deck: nothing outside region + margin moves, `merge` folds it into the step
// before (one undo takes both back, the deck is then written byte for byte as read).
#include <doctest/doctest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "core/edit/script.h"
#include "core/io/deck_io.h"
#include "core/select/selection.h"
#include "core/select/sets.h"
#include "core/topology/topology.h"
#include "tests/cli/cli_runner.h"

using namespace mw;
using namespace mw::test;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return shell_quote(p.string()); }
std::string ops(const std::string& list) { return "{\"operations\": [" + list + "]}"; }
fs::path car6() { return model_path("lsdyna/car6_crash.k"); }

struct Edited {
  CliRun run;
  fs::path out, report;
};

Edited run_edit(const std::string& name, const std::string& script) {
  const fs::path dir = output_dir(name);
  const fs::path s = dir / "ops.json";
  std::ofstream(s, std::ios::binary) << script;
  Edited e{{}, dir / "out.k", dir / "report.json"};
  e.run = run_cli(name + "_run", "edit " + q(car6()) + " --script " + q(s) + " -o " + q(e.out) + " --report " + q(e.report));
  return e;
}

nlohmann::json report_of(const Edited& e) {
  std::ifstream in(e.report);
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Nodes of `expr` grown by `rings` element rings, on the input deck.
std::vector<std::uint8_t> grown(const Model& m, const std::string& expr, int rings) {
  auto sel = select::select_nodes(expr, m);
  REQUIRE(sel.ok());
  select::NodeMask mask(std::move(*sel));
  select::grow(m, build_topology(m), mask, rings);
  return mask.bytes;
}

}  // namespace

TEST_CASE("relax-local parses with its defaults and the relax settings; mistakes name the operation and field") {
  auto s = edit::parse_script(ops(R"({"op": "relax"}, {"op": "relax-local"}, {"op": "relax-local", "region": "part 3", "margin": 0,
                                  "merge": true, "hierarchical": false, "tol": 0.01, "seed": 12})"),
                              "ops.json");
  REQUIRE_MESSAGE(s.ok(), s.error().to_string());
  REQUIRE(s->steps.size() == 3);
  const auto& d = std::get<edit::RelaxLocalOp>(s->steps[1].op);
  CHECK(d.region.empty());
  CHECK(d.margin == 2);
  CHECK_FALSE(d.merge);
  CHECK(d.relax.hierarchical);
  CHECK(edit::relax_params(d.relax).method == relax::Method::kHierarchical);
  const auto& g = std::get<edit::RelaxLocalOp>(s->steps[2].op);
  CHECK(g.region == "part 3");
  CHECK(g.margin == 0);
  CHECK(g.merge);
  CHECK(g.relax.tol == 0.01);
  CHECK(g.relax.seed == Label{12});
  CHECK(g.relax.hierarchical);  // a seed implies the hierarchical method
  CHECK_FALSE(g.original_surface);
  CHECK(d.max_move < 0);  // the previous operation's largest displacement
  auto o = edit::parse_script(ops(R"({"op": "relax-local", "region": "part 3", "surface": "original", "max_move": 2.5})"), "ops.json");
  REQUIRE(o.ok());
  CHECK(std::get<edit::RelaxLocalOp>(o->steps[0].op).original_surface);
  CHECK(std::get<edit::RelaxLocalOp>(o->steps[0].op).max_move == 2.5);

  auto error_of = [](const std::string& list) {
    auto r = edit::parse_script(ops(list), "ops.json");
    REQUIRE_FALSE(r.ok());
    return r.error().to_string();
  };
  const std::string margin = error_of(R"({"op": "relax"}, {"op": "relax-local", "margin": -1})");
  CHECK(margin.find("operation 2 (relax-local): field \"margin\"") != std::string::npos);
  CHECK(error_of(R"({"op": "relax-local", "select": "part 3"})").find("field \"select\": unknown field") != std::string::npos);
  CHECK(error_of(R"({"op": "relax-local", "merge": 1})").find("field \"merge\": expected true or false") != std::string::npos);
  CHECK(error_of(R"({"op": "relax-local", "region": "part ("})").find("operation 1 (relax-local): field \"region\"") !=
        std::string::npos);
  CHECK(error_of(R"({"op": "relax-local", "tol": 0})").find("field \"tol\"") != std::string::npos);
  CHECK(error_of(R"({"op": "relax-local", "max_move": -1})").find("field \"max_move\": expected a number") != std::string::npos);
  CHECK(error_of(R"({"op": "relax-local", "surface": "cad"})").find("field \"surface\": expected one of current, original") !=
        std::string::npos);
}

TEST_CASE("edit: relax-local errors when it runs name the operation and the field, and nothing is written") {
  for (const std::pair<std::string, std::string>& c : std::vector<std::pair<std::string, std::string>>{
           {ops(R"({"op": "select", "expr": "part 3"}, {"op": "relax-local"})"),
            "operation 2 (relax-local): field \"region\": not given, and the previous operation moved no node"},
           {ops(R"({"op": "relax-local", "region": "part 3", "merge": true})"), "operation 1 (relax-local): field \"merge\""},
           {ops(R"({"op": "relax-local", "region": "part 3 except part 3"})"),
            "operation 1 (relax-local): field \"region\": the expression names no node"},
           {ops(R"({"op": "relax-local", "region": "part 3", "seed": 1})"), "operation 1 (relax-local)"},
           {ops(R"({"op": "relax-local", "region": "part 3", "surface": "original", "crease": 30})"),
            "operation 1 (relax-local): relax-local: the document's surface was found with other feature settings"},
       }) {
    const Edited e = run_edit("relax_local_errors", c.first);
    INFO(c.first);
    INFO(e.run.err);
    CHECK(e.run.status == 2);
    CHECK(e.run.err.find(c.second) != std::string::npos);
    CHECK_FALSE(fs::exists(e.out));
    CHECK_FALSE(fs::exists(e.report));
  }
}

TEST_CASE("edit: relax-local on car6_crash moves nothing outside region + margin; merged with the step before, one undo takes both back") {
  if (!fs::exists(car6())) {
    MESSAGE("skipped: car6_crash.k is not in ../shared/models");
    return;
  }
  Result<io::Deck> input = io::read_deck(car6());
  REQUIRE(input.ok());
  const Model& in = input->model;

  // The region by expression: every node outside part 1 and one ring keeps its position.
  {
    const Edited e = run_edit("relax_local_region", ops(R"({"op": "relax-local", "region": "part 1", "margin": 1, "max_iter": 50})"));
    INFO(e.run.err);
    REQUIRE(e.run.status <= 1);
    Result<io::Deck> out = io::read_deck(e.out);
    REQUIRE(out.ok());
    const std::vector<std::uint8_t> inside = grown(in, "part 1", 1);
    std::size_t moved = 0, outside = 0;
    for (std::size_t i = 0; i < in.nodes.size(); ++i) {
      const bool same = in.nodes.x[i] == out->model.nodes.x[i] && in.nodes.y[i] == out->model.nodes.y[i] &&
                        in.nodes.z[i] == out->model.nodes.z[i];
      moved += same ? 0 : 1;
      outside += !same && !inside[i] ? 1 : 0;
    }
    CHECK(moved > 0);
    CHECK(outside == 0);
    const nlohmann::json r = report_of(e);
    CHECK(r["steps"][0]["op"] == "relax-local");
    CHECK(r["steps"][0]["relax"]["region_nodes"].get<std::size_t>() == select::mask_count(*select::select_nodes("part 1", in)));
    CHECK(r["steps"][0]["relax"]["region_and_margin_nodes"].get<std::size_t>() == select::mask_count(inside));
    CHECK(r["steps"][0]["relax"]["merged"] == false);
    CHECK(r["quality_after"]["newly_failing"] == 0);
  }
  // Deform (here: a relax of part 1) then relax-local of what it moved, merged: one step.
  {
    const std::string both = R"({"op": "relax", "select": "part 1", "max_iter": 30},
                                {"op": "relax-local", "margin": 2, "merge": true})";
    const Edited merged = run_edit("relax_local_merged", ops(both));
    INFO(merged.run.err);
    REQUIRE(merged.run.status <= 1);
    const nlohmann::json r = report_of(merged);
    CHECK(r["steps"][1]["relax"]["merged"] == true);
    CHECK(r["steps"][1]["changed"] == true);
    const Edited undone = run_edit("relax_local_merged_undo", ops(std::string(both) + R"(, {"op": "undo"})"));
    INFO(undone.run.err);
    REQUIRE(undone.run.status == 0);
    CHECK(file_bytes(undone.out) == file_bytes(car6()));  // the one step held both
    const Edited half = run_edit("relax_local_unmerged_undo",
                                 ops(R"({"op": "relax", "select": "part 1", "max_iter": 30},
                                        {"op": "relax-local", "margin": 2}, {"op": "undo"})"));
    REQUIRE(half.run.status <= 1);
    CHECK(file_bytes(half.out) != file_bytes(car6()));  // without merge, undo takes back the relax-local only
  }
}

TEST_CASE("edit: a relax step goes through the relax command's pipeline: the same deck as `meshwright relax`, rounding put-back included") {
  // W1000BOstat: small-field Nastran, 8 columns; relaxed in memory no shell newly fails, but
  // rounded to the cards' widths a few would (the relax guard's own test, test_relax_guard).
  const fs::path deck = model_path("nastran/W1000BOstat.dat");
  if (!fs::exists(deck)) {
    MESSAGE("skipped: W1000BOstat.dat is not in ../shared/models");
    return;
  }
  const fs::path dir = output_dir("relax_local_rounding");
  const fs::path s = dir / "ops.json";
  std::ofstream(s, std::ios::binary) << ops(R"({"op": "relax"})");
  const CliRun edited = run_cli("relax_local_rounding_edit", "edit " + q(deck) + " --script " + q(s) + " -o " + q(dir / "edited.dat") +
                                                                 " --report " + q(dir / "report.json"));
  INFO(edited.err);
  REQUIRE(edited.status == 0);
  const CliRun relaxed = run_cli("relax_local_rounding_relax", "relax " + q(deck) + " -o " + q(dir / "relaxed.dat"));
  REQUIRE(relaxed.status == 0);
  CHECK(file_bytes(dir / "edited.dat") == file_bytes(dir / "relaxed.dat"));
  std::ifstream in(dir / "report.json");
  const nlohmann::json r = nlohmann::json::parse(in);
  CHECK(r["quality_after"]["newly_failing"] == 0);
  CHECK(r["quality_after"]["restored_after_rounding"].get<std::size_t>() > 0);
}

TEST_CASE("edit: a crimp deformed and relaxed on release is one undo step; the deck differs only within region + margin") {
  const fs::path dir = output_dir("relax_local_crimp");
  const CliRun g = run_cli("relax_local_crimp_generate", "generate --preset sample -o " + q(dir / "sample.k"));
  REQUIRE_MESSAGE(g.status == 0, g.err);
  const std::string crimp = R"({"op": "select", "expr": "152-164, 197-209, 242-254, 287-299, 332-344, 377-389, 422-434, 467-479"},
    {"op": "deform", "motion": "normal", "grab": 293, "distance": 4, "basis": "cosine", "one_direction": [1, 0, 0], "damping": 4})";
  auto run = [&](const std::string& name, const std::string& list) {
    std::ofstream(dir / (name + ".json"), std::ios::binary) << ops(list);
    return run_cli("relax_local_crimp_" + name, "edit " + q(dir / "sample.k") + " --script " + q(dir / (name + ".json")) + " -o " +
                                                    q(dir / (name + ".k")) + " --report " + q(dir / (name + "_report.json")));
  };
  const CliRun deformed = run("deformed", crimp);
  REQUIRE_MESSAGE(deformed.status <= 1, deformed.err);
  const CliRun relaxed = run("relaxed", crimp + R"(, {"op": "relax-local", "margin": 4, "merge": true})");
  REQUIRE_MESSAGE(relaxed.status <= 1, relaxed.err);
  std::ifstream in(dir / "relaxed_report.json");
  const nlohmann::json r = nlohmann::json::parse(in);
  CHECK(r["steps"][2]["relax"]["merged"] == true);
  CHECK(r["steps"][2]["nodes_moved"].get<std::size_t>() > 0);
  // Only nodes within four rings of the deformation's region differ from the input: the nodes
  // of the shells it distorted, which reach one ring beyond the nodes it moved.
  Result<io::Deck> input = io::read_deck(dir / "sample.k"), after_deform = io::read_deck(dir / "deformed.k"),
                   after_relax = io::read_deck(dir / "relaxed.k");
  REQUIRE(input.ok());
  REQUIRE(after_deform.ok());
  REQUIRE(after_relax.ok());
  const Model& m0 = input->model;
  std::vector<std::uint8_t> deformed_mask(m0.nodes.size(), 0);
  for (std::size_t i = 0; i < m0.nodes.size(); ++i)
    deformed_mask[i] = m0.nodes.x[i] != after_deform->model.nodes.x[i] || m0.nodes.y[i] != after_deform->model.nodes.y[i] ||
                       m0.nodes.z[i] != after_deform->model.nodes.z[i];
  select::NodeMask region(deformed_mask);
  select::grow(m0, build_topology(m0), region, 1 + 4);
  std::size_t moved = 0, outside = 0;
  for (std::size_t i = 0; i < m0.nodes.size(); ++i) {
    const bool same = m0.nodes.x[i] == after_relax->model.nodes.x[i] && m0.nodes.y[i] == after_relax->model.nodes.y[i] &&
                      m0.nodes.z[i] == after_relax->model.nodes.z[i];
    moved += same ? 0 : 1;
    outside += !same && !region.bytes[i] ? 1 : 0;
  }
  CHECK(moved > select::mask_count(deformed_mask));
  CHECK(outside == 0);
  // One undo takes the deformation and the relaxation back: the deck as read, byte for byte.
  const CliRun undone = run("undone", crimp + R"(, {"op": "relax-local", "margin": 4, "merge": true}, {"op": "undo"})");
  REQUIRE_MESSAGE(undone.status == 0, undone.err);
  CHECK(file_bytes(dir / "undone.k") == file_bytes(dir / "sample.k"));
}

namespace {

// Largest distance a node lies from its input position, and the nodes that moved at all.
struct Displacement {
  double largest = 0;
  std::size_t moved = 0;
  double off = 0;  // largest distance from input + t (the translation), over every node
};

Displacement displacement(const Model& in, const Model& out, const std::array<double, 3>& t = {0, 0, 0},
                          const std::vector<std::uint8_t>* translated = nullptr) {
  Displacement d;
  REQUIRE(in.nodes.size() == out.nodes.size());
  for (std::size_t i = 0; i < in.nodes.size(); ++i) {
    const double dx = out.nodes.x[i] - in.nodes.x[i], dy = out.nodes.y[i] - in.nodes.y[i], dz = out.nodes.z[i] - in.nodes.z[i];
    const double len = std::hypot(dx, dy, dz);
    d.largest = std::max(d.largest, len);
    d.moved += len > 0 ? 1 : 0;
    const bool shifted = translated && (*translated)[i];
    d.off = std::max(d.off, shifted ? std::hypot(dx - t[0], dy - t[1], dz - t[2]) : len);
  }
  return d;
}

}  // namespace

TEST_CASE("edit: relax-local after a rigid translate relaxes nothing; after a push no relaxation move exceeds the push") {
  if (!fs::exists(car6())) {
    MESSAGE("skipped: car6_crash.k is not in ../shared/models");
    return;
  }
  Result<io::Deck> input = io::read_deck(car6());
  REQUIRE(input.ok());
  const Model& in = input->model;
  // (a) Part 1 and every part it shares nodes with (all but the rigid part 8): no held border, so
  // the translate is rigid. relax-local (margin 2) used to move 699 nodes by up to 181 mm.
  {
    const std::string sel = "part 1 2 3 4 5 6 7";
    const Edited e = run_edit("relax_local_rigid", ops(R"({"op": "select", "expr": ")" + sel + R"("},
      {"op": "deform", "motion": "translate", "grab": 300, "vector": [5, 0, 0]}, {"op": "relax-local", "margin": 2})"));
    INFO(e.run.err);
    REQUIRE(e.run.status == 0);
    const nlohmann::json r = report_of(e);
    CHECK(r["steps"][1]["deform"]["held_nodes"] == 0);
    CHECK(r["steps"][2]["nodes_moved"] == 0);
    CHECK(r["steps"][2]["changed"] == false);
    Result<io::Deck> out = io::read_deck(e.out);
    REQUIRE(out.ok());
    auto s = select::select_nodes(sel, in);
    REQUIRE(s.ok());
    const std::vector<std::uint8_t> translated = select::NodeMask(std::move(*s)).bytes;
    const Displacement d = displacement(in, out->model, {5, 0, 0}, &translated);
    CHECK(d.off < 1e-6);  // every node where the translation put it (the written deck's rounding)
    CHECK(d.largest == doctest::Approx(5.0).epsilon(1e-9));
  }
  // (b) A push of part 1 alone (its border with the other parts held): the relaxation moved 528
  // nodes by up to 190 mm; now none further than the push's 5 mm, or "max_move".
  for (const std::pair<std::string, double>& c : std::vector<std::pair<std::string, double>>{{"", 5.0}, {R"(, "max_move": 2)", 2.0}}) {
    const std::string push = R"({"op": "select", "expr": "part 1"},
      {"op": "deform", "motion": "translate", "grab": 300, "vector": [5, 0, 0]})";
    const Edited pushed = run_edit("relax_local_push_only", ops(push));
    REQUIRE(pushed.run.status == 0);
    const Edited e = run_edit("relax_local_push", ops(push + R"(, {"op": "relax-local", "margin": 2)" + c.first + "}"));
    INFO(e.run.err);
    INFO(c.first);
    REQUIRE(e.run.status == 0);
    const nlohmann::json r = report_of(e);
    CHECK(r["steps"][2]["nodes_moved"].get<std::size_t>() > 0);
    CHECK(r["steps"][2]["max_displacement"].get<double>() <= c.second);
    CHECK(r["quality_after"]["newly_failing"] == 0);
    Result<io::Deck> before = io::read_deck(pushed.out), after = io::read_deck(e.out);
    REQUIRE(before.ok());
    REQUIRE(after.ok());
    CHECK(displacement(before->model, after->model).largest <= c.second + 1e-6);  // + the cards' rounding
  }
}

TEST_CASE("edit: a 10 mm push on the dummy wing's part 4, relaxed: no relaxation move beyond 10 mm") {
  const fs::path deck = model_path("nastran/dummy_wing_metallic.bdf");
  if (!fs::exists(deck)) {
    MESSAGE("skipped: dummy_wing_metallic.bdf is not in ../shared/models");
    return;
  }
  const fs::path dir = output_dir("relax_local_wing");
  std::ofstream(dir / "ops.json", std::ios::binary) << ops(R"({"op": "select", "expr": "part 4"},
    {"op": "deform", "motion": "normal", "grab": 9007573, "distance": 10}, {"op": "relax-local", "margin": 2})");
  const CliRun run = run_cli("relax_local_wing_edit", "edit " + q(deck) + " --script " + q(dir / "ops.json") + " -o " +
                                                         q(dir / "out.bdf") + " --report " + q(dir / "report.json"));
  INFO(run.err);
  REQUIRE(run.status == 0);
  std::ifstream rin(dir / "report.json");
  const nlohmann::json r = nlohmann::json::parse(rin);
  CHECK(r["steps"][1]["max_displacement"].get<double>() == doctest::Approx(10.0));
  CHECK(r["steps"][2]["nodes_moved"].get<std::size_t>() > 0);
  CHECK(r["steps"][2]["max_displacement"].get<double>() <= 10.0);  // 57 mm before the bound
  CHECK(r["quality_after"]["newly_failing"] == 0);
}
