// The editor's session script (editor/app/session_script.h), recent files and open dialog
// listing (recent_files.h) and the two views' states (views.h), without a window: the steps made
// by the manipulator (arrow with relax on release, ring rotation, exact rotation) and the
// relaxation panel (R) are
// written as a `meshwright edit` script; running it (core/edit/script.h, run_script) on the
// deck as opened gives the same model bit for bit. Undone steps are left out; a step with no
// script operation is named, never dropped silently; hostile targets are refused.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/edit/document.h"
#include "core/edit/relax_operation.h"
#include "core/edit/script.h"
#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/model/units.h"
#include "core/quality/criteria.h"
#include "editor/app/deform_tool.h"
#include "editor/app/recent_files.h"
#include "editor/app/relax_panel.h"
#include "editor/app/session_script.h"
#include "editor/app/views.h"

using namespace mw;
using namespace mw::editor;

namespace {

std::filesystem::path rail(const std::string& folder) {
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / folder;
  std::filesystem::create_directories(dir);
  generate::Options o;
  o.preset = generate::Preset::kRail;
  o.noise = 0.3;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const auto deck = dir / "rail.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck).ok());
  return deck;
}

NodeIndex node_labelled(const Model& m, Label l) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes.label[i] == l) return NodeIndex(std::uint32_t(i));
  FAIL("no node labelled " << l);
  return {};
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

quality::Criteria criteria_of(const Model& m) {
  quality::Criteria c = quality::crash_preset();
  quality::scale_lengths(c, 1.0 / mm_per_unit(resolve_length_unit(m, std::nullopt).length));
  return c;
}

}  // namespace

