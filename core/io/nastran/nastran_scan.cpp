#include "core/io/nastran/nastran_scan.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <deque>
#include <new>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>

#include "core/base/fresh_storage.h"
#include "core/io/file_io.h"
#include "core/io/mapped_text.h"
#include "core/io/nastran/nastran_cards.h"
#include "core/io/text_fields.h"

namespace mw::io::nastran {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxIncludeLines = 64;  // a quoted include name spans at most this many lines
constexpr std::size_t kMaxOrphanWarnings = 20;
// Bulk data longer than two pieces is scanned in pieces on TBB workers. The cut points
// depend on the text only, so the cards are the same for any thread count.
constexpr std::uint64_t kScanPieceBytes = std::uint64_t{4} << 20;
constexpr std::size_t kMaxScanPieces = 1024;

std::string_view ltrim(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}

bool is_include_line(std::string_view line) {
  const std::string_view t = ltrim(line);
  if (!istarts_with(t, "INCLUDE")) return false;
  return t.size() == 7 || t[7] == ' ' || t[7] == '\t' || t[7] == '\'' || t[7] == '"';
}

// True when the text has an executive/case control part, i.e. bulk data starts only after
// BEGIN BULK. A file without BEGIN BULK or CEND is all bulk data (an include, a bare deck).
bool has_sections(std::string_view text) {
  std::uint64_t pos = 0;
  while (pos < text.size()) {
    const TextLine l = line_at(text, pos);
    pos = l.next;
    const std::string_view t = ltrim(l.text);
    if (t.empty() || (t[0] != 'B' && t[0] != 'b' && t[0] != 'C' && t[0] != 'c')) continue;
    if (is_begin_bulk(t) || iequals(trim(t), "CEND")) return true;
  }
  return false;
}

struct IncludeStatement {
  std::string name;
  std::uint64_t end = 0;     // offset after the statement
  std::uint32_t lines = 1;   // physical lines it spans
  std::uint32_t column = 1;  // 1-based column of the file name
};

// Parses INCLUDE 'name' starting at `pos`; a quoted name may continue over lines, leading and
// trailing blanks of each piece dropped. An unquoted name is the first word.
Result<IncludeStatement> parse_include(std::string_view text, std::uint64_t pos, const std::string& file,
                                       int line) {
  IncludeStatement st;
  TextLine l = line_at(text, pos);
  const std::string_view t = ltrim(l.text);
  const std::size_t lead = l.text.size() - t.size();
  std::string_view rest = ltrim(t.substr(7));
  st.column = static_cast<std::uint32_t>(l.text.size() - rest.size() + 1);
  st.end = l.next;
  if (rest.empty() || rest[0] == '$')
    return make_error(ErrorCode::kParse, "INCLUDE names no file", file, line, static_cast<int>(lead + 8),
                      "INCLUDE");
  const char q = rest[0];
  if (q != '\'' && q != '"') {
    std::size_t e = 0;
    while (e < rest.size() && rest[e] != ' ' && rest[e] != '\t' && rest[e] != '$') ++e;
    st.name = std::string(rest.substr(0, e));
    return st;
  }
  std::string_view piece = rest.substr(1);
  for (std::size_t n = 0;; ++n) {
    const std::size_t close = piece.find(q);
    if (close != std::string_view::npos) {
      st.name += trim(piece.substr(0, close));
      break;
    }
    st.name += trim(piece);
    if (n + 1 >= kMaxIncludeLines || l.next >= text.size())
      return make_error(ErrorCode::kParse, "INCLUDE file name has no closing quote", file, line,
                        static_cast<int>(st.column), "INCLUDE");
    l = line_at(text, l.next);
    piece = l.text;
    st.end = l.next;
    ++st.lines;
  }
  if (trim(st.name).empty())
    return make_error(ErrorCode::kParse, "INCLUDE names an empty file", file, line,
                      static_cast<int>(st.column), "INCLUDE");
  return st;
}

fs::path canonical_or_normal(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  if (ec || c.empty()) c = fs::absolute(p, ec).lexically_normal();
  return c;
}

// What the scan does with the bulk data line at `pos`: the in-bulk step of Scanner::scan for
// every line that needs no state (blank lines and cards). kSpecial: an INCLUDE, ENDDATA,
// BEGIN ..., a continuation line without a card or a card too long: the serial scan handles it.
enum class BulkStep : std::uint8_t { kBlank, kCard, kSpecial };

struct BulkLine {
  BulkStep step = BulkStep::kSpecial;
  std::uint64_t next = 0;     // where the scan goes on
  std::uint32_t skipped = 1;  // physical lines up to `next`
  std::uint32_t length = 0;   // kCard: bytes of the card
  std::uint16_t code = 0;     // kCard: the classifier's code (0 without a classifier)
};

// `l`: the line at the scan's position; `after` gets the line at b.next when the card's end
// found it (after->begin == b.next), so the next step need not split it again.
BulkLine bulk_line(std::string_view text, const TextLine& l, CardClassifier classify, TextLine* after) {
  BulkLine b;
  const std::uint64_t pos = l.begin;
  const LineKind kind = classify_line(l.text);
  if (kind == LineKind::kBlank) {
    b.step = BulkStep::kBlank;
    b.next = l.next;
    return b;
  }
  if (kind == LineKind::kContinuation) return b;
  // A start line begins with its name: INCLUDE, ENDDATA and BEGIN need an I, E or B.
  const char c0 = static_cast<char>(l.text[0] & ~0x20);
  if (c0 == 'I' && is_include_line(l.text)) return b;
  char buf[16];
  const std::string_view name = card_name_of(l.text, buf);
  if ((c0 == 'E' && name == "ENDDATA") || (c0 == 'B' && is_begin_bulk(l.text))) return b;
  const CardExtent x = card_extent(text, l, after);
  if (x.end - pos > std::numeric_limits<std::uint32_t>::max()) return b;
  b.step = BulkStep::kCard;
  b.next = x.next;  // blank and comment lines after the card are done with too
  b.skipped = x.skipped;
  b.length = static_cast<std::uint32_t>(x.end - pos);
  b.code = classify ? classify(name) : std::uint16_t{0};
  return b;
}

// Where the pieces put their cards: one allocation for all, a window per piece of a card
// per 24 bytes of its text (more than any real deck has: a GRID line in 8 columns is ~45
// bytes), advised for huge pages and touched only where written. Per-piece vectors faulted
// their 4 KiB pages one by one: a third of the reader's page faults on a 1e6-shell deck.
// A piece with more cards than its window puts the rest in its `spill` vector.
// When the pieces follow each other with nothing between them (the usual deck), their cards
// are moved down to the pool's start and the pool becomes the card list (CardBuffer::adopt):
// no second list of fresh pages.
struct CardPool {
  struct Free {
    void operator()(CardSpan* p) const { ::operator delete(p); }
  };
  std::unique_ptr<CardSpan, Free> data;
  std::size_t capacity = 0;
  explicit CardPool(std::size_t n) : capacity(std::max<std::size_t>(1, n)) {
    // CardSpan is an implicit-lifetime aggregate: raw storage holds it once written.
    data.reset(static_cast<CardSpan*>(::operator new(capacity * sizeof(CardSpan), std::nothrow)));
    if (data) advise_huge_pages(data.get(), capacity * sizeof(CardSpan));
  }
};

// Cards of bulk data text [begin, end) scanned on their own, up to the first special line.
struct ScanPiece {
  std::uint64_t begin = 0, end = 0;
  CardSpan* window = nullptr;   // in the CardPool; line: counted from the piece's first line (0)
  std::size_t capacity = 0, count = 0;
  std::vector<CardSpan> spill;  // cards past the window's capacity
  std::uint64_t stop = 0;       // `end`, or the special line the serial scan takes over at
  std::uint32_t lines = 0;      // physical lines from `begin` to `stop`
  std::uint64_t hash = 0;       // range_hash of [begin, end), when asked

