// Hostile and damaged LS-DYNA decks (issue 12): non-finite and out-of-range numbers, control
// bytes and huge fields in messages, truncated decks, parts naming missing sections, empty
// include names, and decks of nothing but keyword lines.
#include <doctest/doctest.h>

#include <string>

#include "tests/io/lsdyna/lsdyna_test_util.h"

using namespace mw;
using mw::test::lsdyna::read_options;
using mw::test::lsdyna::read_text;
using mw::test::lsdyna::slurp;
using mw::test::lsdyna::write_text;

namespace {

const std::string kShell =
    "*ELEMENT_SHELL\n"
    "      10       1       1       2       3       4\n";

// Four nodes with `x` as node 2's x coordinate, in fixed 16-column fields.
std::string nodes_with_x(const std::string& x) {
  std::string field(x.size() < 16 ? 16 - x.size() : 0, ' ');
  field += x;
  return "*NODE\n"
         "       1             0.0             0.0             0.0\n"
         "       2" + field + "             0.0             0.0\n"
         "       3             1.0             1.0             0.0\n"
         "       4             0.0             1.0             0.0\n";
}

bool has_warning(const io::Deck& d, const std::string& what, int line = -1) {
  for (const Diagnostic& w : d.warnings)
    if (w.message.find(what) != std::string::npos && (line < 0 || w.line == line)) return true;
  return false;
}

}  // namespace

TEST_CASE("NaN and infinite coordinates are errors at their field, fixed and free format") {
  for (const std::string x : {"nan", "NaN", "inf", "-inf", "infinity"}) {
    CAPTURE(x);
    auto d = read_text("nonfinite_fixed", nodes_with_x(x) + kShell + "*END\n");
    REQUIRE_FALSE(d.ok());
    CHECK(d.error().line == 3);
    CHECK(d.error().column == 9);
    CHECK(d.error().message.find("is not a finite number") != std::string::npos);
    auto f = read_text("nonfinite_free", "*NODE\n1,0,0,0\n2,0," + x + ",0\n*END\n");
    REQUIRE_FALSE(f.ok());
    CHECK(f.error().line == 3);
    CHECK(f.error().column == 5);
  }
  SUBCASE("in a section thickness and a *PARAMETER too") {
    auto s = read_text("nonfinite_section", "*SECTION_SHELL\n         1\n       nan\n*END\n");
    REQUIRE(s.ok());
    CHECK(has_warning(*s, "is not a finite number", 3));
    auto p = read_text("nonfinite_param", "*PARAMETER\nR xx      inf\n*NODE\n1,&xx,0,0\n*END\n");
    REQUIRE(p.ok());
    CHECK(has_warning(*p, "has no numeric value", 2));
  }
}

TEST_CASE("numbers beyond range say so; an underflow reads as 0") {
  auto big = read_text("range_real", nodes_with_x("1e400") + kShell + "*END\n");
  REQUIRE_FALSE(big.ok());
  CHECK(big.error().message.find("'1e400' is out of range") != std::string::npos);
  auto lbl = read_text("range_int", "*NODE\n9223372036854775808,0,0,0\n*END\n");
  REQUIRE_FALSE(lbl.ok());
  CHECK(lbl.error().message.find("is out of range") != std::string::npos);
  auto word = read_text("range_word", "*NODE\nabc,0,0,0\n*END\n");
  REQUIRE_FALSE(word.ok());
  CHECK(word.error().message.find("'abc' is not an integer") != std::string::npos);
  auto tiny = read_text("range_tiny", nodes_with_x("1e-400") + kShell + "*END\n");
  REQUIRE_MESSAGE(tiny.ok(), (tiny.ok() ? "" : tiny.error().to_string()));
  CHECK(tiny->model.nodes.x[1] == 0.0);
}

TEST_CASE("deck text in messages is quoted short and escaped") {
  std::string junk = "1";
  junk += '\0';
  junk += "\xff";
  auto d = read_text("quote_nul", "*NODE\n1,0," + junk + ",0\n*END\n");
  REQUIRE_FALSE(d.ok());
  const std::string& m = d.error().message;
  CHECK(m.find('\0') == std::string::npos);
  CHECK(m.find("\\0") != std::string::npos);
  CHECK(m.find("\\xff") != std::string::npos);
  auto huge = read_text("quote_huge", "*NODE\n1,0," + std::string(2'000'000, 'z') + ",0\n*END\n");
  REQUIRE_FALSE(huge.ok());
  CHECK(huge.error().message.size() < 300);
  CHECK(huge.error().message.find("2000000 bytes") != std::string::npos);
}

