// The `deform` script operation (docs/edit-scripts.md): every mistake names the operation and
// the field and writes nothing; run end to end by `meshwright edit` on a real deck, the written
// deck differs from the input only in the moved nodes' cards (compared line by line); the rigid
// part stays unless unlocked; undo writes the input bytes back.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/edit/document.h"
#include "core/edit/script.h"
#include "core/model/rigid.h"
#include "tests/cli/cli_runner.h"

using namespace mw;
using namespace mw::edit;
using namespace mw::test;
namespace fs = std::filesystem;

namespace {

std::string ops(const std::string& list) { return "{\"operations\": [" + list + "]}"; }

void check_error(const std::string& text, std::initializer_list<const char*> parts) {
  Result<Script> s = parse_script(text, "ops.json");
  REQUIRE_FALSE(s.ok());
  const std::string m = s.error().to_string();
  CAPTURE(m);
  for (const char* p : parts) CHECK(m.find(p) != std::string::npos);
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

fs::path car6() { return model_path("lsdyna/car6_crash.k"); }

// One `meshwright edit` run (no structured bindings: clang 14 rejects them in CAPTURE).
struct Run {
  CliRun cli;
  fs::path out, report;
};

// The label of a node of part `part` (index) well inside it: all its shells and its neighbours'
// shells in the part; the one nearest the part's centre.
Label inner_node(const Model& m, std::uint32_t part) {
  std::vector<std::uint8_t> other(m.nodes.size(), 0), in(m.nodes.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    for (std::uint32_t c : m.shells.nodes[s]) (m.shells.part[s] == part ? in : other)[c] = 1;
  double cx = 0, cy = 0, cz = 0, n = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (in[i]) cx += m.nodes.x[i], cy += m.nodes.y[i], cz += m.nodes.z[i], ++n;
  cx /= n, cy /= n, cz /= n;
  Label best = 0;
  double best_d = 1e300;
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (m.shells.part[s] != part) continue;
    const std::uint32_t i = m.shells.nodes[s][0];
    if (other[i]) continue;
    const double d = std::hypot(m.nodes.x[i] - cx, m.nodes.y[i] - cy, m.nodes.z[i] - cz);
    if (d < best_d) best_d = d, best = m.nodes.label[i];
  }
  return best;
}

}  // namespace

TEST_CASE("deform script: mistakes name the operation and the field") {
  check_error(ops("{\"op\": \"deform\", \"grab\": 1, \"vector\": [1, 0, 0]}"), {"operation 1 (deform)", "\"motion\"", "missing"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"push\", \"grab\": 1}"), {"\"motion\"", "expected one of translate, normal, slide, rotate"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"translate\", \"vector\": [1, 0, 0]}"), {"\"grab\"", "missing"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"translate\", \"grab\": 3}"), {"\"vector\"", "missing (translate needs it)"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": 3, \"vector\": [1, 0, 0], \"distance\": 1}"),
              {"\"vector\"", "not a field of motion normal"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"translate\", \"grab\": 3, \"vector\": [1, 0]}"),
              {"\"vector\"", "expected [x, y, z]"});
  check_error(ops("{\"op\": \"select\", \"expr\": \"all\"}, {\"op\": \"deform\", \"motion\": \"rotate\", \"angle\": 3, "
                  "\"axis\": {\"point\": [0, 0, 0], \"direction\": [0, 0, 0]}}"),
              {"operation 2 (deform)", "\"axis\"", "must not be [0, 0, 0]"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"rotate\", \"angle\": 3, \"axis\": {\"point\": [0, 0, 0]}}"),
              {"\"axis\"", "expected {\"point\""});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": 3, \"distance\": 1, \"basis\": \"gauss\"}"),
              {"\"basis\"", "constant, linear, smoothstep, cosine, gaussian"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": 3, \"distance\": 1, \"plateau\": 1}"),
              {"\"plateau\"", "from 0 to 0.999"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": 3, \"distance\": 1, \"damping\": -2}"), {"\"damping\""});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": 3, \"distance\": 1, \"free-ends\": false}"),
              {"unknown field", "did you mean \"free_ends\""});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": 3, \"distance\": 1, \"one_direction\": [0, 0, 0]}"),
              {"\"one_direction\"", "must not be [0, 0, 0]"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": -3, \"distance\": 1}"), {"\"grab\"", "whole number"});
  check_error(ops("{\"op\": \"deform\", \"motion\": \"translate\", \"grab\": 3, \"vector\": [0, 0, 1e300]}"),
              {"operation 1 (deform)", "\"vector\"", "from -1e12 to 1e12"});
  Result<Script> s = parse_script(
      ops("{\"op\": \"deform\", \"motion\": \"rotate\", \"axis\": {\"point\": [1, 2, 3], \"direction\": [0, 0, 1]}, "
          "\"angle\": -12.5, \"basis\": \"gaussian\", \"plateau\": 0.25, \"sigma\": 0.3, \"damping\": 7, \"free_ends\": false}"),
      "ops.json");
  REQUIRE(s.ok());
  const DeformOp& d = std::get<DeformOp>(s->steps[0].op);
  CHECK(d.motion == "rotate");
  CHECK_FALSE(d.grab);
  CHECK(d.axis_point[2] == 3.0);
  CHECK(d.angle == -12.5);
  CHECK(d.basis == "gaussian");
  CHECK(d.plateau == 0.25);
  CHECK(d.sigma == 0.3);
  CHECK(d.damping == 7.0);
  CHECK_FALSE(d.free_ends);
}

