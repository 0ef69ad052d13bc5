// The windowed editor end to end: under a virtual X display (xvfb-run) it opens a generated
// rail, draws the ImGui panel and the Vulkan view through the swapchain, and saves a screenshot;
// relax, undo and redo (--actions) go through the document, and a journal left beside the deck
// is recovered or discarded (--recover). Skipped (with a message) where xvfb-run is not installed.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/engine/editor_session.h"

namespace mw {
namespace {

using test::EditorRun;
using test::have_xvfb;
using test::Image;
using test::kEditorPanel;
using test::load_png;
using test::rail_deck;
using test::run_editor;
using test::view_pixels_differing;

TEST_CASE("editor: opens a deck in a window and its screenshot shows panel and model") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor");
  const auto shot = deck.parent_path() / "editor.png";
  const EditorRun run = run_editor(deck, "--frames 3", shot);
  REQUIRE_MESSAGE(run.rc == 0, run.log);
  const Image im = load_png(shot);
  CHECK(im.w == 1400);
  CHECK(im.h == 820);
  // The panel (left 330 px) holds ImGui text; the view (the rest) holds the shaded model: count
  // pixels that differ from each region's background (its bottom right pixel).
  auto differs = [&](int x0, int x1) { return test::pixels_unlike(im, im.at(x1 - 1, im.h - 1), x0, x1, 0, im.h); };
  CHECK(differs(0, kEditorPanel) > 500);      // text and widgets
  CHECK(differs(kEditorPanel, im.w) > 20000);  // the rail covers a good part of the view
}

TEST_CASE("editor: relax is one undo step; Ctrl+Z/Ctrl+Y's undo and redo bring the view back exactly") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_undo");
  const auto dir = deck.parent_path();
  const EditorRun opened = run_editor(deck, "--recover no", dir / "opened.png");
  REQUIRE_MESSAGE(opened.rc == 0, opened.log);
  const EditorRun relaxed = run_editor(deck, "--recover no --actions relax", dir / "relaxed.png");
  REQUIRE_MESSAGE(relaxed.rc == 0, relaxed.log);
  CHECK_MESSAGE(relaxed.log.find("relax: relaxed: ") != std::string::npos, relaxed.log);
  const EditorRun undone = run_editor(deck, "--recover no --actions relax,undo", dir / "undone.png");
  REQUIRE_MESSAGE(undone.rc == 0, undone.log);
  CHECK_MESSAGE(undone.log.find("undo: undone: relax") != std::string::npos, undone.log);
  const EditorRun redone = run_editor(deck, "--recover no --actions relax,undo,redo", dir / "redone.png");
  REQUIRE_MESSAGE(redone.rc == 0, redone.log);
  CHECK_MESSAGE(redone.log.find("redo: redone: relax") != std::string::npos, redone.log);
  const EditorRun nothing = run_editor(deck, "--recover no --actions undo", dir / "nothing.png");
  REQUIRE_MESSAGE(nothing.rc == 0, nothing.log);
  CHECK_MESSAGE(nothing.log.find("undo: nothing to undo") != std::string::npos, nothing.log);

  // The quality results (incremental after each step) as opened, relaxed, undone, redone.
  const std::vector<std::string> q = redone.quality();
  REQUIRE(q.size() == 4);
  CHECK(q[0] != q[1]);
  CHECK(q[2] == q[0]);
  CHECK(q[3] == q[1]);
  CHECK(opened.quality().at(0) == q[0]);

  const Image a = load_png(dir / "opened.png"), b = load_png(dir / "relaxed.png");
  const Image c = load_png(dir / "undone.png"), d = load_png(dir / "redone.png");
  const std::size_t ab = view_pixels_differing(a, b), ac = view_pixels_differing(a, c), bd = view_pixels_differing(b, d);
  MESSAGE("view pixels differing: opened/relaxed " << ab << ", opened/undone " << ac << ", relaxed/redone " << bd);
  // Overlapping glyphs are drawn in the order the compute pass appends them, which varies from
  // run to run (atomicAdd in shaders/glyphs.comp): a few pixels of the same state may differ
  // (up to 2 seen in ten runs).
  constexpr std::size_t kSameState = 50;
  CHECK(ab > 5000);          // relaxing the noisy rail shows: most failure and warning glyphs go
  CHECK(ac <= kSameState);   // undo: positions and quality glyphs as opened
  CHECK(bd <= kSameState);   // redo: as relaxed
}

