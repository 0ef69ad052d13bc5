// Abaqus reader: one test per syntax feature and per error path, on tiny decks made in code.
#include <doctest/doctest.h>

#include <cmath>

#include "core/io/abaqus/abaqus_syntax.h"
#include "core/model/labels.h"
#include "tests/io/abaqus/abaqus_test_util.h"

using namespace mw;
using mw::test::read_abaqus;
using mw::test::read_error;

namespace {

const char* kSquare =
    "*NODE\n"
    "1, 0., 0., 0.\n"
    "2, 1., 0., 0.\n"
    "3, 1., 1., 0.\n"
    "4, 0., 1., 0.\n";

}  // namespace

TEST_CASE("keyword names and parameters are case-insensitive and blanks inside them do not count") {
  const std::string text = "*Shell Section, elset = Plate , Material=\"my steel\", COMPOSITE\n0.5\n";
  Result<io::abaqus::Keyword> kw = io::abaqus::parse_keyword(text, 0, "t.inp");
  REQUIRE(kw.ok());
  CHECK(kw->name == "SHELLSECTION");
  CHECK(kw->display == "*Shell Section");
  CHECK(kw->value("ELSET") == "Plate");
  CHECK(kw->value("MATERIAL") == "my steel");
  CHECK(kw->has("COMPOSITE"));
  CHECK_FALSE(kw->find("COMPOSITE")->has_value);
  CHECK(kw->end == text.find("0.5"));
}

TEST_CASE("a keyword line ending with a comma continues on the next line") {
  Result<io::Deck> d = read_abaqus(std::string(kSquare) +
                                   "*ELEMENT, TYPE=S4,\n"
                                   "  ELSET=SKIN\n"
                                   "1, 1, 2, 3, 4\n"
                                   "*SHELL SECTION, ELSET=SKIN,\n"
                                   " MATERIAL=STEEL\n"
                                   "2.0\n");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  REQUIRE(d->model.parts.size() == 1);
  CHECK(d->model.parts[0].title == "SKIN");
  CHECK(d->model.parts[0].thickness == 2.0);
  CHECK(d->model.shells.part[0] == 0);
}

TEST_CASE("a stray comma after a keyword line does not swallow the first data line") {
  Result<io::Deck> d = read_abaqus("*NODE,\n1, 0, 0, 0\n2, 1, 0, 0\n");
  REQUIRE(d.ok());
  CHECK(d->model.nodes.size() == 2);
}

TEST_CASE("comment lines and blank lines are skipped anywhere") {
  Result<io::Deck> d = read_abaqus(
      "** header comment\n*NODE\n1, 0, 0, 0\n** inside the block\n\n2, 1, 0, 0\n   ** indented comment\n"
      "3, 1, 1, 0\n*ELEMENT, TYPE=S3\n1, 1, 2, 3\n");
  REQUIRE(d.ok());
  CHECK(d->model.nodes.size() == 3);
  CHECK(d->model.triangle_count() == 1);
}

TEST_CASE("node lines may omit trailing coordinates and leave fields blank") {
  Result<io::Deck> d = read_abaqus("*NODE\n1, 5.\n2, , 3.0\n3,1.5e+02,-2.5D-1,7\n");
  REQUIRE(d.ok());
  const Nodes& n = d->model.nodes;
  CHECK(n.x[0] == 5.0);
  CHECK(n.y[0] == 0.0);
  CHECK(n.z[0] == 0.0);
  CHECK(n.x[1] == 0.0);
  CHECK(n.y[1] == 3.0);
  CHECK(n.x[2] == 150.0);
  CHECK(n.y[2] == -0.25);
  CHECK(n.z[2] == 7.0);
}

