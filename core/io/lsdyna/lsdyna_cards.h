// Card-level text handling for LS-DYNA keyword decks: physical lines, fixed-column and
// free (comma) fields, the field-width regimes of the keyword manual, *PARAMETER
// references, and the number formatting the writers use. Internal to core/io/lsdyna.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/byte_scan.h"
#include "core/io/text_lines.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace mw::io::lsdyna {

// Field widths in force for a keyword block. Standard: the manual's 8/10/16-column
// fields. Long (*KEYWORD LONG=Y, or '+' after one keyword): every field 20 columns.
// I10 (*KEYWORD I10=Y, or '%' after one keyword): 8-column integer fields become 10.
enum class CardFormat : std::uint8_t { kStandard, kLong, kI10 };

// Lines: io::LineSpan and io::line_at (core/io/text_lines.h).

// A ',' anywhere in the line: the card is in free format.
inline bool has_comma(std::string_view line) {
  return find_byte(line.data(), line.data() + line.size(), ',') != line.data() + line.size();
}


inline bool is_comment_line(std::string_view line) { return !line.empty() && line[0] == '$'; }

// One field of a card layout, described in standard format.
struct FieldSpec {
  std::uint8_t width;  // columns in standard format
  bool id8;            // an 8-column integer field (widened by I10)
  const char* name;    // as the manual names it, for error messages
};
using CardLayout = std::span<const FieldSpec>;

inline constexpr int kMaxFields = 12;

// Columns field `f` occupies in `format`.
int field_width(const FieldSpec& f, CardFormat format);

// The fields of one card line, split by the layout (fixed columns) or, when the line holds
// a comma, by commas (free format). A field past the end of a short line is absent.
struct CardFields {
  std::array<std::string_view, kMaxFields> text{};  // untrimmed field text
  std::array<std::uint32_t, kMaxFields> column{};   // 1-based column of the field's first byte
  std::array<std::uint32_t, kMaxFields> width{};    // fixed width (free format: text length)
  int count = 0;      // fields present on the line
  bool free = false;  // comma separated
};
// Splits `line` by `layout` (at most kMaxFields fields are looked at).
void split_card(std::string_view line, CardLayout layout, CardFormat format, CardFields& out);

// A *PARAMETER value. Character parameters and expressions are kept as names only, so a
// reference to them is reported rather than misread.
struct Parameter {
  char type = 'R';  // 'R', 'I', 'C', or 'X' (expression: not evaluated)
  double value = 0;
};

// Parameters by name. References in fields are "&name" (or "-&name" for the negative).
class Parameters {
 public:
  // Returns false when `name` already had a definition (which is then kept or replaced as
  // `replace` says).
  bool define(std::string_view name, Parameter p, bool replace);
  const Parameter* find(std::string_view name) const;
  bool empty() const { return items_.empty(); }

 private:
  std::map<std::string, Parameter, std::less<>> items_;
  // Lower-case name -> parameter, nullptr when two names differ only in case.
  std::map<std::string, const Parameter*, std::less<>> folded_;
};

// Outcome of reading one field.
enum class FieldStatus : std::uint8_t {
  kValue,       // parsed
  kBlank,       // blank or absent: the manual's default applies
  kBad,         // not a number of the required kind
  kUnresolved,  // a &parameter reference that names no numeric parameter
};

// Integer fields hold values strictly between -kMaxInteger and kMaxInteger.
inline constexpr std::int64_t kMaxInteger = 1'000'000'000'000'000'000;

// Reads field k as an integer / real; parameters may be null (no references resolved).
// Inline fast paths for the plain forms that make up nearly every card; the rest (signs,
// exponent letters, references) goes through the full parsers.
FieldStatus read_int_slow(std::string_view s, const Parameters* params, std::int64_t& out);
FieldStatus read_real_slow(std::string_view s, const Parameters* params, double& out);

inline std::string_view trim_field(std::string_view s) {
  const char* b = s.data();
  const char* e = b + s.size();
  while (b < e && (*b == ' ' || *b == '\t')) ++b;
  while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) --e;
  return {b, static_cast<std::size_t>(e - b)};
}

inline FieldStatus read_int(const CardFields& f, int k, const Parameters* params, std::int64_t& out) {
  if (k >= f.count) return FieldStatus::kBlank;
  const std::string_view s = trim_field(f.text[static_cast<std::size_t>(k)]);
  if (s.empty()) return FieldStatus::kBlank;
  const char* p = s.data();
  const char* e = p + s.size();
  const bool negative = *p == '-';
  if (negative) ++p;
  // Up to 18 digits cannot overflow 64 bits.
  if (p == e || e - p > 18) return read_int_slow(s, params, out);
  std::int64_t v = 0;
  for (; p < e; ++p) {
    const unsigned d = static_cast<unsigned>(*p) - '0';
    if (d > 9) return read_int_slow(s, params, out);
    v = v * 10 + static_cast<std::int64_t>(d);
  }
  out = negative ? -v : v;
  return FieldStatus::kValue;
}

