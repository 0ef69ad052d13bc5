// Nastran field forms and the block-parallel scan (issue 13, "Nastran large-field decks read at
// about 135 MB/s"): one generated mesh written in small, large (GRID* with '*' continuation
// lines, as meshio writes it) and free field reads to the same nodes and shells, bit for bit;
// decks long enough to be scanned in pieces read the same with and without threads, with the
// same warnings, errors (file:line:col) and card places, and write back byte for byte.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/io/deck_io.h"
#include "tests/io/nastran/nastran_test_util.h"
#include "tests/support/test_paths.h"

namespace {

using mw::io::Deck;
using mw::test::nastran::read_text;
using mw::test::nastran::row16;
using mw::test::nastran::row8;

enum class Form { kSmall, kLarge, kFree };

// Coordinates in mm that 8 columns hold exactly (quarters and eighths of small numbers), so
// all three forms carry the same doubles.
std::string coordinate(int i, double step) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", i * step);
  std::string s = buf;
  while (s.back() == '0') s.pop_back();  // "12.250" -> "12.25", "3.000" -> "3."
  return s;
}

// nx x ny quads on a wavy sheet, nodes numbered from 1, shells from 1, one PSHELL.
// `large_shells`: the shells in large field too (CQUAD4* and a '*' line with G3, G4).
std::string sheet_deck(Form form, int nx, int ny, bool large_shells = false) {
  std::string d = "$ sheet " + std::to_string(nx) + " x " + std::to_string(ny) + "\nBEGIN BULK\n";
  d.reserve(static_cast<std::size_t>(nx + 1) * static_cast<std::size_t>(ny + 1) * 110);
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const std::string id = std::to_string(1 + i + j * (nx + 1));
      const std::string x = coordinate(i, 0.5), y = coordinate(j, 0.25), z = coordinate((i + j) % 9, 0.125);
      switch (form) {
        case Form::kSmall:
          d += row8({"GRID", id, "", x, y, z});
          break;
        case Form::kLarge:
          d += "GRID*   " + std::string(16 - id.size(), ' ') + id + std::string(16, ' ') +
               std::string(16 - x.size(), ' ') + x + std::string(16 - y.size(), ' ') + y + "\n";
          d += row16("*", {z});
          break;
        case Form::kFree:
          d += "GRID," + id + ",," + x + "," + y + "," + z + "\n";
          break;
      }
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int n1 = 1 + i + j * (nx + 1);
      const std::string e = std::to_string(1 + i + j * nx), g1 = std::to_string(n1), g2 = std::to_string(n1 + 1),
                        g3 = std::to_string(n1 + nx + 2), g4 = std::to_string(n1 + nx + 1);
      if (form == Form::kFree)
        d += "CQUAD4," + e + ",1," + g1 + "," + g2 + "," + g3 + "," + g4 + "\n";
      else if (form == Form::kLarge && large_shells)
        d += row16("CQUAD4*", {e, "1", g1, g2}) + row16("*", {g3, g4});
      else
        d += row8({"CQUAD4", e, "1", g1, g2, g3, g4});
    }
  }
  d += form == Form::kFree ? "PSHELL,1,1,1.5\n" : row8({"PSHELL", "1", "1", "1.5"});
  d += "ENDDATA\n";
  return d;
}

void require_same_mesh(const Deck& a, const Deck& b) {
  REQUIRE(a.model.nodes.size() == b.model.nodes.size());
  REQUIRE(a.model.shells.size() == b.model.shells.size());
  CHECK(a.model.nodes.label == b.model.nodes.label);
  CHECK(a.model.nodes.x == b.model.nodes.x);  // exact: the same doubles
  CHECK(a.model.nodes.y == b.model.nodes.y);
  CHECK(a.model.nodes.z == b.model.nodes.z);
  CHECK(a.model.shells.label == b.model.shells.label);
  CHECK(a.model.shells.nodes == b.model.shells.nodes);
  CHECK(a.model.shells.type == b.model.shells.type);
  CHECK(a.model.shells.part == b.model.shells.part);
  REQUIRE(a.model.parts.size() == b.model.parts.size());
  for (std::size_t p = 0; p < a.model.parts.size(); ++p) {
    CHECK(a.model.parts[p].label == b.model.parts[p].label);
    CHECK(a.model.parts[p].thickness == b.model.parts[p].thickness);
  }
}

