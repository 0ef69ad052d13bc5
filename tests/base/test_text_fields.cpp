#include <doctest/doctest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/io/text_fields.h"

using namespace mw::io;

TEST_CASE("parse_real reads the number forms pre-processors write") {
  double v = 0;
  CHECK(parse_real(" 1.5 ", v));
  CHECK(v == 1.5);
  CHECK(parse_real(".5", v));
  CHECK(v == 0.5);
  CHECK(parse_real("-5.", v));
  CHECK(v == -5.0);
  CHECK(parse_real("+2.0E+03", v));
  CHECK(v == 2000.0);
  CHECK(parse_real("1.0D-3", v));
  CHECK(v == doctest::Approx(1e-3));
  CHECK(parse_real("7", v));
  CHECK(v == 7.0);
}

TEST_CASE("parse_real reads Nastran implicit exponents only when asked") {
  double v = 0;
  CHECK_FALSE(parse_real("1.0-3", v));
  CHECK(parse_real("1.0-3", v, true));
  CHECK(v == doctest::Approx(1e-3));
  CHECK(parse_real("-2.5+2", v, true));
  CHECK(v == doctest::Approx(-250.0));
  CHECK(parse_real("-2.5", v, true));
  CHECK(v == -2.5);
}

TEST_CASE("parse_real and parse_int reject blanks and garbage") {
  double v = 0;
  std::int64_t i = 0;
  CHECK_FALSE(parse_real("   ", v));
  CHECK_FALSE(parse_real("1.2.3", v));
  CHECK_FALSE(parse_real("abc", v));
  CHECK_FALSE(parse_int("", i));
  CHECK_FALSE(parse_int("12a", i));
  CHECK(parse_int(" +42 ", i));
  CHECK(i == 42);
  CHECK(parse_int("-7", i));
  CHECK(i == -7);
}

TEST_CASE("format_real_fit writes the shortest exact text that fits, else the closest") {
  char buf[32];
  auto fmt = [&](double x, int w, bool nas = false) { return std::string(buf, static_cast<std::size_t>(format_real_fit(x, w, buf, nas))); };
  CHECK(fmt(1.5, 16) == "1.5");
  CHECK(fmt(100.0, 16) == "100.");
  CHECK(fmt(0.25, 8) == ".25");
  CHECK(fmt(-0.25, 8) == "-.25");
  for (double x : {123.456789012345, -0.000123456789, 98765.4321, 1e-20, 3.0e15}) {
    for (int w : {8, 16}) {
      const std::string s = fmt(x, w, w == 8);
      CHECK(static_cast<int>(s.size()) <= w);
      double back = 0;
      REQUIRE(parse_real(s, back, true));
      CHECK(back == doctest::Approx(x).epsilon(w == 8 ? 1e-4 : 1e-12));
    }
  }
  // 16 columns hold every double exactly when it has few digits.
  double back = 0;
  REQUIRE(parse_real(fmt(1234.5678, 16), back));
  CHECK(back == 1234.5678);
}