TEST_CASE("element records ending with a comma continue on the next data line") {
  Result<io::Deck> d = read_abaqus(
      "*NODE\n1,0,0\n2,2,0\n3,2,2\n4,0,2\n5,1,0\n6,2,1\n7,1,2\n8,0,1\n"
      "*ELEMENT, TYPE=S8R, ELSET=P\n"
      "10, 1, 2, 3, 4,\n"
      "** a comment between the lines\n"
      "    5, 6, 7, 8\n"
      "*ELEMENT, TYPE=C3D20\n"
      "20, 1, 2, 3, 4, 5, 6, 7, 8, 1, 2, 3, 4, 5, 6, 7,\n"
      "8, 1, 2, 3, 4\n"
      "*ELEMENT, TYPE=S4\n"
      "30, 1, 2, 3, 4,\n"
      "31, 4, 3, 2, 1\n");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.shells.size() == 3);
  CHECK(m.shells.label[0] == 10);
  CHECK(m.shells.type[0] == ShellType::kQuad8);
  CHECK(m.nodes.label[m.shells.midside[0][3]] == 8);
  // A complete S4 line that ends with a comma does not take the next record.
  CHECK(m.shells.label[1] == 30);
  CHECK(m.shells.label[2] == 31);
  REQUIRE(m.others.size() == 1);
  CHECK(m.others.node_begin[1] - m.others.node_begin[0] == 20);
}

TEST_CASE("second-order shells keep corners in nodes and mid-side nodes in midside") {
  Result<io::Deck> d = read_abaqus(
      "*NODE\n1,0,0\n2,2,0\n3,0,2\n4,1,0\n5,1,1\n6,0,1\n"
      "*ELEMENT, TYPE=S6\n1, 1, 2, 3, 4, 5, 6\n");
  REQUIRE(d.ok());
  const Shells& s = d->model.shells;
  REQUIRE(s.size() == 1);
  CHECK(s.type[0] == ShellType::kTria6);
  CHECK(s.is_triangle(0));
  CHECK(d->model.nodes.label[s.nodes[0][2]] == 3);
  CHECK(d->model.nodes.label[s.midside[0][0]] == 4);
  CHECK(d->model.nodes.label[s.midside[0][2]] == 6);
  CHECK(s.midside[0][3] == kNoIndex);
}

TEST_CASE("shell, membrane and reduced-integration types map to shell types") {
  Result<io::Deck> d = read_abaqus(std::string(kSquare) +
                                   "*ELEMENT, TYPE=S4R\n1,1,2,3,4\n*ELEMENT, TYPE=s3r\n2,1,2,3\n"
                                   "*ELEMENT, TYPE=M3D4\n3,1,2,3,4\n*ELEMENT, TYPE=M3D3\n4,1,3,4\n"
                                   "*ELEMENT, TYPE=S4R5\n5,1,2,3,4\n");
  REQUIRE(d.ok());
  const Shells& s = d->model.shells;
  REQUIRE(s.size() == 5);
  CHECK(s.type[0] == ShellType::kQuadR);
  CHECK(s.type[1] == ShellType::kTriaR);
  CHECK(s.type[2] == ShellType::kQuad4);
  CHECK(s.type[3] == ShellType::kTria3);
  CHECK(s.type[4] == ShellType::kQuadR);
  CHECK(s.is_triangle(3));
}

TEST_CASE("other element types go to Model::others with their nodes") {
  Result<io::Deck> d = read_abaqus(std::string(kSquare) +
                                   "*ELEMENT, TYPE=B31\n1, 1, 2\n2, 2, 3\n*ELEMENT, TYPE=MASS\n3, 4\n"
                                   "*ELEMENT, TYPE=SPRINGA\n4, 1, 3\n");
  REQUIRE(d.ok());
  const OtherElements& o = d->model.others;
  REQUIRE(o.size() == 4);
  CHECK(o.kind_names[o.kind[0]] == "B31");
  CHECK(o.kind_names[o.kind[2]] == "MASS");
  CHECK(o.node_begin[3] - o.node_begin[2] == 1);
  CHECK(d->model.nodes.label[o.nodes[o.node_begin[3]]] == 1);
}

