// The colour legend of a scalar field (issue #5): a vertical bar of the colour-map texels with
// labelled ticks and a title, composited on the CPU into an RGBA8 image after read-back, so the
// headless PNG carries its own scale. (The editor draws its legend with ImGui from the same
// numbers.)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/colormap.h"

namespace mw::engine {

struct Legend {
  std::string title;       // e.g. "distance to original [mm]"
  float range_min = 0, range_max = 1;
  ColorMap map = ColorMap::kRainbow;
  // Values below this are not drawn (FieldDisplay::threshold); shown as a hatched bar segment.
  float threshold = -1e30f;
  int ticks = 5;           // labelled ticks, ends included (>= 2)
};

// Draws `legend` into the right-hand side of `rgba` (width * height * 4 bytes, rows top to
// bottom). Images smaller than 160 x 120 pixels are left unchanged (no room for a readable scale).
void draw_legend(std::vector<std::uint8_t>& rgba, std::uint32_t width, std::uint32_t height, const Legend& legend);

// Tick label text for value v: %.3g, so 0.05 reads "0.05" and 1e6 reads "1e+06".
std::string legend_label(double v);

}  // namespace mw::engine
