#include "core/io/mapped_text.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <mutex>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace mw::io {

namespace {

// The mappings the SIGBUS handler may repair: a fixed table, so the handler needs no lock
// and no allocation. `used` claims a slot; `begin` is published last and cleared first.
struct Region {
  std::atomic<bool> used{false};
  std::atomic<std::uintptr_t> begin{0};
  std::atomic<std::uintptr_t> end{0};
  std::atomic<bool> lost{false};
};
constexpr int kRegions = 256;
std::array<Region, kRegions> g_regions;
struct sigaction g_previous {};
std::uintptr_t g_page_size = 4096;
std::once_flag g_install_once;

// A fault in one of our mappings means the file shrank under it: put a zero page there,
// mark the mapping and let the access repeat. Any other SIGBUS goes where it went before.
void on_sigbus(int sig, siginfo_t* info, void* context) {
  const auto addr = reinterpret_cast<std::uintptr_t>(info->si_addr);
  for (Region& r : g_regions) {
    const std::uintptr_t b = r.begin.load(std::memory_order_acquire);
    if (b == 0 || addr < b || addr >= r.end.load(std::memory_order_acquire)) continue;
    void* page = reinterpret_cast<void*>(addr & ~(g_page_size - 1));
    if (::mmap(page, g_page_size, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0) != MAP_FAILED) {
      r.lost.store(true, std::memory_order_release);
      return;
    }
    break;
  }
  if (g_previous.sa_flags & SA_SIGINFO) {
    if (g_previous.sa_sigaction != nullptr) return g_previous.sa_sigaction(sig, info, context);
  } else if (g_previous.sa_handler != SIG_DFL && g_previous.sa_handler != SIG_IGN) {
    return g_previous.sa_handler(sig);
  }
  // The default action: returning repeats the access, which now ends the process as usual.
  std::signal(SIGBUS, SIG_DFL);
}

void install_handler() {
  g_page_size = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  struct sigaction sa {};
  sa.sa_sigaction = on_sigbus;
  sa.sa_flags = SA_SIGINFO | SA_RESTART;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGBUS, &sa, &g_previous);
}

int claim_region(const char* data, std::size_t size) {
  for (int i = 0; i < kRegions; ++i) {
    Region& r = g_regions[static_cast<std::size_t>(i)];
    bool expected = false;
    if (!r.used.compare_exchange_strong(expected, true)) continue;
    r.lost.store(false);
    r.end.store(reinterpret_cast<std::uintptr_t>(data) + size);
    r.begin.store(reinterpret_cast<std::uintptr_t>(data), std::memory_order_release);
    return i;
  }
  return -1;
}

void free_region(int i) {
  Region& r = g_regions[static_cast<std::size_t>(i)];
  r.begin.store(0, std::memory_order_release);
  r.end.store(0);
  r.used.store(false, std::memory_order_release);
}

std::int64_t mtime_ns(const struct stat& st) {
  return static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
}

constexpr std::uint64_t kMul = 0x9E3779B97F4A7C15ull;
constexpr std::uint64_t kMul2 = 0xC2B2AE3D27D4EB4Full;
constexpr std::size_t kHashBlock = std::size_t{1} << 20;

std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 31;
  h *= kMul2;
  h ^= h >> 29;
  return h;
}

// Four independent multiply-xorshift lanes over 32-byte stripes, then the tail and length.
std::uint64_t block_hash(const char* p, std::size_t n, std::uint64_t seed) {
  std::uint64_t h[4] = {seed ^ kMul, seed + kMul2, ~seed, seed * kMul};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    for (std::size_t k = 0; k < 4; ++k) {
      std::uint64_t w;
      std::memcpy(&w, p + i + 8 * k, 8);
      h[k] = (h[k] ^ w) * kMul;
      h[k] ^= h[k] >> 32;
    }
  }
  std::uint64_t tail = 0;
  for (; i < n; ++i) tail = (tail ^ static_cast<unsigned char>(p[i])) * kMul;
  std::uint64_t r = mix(n ^ tail ^ kMul2);
  for (std::uint64_t x : h) r = mix(r ^ x);
  return r;
}

// Maps the page-cache pages of [data, data + bytes) before the reader needs them, on all
// cores: MAP_POPULATE did it on one (28 ms for a 108 MB deck on the development VM, all of
// it before the first byte was parsed), and demand faults would land on the serial keyword
// scan. Without MADV_POPULATE_READ (kernels before 5.14), a read of one byte per page
// does the same. Truncation meanwhile is the SIGBUS handler's (a page of zeros, marked).
void populate(const char* data, std::size_t bytes) {
  constexpr std::size_t kPiece = std::size_t{4} << 20;  // a multiple of every page size
  if (bytes <= kPiece) return;  // a small file: the demand faults are cheap
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, (bytes + kPiece - 1) / kPiece, 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t k = r.begin(); k != r.end(); ++k) {
                        const std::size_t at = k * kPiece, n = std::min(kPiece, bytes - at);
#if defined(MADV_POPULATE_READ)
                        if (::madvise(const_cast<char*>(data + at), n, MADV_POPULATE_READ) == 0) continue;
#endif
                        volatile char sink = 0;
                        for (std::size_t q = 0; q < n; q += static_cast<std::size_t>(g_page_size)) sink = data[at + q];
                        (void)sink;
                      }
                    });
}

// The hashes of consecutive ranges, in order, and the text size: one value.
std::uint64_t combine_hashes(std::uint64_t size, const std::vector<std::uint64_t>& h) {
  std::uint64_t r = size;
  for (std::uint64_t x : h) r = mix(r ^ x) * kMul;
  return mix(r);
}

}  // namespace

