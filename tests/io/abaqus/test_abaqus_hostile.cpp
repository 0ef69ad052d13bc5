// Hostile and damaged Abaqus decks: unknown element types warned about, truncated files and
// element records cut before their node list, number messages that say why a field was
// refused, deck text quoted and escaped, nodes placed beyond double range.
#include <doctest/doctest.h>

#include <limits>
#include <string>

#include "core/io/format_api.h"
#include "tests/io/abaqus/abaqus_test_util.h"

using namespace mw;
using namespace mw::test;

namespace {

const std::string kNodes = "*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 1., 1., 0.\n4, 0., 1., 0.\n";

bool any_warning_with(const io::Deck& d, const std::string& words) { return has_warning(d, words); }

}  // namespace

TEST_CASE("an unknown element type is kept, written back unchanged and warned about once") {
  const std::string deck = kNodes + "*ELEMENT, TYPE=XYZ9, ELSET=ODD\n1, 1, 2, 3\n2, 2, 3, 4\n"
                                    "*ELEMENT, TYPE=xyz9\n3, 1, 3, 4\n*ELEMENT, TYPE=S4\n4, 1, 2, 3, 4\n";
  auto d = read_abaqus(deck, "abaqus_unknown_type");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.shells.size() == 1);
  CHECK(d->model.others.size() == 3);
  CHECK(has_warning(*d, "deck.inp:6:1: warning: *ELEMENT: element type 'XYZ9' is not known"));
  int count = 0;
  for (const Diagnostic& w : d->warnings) count += w.message.find("is not known") != std::string::npos;
  CHECK(count == 1);
  const std::filesystem::path out = output_dir("abaqus_unknown_type_out") / "deck.inp";
  Result<io::WriteReport> w = io::write_deck(*d, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(read_text(out) == deck);
}

TEST_CASE("a file cut inside a data line is warned about as truncated") {
  auto cut = read_abaqus(kNodes + "*ELEMENT, TYPE=S4\n1, 1, 2, 3, 4\n2, 1, 2, 3, 4", "abaqus_cut");
  REQUIRE_MESSAGE(cut.ok(), (cut.ok() ? "" : cut.error().to_string()));
  CHECK(has_warning(*cut, "deck.inp:8:1: warning: *ELEMENT: the file ends inside a data line"));
  CHECK(has_warning(*cut, "it looks truncated"));

  auto nodes = read_abaqus("*NODE\n1, 0., 0., 0.\n2, 1., 0.", "abaqus_cut_nodes");
  REQUIRE(nodes.ok());
  CHECK(has_warning(*nodes, "deck.inp:3:1: warning: *NODE: the file ends inside a data line"));

  // A complete deck, or one whose last line is a keyword or a comment, gets no such warning.
  for (const std::string& whole : {kNodes + "*ELEMENT, TYPE=S4\n1, 1, 2, 3, 4\n",
                                   kNodes + "*ELEMENT, TYPE=S4\n1, 1, 2, 3, 4\n*END STEP",
                                   kNodes + "*ELEMENT, TYPE=S4\n1, 1, 2, 3, 4\n** done"}) {
    auto d = read_abaqus(whole, "abaqus_whole");
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    CHECK_FALSE(any_warning_with(*d, "truncated"));
  }
}

TEST_CASE("an element record cut before its node list is an error") {
  // Shells already were; other known types now too (no continuation comma, too few nodes).
  Error shell = read_error(kNodes + "*ELEMENT, TYPE=S4R\n1, 1, 2\n", "abaqus_cut_shell");
  CHECK(shell.line == 7);
  CHECK(shell.message.find("truncated data line: node field 3 of 4 is missing") != std::string::npos);

  Error solid = read_error(kNodes + "*ELEMENT, TYPE=C3D4\n1, 1, 2, 3\n", "abaqus_cut_solid");
  CHECK(solid.line == 7);
  CHECK(solid.column == 11);
  CHECK(solid.message.find("truncated data line: element '1' has 3 node fields; this type takes 4") !=
        std::string::npos);

  // Continued over lines, blank fields of springs, and a connector grounded at its end still read.
  auto ok = read_abaqus(kNodes +
                            "*ELEMENT, TYPE=C3D4\n1, 1, 2,\n 3, 4\n*ELEMENT, TYPE=SPRING2\n2, 1, ,\n"
                            "*ELEMENT, TYPE=CONN3D2\n3, 1\n",
                        "abaqus_cut_ok");
  REQUIRE_MESSAGE(ok.ok(), (ok.ok() ? "" : ok.error().to_string()));
  CHECK(ok->model.others.size() == 3);
}

TEST_CASE("the shared Abaqus decks get no truncation or unknown type warning") {
  for (const char* name : {"edgeload.inp", "shell4.inp"}) {
    CAPTURE(name);
    auto d = io::read_deck(model_path(std::string("abaqus/") + name));
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    CHECK_FALSE(any_warning_with(*d, "truncated"));
    CHECK_FALSE(any_warning_with(*d, "is not known"));
  }
}

