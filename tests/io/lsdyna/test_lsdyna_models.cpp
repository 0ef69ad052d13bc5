// Every real LS-DYNA deck of ../shared/models/lsdyna: counts as SOURCES.md states them,
// byte-identical round trip, moved nodes, deleted shells, added entities, export.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "core/io/deck_io.h"
#include "tests/io/lsdyna/lsdyna_test_util.h"
#include "tests/support/tolerances.h"

using namespace mw;
namespace fs = std::filesystem;
using mw::test::lsdyna::lines_of;
using mw::test::lsdyna::slurp;

namespace {

// Counts from ../shared/models/SOURCES.md. `other` lists the other-element kinds and counts
// the survey found; `lines_per_shell` is how many card lines one shell of the deck spans
// (0: every shell is a keyword block of its own, its lines run to the next keyword).
struct Expected {
  const char* file;
  std::size_t nodes, quads, trias, shell_pids, part_defs;
  std::map<std::string, std::size_t> other;
  std::size_t lines_per_shell;
};

const Expected kDecks[] = {
    {"car6_crash.k", 1573, 1534, 0, 8, 8, {}, 2},
    {"car6_crash_v3.k", 4395, 4366, 0, 8, 8, {}, 2},
    {"bracket.k", 1972, 1811, 54, 1, 1, {}, 1},
    {"wheel.k", 11825, 11553, 0, 1, 1, {}, 1},
    {"EXP_SC_JOINT_SCREW.key", 4576, 3972, 28, 8, 10, {{"ELEMENT_SOLID", 336}}, 1},
    {"belted_dummy.k", 2043, 1618, 332, 22, 130, {{"ELEMENT_DISCRETE", 108}}, 1},
    {"airbag_deploy.k", 3867, 3792, 0, 3, 3, {}, 1},
    {"fe-rig_mesh2.k", 19243, 18263, 54, 4, 4, {}, 1},
    {"501_RIG_BAR_roof_crush_platen5.key", 22080, 21755, 0, 1, 1, {}, 1},
    // input.k also holds 701 *ELEMENT_SPH particles (the bird), which the survey did not
    // count as elements; they are kept as other elements here.
    {"input.k", 2957, 2256, 48, 5, 6, {{"ELEMENT_SPH", 701}}, 0},
};

fs::path deck_path(const Expected& x) { return mw::test::model_path(std::string("lsdyna/") + x.file); }

Result<io::Deck> load(const Expected& x) { return io::read_deck(deck_path(x)); }

std::string out_name(const Expected& x, const char* what) {
  std::string n = std::string("lsdyna_") + what + "_" + x.file;
  std::replace(n.begin(), n.end(), '.', '_');
  return n;
}

}  // namespace

TEST_CASE("every real LS-DYNA deck reads with the counts of SOURCES.md") {
  for (const Expected& x : kDecks) {
    const std::string deck_name = x.file;
    CAPTURE(deck_name);
    auto d = load(x);
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    const Model& m = d->model;
    CHECK(m.nodes.size() == x.nodes);
    CHECK(m.quad_count() == x.quads);
    CHECK(m.triangle_count() == x.trias);
    std::set<Label> pids;
    for (std::uint32_t p : m.shells.part) pids.insert(m.parts[p].label);
    CHECK(pids.size() == x.shell_pids);
    CHECK(m.parts.size() == x.part_defs);  // no placeholders: every shell part is defined
    std::map<std::string, std::size_t> other;
    for (std::uint16_t k : m.others.kind) ++other[m.others.kind_names[k]];
    CHECK(other == x.other);
    CHECK(d->source.node_cards.size() == x.nodes);
    CHECK(d->source.shell_cards.size() == x.quads + x.trias);
    for (const Diagnostic& w : d->warnings) MESSAGE(w.to_string());
  }
}

TEST_CASE("section and parameter thickness reaches the parts of the real decks") {
  auto thickness_of = [](const Model& m, Label part) {
    return m.parts[m.find_part(part)].thickness;
  };
  auto car = io::read_deck(mw::test::model_path("lsdyna/car6_crash.k"));
  REQUIRE(car.ok());
  CHECK(thickness_of(car->model, 1) == 2.0);
  CHECK(thickness_of(car->model, 2) == 3.0);  // &tbumper
  CHECK(thickness_of(car->model, 7) == 2.0);  // &troof
  CHECK(car->model.shells.thickness.size() == car->model.shells.size());
  auto bracket = io::read_deck(mw::test::model_path("lsdyna/bracket.k"));
  REQUIRE(bracket.ok());
  CHECK(thickness_of(bracket->model, 4075) == 2.5);
  auto wing = io::read_deck(mw::test::model_path("lsdyna/input.k"));
  REQUIRE(wing.ok());
  REQUIRE(wing->model.shells.offset.size() == wing->model.shells.size());
  CHECK(wing->model.shells.offset[0] == 2.5);
  CHECK(thickness_of(wing->model, 5) == 5.0);
}