  void add(const CardSpan& c) {
    if (count < capacity) window[count++] = c;
    else spill.push_back(c);
  }
  std::size_t size() const { return count + spill.size(); }
};

void scan_piece(std::string_view text, std::uint32_t fi, CardClassifier classify, ScanPiece& piece) {
  std::uint64_t pos = piece.begin;
  std::uint32_t line = 0;
  TextLine l = line_at(text, pos), after;
  while (pos < piece.end) {
    after.begin = ~std::uint64_t{0};
    const BulkLine b = bulk_line(text, l, classify, &after);
    if (b.step == BulkStep::kSpecial) break;
    if (b.step == BulkStep::kCard && (b.code != 0 || !classify)) piece.add(CardSpan{pos, b.length, fi, line, b.code});
    pos = b.next;
    line += b.skipped;
    if (pos >= piece.end) break;
    l = after.begin == pos ? after : line_at(text, pos);
  }
  piece.stop = pos;
  piece.lines = line;
}

// True when a card starts at line start `p` whatever came before: the line starts with a card
// name and the line above holds fields and does not carry the marker it repeats.
bool starts_card(std::string_view text, std::uint64_t p) {
  if (p == 0 || p >= text.size() || text[p - 1] != '\n') return false;
  const TextLine l = line_at(text, p);
  if (classify_line(l.text) != LineKind::kStart) return false;
  const std::size_t above_nl = p >= 2 ? text.rfind('\n', p - 2) : std::string_view::npos;
  const std::uint64_t above = above_nl == std::string_view::npos ? 0 : above_nl + 1;
  std::string_view prev = text.substr(above, p - 1 - above);
  if (!prev.empty() && prev.back() == '\r') prev.remove_suffix(1);
  if (classify_line(prev) == LineKind::kBlank) return false;
  return !continues_by_marker(prev, l.text);
}

// Pieces of about kScanPieceBytes covering [begin, text.size()), each starting at a card.
std::vector<ScanPiece> cut_pieces(std::string_view text, std::uint64_t begin) {
  const std::uint64_t size = text.size() - begin;
  const std::uint64_t n = std::min<std::uint64_t>(kMaxScanPieces, size / kScanPieceBytes);
  std::vector<ScanPiece> pieces;
  std::uint64_t start = begin;
  for (std::uint64_t k = 1; k < n; ++k) {
    std::uint64_t p = begin + size / n * k;
    if (p <= start) continue;
    // The next line start, then the first line that surely starts a card (within a piece).
    p = text.find('\n', p - 1);
    const std::uint64_t limit = std::min<std::uint64_t>(text.size(), p + kScanPieceBytes / 2);
    while (p != std::string_view::npos && p + 1 < limit && !starts_card(text, p + 1)) p = text.find('\n', p + 1);
    if (p == std::string_view::npos || p + 1 >= limit) continue;
    ScanPiece piece;
    piece.begin = start;
    piece.end = p + 1;
    pieces.push_back(std::move(piece));
    start = p + 1;
  }
  ScanPiece last;
  last.begin = start;
  last.end = text.size();
  pieces.push_back(std::move(last));
  return pieces;
}

class Scanner {
 public:
  Scanner(std::vector<SourceFile>& files, const ReadOptions& options, CardBuffer& cards,
          Diagnostics& warnings, CardClassifier classify, std::vector<HashedRange>* hashed)
      : files_(files), options_(options), cards_(cards), warnings_(warnings), classify_(classify), hashed_(hashed) {}

