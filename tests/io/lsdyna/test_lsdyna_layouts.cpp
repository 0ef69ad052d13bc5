// Card layouts of the LS-DYNA reader: fixed, free, long and I10 fields, shell option
// variants, triangles, line endings, tabs, parameters, parts, sections, other elements.
#include <doctest/doctest.h>

#include <cmath>
#include <initializer_list>
#include <string>

#include "core/model/labels.h"
#include "tests/io/lsdyna/lsdyna_test_util.h"

using namespace mw;
using mw::test::lsdyna::read_options;
using mw::test::lsdyna::read_text;

namespace {

// One fixed-column card: each text right-aligned in its width.
std::string card(std::initializer_list<std::pair<std::string, int>> fields) {
  std::string s;
  for (const auto& [t, w] : fields) s += std::string(t.size() < static_cast<std::size_t>(w) ? w - t.size() : 0, ' ') + t;
  return s + "\n";
}
std::string node8(const std::string& id, const std::string& x, const std::string& y, const std::string& z) {
  return card({{id, 8}, {x, 16}, {y, 16}, {z, 16}});
}
std::string shell8(std::initializer_list<std::string> f) {
  std::string s;
  for (const std::string& t : f) s += std::string(t.size() < 8 ? 8 - t.size() : 0, ' ') + t;
  return s + "\n";
}

const std::string kFourNodes = "*NODE\n" + node8("1", "0.0", "0.0", "0.0") + node8("2", "1.0", "0.0", "0.0") +
                               node8("3", "1.0", "1.0", "0.0") + node8("4", "0.0", "1.0", "0.0");

std::uint32_t node_of(const Model& m, Label l) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes.label[i] == l) return static_cast<std::uint32_t>(i);
  return kNoIndex;
}

}  // namespace

TEST_CASE("fixed-column nodes and shells read their fields by column") {
  const std::string deck = "*KEYWORD\n*NODE\n$#   nid               x               y               z      tc      rc\n" +
                           card({{"1", 8}, {"0.5", 16}, {"-2.0", 16}, {"3.25", 16}, {"0", 8}, {"0", 8}}) +
                           // No blanks between fields: columns alone separate them.
                           "       2-1.500000000E+00 2.500000000E-01 1.000000000E+02\n" + node8("3", "1.0", "1.0", "") +
                           node8("4", "1.", ".5", "1e3") + "*ELEMENT_SHELL\n" + shell8({"10", "7", "1", "2", "3", "4"}) +
                           "*END\n";
  auto d = read_text("fixed", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 4);
  CHECK(m.nodes.x[0] == 0.5);
  CHECK(m.nodes.y[0] == -2.0);
  CHECK(m.nodes.z[0] == 3.25);
  CHECK(m.nodes.label[1] == 2);
  CHECK(m.nodes.x[1] == -1.5);
  CHECK(m.nodes.y[1] == 0.25);
  CHECK(m.nodes.z[1] == 100.0);
  CHECK(m.nodes.z[2] == 0.0);  // blank field: the default
  CHECK(m.nodes.x[3] == 1.0);
  CHECK(m.nodes.y[3] == 0.5);
  CHECK(m.nodes.z[3] == 1000.0);
  REQUIRE(m.shells.size() == 1);
  CHECK(m.shells.label[0] == 10);
  CHECK(m.parts[m.shells.part[0]].label == 7);
  CHECK(m.shells.nodes[0] == std::array<std::uint32_t, 4>{0, 1, 2, 3});
  CHECK(m.shells.type[0] == ShellType::kQuad4);
  CHECK(d->source.format == io::DeckFormat::kLsDyna);
  REQUIRE(d->source.node_cards.size() == 4);
  CHECK(d->source.node_cards[0].offset() == deck.find("       1             0.5"));
}