TEST_CASE("a main file without *END warns that it looks truncated; an include need not end so") {
  const std::string deck = nodes_with_x("1.0") + kShell;
  auto cut = read_text("truncated", deck);
  REQUIRE(cut.ok());
  REQUIRE(has_warning(*cut, "looks truncated"));
  for (const Diagnostic& w : cut->warnings)
    if (w.message.find("looks truncated") != std::string::npos) {
      CHECK(w.file.find("deck.k") != std::string::npos);
      CHECK(w.line == 7);
    }
  auto open_line = read_text("truncated_open", deck + "      11       1       1       2");
  REQUIRE_FALSE(open_line.ok());  // the cut card itself is an error (no n3)
  auto whole = read_text("not_truncated", deck + "*END\n");
  REQUIRE(whole.ok());
  CHECK_FALSE(has_warning(*whole, "truncated"));

  const auto dir = test::output_dir("lsdyna_truncated_include");
  write_text(dir / "mesh.k", deck);  // no *END in the include
  write_text(dir / "main.k", "*KEYWORD\n*INCLUDE\nmesh.k\n*PART\nplate\n         1\n*END\n");
  auto inc = io::read_deck(dir / "main.k", io::DeckFormat::kLsDyna);
  REQUIRE_MESSAGE(inc.ok(), (inc.ok() ? "" : inc.error().to_string()));
  CHECK(inc->warnings.empty());
}

TEST_CASE("a shell card cut before its node list is an error") {
  auto d = read_text("shell_cut", nodes_with_x("1.0") + "*ELEMENT_SHELL\n      10       1\n*END\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().line == 7);
  CHECK(d.error().message.find("n1") != std::string::npos);
  auto f = read_text("shell_cut_free", nodes_with_x("1.0") + "*ELEMENT_SHELL\n10,1,1,2\n*END\n");
  REQUIRE_FALSE(f.ok());
  CHECK(f.error().message.find("n3") != std::string::npos);
}

TEST_CASE("a shell part naming a missing *SECTION_SHELL warns at its part card") {
  const std::string mesh = nodes_with_x("1.0") + kShell;
  auto d = read_text("missing_section", mesh + "*PART\nplate\n         1         5\n*END\n");
  REQUIRE(d.ok());
  CHECK(has_warning(*d, "names section 5, which no *SECTION_SHELL defines", 10));
  auto ok = read_text("present_section",
                      mesh + "*PART\nplate\n         1         5\n*SECTION_SHELL\n         5\n       1.5\n*END\n");
  REQUIRE(ok.ok());
  CHECK(ok->warnings.empty());
  CHECK(ok->model.parts[0].thickness == 1.5);

  // The section may be in an include that is not read.
  const auto dir = test::output_dir("lsdyna_section_elsewhere");
  write_text(dir / "sections.k", "*SECTION_SHELL\n         5\n       1.5\n");
  write_text(dir / "main.k", mesh + "*INCLUDE\nsections.k\n*PART\nplate\n         1         5\n*END\n");
  auto unread = io::read_deck(dir / "main.k", io::DeckFormat::kLsDyna, read_options(false));
  REQUIRE(unread.ok());
  CHECK_FALSE(has_warning(*unread, "no *SECTION_SHELL"));
  auto read = io::read_deck(dir / "main.k", io::DeckFormat::kLsDyna);
  REQUIRE(read.ok());
  CHECK(read->warnings.empty());
}

TEST_CASE("an *INCLUDE with a blank file name card is an error naming file and line") {
  auto d = read_text("empty_include", "*KEYWORD\n*INCLUDE\n\n*END\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().line == 3);
  CHECK(d.error().file.find("deck.k") != std::string::npos);
  CHECK(d.error().message.find("names no file") != std::string::npos);
  auto none = read_text("no_include_card", "*KEYWORD\n*INCLUDE\n$ nothing\n*END\n");
  REQUIRE_FALSE(none.ok());
  CHECK(none.error().line == 2);
}

TEST_CASE("decks of bare keyword lines read, warn once, and write back unchanged") {
  std::string deck = "*KEYWORD\n";
  for (int i = 0; i < 20000; ++i) deck += i % 4 == 0 ? "*X\n" : i % 4 == 1 ? "*NODE\n" : i % 4 == 2 ? "*PART\n" : "*INCLUDE_X\n";
  deck += nodes_with_x("1.0") + kShell + "*PART\nplate\n         1\n*END\n";
  auto d = read_text("bare_keywords", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 4);
  CHECK(d->model.shells.size() == 1);
  CHECK(d->warnings.size() == 1);  // the include variant, once
  const auto out = test::output_dir("lsdyna_bare_keywords_out") / "out.k";
  d->model.nodes.x[1] = 2.0;
  auto w = io::write_deck(*d, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  std::string expected = deck;
  const std::string was = "       2             1.0", now = "       2              2.";
  const std::size_t at = expected.find(was);
  REQUIRE(at != std::string::npos);
  const std::string text = slurp(out);
  CHECK(text.size() == expected.size());
  CHECK(text.substr(0, at) == expected.substr(0, at));
  CHECK(text.substr(at + 40) == expected.substr(at + 40));
}
