// The process test_journal's crash test kills: opens a deck, attaches a fresh journal and takes
// random steps (tests/journal/journal_support.h) until it is killed, writing the number of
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
  Result<io::Deck> deck = io::read_deck(argv[1]);
  if (!deck) return fail(deck.error());
  const edit::DeckFingerprint fp = edit::fingerprint(deck->source);
  Result<edit::Journal> journal = edit::Journal::create(argv[2], fp);
  if (!journal) return fail(journal.error());
  test::StandInDocument doc(std::move(deck->model));
  doc.attach(&*journal);
  test::StepGenerator gen(std::strtoull(argv[3], nullptr, 10));
  if (!write_u64(~std::uint64_t{0})) return 1;
  for (std::uint64_t committed = 1;; ++committed) {
    const test::Step s = gen.next(doc);
    if (Status st = test::take_step(doc, s); !st) return fail(st.error());
    if (!write_u64(committed)) return 1;
  }
}
