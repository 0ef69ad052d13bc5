// bench_relax_local: relaxation after release (issue #15). A generated assembly (1e5 and 1e6
// elements), a region of about 50,000 nodes around the middle of its largest part displaced by
// a smooth bump (a cosine of the distance from the centre, along the centre's normal and a
// little sideways, as a deformation leaves it), then edit::relax_local_edit (the hierarchical
// method, seeded at the worst shell of the region, to convergence) against the brute-force
// reference in the same run: relax() over the whole model with movable = region + margin,
// which must give the same positions bit for bit. Wall and CPU time, 1 and 2 threads (or
// --threads), the median of --runs, and where the local call spends its time.
//
//   bench_relax_local [--sizes 100000,1000000] [--region 50000] [--margin 2] [--threads 1,2]
//                     [--runs 3] [--bump F] [--max-iter N] [--no-reference] [--progress] [--json]
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/support/count_list.h"
#include "core/edit/document.h"
#include "core/edit/relax_local.h"
#include "core/features/features.h"
#include "core/generate/generate.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/relax/relax.h"
#include "core/topology/topology.h"

using namespace mw;

namespace {

struct Options {
  std::vector<std::size_t> sizes = {100000, 1000000};
  std::vector<int> threads = {1, 2};
  std::size_t region = 50000;
  int margin = 2;
  int runs = 3;
  int max_iter = relax::RelaxParams{}.max_iterations;
  double bump = 0.05;  // bump height over the region's radius (0.15: not converged in 1000 iterations at 1e5)
  bool reference = true, json = false, progress = false;
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// The region: `count` nodes in element rings around the middle node of the largest part, in
// ring order (the last ring cut), and the bump applied to them.
struct Region {
  std::vector<NodeIndex> nodes;
  std::uint32_t centre = 0;
  double radius = 0;
};

Region make_region(const Model& m, const Topology& topo, std::size_t count) {
  std::vector<std::size_t> per_part(m.parts.size() + 1, 0);
  for (std::uint32_t p : m.shells.part) ++per_part[std::min<std::size_t>(p, m.parts.size())];
  const std::uint32_t part = static_cast<std::uint32_t>(std::max_element(per_part.begin(), per_part.end()) - per_part.begin());
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == part)
      for (std::uint32_t i : m.shells.nodes[s]) {
        const double p[3] = {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]};
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
      }
  Region r;
  double best = 1e300;
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == part)
      for (std::uint32_t i : m.shells.nodes[s]) {
        const double d = std::hypot(m.nodes.x[i] - (lo[0] + hi[0]) / 2, m.nodes.y[i] - (lo[1] + hi[1]) / 2, m.nodes.z[i] - hi[2]);
        if (d < best) best = d, r.centre = i;
      }
  std::vector<std::uint8_t> seen(m.nodes.size(), 0);
  std::vector<std::uint32_t> order = {r.centre};
  seen[r.centre] = 1;
  for (std::size_t k = 0; k < order.size() && order.size() < count; ++k)
    for (std::uint32_t s : topo.node_shells.row(order[k]))
      for (std::uint32_t j : m.shells.nodes[s])
        if (!seen[j] && order.size() < count) seen[j] = 1, order.push_back(j);
  for (std::uint32_t i : order) r.nodes.push_back(NodeIndex(i));
  return r;
}

// The bump: node i of the region moves by h w(d) along the centre's normal plus h/3 w(d) along
// a tangent, w = (1 + cos(pi d / R)) / 2, d its distance from the centre, R the region's radius.
void apply_bump(Model& m, const Topology& topo, const Region& r, double height_ratio, double& radius) {
  const std::uint32_t c = r.centre;
  const Vec3 pc{m.nodes.x[c], m.nodes.y[c], m.nodes.z[c]};
  Vec3 n{0, 0, 0};
  for (std::uint32_t s : topo.node_shells.row(c)) n = n + features::shell_normal(m, m.nodes.x, m.nodes.y, m.nodes.z, s);
  n = normalized(n);
  const Vec3 t = normalized(std::abs(n.x) < 0.9 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0}));
  radius = 0;
  for (NodeIndex i : r.nodes) radius = std::max(radius, norm(Vec3{m.nodes.x[i.value], m.nodes.y[i.value], m.nodes.z[i.value]} - pc));
  const double h = height_ratio * radius;
  for (NodeIndex i : r.nodes) {
    const Vec3 p{m.nodes.x[i.value], m.nodes.y[i.value], m.nodes.z[i.value]};
    const double w = 0.5 * (1 + std::cos(std::numbers::pi * std::min(1.0, norm(p - pc) / radius)));
    const Vec3 q = p + n * (h * w) + t * (h / 3 * w);
    m.nodes.x[i.value] = q.x, m.nodes.y[i.value] = q.y, m.nodes.z[i.value] = q.z;
  }
}