TEST_CASE("ELSET GENERATE ranges assign shells to their section") {
  std::string text = "*NODE\n";
  for (int i = 1; i <= 12; ++i) text += std::to_string(i) + ", " + std::to_string(i) + ", 0, 0\n";
  text += "*ELEMENT, TYPE=S3\n";
  for (int e = 1; e <= 10; ++e)
    text += std::to_string(e) + ", " + std::to_string(e) + ", " + std::to_string(e + 1) + ", " + std::to_string(e + 2) + "\n";
  text += "*ELSET, ELSET=ODD, GENERATE\n1, 9, 2\n*ELSET, ELSET=rest\n2, 4,\n6\n*ELSET, ELSET=REST, GENERATE\n8, 10\n";
  text += "*SHELL SECTION, ELSET=Odd, MATERIAL=A\n1.0\n*SHELL SECTION, ELSET=REST, MATERIAL=B\n2.0\n";
  Result<io::Deck> d = read_abaqus(text);
  REQUIRE(d.ok());
  const Model& m = d->model;
  REQUIRE(m.parts.size() == 2);
  CHECK(m.parts[0].label == 1);
  CHECK(m.parts[1].label == 2);
  CHECK(m.parts[1].title == "REST");
  for (std::size_t e = 0; e < m.shells.size(); ++e)
    CHECK_MESSAGE(m.shells.part[e] == (m.shells.label[e] % 2 == 1 ? 0u : 1u), "element " << m.shells.label[e]);
  CHECK(m.parts[0].material == 1);
  CHECK(m.parts[1].material == 2);
}

TEST_CASE("an ELSET can name other sets, and *ELEMENT ELSET= fills a set") {
  Result<io::Deck> d = read_abaqus(std::string(kSquare) +
                                   "*ELEMENT, TYPE=S3, ELSET=A\n1,1,2,3\n*ELEMENT, TYPE=S3, ELSET=B\n2,1,3,4\n"
                                   "*ELSET, ELSET=ALL\nA, B\n*SHELL SECTION, ELSET=ALL, MATERIAL=M\n3.0\n");
  REQUIRE(d.ok());
  REQUIRE(d->model.parts.size() == 1);
  CHECK(d->model.shells.part[0] == 0);
  CHECK(d->model.shells.part[1] == 0);
  CHECK(d->model.parts[0].thickness == 3.0);
}

TEST_CASE("a composite shell section is as thick as its layers") {
  Result<io::Deck> d = read_abaqus(std::string(kSquare) +
                                   "*ELEMENT, TYPE=S4, ELSET=E\n1,1,2,3,4\n"
                                   "*SHELL SECTION, ELSET=E, COMPOSITE\n0.5,,CARBON,OR1\n1.5,,GLASS,OR2\n");
  REQUIRE(d.ok());
  CHECK(d->model.parts[0].thickness == 2.0);
  CHECK(d->model.parts[0].material == 1);
}

TEST_CASE("shells outside every shell section get a default part with a warning") {
  Result<io::Deck> d = read_abaqus(std::string(kSquare) + "*ELEMENT, TYPE=S4\n1,1,2,3,4\n");
  REQUIRE(d.ok());
  REQUIRE(d->model.parts.size() == 1);
  CHECK(std::isnan(d->model.parts[0].thickness));
  CHECK(d->model.shells.part[0] == 0);
  CHECK(mw::test::has_warning(*d, "no *SHELL SECTION"));
}

TEST_CASE("unsupported node systems and generation keywords are warned about") {
  Result<io::Deck> d = read_abaqus("*NODE, SYSTEM=C\n1, 1, 90, 0\n*NGEN, NSET=X\n1, 1, 1\n");
  REQUIRE(d.ok());
  CHECK(mw::test::has_warning(*d, "SYSTEM='C' is not supported"));
  CHECK(mw::test::has_warning(*d, "*NGEN"));
}

TEST_CASE("deck source records files and the byte offset of every node and shell data line") {
  const std::string text = std::string(kSquare) + "*ELEMENT, TYPE=S4\n7, 1, 2, 3, 4\n";
  Result<io::Deck> d = read_abaqus(text);
  REQUIRE(d.ok());
  CHECK(d->source.format == io::DeckFormat::kAbaqus);
  REQUIRE(d->source.files.size() == 1);
  CHECK(d->source.files[0].text == text);
  REQUIRE(d->source.node_cards.size() == 4);
  CHECK(d->source.node_cards[1].offset() == text.find("2, 1."));
  REQUIRE(d->source.shell_cards.size() == 1);
  CHECK(d->source.shell_cards[0].offset() == text.find("7, 1"));
}

