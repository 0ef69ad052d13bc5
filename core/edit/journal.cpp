// The edit journal: framing, checksums, torn-tail detection, the Edit payload codec and the
// Journal file (replay and the Document observer: journal_document.cpp).
// Format: docs/journal.md.
#include "core/edit/journal.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <limits>
#include <type_traits>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <climits>

// Header-only use of xxHash: no link dependency, and the hash inlines into the hot loops.
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "core/io/deck_io.h"
#include "core/io/input_files.h"

namespace mw::edit {

// The format is little-endian; every supported host is. A big-endian port swaps in put/get.
static_assert(std::endian::native == std::endian::little, "journal codec assumes a little-endian host");

namespace {

namespace fs = std::filesystem;

constexpr std::uint8_t kMagic[8] = {'M', 'W', 'J', 'R', 'N', 'L', '\r', '\n'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint64_t kHeaderFixedBytes = 40;  // magic .. reserved, before the file entries
constexpr std::uint64_t kFileEntryBytes = 16;
constexpr std::uint64_t kRecordHeadBytes = 24;   // index, payload length, kind, 7 zero bytes
constexpr std::uint64_t kRecordTailBytes = 8;    // checksum
constexpr std::uint64_t kRecordMinBytes = kRecordHeadBytes + kRecordTailBytes;
constexpr std::uint32_t kMaxFiles = io::kMaxDeckFiles;
constexpr std::uint32_t kMaxDescriptionBytes = 1u << 16;
constexpr std::uint32_t kMaxSetNameBytes = 4096;

constexpr std::uint8_t kTagMove = 1, kTagNodeFlags = 2, kTagShellFlags = 3, kTagAppendNodes = 4,
                       kTagAppendShells = 5, kTagNamedSet = 6;
constexpr std::uint8_t kHasThickness = 1, kHasOffset = 2, kHasMidside = 4;
constexpr std::uint8_t kMaxShellType = static_cast<std::uint8_t>(ShellType::kTria6);

std::uint64_t pad8(std::uint64_t n) { return (n + 7) & ~std::uint64_t{7}; }
std::uint64_t header_bytes_for(std::uint64_t files) {
  return kHeaderFixedBytes + kFileEntryBytes * files + 8;
}

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &v, sizeof(T));
}
// Raw bytes of a vector of trivially copyable values (doubles keep their bits, NaN payloads too).
template <class T>
void put_array(std::vector<std::uint8_t>& out, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (v.empty()) return;
  const std::size_t at = out.size();
  out.resize(at + v.size() * sizeof(T));
  std::memcpy(out.data() + at, v.data(), v.size() * sizeof(T));
}
// The bytes of a record as pieces: small fields copied into `small`, large arrays referenced
// where they lie (a 1e6-node move is 52 MB: written straight from the edit's vectors, never
// copied into a buffer first).
struct PayloadWriter {
  static constexpr std::size_t kCopyBelow = 4096;
  struct Piece {
    const std::uint8_t* external = nullptr;  // nullptr: bytes [offset, offset + length) of small
    std::size_t offset = 0, length = 0;
  };
  std::vector<std::uint8_t> small;
  std::vector<Piece> pieces;
  std::size_t open_from = 0;  // start of the run of `small` not yet a piece
  std::size_t total = 0;

