// Hostile and damaged Nastran decks: degenerate quads copied as written, orphan continuations
// and truncated decks warned about, errors naming the file, line and column of the card at
// fault, number messages that say why a field was refused, no memory kept per unknown card.
#include <doctest/doctest.h>

#include <filesystem>
#include <limits>
#include <set>
#include <string>

#include "core/io/format_api.h"
#include "core/io/nastran/nastran_parse.h"
#include "core/io/nastran/nastran_scan.h"
#include "tests/io/nastran/nastran_test_util.h"

using namespace mw;
using namespace mw::test::nastran;
namespace fs = std::filesystem;

namespace {

std::string four_grids() {
  return row8({"GRID", "1", "", "0.", "0.", "0."}) + row8({"GRID", "2", "", "1.", "0.", "0."}) +
         row8({"GRID", "3", "", "1.", "1.", "0."}) + row8({"GRID", "4", "", "0.", "1.", "0."});
}

bool has_warning(const io::Deck& d, const std::string& file_end, int line, const std::string& words) {
  for (const Diagnostic& w : d.warnings)
    if (w.file.size() >= file_end.size() && w.file.compare(w.file.size() - file_end.size(), file_end.size(), file_end) == 0 &&
        w.line == line && w.message.find(words) != std::string::npos)
      return true;
  return false;
}

bool any_warning_with(const io::Deck& d, const std::string& words) {
  for (const Diagnostic& w : d.warnings)
    if (w.message.find(words) != std::string::npos) return true;
  return false;
}

std::string error_text(const Result<io::Deck>& d) { return d.ok() ? std::string() : d.error().to_string(); }

std::size_t shell_with_label(const io::Deck& d, Label l) {
  for (std::size_t e = 0; e < d.model.shells.size(); ++e)
    if (d.model.shells.label[e] == l) return e;
  return kNoIndex;
}

}  // namespace

TEST_CASE("a CQUAD4 that repeats a grid is copied byte-identical and keeps its card name when edited") {
  const std::string deck = "BEGIN BULK\n" + four_grids() + row8({"CQUAD4", "1", "1", "1", "1", "2", "2"}) +
                           row8({"CQUAD4", "2", "1", "1", "2", "3", "3"}) +
                           row8({"CQUAD4", "3", "1", "1", "2", "3", "4"}) + row8({"PSHELL", "1", "1", ".5"}) +
                           "ENDDATA\n";
  auto d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), error_text(d));
  REQUIRE(d->model.shells.size() == 3);
  CHECK(d->model.shells.is_triangle(0));
  CHECK(d->model.shells.is_triangle(1));

  // Unchanged: no edit at all, the written file is the input.
  const fs::path out = write_back(*d, "nastran_degenerate_copy", "deck.bdf");
  CHECK(slurp(out) == deck);

  // Edited corner of a degenerate quad: still a CQUAD4 repeating its third grid, only G1 changes.
  const std::size_t e2 = shell_with_label(*d, 2);
  REQUIRE(e2 != kNoIndex);
  d->model.shells.nodes[e2][0] = 3;  // grid 4
  const std::string edited = slurp(write_back(*d, "nastran_degenerate_edit", "deck.bdf"));
  CHECK(edited.find(row8({"CQUAD4", "2", "1", "4", "2", "3", "3"})) != std::string::npos);
  CHECK(edited.find("CTRIA3") == std::string::npos);
  CHECK(changed_lines(deck, edited) == std::set<int>{7});
  auto back = read_text(edited);
  REQUIRE_MESSAGE(back.ok(), error_text(back));
  CHECK(back->model.shells.is_triangle(shell_with_label(*back, 2)));

  // A proper quad whose corners collapse becomes a triangle card (CQUAD4 with a repeated grid
  // is only kept where the deck wrote it so).
  auto d2 = read_text(deck);
  REQUIRE(d2.ok());
  const std::size_t e3 = shell_with_label(*d2, 3);
  d2->model.shells.nodes[e3][3] = d2->model.shells.nodes[e3][2];
  d2->model.shells.type[e3] = ShellType::kTria3;
  const std::string collapsed = slurp(write_back(*d2, "nastran_degenerate_collapse", "deck.bdf"));
  CHECK(collapsed.find("\nCTRIA3         3       1       1       2       3\n") != std::string::npos);
}