TEST_CASE("session script: the manipulator's and R's steps replay through meshwright edit's runner bit for bit") {
  const auto deck = rail("session_script");
  Result<edit::Document> opened = edit::Document::open(deck);
  REQUIRE(opened.ok());
  edit::Document& doc = *opened;
  const quality::Criteria criteria = criteria_of(doc.model());
  SessionRecorder recorder;
  recorder.start(doc);
  DeformTool tool;

  // 1. The arrow dragged 12 mm, relaxed on release (one step: deform + relax).
  DeformPanel panel;
  panel.weights.basis = deform::Basis::kCosine;
  panel.weights.plateau = 0.25;
  REQUIRE(tool.lock(doc, node_labelled(doc.model(), 2988)).ok());
  REQUIRE(tool.press(doc, Handle::kArrow, panel, criteria).ok());
  REQUIRE(tool.drag({7.0, 0, 0}).ok());
  REQUIRE(tool.drag({12.0 / 3.0 * 2.9, 0, 0}).ok());  // an amount no decimal literal names exactly
  Result<ReleaseReport> r = tool.release(doc);
  REQUIRE(r.ok());
  CHECK(r->relaxed);
  recorder.record(doc, release_ops(doc, *r));

  // 2. The ring: 17.5 degrees about x through node 3000, no relaxation, free ends off.
  AxisSpec spec;
  spec.first = node_labelled(doc.model(), 3000);
  spec.direction = AxisDirection::kX;
  REQUIRE(tool.set_axis(doc, spec).ok());
  DeformPanel rotate = panel;
  rotate.relax_on_release = false;
  rotate.free_ends = false;
  REQUIRE(tool.press(doc, Handle::kArc, rotate, criteria).ok());
  REQUIRE(tool.drag({17.5, 0, 0}).ok());
  r = tool.release(doc);
  REQUIRE(r.ok());
  REQUIRE(r->recipe.applied);
  recorder.record(doc, release_ops(doc, *r));

  // 3. An exact rotation about two nodes' axis, undone: not in the script.
  AxisSpec two;
  two.first = node_labelled(doc.model(), 2940);
  two.second = node_labelled(doc.model(), 2988);
  two.direction = AxisDirection::kSecondNode;
  REQUIRE(tool.set_axis(doc, two).ok());
  r = tool.move_exactly(doc, Handle::kArc, {-9.0, 0, 0}, rotate, criteria);
  REQUIRE(r.ok());
  recorder.record(doc, release_ops(doc, *r));
  REQUIRE(doc.undo().ok());

  // 4. The same axis, typed in, exact -6 degrees with relax on release.
  r = tool.move_exactly(doc, Handle::kArc, {-6.0, 0, 0}, panel, criteria);
  REQUIRE(r.ok());
  recorder.record(doc, release_ops(doc, *r));

  // 5. Selection and lock steps nobody recorded (the selection tools'): derived from the flags.
  std::vector<std::uint8_t> sel(doc.model().nodes.size(), 0), lock(doc.model().nodes.size(), 0);
  for (std::size_t i = 2000; i < 3600; ++i) sel[i] = 1;
  for (std::size_t i = 2000; i < 2100; ++i) lock[i] = 1;
  for (std::size_t i = 3000; i < 3050; ++i) sel[i] = 0;  // a hole: two ranges
  Result<edit::Edit> step = edit::select_nodes_edit(doc, sel, edit::SelectMode::kReplace);
  REQUIRE(step.ok());
  REQUIRE(doc.apply_step(std::move(*step)).ok());
  Result<edit::Edit> locking = edit::lock_nodes_edit(doc, lock, true);
  REQUIRE(locking.ok());
  REQUIRE(doc.apply_step(std::move(*locking)).ok());

  // 6. The relaxation panel (and R): hierarchical from a picked seed, another crease angle, an
  // iteration limit, the selected nodes only, as relax_setup prepares it for the worker.
  RelaxSettings settings;
  settings.selection_only = true;
  settings.method = relax::Method::kHierarchical;
  settings.crease_angle_deg = 22.5;
  settings.max_iterations = 60;
  Result<RelaxSetup> setup = relax_setup(doc, settings, node_labelled(doc.model(), 3100));
  REQUIRE(setup.ok());
  const std::optional<std::string> relax_op = relax_op_json(doc, setup->params, settings.selection_only);
  REQUIRE(relax_op.has_value());
  relax::RelaxStats stats;
  Result<edit::Edit> relaxed = edit::relax_edit(doc, setup->params, {}, &stats);
  REQUIRE(relaxed.ok());
  REQUIRE(doc.apply_step(std::move(*relaxed)).ok());
  recorder.record(doc, {*relax_op});
  // Settings relax has no field for are refused, not written differently.
  relax::RelaxParams unprojected = setup->params;
  unprojected.project = false;
  std::string why;
  CHECK_FALSE(relax_op_json(doc, unprojected, false, &why).has_value());
  CHECK_FALSE(why.empty());

  const SessionExport exported = session_script(doc, recorder);
  CHECK(exported.missing.empty());
  CHECK(exported.steps == 6);
  CHECK(exported.operations == 8);  // deform + relax-local, deform, deform + relax-local, select, lock, relax
  const auto script_path = deck.parent_path() / "session.json";
  std::filesystem::remove(script_path);
  REQUIRE(write_session_script(doc, script_path, exported.text).ok());

  // Replayed as `meshwright edit` does: parse, validate, run on the deck as opened.
  Result<edit::Script> script = edit::load_script(script_path);
  REQUIRE_MESSAGE(script.ok(), (script.ok() ? std::string() : script.error().to_string()) << "\n" << exported.text);
  Result<edit::Document> replay = edit::Document::open(deck);
  REQUIRE(replay.ok());
  REQUIRE(edit::validate_script(*script, replay->model()).ok());
  std::optional<quality::Criteria> sc = edit::script_criteria(script->preset, script->target_size,
                                                              resolve_length_unit(replay->model(), script->unit));
  REQUIRE(sc.has_value());
  Result<edit::ScriptRun> run = edit::run_script(*replay, *script, *sc);
  REQUIRE_MESSAGE(run.ok(), (run.ok() ? std::string() : run.error().to_string()));
  const Nodes& a = doc.model().nodes;
  const Nodes& b = replay->model().nodes;
  CHECK(same_bits(a.x, b.x));
  CHECK(same_bits(a.y, b.y));
  CHECK(same_bits(a.z, b.z));
  CHECK(a.flags == b.flags);
  CHECK(replay->history().undo_count() == 6);  // the relax-local steps merged, as in the editor
  CHECK(stats.iterations > 0);
}

