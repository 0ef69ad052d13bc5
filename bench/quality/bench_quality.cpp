// bench_quality: every geometric metric together on generated quad meshes of 1e4, 1e5 and 1e6
// shells (a wavy, noisy grid made here so the benchmark does not depend on the generator), the
// full criteria evaluation, and the incremental update after a drag of 10,000 nodes. Prints the
// median of several runs and shells per second; --json for machines; --write-vtk FILE writes the
// 1e6 mesh for bench/quality/vtk_mesh_quality.py (VTK's vtkMeshQuality on the same shells).
//
// usage: bench_quality [--threads N] [--runs N] [--sizes 1e4,1e5,1e6] [--json] [--write-vtk FILE]
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <time.h>

#include <tbb/global_control.h>

#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/quality/metrics.h"
#include "core/topology/topology.h"

using namespace mw;

namespace {

struct Grid {
  Model model;
  int nx = 0, ny = 0;  // cells
};

// nx x ny quads of 5 mm on a wavy surface (amplitude 20 mm), nodes jittered by 0.6 mm.
Grid make_grid(int nx, int ny) {
  Grid g;
  g.nx = nx;
  g.ny = ny;
  Model& m = g.model;
  m.parts.push_back(Part{1, "grid", 1.0, kNoLabel, kNoLabel});
  m.nodes.reserve(static_cast<std::size_t>(nx + 1) * (ny + 1));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> jitter(-0.6, 0.6);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = 5.0 * i + jitter(rng), y = 5.0 * j + jitter(rng);
      m.nodes.add(static_cast<Label>(m.nodes.size() + 1), x, y, 20.0 * std::sin(x / 80.0) * std::cos(y / 110.0) + 0.3 * jitter(rng));
    }
  m.shells.reserve(static_cast<std::size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (nx + 1) + i);
      const auto w = static_cast<std::uint32_t>(nx + 1);
      m.shells.add(static_cast<Label>(m.shells.size() + 1), 0, {a, a + 1, a + 1 + w, a + w}, ShellType::kQuad4);
    }
  return g;
}

// Node -> shells of the grid: core/topology's when its builder is in the branch, else built here.
Topology node_shell_topology(const Grid& g) {
  Topology t = build_topology(g.model);
  if (t.node_shells.rows() == g.model.nodes.size()) return t;
  const std::size_t nodes = g.model.nodes.size();
  std::vector<std::uint32_t> count(nodes + 1, 0);
  for (const auto& n : g.model.shells.nodes)
    for (int k = 0; k < 4; ++k) ++count[n[k] + 1];
  for (std::size_t i = 0; i < nodes; ++i) count[i + 1] += count[i];
  t.node_shells.begin = count;
  t.node_shells.items.resize(count.back());
  std::vector<std::uint32_t> next(count.begin(), count.end() - 1);
  for (std::uint32_t s = 0; s < g.model.shells.size(); ++s)
    for (int k = 0; k < 4; ++k) t.node_shells.items[next[g.model.shells.nodes[s][k]]++] = s;
  return t;
}

double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Wall-clock milliseconds of each run, sorted; `cpu` gets the median CPU time of all threads
// (on a shared machine the wall clock also counts the time other processes held the cores).
template <class F>
std::vector<double> time_runs(int runs, F f, double* cpu = nullptr) {
  std::vector<double> ms, cpu_ms;
  for (int r = 0; r < runs; ++r) {
    const double c0 = process_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu_ms.push_back(process_cpu_ms() - c0);
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu_ms.begin(), cpu_ms.end());
  if (cpu) *cpu = cpu_ms[cpu_ms.size() / 2];
  return ms;
}

double load_average() {
  double load = 0.0;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0.0;
    std::fclose(f);
  }
  return load;
}

double median(const std::vector<double>& v) { return v[v.size() / 2]; }

void write_u32_be(std::ofstream& out, std::uint32_t v) {
  const std::uint32_t be = std::endian::native == std::endian::little ? __builtin_bswap32(v) : v;
  out.write(reinterpret_cast<const char*>(&be), 4);
}