  void clear() {
    small.clear();
    pieces.clear();
    open_from = total = 0;
  }
  void close_run() {
    if (small.size() > open_from) pieces.push_back({nullptr, open_from, small.size() - open_from});
    open_from = small.size();
  }
  void bytes(const void* p, std::size_t n) {
    if (n == 0) return;
    total += n;
    if (n < kCopyBelow) {
      const auto* c = static_cast<const std::uint8_t*>(p);
      small.insert(small.end(), c, c + n);
      return;
    }
    close_run();
    pieces.push_back({static_cast<const std::uint8_t*>(p), 0, n});
  }
  const std::uint8_t* data(const Piece& q) const { return q.external ? q.external : small.data() + q.offset; }
  // All pieces in order; call close_run() first.
  template <class F>
  void each(F&& f) const {
    for (const Piece& q : pieces) f(data(q), q.length);
  }
};

template <class T>
void put(PayloadWriter& w, T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  w.bytes(&v, sizeof(T));
}
template <class T>
void put_array(PayloadWriter& w, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  w.bytes(v.data(), v.size() * sizeof(T));
}
void put_text(PayloadWriter& w, const std::string& t) { w.bytes(t.data(), t.size()); }

template <class T>
T get(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

std::string errno_text(int err) { return std::strerror(err); }

Error io_error(const fs::path& path, const std::string& what, int err) {
  return make_error(ErrorCode::kIo, what + ": " + errno_text(err), path.string());
}

// --- payload decoding ------------------------------------------------------------------------

// Bounded reader over one payload: every read checks the bytes left, every count is checked
// before a vector of that size is made.
class PayloadReader {
 public:
  explicit PayloadReader(std::span<const std::uint8_t> bytes) : p_(bytes) {}

  std::uint64_t offset() const { return at_; }
  std::uint64_t left() const { return p_.size() - at_; }
  const std::optional<Error>& error() const { return error_; }

  void fail(const std::string& what) {
    if (!error_) error_ = make_error(ErrorCode::kParse, what + " (payload byte " + std::to_string(at_) + ")");
  }

  template <class T>
  T scalar(const char* field) {
    if (error_) return T{};
    if (left() < sizeof(T)) {
      fail(std::string(field) + ": the payload ends early");
      return T{};
    }
    T v = get<T>(p_.data() + at_);
    at_ += sizeof(T);
    return v;
  }

  // A count of elements of `elem_bytes` each that must still fit in the payload and stay at
  // most `bound` (the deck's nodes or shells); 0 on an error.
  std::uint32_t count(const char* field, std::uint64_t elem_bytes, std::uint64_t bound) {
    const std::uint32_t n = scalar<std::uint32_t>(field);
    if (error_) return 0;
    if (n > bound) {
      fail(std::string(field) + " " + std::to_string(n) + " exceeds the bound " + std::to_string(bound));
      return 0;
    }
    if (elem_bytes > 0 && n > left() / elem_bytes) {
      fail(std::string(field) + " " + std::to_string(n) + " needs " + std::to_string(n * elem_bytes) +
           " bytes, the payload has " + std::to_string(left()) + " left");
      return 0;
    }
    return n;
  }

  template <class T>
  void array(const char* field, std::vector<T>& v, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (error_) return;
    if (n > left() / sizeof(T)) {
      fail(std::string(field) + ": the payload ends early");
      return;
    }
    v.resize(n);
    if (n) std::memcpy(v.data(), p_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
  }

  std::string text(const char* field, std::uint32_t max_bytes) {
    const std::uint32_t n = count(field, 1, max_bytes);
    if (error_) return {};
    std::string s(reinterpret_cast<const char*>(p_.data() + at_), n);
    at_ += n;
    return s;
  }

 private:
  std::span<const std::uint8_t> p_;
  std::uint64_t at_ = 0;
  std::optional<Error> error_;
};

template <class Index>
void check_indices(PayloadReader& r, const char* field, const std::vector<Index>& v, std::uint64_t bound) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    std::uint32_t raw_value;
    if constexpr (std::is_same_v<Index, std::uint32_t>) raw_value = v[k];
    else raw_value = v[k].value;
    if (raw_value >= bound) {
      r.fail(std::string(field) + "[" + std::to_string(k) + "] = " + std::to_string(raw_value) +
             " is not below " + std::to_string(bound));
      return;
    }
  }
}

bool is_bool_byte(std::uint8_t b) { return b <= 1; }

// --- framing ---------------------------------------------------------------------------------

struct Header {
  DeckFingerprint fp;
  std::uint64_t bytes = 0;
  std::uint64_t checksum = 0;  // seeds every record's checksum
};

std::vector<std::uint8_t> encode_header(const DeckFingerprint& fp, std::uint64_t* checksum) {
  std::vector<std::uint8_t> h;
  h.insert(h.end(), kMagic, kMagic + 8);
  put<std::uint32_t>(h, kVersion);
  put<std::uint32_t>(h, static_cast<std::uint32_t>(header_bytes_for(fp.files.size())));
  put<std::uint64_t>(h, fp.node_count);
  put<std::uint64_t>(h, fp.shell_count);
  put<std::uint32_t>(h, static_cast<std::uint32_t>(fp.files.size()));
  put<std::uint32_t>(h, 0);
  for (const FileFingerprint& f : fp.files) {
    put<std::uint64_t>(h, f.size);
    put<std::uint64_t>(h, f.hash);
  }
  const std::uint64_t sum = XXH3_64bits(h.data(), h.size());
  put<std::uint64_t>(h, sum);
  if (checksum) *checksum = sum;
  return h;
}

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

Status pwrite_all(int fd, const std::uint8_t* data, std::uint64_t n, std::uint64_t offset, const fs::path& path) {
  std::uint64_t done = 0;
  while (done < n) {
    const ssize_t w = ::pwrite(fd, data + done, n - done, static_cast<off_t>(offset + done));
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) return io_error(path, "cannot write the journal", errno);
    done += static_cast<std::uint64_t>(w);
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

using RecordVisitor = std::function<Status(std::uint64_t index, std::uint64_t offset, RecordKind kind,
                                           std::span<const std::uint8_t> payload)>;

struct Walked {
  Header header;
  JournalSummary summary;
};

// Reads the header and every record of an open journal; `visit` (may be empty) sees each
// committed record's payload.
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

// One session appends to a journal at a time: two editors of the same deck would interleave
// their records. An advisory lock (flock) held while the Journal is open says so.
Status lock_journal(int fd, const fs::path& path) {
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return ok_status();
  if (errno == EWOULDBLOCK)
    return make_error(ErrorCode::kIo, "the journal is in use by another Meshwright session editing this deck",
                      path.string());
  return io_error(path, "cannot lock the journal", errno);
}

Status fsync_parent(const fs::path& path) {
  fs::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return io_error(dir, "cannot open the journal's folder", errno);
  const int r = ::fsync(dfd);
  const int err = errno;
  ::close(dfd);
  if (r != 0) return io_error(dir, "cannot sync the journal's folder", err);
  return ok_status();
}

}  // namespace

// --- fingerprints ------------------------------------------------------------------------------

DeckFingerprint fingerprint(const io::DeckSource& source) {
  DeckFingerprint fp;
  fp.node_count = source.node_cards.size();
  fp.shell_count = source.shell_cards.size();
  fp.files.reserve(source.files.size());
  for (const io::SourceFile& f : source.files) {
    const std::string_view v = f.view();
    fp.files.push_back({v.size(), XXH3_64bits(v.data(), v.size())});
  }
  return fp;
}

Result<DeckFingerprint> fingerprint_on_disk(const io::DeckSource& source) {
  DeckFingerprint fp;
  fp.node_count = source.node_cards.size();
  fp.shell_count = source.shell_cards.size();
  std::vector<std::uint8_t> buf(1u << 20);
  XXH3_state_t state;
  std::memset(&state, 0, sizeof state);
  for (const io::SourceFile& f : source.files) {
    Result<io::OpenedFile> of = io::open_regular_file(f.path);
    if (!of) return of.take_error();
    XXH3_64bits_reset(&state);
    std::uint64_t total = 0;
    for (;;) {
      const ssize_t n = ::read(of->fd, buf.data(), buf.size());
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        const int err = errno;
        ::close(of->fd);
        return io_error(f.path, "cannot read", err);
      }
      if (n == 0) break;
      XXH3_64bits_update(&state, buf.data(), static_cast<std::size_t>(n));
      total += static_cast<std::uint64_t>(n);
    }
    ::close(of->fd);
    fp.files.push_back({total, XXH3_64bits_digest(&state)});
  }
  return fp;
}

