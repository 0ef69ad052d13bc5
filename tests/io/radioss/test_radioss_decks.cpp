// The Radioss reader and writer on every real deck of ../shared/models/radioss.
#include <doctest/doctest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/model/labels.h"
#include "tests/io/radioss/radioss_test_support.h"
#include "tests/support/tolerances.h"

using namespace mw;
using namespace mw::test::rad;

namespace {

// Counts from ../shared/models/SOURCES.md; a deck's includes are counted with it.
struct Expected {
  const char* file;
  std::size_t files;  // the deck and its includes
  std::size_t nodes, quads, trias;
  std::size_t shell_parts;  // distinct part ids of shells
  std::size_t parts;        // /PART definitions
  // Properties of shell parts that give a thickness. SOURCES counts /PROP/SHELL cards ("shell
  // /PROP"); the sled also has two /PROP/SH_ORTH fabrics with a thickness, hence 32, not 30.
  std::size_t shell_props;
  std::size_t solids, beams, springs, trusses;
};

constexpr Expected kDecks[] = {
    {"radioss/Bumper_Beam_AP_meshed_0000.rad", 1, 13832, 13598, 28, 14, 20, 4, 0, 0, 78, 0},
    {"radioss/BOXBEAM_0000.rad", 2, 979, 897, 0, 2, 2, 1, 0, 0, 0, 0},
    {"radioss/TRITUBV4_0000.rad", 2, 498, 0, 900, 1, 1, 1, 0, 0, 0, 0},
    {"radioss/CRA2AV4_0000.rad", 2, 851, 768, 0, 3, 3, 3, 0, 0, 0, 0},
    {"radioss/example_h305_sled_0000.rad", 2, 28381, 20442, 7, 32, 134, 32, 8501, 7, 42, 86},
    {"radioss/Hybrid_III_05TH_0000.rad", 1, 6426, 3276, 7, 23, 117, 23, 2001, 0, 38, 84},
    {"radioss/SEAT_ADYREL_0000.rad", 1, 5342, 4873, 203, 21, 24, 3, 70, 2, 0, 0},
};

Result<io::Deck> read_model(const char* rel, io::ReadOptions opt = {}) {
  return io::read_deck(mw::test::model_path(rel), std::nullopt, opt);
}

std::string stem(const char* rel) { return std::filesystem::path(rel).stem().string(); }

}  // namespace

TEST_CASE("every shared Radioss deck reads with the counts of SOURCES.md") {
  for (const Expected& x : kDecks) {
    CAPTURE(x.file);
    Result<io::Deck> d = read_model(x.file);
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    const Model& m = d->model;
    CHECK(d->source.files.size() == x.files);
    CHECK(m.nodes.size() == x.nodes);
    CHECK(m.quad_count() == x.quads);
    CHECK(m.triangle_count() == x.trias);
    std::set<Label> shell_parts, shell_props;
    for (std::uint32_t p : m.shells.part) {
      shell_parts.insert(m.parts[p].label);
      if (std::isfinite(m.parts[p].thickness)) shell_props.insert(m.parts[p].section);
    }
    CHECK(shell_parts.size() == x.shell_parts);
    CHECK(m.parts.size() == x.parts);
    CHECK(shell_props.size() == x.shell_props);
    CHECK(others_of(m, {"BRICK", "TETRA4", "TETRA10", "PENTA6"}) == x.solids);
    CHECK(others_of(m, {"BEAM"}) == x.beams);
    CHECK(others_of(m, {"SPRING", "RIVET"}) == x.springs);
    CHECK(others_of(m, {"TRUSS"}) == x.trusses);
    CHECK(d->warnings.empty());
    CHECK(d->source.node_cards.size() == m.nodes.size());
    CHECK(d->source.shell_cards.size() == m.shells.size());
  }
}

TEST_CASE("shell parts of the shared decks carry the thickness of their property") {
  Result<io::Deck> box = read_model("radioss/BOXBEAM_0000.rad");
  REQUIRE(box.ok());
  for (const Part& p : box->model.parts) CHECK(p.thickness == 0.913999975);
  Result<io::Deck> bumper = read_model("radioss/Bumper_Beam_AP_meshed_0000.rad");
  REQUIRE(bumper.ok());
  std::set<double> seen;
  for (std::uint32_t p : bumper->model.shells.part) seen.insert(bumper->model.parts[p].thickness);
  CHECK(seen == std::set<double>{1.8, 2.2});
}