TEST_CASE("editor: a journal left beside the deck is recovered on request, or discarded") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_journal");
  const auto dir = deck.parent_path();
  const auto journal = dir / "rail.k.mwjournal";
  // A session that relaxes and ends without saving leaves its step in the journal.
  const EditorRun session = run_editor(deck, "--recover no --actions relax", dir / "session.png");
  REQUIRE_MESSAGE(session.rc == 0, session.log);
  REQUIRE(std::filesystem::exists(journal));

  const EditorRun recovered = run_editor(deck, "--recover yes", dir / "recovered.png");
  REQUIRE_MESSAGE(recovered.rc == 0, recovered.log);
  CHECK_MESSAGE(recovered.log.find("recoverable") != std::string::npos, recovered.log);
  CHECK_MESSAGE(recovered.log.find("recovered 1 journaled steps") != std::string::npos, recovered.log);
  CHECK(recovered.quality().at(0) == session.quality().at(1));  // opened, then after relax
  CHECK(view_pixels_differing(load_png(dir / "session.png"), load_png(dir / "recovered.png")) <= 50);

  // The recovered session appends to the same journal: undoing there is journaled too.
  const EditorRun undone = run_editor(deck, "--recover yes --actions undo", dir / "recovered_undone.png");
  REQUIRE_MESSAGE(undone.rc == 0, undone.log);
  CHECK_MESSAGE(undone.log.find("undo: undone: relax") != std::string::npos, undone.log);
  const EditorRun again = run_editor(deck, "--recover yes", dir / "again.png");
  REQUIRE_MESSAGE(again.rc == 0, again.log);
  CHECK_MESSAGE(again.log.find("recovered 2 journaled steps") != std::string::npos, again.log);

  const EditorRun discarded = run_editor(deck, "--recover no", dir / "discarded.png");
  REQUIRE_MESSAGE(discarded.rc == 0, discarded.log);
  CHECK_MESSAGE(discarded.log.find("discarded") != std::string::npos, discarded.log);
  CHECK(again.quality().at(0) == discarded.quality().at(0));
  CHECK(view_pixels_differing(load_png(dir / "again.png"), load_png(dir / "discarded.png")) <= 50);  // both as saved
  CHECK(view_pixels_differing(load_png(dir / "session.png"), load_png(dir / "discarded.png")) > 100);
}

TEST_CASE("editor: a journal that is not one is kept with --recover yes and replaced with --recover no") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_bad_journal");
  const auto dir = deck.parent_path();
  const auto journal = dir / "rail.k.mwjournal";
  const std::string junk = "not a journal\n";
  { std::ofstream(journal, std::ios::binary) << junk; }
  auto content = [&] {
    std::ifstream in(journal, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const EditorRun kept = run_editor(deck, "--recover yes --actions relax", dir / "kept.png");
  REQUIRE_MESSAGE(kept.rc == 0, kept.log);
  CHECK_MESSAGE(kept.log.find("journal unreadable") != std::string::npos, kept.log);
  CHECK_MESSAGE(kept.log.find("edits are not journaled") != std::string::npos, kept.log);
  CHECK_MESSAGE(kept.log.find("relax: relaxed: ") != std::string::npos, kept.log);  // editing still works
  CHECK(content() == junk);
  const EditorRun replaced = run_editor(deck, "--recover no --actions relax", dir / "replaced.png");
  REQUIRE_MESSAGE(replaced.rc == 0, replaced.log);
  CHECK_MESSAGE(replaced.log.find("not journaled") == std::string::npos, replaced.log);
  CHECK(content() != junk);
  const EditorRun recovered = run_editor(deck, "--recover yes", dir / "recovered.png");
  REQUIRE_MESSAGE(recovered.rc == 0, recovered.log);
  CHECK_MESSAGE(recovered.log.find("recovered 1 journaled steps") != std::string::npos, recovered.log);
}

// The view's pixels that differ from the background in a rectangle (window pixels): the
// legend over the edited view.
std::size_t coloured_pixels(const Image& im, int x0, int y0, int x1, int y1) {
  std::size_t k = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const unsigned char* p = im.at(x, y);
      k += std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 80;  // saturated: the colour bar
    }
  return k;
}

