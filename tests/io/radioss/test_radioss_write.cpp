// Lossless write-back and export of Radioss decks, on small decks written in the tests.
#include <doctest/doctest.h>

#include <cmath>

#include "core/io/format_api.h"
#include "tests/io/radioss/radioss_test_support.h"
#include "tests/support/tolerances.h"

using namespace mw;
using namespace mw::test::rad;

namespace {

std::string small_deck() {
  return "#RADIOSS STARTER\n/BEGIN\nsmall\n      2022         0\n" + real20("Mg") + real20("mm") +
         real20("s") + "\n" + real20("Mg") + real20("mm") + real20("s") + "\n/NODE\n" +
         node(1, "0", "0", "0") + "\n" + node(2, "1", "0", "0") + "\n" + node(3, "1", "1", "0") + "\n" +
         node(4, "0", "1", "0") + "\n/PART/7\nplate\n" + ints({3, 9}) + "\n/SHELL/7\n" +
         ints({10, 1, 2, 3, 4, 0}) + real20("45") + real20("0") + "   trailing\n/SH3N/7\n" +
         ints({20, 1, 2, 3}) + "\n/END\n";
}

// Reads `text` from a file in a fresh folder, applies `edit`, writes it with write_deck and
// returns the written main file.
template <class F>
std::string edit_and_write(const std::string& name, const std::string& text, F&& edit,
                           io::WriteReport* report = nullptr) {
  const auto dir = mw::test::output_dir(name);
  write_text(dir / "in" / "deck_0000.rad", text);
  Result<io::Deck> d = io::read_deck(dir / "in" / "deck_0000.rad");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  edit(*d);
  Result<io::WriteReport> w = io::write_deck(*d, dir / "out" / "deck_0000.rad");
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  if (report) *report = *w;
  return slurp(dir / "out" / "deck_0000.rad");
}

// Lines of `b` that differ from `a` (same line count expected).
std::vector<std::size_t> changed_lines(const std::string& a, const std::string& b) {
  const auto la = lines_of(a), lb = lines_of(b);
  REQUIRE(la.size() == lb.size());
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < la.size(); ++i)
    if (la[i] != lb[i]) out.push_back(i);
  return out;
}

}  // namespace

TEST_CASE("an unedited deck gives no edits and is written back byte for byte") {
  Result<io::Deck> d = read_text(small_deck());
  REQUIRE(d.ok());
  std::vector<std::vector<io::TextEdit>> per_file(d->source.files.size());
  io::WriteReport report;
  REQUIRE(io::radioss::collect_edits(*d, per_file, report).ok());
  for (const auto& f : per_file) CHECK(f.empty());
  const std::string out = edit_and_write("radioss_write_unedited", small_deck(), [](io::Deck&) {});
  CHECK(out == small_deck());
}

TEST_CASE("a moved node rewrites only its line, in 20-column fields, id as written") {
  io::WriteReport report;
  const std::string out = edit_and_write(
      "radioss_write_move", small_deck(),
      [](io::Deck& d) {
        d.model.nodes.x[2] = 1.25;
        d.model.nodes.z[2] = -1e-7;
      },
      &report);
  const auto changed = changed_lines(small_deck(), out);
  REQUIRE(changed.size() == 1);
  CHECK(lines_of(out)[changed[0]] == ints({3}) + real20("1.25") + real20("1.") + real20("-1.e-7") + "\n");
  CHECK(report.nodes_rewritten == 1);
  Result<io::Deck> back = read_text(out);
  REQUIRE(back.ok());
  CHECK(back->model.nodes.x[2] == 1.25);
  CHECK(back->model.nodes.z[2] == -1e-7);
}

TEST_CASE("a node of a /NODE/unit_ID block is written back in the block's unit") {
  const std::string deck = "/BEGIN\nu\n      2022         0\n" + real20("Mg") + real20("mm") + real20("s") +
                           "\n" + real20("Mg") + real20("mm") + real20("s") + "\n/UNIT/4\nm\n" +
                           real20("Mg") + real20("m") + real20("s") + "\n/NODE/4\n" + node(1, "1", "2", "3") +
                           "\n/END\n";
  const std::string out = edit_and_write("radioss_write_unit", deck, [](io::Deck& d) {
    CHECK(d.model.nodes.x[0] == doctest::Approx(1000.0));
    d.model.nodes.x[0] = 1500.0;
  });
  const auto changed = changed_lines(deck, out);
  REQUIRE(changed.size() == 1);
  CHECK(lines_of(out)[changed[0]] == ints({1}) + real20("1.5") + real20("2.") + real20("3.") + "\n");
}

TEST_CASE("a deleted shell loses exactly its line") {
  io::WriteReport report;
  const std::string out = edit_and_write(
      "radioss_write_delete", small_deck(), [](io::Deck& d) { d.model.shells.flags[1] |= kShellDeleted; },
      &report);
  std::string expected = small_deck();
  const std::string tria_line = ints({20, 1, 2, 3}) + "\n";
  expected.erase(expected.find(tria_line), tria_line.size());
  CHECK(out == expected);
  CHECK(report.shells_deleted == 1);
}