bool same_moves(const edit::Edit& e, const relax::RelaxResult& ref) {
  std::vector<std::uint32_t> nodes;
  std::vector<double> x, y, z;
  for (const edit::Change& c : e.changes)
    if (const auto* mv = std::get_if<edit::MoveNodes>(&c))
      for (std::size_t k = 0; k < mv->nodes.size(); ++k)
        nodes.push_back(mv->nodes[k].value), x.push_back(mv->new_x[k]), y.push_back(mv->new_y[k]), z.push_back(mv->new_z[k]);
  return nodes == ref.nodes && std::memcmp(x.data(), ref.x.data(), x.size() * 8) == 0 &&
         std::memcmp(y.data(), ref.y.data(), y.size() * 8) == 0 && std::memcmp(z.data(), ref.z.data(), z.size() * 8) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "bench_relax_local: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--sizes") o.sizes = bench::parse_count_list("bench_relax_local", next());
    else if (a == "--threads") {
      o.threads.clear();
      for (std::size_t t : bench::parse_count_list("bench_relax_local", next())) o.threads.push_back(static_cast<int>(t));
    } else if (a == "--region") o.region = std::strtoull(next(), nullptr, 10);
    else if (a == "--margin") o.margin = std::atoi(next());
    else if (a == "--runs") o.runs = std::max(1, std::atoi(next()));
    else if (a == "--bump") o.bump = std::atof(next());
    else if (a == "--max-iter") o.max_iter = std::atoi(next());
    else if (a == "--no-reference") o.reference = false;
    else if (a == "--json") o.json = true;
    else if (a == "--progress") o.progress = true;
    else {
      std::cerr << "usage: bench_relax_local [--sizes N,N] [--region N] [--margin R] [--threads 1,2] [--runs N] [--bump F] "
                   "[--max-iter N] [--no-reference] [--progress] [--json]\n";
      return 2;
    }
  }
  nlohmann::json all = nlohmann::json::array();
  for (std::size_t size : o.sizes) {
    // A fixed number of copies (a target alone adds copies, whose parts stay near 1e4 shells),
    // the element size scaled to the target: one copy at 1e5 (the pillar about 45 % of it),
    // four at 1e6, so the largest part holds the region.
    generate::Options g;
    g.preset = generate::Preset::kAssembly;
    g.copies = size <= 200000 ? 1 : 4;
    Result<generate::Generated> gen = generate::generate(g);
    if (gen) {
      g.element_size *= std::sqrt(static_cast<double>(gen->model.shells.size()) / static_cast<double>(size));
      gen = generate::generate(g);
    }
    if (!gen) {
      std::cerr << gen.error().to_string() << "\n";
      return 1;
    }
    // The crash preset at the generated element size (what --target-size does): its 3 mm minimum
    // edge would fail every shell of a 1.6 mm mesh, and the polish would then work on all of them.
    quality::Criteria criteria = quality::crash_preset();
    quality::set_target_size(criteria, gen->element_size);
    Model model = std::move(gen->model);
    Topology topo = build_topology(model);
    const Region region = make_region(model, topo, o.region);
    double radius = 0;
    apply_bump(model, topo, region, o.bump, radius);
    io::Deck deck;
    deck.model = std::move(model);
    edit::Document doc(std::move(deck), {.keep_original_surface = false});
    const Model& m = doc.model();
    (void)doc.topology();
    relax::RelaxParams params;
    params.method = relax::Method::kHierarchical;
    params.max_iterations = o.max_iter;
    params.criteria = &criteria;
    if (!o.json)
      std::printf("%zu shells (%.2f mm), %zu nodes; region %zu nodes (radius %.1f mm, bump %.1f mm), margin %d rings\n", m.shells.size(),
                  gen->element_size, m.nodes.size(), region.nodes.size(), radius, o.bump * radius, o.margin);
    for (int threads : o.threads) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      std::vector<double> wall, cpu;
      edit::LocalRelaxStats st;
      edit::Edit local;
      for (int run = 0; run < o.runs; ++run) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_seconds();
        relax::RelaxControl control;
        if (o.progress)
          control.progress = [](int it, double max_move) {
            if (it <= 10 || it % 50 == 0) std::printf("    iteration %d: largest move %.3g mm\n", it, max_move);
          };
        Result<edit::Edit> e = edit::relax_local_edit(doc, region.nodes, o.margin, params, &st, control);
        cpu.push_back(cpu_seconds() - c0);
        wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        if (!e) {
          std::cerr << e.error().to_string() << "\n";
          return 1;
        }
        local = std::move(*e);
      }
      std::size_t moved = moved_nodes(local).size();
      nlohmann::json row = {{"elements", m.shells.size()}, {"threads", threads}, {"region_nodes", st.region_nodes}, {"pieces", st.pieces},
                            {"movable_nodes", st.movable_nodes}, {"local_nodes", st.local_nodes}, {"local_shells", st.local_shells},
                            {"moved", moved}, {"iterations", st.relax.iterations}, {"converged", st.relax.converged},
                            {"node_updates", st.relax.node_updates}, {"wall_s", median(wall)}, {"cpu_s", median(cpu)},
                            {"extract_s", st.extract_seconds}, {"topology_s", st.topology_seconds}, {"relax_s", st.relax_seconds},
                            {"polish_s", st.relax.polish_seconds}, {"guard_pulled_back", st.relax.guard_pulled_back},
                            {"guard_failures_left", st.relax.guard_failures_left}};
      // Brute force: the whole model, movable = what the local call made movable.
      if (o.reference) {
        std::vector<std::uint8_t> movable(m.nodes.size(), 0), level(m.nodes.size(), 0);
        std::vector<std::uint32_t> ring;
        for (NodeIndex i : region.nodes) movable[i.value] = 1, ring.push_back(i.value);
        for (int r = 0; r < o.margin; ++r) {
          std::vector<std::uint32_t> next;
          for (std::uint32_t i : ring)
            for (std::uint32_t s : doc.topology().node_shells.row(i))
              for (std::uint32_t j : m.shells.nodes[s])
                if (!movable[j]) movable[j] = 1, next.push_back(j);
          ring.swap(next);
        }
        relax::RelaxParams p = params;
        p.movable = movable;
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_seconds();
        Result<relax::RelaxResult> ref = relax::relax(m, doc.topology(), p);
        const double rc = cpu_seconds() - c0;
        const double rw = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!ref) {
          std::cerr << ref.error().to_string() << "\n";
          return 1;
        }
        // The part of relax() that does not depend on the iterations (features, surface, spring
        // system, seed, polish and guard scans): both with no iteration at all.
        relax::RelaxParams none = p;
        none.max_iterations = 0;
        const auto t1 = std::chrono::steady_clock::now();
        if (!relax::relax(m, doc.topology(), none)) return 1;
        row["reference_fixed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        none.movable = {};
        const auto t2 = std::chrono::steady_clock::now();
        if (!edit::relax_local_edit(doc, region.nodes, o.margin, none)) return 1;
        row["local_fixed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
        row["reference_wall_s"] = rw;
        row["reference_cpu_s"] = rc;
        row["reference_polish_s"] = ref->stats.polish_seconds;
        row["identical"] = same_moves(local, *ref);
      }
      // Newly failing shells after the local relaxation (the guard's promise), counted on the model.
      {
        quality::QualityEvaluator before, after;
        before.evaluate(m, doc.topology(), criteria);
        std::vector<double> x = m.nodes.x, y = m.nodes.y, z = m.nodes.z;
        for (const edit::Change& c : local.changes)
          if (const auto* mv = std::get_if<edit::MoveNodes>(&c))
            for (std::size_t k = 0; k < mv->nodes.size(); ++k)
              x[mv->nodes[k].value] = mv->new_x[k], y[mv->nodes[k].value] = mv->new_y[k], z[mv->nodes[k].value] = mv->new_z[k];
        after.evaluate(m, quality::NodePositions{x, y, z}, doc.topology(), criteria);
        std::size_t newly = 0;
        for (std::size_t s = 0; s < m.shells.size(); ++s)
          newly += after.status()[s] == quality::ElementStatus::kFailure && before.status()[s] != quality::ElementStatus::kFailure;
        row["newly_failing"] = newly;
      }
      if (!o.json) {
        std::printf("  threads %d: local %.3f s wall, %.3f s CPU (rings+copy %.3f, topology %.3f, relax %.3f of which polish %.3f); "
                    "%zu piece(s), %zu movable, %zu local nodes, %zu moved, %d iterations%s, %llu node updates, %zu newly failing",
                    threads, median(wall), median(cpu), st.extract_seconds, st.topology_seconds, st.relax_seconds,
                    st.relax.polish_seconds, st.pieces, st.movable_nodes, st.local_nodes, moved, st.relax.iterations,
                    st.relax.converged ? " (converged)" : " (NOT converged)", static_cast<unsigned long long>(st.relax.node_updates),
                    row["newly_failing"].get<std::size_t>());
        if (o.reference)
          std::printf("; whole-model reference %.3f s wall, %.3f s CPU, %s; without iterations: whole %.3f s, local %.3f s",
                      row["reference_wall_s"].get<double>(), row["reference_cpu_s"].get<double>(),
                      row["identical"].get<bool>() ? "identical bits" : "DIFFERENT", row["reference_fixed_s"].get<double>(),
                      row["local_fixed_s"].get<double>());
        std::printf("\n");
      }
      all.push_back(row);
    }
  }
  if (o.json) std::cout << all.dump(1) << "\n";
  return 0;
}