TEST_CASE("a single *PART instance keeps the part's labels and applies its translation") {
  Result<io::Deck> d = read_abaqus(
      "*PART, NAME=Panel\n*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n4, 0, 1, 0\n"
      "*ELEMENT, TYPE=S4R\n1, 1, 2, 3, 4\n*ELSET, ELSET=Set-1\n1\n"
      "*SHELL SECTION, ELSET=Set-1, MATERIAL=Steel\n1.2, 5\n*END PART\n"
      "*ASSEMBLY, NAME=Assembly\n*INSTANCE, NAME=Panel-1, PART=Panel\n10., 0., 0.\n*END INSTANCE\n"
      "*NSET, NSET=FIX, INSTANCE=Panel-1\n1, 4\n*END ASSEMBLY\n*MATERIAL, NAME=Steel\n*ELASTIC\n210000, 0.3\n");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 4);
  CHECK(m.nodes.label[0] == 1);
  CHECK(m.nodes.x[1] == 11.0);
  CHECK(m.shells.label[0] == 1);
  REQUIRE(m.parts.size() == 1);
  CHECK(m.parts[0].thickness == 1.2);
  CHECK(m.parts[0].title == "Set-1");
  REQUIRE(d->source.coordinate_systems.size() == 1);
  CHECK(d->source.node_cs[0] == 0);
}

TEST_CASE("an instance rotation turns the part about the axis through its two points") {
  Result<io::Deck> d = read_abaqus(
      "*PART, NAME=P\n*NODE\n1, 1, 0, 0\n*END PART\n*ASSEMBLY, NAME=A\n*INSTANCE, NAME=I, PART=P\n"
      "0, 0, 0\n0, 0, 0, 0, 0, 1, 90\n*END INSTANCE\n*END ASSEMBLY\n");
  REQUIRE(d.ok());
  CHECK(d->model.nodes.x[0] == doctest::Approx(0.0).epsilon(1e-12));
  CHECK(d->model.nodes.y[0] == doctest::Approx(1.0));
}

TEST_CASE("several instances are all read, each with a label offset named in a note") {
  const char* part =
      "*PART, NAME=%s\n*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n*ELEMENT, TYPE=S3, ELSET=E\n1, 1, 2, 3\n"
      "*SHELL SECTION, ELSET=E, MATERIAL=M\n1.0\n*END PART\n";
  char a[512], b[512];
  std::snprintf(a, sizeof a, part, "A");
  std::snprintf(b, sizeof b, part, "B");
  Result<io::Deck> d = read_abaqus(std::string(a) + b +
                                   "*ASSEMBLY, NAME=X\n*INSTANCE, NAME=A-1, PART=A\n*END INSTANCE\n"
                                   "*INSTANCE, NAME=A-2, PART=A\n0, 0, 5\n*END INSTANCE\n"
                                   "*INSTANCE, NAME=B-1, PART=B\n*END INSTANCE\n*END ASSEMBLY\n");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 9);
  REQUIRE(m.shells.size() == 3);
  CHECK(m.nodes.label[0] == 1);
  CHECK(m.nodes.label[3] == 11);
  CHECK(m.nodes.label[6] == 21);
  CHECK(m.shells.label[1] == 11);
  CHECK(m.nodes.z[3] == 5.0);
  CHECK(m.nodes.label[m.shells.nodes[1][0]] == 11);
  CHECK(m.parts.size() == 2);
  CHECK(m.shells.part[1] == 0);
  CHECK(m.shells.part[2] == 1);
  CHECK(mw::test::has_warning(*d, "instance 'A-2' of part 'A': node and element labels + 10"));
}

TEST_CASE("*INCLUDE is read relative to the including file and a data block continues across it") {
  const auto dir = mw::test::output_dir("abaqus_include");
  mw::test::write_text(dir / "mesh" / "nodes.inp", "** node data only\n2, 1, 0, 0\n3, 1, 1, 0\n");
  mw::test::write_text(dir / "mesh" / "part.inp", "*NODE\n1, 0, 0, 0\n*INCLUDE, INPUT=nodes.inp\n4, 0, 1, 0\n");
  mw::test::write_text(dir / "main.inp",
                       "*INCLUDE, INPUT=mesh/part.inp\n*ELEMENT, TYPE=S4, ELSET=E\n1, 1, 2, 3, 4\n");
  Result<io::Deck> d = io::read_deck(dir / "main.inp");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 4);
  REQUIRE(d->source.files.size() == 3);
  CHECK(d->source.files[1].include_name == "mesh/part.inp");
  CHECK(d->source.files[2].include_name == "nodes.inp");
  CHECK(d->source.files[2].parent == 1);
  CHECK(d->source.files[2].include_line == 3);
  CHECK(d->source.node_cards[1].file() == 2);
  CHECK(d->source.node_cards[3].file() == 1);
}

