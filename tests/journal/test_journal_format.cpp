// The journal's bytes stay format 1 (docs/journal.md). A journal written by the writer as it was
// before journal.cpp was split into writer, codec and reader (main at f3d442c) is kept below as
// bytes: a base record, then an apply record holding every change kind, an undo and an empty
// redo. Today's reader must read it back to the same edits, and today's writer must write the
// same bytes for the same steps.
#include <doctest/doctest.h>

#include <fstream>
#include <string>

#include "core/edit/journal.h"
#include "tests/journal/journal_support.h"
#include "tests/support/test_paths.h"

namespace mw::edit {
namespace {

namespace fs = std::filesystem;

DeckFingerprint sample_fingerprint() { return DeckFingerprint{1000, 800, {{12345, 0x1122334455667788ull}}}; }

// What record 0 holds: the flags and a named set the saved deck does not keep.
Edit sample_base() {
  Edit e;
  e.description = "after save";
  e.changes.emplace_back(SetNodeFlags{{NodeIndex(7)}, {0}, {kNodeLocked}});
  e.changes.emplace_back(SetNamedSet{"kept", SetKind::kShells, false, true, {}, {5, 6}});
  return e;
}
constexpr std::uint64_t kSessionNodes = 1000, kSessionShells = 801;

Edit sample_undo() {
  Edit e;
  e.description = "move 2";
  e.changes.emplace_back(MoveNodes{{NodeIndex(2)}, {0.5}, {-1.0}, {2.0}, {0.25}, {-1.5}, {1e-3}});
  return e;
}

// The sample's steps, written by today's writer at `path` (on_saved writes the base record).
void write_sample(const fs::path& dir, const fs::path& path) {
  Result<Journal> j = Journal::create(dir / "before_save.mwjournal", sample_fingerprint());
  REQUIRE(j.ok());
  const Edit base = sample_base();
  REQUIRE(j->on_saved(path, sample_fingerprint(), &base, kSessionNodes, kSessionShells).ok());
  REQUIRE(j->append(RecordKind::kApply, test::every_kind_edit()).ok());
  REQUIRE(j->append(RecordKind::kUndo, sample_undo()).ok());
  REQUIRE(j->append(RecordKind::kRedo, Edit{}).ok());
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The sample as the format-1 writer wrote it before the split (984 bytes, hexadecimal): header
// (one file), then records 0 (base), 1 (apply), 2 (undo), 3 (redo).
constexpr const char* kSampleHex =
    "4d574a524e4c0d0a0100000040000000e8030000000000002003000000000000"
    "010000000000000039300000000000008877665544332211c2055bbb051183aa"
    "000000000000000049000000000000000400000000000000e803000000000000"
    "21030000000000000a0000006166746572207361766502000000020100000007"
    "000000000206040000006b657074010001000000000200000005000000060000"
    "0000000000000000311b0e2b3a62d15601000000000000007502000000000000"
    "0100000000000000200000006576657279206368616e6765206b696e6420e280"
    "942077697468205554462d3808000000010300000000000000e7030000110000"
    "00000000000000f03f0000000000000080efbe0000addef87f01000000000000"
    "00a0c8eb85f3cce17fd2e81978d6300780000000000000f07f9a9999999999b9"
    "3f555555555555d53f000000000000004000000000000000000000000000000c"
    "40000000000000f0ff01000000000000000000000000001c40010000000000f0"
    "3f00000000000004c059f3f8c21f6ea501020200000003000000040000000002"
    "010003010000001f030000000304e8030000000200000001f2052a01000000f9"
    "ffffffffffffff000000000000f83f010000000000f0ff000000000000044000"
    "000000000000800000000000000c400000000000001240000205200300000002"
    "00000007e8030000e90300000300000003000000000000000100000002000000"
    "04000000001a7118020000002a00000000000000000000000300000001040002"
    "000000000000f03f000000000000f03f000000000000f03f000000000000f87f"
    "0000000000000040cdcccccccccc00409a999999999901406666666666660240"
    "000000000000f87f000000000000d03fffffffffffffffffffffffffffffffff"
    "050000000600000007000000e903000004e8030000010200000001f2052a0100"
    "0000f9ffffffffffffff000000000000f83f010000000000f0ff000000000000"
    "044000000000000000800000000000000c400000000000001240000206090000"
    "006c65667420646f6f7200000100000000040000000100000002000000030000"
    "00e7030000060000000001010002000000000000001f03000000000000000000"
    "e86f13bde002a865020000000000000047000000000000000200000000000000"
    "060000006d6f7665203201000000010100000002000000000000000000e03f00"
    "0000000000f0bf0000000000000040000000000000d03f000000000000f8bffc"
    "a9f1d24d62503f009a59fa299a1cc2f103000000000000000800000000000000"
    "030000000000000000000000000000000c26533aa09deca6";

std::string from_hex(std::string_view h) {
  auto digit = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
  std::string bytes;
  for (std::size_t k = 0; k + 1 < h.size(); k += 2) bytes += static_cast<char>(digit(h[k]) * 16 + digit(h[k + 1]));
  return bytes;
}

}  // namespace

TEST_CASE("a journal written before the journal's split reads back to its steps") {
  const fs::path dir = test::output_dir("journal_format_old");
  const fs::path path = dir / "old.mwjournal";
  const std::string old_bytes = from_hex(kSampleHex);
  REQUIRE(old_bytes.size() == 984);
  {
    fs::remove(path);
    std::ofstream f(path, std::ios::binary);
    f.write(old_bytes.data(), static_cast<std::streamsize>(old_bytes.size()));
  }
  Result<Recovered> r = read_journal(path, sample_fingerprint());
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? std::string() : r.error().to_string()));
  REQUIRE(r->committed() == 4);
  CHECK_FALSE(r->torn_tail_dropped);
  CHECK(r->steps[0].kind == RecordKind::kBase);
  CHECK(r->steps[1].kind == RecordKind::kApply);
  CHECK(r->steps[2].kind == RecordKind::kUndo);
  CHECK(r->steps[3].kind == RecordKind::kRedo);
  CHECK(test::same_edit(r->steps[0].edit, sample_base()));
  CHECK(test::same_edit(r->steps[1].edit, test::every_kind_edit()));
  CHECK(test::same_edit(r->steps[2].edit, sample_undo()));
  CHECK(test::same_edit(r->steps[3].edit, Edit{}));

  Result<JournalSummary> s = scan_journal(path);
  REQUIRE(s.ok());
  CHECK(s->records == 4);
  CHECK(s->steps() == 3);
  CHECK(s->valid_bytes == old_bytes.size());
  CHECK(s->deck == sample_fingerprint());
}

TEST_CASE("today's writer writes the same bytes as the writer before the split") {
  const fs::path dir = test::output_dir("journal_format_new");
  const fs::path path = dir / "new.mwjournal";
  fs::remove(path);
  write_sample(dir, path);
  // Compared as hexadecimal text, so that a failure shows where the bytes part.
  const std::string written = slurp(path);
  std::string written_hex;
  for (unsigned char c : written) {
    written_hex += "0123456789abcdef"[c >> 4];
    written_hex += "0123456789abcdef"[c & 15];
  }
  CHECK(written_hex == std::string(kSampleHex));
}

}  // namespace mw::edit
