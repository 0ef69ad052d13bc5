// The legend of a headless picture (issues #5, #13): a colour bar of the colour-map texels with
// labelled ticks for a continuous field, swatches with counts for discrete values (the three
// quality states, "undefined" thickness), and keys for what else is drawn (part colours, glyphs,
// feature lines). It is laid out first, in one column at the right-hand side, so the camera can
// frame the model in the space it leaves (model_region), then composited on the CPU into the
// RGBA8 image after read-back, so the PNG carries its own scale. (The editor draws its legend
// with ImGui from the same numbers.)
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/camera/camera.h"
#include "core/model/model.h"
#include "core/quality/quality_flags.h"
#include "engine/colormap.h"

namespace mw::engine {

// How a legend row shows its colour: a filled square, a short line, or no mark (a note).
enum class LegendMark { kSwatch, kLine, kNone };

struct LegendEntry {
  std::array<std::uint8_t, 4> color{0, 0, 0, 255};  // RGBA8, as the renderer draws it unlit
  std::string label{};
  long long count = -1;  // shells (or glyphs, edges) the row stands for; -1: no count shown
  LegendMark mark = LegendMark::kSwatch;
};

// A titled group of rows, e.g. "parts (top 8 of 130 by shells)".
struct LegendKey {
  std::string title;
  std::vector<LegendEntry> entries;
};

struct Legend {
  std::string title{};  // e.g. "distance to original [mm]"; wrapped to the column's width
  // Continuous bar (a scalar field); false: no bar (part colours, or a discrete field whose
  // values are all listed in `classes`).
  bool gradient = true;
  float range_min = 0, range_max = 1;
  ColorMap map = ColorMap::kRainbow;
  // Values below this are not drawn (FieldDisplay::threshold); shown as a hatched bar segment.
  float threshold = -1e30f;
  int ticks = 5;  // labelled ticks, ends included (>= 2)
  std::vector<LegendEntry> classes{};  // discrete values under the title or bar
  std::vector<LegendKey> keys{};       // below, in order
};

// Pixel rectangle of a legend element (x right, y down; x1, y1 exclusive).
struct LegendRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

// Where each part of a legend goes in a width x height image.
struct LegendLayout {
  LegendRect panel;  // bounds of everything drawn; empty: nothing is drawn
  int scale = 1;     // font pixels per stb_easy_font pixel
  LegendRect bar;    // the colour bar (empty without a gradient)
  std::vector<LegendRect> class_marks;            // one per Legend::classes entry
  std::vector<std::vector<LegendRect>> key_marks;  // per key, one per entry (empty for kNone)
  struct Text {
    int x = 0, y = 0;  // top-left
    std::string text;  // as drawn (long names cut with "...")
  };
  std::vector<Text> texts;
};

// Lays `legend` out in the right-hand column of a width x height image: the column is as wide
// as its longest line (at most 30 % of the width; longer names are cut, never a count), the bar takes the
// height the rows leave (at most half the image). Nothing when the legend is empty (no title,
// bar, class or key) or the image is smaller than 160 x 120 pixels (no room for a readable scale).
LegendLayout layout_legend(const Legend& legend, std::uint32_t width, std::uint32_t height);

// The part of the image the legend leaves for the model: everything left of its column (the
// whole image when the legend draws nothing).
PixelRect model_region(const LegendLayout& layout, std::uint32_t width, std::uint32_t height);

// Draws `legend` into `rgba` (width * height * 4 bytes, rows top to bottom) where
// layout_legend puts it.
void draw_legend(std::vector<std::uint8_t>& rgba, std::uint32_t width, std::uint32_t height, const Legend& legend);

// Tick label text for value v: %.3g, so 0.05 reads "0.05" and 1e6 reads "1e+06".
std::string legend_label(double v);

// RGBA8 of the colour `map` shows for value v over [lo, hi], as the shader samples its texture
// (texel centres at the ends, linear between texels).
std::array<std::uint8_t, 4> map_color(ColorMap map, double v, double lo, double hi);

// The grey that shells without a value (unknown thickness) are drawn in: the renderer's colour
// for values below the field threshold (shaders/shell.frag), unlit.
inline constexpr std::array<std::uint8_t, 4> kUndefinedColor{209, 209, 214, 255};
// The alerting pattern's bright stripe (FieldDisplay::alert_marked, shaders/shared.h
// MW_ALERT_RGB_A): the legend's swatch for perforated regions.
inline constexpr std::array<std::uint8_t, 4> kAlertColor{255, 0, 217, 255};

// Legend rows for the three element states (passed, warning, failed: values 0, 1, 2 through
// `map` over 0 .. 2) with the number of shells in each; the counts sum to status.size().
std::vector<LegendEntry> quality_classes(std::span<const quality::ElementStatus> status, ColorMap map);

// Part colours: the `max_rows` parts with the most shells (label, title, shell count, in the
// renderer's part colour), then "+N more parts" with the shells they hold. Parts without shells
// are not listed (they draw nothing).
LegendKey part_key(const Model& model, std::size_t max_rows = 8);

// The glyphs (red failure, yellow warning) with the number of each drawn: one per criterion a
// shell fails (failure) or only warns on (warning); no rows when no shell is flagged.
LegendKey glyph_key(std::span<const std::uint32_t> failed, std::span<const std::uint32_t> warned);

// The emphasised edges, classified as the renderer draws them from features::FeatureEdge bits per
// topology edge (non-manifold 2, free 1, part border 4 or crease 8): one row per class present.
LegendKey edge_key(std::span<const std::uint8_t> edge_bits, double crease_angle_deg);

}  // namespace mw::engine
