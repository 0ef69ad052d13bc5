// bench_export: the fresh-deck export (io::export_deck, what every cross-format convert does)
// on one generated assembly, per format, with the thread count and the load average:
// - fmt: <format>::export_text into a stream that drops the text: the formatting alone;
// - deck: the whole export_deck to a new file (text streamed to the staged file, synced,
//   named), and where its wall time went (ExportTimings): serial preparation up to the first
//   bytes written, the formatting, the serial write of those bytes (the pipeline's in-order
//   stage), the longest pause between two pieces, the sync after the last piece, the rename;
// - replace: export_deck over the deck of the run before: the rename then drops a 100 MB file
//   too, which costs as much as a quarter of the export on an ext4 mounted with "discard";
// - floors on this machine: the same bytes through the same OutputBatch (write, sync, rename:
//   no formatting), and the same numbers (node labels and x, y, z shortest, shell labels)
//   through std::to_chars on the same threads, with no card layout and no output.
// "ready" estimates deck MB/s on an idle machine: the wall less the main thread's wait on the
// run queue (/proc/thread-self/schedstat). Medians (and best) of --repeat runs; MB/s are 10^6 bytes per wall second; CPU seconds are
// all threads'. --keep-dir keeps each format's deck, so two builds' outputs can be compared
// with cmp.
#include <malloc.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/io/export_format.h"
#include "core/io/format_api.h"
#include "core/io/output_files.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using mw::io::DeckFormat;

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Seconds this thread has waited on the run queue (runnable, not running), from the kernel's
// schedstat; 0 where it cannot be read.
double runqueue_wait_seconds() {
  std::FILE* f = std::fopen("/proc/thread-self/schedstat", "r");
  if (f == nullptr) return 0;
  unsigned long long run = 0, wait = 0;
  const int got = std::fscanf(f, "%llu %llu", &run, &wait);
  std::fclose(f);
  return got == 2 ? static_cast<double>(wait) * 1e-9 : 0;
}

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
double best(const std::vector<double>& v) { return v.empty() ? 0 : *std::min_element(v.begin(), v.end()); }

struct Runs {
  std::vector<double> wall, cpu;
  void add(double w, double c) {
    wall.push_back(w);
    cpu.push_back(c);
  }
};

// Text handed on is counted and dropped: export_text's formatting with nothing after it.
class DropStream final : public mw::io::TextStream {
 public:
  void write(std::string& text) override {
    bytes += text.size();
    text.clear();
  }
  bool failed() const override { return false; }
  std::size_t bytes = 0;
};

mw::Result<std::string> text_of(const mw::Model& m, DeckFormat f, mw::io::WriteReport& r, mw::io::TextStream* s) {
  const mw::io::ExportOptions o;
  switch (f) {
    case DeckFormat::kLsDyna: return mw::io::lsdyna::export_text(m, o, r, s);
    case DeckFormat::kRadioss: return mw::io::radioss::export_text(m, o, r, s);
    case DeckFormat::kNastran: return mw::io::nastran::export_text(m, o, r, s);
    case DeckFormat::kAbaqus: return mw::io::abaqus::export_text(m, o, r, s);
  }
  return mw::make_error(mw::ErrorCode::kInternal, "unknown format");
}

const char* name_of(DeckFormat f) {
  switch (f) {
    case DeckFormat::kLsDyna: return "lsdyna";
    case DeckFormat::kRadioss: return "radioss";
    case DeckFormat::kNastran: return "nastran";
    case DeckFormat::kAbaqus: return "abaqus";
  }
  return "?";
}

const char* extension_of(DeckFormat f) {
  switch (f) {
    case DeckFormat::kLsDyna: return ".k";
    case DeckFormat::kRadioss: return "_0000.rad";
    case DeckFormat::kNastran: return ".bdf";
    case DeckFormat::kAbaqus: return ".inp";
  }
  return "";
}

