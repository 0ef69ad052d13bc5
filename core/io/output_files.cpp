#include "core/io/output_files.h"

#include "core/io/input_files.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <thread>

#include <fcntl.h>
#include <pthread.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace mw::io {

namespace fs = std::filesystem;

namespace {

// ---- temporaries removed on SIGINT / SIGTERM / SIGHUP ------------------------------------
// A fixed table of path slots the handler can walk without locks or allocation. A batch that
// names more temporaries at once than the table holds still works; the rest are just not
// removed on a signal (the targets stay whole either way).
constexpr std::size_t kSlots = 4096;
std::array<std::atomic<char*>, kSlots> g_temp_slots{};
constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP};
struct sigaction g_previous[3];
std::once_flag g_handlers_once;

// Threads inside a TableSection, and a cleanup signal that arrived meanwhile. While a section
// is open the table and the files it names are being changed together (a name created and
// registered, a set of renames, a slot freed), so the handler defers to the section's end.
std::atomic<int> g_sections{0};
std::atomic<int> g_deferred_signal{0};

extern "C" void remove_temporaries_and_reraise(int sig) {
  if (g_sections.load() > 0) {
    g_deferred_signal.store(sig);
    if (g_sections.load() > 0) return;                // the section's end raises it again
    if (g_deferred_signal.exchange(0) == 0) return;  // the section's end took it already
  }
  for (std::atomic<char*>& s : g_temp_slots)
    if (char* p = s.load(std::memory_order_acquire)) ::unlink(p);
  for (std::size_t i = 0; i < 3; ++i)
    if (kCleanupSignals[i] == sig) ::sigaction(sig, &g_previous[i], nullptr);
  ::raise(sig);  // delivered when this handler returns, with the previous disposition
}

