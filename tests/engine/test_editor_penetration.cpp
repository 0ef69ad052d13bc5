// The editor's penetration panel end to end under xvfb-run with lavapipe, on the generated
// overlap sample (its plate penetrates the rail's flanges by 0.2 mm): pen-check on the worker
// colours the flanges by depth (pixels of the map's top colour in the view), pen-fly flies to
// the worst node, pen-fix removes everything in one undo step, and undo brings the depth back.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "tests/engine/editor_session.h"

namespace mw::test {
namespace {

std::filesystem::path overlap_deck() {
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / "editor_penetration";
  std::filesystem::create_directories(dir);
  generate::Options o;
  o.preset = generate::Preset::kOverlap;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const auto deck = dir / "overlap.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck).ok());
  std::filesystem::remove(dir / "overlap.k.mwjournal");
  return deck;
}

// Pixels of the view in the rainbow map's top colour (the deepest penetration), lit.
std::size_t deepest_pixels(const Image& im) {
  std::size_t k = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = kEditorPanel; x < im.w; ++x) {
      const unsigned char* p = im.at(x, y);
      k += p[0] > 110 && p[1] < 40 && p[2] < 40;
    }
  return k;
}

TEST_CASE("editor: the penetration panel checks, shows the depth, flies to the worst node and fixes in one step") {
  if (!have_xvfb()) return;
  const auto deck = overlap_deck();
  const auto dir = deck.parent_path();
  const EditorRun check = run_editor(deck, "--recover no --actions pen-check,wait-idle", dir / "check.png");
  REQUIRE_MESSAGE(check.rc == 0, check.log);
  CHECK_MESSAGE(check.log.find("penetrations: 1840 nodes in 2 part pairs, deepest 0.2 mm") != std::string::npos, check.log);
  const std::size_t red = deepest_pixels(load_png(dir / "check.png"));
  MESSAGE("deepest-colour pixels after the check: " << red);
  CHECK(red > 3000);

  const EditorRun fly = run_editor(deck, "--recover no --actions pen-check,wait-idle,pen-fly:0", dir / "fly.png");
  REQUIRE_MESSAGE(fly.rc == 0, fly.log);
  CHECK_MESSAGE(fly.log.find("pen-fly:0: view at node") != std::string::npos, fly.log);
  const std::size_t near = deepest_pixels(load_png(dir / "fly.png"));
  MESSAGE("deepest-colour pixels at the worst node: " << near);
  CHECK(near > red);  // closer: the flange fills more of the view

  const EditorRun fix =
      run_editor(deck, "--recover no --actions pen-check,wait-idle,pen-fix,wait-idle,pen-check,wait-idle", dir / "fix.png");
  REQUIRE_MESSAGE(fix.rc == 0, fix.log);
  CHECK_MESSAGE(fix.log.find("fix: clean after") != std::string::npos, fix.log);
  CHECK_MESSAGE(fix.log.find("penetrations: 0 nodes in 0 part pairs") != std::string::npos, fix.log);
  // Grey flanges; what is left red are the quality glyphs round the holes (there before too).
  const std::size_t fixed = deepest_pixels(load_png(dir / "fix.png"));
  MESSAGE("deepest-colour pixels after the fix: " << fixed);
  CHECK(fixed < red / 5);

  const EditorRun undo = run_editor(
      deck, "--recover no --actions pen-fix,wait-idle,undo,pen-check,wait-idle", dir / "undo.png");
  REQUIRE_MESSAGE(undo.rc == 0, undo.log);
  CHECK_MESSAGE(undo.log.find("penetrations: 1840 nodes in 2 part pairs, deepest 0.2 mm") != std::string::npos, undo.log);
}

TEST_CASE("editor: the distance between parts, signed, with a fixed range") {
  if (!have_xvfb()) return;
  const auto deck = overlap_deck();
  const auto dir = deck.parent_path();
  // The plate (part 2) against the rail (part 1): its middle lies far from the rail's flanges,
  // beyond the 2 mm of the range, so it takes the map's top colour (coolwarm's red).
  const EditorRun plate = run_editor(deck, "--recover no --actions 'field:part-distance:part 2;part 1,field-range:-2/2'",
                                     dir / "part_distance.png");
  REQUIRE_MESSAGE(plate.rc == 0, plate.log);
  CHECK_MESSAGE(plate.log.find("field: distance from part 2 to part 1") != std::string::npos, plate.log);
  const std::size_t red = deepest_pixels(load_png(dir / "part_distance.png"));
  // Against the part colours, where the top colour's pixels are the quality glyphs' round the holes.
  const EditorRun parts = run_editor(deck, "--recover no", dir / "part_colours.png");
  REQUIRE_MESSAGE(parts.rc == 0, parts.log);
  const std::size_t glyphs = deepest_pixels(load_png(dir / "part_colours.png"));
  MESSAGE("top-colour pixels of the plate's distance: " << red << ", of the part colours: " << glyphs);
  CHECK(red > glyphs + 1000);
  // Malformed steps are refused with a message and change nothing.
  const EditorRun none = run_editor(deck, "--recover no --actions 'field:part-distance:part 2,field-range:2/-2'",
                                    dir / "part_distance_bad.png");
  REQUIRE_MESSAGE(none.rc == 0, none.log);
  CHECK_MESSAGE(none.log.find("give FROM;TO") != std::string::npos, none.log);
  CHECK_MESSAGE(none.log.find("field-range: give LO/HI") != std::string::npos, none.log);
}

}  // namespace
}  // namespace mw::test
