// Card layouts the Radioss reader understands, on tiny decks written in the tests.
#include <doctest/doctest.h>

#include <cmath>

#include "tests/io/radioss/radioss_test_support.h"

using namespace mw;
using namespace mw::test::rad;

namespace {

const std::string kBegin =
    "#RADIOSS STARTER\n/BEGIN\nrun\n      2022         0\n"
    "                  Mg                  mm                   s\n"
    "                  Mg                  mm                   s\n";

// Four nodes of a unit square, one part with a 1.5 thick shell property.
std::string square_deck(const std::string& extra = {}) {
  return kBegin + "/NODE\n" + node(1, "0", "0", "0") + "\n" + node(2, "1", "0", "0") + "\n" +
         node(3, "1", "1", "0") + "\n" + node(4, "0", "1", "0") + "\n/PART/7\nplate\n" + ints({3, 9}) +
         "\n/PROP/SHELL/3\nprop\n" + ints({24, 0}) + "\n\n" + ints({5, 0}) + real20("1.5") + "\n" + extra +
         "/END\n";
}

}  // namespace

TEST_CASE("a /NODE card reads the id in 10 columns and x, y, z in 20-column fields") {
  const std::string deck = "/NODE\n" + node(1, "25.4", "3.175", "0") + "\n" +
                           node(15000000, "-142.32993518643", "1.0D-3", "-2.5E+02") + "\n" +
                           node(7, ".5", "5.", "") + "\n/END\n";
  Result<io::Deck> d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Nodes& n = d->model.nodes;
  REQUIRE(n.size() == 3);
  CHECK(n.label[0] == 1);
  CHECK(n.x[0] == 25.4);
  CHECK(n.y[0] == 3.175);
  CHECK(n.label[1] == 15000000);
  CHECK(n.x[1] == -142.32993518643);
  CHECK(n.y[1] == doctest::Approx(1e-3));
  CHECK(n.z[1] == -250.0);
  CHECK(n.x[2] == 0.5);
  CHECK(n.y[2] == 5.0);
  CHECK(n.z[2] == 0.0);  // a blank field inside the line is the Radioss default 0
  REQUIRE(d->source.node_cards.size() == 3);
  CHECK(d->source.node_cards[0].offset() == 6);  // first byte of the card after "/NODE\n"
  CHECK(d->source.format == io::DeckFormat::kRadioss);
}

TEST_CASE("comment lines starting with # or $ and blank lines inside blocks are skipped") {
  const std::string deck = "/NODE\n#   node_ID                  Xc\n" + node(1, "1", "2", "3") +
                           "\n$ vendor comment\n\n" + node(2, "4", "5", "6") + "\n   \n/END\n";
  Result<io::Deck> d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 2);
  CHECK(d->model.nodes.z[1] == 6.0);
}

TEST_CASE("a /SHELL card gives four node ids and an optional thickness in columns 81-100") {
  const std::string shells = "/SHELL/7\n" + ints({10, 1, 2, 3, 4}) + "\n" + ints({11, 1, 2, 3, 4, 0}) +
                             real20("30") + real20("2.5") + "\n";
  Result<io::Deck> d = read_text(square_deck(shells));
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Shells& s = d->model.shells;
  REQUIRE(s.size() == 2);
  CHECK(s.label[0] == 10);
  CHECK(s.nodes[0] == std::array<std::uint32_t, 4>{0, 1, 2, 3});
  CHECK(s.type[0] == ShellType::kQuad4);
  CHECK_FALSE(s.is_triangle(0));
  REQUIRE(s.thickness.size() == 2);
  CHECK(std::isnan(s.thickness[0][0]));  // 0 or blank: from the property
  CHECK(s.thickness[1][0] == 2.5);
  CHECK(d->model.parts[s.part[0]].label == 7);
}

TEST_CASE("a /SH3N card is stored as a triangle repeating its third node") {
  Result<io::Deck> d = read_text(square_deck("/SH3N/7\n" + ints({20, 1, 2, 3}) + "\n"));
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Shells& s = d->model.shells;
  REQUIRE(s.size() == 1);
  CHECK(s.type[0] == ShellType::kTria3);
  CHECK(s.nodes[0] == std::array<std::uint32_t, 4>{0, 1, 2, 2});
  CHECK(s.is_triangle(0));
  CHECK(d->model.triangle_count() == 1);
  CHECK(s.thickness.empty());  // no shell gives its own thickness
}