TEST_CASE("a card with a comma is read in free format, field by field") {
  const std::string deck =
      "*KEYWORD\n*NODE\n1,0.0,0.0,0.0,0,0\n2,1.5,,2\n3 , 1.0 , 1.0 , 0.0\n" + node8("4", "0.0", "1.0", "0.0") +
      "*ELEMENT_SHELL_THICKNESS\n1,2,1,2,3,4\n0.1,0.2,0.3,0.4\n*END\n";
  auto d = read_text("free", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 4);
  CHECK(m.nodes.x[1] == 1.5);
  CHECK(m.nodes.y[1] == 0.0);
  CHECK(m.nodes.z[1] == 2.0);
  CHECK(m.nodes.label[2] == 3);
  CHECK(m.nodes.x[2] == 1.0);
  CHECK(m.nodes.y[3] == 1.0);  // fixed and free cards mix within a block
  REQUIRE(m.shells.size() == 1);
  REQUIRE(m.shells.thickness.size() == 1);
  CHECK(m.shells.thickness[0] == std::array<double, 4>{0.1, 0.2, 0.3, 0.4});
}

TEST_CASE("LONG=Y reads every field 20 columns wide") {
  auto w20 = [](std::initializer_list<std::string> f) {
    std::string s;
    for (const std::string& t : f) s += std::string(20 - t.size(), ' ') + t;
    return s + "\n";
  };
  const std::string deck = "*KEYWORD LONG=Y\n*NODE\n" + w20({"123456789012", "1.25", "2.5", "-3.75"}) +
                           w20({"2", "1.0", "0.0", "0.0"}) + w20({"3", "1.0", "1.0", "0.0"}) +
                           "*ELEMENT_SHELL\n" + w20({"99999999999", "400000000", "123456789012", "2", "3", "3"}) +
                           "*PART\nlong part\n" + w20({"400000000", "5", "0"}) + "*END\n";
  auto d = read_text("long", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 3);
  CHECK(m.nodes.label[0] == 123456789012);
  CHECK(m.nodes.x[0] == 1.25);
  CHECK(m.nodes.z[0] == -3.75);
  REQUIRE(m.shells.size() == 1);
  CHECK(m.shells.label[0] == 99999999999);
  CHECK(m.shells.is_triangle(0));
  CHECK(m.parts[m.shells.part[0]].label == 400000000);
  CHECK(m.parts[m.shells.part[0]].title == "long part");
  CHECK(m.parts[m.shells.part[0]].section == 5);
}

TEST_CASE("a '+' after one keyword reads that block long; '-' returns it to standard") {
  auto w20 = [](std::initializer_list<std::string> f) {
    std::string s;
    for (const std::string& t : f) s += std::string(20 - t.size(), ' ') + t;
    return s + "\n";
  };
  const std::string deck = "*KEYWORD\n*NODE +\n" + w20({"1", "0.0", "0.0", "0.0"}) + w20({"2", "1.0", "0.0", "0.0"}) +
                           "*NODE\n" + node8("3", "1.0", "1.0", "0.0") + "*KEYWORD LONG=Y\n*NODE -\n" +
                           node8("4", "0.0", "1.0", "0.0") + "*ELEMENT_SHELL\n" + w20({"1", "1", "1", "2", "3", "4"}) +
                           "*END\n";
  auto d = read_text("suffix", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 4);
  CHECK(m.nodes.x[1] == 1.0);
  CHECK(m.nodes.y[2] == 1.0);
  CHECK(m.nodes.y[3] == 1.0);
  REQUIRE(m.shells.size() == 1);
  CHECK(m.shells.nodes[0][3] == 3);
}

