// The journal's reading side: the framing (header, records, torn tails; detail/journal_file.h),
// scan_journal, read_journal, probe_recovery and the check of a replayed step against the model.
// A journal is hostile input: every length is bounded by the bytes there before anything is
// allocated. Format: docs/journal.md.
#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

// Header-only use of xxHash: no link dependency, and the hash inlines into the hot loops.
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "core/edit/detail/journal_file.h"
#include "core/edit/detail/journal_payload.h"
#include "core/edit/journal.h"
#include "core/io/input_files.h"

namespace mw::edit {

namespace fs = std::filesystem;

namespace detail {
namespace {

Status pread_all(int fd, std::uint8_t* out, std::uint64_t n, std::uint64_t offset, const fs::path& path) {
  std::uint64_t got = 0;
  while (got < n) {
    const ssize_t r = ::pread(fd, out + got, n - got, static_cast<off_t>(offset + got));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return io_error(path, "cannot read the journal", errno);
    if (r == 0) return make_error(ErrorCode::kIo, "the journal shrank while it was read", path.string());
    got += static_cast<std::uint64_t>(r);
  }
  return ok_status();
}

Error parse_error(const fs::path& path, const std::string& what) {
  return make_error(ErrorCode::kParse, what, path.string());
}

Result<Header> read_header(int fd, std::uint64_t size, const fs::path& path) {
  if (size < header_bytes_for(0)) {
    return parse_error(path, "not a Meshwright journal: " + std::to_string(size) + " bytes, shorter than a header (" +
                                 std::to_string(header_bytes_for(0)) + ")");
  }
  std::uint8_t fixed[kHeaderFixedBytes];
  if (Status s = pread_all(fd, fixed, kHeaderFixedBytes, 0, path); !s) return s.take_error();
  if (std::memcmp(fixed, kMagic, 8) != 0) return parse_error(path, "not a Meshwright journal (bad magic bytes)");
  const auto version = get<std::uint32_t>(fixed + 8);
  if (version == 0) return parse_error(path, "journal header: version 0 is invalid");
  if (version > kVersion) {
    return make_error(ErrorCode::kUnsupported,
                      "journal format version " + std::to_string(version) + " is newer than this build reads (" +
                          std::to_string(kVersion) + ")",
                      path.string());
  }
  const auto header_bytes = get<std::uint32_t>(fixed + 12);
  Header h;
  h.fp.node_count = get<std::uint64_t>(fixed + 16);
  h.fp.shell_count = get<std::uint64_t>(fixed + 24);
  const auto files = get<std::uint32_t>(fixed + 32);
  const auto reserved = get<std::uint32_t>(fixed + 36);
  if (files == 0 || files > kMaxFiles)
    return parse_error(path, "journal header: file count " + std::to_string(files) + " is not in 1.." + std::to_string(kMaxFiles));
  if (header_bytes != header_bytes_for(files))
    return parse_error(path, "journal header: header size " + std::to_string(header_bytes) + " does not match " +
                                 std::to_string(files) + " files");
  if (header_bytes > size)
    return parse_error(path, "journal header: " + std::to_string(header_bytes) + " bytes, the file has " + std::to_string(size));
  if (reserved != 0) return parse_error(path, "journal header: reserved field is not zero");
  if (h.fp.node_count >= kNoIndex || h.fp.shell_count >= kNoIndex)
    return parse_error(path, "journal header: node or shell count beyond 32-bit indices");
  std::vector<std::uint8_t> all(header_bytes);
  if (Status s = pread_all(fd, all.data(), header_bytes, 0, path); !s) return s.take_error();
  const std::uint64_t sum = XXH3_64bits(all.data(), header_bytes - 8);
  if (sum != get<std::uint64_t>(all.data() + header_bytes - 8))
    return parse_error(path, "journal header: checksum mismatch (the header is corrupt)");
  h.fp.files.resize(files);
  for (std::uint32_t k = 0; k < files; ++k) {
    h.fp.files[k].size = get<std::uint64_t>(all.data() + kHeaderFixedBytes + kFileEntryBytes * k);
    h.fp.files[k].hash = get<std::uint64_t>(all.data() + kHeaderFixedBytes + kFileEntryBytes * k + 8);
  }
  h.bytes = header_bytes;
  h.checksum = sum;
  return h;
}

// The framing of the record at `offset` if it is whole and its checksum holds: its payload
// length and kind; nullopt otherwise. `buf` receives the record's bytes.
struct RecordFrame {
  std::uint64_t payload_bytes = 0;
  RecordKind kind = RecordKind::kApply;
  std::uint64_t record_bytes() const { return kRecordMinBytes + pad8(payload_bytes); }
};

Result<std::optional<RecordFrame>> try_record(int fd, std::uint64_t size, std::uint64_t offset, std::uint64_t index,
                                              std::uint64_t seed, std::vector<std::uint8_t>& buf, const fs::path& path) {
  if (size - offset < kRecordMinBytes) return std::optional<RecordFrame>{};
  std::uint8_t head[kRecordHeadBytes];
  if (Status s = pread_all(fd, head, kRecordHeadBytes, offset, path); !s) return s.take_error();
  RecordFrame f;
  if (get<std::uint64_t>(head) != index) return std::optional<RecordFrame>{};
  f.payload_bytes = get<std::uint64_t>(head + 8);
  const std::uint8_t kind = head[16];
  if (kind < 1 || kind > 4) return std::optional<RecordFrame>{};
  for (int k = 17; k < 24; ++k)
    if (head[k] != 0) return std::optional<RecordFrame>{};
  // The length is bounded by the bytes that are there before anything is allocated.
  if (f.payload_bytes > size - offset - kRecordMinBytes || pad8(f.payload_bytes) > size - offset - kRecordMinBytes)
    return std::optional<RecordFrame>{};
  f.kind = static_cast<RecordKind>(kind);
  buf.resize(f.record_bytes());
  if (Status s = pread_all(fd, buf.data(), buf.size(), offset, path); !s) return s.take_error();
  const std::uint64_t body = buf.size() - kRecordTailBytes;
  if (XXH3_64bits_withSeed(buf.data(), body, seed) != get<std::uint64_t>(buf.data() + body))
    return std::optional<RecordFrame>{};
  return std::optional<RecordFrame>{f};
}

// Whether a whole record with an index above `index` starts anywhere after `offset`: tells a
// corrupt record in the middle (something valid follows: an error) from a torn tail (nothing
// does: dropped). Records start at multiples of 8; the index filter keeps the scan cheap, and
// it reads at most the rest of the file once plus the candidates it checks.
Result<std::optional<std::uint64_t>> find_later_record(int fd, std::uint64_t size, std::uint64_t offset,
                                                       std::uint64_t index, std::uint64_t seed, const fs::path& path) {
  constexpr std::uint64_t kChunk = 1u << 20;
  std::vector<std::uint8_t> chunk;
  std::vector<std::uint8_t> candidate;
  const std::uint64_t max_index = index + (size - offset) / kRecordMinBytes;
  for (std::uint64_t base = offset + 8; base + kRecordMinBytes <= size; base += kChunk) {
    const std::uint64_t n = std::min<std::uint64_t>(kChunk, size - base);
    chunk.resize(n);
    if (Status s = pread_all(fd, chunk.data(), n, base, path); !s) return s.take_error();
    for (std::uint64_t at = 0; at + 8 <= n; at += 8) {
      const auto idx = get<std::uint64_t>(chunk.data() + at);
      if (idx <= index || idx > max_index) continue;
      Result<std::optional<RecordFrame>> f = try_record(fd, size, base + at, idx, seed, candidate, path);
      if (!f) return f.take_error();
      if (f->has_value()) return std::optional<std::uint64_t>{base + at};
    }
  }
  return std::optional<std::uint64_t>{};
}

}  // namespace

Error io_error(const fs::path& path, const std::string& what, int err) {
  return make_error(ErrorCode::kIo, what + ": " + std::strerror(err), path.string());
}

Result<int> open_journal_fd(const fs::path& path, int flags) {
  struct stat before {};
  if (::lstat(path.c_str(), &before) == 0 && !S_ISREG(before.st_mode))
    return make_error(ErrorCode::kIo, std::string("the journal is ") + io::file_kind_name(before.st_mode) +
                                          ", not a regular file", path.string());
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return io_error(path, "cannot open the journal", errno);
  const int fl = ::fcntl(fd, F_GETFL);
  if (fl >= 0) ::fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
  return fd;
}

Result<Walked> walk(int fd, const fs::path& path, const DeckFingerprint* expected, const RecordVisitor& visit) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return io_error(path, "cannot check the journal", errno);
  if (!S_ISREG(st.st_mode)) return make_error(ErrorCode::kIo, "the journal is not a regular file", path.string());
  const auto size = static_cast<std::uint64_t>(st.st_size);
  Result<Header> header = read_header(fd, size, path);
  if (!header) return header.take_error();
  Walked w;
  w.header = std::move(*header);
  w.summary.deck = w.header.fp;
  if (expected && !(*expected == w.header.fp)) {
    Error e = make_error(ErrorCode::kChangedOnDisk,
                         "the journal was written for other deck contents: " +
                             fingerprint_difference(w.header.fp, *expected) + "; not applied",
                         path.string());
    return e;
  }
  std::vector<std::uint8_t> buf;
  std::uint64_t offset = w.header.bytes;
  std::uint64_t index = 0;
  while (offset < size) {
    Result<std::optional<RecordFrame>> f = try_record(fd, size, offset, index, w.header.checksum, buf, path);
    if (!f) return f.take_error();
    if (!f->has_value()) {
      Result<std::optional<std::uint64_t>> later = find_later_record(fd, size, offset, index, w.header.checksum, path);
      if (!later) return later.take_error();
      if (later->has_value()) {
        return parse_error(path, "record " + std::to_string(index) + " at byte " + std::to_string(offset) +
                                     " is corrupt (bad length, framing or checksum) and a valid record follows at byte " +
                                     std::to_string(**later));
      }
      w.summary.torn_tail_dropped = true;
      w.summary.torn_bytes = size - offset;
      break;
    }
    const RecordFrame& rf = **f;
    if (visit) {
      const std::span<const std::uint8_t> payload(buf.data() + kRecordHeadBytes, rf.payload_bytes);
      if (Status s = visit(index, offset, rf.kind, payload); !s) return s.take_error();
    }
    switch (rf.kind) {
      case RecordKind::kApply: ++w.summary.apply; break;
      case RecordKind::kUndo: ++w.summary.undo; break;
      case RecordKind::kRedo: ++w.summary.redo; break;
      case RecordKind::kBase: break;
    }
    ++index;
    offset += rf.record_bytes();
  }
  w.summary.records = index;
  w.summary.valid_bytes = offset;
  return w;
}

}  // namespace detail

