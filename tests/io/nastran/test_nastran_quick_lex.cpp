// The Nastran reader's fast path (issue 13, "Nastran read speed"): GRID and shell cards lexed by
// quick_lex and parsed straight into the model's rows must give what the general lexer
// (lex_card, the reader before the fast path) gives, field by field: on generated decks in
// small, large and free field with continuation cards, comments inside and between cards,
// tabs, CR LF, INCLUDE, coordinate systems and GRDSET; and on malformed cards the same error
// (file, line, column, message).
#include <doctest/doctest.h>

#include <array>
#include <bit>
#include <filesystem>
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/deck_io.h"
#include "core/io/format_api.h"
#include "core/io/mapped_text.h"
#include "core/io/nastran/nastran_cards.h"
#include "core/io/nastran/nastran_parse.h"
#include "core/io/nastran/nastran_scan.h"
#include "tests/io/nastran/nastran_test_util.h"
#include "tests/support/test_paths.h"

namespace {

namespace nas = mw::io::nastran;
using mw::io::Deck;
using mw::test::nastran::read_text;
using mw::test::nastran::row16;
using mw::test::nastran::row8;

// Reads with the fast lexer off (the reference) for as long as it lives.
struct ReferenceLexer {
  ReferenceLexer() { nas::set_quick_lex(false); }
  ~ReferenceLexer() { nas::set_quick_lex(true); }
};

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

template <class A>
bool same_bits(const std::vector<A>& a, const std::vector<A>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if constexpr (std::is_same_v<A, double>) {
      if (!same_bits(a[i], b[i])) return false;
    } else {
      for (std::size_t k = 0; k < a[i].size(); ++k)
        if (!same_bits(a[i][k], b[i][k])) return false;
    }
  }
  return true;
}

// Everything a read gives: the model, the card places the writer uses, the coordinate
// systems and the warnings. Doubles bit for bit (NaN marks blanks).
void require_same_deck(const Deck& a, const Deck& b) {
  const mw::Model& m = a.model;
  const mw::Model& n = b.model;
  REQUIRE(m.nodes.size() == n.nodes.size());
  REQUIRE(m.shells.size() == n.shells.size());
  CHECK(m.nodes.label == n.nodes.label);
  CHECK(same_bits(m.nodes.x, n.nodes.x));
  CHECK(same_bits(m.nodes.y, n.nodes.y));
  CHECK(same_bits(m.nodes.z, n.nodes.z));
  CHECK(m.nodes.flags == n.nodes.flags);
  CHECK(m.shells.label == n.shells.label);
  CHECK(m.shells.nodes == n.shells.nodes);
  CHECK(m.shells.part == n.shells.part);
  CHECK(m.shells.type == n.shells.type);
  CHECK(m.shells.flags == n.shells.flags);
  CHECK(same_bits(m.shells.thickness, n.shells.thickness));
  CHECK(same_bits(m.shells.offset, n.shells.offset));
  CHECK(m.shells.midside == n.shells.midside);
  REQUIRE(m.parts.size() == n.parts.size());
  for (std::size_t p = 0; p < m.parts.size(); ++p) {
    CHECK(m.parts[p].label == n.parts[p].label);
    CHECK(m.parts[p].title == n.parts[p].title);
    CHECK(same_bits(m.parts[p].thickness, n.parts[p].thickness));
    CHECK(m.parts[p].section == n.parts[p].section);
    CHECK(m.parts[p].material == n.parts[p].material);
  }
  CHECK(m.others.label == n.others.label);
  CHECK(m.others.kind == n.others.kind);
  CHECK(m.others.node_begin == n.others.node_begin);
  CHECK(m.others.nodes == n.others.nodes);
  CHECK(m.materials.label == n.materials.label);
  CHECK(same_bits(m.materials.youngs_modulus, n.materials.youngs_modulus));
  CHECK(same_bits(m.materials.density, n.materials.density));
  REQUIRE(a.source.node_cards.size() == b.source.node_cards.size());
  REQUIRE(a.source.shell_cards.size() == b.source.shell_cards.size());
  for (std::size_t i = 0; i < a.source.node_cards.size(); ++i)
    if (a.source.node_cards[i].packed != b.source.node_cards[i].packed) FAIL_CHECK("node card " << i);
  for (std::size_t i = 0; i < a.source.shell_cards.size(); ++i)
    if (a.source.shell_cards[i].packed != b.source.shell_cards[i].packed) FAIL_CHECK("shell card " << i);
  CHECK(a.source.node_cs == b.source.node_cs);
  CHECK(a.source.coordinate_systems.size() == b.source.coordinate_systems.size());
  CHECK(a.source.files.size() == b.source.files.size());
  REQUIRE(a.warnings.size() == b.warnings.size());
  for (std::size_t i = 0; i < a.warnings.size(); ++i) {
    CHECK(a.warnings[i].file == b.warnings[i].file);
    CHECK(a.warnings[i].line == b.warnings[i].line);
    CHECK(a.warnings[i].column == b.warnings[i].column);
    CHECK(a.warnings[i].message == b.warnings[i].message);
  }
}

