// Checks of command-line values, attached to the options with ->check(...): a failed check is a
// CLI11 ValidationError, printed as "--option: message" with exit status 2. CLI11's own
// CLI::Range lets NaN through (every comparison with NaN is false) and its unsigned options take
// "-1", so numeric options use these instead.
#pragma once

#include <CLI/CLI.hpp>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>

#include "core/io/text_fields.h"

namespace mw::cli {

// A finite number in [lo, hi] (lo_open: lo itself excluded), as strtod reads it.
inline CLI::Validator finite_in(double lo, double hi, bool lo_open = false) {
  auto fmt = [](double v) {
    std::string s = std::to_string(v);
    if (s.find('.') != std::string::npos) {
      while (s.back() == '0') s.pop_back();
      if (s.back() == '.') s.pop_back();
    }
    return s;
  };
  const std::string range = (lo_open ? "(" : "[") + fmt(lo) + ", " +
                            (hi == std::numeric_limits<double>::max() ? std::string("...") : fmt(hi)) + "]";
  return CLI::Validator(
      [lo, hi, lo_open, range](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        const double v = std::strtod(begin, &end);
        if (text.empty() || std::isspace(static_cast<unsigned char>(text.front())) != 0 || end != begin + text.size())
          return io::quote_excerpt(text, 40) + " is not a number";
        if (!std::isfinite(v)) return io::quote_excerpt(text, 40) + " is not a finite number";
        if (v < lo || v > hi || (lo_open && v == lo)) return io::quote_excerpt(text, 40) + " is outside " + range;
        return {};
      },
      "FINITE in " + range);
}

// A finite number, any sign.
inline CLI::Validator finite_number() {
  return finite_in(std::numeric_limits<double>::lowest(), std::numeric_limits<double>::max());
}

// A finite number above zero.
inline CLI::Validator finite_positive() { return finite_in(0.0, std::numeric_limits<double>::max(), true); }

// A whole number in [lo, hi], written as digits with an optional leading '-'.
inline CLI::Validator whole_in(std::int64_t lo, std::uint64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const bool negative = !text.empty() && text.front() == '-';
        const char* first = text.data() + (negative ? 1 : 0);
        const char* last = text.data() + text.size();
        std::uint64_t magnitude = 0;
        const auto [p, ec] = std::from_chars(first, last, magnitude);
        if (first == last || p != last)
          return io::quote_excerpt(text, 40) + " is not a whole number";
        const std::string outside = io::quote_excerpt(text, 40) + " is outside " + range;
        if (ec == std::errc::result_out_of_range) return outside;
        if (negative && magnitude != 0) {
          // -magnitude < lo, written without negating past the type's range.
          if (lo >= 0 || magnitude - 1 > static_cast<std::uint64_t>(-(lo + 1))) return outside;
        } else if (magnitude > hi || (lo > 0 && magnitude < static_cast<std::uint64_t>(lo))) {
          return outside;
        }
        return {};
      },
      "INT in " + range);
}

// A text value that must not be empty (an output path "", --select "").
inline CLI::Validator non_empty() {
  return CLI::Validator([](std::string& text) -> std::string { return text.empty() ? "must not be empty" : ""; },
                        "NONEMPTY");
}

}  // namespace mw::cli