using detail::get;
using detail::open_journal_fd;
using detail::walk;
using detail::Walked;

// --- reading -----------------------------------------------------------------------------------

Result<JournalSummary> scan_journal(const fs::path& path) {
  Result<int> fd = open_journal_fd(path, O_RDONLY);
  if (!fd) return fd.take_error();
  Result<Walked> w = walk(*fd, path, nullptr, {});
  ::close(*fd);
  if (!w) return w.take_error();
  return std::move(w->summary);
}

Result<JournalSummary> read_journal(const fs::path& path, const DeckFingerprint& expected,
                                    const std::function<Status(std::uint64_t, RecordKind, Edit&&)>& step) {
  Result<int> fd = open_journal_fd(path, O_RDONLY);
  if (!fd) return fd.take_error();
  std::uint64_t max_nodes = expected.node_count, max_shells = expected.shell_count;
  Result<Walked> w = walk(*fd, path, &expected,
                          [&](std::uint64_t index, std::uint64_t offset, RecordKind kind,
                              std::span<const std::uint8_t> payload) -> Status {
                            Result<Edit> e = make_error(ErrorCode::kParse, "");
                            if (kind == RecordKind::kBase) {
                              // The session's index space after a save (deleted shells still counted).
                              if (index != 0) e = make_error(ErrorCode::kParse, "a base record after record 0");
                              else if (payload.size() < 16) e = make_error(ErrorCode::kParse, "base record shorter than its counts");
                              else {
                                const auto nodes = get<std::uint64_t>(payload.data());
                                const auto shells = get<std::uint64_t>(payload.data() + 8);
                                if (nodes < max_nodes || shells < max_shells || nodes >= kNoIndex || shells >= kNoIndex) {
                                  e = make_error(ErrorCode::kParse, "base record counts " + std::to_string(nodes) + " nodes, " +
                                                                        std::to_string(shells) + " shells: below the deck's or beyond 32-bit indices");
                                } else {
                                  max_nodes = nodes;
                                  max_shells = shells;
                                  e = decode_edit(payload.subspan(16), max_nodes, max_shells);
                                }
                              }
                            } else {
                              e = decode_edit(payload, max_nodes, max_shells);
                            }
                            if (!e) {
                              Error err = e.take_error();
                              err.message = "record " + std::to_string(index) + " at byte " + std::to_string(offset) +
                                            ": " + err.message;
                              err.file = path.string();
                              return err;
                            }
                            return step(index, kind, std::move(*e));
                          });
  ::close(*fd);
  if (!w) return w.take_error();
  return std::move(w->summary);
}

