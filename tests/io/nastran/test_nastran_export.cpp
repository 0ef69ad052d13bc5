// export_text: a fresh bulk data deck that reads back as the same model.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/io/format_api.h"
#include "tests/io/nastran/nastran_test_util.h"
#include "tests/support/tolerances.h"

using namespace mw;
using namespace mw::test::nastran;
namespace fs = std::filesystem;

namespace {

// Same labels, positions (to the exporter's precision), connectivity, types and parts.
void check_same_model(const Model& a, const Model& b) {
  REQUIRE(a.nodes.size() == b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    CHECK(a.nodes.label[i] == b.nodes.label[i]);
    CHECK(b.nodes.x[i] == doctest::Approx(a.nodes.x[i]).epsilon(mw::test::kExportRelTol));
    CHECK(b.nodes.y[i] == doctest::Approx(a.nodes.y[i]).epsilon(mw::test::kExportRelTol));
    CHECK(b.nodes.z[i] == doctest::Approx(a.nodes.z[i]).epsilon(mw::test::kExportRelTol));
  }
  REQUIRE(a.shells.size() == b.shells.size());
  for (std::size_t e = 0; e < a.shells.size(); ++e) {
    CHECK(a.shells.label[e] == b.shells.label[e]);
    CHECK(a.shells.type[e] == b.shells.type[e]);
    CHECK(a.parts[a.shells.part[e]].label == b.parts[b.shells.part[e]].label);
    for (int j = 0; j < 4; ++j)
      CHECK(a.nodes.label[a.shells.nodes[e][j]] == b.nodes.label[b.shells.nodes[e][j]]);
  }
  REQUIRE(a.shells.midside.size() == b.shells.midside.size());
  for (std::size_t e = 0; e < a.shells.midside.size(); ++e)
    for (int j = 0; j < 4; ++j) {
      const std::uint32_t ma = a.shells.midside[e][j], mb = b.shells.midside[e][j];
      CHECK((ma == kNoIndex) == (mb == kNoIndex));
      if (ma != kNoIndex && mb != kNoIndex) CHECK(a.nodes.label[ma] == b.nodes.label[mb]);
    }
  REQUIRE(a.parts.size() == b.parts.size());
  for (std::size_t p = 0; p < a.parts.size(); ++p) {
    const std::uint32_t q = b.find_part(a.parts[p].label);
    REQUIRE(q != kNoIndex);
    if (std::isnan(a.parts[p].thickness)) {
      CHECK(std::isnan(b.parts[q].thickness));
    } else {
      CHECK(b.parts[q].thickness == doctest::Approx(a.parts[p].thickness).epsilon(mw::test::kExportRelTol));
    }
  }
}

}  // namespace

TEST_CASE("an exported deck of every shell card type reads back as the same model") {
  auto d = io::read_deck(mw::test::model_path("nastran/dummy_wing_metallic.bdf"));
  REQUIRE(d.ok());
  const fs::path out = mw::test::output_dir("nastran_export") / "wing_export.bdf";
  Result<io::WriteReport> r = io::export_deck(d->model, io::DeckFormat::kNastran, out);
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
  auto back = io::read_deck(out);
  REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
  check_same_model(d->model, back->model);
  const std::string text = slurp(out);
  CHECK(text.rfind("$ Meshwright export\nBEGIN BULK\n", 0) == 0);
  CHECK(text.find("\nENDDATA\n") != std::string::npos);
  CHECK(text.find("\nMAT1           1 ") != std::string::npos);  // the deck's own MAT1 values, no placeholder steel
  CHECK(text.find(" 210000.") == std::string::npos);
}

TEST_CASE("export warns once about the elements it does not write") {
  auto d = io::read_deck(mw::test::model_path("nastran/W1000BOstat.dat"));
  REQUIRE(d.ok());
  io::ExportOptions opt;
  opt.title = "support";
  opt.trailer = "$ trailer line";
  const fs::path out = mw::test::output_dir("nastran_export_others") / "support.bdf";
  Result<io::WriteReport> r = io::export_deck(d->model, io::DeckFormat::kNastran, out, opt);
  REQUIRE(r.ok());
  REQUIRE(r->warnings.size() == 1);
  CHECK(r->warnings[0].message.rfind("541 ", 0) == 0);  // 13 bars + 508 springs + 15 rigid + 5 masses
  auto back = io::read_deck(out);
  REQUIRE(back.ok());
  CHECK(back->model.others.size() == 0);
  CHECK(back->model.nodes.size() == d->model.nodes.size());
  CHECK(slurp(out).find("$ trailer line\nENDDATA\n") != std::string::npos);
}

TEST_CASE("a model made in code exports with labels, thickness and offsets") {
  Model m;
  const std::uint32_t a = m.nodes.add(kNoLabel, 0.0, 0.0, 0.0);
  const std::uint32_t b = m.nodes.add(kNoLabel, 1.0e-3, 0.0, 0.0);
  const std::uint32_t c = m.nodes.add(kNoLabel, 1.0e-3, 2.0 / 3.0, 0.0);
  const std::uint32_t e = m.nodes.add(123456789, -1234.5678901234, 2.0 / 3.0, 1e20);
  Part p;
  p.thickness = 1.75;
  m.parts.push_back(p);
  m.shells.add(kNoLabel, 0, {a, b, c, e}, ShellType::kQuad4);
  m.shells.add(kNoLabel, 0, {a, b, c, c}, ShellType::kQuad4);  // a triangle typed as a quad
  m.shells.thickness.assign(2, {0.5, 0.5, 0.75, 0.75});
  m.shells.offset.assign(2, std::numeric_limits<double>::quiet_NaN());
  m.shells.offset[0] = 0.25;
  io::WriteReport report;
  Result<std::string> text = io::nastran::export_text(m, {}, report);
  REQUIRE(text.ok());
  auto back = read_text(*text);
  REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
  const Model& r = back->model;
  REQUIRE(r.nodes.size() == 4);
  CHECK(r.nodes.label[0] == 123456790);  // new labels go above the largest in use
  CHECK(r.nodes.label[3] == 123456789);
  CHECK(r.nodes.x[3] == doctest::Approx(-1234.5678901234).epsilon(mw::test::kExportRelTol));
  CHECK(r.nodes.z[3] == doctest::Approx(1e20).epsilon(mw::test::kExportRelTol));
  REQUIRE(r.shells.size() == 2);
  CHECK(r.shells.type[1] == ShellType::kTria3);
  CHECK(r.shells.label[1] == r.shells.label[0] + 1);
  REQUIRE(r.shells.thickness.size() == 2);
  CHECK(r.shells.thickness[0][2] == 0.75);
  CHECK(r.shells.offset[0] == 0.25);
  CHECK(std::isnan(r.shells.offset[1]));
  REQUIRE(r.parts.size() == 1);
  CHECK(r.parts[0].thickness == 1.75);
  CHECK(r.parts[0].label == 1);
  CHECK(r.parts[0].material == 1);  // the placeholder MAT1
}