void put_handlers_in_front() {
  for (std::size_t i = 0; i < 3; ++i) {
    struct sigaction found {};
    ::sigaction(kCleanupSignals[i], nullptr, &found);
    if (found.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
    if (found.sa_handler == remove_temporaries_and_reraise) continue;
    g_previous[i] = found;
    struct sigaction now {};
    now.sa_handler = remove_temporaries_and_reraise;
    sigemptyset(&now.sa_mask);
    ::sigaction(kCleanupSignals[i], &now, nullptr);
  }
}

void install_handlers() { std::call_once(g_handlers_once, put_handlers_in_front); }

// A stretch in which names are created and registered, renamed or freed: cleanup signals are
// held back on this thread and deferred when another thread takes them, then delivered at the
// end, so the handler never sees a file it does not know or a slot being freed, and a batch's
// renames are never cut in two.
class TableSection {
 public:
  TableSection() {
    install_handlers();
    sigset_t set;
    sigemptyset(&set);
    for (int s : kCleanupSignals) sigaddset(&set, s);
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
    g_sections.fetch_add(1);
  }
  ~TableSection() {
    const bool last = g_sections.fetch_sub(1) == 1;
    const int deferred = last ? g_deferred_signal.exchange(0) : 0;
    ::pthread_sigmask(SIG_SETMASK, &old_, nullptr);
    if (deferred) ::raise(deferred);
  }
  TableSection(const TableSection&) = delete;
  TableSection& operator=(const TableSection&) = delete;

 private:
  sigset_t old_;
};

// Registers a named temporary (inside a TableSection); returns its slot or -1 when the table
// is full.
int register_temp(const fs::path& p) {
  char* copy = ::strdup(p.c_str());
  if (!copy) return -1;
  for (std::size_t i = 0; i < kSlots; ++i) {
    char* expected = nullptr;
    if (g_temp_slots[i].compare_exchange_strong(expected, copy, std::memory_order_acq_rel)) return static_cast<int>(i);
  }
  std::free(copy);
  return -1;
}

// Frees a slot (inside a TableSection, so the handler is not reading it).
void unregister_temp(int& slot) {
  if (slot < 0) return;
  char* p = g_temp_slots[static_cast<std::size_t>(slot)].exchange(nullptr, std::memory_order_acq_rel);
  std::free(p);
  slot = -1;
}

// ---- names and checks -----------------------------------------------------------------------
std::string random_hex() {
  unsigned char b[8] = {};
  if (::getrandom(b, sizeof b, 0) != static_cast<ssize_t>(sizeof b)) {
    // No entropy call (very old kernel): the address and clock still make a name that is
    // not guessable in advance; O_EXCL keeps it safe regardless.
    const auto v = reinterpret_cast<std::uintptr_t>(&b) ^ static_cast<std::uintptr_t>(::time(nullptr)) ^
                   (static_cast<std::uintptr_t>(::getpid()) << 20);
    std::memcpy(b, &v, std::min(sizeof v, sizeof b));
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  for (unsigned char c : b) {
    s += kHex[c >> 4];
    s += kHex[c & 15];
  }
  return s;
}

fs::path hidden_beside(const fs::path& target, const char* tag) {
  std::string base = target.filename().string();
  if (base.size() > 180) base.resize(180);  // stay under NAME_MAX with the suffix
  return target.parent_path() / ("." + base + tag + random_hex());
}

Error io_error(const std::string& what, int err, const fs::path& p) {
  return make_error(ErrorCode::kIo, what + ": " + std::strerror(err), p.string());
}

// Whether an unnamed O_TMPFILE can later be given a name (linkat through /proc, or as root
// through AT_EMPTY_PATH).
bool can_name_unnamed_files() {
  static const bool ok = ::access("/proc/self/fd", X_OK) == 0 || ::geteuid() == 0;
  return ok;
}

Status write_all(int fd, std::span<const std::string_view> chunks, const fs::path& target) {
  for (std::string_view c : chunks) {
    std::size_t done = 0;
    while (done < c.size()) {
      const ssize_t n = ::write(fd, c.data() + done, c.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return io_error("write failed", n < 0 ? errno : ENOSPC, target);
      done += static_cast<std::size_t>(n);
    }
  }
  return ok_status();
}

// ---- the data of a long streamed stage synced while it is written --------------------------
// A disk behind a cache (a virtual machine's, a RAID controller's) holds what the page cache
// handed it until a sync: one fsync at the end then waited for the whole file, 40 ms per
// 100 MB here while nothing else could happen. This thread fdatasyncs what is written so far
// whenever append() asks, so the fsync before the rename finds little left. A hint only: the
// fsync in finish_stage() still runs, and an error any of these syncs met is its error.
class BackgroundDataSync {
 public:
  explicit BackgroundDataSync(int fd) : fd_(fd) {}
  ~BackgroundDataSync() { (void)finish(); }
  BackgroundDataSync(const BackgroundDataSync&) = delete;
  BackgroundDataSync& operator=(const BackgroundDataSync&) = delete;

  // Starts the thread; false where none can be had (then the final fsync does it all).
  bool start() {
    try {
      thread_ = std::thread([this] { run(); });
    } catch (...) {  // std::system_error: no thread for a hint
      return false;
    }
    return true;
  }
  // Asks for an fdatasync of the bytes written so far; never waits.
  void request() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      pending_ = true;
    }
    wake_.notify_one();
  }
  // Ends the thread after the sync under way (a pending one is left to the final fsync) and
  // returns the errno of the first sync that failed, 0 when none did. The descriptor may be
  // closed once this returned.
  int finish() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    if (thread_.joinable()) thread_.join();
    return error_;
  }

 private:
  void run() {
    // Cleanup signals go to the threads that hold the table, never to this one.
    sigset_t all;
    sigfillset(&all);
    ::pthread_sigmask(SIG_BLOCK, &all, nullptr);
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return pending_ || stop_; });
      if (stop_) return;
      pending_ = false;
      lock.unlock();
      const int rc = ::fdatasync(fd_);
      const int err = rc != 0 ? errno : 0;
      lock.lock();
      if (err != 0 && error_ == 0) error_ = err;
    }
  }

  const int fd_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool pending_ = false, stop_ = false;
  int error_ = 0;
  std::thread thread_;
};

}  // namespace

std::optional<FileId> file_id(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
}

struct OutputBatch::Staged {
  fs::path target;     // final target, links resolved
  fs::path temp;       // named temporary (empty while unnamed)
  int fd = -1;         // open unnamed temporary (O_TMPFILE), -1 once named
  int temp_slot = -1;  // signal-cleanup slot of `temp`
  fs::path backup;     // the old target during commit: a hard link, or the old file moved aside
  int backup_slot = -1;
  bool existed = false;         // the target existed when committing began
  bool backup_is_moved = false;  // no hard links here: the old file is renamed aside just before
  // While staging: the old target's mode and owner (taken over by the new file), and how far
  // the bytes written have been handed to the disk.
  bool had_target = false;
  struct stat old {};
  std::uint64_t written = 0, handed_to_disk = 0, synced_asked = 0;
  // A long streamed stage's data synced while it is written; stopped before `fd` is closed.
  std::unique_ptr<BackgroundDataSync> data_sync;
};

