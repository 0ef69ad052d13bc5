// The fixed-column fast path for reals (lsdyna_cards.h), eight digits at a time, against
// its plain digit-by-digit twin on generated fields: same verdict, same bits.
#include <doctest/doctest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "core/io/lsdyna/lsdyna_cards.h"

using namespace mw::io::lsdyna;

namespace {

bool plain_fast_real(std::string_view field, double& out) {
  const std::string_view s = trim_field(field);
  const char* p = s.data();
  const char* e = p + s.size();
  const bool negative = p < e && *p == '-';
  if (negative) ++p;
  std::uint64_t m = 0;
  int significant = 0, exp10 = 0;
  bool any = false;
  for (; p < e && static_cast<unsigned>(*p) - '0' <= 9; ++p) {
    m = m * 10 + static_cast<unsigned>(*p - '0');
    any = true;
    if (m != 0 && ++significant > 18) return false;
  }
  if (p < e && *p == '.') {
    for (++p; p < e && static_cast<unsigned>(*p) - '0' <= 9; ++p) {
      m = m * 10 + static_cast<unsigned>(*p - '0');
      --exp10;
      any = true;
      if (m != 0 && ++significant > 18) return false;
    }
  }
  if (!any) return false;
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
  if (p != e || m > (1ull << 53) || exp10 < -22 || exp10 > 22) return false;
  double v = static_cast<double>(m);
  v = exp10 < 0 ? v / kExactPow10[-exp10] : v * kExactPow10[exp10];
  out = negative ? -v : v;
  return true;
}

}  // namespace

TEST_CASE("fast_real reads every field exactly as its digit-by-digit twin") {
  std::mt19937_64 rng(7);
  const std::string_view alphabet = "0123456789012345678901234567890123456789.-+eE ,x";
  std::uniform_real_distribution<double> coordinate(-3000.0, 3000.0);
  char buf[64];
  std::size_t mismatches = 0, accepted = 0;
  for (int i = 0; i < 200000; ++i) {
    std::string f;
    switch (i % 4) {
      case 0:  // anything
        for (std::size_t k = 0, n = rng() % 24; k < n; ++k) f += alphabet[rng() % alphabet.size()];
        break;
      case 1: {  // shortest round-trip text
        const auto r = std::to_chars(buf, buf + sizeof buf, coordinate(rng));
        f.assign(buf, r.ptr);
        break;
      }
      case 2: {  // fixed with 0 to 19 decimals (past 2^53 for the long ones)
        const auto r = std::to_chars(buf, buf + sizeof buf, coordinate(rng), std::chars_format::fixed,
                                     static_cast<int>(rng() % 20));
        f.assign(buf, r.ptr);
        break;
      }
      default:  // long digit runs around the 8-digit steps, points and exponents
        for (std::size_t k = 0, n = 1 + rng() % 22; k < n; ++k) f += static_cast<char>('0' + rng() % 10);
        if (rng() % 2) f.insert(rng() % f.size(), ".");
        if (rng() % 3 == 0) f += "e-" + std::to_string(rng() % 30);
        break;
    }
    if (rng() % 3 == 0) f = std::string(rng() % 6, ' ') + f;
    if (rng() % 3 == 0) f += std::string(rng() % 4, ' ');
    double want = -1, got = -1;
    const bool want_ok = plain_fast_real(f, want), got_ok = fast_real(f, got);
    accepted += want_ok;
    if (want_ok != got_ok || (want_ok && std::memcmp(&want, &got, sizeof want) != 0)) {
      if (++mismatches <= 10)
        MESSAGE("field '" << f << "': twin " << want_ok << " " << want << ", fast " << got_ok << " " << got);
    }
  }
  CHECK(mismatches == 0);
  CHECK(accepted > 50000);
}

TEST_CASE("fast_real16 takes the common 16-column coordinate and agrees with fast_real bit for bit") {
  std::mt19937_64 rng(11);
  const std::string_view alphabet = "0123456789012345678901234567890123456789.-- ";
  std::uniform_real_distribution<double> coordinate(-3000.0, 3000.0);
  char buf[64];
  std::size_t mismatches = 0, taken = 0, plain = 0;
  for (int i = 0; i < 300000; ++i) {
    std::string f;
    bool common = false;  // right-aligned, no exponent: fast_real16 must take it
    switch (i % 3) {
      case 0:  // any 16 bytes of the alphabet
        for (int k = 0; k < 16; ++k) f += alphabet[rng() % alphabet.size()];
        break;
      case 1: {  // the writers' shape: fixed decimals, right-aligned in 16 columns
        const auto r = std::to_chars(buf, buf + sizeof buf, coordinate(rng), std::chars_format::fixed,
                                     static_cast<int>(rng() % 14));
        f.assign(buf, r.ptr);
        if (f.find('.') != std::string::npos && rng() % 4 == 0)
          f.erase(f.find_last_not_of('0') + 1);  // trailing zeros dropped: "5." style
        common = f.size() <= 16;
        break;
      }
      default: {  // digit runs around the 2^53 limit with the point anywhere
        const std::size_t n = 1 + rng() % 16;
        for (std::size_t k = 0; k < n; ++k) f += static_cast<char>('0' + rng() % 10);
        if (n < 16 && rng() % 2) f.insert(rng() % (n + 1), ".");
        if (f.size() < 16 && rng() % 3 == 0) f.insert(0, "-");
        break;
      }
    }
    if (f.size() > 16) continue;
    f.insert(0, 16 - f.size(), ' ');
    double want = -1, got = -1;
    const bool want_ok = fast_real(f, want), got_ok = fast_real16(f.data(), got);
    taken += got_ok;
    if (common) {
      ++plain;
      if (!got_ok && ++mismatches <= 10) MESSAGE("common field '" << f << "' not taken");
    }
    if (got_ok && (!want_ok || std::memcmp(&want, &got, sizeof want) != 0)) {
      if (++mismatches <= 10)
        MESSAGE("field '" << f << "': fast_real " << want_ok << " " << want << ", fast_real16 " << got);
    }
  }
  CHECK(mismatches == 0);
  CHECK(plain > 50000);
  CHECK(taken > plain);

  double v = 0;
  CHECK(fast_real16("              0.", v));
  CHECK(v == 0.0);
  CHECK(fast_real16("             -0.", v));
  CHECK(std::signbit(v));
  CHECK(fast_real16("-58.432450082143", v));
  CHECK(v == -58.432450082143);
  CHECK(fast_real16("               5", v));
  CHECK(v == 5.0);
  CHECK_FALSE(fast_real16("          1.5e+2", v));  // exponent: fast_real's
  CHECK_FALSE(fast_real16("1.5             ", v));  // trailing blanks: fast_real's
  CHECK_FALSE(fast_real16("            -1-5", v));
  CHECK_FALSE(fast_real16("            1..5", v));
  CHECK_FALSE(fast_real16("                ", v));
  CHECK_FALSE(fast_real16("               -", v));
  CHECK_FALSE(fast_real16("               .", v));
  CHECK_FALSE(fast_real16("9999999999999999", v));  // past 2^53
}
