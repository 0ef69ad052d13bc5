// Decks read through a file mapping (SourceFile::mapping): the same model and the same
// lossless write as an owned text, and a clear error, never a crash, when another program
// changes or truncates the file after it was read.
#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/generate/generate.h"
#include "tests/io/lsdyna/lsdyna_test_util.h"

namespace fs = std::filesystem;
using namespace mw;
using mw::test::lsdyna::slurp;

namespace {

io::ReadOptions map_all() {
  io::ReadOptions o;
  o.map_min_bytes = 0;
  return o;
}

// A small generated deck written fresh into the test's folder.
fs::path fresh_deck(const std::string& name) {
  const fs::path p = mw::test::output_dir("lsdyna_mapped") / name;
  auto g = generate::generate({.preset = generate::Preset::kAssembly, .target_elements = 2000});
  REQUIRE(g.ok());
  auto w = io::export_deck(g->model, io::DeckFormat::kLsDyna, p);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  return p;
}

}  // namespace

TEST_CASE("a mapped deck reads like an owned one and writes back byte-identical") {
  const fs::path p = fresh_deck("same.k");
  io::ReadOptions owned;
  owned.map_min_bytes = SIZE_MAX;
  auto a = io::read_deck(p, {}, owned);
  auto b = io::read_deck(p, {}, map_all());
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a->source.files[0].mapping == nullptr);
  REQUIRE(b->source.files[0].mapping != nullptr);
  CHECK(b->source.files[0].text.empty());
  CHECK(b->source.mapped_bytes() == fs::file_size(p));
  CHECK(b->source.files[0].view() == a->source.files[0].view());
  CHECK(b->model.nodes.x == a->model.nodes.x);
  CHECK(b->model.shells.nodes == a->model.shells.nodes);
  CHECK(b->source.node_cards.size() == a->source.node_cards.size());

  const fs::path out = p.parent_path() / "same_out.k";
  auto w = io::write_deck(*b, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(slurp(out) == slurp(p));

  // A moved node rewrites its card the same way from either source.
  a->model.nodes.x[3] += 1.5;
  b->model.nodes.x[3] += 1.5;
  const fs::path out_a = p.parent_path() / "moved_a.k", out_b = p.parent_path() / "moved_b.k";
  REQUIRE(io::write_deck(*a, out_a).ok());
  REQUIRE(io::write_deck(*b, out_b).ok());
  CHECK(slurp(out_a) == slurp(out_b));
}

TEST_CASE("a mapped deck whose file was truncated gives an error, not a crash") {
  const fs::path p = fresh_deck("truncated.k");
  auto d = io::read_deck(p, {}, map_all());
  REQUIRE(d.ok());
  const std::string whole = slurp(p);
  fs::resize_file(p, whole.size() / 3);
  // Reading the lost part is safe (it reads as zeros).
  const std::string_view v = d->source.files[0].view();
  std::size_t zeros = 0;
  for (std::size_t i = whole.size() / 2; i < v.size(); i += 512) zeros += v[i] == '\0';
  CHECK(zeros > 0);
  auto w = io::write_deck(*d, p.parent_path() / "truncated_out.k");
  REQUIRE_FALSE(w.ok());
  CHECK(w.error().code == ErrorCode::kChangedOnDisk);
  CHECK(w.error().message.find("changed by another program") != std::string::npos);
  CHECK_FALSE(fs::exists(p.parent_path() / "truncated_out.k"));
}

TEST_CASE("a mapped deck whose bytes changed in place gives an error, even with the old mtime") {
  // One byte changed in a node card, in a shell card (both in ranges the block parsers
  // hashed as they read them) and in the title (hashed by seal()).
  for (int where = 0; where < 3; ++where) {
    CAPTURE(where);
    const fs::path p = fresh_deck("changed.k");
    auto d = io::read_deck(p, {}, map_all());
    REQUIRE(d.ok());
    const auto mtime = fs::last_write_time(p);
    {
      std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
      const std::uint64_t at = where == 0   ? d->source.node_cards[5].offset() + 3
                               : where == 1 ? d->source.shell_cards[d->source.shell_cards.size() - 2].offset() + 2
                                            : slurp(p).find("*TITLE") + 8;
      f.seekp(static_cast<std::streamoff>(at));
      f.put('9');
    }
    fs::last_write_time(p, mtime);
    auto w = io::write_deck(*d, p.parent_path() / "changed_out.k");
    REQUIRE_FALSE(w.ok());
    CHECK(w.error().code == ErrorCode::kChangedOnDisk);
  }
}

TEST_CASE("a mapped deck whose file was replaced by another still writes what was read") {
  const fs::path p = fresh_deck("replaced.k");
  const std::string original = slurp(p);
  auto d = io::read_deck(p, {}, map_all());
  REQUIRE(d.ok());
  const fs::path other = p.parent_path() / "replaced_new.k";
  mw::test::lsdyna::write_text(other, "*KEYWORD\n*END\n");
  fs::rename(other, p);  // the way editors save: the mapped inode keeps its bytes
  const fs::path out = p.parent_path() / "replaced_out.k";
  auto w = io::write_deck(*d, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(slurp(out) == original);
}

TEST_CASE("mapped include files read and write back like owned ones") {
  const fs::path mesh = fresh_deck("mesh_include.k");
  const fs::path main = mesh.parent_path() / "with_include.k";
  mw::test::lsdyna::write_text(main, "*KEYWORD\n*INCLUDE\nmesh_include.k\n*END\n");
  auto d = io::read_deck(main, {}, map_all());
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  REQUIRE(d->source.files.size() == 2);
  CHECK(d->source.files[1].mapping != nullptr);
  CHECK(d->model.shells.size() > 1000);
  const fs::path out_dir = mesh.parent_path() / "include_out";
  auto w = io::write_deck(*d, out_dir / "with_include.k");
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(slurp(out_dir / "with_include.k") == slurp(main));
  CHECK(slurp(out_dir / "mesh_include.k") == slurp(mesh));
  // A changed include is caught like a changed main file.
  fs::resize_file(mesh, 100);
  auto w2 = io::write_deck(*d, out_dir / "with_include.k");
  REQUIRE_FALSE(w2.ok());
  CHECK(w2.error().code == ErrorCode::kChangedOnDisk);
}

TEST_CASE("a mapped deck whose file was only touched still writes") {
  const fs::path p = fresh_deck("touched.k");
  auto d = io::read_deck(p, {}, map_all());
  REQUIRE(d.ok());
  fs::last_write_time(p, fs::last_write_time(p) + std::chrono::seconds(5));
  const fs::path out = p.parent_path() / "touched_out.k";
  auto w = io::write_deck(*d, out);
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(slurp(out) == slurp(p));
}