// Legacy VTK, binary (big-endian): what vtkUnstructuredGridReader reads fastest.
bool write_vtk(const Model& m, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  out << "# vtk DataFile Version 3.0\nmeshwright bench grid\nBINARY\nDATASET UNSTRUCTURED_GRID\n";
  out << "POINTS " << m.nodes.size() << " double\n";
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    for (double v : {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}) {
      const std::uint64_t bits = std::bit_cast<std::uint64_t>(v);
      const std::uint64_t be = std::endian::native == std::endian::little ? __builtin_bswap64(bits) : bits;
      out.write(reinterpret_cast<const char*>(&be), 8);
    }
  out << "\nCELLS " << m.shells.size() << ' ' << 5 * m.shells.size() << '\n';
  for (const auto& n : m.shells.nodes) {
    write_u32_be(out, 4);
    for (int k = 0; k < 4; ++k) write_u32_be(out, n[k]);
  }
  out << "\nCELL_TYPES " << m.shells.size() << '\n';
  for (std::size_t s = 0; s < m.shells.size(); ++s) write_u32_be(out, 9);  // VTK_QUAD
  out << '\n';
  return static_cast<bool>(out);
}

std::vector<std::size_t> parse_sizes(const std::string& text) {
  std::vector<std::size_t> sizes;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    sizes.push_back(static_cast<std::size_t>(std::atof(text.substr(pos, end - pos).c_str())));
    pos = end + 1;
  }
  return sizes;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, runs = 0;
  bool json = false;
  std::string vtk_path;
  std::vector<std::size_t> sizes = {10000, 100000, 1000000};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") json = true;
    else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (a == "--runs" && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (a == "--sizes" && i + 1 < argc) sizes = parse_sizes(argv[++i]);
    else if (a == "--write-vtk" && i + 1 < argc) vtk_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: bench_quality [--threads N] [--runs N] [--sizes 1e4,1e5,1e6] [--json] [--write-vtk FILE]\n");
      return 2;
    }
  }
  std::string out = json ? "{\n  \"threads\": " + std::to_string(threads) + ",\n  \"sizes\": [\n" : "";
  char line[1024];
  if (!json) std::printf("bench_quality: all %d geometric metrics per shell, %d TBB threads (median of runs)\n",
                         quality::kGeometricMetricCount, threads);
  for (std::size_t si = 0; si < sizes.size(); ++si) {
    const std::size_t n = sizes[si];
    // Cells as square as the count allows: 1e4 = 100 x 100, 1e5 = 250 x 400, 1e6 = 1000 x 1000.
    int nx = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
    while (n % static_cast<std::size_t>(nx) != 0) --nx;
    Grid g = make_grid(nx, static_cast<int>(n / static_cast<std::size_t>(nx)));
    if (!vtk_path.empty() && si + 1 == sizes.size()) {
      if (!write_vtk(g.model, vtk_path)) {
        std::fprintf(stderr, "bench_quality: cannot write %s\n", vtk_path.c_str());
        return 1;
      }
      if (!json) std::printf("wrote %s (%zu shells) for bench/quality/vtk_mesh_quality.py\n", vtk_path.c_str(), n);
    }
    const quality::ShellGeometry geometry = quality::shell_geometry(g.model);
    quality::MetricArrays metrics;  // double results
    metrics.resize(n);
    quality::FloatMetricArrays stored;  // float results: what QualityEvaluator keeps
    stored.resize(n);
    const int r = runs > 0 ? runs : static_cast<int>(std::clamp<std::size_t>(20'000'000 / n, 11, 201));

    std::vector<double> batch, single, batch_f, single_f, scalar, full, incremental;
    double batch_cpu = 0.0, batch_f_cpu = 0.0, inc_cpu = 0.0;
    std::size_t inc_shells = 0, patch_nodes = 0;
    {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      quality::compute_metrics(geometry, {}, metrics.spans());  // warm-up: page faults, TBB threads
      batch = time_runs(r, [&] { quality::compute_metrics(geometry, {}, metrics.spans()); }, &batch_cpu);
      quality::compute_metrics(geometry, {}, stored.spans());
      batch_f = time_runs(r, [&] { quality::compute_metrics(geometry, {}, stored.spans()); }, &batch_f_cpu);
      const Topology topo = node_shell_topology(g);
      const quality::Criteria crash = quality::crash_preset();
      quality::QualityEvaluator ev;
      full = time_runs(std::max(3, r / 4), [&] { ev.evaluate(g.model, topo, crash); });
      // A drag: a square patch of 100 x 100 = 10,000 nodes in the middle moves a little.
      const int side = std::min({100, g.nx + 1, g.ny + 1});
      std::vector<std::uint32_t> patch;
      const int i0 = (g.nx + 1 - side) / 2, j0 = (g.ny + 1 - side) / 2;
      for (int j = j0; j < j0 + side; ++j)
        for (int i = i0; i < i0 + side; ++i) patch.push_back(static_cast<std::uint32_t>(j * (g.nx + 1) + i));
      patch_nodes = patch.size();
      // The moves are drawn before the timing (drawing 10,000 random numbers took a tenth of the
      // update's time); applying them is timed, as the editor's drag applies its moves.
      const int inc_runs = std::max(21, r);
      std::mt19937 rng(7);
      std::uniform_real_distribution<double> step(-0.05, 0.05);
      std::vector<double> moves(patch.size() * static_cast<std::size_t>(inc_runs));
      for (double& d : moves) d = step(rng);
      const double* move = moves.data();
      incremental = time_runs(inc_runs, [&] {
        for (std::uint32_t v : patch) g.model.nodes.z[v] += *move++;
        g.model.touch_positions();
        inc_shells = ev.update(g.model, topo, patch).shells;
      }, &inc_cpu);
    }
    {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
      single = time_runs(std::max(3, r / 2), [&] { quality::compute_metrics(geometry, {}, metrics.spans()); });
      single_f = time_runs(std::max(3, r / 2), [&] { quality::compute_metrics(geometry, {}, stored.spans()); });
    }
    if (n <= 1'000'000) scalar = time_runs(3, [&] { quality::compute_metrics_scalar(geometry, {}, metrics.spans()); });

    const double mb = median(batch), ms1 = median(single), mf = median(batch_f), mf1 = median(single_f);
    const double load = load_average();
    if (json) {
      std::snprintf(line, sizeof line,
                    "    {\"shells\": %zu, \"runs\": %d, \"metrics_ms\": %.3f, \"metrics_min_ms\": %.3f, \"metrics_cpu_ms\": %.3f,"
                    " \"shells_per_s\": %.4g, \"metrics_1_thread_ms\": %.3f, \"float_metrics_ms\": %.3f, \"float_metrics_min_ms\": %.3f,"
                    " \"float_metrics_cpu_ms\": %.3f, \"float_metrics_1_thread_ms\": %.3f, \"float_metrics_1_thread_min_ms\": %.3f,"
                    " \"metrics_1_thread_min_ms\": %.3f, \"scalar_twin_ms\": %.3f, \"evaluate_ms\": %.3f,"
                    " \"incremental_nodes\": %zu, \"incremental_shells\": %zu, \"incremental_ms\": %.4f,"
                    " \"incremental_cpu_ms\": %.4f, \"load_average\": %.2f}%s\n",
                    n, r, mb, batch.front(), batch_cpu, n / (mb * 1e-3), ms1, mf, batch_f.front(), batch_f_cpu, mf1, single_f.front(),
                    single.front(), scalar.empty() ? 0.0 : median(scalar),
                    median(full), patch_nodes, inc_shells, median(incremental), inc_cpu, load, si + 1 < sizes.size() ? "," : "");
      out += line;
    } else {
      std::printf("%9zu shells: float results %.3f ms (min %.3f, cpu %.3f, %.3g shells/s), 1 thread %.3f ms (min %.3f); "
                  "double results %.3f ms (min %.3f, cpu %.3f), 1 thread %.3f ms (min %.3f); scalar twin %.1f ms; "
                  "full evaluation %.2f ms; incremental (%zu nodes, %zu shells) %.3f ms (cpu %.3f); load average %.1f\n",
                  n, mf, batch_f.front(), batch_f_cpu, n / (mf * 1e-3), mf1, single_f.front(), mb, batch.front(), batch_cpu, ms1,
                  single.front(), scalar.empty() ? 0.0 : median(scalar), median(full),
                  patch_nodes, inc_shells, median(incremental), inc_cpu, load);
    }
  }
  if (json) std::printf("%s  ]\n}\n", out.c_str());
  return 0;
}