TEST_CASE("every real LS-DYNA deck writes back byte-identical") {
  for (const Expected& x : kDecks) {
    const std::string deck_name = x.file;
    CAPTURE(deck_name);
    auto d = load(x);
    REQUIRE(d.ok());
    const fs::path out = mw::test::output_dir(out_name(x, "roundtrip")) / x.file;
    auto w = io::write_deck(*d, out);
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    CHECK(w->nodes_rewritten == 0);
    CHECK(w->shells_rewritten == 0);
    REQUIRE(w->files_written.size() == d->source.files.size());
    for (std::size_t i = 0; i < d->source.files.size(); ++i)
      CHECK(slurp(w->files_written[i]) == d->source.files[i].view());
  }
}

TEST_CASE("moving nodes of a real deck changes exactly their lines, in their layout") {
  for (const Expected& x : kDecks) {
    const std::string deck_name = x.file;
    CAPTURE(deck_name);
    auto d = load(x);
    REQUIRE(d.ok());
    Model& m = d->model;
    const std::size_t n = m.nodes.size();
    const std::vector<std::size_t> moved = {0, n / 3, n - 1};
    for (std::size_t i : moved) {
      m.nodes.x[i] += 1.25;
      m.nodes.z[i] = -0.5;
    }
    m.touch_positions();
    const fs::path out = mw::test::output_dir(out_name(x, "move")) / x.file;
    auto w = io::write_deck(*d, out);
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    CHECK(w->nodes_rewritten == moved.size());

    const std::string before(d->source.files[0].view());
    const std::string after = slurp(out);
    const auto a = lines_of(before), b = lines_of(after);
    REQUIRE(a.size() == b.size());
    std::set<std::size_t> expected;
    for (std::size_t i : moved)
      expected.insert(mw::test::lsdyna::line_index(before, d->source.node_cards[i].offset()));
    std::set<std::size_t> changed;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (a[k] != b[k]) changed.insert(k);
    CHECK(changed == expected);
    for (std::size_t k : changed) {
      const bool free = a[k].find(',') != std::string::npos;
      CHECK(std::count(a[k].begin(), a[k].end(), ',') == std::count(b[k].begin(), b[k].end(), ','));
      if (!free) {
        CHECK(b[k].substr(0, 8) == a[k].substr(0, 8));  // label text kept
        CHECK(b[k].size() == std::max<std::size_t>(a[k].size(), 56));
        if (a[k].size() > 56) CHECK(b[k].substr(56) == a[k].substr(56));  // tc, rc kept
      }
    }
    // Lossless apart from those lines: line endings included.
    CHECK(std::count(after.begin(), after.end(), '\r') == std::count(before.begin(), before.end(), '\r'));

    auto r = io::read_deck(out);
    REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
    for (std::size_t i : moved) {
      CHECK(r->model.nodes.x[i] == doctest::Approx(m.nodes.x[i]).epsilon(mw::test::kExportRelTol));
      CHECK(r->model.nodes.y[i] == m.nodes.y[i]);
      CHECK(r->model.nodes.z[i] == -0.5);
    }
  }
}

TEST_CASE("deleting a shell of a real deck removes exactly its card lines") {
  for (const Expected& x : kDecks) {
    const std::string deck_name = x.file;
    CAPTURE(deck_name);
    auto d = load(x);
    REQUIRE(d.ok());
    const std::size_t e = d->model.shells.size() / 2;
    const Label gone = d->model.shells.label[e];
    d->model.shells.flags[e] |= kShellDeleted;
    d->model.touch_topology();
    const fs::path out = mw::test::output_dir(out_name(x, "delete")) / x.file;
    auto w = io::write_deck(*d, out);
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    CHECK(w->shells_deleted == 1);

    const std::string before(d->source.files[0].view());
    const auto a = lines_of(before), b = lines_of(slurp(out));
    const std::size_t first = mw::test::lsdyna::line_index(before, d->source.shell_cards[e].offset());
    std::size_t count = x.lines_per_shell;
    if (count == 0)
      while (first + count < a.size() && (count == 0 || a[first + count][0] != '*')) ++count;
    std::vector<std::string> expected = a;
    expected.erase(expected.begin() + static_cast<std::ptrdiff_t>(first),
                   expected.begin() + static_cast<std::ptrdiff_t>(first + count));
    CHECK(b == expected);

    auto r = io::read_deck(out);
    REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
    CHECK(r->model.shells.size() == d->model.shells.size() - 1);
    CHECK(std::find(r->model.shells.label.begin(), r->model.shells.label.end(), gone) == r->model.shells.label.end());
  }
}

