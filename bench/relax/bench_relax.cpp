// bench_relax: Meshwright's relaxation beside the peer smoothers (OpenMesh Jacobi-Laplace,
// CGAL tangential relaxation and angle-and-area smoothing) on the same noisy crash-style parts
// (mw::generate assemblies of rails, closing plates and pillars with tangential noise), in the
// same run: time per iteration, time to convergence, criteria failures after, mean minimum
// angle, largest distance to the original surface, largest feature-node drift.
// Also the hierarchical method against the full one on a local edit (issue #4).
//
//   bench_relax [--sizes 10000,100000,1000000] [--runs 3] [--threads N] [--noise 0.3]
//               [--tol 0.001] [--max-iter 1000] [--rest 0] [--rest-length average|directional] [--anchor F]
//               [--cap F] [--polish-cap F] [--no-guard] [--no-polish] [--deck FILE]... [--diagnose] [--peers DIR] [--no-peers] [--no-local] [--json]
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/relax/bench_metrics.h"
#include "bench/relax/exchange.h"
#include "core/features/features.h"
#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/relax/relax.h"
#include "core/relax/report.h"
#include "core/topology/topology.h"

namespace fs = std::filesystem;
using namespace mw;

namespace {

struct Options {
  std::vector<std::size_t> sizes = {10000, 100000, 1000000};
  int runs = 3;
  int threads = 0;  // 0 = all
  double noise = 0.3, tol = 1e-3;
  double rest = relax::RelaxParams{}.rest_fraction;  // --rest F: resting nodes (0 = off)
  // --rest-length average|directional, --anchor F, --cap F, --no-guard: the relaxation's
  // rest-length model and safeguards (defaults: RelaxParams's).
  relax::RelaxParams relax_params{};
  int max_iter = 1000;
  fs::path peers;
  std::vector<fs::path> decks;  // --deck FILE (repeatable): real decks, perturbed like the generated parts
  bool use_peers = true, local = true, json = false;
  bool diagnose = false;  // print where Meshwright's worst deviations and new failures are
};

struct Row {
  std::string method;
  std::size_t new_failures = 0;  // shells failing the crash preset that passed before the noise
  std::size_t elements = 0;
  double ms_per_iter = 0;  // median of the runs
  double ms_best = 0;      // fastest run (peers run once: the same)
  double seconds = 0;      // median of the runs
  int iterations = 0;
  bool converged = false;
  bench::ShapeStats shape = {};
  bench::Deviation dev = {};
  std::uint64_t prevented = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

std::vector<double> positions(const Model& m) {
  std::vector<double> p(3 * m.nodes.size());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    p[3 * i] = m.nodes.x[i];
    p[3 * i + 1] = m.nodes.y[i];
    p[3 * i + 2] = m.nodes.z[i];
  }
  return p;
}

Model with_positions(Model m, const std::vector<double>& p) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    m.nodes.x[i] = p[3 * i];
    m.nodes.y[i] = p[3 * i + 1];
    m.nodes.z[i] = p[3 * i + 2];
  }
  return m;
}

bool run_peer(const fs::path& exe, const std::string& args, const fs::path& in, const fs::path& out,
              bench::PeerOutput& result) {
  const std::string cmd = exe.string() + " " + args + " " + in.string() + " " + out.string();
  if (std::system(cmd.c_str()) != 0) return false;
  return bench::read_output(out.string(), result);
}

void print_row(const Row& r) {
  std::printf("| %-28s | %9zu | %9.2f | %9.2f | %5d%s | %8.3f | %6zu | %6zu | %6zu | %6.2f | %9.4f | %9.4f | %9.4f | %9.4f |\n",
              r.method.c_str(), r.elements, r.ms_per_iter, r.ms_best > 0 ? r.ms_best : r.ms_per_iter, r.iterations, r.converged ? " " : "*", r.seconds,
              r.shape.failed, r.new_failures, r.shape.inverted, r.shape.mean_min_angle, r.dev.max_distance,
              r.dev.max_clean_distance, r.dev.max_drift, r.dev.max_chord_drift);
}