TEST_CASE("an include without mesh (qadiags.inc) adds a source file and no entities") {
  Result<io::Deck> d = read_model("radioss/BOXBEAM_0000.rad");
  REQUIRE(d.ok());
  REQUIRE(d->source.files.size() == 2);
  CHECK(d->source.files[1].include_name == "qadiags.inc");
  CHECK(d->source.files[1].parent == 0);
  CHECK(d->source.files[1].include_line == 2276);
  for (const io::CardRef& c : d->source.node_cards) CHECK(c.file() == 0);
}

TEST_CASE("the shared decks round-trip byte for byte, includes too") {
  for (const Expected& x : kDecks) {
    CAPTURE(x.file);
    Result<io::Deck> d = read_model(x.file);
    REQUIRE(d.ok());
    const auto dir = mw::test::output_dir("radioss_roundtrip_" + stem(x.file));
    const auto out = dir / std::filesystem::path(x.file).filename();
    Result<io::WriteReport> w = io::write_deck(*d, out);
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    CHECK(w->files_written.size() == d->source.files.size());
    CHECK(w->nodes_rewritten == 0);
    CHECK(w->shells_rewritten == 0);
    for (const io::SourceFile& f : d->source.files) {
      const auto written = dir / (f.parent < 0 ? out.filename() : std::filesystem::path(f.include_name));
      CAPTURE(written.string());
      CHECK(slurp(written) == f.text);
    }
  }
}

TEST_CASE("moving a few nodes changes exactly those lines and reads back") {
  // The bumper deck has CRLF line ends; the sled moves a node of its dummy include.
  for (const char* rel : {"radioss/Bumper_Beam_AP_meshed_0000.rad", "radioss/example_h305_sled_0000.rad"}) {
    CAPTURE(rel);
    Result<io::Deck> d = read_model(rel);
    REQUIRE(d.ok());
    Model& m = d->model;
    const std::size_t picks[] = {0, m.nodes.size() / 3, m.nodes.size() - 1};
    for (std::size_t i : picks) {
      m.nodes.x[i] += 0.125;
      m.nodes.z[i] = -m.nodes.z[i] * 1.000001 - 1.0 / 3.0;
    }
    const auto dir = mw::test::output_dir("radioss_move_" + stem(rel));
    Result<io::WriteReport> w = io::write_deck(*d, dir / std::filesystem::path(rel).filename());
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    CHECK(w->nodes_rewritten == 3);
    std::set<std::pair<std::uint32_t, std::uint64_t>> expected_lines;
    for (std::size_t i : picks)
      expected_lines.insert({d->source.node_cards[i].file(), d->source.node_cards[i].offset()});
    std::size_t changed = 0;
    for (std::uint32_t f = 0; f < d->source.files.size(); ++f) {
      const io::SourceFile& sf = d->source.files[f];
      const auto written = dir / (sf.parent < 0 ? std::filesystem::path(rel).filename()
                                                : std::filesystem::path(sf.include_name));
      const auto before = lines_of(sf.text), after = lines_of(slurp(written));
      REQUIRE(before.size() == after.size());
      std::uint64_t offset = 0;
      for (std::size_t k = 0; k < before.size(); ++k) {
        if (before[k] != after[k]) {
          ++changed;
          CHECK(expected_lines.count({f, offset}) == 1);
          CHECK(after[k].size() == before[k].size());  // same 10 + 3 x 20 layout, same line break
        }
        offset += before[k].size();
      }
    }
    CHECK(changed == 3);
    Result<io::Deck> back = io::read_deck(dir / std::filesystem::path(rel).filename());
    REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
    for (std::size_t i : picks) {
      CHECK(back->model.nodes.label[i] == m.nodes.label[i]);
      CHECK(back->model.nodes.x[i] == m.nodes.x[i]);
      CHECK(back->model.nodes.y[i] == m.nodes.y[i]);
      CHECK(back->model.nodes.z[i] == m.nodes.z[i]);
    }
  }
}