TEST_CASE("INPUT= on *NODE reads the data lines from another file") {
  const auto dir = mw::test::output_dir("abaqus_input_param");
  mw::test::write_text(dir / "n.inp", "1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n");
  mw::test::write_text(dir / "main.inp", "*NODE, INPUT=n.inp\n*ELEMENT, TYPE=S3\n1, 1, 2, 3\n");
  Result<io::Deck> d = io::read_deck(dir / "main.inp");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 3);
  CHECK(d->source.files.size() == 2);
}

TEST_CASE("includes are kept but not opened when follow_includes is off") {
  io::ReadOptions opt;
  opt.follow_includes = false;
  Result<io::Deck> d = read_abaqus("*INCLUDE, INPUT=missing.inp\n*NODE\n1, 0, 0, 0\n", "abaqus_nofollow", opt);
  REQUIRE(d.ok());
  CHECK(d->model.nodes.size() == 1);
  CHECK(mw::test::has_warning(*d, "not followed"));
}

// ---- error paths ---------------------------------------------------------------------------

TEST_CASE("a shell naming a missing node is a reference error listing the labels and the line") {
  const Error e = read_error(std::string(kSquare) + "*ELEMENT, TYPE=S4\n1, 1, 2, 3, 4\n2, 1, 2, 77, 78\n");
  CHECK(e.code == ErrorCode::kReference);
  CHECK(e.line == 8);
  CHECK(e.keyword == "*ELEMENT");
  CHECK(e.file.find("deck.inp") != std::string::npos);
  CHECK(e.message.find("77, 78") != std::string::npos);
}

TEST_CASE("a truncated element line names the missing node field") {
  const Error e = read_error(std::string(kSquare) + "*ELEMENT, TYPE=S4\n1, 1, 2, 3\n");
  CHECK(e.code == ErrorCode::kParse);
  CHECK(e.line == 7);
  CHECK(e.column == 11);
  CHECK(e.keyword == "*ELEMENT");
  CHECK(e.message.find("node field 4 of 4") != std::string::npos);
}

TEST_CASE("a garbage number reports its field and column") {
  const Error e = read_error("*NODE\n1, 0.5, 1.2x, 0\n");
  CHECK(e.code == ErrorCode::kParse);
  CHECK(e.line == 2);
  CHECK(e.column == 9);
  CHECK(e.keyword == "*NODE");
  CHECK(e.message.find("field 3 (y coordinate)") != std::string::npos);
  CHECK(e.message.find("'1.2x'") != std::string::npos);
}

TEST_CASE("a garbage node label in an element is reported at its column") {
  const Error e = read_error(std::string(kSquare) + "*ELEMENT, TYPE=S3\n1, 1, two, 3\n");
  CHECK(e.code == ErrorCode::kParse);
  CHECK(e.line == 7);
  CHECK(e.column == 7);
  CHECK(e.message.find("node field 2") != std::string::npos);
}

TEST_CASE("a duplicate node label names both places") {
  const Error e = read_error("*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n*NODE\n1, 5, 5, 5\n");
  CHECK(e.code == ErrorCode::kDuplicate);
  CHECK(e.line == 5);
  CHECK(e.message.find("node 1") != std::string::npos);
  REQUIRE(e.details.size() >= 2);
  CHECK(e.details[0].find("deck.inp:2") != std::string::npos);
  CHECK(e.details[1].find("deck.inp:5") != std::string::npos);
}

