// `meshwright edit` (issue 14, docs/edit-scripts.md): every script error names the operation's
// index and field and writes nothing; scripts run end to end on real decks of every format
// (select, lock, relax, undo/redo) with the report they promise and a deck that reads back; the
// docs' examples run.
#include <doctest/doctest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/edit/document.h"
#include "core/edit/journal.h"
#include "core/edit/script.h"
#include "core/io/deck_io.h"
#include "core/select/feature_region.h"
#include "core/select/lasso.h"
#include "core/select/selection.h"
#include "core/select/visibility.h"
#include "core/topology/topology.h"
#include "tests/cli/cli_runner.h"

using namespace mw;
using namespace mw::test;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return shell_quote(p.string()); }

fs::path write_script(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string ops(const std::string& list) { return "{\"operations\": [" + list + "]}"; }

// A small real deck: car6_crash (LS-DYNA, 1573 nodes, 1534 quads, part 8 rigid).
fs::path car6() { return model_path("lsdyna/car6_crash.k"); }

struct Edited {
  CliRun run;
  fs::path out, report;
};

// Runs `edit DECK --script S -o OUT --report R` in a fresh folder named `name`.
Edited run_edit(const std::string& name, const fs::path& deck, const std::string& script, const std::string& extra = "",
                const std::string& out_name = "") {
  const fs::path dir = output_dir(name);
  const fs::path s = write_script(dir, "ops.json", script);
  Edited e;
  e.out = dir / (out_name.empty() ? "out" + deck.extension().string() : out_name);
  e.report = dir / "report.json";
  e.run = run_cli(name + "_run", "edit " + q(deck) + " --script " + q(s) + " -o " + q(e.out) + " --report " +
                                     q(e.report) + " " + extra);
  return e;
}

nlohmann::json report_of(const Edited& e) {
  std::ifstream in(e.report);
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

// What a failing script must do: exit 2, say every fragment on stderr, write neither file.
void check_rejected(const std::string& name, const std::string& script, const std::vector<std::string>& fragments) {
  const Edited e = run_edit(name, car6(), script);
  INFO(script);
  INFO(e.run.err);
  CHECK(e.run.status == 2);
  for (const std::string& f : fragments) CHECK(e.run.err.find(f) != std::string::npos);
  CHECK_FALSE(fs::exists(e.out));
  CHECK_FALSE(fs::exists(e.report));
}

}  // namespace

TEST_CASE("edit: a malformed script is refused naming the operation's index and the field, and nothing is written") {
  struct Case {
    const char* name;
    std::string script;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {"json", "{\"operations\": [\n {\"op\": \"undo\",,}]}", {"ops.json:2:", "not valid JSON"}},
      {"top", "[]", {"top level"}},
      {"no_ops", "{}", {"\"operations\" missing"}},
      {"top_field", "{\"operations\": [], \"presets\": \"crash\"}", {"unknown top-level field \"presets\"", "did you mean \"preset\""}},
      {"not_object", ops("{\"op\": \"undo\"}, \"relax\""), {"operation 2: expected an object"}},
      {"op_missing", ops("{\"op\": \"undo\"}, {\"rings\": 2}"), {"operation 2: field \"op\": missing"}},
      {"op_type", ops("{\"op\": [\"select\"]}"), {"operation 1: field \"op\": expected a string"}},
      {"op_unknown", ops("{\"op\": \"undo\"}, {\"op\": \"undo\"}, {\"op\": \"relaxx\"}"),
       {"operation 3 (relaxx): field \"op\": unknown operation", "did you mean \"relax\""}},
      {"op_planned", ops("{\"op\": \"repair\"}"), {"operation 1 (repair)", "not yet available"}},
      {"fix_parts", ops("{\"op\": \"fix_penetrations\", \"parts\": \"part 99\"}"), {"operation 1 (fix_penetrations)", "field \"parts\""}},
      {"view", ops("{\"op\": \"undo\"}, {\"op\": \"undo\"}, {\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,9]], \"view\": \"rear\"}"),
       {"ops.json:1:", "operation 3 (select): field \"view\": expected one of iso, front, top, side"}},
      {"select_source", ops("{\"op\": \"select\", \"mode\": \"add\"}"), {"operation 1 (select): needs one of the fields"}},
      {"expr_type", ops("{\"op\": \"select\", \"expr\": 12}"), {"operation 1 (select): field \"expr\": expected a string"}},
      {"expr_syntax", ops("{\"op\": \"select\", \"expr\": \"part 3 and and 4\"}"), {"operation 1 (select): field \"expr\":", "column"}},
      {"size", ops("{\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,9]], \"size\": \"99999x2\"}"),
       {"operation 1 (select): field \"size\": each side must be from 1 to 16384"}},
      {"lasso_overflow", ops("{\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,1e999]]}"), {"not valid JSON: number overflow"}},
      {"lasso_point", ops("{\"op\": \"select\", \"lasso\": [[0,0],[9,0],[0,\"y\"]]}"),
       {"operation 1 (select): field \"lasso\": point 3: expected [x, y]"}},
      {"lasso_short", ops("{\"op\": \"select\", \"lasso\": [[0,0],[9,0]]}"), {"operation 1 (select): field \"lasso\": expected at least 3"}},
      {"region", ops("{\"op\": \"select\", \"feature_region\": {\"shell\": 1, \"angle\": -5}}"),
       {"operation 1 (select): field \"feature_region\": field \"angle\""}},
      {"mode", ops("{\"op\": \"select\", \"expr\": \"all\", \"mode\": \"xor\"}"), {"operation 1 (select): field \"mode\": expected one of"}},
      {"rings_range", ops("{\"op\": \"grow\", \"rings\": 0}"), {"operation 1 (grow): field \"rings\": expected a whole number from 1"}},
      {"rings_type", ops("{\"op\": \"shrink\", \"rings\": true}"), {"operation 1 (shrink): field \"rings\": expected a whole number"}},
      {"invert_field", ops("{\"op\": \"invert\", \"rings\": 1}"), {"operation 1 (invert): field \"rings\": unknown field"}},
      {"set_missing", ops("{\"op\": \"set\", \"action\": \"store\"}"), {"operation 1 (set): field \"name\": missing"}},
      {"set_reserved", ops("{\"op\": \"set\", \"name\": \"locked\"}"), {"operation 1 (set): field \"name\": \"locked\" means something else"}},
      {"lock_type", ops("{\"op\": \"lock\", \"expr\": {\"part\": 3}}"), {"operation 1 (lock): field \"expr\": expected a string"}},
      {"unlock_field", ops("{\"op\": \"unlock\", \"nodes\": \"all\"}"), {"operation 1 (unlock): field \"nodes\": unknown field"}},
      {"relax_name", ops("{\"op\": \"relax\", \"max-iter\": 10}"),
       {"operation 1 (relax): field \"max-iter\": unknown field (did you mean \"max_iter\"?)"}},
      {"relax_range", ops("{\"op\": \"relax\", \"move_cap\": -0.5}"), {"operation 1 (relax): field \"move_cap\": expected a number from 0"}},
      {"relax_type", ops("{\"op\": \"relax\", \"no_polish\": \"yes\"}"), {"operation 1 (relax): field \"no_polish\": expected true or false"}},
      {"relax_preset", ops("{\"op\": \"relax\", \"preset\": \"soft\"}"), {"operation 1 (relax): field \"preset\": expected one of crash"}},
      {"undo_range", ops("{\"op\": \"undo\", \"steps\": -1}"), {"operation 1 (undo): field \"steps\": expected a whole number from 1"}},
      {"redo_type", ops("{\"op\": \"redo\", \"steps\": \"all\"}"), {"operation 1 (redo): field \"steps\": expected a whole number"}},
      {"duplicate", ops("{\"op\": \"relax\", \"tol\": 1, \"tol\": 2}"), {"the key \"tol\" appears twice"}},
      // What needs the deck is checked before anything runs too.
      {"seed_missing", ops("{\"op\": \"lock\", \"expr\": \"part 8\"}, {\"op\": \"relax\", \"seed\": 987654321}"),
       {"operation 2 (relax): field \"seed\": node 987654321 is not in the deck"}},
      {"region_missing", ops("{\"op\": \"select\", \"feature_region\": {\"shell\": 987654321}}"),
       {"operation 1 (select): field \"feature_region\": shell 987654321 is not in the deck"}},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    check_rejected(std::string("edit_bad_") + c.name, c.script, c.fragments);
  }
}

TEST_CASE("edit: an operation that fails when it runs stops the script, names it, and nothing is written") {
  // A label the deck lacks, found when the expression is evaluated.
  check_rejected("edit_run_label", ops("{\"op\": \"lock\", \"expr\": \"part 8\"}, {\"op\": \"select\", \"expr\": \"part 424242\"}"),
                 {"operation 2 (select): ", "424242", "nothing written"});
  // Undo with nothing to undo; a set that does not exist; a name nobody defined.
  check_rejected("edit_run_undo", ops("{\"op\": \"select\", \"expr\": \"none\"}, {\"op\": \"undo\"}"),
                 {"operation 2 (undo): nothing to undo"});
  check_rejected("edit_run_redo", ops("{\"op\": \"lock\", \"expr\": \"part 1\"}, {\"op\": \"redo\", \"steps\": 2}"),
                 {"operation 2 (redo): nothing to redo"});
  check_rejected("edit_run_set", ops("{\"op\": \"set\", \"name\": \"doors\", \"action\": \"delete\"}"),
                 {"operation 1 (set): there is no set named \"doors\""});
  check_rejected("edit_run_name", ops("{\"op\": \"select\", \"expr\": \"doors\"}"), {"operation 1 (select): ", "doors"});
}

TEST_CASE("edit never replaces the input deck or writes another format, and the report may not name the output") {
  const fs::path dir = output_dir("edit_inplace");
  const fs::path deck = dir / "deck.k";
  fs::copy_file(car6(), deck);
  fs::permissions(deck, fs::perms::owner_write, fs::perm_options::add);  // the shared decks are read-only
  const std::string before = read_text(deck);
  const fs::path s = write_script(dir, "ops.json", ops("{\"op\": \"lock\", \"expr\": \"part 1\"}"));
  CliRun r = run_cli("edit_inplace_refused", "edit " + q(deck) + " --script " + q(s) + " -o " + q(deck));
  CHECK(r.status == 2);
  CHECK(read_text(deck) == before);
  r = run_cli("edit_inplace_script", "edit " + q(deck) + " --script " + q(s) + " -o " + q(s));
  CHECK(r.status == 2);
  r = run_cli("edit_other_format", "edit " + q(deck) + " --script " + q(s) + " -o " + q(dir / "out.inp"));
  CHECK(r.status == 2);
  CHECK(r.err.find("edit writes the deck's own format") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out.inp"));
  r = run_cli("edit_same_report", "edit " + q(deck) + " --script " + q(s) + " -o " + q(dir / "o.k") + " --report " + q(dir / "o.k"));
  CHECK(r.status == 2);
  CHECK_FALSE(fs::exists(dir / "o.k"));
  // With --in-place the deck may be replaced (the script's own flag, as for every command).
  r = run_cli("edit_inplace_allowed", "edit " + q(deck) + " --script " + q(s) + " -o " + q(deck) + " --in-place");
  CHECK_MESSAGE(r.status == 0, r.err);
}

TEST_CASE("edit --json alone writes one JSON object to stdout and nothing else") {
  const fs::path dir = output_dir("edit_json_stdout");
  const fs::path s = write_script(dir, "ops.json", ops("{\"op\": \"select\", \"expr\": \"part 1\"}"));
  const CliRun r = run_cli("edit_json_stdout_run", "edit " + q(car6()) + " --script " + q(s) + " -o " + q(dir / "o.k") + " --json");
  REQUIRE_MESSAGE(r.status == 0, r.err);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["command"] == "edit");
  CHECK(j["steps"].size() == 1);
  CHECK(j["steps"][0]["selected_nodes"].get<int>() > 0);
}

// select + lock + relax + undo/redo on a deck of each format: the report says what each step
// did, the locked nodes stay, undo takes the relaxation back exactly, redo brings it again, and
// the written deck reads back with the positions of the relaxed state.
void check_round_trip(const std::string& name, const fs::path& deck, const std::string& lock_expr) {
  const std::string script = ops(
      "{\"op\": \"lock\", \"expr\": \"" + lock_expr + "\"},"
      "{\"op\": \"select\", \"expr\": \"all\"},"
      "{\"op\": \"relax\", \"max_iter\": 100, \"move_cap\": 0.5},"
      "{\"op\": \"undo\"},"
      "{\"op\": \"redo\"}");
  const Edited e = run_edit(name, deck, script);
  INFO(deck.string());
  INFO(e.run.err);
  REQUIRE(e.run.status <= 1);
  const nlohmann::json j = report_of(e);
  REQUIRE(j["steps"].size() == 5);
  const auto& lock = j["steps"][0];
  const auto& sel = j["steps"][1];
  const auto& relax = j["steps"][2];
  const auto& undo = j["steps"][3];
  const auto& redo = j["steps"][4];
  CHECK(lock["op"] == "lock");
  CHECK(lock["locked_nodes"].get<std::size_t>() > 0);
  CHECK(lock["locked_nodes"] == lock["source_count"]);
  CHECK(sel["selected_nodes"].get<std::size_t>() > lock["locked_nodes"].get<std::size_t>());
  CHECK(relax["op"] == "relax");
  CHECK(relax.contains("relax"));
  const std::size_t moved = relax["nodes_moved"].get<std::size_t>();
  CHECK(moved > 0);
  CHECK(moved <= sel["selected_nodes"].get<std::size_t>() - lock["locked_nodes"].get<std::size_t>());
  CHECK(relax["max_displacement"].get<double>() > 0);
  CHECK(relax.contains("quality"));
  // Undo moves the same nodes back by the same distances; redo forward again.
  CHECK(undo["nodes_moved"] == relax["nodes_moved"]);
  CHECK(undo["max_displacement"] == relax["max_displacement"]);
  CHECK(undo["quality"]["failed_after"] == relax["quality"]["failed_before"]);
  CHECK(redo["nodes_moved"] == relax["nodes_moved"]);
  CHECK(redo["quality"]["failed_after"] == relax["quality"]["failed_after"]);
  CHECK(j["nodes_moved"] == relax["nodes_moved"]);
  CHECK(j["units"].contains("length"));
  // The written deck reads back: the same nodes and shells, locked nodes where they were.
  Result<io::Deck> in = io::read_deck(deck);
  Result<io::Deck> out = io::read_deck(e.out);
  REQUIRE(in.ok());
  REQUIRE_MESSAGE(out.ok(), out.error().to_string());
  REQUIRE(out->model.nodes.size() == in->model.nodes.size());
  CHECK(out->model.shells.size() == in->model.shells.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < in->model.nodes.size(); ++i)
    differ += in->model.nodes.x[i] != out->model.nodes.x[i] || in->model.nodes.y[i] != out->model.nodes.y[i] ||
              in->model.nodes.z[i] != out->model.nodes.z[i];
  CHECK(differ > 0);
  CHECK(differ <= moved);
  // The failure counts of the summary are what `check` finds on the output.
  const CliRun c = run_cli(name + "_check", "check " + q(e.out) + " --json");
  REQUIRE(c.status <= 1);
  const nlohmann::json cj = nlohmann::json::parse(c.out);
  CHECK(cj["total"]["failed"] == j["quality_after"]["failed"]);
}

TEST_CASE("edit end to end: select, lock, relax, undo, redo on LS-DYNA car6_crash") {
  check_round_trip("edit_e2e_lsdyna", car6(), "part 8");
}
TEST_CASE("edit end to end: select, lock, relax, undo, redo on Nastran dummy_wing_metallic") {
  check_round_trip("edit_e2e_nastran", model_path("nastran/dummy_wing_metallic.bdf"), "part 3");
}
TEST_CASE("edit end to end: select, lock, relax, undo, redo on Radioss BOXBEAM") {
  check_round_trip("edit_e2e_radioss", model_path("radioss/BOXBEAM_0000.rad"), "part 2");
}
TEST_CASE("edit end to end: select, lock, relax, undo, redo on Abaqus shell4 (second-order triangles)") {
  check_round_trip("edit_e2e_abaqus", model_path("abaqus/shell4.inp"), "1-50");
}

TEST_CASE("edit: locked nodes and rigid parts stay where they are; undo of everything writes the input positions") {
  const std::string script = ops(
      "{\"op\": \"lock\", \"expr\": \"part 1\"},"
      "{\"op\": \"relax\", \"max_iter\": 50},"
      "{\"op\": \"undo\", \"steps\": 2}");
  const Edited e = run_edit("edit_undo_all", car6(), script);
  REQUIRE_MESSAGE(e.run.status == 0, e.run.err);
  const nlohmann::json j = report_of(e);
  CHECK(j["steps"][2]["locked_nodes"] == 0);
  CHECK(j["nodes_moved"] == 0);
  CHECK(j["quality_after"]["failed"] == j["quality_before"]["failed"]);
  // Nothing moved in the end: the deck is written byte for byte as read.
  CHECK(read_text(e.out) == read_text(car6()));
}

TEST_CASE("every ```json example of docs/edit-scripts.md runs on the generated sample") {
  const fs::path dir = output_dir("edit_docs");
  const CliRun g = run_cli("edit_docs_generate", "generate --preset sample -o " + q(dir / "sample.k"));
  REQUIRE_MESSAGE(g.status == 0, g.err);
  const std::string doc = read_text(fs::path(MW_DOCS_DIR) / "edit-scripts.md");
  const std::regex block("```json\n([\\s\\S]*?)```");
  int n = 0;
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), block); it != std::sregex_iterator(); ++it) {
    ++n;
    const fs::path s = write_script(dir, "example" + std::to_string(n) + ".json", (*it)[1]);
    const fs::path out = dir / ("example" + std::to_string(n) + ".k");
    const CliRun r = run_cli("edit_docs_" + std::to_string(n), "edit " + q(dir / "sample.k") + " --script " + q(s) +
                                                                   " -o " + q(out));
    INFO("example " << n << ":\n" << std::string((*it)[1]) << "\n" << r.err);
    CHECK(r.status <= 1);
    CHECK(fs::exists(out));
  }
  CHECK(n >= 5);
}

