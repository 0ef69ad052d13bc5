#include "engine/legend.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>

#include "engine/renderer.h"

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

// Texels the legend samples its colour map at (as many as the renderer's texture).
constexpr std::size_t kLegendTexels = 256;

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

int text_width(const std::string& s, int scale) { return stb_easy_font_width(const_cast<char*>(s.c_str())) * scale; }

// `s` cut (with "...") to at most `max_w` pixels.
std::string fit_text(const std::string& s, int max_w, int scale) {
  if (text_width(s, scale) <= max_w) return s;
  std::string t = s;
  while (!t.empty() && text_width(t + "...", scale) > max_w) t.pop_back();
  return t + "...";
}

// Words of `s` in lines of at most `max_w` pixels (a word longer than a line is cut).
std::vector<std::string> wrap_text(const std::string& s, int max_w, int scale) {
  std::vector<std::string> lines;
  std::string line, word;
  auto flush_word = [&] {
    if (word.empty()) return;
    const std::string joined = line.empty() ? word : line + " " + word;
    if (text_width(joined, scale) <= max_w || line.empty()) {
      line = joined;
    } else {
      lines.push_back(line);
      line = word;
    }
    word.clear();
  };
  for (char ch : s) {
    if (ch == ' ') flush_word();
    else word += ch;
  }
  flush_word();
  if (!line.empty()) lines.push_back(line);
  for (std::string& l : lines) l = fit_text(l, max_w, scale);
  return lines;
}

std::string row_text(const LegendEntry& e) {
  return e.count >= 0 ? e.label + ": " + std::to_string(e.count) : e.label;
}

std::array<std::uint8_t, 4> rgba8(const std::array<float, 4>& c) {
  std::array<std::uint8_t, 4> out{};
  for (int i = 0; i < 4; ++i) out[std::size_t(i)] = std::uint8_t(std::lround(std::clamp(c[std::size_t(i)], 0.0f, 1.0f) * 255.0f));
  return out;
}

}  // namespace

std::string legend_label(double v) {
  if (std::abs(v) < 1e-300) v = 0;  // no "-0"
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::array<std::uint8_t, 4> map_color(ColorMap map, double v, double lo, double hi) {
  const std::vector<std::uint8_t> tex = color_map_texels(map, kLegendTexels);
  const double t = std::clamp(hi > lo ? (v - lo) / (hi - lo) : 0.0, 0.0, 1.0) * double(kLegendTexels - 1);
  const std::size_t k = std::min<std::size_t>(std::size_t(t), kLegendTexels - 2);
  const double f = t - double(k);
  std::array<std::uint8_t, 4> c{};
  for (std::size_t i = 0; i < 4; ++i)
    c[i] = std::uint8_t(std::lround((1 - f) * tex[4 * k + i] + f * tex[4 * (k + 1) + i]));
  return c;
}

std::vector<LegendEntry> quality_classes(std::span<const quality::ElementStatus> status, ColorMap map) {
  long long n[3] = {0, 0, 0};
  for (quality::ElementStatus s : status) ++n[std::min<std::size_t>(std::size_t(s), 2)];
  return {{map_color(map, 0, 0, 2), "passed", n[0]},
          {map_color(map, 1, 0, 2), "warning", n[1]},
          {map_color(map, 2, 0, 2), "failed", n[2]}};
}

LegendKey part_key(const Model& model, std::size_t max_rows) {
  std::vector<long long> shells(model.parts.size(), 0);
  for (std::uint32_t p : model.shells.part)
    if (p < shells.size()) ++shells[p];
  std::vector<std::uint32_t> order;
  for (std::uint32_t p = 0; p < shells.size(); ++p)
    if (shells[p] > 0) order.push_back(p);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return shells[a] > shells[b]; });
  LegendKey key;
  const std::size_t shown = std::min(order.size(), max_rows);
  key.title = order.size() > shown ? "parts (top " + std::to_string(shown) + " of " + std::to_string(order.size()) + " by shells)"
                                   : "parts";
  for (std::size_t i = 0; i < shown; ++i) {
    const Part& part = model.parts[order[i]];
    std::string label = part.label == kNoLabel ? std::string("(no label)") : std::to_string(part.label);
    if (!part.title.empty()) label += " " + part.title;
    key.entries.push_back({rgba8(part_color(order[i])), label, shells[order[i]]});
  }
  if (order.size() > shown) {
    long long rest = 0;
    for (std::size_t i = shown; i < order.size(); ++i) rest += shells[order[i]];
    key.entries.push_back({{0, 0, 0, 255}, "+" + std::to_string(order.size() - shown) + " more parts, shells", rest,
                           LegendMark::kNone});
  }
  return key;
}

LegendKey glyph_key(std::span<const std::uint32_t> failed, std::span<const std::uint32_t> warned) {
  long long nf = 0, nw = 0;
  for (std::size_t e = 0; e < failed.size(); ++e) {
    const std::uint32_t w = e < warned.size() ? warned[e] & ~failed[e] : 0u;
    nf += std::popcount(failed[e]);
    nw += std::popcount(w);
  }
  LegendKey key{"glyphs (one per criterion)", {}};
  if (nf > 0) key.entries.push_back({{230, 13, 13, 255}, "failure", nf, LegendMark::kLine});  // shaders/glyph.frag
  if (nw > 0) key.entries.push_back({{242, 217, 26, 255}, "warning", nw, LegendMark::kLine});
  return key;
}

