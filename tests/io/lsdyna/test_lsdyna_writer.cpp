// The lossless LS-DYNA writer and the exporter on small decks: each card layout rewritten
// in place, new blocks, includes, line endings.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/io/format_api.h"
#include "tests/io/lsdyna/lsdyna_test_util.h"

using namespace mw;
namespace fs = std::filesystem;
using mw::test::lsdyna::lines_of;
using mw::test::lsdyna::read_text;
using mw::test::lsdyna::slurp;
using mw::test::lsdyna::write_text;

namespace {

const std::string kDeck =
    "*KEYWORD\n"
    "*NODE\n"
    "       1             0.0             0.0             0.0       0       0\n"
    "2,1.0,0.0,0.0\n"
    "       3             1.0             1.0             0.0\n"
    "       4             0.0             1.0             0.0       0       0\n"
    "*ELEMENT_SHELL\n"
    "      10       1       1       2       3       4       0       0       0       0\n"
    "      11       1       1       2       3       0\n"
    "*PART\nplate\n         1\n"
    "*END\n";

// Writes `d` into a fresh folder and returns the main file's new text.
std::string write_back(const io::Deck& d, const std::string& test, io::WriteReport* report = nullptr) {
  const fs::path out = mw::test::output_dir("lsdyna_w_" + test) / "out.k";
  auto w = io::write_deck(d, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  if (report != nullptr) *report = *w;
  return slurp(out);
}

}  // namespace

TEST_CASE("with no edits the LS-DYNA writer proposes no edits at all") {
  auto d = read_text("w_none", kDeck);
  REQUIRE(d.ok());
  std::vector<std::vector<io::TextEdit>> per_file(d->source.files.size());
  io::WriteReport report;
  REQUIRE(io::lsdyna::collect_edits(*d, per_file, report).ok());
  CHECK(per_file[0].empty());
  CHECK(write_back(*d, "none") == kDeck);
}

TEST_CASE("a moved node's fixed card keeps its label, tc and rc text; only changed fields change") {
  auto d = read_text("w_fixed", kDeck);
  REQUIRE(d.ok());
  d->model.nodes.x[0] = 2.5;
  d->model.nodes.z[3] = -123.456789;
  io::WriteReport rep;
  const auto l = lines_of(write_back(*d, "fixed", &rep));
  CHECK(rep.nodes_rewritten == 2);
  CHECK(l[2] == "       1             2.5             0.0             0.0       0       0");
  CHECK(l[5] == "       4             0.0             1.0     -123.456789       0       0");
  CHECK(l[4] == "       3             1.0             1.0             0.0");
}

TEST_CASE("a moved node's free-format card stays free format with exact values") {
  auto d = read_text("w_free", kDeck);
  REQUIRE(d.ok());
  d->model.nodes.y[1] = 0.1 + 0.2;  // needs 17 digits
  const std::string text = write_back(*d, "free");
  CHECK(lines_of(text)[3] == "2,1.0,.30000000000000004,0.0");
  auto r = read_text("w_free_back", text);
  REQUIRE(r.ok());
  CHECK(r->model.nodes.y[1] == 0.1 + 0.2);
}

TEST_CASE("long-format cards are rewritten in 20-column fields") {
  const std::string deck = "*KEYWORD LONG=Y\n*NODE\n"
                           "                   1                 0.0                 0.0                 0.0\n*END\n";
  auto d = read_text("w_long", deck);
  REQUIRE(d.ok());
  d->model.nodes.x[0] = 1.0 / 3.0;
  const auto l = lines_of(write_back(*d, "long"));
  CHECK(l[2] == "                   1   .3333333333333333                 0.0                 0.0");
}

TEST_CASE("CRLF decks keep CRLF on rewritten cards and new blocks") {
  std::string crlf;
  for (char c : kDeck) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  auto d = read_text("w_crlf", crlf);
  REQUIRE(d.ok());
  d->model.nodes.x[2] = 7.0;
  const std::uint32_t n = d->model.nodes.add(kNoLabel, 5.0, 5.0, 5.0);
  (void)n;
  const std::string out = write_back(*d, "crlf");
  CHECK(out.find("       3              7.             1.0             0.0\r\n") != std::string::npos);
  std::size_t lf = 0, cr = 0;
  for (char c : out) {
    lf += c == '\n';
    cr += c == '\r';
  }
  CHECK(lf == cr);
  CHECK(out.find("*NODE\r\n$#") != std::string::npos);
}

TEST_CASE("a shell with new connectivity is rewritten in its layout; n4 = 0 triangles stay so") {
  auto d = read_text("w_shell", kDeck);
  REQUIRE(d.ok());
  Model& m = d->model;
  m.shells.nodes[0] = {3, 2, 1, 0};
  m.shells.nodes[1] = {3, 1, 2, 2};  // still a triangle
  io::WriteReport rep;
  const auto l = lines_of(write_back(*d, "shell", &rep));
  CHECK(rep.shells_rewritten == 2);
  CHECK(l[7] == "      10       1       4       3       2       1       0       0       0       0");
  CHECK(l[8] == "      11       1       4       2       3       0");
}

TEST_CASE("a label too wide for its column makes that card free format") {
  auto d = read_text("w_wide", kDeck);
  REQUIRE(d.ok());
  d->model.nodes.label[0] = 1234567890;
  d->model.nodes.x[0] = 0.5;
  const std::string out = write_back(*d, "wide");
  CHECK(lines_of(out)[2] == "1234567890,.5,0.0,0.0,0,0");
  // Shells that use the node follow its new label.
  CHECK(lines_of(out)[7].find("1234567890") != std::string::npos);
  auto r = read_text("w_wide_back", out);
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
  CHECK(r->model.nodes.label[0] == 1234567890);
  CHECK(r->model.nodes.x[0] == 0.5);
}

TEST_CASE("a parameter reference in a moved node's field gives way to the number") {
  const std::string deck = "*KEYWORD\n*PARAMETER\nR px      2.0\n*NODE\n"
                           "       1             &px             0.0             0.0\n"
                           "       2             &px             1.0             0.0\n*END\n";
  auto d = read_text("w_param", deck);
  REQUIRE(d.ok());
  CHECK(d->model.nodes.x[0] == 2.0);
  d->model.nodes.x[1] = 3.0;
  const auto l = lines_of(write_back(*d, "param"));
  CHECK(l[4] == "       1             &px             0.0             0.0");
  CHECK(l[5] == "       2              3.             1.0             0.0");
}

TEST_CASE("new nodes and shells go into new blocks before *END, or at the end without one") {
  for (const bool with_end : {true, false}) {
    CAPTURE(with_end);
    std::string deck = kDeck;
    if (!with_end) deck.resize(deck.size() - 5);  // drop "*END\n"
    deck.pop_back();                               // and the last line break, too
    auto d = read_text(with_end ? "w_new_end" : "w_new_noend", deck);
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    Model& m = d->model;
    const std::uint32_t a = m.nodes.add(kNoLabel, 2.0, 0.0, 0.0);
    const std::uint32_t b = m.nodes.add(50, 2.0, 1.0, 0.0);
    m.shells.add(kNoLabel, m.shells.part[0], {1, a, b, 2}, ShellType::kQuad4);
    const std::string out = write_back(*d, with_end ? "new_end" : "new_noend");
    auto r = read_text(with_end ? "w_new_end_back" : "w_new_noend_back", out);
    REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
    REQUIRE(r->model.nodes.size() == 6);
    CHECK(r->model.nodes.label[4] == 51);  // above the maximum label (50)
    CHECK(r->model.nodes.label[5] == 50);
    REQUIRE(r->model.shells.size() == 3);
    CHECK(r->model.shells.label[2] == 12);
    CHECK(r->model.shells.nodes[2] == std::array<std::uint32_t, 4>{1, 4, 5, 2});
    if (with_end) CHECK(out.substr(out.size() - 4) == "*END");
  }
}

TEST_CASE("new shells with their own thickness get an _THICKNESS block; long decks get long cards") {
  const std::string deck = "*KEYWORD LONG=Y\n*NODE\n"
                           "                   1                 0.0                 0.0                 0.0\n"
                           "                   2                 1.0                 0.0                 0.0\n"
                           "                   3                 1.0                 1.0                 0.0\n*END\n";
  auto d = read_text("w_new_long", deck);
  REQUIRE(d.ok());
  Model& m = d->model;
  Part p;
  p.label = 3;
  m.parts.push_back(p);
  m.shells.add(77, 0, {0, 1, 2, 2}, ShellType::kTria3);
  m.shells.thickness.push_back({1.5, 1.5, 1.5, std::nan("")});
  const std::string out = write_back(*d, "new_long");
  CHECK(out.find("*ELEMENT_SHELL_THICKNESS\n") != std::string::npos);
  auto r = read_text("w_new_long_back", out);
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
  REQUIRE(r->model.shells.size() == 1);
  CHECK(r->model.shells.label[0] == 77);
  CHECK(r->model.shells.is_triangle(0));
  CHECK(r->model.shells.thickness[0][0] == 1.5);
  CHECK(std::isnan(r->model.shells.thickness[0][3]));
}

TEST_CASE("a moved node in an include file changes only that file") {
  const fs::path dir = mw::test::output_dir("lsdyna_w_include");
  write_text(dir / "in" / "main.k", "*KEYWORD\n*INCLUDE\nparts/mesh.k\n*END\n");
  write_text(dir / "in" / "parts" / "mesh.k", kDeck);
  auto d = io::read_deck(dir / "in" / "main.k");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  REQUIRE(d->source.files.size() == 2);
  d->model.nodes.y[0] = 4.0;
  auto w = io::write_deck(*d, dir / "out" / "main.k");
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(slurp(dir / "out" / "main.k") == d->source.files[0].view());
  const auto l = lines_of(slurp(dir / "out" / "parts" / "mesh.k"));
  CHECK(l[2] == "       1             0.0              4.             0.0       0       0");
  auto r = io::read_deck(dir / "out" / "main.k");
  REQUIRE(r.ok());
  CHECK(r->model.nodes.y[0] == 4.0);
}

TEST_CASE("deleting shells of a multi-card block removes all their cards") {
  const std::string deck = "*KEYWORD\n*NODE\n1,0,0,0\n2,1,0,0\n3,1,1,0\n"
                           "*ELEMENT_SHELL_THICKNESS_OFFSET\n1,1,1,2,3\n1,1,1,1\n0.5\n2,1,3,2,1\n2,2,2,2\n$ c\n0.25\n*END\n";
  auto d = read_text("w_delete", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  d->model.shells.flags[1] |= kShellDeleted;
  const std::string out = write_back(*d, "delete");
  CHECK(out == "*KEYWORD\n*NODE\n1,0,0,0\n2,1,0,0\n3,1,1,0\n*ELEMENT_SHELL_THICKNESS_OFFSET\n1,1,1,2,3\n1,1,1,1\n0.5\n*END\n");
}

TEST_CASE("export_text writes long cards for wide labels, _THICKNESS when shells have it, and warns") {
  Model m;
  m.nodes.add(1, 0, 0, 0);
  m.nodes.add(2, 1, 0, 0);
  m.nodes.add(123456789012, 1, 1, 0);
  m.nodes.add(kNoLabel, 0, 1, 0);
  Part a;
  a.label = 7;
  a.title = "skin";
  a.thickness = 1.2345678901;
  m.parts.push_back(a);
  Part b;
  b.label = 8;
  m.parts.push_back(b);
  m.shells.add(1, 0, {0, 1, 2, 3}, ShellType::kQuad4);
  m.shells.add(2, 1, {0, 1, 2, 2}, ShellType::kTria3);
  m.shells.add(3, 1, {0, 2, 3, 3}, ShellType::kTria3);
  m.shells.flags[2] |= kShellDeleted;
  m.shells.thickness.assign(3, {std::nan(""), std::nan(""), std::nan(""), std::nan("")});
  m.shells.thickness[1] = {0.5, 0.5, 0.5, 0.5};
  const std::uint32_t s[1] = {0};
  m.others.add(5, m.others.kind_index("ELEMENT_MASS"), kNoIndex, s);
  io::WriteReport rep;
  auto text = io::lsdyna::export_text(m, {.title = "unit", .trailer = {}}, rep);
  REQUIRE(text.ok());
  CHECK(text->find("*NODE +\n") != std::string::npos);
  CHECK(text->find("*ELEMENT_SHELL_THICKNESS +\n") != std::string::npos);
  CHECK(rep.warnings.size() == 3);  // part 8 without thickness; one other element; no material named
  auto r = read_text("w_export", *text);
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
  const Model& rm = r->model;
  REQUIRE(rm.nodes.size() == 4);
  CHECK(rm.nodes.label[2] == 123456789012);
  CHECK(rm.nodes.label[3] == 123456789013);
  REQUIRE(rm.shells.size() == 2);
  CHECK(rm.shells.is_triangle(1));
  CHECK(rm.shells.thickness[1][0] == 0.5);
  CHECK(std::isnan(rm.shells.thickness[0][0]));
  REQUIRE(rm.parts.size() == 2);
  CHECK(rm.parts[0].title == "skin");
  CHECK(rm.parts[0].thickness == 1.2345678901);
  CHECK(std::isnan(rm.parts[1].thickness));
}
