// Error paths of the LS-DYNA reader: each names file, line, column, keyword and reason;
// no input crashes or hangs it.
#include <doctest/doctest.h>

#include <cstdio>
#include <random>
#include <string>

#include "tests/io/lsdyna/lsdyna_test_util.h"

using namespace mw;
using mw::test::lsdyna::read_text;

namespace {

const std::string kNodes =
    "*KEYWORD\n*NODE\n"
    "       1             0.0             0.0             0.0\n"
    "       2             1.0             0.0             0.0\n"
    "       3             1.0             1.0             0.0\n";

}  // namespace

TEST_CASE("a shell naming missing nodes is an error listing their labels") {
  const std::string deck = kNodes + "*ELEMENT_SHELL\n       1       1       1      99       3     100\n"
                                    "       2       1       1      98       3\n*END\n";
  auto d = read_text("missing_nodes", deck);
  REQUIRE_FALSE(d.ok());
  const Error& e = d.error();
  CHECK(e.code == ErrorCode::kReference);
  CHECK(e.line == 7);
  CHECK(e.keyword == "*ELEMENT_SHELL");
  CHECK(e.file.find("deck.k") != std::string::npos);
  CHECK(e.message.find("shell 1") != std::string::npos);
  CHECK(e.message.find("99, 100") != std::string::npos);
  REQUIRE(e.details.size() >= 2);
  CHECK(e.details[0] == "node 99");
  CHECK(e.details[1] == "node 100");
  CHECK(e.details.back().find("1 more shell") != std::string::npos);
}

TEST_CASE("a truncated shell card names the missing field and its columns") {
  auto d = read_text("truncated", kNodes + "*ELEMENT_SHELL\n       1       1       1       2\n*END\n");
  REQUIRE_FALSE(d.ok());
  const Error& e = d.error();
  CHECK(e.code == ErrorCode::kParse);
  CHECK(e.line == 7);
  CHECK(e.column == 33);
  CHECK(e.message.find("n3") != std::string::npos);
  CHECK(e.message.find("columns 33-40") != std::string::npos);

  auto t = read_text("truncated_thickness", kNodes + "*ELEMENT_SHELL_THICKNESS\n       1       1       1       2       3\n*END\n");
  REQUIRE_FALSE(t.ok());
  CHECK(t.error().message.find("thickness") != std::string::npos);
  CHECK(t.error().keyword == "*ELEMENT_SHELL_THICKNESS");

  auto p = read_text("truncated_part", kNodes + "*PART\nonly a title\n*END\n");
  REQUIRE_FALSE(p.ok());
  CHECK(p.error().keyword == "*PART");
  CHECK(p.error().message.find("pid") != std::string::npos);
}

TEST_CASE("duplicate node and shell labels are errors naming both places") {
  auto n = read_text("dup_nodes", kNodes + "       2             5.0             0.0             0.0\n*END\n");
  REQUIRE_FALSE(n.ok());
  CHECK(n.error().code == ErrorCode::kDuplicate);
  CHECK(n.error().line == 6);
  CHECK(n.error().message.find("node 2") != std::string::npos);
  REQUIRE(n.error().details.size() >= 2);
  CHECK(n.error().details[0].find("deck.k:4") != std::string::npos);
  CHECK(n.error().details[1].find("deck.k:6") != std::string::npos);

  auto s = read_text("dup_shells", kNodes + "*ELEMENT_SHELL\n       7       1       1       2       3\n"
                                             "*ELEMENT_SHELL\n       7       1       3       2       1\n*END\n");
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code == ErrorCode::kDuplicate);
  CHECK(s.error().message.find("shell 7") != std::string::npos);
  CHECK(s.error().line == 9);

  auto p = read_text("dup_parts", kNodes + "*PART\na\n         1\n*PART\nb\n         1\n*END\n");
  REQUIRE_FALSE(p.ok());
  CHECK(p.error().code == ErrorCode::kDuplicate);
}

TEST_CASE("an include cycle is an error at the include statement") {
  const auto dir = mw::test::output_dir("lsdyna_cycle");
  mw::test::lsdyna::write_text(dir / "a.k", "*KEYWORD\n*INCLUDE\nb.k\n*END\n");
  mw::test::lsdyna::write_text(dir / "b.k", "*KEYWORD\n$ back to a\n*INCLUDE\na.k\n*END\n");
  auto d = io::read_deck(dir / "a.k");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kParse);
  CHECK(d.error().message.find("cycle") != std::string::npos);
  CHECK(d.error().file.find("b.k") != std::string::npos);
  CHECK(d.error().line == 4);
  CHECK(d.error().keyword == "*INCLUDE");

  // A file including itself.
  mw::test::lsdyna::write_text(dir / "self.k", "*INCLUDE\nself.k\n");
  auto s = io::read_deck(dir / "self.k");
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().message.find("cycle") != std::string::npos);
}