std::string describe(const DeckFingerprint& fp) {
  std::string s = std::to_string(fp.files.size()) + (fp.files.size() == 1 ? " file, " : " files, ") +
                  std::to_string(fp.node_count) + " nodes, " + std::to_string(fp.shell_count) + " shells";
  if (!fp.files.empty()) s += ", main file " + std::to_string(fp.files[0].size) + " bytes";
  return s;
}

std::string fingerprint_difference(const DeckFingerprint& journal, const DeckFingerprint& deck) {
  if (journal == deck) return {};
  if (journal.node_count != deck.node_count)
    return "the deck has " + std::to_string(deck.node_count) + " nodes, the journal's deck had " +
           std::to_string(journal.node_count);
  if (journal.shell_count != deck.shell_count)
    return "the deck has " + std::to_string(deck.shell_count) + " shells, the journal's deck had " +
           std::to_string(journal.shell_count);
  if (journal.files.size() != deck.files.size())
    return "the deck has " + std::to_string(deck.files.size()) + " files, the journal's deck had " +
           std::to_string(journal.files.size());
  for (std::size_t k = 0; k < deck.files.size(); ++k) {
    const std::string which = k == 0 ? "the main file" : "include " + std::to_string(k);
    if (journal.files[k].size != deck.files[k].size)
      return which + " has " + std::to_string(deck.files[k].size) + " bytes now, " +
             std::to_string(journal.files[k].size) + " when the journal was written";
    if (journal.files[k].hash != deck.files[k].hash)
      return which + " has the same size but other bytes than when the journal was written";
  }
  return "the fingerprints differ";
}

fs::path journal_path_for(const fs::path& deck_path) {
  fs::path p = deck_path;
  p += ".mwjournal";
  return p;
}

const char* record_kind_name(RecordKind k) {
  switch (k) {
    case RecordKind::kApply: return "apply";
    case RecordKind::kUndo: return "undo";
    case RecordKind::kRedo: return "redo";
    case RecordKind::kBase: return "base";
  }
  return "unknown";
}

// --- payload codec -----------------------------------------------------------------------------