TEST_CASE("a duplicate element label across shells and other elements is an error") {
  const Error e = read_error(std::string(kSquare) + "*ELEMENT, TYPE=S3\n1, 1, 2, 3\n*ELEMENT, TYPE=B31\n1, 1, 2\n");
  CHECK(e.code == ErrorCode::kDuplicate);
  CHECK(e.message.find("element 1") != std::string::npos);
  CHECK(e.line == 9);
}

TEST_CASE("an include cycle is an error naming the chain") {
  const auto dir = mw::test::output_dir("abaqus_cycle");
  mw::test::write_text(dir / "a.inp", "*NODE\n1, 0, 0, 0\n*INCLUDE, INPUT=b.inp\n");
  mw::test::write_text(dir / "b.inp", "*INCLUDE, INPUT=a.inp\n");
  Result<io::Deck> d = io::read_deck(dir / "a.inp");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kParse);
  CHECK(d.error().message.find("include cycle: a.inp -> b.inp -> a.inp") != std::string::npos);
  CHECK(d.error().file.find("b.inp") != std::string::npos);
  CHECK(d.error().line == 1);
  CHECK(d.error().keyword == "*INCLUDE");
}

TEST_CASE("a missing include is an I/O error at the include line") {
  const Error e = read_error("*NODE\n1, 0, 0, 0\n*INCLUDE, INPUT=nowhere.inp\n");
  CHECK(e.code == ErrorCode::kIo);
  CHECK(e.line == 3);
  CHECK(e.column == 11);
  CHECK(e.message.find("nowhere.inp") != std::string::npos);
}

TEST_CASE("*ELEMENT without TYPE and unbalanced quotes are parse errors") {
  CHECK(read_error("*ELEMENT\n1, 1, 2\n").code == ErrorCode::kParse);
  const Error e = read_error("*ELSET, ELSET=\"open\n1\n");
  CHECK(e.code == ErrorCode::kParse);
  CHECK(e.message.find("quote") != std::string::npos);
}

TEST_CASE("a GENERATE line with a bad increment or reversed range is an error") {
  CHECK(read_error("*ELSET, ELSET=X, GENERATE\n1, 10, 0\n").code == ErrorCode::kParse);
  const Error e = read_error("*ELSET, ELSET=X, GENERATE\n10, 1\n");
  CHECK(e.code == ErrorCode::kParse);
  CHECK(e.column == 5);
}

TEST_CASE("sets that keep naming each other hit a budget instead of exhausting memory") {
  std::string text = "*ELSET, ELSET=A\n1, 3, 5, 7, 9\n*ELSET, ELSET=B\nA, A\n";
  for (int i = 0; i < 40; ++i) text += "*ELSET, ELSET=A\nB, B\n*ELSET, ELSET=B\nA, A\n";
  const Error e = read_error(text);
  CHECK(e.code == ErrorCode::kUnsupported);
}

TEST_CASE("labels beyond 32 bits are rejected") {
  const Error e = read_error("*NODE\n99999999999, 0, 0, 0\n");
  CHECK(e.code == ErrorCode::kParse);
  CHECK(e.column == 1);
}

TEST_CASE("a file included over and over is refused instead of growing the deck") {
  const auto dir = mw::test::output_dir("abaqus_include_repeat");
  mw::test::write_text(dir / "c.inp", "** nothing\n");
  std::string main;
  for (int i = 0; i < 20; ++i) main += "*INCLUDE, INPUT=c.inp\n";
  mw::test::write_text(dir / "main.inp", main);
  Result<io::Deck> d = io::read_deck(dir / "main.inp");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().code == ErrorCode::kUnsupported);
  CHECK(d.error().line == 17);
}

TEST_CASE("instances that would multiply the mesh far beyond the input are refused") {
  std::string text = "*PART, NAME=P\n*NODE\n";
  for (int i = 1; i <= 2000; ++i) text += std::to_string(i) + ",0,0,0\n";
  text += "*END PART\n*ASSEMBLY, NAME=A\n";
  for (int i = 0; i < 3000; ++i) text += "*INSTANCE, NAME=I" + std::to_string(i) + ", PART=P\n*END INSTANCE\n";
  text += "*END ASSEMBLY\n";
  const Error e = read_error(text);
  CHECK(e.code == ErrorCode::kUnsupported);
  CHECK(e.message.find("instances would create") != std::string::npos);
}
