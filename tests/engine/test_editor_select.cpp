// The editor's selection tools and part tree end to end, under Xvfb with lavapipe: a lasso and
// a part isolate run as --actions steps on the generated sample (rail, closing plate, pillar),
// the screenshots checked by pixels: the selected nodes' octahedra are there, the isolated
// view has none of the hidden pillar's pixels left; and the same drawn with the replayed mouse
// (--replay: L, a drag, a Ctrl box, Esc), the lasso outline seen while dragging.
#include "tests/engine/editor_session.h"

#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <string>

using namespace mw;

namespace {

// The sample deck (three parts) as FOLDER/sample.k, without a journal.
std::filesystem::path sample_deck(const std::string& folder) {
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / folder;
  std::filesystem::create_directories(dir);
  generate::Options o;
  o.preset = generate::Preset::kSample;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const auto deck = dir / "sample.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck).ok());
  std::filesystem::remove(dir / "sample.k.mwjournal");
  return deck;
}

struct Counts {
  std::size_t octahedra = 0;  // light neutral grey: the octahedra's shading (background is bluish)
  std::size_t green = 0;      // the pillar (part index 2, engine::part_color: 0.45 0.75 0.40), shaded
  std::size_t blue = 0;       // the rail (part index 0: 0.35 0.55 0.85)
};

Counts count(const test::Image& im) {
  Counts c;
  for (int y = 0; y < im.h; ++y)
    for (int x = test::kEditorPanel + 2; x < im.w; ++x) {
      const unsigned char* p = im.at(x, y);
      const int r = p[0], g = p[1], b = p[2];
      if (r >= 150 && std::abs(r - g) <= 4 && std::abs(g - b) <= 4) ++c.octahedra;
      if (g > r + 25 && g > b + 25) ++c.green;
      if (b > r + 40 && b > g + 15 && b < 230) ++c.blue;
    }
  return c;
}

}  // namespace

TEST_CASE("editor: a lasso selects nodes drawn as octahedra; isolating a part removes the others' pixels") {
  if (!test::have_xvfb()) return;
  const auto deck = sample_deck("editor_select");
  const auto dir = deck.parent_path();
  // A lasso over the middle of the rail (view pixels of the iso view), near the pillar's foot.
  const std::string lasso = "select-lasso:560/560;660/540;680/640;580/660";
  const test::EditorRun plain = test::run_editor(deck, "", dir / "plain.png");
  REQUIRE(plain.rc == 0);
  std::filesystem::remove(deck.string() + ".mwjournal");
  const test::EditorRun lassoed = test::run_editor(deck, "--actions '" + lasso + "'", dir / "lasso.png");
  REQUIRE_MESSAGE(lassoed.rc == 0, lassoed.log);
  CHECK(lassoed.log.find("lasso (replace): select nodes") != std::string::npos);
  std::filesystem::remove(deck.string() + ".mwjournal");
  const test::EditorRun isolated = test::run_editor(deck, "--actions '" + lasso + ",part-isolate:1'", dir / "isolated.png");
  REQUIRE_MESSAGE(isolated.rc == 0, isolated.log);
  CHECK(isolated.log.find("isolated: part 1; 1 of 3 parts shown") != std::string::npos);
  // A bad step is named, not a crash.
  std::filesystem::remove(deck.string() + ".mwjournal");
  const test::EditorRun bad = test::run_editor(deck, "--actions 'select-lasso:1/2;x/3,part-isolate:77,select-expr:part 1 and ('",
                                               dir / "bad.png");
  REQUIRE_MESSAGE(bad.rc == 0, bad.log);
  CHECK(bad.log.find("bad points in select-lasso") != std::string::npos);
  CHECK(bad.log.find("no part labelled 77") != std::string::npos);
  CHECK(bad.log.find("select-expr:part 1 and (: ") != std::string::npos);

  const Counts a = count(test::load_png(dir / "plain.png"));
  const Counts b = count(test::load_png(dir / "lasso.png"));
  const Counts c = count(test::load_png(dir / "isolated.png"));
  MESSAGE("plain: octahedra-grey " << a.octahedra << ", green " << a.green << ", blue " << a.blue);
  MESSAGE("lasso: octahedra-grey " << b.octahedra << ", green " << b.green << ", blue " << b.blue);
  MESSAGE("isolated: octahedra-grey " << c.octahedra << ", green " << c.green << ", blue " << c.blue);
  // The selection is drawn: thousands of octahedron pixels where the plain view has few.
  CHECK(b.octahedra > a.octahedra + 3000);
  // The pillar is in the plain view and gone when the rail is isolated; the rail stays, and so
  // do its selected nodes' octahedra.
  CHECK(a.green > 10000);
  CHECK(c.green < 50);
  CHECK(c.blue > 5000);
  CHECK(c.octahedra > a.octahedra + 1000);
}