// The numbers every format writes, through std::to_chars alone: node labels and shortest
// x, y, z, shell labels and their corner node labels, in blocks on the TBB threads, each block
// into a reused thread-local buffer. Returns the bytes made (to keep the work).
std::size_t to_chars_floor(const mw::Model& m) {
  const mw::Nodes& nd = m.nodes;
  const mw::Shells& sh = m.shells;
  std::vector<std::size_t> made((nd.size() + sh.size()) / mw::io::kExportItemsPerBlock + 2, 0);
  const std::size_t node_blocks = (nd.size() + mw::io::kExportItemsPerBlock - 1) / mw::io::kExportItemsPerBlock;
  const std::size_t shell_blocks = (sh.size() + mw::io::kExportItemsPerBlock - 1) / mw::io::kExportItemsPerBlock;
  tbb::parallel_for(std::size_t{0}, node_blocks + shell_blocks, [&](std::size_t b) {
    thread_local std::vector<char> buf(mw::io::kExportItemsPerBlock * 128);
    char* p = buf.data();
    if (b < node_blocks) {
      const std::size_t i0 = b * mw::io::kExportItemsPerBlock, i1 = std::min(nd.size(), i0 + mw::io::kExportItemsPerBlock);
      for (std::size_t i = i0; i < i1; ++i) {
        p = std::to_chars(p, p + 24, nd.label[i]).ptr;
        p = std::to_chars(p, p + 32, nd.x[i]).ptr;
        p = std::to_chars(p, p + 32, nd.y[i]).ptr;
        p = std::to_chars(p, p + 32, nd.z[i]).ptr;
      }
    } else {
      const std::size_t e0 = (b - node_blocks) * mw::io::kExportItemsPerBlock;
      const std::size_t e1 = std::min(sh.size(), e0 + mw::io::kExportItemsPerBlock);
      for (std::size_t e = e0; e < e1; ++e) {
        p = std::to_chars(p, p + 24, sh.label[e]).ptr;
        for (std::uint32_t n : sh.nodes[e]) p = std::to_chars(p, p + 24, nd.label[n]).ptr;
      }
    }
    made[b] = static_cast<std::size_t>(p - buf.data());
  });
  std::size_t total = 0;
  for (std::size_t v : made) total += v;
  return total;
}

