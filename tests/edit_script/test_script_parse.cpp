// Edit scripts (core/edit/script.h): what parses, and for each kind of mistake (every operation,
// every field kind: missing, wrong type, out of range, unknown value, unknown field) an error
// that names the operation's index and the field. The examples of docs/edit-scripts.md parse.
#include <doctest/doctest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "core/edit/script.h"
#include "tests/support/test_paths.h"

using namespace mw;
using namespace mw::edit;

namespace {

Script parse_ok(const std::string& text) {
  Result<Script> s = parse_script(text, "ops.json");
  INFO(text);
  if (!s) INFO(s.error().to_string());
  REQUIRE(s.ok());
  return std::move(*s);
}

// The error's text (file:line:col: message), which must contain every fragment.
std::string parse_error(const std::string& text) {
  Result<Script> s = parse_script(text, "ops.json");
  INFO(text);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code == ErrorCode::kParse);
  return s.error().to_string();
}

std::string ops(const std::string& list) { return "{\"operations\": [" + list + "]}"; }

void check_error(const std::string& list, std::initializer_list<const char*> fragments) {
  const std::string text = ops(list);
  const std::string e = parse_error(text);
  INFO(e);
  for (const char* f : fragments) CHECK(e.find(f) != std::string::npos);
}

}  // namespace

TEST_CASE("a script with every operation parses into the model with its fields and defaults") {
  const Script s = parse_ok(R"({
    "version": 1, "preset": "crash-openradioss", "unit": "mm", "target_size": 4,
    "comment": "all of them",
    "operations": [
      {"op": "select", "expr": "part 3", "mode": "add", "comment": "the pillar"},
      {"op": "select", "lasso": [[10, 10], [200, 10], [100.5, 150]], "view": "front", "size": "640x480",
       "ortho": true, "visible_only": true, "mode": "intersect"},
      {"op": "select", "feature_region": {"shell": 77, "angle": 30}, "target": "shells"},
      {"op": "select", "expr": "all", "visible_only": true},
      {"op": "grow", "rings": 2},
      {"op": "shrink"},
      {"op": "invert", "target": "shells"},
      {"op": "set", "name": "door_1", "target": "nodes"},
      {"op": "set", "name": "door_1", "action": "delete"},
      {"op": "lock", "expr": "part 1"},
      {"op": "unlock"},
      {"op": "relax", "move_cap": 0, "seed": 1234, "max_iter": 50, "tol": 0.01, "preset": "crash",
       "no_polish": true, "crease": 20, "select": "selected except locked"},
      {"op": "undo", "steps": 2},
      {"op": "redo"}
    ]})");
  CHECK(s.preset == "crash-openradioss");
  REQUIRE(s.unit);
  CHECK(*s.unit == LengthUnit::kMillimetre);
  CHECK(s.target_size == 4);
  REQUIRE(s.steps.size() == 14);
  CHECK(s.steps[0].index == 1);
  CHECK(s.steps[0].line == 5);
  const auto& sel = std::get<SelectOp>(s.steps[0].op);
  CHECK(sel.source == SelectOp::Source::kExpression);
  CHECK(sel.expression == "part 3");
  CHECK(sel.mode == SelectCombine::kAdd);
  const auto& lasso = std::get<SelectOp>(s.steps[1].op);
  CHECK(lasso.source == SelectOp::Source::kLasso);
  REQUIRE(lasso.lasso.size() == 3);
  CHECK(lasso.lasso[2][0] == 100.5);
  CHECK(lasso.view.view == ViewPreset::kFront);
  CHECK(lasso.view.width == 640);
  CHECK(lasso.view.height == 480);
  CHECK(lasso.view.ortho);
  CHECK(lasso.visible_only);
  CHECK(lasso.mode == SelectCombine::kIntersect);
  const auto& region = std::get<SelectOp>(s.steps[2].op);
  CHECK(region.region_shell == 77);
  CHECK(region.region_angle_deg == 30);
  CHECK(region.target == SelectTarget::kShells);
  CHECK_FALSE(std::get<SelectOp>(s.steps[3].op).view.view.has_value());  // render's default view
  CHECK(std::get<GrowOp>(s.steps[4].op).rings == 2);
  CHECK(std::get<GrowOp>(s.steps[5].op).shrink);
  CHECK(std::get<GrowOp>(s.steps[5].op).rings == 1);
  CHECK(std::get<InvertOp>(s.steps[6].op).target == SelectTarget::kShells);
  CHECK_FALSE(std::get<SetOp>(s.steps[7].op).remove);
  CHECK(std::get<SetOp>(s.steps[8].op).remove);
  CHECK(std::get<LockOp>(s.steps[9].op).lock);
  CHECK(std::get<LockOp>(s.steps[9].op).expression == "part 1");
  CHECK_FALSE(std::get<LockOp>(s.steps[10].op).lock);
  const auto& relax = std::get<RelaxOp>(s.steps[11].op);
  CHECK(relax.move_cap == 0);
  REQUIRE(relax.seed);
  CHECK(*relax.seed == 1234);
  CHECK(relax.hierarchical);  // a seed implies it, as in `meshwright relax --seed`
  CHECK(relax.max_iter == 50);
  CHECK(relax.no_polish);
  CHECK(relax.polish_cap == 1.2);  // the relax command's default
  CHECK(std::get<UndoOp>(s.steps[12].op).steps == 2);
  CHECK(std::get<UndoOp>(s.steps[13].op).redo);
}

