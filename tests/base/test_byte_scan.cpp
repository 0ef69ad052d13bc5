// find_byte and count_byte against the plain loops, at every alignment and length around
// their 16- and 64-byte steps, and at the very end of a buffer (they must not read past it).
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <random>
#include <string>

#include "core/base/byte_scan.h"

namespace mw {
namespace {

TEST_CASE("find_byte finds the first match at every offset and length, or returns end") {
  std::mt19937 rng(7);
  std::string text(600, 'a');
  for (char& ch : text) ch = "ab\n,"[rng() % 4 == 0 ? 1 + rng() % 3 : 0];
  for (std::size_t from = 0; from < 40; ++from)
    for (std::size_t len = 0; from + len <= text.size(); len += 1 + len / 8)
      for (const char c : {'\n', ',', 'z'}) {
        const char* b = text.data() + from;
        const char* e = b + len;
        CHECK(find_byte(b, e, c) == std::find(b, e, c));
      }
}

TEST_CASE("count_byte counts like std::count, past the 255-step counter limit too") {
  std::mt19937 rng(11);
  std::string text(64 * 600 + 77, 'x');
  for (char& ch : text) ch = rng() % 3 == 0 ? '\n' : 'x';
  for (const std::size_t len : {0ul, 1ul, 15ul, 16ul, 63ul, 64ul, 65ul, 1000ul, 64ul * 255, 64ul * 255 + 1, text.size()})
    for (std::size_t from = 0; from < 3; ++from) {
      if (from + len > text.size()) continue;
      const char* b = text.data() + from;
      CHECK(count_byte(b, b + len, '\n') == static_cast<std::size_t>(std::count(b, b + len, '\n')));
    }
  const std::string all(64 * 300, '\n');  // every byte a hit: the byte counters must not wrap
  CHECK(count_byte(all.data(), all.data() + all.size(), '\n') == all.size());
}

TEST_CASE("the scans stop at the end of the buffer") {
  // A heap block of exactly n bytes: AddressSanitizer reports any read past it.
  for (std::size_t n = 1; n < 70; ++n) {
    const auto buf = std::make_unique<char[]>(n);
    std::memset(buf.get(), 'q', n);
    CHECK(find_byte(buf.get(), buf.get() + n, '\n') == buf.get() + n);
    CHECK(count_byte(buf.get(), buf.get() + n, 'q') == n);
  }
}

}  // namespace
}  // namespace mw