TEST_CASE("orphan continuation lines are warned about with their file and line, in includes too") {
  const fs::path dir = mw::test::output_dir("nastran_orphans");
  spit(dir / "part.inc", "+       1.      2.\n" + row8({"GRID", "9", "", "0.", "0.", "0."}));
  spit(dir / "main.bdf", "SOL 101\nCEND\nBEGIN BULK\n" + four_grids() + "INCLUDE 'part.inc'\n*       5\nENDDATA\n");
  auto d = io::read_deck(dir / "main.bdf");
  REQUIRE_MESSAGE(d.ok(), error_text(d));
  CHECK(d->model.nodes.size() == 5);
  CHECK(has_warning(*d, "part.inc", 1, "continuation line '+       1.      2.' without a card"));
  CHECK(has_warning(*d, "main.bdf", 9, "continuation line '*       5' without a card"));
  CHECK(d->warnings.size() == 2);
  // Kept and written back unchanged.
  const fs::path out = write_back(*d, "nastran_orphans_out", "main.bdf");
  CHECK(slurp(out) == slurp(dir / "main.bdf"));
  CHECK(slurp(out.parent_path() / "part.inc") == slurp(dir / "part.inc"));

  // Many orphans: the first ones listed, the rest counted.
  std::string many = "BEGIN BULK\n";
  for (int i = 0; i < 30; ++i) many += "+       1\n";
  auto m = read_text(many + "ENDDATA\n");
  REQUIRE(m.ok());
  CHECK(any_warning_with(*m, "10 more continuation lines without a card"));
}

TEST_CASE("a main file with case control but no ENDDATA is warned about as truncated") {
  const std::string head = "SOL 101\nCEND\nBEGIN BULK\n" + four_grids();
  auto cut = read_text(head + "CQUAD4  1       1       1       2       3       4", "cut.bdf");
  REQUIRE_MESSAGE(cut.ok(), error_text(cut));
  CHECK(has_warning(*cut, "cut.bdf", 8, "no ENDDATA and its last line has no line end: the file looks truncated"));

  auto no_end = read_text(head, "noend.bdf");
  REQUIRE(no_end.ok());
  CHECK(has_warning(*no_end, "noend.bdf", 7, "the bulk data has no ENDDATA: the file looks truncated"));

  auto no_bulk = read_text("SOL 101\nCEND\nTITLE = cut here\n", "nobulk.bdf");
  if (no_bulk.ok()) CHECK(any_warning_with(*no_bulk, "case control but no BEGIN BULK"));

  // Complete decks and bare bulk data (an include, a .blk) get no such warning.
  auto whole = read_text(head + "ENDDATA\n");
  REQUIRE(whole.ok());
  CHECK_FALSE(any_warning_with(*whole, "truncated"));
  auto bare = read_text(four_grids());
  REQUIRE(bare.ok());
  CHECK_FALSE(any_warning_with(*bare, "truncated"));

  // A shell card cut before its grids is an error at the first missing field.
  auto shell = read_text(four_grids() + "CQUAD4  1       1       1       2\n", "short.bdf");
  REQUIRE_FALSE(shell.ok());
  CHECK(shell.error().file == "short.bdf");
  CHECK(shell.error().line == 5);
  CHECK(shell.error().column == 41);
  CHECK(shell.error().message.find("G3 (field 6) is blank; the card may be truncated") != std::string::npos);
}