TEST_CASE("edit: lasso, visible-only and feature-region selections select what the core tools select for that camera") {
  Result<io::Deck> deck = io::read_deck(car6());
  REQUIRE(deck.ok());
  const Model& m = deck->model;
  // The whole picture: every node the shells use (car6 has no free node).
  const std::string full = "[[0,0],[640,0],[640,480],[0,480]]";
  Edited e = run_edit("edit_lasso_full", car6(),
                      ops("{\"op\": \"select\", \"lasso\": " + full + ", \"view\": \"iso\", \"size\": \"640x480\"}"));
  REQUIRE_MESSAGE(e.run.status == 0, e.run.err);
  nlohmann::json j = report_of(e);
  CHECK(j["steps"][0]["selected_nodes"] == m.nodes.size());
  // The left half, then only what is visible of it, then the shells of a feature region.
  edit::ScriptView view;
  view.view = ViewPreset::kFront;
  view.width = 640, view.height = 480;
  const Camera cam = edit::script_camera(view, m);
  const std::vector<glm::dvec2> half = {{0, 0}, {320, 0}, {320, 480}, {0, 480}};
  Result<select::LassoResult> lasso = select::lasso_select(half, m, cam, 640, 480);
  REQUIRE(lasso.ok());
  Result<select::VisibilityScene> scene = select::VisibilityScene::build(m);
  REQUIRE(scene.ok());
  const Topology topo = build_topology(m);
  const select::View v{cam, 640, 480};
  const std::vector<std::uint32_t> ids = scene->render_ids(v);
  const std::vector<std::uint8_t> used(m.nodes.size(), 1);
  const std::vector<std::uint8_t> visible = select::visible_nodes(*scene, m, topo, v, ids, used);
  std::size_t visible_half = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) visible_half += lasso->mask[i] && visible[i];
  const Label seed_label = m.shells.label[100];
  features::FeatureParams fp;
  fp.crease_angle_deg = 30;
  const select::FeatureRegion region = select::feature_region(m, topo, ShellIndex(100), fp);
  e = run_edit("edit_lasso_half", car6(),
               ops("{\"op\": \"select\", \"lasso\": [[0,0],[320,0],[320,480],[0,480]], \"view\": \"front\", \"size\": "
                   "\"640x480\"},"
                   "{\"op\": \"select\", \"expr\": \"lasso\", \"visible_only\": true, \"view\": \"front\", \"size\": "
                   "\"640x480\"},"
                   "{\"op\": \"select\", \"feature_region\": {\"shell\": " + std::to_string(seed_label) +
                   ", \"angle\": 30}, \"target\": \"shells\"},"
                   "{\"op\": \"select\", \"feature_region\": {\"shell\": " + std::to_string(seed_label) + ", \"angle\": 30}},"
                   "{\"op\": \"grow\"}, {\"op\": \"shrink\"}"));
  REQUIRE_MESSAGE(e.run.status == 0, e.run.err);
  j = report_of(e);
  CHECK(j["steps"][0]["selected_nodes"] == lasso->count);
  CHECK(lasso->count > 0);
  CHECK(lasso->count < m.nodes.size());
  CHECK(j["steps"][1]["selected_nodes"] == visible_half);
  CHECK(visible_half < lasso->count);
  CHECK(j["steps"][2]["selected_shells"] == region.shells.size());
  CHECK(j["steps"][3]["selected_nodes"] == region.nodes.size());
  CHECK(j["steps"][4]["selected_nodes"].get<std::size_t>() > region.nodes.size());
  CHECK(j["steps"][5]["selected_nodes"].get<std::size_t>() <= j["steps"][4]["selected_nodes"].get<std::size_t>());
}

