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

#include "core/generate/generate.h"
#include "core/io/deck_io.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace mw {
namespace {

TEST_CASE("editor: opens a deck in a window and its screenshot shows panel and model") {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
    MESSAGE("xvfb-run not installed: editor window test skipped");
    return;
  }
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / "editor";
  std::filesystem::create_directories(dir);
  generate::Options o;
  o.preset = generate::Preset::kRail;
  o.noise = 0.3;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const auto deck = dir / "rail.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck).ok());
  const auto shot = dir / "editor.png";
  std::filesystem::remove(shot);
  const std::string cmd = "VK_ICD_FILENAMES=" MW_LVP_ICD " xvfb-run -a -s '-screen 0 1400x820x24' '" MW_EDITOR_PATH
                          "' '" + deck.string() + "' --screenshot '" + shot.string() + "' --frames 3 > '" +
                          (dir / "editor.log").string() + "' 2>&1";
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "see " << (dir / "editor.log").string());
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(shot.string().c_str(), &w, &h, &n, 4);
  REQUIRE(px != nullptr);
  CHECK(w == 1400);
  CHECK(h == 820);
  // The panel (left 330 px) holds ImGui text; the view (the rest) holds the shaded model: count
  // pixels that differ from each region's background.
  auto differs = [&](int x0, int x1) {
    const unsigned char* bg = px + 4 * (std::size_t(h - 1) * std::size_t(w) + std::size_t(x1 - 1));
    std::size_t k = 0;
    for (int y = 0; y < h; ++y)
      for (int x = x0; x < x1; ++x) {
        const unsigned char* p = px + 4 * (std::size_t(y) * std::size_t(w) + std::size_t(x));
        k += std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 30;
      }
    return k;
  };
  CHECK(differs(0, 330) > 500);        // text and widgets
  CHECK(differs(330, w) > 20000);      // the rail covers a good part of the view
  stbi_image_free(px);
}

constexpr int kPanel = 330;  // the editor's side panel, pixels; the view is right of it

bool have_xvfb() {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") == 0) return true;
  MESSAGE("xvfb-run not installed: editor window test skipped");
  return false;
}

// A generated noisy rail in its own folder, without a journal beside it.
std::filesystem::path rail_deck(const std::string& folder) {
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / folder;
  std::filesystem::create_directories(dir);
  generate::Options o;
  o.preset = generate::Preset::kRail;
  o.noise = 0.3;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const auto deck = dir / "rail.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck).ok());
  std::filesystem::remove(dir / "rail.k.mwjournal");
  return deck;
}

struct Run {
  int rc = -1;
  std::string log;
  // The editor's "quality: ..." lines: after opening (and recovering), then after each action.
  std::vector<std::string> quality() const {
    std::vector<std::string> lines;
    for (std::size_t at = log.find("quality: "); at != std::string::npos; at = log.find("quality: ", at + 1))
      lines.push_back(log.substr(at, log.find('\n', at) - at));
    return lines;
  }
};

// Runs the editor on `deck` with `args` and a screenshot to `shot`; its stdout and stderr in log.
Run run_editor(const std::filesystem::path& deck, const std::string& args, const std::filesystem::path& shot) {
  std::filesystem::remove(shot);
  const auto log = shot.string() + ".log";
  const std::string cmd = "VK_ICD_FILENAMES=" MW_LVP_ICD " xvfb-run -a -s '-screen 0 1400x820x24' '" MW_EDITOR_PATH "' '" +
                          deck.string() + "' " + args + " --screenshot '" + shot.string() + "' > '" + log + "' 2>&1";
  Run r;
  r.rc = std::system(cmd.c_str());
  std::ifstream in(log);
  r.log.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgba;
};

Image load_png(const std::filesystem::path& path) {
  Image im;
  int n = 0;
  unsigned char* px = stbi_load(path.string().c_str(), &im.w, &im.h, &n, 4);
  REQUIRE_MESSAGE(px != nullptr, "no screenshot " << path.string());
  im.rgba.assign(px, px + std::size_t(im.w) * std::size_t(im.h) * 4);
  stbi_image_free(px);
  return im;
}

// Pixels of the model view (right of the panel, whose status text differs between runs) whose
// colour differs between two screenshots by more than 30 (sum over the channels).
std::size_t view_pixels_differing(const Image& a, const Image& b) {
  REQUIRE(a.w == b.w);
  REQUIRE(a.h == b.h);
  std::size_t k = 0;
  for (int y = 0; y < a.h; ++y)
    for (int x = kPanel; x < a.w; ++x) {
      const std::size_t i = 4 * (std::size_t(y) * std::size_t(a.w) + std::size_t(x));
      k += std::abs(a.rgba[i] - b.rgba[i]) + std::abs(a.rgba[i + 1] - b.rgba[i + 1]) + std::abs(a.rgba[i + 2] - b.rgba[i + 2]) > 30;
    }
  return k;
}