  Status run() {
    const bool sections = has_sections(files_[0].view());
    in_bulk_ = !sections;
    stack_.push_back(canonical_or_normal(files_[0].path));
    Status s = scan(0, 0);
    if (!s) return s;
    if (orphans_ > kMaxOrphanWarnings)
      warnings_.push_back(Diagnostic{Severity::kWarning, files_[0].path.string(), 0, 0, {},
                                     std::to_string(orphans_ - kMaxOrphanWarnings) +
                                         " more continuation lines without a card before them; kept as is"});
    // A deck with executive / case control ends its bulk data with ENDDATA; without it the file
    // was most likely cut short (a copy or a download that stopped), and what was read is less
    // than the deck. Bare bulk data files (includes, BWB's .blk) need no ENDDATA.
    if (sections && !ended_) truncation_warning();
    // The pieces' cards into the room the scan left for them, on TBB workers.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, copies_.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k < r.end(); ++k) {
                          const PieceCopy& c = copies_[k];
                          std::size_t at = c.dest;
                          for (std::size_t i = 0; i < c.piece->count; ++i, ++at) {
                            cards_[at] = c.piece->window[i];
                            cards_[at].line += c.line;
                          }
                          for (const CardSpan& x : c.piece->spill) {
                            cards_[at] = x;
                            cards_[at++].line += c.line;
                          }
                        }
                      });
    copies_.clear();
    pools_.clear();
    return ok_status();
  }

 private:
  Status scan(std::uint32_t fi, int depth) {
    std::uint64_t pos = 0;
    std::uint32_t line = 1;
    std::vector<ScanPiece>& pieces = piece_lists_.emplace_back();  // of this file's bulk data, once in bulk data
    std::unique_ptr<CardPool> pool;  // their cards
    bool in_pool = false;            // the pool became cards_ (adopt_pool)
    std::size_t next_piece = 0;
    while (!ended_) {
      const std::string_view text = files_[fi].view();  // re-read: includes may grow `files_`
      if (pos >= text.size()) break;
      if (in_bulk_ && pieces.empty() && options_.parallel && text.size() - pos >= 2 * kScanPieceBytes) {
        pieces = cut_pieces(text, pos);
        std::size_t pooled = 0;
        for (const ScanPiece& q : pieces) pooled += (q.end - q.begin) / 24 + 16;
        pool = std::make_unique<CardPool>(pooled);
        std::size_t at = 0;
        for (ScanPiece& q : pieces) {
          q.capacity = pool->data ? (q.end - q.begin) / 24 + 16 : 0;  // no pool: every card spills
          q.window = pool->data ? pool->data.get() + at : nullptr;
          at += q.capacity;
        }
        // A mapped file is hashed for MappedText::seal piece by piece, while in cache.
        const bool hash = hashed_ && fi == 0 && files_[fi].mapping;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pieces.size(), 1),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                            for (std::size_t i = r.begin(); i < r.end(); ++i) {
                              scan_piece(text, fi, classify_, pieces[i]);
                              if (hash) pieces[i].hash = range_hash(text, pieces[i].begin, pieces[i].end);
                            }
                          });
        if (hash)
          for (const ScanPiece& q : pieces) hashed_->push_back({q.begin, q.end, q.hash});
      }
      // A piece holds what the loop below would find from its start up to its stop: taken
      // when the loop arrives at its start (a statement over several lines may step past it).
      while (next_piece < pieces.size() && pieces[next_piece].begin < pos) ++next_piece;
      if (next_piece < pieces.size() && pieces[next_piece].begin == pos) {
        ScanPiece& p = pieces[next_piece++];
        if (pool) {  // the first piece taken
          const std::size_t first = next_piece - 1;
          bool consecutive = cards_.empty() && pool->data;
          for (std::size_t k = first; k < pieces.size() && consecutive; ++k)
            consecutive = pieces[k].spill.empty() && (k + 1 == pieces.size() || pieces[k].stop == pieces[k].end);
          if (consecutive) {
            adopt_pool(pieces, first, line, std::move(pool));
            in_pool = true;
          } else {
            std::size_t total = cards_.size();
            for (const ScanPiece& q : pieces) total += q.size();
            cards_.reserve(total);
            pools_.push_back(std::move(pool));  // the windows live until their cards are copied
          }
        }
        // Its cards are in place already (in_pool) or copied when the scan is done (in
        // parallel, see run()).
        if (!in_pool) copies_.push_back(PieceCopy{&p, cards_.extend(p.size()), line});
        pos = p.stop;
        line += p.lines;
        continue;
      }
      const TextLine l = line_at(text, pos);
      if (!in_bulk_) {
        if (is_begin_bulk(l.text)) {
          in_bulk_ = true;
        } else if (is_include_line(l.text)) {
          Result<std::uint64_t> r = include(fi, pos, line, depth);
          if (!r) return r.take_error();
          line += static_cast<std::uint32_t>(*r);
          pos = skip_lines(files_[fi].view(), pos, *r);
          continue;
        }
        pos = l.next;
        ++line;
        continue;
      }
      const LineKind kind = classify_line(l.text);
      if (kind == LineKind::kBlank) {
        pos = l.next;
        ++line;
        continue;
      }
      if (kind == LineKind::kContinuation) {
        if (orphans_++ < kMaxOrphanWarnings)
          warnings_.push_back(Diagnostic{Severity::kWarning,
                                         files_[fi].path.string(),
                                         static_cast<int>(line),
                                         1,
                                         {},
                                         "continuation line " + quote_excerpt(l.text, 40) +
                                             " without a card before it; kept as is"});
        pos = l.next;
        ++line;
        continue;
      }
      if (is_include_line(l.text)) {
        Result<std::uint64_t> r = include(fi, pos, line, depth);
        if (!r) return r.take_error();
        line += static_cast<std::uint32_t>(*r);
        pos = skip_lines(files_[fi].view(), pos, *r);
        continue;
      }
      char buf[16];
      const std::string_view name = card_name_of(l.text, buf);
      if (name == "ENDDATA") {
        ended_ = true;
        break;
      }
      if (is_begin_bulk(l.text)) {  // BEGIN SUPER=... inside the bulk data: not a card
        pos = l.next;
        ++line;
        continue;
      }
      const CardExtent x = card_extent(text, pos);
      // With a classifier, cards it does not know are not listed: they stay in the text as they
      // are, and a span per unknown card would cost 32 bytes for each short line of input.
      const std::uint16_t code = classify_ ? classify_(name) : std::uint16_t{0};
      if (x.end - pos > std::numeric_limits<std::uint32_t>::max())
        return make_error(ErrorCode::kUnsupported, "card of more than 4 GiB (continuation lines without end)",
                          files_[fi].path.string(), static_cast<int>(line), 1, std::string(name));
      if (code != 0 || !classify_)
        cards_.push_back(CardSpan{pos, static_cast<std::uint32_t>(x.end - pos), fi, line, code});
      pos = x.next;  // blank and comment lines after the card are done with too
      line += x.skipped;
    }
    return ok_status();
  }

  // The cards of pieces[first...] (each ending where the next begins, no spill) moved to the
  // start of their pool in order (a window only moves down, over windows already moved), the
  // lines of each piece made the file's (from `line`, as the serial scan takes them one after
  // another), and the pool made cards_ (empty until now).
  void adopt_pool(std::vector<ScanPiece>& pieces, std::size_t first, std::uint32_t line,
                  std::unique_ptr<CardPool> pool) {
    CardSpan* base = pool->data.get();
    struct Moved {
      std::size_t at, count;
      std::uint32_t line;
    };
    std::vector<Moved> moved;
    std::size_t at = 0;
    for (std::size_t k = first; k < pieces.size(); ++k) {
      ScanPiece& q = pieces[k];
      if (q.count) std::memmove(static_cast<void*>(base + at), q.window, q.count * sizeof(CardSpan));
      moved.push_back({at, q.count, line});
      at += q.count;
      line += q.lines;
      q.window = nullptr;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, moved.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k < r.end(); ++k)
                          for (std::size_t i = 0; i < moved[k].count; ++i) base[moved[k].at + i].line += moved[k].line;
                      });
    // The windows' pages past the list go back to the system (the list grows into fresh zero
    // pages there): the pool is kept for as long as the list, through the parse.
    const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
    const std::uintptr_t from = (reinterpret_cast<std::uintptr_t>(base + at) + page - 1) / page * page;
    const std::uintptr_t to = reinterpret_cast<std::uintptr_t>(base + pool->capacity) / page * page;
    if (to > from) ::madvise(reinterpret_cast<void*>(from), to - from, MADV_DONTNEED);
    cards_.adopt(pool->data.release(), at, pool->capacity);
  }

  void truncation_warning() {
    const std::string_view text = files_[0].view();
    const auto newlines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
    const bool open_line = !text.empty() && text.back() != '\n';
    const int last = static_cast<int>(std::min<std::size_t>(newlines + (open_line ? 1 : 0), 0x7fffffff));
    std::string message = in_bulk_ ? "the bulk data has no ENDDATA" : "the file has case control but no BEGIN BULK";
    message += open_line ? " and its last line has no line end" : "";
    message += ": the file looks truncated; only what comes before its end was read";
    warnings_.push_back(Diagnostic{Severity::kWarning, files_[0].path.string(), last > 0 ? last : 1, 1,
                                   in_bulk_ ? "ENDDATA" : "BEGIN BULK", std::move(message)});
  }

  static std::uint64_t skip_lines(std::string_view text, std::uint64_t pos, std::uint64_t n) {
    for (std::uint64_t i = 0; i < n && pos < text.size(); ++i) pos = line_at(text, pos).next;
    return pos;
  }

  // Handles the INCLUDE statement at `pos`; returns the number of lines it spans.
  Result<std::uint64_t> include(std::uint32_t fi, std::uint64_t pos, std::uint32_t line, int depth) {
    const std::string parent_name = files_[fi].path.string();
    Result<IncludeStatement> st = parse_include(files_[fi].view(), pos, parent_name, static_cast<int>(line));
    if (!st) return st.take_error();
    if (!options_.follow_includes) return std::uint64_t{st->lines};
    std::string name = st->name;
    std::replace(name.begin(), name.end(), '\\', '/');  // decks written on Windows
    fs::path p(name);
    if (p.is_relative()) p = files_[fi].path.parent_path() / p;
    const fs::path canon = canonical_or_normal(p);
    const int col = static_cast<int>(st->column);
    if (depth + 1 > kMaxIncludeDepth)
      return make_error(
          ErrorCode::kUnsupported,
          "includes nested deeper than " + std::to_string(kMaxIncludeDepth) + " levels at '" + st->name + "'",
          parent_name, static_cast<int>(line), col, "INCLUDE");
    if (std::find(stack_.begin(), stack_.end(), canon) != stack_.end()) {
      Error e = make_error(ErrorCode::kParse, "include cycle: '" + st->name + "' is already being read",
                           parent_name, static_cast<int>(line), col, "INCLUDE");
      for (const fs::path& s : stack_) e.details.push_back(s.string());
      e.details.push_back(canon.string());
      return e;
    }
    Result<std::string> text = read_deck_file(options_, p);  // regular files only, within the deck's budget
    if (!text) {
      Error e = make_error(
          ErrorCode::kIo,
          "cannot read include file '" + st->name + "' (" + p.string() + "): " + text.error().message,
          parent_name, static_cast<int>(line), col, "INCLUDE");
      return e;
    }
    SourceFile sf;
    sf.path = p;
    sf.include_name = st->name;
    sf.parent = static_cast<int>(fi);
    sf.include_line = static_cast<int>(line);
    sf.text = std::move(*text);
    files_.push_back(std::move(sf));
    const auto child = static_cast<std::uint32_t>(files_.size() - 1);
    stack_.push_back(canon);
    Status s = scan(child, depth + 1);
    stack_.pop_back();
    if (!s) return s.take_error();
    return std::uint64_t{st->lines};
  }

  std::vector<SourceFile>& files_;
  const ReadOptions& options_;
  CardBuffer& cards_;
  // Cards of the parallel pieces taken, copied into cards_[dest...] once the scan is done:
  // the pieces and their pool live until then.
  struct PieceCopy {
    const ScanPiece* piece = nullptr;
    std::size_t dest = 0;
    std::uint32_t line = 0;  // added to the pieces' lines (counted from their first line)
  };
  std::vector<PieceCopy> copies_;
  std::deque<std::vector<ScanPiece>> piece_lists_;  // a deque: a file's list stays where it is
  std::vector<std::unique_ptr<CardPool>> pools_;
  Diagnostics& warnings_;
  CardClassifier classify_;
  std::vector<HashedRange>* hashed_;
  std::vector<fs::path> stack_;
  bool in_bulk_ = true;
  bool ended_ = false;
  std::size_t orphans_ = 0;
};

}  // namespace