TEST_CASE("/PART takes prop and material ids and the thickness of shell property types") {
  const std::string props =
      "/PART/8\northo part\n" + ints({4, 9}) + "\n/PROP/SH_ORTH/4\northo\n" + ints({0}) + "\n" + real20("0") +
      "\n# N Istrain Thick\n" + ints({1, 0}) + real20(".7") + "\n" + "/PART/9\ntype1 part\n" + ints({5, 9}) +
      "\n/PROP/TYPE1/5\nt1\n\n\n" + ints({2, 0}) + real20("1") + "\n/PART/10\nsolid part\n" + ints({6, 9}) +
      "\n/PROP/SOLID/6\nsolid\n" + ints({14}) + "\n";
  Result<io::Deck> d = read_text(square_deck(props));
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.parts.size() == 4);
  const Part& plate = m.parts[m.find_part(7)];
  CHECK(plate.title == "plate");
  CHECK(plate.section == 3);
  CHECK(plate.material == 9);
  CHECK(plate.thickness == 1.5);
  CHECK(m.parts[m.find_part(8)].thickness == 0.7);
  CHECK(m.parts[m.find_part(9)].thickness == 1.0);
  CHECK(m.parts[m.find_part(10)].section == 6);
  CHECK(std::isnan(m.parts[m.find_part(10)].thickness));  // not a shell property
  CHECK(d->warnings.empty());
}

TEST_CASE("a part referenced by elements but not defined is added with a warning") {
  Result<io::Deck> d = read_text(square_deck("/SHELL/99\n" + ints({1, 1, 2, 3, 4}) + "\n"));
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.find_part(99) != kNoIndex);
  CHECK(std::isnan(m.parts[m.find_part(99)].thickness));
  CHECK(m.parts[m.shells.part[0]].label == 99);
  REQUIRE(d->warnings.size() == 1);
  CHECK(d->warnings[0].message.find("part 99") != std::string::npos);
  CHECK(d->warnings[0].line > 0);
}

TEST_CASE("other element families are kept with their nodes") {
  std::string nodes;
  for (int i = 1; i <= 12; ++i) nodes += node(i, std::to_string(i), "0", "0") + "\n";
  const std::string deck = "/NODE\n" + nodes + "/SPRING/2\n" + ints({100, 1, 2}) + "\n/BRICK/3\n" +
                           ints({200, 1, 2, 3, 4, 5, 6, 7, 8}) + "\n" + ints({201, 1, 2, 3, 4, 0, 0, 0, 0}) +
                           "\n/TETRA10/4\n" + ints({300}) + "\n" + ints({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}) +
                           "\n/BEAM/5\n" + ints({400, 11, 12}) + "\n/TRUSS/6\n" + ints({500, 11, 12}) +
                           "\n/RBODY/600\nrigid\n" + ints({9, 0, 0, 0}) + "\n/END\n";
  Result<io::Deck> d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const OtherElements& o = d->model.others;
  REQUIRE(o.size() == 7);
  auto nodes_of = [&](std::size_t e) { return o.node_begin[e + 1] - o.node_begin[e]; };
  CHECK(o.kind_names[o.kind[0]] == "SPRING");
  CHECK(nodes_of(0) == 2);
  CHECK(o.kind_names[o.kind[1]] == "BRICK");
  CHECK(nodes_of(1) == 8);
  CHECK(nodes_of(2) == 4);  // tetrahedral brick: nodes 5-8 are 0
  CHECK(o.kind_names[o.kind[3]] == "TETRA10");
  CHECK(o.label[3] == 300);
  CHECK(nodes_of(3) == 10);
  CHECK(nodes_of(4) == 2);  // a beam without orientation node
  CHECK(o.kind_names[o.kind[5]] == "TRUSS");
  CHECK(o.kind_names[o.kind[6]] == "RBODY");
  CHECK(nodes_of(6) == 1);
  CHECK(o.nodes[o.node_begin[6]] == 8);  // node 9 is index 8
  CHECK(o.part[6] == kNoIndex);
  CHECK(d->model.parts[o.part[0]].label == 2);
  const BoundingBox bb = d->model.bounding_box();  // used nodes span 1..12
  CHECK(bb.min[0] == 1.0);
  CHECK(bb.max[0] == 12.0);
}