TEST_CASE("an empty list of operations is a script") {
  CHECK(parse_ok(ops("")).steps.empty());
  CHECK(parse_ok(ops("")).preset == "crash");
}

TEST_CASE("script errors: not JSON, or not the script's shape, names the line and column") {
  CHECK(parse_error("{\"operations\": [\n  {\"op\": \"undo\",}\n]}").find("ops.json:2:") == 0);
  CHECK(parse_error("").find("not valid JSON") != std::string::npos);
  CHECK(parse_error("[1, 2]").find("top level") != std::string::npos);
  CHECK(parse_error("{}").find("\"operations\" missing") != std::string::npos);
  CHECK(parse_error("{\"operations\": {}}").find("expected an array") != std::string::npos);
  CHECK(parse_error("{\"operations\": [], \"operation\": []}").find("unknown top-level field \"operation\"") !=
        std::string::npos);
  CHECK(parse_error("{\"version\": 2, \"operations\": []}").find("version 1") != std::string::npos);
  CHECK(parse_error("{\"preset\": \"soft\", \"operations\": []}").find("field \"preset\"") != std::string::npos);
  CHECK(parse_error("{\"unit\": \"furlong\", \"operations\": []}").find("mm, cm, m, in, ft") != std::string::npos);
  CHECK(parse_error("{\"target_size\": -1, \"operations\": []}").find("positive") != std::string::npos);
  // Hostile shapes: duplicate keys (nlohmann would keep the last), deep nesting.
  CHECK(parse_error(ops("{\"op\": \"undo\", \"op\": \"redo\"}")).find("appears twice") != std::string::npos);
  std::string deep = ops("{\"op\": \"undo\", \"comment\": " + std::string(1000, '[') + std::string(1000, ']') + "}");
  CHECK(parse_error(deep).find("nested deeper") != std::string::npos);
}

TEST_CASE("script errors: an operation that is not an object, has no op, or an unknown or planned op") {
  check_error("{\"op\": \"undo\"}, 3", {"ops.json:1:", "operation 2: expected an object"});
  check_error("{\"steps\": 1}", {"operation 1: field \"op\": missing"});
  check_error("{\"op\": 7}", {"operation 1: field \"op\": expected a string"});
  check_error("{\"op\": \"undo\"}, {\"op\": \"selct\", \"expr\": \"all\"}",
              {"operation 2 (selct): field \"op\": unknown operation \"selct\" (did you mean \"select\"?)"});
  check_error("{\"op\": \"repair\"}", {"operation 1 (repair)", "not yet available"});
}