TEST_CASE("deform script: a grab label the deck lacks is found before anything runs") {
  Result<Document> doc = Document::open(car6());
  REQUIRE(doc.ok());
  Result<Script> s = parse_script(ops("{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": 987654321, \"distance\": 1}"), "ops.json");
  REQUIRE(s.ok());
  Status v = validate_script(*s, doc->model());
  REQUIRE_FALSE(v.ok());
  CHECK(v.error().message.find("operation 1 (deform): field \"grab\": node 987654321 is not in the deck") != std::string::npos);
}

TEST_CASE("deform script end to end on car6_crash: only the moved nodes' cards change; rigid parts held; undo restores") {
  Result<Document> doc = Document::open(car6());
  REQUIRE(doc.ok());
  const Model& m = doc->model();
  const std::uint32_t part1 = m.find_part(1), part8 = m.find_part(8);
  REQUIRE(part1 != kNoIndex);
  REQUIRE(rigid_parts(m)[part8]);
  const Label grab = inner_node(m, part1);
  REQUIRE(grab != 0);
  const fs::path dir = output_dir("deform_e2e");
  auto run = [&](const std::string& name, const std::string& list) {
    const fs::path script = dir / (name + ".json"), out = dir / (name + ".k"), report = dir / (name + "-report.json");
    std::ofstream(script, std::ios::binary) << ops(list);
    const CliRun r = run_cli("deform_e2e_" + name, "edit " + shell_quote(car6().string()) + " --script " +
                                                       shell_quote(script.string()) + " -o " + shell_quote(out.string()) +
                                                       " --report " + shell_quote(report.string()));
    return Run{r, out, report};
  };
  const std::string g = std::to_string(grab);
  SUBCASE("translate with a Gaussian: the written deck differs in the moved nodes' cards only") {
    const Run run_r = run("translate", "{\"op\": \"select\", \"expr\": \"part 1\"}, {\"op\": \"deform\", \"motion\": "
                                             "\"translate\", \"grab\": " + g + ", \"vector\": [0, 0, 15], \"basis\": "
                                             "\"gaussian\", \"plateau\": 0.2, \"damping\": 20}");
    CAPTURE(run_r.cli.err);
    REQUIRE((run_r.cli.status == 0 || run_r.cli.status == 1));
    const nlohmann::json j = nlohmann::json::parse(read_text(run_r.report));
    const nlohmann::json& step = j["steps"][1];
    REQUIRE(step.contains("deform"));
    const std::size_t moved = step["nodes_moved"].get<std::size_t>();
    CHECK(moved > 10);
    CHECK(step["deform"]["nodes_moved"].get<std::size_t>() == moved);
    CHECK(step["max_displacement"].get<double>() == doctest::Approx(15.0).epsilon(1e-9));
    CHECK(step["deform"]["worst"].contains("warpage"));
    // Line by line: same count, every differing line a *NODE card of a node of part 1.
    const std::vector<std::string> a = lines_of(car6()), b = lines_of(run_r.out);
    REQUIRE(a.size() == b.size());
    std::set<Label> part1_nodes;
    for (std::size_t s = 0; s < m.shells.size(); ++s)
      if (m.shells.part[s] == part1)
        for (std::uint32_t c : m.shells.nodes[s]) part1_nodes.insert(m.nodes.label[c]);
    std::string keyword;
    std::size_t differing = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (!a[k].empty() && a[k][0] == '*') keyword = a[k];
      if (a[k] == b[k]) continue;
      ++differing;
      CAPTURE(k);
      CAPTURE(a[k]);
      CHECK(keyword.rfind("*NODE", 0) == 0);
      const Label label = std::stoll(a[k].substr(0, 8));
      CHECK(part1_nodes.count(label) == 1);
      CHECK(b[k].substr(0, 8) == a[k].substr(0, 8));  // the same node's card
    }
    CHECK(differing == moved);
  }
  SUBCASE("a rigid part is held unless unlocked; deform then undo writes the input bytes") {
    const Run run_r = run("rigid", "{\"op\": \"select\", \"expr\": \"part 8\"}, {\"op\": \"deform\", \"motion\": "
                                         "\"rotate\", \"axis\": {\"point\": [0, 0, 0], \"direction\": [0, 0, 1]}, \"angle\": 2}");
    CHECK(run_r.cli.status == 2);
    CHECK(run_r.cli.err.find("operation 2 (deform)") != std::string::npos);
    // Why nothing can move, and the way out.
    CHECK(run_r.cli.err.find("every selected node is locked or on a rigid part (\"unlock\"") != std::string::npos);
    CHECK_FALSE(fs::exists(run_r.out));
    const Run run_r1 = run("unlocked", "{\"op\": \"select\", \"expr\": \"part 8\"}, {\"op\": \"deform\", \"motion\": "
                                               "\"rotate\", \"axis\": {\"point\": [0, 0, 0], \"direction\": [0, 0, 1]}, "
                                               "\"angle\": 2, \"unlock\": \"part 8\"}");
    CAPTURE(run_r1.cli.err);
    REQUIRE((run_r1.cli.status == 0 || run_r1.cli.status == 1));
    CHECK(nlohmann::json::parse(read_text(run_r1.report))["steps"][1]["nodes_moved"].get<std::size_t>() > 100);
    const Run run_r2 = run("undo", "{\"op\": \"select\", \"expr\": \"part 1\"}, {\"op\": \"deform\", \"motion\": "
                                           "\"normal\", \"grab\": " + g + ", \"distance\": 8, \"basis\": \"cosine\"}, "
                                           "{\"op\": \"undo\", \"steps\": 1}");
    CAPTURE(run_r2.cli.err);
    REQUIRE(run_r2.cli.status == 0);
    CHECK(read_text(run_r2.out) == read_text(car6()));
  }
}