TEST_CASE("number fields say out of range or not a number, with the text quoted and escaped") {
  struct Case {
    std::string deck;
    const char* words;
  };
  const Case cases[] = {
      {"*NODE\n1, 1e400, 0., 0.\n", "field 2 (x coordinate): '1e400' is out of range"},
      {"*NODE\n1, 0., -1e999, 0.\n", "field 3 (y coordinate): '-1e999' is out of range"},
      {"*NODE\n1, 0., abc, 0.\n", "field 3 (y coordinate): 'abc' is not a number"},
      {"*NODE\n9223372036854775808, 0., 0., 0.\n",
       "node label '9223372036854775808' is out of range (labels are positive 32-bit integers)"},
      {"*NODE\n3000000000, 0., 0., 0.\n", "node label '3000000000' is out of range"},
      {"*NODE\nx1, 0., 0., 0.\n", "node label 'x1' is not a positive 32-bit integer"},
      {kNodes + "*ELEMENT, TYPE=S4\n1, 1, 2, 3, 4\x01\n",
       "element 1: node field 4 '4\\x01' is not a positive 32-bit integer (a node label)"},
      {kNodes + "*ELEMENT, TYPE=S4\n" + std::string(300, '9') + ", 1, 2, 3, 4\n", "... (300 bytes) is out of range"},
      {"*NSET, NSET=A\n1, 99999999999\n", "'99999999999' is out of range"},
      {"*NODE\n1, 0., 0., 0.\n*PART, NAME=P\n*END PART\n*ASSEMBLY, NAME=A\n*INSTANCE, NAME=I, PART=P\n1e400, 0., 0.\n",
       "field 1: '1e400' is out of range"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.words);
    Error e = read_error(c.deck, "abaqus_numbers");
    CHECK(e.message.find(c.words) != std::string::npos);
    CHECK(e.message.size() < 200);
  }
  // Underflow reads as 0.
  auto tiny = read_abaqus("*NODE\n1, 1e-400, 0., 0.\n", "abaqus_underflow");
  REQUIRE_MESSAGE(tiny.ok(), (tiny.ok() ? "" : tiny.error().to_string()));
  CHECK(tiny->model.nodes.x[0] == 0.0);
  // Warnings quote deck text escaped too.
  auto warn = read_abaqus(kNodes + "*MATERIAL, NAME=M\n*DENSITY\n1e999\n", "abaqus_number_warning");
  REQUIRE(warn.ok());
  CHECK(has_warning(*warn, "density '1e999' is out of range; material 'M' has no density"));
  auto names = read_abaqus(kNodes + "*SHELL SECTION, ELSET=E\x01\xc3, MATERIAL=M\n1.\n", "abaqus_name_warning");
  REQUIRE(names.ok());
  CHECK(has_warning(*names, "element set 'E\\x01\\xc3' is not defined"));
}

TEST_CASE("a node placed beyond double range by its instance is an error at its line, not at export") {
  const std::string deck =
      "*PART, NAME=P\n*NODE\n1, 0., 0., 0.\n2, 1.7e308, 0., 0.\n*END PART\n"
      "*ASSEMBLY, NAME=A\n*INSTANCE, NAME=I, PART=P\n1.7e308, 0., 0.\n*END INSTANCE\n*END ASSEMBLY\n";
  Error e = read_error(deck, "abaqus_far_instance");
  CHECK(e.line == 4);
  CHECK(e.message.find("node 2: placed by its instance it lies beyond the range of a double") != std::string::npos);

  Model m;
  m.nodes.label = {5};
  m.nodes.x = {std::numeric_limits<double>::quiet_NaN()};
  m.nodes.y = {0.0};
  m.nodes.z = {-std::numeric_limits<double>::infinity()};
  m.nodes.flags = {0};
  io::WriteReport report;
  Result<std::string> text = io::abaqus::export_text(m, {}, report);
  REQUIRE_FALSE(text.ok());
  CHECK(text.error().message == "node 5 has a coordinate that is not a finite number (x = nan, z = -inf)");
}

TEST_CASE("a node moved to a non-finite position fails write-back at its line") {
  auto d = read_abaqus(kNodes + "*ELEMENT, TYPE=S4\n1, 1, 2, 3, 4\n", "abaqus_write_nan");
  REQUIRE(d.ok());
  d->model.nodes.y[1] = std::numeric_limits<double>::infinity();
  Result<io::WriteReport> w = io::write_deck(*d, output_dir("abaqus_write_nan_out") / "deck.inp");
  REQUIRE_FALSE(w.ok());
  CHECK(w.error().line == 3);
  CHECK(w.error().keyword == "*NODE");
  CHECK(w.error().message == "node 2 has a coordinate that is not a finite number");
}
