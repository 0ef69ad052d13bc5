// The exporters' block-parallel node and shell cards (core/io/export_format.h) against the plain
// one-card-at-a-time formatter (ExportOptions::reference_formatting, the code every export used
// before): the same bytes in all four formats, on a generated assembly of several blocks with
// shells the generator never makes (no label, own corner thickness, offsets, second order,
// deleted), and on real decks.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/io/export_format.h"
#include "core/io/format_api.h"
#include "tests/support/test_paths.h"

using namespace mw;

namespace {

Result<std::string> export_text(const Model& m, io::DeckFormat f, bool reference) {
  io::ExportOptions opt;
  opt.reference_formatting = reference;
  io::WriteReport rep;
  switch (f) {
    case io::DeckFormat::kLsDyna: return io::lsdyna::export_text(m, opt, rep);
    case io::DeckFormat::kRadioss: return io::radioss::export_text(m, opt, rep);
    case io::DeckFormat::kNastran: return io::nastran::export_text(m, opt, rep);
    case io::DeckFormat::kAbaqus: return io::abaqus::export_text(m, opt, rep);
  }
  return make_error(ErrorCode::kInternal, "format");
}

void check_identical(const Model& m, const std::string& what) {
  for (io::DeckFormat f : {io::DeckFormat::kLsDyna, io::DeckFormat::kRadioss, io::DeckFormat::kNastran,
                           io::DeckFormat::kAbaqus}) {
    INFO(what << " -> " << io::format_name(f));
    Result<std::string> fast = export_text(m, f, false), reference = export_text(m, f, true);
    REQUIRE_MESSAGE(fast.ok(), (fast.ok() ? "" : fast.error().to_string()));
    REQUIRE(reference.ok());
    CHECK(fast->size() == reference->size());
    CHECK(*fast == *reference);
  }
}

}  // namespace

TEST_CASE("block-parallel export text equals the plain formatter's on a generated assembly") {
  Result<generate::Generated> g =
      generate::generate({.preset = generate::Preset::kAssembly, .target_elements = 40000});
  REQUIRE(g.ok());
  Model& m = g->model;
  REQUIRE(m.shells.size() > 3 * io::kExportItemsPerBlock);
  check_identical(m, "assembly");

  // The cards the generator never makes: a shell and a node without a label, own corner
  // thicknesses (Nastran T1..T4, Radioss mean), offsets, deleted shells, odd coordinates.
  m.shells.thickness.assign(m.shells.size(), {NAN, NAN, NAN, NAN});
  m.shells.offset.assign(m.shells.size(), NAN);
  for (std::size_t e = 0; e < m.shells.size(); e += 97) m.shells.thickness[e] = {1.25, 1.5, 1.75, 2.0};
  for (std::size_t e = 5; e < m.shells.size(); e += 101) m.shells.offset[e] = -0.3125;
  for (std::size_t e = 7; e < m.shells.size(); e += 1009) m.shells.flags[e] |= kShellDeleted;
  m.shells.label[3] = kNoLabel;
  m.nodes.label[11] = kNoLabel;
  m.nodes.x[13] = 1.0 / 3.0;
  m.nodes.y[13] = -123456789.123456789;
  m.nodes.z[13] = 1e-300;
  check_identical(m, "assembly with thickness, offsets, deletions");
}

TEST_CASE("block-parallel export text equals the plain formatter's on real decks") {
  for (const char* rel : {"lsdyna/car6_crash.k", "nastran/wingbox-L2-Order2.bdf", "nastran/dummy_wing_metallic.bdf",
                          "radioss/SEAT_ADYREL_0000.rad", "abaqus/shell4.inp"}) {
    Result<io::Deck> deck = io::read_deck(test::model_path(rel));
    REQUIRE_MESSAGE(deck.ok(), rel);
    check_identical(deck->model, rel);
  }
}

TEST_CASE("export_deck streams the same bytes to its file as export_text returns") {
  // export_deck hands finished blocks to the staged file while later ones are formatted
  // (TextStream); the file must hold exactly the text, and a failed write must leave no file.
  Result<generate::Generated> g =
      generate::generate({.preset = generate::Preset::kAssembly, .target_elements = 40000});
  REQUIRE(g.ok());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "mw_test_export_stream";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (io::DeckFormat f : {io::DeckFormat::kLsDyna, io::DeckFormat::kRadioss, io::DeckFormat::kNastran,
                           io::DeckFormat::kAbaqus}) {
    INFO(io::format_name(f));
    for (const bool reference : {false, true}) {
      Result<std::string> text = export_text(g->model, f, reference);
      REQUIRE(text.ok());
      io::ExportOptions opt;
      opt.reference_formatting = reference;
      const std::filesystem::path path = dir / ("deck_" + std::to_string(static_cast<int>(f)) + ".txt");
      Result<io::WriteReport> w = io::export_deck(g->model, f, path, opt);
      REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
      std::ifstream in(path, std::ios::binary);
      const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      CHECK(file.size() == text->size());
      CHECK(file == *text);
    }
  }
  // A target that cannot be written (a folder): the error, and nothing left beside it.
  const std::filesystem::path folder = dir / "a_folder";
  std::filesystem::create_directories(folder);
  Result<io::WriteReport> w = io::export_deck(g->model, io::DeckFormat::kLsDyna, folder);
  CHECK_FALSE(w.ok());
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  CHECK(entries == 5);  // the four decks and the folder
  std::filesystem::remove_all(dir);
}