LegendKey edge_key(std::span<const std::uint8_t> edge_bits, double crease_angle_deg) {
  long long feature = 0, free_edges = 0, non_manifold = 0;
  for (std::uint8_t b : edge_bits) {  // the renderer's classification (upload_topology)
    if (b & 2u) ++non_manifold;
    else if (b & 1u) ++free_edges;
    else if (b & (4u | 8u)) ++feature;
  }
  LegendKey key{"edges (crease > " + legend_label(crease_angle_deg) + " deg)", {}};
  if (feature > 0)  // shaders/feature.frag colours
    key.entries.push_back({{31, 31, 36, 255}, "crease, part border", feature, LegendMark::kLine});
  if (free_edges > 0) key.entries.push_back({{0, 0, 0, 255}, "free edge", free_edges, LegendMark::kLine});
  if (non_manifold > 0) key.entries.push_back({{217, 26, 217, 255}, "non-manifold edge", non_manifold, LegendMark::kLine});
  return key;
}

LegendLayout layout_legend(const Legend& legend, std::uint32_t width, std::uint32_t height) {
  LegendLayout out;
  bool any_key = false;
  for (const LegendKey& k : legend.keys) any_key |= !k.entries.empty();
  if (width < 160 || height < 120 || (legend.title.empty() && !legend.gradient && legend.classes.empty() && !any_key))
    return out;
  const int s = height >= 600 ? 2 : 1;
  out.scale = s;
  const int W = int(width), H = int(height);
  const int line = 11 * s, mark = 8 * s, mark_gap = 5 * s, margin = 8 * s;
  const int max_w = int(0.3 * W);
  const int bar_w = 14 * s, tick_gap = 7 * s;
  // Widths: the column is as wide as its widest line, at most max_w.
  int need = 0;
  for (const std::string& t : wrap_text(legend.title, max_w, s)) need = std::max(need, text_width(t, s));
  if (legend.gradient) {
    int lw = 0;
    for (int i = 0; i < std::max(2, legend.ticks); ++i) {
      const double f = double(i) / double(std::max(2, legend.ticks) - 1);
      lw = std::max(lw, text_width(legend_label(legend.range_min + f * (legend.range_max - legend.range_min)), s));
    }
    need = std::max(need, bar_w + tick_gap + lw);
  }
  auto row_w = [&](const LegendEntry& e) { return (e.mark == LegendMark::kNone ? 0 : mark + mark_gap) + text_width(row_text(e), s); };
  for (const LegendEntry& e : legend.classes) need = std::max(need, row_w(e));
  for (const LegendKey& k : legend.keys) {
    if (k.entries.empty()) continue;
    need = std::max(need, text_width(k.title, s));
    for (const LegendEntry& e : k.entries) need = std::max(need, row_w(e));
  }
  const int col_w = std::min(need, max_w);
  const int x0 = W - margin - col_w;
  const std::vector<std::string> title_lines = wrap_text(legend.title, col_w, s);
  // Heights: everything but the bar, then the bar takes what is left (at most half the image).
  int fixed = static_cast<int>(title_lines.size()) * line + (title_lines.empty() ? 0 : 3 * s);
  fixed += int(legend.classes.size()) * line + (legend.classes.empty() ? 0 : 4 * s);
  for (const LegendKey& k : legend.keys)
    if (!k.entries.empty()) fixed += 6 * s + line * int(wrap_text(k.title, col_w, s).size() + k.entries.size());
  int bar_h = 0;
  if (legend.gradient) {
    bar_h = std::clamp(H - 2 * margin - fixed - 12 * s, 40 * s, H / 2);
    fixed += bar_h + 12 * s;  // half a label above the top tick and below the bottom one
  }
  int y = std::max(margin, (H - fixed) / 3);  // a little above the middle when there is room
  const int top = y;
  auto add_text = [&](int x, int yy, const std::string& t) { out.texts.push_back({x, yy, t}); };
  for (const std::string& t : title_lines) add_text(x0, y, t), y += line;
  if (!title_lines.empty()) y += 3 * s;
  if (legend.gradient) {
    y += 6 * s;
    out.bar = {x0, y, x0 + bar_w, y + bar_h};
    const int ticks = std::max(2, legend.ticks);
    for (int i = 0; i < ticks; ++i) {
      const double f = double(i) / double(ticks - 1);
      const int ty = y + int(std::lround((1.0 - f) * double(bar_h - 1)));
      add_text(x0 + bar_w + tick_gap, ty - 4 * s,
               fit_text(legend_label(legend.range_min + f * (legend.range_max - legend.range_min)), col_w - bar_w - tick_gap, s));
    }
    y += bar_h + 6 * s;
  }
  auto add_row = [&](const LegendEntry& e, std::vector<LegendRect>& marks) {
    int tx = x0;
    if (e.mark != LegendMark::kNone) {
      marks.push_back({x0, y + 1 * s, x0 + mark, y + 1 * s + mark});
      tx += mark + mark_gap;
    } else {
      marks.push_back({});
    }
    // A long name is cut, never its count.
    const std::string count = e.count >= 0 ? ": " + std::to_string(e.count) : std::string();
    add_text(tx, y + s, fit_text(e.label, x0 + col_w - tx - text_width(count, s), s) + count);
    y += line;
  };
  for (const LegendEntry& e : legend.classes) add_row(e, out.class_marks);
  if (!legend.classes.empty()) y += 4 * s;
  out.key_marks.resize(legend.keys.size());
  for (std::size_t k = 0; k < legend.keys.size(); ++k) {
    if (legend.keys[k].entries.empty()) continue;
    y += 6 * s;
    for (const std::string& t : wrap_text(legend.keys[k].title, col_w, s)) add_text(x0, y, t), y += line;
    for (const LegendEntry& e : legend.keys[k].entries) add_row(e, out.key_marks[k]);
  }
  out.panel = {x0 - 2 * s, top - 2 * s, W - margin + 2 * s, y + 2 * s};
  return out;
}