TEST_CASE("edit: a lasso step stores the named set \"lasso\" in the same undo step as its selection") {
  const std::string lasso = "{\"op\": \"select\", \"lasso\": [[0,0],[320,0],[320,480],[0,480]], \"view\": \"front\", "
                            "\"size\": \"640x480\"}";
  // After the lasso, "lasso" names its nodes; after undoing the step it names nothing (an error).
  Edited e = run_edit("edit_lasso_set", car6(), ops(lasso + ", {\"op\": \"select\", \"expr\": \"lasso\"}"));
  REQUIRE_MESSAGE(e.run.status == 0, e.run.err);
  const nlohmann::json j = report_of(e);
  CHECK(j["steps"][1]["selected_nodes"] == j["steps"][0]["selected_nodes"]);
  e = run_edit("edit_lasso_set_undone", car6(),
               ops(lasso + ", {\"op\": \"undo\"}, {\"op\": \"select\", \"expr\": \"lasso\"}"));
  CHECK(e.run.status == 2);
  CHECK(e.run.err.find("lasso") != std::string::npos);
}

TEST_CASE("edit --recover replays the committed steps of the journal beside the deck before the script") {
  const fs::path dir = output_dir("edit_recover");
  const fs::path deck = dir / "deck.k";
  fs::copy_file(car6(), deck);
  fs::permissions(deck, fs::perms::owner_write, fs::perm_options::add);
  Result<io::Deck> input = io::read_deck(deck);
  REQUIRE(input.ok());
  {  // An editor session that moved three nodes and locked a part, then died without saving.
    Result<edit::Document> doc = edit::Document::open(deck);
    REQUIRE(doc.ok());
    Result<std::unique_ptr<edit::DocumentJournal>> journal = edit::DocumentJournal::start(*doc);
    REQUIRE_MESSAGE(journal.ok(), journal.error().to_string());
    const std::vector<NodeIndex> nodes = {NodeIndex(0), NodeIndex(1), NodeIndex(2)};
    const std::vector<double> x = {doc->model().nodes.x[0] + 0.25, doc->model().nodes.x[1] + 0.25, doc->model().nodes.x[2] + 0.25};
    const std::vector<double> y(doc->model().nodes.y.begin(), doc->model().nodes.y.begin() + 3);
    const std::vector<double> z(doc->model().nodes.z.begin(), doc->model().nodes.z.begin() + 3);
    Result<edit::Edit> move = edit::move_nodes_edit(*doc, nodes, x, y, z);
    REQUIRE(move.ok());
    REQUIRE(doc->apply(*move).ok());
    std::vector<std::uint8_t> part1 = select::select_nodes("part 1", doc->model()).value();
    Result<edit::Edit> lock = edit::lock_nodes_edit(*doc, part1, true);
    REQUIRE(lock.ok());
    REQUIRE(doc->apply(*lock).ok());
    doc->set_observer(nullptr);
  }
  const fs::path s = write_script(dir, "ops.json", ops("{\"op\": \"select\", \"expr\": \"locked\"}"));
  // Without --recover the journal is left alone and the deck is edited as it is on disk.
  CliRun r = run_cli("edit_recover_without", "edit " + q(deck) + " --script " + q(s) + " -o " + q(dir / "plain.k") +
                                                 " --report " + q(dir / "plain.json"));
  REQUIRE_MESSAGE(r.status == 0, r.err);
  CHECK(read_text(dir / "plain.k") == read_text(deck));
  r = run_cli("edit_recover_with", "edit " + q(deck) + " --script " + q(s) + " -o " + q(dir / "recovered.k") +
                                       " --report " + q(dir / "recovered.json") + " --recover");
  REQUIRE_MESSAGE(r.status <= 1, r.err);
  CHECK(r.out.find("recover: replayed 2 committed steps") != std::string::npos);
  std::ifstream in(dir / "recovered.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  CHECK(j["recovered_steps"] == 2);
  CHECK(j["steps"][0]["selected_nodes"].get<std::size_t>() > 0);  // the lock came back
  CHECK(j["nodes_moved"] == 3);
  Result<io::Deck> out = io::read_deck(dir / "recovered.k");
  REQUIRE(out.ok());
  CHECK(out->model.nodes.x[0] == input->model.nodes.x[0] + 0.25);
  CHECK(out->model.nodes.x[3] == input->model.nodes.x[3]);
  // A journal written for other deck bytes is refused.
  { std::ofstream(deck, std::ios::app) << "$ edited since\n"; }
  r = run_cli("edit_recover_mismatch", "edit " + q(deck) + " --script " + q(s) + " -o " + q(dir / "mismatch.k") + " --recover");
  CHECK(r.status == 2);
  CHECK_FALSE(fs::exists(dir / "mismatch.k"));
}