Result<Recovered> read_journal(const fs::path& path, const DeckFingerprint& expected) {
  Recovered rec;
  Result<JournalSummary> s = read_journal(path, expected, [&](std::uint64_t, RecordKind kind, Edit&& e) -> Status {
    rec.steps.push_back({kind, std::move(e)});
    return ok_status();
  });
  if (!s) return s.take_error();
  rec.torn_tail_dropped = s->torn_tail_dropped;
  rec.torn_bytes = s->torn_bytes;
  return rec;
}

const char* recovery_state_name(RecoveryProbe::State s) {
  switch (s) {
    case RecoveryProbe::State::kNone: return "none";
    case RecoveryProbe::State::kEmpty: return "empty";
    case RecoveryProbe::State::kRecoverable: return "recoverable";
    case RecoveryProbe::State::kMismatch: return "mismatch";
    case RecoveryProbe::State::kUnreadable: return "unreadable";
  }
  return "unknown";
}

RecoveryProbe probe_recovery(const io::Deck& deck, const std::optional<fs::path>& journal) {
  RecoveryProbe p;
  if (journal) p.journal = *journal;
  else if (!deck.source.files.empty()) p.journal = journal_path_for(deck.source.files[0].path);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p.journal, ec);
  if (ec || !fs::exists(st)) {
    p.state = RecoveryProbe::State::kNone;
    p.message = "no journal at " + p.journal.string();
    return p;
  }
  Result<JournalSummary> s = scan_journal(p.journal);
  if (!s) {
    p.state = RecoveryProbe::State::kUnreadable;
    p.message = s.error().to_string();
    return p;
  }
  const DeckFingerprint now = fingerprint(deck.source);
  p.steps = s->steps();
  p.torn_tail_dropped = s->torn_tail_dropped;
  if (!(s->deck == now)) {
    p.state = RecoveryProbe::State::kMismatch;
    p.message = p.journal.string() + ": " + std::to_string(s->steps()) +
                " steps written for other deck contents (" + fingerprint_difference(s->deck, now) + "); not applied";
    return p;
  }
  p.state = s->steps() == 0 ? RecoveryProbe::State::kEmpty : RecoveryProbe::State::kRecoverable;
  p.message = p.journal.string() + ": " + std::to_string(s->steps()) + " steps to recover (" +
              std::to_string(s->apply) + " edits, " + std::to_string(s->undo) + " undos, " +
              std::to_string(s->redo) + " redos)" +
              (s->torn_tail_dropped ? "; an incomplete last step (" + std::to_string(s->torn_bytes) +
                                          " bytes) was never committed and is dropped"
                                    : "");
  return p;
}