TEST_CASE("deform script: the docs' crimp on the generated sample, relaxed after, leaves no newly failing shell") {
  const fs::path dir = output_dir("deform_crimp");
  const CliRun g = run_cli("deform_crimp_generate", "generate --preset sample -o " + shell_quote((dir / "sample.k").string()));
  REQUIRE(g.status == 0);
  const std::string sel = "152-164, 197-209, 242-254, 287-299, 332-344, 377-389, 422-434, 467-479";
  const std::string deform = "{\"op\": \"deform\", \"motion\": \"normal\", \"grab\": 293, \"distance\": 3, \"basis\": "
                             "\"cosine\", \"one_direction\": [1, 0, 0], \"damping\": 8}";
  std::ofstream(dir / "crimp.json", std::ios::binary)
      << ops("{\"op\": \"select\", \"expr\": \"" + sel + "\"}, " + deform + ", {\"op\": \"relax-local\", \"margin\": 2, \"merge\": true}");
  const CliRun r = run_cli("deform_crimp_run", "edit " + shell_quote((dir / "sample.k").string()) + " --script " +
                                                   shell_quote((dir / "crimp.json").string()) + " -o " +
                                                   shell_quote((dir / "crimp.k").string()) + " --report " +
                                                   shell_quote((dir / "crimp-report.json").string()));
  CAPTURE(r.err);
  CHECK(r.status == 0);  // no newly failing shell in the written deck
  const nlohmann::json j = nlohmann::json::parse(read_text(dir / "crimp-report.json"));
  const nlohmann::json& d = j["steps"][1]["deform"];
  CHECK(d["nodes_moved"].get<std::size_t>() == 66);
  CHECK(d["max_displacement"].get<double>() == doctest::Approx(3.0).epsilon(1e-9));
  CHECK(d["newly_failing"].get<std::size_t>() > 0);  // what the relaxation then takes back
  CHECK(j["quality_after"]["newly_failing"].get<std::size_t>() == 0);
  // One undo takes the deformation and its merged relaxation back: the input's bytes.
  std::ofstream(dir / "undo.json", std::ios::binary)
      << ops("{\"op\": \"select\", \"expr\": \"" + sel + "\"}, " + deform +
             ", {\"op\": \"relax-local\", \"margin\": 2, \"merge\": true}, {\"op\": \"undo\"}, {\"op\": \"select\", \"expr\": \"none\"}");
  const CliRun u = run_cli("deform_crimp_undo", "edit " + shell_quote((dir / "sample.k").string()) + " --script " +
                                                    shell_quote((dir / "undo.json").string()) + " -o " +
                                                    shell_quote((dir / "undone.k").string()));
  CAPTURE(u.err);
  REQUIRE(u.status == 0);
  CHECK(read_text(dir / "undone.k") == read_text(dir / "sample.k"));
}

