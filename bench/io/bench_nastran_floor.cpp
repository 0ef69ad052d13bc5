// bench_nastran_floor: what reading a Nastran deck can cost at best on this machine, to judge
// the reader's MB/s against (issue 13: >= 400 MB/s in small, large and free field). On each
// deck given it times, best of --runs:
//
//   read to string   the file into a std::string the way io::read_deck takes a Nastran deck
//                    (resize, then read(2)): fresh pages and one copy, on one thread
//   lines            count the lines of the text in memory (SSE2 byte count), --threads
//   lines+numbers    split every line into its fields (comma: free field; else 8 columns,
//                    16 after a name ending in '*' or a '*' continuation) and parse each as an
//                    integer or a double with std::from_chars; blocks cut at line ends, --threads
//
// and the sum "read to string + lines+numbers": the reader's floor while it takes the deck as
// a std::string (no cards, no checks, no model); and "mapped+numbers": the file mapped
// (mmap, as the LS-DYNA reader takes its deck) and its fields parsed from the mapping, page
// faults included: the floor of a reader that maps the deck. Prints MB/s (10^6 bytes per
// second).
//
// usage: bench_nastran_floor [--threads 2] [--runs 5] DECK...
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_reduce.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/byte_scan.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool read_file(const char* path, std::string& out) {
  const int fd = open(path, O_RDONLY);
  if (fd < 0) return false;
  const off_t size = lseek(fd, 0, SEEK_END);
  lseek(fd, 0, SEEK_SET);
  out = std::string();
  out.resize(static_cast<std::size_t>(size));
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t r = read(fd, out.data() + got, out.size() - got);
    if (r <= 0) break;
    got += static_cast<std::size_t>(r);
  }
  close(fd);
  return got == out.size();
}

// A field's value folded into a checksum, so the compiler keeps the parse.
double parse_field(std::string_view f) {
  std::size_t b = 0, e = f.size();
  while (b < e && f[b] == ' ') ++b;
  while (e > b && f[e - 1] == ' ') --e;
  if (b == e) return 0;
  const char* p = f.data() + b;
  const char* end = f.data() + e;
  long long i = 0;
  auto ri = std::from_chars(p, end, i);
  if (ri.ec == std::errc() && ri.ptr == end) return static_cast<double>(i);
  double d = 0;
  std::from_chars(p, end, d);
  return d;
}

double parse_line(std::string_view line) {
  double sum = 0;
  if (line.find(',') != std::string_view::npos) {
    std::size_t s = line.find(',') + 1;
    while (s <= line.size()) {
      std::size_t c = line.find(',', s);
      if (c == std::string_view::npos) c = line.size();
      sum += parse_field(line.substr(s, c - s));
      s = c + 1;
    }
    return sum;
  }
  const bool large = line.substr(0, std::min<std::size_t>(8, line.size())).find('*') != std::string_view::npos;
  const std::size_t w = large ? 16 : 8;
  for (std::size_t c = 8; c < line.size() && c < 72; c += w) sum += parse_field(line.substr(c, w));
  return sum;
}

// [begin, end) of the text cut into about n blocks at line ends.
std::vector<std::size_t> cuts(std::string_view text, std::size_t n) {
  std::vector<std::size_t> c{0};
  for (std::size_t k = 1; k < n; ++k) {
    const std::size_t p = text.find('\n', text.size() / n * k);
    if (p == std::string_view::npos) break;
    if (p + 1 > c.back()) c.push_back(p + 1);
  }
  c.push_back(text.size());
  return c;
}

// The file mapped read-only, or an empty view; unmap with munmap(data, size).
std::string_view map_file(const char* path) {
  const int fd = open(path, O_RDONLY);
  if (fd < 0) return {};
  struct stat st {};
  if (fstat(fd, &st) != 0 || st.st_size <= 0) {
    close(fd);
    return {};
  }
  void* p = mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
  close(fd);
  if (p == MAP_FAILED) return {};
  return {static_cast<const char*>(p), static_cast<std::size_t>(st.st_size)};
}

template <class F>
double over_blocks(std::string_view text, F&& f) {
  const std::vector<std::size_t> c = cuts(text, 256);
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, c.size() - 1, 1), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double acc) {
        for (std::size_t b = r.begin(); b < r.end(); ++b) acc += f(text.substr(c[b], c[b + 1] - c[b]));
        return acc;
      },
      [](double a, double b) { return a + b; });
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, runs = 5;
  std::vector<const char*> decks;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else {
      decks.push_back(argv[i]);
    }
  }
  if (decks.empty() || threads < 1) {
    std::fprintf(stderr, "usage: bench_nastran_floor [--threads 2] [--runs 5] DECK...\n");
    return 2;
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  std::printf("bench_nastran_floor: %d threads, best of %d runs, MB/s\n", threads, runs);
  std::printf("%-40s %9s %15s %9s %14s %16s %15s\n", "deck", "MB", "read to string", "lines", "lines+numbers",
              "string+numbers", "mapped+numbers");
  for (const char* path : decks) {
    std::string text;
    double t_read = 1e30, t_lines = 1e30, t_numbers = 1e30, t_mapped = 1e30, check = 0;
    const auto parse_lines = [](std::string_view b) {
      double sum = 0;
      for (const char* p = b.data(); p < b.data() + b.size();) {
        const char* nl = mw::find_byte(p, b.data() + b.size(), '\n');
        sum += parse_line(std::string_view(p, static_cast<std::size_t>(nl - p)));
        p = nl + 1;
      }
      return sum;
    };
    for (int r = 0; r < runs; ++r) {
      const auto t0 = Clock::now();
      if (!read_file(path, text)) {
        std::fprintf(stderr, "bench_nastran_floor: cannot read %s\n", path);
        return 2;
      }
      t_read = std::min(t_read, seconds_since(t0));
      const auto t1 = Clock::now();
      check += over_blocks(text, [](std::string_view b) {
        return static_cast<double>(mw::count_byte(b.data(), b.data() + b.size(), '\n'));
      });
      t_lines = std::min(t_lines, seconds_since(t1));
      const auto t2 = Clock::now();
      check += over_blocks(text, parse_lines);
      t_numbers = std::min(t_numbers, seconds_since(t2));
      // Mapped afresh each run (the page cache holds the file; the faults are the cost).
      const auto t3 = Clock::now();
      const std::string_view mapped = map_file(path);
      if (mapped.empty()) {
        std::fprintf(stderr, "bench_nastran_floor: cannot map %s\n", path);
        return 2;
      }
      check += over_blocks(mapped, parse_lines);
      munmap(const_cast<char*>(mapped.data()), mapped.size());
      t_mapped = std::min(t_mapped, seconds_since(t3));
    }
    const double mb = static_cast<double>(text.size()) / 1e6;
    std::printf("%-40s %9.1f %15.0f %9.0f %14.0f %16.0f %15.0f\n", path, mb, mb / t_read, mb / t_lines,
                mb / t_numbers, mb / (t_read + t_numbers), mb / t_mapped);
    if (check == 42.4242) std::printf(" ");  // keeps `check` alive
  }
  return 0;
}
