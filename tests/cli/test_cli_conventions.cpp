// Command-line conventions (issue 13) and the output rules that span two outputs of one
// command (issue 12's review): one error style, unknown commands named, the output's extension
// decides the format, a missing output folder is an error unless --mkdir, two outputs never
// name one file, labels absent from the deck named as such.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "core/io/deck_io.h"
#include "core/model/labels.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/test_paths.h"

using namespace mw;
using namespace mw::test;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return shell_quote(p.string()); }

fs::path sample_rail(const std::string& name) {
  const fs::path dir = output_dir(name);
  const CliRun g = run_cli(name + "_gen", "generate --preset rail --noise 0.3 -o " + q(dir / "rail.k"));
  REQUIRE_MESSAGE(g.status == 0, g.err);
  return dir / "rail.k";
}

}  // namespace

TEST_CASE("an unknown command is named and the commands listed; errors say meshwright: error:") {
  const CliRun r = run_cli("conv_bogus", "bogus");
  CHECK(r.status == 2);
  CHECK(r.err.find("meshwright: error: unknown command 'bogus'") != std::string::npos);
  CHECK(r.err.find("relax") != std::string::npos);
  const CliRun o = run_cli("conv_badopt", "info --no-such-option x.k");
  CHECK(o.status == 2);
  CHECK(o.err.rfind("meshwright: error: ", 0) == 0);
  CHECK(o.err.find("meshwright info --help") != std::string::npos);
  // relax names its deck as required in the usage line and refuses a missing one.
  const CliRun h = run_cli("conv_relax_help", "relax --help");
  CHECK(h.status == 0);
  CHECK(h.out.find("REQUIRED") != std::string::npos);
  CHECK(run_cli("conv_relax_nodeck", "relax -o x.k").status == 2);
}

TEST_CASE("the output's extension decides the format; --to disagreeing with it is an error") {
  const fs::path rail = sample_rail("conv_ext");
  const fs::path dir = rail.parent_path();
  CliRun r = run_cli("conv_ext_to", "convert " + q(rail) + " " + q(dir / "out.k") + " --to nastran");
  CHECK(r.status == 2);
  CHECK(r.err.find("disagrees with the extension") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out.k"));
  CHECK(run_cli("conv_ext_gen", "generate --preset rail --format abaqus -o " + q(dir / "g.k")).status == 2);
  // relax -o x.inp writes Abaqus, not LS-DYNA text in an .inp file.
  r = run_cli("conv_ext_relax", "relax " + q(rail) + " --max-iter 5 -o " + q(dir / "relaxed.inp"));
  CHECK_MESSAGE(r.status <= 1, r.err);
  Result<io::Deck> d = io::read_deck(dir / "relaxed.inp");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->source.format == io::DeckFormat::kAbaqus);
  Result<io::Deck> original = io::read_deck(rail);
  REQUIRE(original.ok());
  CHECK(d->model.shells.size() == original->model.shells.size());
}

TEST_CASE("a missing output folder is an error unless --mkdir (-p)") {
  const fs::path rail = sample_rail("conv_mkdir");
  const fs::path dir = rail.parent_path();
  CliRun r = run_cli("conv_mkdir_no", "convert " + q(rail) + " " + q(dir / "new" / "copy.k"));
  CHECK(r.status == 2);
  CHECK(r.err.find("--mkdir") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "new"));
  r = run_cli("conv_mkdir_yes", "convert " + q(rail) + " " + q(dir / "new" / "copy.k") + " -p");
  CHECK(r.status == 0);
  CHECK(fs::exists(dir / "new" / "copy.k"));
  CHECK(run_cli("conv_mkdir_gen", "generate --preset rail -o " + q(dir / "gen" / "x.k")).status == 2);
  CHECK(run_cli("conv_mkdir_gen2", "generate --preset rail --mkdir -o " + q(dir / "gen" / "x.k")).status == 0);
}

TEST_CASE("two outputs of one command never name one file, and criteria files are inputs") {
  const fs::path rail = sample_rail("conv_two");
  const fs::path dir = rail.parent_path();
  CliRun r = run_cli("conv_two_check", "check " + q(rail) + " --json=" + q(dir / "r.txt") + " --metrics-csv " +
                                           q(dir / "r.txt"));
  CHECK(r.status == 2);
  CHECK(r.err.find("name the same file") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "r.txt"));
  r = run_cli("conv_two_relax", "relax " + q(rail) + " -o " + q(dir / "out.k") + " --report " + q(dir / "out.k"));
  CHECK(r.status == 2);
  // A report that cannot be written is refused before the deck is written.
  r = run_cli("conv_two_relax2", "relax " + q(rail) + " -o " + q(dir / "out2.k") + " --report " + q(dir));
  CHECK(r.status == 2);
  CHECK_FALSE(fs::exists(dir / "out2.k"));
  // --criteria FILE is read: a report over it needs --in-place.
  {
    const CliRun c = run_cli("conv_two_crit_make", "check " + q(rail) + " --json " + q(dir / "c.json"));
    CHECK(c.status <= 1);
  }
  r = run_cli("conv_two_crit", "check " + q(rail) + " --criteria " + q(dir / "c.json") + " --json " + q(dir / "c.json"));
  CHECK(r.status == 2);
}