enum class Form { kSmall, kLarge, kFree };

std::string right16(const std::string& s) { return std::string(16 - std::min<std::size_t>(16, s.size()), ' ') + s; }

// A grid of nx x ny shells in one form, with oddities spread over it by index: comments and
// blank lines between cards and inside them, tabs, trailing '$' comments, lower-case names,
// signs and implicit exponents, text past column 80, CP in a local system, triangles,
// continuation cards with corner thicknesses and offsets, and a line end in CR LF.
std::string odd_deck(Form form, int nx, int ny) {
  std::string d = "$ odd deck\nBEGIN BULK\nCORD2R  7               1.      2.      3.      1.      2.      4.\n+       2.      2.      3.\n";
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const int id = 1 + i + j * (nx + 1);
      const std::string sid = std::to_string(id);
      const std::string x = std::to_string(i) + ".5", y = "-" + std::to_string(j) + ".25";
      std::string z = (id % 7 == 0) ? "1.5-1" : (id % 11 == 0) ? "+2.E+1" : "0.125";
      const std::string cp = id % 13 == 0 ? "7" : "";
      switch (id % 17) {
        case 1: d += "$ a comment between cards\n"; break;
        case 2: d += "\n"; break;
        default: break;
      }
      switch (form) {
        case Form::kSmall:
          if (id % 19 == 0)
            d += "GRID\t" + sid + "\t" + cp + "\t" + x + "\t" + y + "\t" + z + "\n";  // tabs
          else if (id % 23 == 0)
            d += "grid    " + sid + std::string(8 - sid.size(), ' ') + cp + std::string(8 - cp.size(), ' ') + x +
                 std::string(8 - x.size(), ' ') + y + std::string(8 - y.size(), ' ') + z + " $ lower case\n";
          else if (id % 29 == 0)
            d += row8({"GRID", sid, cp, x, y, z, "", "", "", "past 80 columns"});
          else if (id % 31 == 0) {
            std::string l = row8({"GRID", sid, cp, x, y, z});
            l.insert(l.size() - 1, "\r");
            d += l;
          } else
            d += row8({"GRID", sid, cp, x, y, z});
          break;
        case Form::kLarge:
          d += "GRID*   " + right16(sid) + right16(cp) + right16(x) + right16(y) + (id % 5 == 0 ? "*C" + sid : "") + "\n";
          if (id % 37 == 0) d += "$ a comment inside the card\n";
          d += (id % 5 == 0 ? "*C" + sid + std::string(6 - std::min<std::size_t>(6, sid.size() + 1), ' ') : std::string("*       ")) +
               right16(z) + "\n";
          break;
        case Form::kFree:
          d += (id % 23 == 0 ? "grid, " : "GRID,") + sid + "," + cp + ", " + x + " ," + y + "," + z +
               (id % 29 == 0 ? " $ comment\n" : "\n");
          break;
      }
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int n1 = 1 + i + j * (nx + 1), e = 1 + i + j * nx;
      const std::string se = std::to_string(e), pid = std::to_string(1 + e % 3), g1 = std::to_string(n1),
                        g2 = std::to_string(n1 + 1), g3 = std::to_string(n1 + nx + 2), g4 = std::to_string(n1 + nx + 1);
      const bool tria = e % 9 == 0;
      const bool thick = e % 7 == 0;  // a continuation with T1..T4 (and TFLAG, ZOFFS on some)
      if (e % 41 == 0) d += "$ comment between shells\n";
      switch (form) {
        case Form::kSmall:
          if (tria)
            d += row8({"CTRIA3", se, pid, g1, g2, g3, "", thick ? "0.1" : ""});
          else if (thick)
            d += row8({"CQUAD4", se, pid, g1, g2, g3, g4, "", "0.2", "+C" + se}) +
                 row8({"+C" + se, "", "", e % 2 ? "1" : "", "1.", "1.1", "1.2", "1.3"});
          else if (e % 43 == 0)
            d += "CQUAD4\t" + se + "\t" + pid + "\t" + g1 + "\t" + g2 + "\t" + g3 + "\t" + g4 + "\n";
          else
            d += row8({"CQUAD4", se, pid, g1, g2, g3, g4});
          break;
        case Form::kLarge:
          if (tria)
            d += row16("CTRIA3*", {se, pid, g1, g2}) + row16("*", {g3});
          else if (thick)
            d += row16("CQUAD4*", {se, pid, g1, g2}) + row16("*", {g3, g4, "", "0.2"}) +
                 (e % 47 == 0 ? "\n" : "") + row16("*", {"", "", e % 2 ? "1" : "", "1."}) +
                 row16("*", {"1.1", "1.2", "1.3"});
          else
            d += row16("CQUAD4*", {se, pid, g1, g2}) + row16("*", {g3, g4});
          break;
        case Form::kFree:
          if (tria)
            d += "CTRIA3," + se + "," + pid + "," + g1 + "," + g2 + "," + g3 + "\n";
          else if (thick)
            d += e % 2 ? "CQUAD4," + se + "," + pid + "," + g1 + "," + g2 + "," + g3 + "," + g4 + ",,0.2,+\n+,,,1,1.,1.1,1.2,1.3\n"
                       : "CQUAD4," + se + "," + pid + "," + g1 + "," + g2 + "," + g3 + "," + g4 + ",,0.2,,,,,,1.,1.1,1.2,1.3\n";
          else
            d += "CQUAD4," + se + "," + pid + "," + g1 + "," + g2 + "," + g3 + "," + g4 + "\n";
          break;
      }
    }
  }
  d += "INCLUDE 'quick_props.bdf'\n";
  d += "ENDDATA\n";
  return d;
}