OutputBatch::OutputBatch(WritePolicy policy) : policy_(std::move(policy)) {}

OutputBatch::~OutputBatch() {
  if (!committed_) discard();
}

void OutputBatch::discard() {
  const TableSection held;
  for (Staged& s : staged_) {
    s.data_sync.reset();  // its thread ends before the descriptor it syncs is closed
    if (s.fd >= 0) ::close(s.fd);
    s.fd = -1;
    if (!s.temp.empty()) ::unlink(s.temp.c_str());
    unregister_temp(s.temp_slot);
    if (!s.backup.empty()) ::unlink(s.backup.c_str());
    unregister_temp(s.backup_slot);
  }
  staged_.clear();
}

Result<fs::path> OutputBatch::check_target(const fs::path& target) const {
  if (target.empty()) return make_error(ErrorCode::kInvalidArgument, "the output path is empty");
  struct stat lst {};
  if (::lstat(target.c_str(), &lst) != 0) {
    if (errno == ENOENT) return target;  // a new file
    return io_error("cannot check the output file", errno, target);
  }
  fs::path final_target = target;
  if (S_ISLNK(lst.st_mode)) {
    std::error_code ec;
    final_target = fs::canonical(target, ec);  // write through the link to its file, as cp does
    if (ec)
      return make_error(ErrorCode::kIo, "is a symbolic link to a file that does not exist; not written through",
                        target.string());
  }
  struct stat st {};
  if (::stat(final_target.c_str(), &st) != 0) return io_error("cannot check the output file", errno, final_target);
  if (!S_ISREG(st.st_mode))
    return make_error(ErrorCode::kIo,
                      std::string("is ") + file_kind_name(st.st_mode) + ", not a regular file: Meshwright writes only regular files",
                      final_target.string());
  const FileId id{static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
  if (!policy_.in_place && std::find(policy_.inputs.begin(), policy_.inputs.end(), id) != policy_.inputs.end())
    return make_error(ErrorCode::kInvalidArgument,
                      "would replace a file this command read; write to another file or folder, or pass --in-place "
                      "to replace it",
                      final_target.string());
  // Replacing goes by rename, which needs only the folder's permission: a file this user may
  // not write (another user's 0644 file in a shared folder) is refused like a read-only one.
  if (!policy_.force && ::geteuid() != 0 && ::faccessat(AT_FDCWD, final_target.c_str(), W_OK, AT_EACCESS) != 0)
    return make_error(ErrorCode::kInvalidArgument, "is not writable by this user; pass --force to replace it",
                      final_target.string());
  if ((st.st_mode & 0222) == 0 && !policy_.force) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return make_error(ErrorCode::kInvalidArgument,
                      std::string("is read-only (mode ") + mode + "); pass --force to replace it",
                      final_target.string());
  }
  return final_target;
}

Status OutputBatch::stage(const fs::path& target, std::span<const std::string_view> chunks) {
  if (Status s = open_stage(target); !s) return s;
  for (std::string_view c : chunks)
    if (Status s = append(c); !s) return s;
  return finish_stage();
}