TEST_CASE("LONG=S keeps standard cards and I10=Y widens 8-column integers to 10") {
  const std::string std_deck = "*KEYWORD LONG=S\n" + kFourNodes + "*ELEMENT_SHELL\n" + shell8({"1", "1", "1", "2", "3", "4"});
  auto a = read_text("long_s", std_deck);
  REQUIRE_MESSAGE(a.ok(), (a.ok() ? "" : a.error().to_string()));
  CHECK(a->model.shells.size() == 1);

  const std::string i10 = "*KEYWORD I10=Y\n*NODE\n" + card({{"1234567890", 10}, {"1.0", 16}, {"2.0", 16}, {"3.0", 16}}) +
                          card({{"2", 10}, {"1.0", 16}, {"0.0", 16}, {"0.0", 16}}) +
                          card({{"3", 10}, {"1.0", 16}, {"1.0", 16}, {"0.0", 16}}) + "*ELEMENT_SHELL\n" +
                          card({{"1", 10}, {"1", 10}, {"1234567890", 10}, {"2", 10}, {"3", 10}, {"0", 10}}) +
                          "*NODE -\n" + node8("4", "9.0", "0.0", "0.0") + "*NODE %\n" +
                          card({{"5", 10}, {"8.0", 16}, {"0.0", 16}, {"0.0", 16}}) + "*END\n";
  auto b = read_text("i10", i10);
  REQUIRE_MESSAGE(b.ok(), (b.ok() ? "" : b.error().to_string()));
  REQUIRE(b->model.nodes.size() == 5);
  CHECK(b->model.nodes.label[0] == 1234567890);
  CHECK(b->model.nodes.z[0] == 3.0);
  CHECK(b->model.nodes.x[3] == 9.0);
  CHECK(b->model.nodes.x[4] == 8.0);
  REQUIRE(b->model.shells.size() == 1);
  CHECK(b->model.shells.nodes[0][0] == 0);
  CHECK(b->model.shells.is_triangle(0));
}