TEST_CASE("deform script: a hinge on the held border turns the free half, without free ends it names the axis; a held S8 edge stays straight") {
  // The CalculiX S8 plate (10 x 5, free all round): its left half, x <= 5, selected.
  const fs::path deck = model_path("abaqus/edgeload.inp");
  Result<Document> doc = Document::open(deck);
  REQUIRE(doc.ok());
  const Model& m = doc->model();
  std::string expr;
  std::vector<std::uint32_t> left_edge;  // x = 0: corners and the mid-side nodes between them
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (m.nodes.x[i] > 5.0 + 1e-9 || m.nodes.x[i] < 0.0) continue;  // the springs' nodes lie at -0.1
    expr += (expr.empty() ? "" : ", ") + std::to_string(m.nodes.label[i]);
    if (m.nodes.x[i] == 0.0) left_edge.push_back(static_cast<std::uint32_t>(i));
  }
  REQUIRE(left_edge.size() == 31);
  const fs::path dir = output_dir("deform_axis");
  auto run = [&](const std::string& name, const std::string& deform) {
    const fs::path script = dir / (name + ".json"), out = dir / (name + ".inp");
    std::ofstream(script, std::ios::binary) << ops("{\"op\": \"select\", \"expr\": \"" + expr + "\"}, " + deform);
    const CliRun r = run_cli("deform_axis_" + name, "edit " + shell_quote(deck.string()) + " --script " +
                                                     shell_quote(script.string()) + " -o " + shell_quote(out.string()));
    return Run{r, out, {}};
  };
  const Run hinge = run("hinge", "{\"op\": \"deform\", \"motion\": \"rotate\", \"axis\": {\"point\": [5, 0, 0], "
                                 "\"direction\": [0, 1, 0]}, \"angle\": 10}");
  // A hinge (the axis along the held border x = 5, free ends on): the whole half turns by the
  // full 10 degrees, the free edge x = 0 to 5 (1 - cos) and +-5 sin from where it was.
  CAPTURE(hinge.cli.err);
  REQUIRE((hinge.cli.status == 0 || hinge.cli.status == 1));
  {
    Result<Document> turned = Document::open(hinge.out);
    REQUIRE(turned.ok());
    const double a = 10.0 * std::numbers::pi / 180.0;
    for (std::uint32_t i : left_edge) {
      CAPTURE(m.nodes.label[i]);
      CHECK(turned->model().nodes.x[i] == doctest::Approx(5.0 - 5.0 * std::cos(a)).epsilon(1e-6));
      CHECK(std::abs(turned->model().nodes.z[i] - m.nodes.z[i]) == doctest::Approx(5.0 * std::sin(a)).epsilon(1e-6));
    }
  }
  // Without free ends the same axis holds everything: refused, naming the axis.
  const Run refused = run("hinge_held", "{\"op\": \"deform\", \"motion\": \"rotate\", \"axis\": {\"point\": [5, 0, 0], "
                                        "\"direction\": [0, 1, 0]}, \"angle\": 10, \"free_ends\": false}");
  CAPTURE(refused.cli.err);
  CHECK(refused.cli.status == 2);
  CHECK(refused.cli.err.find("operation 2 (deform): field \"axis\": the selected row nearest the axis: node ") != std::string::npos);
  CHECK(refused.cli.err.find("held border") != std::string::npos);
  CHECK_FALSE(fs::exists(refused.out));
  // Free ends off: the free edge x = 0 holds, its mid-side nodes with its corners.
  const Run held = run("held", "{\"op\": \"deform\", \"motion\": \"rotate\", \"axis\": {\"point\": [2.5, 0, 0], "
                               "\"direction\": [0, 1, 0]}, \"angle\": 10, \"free_ends\": false}");
  CAPTURE(held.cli.err);
  REQUIRE((held.cli.status == 0 || held.cli.status == 1));
  Result<Document> after = Document::open(held.out);
  REQUIRE(after.ok());
  for (std::uint32_t i : left_edge) {
    CAPTURE(m.nodes.label[i]);
    CHECK(after->model().nodes.z[i] == m.nodes.z[i]);
  }
}