// Whether an edit can be encoded: parallel arrays of one length, bounded texts.
static Status check_encodable(const Edit& e) {
  auto bad = [](const std::string& what) { return make_error(ErrorCode::kInvalidArgument, "journal: " + what); };
  if (e.description.size() > kMaxDescriptionBytes) return bad("edit description longer than 64 KiB");
  if (e.changes.size() > kNoIndex) return bad("too many changes in one edit");
  // Check every change first, so that nothing is appended on an error.
  for (const Change& c : e.changes) {
    Status ok = std::visit(
        [&](const auto& ch) -> Status {
          using T = std::decay_t<decltype(ch)>;
          if constexpr (std::is_same_v<T, MoveNodes>) {
            const std::size_t n = ch.nodes.size();
            if (ch.old_x.size() != n || ch.old_y.size() != n || ch.old_z.size() != n || ch.new_x.size() != n ||
                ch.new_y.size() != n || ch.new_z.size() != n)
              return bad("MoveNodes arrays of different lengths");
          } else if constexpr (std::is_same_v<T, SetNodeFlags>) {
            if (ch.old_flags.size() != ch.nodes.size() || ch.new_flags.size() != ch.nodes.size())
              return bad("SetNodeFlags arrays of different lengths");
          } else if constexpr (std::is_same_v<T, SetShellFlags>) {
            if (ch.old_flags.size() != ch.shells.size() || ch.new_flags.size() != ch.shells.size())
              return bad("SetShellFlags arrays of different lengths");
          } else if constexpr (std::is_same_v<T, AppendNodes>) {
            const std::size_t n = ch.label.size();
            if (ch.x.size() != n || ch.y.size() != n || ch.z.size() != n || ch.flags.size() != n)
              return bad("AppendNodes arrays of different lengths");
          } else if constexpr (std::is_same_v<T, AppendShells>) {
            const std::size_t n = ch.label.size();
            if (ch.nodes.size() != n || ch.part.size() != n || ch.type.size() != n || ch.flags.size() != n ||
                (!ch.thickness.empty() && ch.thickness.size() != n) || (!ch.offset.empty() && ch.offset.size() != n) ||
                (!ch.midside.empty() && ch.midside.size() != n))
              return bad("AppendShells arrays of different lengths");
          } else {
            if (ch.name.size() > kMaxSetNameBytes) return bad("named set name longer than 4096 bytes");
          }
          return ok_status();
        },
        c);
    if (!ok) return ok;
  }
  return ok_status();
}

static void encode_body(const Edit& e, PayloadWriter& out) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(e.description.size()));
  put_text(out, e.description);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(e.changes.size()));
  for (const Change& c : e.changes) {
    std::visit(
        [&](const auto& ch) {
          using T = std::decay_t<decltype(ch)>;
          if constexpr (std::is_same_v<T, MoveNodes>) {
            put<std::uint8_t>(out, kTagMove);
            put<std::uint32_t>(out, static_cast<std::uint32_t>(ch.nodes.size()));
            put_array(out, ch.nodes);
            put_array(out, ch.old_x);
            put_array(out, ch.old_y);
            put_array(out, ch.old_z);
            put_array(out, ch.new_x);
            put_array(out, ch.new_y);
            put_array(out, ch.new_z);
          } else if constexpr (std::is_same_v<T, SetNodeFlags> || std::is_same_v<T, SetShellFlags>) {
            put<std::uint8_t>(out, std::is_same_v<T, SetNodeFlags> ? kTagNodeFlags : kTagShellFlags);
            if constexpr (std::is_same_v<T, SetNodeFlags>) {
              put<std::uint32_t>(out, static_cast<std::uint32_t>(ch.nodes.size()));
              put_array(out, ch.nodes);
            } else {
              put<std::uint32_t>(out, static_cast<std::uint32_t>(ch.shells.size()));
              put_array(out, ch.shells);
            }
            put_array(out, ch.old_flags);
            put_array(out, ch.new_flags);
          } else if constexpr (std::is_same_v<T, AppendNodes>) {
            put<std::uint8_t>(out, kTagAppendNodes);
            put<std::uint32_t>(out, ch.first.value);
            put<std::uint8_t>(out, ch.remove ? 1 : 0);
            put<std::uint32_t>(out, static_cast<std::uint32_t>(ch.label.size()));
            put_array(out, ch.label);
            put_array(out, ch.x);
            put_array(out, ch.y);
            put_array(out, ch.z);
            put_array(out, ch.flags);
          } else if constexpr (std::is_same_v<T, AppendShells>) {
            put<std::uint8_t>(out, kTagAppendShells);
            put<std::uint32_t>(out, ch.first.value);
            put<std::uint8_t>(out, ch.remove ? 1 : 0);
            put<std::uint32_t>(out, static_cast<std::uint32_t>(ch.label.size()));
            const std::uint8_t opt = (ch.thickness.empty() ? 0 : kHasThickness) | (ch.offset.empty() ? 0 : kHasOffset) |
                                     (ch.midside.empty() ? 0 : kHasMidside);
            put<std::uint8_t>(out, opt);
            put_array(out, ch.nodes);
            put_array(out, ch.label);
            put_array(out, ch.part);
            put_array(out, ch.type);
            put_array(out, ch.flags);
            put_array(out, ch.thickness);
            put_array(out, ch.offset);
            put_array(out, ch.midside);
          } else {
            put<std::uint8_t>(out, kTagNamedSet);
            put<std::uint32_t>(out, static_cast<std::uint32_t>(ch.name.size()));
            put_text(out, ch.name);
            put<std::uint8_t>(out, static_cast<std::uint8_t>(ch.kind));
            put<std::uint8_t>(out, ch.existed_before ? 1 : 0);
            put<std::uint8_t>(out, ch.exists_after ? 1 : 0);
            put<std::uint32_t>(out, static_cast<std::uint32_t>(ch.old_members.size()));
            put_array(out, ch.old_members);
            put<std::uint32_t>(out, static_cast<std::uint32_t>(ch.new_members.size()));
            put_array(out, ch.new_members);
          }
        },
        c);
  }
}

