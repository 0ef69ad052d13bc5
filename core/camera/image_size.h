// Picture sizes as `render --size` and edit scripts' lasso and visible-only cameras name them:
// "WxH". In core so that a script names a viewport exactly as the renderer does.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

namespace mw {

// Image size limits, checked before anything is allocated. A side is at most what Vulkan 1.2
// guarantees every device supports for 2D images (maxImageDimension2D >= 4096 is the minimum;
// lavapipe and desktop GPUs give 16384), and the device's own limit is checked again once it is
// open. The pixel budget bounds memory: an offscreen render holds about 32 bytes per pixel
// (colour, ID and depth images, two read-back buffers, the PNG rows), so 64 Mpixel is about 2 GiB.
inline constexpr std::uint32_t kMaxImageSide = 16384;
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{8192} * 8192;

// "WxH" (or "WXH"): two whole numbers of digits only, nothing before, between or after. False
// with `why` set (what a message says after the option's name) when it is not one.
inline bool parse_image_size(const std::string& s, std::uint32_t& w, std::uint32_t& h, std::string& why) {
  const std::size_t x = s.find_first_of("xX");
  auto side = [](std::string_view t, std::uint64_t& v) {
    if (t.empty() || t.size() > 12 || t.find_first_not_of("0123456789") != std::string_view::npos) return false;
    return std::from_chars(t.data(), t.data() + t.size(), v).ec == std::errc();
  };
  std::uint64_t a = 0, b = 0;
  if (x == std::string::npos || !side(std::string_view(s).substr(0, x), a) ||
      !side(std::string_view(s).substr(x + 1), b)) {
    why = "must be WxH with whole numbers, e.g. 1024x768";
    return false;
  }
  if (a == 0 || b == 0 || a > kMaxImageSide || b > kMaxImageSide) {
    why = "each side must be from 1 to " + std::to_string(kMaxImageSide);
    return false;
  }
  if (a * b > kMaxImagePixels) {
    why = "at most " + std::to_string(kMaxImagePixels) + " pixels (" + std::to_string(kMaxImagePixels / (1024 * 1024)) +
          " Mpixel, e.g. 8192x8192) fit the render's memory budget";
    return false;
  }
  w = static_cast<std::uint32_t>(a);
  h = static_cast<std::uint32_t>(b);
  return true;
}

}  // namespace mw