TEST_CASE("the shared Nastran decks get no truncation warning") {
  for (const char* name : {"bwb_saero.bdf", "bwb_geom.blk", "W1000BOstat.dat", "dummy_wing_metallic.bdf",
                           "dummy_wing_metallic_af3efda.bdf", "blade_2dv.bdf", "aero2728.nas", "Bulk_DFEM.bdf",
                           "fuselage.bdf", "battery_pack.bdf", "wingbox-L2-Order2.bdf"}) {
    CAPTURE(name);
    auto d = io::read_deck(mw::test::model_path(std::string("nastran/") + name));
    REQUIRE_MESSAGE(d.ok(), error_text(d));
    CHECK_FALSE(any_warning_with(*d, "truncated"));
    CHECK_FALSE(any_warning_with(*d, "without a card before it"));
  }
}

TEST_CASE("errors in a file included after another name that file, line and column") {
  const fs::path dir = mw::test::output_dir("nastran_error_files");
  spit(dir / "pad.inc", four_grids());
  spit(dir / "main.bdf", "BEGIN BULK\nINCLUDE 'pad.inc'\nINCLUDE 'bad.inc'\nENDDATA\n");
  struct Case {
    std::string bad;
    int line, column;
    const char* words;
  };
  const Case cases[] = {
      {"$ field\n" + row8({"CQUAD4", "1", "1", "1", "2", "3", "x"}), 2, 49, "'x' is not an integer"},
      {"$ missing grid\n" + row8({"CQUAD4", "1", "1", "1", "2", "3", "99"}), 2, 1, "not defined: 99"},
      {"$ twice\n" + row8({"GRID", "3", "", "5.", "0.", "0."}), 2, 1, "GRID 3 is defined twice"},
      {"$ rid\n" + row8({"CORD2R", "5", "7", "0.", "0.", "0.", "0.", "0.", "1."}) + row8({"", "1.", "0.", "0."}), 2, 1,
       "(RID), which no CORDxx card defines"},
      {"$ cut\nCQUAD4,1,1,1,2\n", 2, 15, "G3 (field 6) is blank"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.words);
    spit(dir / "bad.inc", c.bad);
    auto d = io::read_deck(dir / "main.bdf");
    REQUIRE_FALSE(d.ok());
    CHECK(fs::path(d.error().file).filename() == "bad.inc");
    CHECK(d.error().line == c.line);
    CHECK(d.error().column == c.column);
    CHECK(d.error().message.find(c.words) != std::string::npos);
  }
}

TEST_CASE("a grid beyond the range of a double in basic is an error at its card, not at export") {
  auto d = read_text("CORD2R,5,,0.,0.,0.,0.,0.,1.,\n,1.,1.,0.\nGRID,1,,0.,0.,0.\nGRID,2,5,1.7e308,1.7e308,0.\n",
                     "far.bdf");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().file == "far.bdf");
  CHECK(d.error().line == 4);
  CHECK(d.error().message.find("GRID 2 given in coordinate system 5 lies beyond the range") != std::string::npos);

  // The exporter, given such a model directly, names the node and the coordinate.
  Model m;
  m.nodes.label = {5};
  m.nodes.x = {0.0};
  m.nodes.y = {std::numeric_limits<double>::infinity()};
  m.nodes.z = {0.0};
  m.nodes.flags = {0};
  io::WriteReport report;
  Result<std::string> text = io::nastran::export_text(m, {}, report);
  REQUIRE_FALSE(text.ok());
  CHECK(text.error().message == "node 5 has a coordinate that is not a finite number (y = inf)");
}