Status encode_edit(const Edit& e, std::vector<std::uint8_t>& out) {
  if (Status s = check_encodable(e); !s) return s;
  PayloadWriter w;
  encode_body(e, w);
  w.close_run();
  out.reserve(out.size() + w.total);
  w.each([&](const std::uint8_t* p, std::size_t n) { out.insert(out.end(), p, p + n); });
  return ok_status();
}

Result<Edit> decode_edit(std::span<const std::uint8_t> payload, std::uint64_t& max_nodes, std::uint64_t& max_shells) {
  PayloadReader r(payload);
  Edit e;
  e.description = r.text("description length", kMaxDescriptionBytes);
  // Each change takes at least 5 bytes (a tag and a count).
  const std::uint32_t changes = r.count("change count", 5, kNoIndex);
  e.changes.reserve(changes);
  constexpr std::uint64_t kMaxIndexCount = kNoIndex;  // a new node or shell index must stay below kNoIndex
  for (std::uint32_t c = 0; c < changes && !r.error(); ++c) {
    const std::uint64_t change_at = r.offset();
    const std::uint8_t tag = r.scalar<std::uint8_t>("change tag");
    if (r.error()) break;
    switch (tag) {
      case kTagMove: {
        MoveNodes m;
        const std::uint32_t n = r.count("MoveNodes node count", 4 + 6 * 8, max_nodes);
        r.array("MoveNodes nodes", m.nodes, n);
        check_indices(r, "MoveNodes nodes", m.nodes, max_nodes);
        r.array("MoveNodes old_x", m.old_x, n);
        r.array("MoveNodes old_y", m.old_y, n);
        r.array("MoveNodes old_z", m.old_z, n);
        r.array("MoveNodes new_x", m.new_x, n);
        r.array("MoveNodes new_y", m.new_y, n);
        r.array("MoveNodes new_z", m.new_z, n);
        e.changes.emplace_back(std::move(m));
        break;
      }
      case kTagNodeFlags: {
        SetNodeFlags f;
        const std::uint32_t n = r.count("SetNodeFlags node count", 4 + 2, max_nodes);
        r.array("SetNodeFlags nodes", f.nodes, n);
        check_indices(r, "SetNodeFlags nodes", f.nodes, max_nodes);
        r.array("SetNodeFlags old_flags", f.old_flags, n);
        r.array("SetNodeFlags new_flags", f.new_flags, n);
        e.changes.emplace_back(std::move(f));
        break;
      }
      case kTagShellFlags: {
        SetShellFlags f;
        const std::uint32_t n = r.count("SetShellFlags shell count", 4 + 2, max_shells);
        r.array("SetShellFlags shells", f.shells, n);
        check_indices(r, "SetShellFlags shells", f.shells, max_shells);
        r.array("SetShellFlags old_flags", f.old_flags, n);
        r.array("SetShellFlags new_flags", f.new_flags, n);
        e.changes.emplace_back(std::move(f));
        break;
      }
      case kTagAppendNodes: {
        AppendNodes a;
        a.first = NodeIndex(r.scalar<std::uint32_t>("AppendNodes first"));
        const std::uint8_t remove = r.scalar<std::uint8_t>("AppendNodes remove");
        const std::uint32_t n = r.count("AppendNodes count", 8 + 3 * 8 + 1, kMaxIndexCount);
        if (r.error()) break;
        if (!is_bool_byte(remove)) r.fail("AppendNodes remove is " + std::to_string(remove) + ", not 0 or 1");
        a.remove = remove == 1;
        const std::uint64_t end = std::uint64_t{a.first.value} + n;
        // Appending starts at the node count (at most max_nodes); removing takes nodes that exist.
        if (!a.remove && (a.first.value > max_nodes || end > kMaxIndexCount))
          r.fail("AppendNodes first " + std::to_string(a.first.value) + " is beyond the " + std::to_string(max_nodes) +
                 " nodes there can be");
        if (a.remove && end > max_nodes)
          r.fail("AppendNodes removes nodes up to " + std::to_string(end) + ", beyond the " + std::to_string(max_nodes) +
                 " there can be");
        r.array("AppendNodes label", a.label, n);
        r.array("AppendNodes x", a.x, n);
        r.array("AppendNodes y", a.y, n);
        r.array("AppendNodes z", a.z, n);
        r.array("AppendNodes flags", a.flags, n);
        if (!a.remove) max_nodes = std::max(max_nodes, end);
        e.changes.emplace_back(std::move(a));
        break;
      }
      case kTagAppendShells: {
        AppendShells a;
        a.first = ShellIndex(r.scalar<std::uint32_t>("AppendShells first"));
        const std::uint8_t remove = r.scalar<std::uint8_t>("AppendShells remove");
        const std::uint32_t n = r.count("AppendShells count", 16 + 8 + 4 + 1 + 1, kMaxIndexCount);
        const std::uint8_t opt = r.scalar<std::uint8_t>("AppendShells optional arrays");
        if (r.error()) break;
        if (!is_bool_byte(remove)) r.fail("AppendShells remove is " + std::to_string(remove) + ", not 0 or 1");
        if (opt & ~(kHasThickness | kHasOffset | kHasMidside)) r.fail("AppendShells optional arrays: unknown bits");
        a.remove = remove == 1;
        const std::uint64_t end = std::uint64_t{a.first.value} + n;
        if (!a.remove && (a.first.value > max_shells || end > kMaxIndexCount))
          r.fail("AppendShells first " + std::to_string(a.first.value) + " is beyond the " +
                 std::to_string(max_shells) + " shells there can be");
        if (a.remove && end > max_shells)
          r.fail("AppendShells removes shells up to " + std::to_string(end) + ", beyond the " +
                 std::to_string(max_shells) + " there can be");
        r.array("AppendShells nodes", a.nodes, n);
        for (std::size_t k = 0; k < a.nodes.size() && !r.error(); ++k)
          for (std::uint32_t v : a.nodes[k])
            if (v >= max_nodes) {
              r.fail("AppendShells nodes[" + std::to_string(k) + "] = " + std::to_string(v) + " is not below " +
                     std::to_string(max_nodes));
              break;
            }
        r.array("AppendShells label", a.label, n);
        r.array("AppendShells part", a.part, n);
        r.array("AppendShells type", a.type, n);
        for (std::size_t k = 0; k < a.type.size() && !r.error(); ++k)
          if (static_cast<std::uint8_t>(a.type[k]) > kMaxShellType)
            r.fail("AppendShells type[" + std::to_string(k) + "] = " +
                   std::to_string(static_cast<unsigned>(a.type[k])) + " is no shell type");
        r.array("AppendShells flags", a.flags, n);
        if (opt & kHasThickness) r.array("AppendShells thickness", a.thickness, n);
        if (opt & kHasOffset) r.array("AppendShells offset", a.offset, n);
        if (opt & kHasMidside) {
          r.array("AppendShells midside", a.midside, n);
          for (std::size_t k = 0; k < a.midside.size() && !r.error(); ++k)
            for (std::uint32_t v : a.midside[k])
              if (v != kNoIndex && v >= max_nodes) {
                r.fail("AppendShells midside[" + std::to_string(k) + "] = " + std::to_string(v) + " is not below " +
                       std::to_string(max_nodes));
                break;
              }
        }
        if (!a.remove) max_shells = std::max(max_shells, end);
        e.changes.emplace_back(std::move(a));
        break;
      }
      case kTagNamedSet: {
        SetNamedSet s;
        s.name = r.text("SetNamedSet name length", kMaxSetNameBytes);
        const std::uint8_t kind = r.scalar<std::uint8_t>("SetNamedSet kind");
        const std::uint8_t before = r.scalar<std::uint8_t>("SetNamedSet existed_before");
        const std::uint8_t after = r.scalar<std::uint8_t>("SetNamedSet exists_after");
        if (r.error()) break;
        if (kind > 1) r.fail("SetNamedSet kind is " + std::to_string(kind) + ", not 0 (nodes) or 1 (shells)");
        if (!is_bool_byte(before) || !is_bool_byte(after)) r.fail("SetNamedSet existed_before/exists_after not 0 or 1");
        s.kind = static_cast<SetKind>(kind);
        s.existed_before = before == 1;
        s.exists_after = after == 1;
        const std::uint64_t bound = s.kind == SetKind::kNodes ? max_nodes : max_shells;
        const std::uint32_t n_old = r.count("SetNamedSet old member count", 4, bound);
        r.array("SetNamedSet old members", s.old_members, n_old);
        check_indices(r, "SetNamedSet old members", s.old_members, bound);
        const std::uint32_t n_new = r.count("SetNamedSet new member count", 4, bound);
        r.array("SetNamedSet new members", s.new_members, n_new);
        check_indices(r, "SetNamedSet new members", s.new_members, bound);
        e.changes.emplace_back(std::move(s));
        break;
      }
      default:
        r.fail("change " + std::to_string(c) + " at payload byte " + std::to_string(change_at) + ": unknown kind " +
               std::to_string(tag));
    }
    if (r.error()) {
      Error err = *r.error();
      err.message = "change " + std::to_string(c) + ": " + err.message;
      return err;
    }
  }
  if (r.error()) return *r.error();
  if (r.left() != 0) return make_error(ErrorCode::kParse, std::to_string(r.left()) + " bytes after the last change");
  return e;
}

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