const char* form_name(Form f) { return f == Form::kSmall ? "small" : f == Form::kLarge ? "large" : "free"; }

std::string props_file() {
  return "$HMNAME PROP  1\"skin\"\n" + row8({"PSHELL", "1", "1", "1.5"}) + row8({"PSHELL", "2", "1", "2."}) +
         "PSHELL,3,1,0.8\n" + row8({"MAT1", "1", "70000.", "", "0.33", "2.7-9"}) + row8({"GRDSET", "", ""});
}

}  // namespace

TEST_CASE("quick_lex gives lex_card's fields on every card it takes, in all three forms") {
  for (Form form : {Form::kSmall, Form::kLarge, Form::kFree}) {
    const std::string form_text = form_name(form);
    CAPTURE(form_text);
    std::vector<mw::io::SourceFile> files(1);
    files[0].path = "quick.bdf";
    files[0].text = odd_deck(form, 30, 20);
    std::vector<nas::CardSpan> cards;
    mw::Diagnostics warnings;
    mw::io::ReadOptions o;
    o.follow_includes = false;
    REQUIRE(nas::scan_deck(files, o, cards, warnings).ok());
    REQUIRE(cards.size() > 1000);
    std::size_t taken = 0;
    nas::LexedCard lexed;
    nas::QuickFields quick;
    for (const nas::CardSpan& c : cards) {
      const std::string_view text = files[0].view();
      nas::lex_card(text, c.begin, c.end(), lexed);
      if (!nas::quick_lex(text, c.begin, c.end(), quick)) continue;
      ++taken;
      CAPTURE(c.line);
      REQUIRE(quick.count == lexed.fields.size());
      for (std::size_t k = 0; k < quick.count + 2; ++k)
        if (quick.field(k) != lexed.field(k)) FAIL_CHECK("line " << c.line << " field " << k);
    }
    // Most cards are plain; those with tabs, '$' or a line inside the card go to lex_card.
    CHECK(taken * 10 > cards.size() * 8);
    CHECK(taken < cards.size());
  }
}