TEST_CASE("session script: a step without a script operation is named; hostile targets are refused") {
  const auto deck = rail("session_script_missing");
  Result<edit::Document> opened = edit::Document::open(deck);
  REQUIRE(opened.ok());
  edit::Document& doc = *opened;
  SessionRecorder recorder;
  recorder.start(doc);
  std::vector<std::uint8_t> mask(doc.model().nodes.size(), 0);
  mask[3] = mask[4] = mask[5] = mask[9] = 1;
  // A shell selection: no op gives exactly these shells (select's shells target takes the
  // shells all of whose nodes an expression names).
  std::vector<std::uint8_t> shells(doc.model().shells.size(), 0);
  shells[7] = 1;
  Result<edit::Edit> sel = edit::select_shells_edit(doc, shells, edit::SelectMode::kReplace);
  REQUIRE(sel.ok());
  const std::string description = sel->description;
  REQUIRE(doc.apply_step(std::move(*sel)).ok());  // not recorded
  const SessionExport e = session_script(doc, recorder);
  REQUIRE(e.missing.size() == 1);
  CHECK(e.missing[0] == "step 1 (" + description + "): no script operation for this kind of step");
  CHECK(e.steps == 0);
  // Clearing the node selection (after selecting some) maps to select "none", which runs.
  {
    Result<edit::Document> other = edit::Document::open(deck);
    REQUIRE(other.ok());
    SessionRecorder rec;
    rec.start(*other);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::uint8_t> m(other->model().nodes.size(), pass == 0 ? 1 : 0);
      Result<edit::Edit> st = edit::select_nodes_edit(*other, m, edit::SelectMode::kReplace);
      REQUIRE(st.ok());
      REQUIRE(other->apply_step(std::move(*st)).ok());
    }
    const SessionExport cleared = session_script(*other, rec);
    CHECK(cleared.missing.empty());
    CHECK(cleared.text.find(R"({"expr":"none","op":"select"})") != std::string::npos);
    Result<edit::Script> sc = edit::parse_script(cleared.text, "cleared.json");
    REQUIRE(sc.ok());
    Result<edit::Document> again = edit::Document::open(deck);
    REQUIRE(again.ok());
    const std::string why = edit::validate_script(*sc, again->model()).ok() ? std::string() : "invalid";
    CHECK(why.empty());
    Result<edit::ScriptRun> ran = edit::run_script(*again, *sc, criteria_of(again->model()));
    const std::string error = ran.ok() ? std::string() : ran.error().to_string();
    CHECK_MESSAGE(ran.ok(), error);
    CHECK(again->model().nodes.flags == other->model().nodes.flags);
  }
  // The labels as an expression, runs as ranges.
  CHECK(node_label_expression(doc.model(), mask) ==
        std::to_string(doc.model().nodes.label[3]) + "-" + std::to_string(doc.model().nodes.label[5]) + ", " +
            std::to_string(doc.model().nodes.label[9]));
  CHECK(select_op_json("part 1", "add") == R"({"expr":"part 1","mode":"add","op":"select"})");
  // Never over the deck, its journal or a directory; nothing written then.
  const std::string before = [&] {
    std::ifstream in(deck, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  CHECK_FALSE(write_session_script(doc, deck, e.text).ok());
  CHECK_FALSE(write_session_script(doc, deck.string() + ".mwjournal", e.text).ok());
  CHECK_FALSE(write_session_script(doc, deck.parent_path(), e.text).ok());
  CHECK_FALSE(write_session_script(doc, "", e.text).ok());
  std::ifstream in(deck, std::ios::binary);
  CHECK(std::string(std::istreambuf_iterator<char>(in), {}) == before);
}

// --- Recent files (editor/app/recent_files.h) and the views' states (editor/app/views.h).

TEST_CASE("recent files: newest first, bounded, hostile lines ignored, written atomically") {
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / "recent_files";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = dir / "meshwright" / "recent";
  CHECK(read_recent(file).empty());  // missing: empty
  std::vector<std::string> list;
  for (int i = 0; i < 14; ++i) list = add_recent(list, "/decks/d" + std::to_string(i) + ".k");
  REQUIRE(list.size() == kMaxRecent);
  CHECK(list.front() == "/decks/d13.k");
  list = add_recent(list, "/decks/d9.k");  // again: moved to the front, not twice
  CHECK(list.front() == "/decks/d9.k");
  CHECK(std::count(list.begin(), list.end(), "/decks/d9.k") == 1);
  CHECK(add_recent(list, "/decks/bad\nname.k") == list);
  REQUIRE(write_recent(file, list).ok());
  CHECK(read_recent(file) == list);

  // Hostile content: relative paths, control characters, overlong lines, binary junk, duplicates.
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << "relative/deck.k\n/ok/one.k\r\n/ok/one.k\n/bad\x01name.k\n" << std::string(5000, 'x') << "\n/"
        << std::string(kMaxRecentPath, 'y') << "\n" << std::string("\0\xff\xfe", 3) << "\n/ok/two.k\n";
  }
  CHECK(read_recent(file) == std::vector<std::string>{"/ok/one.k", "/ok/two.k"});
  // A huge file: only its first kMaxRecentBytes are read, without a cut last line.
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << "/first.k\n";
    for (int i = 0; i < 20000; ++i) out << "/many/" << i << ".k\n";
  }
  const std::vector<std::string> big = read_recent(file);
  CHECK(big.size() == kMaxRecent);
  CHECK(big.front() == "/first.k");
  // A directory or a FIFO in its place is not read.
  std::filesystem::remove(file);
  std::filesystem::create_directories(file);
  CHECK(read_recent(file).empty());
}