// --- Journal -----------------------------------------------------------------------------------

Journal::Journal(Journal&& o) noexcept
    : fd_(o.fd_), path_(std::move(o.path_)), fp_(std::move(o.fp_)), seed_(o.seed_), records_(o.records_),
      end_(o.end_), broken_(o.broken_) {
  o.fd_ = -1;
}

Journal& Journal::operator=(Journal&& o) noexcept {
  if (this != &o) {
    close_fd();
    fd_ = o.fd_;
    o.fd_ = -1;
    path_ = std::move(o.path_);
    fp_ = std::move(o.fp_);
    seed_ = o.seed_;
    records_ = o.records_;
    end_ = o.end_;
    broken_ = o.broken_;
  }
  return *this;
}

Journal::~Journal() { close_fd(); }

void Journal::close_fd() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Result<Journal> Journal::create(const fs::path& path, const DeckFingerprint& fp) { return create_impl(path, fp, true); }

Result<Journal> Journal::create_impl(const fs::path& path, const DeckFingerprint& fp, bool check_lock) {
  if (fp.files.empty() || fp.files.size() > kMaxFiles)
    return make_error(ErrorCode::kInvalidArgument, "journal: a deck fingerprint needs 1.." + std::to_string(kMaxFiles) +
                                                       " files", path.string());
  if (fp.node_count >= kNoIndex || fp.shell_count >= kNoIndex)
    return make_error(ErrorCode::kInvalidArgument, "journal: node or shell count beyond 32-bit indices", path.string());
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    return make_error(ErrorCode::kIo, std::string("is ") + io::file_kind_name(st.st_mode) +
                                          ", not a regular file: not replaced by a journal", path.string());
  if (check_lock && S_ISREG(st.st_mode)) {  // the journal there may be another session's
    Result<int> old = open_journal_fd(path, O_RDONLY);
    if (old) {
      Status l = lock_journal(*old, path);
      ::close(*old);
      if (!l) return l.take_error();
    }
  }
  fs::path tmp = path;
  tmp += ".tmp";
  ::unlink(tmp.c_str());  // a leftover of a crash during an earlier create
  const int fd = ::open(tmp.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) return io_error(tmp, "cannot create the journal", errno);
  Journal j;
  j.fd_ = fd;
  j.path_ = path;
  j.fp_ = fp;
  const std::vector<std::uint8_t> header = encode_header(fp, &j.seed_);
  Status s = lock_journal(fd, tmp);
  if (s) s = pwrite_all(fd, header.data(), header.size(), 0, tmp);
  if (s && ::fsync(fd) != 0) s = io_error(tmp, "cannot sync the journal", errno);
  if (s && ::rename(tmp.c_str(), path.c_str()) != 0) s = io_error(path, "cannot rename the journal into place", errno);
  if (!s) {
    ::unlink(tmp.c_str());
    return s.take_error();
  }
  if (Status d = fsync_parent(path); !d) return d.take_error();
  j.end_ = header.size();
  return j;
}

