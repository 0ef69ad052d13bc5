#include "core/io/input_files.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <new>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/io/mapped_text.h"
#include "core/io/output_files.h"

namespace mw::io {

namespace fs = std::filesystem;

namespace {

std::string gib(std::uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f GiB", static_cast<double>(bytes) / double(1ull << 30));
  return buf;
}

}  // namespace

const char* file_kind_name(unsigned m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

Result<OpenedFile> open_regular_file(const fs::path& path) {
  // Not even opened unless regular: opening some devices acts (a watchdog arms, a tape
  // rewinds). The fstat below catches a file swapped in between.
  struct stat before {};
  if (::stat(path.c_str(), &before) == 0 && !S_ISREG(before.st_mode))
    return make_error(ErrorCode::kIo, std::string("is ") + file_kind_name(before.st_mode) + ", not a regular file: not read",
                      path.string());
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return make_error(ErrorCode::kIo, std::string("cannot open: ") + std::strerror(errno), path.string());
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return make_error(ErrorCode::kIo, std::string("cannot check the file: ") + std::strerror(err), path.string());
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return make_error(ErrorCode::kIo, std::string("is ") + file_kind_name(st.st_mode) + ", not a regular file: not read",
                      path.string());
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return OpenedFile{fd, static_cast<std::uint64_t>(st.st_size), static_cast<std::uint64_t>(st.st_dev),
                    static_cast<std::uint64_t>(st.st_ino)};
}

namespace {

// Lines are checked in pieces of this many bytes on TBB workers once the text is two pieces
// long: the check reads every byte of every deck (a mapped file is first touched here), and
// alone it was a tenth of a one-thread Nastran read.
constexpr std::size_t kLineEndPiece = std::size_t{1} << 20;

// The first offset k in [begin, end) whose '\r' ends a run of CRs that a byte other than '\n'
// follows (the run is a line end no reader splits on); npos if none. A run's last CR alone
// decides, so pieces need nothing from each other.
std::size_t first_lone_cr(std::string_view text, std::size_t begin, std::size_t end) {
  std::size_t pos = begin;
  while (pos < end) {
    const void* hit = std::memchr(text.data() + pos, '\r', end - pos);
    if (!hit) return std::string_view::npos;
    const std::size_t k = static_cast<std::size_t>(static_cast<const char*>(hit) - text.data());
    if (k + 1 < text.size() && text[k + 1] != '\r' && text[k + 1] != '\n') return k;
    pos = k + 1;
  }
  return std::string_view::npos;
}

}  // namespace

Status check_line_ends(std::string_view text, const fs::path& path) {
  // Binary bytes are no text at all: the reader (and the not-a-deck check) says so instead.
  if (std::memchr(text.data(), '\0', std::min<std::size_t>(text.size(), 4096)) != nullptr) return ok_status();
  std::size_t k = std::string_view::npos;
  if (text.size() < 2 * kLineEndPiece) {
    k = first_lone_cr(text, 0, text.size());
  } else {
    // The first lone CR of the text: the least of the pieces' firsts (a piece past one found
    // stops looking).
    std::atomic<std::size_t> first{std::string_view::npos};
    const std::size_t pieces = (text.size() + kLineEndPiece - 1) / kLineEndPiece;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pieces, 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t p = r.begin(); p < r.end(); ++p) {
        const std::size_t b = p * kLineEndPiece;
        if (b >= first.load(std::memory_order_relaxed)) return;
        const std::size_t hit = first_lone_cr(text, b, std::min(text.size(), b + kLineEndPiece));
        std::size_t seen = first.load(std::memory_order_relaxed);
        while (hit < seen && !first.compare_exchange_weak(seen, hit, std::memory_order_relaxed)) {
        }
      }
    });
    k = first.load();
  }
  if (k == std::string_view::npos) return ok_status();
  // The message points at the run's first CR.
  std::size_t i = k;
  while (i > 0 && text[i - 1] == '\r') --i;
  const std::size_t nl = i == 0 ? std::string_view::npos : text.rfind('\n', i - 1);
  const std::size_t line_start = nl == std::string_view::npos ? 0 : nl + 1;
  const int line = 1 + static_cast<int>(std::count(text.data(), text.data() + i, '\n'));
  return make_error(ErrorCode::kParse,
                    "line ends with a lone carriage return (classic Mac OS line ends), which Meshwright does not "
                    "read; convert the file to LF or CR LF line ends (e.g. tr '\\r' '\\n')",
                    path.string(), line, static_cast<int>(i - line_start) + 1);
}

