// Number and field parsing shared by the deck readers. Fast (std::from_chars) and strict:
// a field parses completely or the caller gets false and reports file, line and column.
#pragma once

#include <cstddef>
#include <cstring>

#include <cstdint>
#include <string>
#include <string_view>

namespace mw::io {

// Strips spaces and tabs on both sides.
std::string_view trim(std::string_view s);

// Integer field: optional sign and digits, surrounding blanks allowed. Blank -> false.
bool parse_int(std::string_view field, std::int64_t& out);

// Real field as written by FE pre-processors: "1", "-1.5", ".5", "5.", "1e3", "1.E+03",
// "1.0D-3" (Fortran D exponent) and, when allow_implicit_exponent is set, the Nastran forms
// "1.0-3" / "1.+3" (exponent sign without a letter). Surrounding blanks allowed. Blank -> false.
bool parse_real(std::string_view field, double& out, bool allow_implicit_exponent = false);

// Why parse_int / parse_real rejected `field`, for the message after the quoted field:
// "is out of range" for a well-formed number beyond the type ("1e400", 2^63), "is not a
// finite number" for nan/inf, otherwise "is not an integer" / "is not a number".
// (parse_real reads underflow such as "1e-400" as 0 and rejects nan and inf.)
std::string_view number_problem(std::string_view field, bool integer, bool allow_implicit_exponent = false);

// A field or line quoted for a message: at most `max_chars` characters of it, control and
// non-ASCII bytes escaped (\t, \r, \0, \xNN), and "..." plus the full length when cut.
std::string quote_excerpt(std::string_view text, std::size_t max_chars = 80);

// "x = inf, z = nan": the coordinates of a point that cannot be written, for a message.
std::string non_finite_axes(const double* p);

// True when the field holds only blanks.
bool is_blank(std::string_view field);

// Case-insensitive ASCII comparisons for keywords.
bool iequals(std::string_view a, std::string_view b);
bool istarts_with(std::string_view s, std::string_view prefix);

// std::to_chars(out, out + 32, value)'s bytes (the shortest text that reads back), without its
// cost for most coordinates: 1 <= |v| < 1e15 with a fraction is rounded exactly in integers.
// Returns the length; `out` has room for 40.
int to_chars_shortest(double value, char* out);

// Shortest text of at most `width` characters that reads back as `value`, or as close as the
// width allows (most significant digits kept). Used to rewrite moved nodes in fixed-column
// cards. implicit_exponent: Nastran style "1.234-5" for the tightest fit in 8 columns.
// Returns the number of characters written to `out` (<= width, out has room for width).
int format_real_fit(double value, int width, char* out, bool implicit_exponent = false);
// The plain twin of format_real_fit (same bytes for every input): the loop over precisions
// that builds every candidate. format_real_fit hands it the cases its fast path does not cover.
int format_real_fit_reference(double value, int width, char* out, bool implicit_exponent = false);

// n bytes from s to d for the short fields of deck cards: up to 32 bytes as two overlapping
// fixed-size copies the compiler inlines (a library call per field costs more than the
// field), longer ones by memcpy. The export writers and format_real_fit share it.
inline void copy_short(char* d, const char* s, std::size_t n) {
  if (n > 32) {
    std::memcpy(d, s, n);
  } else if (n >= 16) {
    std::memcpy(d, s, 16);
    std::memcpy(d + n - 16, s + n - 16, 16);
  } else if (n >= 8) {
    std::memcpy(d, s, 8);
    std::memcpy(d + n - 8, s + n - 8, 8);
  } else if (n >= 4) {
    std::memcpy(d, s, 4);
    std::memcpy(d + n - 4, s + n - 4, 4);
  } else {
    for (std::size_t i = 0; i < n; ++i) d[i] = s[i];
  }
}

}  // namespace mw::io