TEST_CASE("fix_penetrations: its fields parse, with ranges and expressions checked") {
  Result<Script> s = parse_script(ops("{\"op\": \"fix_penetrations\", \"parts\": \"part 2\", \"against\": \"part 1\", "
                                      "\"lock\": \"part 3\", \"min_depth\": 0.05, \"margin\": 0.02, \"max_iterations\": 4, "
                                      "\"allow_worse\": true}"),
                                  "ops.json");
  REQUIRE(s.ok());
  REQUIRE(s->steps.size() == 1);
  const auto* op = std::get_if<FixPenetrationsOp>(&s->steps[0].op);
  REQUIRE(op != nullptr);
  CHECK(op->parts == "part 2");
  CHECK(op->against == "part 1");
  CHECK(op->lock == "part 3");
  CHECK(op->min_depth == 0.05);
  CHECK(op->margin == 0.02);
  CHECK(op->max_iterations == 4);
  CHECK(op->allow_worse);
  // Defaults: everything against everything, the default margin and ten iterations.
  Result<Script> d = parse_script(ops("{\"op\": \"fix_penetrations\"}"), "ops.json");
  REQUIRE(d.ok());
  const auto* dop = std::get_if<FixPenetrationsOp>(&d->steps[0].op);
  REQUIRE(dop != nullptr);
  CHECK(dop->parts.empty());
  CHECK(dop->margin < 0);
  CHECK(dop->max_iterations == 10);
  CHECK_FALSE(dop->allow_worse);
  check_error("{\"op\": \"fix_penetrations\", \"min_depth\": -1}", {"operation 1 (fix_penetrations): field \"min_depth\""});
  check_error("{\"op\": \"fix_penetrations\", \"max_iterations\": 1e9}", {"field \"max_iterations\""});
  check_error("{\"op\": \"fix_penetrations\", \"parts\": \"part (\"}", {"field \"parts\": "});
  check_error("{\"op\": \"fix_penetrations\", \"margn\": 0.1}", {"unknown field", "did you mean \"margin\""});
  check_error("{\"op\": \"fix_penetrations\", \"allow_worse\": 1}", {"field \"allow_worse\": expected true or false"});
}

