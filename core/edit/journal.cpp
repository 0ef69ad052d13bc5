// The edit journal's writing side: fingerprints, the Journal file (create, append, clear,
// on_saved) with its framing and checksums. The Edit payload codec is journal_codec.cpp, the
// reader journal_read.cpp, replay and the Document observer journal_document.cpp.
// Format: docs/journal.md.
#include "core/edit/journal.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <type_traits>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

// Header-only use of xxHash: no link dependency, and the hash inlines into the hot loops.
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "core/edit/detail/journal_file.h"
#include "core/edit/detail/journal_payload.h"
#include "core/io/deck_io.h"
#include "core/io/input_files.h"

namespace mw::edit {

namespace fs = std::filesystem;

using namespace detail;

namespace {

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &v, sizeof(T));
}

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
  // Reserved up front: without it GCC 12 warns falsely (-Wstringop-overflow) on the first inserts
  // into the empty buffer once encode_body lives in another file; 4 KiB holds a typical record's
  // small fields anyway.
  w.small.reserve(PayloadWriter::kCopyBelow);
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