TEST_CASE("number fields say out of range, not a number or not an integer, quoted and escaped") {
  struct Case {
    std::string deck;
    const char* words;
  };
  const Case cases[] = {
      {"GRID,1,,1e400,0.,0.\n", "X1 (field 4): '1e400' is out of range"},
      {"GRID,1,,-1.+400,0.,0.\n", "X1 (field 4): '-1.+400' is out of range"},
      {"GRID,9223372036854775808,,0.,0.,0.\n", "ID (field 2): '9223372036854775808' is out of range"},
      {"GRID,1,,abc,0.,0.\n", "X1 (field 4): 'abc' is not a number"},
      {"GRID,1,,0.,0.,0.,1.5\n", "CD (field 7): '1.5' is not an integer"},
      {"GRID,1,,0.\x01\xff,0.,0.\n", "X1 (field 4): '0.\\x01\\xff' is not a number"},
      {"GRID,1,," + std::string(200, '7') + "x,0.,0.\n", "... (201 bytes) is not a number"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.words);
    auto d = read_text(c.deck);
    REQUIRE_FALSE(d.ok());
    CHECK(d.error().message.find(c.words) != std::string::npos);
    CHECK(d.error().message.size() < 200);
  }
  // Underflow reads as 0.
  auto tiny = read_text("GRID,1,,1e-400,0.,0.\n");
  REQUIRE_MESSAGE(tiny.ok(), error_text(tiny));
  CHECK(tiny->model.nodes.x[0] == 0.0);
}

TEST_CASE("cards the reader does not know cost no memory per card") {
  // 200k unknown cards: no card span is kept for them (32 bytes per 2-byte line before), the
  // deck reads and writes back as is.
  std::string deck = "BEGIN BULK\n" + four_grids();
  for (int i = 0; i < 200000; ++i) deck += (i % 2 ? "FOO,1\n" : "X\n");
  deck += "ENDDATA\n";
  std::vector<io::SourceFile> files(1);
  files[0].path = "unknown.bdf";
  files[0].text = deck;
  std::vector<io::nastran::CardSpan> cards;
  Diagnostics warnings;
  REQUIRE(io::nastran::scan_deck(files, {}, cards, warnings, io::nastran::card_code).ok());
  CHECK(cards.size() == 4);
  auto d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), error_text(d));
  CHECK(d->model.nodes.size() == 4);
  std::vector<std::vector<io::TextEdit>> per_file(d->source.files.size());
  io::WriteReport report;
  REQUIRE(io::nastran::collect_edits(*d, per_file, report).ok());
  for (const auto& f : per_file) CHECK(f.empty());
}

TEST_CASE("write-back errors name the card of the node or shell at fault") {
  const fs::path dir = mw::test::output_dir("nastran_write_errors");
  spit(dir / "grids.inc", four_grids());
  spit(dir / "main.bdf", "BEGIN BULK\nINCLUDE 'grids.inc'\n" + row8({"CQUAD4", "1", "1", "1", "2", "3", "4"}) +
                             row8({"PSHELL", "1", "1", ".5"}) + "ENDDATA\n");
  auto d = io::read_deck(dir / "main.bdf");
  REQUIRE_MESSAGE(d.ok(), error_text(d));
  d->model.nodes.z[2] = std::numeric_limits<double>::quiet_NaN();
  Result<io::WriteReport> w = io::write_deck(*d, mw::test::output_dir("nastran_write_errors_out") / "main.bdf");
  REQUIRE_FALSE(w.ok());
  CHECK(fs::path(w.error().file).filename() == "grids.inc");
  CHECK(w.error().line == 3);
  CHECK(w.error().keyword == "GRID");
  CHECK(w.error().message == "node 3 has a coordinate that is not a finite number");
}

TEST_CASE("the relative thickness warning names the shell card, in its include") {
  const fs::path dir = mw::test::output_dir("nastran_tflag_place");
  spit(dir / "shells.inc", "$ shells\nCQUAD4,1,1,1,2,3,4,,\n,,,1,.5,.5,.5,.5\n");
  spit(dir / "main.bdf", "BEGIN BULK\n" + four_grids() + "PSHELL,1,1\nINCLUDE 'shells.inc'\nENDDATA\n");
  auto d = io::read_deck(dir / "main.bdf");
  REQUIRE_MESSAGE(d.ok(), error_text(d));
  CHECK(has_warning(*d, "shells.inc", 2, "relative corner thicknesses (TFLAG=1)"));
}