TEST_CASE("/NODE/unit_ID coordinates are converted to the input length unit of /BEGIN") {
  const std::string deck = kBegin + "/UNIT/2\nmetres\n" + real20("kg") + real20("m") + real20("s") +
                           "\n/NODE/2\n" + node(1, "1.5", "0", "-0.25") + "\n/NODE\n" +
                           node(2, "1.5", "0", "0") + "\n/END\n";
  Result<io::Deck> d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.x[0] == doctest::Approx(1500.0));
  CHECK(d->model.nodes.z[0] == doctest::Approx(-250.0));
  CHECK(d->model.nodes.x[1] == 1.5);
  CHECK(d->warnings.empty());
}

TEST_CASE("a unit_ID without /UNIT keeps the numbers and warns") {
  Result<io::Deck> d = read_text("/NODE/5\n" + node(1, "1", "2", "3") + "\n/END\n");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.x[0] == 1.0);
  REQUIRE(d->warnings.size() == 1);
  CHECK(d->warnings[0].keyword == "/NODE/5");
}

TEST_CASE("lines after /END are ignored and /END/ENGINE does not end the deck") {
  const std::string deck = "/RUN/x/1\n20.0\n/END/ENGINE\n/NODE\n" + node(1, "1", "2", "3") +
                           "\n/END\n/NODE\n" + node(2, "1", "2", "3") + "\n";
  Result<io::Deck> d = read_text(deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 1);
}

TEST_CASE("CRLF line endings read like LF") {
  std::string deck = square_deck("/SH3N/7\n" + ints({20, 1, 2, 3}) + "\n");
  std::string crlf;
  for (char c : deck) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  Result<io::Deck> a = read_text(deck);
  Result<io::Deck> b = read_text(crlf);
  REQUIRE_MESSAGE(b.ok(), (b.ok() ? "" : b.error().to_string()));
  CHECK(b->model.nodes.x == a->model.nodes.x);
  CHECK(b->model.shells.label == a->model.shells.label);
  CHECK(b->model.parts[0].title == "plate");  // no stray '\r'
  CHECK(b->model.parts[0].thickness == 1.5);
}

TEST_CASE("#include continues the deck in a file beside the including one") {
  const auto dir = mw::test::output_dir("radioss_include_ok");
  std::filesystem::create_directories(dir / "sub");
  write_text(dir / "sub" / "mesh.inc",
             node(3, "7", "8", "9") + "\n/SHELL/1\n" + ints({1, 1, 2, 3, 3}) + "\n#include more.inc\n");
  write_text(dir / "sub" / "more.inc", ints({2, 3, 2, 1, 1}) + "\n#enddata\n" + ints({3, 9, 9, 9, 9}) + "\n");
  const std::string main =
      "/NODE\n" + node(1, "1", "0", "0") + "\n" + node(2, "2", "0", "0") + "\n#include sub/mesh.inc\n/END\n";
  write_text(dir / "main_0000.rad", main);
  Result<io::Deck> d = io::read_deck(dir / "main_0000.rad");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  // The /NODE block of the main file continues into mesh.inc; the /SHELL block of mesh.inc
  // continues into more.inc, whose lines after #enddata are ignored.
  CHECK(d->model.nodes.size() == 3);
  CHECK(d->model.shells.size() == 2);
  const auto& files = d->source.files;
  REQUIRE(files.size() == 3);
  CHECK(files[1].include_name == "sub/mesh.inc");
  CHECK(files[1].parent == 0);
  CHECK(files[1].include_line == 4);
  CHECK(files[2].include_name == "more.inc");
  CHECK(files[2].parent == 1);
  CHECK(files[2].path == dir / "sub" / "more.inc");
  CHECK(d->source.node_cards[2].file() == 1);
  CHECK(d->source.shell_cards[1].file() == 2);
  CHECK(d->source.shell_cards[1].offset() == 0);
}

TEST_CASE("with follow_includes off, include lines are kept and not opened") {
  io::ReadOptions opt;
  opt.follow_includes = false;
  Result<io::Deck> d =
      read_text("#include does_not_exist.inc\n/NODE\n" + node(1, "1", "0", "0") + "\n", "x_0000.rad", opt);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->source.files.size() == 1);
  CHECK(d->model.nodes.size() == 1);
}