TEST_CASE("editor: compare (C) shows the chosen earlier state without changing the document; edits are refused meanwhile") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_compare");
  const auto dir = deck.parent_path();
  // The deck as opened and after relax, without glyphs (compare does not draw them: they judge
  // the current state).
  const EditorRun opened = run_editor(deck, "--recover no --actions glyphs", dir / "opened.png");
  REQUIRE_MESSAGE(opened.rc == 0, opened.log);
  const EditorRun relaxed = run_editor(deck, "--recover no --actions relax", dir / "relaxed.png");
  REQUIRE_MESSAGE(relaxed.rc == 0, relaxed.log);
  // Relax, then compare with the default state (one undo back: the start).
  const EditorRun comparing = run_editor(deck, "--recover no --actions relax,compare,undo,relax", dir / "comparing.png");
  REQUIRE_MESSAGE(comparing.rc == 0, comparing.log);
  CHECK_MESSAGE(comparing.log.find("compare: comparing: showing the start") != std::string::npos, comparing.log);
  CHECK_MESSAGE(comparing.log.find("undo: comparing with the start: press C") != std::string::npos, comparing.log);
  CHECK_MESSAGE(comparing.log.find("relax: comparing with the start: press C") != std::string::npos, comparing.log);
  // The document stayed relaxed (quality after each action as after relax).
  const std::vector<std::string> q = comparing.quality();
  REQUIRE(q.size() == 5);
  CHECK(q[1] != q[0]);
  CHECK(q[2] == q[1]);
  CHECK(q[3] == q[1]);
  CHECK(q[4] == q[1]);
  // Toggled back: the relaxed state, glyphs and all.
  const EditorRun back = run_editor(deck, "--recover no --actions relax,compare,compare", dir / "back.png");
  REQUIRE_MESSAGE(back.rc == 0, back.log);
  CHECK_MESSAGE(back.log.find("compare: showing the current state") != std::string::npos, back.log);

  const Image a = load_png(dir / "opened.png"), b = load_png(dir / "relaxed.png");
  const Image c = load_png(dir / "comparing.png"), d = load_png(dir / "back.png");
  const std::size_t ab = view_pixels_differing(a, b), ac = view_pixels_differing(a, c), bd = view_pixels_differing(b, d);
  MESSAGE("view pixels differing: opened/relaxed " << ab << ", opened/comparing " << ac << ", relaxed/back " << bd);
  CHECK(ab > 5000);
  CHECK(ac == 0);   // the start drawn exactly as when opened (no glyphs either way)
  CHECK(bd <= 50);  // glyph order may vary between runs (see the undo test)
}