Status OutputBatch::open_stage(const fs::path& target) {
  assert(!committed_ && !streaming_);
  stream_error_.reset();
  Result<fs::path> checked = check_target(target);
  if (!checked) return checked.take_error();
  const fs::path final_target = std::move(*checked);
  const std::optional<FileId> id = file_id(final_target);
  for (const Staged& s : staged_)
    if (s.target.lexically_normal() == final_target.lexically_normal() || (id && file_id(s.target) == id))
      return make_error(ErrorCode::kInvalidArgument, "the same file would be written twice", final_target.string());

  const fs::path dir = final_target.has_parent_path() ? final_target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!policy_.make_folders && !fs::is_directory(dir, ec))
    return make_error(ErrorCode::kIo, "the output folder does not exist; create it, or pass --mkdir (-p)",
                      dir.string());
  fs::create_directories(dir, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create the output folder: " + ec.message(), dir.string());

  Staged s;
  s.had_target = ::stat(final_target.c_str(), &s.old) == 0;
  s.target = final_target;
  if (can_name_unnamed_files() && staged_.size() < 200)  // keep open descriptors well under the limit
    s.fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
  if (s.fd < 0) {
    const TableSection held;
    s.temp = hidden_beside(final_target, ".mw-");
    s.fd = ::open(s.temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (s.fd < 0) return io_error("cannot create a temporary file", errno, s.temp);
    s.temp_slot = register_temp(s.temp);
  }
  staged_.push_back(std::move(s));
  streaming_ = true;
  return ok_status();
}

// Closes and removes the streamed stage's temporary; its error is kept for later calls.
Status OutputBatch::drop_streamed(Error e) {
  Staged& s = staged_.back();
  s.data_sync.reset();
  {
    const TableSection held;
    if (s.fd >= 0) ::close(s.fd);
    if (!s.temp.empty()) ::unlink(s.temp.c_str());
    unregister_temp(s.temp_slot);
  }
  staged_.pop_back();
  streaming_ = false;
  stream_error_ = e;
  return e;
}

Status OutputBatch::append(std::string_view text) {
  if (!streaming_) {
    if (stream_error_) return *stream_error_;
    return make_error(ErrorCode::kInternal, "append() without open_stage()");
  }
  Staged& s = staged_.back();
  const std::string_view one[1] = {text};
  if (Status w = write_all(s.fd, one, s.target); !w) return drop_streamed(w.take_error());
  s.written += text.size();
  // Start the disk write of every full 4 MiB written so far (without waiting for it): the
  // fsync in finish_stage() then has little left, and the disk works while text is formatted.
  constexpr std::uint64_t kHandOn = std::uint64_t{4} << 20;
  if (s.written - s.handed_to_disk >= kHandOn) {
    const std::uint64_t len = (s.written - s.handed_to_disk) & ~(kHandOn - 1);
#if defined(SYNC_FILE_RANGE_WRITE)
    (void)::sync_file_range(s.fd, static_cast<off_t>(s.handed_to_disk), static_cast<off_t>(len),
                            SYNC_FILE_RANGE_WRITE);  // a hint: fsync reports the errors
#endif
    s.handed_to_disk += len;
  }
  // Every 16 MiB more, the data so far synced on the stage's own thread (started with the
  // first such request; small files never start one).
  constexpr std::uint64_t kSyncEvery = std::uint64_t{16} << 20;
  if (s.written - s.synced_asked >= kSyncEvery) {
    s.synced_asked = s.written;
    if (!s.data_sync) {
      auto sync = std::make_unique<BackgroundDataSync>(s.fd);
      if (sync->start()) s.data_sync = std::move(sync);
    }
    if (s.data_sync) s.data_sync->request();
  }
  return ok_status();
}

Status OutputBatch::finish_stage() {
  if (!streaming_) {
    if (stream_error_) return *stream_error_;
    return make_error(ErrorCode::kInternal, "finish_stage() without open_stage()");
  }
  Staged& s = staged_.back();
  if (s.data_sync) {
    const int err = s.data_sync->finish();
    s.data_sync.reset();
    if (err != 0) return drop_streamed(io_error("fsync failed", err, s.target));
  }
  if (s.had_target) {
    // The new file takes the old one's permissions (and owner, where allowed; root may).
    if (::fchmod(s.fd, s.old.st_mode & 07777) != 0)
      return drop_streamed(io_error("cannot set the file mode", errno, s.target));
    if (::geteuid() == 0) (void)!::fchown(s.fd, s.old.st_uid, s.old.st_gid);
  }
  if (::fsync(s.fd) != 0) return drop_streamed(io_error("fsync failed", errno, s.target));
  if (!s.temp.empty()) {
    if (::close(s.fd) != 0) {
      s.fd = -1;
      return drop_streamed(io_error("close failed", errno, s.target));
    }
    s.fd = -1;
  }
  streaming_ = false;
  return ok_status();
}

Status OutputBatch::stage(const fs::path& target, std::string_view text) {
  const std::string_view one[1] = {text};
  return stage(target, std::span<const std::string_view>(one));
}

Status OutputBatch::commit(const std::function<Status()>& before_rename) {
  assert(!committed_);
  auto abandon = [&](Error e) -> Status {
    discard();
    return e;
  };
  if (streaming_) return abandon(make_error(ErrorCode::kInternal, "commit() before finish_stage()"));
  // 1. Name every unnamed temporary.
  {
    const TableSection held;
    for (Staged& s : staged_) {
      if (s.fd < 0) continue;
      s.temp = hidden_beside(s.target, ".mw-");
      const std::string proc = "/proc/self/fd/" + std::to_string(s.fd);
      int rc = ::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, s.temp.c_str(), AT_SYMLINK_FOLLOW);
      if (rc != 0) rc = ::linkat(s.fd, "", AT_FDCWD, s.temp.c_str(), AT_EMPTY_PATH);
      const int err = errno;
      ::close(s.fd);
      s.fd = -1;
      if (rc != 0) {
        const fs::path t = s.temp;
        s.temp.clear();
        return abandon(io_error("cannot name the temporary file", err, t));
      }
      s.temp_slot = register_temp(s.temp);
    }
  }
  if (before_rename)
    if (Status st = before_rename(); !st) return abandon(st.take_error());
  // From here to the end one section: a signal waits until every file is in place or every
  // old one is back, so the set is never left half replaced.
  const TableSection held;
  const bool several = staged_.size() > 1;
  // 2. Keep the old targets reachable, so a failed rename can put them all back (one file
  //    needs nothing: its rename either happens or not).
  for (Staged& s : staged_) {
    struct stat st {};
    s.existed = ::lstat(s.target.c_str(), &st) == 0;
    if (!s.existed || !several) continue;
    s.backup = hidden_beside(s.target, ".mw-old-");
    if (::link(s.target.c_str(), s.backup.c_str()) != 0) s.backup_is_moved = true;  // no hard links here
    s.backup_slot = s.backup_is_moved ? -1 : register_temp(s.backup);
  }
  // 3. Replace them all.
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    Staged& s = staged_[i];
    int err = 0;
    if (s.backup_is_moved && ::rename(s.target.c_str(), s.backup.c_str()) != 0) err = errno;
    if (err == 0 && ::rename(s.temp.c_str(), s.target.c_str()) != 0) {
      err = errno;
      if (s.backup_is_moved) ::rename(s.backup.c_str(), s.target.c_str());
    }
    if (err == 0) {
      unregister_temp(s.temp_slot);
      s.temp.clear();
      continue;
    }
    if (s.backup_is_moved) s.backup.clear();  // it is the target again (or was never moved)
    for (std::size_t j = 0; j < i; ++j) {  // put back what was replaced
      Staged& r = staged_[j];
      if (!r.backup.empty()) {
        if (::rename(r.backup.c_str(), r.target.c_str()) == 0) {
          unregister_temp(r.backup_slot);
          r.backup.clear();
        }
      } else if (!r.existed) {
        ::unlink(r.target.c_str());  // it did not exist before
      }
    }
    return abandon(io_error("rename failed (no output file was changed)", err, s.target));
  }
  // 4. Drop the old files and make the new names durable.
  std::vector<fs::path> dirs;
  for (Staged& s : staged_) {
    if (!s.backup.empty()) ::unlink(s.backup.c_str());
    unregister_temp(s.backup_slot);
    s.backup.clear();
    fs::path d = s.target.has_parent_path() ? s.target.parent_path() : fs::path(".");
    if (std::find(dirs.begin(), dirs.end(), d) == dirs.end()) dirs.push_back(std::move(d));
  }
  for (const fs::path& d : dirs) {
    const int dfd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      (void)::fsync(dfd);
      ::close(dfd);
    }
  }
  committed_ = true;
  return ok_status();
}

std::vector<fs::path> OutputBatch::targets() const {
  std::vector<fs::path> t;
  for (const Staged& s : staged_) t.push_back(s.target);
  return t;
}

void reinstall_temporary_cleanup_handlers() {
  install_handlers();
  put_handlers_in_front();  // idempotent: our own handler is never saved as the previous one
}

Status write_output_file(const fs::path& path, std::string_view text, const WritePolicy& policy) {
  OutputBatch batch(policy);
  if (Status s = batch.stage(path, text); !s) return s;
  return batch.commit();
}

}  // namespace mw::io
