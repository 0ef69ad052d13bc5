// Comma lists of counts for the benchmarks' command lines ("1e5,1e6", "1,2"): each entry a
// whole number >= 1 written plainly or in exponent form. Header-only; benches only.
#pragma once

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

namespace mw::bench {

// The counts of `text`; a malformed entry (empty, not a number, below 1, not whole, over 1e12)
// prints "<program>: bad count '<entry>' in '<text>'" and exits 2.
inline std::vector<std::size_t> parse_count_list(std::string_view program, const char* text) {
  std::vector<std::size_t> out;
  const std::string all(text);
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = all.find(',', start);
    const std::string entry = all.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = std::strtod(entry.c_str(), &end);
    if (entry.empty() || end != entry.c_str() + entry.size() || !(v >= 1.0 && v <= 1e12) || v != std::floor(v)) {
      std::cerr << program << ": bad count '" << entry << "' in '" << all << "'\n";
      std::exit(2);
    }
    out.push_back(static_cast<std::size_t>(v));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

}  // namespace mw::bench