// Everything a read gives that the lossless writer and the messages use.
void require_same_read(const Deck& a, const Deck& b) {
  require_same_mesh(a, b);
  CHECK(a.source.node_cards.size() == b.source.node_cards.size());
  for (std::size_t i = 0; i < a.source.node_cards.size(); ++i)
    if (a.source.node_cards[i].packed != b.source.node_cards[i].packed) FAIL_CHECK("node card " << i);
  for (std::size_t i = 0; i < a.source.shell_cards.size(); ++i)
    if (a.source.shell_cards[i].packed != b.source.shell_cards[i].packed) FAIL_CHECK("shell card " << i);
  REQUIRE(a.warnings.size() == b.warnings.size());
  for (std::size_t i = 0; i < a.warnings.size(); ++i) {
    CHECK(a.warnings[i].file == b.warnings[i].file);
    CHECK(a.warnings[i].line == b.warnings[i].line);
    CHECK(a.warnings[i].column == b.warnings[i].column);
    CHECK(a.warnings[i].message == b.warnings[i].message);
  }
}

mw::io::ReadOptions serial() {
  mw::io::ReadOptions o;
  o.parallel = false;
  return o;
}

// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

}  // namespace

TEST_CASE("small, large and free field forms of one mesh read to the same nodes and shells") {
  // 240 x 240 quads, some 58 000 nodes: the large-field deck is about 7 MB.
  const int n = 240;
  const std::string small = sheet_deck(Form::kSmall, n, n), large = sheet_deck(Form::kLarge, n, n),
                    free = sheet_deck(Form::kFree, n, n), large_shells = sheet_deck(Form::kLarge, n, n, true);
  mw::Result<Deck> s = read_text(small, "small.bdf"), l = read_text(large, "large.bdf"),
                   f = read_text(free, "free.bdf"), ls = read_text(large_shells, "large_shells.bdf");
  REQUIRE_MESSAGE(s.ok(), s.error().to_string());
  REQUIRE_MESSAGE(l.ok(), l.error().to_string());
  REQUIRE_MESSAGE(f.ok(), f.error().to_string());
  REQUIRE_MESSAGE(ls.ok(), ls.error().to_string());
  CHECK(s->model.nodes.size() == static_cast<std::size_t>((n + 1) * (n + 1)));
  CHECK(s->model.shells.size() == static_cast<std::size_t>(n * n));
  CHECK(s->model.nodes.x[3] == 1.5);
  CHECK(s->model.nodes.z[5] == 0.625);
  CHECK(s->warnings.empty());
  require_same_mesh(*s, *l);
  require_same_mesh(*s, *f);
  require_same_mesh(*s, *ls);
}

TEST_CASE("large-field continuation: '*' lines, '*'-markers in field 10 and a blank line between") {
  std::string d = "BEGIN BULK\n";
  d += "GRID*                  1                             1.5            -2.5*G1\n";
  d += "*G1                 0.25\n";
  d += "GRID*                  2                             2.5            -2.5\n";
  d += "$ a comment inside the card\n";
  d += "*                   0.25\n";
  d += "GRID*                  3                             2.5            -1.5\n";
  d += "*                    .25\n";
  d += "GRID,4,,1.5,-1.5,0.25\n";
  d += "CQUAD4*               10               1               1               2\n";
  d += "*                      3               4\n";
  d += "PSHELL,1,1,2.\nENDDATA\n";
  mw::Result<Deck> r = read_text(d, "cont.bdf");
  REQUIRE_MESSAGE(r.ok(), r.error().to_string());
  REQUIRE(r->model.nodes.size() == 4);
  for (std::size_t i = 0; i < 4; ++i) CHECK(r->model.nodes.z[i] == 0.25);
  CHECK(r->model.nodes.x[0] == 1.5);
  CHECK(r->model.nodes.y[0] == -2.5);
  REQUIRE(r->model.shells.size() == 1);
  CHECK(r->model.shells.nodes[0] == std::array<std::uint32_t, 4>{0, 1, 2, 3});
  CHECK(r->model.parts[r->model.shells.part[0]].thickness == 2.0);
}