TEST_CASE("script errors: select") {
  // missing source, two sources
  check_error("{\"op\": \"select\"}", {"operation 1 (select): needs one of the fields \"expr\""});
  check_error("{\"op\": \"select\", \"expr\": \"all\", \"lasso\": [[0,0],[1,0],[0,1]]}", {"takes only one"});
  // wrong type, empty, syntax (with the expression's own column)
  check_error("{\"op\": \"select\", \"expr\": 3}", {"operation 1 (select): field \"expr\": expected a string, got a number 3"});
  check_error("{\"op\": \"select\", \"expr\": \"\"}", {"field \"expr\": must not be empty"});
  check_error("{\"op\": \"select\", \"expr\": \"part 3 and (\"}", {"field \"expr\": ", "(column 13)"});
  // the brief's example: an unknown view
  check_error("{\"op\": \"undo\"}, {\"op\": \"undo\"}, {\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,9]], \"view\": \"back\"}",
              {"operation 3 (select): field \"view\": expected one of iso, front, top, side"});
  check_error("{\"op\": \"select\", \"expr\": \"all\", \"view\": \"iso\"}", {"field \"view\": only with \"lasso\""});
  check_error("{\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,9]], \"size\": \"0x10\"}", {"field \"size\": each side"});
  check_error("{\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,9]], \"size\": \"big\"}", {"field \"size\": must be WxH"});
  check_error("{\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,9]], \"size\": 1024}", {"field \"size\": expected a string"});
  check_error("{\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,9]], \"ortho\": 1}", {"field \"ortho\": expected true or false"});
  check_error("{\"op\": \"select\", \"lasso\": [[0,0],[9,0]]}", {"field \"lasso\": expected at least 3 points"});
  check_error("{\"op\": \"select\", \"lasso\": \"circle\"}", {"field \"lasso\": expected an array"});
  check_error("{\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0]]}", {"field \"lasso\": point 3: expected [x, y]"});
  check_error("{\"op\": \"select\", \"lasso\": [[0,0],[9,\"a\"],[0,1]]}", {"point 2"});
  check_error("{\"op\": \"select\", \"feature_region\": 12}", {"field \"feature_region\": expected an object"});
  check_error("{\"op\": \"select\", \"feature_region\": {\"angle\": 10}}", {"field \"feature_region\": field \"shell\" missing"});
  check_error("{\"op\": \"select\", \"feature_region\": {\"shell\": -4}}", {"field \"shell\": expected a shell label"});
  check_error("{\"op\": \"select\", \"feature_region\": {\"shell\": 4, \"angle\": 200}}", {"field \"angle\": expected degrees"});
  check_error("{\"op\": \"select\", \"feature_region\": {\"shell\": 4, \"crease\": 20}}", {"unknown field \"crease\""});
  check_error("{\"op\": \"select\", \"expr\": \"all\", \"mode\": \"union\"}",
              {"field \"mode\": expected one of replace, add, subtract, intersect, got \"union\""});
  check_error("{\"op\": \"select\", \"expr\": \"all\", \"target\": \"parts\"}", {"field \"target\": expected one of nodes, shells"});
  check_error("{\"op\": \"select\", \"expr\": \"all\", \"visible_only\": \"yes\"}", {"field \"visible_only\": expected true or false"});
  check_error("{\"op\": \"select\", \"expr\": \"all\", \"modes\": \"add\"}",
              {"field \"modes\": unknown field (did you mean \"mode\"?)", "the fields of select are"});
}

TEST_CASE("script errors: grow, shrink, invert, set, lock, unlock, undo, redo") {
  check_error("{\"op\": \"grow\", \"rings\": 0}", {"operation 1 (grow): field \"rings\": expected a whole number from 1 to"});
  check_error("{\"op\": \"shrink\", \"rings\": 1.5}", {"operation 1 (shrink): field \"rings\": expected a whole number"});
  check_error("{\"op\": \"grow\", \"rings\": \"2\"}", {"field \"rings\": expected a whole number", "a string"});
  check_error("{\"op\": \"grow\", \"ring\": 2}", {"field \"ring\": unknown field (did you mean \"rings\"?)"});
  check_error("{\"op\": \"invert\", \"target\": 1}", {"operation 1 (invert): field \"target\""});
  check_error("{\"op\": \"invert\", \"mode\": \"add\"}", {"operation 1 (invert): field \"mode\": unknown field"});
  check_error("{\"op\": \"set\"}", {"operation 1 (set): field \"name\": missing"});
  check_error("{\"op\": \"set\", \"name\": 5}", {"field \"name\": expected a string"});
  check_error("{\"op\": \"set\", \"name\": \"my set\"}", {"field \"name\": expected a word"});
  check_error("{\"op\": \"set\", \"name\": \"selected\"}", {"field \"name\": \"selected\" means something else"});
  check_error("{\"op\": \"set\", \"name\": \"Part\"}", {"means something else"});
  check_error("{\"op\": \"set\", \"name\": \"" + std::string(65, 'a') + "\"}", {"field \"name\": longer than 64"});
  check_error("{\"op\": \"set\", \"name\": \"a\", \"action\": \"rename\"}", {"field \"action\": expected one of store, delete"});
  check_error("{\"op\": \"lock\", \"expr\": [1]}", {"operation 1 (lock): field \"expr\": expected a string"});
  check_error("{\"op\": \"unlock\", \"expr\": \"part\"}", {"operation 1 (unlock): field \"expr\": ", "column"});
  check_error("{\"op\": \"lock\", \"select\": \"all\"}", {"operation 1 (lock): field \"select\": unknown field"});
  check_error("{\"op\": \"undo\", \"steps\": 0}", {"operation 1 (undo): field \"steps\": expected a whole number from 1"});
  check_error("{\"op\": \"redo\", \"steps\": 1e300}", {"operation 1 (redo): field \"steps\""});
  check_error("{\"op\": \"redo\", \"steps\": 99999999999999999999}", {"operation 1 (redo): field \"steps\""});
}

