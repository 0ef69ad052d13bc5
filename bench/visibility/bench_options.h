// Command line of bench_visibility and bench_visibility_floor: the same option names, lists
// where a program loops over them, and an error naming the argument that is wrong.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace mw::bench {

struct VisibilityOptions {
  std::vector<double> sizes{10'000, 100'000, 1'000'000};  // shells of the generated assembly
  std::vector<double> zooms{1, 4};                          // camera zoom after framing the model
  std::vector<double> threads{1, 0};                        // TBB threads; 0 = TBB's default
  int runs = 5;
  std::uint32_t width = 1280, height = 800;
  bool json = false;
};

// "a,b,c" of positive numbers (or 0 where `zero_ok`) into `out`; false on anything else.
inline bool parse_list(std::string_view s, bool zero_ok, std::vector<double>& out) {
  out.clear();
  std::string item;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i < s.size() && s[i] != ',') {
      item += s[i];
      continue;
    }
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(v > 0 || (zero_ok && v == 0)) || !(v < 1e12)) return false;
    out.push_back(v);
    item.clear();
  }
  return !out.empty();
}

// Parses argv into `o` (defaults as set by the caller). On a bad or unknown argument prints
// what is wrong and `usage` to stderr and returns false (the caller exits 2).
inline bool parse_visibility_options(int argc, char** argv, const char* usage, bool json_ok, VisibilityOptions& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    bool ok = v != nullptr;
    if (a == "--json" && json_ok) {
      o.json = true;
      continue;
    } else if (a == "--sizes" && ok) {
      ok = parse_list(v, false, o.sizes);
    } else if (a == "--zooms" && ok) {
      ok = parse_list(v, false, o.zooms);
    } else if (a == "--threads" && ok) {
      ok = parse_list(v, true, o.threads);
    } else if (a == "--runs" && ok) {
      std::vector<double> r;
      ok = parse_list(v, false, r) && r.size() == 1 && r[0] <= 1000;
      if (ok) o.runs = int(r[0]);
    } else if (a == "--size" && ok) {
      unsigned w = 0, h = 0;
      char tail = 0;
      ok = std::sscanf(v, "%ux%u%c", &w, &h, &tail) == 2 && w >= 2 && h >= 2 && w <= 16384 && h <= 16384;
      if (ok) o.width = w, o.height = h;
    } else {
      std::fprintf(stderr, "%s: unknown argument '%s'\nusage: %s\n", argv[0], argv[i], usage);
      return false;
    }
    if (!ok) {
      std::fprintf(stderr, "%s: bad value for %s: '%s'\nusage: %s\n", argv[0], argv[i], v ? v : "", usage);
      return false;
    }
    ++i;
  }
  return true;
}

}  // namespace mw::bench