TEST_CASE("editor: relax is one undo step; Ctrl+Z/Ctrl+Y's undo and redo bring the view back exactly") {
  if (!have_xvfb()) return;
  const auto deck = rail_deck("editor_undo");
  const auto dir = deck.parent_path();
  const Run opened = run_editor(deck, "--recover no", dir / "opened.png");
  REQUIRE_MESSAGE(opened.rc == 0, opened.log);
  const Run relaxed = run_editor(deck, "--recover no --actions relax", dir / "relaxed.png");
  REQUIRE_MESSAGE(relaxed.rc == 0, relaxed.log);
  CHECK_MESSAGE(relaxed.log.find("relax: relaxed: ") != std::string::npos, relaxed.log);
  const Run undone = run_editor(deck, "--recover no --actions relax,undo", dir / "undone.png");
  REQUIRE_MESSAGE(undone.rc == 0, undone.log);
  CHECK_MESSAGE(undone.log.find("undo: undone: relax") != std::string::npos, undone.log);
  const Run redone = run_editor(deck, "--recover no --actions relax,undo,redo", dir / "redone.png");
  REQUIRE_MESSAGE(redone.rc == 0, redone.log);
  CHECK_MESSAGE(redone.log.find("redo: redone: relax") != std::string::npos, redone.log);
  const Run nothing = run_editor(deck, "--recover no --actions undo", dir / "nothing.png");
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
  const Run session = run_editor(deck, "--recover no --actions relax", dir / "session.png");
  REQUIRE_MESSAGE(session.rc == 0, session.log);
  REQUIRE(std::filesystem::exists(journal));

  const Run recovered = run_editor(deck, "--recover yes", dir / "recovered.png");
  REQUIRE_MESSAGE(recovered.rc == 0, recovered.log);
  CHECK_MESSAGE(recovered.log.find("recoverable") != std::string::npos, recovered.log);
  CHECK_MESSAGE(recovered.log.find("recovered 1 journaled steps") != std::string::npos, recovered.log);
  CHECK(recovered.quality().at(0) == session.quality().at(1));  // opened, then after relax
  CHECK(view_pixels_differing(load_png(dir / "session.png"), load_png(dir / "recovered.png")) <= 50);

  // The recovered session appends to the same journal: undoing there is journaled too.
  const Run undone = run_editor(deck, "--recover yes --actions undo", dir / "recovered_undone.png");
  REQUIRE_MESSAGE(undone.rc == 0, undone.log);
  CHECK_MESSAGE(undone.log.find("undo: undone: relax") != std::string::npos, undone.log);
  const Run again = run_editor(deck, "--recover yes", dir / "again.png");
  REQUIRE_MESSAGE(again.rc == 0, again.log);
  CHECK_MESSAGE(again.log.find("recovered 2 journaled steps") != std::string::npos, again.log);

  const Run discarded = run_editor(deck, "--recover no", dir / "discarded.png");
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
  const Run kept = run_editor(deck, "--recover yes --actions relax", dir / "kept.png");
  REQUIRE_MESSAGE(kept.rc == 0, kept.log);
  CHECK_MESSAGE(kept.log.find("journal unreadable") != std::string::npos, kept.log);
  CHECK_MESSAGE(kept.log.find("edits are not journaled") != std::string::npos, kept.log);
  CHECK_MESSAGE(kept.log.find("relax: relaxed: ") != std::string::npos, kept.log);  // editing still works
  CHECK(content() == junk);
  const Run replaced = run_editor(deck, "--recover no --actions relax", dir / "replaced.png");
  REQUIRE_MESSAGE(replaced.rc == 0, replaced.log);
  CHECK_MESSAGE(replaced.log.find("not journaled") == std::string::npos, replaced.log);
  CHECK(content() != junk);
  const Run recovered = run_editor(deck, "--recover yes", dir / "recovered.png");
  REQUIRE_MESSAGE(recovered.rc == 0, recovered.log);
  CHECK_MESSAGE(recovered.log.find("recovered 1 journaled steps") != std::string::npos, recovered.log);
}

