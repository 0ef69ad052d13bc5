// Every error path of the Radioss reader: what, where (file, line, column, keyword) and why.
#include <doctest/doctest.h>

#include <random>

#include "tests/io/radioss/radioss_test_support.h"

using namespace mw;
using namespace mw::test::rad;

namespace {

std::string three_nodes() {
  return "/NODE\n" + node(1, "0", "0", "0") + "\n" + node(2, "1", "0", "0") + "\n" + node(3, "1", "1", "0") +
         "\n";
}

bool has_detail(const Error& e, const std::string& s) {
  for (const std::string& d : e.details)
    if (d.find(s) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("a shell naming missing nodes lists their labels") {
  const std::string deck =
      three_nodes() + "/SHELL/1\n" + ints({10, 1, 2, 3, 4}) + "\n/SH3N/1\n" + ints({11, 1, 77, 78}) + "\n";
  Result<io::Deck> d = read_text(deck, "missing_0000.rad");
  REQUIRE_FALSE(d.ok());
  const Error& e = d.error();
  CHECK(e.code == ErrorCode::kReference);
  CHECK(e.file == "missing_0000.rad");
  CHECK(e.line == 6);
  CHECK(e.keyword == "/SHELL");
  CHECK(e.message.find("shell 10") != std::string::npos);
  CHECK(e.message.find("4") != std::string::npos);
  CHECK(has_detail(e, "missing node 4"));
  CHECK(has_detail(e, "1 more shells"));
}

TEST_CASE("a truncated node card names the missing field") {
  Result<io::Deck> d = read_text("/NODE\n" + ints({1}) + real20("1.0") + real20("2.0") + "\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kParse);
  CHECK(d.error().line == 2);
  CHECK(d.error().column == 51);
  CHECK(d.error().keyword == "/NODE");
  CHECK(d.error().message.find("Zc") != std::string::npos);
  CHECK(d.error().message.find("51-70") != std::string::npos);
}

TEST_CASE("a truncated shell card names the missing node field") {
  Result<io::Deck> d = read_text(three_nodes() + "/SHELL/3\n" + ints({10, 1, 2, 3}) + "\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().line == 6);
  CHECK(d.error().column == 41);
  CHECK(d.error().keyword == "/SHELL/3");
  CHECK(d.error().message.find("node_ID4") != std::string::npos);
}

TEST_CASE("a garbage number reports its column") {
  Result<io::Deck> d = read_text("/NODE\n" + node(1, "1.0", "1.2x", "0") + "\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kParse);
  CHECK(d.error().line == 2);
  CHECK(d.error().column == 47);  // "1.2x" right-aligned in columns 31-50
  CHECK(d.error().message.find("Yc") != std::string::npos);
  CHECK(d.error().message.find("1.2x") != std::string::npos);
  Result<io::Deck> s =
      read_text(three_nodes() + "/SHELL/3\n" + ints({10, 1}) + "      abcd" + ints({3, 4}) + "\n");
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().column == 27);
  CHECK(s.error().message.find("node_ID2") != std::string::npos);
}

TEST_CASE("a non-finite or non-positive value is rejected") {
  Result<io::Deck> d = read_text("/NODE\n" + node(1, "nan", "0", "0") + "\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("Xc") != std::string::npos);
  Result<io::Deck> z = read_text("/NODE\n" + node(0, "0", "0", "0") + "\n");
  REQUIRE_FALSE(z.ok());
  CHECK(z.error().message.find("positive") != std::string::npos);
}

TEST_CASE("a duplicate node label names both places") {
  const std::string deck = three_nodes() + "/NODE\n" + node(2, "5", "5", "5") + "\n";
  Result<io::Deck> d = read_text(deck, "dup_0000.rad");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kDuplicate);
  CHECK(d.error().line == 6);
  CHECK(d.error().message.find("node 2") != std::string::npos);
  CHECK(has_detail(d.error(), "dup_0000.rad:3"));
  CHECK(has_detail(d.error(), "dup_0000.rad:6"));
}

TEST_CASE("a duplicate shell label names both places") {
  const std::string deck =
      three_nodes() + "/SHELL/1\n" + ints({10, 1, 2, 3, 3}) + "\n/SHELL/2\n" + ints({10, 3, 2, 1, 1}) + "\n";
  Result<io::Deck> d = read_text(deck, "dup_0000.rad");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kDuplicate);
  CHECK(d.error().line == 8);
  CHECK(has_detail(d.error(), "dup_0000.rad:6"));
}

TEST_CASE("a 4-node shell and a triangle may share an id, with a warning") {
  // Radioss numbers each element family on its own.
  const std::string deck =
      three_nodes() + "/SHELL/1\n" + ints({10, 1, 2, 3, 3}) + "\n/SH3N/1\n" + ints({10, 3, 2, 1}) + "\n/END\n";
  Result<io::Deck> d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.shells.size() == 2);
  CHECK(d->warnings.size() == 2);  // undefined part 1, shared id
}

TEST_CASE("a duplicate /PART id names both places") {
  const std::string deck = "/PART/5\na\n" + ints({1, 1}) + "\n/PART/5\nb\n" + ints({1, 1}) + "\n";
  Result<io::Deck> d = read_text(deck, "p_0000.rad");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kDuplicate);
  CHECK(d.error().line == 4);
  CHECK(has_detail(d.error(), "p_0000.rad:1"));
}

TEST_CASE("a /PART without its id card is an error") {
  Result<io::Deck> d = read_text("/PART/5\ntitle only\n/END\n");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().keyword == "/PART/5");
  CHECK(d.error().message.find("prop_ID") != std::string::npos);
}

TEST_CASE("a keyword with a missing or bad id is an error at the keyword") {
  Result<io::Deck> a =
      read_text("/NODE\n" + node(1, "0", "0", "0") + "\n/SHELL\n" + ints({1, 1, 1, 1, 1}) + "\n");
  REQUIRE_FALSE(a.ok());
  CHECK(a.error().line == 3);
  CHECK(a.error().keyword == "/SHELL");
  CHECK(a.error().message.find("part_ID") != std::string::npos);
  Result<io::Deck> b = read_text("/SH3N/x1\n");
  REQUIRE_FALSE(b.ok());
  CHECK(b.error().column == 7);
}

TEST_CASE("an include cycle is an error naming the chain") {
  const auto dir = mw::test::output_dir("radioss_include_cycle");
  write_text(dir / "a_0000.rad", "/NODE\n#include b.inc\n");
  write_text(dir / "b.inc", "#include a_0000.rad\n");
  Result<io::Deck> d = io::read_deck(dir / "a_0000.rad");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kParse);
  CHECK(d.error().file == (dir / "b.inc").string());
  CHECK(d.error().line == 1);
  CHECK(d.error().column == 10);
  CHECK(d.error().keyword == "#include");
  CHECK(d.error().message.find("cycle") != std::string::npos);
  CHECK(has_detail(d.error(), "a_0000.rad"));
}