TEST_CASE("changed connectivity rewrites the node fields and keeps the rest of the card") {
  const std::string out = edit_and_write("radioss_write_connect", small_deck(), [](io::Deck& d) {
    d.model.shells.nodes[0] = {3, 2, 1, 0};  // reversed orientation
  });
  const auto changed = changed_lines(small_deck(), out);
  REQUIRE(changed.size() == 1);
  CHECK(lines_of(out)[changed[0]] ==
        ints({10, 4, 3, 2, 1, 0}) + real20("45") + real20("0") + "   trailing\n");
}

TEST_CASE("a relabelled node rewrites its card and the shells that name it") {
  const std::string out = edit_and_write("radioss_write_relabel", small_deck(),
                                         [](io::Deck& d) { d.model.nodes.label[2] = 300; });
  const auto changed = changed_lines(small_deck(), out);
  REQUIRE(changed.size() == 3);  // node 3, quad 10, triangle 20
  CHECK(lines_of(out)[changed[0]] == ints({300}) + real20("1.") + real20("1.") + real20("0.") + "\n");
  CHECK(lines_of(out)[changed[1]] ==
        ints({10, 1, 2, 300, 4, 0}) + real20("45") + real20("0") + "   trailing\n");
  CHECK(lines_of(out)[changed[2]] == ints({20, 1, 2, 300}) + "\n");
}

TEST_CASE("a node relabelled onto another node's label is refused") {
  Result<io::Deck> d = read_text(small_deck());
  REQUIRE(d.ok());
  d->model.nodes.label[1] = 1;
  std::vector<std::vector<io::TextEdit>> per_file(1);
  io::WriteReport report;
  Status st = io::radioss::collect_edits(*d, per_file, report);
  REQUIRE_FALSE(st.ok());
  CHECK(st.error().code == ErrorCode::kDuplicate);
}

TEST_CASE("new nodes and shells go into new blocks before /END with labels above the maximum") {
  io::WriteReport report;
  const std::string out = edit_and_write(
      "radioss_write_add", small_deck(),
      [](io::Deck& d) {
        Model& m = d.model;
        const std::uint32_t a = m.nodes.add(kNoLabel, 2, 0, 0);
        const std::uint32_t b = m.nodes.add(kNoLabel, 2, 1, 0.5);
        const std::uint32_t c = m.nodes.add(100, 3, 1, 0);
        d.source.node_cards.resize(m.nodes.size());
        m.shells.add(kNoLabel, 0, {1, a, b, 2}, ShellType::kQuad4);
        m.shells.add(kNoLabel, 0, {a, c, b, b}, ShellType::kTria3);
        d.source.shell_cards.resize(m.shells.size());
      },
      &report);
  CHECK(report.nodes_added == 3);
  CHECK(report.shells_added == 2);
  const std::string head = small_deck().substr(0, small_deck().size() - 5);  // all before "/END\n"
  REQUIRE(out.substr(0, head.size()) == head);
  // Node 100 is labelled by the user, so the unlabelled ones are numbered above it.
  CHECK(out.substr(head.size()) == "/NODE\n" + node(101, "2.", "0.", "0.") + "\n" +
                                       node(102, "2.", "1.", ".5") + "\n" + node(100, "3.", "1.", "0.") +
                                       "\n/SHELL/7\n" + ints({21, 2, 101, 102, 3}) + "\n/SH3N/7\n" +
                                       ints({22, 101, 100, 102}) + "\n/END\n");
  Result<io::Deck> back = read_text(out);
  REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
  CHECK(back->model.nodes.size() == 7);
  CHECK(back->model.shells.size() == 4);
  CHECK(back->model.triangle_count() == 2);
}

TEST_CASE("a triangle turned into a quad leaves its /SH3N block for a new /SHELL block") {
  io::WriteReport report;
  const std::string out = edit_and_write(
      "radioss_write_retype", small_deck(),
      [](io::Deck& d) {
        d.model.shells.nodes[1] = {0, 1, 2, 3};
        d.model.shells.type[1] = ShellType::kQuad4;
      },
      &report);
  CHECK(report.shells_rewritten == 1);
  Result<io::Deck> back = read_text(out);
  REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
  CHECK(back->model.triangle_count() == 0);
  CHECK(back->model.quad_count() == 2);
  const std::uint32_t e = shell_index(back->model, 20);
  REQUIRE(e != kNoIndex);
  CHECK(back->model.shells.nodes[e] == std::array<std::uint32_t, 4>{0, 1, 2, 3});
}