bool is_begin_bulk(std::string_view line) {
  const std::string_view t = ltrim(line);
  if (!istarts_with(t, "BEGIN") || t.size() < 6 || (t[5] != ' ' && t[5] != '\t' && t[5] != ',')) return false;
  std::string_view rest = t.substr(5);
  while (!rest.empty() && (rest[0] == ' ' || rest[0] == '\t' || rest[0] == ',')) rest.remove_prefix(1);
  return istarts_with(rest, "BULK") || istarts_with(rest, "SUPER");
}

bool is_enddata(std::string_view line) {
  if (classify_line(line) != LineKind::kStart) return false;
  char buf[16];
  return card_name_of(line, buf) == "ENDDATA";
}

Status scan_deck(std::vector<SourceFile>& files, const ReadOptions& options, CardBuffer& cards,
                 Diagnostics& warnings, CardClassifier classify, std::vector<HashedRange>* hashed) {
  if (files.empty()) return make_error(ErrorCode::kInvalidArgument, "no main file to scan");
  Scanner s(files, options, cards, warnings, classify, hashed);
  return s.run();
}

Status scan_deck(std::vector<SourceFile>& files, const ReadOptions& options, std::vector<CardSpan>& cards,
                 Diagnostics& warnings, CardClassifier classify, std::vector<HashedRange>* hashed) {
  CardBuffer buffer;
  Status s = scan_deck(files, options, buffer, warnings, classify, hashed);
  if (!s) return s;
  cards.insert(cards.end(), buffer.view().begin(), buffer.view().end());
  return ok_status();
}

CardBuffer::~CardBuffer() { ::operator delete(data_); }

void CardBuffer::grow(std::size_t at_least) {
  const std::size_t n = std::max({at_least, 2 * capacity_, std::size_t{64}});
  // CardSpan is an implicit-lifetime aggregate: raw storage holds it once written.
  auto* fresh = static_cast<CardSpan*>(::operator new(n * sizeof(CardSpan)));
  advise_huge_pages(fresh, n * sizeof(CardSpan));
  if (size_) std::memcpy(static_cast<void*>(fresh), data_, size_ * sizeof(CardSpan));
  ::operator delete(data_);
  data_ = fresh;
  capacity_ = n;
}

void CardBuffer::adopt(CardSpan* data, std::size_t size, std::size_t capacity) {
  ::operator delete(data_);
  data_ = data;
  size_ = size;
  capacity_ = capacity;
}

std::size_t CardBuffer::extend(std::size_t n) {
  reserve(size_ + n);
  const std::size_t first = size_;
  size_ += n;
  return first;
}

}  // namespace mw::io::nastran