TEST_CASE("editor: the history panel's steps are reached by undo/redo; the displacement field has a legend") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_history");
  const auto dir = deck.parent_path();
  const EditorRun go = run_editor(deck, "--recover no --actions relax,relax,goto:0,goto:2,goto:1,goto:7", dir / "goto.png");
  REQUIRE_MESSAGE(go.rc == 0, go.log);
  CHECK_MESSAGE(go.log.find("goto:0: went to the start (2 steps undone or redone)") != std::string::npos, go.log);
  CHECK_MESSAGE(go.log.find("goto:2: went to step 2 (relax") != std::string::npos, go.log);
  CHECK_MESSAGE(go.log.find("goto:1: went to step 1 (relax") != std::string::npos, go.log);
  CHECK_MESSAGE(go.log.find("goto:7: no such history row") != std::string::npos, go.log);
  const std::vector<std::string> q = go.quality();
  REQUIRE(q.size() == 7);
  CHECK(q[3] == q[0]);  // the start
  CHECK(q[4] == q[2]);  // after the second relax
  CHECK(q[5] == q[1]);  // after the first

  const EditorRun field = run_editor(deck, "--recover no --actions relax,field:state-displacement", dir / "field.png");
  REQUIRE_MESSAGE(field.rc == 0, field.log);
  CHECK_MESSAGE(field.log.find("field: displacement from the start") != std::string::npos, field.log);
  const EditorRun plain = run_editor(deck, "--recover no --actions relax", dir / "plain.png");
  REQUIRE_MESSAGE(plain.rc == 0, plain.log);
  const Image f = load_png(dir / "field.png"), p = load_png(dir / "plain.png");
  CHECK(view_pixels_differing(f, p) > 20000);  // the field colours the rail
  // The colour bar at the bottom right of the view, right of the rail's near end.
  const std::size_t bar = coloured_pixels(f, f.w - 260, 420, f.w, f.h), none = coloured_pixels(p, p.w - 260, 420, p.w, p.h);
  MESSAGE("saturated pixels bottom right: with the field " << bar << ", without " << none);
  CHECK(bar > 800);
  CHECK(none < 50);
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST_CASE("editor: Ctrl+S asks before replacing the deck read; save as writes another path and the journal follows") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_save");
  const auto dir = deck.parent_path();
  const std::string original = file_bytes(deck);
  const EditorRun cancelled = run_editor(deck, "--recover no --actions relax,save,cancel-save", dir / "cancelled.png");
  REQUIRE_MESSAGE(cancelled.rc == 0, cancelled.log);
  CHECK_MESSAGE(cancelled.log.find("(this document's deck)? waiting for the confirmation") != std::string::npos, cancelled.log);
  CHECK_MESSAGE(cancelled.log.find("cancel-save: not saved") != std::string::npos, cancelled.log);
  CHECK(file_bytes(deck) == original);

  // Save as a new file: written at once; the deck stays, the journal moves beside the new file.
  const auto out = dir / "saved.k";
  std::filesystem::remove(out);
  std::filesystem::remove(dir / "saved.k.mwjournal");
  const EditorRun saved_as = run_editor(deck, "--recover no --actions relax,save-as:" + out.string(), dir / "saved_as.png");
  REQUIRE_MESSAGE(saved_as.rc == 0, saved_as.log);
  CHECK_MESSAGE(saved_as.log.find("saved " + out.string()) != std::string::npos, saved_as.log);
  CHECK(std::filesystem::exists(out));
  CHECK(file_bytes(deck) == original);
  CHECK(!std::filesystem::exists(dir / "rail.k.mwjournal"));
  CHECK(std::filesystem::exists(dir / "saved.k.mwjournal"));
  const EditorRun reopened = run_editor(out, "--recover no", dir / "reopened.png");
  REQUIRE_MESSAGE(reopened.rc == 0, reopened.log);
  CHECK(reopened.quality().at(0) == saved_as.quality().at(1));  // the relaxed positions were saved

  // An existing file is asked about too.
  const EditorRun replaced = run_editor(deck, "--recover no --actions relax,relax,save-as:" + out.string() + ",confirm-save",
                                  dir / "replaced.png");
  REQUIRE_MESSAGE(replaced.rc == 0, replaced.log);
  CHECK_MESSAGE(replaced.log.find("replace " + out.string() + "? waiting") != std::string::npos, replaced.log);
  CHECK_MESSAGE(replaced.log.find("confirm-save: saved " + out.string()) != std::string::npos, replaced.log);
  // Another format's extension is refused (the document writes its own losslessly).
  const EditorRun wrong = run_editor(deck, "--recover no --actions save-as:" + (dir / "x.inp").string(), dir / "wrong.png");
  REQUIRE_MESSAGE(wrong.rc == 0, wrong.log);
  CHECK_MESSAGE(wrong.log.find("not saved: ") != std::string::npos, wrong.log);
  CHECK(!std::filesystem::exists(dir / "x.inp"));
  // The document's own journal is refused (the deck written over it, then the journal cleared,
  // would lose the unsaved steps), and so is a directory, before any "replace?" question.
  const EditorRun over_journal = run_editor(deck, "--recover no --actions relax,save-as:" + (dir / "rail.k.mwjournal").string() + ",confirm-save",
                                            dir / "over_journal.png");
  REQUIRE_MESSAGE(over_journal.rc == 0, over_journal.log);
  CHECK_MESSAGE(over_journal.log.find("is this document's journal of unsaved steps") != std::string::npos, over_journal.log);
  CHECK_MESSAGE(over_journal.log.find("saved " + (dir / "rail.k.mwjournal").string()) == std::string::npos, over_journal.log);
  CHECK(file_bytes(deck) == original);
  std::filesystem::create_directories(dir / "a_dir.k");
  const EditorRun to_dir = run_editor(deck, "--recover no --actions save-as:" + (dir / "a_dir.k").string(), dir / "to_dir.png");
  REQUIRE_MESSAGE(to_dir.rc == 0, to_dir.log);
  CHECK_MESSAGE(to_dir.log.find("exists and is not a regular file") != std::string::npos, to_dir.log);
  CHECK(std::filesystem::is_directory(dir / "a_dir.k"));

  // Ctrl+S after the confirmation replaces the deck; its journal starts afresh (nothing to recover).
  const EditorRun saved = run_editor(deck, "--recover no --actions relax,save,confirm-save", dir / "saved.png");
  REQUIRE_MESSAGE(saved.rc == 0, saved.log);
  CHECK_MESSAGE(saved.log.find("confirm-save: saved " + deck.string()) != std::string::npos, saved.log);
  CHECK(file_bytes(deck) != original);
  const EditorRun again = run_editor(deck, "--recover yes", dir / "again.png");
  REQUIRE_MESSAGE(again.rc == 0, again.log);
  CHECK_MESSAGE(again.log.find("recoverable") == std::string::npos, again.log);
  CHECK(again.quality().at(0) == saved.quality().at(1));
}

}  // namespace
}  // namespace mw