Status check_edit_result(const Model& model, const Edit& e) {
  // Later changes win, so walk backwards and check each node or shell at its last change only.
  std::vector<std::uint8_t> seen_pos, seen_nflag, seen_sflag;
  auto first_time = [](std::vector<std::uint8_t>& seen, std::size_t size, std::uint32_t k) {
    if (seen.empty()) seen.assign(size, 0);
    if (seen[k]) return false;
    seen[k] = 1;
    return true;
  };
  auto same_bits = [](double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); };
  const std::size_t nn = model.nodes.size(), ns = model.shells.size();
  for (auto it = e.changes.rbegin(); it != e.changes.rend(); ++it) {
    if (const auto* m = std::get_if<MoveNodes>(&*it)) {
      for (std::size_t k = 0; k < m->nodes.size(); ++k) {
        const std::uint32_t n = m->nodes[k].value;
        if (n >= nn || !first_time(seen_pos, nn, n)) continue;
        if (!same_bits(model.nodes.x[n], m->new_x[k]) || !same_bits(model.nodes.y[n], m->new_y[k]) ||
            !same_bits(model.nodes.z[n], m->new_z[k]))
          return make_error(ErrorCode::kInternal, "node index " + std::to_string(n) +
                                                      " is not where the journal says the step put it");
      }
    } else if (const auto* f = std::get_if<SetNodeFlags>(&*it)) {
      for (std::size_t k = 0; k < f->nodes.size(); ++k) {
        const std::uint32_t n = f->nodes[k].value;
        if (n >= nn || !first_time(seen_nflag, nn, n)) continue;
        if (model.nodes.flags[n] != f->new_flags[k])
          return make_error(ErrorCode::kInternal, "node index " + std::to_string(n) +
                                                      " has other flags than the journal says the step set");
      }
    } else if (const auto* s = std::get_if<SetShellFlags>(&*it)) {
      for (std::size_t k = 0; k < s->shells.size(); ++k) {
        const std::uint32_t n = s->shells[k].value;
        if (n >= ns || !first_time(seen_sflag, ns, n)) continue;
        if (model.shells.flags[n] != s->new_flags[k])
          return make_error(ErrorCode::kInternal, "shell index " + std::to_string(n) +
                                                      " has other flags than the journal says the step set");
      }
    }
  }
  return ok_status();
}

}  // namespace mw::edit
