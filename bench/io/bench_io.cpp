// bench_io: deck I/O throughput and load cost on generated assemblies.
//
// For each size (default 1e4, 1e5, 1e6, 1e7 shells) and format (default LS-DYNA) it generates
// an assembly (core/generate), writes it with io::export_deck, then takes the median of
// --repeat runs of: export_deck (MB/s written), read_deck (MB/s read, elements/s),
// build_topology after the read (load time = read + topology), the lossless io::write_deck of
// the deck just read (MB/s written), and the resident memory the loaded deck and its topology
// add (RSS before/after, with the model / source / topology breakdown). Prints a table and the
// issue's goals beside the numbers; --json prints one JSON object instead. Nastran is measured
// in three field forms of the same mesh: the export (large field GRID*, as meshio writes it),
// small field and free field (written by write_nastran_form below).
#include <malloc.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/io/nastran/nastran_format.h"
#include "core/topology/topology.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using mw::io::DeckFormat;

// The goals (#2, section 3), for this 2-core machine.
constexpr double kGoalReadMBps = 400;         // LS-DYNA keyword read
constexpr double kGoalLoad1e6Seconds = 0.25;  // 1e6 shells read + topology
constexpr double kGoalBytesPerElement = 250;  // resident, deck + topology
constexpr double kGoalNastranReadMBps = 400;  // issue #13: each Nastran field form

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of the whole process (all threads), seconds: on a shared machine wall time
// counts the other work too, CPU time much less so.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Resident set size now, from /proc/self/statm (pages).
std::size_t resident_bytes() {
  std::ifstream f("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

// The 1, 5 and 15 minute load averages, to judge how contended the machine was.
std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::size_t peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<std::size_t>(u.ru_maxrss) * 1024;
}

std::uintmax_t files_bytes(const std::vector<fs::path>& files) {
  std::uintmax_t b = 0;
  for (const fs::path& p : files) {
    std::error_code ec;
    const std::uintmax_t s = fs::file_size(p, ec);
    if (!ec) b += s;
  }
  return b;
}

const char* pretty(DeckFormat f) {
  switch (f) {
    case DeckFormat::kLsDyna:
      return "LS-DYNA";
    case DeckFormat::kRadioss:
      return "OpenRadioss";
    case DeckFormat::kNastran:
      return "Nastran";
    case DeckFormat::kAbaqus:
      return "Abaqus";
  }
  return "?";
}

const char* extension(DeckFormat f) {
  switch (f) {
    case DeckFormat::kLsDyna:
      return ".k";
    case DeckFormat::kRadioss:
      return "_0000.rad";
    case DeckFormat::kNastran:
      return ".bdf";
    case DeckFormat::kAbaqus:
      return ".inp";
  }
  return ".txt";
}

// Placeholders answer kUnsupported until a format's reader or writer lands.
const char* not_built_or_failed(const mw::Error& e) {
  return e.code == mw::ErrorCode::kUnsupported ? "not built" : "failed";
}

// Nastran field forms measured: the exported deck (GRID* in large field with '*'
// continuation lines and small-field shells, the layout meshio writes) and the same mesh in
// small (8-column) and free (comma) field, written here.
enum class NastranForm : std::uint8_t { kLarge, kSmall, kFree };

const char* form_name(NastranForm f) {
  switch (f) {
    case NastranForm::kLarge:
      return "large";
    case NastranForm::kSmall:
      return "small";
    case NastranForm::kFree:
      return "free";
  }
  return "?";
}

// The generated mesh as a Nastran deck in small or free field: GRID, CQUAD4/CTRIA3, PSHELL.
// Small field rounds coordinates to 8 columns (format_real's shortest text that fits).
mw::Result<std::uintmax_t> write_nastran_form(const mw::Model& model, NastranForm form, const fs::path& path) {
  namespace nas = mw::io::nastran;
  const nas::FieldFormat f = form == NastranForm::kSmall ? nas::FieldFormat::kSmall : nas::FieldFormat::kFree;
  const int width = form == NastranForm::kSmall ? 8 : 16;
  std::string out = "$ bench_io: generated assembly, " + std::string(form_name(form)) + " field\nBEGIN BULK\n";
  out.reserve(model.nodes.size() * 60 + model.shells.size() * 50);
  for (std::size_t i = 0; i < model.nodes.size(); ++i)
    out += nas::build_card("GRID",
                           {std::to_string(model.nodes.label[i]), "", nas::format_real(model.nodes.x[i], width),
                            nas::format_real(model.nodes.y[i], width), nas::format_real(model.nodes.z[i], width)},
                           f, "\n");
  for (std::size_t e = 0; e < model.shells.size(); ++e) {
    const auto& n = model.shells.nodes[e];
    const bool tria = n[3] == n[2];
    std::vector<std::string> fields = {std::to_string(model.shells.label[e]),
                                       std::to_string(model.parts[model.shells.part[e]].label)};
    for (int j = 0; j < (tria ? 3 : 4); ++j) fields.push_back(std::to_string(model.nodes.label[n[j]]));
    out += nas::build_card(tria ? "CTRIA3" : "CQUAD4", fields, f, "\n");
  }
  for (const mw::Part& p : model.parts)
    out += nas::build_card("PSHELL", {std::to_string(p.label), "1", nas::format_real(p.thickness, width)}, f, "\n");
  out += "ENDDATA\n";
  std::ofstream file(path, std::ios::binary);
  file.write(out.data(), static_cast<std::streamsize>(out.size()));
  if (!file) return mw::make_error(mw::ErrorCode::kIo, "cannot write", path.string());
  return static_cast<std::uintmax_t>(out.size());
}

struct Row {
  DeckFormat format = DeckFormat::kLsDyna;
  NastranForm form = NastranForm::kLarge;  // Nastran rows only
  std::size_t elements = 0, nodes = 0, parts = 0;
  std::uintmax_t file_bytes = 0;
  double generate_s = 0, export_s = 0, read_s = 0, topology_s = 0, load_s = 0, write_s = 0;
  double read_best_s = 0;  // the fastest read run (the Nastran goal lines print it beside the median)
  double export_mbps = 0, read_mbps = 0, write_mbps = 0;
  double export_cpu_s = 0, read_cpu_s = 0, topology_cpu_s = 0, write_cpu_s = 0;  // medians, all threads
  double mapped_per_element = 0;  // deck text left in file mappings (page cache), per shell
  double rss_per_element = 0, model_per_element = 0, source_per_element = 0, topology_per_element = 0;
  std::size_t peak_rss = 0;
  int export_runs = 0, load_runs = 0, write_runs = 0;
  bool read_ok = false, write_ok = false, topology_built = false;
  std::vector<std::string> problems;
};

struct Config {
  std::vector<std::size_t> sizes;
  std::vector<DeckFormat> formats;
  int repeat = 3;
  double budget_s = 30;  // a measurement stops repeating once its runs took this long in total
  bool json = false;
  int threads = 0;
  fs::path dir;
  bool keep = false;
};

// Another run of a measurement? At least one; at most --repeat; none once the runs so far took
// the time budget (a slow writer at 1e7 would otherwise stretch the default run to many minutes).
bool run_again(const Config& cfg, const std::vector<double>& times) {
  if (times.empty()) return true;
  double total = 0;
  for (double t : times) total += t;
  return static_cast<int>(times.size()) < cfg.repeat && total < cfg.budget_s;
}

// One size and format: generate, export, read, topology, lossless write.
Row measure(const Config& cfg, std::size_t size, DeckFormat format, NastranForm form = NastranForm::kLarge) {
  Row row;
  row.format = format;
  row.form = form;
  const std::string stem =
      std::to_string(size) + (format == DeckFormat::kNastran ? std::string("_") + form_name(form) : std::string());
  const fs::path deck_path = cfg.dir / ("assembly_" + stem + extension(format));
  const fs::path copy_path = cfg.dir / ("roundtrip_" + stem + extension(format));
  {
    const auto t0 = Clock::now();
    mw::Result<mw::generate::Generated> g =
        mw::generate::generate({.preset = mw::generate::Preset::kAssembly, .target_elements = size});
    row.generate_s = seconds_since(t0);
    if (!g) {
      row.problems.push_back("generate: " + g.error().to_string());
      return row;
    }
    row.elements = g->model.shells.size();
    row.nodes = g->model.nodes.size();
    row.parts = g->model.parts.size();
    std::vector<double> times, cpu;
    if (format == DeckFormat::kNastran && form != NastranForm::kLarge) {  // not an export: no export figures
      mw::Result<std::uintmax_t> w = write_nastran_form(g->model, form, deck_path);
      if (!w) {
        row.problems.push_back("writing the " + std::string(form_name(form)) + " field deck: " + w.error().to_string());
        return row;
      }
      row.file_bytes = *w;
    }
    while (format != DeckFormat::kNastran || form == NastranForm::kLarge ? run_again(cfg, times) : false) {
      const auto t1 = Clock::now();
      const double c1 = cpu_seconds();
      mw::Result<mw::io::WriteReport> w = mw::io::export_deck(g->model, format, deck_path);
      cpu.push_back(cpu_seconds() - c1);
      if (!w) {
        row.problems.push_back(std::string(pretty(format)) + " writer " + not_built_or_failed(w.error()) +
                               " (export_deck: " + w.error().to_string() + ")");
        return row;
      }
      times.push_back(seconds_since(t1));
      row.file_bytes = files_bytes(w->files_written);
    }
    row.export_s = median(times);
    row.export_cpu_s = median(cpu);
    row.export_runs = static_cast<int>(times.size());
    row.export_mbps = row.export_s > 0 ? static_cast<double>(row.file_bytes) / 1e6 / row.export_s : 0;
  }  // the generated model is freed before reading

  std::vector<double> read_t, topo_t, load_t, rss, read_cpu, topo_cpu;
  std::optional<mw::io::Deck> last;
  while (run_again(cfg, load_t)) {
    last.reset();
    malloc_trim(0);  // return freed memory, so the RSS delta is the new deck's own
    const std::size_t rss0 = resident_bytes();
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    mw::Result<mw::io::Deck> deck = mw::io::read_deck(deck_path, format);
    const double t_read = seconds_since(t0);
    const double c_read = cpu_seconds() - c0;
    if (!deck) {
      row.problems.push_back(std::string(pretty(format)) + " reader " + not_built_or_failed(deck.error()) +
                             " (read_deck: " + deck.error().to_string() + ")");
      return row;
    }
    const auto t1 = Clock::now();
    const double c1 = cpu_seconds();
    mw::Topology topo = mw::build_topology(deck->model);
    const double t_topo = seconds_since(t1);
    read_cpu.push_back(c_read);
    topo_cpu.push_back(cpu_seconds() - c1);
    const std::size_t rss1 = resident_bytes();
    read_t.push_back(t_read);
    topo_t.push_back(t_topo);
    load_t.push_back(t_read + t_topo);
    rss.push_back(static_cast<double>(rss1 > rss0 ? rss1 - rss0 : 0));
    const double n = static_cast<double>(std::max<std::size_t>(1, deck->model.shells.size()));
    row.model_per_element = static_cast<double>(deck->model.memory_bytes()) / n;
    row.source_per_element = static_cast<double>(deck->source.memory_bytes()) / n;
    row.mapped_per_element = static_cast<double>(deck->source.mapped_bytes()) / n;
    row.topology_per_element = static_cast<double>(topo.memory_bytes()) / n;
    row.topology_built = !topo.edge_nodes.empty() || deck->model.shells.size() == 0;
    if (deck->model.shells.size() != row.elements)
      row.problems.push_back("read back " + std::to_string(deck->model.shells.size()) + " shells, wrote " +
                             std::to_string(row.elements));
    last = std::move(*deck);
  }
  row.read_ok = true;
  row.load_runs = static_cast<int>(load_t.size());
  row.read_s = median(read_t);
  row.read_best_s = *std::min_element(read_t.begin(), read_t.end());
  row.topology_s = median(topo_t);
  row.load_s = median(load_t);
  row.read_cpu_s = median(read_cpu);
  row.topology_cpu_s = median(topo_cpu);
  row.read_mbps = static_cast<double>(row.file_bytes) / 1e6 / row.read_s;
  // The largest delta: glibc may still reuse memory freed by an earlier run.
  row.rss_per_element =
      *std::max_element(rss.begin(), rss.end()) / static_cast<double>(std::max<std::size_t>(1, row.elements));
  if (!row.topology_built)
    row.problems.push_back("topology not built (placeholder): load time and memory lack it");

  std::vector<double> write_t, write_cpu;
  std::uintmax_t written = 0;
  while (run_again(cfg, write_t)) {
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    mw::Result<mw::io::WriteReport> w = mw::io::write_deck(*last, copy_path);
    write_cpu.push_back(cpu_seconds() - c0);
    if (!w) {
      row.problems.push_back(std::string(pretty(format)) + " lossless writer " +
                             not_built_or_failed(w.error()) + " (write_deck: " + w.error().to_string() + ")");
      break;
    }
    write_t.push_back(seconds_since(t0));
    written = files_bytes(w->files_written);
  }
  if (!write_t.empty()) {
    row.write_ok = true;
    row.write_runs = static_cast<int>(write_t.size());
    row.write_s = median(write_t);
    row.write_cpu_s = median(write_cpu);
    row.write_mbps = static_cast<double>(written) / 1e6 / row.write_s;
  }
  last.reset();
  if (!cfg.keep) {
    std::error_code ec;
    fs::remove(deck_path, ec);
    fs::remove(copy_path, ec);
  }
  return row;
}

// "LS-DYNA", "Nastran large", ...: the format and, for Nastran, the field form.
std::string row_name(const Row& r) {
  std::string s = pretty(r.format);
  if (r.format == DeckFormat::kNastran) s += std::string(" ") + form_name(r.form);
  return s;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void print_table(const std::vector<Row>& rows, int repeat) {
  std::printf("%-13s %10s %10s %8s %9s %9s %9s %9s %8s %8s %8s %7s %7s %7s %7s %8s\n", "format", "elements",
              "nodes", "file MB", "gen Mel/s", "exp MB/s", "read MB/s", "read Mel/s", "load s", "topo s",
              "write MB/s", "RSS B/e", "model", "source", "topo", "peak GiB");
  for (const Row& r : rows) {
    const auto opt = [](bool ok, double v, int d) { return ok ? fixed(v, d) : std::string("-"); };
    std::printf("%-13s %10zu %10zu %8s %9s %9s %9s %9s %8s %8s %8s %7s %7s %7s %7s %8s\n", row_name(r).c_str(),
                r.elements, r.nodes, fixed(static_cast<double>(r.file_bytes) / 1e6, 1).c_str(),
                fixed(static_cast<double>(r.elements) / 1e6 / std::max(r.generate_s, 1e-9), 1).c_str(),
                opt(r.export_s > 0, r.export_mbps, 0).c_str(), opt(r.read_ok, r.read_mbps, 0).c_str(),
                opt(r.read_ok, static_cast<double>(r.elements) / 1e6 / std::max(r.read_s, 1e-9), 2).c_str(),
                opt(r.read_ok, r.load_s, 3).c_str(), opt(r.read_ok, r.topology_s, 3).c_str(),
                opt(r.write_ok, r.write_mbps, 0).c_str(), opt(r.read_ok, r.rss_per_element, 0).c_str(),
                opt(r.read_ok, r.model_per_element, 0).c_str(),
                opt(r.read_ok, r.source_per_element, 0).c_str(),
                opt(r.read_ok, r.topology_per_element, 0).c_str(),
                fixed(static_cast<double>(r.peak_rss) / (1ull << 30), 2).c_str());
    if (r.read_ok)
      std::printf(
          "    cpu s (all threads): export %.3f, read %.3f (%.0f MB per cpu-s), topology %.3f, write %.3f;"
          " text mapped %.0f B/e\n",
          r.export_cpu_s, r.read_cpu_s,
          static_cast<double>(r.file_bytes) / 1e6 / std::max(r.read_cpu_s, 1e-9), r.topology_cpu_s,
          r.write_cpu_s, r.mapped_per_element);
    for (const std::string& p : r.problems) std::printf("    ! %s\n", p.c_str());
    if (r.export_runs > 0 && std::min({r.export_runs, r.load_runs, r.write_runs}) > 0 &&
        std::min({r.export_runs, r.load_runs, r.write_runs}) < repeat)
      std::printf("    (runs: export %d, load %d, write %d: time budget reached)\n", r.export_runs,
                  r.load_runs, r.write_runs);
  }
  std::printf("\ngoals (issue #2, this 2-core machine), LS-DYNA rows:\n");
  bool any = false;
  for (const Row& r : rows) {
    if (r.format != DeckFormat::kLsDyna || !r.read_ok) continue;
    any = true;
    const auto verdict = [](bool met) { return met ? "met" : "NOT met"; };
    std::printf("  %8zu shells: read %6.0f MB/s (goal >= %.0f: %s)", r.elements, r.read_mbps, kGoalReadMBps,
                verdict(r.read_mbps >= kGoalReadMBps));
    if (r.elements >= 900'000 && r.elements <= 1'100'000)
      std::printf(", load+topology %.3f s (goal <= %.2f: %s)", r.load_s, kGoalLoad1e6Seconds,
                  verdict(r.load_s <= kGoalLoad1e6Seconds));
    std::printf(", resident %.0f B/element (goal <= %.0f: %s)\n", r.rss_per_element, kGoalBytesPerElement,
                verdict(r.rss_per_element <= kGoalBytesPerElement));
  }
  if (!any) std::printf("  (no LS-DYNA deck was written and read back: nothing to compare)\n");
  bool any_nastran = false;
  for (const Row& r : rows) {
    if (r.format != DeckFormat::kNastran || !r.read_ok) continue;
    if (!any_nastran) std::printf("goal (issue #13), Nastran rows: read >= %.0f MB/s in small, large and free field\n", kGoalNastranReadMBps);
    any_nastran = true;
    std::printf("  %-5s %8zu shells: read %6.0f MB/s median, %6.0f best of %d (%.0f MB per cpu-s): %s\n",
                form_name(r.form), r.elements, r.read_mbps,
                static_cast<double>(r.file_bytes) / 1e6 / std::max(r.read_best_s, 1e-9), r.load_runs,
                static_cast<double>(r.file_bytes) / 1e6 / std::max(r.read_cpu_s, 1e-9),
                r.read_mbps >= kGoalNastranReadMBps ? "met" : "NOT met");
  }
}

nlohmann::json to_json(const Config& cfg, const std::vector<Row>& rows) {
  nlohmann::json j;
  j["threads"] = cfg.threads;
  j["repeat"] = cfg.repeat;
  j["budget_s"] = cfg.budget_s;
  j["load_average"] = load_average();
  j["goals"] = {{"lsdyna_read_mb_per_s", kGoalReadMBps},
                {"load_1e6_seconds", kGoalLoad1e6Seconds},
                {"resident_bytes_per_element", kGoalBytesPerElement}};
  j["results"] = nlohmann::json::array();
  for (const Row& r : rows) {
    nlohmann::json o{{"format", mw::io::format_name(r.format)},
                     {"nastran_field", r.format == DeckFormat::kNastran ? form_name(r.form) : ""},
                     {"elements", r.elements},
                     {"nodes", r.nodes},
                     {"parts", r.parts},
                     {"file_bytes", r.file_bytes},
                     {"generate_s", r.generate_s},
                     {"export_s", r.export_s},
                     {"export_mb_per_s", r.export_mbps},
                     {"export_cpu_s", r.export_cpu_s},
                     {"runs", {{"export", r.export_runs}, {"load", r.load_runs}, {"write", r.write_runs}}},
                     {"peak_rss_bytes", r.peak_rss},
                     {"problems", r.problems}};
    if (r.read_ok) {
      o["read_s"] = r.read_s;
      o["read_mb_per_s"] = r.read_mbps;
      o["read_best_mb_per_s"] = static_cast<double>(r.file_bytes) / 1e6 / std::max(r.read_best_s, 1e-9);
      o["read_elements_per_s"] = static_cast<double>(r.elements) / r.read_s;
      o["topology_s"] = r.topology_s;
      o["load_s"] = r.load_s;
      o["read_cpu_s"] = r.read_cpu_s;
      o["topology_cpu_s"] = r.topology_cpu_s;
      o["mapped_bytes_per_element"] = r.mapped_per_element;
      o["rss_bytes_per_element"] = r.rss_per_element;
      o["model_bytes_per_element"] = r.model_per_element;
      o["source_bytes_per_element"] = r.source_per_element;
      o["topology_bytes_per_element"] = r.topology_per_element;
      o["topology_built"] = r.topology_built;
    }
    if (r.write_ok) {
      o["write_s"] = r.write_s;
      o["write_mb_per_s"] = r.write_mbps;
      o["write_cpu_s"] = r.write_cpu_s;
    }
    j["results"].push_back(std::move(o));
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bench_io: deck read/write throughput, load time with topology and resident bytes per element"};
  std::string sizes = "1e4,1e5,1e6,1e7", formats = "lsdyna", keep_dir;
  Config cfg;
  app.add_option("--sizes", sizes, "Comma-separated shell counts")->capture_default_str();
  app.add_option("--formats", formats, "Comma-separated: lsdyna, radioss, nastran, abaqus")
      ->capture_default_str();
  app.add_option("--repeat", cfg.repeat, "Runs per measurement (the median is reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--budget", cfg.budget_s,
                 "Seconds after which a measurement stops repeating (at least one run)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--json", cfg.json, "Print one JSON object instead of the table");
  app.add_option("--threads", cfg.threads, "TBB threads (0 = all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--keep-dir", keep_dir,
                 "Write the decks here and keep them (default: a temporary folder, removed)");
  CLI11_PARSE(app, argc, argv);

  std::stringstream ss(sizes);
  for (std::string item; std::getline(ss, item, ',');) {
    double v = 0;
    const auto [end, err] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (err != std::errc() || end != item.data() + item.size()) v = 0;
    if (!(v >= 1 && v <= static_cast<double>(mw::generate::kMaxElements))) {
      std::cerr << "bench_io: bad size '" << item << "'\n";
      return 2;
    }
    cfg.sizes.push_back(static_cast<std::size_t>(v));
  }
  std::stringstream fs_list(formats);
  for (std::string item; std::getline(fs_list, item, ',');) {
    std::optional<DeckFormat> f = mw::io::parse_format_name(item);
    if (!f) {
      std::cerr << "bench_io: unknown format '" << item << "'\n";
      return 2;
    }
    cfg.formats.push_back(*f);
  }
  std::optional<tbb::global_control> limit;
  if (cfg.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, cfg.threads);
  cfg.threads =
      static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  cfg.keep = !keep_dir.empty();
  cfg.dir = cfg.keep ? fs::path(keep_dir)
                     : fs::temp_directory_path() / ("meshwright-bench-io-" + std::to_string(getpid()));
  std::error_code ec;
  fs::create_directories(cfg.dir, ec);
  if (ec) {
    std::cerr << "bench_io: cannot create " << cfg.dir << ": " << ec.message() << "\n";
    return 2;
  }
  if (!cfg.json)
    std::printf(
        "bench_io: %d threads, median of up to %d runs (fewer once a measurement took %g s), decks in %s\n"
        "load average at start: %s (figures are inflated when other work shares the cores)\n\n",
        cfg.threads, cfg.repeat, cfg.budget_s, cfg.dir.string().c_str(), load_average().c_str());
  std::fflush(stdout);  // the header before the progress lines on stderr

  std::vector<Row> rows;
  bool failed = false;
  for (DeckFormat f : cfg.formats) {
    std::vector<NastranForm> forms = {NastranForm::kLarge};
    if (f == DeckFormat::kNastran) forms = {NastranForm::kLarge, NastranForm::kSmall, NastranForm::kFree};
    for (NastranForm form : forms) {
      for (std::size_t n : cfg.sizes) {
        if (!cfg.json)
          std::fprintf(stderr, "  %s%s%s %zu ...\n", pretty(f), f == DeckFormat::kNastran ? " " : "",
                       f == DeckFormat::kNastran ? form_name(form) : "", n);
        rows.push_back(measure(cfg, n, f, form));
        Row& r = rows.back();
        r.peak_rss = peak_resident_bytes();  // of the process so far: the largest size dominates
        if (!r.read_ok || !r.write_ok) {
          failed = true;
          if (r.file_bytes == 0 || !r.read_ok) break;  // the format does not work: skip its larger sizes
        }
      }
    }
  }
  if (!cfg.keep) fs::remove_all(cfg.dir, ec);
  if (cfg.json)
    std::cout << to_json(cfg, rows).dump(2) << "\n";
  else
    print_table(rows, cfg.repeat);
  for (const Row& r : rows)
    for (const std::string& p : r.problems)
      std::fprintf(stderr, "bench_io: %s %zu: %s\n", row_name(r).c_str(), r.elements, p.c_str());
  return failed ? 1 : 0;
}