inline FieldStatus read_real(const CardFields& f, int k, const Parameters* params, double& out) {
  if (k >= f.count) return FieldStatus::kBlank;
  const std::string_view s = trim_field(f.text[static_cast<std::size_t>(k)]);
  if (s.empty()) return FieldStatus::kBlank;
  // from_chars also takes "nan" and "inf": those go to the slow path, which rejects them.
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  if (r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out)) return FieldStatus::kValue;
  return read_real_slow(s, params, out);
}

// Fixed-column fast paths for the plain numbers that fill nearly every *NODE and
// *ELEMENT_SHELL card. They accept a field of digits with an optional leading '-' (and,
// for reals, a '.' and an e/E exponent) between blanks, and return false for anything
// else (blank, '+', D exponents, references, garbage): the caller then takes the general
// path, which also words the error.
inline bool fast_int(std::string_view field, std::int64_t& out) {
  const std::string_view s = trim_field(field);
  const char* p = s.data();
  const char* e = p + s.size();
  const bool negative = p < e && *p == '-';
  if (negative) ++p;
  if (p == e || e - p > 18) return false;
  std::int64_t v = 0;
  for (; p < e; ++p) {
    const unsigned d = static_cast<unsigned>(*p) - '0';
    if (d > 9) return false;
    v = v * 10 + static_cast<std::int64_t>(d);
  }
  out = negative ? -v : v;
  return true;
}

// The value of eight ASCII digits packed little-endian in `w` (byte 0 = first digit),
// converted together; false when any byte is not a digit.
inline bool swar_digits8(std::uint64_t w, std::uint64_t& v) {
  if ((w & 0xF0F0F0F0F0F0F0F0ull) != 0x3030303030303030ull ||
      ((w + 0x0606060606060606ull) & 0xF0F0F0F0F0F0F0F0ull) != 0x3030303030303030ull)
    return false;
  std::uint64_t d = w - 0x3030303030303030ull;
  d = (d * 10 + (d >> 8)) & 0x00FF00FF00FF00FFull;
  d = (d * 100 + (d >> 16)) & 0x0000FFFF0000FFFFull;
  v = (d * 10000 + (d >> 32)) & 0xFFFFFFFFull;
  return true;
}

// fast_int for a field of exactly 8 bytes (standard-format ids): right-aligned digits
// behind blanks, converted eight at a time. False for anything else (signs, blanks inside
// or after the digits, an all-blank field): the caller falls back to fast_int.
inline bool fast_id8(const char* p, std::int64_t& out) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);  // byte 0 = first column (little-endian)
  static_assert(std::endian::native == std::endian::little);
  constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7Full;
  // 0x80 in exactly the blank bytes (zero bytes of t, found without borrows between bytes).
  const std::uint64_t t = v ^ 0x2020202020202020ull;
  const std::uint64_t blanks = ~(((t & kLow7) + kLow7) | t | kLow7);
  const std::uint64_t run = (blanks >> 7) * 0xFF;  // 0xFF per blank byte
  if ((run & (run + 1)) != 0 || run == ~0ull) return false;  // blanks must be leading only
  std::uint64_t d;
  if (!swar_digits8(v | (blanks >> 3), d)) return false;  // leading blanks read as '0'
  out = static_cast<std::int64_t>(d);
  return true;
}

// Exact powers of ten: Clinger's fast path (a mantissa below 2^53 times or over one of
// these is a single correctly rounded operation, so the result equals strtod's).
inline constexpr double kExactPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                         1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// True when the 8 bytes at p are all decimal digits; their value in `v`.
inline bool digits8(const char* p, std::uint64_t& v) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);  // byte 0 = first digit (little-endian)
  return swar_digits8(w, v);
}

// Appends the digit run at p (up to e) to m, eight digits at a time where it can; returns
// the end of the run. False (m unusable) once m passes 2^53: fast_real refuses such
// mantissas anyway, and m never shrinks, so stopping early changes no answer.
inline bool digit_run(const char*& p, const char* e, std::uint64_t& m, int& count) {
  constexpr std::uint64_t kMax = std::uint64_t{1} << 53;
  for (std::uint64_t g; e - p >= 8 && digits8(p, g); p += 8, count += 8) {
    if (m > kMax / 100'000'000) return false;  // m * 10^8 would pass 2^53 (and might overflow)
    m = m * 100'000'000 + g;
  }
  for (; p < e && static_cast<unsigned>(*p) - '0' <= 9; ++p, ++count) {
    if (m > kMax) return false;
    m = m * 10 + static_cast<unsigned>(*p - '0');
  }
  return m <= kMax;
}