TEST_CASE("open dialog listing: folders first, decks marked, hidden names left out") {
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / "open_listing";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "sub");
  std::ofstream(dir / "b.k") << "*KEYWORD\n*END\n";
  std::ofstream(dir / "a.txt") << "x";
  std::ofstream(dir / ".hidden.k") << "x";
  Result<DirListing> l = list_directory(dir);
  REQUIRE(l.ok());
  REQUIRE(l->entries.size() == 3);
  CHECK(l->entries[0].name == "sub");
  CHECK(l->entries[0].directory);
  CHECK(l->entries[1].name == "a.txt");
  CHECK_FALSE(l->entries[1].deck);
  CHECK(l->entries[2].name == "b.k");
  CHECK(l->entries[2].deck);
  Result<DirListing> all = list_directory(dir, true);
  REQUIRE(all.ok());
  CHECK(all->entries.size() == 4);
  CHECK_FALSE(list_directory(dir / "missing").ok());
}

TEST_CASE("views: each view's state parsed, labelled and shown from the history") {
  const auto deck = rail("views_state");
  Result<edit::Document> opened = edit::Document::open(deck);
  REQUIRE(opened.ok());
  edit::Document& doc = *opened;
  const quality::Criteria criteria = criteria_of(doc.model());
  DeformTool tool;
  AxisSpec spec;
  spec.first = node_labelled(doc.model(), 2988);
  spec.direction = AxisDirection::kX;
  REQUIRE(tool.set_axis(doc, spec).ok());
  DeformPanel panel;
  panel.relax_on_release = false;
  REQUIRE(tool.move_exactly(doc, Handle::kArc, {20.0, 0, 0}, panel, criteria).ok());
  REQUIRE(tool.move_exactly(doc, Handle::kArc, {-5.0, 0, 0}, panel, criteria).ok());

  Result<ViewState> start = parse_view_state(doc, false, "start");
  REQUIRE(start.ok());
  CHECK(view_state_label(doc, *start) == "start");
  Result<ViewState> one = parse_view_state(doc, false, "1");
  REQUIRE(one.ok());
  const std::string d1 = doc.history().steps()[0].edit.description, d2 = doc.history().steps()[1].edit.description;
  CHECK(d1.starts_with("deform rotate"));
  CHECK(view_state_label(doc, *one) == "step 1 (" + d1 + ")");
  Result<ViewState> two = parse_view_state(doc, false, "2");
  REQUIRE(two.ok());
  CHECK(view_state_label(doc, *two) == "step 2 (" + d2 + ") = current");
  CHECK(view_state_label(doc, ViewState{}) == "current");
  CHECK_FALSE(parse_view_state(doc, false, "reference").ok());
  REQUIRE(parse_view_state(doc, true, "reference").ok());
  CHECK_FALSE(parse_view_state(doc, false, "3").ok());
  CHECK_FALSE(parse_view_state(doc, false, "step").ok());

  // The start's positions are the deck's as opened, bit for bit; the current state shows none.
  Result<edit::Document> fresh = edit::Document::open(deck);
  REQUIRE(fresh.ok());
  StateView view;
  const StateCompare* c = view.shown(doc, *start);
  REQUIRE(c != nullptr);
  CHECK(same_bits(c->positions.x, fresh->model().nodes.x));
  CHECK(same_bits(c->positions.z, fresh->model().nodes.z));
  CHECK_FALSE(c->differing.empty());
  CHECK(view.shown(doc, *two) == nullptr);
  // After an undo the cached comparison follows the document.
  REQUIRE(doc.undo().ok());
  c = view.shown(doc, *start);
  REQUIRE(c != nullptr);
  CHECK(c->current == doc.history().current_state());
}