void usage() {
  std::fprintf(stderr,
               "usage: bench_export [--size N] [--formats lsdyna,radioss,nastran,abaqus] [--repeat R]\n"
               "                    [--threads T] [--keep-dir DIR]\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t size = 1000000;
  int repeat = 5, threads = 0;
  std::string formats_arg = "lsdyna,radioss,nastran,abaqus", keep_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--size") size = static_cast<std::size_t>(std::stod(value()));
    else if (a == "--formats") formats_arg = value();
    else if (a == "--repeat") repeat = std::max(1, std::stoi(value()));
    else if (a == "--threads") threads = std::stoi(value());
    else if (a == "--keep-dir") keep_dir = value();
    else {
      usage();
      return 2;
    }
  }
  std::vector<DeckFormat> formats;
  for (std::size_t pos = 0; pos <= formats_arg.size();) {
    const std::size_t c = std::min(formats_arg.find(',', pos), formats_arg.size());
    const std::string f = formats_arg.substr(pos, c - pos);
    pos = c + 1;
    if (f == "lsdyna") formats.push_back(DeckFormat::kLsDyna);
    else if (f == "radioss") formats.push_back(DeckFormat::kRadioss);
    else if (f == "nastran") formats.push_back(DeckFormat::kNastran);
    else if (f == "abaqus") formats.push_back(DeckFormat::kAbaqus);
    else if (!f.empty()) {
      std::fprintf(stderr, "unknown format '%s'\n", f.c_str());
      return 2;
    }
  }
  const int n_threads = threads > 0 ? threads : tbb::info::default_concurrency();
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(n_threads));
  mw::Result<mw::generate::Generated> g =
      mw::generate::generate({.preset = mw::generate::Preset::kAssembly, .target_elements = size});
  if (!g) {
    std::fprintf(stderr, "generate: %s\n", g.error().to_string().c_str());
    return 1;
  }
  const mw::Model& model = g->model;
  const fs::path dir = keep_dir.empty() ? fs::temp_directory_path() / ("meshwright-bench-export-" + std::to_string(::getpid()))
                                        : fs::path(keep_dir);
  fs::create_directories(dir);
  double load[3] = {};
  if (getloadavg(load, 3) < 0) load[0] = load[1] = load[2] = -1;
  std::printf("bench_export: %zu nodes, %zu shells, %d threads, median (best) of %d runs, load %.2f %.2f %.2f\n",
              model.nodes.size(), model.shells.size(), n_threads, repeat, load[0], load[1], load[2]);
  std::printf("%-8s %6s | %9s %6s | %14s %6s %6s | %6s %6s %6s %6s %6s %6s | %8s %8s\n", "format", "MB", "fmt MB/s",
              "cpu s", "deck MB/s", "ready", "cpu s", "prep", "text", "write", "gap", "sync", "rename", "replace",
              "floor w");
  for (DeckFormat f : formats) {
    Runs fmt, deck, replace, floor_write;
    std::vector<double> ready;  // deck wall less the main thread's run-queue wait
    std::vector<double> prep, text, write, gap, sync, rename;
    std::size_t bytes = 0;
    for (int r = 0; r < repeat; ++r) {
      mw::io::WriteReport report;
      DropStream drop;
      malloc_trim(0);
      const auto t0 = Clock::now();
      const double c0 = cpu_seconds();
      mw::Result<std::string> t = text_of(model, f, report, &drop);
      fmt.add(since(t0), cpu_seconds() - c0);
      if (!t) {
        std::fprintf(stderr, "%s export_text: %s\n", name_of(f), t.error().to_string().c_str());
        return 1;
      }
      bytes = drop.bytes + t->size();
    }
    const fs::path path = dir / (std::string("export_") + name_of(f) + extension_of(f));
    for (int r = 0; r < repeat; ++r) {
      mw::io::ExportTimings tm;
      mw::io::ExportOptions options;
      options.timings = &tm;
      fs::remove(path);  // a new file: replacing one is timed apart, below
      malloc_trim(0);
      const auto t0 = Clock::now();
      const double c0 = cpu_seconds(), q0 = runqueue_wait_seconds();
      mw::Result<mw::io::WriteReport> w = mw::io::export_deck(model, f, path, options);
      deck.add(since(t0), cpu_seconds() - c0);
      ready.push_back(deck.wall.back() - (runqueue_wait_seconds() - q0));
      if (!w) {
        std::fprintf(stderr, "%s export_deck: %s\n", name_of(f), w.error().to_string().c_str());
        return 1;
      }
      prep.push_back(tm.first_text);
      text.push_back(tm.last_text - tm.first_text);
      write.push_back(tm.in_write);
      gap.push_back(tm.longest_gap);
      sync.push_back(tm.synced - tm.last_text);
      rename.push_back(tm.committed - tm.synced);
    }
    for (int r = 0; r < repeat; ++r) {
      // Over the deck of the run before: the rename then also drops the old file (its cached
      // pages and blocks, and with ext4's "discard" the trim waits in the directory's sync).
      malloc_trim(0);
      const auto t0 = Clock::now();
      const double c0 = cpu_seconds();
      mw::Result<mw::io::WriteReport> w = mw::io::export_deck(model, f, path);
      replace.add(since(t0), cpu_seconds() - c0);
      if (!w) return 1;
    }
    {
      // The floor of the write: the same bytes, already made, through the same OutputBatch.
      mw::io::WriteReport report;
      mw::Result<std::string> whole = text_of(model, f, report, nullptr);
      if (!whole) return 1;
      const fs::path floor_path = dir / (std::string("floor_") + name_of(f) + extension_of(f));
      for (int r = 0; r < repeat; ++r) {
        fs::remove(floor_path);
        const auto t0 = Clock::now();
        const double c0 = cpu_seconds();
        if (mw::Status s = mw::io::write_output_file(floor_path, *whole); !s) {
          std::fprintf(stderr, "floor write: %s\n", s.error().to_string().c_str());
          return 1;
        }
        floor_write.add(since(t0), cpu_seconds() - c0);
      }
      fs::remove(floor_path);
    }
    const double mb = static_cast<double>(bytes) / 1e6;
    std::printf("%-8s %6.1f | %9.0f %6.3f | %6.0f (%5.0f) %6.0f %6.3f | %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f | %8.0f %8.0f\n",
                name_of(f), mb, mb / median(fmt.wall), median(fmt.cpu), mb / median(deck.wall), mb / best(deck.wall),
                mb / median(ready), median(deck.cpu), median(prep), median(text), median(write), median(gap), median(sync), median(rename),
                mb / median(replace.wall), mb / median(floor_write.wall));
    std::fflush(stdout);
  }
  {
    Runs floor_chars;
    std::size_t made = 0;
    for (int r = 0; r < repeat; ++r) {
      const auto t0 = Clock::now();
      const double c0 = cpu_seconds();
      made = to_chars_floor(model);
      floor_chars.add(since(t0), cpu_seconds() - c0);
    }
    std::printf("to_chars floor: the same numbers (node labels, x, y, z shortest; shell and corner labels) in %.3f s "
                "(cpu %.3f s, %.1f MB of digits, no layout, no output), %d threads\n",
                median(floor_chars.wall), median(floor_chars.cpu), static_cast<double>(made) / 1e6, n_threads);
  }
  if (getloadavg(load, 3) < 0) load[0] = load[1] = load[2] = -1;
  std::printf("(MB/s: 10^6 bytes per wall second, median (best); fmt: export_text into a stream that drops the text;\n"
              " deck: export_deck with the synced file, its phases in seconds (medians): prep = serial work up to the\n"
              " first bytes written, text = first to last bytes handed on, write = time inside those writes, gap =\n"
              " longest pause between two, sync = fsync after the last, rename = commit; ready: deck MB/s of the\n"
              " wall less the main thread's run-queue wait (an estimate for an idle machine when other work shares\n"
              " the cores; the other TBB thread's waits stay in); deck writes a new file,\n"
              " replace: export_deck over the deck of the run before (median MB/s); floor w: the same bytes written\n"
              " to a new file through the same OutputBatch; load at the end %.2f %.2f %.2f)\n",
              load[0], load[1], load[2]);
  if (keep_dir.empty()) fs::remove_all(dir);
  else std::printf("decks kept in %s\n", dir.string().c_str());
  return 0;
}
