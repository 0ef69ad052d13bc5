// The edit journal (core/edit/journal.h) on a model of 1e6 nodes: one journaled step moving
// 1e4, 1e5 and 1e6 nodes, against a brute-force journal that writes the whole position arrays
// (x, y, z of every node) per step, both made durable with fdatasync per step, in the same run.
// Reports bytes per step, median ms per step (write + fdatasync), MB/s, the encoding alone, and
// reading (decode of every record) and replay through edit::Document (validation, history)
// against reading the snapshots back. Single-threaded (journaling is). Files go to --dir
// (default ./bench_journal_tmp, removed at the end).
//
// Usage: bench_journal [--runs N] [--dir PATH] [--json]
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/edit/document.h"
#include "core/edit/journal.h"
#include "tests/topology/mesh_builders.h"

namespace {

namespace fs = std::filesystem;
using namespace mw;

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Every `stride`-th node moved by +d (forward) or back (backward), old sides the current values.
edit::Edit move_edit(const Model& m, std::size_t count, double d, bool forward) {
  const std::size_t stride = std::max<std::size_t>(1, m.nodes.size() / count);
  edit::MoveNodes mv;
  mv.nodes.reserve(count);
  for (std::size_t k = 0, n = 0; n < count && k < m.nodes.size(); k += stride, ++n) {
    // The model holds the unmoved positions; moved ones are exactly p + d.
    const double x = m.nodes.x[k], y = m.nodes.y[k], z = m.nodes.z[k];
    mv.nodes.push_back(NodeIndex(static_cast<std::uint32_t>(k)));
    mv.old_x.push_back(forward ? x : x + d);
    mv.old_y.push_back(forward ? y : y + d);
    mv.old_z.push_back(forward ? z : z + d);
    mv.new_x.push_back(forward ? x + d : x);
    mv.new_y.push_back(forward ? y + d : y);
    mv.new_z.push_back(forward ? z + d : z);
  }
  edit::Edit e;
  e.description = "bench move";
  e.changes.emplace_back(std::move(mv));
  return e;
}

bool write_all(int fd, const void* p, std::size_t n) {
  const char* c = static_cast<const char*>(p);
  while (n) {
    const ssize_t w = ::write(fd, c, n);
    if (w <= 0) return false;
    c += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool read_all(int fd, void* p, std::size_t n) {
  char* c = static_cast<char*>(p);
  while (n) {
    const ssize_t r = ::read(fd, c, n);
    if (r <= 0) return false;
    c += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

struct Row {
  std::size_t moved = 0;
  double journal_bytes = 0, journal_ms = 0, encode_ms = 0, read_ms = 0, replay_ms = 0;
  double encode_cpu_ms = 0, read_cpu_ms = 0, replay_cpu_ms = 0;  // CPU time: steadier on a shared machine
  double brute_bytes = 0, brute_ms = 0, brute_read_ms = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  fs::path dir = "bench_journal_tmp";
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--dir") && i + 1 < argc) dir = argv[++i];
    else if (!std::strcmp(argv[i], "--json")) json = true;
    else {
      std::fprintf(stderr, "usage: bench_journal [--runs N] [--dir PATH] [--json]\n");
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  io::Deck deck;
  deck.model = test::grid_model(999, 999);  // 1e6 nodes
  // A saddle instead of the flat grid: no run of zero bytes that a virtual disk writes for free.
  for (std::size_t k = 0; k < deck.model.nodes.size(); ++k)
    deck.model.nodes.z[k] = 1e-3 * (deck.model.nodes.x[k] * deck.model.nodes.x[k] - deck.model.nodes.y[k] * deck.model.nodes.y[k]);
  deck.source.files.push_back({dir / "grid.k", "", -1, 0, "*KEYWORD\n*END\n", nullptr});
  deck.source.node_cards.resize(deck.model.nodes.size());  // the counts the fingerprint takes
  deck.source.shell_cards.resize(deck.model.shells.size());
  const Model& m = deck.model;
  const std::size_t nodes = m.nodes.size();
  const edit::DeckFingerprint fp = edit::fingerprint(deck.source);
  std::vector<Row> rows;

  for (const std::size_t moved : {std::size_t{10000}, std::size_t{100000}, std::size_t{1000000}}) {
    const int steps = moved >= 1000000 ? std::min(runs, 3) : runs;
    Row row;
    row.moved = moved;
    const edit::Edit fwd = move_edit(m, moved, 0.25, true), back = move_edit(m, moved, 0.25, false);

    std::vector<double> enc, enc_cpu;
    for (int r = 0; r < steps; ++r) {
      std::vector<std::uint8_t> buf;
      const double t0 = now_ms(), c0 = cpu_ms();
      if (!edit::encode_edit(fwd, buf).ok()) return 1;
      enc.push_back(now_ms() - t0);
      enc_cpu.push_back(cpu_ms() - c0);
    }
    row.encode_ms = median(enc);
    row.encode_cpu_ms = median(enc_cpu);

    // The journal: alternate forward and back, so that replay validates every step.
    const fs::path jpath = dir / "grid.k.mwjournal";
    Result<edit::Journal> j = edit::Journal::create(jpath, fp);
    if (!j) {
      std::fprintf(stderr, "%s\n", j.error().to_string().c_str());
      return 1;
    }
    std::vector<double> app;
    const std::uint64_t before = j->file_bytes();
    for (int r = 0; r < steps; ++r) {
      const double t0 = now_ms();
      if (Status s = j->append(edit::RecordKind::kApply, r % 2 ? back : fwd); !s) {
        std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
        return 1;
      }
      app.push_back(now_ms() - t0);
    }
    row.journal_ms = median(app);
    row.journal_bytes = static_cast<double>(j->file_bytes() - before) / steps;

    const double r0 = now_ms(), rc0 = cpu_ms();
    Result<edit::Recovered> rec = edit::read_journal(jpath, fp);
    if (!rec || rec->committed() != static_cast<std::uint64_t>(steps)) {
      std::fprintf(stderr, "reading back: %s\n", rec ? "record count differs" : rec.error().to_string().c_str());
      return 1;
    }
    row.read_ms = (now_ms() - r0) / steps;
    row.read_cpu_ms = (cpu_ms() - rc0) / steps;
    edit::Document doc(deck, {.keep_original_surface = false});
    const double p0 = now_ms(), pc0 = cpu_ms();
    Result<edit::JournalSummary> rs = edit::replay(doc, jpath, fp);
    if (!rs) {
      std::fprintf(stderr, "%s\n", rs.error().to_string().c_str());
      return 1;
    }
    row.replay_ms = (now_ms() - p0) / steps;
    row.replay_cpu_ms = (cpu_ms() - pc0) / steps;

    // Brute force: the whole position arrays per step (the state after the step: moved nodes
    // moved, so the bytes are as varied as the journal's).
    Model state = m;
    for (const NodeIndex n : std::get<edit::MoveNodes>(fwd.changes[0]).nodes) {
      state.nodes.x[n.value] += 0.25;
      state.nodes.y[n.value] += 0.25;
      state.nodes.z[n.value] += 0.25;
    }
    const fs::path bpath = dir / "snapshots.bin";
    const int fd = ::open(bpath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      std::perror("snapshots");
      return 1;
    }
    std::vector<double> bw;
    for (int r = 0; r < steps; ++r) {
      const double t0 = now_ms();
      if (!write_all(fd, state.nodes.x.data(), nodes * 8) || !write_all(fd, state.nodes.y.data(), nodes * 8) ||
          !write_all(fd, state.nodes.z.data(), nodes * 8) || ::fdatasync(fd) != 0)
        return 1;
      bw.push_back(now_ms() - t0);
    }
    ::close(fd);
    row.brute_ms = median(bw);
    row.brute_bytes = static_cast<double>(nodes) * 24;
    std::vector<double> x(nodes), y(nodes), z(nodes);
    const int rfd = ::open(bpath.c_str(), O_RDONLY | O_CLOEXEC);
    const double b0 = now_ms();
    for (int r = 0; r < steps; ++r)
      if (!read_all(rfd, x.data(), nodes * 8) || !read_all(rfd, y.data(), nodes * 8) || !read_all(rfd, z.data(), nodes * 8))
        return 1;
    row.brute_read_ms = (now_ms() - b0) / steps;
    ::close(rfd);
    fs::remove(bpath, ec);
    fs::remove(jpath, ec);
    rows.push_back(row);
  }
  fs::remove_all(dir, ec);

  if (json) {
    std::printf("{\"model_nodes\": %zu, \"threads\": 1, \"rows\": [", nodes);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row& r = rows[k];
      std::printf("%s{\"moved\": %zu, \"journal_bytes_per_step\": %.0f, \"journal_ms_per_step\": %.3f, "
                  "\"encode_ms\": %.3f, \"encode_cpu_ms\": %.3f, \"read_ms_per_step\": %.3f, \"read_cpu_ms_per_step\": %.3f, "
                  "\"replay_ms_per_step\": %.3f, \"replay_cpu_ms_per_step\": %.3f, "
                  "\"brute_bytes_per_step\": %.0f, \"brute_ms_per_step\": %.3f, \"brute_read_ms_per_step\": %.3f}",
                  k ? ", " : "", r.moved, r.journal_bytes, r.journal_ms, r.encode_ms, r.encode_cpu_ms, r.read_ms,
                  r.read_cpu_ms, r.replay_ms, r.replay_cpu_ms,
                  r.brute_bytes, r.brute_ms, r.brute_read_ms);
    }
    std::printf("]}\n");
    return 0;
  }
  std::printf("model: %zu nodes; threads: 1 (journaling is single-threaded); median of %d steps (3 at 1e6)\n", nodes, runs);
  std::printf("(wall ms / CPU ms; read and replay per step from the page cache)\n");
  std::printf("%9s | %10s %6s %8s %6s %13s %15s %15s | %10s %8s %6s %8s\n", "moved", "journal B", "B/node",
              "ms/step", "MB/s", "encode", "read", "replay", "brute B", "ms/step", "MB/s", "read ms");
  for (const Row& r : rows) {
    std::printf("%9zu | %10.0f %6.1f %8.2f %6.0f %6.2f/%6.2f %7.2f/%7.2f %7.2f/%7.2f | %10.0f %8.2f %6.0f %8.2f\n",
                r.moved, r.journal_bytes, r.journal_bytes / static_cast<double>(r.moved), r.journal_ms,
                r.journal_bytes / 1e3 / std::max(r.journal_ms, 1e-6), r.encode_ms, r.encode_cpu_ms, r.read_ms,
                r.read_cpu_ms, r.replay_ms, r.replay_cpu_ms, r.brute_bytes, r.brute_ms,
                r.brute_bytes / 1e3 / std::max(r.brute_ms, 1e-6), r.brute_read_ms);
  }
  return 0;
}
