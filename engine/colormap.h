// Colour maps for scalar fields: the CPU table that becomes the renderer's 1D texture
// (MW_COLORMAP_TEXELS RGBA8 texels). The same table is the reference the tests compare with.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace mw::engine {

// kTraffic: green, yellow, red for the three element states (ok, warning, failure).
enum class ColorMap { kRainbow, kViridis, kCoolWarm, kGray, kTraffic };

inline std::optional<ColorMap> parse_color_map(std::string_view s) {
  if (s == "rainbow") return ColorMap::kRainbow;
  if (s == "viridis") return ColorMap::kViridis;
  if (s == "coolwarm") return ColorMap::kCoolWarm;
  if (s == "gray") return ColorMap::kGray;
  if (s == "traffic") return ColorMap::kTraffic;
  return std::nullopt;
}

// `texels` RGBA8 entries (4 bytes each), piecewise-linear through the map's control points
// (rainbow: the blue-to-red scale of crash post-processors; viridis: control points sampled
// from matplotlib's viridis; coolwarm: Moreland's diverging map end and mid points).
inline std::vector<std::uint8_t> color_map_texels(ColorMap map, std::size_t texels) {
  using P = std::array<float, 3>;
  static const std::vector<P> kRainbow = {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  static const std::vector<P> kViridis = {{0.267f, 0.005f, 0.329f}, {0.229f, 0.322f, 0.546f},
                                          {0.128f, 0.567f, 0.551f}, {0.369f, 0.789f, 0.383f},
                                          {0.993f, 0.906f, 0.144f}};
  static const std::vector<P> kCoolWarm = {{0.230f, 0.299f, 0.754f}, {0.865f, 0.865f, 0.865f},
                                           {0.706f, 0.016f, 0.150f}};
  static const std::vector<P> kGray = {{0, 0, 0}, {1, 1, 1}};
  static const std::vector<P> kTraffic = {{0.30f, 0.70f, 0.35f}, {0.95f, 0.85f, 0.15f}, {0.85f, 0.12f, 0.12f}};
  const std::vector<P>& cp = map == ColorMap::kRainbow   ? kRainbow
                             : map == ColorMap::kViridis ? kViridis
                             : map == ColorMap::kCoolWarm ? kCoolWarm
                             : map == ColorMap::kTraffic  ? kTraffic
                                                          : kGray;
  std::vector<std::uint8_t> out(texels * 4);
  for (std::size_t i = 0; i < texels; ++i) {
    const double t = texels > 1 ? double(i) / double(texels - 1) : 0.0;
    const double x = t * double(cp.size() - 1);
    const std::size_t k = std::min(static_cast<std::size_t>(x), cp.size() - 2);
    const double f = x - double(k);
    for (int c = 0; c < 3; ++c)
      out[4 * i + c] = static_cast<std::uint8_t>(std::lround(255.0 * ((1 - f) * cp[k][c] + f * cp[k + 1][c])));
    out[4 * i + 3] = 255;
  }
  return out;
}

// Default range of a field: min and max of its finite values, ignoring the 1e30 stand-ins for
// infinity that some metrics use; [0, 1] when there are none, and never an empty interval.
struct ValueRange {
  float lo = 0, hi = 1;
};
inline ValueRange finite_range(std::span<const float> values) {
  float lo = 1e30f, hi = -1e30f;
  for (float v : values)
    if (std::isfinite(v) && std::abs(v) < 1e29f) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi)) return {};
  return {lo, hi > lo ? hi : lo + 1};
}

// Shells without a value (NaN: a part with unknown thickness, a metric a shell has none of) are
// drawn in their own "undefined" colour, not as the top of the map: they get this value, below
// every threshold, so the renderer paints them its plain below-threshold grey (shaders/shell.frag;
// engine/legend.h kUndefinedColor). `threshold` (the field's, -inf: none) is raised just above
// the stand-in when needed. Returns how many values were undefined.
inline constexpr float kUndefinedFieldValue = -std::numeric_limits<float>::max();
inline std::size_t mark_undefined(std::span<float> values, float& threshold) {
  std::size_t n = 0;
  for (float& v : values)
    if (std::isnan(v)) v = kUndefinedFieldValue, ++n;
  if (n > 0 && !(threshold > kUndefinedFieldValue)) threshold = std::nextafter(kUndefinedFieldValue, 0.0f);
  return n;
}

}  // namespace mw::engine