// The view's pixels that differ from the background in a rectangle (window pixels): the
// legend over the edited view.
std::size_t coloured_pixels(const Image& im, int x0, int y0, int x1, int y1) {
  std::size_t k = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const unsigned char* p = im.rgba.data() + 4 * (std::size_t(y) * std::size_t(im.w) + std::size_t(x));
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
  const Run opened = run_editor(deck, "--recover no --actions glyphs", dir / "opened.png");
  REQUIRE_MESSAGE(opened.rc == 0, opened.log);
  const Run relaxed = run_editor(deck, "--recover no --actions relax", dir / "relaxed.png");
  REQUIRE_MESSAGE(relaxed.rc == 0, relaxed.log);
  // Relax, then compare with the default state (one undo back: the start).
  const Run comparing = run_editor(deck, "--recover no --actions relax,compare,undo,relax", dir / "comparing.png");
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
  const Run back = run_editor(deck, "--recover no --actions relax,compare,compare", dir / "back.png");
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
  const Run go = run_editor(deck, "--recover no --actions relax,relax,goto:0,goto:2,goto:1,goto:7", dir / "goto.png");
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

  const Run field = run_editor(deck, "--recover no --actions relax,field:state-displacement", dir / "field.png");
  REQUIRE_MESSAGE(field.rc == 0, field.log);
  CHECK_MESSAGE(field.log.find("field: displacement from the start") != std::string::npos, field.log);
  const Run plain = run_editor(deck, "--recover no --actions relax", dir / "plain.png");
  REQUIRE_MESSAGE(plain.rc == 0, plain.log);
  const Image f = load_png(dir / "field.png"), p = load_png(dir / "plain.png");
  CHECK(view_pixels_differing(f, p) > 20000);  // the field colours the rail
  // The colour bar's upper part at the top right of the view, above the rail's far end.
  const std::size_t bar = coloured_pixels(f, f.w - 260, 30, f.w, 150), none = coloured_pixels(p, p.w - 260, 30, p.w, 150);
  MESSAGE("saturated pixels top right: with the field " << bar << ", without " << none);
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
  const Run cancelled = run_editor(deck, "--recover no --actions relax,save,cancel-save", dir / "cancelled.png");
  REQUIRE_MESSAGE(cancelled.rc == 0, cancelled.log);
  CHECK_MESSAGE(cancelled.log.find("(this document's deck)? waiting for the confirmation") != std::string::npos, cancelled.log);
  CHECK_MESSAGE(cancelled.log.find("cancel-save: not saved") != std::string::npos, cancelled.log);
  CHECK(file_bytes(deck) == original);

  // Save as a new file: written at once; the deck stays, the journal moves beside the new file.
  const auto out = dir / "saved.k";
  std::filesystem::remove(out);
  std::filesystem::remove(dir / "saved.k.mwjournal");
  const Run saved_as = run_editor(deck, "--recover no --actions relax,save-as:" + out.string(), dir / "saved_as.png");
  REQUIRE_MESSAGE(saved_as.rc == 0, saved_as.log);
  CHECK_MESSAGE(saved_as.log.find("saved " + out.string()) != std::string::npos, saved_as.log);
  CHECK(std::filesystem::exists(out));
  CHECK(file_bytes(deck) == original);
  CHECK(!std::filesystem::exists(dir / "rail.k.mwjournal"));
  CHECK(std::filesystem::exists(dir / "saved.k.mwjournal"));
  const Run reopened = run_editor(out, "--recover no", dir / "reopened.png");
  REQUIRE_MESSAGE(reopened.rc == 0, reopened.log);
  CHECK(reopened.quality().at(0) == saved_as.quality().at(1));  // the relaxed positions were saved

  // An existing file is asked about too.
  const Run replaced = run_editor(deck, "--recover no --actions relax,relax,save-as:" + out.string() + ",confirm-save",
                                  dir / "replaced.png");
  REQUIRE_MESSAGE(replaced.rc == 0, replaced.log);
  CHECK_MESSAGE(replaced.log.find("replace " + out.string() + "? waiting") != std::string::npos, replaced.log);
  CHECK_MESSAGE(replaced.log.find("confirm-save: saved " + out.string()) != std::string::npos, replaced.log);
  // Another format's extension is refused (the document writes its own losslessly).
  const Run wrong = run_editor(deck, "--recover no --actions save-as:" + (dir / "x.inp").string(), dir / "wrong.png");
  REQUIRE_MESSAGE(wrong.rc == 0, wrong.log);
  CHECK_MESSAGE(wrong.log.find("not saved: ") != std::string::npos, wrong.log);
  CHECK(!std::filesystem::exists(dir / "x.inp"));

  // Ctrl+S after the confirmation replaces the deck; its journal starts afresh (nothing to recover).
  const Run saved = run_editor(deck, "--recover no --actions relax,save,confirm-save", dir / "saved.png");
  REQUIRE_MESSAGE(saved.rc == 0, saved.log);
  CHECK_MESSAGE(saved.log.find("confirm-save: saved " + deck.string()) != std::string::npos, saved.log);
  CHECK(file_bytes(deck) != original);
  const Run again = run_editor(deck, "--recover yes", dir / "again.png");
  REQUIRE_MESSAGE(again.rc == 0, again.log);
  CHECK_MESSAGE(again.log.find("recoverable") == std::string::npos, again.log);
  CHECK(again.quality().at(0) == saved.quality().at(1));
}

}  // namespace
}  // namespace mw