TEST_CASE("a seed label the deck does not have is named as such") {
  const fs::path rail = sample_rail("conv_seed");
  const CliRun r = run_cli("conv_seed_run", "relax " + q(rail) + " --seed 999999 -o " + q(rail.parent_path() / "o.k"));
  CHECK(r.status == 2);
  CHECK(r.err.find("node 999999 is not in the deck") != std::string::npos);
  const CliRun ok = run_cli("conv_seed_ok", "relax " + q(rail) + " --hierarchical -o " + q(rail.parent_path() / "h.k"));
  CHECK_MESSAGE(ok.status <= 1, ok.err);
}

TEST_CASE("relax locks rigid parts (car6_crash part 8, *MAT_RIGID) unless --unlock names them") {
  const fs::path deck = model_path("lsdyna/car6_crash.k");
  const fs::path dir = output_dir("conv_rigid");
  Result<io::Deck> original = io::read_deck(deck);
  REQUIRE(original.ok());
  const Model& m = original->model;
  const std::uint32_t rigid_part = m.find_part(8);
  REQUIRE(rigid_part != kNoIndex);
  std::vector<std::uint8_t> on_rigid(m.nodes.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == rigid_part)
      for (std::uint32_t n : m.shells.nodes[s]) on_rigid[n] = 1;
  auto moved_rigid_nodes = [&](const fs::path& out) {
    Result<io::Deck> d = io::read_deck(out);
    REQUIRE(d.ok());
    std::size_t moved = 0;
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      moved += on_rigid[i] && (d->model.nodes.x[i] != m.nodes.x[i] || d->model.nodes.y[i] != m.nodes.y[i] ||
                               d->model.nodes.z[i] != m.nodes.z[i]);
    return moved;
  };
  CliRun r = run_cli("conv_rigid_locked", "relax " + q(deck) + " -o " + q(dir / "locked.k"));
  REQUIRE_MESSAGE(r.status <= 1, r.err);
  CHECK(r.out.find("locked 649 nodes of rigid parts") != std::string::npos);
  CHECK(r.out.find("*MAT_RIGID") != std::string::npos);
  CHECK(moved_rigid_nodes(dir / "locked.k") == 0);
  r = run_cli("conv_rigid_unlocked", "relax " + q(deck) + " --unlock 'part 8' -o " + q(dir / "unlocked.k"));
  REQUIRE_MESSAGE(r.status <= 1, r.err);
  CHECK(r.out.find("nodes of rigid parts") == std::string::npos);
  CHECK(moved_rigid_nodes(dir / "unlocked.k") > 0);
}

TEST_CASE("relax judges the positions it wrote: its failure count is what check finds (W1000BOstat, 8-column Nastran)") {
  const fs::path dir = output_dir("conv_written");
  const CliRun r = run_cli("conv_written_relax", "relax " + q(model_path("nastran/W1000BOstat.dat")) + " -o " +
                                                     q(dir / "relaxed.dat") + " --report " + q(dir / "report.json"));
  REQUIRE_MESSAGE(r.status <= 1, r.err);
  // Shell 18034 (Jacobian 0.655 -> 0.598 before the guard was made final) passes, like every
  // shell that passed before: said, and exit 0.
  CHECK(r.out.find("newly failing: 0 shells that passed before") != std::string::npos);
  CHECK(r.status == 0);
  const std::string report = read_text(dir / "report.json");
  CHECK(report.find("\"newly_failing\"") != std::string::npos);
  const std::size_t at = r.out.find("failed shells ");
  REQUIRE(at != std::string::npos);
  const std::size_t arrow = r.out.find("-> ", at);
  REQUIRE(arrow != std::string::npos);
  const long after = std::stol(r.out.substr(arrow + 3));
  const CliRun c = run_cli("conv_written_check", "check " + q(dir / "relaxed.dat"));
  const std::string expect = ": " + std::to_string(after) + " failed,";
  CHECK_MESSAGE(c.out.find(expect) != std::string::npos, "relax said " << after << "; check printed:\n" << c.out.substr(0, 300));
}

TEST_CASE("an export names the parts it drops for having no shells (belted_dummy: 108 of 130), and --strict fails") {
  const fs::path dir = output_dir("conv_dropped_parts");
  CliRun r = run_cli("conv_dropped_parts_run",
                     "convert " + q(model_path("lsdyna/belted_dummy.k")) + " " + q(dir / "dummy.inp"));
  CHECK_MESSAGE(r.status == 0, r.err);
  CHECK(r.err.find("108 of 130 parts have no shells and are not exported") != std::string::npos);
  r = run_cli("conv_dropped_parts_strict",
              "convert " + q(model_path("lsdyna/belted_dummy.k")) + " " + q(dir / "dummy2.inp") + " --strict");
  CHECK(r.status == 1);
}