TEST_CASE("script errors: relax takes the relax command's settings by their names") {
  check_error("{\"op\": \"relax\", \"move-cap\": 0.3}",
              {"operation 1 (relax): field \"move-cap\": unknown field (did you mean \"move_cap\"?)"});
  check_error("{\"op\": \"relax\", \"move_cap\": -1}", {"field \"move_cap\": expected a number from 0 to 1000000, got -1"});
  check_error("{\"op\": \"relax\", \"move_cap\": \"big\"}", {"field \"move_cap\": expected a number, got a string"});
  check_error("{\"op\": \"relax\", \"polish_cap\": 0.5}", {"field \"polish_cap\": expected a number from 1 to 100"});
  check_error("{\"op\": \"relax\", \"tol\": 0}", {"field \"tol\": expected a number above 0"});
  check_error("{\"op\": \"relax\", \"crease\": 181}", {"field \"crease\": expected a number from 0 to 180"});
  check_error("{\"op\": \"relax\", \"corner\": null}", {"field \"corner\": expected a number, got null"});
  check_error("{\"op\": \"relax\", \"max_iter\": -3}", {"field \"max_iter\": expected a whole number from 0"});
  check_error("{\"op\": \"relax\", \"seed\": \"12\"}", {"field \"seed\": expected a whole number from 1"});
  check_error("{\"op\": \"relax\", \"seed\": 0}", {"field \"seed\""});
  check_error("{\"op\": \"relax\", \"hierarchical\": \"true\"}", {"field \"hierarchical\": expected true or false"});
  check_error("{\"op\": \"relax\", \"preset\": \"gentle\"}", {"field \"preset\": expected one of crash, crash-openradioss"});
  check_error("{\"op\": \"relax\", \"target_size\": 0}", {"field \"target_size\": expected a number above 0"});
  check_error("{\"op\": \"relax\", \"select\": \"part 3 or\"}", {"field \"select\": ", "column"});
  check_error("{\"op\": \"relax\", \"unlock\": \"\"}", {"field \"unlock\": must not be empty"});
  for (const char* flag : {"no_part_borders", "paper_rest_length", "no_polish", "no_guard", "allow_new_failures",
                           "ignore_part_wide_failures", "relax_coarse_parts"})
    check_error(std::string("{\"op\": \"relax\", \"") + flag + "\": 1}", {"field \"", flag, "expected true or false"});
}

TEST_CASE("script errors point at the operation's field: line and column") {
  const std::string text = "{\"operations\": [\n  {\"op\": \"undo\"},\n  {\"op\": \"relax\",\n   \"tol\": -1}\n]}";
  const std::string e = parse_error(text);
  CHECK(e.find("ops.json:4:4: operation 2 (relax): field \"tol\"") == 0);
}

TEST_CASE("validate_script: seeds and feature-region shells must be in the deck") {
  Model m;
  m.nodes.label = {10, 11, 12};
  m.nodes.x = m.nodes.y = m.nodes.z = {0, 1, 0};
  m.nodes.flags.assign(3, 0);
  m.shells.label = {5};
  m.shells.nodes = {{0, 1, 2, 2}};
  const Script good = parse_ok(ops("{\"op\": \"relax\", \"seed\": 11}, {\"op\": \"select\", \"feature_region\": {\"shell\": 5}}"));
  CHECK(validate_script(good, m).ok());
  const Script bad_seed = parse_ok(ops("{\"op\": \"undo\"}, {\"op\": \"relax\", \"seed\": 99}"));
  Status s = validate_script(bad_seed, m);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().to_string().find("operation 2 (relax): field \"seed\": node 99 is not in the deck") != std::string::npos);
  const Script bad_shell = parse_ok(ops("{\"op\": \"select\", \"feature_region\": {\"shell\": 6}}"));
  s = validate_script(bad_shell, m);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().to_string().find("operation 1 (select): field \"feature_region\": shell 6 is not in the deck") !=
        std::string::npos);
}

