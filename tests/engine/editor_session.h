// Shared by the windowed editor's end-to-end tests (test_editor.cpp, test_render_others.cpp):
// a generated rail deck, the editor run on it under a virtual X display (xvfb-run) with a
// screenshot, and screenshots as images to count pixels in. Needs MW_EDITOR_PATH and MW_LVP_ICD
// (tests/engine/CMakeLists.txt). It carries stb_image's implementation (static): include it from
// one source file per test executable.
#pragma once

#include <doctest/doctest.h>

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

namespace mw::test {

constexpr int kEditorPanel = 330;  // editor_main.cpp kPanelWidth: the side panel; the view is right of it

// Whether xvfb-run is there; says so (and the caller skips its test) when it is not.
inline bool have_xvfb() {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") == 0) return true;
  MESSAGE("xvfb-run not installed: editor window test skipped");
  return false;
}

// A generated rail (`noise` as generate::Options::noise) as FOLDER/rail.k under the test output
// folder, without a journal beside it.
inline std::filesystem::path rail_deck(const std::string& folder, double noise = 0.3) {
  const auto dir = std::filesystem::path(MW_TEST_OUTPUT_DIR) / folder;
  std::filesystem::create_directories(dir);
  generate::Options o;
  o.preset = generate::Preset::kRail;
  o.noise = noise;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  const auto deck = dir / "rail.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck).ok());
  std::filesystem::remove(dir / "rail.k.mwjournal");
  return deck;
}

struct EditorRun {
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

// Runs the editor (a 1400 x 820 screen) on `deck` with `args` and a screenshot to `shot`; its
// stdout and stderr in log (and in SHOT.log).
inline EditorRun run_editor(const std::filesystem::path& deck, const std::string& args, const std::filesystem::path& shot) {
  std::filesystem::remove(shot);
  const auto log = shot.string() + ".log";
  const std::string cmd = "VK_ICD_FILENAMES=" MW_LVP_ICD " xvfb-run -a -s '-screen 0 1400x820x24' '" MW_EDITOR_PATH "' '" +
                          deck.string() + "' " + args + " --screenshot '" + shot.string() + "' > '" + log + "' 2>&1";
  EditorRun r;
  r.rc = std::system(cmd.c_str());
  std::ifstream in(log);
  r.log.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgba;
  const unsigned char* at(int x, int y) const { return rgba.data() + 4 * (std::size_t(y) * std::size_t(w) + std::size_t(x)); }
};

inline Image load_png(const std::filesystem::path& path) {
  Image im;
  int n = 0;
  unsigned char* px = stbi_load(path.string().c_str(), &im.w, &im.h, &n, 4);
  REQUIRE_MESSAGE(px != nullptr, "no screenshot " << path.string());
  im.rgba.assign(px, px + std::size_t(im.w) * std::size_t(im.h) * 4);
  stbi_image_free(px);
  return im;
}

// Whether two RGB colours differ by more than 30 (sum over the channels).
inline bool unlike(const unsigned char* a, const unsigned char* b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 30;
}

// Pixels of [x0, x1) x [y0, y1) unlike the colour `bg` (a background pixel).
inline std::size_t pixels_unlike(const Image& im, const unsigned char* bg, int x0, int x1, int y0, int y1) {
  std::size_t k = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) k += unlike(im.at(x, y), bg);
  return k;
}

// Pixels of the model view (right of the panel, whose status text differs between runs) whose
// colour differs between two screenshots.
inline std::size_t view_pixels_differing(const Image& a, const Image& b) {
  REQUIRE(a.w == b.w);
  REQUIRE(a.h == b.h);
  std::size_t k = 0;
  for (int y = 0; y < a.h; ++y)
    for (int x = kEditorPanel; x < a.w; ++x) k += unlike(a.at(x, y), b.at(x, y));
  return k;
}

}  // namespace mw::test