PixelRect model_region(const LegendLayout& layout, std::uint32_t width, std::uint32_t height) {
  if (layout.panel.empty()) return {0, 0, double(width), double(height)};
  return {0, 0, double(std::max(layout.panel.x0 - 4 * layout.scale, 1)), double(height)};
}

void draw_legend(std::vector<std::uint8_t>& rgba, std::uint32_t width, std::uint32_t height, const Legend& legend) {
  if (rgba.size() < std::size_t(width) * height * 4) return;
  const LegendLayout lay = layout_legend(legend, width, height);
  if (lay.panel.empty()) return;
  Canvas cv{rgba, int(width), int(height)};
  const int s = lay.scale;
  const std::uint8_t ink[4] = {25, 25, 30, 255}, paper[4] = {255, 255, 255, 255}, hatch[4] = {200, 200, 200, 255};
  if (!lay.bar.empty()) {
    const std::vector<std::uint8_t> tex = color_map_texels(legend.map, 256);
    const double lo = legend.range_min, span = legend.range_max - legend.range_min;
    const int bar_h = lay.bar.y1 - lay.bar.y0, bar_w = lay.bar.x1 - lay.bar.x0, x0 = lay.bar.x0, y0 = lay.bar.y0;
    // Top = range maximum. Rows whose value is below the threshold are hatched (not drawn).
    for (int r = 0; r < bar_h; ++r) {
      const double t = bar_h > 1 ? 1.0 - double(r) / double(bar_h - 1) : 0.0;
      const double v = lo + t * span;
      const std::size_t k = std::min<std::size_t>(255, std::size_t(std::lround(t * 255.0)));
      const bool hidden = v < double(legend.threshold);
      for (int x = 0; x < bar_w; ++x) {
        const std::uint8_t* c = hidden ? (((x + r) / (3 * s)) % 2 ? paper : hatch) : &tex[4 * k];
        cv.fill(x0 + x, y0 + r, x0 + x + 1, y0 + r + 1, c);
      }
    }
    cv.fill(x0 - 1, y0 - 1, x0 + bar_w + 1, y0, ink);
    cv.fill(x0 - 1, y0 + bar_h, x0 + bar_w + 1, y0 + bar_h + 1, ink);
    cv.fill(x0 - 1, y0, x0, y0 + bar_h, ink);
    cv.fill(x0 + bar_w, y0, x0 + bar_w + 1, y0 + bar_h, ink);
    const int ticks = std::max(2, legend.ticks);
    for (int i = 0; i < ticks; ++i) {
      const double f = double(i) / double(ticks - 1);
      const int y = y0 + int(std::lround((1.0 - f) * double(bar_h - 1)));
      cv.fill(x0 + bar_w, y, x0 + bar_w + 5 * s, y + std::max(1, s / 2 + 1), ink);
    }
  }
  auto draw_mark = [&](const LegendRect& r, const LegendEntry& e) {
    if (r.empty()) return;
    if (e.mark == LegendMark::kLine) {
      const int cy = (r.y0 + r.y1) / 2;
      cv.fill(r.x0, cy - s, r.x1, cy + s, e.color.data());
      return;
    }
    cv.fill(r.x0 - 1, r.y0 - 1, r.x1 + 1, r.y1 + 1, ink);
    cv.fill(r.x0, r.y0, r.x1, r.y1, e.color.data());
  };
  for (std::size_t i = 0; i < legend.classes.size() && i < lay.class_marks.size(); ++i)
    draw_mark(lay.class_marks[i], legend.classes[i]);
  for (std::size_t k = 0; k < legend.keys.size() && k < lay.key_marks.size(); ++k)
    for (std::size_t i = 0; i < legend.keys[k].entries.size() && i < lay.key_marks[k].size(); ++i)
      draw_mark(lay.key_marks[k][i], legend.keys[k].entries[i]);
  for (const LegendLayout::Text& t : lay.texts) cv.text(t.x, t.y, t.text, s, ink);
}

}  // namespace mw::engine
