// The bytes of a fresh export (io::export_deck, every cross-format convert) against golden
// hashes taken from the exporters before their preparation and block pipeline were made
// parallel (issue 13): every format, on hand-built models (no generator, so the goldens only
// move when an exporter does) and on real decks, plus the exact error of each export check.
// A change to what an exporter writes on purpose updates the table below (the failing check
// prints the new hash).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/io/deck_io.h"
#include "core/io/format_api.h"
#include "tests/support/test_paths.h"

using namespace mw;

namespace {

constexpr io::DeckFormat kFormats[] = {io::DeckFormat::kLsDyna, io::DeckFormat::kRadioss, io::DeckFormat::kNastran,
                                       io::DeckFormat::kAbaqus};

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string hex(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

Result<std::string> export_text(const Model& m, io::DeckFormat f) {
  const io::ExportOptions opt;
  io::WriteReport rep;
  switch (f) {
    case io::DeckFormat::kLsDyna: return io::lsdyna::export_text(m, opt, rep);
    case io::DeckFormat::kRadioss: return io::radioss::export_text(m, opt, rep);
    case io::DeckFormat::kNastran: return io::nastran::export_text(m, opt, rep);
    case io::DeckFormat::kAbaqus: return io::abaqus::export_text(m, opt, rep);
  }
  return make_error(ErrorCode::kInternal, "format");
}

// "<size> <hash>" of the deck export_deck writes, and of its warnings (their order too), after
// checking that export_text returns the same text.
std::string export_signature(const Model& m, io::DeckFormat f, const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / (std::string("deck_") + io::format_name(f));
  Result<io::WriteReport> w = io::export_deck(m, f, path);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  const std::string file = read_file(path);
  Result<std::string> text = export_text(m, f);
  REQUIRE(text.ok());
  CHECK(file == *text);
  std::string warnings;
  for (const Diagnostic& d : w->warnings) warnings += d.keyword + ": " + d.message + "\n";
  return std::to_string(file.size()) + " " + hex(fnv1a(file)) + " " + hex(fnv1a(warnings));
}

// Nodes on a bent grid, shells over its cells: quads, triangle pairs every 11th cell, parts
// interleaved (so the per-part groups are not runs of the model order), in several blocks of
// the export pipeline. `odd` adds what the plain model lacks: entities without labels, wide
// labels, deleted shells, own corner thicknesses, offsets, second-order shells, a part of
// other elements only, a part without thickness and one without material.
Model grid_model(bool odd) {
  Model m;
  constexpr int kI = 230, kJ = 200;
  for (int j = 0; j < kJ; ++j)
    for (int i = 0; i < kI; ++i) {
      const double x = i * 0.37 + j * 1e-3, y = j * 0.5123 - 7.0, z = ((i * j) % 97) * 0.0125 - (i % 5) * 1.0 / 3.0;
      const int k = j * kI + i;
      m.nodes.add(1000 + 3 * static_cast<Label>(k), x, y, z);
    }
  const std::uint32_t steel = m.materials.add(7, "*MAT_ELASTIC", "steel");
  m.materials.density[steel] = 7.85e-9;
  m.materials.youngs_modulus[steel] = 210000.0;
  m.materials.poisson_ratio[steel] = 0.3;
  const std::uint32_t alu = m.materials.add(9, "*MAT_PIECEWISE_LINEAR_PLASTICITY", "alu 6061");
  m.materials.density[alu] = 2.7e-9;
  m.materials.youngs_modulus[alu] = 70000.0;
  m.materials.poisson_ratio[alu] = 0.33;
  constexpr int kParts = 7;
  for (int p = 0; p < kParts; ++p) {
    Part part;
    part.label = 100 + p;
    part.title = "part " + std::to_string(p);
    part.thickness = 0.5 + 0.25 * p;
    part.section = 10 + p % 4;
    part.material = p % 2 ? 9 : 7;
    part.material_index = p % 2 ? alu : steel;
    m.parts.push_back(part);
  }
  Label next = 50000;
  for (int j = 0; j + 1 < kJ; ++j)
    for (int i = 0; i + 1 < kI; ++i) {
      const int c = j * (kI - 1) + i;
      const auto n = [&](int di, int dj) { return static_cast<std::uint32_t>((j + dj) * kI + i + di); };
      const std::uint32_t part = static_cast<std::uint32_t>((c / 1500 + c % 3) % kParts);
      if (c % 11 == 0) {
        m.shells.add(next++, part, {n(0, 0), n(1, 0), n(1, 1), n(1, 1)}, ShellType::kTria3);
        m.shells.add(next++, part, {n(0, 0), n(1, 1), n(0, 1), n(0, 1)}, ShellType::kTria3);
      } else {
        m.shells.add(next++, part, {n(0, 0), n(1, 0), n(1, 1), n(0, 1)}, ShellType::kQuad4);
      }
    }
  if (!odd) return m;
  Shells& sh = m.shells;
  sh.thickness.assign(sh.size(), {NAN, NAN, NAN, NAN});
  sh.offset.assign(sh.size(), NAN);
  sh.midside.assign(sh.size(), {kNoIndex, kNoIndex, kNoIndex, kNoIndex});
  for (std::size_t e = 0; e < sh.size(); e += 97) sh.thickness[e] = {1.25, 1.5, 1.75, 2.0};
  for (std::size_t e = 3; e < sh.size(); e += 89) sh.thickness[e] = {0.8, 0.8, 0.8, 0.8};
  for (std::size_t e = 5; e < sh.size(); e += 101) sh.offset[e] = -0.3125;
  for (std::size_t e = 7; e < sh.size(); e += 1009) sh.flags[e] |= kShellDeleted;
  for (std::size_t e = 11; e < sh.size(); e += 2003)
    if (!sh.is_triangle(e)) {
      sh.type[e] = ShellType::kQuad8;
      sh.midside[e] = {sh.nodes[e][0], sh.nodes[e][1], sh.nodes[e][2], sh.nodes[e][3]};
    }
  for (std::size_t e = 13; e < sh.size(); e += 4001) sh.label[e] = kNoLabel;
  for (std::size_t i = 17; i < m.nodes.size(); i += 5003) m.nodes.label[i] = kNoLabel;
  m.nodes.label[19] = 1'234'567'890;  // wider than 8 columns
  m.nodes.x[23] = 1.0 / 3.0;
  m.nodes.y[23] = -123456789.123456789;
  m.nodes.z[23] = 1e-300;
  m.parts[2].thickness = NAN;
  m.parts[4].material = kNoLabel;
  m.parts[4].material_index = kNoIndex;
  Part beams;
  beams.label = 300;
  beams.title = "beams only";
  beams.thickness = 1.0;
  m.parts.push_back(beams);
  const std::uint32_t ends[2] = {0, 1};
  m.others.add(900000, m.others.kind_index("ELEMENT_BEAM"), static_cast<std::uint32_t>(m.parts.size() - 1), ends);
  return m;
}

struct Golden {
  const char* model;
  io::DeckFormat format;
  const char* signature;
};

// Size, FNV-1a of the deck, FNV-1a of its warnings: the exporters of 2026-12-25 before the
// parallel preparation (commit 935d86d).
constexpr Golden kGoldens[] = {
    {"grid", io::DeckFormat::kLsDyna, "5060325 c7c2af359664acba 609e01576a994fd8"},
    {"grid", io::DeckFormat::kRadioss, "5722306 0287e87470b5725e 68a88885a3228829"},
    {"grid", io::DeckFormat::kNastran, "7276028 feb6f9dc8db9e1eb c0b79e187c683713"},
    {"grid", io::DeckFormat::kAbaqus, "3869813 b1025a23f1c44e11 da6eb781d0797d7f"},
    {"grid odd", io::DeckFormat::kLsDyna, "14803788 d40d7e962b2d9a17 3efea7828b18d06d"},
    {"grid odd", io::DeckFormat::kRadioss, "5775038 4202e70f076a14d0 7a91329f3d2e52f2"},
    {"grid odd", io::DeckFormat::kNastran, "7352283 5bf4b67477a9c39e f7c82f3ebd89db59"},
    {"grid odd", io::DeckFormat::kAbaqus, "3868542 0066d14d71af974f 2062c71acee672f9"},
    {"lsdyna/car6_crash.k", io::DeckFormat::kLsDyna, "268446 b848b24f97e00e4d 852cbd8453326e51"},
    {"lsdyna/car6_crash.k", io::DeckFormat::kRadioss, "225303 2247fdd726c79546 5ee39adfe185d4b9"},
    {"lsdyna/car6_crash.k", io::DeckFormat::kNastran, "281297 48c6998eae971857 1f9895d073dbb2e5"},
    {"lsdyna/car6_crash.k", io::DeckFormat::kAbaqus, "97748 0df1df0bbe700c67 383f20294fb2461e"},
    {"lsdyna/501_RIG_BAR_roof_crush_platen5.key", io::DeckFormat::kLsDyna, "2325033 518e6abb7e207f7c 53624b60410ee709"},
    {"lsdyna/501_RIG_BAR_roof_crush_platen5.key", io::DeckFormat::kRadioss, "2678530 5b8a6dbd0d17fe43 682f29c0482d9a15"},
    {"lsdyna/501_RIG_BAR_roof_crush_platen5.key", io::DeckFormat::kNastran, "3404050 811439995c2ef0f6 7d144c29512e3c66"},
    {"lsdyna/501_RIG_BAR_roof_crush_platen5.key", io::DeckFormat::kAbaqus, "1942228 4a4efa698c57d31f f4df10c92c65b21e"},
    {"lsdyna/belted_dummy.k", io::DeckFormat::kLsDyna, "246499 5398358d95043ee0 29117830a89de392"},
    {"lsdyna/belted_dummy.k", io::DeckFormat::kRadioss, "253222 cf81db12e65217fb bfadb49840922978"},
    {"lsdyna/belted_dummy.k", io::DeckFormat::kNastran, "326656 d0f39b3b76e89656 85093448c388351e"},
    {"lsdyna/belted_dummy.k", io::DeckFormat::kAbaqus, "152047 1d97eec5633f54e9 48decd5801a191bd"},
    {"radioss/SEAT_ADYREL_0000.rad", io::DeckFormat::kLsDyna, "556572 c976192f6438aa13 59432ff5504beedf"},
    {"radioss/SEAT_ADYREL_0000.rad", io::DeckFormat::kRadioss, "640022 1ac27e30a7de0d68 6f31f68d80b322f8"},
    {"radioss/SEAT_ADYREL_0000.rad", io::DeckFormat::kNastran, "812580 55ed7a609c2dc6f2 e2456bc7e849ed47"},
    {"radioss/SEAT_ADYREL_0000.rad", io::DeckFormat::kAbaqus, "470403 e148e427a6319e70 f3c2b3184f05d3b1"},
    {"nastran/dummy_wing_metallic.bdf", io::DeckFormat::kLsDyna, "243215 0a49b0cb3f7e8bbc b1b5894a2d3b2a13"},
    {"nastran/dummy_wing_metallic.bdf", io::DeckFormat::kRadioss, "287570 f097772d76440da2 2a87262c3dd2f109"},
    {"nastran/dummy_wing_metallic.bdf", io::DeckFormat::kNastran, "316927 286f7bc4b64a0ca5 98df936338c65818"},
    {"nastran/dummy_wing_metallic.bdf", io::DeckFormat::kAbaqus, "170916 c8b946a5bf0905d3 a1423106f32b9391"},
    {"nastran/Bulk_DFEM.bdf", io::DeckFormat::kLsDyna, "2754872 ff7c9ada3d97fe6c 70a56244a7f65f40"},
    {"nastran/Bulk_DFEM.bdf", io::DeckFormat::kRadioss, "2757342 dcb25c3de0a232bd efea7d75304da359"},
    {"nastran/Bulk_DFEM.bdf", io::DeckFormat::kNastran, "3708013 0af70d17bf77a993 2cad18b2524b8e50"},
    {"nastran/Bulk_DFEM.bdf", io::DeckFormat::kAbaqus, "1896396 60274fc14e5ef4e1 ce75547d8a16d6b0"},
    {"abaqus/shell4.inp", io::DeckFormat::kLsDyna, "42671 401af0c70b23c6e8 0a7bf5f2a4be86f6"},
    {"abaqus/shell4.inp", io::DeckFormat::kRadioss, "48804 69339829a41031bf 357351e0b858d389"},
    {"abaqus/shell4.inp", io::DeckFormat::kNastran, "69699 3e550f5749de06b7 3ab954603149ea40"},
    {"abaqus/shell4.inp", io::DeckFormat::kAbaqus, "23595 05f9feb3d1dd0ad3 1d7eadb95a0714e9"},
};

void check_golden(const std::string& what, const Model& m, const std::filesystem::path& dir) {
  for (io::DeckFormat f : kFormats) {
    INFO(what << " -> " << std::string(io::format_name(f)));
    const std::string got = export_signature(m, f, dir);
    const Golden* want = nullptr;
    for (const Golden& g : kGoldens)
      if (what == g.model && g.format == f) want = &g;
    if (want == nullptr) {
      std::printf("    {\"%s\", io::DeckFormat::k%s, \"%s\"},\n", what.c_str(),
                  f == io::DeckFormat::kLsDyna    ? "LsDyna"
                  : f == io::DeckFormat::kRadioss ? "Radioss"
                  : f == io::DeckFormat::kNastran ? "Nastran"
                                                  : "Abaqus",
                  got.c_str());
      FAIL_CHECK("no golden signature");
      continue;
    }
    CHECK(got == want->signature);
  }
}

}  // namespace

TEST_CASE("fresh exports are byte for byte the goldens: hand-built models") {
  const std::filesystem::path dir = test::output_dir("export_golden_models");
  check_golden("grid", grid_model(false), dir);
  check_golden("grid odd", grid_model(true), dir);
}

TEST_CASE("fresh exports are byte for byte the goldens: real decks") {
  const std::filesystem::path dir = test::output_dir("export_golden_decks");
  for (const char* rel : {"lsdyna/car6_crash.k", "lsdyna/501_RIG_BAR_roof_crush_platen5.key", "lsdyna/belted_dummy.k",
                          "radioss/SEAT_ADYREL_0000.rad", "nastran/dummy_wing_metallic.bdf", "nastran/Bulk_DFEM.bdf",
                          "abaqus/shell4.inp"}) {
    Result<io::Deck> deck = io::read_deck(test::model_path(rel));
    REQUIRE_MESSAGE(deck.ok(), rel);
    check_golden(rel, deck->model, dir);
  }
}

TEST_CASE("export checks name the first offending entity, as before") {
  const std::filesystem::path dir = test::output_dir("export_golden_errors");
  const auto error_of = [&](const Model& m, io::DeckFormat f) {
    Result<io::WriteReport> w = io::export_deck(m, f, dir / "bad");
    CHECK(std::filesystem::exists(dir / "bad") == w.ok());  // a failed export leaves nothing
    std::filesystem::remove(dir / "bad");
    return w.ok() ? std::string("ok") : w.error().message;
  };
  {
    Model m = grid_model(false);
    m.nodes.x[40000] = NAN;
    m.nodes.z[30000] = INFINITY;
    CHECK(error_of(m, io::DeckFormat::kNastran) ==
          "node 91000 has a coordinate that is not a finite number (z = inf)");
    CHECK(error_of(m, io::DeckFormat::kAbaqus) ==
          "node 91000 has a coordinate that is not a finite number (z = inf)");
    CHECK(error_of(m, io::DeckFormat::kRadioss) == "node 91000 has a non-finite coordinate");
    CHECK(error_of(m, io::DeckFormat::kLsDyna) == "ok");  // written as 0, with a warning
  }
  {
    Model m = grid_model(false);
    m.nodes.label[30000] = m.nodes.label[20000];
    m.nodes.label[35000] = m.nodes.label[10000];
    CHECK(error_of(m, io::DeckFormat::kAbaqus) == "node label 61000 is used twice");
  }
  {
    Model m = grid_model(false);
    m.shells.label[30000] = m.shells.label[20000];
    CHECK(error_of(m, io::DeckFormat::kAbaqus) == "shell label 70000 is used twice");
    m.shells.label[25000] = -5;
    CHECK(error_of(m, io::DeckFormat::kAbaqus) ==
          "shell label -5 cannot be written: Abaqus labels are positive 32-bit integers");
  }
  {
    Model m = grid_model(false);
    m.nodes.label[33333] = 0;
    m.nodes.label[22222] = Label{1} << 40;
    CHECK(error_of(m, io::DeckFormat::kAbaqus) ==
          "node label 1099511627776 cannot be written: Abaqus labels are positive 32-bit integers");
    CHECK(error_of(m, io::DeckFormat::kRadioss) ==
          "node label 1099511627776 does not fit the 10-column id field of Radioss");
  }
  {
    Model m = grid_model(false);
    m.shells.label[12345] = Label{1} << 40;
    CHECK(error_of(m, io::DeckFormat::kRadioss) ==
          "shell label 1099511627776 does not fit the 10-column id field of Radioss");
  }
  {
    Model m = grid_model(false);
    m.shells.part[30000] = 99;
    m.shells.nodes[20000][2] = 9'999'999;
    CHECK(error_of(m, io::DeckFormat::kRadioss) == "shell 70000 names a node index beyond the node arrays");
    CHECK(error_of(m, io::DeckFormat::kNastran) == "shell 70000 names a node that does not exist");
    CHECK(error_of(m, io::DeckFormat::kAbaqus) == "shell 70000 names a node index beyond the nodes");
    CHECK(error_of(m, io::DeckFormat::kLsDyna) == "a shell names a node index out of range");
    m.shells.nodes[20000][2] = 0;
    CHECK(error_of(m, io::DeckFormat::kRadioss) == "shell 80000 has no valid part");
    CHECK(error_of(m, io::DeckFormat::kNastran) == "shell 80000 has no part");
  }
}
