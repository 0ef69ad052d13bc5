// bench_export: the fresh-deck export (io::export_deck, what every cross-format convert does)
// split into its two halves, on one generated assembly: the text alone (<format>::export_text,
// in memory) and the whole export_deck (text, then the synced file). Best and median of
// --repeat runs, wall MB/s and CPU seconds of all threads (the steadier figure on a shared
// machine), and "ready MB/s": the wall time less the main thread's wait on the run queue
// (/proc/thread-self/schedstat), an estimate of the figure on an idle machine when other work
// shares the cores (the main thread starts and ends each export; waits for the disk and for
// the other TBB thread stay in). --keep-dir keeps each format's deck, so two builds' outputs
// can be compared with cmp.
#include <malloc.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/io/format_api.h"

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

struct Runs {
  std::vector<double> wall, cpu, ready;  // ready: wall less the main thread's run-queue wait
  double best_ready() const { return *std::min_element(ready.begin(), ready.end()); }
  double best_wall() const { return *std::min_element(wall.begin(), wall.end()); }
  double best_cpu() const { return *std::min_element(cpu.begin(), cpu.end()); }
  double median_wall() const {
    std::vector<double> v = wall;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
};

mw::Result<std::string> text_of(const mw::Model& m, DeckFormat f, mw::io::WriteReport& r) {
  const mw::io::ExportOptions o;
  switch (f) {
    case DeckFormat::kLsDyna: return mw::io::lsdyna::export_text(m, o, r);
    case DeckFormat::kRadioss: return mw::io::radioss::export_text(m, o, r);
    case DeckFormat::kNastran: return mw::io::nastran::export_text(m, o, r);
    case DeckFormat::kAbaqus: return mw::io::abaqus::export_text(m, o, r);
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

void usage() {
  std::fprintf(stderr,
               "usage: bench_export [--size N] [--formats lsdyna,radioss,nastran,abaqus] [--repeat R]\n"
               "                    [--threads T] [--text-only] [--keep-dir DIR]\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t size = 1000000;
  int repeat = 5, threads = 0;
  bool text_only = false;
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
    else if (a == "--text-only") text_only = true;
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
  const fs::path dir = keep_dir.empty() ? fs::temp_directory_path() / ("meshwright-bench-export-" + std::to_string(::getpid()))
                                        : fs::path(keep_dir);
  fs::create_directories(dir);
  double load[3] = {};
  if (getloadavg(load, 3) < 0) load[0] = load[1] = load[2] = -1;
  std::printf("bench_export: %zu shells, %d threads, best / median of %d runs, load %.2f %.2f %.2f\n",
              g->model.shells.size(), n_threads, repeat, load[0], load[1], load[2]);
  std::printf("%-8s %7s | %9s %9s %9s %8s | %9s %9s %9s %8s\n", "format", "MB", "text best", "text med",
              "ready", "cpu s", "deck best", "deck med", "ready", "cpu s");
  for (DeckFormat f : formats) {
    Runs text, deck;
    std::size_t bytes = 0;
    for (int r = 0; r < repeat; ++r) {
      mw::io::WriteReport report;
      malloc_trim(0);
      const auto t0 = Clock::now();
      const double c0 = cpu_seconds(), q0 = runqueue_wait_seconds();
      mw::Result<std::string> t = text_of(g->model, f, report);
      text.cpu.push_back(cpu_seconds() - c0);
      text.wall.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      text.ready.push_back(text.wall.back() - (runqueue_wait_seconds() - q0));
      if (!t) {
        std::fprintf(stderr, "%s export_text: %s\n", name_of(f), t.error().to_string().c_str());
        return 1;
      }
      bytes = t->size();
    }
    const fs::path path = dir / (std::string("export_") + name_of(f) + extension_of(f));
    for (int r = 0; r < repeat && !text_only; ++r) {
      malloc_trim(0);
      const auto t0 = Clock::now();
      const double c0 = cpu_seconds(), q0 = runqueue_wait_seconds();
      mw::Result<mw::io::WriteReport> w = mw::io::export_deck(g->model, f, path);
      deck.cpu.push_back(cpu_seconds() - c0);
      deck.wall.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      deck.ready.push_back(deck.wall.back() - (runqueue_wait_seconds() - q0));
      if (!w) {
        std::fprintf(stderr, "%s export_deck: %s\n", name_of(f), w.error().to_string().c_str());
        return 1;
      }
    }
    const double mb = static_cast<double>(bytes) / 1e6;
    std::printf("%-8s %7.1f | %9.0f %9.0f %9.0f %8.3f |", name_of(f), mb, mb / text.best_wall(), mb / text.median_wall(),
                mb / text.best_ready(), text.best_cpu());
    if (text_only)
      std::printf("\n");
    else
      std::printf(" %9.0f %9.0f %9.0f %8.3f\n", mb / deck.best_wall(), mb / deck.median_wall(), mb / deck.best_ready(),
                  deck.best_cpu());
    std::fflush(stdout);
  }
  std::printf("(MB/s wall, best and median; ready: MB/s of the best wall less the main thread's run-queue wait;\n"
              " cpu s: CPU seconds of all threads, best run; deck: export_deck with the synced file)\n");
  if (keep_dir.empty()) fs::remove_all(dir);
  else std::printf("decks kept in %s\n", dir.string().c_str());
  return 0;
}