namespace {

// The node counts of the "select-report: selection: N nodes" lines, in order.
std::vector<std::size_t> reported_counts(const std::string& log) {
  std::vector<std::size_t> counts;
  const std::string key = "select-report: selection: ";
  for (std::size_t at = log.find(key); at != std::string::npos; at = log.find(key, at + 1))
    counts.push_back(std::stoul(log.substr(at + key.size(), 12)));
  return counts;
}

}  // namespace

TEST_CASE("editor: a lasso drawn with the replayed mouse (L), a Ctrl box subtracting, Esc cancelling a lasso") {
  if (!test::have_xvfb()) return;
  const auto deck = sample_deck("editor_select_replay");
  const auto dir = deck.parent_path();
  const auto mid = dir / "mid.png", end = dir / "end.png";
  const auto replay = dir / "lasso.replay";
  {
    std::ofstream f(replay);
    f << "f3 key l\n"
         "+1 press left view 560 560\n"
         "move view 610 550\nmove view 660 540\nmove view 670 590\nmove view 680 640\nmove view 630 650\n"
         "move view 580 660\n"
         "screenshot \"" << mid.string() << "\"\n"
         "+1 release left view 575 610\n"
         "+2 action select-report\n"
         "+1 key b\n+1 mods ctrl\n"
         "drag left view 590 570 to view 640 620 steps 5\n"
         "+1 mods none\n+1 action select-report\n"
         "+1 key l\npress left view 100 100\nmove view 300 100\nmove view 300 300\nkey escape\nrelease left view 100 300\n"
         "+2 action select-report\n"
         "+1 action part-isolate:1\n"
         "+2 quit\n";
  }
  const test::EditorRun run = test::run_editor(deck, "--replay '" + replay.string() + "'", end);
  REQUIRE_MESSAGE(run.rc == 0, run.log);
  CHECK(run.log.find("lasso (replace): select nodes") != std::string::npos);
  CHECK(run.log.find("box (subtract): remove from selection nodes") != std::string::npos);
  CHECK(run.log.find("lasso cancelled") != std::string::npos);
  const std::vector<std::size_t> n = reported_counts(run.log);
  REQUIRE(n.size() == 3);
  MESSAGE("lasso " << n[0] << " nodes, after the Ctrl box " << n[1] << ", after the cancelled lasso " << n[2]);
  CHECK(n[0] > 500);
  CHECK(n[1] < n[0]);
  CHECK(n[1] > 0);
  CHECK(n[2] == n[1]);  // Esc: nothing selected
  // While dragging, the lasso is drawn over the view: its light yellow line.
  const test::Image im = test::load_png(mid);
  std::size_t yellow = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = test::kEditorPanel + 2; x < im.w; ++x) {
      const unsigned char* p = im.at(x, y);
      yellow += p[0] > 230 && p[1] > 200 && p[2] < 110;
    }
  MESSAGE(yellow << " lasso outline pixels");
  CHECK(yellow > 300);
  const Counts c = count(test::load_png(end));
  CHECK(c.green < 50);
  CHECK(c.octahedra > 3000);
}