nlohmann::json row_json(const Row& r) {
  return {{"method", r.method},           {"elements", r.elements},
          {"ms_per_iteration", r.ms_per_iter}, {"ms_per_iteration_best", r.ms_best}, {"iterations", r.iterations},
          {"converged", r.converged},     {"seconds_to_convergence", r.seconds},
          {"failed", r.shape.failed},     {"new_failures", r.new_failures}, {"inverted", r.shape.inverted},
          {"mean_min_angle", r.shape.mean_min_angle}, {"max_distance", r.dev.max_distance}, {"max_distance_to_clean_facets", r.dev.max_clean_distance},
          {"max_feature_drift", r.dev.max_drift}, {"max_feature_drift_to_chord", r.dev.max_chord_drift},     {"inversions_prevented", r.prevented}};
}

// The benchmark's parts: an assembly of rails (sharp bends, holes, a kink), closing plates
// and B-pillars with tangential noise on the interior nodes.
generate::Options parts(std::size_t elements, double noise, std::uint64_t seed = 1) {
  generate::Options g;
  g.preset = generate::Preset::kAssembly;
  g.target_elements = elements;
  g.noise = noise;
  g.seed = seed;
  return g;
}

Topology topology(const Model& m) { return build_topology(m); }

// The hierarchical method against the full one on a local edit: a 1e5-element assembly with
// noise only within 40 mm of one node of the first rail's top.
nlohmann::json local_edit(const Options& o) {
  Result<generate::Generated> clean = generate::generate(parts(100000, 0.0));
  Result<generate::Generated> noisy = generate::generate(parts(100000, o.noise, 9));
  if (!clean || !noisy) return {};
  Model m = clean->model;
  // The centre: the node nearest the middle of the first part's bounding box top.
  std::uint32_t centre = 0;
  double best = 1e300;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (m.shells.part[s] != 0) continue;
    for (std::uint32_t i : m.shells.nodes[s]) {
      const double p[3] = {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]};
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    }
  }
  const double mid[3] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2]};
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double d = std::hypot(m.nodes.x[i] - mid[0], m.nodes.y[i] - mid[1], m.nodes.z[i] - mid[2]);
    if (d < best) {
      best = d;
      centre = static_cast<std::uint32_t>(i);
    }
  }
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double d = std::hypot(m.nodes.x[i] - m.nodes.x[centre], m.nodes.y[i] - m.nodes.y[centre],
                                m.nodes.z[i] - m.nodes.z[centre]);
    if (d < 40) {
      m.nodes.x[i] = noisy->model.nodes.x[i];
      m.nodes.y[i] = noisy->model.nodes.y[i];
      m.nodes.z[i] = noisy->model.nodes.z[i];
    }
  }
  const Topology t = topology(m);
  // Quality where the edit is: shells with a node within 50 mm of the centre (the full method
  // also evens out the generated parts' graded meshes far away, which is no gain for an edit).
  std::vector<std::uint8_t> region(m.shells.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    for (std::uint32_t i : m.shells.nodes[s])
      if (std::hypot(clean->model.nodes.x[i] - m.nodes.x[centre], clean->model.nodes.y[i] - m.nodes.y[centre],
                     clean->model.nodes.z[i] - m.nodes.z[centre]) < 50)
        region[s] = 1;
  auto local_shape = [&](const Model& mm) {
    Model sub;
    sub.nodes = mm.nodes;
    sub.parts = mm.parts;
    for (std::size_t s = 0; s < mm.shells.size(); ++s)
      if (region[s]) sub.shells.add(mm.shells.label[s], mm.shells.part[s], mm.shells.nodes[s], mm.shells.type[s]);
    return bench::shape_stats(sub);
  };
  const bench::ShapeStats before = local_shape(m);
  nlohmann::json j;
  j["region_shells"] = std::count(region.begin(), region.end(), 1);
  for (relax::Method method : {relax::Method::kFull, relax::Method::kHierarchical}) {
    relax::RelaxParams p = o.relax_params;
    p.method = method;
    p.max_iterations = o.max_iter;
    p.tolerance = o.tol;
    auto r = relax::relax(m, t, p);
    if (!r) continue;
    Model after = m;
    relax::apply(after, *r);
    const bench::ShapeStats s = local_shape(after);
    const char* name = method == relax::Method::kFull ? "full" : "hierarchical";
    j[name] = {{"mean_min_angle_gain", s.mean_min_angle - before.mean_min_angle},
               {"failed_before", before.failed},
               {"failed_after", s.failed},
               {"crash_failed_before", relax::criteria_counts(m, t, quality::crash_preset()).failures},
               {"crash_failed_after", relax::criteria_counts(after, t, quality::crash_preset()).failures},
               {"node_updates", r->stats.node_updates},
               {"iterations", r->stats.iterations},
               {"seconds", r->stats.seconds}};
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  o.peers = fs::absolute(argv[0]).parent_path();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--sizes") {
      o.sizes.clear();
      std::string s = next();
      for (std::size_t p = 0; p < s.size();) {
        const std::size_t c = s.find(',', p);
        o.sizes.push_back(static_cast<std::size_t>(std::stod(s.substr(p, c - p))));
        p = c == std::string::npos ? s.size() : c + 1;
      }
    } else if (a == "--runs") o.runs = std::max(1, std::atoi(next().c_str()));
    else if (a == "--threads") o.threads = std::atoi(next().c_str());
    else if (a == "--noise") o.noise = std::atof(next().c_str());
    else if (a == "--tol") o.tol = std::atof(next().c_str());
    else if (a == "--max-iter") o.max_iter = std::atoi(next().c_str());
    else if (a == "--peers") o.peers = next();
    else if (a == "--no-peers") o.use_peers = false;
    else if (a == "--no-local") o.local = false;
    else if (a == "--json") o.json = true;
    else if (a == "--diagnose") o.diagnose = true;
    else if (a == "--rest") o.rest = std::atof(next().c_str());
    else if (a == "--deck") o.decks.emplace_back(next());
    else if (a == "--rest-length") o.relax_params.rest_length = next() == "average" ? relax::RestLength::kAverage : relax::RestLength::kDirectional;
    else if (a == "--anchor") o.relax_params.rest_anchor = std::atof(next().c_str());
    else if (a == "--uniform") {
      o.relax_params.uniform_ratio[0] = std::atof(next().c_str());
      o.relax_params.uniform_ratio[1] = std::atof(next().c_str());
    }
    else if (a == "--anchor-after") o.relax_params.anchor_after = std::atoi(next().c_str());
    else if (a == "--cap") o.relax_params.move_cap = std::atof(next().c_str());
    else if (a == "--polish-cap") o.relax_params.polish_cap = std::atof(next().c_str());
    else if (a == "--no-guard") o.relax_params.guard = false;
    else if (a == "--no-polish") o.relax_params.polish = false;
    else {
      std::cerr << "usage: bench_relax [--sizes N,N] [--runs N] [--threads N] [--noise F] [--tol MM] [--max-iter N]"
                   " [--rest F] [--rest-length average|directional] [--anchor F] [--cap F] [--polish-cap F] [--no-guard] [--no-polish]"
                   " [--deck FILE] [--diagnose] [--peers DIR] [--no-peers] [--no-local] [--json]\n";
      return 2;
    }
  }
  const int threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency();
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const fs::path tmp = fs::temp_directory_path() / ("mw_bench_relax_" + std::to_string(::getpid()));
  fs::create_directories(tmp);

  nlohmann::json all;
  all["threads"] = threads;
  all["noise"] = o.noise;
  all["tolerance"] = o.tol;
  if (!o.json) {
    std::printf("threads %d, noise %.2f x edge, tolerance %g mm (* = iteration limit reached)\n", threads, o.noise, o.tol);
    std::printf("| %-28s | %9s | %9s | %9s | %6s | %8s | %6s | %6s | %6s | %6s | %9s | %9s | %9s | %9s |\n", "method", "elements",
                "ms/iter", "best", "iters", "s total", "failed", "new", "invert", "minang", "max dist", "to clean", "max drift", "to chord");
  }
  // One case: the clean model, its perturbed copy (the input every method relaxes) and a name.
  // `fine`: the same parts meshed finer without noise (generated cases under --diagnose), whose
  // facets stand in for the exact surface: the distance to it tells a node off the part's
  // surface from one on it but away from the coarse facets' chords.
  auto run_case = [&](const std::string& name, const Model& clean_model, const Model& input, const Model* fine) -> bool {
    if (!o.json) std::printf("%s\n", name.c_str());
    const Topology topo = topology(input);
    const features::Features feats = features::detect_features(input, topo, {});
    auto surface = relax::SurfaceDistance::build(input);
    auto curves = relax::SurfaceDistance::build(bench::feature_line_model(input, topo, feats, 16));
    auto chords = relax::SurfaceDistance::build(bench::feature_line_model(input, topo, feats, 1));
    auto clean_facets = relax::SurfaceDistance::build(clean_model);
    if (!surface || !curves || !chords || !clean_facets) return false;
    std::vector<std::uint8_t> feature_nodes(input.nodes.size());
    for (std::size_t i = 0; i < feature_nodes.size(); ++i) feature_nodes[i] = feats.kind[i] == features::NodeKind::kLine;
    std::vector<Row> rows;
    const quality::Criteria crash = quality::crash_preset();
    // Shells failing the crash preset (issue #3) at given positions.
    auto failing = [&](const Model& mm) {
      quality::QualityEvaluator q;
      q.evaluate(mm, topo, crash);
      std::vector<std::uint8_t> f(mm.shells.size());
      for (std::size_t s = 0; s < f.size(); ++s) f[s] = q.status()[s] == quality::ElementStatus::kFailure ? 1 : 0;
      return f;
    };
    const std::vector<std::uint8_t> failing_clean = failing(clean_model);
    auto measure = [&](Row r, const std::vector<double>& xyz) {
      r.elements = input.shells.size();
      const Model moved = with_positions(input, xyz);
      r.shape = bench::shape_stats(moved);
      const std::vector<std::uint8_t> f = failing(moved);
      r.shape.failed = static_cast<std::size_t>(std::count(f.begin(), f.end(), 1));
      for (std::size_t s = 0; s < f.size(); ++s) r.new_failures += (f[s] && !failing_clean[s]) ? 1 : 0;
      r.dev = bench::deviation(input, xyz, *surface, *curves, *chords, feature_nodes, &*clean_facets);
      rows.push_back(r);
    };
    measure(Row{.method = "input before noise"}, positions(clean_model));
    rows.back().dev = {};
    rows.back().dev.max_clean_distance = 0;
    measure(Row{.method = "input (noisy)"}, positions(input));

    // Meshwright: median of the runs.
    std::vector<double> per_iter, total;
    Result<relax::RelaxResult> last = make_error(ErrorCode::kInternal, "not run");
    const int runs = input.shells.size() >= 1000000 ? std::min(o.runs, 2) : o.runs;
    for (int k = 0; k < runs; ++k) {
      relax::RelaxParams p = o.relax_params;
      p.max_iterations = o.max_iter;
      p.tolerance = o.tol;
      p.rest_fraction = o.rest;
      last = relax::relax(input, topo, p);
      if (!last) {
        std::cerr << last.error().to_string() << "\n";
        return false;
      }
      per_iter.push_back(last->stats.seconds_per_iteration);
      total.push_back(last->stats.seconds);
    }
    Model relaxed = input;
    relax::apply(relaxed, *last);
    measure(Row{.method = "meshwright",
                .ms_per_iter = median(per_iter) * 1e3,
                .ms_best = *std::min_element(per_iter.begin(), per_iter.end()) * 1e3,
                .seconds = median(total),
                .iterations = last->stats.iterations,
                .converged = last->stats.converged,
                .prevented = last->stats.inversions_prevented},
            positions(relaxed));
    if (o.diagnose) {
      const relax::RelaxStats& st = last->stats;
      std::printf("  %llu node updates over %d iterations (%.1f %% of full sweeps), %llu steps refused by the fold check\n",
                  static_cast<unsigned long long>(st.node_updates), st.iterations,
                  100.0 * static_cast<double>(st.node_updates) / std::max(1.0, static_cast<double>(st.movable_nodes) * st.iterations),
                  static_cast<unsigned long long>(st.inversions_prevented));
      // FNV-1a over the bits of the relaxed positions: kernel changes that claim the same
      // results bit for bit are checked by this line.
      std::uint64_t hash = 14695981039346656037ull;
      for (const std::vector<double>* c : {&relaxed.nodes.x, &relaxed.nodes.y, &relaxed.nodes.z})
        for (double v : *c) {
          std::uint64_t bits;
          std::memcpy(&bits, &v, sizeof bits);
          for (int byte = 0; byte < 8; ++byte) hash = (hash ^ ((bits >> (8 * byte)) & 0xFF)) * 1099511628211ull;
        }
      std::printf("  positions hash %016llx\n", static_cast<unsigned long long>(hash));
      std::printf("  polish moved %zu nodes, the guard pulled back %zu (%zu shells left failing that passed); polish %.3f s\n",
                  st.polished_nodes, st.guard_pulled_back, st.guard_failures_left, st.polish_seconds);
      // New failures by criterion, and the nodes farthest from the original surface.
      quality::QualityEvaluator q;
      q.evaluate(relaxed, topo, crash);
      const std::vector<std::uint8_t> f = failing(relaxed);
      std::vector<std::size_t> by(quality::kCriterionCount, 0);
      for (std::size_t s = 0; s < f.size(); ++s)
        if (f[s] && !failing_clean[s])
          for (int c = 0; c < quality::kCriterionCount; ++c)
            if (q.failed()[s] & (1u << c)) ++by[static_cast<std::size_t>(c)];
      for (int c = 0; c < quality::kCriterionCount; ++c)
        if (by[static_cast<std::size_t>(c)])
          std::printf("  new failures, %s: %zu\n", quality::criterion_info(static_cast<quality::Criterion>(c)).label,
                      by[static_cast<std::size_t>(c)]);
      {
        // A few new failures: the failing metrics before the noise, with the noise and after.
        quality::QualityEvaluator qc, qn;
        qc.evaluate(clean_model, topo, crash);
        qn.evaluate(input, topo, crash);
        int shown = 0;
        for (std::size_t s = 0; s < f.size() && shown < 6; ++s) {
          if (!f[s] || failing_clean[s]) continue;
          ++shown;
          std::printf("  shell %zu:", s);
          for (int c = 0; c < quality::kCriterionCount; ++c) {
            if (!(q.failed()[s] & (1u << c))) continue;
            const quality::Metric mt = quality::criterion_info(static_cast<quality::Criterion>(c)).metric;
            if (mt == quality::Metric::kCount) continue;
            std::printf(" %s %.3f (clean) %.3f (noisy) %.3f (relaxed);", quality::criterion_info(static_cast<quality::Criterion>(c)).label,
                        static_cast<double>(qc.metrics().value(mt, s)), static_cast<double>(qn.metrics().value(mt, s)),
                        static_cast<double>(q.metrics().value(mt, s)));
          }
          const auto& qn4 = input.shells.nodes[s];
          std::printf("  corners");
          for (std::size_t c = 0; c < 4; ++c) {
            const std::uint32_t a = qn4[c], bn = qn4[(c + 1) % 4];
            auto len = [&](const Model& mm) {
              return mw::norm(mw::Vec3{mm.nodes.x[bn] - mm.nodes.x[a], mm.nodes.y[bn] - mm.nodes.y[a], mm.nodes.z[bn] - mm.nodes.z[a]});
            };
            std::printf(" %c edge %.2f/%.2f/%.2f", "usLc"[static_cast<int>(feats.kind[a])], len(clean_model), len(input), len(relaxed));
          }
          std::printf("\n");
        }
      }
      const std::size_t n = input.nodes.size();
      std::vector<mw::Vec3> p(n);
      std::vector<double> r(n), d(n);
      for (std::size_t i = 0; i < n; ++i) {
        p[i] = {relaxed.nodes.x[i], relaxed.nodes.y[i], relaxed.nodes.z[i]};
        r[i] = mw::norm(p[i] - mw::Vec3{input.nodes.x[i], input.nodes.y[i], input.nodes.z[i]});
      }
      surface->distances(p, r, d);
      // The same nodes against the clean mesh's facets (another facet approximation of the
      // same exact surface): a node far from both is off the exact surface.
      std::vector<double> dc(n), rc(r);
      for (double& v : rc) v += 5.0;
      clean_facets->distances(p, rc, dc);
      if (fine) {
        auto fine_facets = relax::SurfaceDistance::build(*fine);
        if (fine_facets) {
          // Clean nodes lie on the exact surface: their distance is the reference's own error.
          std::vector<mw::Vec3> pc(n);
          for (std::size_t i = 0; i < n; ++i) pc[i] = {clean_model.nodes.x[i], clean_model.nodes.y[i], clean_model.nodes.z[i]};
          std::vector<double> df(n), dfc(n), rf(n, 5.0);
          fine_facets->distances(p, rc, df);
          fine_facets->distances(pc, rf, dfc);
          // Where the finer mesh has other geometry (rings around holes are sized by the
          // element), its facets are no reference: nodes whose clean position is off them are left out.
          constexpr double kReferenceTol = 0.005;
          double worst = 0, worst_clean = 0;
          std::size_t left_out = 0;
          for (std::size_t i = 0; i < n; ++i) {
            if (dfc[i] > kReferenceTol) {
              ++left_out;
              continue;
            }
            worst = std::max(worst, df[i]);
            worst_clean = std::max(worst_clean, dfc[i]);
          }
          // How far the noisy input's own facets lie from the exact surface: their centres.
          std::vector<mw::Vec3> centres;
          for (std::size_t sh = 0; sh < input.shells.size(); ++sh) {
            const auto& corners = input.shells.nodes[sh];
            if (std::any_of(corners.begin(), corners.end(), [&](std::uint32_t i) { return dfc[i] > kReferenceTol; })) continue;
            mw::Vec3 c{};
            for (std::uint32_t i : corners) c += mw::Vec3{input.nodes.x[i], input.nodes.y[i], input.nodes.z[i]};
            centres.push_back(c * 0.25);
          }
          std::vector<double> rcen(centres.size(), 5.0), dcen(centres.size());
          fine_facets->distances(centres, rcen, dcen);
          std::printf("  to the same parts meshed 4x finer (the exact surface within 1/16 of the sag): relaxed nodes max %.4f mm,"
                      " noisy input's facet centres max %.4f mm (clean nodes %.4f; %zu nodes where the finer mesh differs left out)\n",
                      worst, dcen.empty() ? 0.0 : *std::max_element(dcen.begin(), dcen.end()), worst_clean, left_out);
        }
      }
      std::vector<std::size_t> idx(n);
      for (std::size_t i = 0; i < n; ++i) idx[i] = i;
      std::partial_sort(idx.begin(), idx.begin() + std::min<std::size_t>(8, n), idx.end(),
                        [&](std::size_t a, std::size_t b) { return d[a] > d[b]; });
      static const char* kKind[] = {"unused", "surface", "line", "corner"};
      for (std::size_t k = 0; k < std::min<std::size_t>(8, n); ++k) {
        const std::size_t i = idx[k];
        // Facet sag near the node's input position: h theta / 8 for edges h turning by theta.
        double sag = 0;
        const auto shells = topo.node_shells.row(i);
        for (std::uint32_t sa : shells)
          for (std::uint32_t sb : shells) {
            const mw::Vec3 na = features::shell_normal(input, input.nodes.x, input.nodes.y, input.nodes.z, sa);
            const mw::Vec3 nb = features::shell_normal(input, input.nodes.x, input.nodes.y, input.nodes.z, sb);
            const double theta = std::acos(std::clamp(std::abs(mw::dot(na, nb)), 0.0, 1.0));
            for (std::uint32_t j : topo.node_edge_neighbours.row(i)) {
              const double h = mw::norm(mw::Vec3{input.nodes.x[j] - input.nodes.x[i], input.nodes.y[j] - input.nodes.y[i],
                                                       input.nodes.z[j] - input.nodes.z[i]});
              sag = std::max(sag, h * theta / 8);
            }
          }
        std::printf("  node %zu (%s, part %u): distance %.4f (to the clean facets %.4f), moved %.3f, facet sag about %.3f, at (%.2f, %.2f, %.2f)\n", i,
                    kKind[static_cast<int>(feats.kind[i])], input.shells.part[topo.node_shells.row(i)[0]], d[i], dc[i], r[i],
                    sag, p[i].x, p[i].y, p[i].z);
      }
    }

    if (o.use_peers) {
      bench::PeerInput pin;
      pin.xyz = positions(input);
      pin.flags.resize(input.nodes.size());
      for (std::size_t i = 0; i < pin.flags.size(); ++i) {
        const features::NodeKind kind = feats.kind[i];
        pin.flags[i] = (kind == features::NodeKind::kCorner || kind == features::NodeKind::kUnused ? bench::kPeerFixed : 0) |
                       (kind == features::NodeKind::kLine ? bench::kPeerFeature : 0);
      }
      pin.quads = input.shells.nodes;
      constexpr std::uint8_t kLine = features::kEdgeBoundary | features::kEdgeNonManifold | features::kEdgePartBorder | features::kEdgeCrease;
      for (std::size_t e = 0; e < topo.edge_nodes.size(); ++e)
        if (feats.edge_bits[e] & kLine) pin.feature_edges.push_back(topo.edge_nodes[e]);
      pin.max_iterations = static_cast<std::uint32_t>(o.max_iter);
      pin.tolerance = o.tol;
      const fs::path in = tmp / "peer_in.bin", out = tmp / "peer_out.bin";
      bench::write_input(in.string(), pin);
      struct Peer {
        const char* exe;
        const char* args;
        const char* name;
      };
      for (const Peer& p : {Peer{"peer_openmesh", "", "OpenMesh Jacobi-Laplace"},
                            Peer{"peer_cgal", "tangential", "CGAL tangential relaxation"},
                            Peer{"peer_cgal", "angle_area", "CGAL angle+area smoothing"}}) {
        const fs::path exe = o.peers / p.exe;
        if (!fs::exists(exe)) continue;
        bench::PeerOutput res;
        const std::string args = std::string(p.args) + " --threads " + std::to_string(threads);
        if (!run_peer(exe, args, in, out, res) || res.xyz.size() != pin.xyz.size()) {
          std::cerr << p.name << ": failed\n";
          continue;
        }
        measure(Row{.method = p.name,
                    .ms_per_iter = res.seconds_per_iteration * 1e3,
                    .seconds = res.seconds_total,
                    .iterations = static_cast<int>(res.iterations),
                    .converged = res.converged},
                res.xyz);
      }
    }
    for (const Row& r : rows) {
      if (o.json) all["rows"].push_back(row_json(r));
      else print_row(r);
    }
    return true;
  };
  for (std::size_t size : o.sizes) {
    Result<generate::Generated> clean = generate::generate(parts(size, 0.0));
    Result<generate::Generated> noisy = generate::generate(parts(size, o.noise));
    if (!clean || !noisy) {
      std::cerr << (clean ? noisy.error() : clean.error()).to_string() << "\n";
      return 1;
    }
    // Four times finer, so a sixteenth of the facet sag (only where it stays small).
    std::optional<generate::Generated> fine;
    if (o.diagnose && size <= 100000) {
      generate::Options g = parts(0, 0.0);
      g.element_size = clean->element_size / 4;
      g.copies = clean->copies;
      if (Result<generate::Generated> f = generate::generate(g)) fine = std::move(*f);
    }
    if (!run_case("generated assembly, " + std::to_string(size) + " elements (" + std::to_string(clean->element_size) + " mm)",
                  clean->model, noisy->model, fine ? &fine->model : nullptr))
      return 1;
  }
  for (const fs::path& deck : o.decks) {
    Result<io::Deck> d = io::read_deck(deck);
    if (!d) {
      std::cerr << d.error().to_string() << "\n";
      return 1;
    }
    const Model perturbed = bench::perturb_deck(d->model, o.noise, 1);
    if (!run_case(deck.filename().string() + " (perturbed)", d->model, perturbed, nullptr)) return 1;
  }
  if (o.local) {
    const nlohmann::json l = local_edit(o);
    if (o.json) {
      all["local_edit"] = l;
    } else {
      std::printf("\nlocal edit (1e5 elements, noise within 40 mm of one node; quality of the %d shells near it):\n",
                  l.value("region_shells", 0));
      for (const char* k : {"full", "hierarchical"})
        if (l.contains(k))
          std::printf("  %-12s mean min angle gain %.3f deg, crash failures %zu -> %zu, %llu node updates, %d iterations, %.3f s\n", k,
                      l[k]["mean_min_angle_gain"].get<double>(), l[k]["crash_failed_before"].get<std::size_t>(),
                      l[k]["crash_failed_after"].get<std::size_t>(),
                      static_cast<unsigned long long>(l[k]["node_updates"].get<std::uint64_t>()),
                      l[k]["iterations"].get<int>(), l[k]["seconds"].get<double>());
    }
  }
  if (o.json) std::cout << all.dump(1) << "\n";
  fs::remove_all(tmp);
  return 0;
}