TEST_CASE("includes nested beyond the depth limit are an error") {
  const auto dir = mw::test::output_dir("radioss_include_depth");
  for (int i = 0; i < 40; ++i)
    write_text(dir / ("f" + std::to_string(i) + ".inc"), "#include f" + std::to_string(i + 1) + ".inc\n");
  write_text(dir / "f40.inc", "\n");
  Result<io::Deck> d = io::read_deck(dir / "f0.inc", io::DeckFormat::kRadioss);
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("nested deeper") != std::string::npos);
}

TEST_CASE("a missing include names the include line") {
  const auto dir = mw::test::output_dir("radioss_include_missing");
  write_text(dir / "m_0000.rad", "/TITLE\nx\n#include   nowhere.inc\n/END\n");
  Result<io::Deck> d = io::read_deck(dir / "m_0000.rad");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kIo);
  CHECK(d.error().line == 3);
  CHECK(d.error().column == 12);
  CHECK(d.error().message.find("nowhere.inc") != std::string::npos);
  CHECK(has_detail(d.error(), (dir / "nowhere.inc").string()));
}

TEST_CASE("mangled decks never crash the reader") {
  // A quick in-test stand-in for the fuzzer: cut, splice and flip bytes of a small deck.
  const std::string base = three_nodes() + "/PART/1\np\n" + ints({2, 1}) + "\n/PROP/SHELL/2\nq\n\n\n" +
                           ints({1, 0}) + real20("1") + "\n/SHELL/1\n" + ints({10, 1, 2, 3, 3}) +
                           "\n/SH3N/1\n" + ints({11, 1, 2, 3}) + "\n/TETRA10/4\n" + ints({300}) +
                           "\n/RBODY/3\nr\n" + ints({1}) + "\n#include x.inc\n/END\n";
  std::mt19937 rng(12345);
  io::ReadOptions opt;
  opt.follow_includes = false;
  const std::string alphabet = "0123456789 ./#$-+eE\n\r\tx";
  int ok = 0;
  for (int round = 0; round < 3000; ++round) {
    std::string s = base;
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int k = 0; k < edits && !s.empty(); ++k) {
      const std::size_t at = rng() % s.size();
      const auto op = rng() % 4;
      switch (op) {
        case 0:
          s[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          s.erase(at, rng() % 40);
          break;
        case 2: {
          const std::size_t from = rng() % s.size();  // one rng call per statement: a fixed order
          const std::size_t len = rng() % 60;
          s.insert(at, s.substr(from, len));
          break;
        }
        default:
          s.resize(at);
          break;
      }
    }
    Result<io::Deck> d = read_text(s, "fuzz_0000.rad", opt);
    if (d.ok()) {
      ++ok;
      for (const auto& n : d->model.shells.nodes)
        for (std::uint32_t i : n) REQUIRE(i < d->model.nodes.size());
    } else {
      CHECK_FALSE(d.error().message.empty());
    }
  }
  CHECK(ok > 0);
}