std::uint64_t range_hash(std::string_view text, std::uint64_t begin, std::uint64_t end) {
  return block_hash(text.data() + begin, static_cast<std::size_t>(end - begin), begin);
}

Result<std::shared_ptr<MappedText>> MappedText::open(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);  // a FIFO must not block us
  if (fd < 0) return make_error(ErrorCode::kIo, std::string("cannot open: ") + std::strerror(errno), path.string());
  return adopt(fd, path);
}

Result<std::shared_ptr<MappedText>> MappedText::adopt(int fd, const std::filesystem::path& path) {
  std::call_once(g_install_once, install_handler);
  std::shared_ptr<MappedText> m(new MappedText());
  m->path_ = path;
  m->fd_ = fd;
  struct stat st {};
  if (::fstat(m->fd_, &st) != 0 || !S_ISREG(st.st_mode))
    return make_error(ErrorCode::kIo, "not a regular file", path.string());
  m->size_ = static_cast<std::size_t>(st.st_size);
  m->mtime_ns_ = mtime_ns(st);
  if (m->size_ == 0) {
    m->data_ = "";
    return m;
  }
  const std::size_t page = static_cast<std::size_t>(g_page_size);
  m->map_size_ = (m->size_ + page - 1) / page * page;
  void* p = ::mmap(nullptr, m->map_size_, PROT_READ, MAP_PRIVATE, m->fd_, 0);
  if (p == MAP_FAILED) {
    m->map_size_ = 0;
    return make_error(ErrorCode::kIo, std::string("cannot map: ") + std::strerror(errno), path.string());
  }
  m->data_ = static_cast<const char*>(p);
  m->slot_ = claim_region(m->data_, m->map_size_);
  if (m->slot_ < 0) return make_error(ErrorCode::kUnsupported, "too many mapped deck files", path.string());
  populate(m->data_, m->map_size_);
  return m;
}

MappedText::~MappedText() {
  if (slot_ >= 0) free_region(slot_);
  if (map_size_ > 0) ::munmap(const_cast<char*>(data_), map_size_);
  if (fd_ >= 0) ::close(fd_);
}

Status MappedText::check_file(const char* when, bool with_mtime) const {
  struct stat st {};
  if (::fstat(fd_, &st) != 0)
    return make_error(ErrorCode::kIo, std::string("cannot check the file: ") + std::strerror(errno),
                      path_.string());
  std::string what;
  if (slot_ >= 0 && g_regions[static_cast<std::size_t>(slot_)].lost.load(std::memory_order_acquire))
    what = "it was truncated";
  else if (static_cast<std::size_t>(st.st_size) != size_)
    what = "its size changed from " + std::to_string(size_) + " to " + std::to_string(st.st_size) + " bytes";
  else if (with_mtime && mtime_ns(st) != mtime_ns_)
    what = "its modification time changed";
  if (what.empty()) return ok_status();
  return make_error(
      ErrorCode::kChangedOnDisk,
      std::string("the file was changed by another program ") + when + " (" + what + "); read the deck again",
      path_.string());
}

Status MappedText::seal(std::vector<HashedRange> hashed) {
  // The partition: the reader's ranges, and the gaps between them in pieces of at most
  // 1 MiB (hashed here, in parallel).
  std::sort(hashed.begin(), hashed.end(), [](const HashedRange& a, const HashedRange& b) { return a.begin < b.begin; });
  partition_.clear();
  std::vector<std::uint64_t> h;
  std::vector<std::size_t> gaps;  // entries of h still to hash
  std::uint64_t at = 0;
  const auto gap_to = [&](std::uint64_t end) {
    for (; at < end; at = partition_.back()) {
      gaps.push_back(h.size());
      partition_.push_back(std::min<std::uint64_t>(end, at + kHashBlock));
      h.push_back(0);
    }
  };
  for (const HashedRange& r : hashed) {
    if (r.begin < at || r.end > size_ || r.end <= r.begin) continue;  // overlapping or empty: hashed as a gap
    gap_to(r.begin);
    partition_.push_back(r.end);
    h.push_back(r.hash);
    at = r.end;
  }
  gap_to(size_);
  const std::string_view text = view();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, gaps.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::size_t g = gaps[k];
      h[g] = range_hash(text, g == 0 ? 0 : partition_[g - 1], partition_[g]);
    }
  });
  hash_ = combine_hashes(size_, h);
  sealed_ = true;
  Status st = check_file("while it was read", true);
  release_pages();
  return st;
}

Status MappedText::verify() const {
  // Size and truncation first (cheap); then the hash decides: a touched file (new mtime,
  // same bytes) still holds what was read.
  if (Status st = check_file("since it was read", false); !st) return st;
  if (!sealed_) return make_error(ErrorCode::kInternal, "the mapped text was not sealed", path_.string());
  // The same partition as seal(), hashed again in parallel.
  const std::string_view text = view();
  std::vector<std::uint64_t> hashes(partition_.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, partition_.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) hashes[k] = range_hash(text, k == 0 ? 0 : partition_[k - 1], partition_[k]);
  });
  const std::uint64_t h = combine_hashes(size_, hashes);
  if (Status st = check_file("since it was read", false); !st) return st;
  if (h != hash_)
    return make_error(ErrorCode::kChangedOnDisk,
                      "the file was changed by another program since it was read (its content differs); read "
                      "the deck again",
                      path_.string());
  return ok_status();
}

void MappedText::release_pages() const {
  if (map_size_ > 0) ::madvise(const_cast<char*>(data_), map_size_, MADV_DONTNEED);
}

}  // namespace mw::io