TEST_CASE("the fast path reads generated decks as the general lexer does, field by field") {
  const std::string dir = mw::test::output_dir("nastran_quick_lex").string();
  mw::test::nastran::spit(dir + "/quick_props.bdf", props_file());
  for (Form form : {Form::kSmall, Form::kLarge, Form::kFree}) {
    const std::string form_text = form_name(form);
    CAPTURE(form_text);
    // 60 x 50 shells: some 6000 cards, three parse blocks.
    const std::string deck = odd_deck(form, 60, 50);
    const std::string path = dir + "/quick_" + form_name(form) + ".bdf";
    mw::test::nastran::spit(path, deck);
    mw::io::ReadOptions serial;
    serial.parallel = false;
    mw::Result<Deck> fast = mw::io::read_deck(path), fast1 = mw::io::read_deck(path, std::nullopt, serial);
    REQUIRE_MESSAGE(fast.ok(), fast.error().to_string());
    REQUIRE_MESSAGE(fast1.ok(), fast1.error().to_string());
    mw::Result<Deck> ref = mw::Error{};
    {
      ReferenceLexer reference;
      ref = mw::io::read_deck(path);
    }
    REQUIRE_MESSAGE(ref.ok(), ref.error().to_string());
    CHECK(fast->model.nodes.size() == 61u * 51u);
    CHECK(fast->model.shells.size() == 3000u);
    CHECK(!fast->source.node_cs.empty());  // grids in CORD2R 7
    CHECK(!fast->model.shells.thickness.empty());
    CHECK(fast->model.parts[0].title == "skin");
    require_same_deck(*fast, *ref);
    require_same_deck(*fast1, *ref);
  }
}