inline bool fast_real(std::string_view field, double& out) {
  const std::string_view s = trim_field(field);
  const char* p = s.data();
  const char* e = p + s.size();
  const bool negative = p < e && *p == '-';
  if (negative) ++p;
  std::uint64_t m = 0;
  int int_digits = 0, frac_digits = 0, exp10 = 0;
  if (!digit_run(p, e, m, int_digits)) return false;
  if (p < e && *p == '.') {
    ++p;
    if (!digit_run(p, e, m, frac_digits)) return false;
    exp10 = -frac_digits;
  }
  if (int_digits + frac_digits == 0) return false;
  if (p < e && (*p == 'e' || *p == 'E')) {
    ++p;
    bool eneg = false;
    if (p < e && (*p == '+' || *p == '-')) eneg = *p++ == '-';
    int x = 0, xd = 0;
    for (; p < e && static_cast<unsigned>(*p) - '0' <= 9; ++p) {
      x = x * 10 + (*p - '0');
      if (++xd > 4) return false;
    }
    if (xd == 0) return false;
    exp10 += eneg ? -x : x;
  }
  if (p != e || exp10 < -22 || exp10 > 22) return false;
  double v = static_cast<double>(m);
  v = exp10 < 0 ? v / kExactPow10[-exp10] : v * kExactPow10[exp10];
  out = negative ? -v : v;
  return true;
}

// fast_real for a field of exactly 16 bytes (the standard *NODE coordinate) in its common
// shape: leading blanks, an optional '-', digits with at most one '.', no exponent. The 16
// bytes are classified at once (SSE2, in every x86-64), the '.' is squeezed out by a byte
// shift under a mask, and the digits converted eight at a time; the mantissa and the single
// correctly rounded division are fast_real's, so are the value and its bits. False for
// anything else: the caller then asks fast_real, which also takes exponents, trailing
// blanks and tabs. (Measured: 15 ns a field against fast_real's 25.)
#if defined(__SSE2__)
// kFrontOnes + k: 0xFF in bytes [0, 16 - k), for k in 0..16.
alignas(32) inline constexpr unsigned char kFrontOnes[32] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
                                                             0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
// Divisor for k digits after the '.' (k = 16: no '.').
inline constexpr double kFractionDivisor[17] = {1e0, 1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7, 1e8,
                                                1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e0};

inline bool fast_real16(const char* p, double& out) {
  const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i t = _mm_sub_epi8(x, _mm_set1_epi8('0'));
  const __m128i is_digit = _mm_cmpeq_epi8(_mm_min_epu8(t, _mm_set1_epi8(9)), t);
  const auto bits = [](__m128i m) { return static_cast<unsigned>(_mm_movemask_epi8(m)); };
  const unsigned digits = bits(is_digit);
  const unsigned blanks = bits(_mm_cmpeq_epi8(x, _mm_set1_epi8(' ')));
  const unsigned minus = bits(_mm_cmpeq_epi8(x, _mm_set1_epi8('-')));
  const unsigned dot = bits(_mm_cmpeq_epi8(x, _mm_set1_epi8('.')));
  const unsigned lead = static_cast<unsigned>(std::countr_one(blanks));
  const unsigned start = lead + (minus != 0);
  // Blanks only in front, at most one '.', one '-' right after the blanks, digits elsewhere.
  // One verdict at the end: no branch to mispredict on the digits' shape.
  bool ok = (blanks == (1u << lead) - 1) & ((dot & (dot - 1)) == 0) & (digits != 0) &
            ((minus == 0) | (minus == 1u << lead)) & (digits == (0xFFFFu & (0xFFFFu << start) & ~dot));
  // Blanks and the sign read as '0' (leading zeros change nothing).
  const __m128i y = _mm_or_si128(_mm_and_si128(is_digit, x), _mm_andnot_si128(is_digit, _mm_set1_epi8('0')));
  // Squeeze the '.' out: bytes up to it come from one byte earlier, a '0' enters in front.
  const unsigned frac = dot != 0 ? 15u - static_cast<unsigned>(std::countr_zero(dot)) : 16u;
  const __m128i front = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kFrontOnes + frac));
  const __m128i z = _mm_or_si128(_mm_or_si128(_mm_and_si128(front, _mm_slli_si128(y, 1)), _mm_andnot_si128(front, y)),
                                 _mm_and_si128(front, _mm_cvtsi32_si128('0')));
  std::uint64_t hi = 0, lo = 0;
  ok &= swar_digits8(static_cast<std::uint64_t>(_mm_cvtsi128_si64(z)), hi);
  ok &= swar_digits8(static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(z, z))), lo);
  const std::uint64_t m = hi * 100'000'000 + lo;
  ok &= m <= (std::uint64_t{1} << 53);
  const double v = static_cast<double>(m) / kFractionDivisor[frac];
  out = minus != 0 ? -v : v;
  return ok;
}
#else
inline bool fast_real16(const char*, double&) { return false; }
#endif

// The trimmed text of field k ("" when absent).
std::string_view field_text(const CardFields& f, int k);

// The "_"-separated option words after `base` in keyword `name` (ELEMENT_SHELL_THICKNESS_BETA,
// base ELEMENT_SHELL -> THICKNESS, BETA).
std::vector<std::string_view> option_words(std::string_view name, std::string_view base);

// Formatting for the writers. Appends `s` right-aligned in `width` columns (as is when it
// is longer).
void append_right(std::string& out, std::string_view s, int width);
// Most precise text of at most `width` columns that reads back as `v` (format_real_fit).
std::string real_text(double v, int width);
// Shortest text that reads back exactly as `v` (free-format fields).
std::string real_text_exact(double v);

}  // namespace mw::io::lsdyna
