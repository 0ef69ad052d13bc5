// The process test_journal's crash test kills: opens a deck, attaches a fresh journal and takes
// random steps on an edit::Document (tests/journal/journal_support.h) until it is killed, writing the number of
// committed steps (a little-endian u64) to stdout after each append returned.
//
//   journal_crash_child DECK JOURNAL SEED
//
// It writes u64 max once the deck is open and the journal created ("ready"). Exit 2 on a usage
// error, 1 on any failure (the message on stderr).
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/edit/journal.h"
#include "core/io/deck_io.h"
#include "tests/journal/journal_support.h"

namespace {

bool write_u64(std::uint64_t v) {
  const char* p = reinterpret_cast<const char*>(&v);
  std::size_t done = 0;
  while (done < sizeof v) {
    const ssize_t n = ::write(STDOUT_FILENO, p + done, sizeof v - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

int fail(const mw::Error& e) {
  std::fprintf(stderr, "journal_crash_child: %s\n", e.to_string().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: journal_crash_child DECK JOURNAL SEED\n");
    return 2;
  }
  using namespace mw;
  // The original surface is not needed for moves; fitting it would only delay the first step.
  Result<edit::Document> doc = edit::Document::open(argv[1], {}, {}, {.keep_original_surface = false});
  if (!doc) return fail(doc.error());
  Result<std::unique_ptr<edit::DocumentJournal>> journal = edit::DocumentJournal::start(*doc, std::filesystem::path(argv[2]));
  if (!journal) return fail(journal.error());
  test::StepGenerator gen(std::strtoull(argv[3], nullptr, 10));
  if (!write_u64(~std::uint64_t{0})) return 1;
  for (std::uint64_t committed = 1;; ++committed) {
    const test::Step s = gen.next(*doc);
    if (Status st = test::take_step(*doc, s); !st) return fail(st.error());
    if (!write_u64(committed)) return 1;
  }
}