TEST_CASE("a missing include file is an error naming it and where it is included") {
  auto d = read_text("missing_include", "*KEYWORD\n*INCLUDE\nnot/there.k\n*END\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kIo);
  CHECK(d.error().line == 3);
  CHECK(d.error().keyword == "*INCLUDE");
  CHECK(d.error().message.find("not/there.k") != std::string::npos);
  CHECK(d.error().file.find("deck.k") != std::string::npos);
  CHECK_FALSE(d.error().details.empty());
}

TEST_CASE("garbage in a number field reports the field's column") {
  auto d = read_text("garbage", kNodes + "       4         1.2.3.4             0.0             0.0\n*END\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kParse);
  CHECK(d.error().line == 6);
  CHECK(d.error().column == 9);
  CHECK(d.error().keyword == "*NODE");
  CHECK(d.error().message.find("field x") != std::string::npos);
  CHECK(d.error().message.find("1.2.3.4") != std::string::npos);

  auto f = read_text("garbage_free", kNodes + "4,0.0,abc,0.0\n*END\n");
  REQUIRE_FALSE(f.ok());
  CHECK(f.error().column == 7);
  CHECK(f.error().message.find("field y") != std::string::npos);

  auto i = read_text("garbage_int", kNodes + "*ELEMENT_SHELL\n       1       1     1.5       2       3\n*END\n");
  REQUIRE_FALSE(i.ok());
  CHECK(i.error().column == 17);
  CHECK(i.error().message.find("an integer") != std::string::npos);

  auto p = read_text("unresolved_int", kNodes + "*ELEMENT_SHELL\n       1   &pid1       1       2       3\n*END\n");
  REQUIRE_FALSE(p.ok());
  CHECK(p.error().column == 9);
  CHECK(p.error().message.find("&pid1") != std::string::npos);
}

TEST_CASE("mangled decks return an error or a deck, never crash") {
  const std::string base = kNodes +
                           "*PARAMETER\nR t       1.5\n*SECTION_SHELL\n         1\n        &t\n*PART\np\n         1         1\n"
                           "*ELEMENT_SHELL_THICKNESS_OFFSET\n       1       1       1       2       3\n1,1,1,1\n0.5\n"
                           "*ELEMENT_SHELL_COMPOSITE\n       2       1       1       2       3       3\n"
                           "         1       0.5       0.0\n*ELEMENT_SOLID\n       1       1\n"
                           "*INCLUDE\nfile.k +\n*KEYWORD LONG=Y\n*NODE\n1,2\n*END\n";
  std::mt19937 rng(12345);
  const char alphabet[] = " \n\r\t,$*&+-.0123456789eEdD_AZ";
  int ok = 0, failed = 0;
  for (int round = 0; round < 400; ++round) {
    std::string s = base;
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int k = 0; k < edits && !s.empty(); ++k) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[at] = alphabet[rng() % (sizeof alphabet - 1)]; break;
        case 1: s.erase(at, rng() % 20); break;
        default: s.insert(at, std::string(rng() % 4 + 1, alphabet[rng() % (sizeof alphabet - 1)])); break;
      }
    }
    if (round % 7 == 0) s.resize(rng() % (s.size() + 1));
    auto d = io::read_deck_text("fuzz.k", s, io::DeckFormat::kLsDyna, mw::test::lsdyna::read_options(false));
    if (d.ok()) {
      ++ok;
      for (const auto& n : d->model.shells.nodes)
        for (std::uint32_t i : n) CHECK(i < d->model.nodes.size());
    } else {
      ++failed;
      CHECK_FALSE(d.error().message.empty());
    }
  }
  CHECK(ok + failed == 400);
}

TEST_CASE("shells resolve nodes defined after them; the first shell naming a missing node is the one reported") {
  // 20,000 shells in several parse chunks with comment lines between them (gaps the reader
  // closes), the *NODE block after the shells, and a _THICKNESS block (the grouped path).
  const int n = 20000;
  const auto card = [](int eid, int a, int b, int c, int d) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%8d%8d%8d%8d%8d%8d\n", eid, 1, a, b, c, d);
    return std::string(buf);
  };
  const auto deck = [&](int bad_plain, int bad_thick) {
    std::string s = "*KEYWORD\n*ELEMENT_SHELL\n";
    for (int e = 1; e <= n; ++e) {
      if (e % 997 == 0) s += "$ comment\n";
      s += card(e, e, e + 1, e + 2, e == bad_plain ? 999999 : e + 3);
    }
    s += "*ELEMENT_SHELL_THICKNESS\n";
    for (int e = n + 1; e <= n + 3000; ++e)
      s += card(e, e - n, e - n + 1, e == bad_thick ? 888888 : e - n + 2, e - n + 3) +
           "             1.0             1.0             1.0             1.0\n";
    s += "*NODE\n";
    for (int i = 1; i <= n + 3; ++i) {
      char buf[80];
      std::snprintf(buf, sizeof buf, "%8d%16.1f%16.1f%16.1f\n", i, 1.0 * i, 0.5 * i, 0.0);
      s += buf;
    }
    return s + "*END\n";
  };

  auto good = read_text("late_nodes", deck(0, 0));
  REQUIRE(good.ok());
  const Model& m = good->model;
  REQUIRE(m.shells.size() == static_cast<std::size_t>(n + 3000));
  std::size_t wrong = 0;
  for (std::size_t e = 0; e < m.shells.size(); ++e) {
    const Label base = e < static_cast<std::size_t>(n) ? static_cast<Label>(e + 1) : static_cast<Label>(e + 1 - n);
    for (std::size_t k = 0; k < 4; ++k) wrong += m.nodes.label[m.shells.nodes[e][k]] != base + static_cast<Label>(k);
  }
  CHECK(wrong == 0);

  auto bad = read_text("late_nodes_missing", deck(15000, n + 2000));
  REQUIRE_FALSE(bad.ok());
  const Error& e = bad.error();
  CHECK(e.code == ErrorCode::kReference);
  CHECK(e.message.find("shell 15000 ") != std::string::npos);
  CHECK(e.message.find("999999") != std::string::npos);
  CHECK(e.details.back().find("1 more shell") != std::string::npos);
  CHECK(e.line == 2 + 15000 + 15000 / 997);

  auto bad_thick = read_text("late_nodes_missing_thick", deck(0, n + 2000));
  REQUIRE_FALSE(bad_thick.ok());
  CHECK(bad_thick.error().message.find("shell 22000 ") != std::string::npos);
  CHECK(bad_thick.error().message.find("888888") != std::string::npos);
  CHECK(bad_thick.error().keyword == "*ELEMENT_SHELL_THICKNESS");
}