TEST_CASE("malformed GRID and shell cards give the general lexer's error: file, line, column, what") {
  struct Bad {
    const char* what;
    std::string card;       // replaces the card of GRID 40 or CQUAD4 40
    bool shell;
    const char* message;    // part of the expected message
  };
  const std::vector<Bad> bad = {
      {"letters in X1", row8({"GRID", "40", "", "x1.5", "2.", "3."}), false, "X1 (field 4)"},
      {"out of range", row8({"GRID", "40", "", "1.e400", "2.", "3."}), false, "out of range"},
      {"negative CP", row8({"GRID", "40", "-1", "1.", "2.", "3."}), false, "CP (field 3) must not be negative"},
      {"blank ID", row8({"GRID", "", "", "1.", "2.", "3."}), false, "ID (field 2) is blank"},
      {"large continuation", row16("GRID*", {"40", "", "1.", "2."}) + row16("*", {"abc"}), false, "X3 (field 6)"},
      {"free field", "GRID,40,,1.,2.,3..\n", false, "X3 (field 6)"},
      {"G4 blank", row8({"CQUAD4", "40", "1", "1", "2", "3"}), true, "G4 (field 7) is blank"},
      {"PID negative", row8({"CQUAD4", "40", "-1", "1", "2", "3", "4"}), true, "PID (field 3) must be a positive"},
      {"EID zero", row8({"CQUAD4", "0", "1", "1", "2", "3", "4"}), true, "EID (field 2) must be a positive"},
      {"T1 bad", row8({"CQUAD4", "40", "1", "1", "2", "3", "4", "", "", "+"}) + row8({"+", "", "", "", "1..2"}), true,
       "T1 (field 5 of continuation 1)"},
      {"free continuation", "CQUAD4,40,1,1,2,3,4,,,+\n+,,,,x\n", true, "T1 (field 5 of continuation 1)"},
      {"undefined grid", row8({"CQUAD4", "40", "1", "1", "2", "3", "999999"}), true, "999999"},
      {"duplicate grid", row8({"GRID", "41", "", "1.", "2.", "3."}), false, "GRID 41 is defined twice"},
      {"duplicate shell", row8({"CQUAD4", "41", "1", "1", "2", "3", "4"}), true, "element 41 is defined twice"},
  };
  for (const Bad& b : bad) {
    const std::string what = b.what;
    CAPTURE(what);
    std::string deck = "BEGIN BULK\n";
    for (int i = 1; i <= 3000; ++i) {
      const std::string id = std::to_string(i);
      deck += (!b.shell && i == 40) ? b.card : row8({"GRID", id, "", id + ".", "1.", "0."});
    }
    for (int i = 1; i <= 2500; ++i) {
      const std::string id = std::to_string(i);
      deck += (b.shell && i == 40) ? b.card : row8({"CQUAD4", id, "1", id, std::to_string(i + 1), std::to_string(i + 2), std::to_string(i + 3)});
    }
    deck += row8({"PSHELL", "1", "1", "1."}) + "ENDDATA\n";
    mw::Result<Deck> fast = read_text(deck, "bad.bdf");
    mw::Result<Deck> ref = mw::Error{};
    {
      ReferenceLexer reference;
      ref = read_text(deck, "bad.bdf");
    }
    REQUIRE_FALSE(fast.ok());
    REQUIRE_FALSE(ref.ok());
    CHECK(fast.error().to_string() == ref.error().to_string());
    CHECK(fast.error().file == "bad.bdf");
    CHECK(fast.error().line > 1);
    const std::string error = fast.error().to_string();
    CAPTURE(error);
    CHECK(fast.error().message.find(b.message) != std::string::npos);
  }
}

TEST_CASE("shell corners whose labels do not fit 32 bits read as any others, and name themselves when undefined") {
  // The reader keeps corner labels in the model's 32-bit node rows until the GRIDs are known;
  // labels of 0xFFFFFFFF and more go through the block's own list.
  const std::vector<long long> wide = {4294967294LL, 4294967295LL, 4294967296LL, 99999999999LL};
  std::string deck = "BEGIN BULK\n";
  for (int i = 1; i <= 3000; ++i)
    deck += "GRID," + std::to_string(i) + ",," + std::to_string(i) + ".,1.,0.\n";
  for (long long w : wide) deck += "GRID," + std::to_string(w) + ",,1.,2.,3.\n";
  std::vector<std::array<long long, 4>> expect;
  for (int i = 1; i <= 2500; ++i) {
    std::array<long long, 4> c = {i, i + 1, i + 2, i + 3};
    if (i % 700 == 5) c[i % 4] = wide[static_cast<std::size_t>(i) % wide.size()];  // in several blocks
    if (i == 1999) c = {wide[0], wide[1], wide[2], wide[3]};
    expect.push_back(c);
    deck += "CQUAD4," + std::to_string(i) + ",1," + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," +
            std::to_string(c[2]) + "," + std::to_string(c[3]) + "\n";
  }
  deck += "CTRIA3,2501,1,3,4294967296,99999999999\n";
  expect.push_back({3, 4294967296LL, 99999999999LL, 99999999999LL});
  const std::string tail = "PSHELL,1,1,1.\nENDDATA\n";
  for (bool parallel : {false, true}) {
    CAPTURE(parallel);
    mw::io::ReadOptions o;
    o.parallel = parallel;
    mw::Result<Deck> d = read_text(deck + tail, "wide.bdf", o);
    REQUIRE_MESSAGE(d.ok(), d.error().to_string());
    const mw::Model& m = d->model;
    REQUIRE(m.shells.size() == expect.size());
    for (std::size_t e = 0; e < expect.size(); ++e)
      for (std::size_t j = 0; j < 4; ++j) {
        REQUIRE(m.shells.nodes[e][j] < m.nodes.size());
        CHECK(m.nodes.label[m.shells.nodes[e][j]] == expect[e][j]);
      }
    CHECK(m.shells.type.back() == mw::ShellType::kTria3);
  }
  // An undefined wide grid: the first such shell, all of its missing labels, as the
  // general lexer's read says.
  const std::string bad = deck + "CQUAD4,2502,1,1,12345678901,3,4294967297\nCQUAD4,2503,1,1,2,3,55555555555\n" + tail;
  mw::Result<Deck> fast = read_text(bad, "wide.bdf");
  mw::Result<Deck> ref = mw::Error{};
  {
    ReferenceLexer reference;
    ref = read_text(bad, "wide.bdf");
  }
  REQUIRE_FALSE(fast.ok());
  REQUIRE_FALSE(ref.ok());
  CHECK(fast.error().to_string() == ref.error().to_string());
  CHECK(fast.error().message.find("element 2502 names GRIDs that are not defined: 12345678901, 4294967297") !=
        std::string::npos);
}