TEST_CASE("nodes and shells added to a real deck read back, with labels above the maximum") {
  for (const Expected& x : kDecks) {
    const std::string deck_name = x.file;
    CAPTURE(deck_name);
    auto d = load(x);
    REQUIRE(d.ok());
    Model& m = d->model;
    const std::size_t n0 = m.nodes.size(), s0 = m.shells.size();
    const Label max_node = *std::max_element(m.nodes.label.begin(), m.nodes.label.end());
    const Label max_shell = *std::max_element(m.shells.label.begin(), m.shells.label.end());
    const std::uint32_t a = m.nodes.add(kNoLabel, 1.5, 2.5, 3.5);
    const std::uint32_t b = m.nodes.add(kNoLabel, -1.5, 2.5, 3.5);
    const std::uint32_t c = m.nodes.add(kNoLabel, -1.5, -2.25, 3.5);
    const std::uint32_t dd = m.nodes.add(kNoLabel, 1.5, -2.25, 3.5);
    const std::uint32_t part = m.shells.part[0];
    m.shells.add(kNoLabel, part, {a, b, c, dd}, ShellType::kQuad4);
    m.shells.add(kNoLabel, part, {a, c, dd, dd}, ShellType::kTria3);
    m.touch_topology();
    const fs::path out = mw::test::output_dir(out_name(x, "add")) / x.file;
    auto w = io::write_deck(*d, out);
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    CHECK(w->nodes_added == 4);
    CHECK(w->shells_added == 2);
    // The original text is untouched around the inserted blocks.
    const std::string before(d->source.files[0].view());
    const std::string after = slurp(out);
    const std::size_t end = before.rfind("*END");
    REQUIRE(end != std::string::npos);
    CHECK(after.substr(0, end) == before.substr(0, end));
    CHECK(after.substr(after.size() - (before.size() - end)) == before.substr(end));

    auto r = io::read_deck(out);
    REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
    const Model& rm = r->model;
    REQUIRE(rm.nodes.size() == n0 + 4);
    REQUIRE(rm.shells.size() == s0 + 2);
    CHECK(rm.nodes.label[n0] == max_node + 1);
    CHECK(rm.nodes.label[n0 + 3] == max_node + 4);
    CHECK(rm.nodes.x[n0] == 1.5);
    CHECK(rm.nodes.y[n0 + 2] == -2.25);
    CHECK(rm.shells.label[s0] == max_shell + 1);
    CHECK(rm.shells.nodes[s0] == std::array<std::uint32_t, 4>{a, b, c, dd});
    CHECK(rm.shells.nodes[s0 + 1] == std::array<std::uint32_t, 4>{a, c, dd, dd});
    CHECK(rm.parts[rm.shells.part[s0]].label == m.parts[part].label);
  }
}

TEST_CASE("export_text of every real deck reads back as the same model") {
  for (const Expected& x : kDecks) {
    const std::string deck_name = x.file;
    CAPTURE(deck_name);
    auto d = load(x);
    REQUIRE(d.ok());
    const Model& m = d->model;
    const fs::path out = mw::test::output_dir(out_name(x, "export")) / "export.k";
    auto w = io::export_deck(m, io::DeckFormat::kLsDyna, out);
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    bool others_warned = false;
    for (const Diagnostic& wd : w->warnings) others_warned = others_warned || wd.message.find("not exported") != std::string::npos;
    CHECK((m.others.size() > 0) == others_warned);
    auto r = io::read_deck(out);
    REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
    const Model& rm = r->model;
    CHECK(rm.nodes.label == m.nodes.label);
    REQUIRE(rm.nodes.size() == m.nodes.size());
    for (std::size_t i = 0; i < m.nodes.size(); ++i) {
      if (rm.nodes.x[i] != m.nodes.x[i]) CHECK(rm.nodes.x[i] == doctest::Approx(m.nodes.x[i]).epsilon(mw::test::kExportRelTol));
      if (rm.nodes.y[i] != m.nodes.y[i]) CHECK(rm.nodes.y[i] == doctest::Approx(m.nodes.y[i]).epsilon(mw::test::kExportRelTol));
      if (rm.nodes.z[i] != m.nodes.z[i]) CHECK(rm.nodes.z[i] == doctest::Approx(m.nodes.z[i]).epsilon(mw::test::kExportRelTol));
    }
    CHECK(rm.shells.label == m.shells.label);
    CHECK(rm.shells.nodes == m.shells.nodes);
    REQUIRE(rm.shells.size() == m.shells.size());
    for (std::size_t e = 0; e < m.shells.size(); ++e) CHECK(rm.parts[rm.shells.part[e]].label == m.parts[m.shells.part[e]].label);
    REQUIRE(rm.parts.size() == m.parts.size());
    for (std::size_t p = 0; p < m.parts.size(); ++p) {
      CHECK(rm.parts[p].label == m.parts[p].label);
      CHECK(rm.parts[p].title == m.parts[p].title);
      const double t0 = m.parts[p].thickness, t1 = rm.parts[p].thickness;
      CHECK(((std::isnan(t0) && std::isnan(t1)) || t0 == t1));
    }
    CHECK(rm.others.size() == 0);
  }
}