TEST_CASE("a deck scanned in pieces reads as on one thread: cards, warnings, includes, errors") {
  // About 14 MB of large field: three scan pieces of 4 MB or more. Oddities are spread over the
  // deck so that pieces start, stop and restart around them.
  const int n = 300;
  std::string deck = sheet_deck(Form::kLarge, n, n);
  const std::string out = mw::test::output_dir("nastran_forms").string();
  mw::test::nastran::spit(out + "/extra.bdf", row8({"GRID", "9000001", "", "1.", "2.", "3."}));
  mw::test::nastran::spit(out + "/extra2.bdf", row8({"GRID", "9000002", "", "1.", "2.", "4."}));
  // A continuation line right after an INCLUDE has no card: a warning at its line.
  const std::size_t third = deck.find("\nGRID*", deck.size() / 3) + 1;
  deck.insert(third, "INCLUDE 'extra.bdf'\n+       orphan continuation\n$ comment\n\n");
  const std::size_t half = deck.find("\nCQUAD4", deck.size() / 2) + 1;
  deck.insert(half, "INCLUDE 'extra2.bdf'\n+       another orphan\n");
  mw::test::nastran::spit(out + "/pieces.bdf", deck);

  mw::Result<Deck> par = mw::io::read_deck(out + "/pieces.bdf");
  mw::Result<Deck> one = mw::io::read_deck(out + "/pieces.bdf", std::nullopt, serial());
  REQUIRE_MESSAGE(par.ok(), par.error().to_string());
  REQUIRE_MESSAGE(one.ok(), one.error().to_string());
  require_same_read(*par, *one);
  CHECK(par->model.nodes.size() == static_cast<std::size_t>((n + 1) * (n + 1)) + 2);
  CHECK(par->source.files.size() == 3);
  REQUIRE(par->warnings.size() == 2);
  CHECK(par->warnings[0].line == line_of(deck, "+       orphan continuation"));
  CHECK(par->warnings[1].line == line_of(deck, "+       another orphan"));

  // Unchanged, the deck writes back byte for byte.
  mw::Result<mw::io::WriteReport> w = mw::io::write_deck(*par, out + "/copy/pieces.bdf", {.make_folders = true});
  REQUIRE_MESSAGE(w.ok(), w.error().to_string());
  CHECK(mw::test::nastran::slurp(out + "/copy/pieces.bdf") == deck);

  // A bad field far down the deck: the same file:line:col with and without threads.
  std::string bad = deck;
  const std::size_t at = bad.find("CQUAD4", bad.size() * 3 / 4);
  bad.replace(at + 16, 8, "    x1.5");
  const int bad_line = 1 + static_cast<int>(std::count(bad.begin(), bad.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  mw::Result<Deck> ep = read_text(bad, out + "/bad.bdf"), es = read_text(bad, out + "/bad.bdf", serial());
  REQUIRE_FALSE(ep.ok());
  REQUIRE_FALSE(es.ok());
  CHECK(ep.error().to_string() == es.error().to_string());
  CHECK(ep.error().line == bad_line);
  CHECK(ep.error().column == 17);
}

TEST_CASE("a plain deck scanned in pieces (the pool becomes the card list) reads as on one thread, lines included") {
  // About 14 MB of large field with nothing between the pieces: their cards are moved within
  // the pool and their lines offset, not copied; a late bad field and a late duplicate GRID
  // must name the same lines as the one-thread read.
  const int n = 300;
  const std::string deck = sheet_deck(Form::kLarge, n, n);
  const std::string out = mw::test::output_dir("nastran_forms_plain").string();
  mw::test::nastran::spit(out + "/plain.bdf", deck);
  mw::Result<Deck> par = mw::io::read_deck(out + "/plain.bdf");
  mw::Result<Deck> one = mw::io::read_deck(out + "/plain.bdf", std::nullopt, serial());
  REQUIRE_MESSAGE(par.ok(), par.error().to_string());
  REQUIRE_MESSAGE(one.ok(), one.error().to_string());
  require_same_read(*par, *one);
  mw::Result<mw::io::WriteReport> w = mw::io::write_deck(*par, out + "/copy/plain.bdf", {.make_folders = true});
  REQUIRE_MESSAGE(w.ok(), w.error().to_string());
  CHECK(mw::test::nastran::slurp(out + "/copy/plain.bdf") == deck);

  std::string bad = deck;
  const std::size_t at = bad.find("CQUAD4", bad.size() * 7 / 8);
  bad.replace(at + 16, 8, "    x1.5");
  const int bad_line = 1 + static_cast<int>(std::count(bad.begin(), bad.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  mw::Result<Deck> ep = read_text(bad, out + "/bad.bdf"), es = read_text(bad, out + "/bad.bdf", serial());
  REQUIRE_FALSE(ep.ok());
  REQUIRE_FALSE(es.ok());
  CHECK(ep.error().to_string() == es.error().to_string());
  CHECK(ep.error().line == bad_line);

  // The first GRID again just before ENDDATA: both places named, as on one thread.
  std::string twice = deck;
  const std::size_t g = twice.find("GRID*");
  const std::size_t g_end = twice.find("\nGRID*", g + 1) + 1;
  const std::size_t ins = twice.rfind("ENDDATA");
  twice.insert(ins, twice.substr(g, g_end - g));
  const int again_line = 1 + static_cast<int>(std::count(twice.begin(), twice.begin() + static_cast<std::ptrdiff_t>(ins), '\n'));
  mw::Result<Deck> dp = read_text(twice, out + "/twice.bdf"), ds = read_text(twice, out + "/twice.bdf", serial());
  REQUIRE_FALSE(dp.ok());
  REQUIRE_FALSE(ds.ok());
  CHECK(dp.error().to_string() == ds.error().to_string());
  CHECK(dp.error().line == again_line);
  CHECK(dp.error().message.find("defined twice") != std::string::npos);
}

TEST_CASE("corner thicknesses, offsets and mid-side grids of one shell late in a deck of many") {
  // 80 x 80 quads: four parse blocks of 2048 cards; only shell 5000 (a CQUAD8 with ZOFFS and
  // T1..T4) has the rare fields, which each block keeps rows of only once it meets them.
  std::string d = sheet_deck(Form::kSmall, 80, 80);
  const std::size_t at = d.find("CQUAD4  5000    ");
  REQUIRE(at != std::string::npos);
  const std::size_t eol = d.find('\n', at);
  std::string g = d.substr(at + 16, eol - at - 16);  // PID and G1..G4 as written
  g.resize(40, ' ');
  std::string continuation = row8({"+", "3", "4", "1.", "1.1", "1.2", "1.3", "", "0.5"});  // G7 G8 T1..T4 THETA ZOFFS
  continuation.pop_back();  // the replaced line keeps its own line end
  d.replace(at, eol - at, "CQUAD8  5000    " + g + "1       2       \n" + continuation);
  mw::Result<Deck> r = read_text(d, "rare.bdf");
  REQUIRE_MESSAGE(r.ok(), r.error().to_string());
  const mw::Shells& sh = r->model.shells;
  REQUIRE(sh.size() == 6400);
  REQUIRE(sh.thickness.size() == sh.size());
  REQUIRE(sh.offset.size() == sh.size());
  REQUIRE(sh.midside.size() == sh.size());
  const std::size_t e = 4999;
  CHECK(sh.label[e] == 5000);
  CHECK(sh.thickness[e] == std::array<double, 4>{1.0, 1.1, 1.2, 1.3});
  CHECK(sh.offset[e] == 0.5);
  CHECK(sh.midside[e] == std::array<std::uint32_t, 4>{0, 1, 2, 3});
  for (std::size_t k : {std::size_t{0}, std::size_t{2047}, std::size_t{4998}, std::size_t{5000}, std::size_t{6399}}) {
    CHECK(std::isnan(sh.thickness[k][0]));
    CHECK(std::isnan(sh.offset[k]));
    CHECK(sh.midside[k][0] == mw::kNoIndex);
  }
}