InputBudget::InputBudget(InputLimits limits) : limits_(limits) {
  limits_.max_files = std::min(limits_.max_files, kMaxDeckFiles);
}

Status InputBudget::admit(const fs::path& path, std::uint64_t size, std::uint64_t device, std::uint64_t inode) {
  if (files_ + 1 > limits_.max_files)
    return make_error(ErrorCode::kUnsupported,
                      "the deck reads more than " + std::to_string(limits_.max_files) +
                          " files (includes counted each time they are included); raise the limit with --max-files",
                      path.string());
  if (size > limits_.max_total_bytes || bytes_ + size > limits_.max_total_bytes)
    return make_error(ErrorCode::kUnsupported,
                      "the deck's files add up to more than " + gib(limits_.max_total_bytes) + " (this file: " +
                          gib(size) + ", read before it: " + gib(bytes_) + "); raise the limit with --max-input-gib",
                      path.string());
  std::uint32_t& times = repeats_[{device, inode}];
  if (++times > limits_.max_repeats)
    return make_error(ErrorCode::kUnsupported,
                      "the same file is included more than " + std::to_string(limits_.max_repeats) + " times",
                      path.string());
  ++files_;
  bytes_ += size;
  return ok_status();
}

Result<std::string> InputBudget::read(const fs::path& path) {
  std::shared_ptr<MappedText> none;
  return read_or_map(path, SIZE_MAX, none);
}

Result<std::string> InputBudget::read_or_map(const fs::path& path, std::size_t map_min_bytes,
                                             std::shared_ptr<MappedText>& mapped) {
  Result<OpenedFile> f = open_regular_file(path);
  if (!f) return f.take_error();
  const int fd = f->fd;
  if (Status a = admit(path, f->size, f->device, f->inode); !a) {
    ::close(fd);
    return a.take_error();
  }
  if (f->size >= map_min_bytes) {
    // The vetted descriptor is mapped: reopening by name could open whatever the name names by
    // now (a device, a FIFO) before any check.
    Result<std::shared_ptr<MappedText>> m = MappedText::adopt(fd, path);
    if (m && (*m)->view().size() != f->size)
      return make_error(ErrorCode::kChangedOnDisk, "the file changed size while it was opened", path.string());
    if (m) {
      if (Status le = check_line_ends((*m)->view(), path); !le) return le.take_error();
      mapped = std::move(*m);
      return std::string();
    }
    // Cannot be mapped: read it into memory like any other.
    Result<OpenedFile> again = open_regular_file(path);
    if (!again) return again.take_error();
    f = std::move(again);
  }
  std::string text;
  try {
    text.resize(static_cast<std::size_t>(f->size));
  } catch (const std::bad_alloc&) {
    ::close(f->fd);
    return make_error(ErrorCode::kIo, "not enough memory to read the file (" + gib(f->size) + ")", path.string());
  }
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(f->fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(f->fd);
      return make_error(ErrorCode::kIo, std::string("read failed: ") + std::strerror(err), path.string());
    }
    if (n == 0) break;  // it shrank while reading: take what is there
    got += static_cast<std::size_t>(n);
  }
  ::close(f->fd);
  text.resize(got);
  if (Status le = check_line_ends(text, path); !le) return le.take_error();
  return text;
}

}  // namespace mw::io