TEST_CASE("deleting a shell of a shared deck removes exactly its line") {
  Result<io::Deck> d = read_model("radioss/SEAT_ADYREL_0000.rad");
  REQUIRE(d.ok());
  Model& m = d->model;
  std::uint32_t tria = kNoIndex;
  for (std::size_t e = 0; e < m.shells.size() && tria == kNoIndex; ++e)
    if (m.shells.is_triangle(e)) tria = static_cast<std::uint32_t>(e);
  REQUIRE(tria != kNoIndex);
  m.shells.flags[tria] |= kShellDeleted;
  m.shells.flags[7] |= kShellDeleted;
  const auto dir = mw::test::output_dir("radioss_delete_seat");
  Result<io::WriteReport> w = io::write_deck(*d, dir / "SEAT_ADYREL_0000.rad");
  REQUIRE(w.ok());
  CHECK(w->shells_deleted == 2);
  std::string expected = d->source.files[0].text;
  std::vector<std::uint64_t> cut = {d->source.shell_cards[7].offset(), d->source.shell_cards[tria].offset()};
  std::sort(cut.rbegin(), cut.rend());
  for (std::uint64_t off : cut) expected.erase(off, expected.find('\n', off) + 1 - off);
  CHECK(slurp(dir / "SEAT_ADYREL_0000.rad") == expected);
  Result<io::Deck> back = io::read_deck(dir / "SEAT_ADYREL_0000.rad");
  REQUIRE(back.ok());
  CHECK(back->model.shells.size() == m.shells.size() - 2);
  CHECK(back->model.triangle_count() == m.triangle_count());
}

TEST_CASE("nodes and shells added to a shared deck read back") {
  Result<io::Deck> d = read_model("radioss/CRA2AV4_0000.rad");
  REQUIRE(d.ok());
  Model& m = d->model;
  const Label max_node = *std::max_element(m.nodes.label.begin(), m.nodes.label.end());
  // New element labels go above every element label (shells and other elements alike).
  const Label max_shell = std::max(*std::max_element(m.shells.label.begin(), m.shells.label.end()),
                                   *std::max_element(m.others.label.begin(), m.others.label.end()));
  const std::uint32_t a = m.nodes.add(kNoLabel, 10, 20, 30.5);
  const std::uint32_t b = m.nodes.add(kNoLabel, 11, 21, 31.5);
  d->source.node_cards.resize(m.nodes.size());
  const std::uint32_t part = m.shells.part[0];
  m.shells.add(kNoLabel, part, {m.shells.nodes[0][0], m.shells.nodes[0][1], a, b}, ShellType::kQuad4);
  m.shells.add(kNoLabel, part, {a, b, m.shells.nodes[0][2], m.shells.nodes[0][2]}, ShellType::kTria3);
  d->source.shell_cards.resize(m.shells.size());
  const auto dir = mw::test::output_dir("radioss_add_cra2av4");
  Result<io::WriteReport> w = io::write_deck(*d, dir / "CRA2AV4_0000.rad");
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(w->nodes_added == 2);
  CHECK(w->shells_added == 2);
  Result<io::Deck> back = io::read_deck(dir / "CRA2AV4_0000.rad");
  REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
  const Model& r = back->model;
  CHECK(r.nodes.size() == m.nodes.size());
  const std::uint32_t na = node_index(r, max_node + 1), nb = node_index(r, max_node + 2);
  REQUIRE(na != kNoIndex);
  REQUIRE(nb != kNoIndex);
  CHECK(r.nodes.z[na] == 30.5);
  CHECK(r.nodes.y[nb] == 21.0);
  const std::uint32_t q = shell_index(r, max_shell + 1), t = shell_index(r, max_shell + 2);
  REQUIRE(q != kNoIndex);
  REQUIRE(t != kNoIndex);
  CHECK(r.shells.nodes[q][2] == na);
  CHECK(r.shells.nodes[q][3] == nb);
  CHECK(r.shells.is_triangle(t));
  CHECK(r.parts[r.shells.part[q]].label == m.parts[part].label);
  CHECK(r.quad_count() == m.quad_count());
  CHECK(r.triangle_count() == m.triangle_count());
}

