#include "engine/legend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wcast-align"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace mw::engine {

namespace {

struct Canvas {
  std::vector<std::uint8_t>& px;
  int w, h;
  void fill(int x0, int y0, int x1, int y1, const std::uint8_t* c) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, w), y1 = std::min(y1, h);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) std::memcpy(&px[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 4], c, 4);
  }
  // Text at (x, y) top-left, `scale` pixels per font pixel; returns the width drawn.
  int text(int x, int y, const std::string& s, int scale, const std::uint8_t* c) {
    static char buf[64 * 1024];
    char* txt = const_cast<char*>(s.c_str());
    const int quads = stb_easy_font_print(0, 0, txt, nullptr, buf, sizeof(buf));
    for (int q = 0; q < quads; ++q) {
      float v[4][4];
      std::memcpy(v, buf + q * 64, 64);  // 4 vertices of x, y, z, colour (16 bytes each)
      const float ax = std::min(v[0][0], v[2][0]), bx = std::max(v[0][0], v[2][0]);
      const float ay = std::min(v[0][1], v[2][1]), by = std::max(v[0][1], v[2][1]);
      fill(x + int(std::lround(ax * float(scale))), y + int(std::lround(ay * float(scale))),
           x + int(std::lround(bx * float(scale))), y + int(std::lround(by * float(scale))), c);
    }
    return stb_easy_font_width(txt) * scale;
  }
};

}  // namespace

std::string legend_label(double v) {
  if (std::abs(v) < 1e-300) v = 0;  // no "-0"
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

void draw_legend(std::vector<std::uint8_t>& rgba, std::uint32_t width, std::uint32_t height, const Legend& legend) {
  if (width < 160 || height < 120 || rgba.size() < std::size_t(width) * height * 4) return;
  Canvas cv{rgba, int(width), int(height)};
  const int scale = height >= 600 ? 2 : 1;
  const int bar_w = 14 * scale, bar_h = int(height) / 2;
  const int label_w = 6 * 6 * scale;  // room for "-1.23e+04"-ish labels
  const int x0 = int(width) - bar_w - label_w - 16 * scale, y0 = int(height) / 4;
  const std::uint8_t ink[4] = {25, 25, 30, 255}, paper[4] = {255, 255, 255, 255}, hatch[4] = {200, 200, 200, 255};
  const std::vector<std::uint8_t> tex = color_map_texels(legend.map, 256);
  const double lo = legend.range_min, hi = legend.range_max, span = hi - lo;
  // Bar: top = range maximum. Rows whose value is below the threshold are hatched (not drawn).
  for (int r = 0; r < bar_h; ++r) {
    const double t = bar_h > 1 ? 1.0 - double(r) / double(bar_h - 1) : 0.0;
    const double v = lo + t * span;
    const std::size_t k = std::min<std::size_t>(255, std::size_t(std::lround(t * 255.0)));
    const bool hidden = v < double(legend.threshold);
    for (int x = 0; x < bar_w; ++x) {
      const std::uint8_t* c = hidden ? (((x + r) / (3 * scale)) % 2 ? paper : hatch) : &tex[4 * k];
      cv.fill(x0 + x, y0 + r, x0 + x + 1, y0 + r + 1, c);
    }
  }
  // Frame, ticks and labels.
  cv.fill(x0 - 1, y0 - 1, x0 + bar_w + 1, y0, ink);
  cv.fill(x0 - 1, y0 + bar_h, x0 + bar_w + 1, y0 + bar_h + 1, ink);
  cv.fill(x0 - 1, y0, x0, y0 + bar_h, ink);
  cv.fill(x0 + bar_w, y0, x0 + bar_w + 1, y0 + bar_h, ink);
  const int ticks = std::max(2, legend.ticks);
  for (int i = 0; i < ticks; ++i) {
    const double f = double(i) / double(ticks - 1);
    const int y = y0 + int(std::lround((1.0 - f) * double(bar_h - 1)));
    cv.fill(x0 + bar_w, y, x0 + bar_w + 5 * scale, y + std::max(1, scale / 2 + 1), ink);
    cv.text(x0 + bar_w + 7 * scale, y - 4 * scale, legend_label(lo + f * span), scale, ink);
  }
  // Title above the bar, right-aligned to the image edge if it is long.
  const int tw = stb_easy_font_width(const_cast<char*>(legend.title.c_str())) * scale;
  const int tx = std::max(4, std::min(x0, int(width) - tw - 6 * scale));
  cv.text(tx, y0 - 16 * scale, legend.title, scale, ink);
}

}  // namespace mw::engine