TEST_CASE("deform script: what is found only when relax-local runs still names its field, and nothing is written") {
  const fs::path dir = output_dir("deform_runtime_fields");
  Result<Document> doc = Document::open(car6());
  REQUIRE(doc.ok());
  const std::string g = std::to_string(inner_node(doc->model(), doc->model().find_part(1)));
  const std::string deform = "{\"op\": \"select\", \"expr\": \"part 1\"}, {\"op\": \"deform\", \"motion\": \"normal\", "
                             "\"grab\": " + g + ", \"distance\": 3}, ";
  auto run = [&](const std::string& name, const std::string& list) {
    const fs::path script = dir / (name + ".json"), out = dir / (name + ".k");
    std::ofstream(script, std::ios::binary) << ops(list);
    const CliRun r = run_cli("deform_fields_" + name, "edit " + shell_quote(car6().string()) + " --script " +
                                                      shell_quote(script.string()) + " -o " + shell_quote(out.string()));
    return Run{r, out, {}};
  };
  const Run region = run("region", deform + "{\"op\": \"relax-local\", \"region\": \"node 99999\"}");
  CAPTURE(region.cli.err);
  CHECK(region.cli.status == 2);
  CHECK(region.cli.err.find("operation 3 (relax-local): field \"region\": node 99999 is not in the model") != std::string::npos);
  CHECK_FALSE(fs::exists(region.out));
  // Node 1249 is on the rigid part 8, two parts away from part 1.
  const Run seed = run("seed", deform + "{\"op\": \"relax-local\", \"seed\": 1249}");
  CAPTURE(seed.cli.err);
  CHECK(seed.cli.status == 2);
  CHECK(seed.cli.err.find("operation 3 (relax-local): field \"seed\": ") != std::string::npos);
  CHECK_FALSE(fs::exists(seed.out));
}
