#include "core/io/text_fields.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

namespace mw::io {

std::string_view trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

bool is_blank(std::string_view field) { return trim(field).empty(); }

bool parse_int(std::string_view field, std::int64_t& out) {
  std::string_view s = trim(field);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// from_chars over [b, e) as a whole field: finite values only; an underflow ("1e-400") reads
// as the nearest double (0 or a subnormal), an overflow ("1e400") fails.
static bool real_from_chars(const char* b, const char* e, double& out) {
  const auto r = std::from_chars(b, e, out);
  if (r.ptr != e) return false;
  if (r.ec == std::errc()) return std::isfinite(out);
  if (r.ec != std::errc::result_out_of_range) return false;
  const std::string copy(b, e);  // cold path: strtod tells underflow from overflow
  const double v = std::strtod(copy.c_str(), nullptr);
  if (std::isinf(v)) return false;
  out = v;
  return true;
}

bool parse_real(std::string_view field, double& out, bool allow_implicit_exponent) {
  std::string_view s = trim(field);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+') return false;
  // Fast path: plain decimal or e/E exponent.
  if (real_from_chars(s.data(), s.data() + s.size(), out)) return true;
  // Slow path: rewrite D exponents and Nastran implicit exponents into a small buffer.
  // Each character becomes at most two (an implicit exponent's 'e' before a sign): 64 -> 128.
  if (s.size() > 64) return false;
  char buf[2 * 64];
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == 'd' || c == 'D') c = 'e';
    if (allow_implicit_exponent && (c == '+' || c == '-') && i > 0 && s[i - 1] != 'e' &&
        s[i - 1] != 'E' && s[i - 1] != 'd' && s[i - 1] != 'D')
      buf[n++] = 'e';
    buf[n++] = c;
  }
  if (n > 0 && buf[0] == '-' && n > 1 && buf[1] == '+') return false;
  return real_from_chars(buf, buf + n, out);
}

std::string_view number_problem(std::string_view field, bool integer, bool allow_implicit_exponent) {
  std::string_view s = trim(field);
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) s.remove_prefix(1);
  if (integer) {
    const bool digits = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
    return digits ? "is out of range" : "is not an integer";
  }
  // Read it again, keeping what parse_real throws away: infinities and overflows.
  std::string t(s.substr(0, 400));
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == 'd' || t[i] == 'D') t[i] = 'e';
    if (allow_implicit_exponent && (t[i] == '+' || t[i] == '-') && i > 0 && t[i - 1] != 'e' && t[i - 1] != 'E')
      t.insert(i++, 1, 'e');
  }
  double v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ptr == t.data() + t.size() && !t.empty()) {
    if (r.ec == std::errc::result_out_of_range) return "is out of range";
    if (r.ec == std::errc() && !std::isfinite(v)) return "is not a finite number";
  }
  return "is not a number";
}

// "x = inf, z = nan": the coordinates of a point that cannot be written, for the message.
std::string non_finite_axes(const double* p) {
  std::string s;
  for (int k = 0; k < 3; ++k) {
    if (std::isfinite(p[k])) continue;
    if (!s.empty()) s += ", ";
    s += std::string(1, static_cast<char>('x' + k)) + " = " + (std::isnan(p[k]) ? "nan" : p[k] > 0 ? "inf" : "-inf");
  }
  return s;
}