TEST_CASE("load_script refuses what is not a regular file and reads one that is") {
  CHECK_FALSE(load_script("/nonexistent/ops.json").ok());
  CHECK_FALSE(load_script("/dev/null").ok());
  const auto dir = test::output_dir("load_script");
  { std::ofstream(dir / "ops.json") << ops("{\"op\": \"undo\"}"); }
  Result<Script> s = load_script(dir / "ops.json");
  REQUIRE(s.ok());
  CHECK(s->steps.size() == 1);
}

TEST_CASE("every ```json example of docs/edit-scripts.md parses") {
  std::ifstream in(std::string(MW_DOCS_DIR) + "/edit-scripts.md");
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const std::regex block("```json\n([\\s\\S]*?)```");
  int n = 0;
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), block); it != std::sregex_iterator(); ++it, ++n) {
    const std::string text = (*it)[1];
    INFO("example " << n + 1 << ":\n" << text);
    Result<Script> s = parse_script(text, "example.json");
    if (!s) INFO(s.error().to_string());
    CHECK(s.ok());
  }
  CHECK(n >= 5);
}

TEST_CASE("a relax step's defaults are the relax command's: relax_params of an empty step is RelaxParams{}") {
  const relax::RelaxParams p = relax_params(RelaxOp{});
  const relax::RelaxParams d;
  CHECK(p.features.crease_angle_deg == d.features.crease_angle_deg);
  CHECK(p.features.corner_angle_deg == d.features.corner_angle_deg);
  CHECK(p.features.part_borders == d.features.part_borders);
  CHECK(p.method == d.method);
  CHECK(p.rest_length == d.rest_length);
  CHECK(p.max_iterations == d.max_iterations);
  CHECK(p.tolerance == d.tolerance);
  CHECK(p.move_cap == d.move_cap);
  CHECK(p.polish_cap == d.polish_cap);
  CHECK(p.polish == d.polish);
  CHECK(p.guard == d.guard);
  CHECK(p.guard_ignores_part_wide_failures == d.guard_ignores_part_wide_failures);
  CHECK(p.guard_holds_passing == d.guard_holds_passing);
  CHECK(p.relax_coarse_parts == d.relax_coarse_parts);
  // And each flag reaches its parameter.
  const Script s = parse_ok(ops("{\"op\": \"relax\", \"hierarchical\": true, \"paper_rest_length\": true, \"no_polish\": true, "
                                "\"no_guard\": true, \"allow_new_failures\": true, \"no_part_borders\": true, "
                                "\"ignore_part_wide_failures\": true, \"relax_coarse_parts\": true, \"move_cap\": 2, "
                                "\"polish_cap\": 3, \"tol\": 0.5, \"max_iter\": 7, \"crease\": 25, \"corner\": 60}"));
  const relax::RelaxParams q = relax_params(std::get<RelaxOp>(s.steps[0].op));
  CHECK(q.method == relax::Method::kHierarchical);
  CHECK(q.rest_length == relax::RestLength::kAverage);
  CHECK_FALSE(q.polish);
  CHECK_FALSE(q.guard);
  CHECK_FALSE(q.guard_holds_passing);
  CHECK_FALSE(q.features.part_borders);
  CHECK(q.guard_ignores_part_wide_failures);
  CHECK(q.relax_coarse_parts);
  CHECK(q.move_cap == 2);
  CHECK(q.polish_cap == 3);
  CHECK(q.tolerance == 0.5);
  CHECK(q.max_iterations == 7);
  CHECK(q.features.crease_angle_deg == 25);
  CHECK(q.features.corner_angle_deg == 60);
}