namespace {

// The first, string-building version of format_real_fit: the plain twin the allocation-free
// one is compared with.
std::string reference_tighten(std::string_view s, bool implicit_exponent) {
  std::string mant, exp;
  const std::size_t e = s.find_first_of("eE");
  mant = std::string(s.substr(0, e));
  if (e != std::string_view::npos) {
    std::string_view x = s.substr(e + 1);
    bool neg = false;
    if (!x.empty() && (x[0] == '+' || x[0] == '-')) {
      neg = x[0] == '-';
      x.remove_prefix(1);
    }
    while (x.size() > 1 && x[0] == '0') x.remove_prefix(1);
    exp = (neg ? "-" : (implicit_exponent ? "+" : "")) + std::string(x);
  }
  if (mant.find('.') == std::string::npos) mant += '.';
  if (mant.size() > 2 && mant[0] == '0' && mant[1] == '.') mant.erase(0, 1);
  if (mant.size() > 3 && mant[0] == '-' && mant[1] == '0' && mant[2] == '.') mant.erase(1, 1);
  if (exp.empty()) return mant;
  return mant + (implicit_exponent ? "" : "e") + exp;
}

std::string reference_format_real_fit(double value, int width, bool implicit_exponent) {
  if (value == 0.0) value = 0.0;
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, value);
  std::string best =
      reference_tighten(std::string_view(buf, static_cast<std::size_t>(r.ptr - buf)), implicit_exponent);
  if (static_cast<int>(best.size()) > width) {
    for (int p = 16; p >= 1; --p) {
      std::string cand;
      for (auto fmt : {std::chars_format::fixed, std::chars_format::scientific}) {
        int prec = p;
        if (fmt == std::chars_format::fixed) {
          const double mag = value == 0 ? 0 : std::floor(std::log10(std::fabs(value)));
          prec = std::max(0, p - 1 - static_cast<int>(mag));
        } else {
          prec = p - 1;
        }
        r = std::to_chars(buf, buf + sizeof buf, value, fmt, prec);
        if (r.ec != std::errc()) continue;
        std::string t = reference_tighten(std::string_view(buf, static_cast<std::size_t>(r.ptr - buf)),
                                          implicit_exponent);
        if (t.find_first_of("e+-", 1) == std::string::npos && t.find('.') != std::string::npos)
          while (t.size() > 1 && t.back() == '0') t.pop_back();
        if (static_cast<int>(t.size()) <= width && (cand.empty() || t.size() < cand.size())) cand = t;
      }
      if (!cand.empty()) {
        best = cand;
        break;
      }
    }
  }
  best.resize(std::min<std::size_t>(best.size(), static_cast<std::size_t>(width)));
  return best;
}

}  // namespace

TEST_CASE("format_real_fit gives the same text as its plain twin") {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-30, 30);
  std::vector<double> values = {0.0,
                                -0.0,
                                1.0,
                                -1.0,
                                0.5,
                                -0.5,
                                9.999999999999999,
                                99999.99999999999,
                                1e15,
                                1e16,
                                1e22,
                                1e23,
                                1e300,
                                -1e300,
                                5e-324,
                                1e-300,
                                123456789012345678.0,
                                0.1,
                                1.0 / 3.0};
  for (int i = 0; i < 20000; ++i) values.push_back(unit(rng) * std::pow(10.0, decade(rng)));
  for (int i = 0; i < 5000; ++i)
    values.push_back(std::round(unit(rng) * 1e6) / 1000.0);              // mm with 3 decimals
  for (int i = 0; i < 20000; ++i) values.push_back(unit(rng) * 3000.0);  // coordinates in full precision
  for (int i = -60; i <= 60; ++i) {
    values.push_back(std::ldexp(1.0, i));  // powers of two: lopsided rounding intervals
    values.push_back(-std::ldexp(1.0, i) * 3.0);
    values.push_back(std::pow(10.0, i) * 0.999999999999999);  // carries at every decade
    values.push_back(std::nextafter(std::pow(10.0, i), 0.0));
    values.push_back(std::nextafter(std::pow(10.0, i), 1e300));
    values.push_back(1.5 * std::pow(10.0, i));  // a final 5
  }
  for (int i = 0; i < 5000; ++i) {
    std::uint64_t bits = rng();
    double v = 0;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  char buf[64];
  std::size_t mismatches = 0;
  for (const double v : values) {
    for (const int w : {1, 2, 3, 4, 6, 8, 10, 16, 20, 40}) {
      for (const bool implicit : {false, true}) {
        const std::string want = reference_format_real_fit(v, w, implicit);
        const std::string got(buf, static_cast<std::size_t>(format_real_fit(v, w, buf, implicit)));
        if (got != want && ++mismatches <= 10) {
          char vb[40];
          const auto r = std::to_chars(vb, vb + sizeof vb, v);
          MESSAGE("value " << std::string(vb, r.ptr) << " width " << w << " implicit " << implicit
                           << ": got '" << got << "', want '" << want << "'");
        }
      }
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("parse_real: a field of signs only (every one an implicit exponent) stays in bounds") {
  // Found by fuzz_nastran: 64 signs made 128 characters in an 80-character buffer.
  std::string signs;
  for (int i = 0; i < 64; ++i) signs += i % 2 ? '-' : '+';
  double v = 0;
  CHECK_FALSE(mw::io::parse_real("1" + signs.substr(1), v, true));
  CHECK_FALSE(mw::io::parse_real(signs, v, true));
  CHECK(mw::io::parse_real("1.5-3", v, true));
  CHECK(v == doctest::Approx(1.5e-3));
}