Result<Journal> Journal::open_append(const fs::path& path, const DeckFingerprint& fp) {
  Result<int> fd = open_journal_fd(path, O_RDWR);
  if (!fd) return fd.take_error();
  Journal j;
  j.fd_ = *fd;
  j.path_ = path;
  if (Status l = lock_journal(*fd, path); !l) return l.take_error();
  Result<Walked> w = walk(*fd, path, &fp, {});
  if (!w) return w.take_error();
  j.fp_ = fp;
  j.seed_ = w->header.checksum;
  j.records_ = w->summary.records;
  j.end_ = w->summary.valid_bytes;
  if (w->summary.torn_tail_dropped) {
    // Cut the torn record off, so that the next record starts where a reader expects it.
    if (::ftruncate(*fd, static_cast<off_t>(j.end_)) != 0) return io_error(path, "cannot truncate the torn tail", errno);
    if (::fdatasync(*fd) != 0) return io_error(path, "cannot sync the journal", errno);
  }
  return j;
}

Status Journal::append(RecordKind kind, const Edit& e) {
  if (kind == RecordKind::kBase)
    return make_error(ErrorCode::kInvalidArgument, "journal: a base record is written by on_saved only", path_.string());
  return append_record(kind, e, nullptr);
}

Status Journal::append_record(RecordKind kind, const Edit& e, const std::uint64_t* base_counts) {
  if (fd_ < 0) return make_error(ErrorCode::kInternal, "journal: append on a closed journal", path_.string());
  if (broken_)
    return make_error(ErrorCode::kIo, "the journal failed earlier and takes no more steps (save the deck)", path_.string());
  if (Status s = check_encodable(e); !s) {
    Error err = s.take_error();
    err.file = path_.string();
    return err;
  }
  PayloadWriter w;  // small: the large arrays are written from the edit itself
  put<std::uint64_t>(w, records_);
  put<std::uint64_t>(w, 0);  // payload length, filled in below
  put<std::uint8_t>(w, static_cast<std::uint8_t>(kind));
  for (int k = 0; k < 7; ++k) put<std::uint8_t>(w, 0);
  if (base_counts) {
    put<std::uint64_t>(w, base_counts[0]);
    put<std::uint64_t>(w, base_counts[1]);
  }
  encode_body(e, w);
  const std::uint64_t payload = w.total - kRecordHeadBytes;
  std::memcpy(w.small.data() + 8, &payload, 8);
  for (std::uint64_t k = payload; k < pad8(payload); ++k) put<std::uint8_t>(w, 0);
  w.close_run();
  // Zeroed first: this xxHash's reset_withSeed skips deriving the secret when the state's stale
  // seed field already equals the seed, trusting stale stack bytes for the secret.
  XXH3_state_t state;
  std::memset(&state, 0, sizeof state);
  XXH3_64bits_reset_withSeed(&state, seed_);
  w.each([&](const std::uint8_t* p, std::size_t n) { XXH3_64bits_update(&state, p, n); });
  const std::uint64_t sum = XXH3_64bits_digest(&state);
  put<std::uint64_t>(w, sum);
  w.close_run();

  // One pwritev per batch of pieces (IOV_MAX), resumed after a short write.
  std::vector<iovec> iov;
  iov.reserve(w.pieces.size());
  w.each([&](const std::uint8_t* p, std::size_t n) { iov.push_back({const_cast<std::uint8_t*>(p), n}); });
  Status s = ok_status();
  std::uint64_t at = end_;
  for (std::size_t first = 0; first < iov.size() && s;) {
    const int count = static_cast<int>(std::min<std::size_t>(iov.size() - first, IOV_MAX));
    const ssize_t n = ::pwritev(fd_, iov.data() + first, count, static_cast<off_t>(at));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      s = io_error(path_, "cannot write the journal", errno);
      break;
    }
    at += static_cast<std::uint64_t>(n);
    for (std::size_t done = static_cast<std::size_t>(n); done > 0 && first < iov.size();) {
      if (done >= iov[first].iov_len) {
        done -= iov[first].iov_len;
        ++first;
      } else {
        iov[first].iov_base = static_cast<std::uint8_t*>(iov[first].iov_base) + done;
        iov[first].iov_len -= done;
        done = 0;
      }
    }
  }
  if (s && ::fdatasync(fd_) != 0) s = io_error(path_, "cannot sync the journal", errno);
  if (!s) {
    // Take the partial record off again; if even that fails, the file's tail is unknown (after a
    // failed fsync the page cache may have dropped the data): refuse further steps.
    if (::ftruncate(fd_, static_cast<off_t>(end_)) != 0 || ::fdatasync(fd_) != 0) broken_ = true;
    return s;
  }
  end_ += w.total;
  ++records_;
  return ok_status();
}