TEST_CASE("a deck read from a file mapping reads and writes back as one read into memory") {
  // read_deck maps main files of ReadOptions::nastran_map_min_bytes and more; here a small deck is mapped
  // directly, with its include and comments, to compare the two paths.
  const std::string dir = mw::test::output_dir("nastran_quick_mapped").string();
  mw::test::nastran::spit(dir + "/quick_props.bdf", props_file());
  const std::string deck = odd_deck(Form::kLarge, 40, 30);
  mw::test::nastran::spit(dir + "/mapped.bdf", deck);
  mw::Result<std::shared_ptr<mw::io::MappedText>> m = mw::io::MappedText::open(dir + "/mapped.bdf");
  REQUIRE(m.ok());
  mw::Result<Deck> mapped = nas::read_mapped(dir + "/mapped.bdf", *m, {});
  mw::Result<Deck> owned = read_text(deck, dir + "/mapped.bdf");
  REQUIRE_MESSAGE(mapped.ok(), mapped.error().to_string());
  REQUIRE_MESSAGE(owned.ok(), owned.error().to_string());
  CHECK(mapped->source.files[0].text.empty());
  CHECK(mapped->source.files[0].mapping != nullptr);
  require_same_deck(*mapped, *owned);
  mw::Result<mw::io::WriteReport> w = mw::io::write_deck(*mapped, dir + "/copy/mapped.bdf", {.make_folders = true});
  REQUIRE_MESSAGE(w.ok(), w.error().to_string());
  CHECK(mw::test::nastran::slurp(dir + "/copy/mapped.bdf") == deck);
}

TEST_CASE("the real Nastran decks read the same with and without the fast path") {
  // Every deck of ../shared/models/nastran (HyperMesh, Femap, Patran and pyNastran output:
  // tabs, continuations, free field, includes, CQUAD8/CTRIA6, coordinate systems).
  std::size_t decks = 0;
  for (const auto& entry : std::filesystem::directory_iterator(mw::test::model_path("nastran"))) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".bdf" && ext != ".dat" && ext != ".nas" && ext != ".blk") continue;
    const std::string name = entry.path().filename().string();
    CAPTURE(name);
    mw::Result<Deck> fast = mw::io::read_deck(entry.path());
    mw::Result<Deck> ref = mw::Error{};
    {
      ReferenceLexer reference;
      ref = mw::io::read_deck(entry.path());
    }
    REQUIRE(fast.ok() == ref.ok());
    if (!fast.ok()) {
      CHECK(fast.error().to_string() == ref.error().to_string());
      continue;
    }
    require_same_deck(*fast, *ref);
    ++decks;
  }
  CHECK(decks >= 10);
}
