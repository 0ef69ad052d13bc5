// Hostile and damaged Radioss decks (issue 12): non-finite and out-of-range numbers, control
// bytes and huge lines in messages, truncated decks, parts naming missing properties, and
// decks of nothing but keyword lines.
#include <doctest/doctest.h>

#include <string>

#include "tests/io/radioss/radioss_test_support.h"

using namespace mw;
using namespace mw::test::rad;

namespace {

std::string square(const std::string& x2 = "1") {
  return "/NODE\n" + node(1, "0", "0", "0") + "\n" + node(2, x2, "0", "0") + "\n" + node(3, "1", "1", "0") + "\n" +
         node(4, "0", "1", "0") + "\n/SHELL/1\n" + ints({10, 1, 2, 3, 4}) + "\n";
}

const std::string kPart = "/PART/1\nplate\n" + ints({7, 0}) + "\n/PROP/SHELL/7\nprop\n\n\n" +
                          ints({0, 0}) + real20("1.5") + "\n";

bool has_warning(const io::Deck& d, const std::string& what, int line = -1) {
  for (const Diagnostic& w : d.warnings)
    if (w.message.find(what) != std::string::npos && (line < 0 || w.line == line)) return true;
  return false;
}

}  // namespace

TEST_CASE("Radioss: NaN, infinite and out-of-range numbers are errors that say which") {
  for (const std::string x : {"nan", "inf", "-inf"}) {
    CAPTURE(x);
    auto d = read_text(square(x) + "/END\n");
    REQUIRE_FALSE(d.ok());
    CHECK(d.error().line == 3);
    CHECK(d.error().message.find("is not a finite number") != std::string::npos);
  }
  auto big = read_text(square("1e400") + "/END\n");
  REQUIRE_FALSE(big.ok());
  CHECK(big.error().message.find("'1e400' is out of range") != std::string::npos);
  auto id = read_text("/NODE\n       abc\n/END\n");  // 10-column ids cannot overflow
  REQUIRE_FALSE(id.ok());
  CHECK(id.error().message.find("'abc' is not an integer") != std::string::npos);
  auto tiny = read_text(square("1e-400") + "/END\n");
  REQUIRE_MESSAGE(tiny.ok(), (tiny.ok() ? "" : tiny.error().to_string()));
  CHECK(tiny->model.nodes.x[1] == 0.0);
}

TEST_CASE("Radioss: deck text in messages is quoted short and escaped") {
  std::string junk = "  1";
  junk += '\0';
  junk += "\xfe";
  auto d = read_text("/NODE\n" + ints({1}) + real20(junk) + "\n/END\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find('\0') == std::string::npos);
  CHECK(d.error().message.find("\\0\\xfe") != std::string::npos);
  // A 2 MB keyword line with a bad id: the message and keyword stay short.
  auto huge = read_text("/SHELL/" + std::string(2'000'000, 'x') + "\n/END\n");
  REQUIRE_FALSE(huge.ok());
  CHECK(huge.error().message.size() < 300);
  CHECK(huge.error().keyword.size() < 200);
}

TEST_CASE("Radioss: a main file without /END warns that it looks truncated") {
  auto cut = read_text(square() + kPart, "cut_0000.rad");
  REQUIRE_MESSAGE(cut.ok(), (cut.ok() ? "" : cut.error().to_string()));
  REQUIRE(has_warning(*cut, "looks truncated"));
  for (const Diagnostic& w : cut->warnings)
    if (w.message.find("looks truncated") != std::string::npos) CHECK(w.file.find("cut_0000.rad") != std::string::npos);
  auto whole = read_text(square() + kPart + "/END\n");
  REQUIRE(whole.ok());
  CHECK(whole->warnings.empty());
  auto short_card = read_text("/NODE\n" + node(1, "0", "0", "0") + "\n/SHELL/1\n" + ints({10, 1}) + "\n/END\n");
  REQUIRE_FALSE(short_card.ok());
  CHECK(short_card.error().line == 4);
  CHECK(short_card.error().message.find("card ends before") != std::string::npos);
}

TEST_CASE("Radioss: a part naming a missing /PROP warns at its card, not when includes are unread") {
  const std::string part = "/PART/1\nplate\n" + ints({9, 0}) + "\n";
  auto d = read_text(square() + part + "/END\n");
  REQUIRE(d.ok());
  CHECK(has_warning(*d, "names property 9, which no /PROP defines", 10));
  io::ReadOptions no_includes;
  no_includes.follow_includes = false;
  auto inc = read_text(square() + "#include props.inc\n" + part + "/END\n", "inline_0000.rad", no_includes);
  REQUIRE(inc.ok());
  CHECK_FALSE(has_warning(*inc, "no /PROP"));
}

TEST_CASE("Radioss: decks of bare keyword lines read and write back unchanged") {
  std::string deck = "/BEGIN\nrun\n";
  for (int i = 0; i < 20000; ++i) deck += i % 2 == 0 ? "/X\n" : "/NODE\n";
  deck += square() + kPart + "/END\n";
  auto d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 4);
  CHECK(d->model.shells.size() == 1);
  CHECK(d->model.parts[0].thickness == 1.5);
  const auto out = test::output_dir("radioss_bare_keywords") / "out_0000.rad";
  auto w = io::write_deck(*d, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(slurp(out) == deck);
}
