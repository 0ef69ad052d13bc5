// format_real_fit (the exporters' number formatter, with its fast paths) against
// format_real_fit_reference (the loop over every precision and form it replaced): the same
// bytes for millions of doubles of every magnitude and every field width the writers use
// (LS-DYNA 10 / 16 / 20 / up to 48, Nastran 8 with the implicit exponent and 16, Radioss and
// Abaqus 20), plus every width from 1 to 24 on a smaller set.
#include <doctest/doctest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/io/text_fields.h"

using namespace mw;

namespace {

// Values a deck holds and values around every place the formatter decides something: the
// rounding digit of each width, carries into a new decade, powers of two and ten, ties.
std::vector<double> test_values(std::size_t random_count) {
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-300, 300);
  std::vector<double> v = {0.0,
                           -0.0,
                           1.0,
                           -1.0,
                           0.5,
                           0.1,
                           1.0 / 3.0,
                           2.0 / 3.0,
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::denorm_min(),
                           -std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::max(),
                           -std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::epsilon(),
                           9007199254740992.0,
                           9007199254740993.0,
                           123456789012345678.0,
                           -123456789.123456789};
  auto add = [&](double x) {
    v.push_back(x);
    v.push_back(-x);
  };
  for (std::size_t i = 0; i < random_count; ++i) {
    switch (i % 8) {
      case 0: add(unit(rng) * 3000.0); break;                             // coordinates in mm
      case 1: add(unit(rng) * std::pow(10.0, decade(rng) % 7)); break;    // 1e-6 .. 1e6
      case 2: add(unit(rng) * std::pow(10.0, decade(rng))); break;        // 1e-300 .. 1e300
      case 3: add(std::round(unit(rng) * 1e7) / 1000.0); break;           // three decimals
      case 4: add(std::round(unit(rng) * 1e9)); break;                    // integers
      case 5: {                                                           // any bit pattern
        const std::uint64_t bits = rng();
        double x = 0;
        std::memcpy(&x, &bits, sizeof x);
        if (std::isfinite(x)) v.push_back(x);
        break;
      }
      case 6: {  // subnormals
        const std::uint64_t bits = rng() & ((std::uint64_t{1} << 52) - 1);
        double x = 0;
        std::memcpy(&x, &bits, sizeof x);
        add(x);
        break;
      }
      default: add(unit(rng) * 0.01); break;  // small offsets and coordinates near 0
    }
  }
  // Decimals of 1..17 digits ending in 5 (ties at the cut of some width) and their neighbours,
  // over the decades where fixed and scientific forms compete.
  std::uniform_int_distribution<std::uint64_t> digits(0, 9'999'999'999'999'999ull);
  for (int k = 1; k <= 17; ++k)
    for (int e = -25; e <= 25; ++e)
      for (int r = 0; r < 12; ++r) {
        std::string s = std::to_string(digits(rng) % static_cast<std::uint64_t>(std::pow(10.0, k - 1)) + 1);
        s += "5e" + std::to_string(e);
        double x = 0;
        std::from_chars(s.data(), s.data() + s.size(), x);
        add(x);
        add(std::nextafter(x, 0.0));
        add(std::nextafter(x, 1e308));
      }
  // Every decade: the power, its neighbours, 9.99..9 carries, powers of two.
  for (int i = -320; i <= 308; ++i) {
    const double p = std::pow(10.0, i);
    add(p);
    add(std::nextafter(p, 0.0));
    add(std::nextafter(p, 1e308));
    for (double c : {0.9999999999999999, 0.999999999999999, 0.99999999, 0.99995, 0.9995, 0.95, 1.5, 1.05, 1.0005})
      add(p * c);
  }
  // Dyadic values of 1 <= |v| < 2^52 (m * 2^-s, exact in few decimals: ties at some cut, the
  // case lossy_fixed_exact leaves to the loop) and values rounding up into one more digit.
  for (int i = 0; i < 20000; ++i) {
    const int s = 1 + i % 52;
    add(std::ldexp(static_cast<double>((rng() >> (12 + (i % 40))) | 1), -s + 20));
    const int d = 1 + i % 16;
    add(std::pow(10.0, d % 8) - std::pow(10.0, -(i % 17)) * (1 + i % 7) / 8.0);
  }
  for (int i = -1074; i <= 1023; ++i) {
    add(std::ldexp(1.0, i));
    add(std::ldexp(3.0, i - 1));
    add(std::nextafter(std::ldexp(1.0, i), 0.0));
  }
  return v;
}

std::size_t compare(const std::vector<double>& values, std::initializer_list<int> widths, bool implicit) {
  char fast[80], ref[80];
  std::size_t mismatches = 0;
  for (const double v : values)
    for (const int w : widths) {
      const int nf = io::format_real_fit(v, w, fast, implicit);
      const int nr = io::format_real_fit_reference(v, w, ref, implicit);
      if ((nf != nr || std::memcmp(fast, ref, static_cast<std::size_t>(nr)) != 0) && ++mismatches <= 10) {
        char vb[40];
        const auto r = std::to_chars(vb, vb + sizeof vb, v);
        MESSAGE("value " << std::string(vb, r.ptr) << " width " << w << " implicit " << implicit << ": fast '"
                         << std::string(fast, static_cast<std::size_t>(nf)) << "', reference '"
                         << std::string(ref, static_cast<std::size_t>(nr)) << "'");
      }
    }
  return mismatches;
}

}  // namespace

TEST_CASE("format_real_fit writes the reference's bytes at the writers' field widths") {
  const std::vector<double> values = test_values(1'000'000);
  REQUIRE(values.size() > 1'900'000);
  CHECK(compare(values, {10, 16, 20, 48}, false) == 0);  // LS-DYNA, Radioss, Abaqus, Nastran large
  CHECK(compare(values, {8, 16}, true) == 0);            // Nastran small field (implicit exponent)
}

TEST_CASE("format_real_fit writes the reference's bytes at every width from 1 to 24") {
  const std::vector<double> values = test_values(60'000);
  for (const bool implicit : {false, true})
    CHECK(compare(values, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24},
                  implicit) == 0);
}

TEST_CASE("format_real_fit passes non-finite values to the reference") {
  char fast[80], ref[80];
  for (const double v : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN()})
    for (const int w : {1, 8, 16, 20}) {
      const int nf = io::format_real_fit(v, w, fast), nr = io::format_real_fit_reference(v, w, ref);
      CHECK(std::string(fast, static_cast<std::size_t>(nf)) == std::string(ref, static_cast<std::size_t>(nr)));
    }
}

TEST_CASE("to_chars_shortest writes std::to_chars's bytes") {
  // Its exact-integer path covers 1 <= |v| < 1e15 with a fraction; the rest is to_chars itself.
  std::vector<double> values = test_values(1'000'000);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-5000.0, 5000.0);
  for (int i = 0; i < 1'000'000; ++i) values.push_back(coordinate(rng));
  for (int i = 0; i < 200'000; ++i) values.push_back(std::round(coordinate(rng) * 1e6) / 1e6);  // 6 decimals
  std::size_t mismatches = 0;
  char fast[40], ref[40];
  for (const double v : values) {
    const int nf = io::to_chars_shortest(v, fast);
    const auto r = std::to_chars(ref, ref + sizeof ref, v);
    const std::string a(fast, static_cast<std::size_t>(nf)), b(ref, r.ptr);
    if (a != b && ++mismatches <= 10) MESSAGE("to_chars '" << b << "', to_chars_shortest '" << a << "'");
  }
  CHECK(mismatches == 0);
}