Status Journal::clear() {
  if (fd_ < 0) return make_error(ErrorCode::kInternal, "journal: clear on a closed journal", path_.string());
  const std::uint64_t header = header_bytes_for(fp_.files.size());
  if (::ftruncate(fd_, static_cast<off_t>(header)) != 0) return io_error(path_, "cannot truncate the journal", errno);
  if (::fdatasync(fd_) != 0) return io_error(path_, "cannot sync the journal", errno);
  end_ = header;
  records_ = 0;
  broken_ = false;
  return ok_status();
}

Status Journal::on_saved(const fs::path& new_path, const DeckFingerprint& saved, const Edit* base,
                         std::uint64_t session_nodes, std::uint64_t session_shells) {
  std::error_code ec;
  const bool same = new_path == path_ || fs::equivalent(new_path, path_, ec);
  // Replacing our own journal: its lock is ours (a second open would see it as another's).
  Result<Journal> fresh = create_impl(new_path, saved, !same);
  if (!fresh) return fresh.take_error();
  if (base && (!base->empty() || session_nodes != saved.node_count || session_shells != saved.shell_count)) {
    const std::uint64_t counts[2] = {session_nodes, session_shells};
    if (Status s = fresh->append_record(RecordKind::kBase, *base, counts); !s) {
      ::unlink(new_path.c_str());
      return s;
    }
  }
  const fs::path old = path_;
  *this = std::move(*fresh);
  // Saved under another name: the old journal described edits that are now in the saved deck.
  if (!same && ::unlink(old.c_str()) != 0 && errno != ENOENT)
    return io_error(old, "saved, but cannot remove the old journal", errno);
  return ok_status();
}

}  // namespace mw::edit
