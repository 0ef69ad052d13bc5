// The crash-safe edit journal (core/edit/journal.h): round trips of every change kind, torn and
// corrupt records, fingerprints, hostile lengths, replay, and recovery after SIGKILL.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <new>
#include <random>
#include <thread>

#define XXH_INLINE_ALL
#include <xxhash.h>

#include "core/edit/journal.h"
#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "tests/journal/journal_support.h"
#include "tests/support/test_paths.h"

// The largest single allocation, to show that hostile lengths allocate nothing of their size.
namespace {
std::atomic<std::size_t> g_largest_allocation{0};
void* tracked_alloc(std::size_t n) {
  std::size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
  while (n > seen && !g_largest_allocation.compare_exchange_weak(seen, n, std::memory_order_relaxed)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace
void* operator new(std::size_t n) { return tracked_alloc(n); }
void* operator new[](std::size_t n) { return tracked_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them): every form that the
// deletes above free must come from malloc, or the sanitizer sees new/free mismatched.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return tracked_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return tracked_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace mw::edit {
namespace {

namespace fs = std::filesystem;

DeckFingerprint test_fingerprint(std::uint64_t nodes = 1000, std::uint64_t shells = 800) {
  return DeckFingerprint{nodes, shells, {{12345, 0x1122334455667788ull}, {678, 0x99aabbccddeeff00ull}}};
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void spit(const fs::path& p, const std::string& bytes) {
  // A new file each time: truncating one in place makes ext4 flush it on close (auto_da_alloc).
  fs::remove(p);
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The error of a failed result, for assertion messages (doctest may format them on success too).
template <class R>
std::string why(const R& r) {
  return r.ok() ? std::string() : r.error().to_string();
}

using test::every_kind_edit;

// A record framed as docs/journal.md says, with a valid checksum, around any payload.
std::string frame(std::uint64_t seed, std::uint64_t index, std::uint8_t kind, const std::string& payload,
                  std::uint64_t length_field = ~0ull) {
  std::string r(24, '\0');
  const std::uint64_t len = length_field == ~0ull ? payload.size() : length_field;
  std::memcpy(r.data(), &index, 8);
  std::memcpy(r.data() + 8, &len, 8);
  r[16] = static_cast<char>(kind);
  r += payload;
  r.resize((r.size() + 7) & ~std::size_t{7}, '\0');
  const std::uint64_t sum = XXH3_64bits_withSeed(r.data(), r.size(), seed);
  r.append(reinterpret_cast<const char*>(&sum), 8);
  return r;
}
std::uint64_t header_seed(const std::string& file, std::size_t header_bytes) {
  std::uint64_t s;
  std::memcpy(&s, file.data() + header_bytes - 8, 8);
  return s;
}
template <class T>
void add(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// Offsets of each record of a journal made of `n` records (found by reading the framing).
std::vector<std::size_t> record_offsets(const std::string& file, std::size_t header_bytes) {
  std::vector<std::size_t> at;
  std::size_t o = header_bytes;
  while (o + 32 <= file.size()) {
    at.push_back(o);
    std::uint64_t len;
    std::memcpy(&len, file.data() + o + 8, 8);
    o += 32 + ((len + 7) & ~std::uint64_t{7});
  }
  return at;
}

constexpr std::size_t kHeaderBytes2 = 48 + 2 * 16;  // header of test_fingerprint()

Edit small_move(std::uint32_t node, double from, double to) {
  Edit e;
  e.description = "move " + std::to_string(node);
  e.changes.emplace_back(MoveNodes{{NodeIndex(node)}, {from}, {from}, {from}, {to}, {to}, {to}});
  return e;
}

// A journal with `n` small records at `path`.
void write_small_journal(const fs::path& path, int n) {
  Result<Journal> j = Journal::create(path, test_fingerprint());
  REQUIRE(j.ok());
  for (int k = 0; k < n; ++k)
    REQUIRE(j->append(k == 1 ? RecordKind::kUndo : RecordKind::kApply, small_move(static_cast<std::uint32_t>(k), k, k + 0.5)).ok());
}

}  // namespace

TEST_CASE("journal path is the deck path plus .mwjournal") {
  CHECK(journal_path_for("/a/b/car.k") == fs::path("/a/b/car.k.mwjournal"));
  CHECK(journal_path_for("deck_0000.rad").string() == "deck_0000.rad.mwjournal");
}

TEST_CASE("every change kind round-trips through the journal bit for bit") {
  const fs::path dir = test::output_dir("journal_round_trip");
  const fs::path path = dir / "deck.k.mwjournal";
  const Edit e = every_kind_edit();
  Edit empty_edit;
  {
    Result<Journal> j = Journal::create(path, test_fingerprint());
    REQUIRE(j.ok());
    REQUIRE(j->append(RecordKind::kApply, e).ok());
    REQUIRE(j->append(RecordKind::kUndo, inverse(e)).ok());
    REQUIRE(j->append(RecordKind::kRedo, empty_edit).ok());
    CHECK(j->records() == 3);
    CHECK(j->file_bytes() == fs::file_size(path));
  }
  Result<Recovered> r = read_journal(path, test_fingerprint());
  REQUIRE_MESSAGE(r.ok(), why(r));
  REQUIRE(r->committed() == 3);
  CHECK_FALSE(r->torn_tail_dropped);
  CHECK(r->steps[0].kind == RecordKind::kApply);
  CHECK(r->steps[1].kind == RecordKind::kUndo);
  CHECK(r->steps[2].kind == RecordKind::kRedo);
  CHECK(test::same_edit(r->steps[0].edit, e));
  CHECK(test::same_edit(r->steps[1].edit, inverse(e)));
  CHECK(test::same_edit(r->steps[2].edit, empty_edit));

  // The codec alone, and the bounds it updates.
  std::vector<std::uint8_t> bytes;
  REQUIRE(encode_edit(e, bytes).ok());
  std::uint64_t nodes = 1000, shells = 800;
  Result<Edit> d = decode_edit(bytes, nodes, shells);
  REQUIRE_MESSAGE(d.ok(), why(d));
  CHECK(test::same_edit(*d, e));
  CHECK(nodes == 1002);
  CHECK(shells == 802);

  // Open for appending continues the numbering.
  {
    Result<Journal> j = Journal::open_append(path, test_fingerprint());
    REQUIRE(j.ok());
    CHECK(j->records() == 3);
    REQUIRE(j->append(RecordKind::kApply, small_move(1, 0, 1)).ok());
  }
  Result<JournalSummary> s = scan_journal(path);
  REQUIRE(s.ok());
  CHECK(s->records == 4);
  CHECK(s->apply == 2);
  CHECK(s->undo == 1);
  CHECK(s->redo == 1);
  CHECK(s->deck == test_fingerprint());
}

TEST_CASE("an edit whose parallel arrays disagree is refused and nothing is written") {
  const fs::path dir = test::output_dir("journal_bad_edit");
  Result<Journal> j = Journal::create(dir / "j", test_fingerprint());
  REQUIRE(j.ok());
  Edit e = small_move(1, 0, 1);
  std::get<MoveNodes>(e.changes[0]).new_y.push_back(3.0);
  Status s = j->append(RecordKind::kApply, e);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code == ErrorCode::kInvalidArgument);
  CHECK(j->records() == 0);
  CHECK(fs::file_size(dir / "j") == kHeaderBytes2);
  CHECK(j->append(RecordKind::kApply, small_move(1, 0, 1)).ok());
}

TEST_CASE("a torn last record is dropped at every byte offset and nothing else is") {
  const fs::path dir = test::output_dir("journal_torn");
  const fs::path good = dir / "good";
  write_small_journal(good, 3);
  const std::string bytes = slurp(good);
  const std::vector<std::size_t> at = record_offsets(bytes, kHeaderBytes2);
  REQUIRE(at.size() == 3);
  const fs::path cut = dir / "cut";
  for (std::size_t len = at[2]; len < bytes.size(); ++len) {
    CAPTURE(len);
    spit(cut, bytes.substr(0, len));
    Result<Recovered> r = read_journal(cut, test_fingerprint());
    REQUIRE_MESSAGE(r.ok(), why(r));
    CHECK(r->committed() == 2);
    CHECK(r->torn_tail_dropped == (len > at[2]));
    CHECK(r->torn_bytes == len - at[2]);
    CHECK(test::same_edit(r->steps[1].edit, small_move(1, 1, 1.5)));
  }
  // The whole record there, but a byte of it wrong (pages written out of order): dropped too.
  for (std::size_t k = at[2]; k < bytes.size(); ++k) {
    CAPTURE(k);
    std::string bad = bytes;
    bad[k] = static_cast<char>(bad[k] ^ 0x20);
    spit(cut, bad);
    Result<Recovered> r = read_journal(cut, test_fingerprint());
    REQUIRE_MESSAGE(r.ok(), why(r));
    CHECK(r->committed() == 2);
    CHECK(r->torn_tail_dropped);
  }
  // A tail of zeros where the file system extended the file but never wrote the page.
  spit(cut, bytes.substr(0, at[2]) + std::string(4096, '\0'));
  Result<Recovered> z = read_journal(cut, test_fingerprint());
  REQUIRE(z.ok());
  CHECK(z->committed() == 2);
  CHECK(z->torn_bytes == 4096);
}

TEST_CASE("reopening a journal with a torn tail for appending truncates it and appends after the last whole record") {
  const fs::path dir = test::output_dir("journal_torn_append");
  const fs::path path = dir / "j";
  write_small_journal(path, 3);
  const std::string bytes = slurp(path);
  const std::vector<std::size_t> at = record_offsets(bytes, kHeaderBytes2);
  spit(path, bytes.substr(0, at[2] + 13));
  {
    Result<Journal> j = Journal::open_append(path, test_fingerprint());
    REQUIRE_MESSAGE(j.ok(), why(j));
    CHECK(j->records() == 2);
    CHECK(fs::file_size(path) == at[2]);
    REQUIRE(j->append(RecordKind::kRedo, small_move(7, 7, 8)).ok());
  }
  Result<Recovered> r = read_journal(path, test_fingerprint());
  REQUIRE(r.ok());
  REQUIRE(r->committed() == 3);
  CHECK_FALSE(r->torn_tail_dropped);
  CHECK(r->steps[2].kind == RecordKind::kRedo);
  CHECK(test::same_edit(r->steps[2].edit, small_move(7, 7, 8)));
}

TEST_CASE("a corrupt record in the middle is an error naming its index and byte offset") {
  const fs::path dir = test::output_dir("journal_corrupt_middle");
  const fs::path good = dir / "good";
  write_small_journal(good, 4);
  const std::string bytes = slurp(good);
  const std::vector<std::size_t> at = record_offsets(bytes, kHeaderBytes2);
  REQUIRE(at.size() == 4);
  const std::string where = "record 1 at byte " + std::to_string(at[1]);
  const fs::path bad_path = dir / "bad";
  // A flipped payload byte, a wrong index, a wrong kind, a huge length: each an error, never a
  // silent loss of records 2 and 3.
  const std::size_t spots[] = {at[1] + 30, at[1], at[1] + 16, at[1] + 8 + 5, at[2] - 1};
  for (std::size_t spot : spots) {
    CAPTURE(spot);
    std::string bad = bytes;
    bad[spot] = static_cast<char>(bad[spot] ^ 0x41);
    spit(bad_path, bad);
    Result<Recovered> r = read_journal(bad_path, test_fingerprint());
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().code == ErrorCode::kParse);
    CHECK_MESSAGE(r.error().message.find(where) != std::string::npos, why(r));
    CHECK(r.error().file == bad_path.string());
    Result<Journal> j = Journal::open_append(bad_path, test_fingerprint());
    CHECK_FALSE(j.ok());
    CHECK(slurp(bad_path) == bad);  // left as it was, for the user to look at
  }
}

TEST_CASE("a journal written for other deck bytes is reported and not applied") {
  const fs::path dir = test::output_dir("journal_mismatch");
  const fs::path path = dir / "j";
  write_small_journal(path, 2);
  DeckFingerprint other = test_fingerprint();
  other.files[1].hash ^= 1;
  int steps = 0;
  Result<JournalSummary> r = read_journal(path, other, [&](std::uint64_t, RecordKind, Edit&&) -> Status {
    ++steps;
    return ok_status();
  });
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::kChangedOnDisk);
  CHECK(r.error().message.find("include 1 has the same size but other bytes") != std::string::npos);
  CHECK(steps == 0);
  other = test_fingerprint();
  other.files[0].size = 12000;
  Result<Journal> j = Journal::open_append(path, other);
  REQUIRE_FALSE(j.ok());
  CHECK(j.error().code == ErrorCode::kChangedOnDisk);
  CHECK(j.error().message.find("the main file has 12000 bytes now, 12345 when the journal was written") !=
        std::string::npos);
  other = test_fingerprint(1001);
  CHECK(fingerprint_difference(test_fingerprint(), other).find("1001 nodes") != std::string::npos);
  CHECK(fingerprint_difference(test_fingerprint(), test_fingerprint()).empty());
}

TEST_CASE("hostile counts and lengths give errors without allocating their size") {
  const fs::path dir = test::output_dir("journal_hostile");
  const fs::path path = dir / "j";
  { REQUIRE(Journal::create(path, test_fingerprint()).ok()); }
  const std::string header = slurp(path);
  REQUIRE(header.size() == kHeaderBytes2);
  const std::uint64_t seed = header_seed(header, kHeaderBytes2);
  auto payload_with = [](std::uint32_t changes, const std::string& body) {
    std::string p;
    add<std::uint32_t>(p, 0);  // description
    add<std::uint32_t>(p, changes);
    return p + body;
  };
  std::string huge_move;
  add<std::uint8_t>(huge_move, 1);
  add<std::uint32_t>(huge_move, 0xffffffffu);
  std::string move_beyond_deck;  // 1001 nodes: more than the deck's 1000, though the bytes would be there
  add<std::uint8_t>(move_beyond_deck, 1);
  add<std::uint32_t>(move_beyond_deck, 1001);
  move_beyond_deck += std::string(1001 * 52, '\0');
  std::string move_bad_index;
  add<std::uint8_t>(move_bad_index, 1);
  add<std::uint32_t>(move_bad_index, 1);
  add<std::uint32_t>(move_bad_index, 1000);
  move_bad_index += std::string(48, '\0');
  std::string huge_append;
  add<std::uint8_t>(huge_append, 4);
  add<std::uint32_t>(huge_append, 1000);
  add<std::uint8_t>(huge_append, 0);
  add<std::uint32_t>(huge_append, 0x7fffffffu);
  std::string huge_set;
  add<std::uint8_t>(huge_set, 6);
  add<std::uint32_t>(huge_set, 0xfffffff0u);
  std::string unknown_kind;
  add<std::uint8_t>(unknown_kind, 9);
  add<std::uint32_t>(unknown_kind, 0);
  std::string huge_description;
  add<std::uint32_t>(huge_description, 0xffffffffu);
  const std::pair<std::string, std::string> cases[] = {
      {payload_with(1, huge_move), "MoveNodes node count 4294967295 exceeds the bound 1000"},
      {payload_with(1, move_beyond_deck), "MoveNodes node count 1001 exceeds the bound 1000"},
      {payload_with(1, move_bad_index), "MoveNodes nodes[0] = 1000 is not below 1000"},
      {payload_with(1, huge_append), "AppendNodes count 2147483647 needs"},
      {payload_with(1, huge_set), "SetNamedSet name length 4294967280 exceeds"},
      {payload_with(1, unknown_kind), "unknown kind 9"},
      {payload_with(0xffffffffu, ""), "change count 4294967295"},
      {huge_description, "description length 4294967295 exceeds"},
      {payload_with(0, "xyz"), "3 bytes after the last change"},
  };
  for (const auto& item : cases) {
    // Not structured bindings: clang 14 cannot capture one in CAPTURE's lambda.
    const auto& payload = item.first;
    const auto& expect = item.second;
    CAPTURE(expect);
    spit(path, header + frame(seed, 0, 1, payload));
    g_largest_allocation = 0;
    Result<Recovered> r = read_journal(path, test_fingerprint());
    const std::size_t largest = g_largest_allocation;
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().code == ErrorCode::kParse);
    CHECK_MESSAGE(r.error().message.find(expect) != std::string::npos, why(r));
    CHECK(r.error().message.find("record 0 at byte " + std::to_string(kHeaderBytes2)) != std::string::npos);
    CHECK(largest < payload.size() + (1u << 20));  // the record's bytes and a read chunk, nothing of the counts
  }
  // A length field far beyond the file: a torn tail (nothing valid follows), and no allocation.
  spit(path, header + frame(seed, 0, 1, "abc", ~0ull - 1));
  g_largest_allocation = 0;
  Result<Recovered> torn = read_journal(path, test_fingerprint());
  REQUIRE(torn.ok());
  CHECK(torn->torn_tail_dropped);
  CHECK(g_largest_allocation < (2u << 20));

  // Headers: not a journal, a newer version, a file count beyond 65535, a header size that lies.
  std::string h = header;
  h[0] = 'X';
  spit(path, h);
  CHECK(read_journal(path, test_fingerprint()).error().message.find("not a Meshwright journal") != std::string::npos);
  h = header;
  h[8] = 2;
  spit(path, h);
  CHECK(read_journal(path, test_fingerprint()).error().code == ErrorCode::kUnsupported);
  h = header;
  const std::uint32_t many = 0xffffffffu;
  std::memcpy(h.data() + 32, &many, 4);
  spit(path, h);
  g_largest_allocation = 0;
  CHECK(read_journal(path, test_fingerprint()).error().message.find("file count") != std::string::npos);
  CHECK(g_largest_allocation < 4096);
  h = header;
  std::memcpy(h.data() + 12, &many, 4);
  spit(path, h);
  CHECK(read_journal(path, test_fingerprint()).error().message.find("header size") != std::string::npos);
  h = header;
  h[16] ^= 1;  // node count changed: the header checksum catches it
  spit(path, h);
  CHECK(read_journal(path, test_fingerprint()).error().message.find("checksum") != std::string::npos);
  spit(path, "");
  CHECK(read_journal(path, test_fingerprint()).error().code == ErrorCode::kParse);
}

TEST_CASE("random bytes and random damage never crash or hang the reader") {
  const fs::path dir = test::output_dir("journal_fuzz");
  const fs::path good = dir / "good";
  {
    Result<Journal> j = Journal::create(good, test_fingerprint());
    REQUIRE(j.ok());
    REQUIRE(j->append(RecordKind::kApply, every_kind_edit()).ok());
    REQUIRE(j->append(RecordKind::kUndo, small_move(3, 1, 2)).ok());
    REQUIRE(j->append(RecordKind::kApply, every_kind_edit()).ok());
  }
  const std::string bytes = slurp(good);
  const fs::path path = dir / "j";
  std::mt19937_64 rng(14);
  for (int round = 0; round < 3000; ++round) {
    std::string b = bytes;
    const int damage = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < damage; ++k) {
      const std::size_t at = rng() % b.size();
      switch (rng() % 3) {
        case 0: b[at] = static_cast<char>(rng()); break;
        case 1: b.resize(at); break;
        default: b.insert(at, std::string(1 + rng() % 16, static_cast<char>(rng())));
      }
      if (b.empty()) b = "x";
    }
    if (round % 10 == 0) {  // pure noise
      b.resize(rng() % 300);
      for (char& c : b) c = static_cast<char>(rng());
    }
    spit(path, b);
    Result<Recovered> r = read_journal(path, test_fingerprint());
    if (r.ok()) CHECK(r->committed() <= 3);
    Result<JournalSummary> s = scan_journal(path);
    if (!s.ok()) CHECK_FALSE(s.error().message.empty());
    if (r.ok() && s.ok()) CHECK(s->records == r->committed());
  }
}

TEST_CASE("a journal is never written over something that is not a regular file, and an explicit path works") {
  const fs::path dir = test::output_dir("journal_paths");
  fs::create_directories(dir / "folder.mwjournal");
  Result<Journal> j = Journal::create(dir / "folder.mwjournal", test_fingerprint());
  REQUIRE_FALSE(j.ok());
  CHECK(j.error().message.find("not a regular file") != std::string::npos);
  REQUIRE(::mkfifo((dir / "fifo").c_str(), 0600) == 0);
  CHECK_FALSE(Journal::create(dir / "fifo", test_fingerprint()).ok());
  CHECK_FALSE(scan_journal(dir / "fifo").ok());  // and reading it does not block
  Result<Journal> nowhere = Journal::create(dir / "missing_folder" / "j", test_fingerprint());
  REQUIRE_FALSE(nowhere.ok());
  CHECK(nowhere.error().code == ErrorCode::kIo);
  Result<Journal> elsewhere = Journal::create(dir / "elsewhere.journal", test_fingerprint());
  CHECK(elsewhere.ok());
  CHECK_FALSE(fs::exists(dir / "elsewhere.journal.tmp"));
}

TEST_CASE("one session at a time appends to a journal") {
  const fs::path dir = test::output_dir("journal_lock");
  const fs::path path = dir / "j";
  {
    Result<Journal> first = Journal::create(path, test_fingerprint());
    REQUIRE(first.ok());
    Result<Journal> second = Journal::create(path, test_fingerprint());
    REQUIRE_FALSE(second.ok());
    CHECK(second.error().message.find("in use by another Meshwright session") != std::string::npos);
    Result<Journal> append = Journal::open_append(path, test_fingerprint());
    REQUIRE_FALSE(append.ok());
    CHECK(append.error().code == ErrorCode::kIo);
    CHECK(scan_journal(path).ok());  // reading is fine
    REQUIRE(first->append(RecordKind::kApply, small_move(1, 0, 1)).ok());
    REQUIRE(first->on_saved(path, test_fingerprint(7, 7)).ok());  // its own journal: replaced
    CHECK_FALSE(Journal::open_append(path, test_fingerprint(7, 7)).ok());
  }
  Result<Journal> later = Journal::open_append(path, test_fingerprint(7, 7));
  CHECK(later.ok());
}

TEST_CASE("clear drops the records and on_saved starts a fresh journal for the saved deck") {
  const fs::path dir = test::output_dir("journal_saved");
  const fs::path path = dir / "car.k.mwjournal";
  Result<Journal> j = Journal::create(path, test_fingerprint());
  REQUIRE(j.ok());
  REQUIRE(j->append(RecordKind::kApply, small_move(1, 0, 1)).ok());
  REQUIRE(j->clear().ok());
  CHECK(j->records() == 0);
  CHECK(fs::file_size(path) == kHeaderBytes2);
  REQUIRE(j->append(RecordKind::kApply, small_move(1, 0, 1)).ok());
  CHECK(read_journal(path, test_fingerprint())->committed() == 1);

  // Saved in place: the same path, the new deck's fingerprint, no records.
  const DeckFingerprint saved = test_fingerprint(1000, 801);
  REQUIRE(j->on_saved(path, saved).ok());
  CHECK(j->records() == 0);
  CHECK(scan_journal(path)->deck == saved);
  CHECK(scan_journal(path)->records == 0);
  REQUIRE(j->append(RecordKind::kApply, small_move(2, 0, 1)).ok());
  CHECK(read_journal(path, saved)->committed() == 1);
  CHECK(read_journal(path, test_fingerprint()).error().code == ErrorCode::kChangedOnDisk);

  // Saved as another deck: the old journal goes, the new one sits beside the new deck.
  const fs::path other = dir / "car_v2.k.mwjournal";
  REQUIRE(j->on_saved(other, test_fingerprint(5, 5)).ok());
  CHECK_FALSE(fs::exists(path));
  CHECK(fs::exists(other));
  CHECK(j->path() == other);
}

TEST_CASE("replay restores positions, flags and the undo history; probe_recovery says what is there") {
  const fs::path dir = test::output_dir("journal_replay");
  Result<generate::Generated> g = generate::generate({.preset = generate::Preset::kPlate, .target_elements = 2000});
  REQUIRE(g.ok());
  io::Deck deck;
  deck.model = g->model;
  deck.source.files.push_back({dir / "plate.k", "", -1, 0, "*KEYWORD\n*END\n", nullptr});
  deck.source.node_cards.resize(deck.model.nodes.size());
  deck.source.shell_cards.resize(deck.model.shells.size());
  const DeckFingerprint fp = fingerprint(deck.source);
  const fs::path path = journal_path_for(dir / "plate.k");
  const DocumentOptions opt{.keep_original_surface = false};

  CHECK(probe_recovery(deck).state == RecoveryProbe::State::kNone);
  Document live(deck, opt);
  Result<std::unique_ptr<DocumentJournal>> j = DocumentJournal::start(live, path);  // built in code: no path of its own
  REQUIRE(j.ok());
  CHECK(probe_recovery(deck).state == RecoveryProbe::State::kEmpty);
  test::StepGenerator gen(7);
  for (int k = 0; k < 60; ++k) REQUIRE(test::take_step(live, gen.next(live)).ok());
  CHECK((*j)->journal().records() == 60);
  const RecoveryProbe probe = probe_recovery(deck);
  CHECK(probe.state == RecoveryProbe::State::kRecoverable);
  CHECK(probe.steps == 60);
  CHECK(probe.journal == path);
  CHECK(probe.message.find("60 steps to recover") != std::string::npos);

  live.set_observer(nullptr);
  j->reset();  // the session ends (its journal lock with it)
  Document back(deck, opt);
  JournalSummary summary;
  Result<std::unique_ptr<DocumentJournal>> bj = DocumentJournal::recover(back, path, &summary);
  REQUIRE_MESSAGE(bj.ok(), why(bj));
  CHECK(summary.records == 60);
  CHECK(test::same_state(back.model(), live.model()));
  CHECK(back.history().undo_count() == live.history().undo_count());
  CHECK(back.history().redo_count() == live.history().redo_count());
  // The recovered document journals on after the recovered steps.
  REQUIRE(test::take_step(back, gen.next(back)).ok());
  CHECK(scan_journal(path)->records == 61);
  back.set_observer(nullptr);
  REQUIRE(back.undo().ok());
  while (live.can_undo()) {  // the history too: every undo lands on the same state
    REQUIRE(live.undo().ok());
    REQUIRE(back.undo().ok());
    CHECK(test::same_state(back.model(), live.model()));
  }
  CHECK_FALSE(back.can_undo());

  // The deck changed since: a mismatch, reported, not applied.
  io::Deck changed = deck;
  changed.source.files[0].text += "$ comment\n";
  CHECK(probe_recovery(changed).state == RecoveryProbe::State::kMismatch);
  Document other(changed, opt);
  Result<std::unique_ptr<DocumentJournal>> oj = DocumentJournal::recover(other, path);
  REQUIRE_FALSE(oj.ok());
  CHECK(oj.error().code == ErrorCode::kChangedOnDisk);
  CHECK(test::same_state(other.model(), deck.model));
  CHECK_FALSE(other.can_undo());
  // An explicit journal path, and one that is not a journal.
  spit(dir / "garbage", "not a journal at all, not at all, not at all, not at all");
  CHECK(probe_recovery(deck, dir / "garbage").state == RecoveryProbe::State::kUnreadable);
  CHECK(probe_recovery(deck, dir / "nothing_here").state == RecoveryProbe::State::kNone);
}

TEST_CASE("replay reports an undo record that does not match what the history undoes") {
  const fs::path dir = test::output_dir("journal_diverged");
  const fs::path path = dir / "j";
  io::Deck deck;
  for (int k = 0; k < 4; ++k) deck.model.nodes.add(k + 1, k, k, k);
  const DeckFingerprint fp{4, 0, {{1, 2}}};
  {
    Result<Journal> j = Journal::create(path, fp);
    REQUIRE(j.ok());
    REQUIRE(j->append(RecordKind::kApply, small_move(1, 1, 5)).ok());
    REQUIRE(j->append(RecordKind::kUndo, small_move(1, 5, 4)).ok());  // claims it went to 4, not back to 1
  }
  Document doc(std::move(deck));
  Result<JournalSummary> s = replay(doc, path, fp);
  REQUIRE_FALSE(s.ok());
  CHECK_MESSAGE(s.error().message.find("replaying record 1 (undo) failed") != std::string::npos, why(s));
}

// Moves `count` nodes from `first` by `d` (deck units), as a one-change edit of the document.
Edit move_edit(const Document& doc, std::uint32_t first, std::uint32_t count, double d) {
  const Model& m = doc.model();
  MoveNodes mv;
  for (std::uint32_t k = first; k < first + count; ++k) {
    mv.nodes.push_back(NodeIndex(k));
    mv.old_x.push_back(m.nodes.x[k]);
    mv.old_y.push_back(m.nodes.y[k]);
    mv.old_z.push_back(m.nodes.z[k]);
    mv.new_x.push_back(m.nodes.x[k] + d);
    mv.new_y.push_back(m.nodes.y[k] - d / 3);
    mv.new_z.push_back(m.nodes.z[k] + d / 7);
  }
  Edit e;
  e.description = "move";
  e.changes.emplace_back(std::move(mv));
  return e;
}

Edit shell_flag_edit(const Document& doc, std::uint32_t shell, std::uint8_t bits) {
  const std::uint8_t old = doc.model().shells.flags[shell];
  Edit e;
  e.changes.emplace_back(SetShellFlags{{ShellIndex(shell)}, {old}, {static_cast<std::uint8_t>(old ^ bits)}});
  return e;
}

// The session's document and one reopened from `saved` and recovered from its journal agree:
// positions and node flags bit for bit, shell flags and shell sets with `deleted_shell` (deleted
// in the session, left out of the saved deck) mapped out.
void check_recovered_like(const Document& session, const fs::path& saved, std::uint64_t steps,
                          std::optional<std::uint32_t> deleted_shell = {}) {
  Result<RecoveryProbe> p = probe_recovery_at(saved);
  REQUIRE(p.ok());
  CHECK_MESSAGE(p->state == RecoveryProbe::State::kRecoverable, p->message);
  CHECK(p->steps == steps);
  Result<Document> reopened = Document::open(saved, {}, {}, {.keep_original_surface = false});
  REQUIRE(reopened.ok());
  Result<std::unique_ptr<DocumentJournal>> rj = DocumentJournal::recover(*reopened);
  REQUIRE_MESSAGE(rj.ok(), why(rj));
  const Model& a = reopened->model();
  const Model& b = session.model();
  CHECK(test::same_bits(a.nodes.x, b.nodes.x));
  CHECK(test::same_bits(a.nodes.y, b.nodes.y));
  CHECK(test::same_bits(a.nodes.z, b.nodes.z));
  CHECK(a.nodes.flags == b.nodes.flags);
  auto map = [&](std::uint32_t k) { return deleted_shell && k > *deleted_shell ? k - 1 : k; };
  std::vector<std::uint8_t> session_shell_flags;
  for (std::uint32_t k = 0; k < b.shells.size(); ++k)
    if (!deleted_shell || k != *deleted_shell) session_shell_flags.push_back(b.shells.flags[k]);
  CHECK(a.shells.flags == session_shell_flags);
  for (const auto& named : session.named_sets()) {
    const auto& name = named.first;
    const auto& set = named.second;
    CAPTURE(name);
    REQUIRE(reopened->named_set(name) != nullptr);
    std::vector<std::uint32_t> expect;
    for (std::uint32_t k : set.members)
      if (set.kind == SetKind::kNodes) expect.push_back(k);
      else if (!deleted_shell || k != *deleted_shell) expect.push_back(map(k));
    CHECK(reopened->named_set(name)->members == expect);
  }
  CHECK(reopened->named_sets().size() == session.named_sets().size());
  reopened->set_observer(nullptr);
}

TEST_CASE("after a save the journal starts afresh beside the saved deck, and a reopened deck recovers from it") {
  const fs::path dir = test::output_dir("journal_save_reopen");
  Result<generate::Generated> g = generate::generate({.preset = generate::Preset::kRail, .target_elements = 3000});
  REQUIRE(g.ok());
  const fs::path deck_path = dir / "rail.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck_path).ok());
  const DocumentOptions opt{.keep_original_surface = false};
  Result<Document> doc = Document::open(deck_path, {}, {}, opt);
  REQUIRE(doc.ok());
  Result<std::unique_ptr<DocumentJournal>> j = DocumentJournal::start(*doc);
  REQUIRE(j.ok());
  CHECK((*j)->journal().path() == journal_path_for(deck_path));
  test::StepGenerator gen(3);
  for (int k = 0; k < 10; ++k) REQUIRE(test::take_step(*doc, gen.next(*doc)).ok());
  // Before the save: random moves and flags, a named set, and a move last. The deck's number
  // fields may round moved positions: the base record keeps their bits.
  const std::uint32_t members[] = {4, 9, 20};
  Result<Edit> set = set_named_set_edit(*doc, "flange", SetKind::kShells, members);
  REQUIRE(set.ok());
  REQUIRE(doc->apply(*set).ok());
  REQUIRE(doc->apply(move_edit(*doc, 100, 50, 0.1)).ok());
  CHECK(scan_journal(journal_path_for(deck_path))->steps() == 12);

  SUBCASE("a save that keeps the numbering: history goes on, undo past the save is recovered") {
    const fs::path saved = dir / "rail_v2.k";
    Result<io::WriteReport> w = doc->save(saved);
    REQUIRE_MESSAGE(w.ok(), why(w));
    CHECK_FALSE(fs::exists(journal_path_for(deck_path)));  // its steps are in the saved deck now
    REQUIRE(fs::exists(journal_path_for(saved)));
    CHECK(scan_journal(journal_path_for(saved))->steps() == 0);  // a base record only
    CHECK(scan_journal(journal_path_for(saved))->records == 1);
    REQUIRE(doc->apply(move_edit(*doc, 10, 30, -0.3)).ok());
    REQUIRE(doc->apply(shell_flag_edit(*doc, 10, kShellSelected)).ok());
    REQUIRE(doc->undo().ok());
    REQUIRE(doc->redo().ok());
    REQUIRE(doc->apply(move_edit(*doc, 400, 5, 1.0 / 3.0)).ok());
    REQUIRE(doc->undo().ok());
    REQUIRE(doc->undo().ok());
    REQUIRE(doc->undo().ok());
    REQUIRE(doc->undo().ok());  // the move before the save
    REQUIRE(doc->undo().ok());  // and the named set
    doc->set_observer(nullptr);
    j->reset();
    check_recovered_like(*doc, saved, 10);
  }
  SUBCASE("a save that renumbers (a shell deleted, a node added): later records are mapped to the saved deck") {
    REQUIRE(doc->apply(shell_flag_edit(*doc, 5, kShellDeleted)).ok());
    const Model& m = doc->model();
    Edit add_node;
    AppendNodes an;
    an.first = NodeIndex(static_cast<std::uint32_t>(m.nodes.size()));
    an.label = {99999999};
    an.x = {1.25};
    an.y = {2.5};
    an.z = {-3.75};
    an.flags = {0};
    add_node.changes.emplace_back(an);
    REQUIRE(doc->apply(add_node).ok());
    const fs::path saved = dir / "rail_v3.k";
    Result<io::WriteReport> w = doc->save(saved);
    REQUIRE_MESSAGE(w.ok(), why(w));
    // After it: steps on shells 10 and 30 (9 and 29 of the saved deck), undo and redo; the named
    // set's members 9 and 20 become 8 and 19.
    REQUIRE(doc->apply(move_edit(*doc, 10, 30, -0.3)).ok());
    REQUIRE(doc->apply(shell_flag_edit(*doc, 10, kShellSelected)).ok());
    REQUIRE(doc->undo().ok());
    REQUIRE(doc->redo().ok());
    REQUIRE(doc->apply(shell_flag_edit(*doc, 30, kShellSelected)).ok());
    doc->set_observer(nullptr);
    j->reset();
    check_recovered_like(*doc, saved, 5, 5);
  }
}

// THE crash test: a child process takes random steps with a journal attached and is killed with
// SIGKILL at a random moment; recovery must bring back every step it acknowledged (after the
// append returned), at most the one in flight beyond it, nothing else, bit for bit.
TEST_CASE("after SIGKILL at random moments every committed step comes back and nothing else") {
  const fs::path dir = test::output_dir("journal_crash");
  Result<generate::Generated> g =
      generate::generate({.preset = generate::Preset::kSample, .target_elements = 20000, .noise = 0.1});
  REQUIRE(g.ok());
  const fs::path deck_path = dir / "crash.k";
  REQUIRE(io::export_deck(g->model, io::DeckFormat::kLsDyna, deck_path).ok());
  Result<io::Deck> deck = io::read_deck(deck_path);
  REQUIRE(deck.ok());
  const DeckFingerprint fp = fingerprint(deck->source);
  const fs::path journal = journal_path_for(deck_path);

  std::mt19937_64 rng(20261225);
  constexpr int kRounds = 30;
  int rounds_with_steps = 0, rounds_in_flight = 0;
  std::uint64_t most_steps = 0;
  for (int round = 0; round < kRounds; ++round) {
    CAPTURE(round);
    fs::remove(journal);
    const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(round);
    const bool wait_ready = round % 5 != 0;  // every fifth round may kill it while it opens the deck
    const auto delay = std::chrono::microseconds(rng() % (round % 3 == 0 ? 3000 : 250000));

    int out[2];
    REQUIRE(::pipe(out) == 0);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    const std::string seed_text = std::to_string(seed);
    std::string a0 = MW_JOURNAL_CHILD, a1 = deck_path.string(), a2 = journal.string();
    char* argv[] = {a0.data(), a1.data(), a2.data(), const_cast<char*>(seed_text.c_str()), nullptr};
    pid_t pid = -1;
    REQUIRE(::posix_spawn(&pid, MW_JOURNAL_CHILD, &fa, nullptr, argv, environ) == 0);
    posix_spawn_file_actions_destroy(&fa);
    ::close(out[1]);

    std::vector<std::uint64_t> acks;
    auto read_one = [&](std::uint64_t& v) {
      std::size_t got = 0;
      while (got < 8) {
        const ssize_t n = ::read(out[0], reinterpret_cast<char*>(&v) + got, 8 - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        got += static_cast<std::size_t>(n);
      }
      return true;
    };
    bool ready = false;
    if (wait_ready) {
      std::uint64_t v = 0;
      REQUIRE(read_one(v));
      REQUIRE(v == ~std::uint64_t{0});
      ready = true;
    }
    std::this_thread::sleep_for(delay);
    ::kill(pid, SIGKILL);
    for (std::uint64_t v = 0; read_one(v);) {
      if (v == ~std::uint64_t{0}) ready = true;
      else acks.push_back(v);
    }
    ::close(out[0]);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE_MESSAGE(WIFSIGNALED(status), "the child ended by itself (status " << status << ")");
    for (std::size_t k = 0; k < acks.size(); ++k) REQUIRE(acks[k] == k + 1);
    const std::uint64_t acked = acks.size();

    if (!ready) {  // killed before the journal existed, or while creating it: nothing committed
      CHECK(acked == 0);
      if (!fs::exists(journal)) continue;
    }
    Result<Recovered> rec = read_journal(journal, fp);
    REQUIRE_MESSAGE(rec.ok(), why(rec));
    const std::uint64_t got = rec->committed();
    CHECK(got >= acked);      // every acknowledged step
    CHECK(got <= acked + 1);  // at most the one in flight
    if (got > acked) ++rounds_in_flight;
    if (got > 0) ++rounds_with_steps;
    most_steps = std::max(most_steps, got);

    // Nothing else: the records are exactly the steps the child took, in order.
    const DocumentOptions opt{.keep_original_surface = false};
    Document reference(*deck, opt);
    test::StepGenerator gen(seed);
    for (std::uint64_t k = 0; k < got; ++k) {
      const test::Step s = gen.next(reference);
      REQUIRE(rec->steps[k].kind == s.kind);
      if (s.kind == RecordKind::kApply) REQUIRE(test::same_edit(rec->steps[k].edit, s.edit));
      REQUIRE(test::take_step(reference, s).ok());
    }
    // Recovery into a fresh document: positions, flags and the undo history as the reference's.
    Document recovered(*deck, opt);
    Result<JournalSummary> rs = replay(recovered, journal, fp);
    REQUIRE_MESSAGE(rs.ok(), why(rs));
    CHECK(test::same_state(recovered.model(), reference.model()));
    CHECK(recovered.history().undo_count() == reference.history().undo_count());
    CHECK(recovered.history().redo_count() == reference.history().redo_count());
    for (int k = 0; k < 5 && reference.can_undo(); ++k) {
      REQUIRE(reference.undo().ok());
      REQUIRE(recovered.undo().ok());
      CHECK(test::same_state(recovered.model(), reference.model()));
    }
    // And the journal takes further steps after the recovered ones.
    Result<Journal> again = Journal::open_append(journal, fp);
    REQUIRE_MESSAGE(again.ok(), why(again));
    CHECK(again->records() == got);
    CHECK(fs::file_size(journal) == again->file_bytes());
  }
  MESSAGE("crash rounds: " << kRounds << ", with committed steps: " << rounds_with_steps
                           << ", with the in-flight step on disk: " << rounds_in_flight << ", most steps: " << most_steps);
  CHECK(rounds_with_steps >= kRounds / 2);  // the delays reach well into the series
}

}  // namespace mw::edit