std::string quote_excerpt(std::string_view text, std::size_t max_chars) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = "'";
  const std::size_t n = std::min(text.size(), max_chars);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    switch (c) {
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      case '\n': out += "\\n"; break;
      case '\0': out += "\\0"; break;
      case '\\': out += "\\\\"; break;
      default:
        if (c < 0x20 || c >= 0x7f) {
          out += "\\x";
          out += kHex[c >> 4];
          out += kHex[c & 15];
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  out += "'";
  if (n < text.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

static char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

bool istarts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

// Tightens to_chars output s[0..n) into out (room for n + 2): keeps a decimal point so
// integer-looking reals never read back as integers (Nastran requires the point), drops
// the exponent's '+' and leading zeros ("1e+05" -> "1.e5"), and "0.5" -> ".5" saves a
// column. Returns the length written. No allocation: the exporters call it for every
// coordinate.
static std::size_t tighten(const char* s, std::size_t n, bool implicit_exponent, char* out) {
  std::size_t e = 0;
  while (e < n && s[e] != 'e' && s[e] != 'E') ++e;
  std::size_t m = 0;
  const std::size_t lead = n > 0 && s[0] == '-' ? 1 : 0;
  const bool has_point = std::memchr(s, '.', e) != nullptr;
  if (e - lead >= 2 && s[lead] == '0' && s[lead + 1] == '.' && (lead == 0 ? e > 2 : e > 3)) {
    // "0.5" -> ".5", "-0.5" -> "-.5" (not "0." alone).
    if (lead) out[m++] = '-';
    std::memcpy(out + m, s + lead + 1, e - lead - 1);
    m += e - lead - 1;
  } else {
    std::memcpy(out, s, e);
    m = e;
    // "0" and "-0" become "0." and "-0.", which the rule above leaves as they are.
    if (!has_point) out[m++] = '.';
  }
  if (e == n) return m;
  std::size_t x = e + 1;
  bool negative = false;
  if (x < n && (s[x] == '+' || s[x] == '-')) negative = s[x++] == '-';
  while (n - x > 1 && s[x] == '0') ++x;
  if (!implicit_exponent) out[m++] = 'e';
  if (negative)
    out[m++] = '-';
  else if (implicit_exponent)
    out[m++] = '+';
  std::memcpy(out + m, s + x, n - x);
  return m + (n - x);
}

namespace {

// The significant digits of a shortest to_chars text (fixed or scientific form), without
// leading or trailing zeros: value = 0.d1 d2 ... dk * 10^(exp10 + 1), i.e. d1 has weight
// 10^exp10.
struct ShortestDigits {
  char d[40];
  int k = 0;
  int exp10 = 0;
};

bool shortest_digits(const char* s, std::size_t n, ShortestDigits& out) {
  std::size_t i = s[0] == '-' ? 1 : 0;
  int point = -1, first = -1, count = 0;  // positions within the mantissa's digit run
  int explicit_exp = 0;
  out.k = 0;
  for (; i < n; ++i) {
    const char c = s[i];
    if (c == '.') {
      point = count;
      continue;
    }
    if (c == 'e') {
      const auto r = std::from_chars(s + i + 1 + (s[i + 1] == '+' ? 1 : 0), s + n, explicit_exp);
      if (r.ec != std::errc()) return false;
      break;
    }
    if (c < '0' || c > '9') return false;
    if (first < 0 && c == '0') {
      ++count;
      continue;
    }
    if (first < 0) first = count;
    if (out.k >= 40) return false;
    out.d[out.k++] = c;
    ++count;
  }
  if (first < 0) return false;  // zero
  while (out.k > 0 && out.d[out.k - 1] == '0') --out.k;
  if (point < 0) point = count;
  out.exp10 = point - first - 1 + explicit_exp;
  return true;
}

// to_chars(value, fixed, prec) from the shortest digits, when that is provably the same
// text: the shortest digits are the closest k-digit decimal to the double (true unless its
// rounding interval is lopsided, at a power of two), so rounding them to q < k digits gives
// the correctly rounded result unless a tie can hide in the last digit (q == k - 1 and a
// final 5). Returns the length, or 0 to ask to_chars (also when the text would not fit the
// 64 bytes to_chars is given).
std::size_t fixed_from_shortest(const ShortestDigits& sd, bool negative, bool power_of_two, int prec,
                                char* out) {
  const int q = sd.exp10 + 1 + prec;  // digits kept
  if (power_of_two || q <= 0 || q >= sd.k || (q == sd.k - 1 && sd.d[q] == '5')) return 0;
  char r[41];
  std::memcpy(r, sd.d, static_cast<std::size_t>(q));
  int len = q, e = sd.exp10;
  if (sd.d[q] >= '5') {
    int i = q - 1;
    while (i >= 0 && r[i] == '9') r[i--] = '0';
    if (i >= 0) {
      ++r[i];
    } else {
      std::memmove(r + 1, r, static_cast<std::size_t>(len));
      r[0] = '1';
      ++e;  // 9.99 -> 10.0: one more integer digit, the last one still at 10^-prec
      ++len;
    }
  }
  const std::size_t int_digits = e >= 0 ? static_cast<std::size_t>(e) + 1 : 1;
  const std::size_t n = (negative ? 1 : 0) + int_digits + (prec > 0 ? 1 + static_cast<std::size_t>(prec) : 0);
  if (n > 64) return 0;
  std::size_t m = 0;
  if (negative) out[m++] = '-';
  // Digit of weight 10^w is r[e - w] (zero outside r).
  const auto digit = [&](int w) {
    const int idx = e - w;
    return idx >= 0 && idx < len ? r[idx] : '0';
  };
  if (e < 0) {
    out[m++] = '0';
  } else {
    for (int w = e; w >= 0; --w) out[m++] = digit(w);
  }
  if (prec > 0) {
    out[m++] = '.';
    for (int w = -1; w >= -prec; --w) out[m++] = digit(w);
  }
  return m;
}

// Length of tighten(fixed_from_shortest(...)) with trailing fraction zeros dropped, worked
// out from the rounding alone; 0 where fixed_from_shortest would not answer. Lets the lossy
// loop skip precisions that cannot fit without building their text.
int fixed_length(const ShortestDigits& sd, bool negative, bool power_of_two, int prec) {
  const int q = sd.exp10 + 1 + prec;
  if (power_of_two || q <= 0 || q >= sd.k || (q == sd.k - 1 && sd.d[q] == '5')) return 0;
  // Trailing zeros of the rounded digits: zeros kept, or nines turned to zeros by a carry.
  const char trailing = sd.d[q] >= '5' ? '9' : '0';
  int tz = 0;
  while (tz < q && sd.d[q - 1 - tz] == trailing) ++tz;
  const int e = sd.exp10 + (trailing == '9' && tz == q ? 1 : 0);
  const int int_len = e >= 0 ? e + 1 : 1;
  // Sign, integer digits ("0." loses its 0), the point, fraction digits less trailing zeros.
  return (negative ? 1 : 0) + int_len + 1 + prec - (e < 0 ? 1 : 0) - std::min(tz, prec);
}

}  // namespace

int format_real_fit_reference(double value, int width, char* out, bool implicit_exponent) {
  if (value == 0.0) value = 0.0;  // no "-0."
  char buf[64];
  char best[72];
  auto r = std::to_chars(buf, buf + sizeof buf, value);
  std::size_t best_n = tighten(buf, static_cast<std::size_t>(r.ptr - buf), implicit_exponent, best);
  const auto w = static_cast<std::size_t>(width);
  if (best_n > w) {
    // Lossy: the most significant digits that fit, in fixed or scientific form (the shorter;
    // fixed on a tie).
    const bool negative = std::signbit(value);
    // Non-finite values have no decimal exponent (log10(inf) is inf, which no int can hold).
    const double mag = value == 0 || !std::isfinite(value) ? 0 : std::floor(std::log10(std::fabs(value)));
    // The shortest digits give most fixed texts without another (much slower) to_chars.
    ShortestDigits sd;
    const bool have_digits =
        std::isfinite(value) && shortest_digits(buf, static_cast<std::size_t>(r.ptr - buf), sd);
    int exp2 = 0;
    const bool power_of_two = std::isfinite(value) && std::frexp(std::fabs(value), &exp2) == 0.5;
    char cand[72], t[72], fixed[72];
    for (int p = 16; p >= 1; --p) {
      std::size_t cand_n = 0;
      // Fixed.
      const int fixed_prec = std::max(0, p - 1 - static_cast<int>(mag));
      if (have_digits && fixed_length(sd, negative, power_of_two, fixed_prec) > width &&
          (negative ? 1 : 0) + p + 2 > width)
        continue;  // neither form fits: skip building them
      std::size_t fixed_n =
          have_digits ? fixed_from_shortest(sd, negative, power_of_two, fixed_prec, fixed) : 0;
      if (fixed_n == 0) {
        r = std::to_chars(fixed, fixed + 64, value, std::chars_format::fixed, fixed_prec);
        fixed_n = r.ec == std::errc() ? static_cast<std::size_t>(r.ptr - fixed) : 0;
      }
      if (fixed_n != 0) {
        std::size_t n = tighten(fixed, fixed_n, implicit_exponent, t);
        // Drop trailing zeros of the fraction ("1.500" -> "1.5"); fixed text has no exponent.
        if (std::memchr(t + 1, '-', n - 1) == nullptr && std::memchr(t, '.', n) != nullptr)
          while (n > 1 && t[n - 1] == '0') --n;
        if (n <= w) {
          std::memcpy(cand, t, n);
          cand_n = n;
        }
      }
      // Scientific: sign, p digits and a point, an 'e' or exponent sign, at least one
      // exponent digit (one less for zero, whose leading "0" goes). Skipped when even that
      // does not fit or cannot be shorter than the fixed text found.
      const std::size_t sci_min = (negative ? 1u : 0u) + static_cast<std::size_t>(p) + 2;
      if (sci_min <= w && (cand_n == 0 || sci_min < cand_n)) {
        r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::scientific, p - 1);
        if (r.ec == std::errc()) {
          const std::size_t n = tighten(buf, static_cast<std::size_t>(r.ptr - buf), implicit_exponent, t);
          if (n <= w && (cand_n == 0 || n < cand_n)) {
            std::memcpy(cand, t, n);
            cand_n = n;
          }
        }
      }
      if (cand_n != 0) {
        std::memcpy(best, cand, cand_n);
        best_n = cand_n;
        break;
      }
    }
  }
  const std::size_t n = std::min(best_n, w);
  std::memcpy(out, best, n);
  return static_cast<int>(n);
}

namespace {


// tighten() for a to_chars text without an exponent (fixed form), without memchr: "0.5" ->
// ".5", "-0.5" -> "-.5", a point added where there is none ("12" -> "12."). Same bytes as
// tighten(s, n, any, out) for such a text.
inline std::size_t tighten_fixed(const char* s, std::size_t n, char* out) {
  const std::size_t lead = s[0] == '-' ? 1 : 0;
  if (n - lead >= 2 && s[lead] == '0' && s[lead + 1] == '.' && (lead == 0 ? n > 2 : n > 3)) {
    out[0] = '-';
    copy_short(out + lead, s + lead + 1, n - lead - 1);
    return n - 1;
  }
  bool has_point = false;
  for (std::size_t i = lead; i < n; ++i) has_point |= s[i] == '.';
  copy_short(out, s, n);
  if (!has_point) out[n++] = '.';
  return n;
}

// shortest_digits() of a fixed-form shortest text of |v| >= 1 ("[-]I.F", the first digit not
// 0, the fraction without trailing zeros, as to_chars writes it) by two copies; other texts
// go through shortest_digits().
inline bool fixed_shortest_digits(const char* s, std::size_t n, ShortestDigits& out) {
  const std::size_t lead = s[0] == '-' ? 1 : 0;
  std::size_t dot = lead;
  while (dot < n && s[dot] != '.') ++dot;
  if (dot + 1 >= n || dot == lead || s[lead] == '0' || s[n - 1] == '0' || n - lead - 1 > 40)
    return shortest_digits(s, n, out);
  const std::size_t int_len = dot - lead, frac_len = n - dot - 1;
  std::memcpy(out.d, s + lead, int_len);
  std::memcpy(out.d + int_len, s + dot + 1, frac_len);
  out.k = static_cast<int>(int_len + frac_len);
  out.exp10 = static_cast<int>(int_len) - 1;
  return true;
}

// floor(log10(|v|)) is the weight exp10 of the first shortest digit unless |v| lies close to a
// power of ten: leading digits 9999 (just below 10^(exp10 + 1)) or 1000 (just above 10^exp10).
// Elsewhere |log10(|v|) - integer| > 4e-5, far beyond log10's error of a few ulps.
inline bool magnitude_is_exp10(const ShortestDigits& sd) {
  char lead[4];
  for (int i = 0; i < 4; ++i) lead[i] = i < sd.k ? sd.d[i] : '0';
  const bool nines = lead[0] == '9' && lead[1] == '9' && lead[2] == '9' && lead[3] == '9';
  const bool one = lead[0] == '1' && lead[1] == '0' && lead[2] == '0' && lead[3] == '0';
  return !nines && !one;
}

// ---- exact decimal rounding for 1 <= |v| < 2^52 ------------------------------------------
// Such a v is m * 2^-s (m of 53 bits, 1 <= s <= 52), so v rounded to `prec` decimals is
// N = round(m * 10^prec / 2^s), exact in 128 bits for the up to 17 significant digits a double
// needs, and N * 10^-prec reads back as v when it lies within half an ulp (2^-s / 2) of it.
// The texts built from N are to_chars's own: to_chars rounds correctly, and its shortest text
// is the closest of the fewest digits that read back. Powers of two (a lopsided rounding
// interval), ties and values within 1e-4 of a power of ten (where floor(log10|v|) of the
// reference may be off by one, and the digit grid changes) are left to the callers' usual path.

constexpr std::uint64_t kPow10[] = {1ull,
                                    10ull,
                                    100ull,
                                    1'000ull,
                                    10'000ull,
                                    100'000ull,
                                    1'000'000ull,
                                    10'000'000ull,
                                    100'000'000ull,
                                    1'000'000'000ull,
                                    10'000'000'000ull,
                                    100'000'000'000ull,
                                    1'000'000'000'000ull,
                                    10'000'000'000'000ull,
                                    100'000'000'000'000ull,
                                    1'000'000'000'000'000ull,
                                    10'000'000'000'000'000ull,
                                    100'000'000'000'000'000ull};
__extension__ typedef unsigned __int128 U128;  // GCC and Clang: m * 10^16 needs 107 bits

struct ExactParts {
  std::uint64_t m = 0;
  int s = 0;
  int mag = 0;  // weight of the first digit: 10^mag <= |v| < 10^(mag + 1)
  bool negative = false;
};

inline bool exact_parts(double value, ExactParts& p) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  const std::uint64_t fraction = bits & ((std::uint64_t{1} << 52) - 1);
  if (biased < 1023 || biased >= 1075 || fraction == 0) return false;  // |v| < 1, |v| >= 2^52, 2^k
  p.negative = (bits >> 63) != 0;
  p.m = fraction | (std::uint64_t{1} << 52);
  p.s = 1075 - biased;
  const std::uint64_t integer = p.m >> p.s;
  p.mag = 0;
  while (integer >= kPow10[p.mag + 1]) ++p.mag;
  const double a = std::fabs(value);
  return a >= static_cast<double>(kPow10[p.mag]) * 1.0001 && a <= static_cast<double>(kPow10[p.mag + 1]) * 0.9999;
}

enum class Rounding { kTie, kReadsBack, kLossy };

// n = v rounded to `prec` decimals (0 <= prec, mag + 1 + prec <= 17 digits).
inline Rounding round_decimals(const ExactParts& p, int prec, std::uint64_t& n) {
  const U128 x = static_cast<U128>(p.m) * kPow10[prec];
  const U128 one = static_cast<U128>(1) << p.s;
  const U128 rem = x & (one - 1), half = one >> 1;
  n = static_cast<std::uint64_t>(x >> p.s);
  if (rem == half) return Rounding::kTie;
  U128 err = rem;
  if (rem > half) {
    ++n;
    err = one - rem;
  }
  // |n * 10^-prec - v| = err * 10^-prec * 2^-s against 2^-s / 2 (equal: m even reads back).
  const U128 twice = 2 * err, scale = kPow10[prec];
  return twice < scale || (twice == scale && (p.m & 1) == 0) ? Rounding::kReadsBack : Rounding::kLossy;
}

// The 8 decimal digits of v < 10^8, zero-padded, two at a time from a table.
inline void write_8_digits(std::uint32_t v, char* d) {
  static constexpr char kPairs[] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  const std::uint32_t hi = v / 10000, lo = v % 10000;
  std::memcpy(d, kPairs + 2 * (hi / 100), 2);
  std::memcpy(d + 2, kPairs + 2 * (hi % 100), 2);
  std::memcpy(d + 4, kPairs + 2 * (lo / 100), 2);
  std::memcpy(d + 6, kPairs + 2 * (lo % 100), 2);
}

// "[-]I.F" of n = I * 10^prec + F (int_len >= 1 digits of I, int_len + prec <= 17), trailing
// zeros of F dropped; the point stays. Returns the length (at most 19); `out` has room for 40.
inline int write_point_text(std::uint64_t n, bool negative, int int_len, int prec, char* out) {
  // The 24 digits of n zero-padded, in three independent 8-digit pieces; room to read on.
  char d[48] = {};
  write_8_digits(static_cast<std::uint32_t>(n / 10'000'000'000'000'000ull), d);
  write_8_digits(static_cast<std::uint32_t>(n / 100'000'000ull % 100'000'000ull), d + 8);
  write_8_digits(static_cast<std::uint32_t>(n % 100'000'000ull), d + 16);
  const char* digits = d + 24 - (int_len + prec);
  const int sign = negative ? 1 : 0;
  out[0] = '-';
  // Fixed-size moves: 17 bytes hold the integer digits, 16 the decimals (the excess is cut by
  // the length returned).
  std::memcpy(out + sign, digits, 17);
  out[sign + int_len] = '.';
  std::memcpy(out + sign + int_len + 1, digits + int_len, 16);
  int frac = prec;
  while (frac > 0 && out[sign + int_len + frac] == '0') --frac;
  return sign + int_len + 1 + frac;
}

// format_real_fit's answer for a field of `width` columns holding at most 16 significant
// digits (digits = width - 1 - sign) when the shortest text does not fit: v rounded to the
// field's decimals. N reads back exactly when the shortest text has at most `digits` digits
// (N is then at least as close to v as it, inside v's symmetric rounding interval), so a lossy
// N means a lossy field, and the reference's loop provably ends at this text: wider precisions
// fit only as the same number with trailing zeros dropped, and no scientific text fits beside
// it. Returns the length, -1 when the shortest text fits, 0 when unsure.
inline int lossy_fixed_exact(double value, int width, char* out) {
  ExactParts p;
  if (!exact_parts(value, p)) return 0;
  const int digits = width - 1 - (p.negative ? 1 : 0);
  if (digits < 1 || digits > 16 || p.mag + 1 > digits) return 0;
  const int prec = digits - 1 - p.mag;
  std::uint64_t n = 0;
  switch (round_decimals(p, prec, n)) {
    case Rounding::kTie: return 0;  // to_chars rounds it to even
    case Rounding::kReadsBack: return -1;
    case Rounding::kLossy: break;
  }
  if (n >= kPow10[digits]) return 0;  // 9.99.. carried into one more digit
  char t[40];
  const int len = write_point_text(n, p.negative, p.mag + 1, prec, t);
  const auto n_out = static_cast<unsigned>(len);
  if (n_out > static_cast<unsigned>(width)) return 0;  // never (at most sign + digits + 1 = width)
  copy_short(out, t, n_out);
  return len;
}

}  // namespace

int to_chars_shortest(double value, char* out) {
  // 15 significant digits: at most one such decimal lies in v's rounding interval (their
  // spacing, >= 1e-15 |v|, exceeds the interval's width, <= 2^-52 |v|), so when the closest one
  // reads back it is the shortest text, trailing zeros dropped. Else 16 digits: the closest is
  // what to_chars picks among several, if it reads back; else 17, which always does.
  ExactParts p;
  if (exact_parts(value, p) && p.mag <= 14) {
    for (int digits = 15; digits <= 17; ++digits) {
      const int prec = digits - 1 - p.mag;
      std::uint64_t n = 0;
      const Rounding r = round_decimals(p, prec, n);
      if (r == Rounding::kTie || n >= kPow10[digits]) break;
      if (r == Rounding::kLossy) continue;
      const int len = write_point_text(n, p.negative, p.mag + 1, prec, out);
      if (len == (p.negative ? 1 : 0) + p.mag + 2) break;  // an integer: to_chars may write "1e+14"
      return len;
    }
  }
  const auto r = std::to_chars(out, out + 32, value);
  return static_cast<int>(r.ptr - out);
}

// The common cases of format_real_fit_reference without its temporaries, log10 and
// scientific candidates: a shortest text that fits, or (fixed form, no exponent) the fixed
// text of the most digits that fit when no scientific text can compete at that precision.
// Anything else -- a scientific shortest text too wide, a power of two, a value near a power of
// ten, a tie the shortest digits cannot settle, a scientific candidate that could be shorter --
// is handed to the reference whole, so the bytes are its bytes
// (tests/io/test_format_fast.cpp compares the two on millions of values and every width).
int format_real_fit(double value, int width, char* out, bool implicit_exponent) {
  if (value == 0.0) value = 0.0;  // no "-0."
  if (width < 1 || width > 64 || !std::isfinite(value))
    return format_real_fit_reference(value, width, out, implicit_exponent);
  if (width <= 18)
    if (const int n = lossy_fixed_exact(value, width, out); n > 0) return n;
  char buf[64];
  const std::size_t len = static_cast<std::size_t>(to_chars_shortest(value, buf));
  // A scientific shortest text ends in "e+XX" or "e-XXX" (two or three exponent digits).
  const bool has_exponent = len >= 4 && (buf[len - 4] == 'e' || (len >= 5 && buf[len - 5] == 'e'));
  const auto w = static_cast<std::size_t>(width);
  char t[72];
  if (has_exponent) {
    const std::size_t n = tighten(buf, len, implicit_exponent, t);
    if (n > w) return format_real_fit_reference(value, width, out, implicit_exponent);
    copy_short(out, t, n);
    return static_cast<int>(n);
  }
  const std::size_t shortest_n = tighten_fixed(buf, len, t);
  if (shortest_n <= w) {
    copy_short(out, t, shortest_n);
    return static_cast<int>(shortest_n);
  }
  // Lossy, fixed-form shortest text.
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  const bool power_of_two = (bits & ((std::uint64_t{1} << 52) - 1)) == 0;
  const bool subnormal = ((bits >> 52) & 0x7ff) == 0;
  ShortestDigits sd;
  if (power_of_two || subnormal || !fixed_shortest_digits(buf, len, sd) || !magnitude_is_exp10(sd))
    return format_real_fit_reference(value, width, out, implicit_exponent);
  const bool negative = value < 0;
  const int mag = sd.exp10;
  // Significant digits of v's exact decimal expansion: v = odd * 2^e2 with e2 < 0 ends at the
  // digit of weight 10^e2 (a power of two beyond the point ends in 5). Integers: unknown (0).
  const std::uint64_t significand = (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1} << 52);
  const int e2 = static_cast<int>((bits >> 52) & 0x7ff) - 1075 + std::countr_zero(significand);
  const int exact_digits = e2 < 0 ? mag + 1 - e2 : 0;
  for (int p = 16; p >= 1; --p) {
    // The reference's fixed candidate of this precision, built the same way.
    const int fixed_prec = std::max(0, p - 1 - mag);
    const int fixed_len = fixed_length(sd, negative, false, fixed_prec);
    const std::size_t sci_min = (negative ? 1u : 0u) + static_cast<std::size_t>(p) + 2;
    if (fixed_len > width && sci_min > w) continue;  // neither form fits this precision
    if (fixed_len == 0 && sd.exp10 + 1 + fixed_prec == sd.k && exact_digits >= sd.k + 3) {
      // As many digits as the shortest text: the closest k-digit decimal, which is the shortest
      // digits (no tie: v's exact expansion is longer than k + 1 digits), so the fixed text is
      // the shortest text, too wide already.
      if (sci_min <= w) break;
      continue;
    }
    char fixed[72];
    std::size_t fixed_n = fixed_len != 0 ? fixed_from_shortest(sd, negative, false, fixed_prec, fixed) : 0;
    if (fixed_n == 0) {
      const auto rf = std::to_chars(fixed, fixed + 64, value, std::chars_format::fixed, fixed_prec);
      if (rf.ec != std::errc()) break;
      fixed_n = static_cast<std::size_t>(rf.ptr - fixed);
    }
    std::size_t n = tighten_fixed(fixed, fixed_n, t);
    while (n > 1 && t[n - 1] == '0') --n;  // fixed text: a point, no exponent, no inner '-'
    const bool fits = n <= w;
    if (sci_min <= w && (!fits || sci_min < n)) break;  // a scientific text might win: the reference decides
    if (fits) {
      copy_short(out, t, n);
      return static_cast<int>(n);
    }
  }
  return format_real_fit_reference(value, width, out, implicit_exponent);
}

}  // namespace mw::io
