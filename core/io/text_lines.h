// Physical lines of a deck's text, shared by the readers: one line splitter over the byte scan.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string_view>

#include "core/base/byte_scan.h"

namespace mw::io {

// One physical line: bytes [begin, end) without "\n" or "\r\n"; next = first byte of the
// following line (== text.size() at the end).
struct LineSpan {
  std::uint64_t begin = 0;
  std::uint64_t end = 0;
  std::uint64_t next = 0;
};

// The line starting at `pos` (clamped to the text).
inline LineSpan line_at(std::string_view text, std::uint64_t pos) {
  LineSpan s;
  s.begin = std::min<std::uint64_t>(pos, text.size());
  const char* base = text.data();
  const char* nl = find_byte(base + s.begin, base + text.size(), '\n');
  s.end = static_cast<std::uint64_t>(nl - base);
  s.next = s.end < text.size() ? s.end + 1 : s.end;
  if (s.end > s.begin && text[s.end - 1] == '\r') --s.end;
  return s;
}

}  // namespace mw::io