TEST_CASE("export_text of each shared deck reads back as the same shell model") {
  for (const Expected& x : kDecks) {
    CAPTURE(x.file);
    Result<io::Deck> d = read_model(x.file);
    REQUIRE(d.ok());
    const Model& m = d->model;
    const auto path = mw::test::output_dir("radioss_export_" + stem(x.file)) / "export_0000.rad";
    Result<io::WriteReport> w = io::export_deck(m, io::DeckFormat::kRadioss, path);
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    std::size_t other_warnings = 0;
    for (const Diagnostic& g : w->warnings)
      other_warnings += g.message.find("other elements") != std::string::npos;
    CHECK(other_warnings == (m.others.size() > 0 ? 1u : 0u));
    Result<io::Deck> back = io::read_deck(path);
    REQUIRE_MESSAGE(back.ok(), (back.ok() ? "" : back.error().to_string()));
    const Model& b = back->model;
    REQUIRE(b.nodes.size() == m.nodes.size());
    CHECK(b.nodes.label == m.nodes.label);
    for (std::size_t i = 0; i < m.nodes.size(); ++i) {
      if (b.nodes.x[i] != m.nodes.x[i] || b.nodes.y[i] != m.nodes.y[i] || b.nodes.z[i] != m.nodes.z[i]) {
        CHECK(b.nodes.x[i] == doctest::Approx(m.nodes.x[i]).epsilon(mw::test::kExportRelTol));
        CHECK(b.nodes.y[i] == doctest::Approx(m.nodes.y[i]).epsilon(mw::test::kExportRelTol));
        CHECK(b.nodes.z[i] == doctest::Approx(m.nodes.z[i]).epsilon(mw::test::kExportRelTol));
      }
    }
    REQUIRE(b.shells.size() == m.shells.size());
    LabelMap shells;
    shells.build(b.shells.label);
    CHECK(shells.duplicates().empty());
    std::size_t mismatched = 0;
    for (std::size_t e = 0; e < m.shells.size(); ++e) {
      const std::uint32_t j = shells.find(m.shells.label[e]);
      if (j == kNoIndex || b.shells.nodes[j] != m.shells.nodes[e] ||
          b.parts[b.shells.part[j]].label != m.parts[m.shells.part[e]].label)
        ++mismatched;
    }
    CHECK(mismatched == 0);
    for (std::uint32_t p : m.shells.part) {
      const Part& a = m.parts[p];
      const std::uint32_t q = b.find_part(a.label);
      REQUIRE(q != kNoIndex);
      CHECK(b.parts[q].title == a.title);
      CHECK((b.parts[q].thickness == a.thickness ||
             (std::isnan(a.thickness) && std::isnan(b.parts[q].thickness))));
      CHECK(b.parts[q].material == a.material);
    }
  }
}

TEST_CASE("reading with and without threads gives the same model") {
  Result<io::Deck> par = read_model("radioss/example_h305_sled_0000.rad");
  io::ReadOptions seq_opt;
  seq_opt.parallel = false;
  Result<io::Deck> seq = read_model("radioss/example_h305_sled_0000.rad", seq_opt);
  tbb::task_arena one_thread(1);
  Result<io::Deck> one = make_error(ErrorCode::kInternal, "not run");
  one_thread.execute([&] { one = read_model("radioss/example_h305_sled_0000.rad"); });
  REQUIRE(one.ok());
  CHECK(one->model.nodes.x == par->model.nodes.x);
  CHECK(one->model.shells.nodes == par->model.shells.nodes);
  REQUIRE(par.ok());
  REQUIRE(seq.ok());
  const Model& a = par->model;
  const Model& b = seq->model;
  CHECK(a.nodes.label == b.nodes.label);
  CHECK(a.nodes.x == b.nodes.x);
  CHECK(a.nodes.y == b.nodes.y);
  CHECK(a.nodes.z == b.nodes.z);
  CHECK(a.shells.nodes == b.shells.nodes);
  CHECK(a.shells.label == b.shells.label);
  CHECK(a.shells.part == b.shells.part);
  CHECK(a.others.nodes == b.others.nodes);
  CHECK(a.others.label == b.others.label);
  CHECK(a.parts.size() == b.parts.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i)
    CHECK(par->source.node_cards[i].packed == seq->source.node_cards[i].packed);
}