TEST_CASE("_THICKNESS shells carry four corner thicknesses; zero means the section's") {
  const std::string deck = "*KEYWORD\n" + kFourNodes + "*ELEMENT_SHELL\n" + shell8({"1", "1", "1", "2", "3", "4"}) +
                           "*ELEMENT_SHELL_THICKNESS\n" + shell8({"2", "1", "1", "2", "3", "4"}) +
                           "$ comment between the cards of one element\n" +
                           card({{"1.5", 16}, {"1.6", 16}, {"0.0", 16}, {"", 16}}) + shell8({"3", "1", "4", "3", "2", "1"}) +
                           card({{"2.0", 16}, {"2.0", 16}, {"2.0", 16}, {"2.0", 16}, {"45.0", 16}}) + "*END\n";
  auto d = read_text("thickness", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Shells& s = d->model.shells;
  REQUIRE(s.size() == 3);
  REQUIRE(s.thickness.size() == 3);
  CHECK(std::isnan(s.thickness[0][0]));  // plain shell: from the part
  CHECK(s.thickness[1][0] == 1.5);
  CHECK(s.thickness[1][1] == 1.6);
  CHECK(std::isnan(s.thickness[1][2]));
  CHECK(std::isnan(s.thickness[1][3]));
  CHECK(s.thickness[2] == std::array<double, 4>{2.0, 2.0, 2.0, 2.0});
  CHECK(s.offset.empty());
}

TEST_CASE("_OFFSET, _BETA and _DOF add their cards; offsets are read") {
  const std::string deck = "*KEYWORD\n" + kFourNodes + "*ELEMENT_SHELL_OFFSET\n" + shell8({"1", "1", "1", "2", "3", "4"}) +
                           card({{"-0.75", 16}}) + shell8({"2", "1", "1", "2", "3", "0"}) + card({{"", 16}}) +
                           "*ELEMENT_SHELL_BETA_OFFSET\n" + shell8({"3", "1", "1", "2", "3", "4"}) +
                           card({{"1.0", 16}, {"1.0", 16}, {"1.0", 16}, {"1.0", 16}, {"30.", 16}}) + card({{"0.5", 16}}) +
                           "*ELEMENT_SHELL_DOF\n" + shell8({"4", "1", "1", "2", "3", "4"}) + shell8({"1", "2", "3", "4"}) +
                           "*ELEMENT_SHELL\n" + shell8({"5", "1", "1", "2", "3", "4"}) + "*END\n";
  auto d = read_text("offset", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Shells& s = d->model.shells;
  REQUIRE(s.size() == 5);
  REQUIRE(s.offset.size() == 5);
  CHECK(s.offset[0] == -0.75);
  CHECK(s.offset[1] == 0.0);
  CHECK(s.is_triangle(1));
  CHECK(s.offset[2] == 0.5);
  CHECK(std::isnan(s.offset[3]));
  CHECK(std::isnan(s.offset[4]));
  REQUIRE(s.thickness.size() == 5);
  CHECK(s.thickness[2][0] == 1.0);
  CHECK(std::isnan(s.thickness[0][0]));
  CHECK(s.label[4] == 5);
}

TEST_CASE("8-node shells with _THICKNESS read their mid-side nodes and skip the THIC5-8 card") {
  std::string nodes = "*NODE\n";
  for (int i = 1; i <= 8; ++i) nodes += node8(std::to_string(i), std::to_string(i) + ".0", "0.0", "0.0");
  const std::string deck = "*KEYWORD\n" + nodes + "*ELEMENT_SHELL_THICKNESS\n" +
                           shell8({"1", "1", "1", "2", "3", "4", "5", "6", "7", "8"}) +
                           card({{"1.0", 16}, {"1.0", 16}, {"1.0", 16}, {"1.0", 16}}) +
                           card({{"9.0", 16}, {"9.0", 16}, {"9.0", 16}, {"9.0", 16}}) +
                           shell8({"2", "1", "1", "2", "3", "4"}) + card({{"3.0", 16}}) + "*END\n";
  auto d = read_text("eight_node", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Shells& s = d->model.shells;
  REQUIRE(s.size() == 2);
  CHECK(s.type[0] == ShellType::kQuad8);
  REQUIRE(s.midside.size() == 2);
  CHECK(s.midside[0] == std::array<std::uint32_t, 4>{4, 5, 6, 7});
  CHECK(s.midside[1][0] == kNoIndex);
  CHECK(s.type[1] == ShellType::kQuad4);
  CHECK(s.thickness[1][0] == 3.0);
}

TEST_CASE("_COMPOSITE ply cards run until the next element card") {
  const std::string ply = "         7    0.5000   116.722                   7    0.5000    26.722\n";
  const std::string deck = "*KEYWORD\n" + kFourNodes + "*ELEMENT_SHELL_COMPOSITE\n" + shell8({"1", "1", "1", "2", "3", "4"}) +
                           ply + ply + ply + shell8({"2", "1", "1", "2", "3", "3"}) + ply + "1,0.25,0.0,,1,0.25,90.0\n" +
                           "*ELEMENT_SHELL_OFFSET_COMPOSITE\n" + shell8({"3", "1", "4", "3", "2", "1"}) +
                           card({{"2.5", 16}}) + ply + "*END\n";
  auto d = read_text("composite", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Shells& s = d->model.shells;
  REQUIRE(s.size() == 3);
  CHECK(s.label[1] == 2);
  CHECK(s.is_triangle(1));
  CHECK(s.label[2] == 3);
  CHECK(s.offset[2] == 2.5);
}

TEST_CASE("a shell with n4 = 0 or n4 = n3 is a triangle repeating its third node") {
  const std::string deck = "*KEYWORD\n" + kFourNodes + "*ELEMENT_SHELL\n" + shell8({"1", "1", "1", "2", "3", "0"}) +
                           shell8({"2", "1", "1", "3", "4", "4"}) + shell8({"3", "1", "1", "2", "3"}) +
                           shell8({"4", "1", "1", "2", "3", "4"}) + "*END\n";
  auto d = read_text("triangles", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.shells.size() == 4);
  CHECK(m.shells.nodes[0] == std::array<std::uint32_t, 4>{0, 1, 2, 2});
  CHECK(m.shells.nodes[1] == std::array<std::uint32_t, 4>{0, 2, 3, 3});
  CHECK(m.shells.nodes[2] == std::array<std::uint32_t, 4>{0, 1, 2, 2});  // n4 blank
  CHECK(m.shells.type[0] == ShellType::kTria3);
  CHECK(m.shells.type[1] == ShellType::kTria3);
  CHECK(m.triangle_count() == 3);
  CHECK(m.quad_count() == 1);
}

TEST_CASE("CRLF line endings read like LF and card offsets point at line starts") {
  std::string deck = "*KEYWORD\n" + kFourNodes + "*ELEMENT_SHELL\n" + shell8({"1", "1", "1", "2", "3", "4"}) +
                     "*ELEMENT_SHELL_THICKNESS\n2,1,1,2,3,4\n0.5,0.5,0.5,0.5\n*END\n";
  std::string crlf;
  for (char c : deck) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  auto d = read_text("crlf", crlf);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 4);
  CHECK(m.nodes.y[2] == 1.0);
  CHECK(m.nodes.z[3] == 0.0);
  REQUIRE(m.shells.size() == 2);
  CHECK(m.shells.thickness[1][3] == 0.5);
  for (io::CardRef r : d->source.node_cards) CHECK(crlf[r.offset() - 1] == '\n');
}

TEST_CASE("tabs count as blanks inside fields") {
  const std::string deck = "*KEYWORD\n*NODE\n       1\t            1.5             2.5             3.5\t\n"
                           "2,\t1.0,\t0.0,0.0\n" +
                           node8("3", "1.0", "1.0", "0.0") + "*ELEMENT_SHELL\n" + "       1       1       1\t      2       3\n" +
                           "*END\n";
  auto d = read_text("tabs", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 3);
  CHECK(m.nodes.x[0] == 1.5);
  CHECK(m.nodes.z[0] == 3.5);
  CHECK(m.nodes.x[1] == 1.0);
  REQUIRE(m.shells.size() == 1);
  CHECK(m.shells.is_triangle(0));
}

TEST_CASE("*PARAMETER values resolve &name references anywhere, defined before or after") {
  const std::string deck = "*KEYWORD\n*NODE\n" + node8("1", "&px", "-&px", "0.0") + "2,&px,0.0,0.0\n" +
                           node8("3", "1.0", "&nope", "0.0") + "*PARAMETER\n" + card({{"R px", 10}, {"2.5", 10}}) +
                           "rthick,1.25,inid,7\n" + "*PARAMETER_EXPRESSION\nR expr    2*px\n" + "*SECTION_SHELL\n" +
                           card({{"5", 10}}) + card({{"&thick", 10}}) + "*SECTION_SHELL\n" + card({{"6", 10}}) +
                           card({{"&expr", 10}}) + "*PART\np\n" + card({{"1", 10}, {"5", 10}}) + "*PART\nq\n" +
                           card({{"2", 10}, {"6", 10}}) + "*END\n";
  auto d = read_text("parameters", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const Model& m = d->model;
  REQUIRE(m.nodes.size() == 3);
  CHECK(m.nodes.x[0] == 2.5);
  CHECK(m.nodes.y[0] == -2.5);
  CHECK(m.nodes.x[1] == 2.5);
  CHECK(std::isnan(m.nodes.y[2]));  // unknown parameter: NaN and a warning
  REQUIRE(m.parts.size() == 2);
  CHECK(m.parts[0].thickness == 1.25);
  CHECK(std::isnan(m.parts[1].thickness));  // expressions are not evaluated
  int unresolved = 0;
  for (const Diagnostic& w : d->warnings)
    if (w.message.find("&nope") != std::string::npos || w.message.find("&expr") != std::string::npos) {
      ++unresolved;
      CHECK(w.line > 0);
      CHECK(w.column >= 1);
    }
  CHECK(unresolved == 2);
}

TEST_CASE("*PART blocks hold several parts; option variants skip their extra cards") {
  const std::string deck = "*KEYWORD\n*PART\nfirst part\n" + card({{"1", 10}, {"11", 10}, {"21", 10}}) +
                           "second part\n" + card({{"2", 10}, {"12", 10}, {"22", 10}}) + "*PART_INERTIA\ninertia\n" +
                           card({{"3", 10}, {"13", 10}}) + card({{"0.0", 10}, {"0.0", 10}, {"0.0", 10}, {"1.0", 10}, {"1", 10}}) +
                           card({{"1.0", 10}}) + card({{"0.0", 10}}) + card({{"0.0", 10}}) + "inertia 2\n" +
                           card({{"4", 10}, {"14", 10}}) + card({{"0.0", 10}, {"0.0", 10}, {"0.0", 10}, {"1.0", 10}}) +
                           card({{"1.0", 10}}) + card({{"0.0", 10}}) + "*PART_CONTACT\ncontact\n" + card({{"5", 10}}) +
                           card({{"0.1", 10}}) + "*PART_MOVE\n" + card({{"1", 10}, {"10.0", 10}}) + "*END\n";
  auto d = read_text("parts", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const std::vector<Part>& p = d->model.parts;
  REQUIRE(p.size() == 5);
  CHECK(p[0].label == 1);
  CHECK(p[0].title == "first part");
  CHECK(p[0].section == 11);
  CHECK(p[0].material == 21);
  CHECK(p[1].label == 2);
  CHECK(p[2].label == 3);
  CHECK(p[3].label == 4);
  CHECK(p[3].title == "inertia 2");
  CHECK(p[4].label == 5);
  CHECK(p[4].title == "contact");
}

TEST_CASE("*SECTION_SHELL thickness T1 goes to the parts naming that section") {
  const std::string deck = "*KEYWORD\n" + kFourNodes + "*SECTION_SHELL_TITLE\nsteel sheet\n" +
                           card({{"5", 10}, {"2", 10}, {"", 10}, {"3", 10}, {"", 10}, {"", 10}, {"1", 10}}) +
                           card({{"1.8", 10}, {"1.8", 10}}) + card({{"0.", 10}, {"45.", 10}, {"90.", 10}}) +
                           "second\n" + card({{"6", 10}}) + card({{"0.7", 10}}) + "*PART\nA\n" + card({{"1", 10}, {"5", 10}}) +
                           "B\n" + card({{"2", 10}, {"6", 10}}) + "C\n" + card({{"3", 10}, {"99", 10}}) +
                           "*ELEMENT_SHELL\n" + shell8({"1", "1", "1", "2", "3", "4"}) + shell8({"2", "9", "1", "2", "3", "4"}) +
                           "*END\n";
  auto d = read_text("sections", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const std::vector<Part>& p = d->model.parts;
  REQUIRE(p.size() == 4);
  CHECK(p[0].thickness == 1.8);
  CHECK(p[1].thickness == 0.7);
  CHECK(std::isnan(p[2].thickness));
  // Shells naming an undefined part get a placeholder and a warning.
  CHECK(p[3].label == 9);
  CHECK(d->model.shells.part[1] == 3);
  bool warned = false;
  for (const Diagnostic& w : d->warnings) warned = warned || w.message.find("part 9") != std::string::npos;
  CHECK(warned);
}

TEST_CASE("other element families are kept with their nodes") {
  std::string nodes = "*NODE\n";
  for (int i = 1; i <= 12; ++i) nodes += node8(std::to_string(i), std::to_string(i) + ".0", "0.0", "0.0");
  const std::string deck = "*KEYWORD\n" + nodes + "*ELEMENT_SOLID\n" + shell8({"1", "1", "1", "2", "3", "4", "5", "6", "7", "8"}) +
                           shell8({"2", "1"}) + shell8({"1", "2", "3", "4", "5", "6", "7", "8", "9", "10"}) +
                           "*ELEMENT_BEAM\n" + shell8({"3", "2", "9", "10", "11"}) + "*ELEMENT_DISCRETE\n" +
                           shell8({"4", "3", "11", "0"}) + "*ELEMENT_MASS\n" + card({{"5", 8}, {"12", 8}, {"0.5", 16}}) +
                           "*ELEMENT_SOLID_ORTHO\n" + shell8({"6", "1", "1", "2", "3", "4", "5", "6", "7", "8"}) +
                           card({{"1.0", 16}}) + card({{"0.0", 16}}) + "*ELEMENT_BEAM_PULLEY\n" + shell8({"1", "2", "3"}) +
                           "*END\n";
  auto d = read_text("others", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const OtherElements& o = d->model.others;
  REQUIRE(o.size() == 6);
  CHECK(o.kind_names[o.kind[0]] == "ELEMENT_SOLID");
  CHECK(o.node_begin[1] - o.node_begin[0] == 8);
  CHECK(o.node_begin[2] - o.node_begin[1] == 10);  // two-card solid
  CHECK(o.kind_names[o.kind[2]] == "ELEMENT_BEAM");
  CHECK(o.node_begin[3] - o.node_begin[2] == 3);
  CHECK(o.node_begin[4] - o.node_begin[3] == 1);  // grounded spring
  CHECK(o.nodes[o.node_begin[4]] == 11);           // mass on node 12
  CHECK(o.label[5] == 6);
  bool warned = false;
  for (const Diagnostic& w : d->warnings) warned = warned || w.keyword == "*ELEMENT_BEAM_PULLEY";
  CHECK(warned);
}

TEST_CASE("*INCLUDE reads files relative to the including file, names continued with ' +'") {
  const auto dir = mw::test::output_dir("lsdyna_include");
  using mw::test::lsdyna::write_text;
  write_text(dir / "main.k", "*KEYWORD\n*INCLUDE\nsub/mesh_with_a_rather_long +\n_name.k\n*ELEMENT_SHELL\n" +
                                 shell8({"1", "1", "1", "2", "3", "4"}) + "*END\n");
  write_text(dir / "sub" / "mesh_with_a_rather_long_name.k", "*KEYWORD\n*INCLUDE\nmore/nodes.k\n*PART\nincluded\n" +
                                                                 card({{"1", 10}}) + "*END\n*NODE\n" +
                                                                 node8("77", "0.0", "0.0", "0.0"));
  write_text(dir / "sub" / "more" / "nodes.k", kFourNodes);
  auto d = io::read_deck(dir / "main.k");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  const auto& files = d->source.files;
  REQUIRE(files.size() == 3);
  CHECK(files[1].include_name == "sub/mesh_with_a_rather_long_name.k");
  CHECK(files[1].parent == 0);
  CHECK(files[1].include_line == 3);
  CHECK(files[2].include_name == "more/nodes.k");
  CHECK(files[2].parent == 1);
  CHECK(d->model.nodes.size() == 4);  // node 77 lies after *END: not read
  CHECK(d->model.parts.size() == 1);
  CHECK(d->model.shells.size() == 1);
  CHECK(d->source.node_cards[0].file() == 2);
  CHECK(d->source.shell_cards[0].file() == 0);

  // follow_includes = false keeps the statements and opens nothing.
  auto n = io::read_deck(dir / "main.k", io::DeckFormat::kLsDyna, read_options(false));
  REQUIRE(!n.ok());  // the shell's nodes are in the include
  CHECK(n.error().code == ErrorCode::kReference);
}

TEST_CASE("*INCLUDE_PATH folders are searched for include names") {
  const auto dir = mw::test::output_dir("lsdyna_include_path");
  using mw::test::lsdyna::write_text;
  write_text(dir / "main.k", "*KEYWORD\n*INCLUDE_PATH\nlib\n*INCLUDE\nnodes.k\n*END\n");
  write_text(dir / "lib" / "nodes.k", kFourNodes);
  auto d = io::read_deck(dir / "main.k");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 4);
}

TEST_CASE("keywords are case-insensitive and *END stops the main file") {
  const std::string deck = "*keyword\n*node\n" + node8("1", "0.0", "0.0", "0.0") + node8("2", "1.0", "0.0", "0.0") +
                           node8("3", "1.0", "1.0", "0.0") + "*Element_Shell\n" + shell8({"1", "1", "1", "2", "3"}) +
                           "*end\n*NODE\n" + node8("4", "0.0", "1.0", "0.0");
  auto d = read_text("case", deck);
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 3);
  CHECK(d->model.shells.size() == 1);
}

TEST_CASE("parallel and sequential reads of a multi-chunk deck give the same model") {
  std::string deck = "*KEYWORD\n*NODE\n";
  const int n = 120;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      deck += node8(std::to_string(j * (n + 1) + i + 1), std::to_string(i * 0.5), std::to_string(j * 0.25), "0.0");
  deck += "*ELEMENT_SHELL\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i + 1;
      deck += shell8({std::to_string(j * n + i + 1), "1", std::to_string(a), std::to_string(a + 1),
                      std::to_string(a + n + 2), std::to_string(a + n + 1)});
    }
  deck += "*END\n";
  REQUIRE(deck.size() > 1'000'000);  // several parse chunks
  auto p = read_text("determinism_p", deck, "deck.k", read_options(true, true));
  auto s = read_text("determinism_s", deck, "deck.k", read_options(true, false));
  REQUIRE(p.ok());
  REQUIRE(s.ok());
  CHECK(p->model.nodes.label == s->model.nodes.label);
  CHECK(p->model.nodes.x == s->model.nodes.x);
  CHECK(p->model.nodes.y == s->model.nodes.y);
  CHECK(p->model.shells.nodes == s->model.shells.nodes);
  CHECK(p->model.shells.label == s->model.shells.label);
  CHECK(p->model.nodes.size() == static_cast<std::size_t>((n + 1) * (n + 1)));
  CHECK(p->model.shells.size() == static_cast<std::size_t>(n * n));
  CHECK(node_of(p->model, 5) == 4);
}

TEST_CASE("comment and blank lines inside large node and shell blocks leave no gaps") {
  // Enough cards for several parse chunks, with comments and blank lines at irregular places
  // (including chunk starts and ends): the same model as without them, cards at their lines.
  const int n = 30000;
  std::string plain = "*KEYWORD\n*NODE\n", noisy = plain;
  for (int i = 1; i <= n; ++i) {
    const std::string c =
        node8(std::to_string(i), std::to_string(i % 97) + ".25", std::to_string(i / 97) + ".5", "0.");
    plain += c;
    if (i % 1013 == 0 || i % 4099 == 1) noisy += "$ comment " + std::to_string(i) + "\n";
    if (i % 2027 == 0) noisy += "   \n";
    noisy += c;
  }
  plain += "*ELEMENT_SHELL\n";
  noisy += "*ELEMENT_SHELL\n";
  for (int e = 1; e < n / 2; ++e) {
    const std::string c = shell8({std::to_string(e), "1", std::to_string(e), std::to_string(e + 1),
                                  std::to_string(e + 98), std::to_string(e + 97)});
    plain += c;
    if (e % 877 == 0) noisy += "$\n";
    if (e % 3001 == 0) noisy += "\t\n";
    noisy += c;
  }
  plain += "*END\n";
  noisy += "*END\n";
  auto a = read_text("gaps_plain", plain);
  auto b = read_text("gaps_noisy", noisy);
  REQUIRE_MESSAGE(a.ok(), (a.ok() ? "" : a.error().to_string()));
  REQUIRE_MESSAGE(b.ok(), (b.ok() ? "" : b.error().to_string()));
  CHECK(b->model.nodes.label == a->model.nodes.label);
  CHECK(b->model.nodes.x == a->model.nodes.x);
  CHECK(b->model.nodes.y == a->model.nodes.y);
  CHECK(b->model.shells.label == a->model.shells.label);
  CHECK(b->model.shells.nodes == a->model.shells.nodes);
  REQUIRE(b->source.node_cards.size() == static_cast<std::size_t>(n));
  const std::string_view text = b->source.files[0].view();
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < b->model.nodes.size(); ++i) {
    const std::string id = std::to_string(b->model.nodes.label[i]);
    wrong += text.substr(b->source.node_cards[i].offset(), 8) != std::string(8 - id.size(), ' ') + id;
  }
  for (std::size_t e = 0; e < b->model.shells.size(); ++e) {
    const std::string id = std::to_string(b->model.shells.label[e]);
    wrong += text.substr(b->source.shell_cards[e].offset(), 8) != std::string(8 - id.size(), ' ') + id;
  }
  CHECK(wrong == 0);
}