TEST_CASE("CRLF decks keep CRLF in rewritten and added lines") {
  std::string crlf;
  for (char c : small_deck()) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const std::string out = edit_and_write("radioss_write_crlf", crlf, [](io::Deck& d) {
    d.model.nodes.y[0] = 0.5;
    d.model.nodes.add(kNoLabel, 9, 9, 9);
    d.source.node_cards.resize(d.model.nodes.size());
  });
  const auto lines = lines_of(out);
  for (const std::string& l : lines) CHECK(l.size() >= 2);
  for (const std::string& l : lines) CHECK(l.substr(l.size() - 2) == "\r\n");
  CHECK(out.find(node(1, "0.", ".5", "0.") + "\r\n") != std::string::npos);
  CHECK(out.find("/NODE\r\n" + node(5, "9.", "9.", "9.") + "\r\n/END\r\n") != std::string::npos);
}

TEST_CASE("a moved node in an include file changes that file only") {
  const auto dir = mw::test::output_dir("radioss_write_include");
  write_text(dir / "in" / "nodes.inc", node(3, "1", "1", "0") + "\n" + node(4, "0", "1", "0") + "\n");
  const std::string main =
      "/NODE\n" + node(1, "0", "0", "0") + "\n" + node(2, "1", "0", "0") + "\n#include nodes.inc\n/END\n";
  write_text(dir / "in" / "m_0000.rad", main);
  Result<io::Deck> d = io::read_deck(dir / "in" / "m_0000.rad");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  d->model.nodes.y[3] = 2.0;
  Result<io::WriteReport> w = io::write_deck(*d, dir / "out" / "m_0000.rad");
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(slurp(dir / "out" / "m_0000.rad") == main);
  CHECK(slurp(dir / "out" / "nodes.inc") == node(3, "1", "1", "0") + "\n" + node(4, "0.", "2.", "0.") + "\n");
}

TEST_CASE("two model entities sharing one card are refused") {
  Result<io::Deck> d = read_text(small_deck());
  REQUIRE(d.ok());
  d->model.nodes.x[0] = 5;
  d->model.nodes.x[1] = 6;
  d->source.node_cards[1] = d->source.node_cards[0];
  std::vector<std::vector<io::TextEdit>> per_file(1);
  io::WriteReport report;
  Status st = io::radioss::collect_edits(*d, per_file, report);
  REQUIRE_FALSE(st.ok());
  CHECK(st.error().code == ErrorCode::kInvalidArgument);
}

TEST_CASE("export_text writes a deck that reads back as the same model") {
  Model m;
  m.nodes.add(11, 0, 0, 0);
  m.nodes.add(12, 1000.5, 0, -3.25e-3);
  m.nodes.add(kNoLabel, 1000.5, 250.125, 0);
  m.nodes.add(14, 0, 250.125, 1.0 / 3.0);
  Part p;
  p.label = 3;
  p.title = "#rail with a comment-like title";
  p.thickness = 1.2;
  p.section = 30;
  m.parts.push_back(p);
  Part q;
  q.label = kNoLabel;
  q.title = "new part";
  m.parts.push_back(q);
  m.shells.add(5, 0, {0, 1, 2, 3}, ShellType::kQuad4);
  m.shells.add(kNoLabel, 1, {0, 1, 2, 2}, ShellType::kTria3);
  m.others.add(1, m.others.kind_index("BRICK"), kNoIndex, std::vector<std::uint32_t>{0, 1, 2, 3});
  io::ExportOptions opt;
  opt.title = "export test";
  io::WriteReport report;
  Result<std::string> text = io::radioss::export_text(m, opt, report);
  REQUIRE_MESSAGE(text.ok(), (text.ok() ? "" : text.error().to_string()));
  CHECK(report.warnings.size() == 3);  // one other element; one part without thickness; no material named
  Result<io::Deck> back = read_text(*text);
  REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
  const Model& b = back->model;
  CHECK(back->warnings.empty());
  REQUIRE(b.nodes.size() == 4);
  CHECK(b.nodes.label == std::vector<Label>{11, 12, 15, 14});
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(b.nodes.x[i] == doctest::Approx(m.nodes.x[i]).epsilon(mw::test::kExportRelTol));
    CHECK(b.nodes.z[i] == doctest::Approx(m.nodes.z[i]).epsilon(mw::test::kExportRelTol));
  }
  REQUIRE(b.shells.size() == 2);
  CHECK(b.shells.label == std::vector<Label>{5, 6});
  CHECK(b.shells.nodes[0] == m.shells.nodes[0]);
  CHECK(b.shells.nodes[1] == m.shells.nodes[1]);
  REQUIRE(b.parts.size() == 2);
  CHECK(b.parts[0].label == 3);
  CHECK(b.parts[0].title == p.title);
  CHECK(b.parts[0].thickness == 1.2);
  CHECK(b.parts[0].section == 30);
  CHECK(b.parts[1].label == 4);
  CHECK(b.parts[1].title == "new part");
  CHECK(std::isnan(b.parts[1].thickness));
  CHECK(text->find("/MAT/ELAST/") != std::string::npos);
  CHECK(text->find("                  Mg                  mm                   s\n") != std::string::npos);
}
