// bench_penetration_fix: the automatic penetration fix (issue 17; goal: 1e4 penetrating nodes
// fixed in <= 1 s at 2 threads). Two flat plates (2 mm cells, t = 1 mm each, 1.5 mm apart: no
// contact) with a planted smooth bump of the upper plate down into the lower one, sized so the
// check finds about --penetrating nodes (both plates' nodes under the bump). Timed, each the
// median of --runs, at each --threads:
//
//   fix        contact::fix_penetrations with its defaults: checks, perforations, pushes with
//              the smooth fall-off, the quality guard, until clean (the check's share printed)
//   reference  the unsmoothed per-node push: one check, every penetrating node moved by its
//              depth plus the same margin along its push direction (no fall-off, no split, no
//              guard), one check again
//
// Printed per run: penetrating nodes before, remaining after, nodes moved, shells newly failing
// the crash criteria (the reference's kinks against the fix's guard), iterations.
//
//   bench_penetration_fix [--penetrating 1e4] [--threads 1,2] [--runs 3] [--json]
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/support/count_list.h"
#include "core/contact/penetration.h"
#include "core/contact/penetration_fix.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/topology/topology.h"

using namespace mw;
using namespace mw::contact;

namespace {

constexpr double kCell = 2.0, kThickness = 1.0, kGap = 1.5, kBump = 1.2;

struct Options {
  std::size_t penetrating = 10000;
  std::vector<std::size_t> threads = {1, 2};
  int runs = 3;
  bool json = false;
};

void add_plate(Model& m, std::uint32_t part, int n, double z, double bump_radius) {
  const auto first = static_cast<std::uint32_t>(m.nodes.size());
  const double half = 0.5 * n * kCell;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = i * kCell - half, y = j * kCell - half;
      double pz = z;
      if (bump_radius > 0) {
        const double s = (x * x + y * y) / (bump_radius * bump_radius);
        if (s < 1) pz -= kBump * (1 - s) * (1 - s);  // smooth: zero slope at its rim
      }
      m.nodes.add(static_cast<Label>(m.nodes.size() + 1), x, y, pz);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto at = [&](int a, int b) { return first + static_cast<std::uint32_t>(b * (n + 1) + a); };
      m.shells.add(static_cast<Label>(m.shells.size() + 1), part, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)},
                   ShellType::kQuad4);
    }
}

// Nodes penetrate where the bump comes closer than t = 1 to the lower plate: kBump (1 - s)^2 >
// kGap - kThickness, a disc of radius r sqrt(1 - sqrt(0.5 / 1.2)); both plates' nodes count.
Model plates(std::size_t penetrating) {
  const double disc = std::sqrt(1.0 - std::sqrt((kGap - kThickness) / kBump));
  const double disc_radius = kCell * std::sqrt(double(penetrating) / (2.0 * std::numbers::pi));
  const double radius = disc_radius / disc;
  const int n = static_cast<int>(std::ceil(2.4 * radius / kCell));
  Model m;
  for (Label l : {1, 2}) {
    Part p;
    p.label = l;
    p.title = l == 1 ? "lower plate" : "upper plate with a bump";
    p.thickness = kThickness;
    m.parts.push_back(p);
  }
  add_plate(m, 0, n, 0.0, 0.0);
  add_plate(m, 1, n, kGap, radius);
  return m;
}

std::size_t newly_failing(const Model& before, const Model& after, const Topology& topo, const quality::Criteria& c) {
  quality::QualityEvaluator qb, qa;
  qb.evaluate(before, topo, c);
  qa.evaluate(after, topo, c);
  std::size_t n = 0;
  for (std::size_t s = 0; s < before.shells.size(); ++s)
    n += qb.status()[s] != quality::ElementStatus::kFailure && qa.status()[s] == quality::ElementStatus::kFailure;
  return n;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

struct Row {
  std::size_t threads = 0;
  double fix_ms = 0, fix_check_ms = 0, reference_ms = 0;
  std::size_t before = 0, fix_left = 0, reference_left = 0, fix_moved = 0, reference_moved = 0;
  std::size_t fix_newly = 0, reference_newly = 0;
  int iterations = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "bench_penetration_fix: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--penetrating") o.penetrating = bench::parse_count_list("bench_penetration_fix", value()).front();
    else if (a == "--threads") o.threads = bench::parse_count_list("bench_penetration_fix", value());
    else if (a == "--runs") o.runs = static_cast<int>(bench::parse_count_list("bench_penetration_fix", value()).front());
    else if (a == "--json") o.json = true;
    else {
      std::cerr << "usage: bench_penetration_fix [--penetrating 1e4] [--threads 1,2] [--runs 3] [--json]\n";
      return 2;
    }
  }
  const Model model = plates(o.penetrating);
  const Topology topo = build_topology(model);
  const quality::Criteria criteria = *quality::preset_criteria("crash");
  std::vector<Row> rows;
  for (std::size_t threads : o.threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    Row row;
    row.threads = threads;
    std::vector<double> fix_ms, check_ms, ref_ms;
    for (int run = 0; run < o.runs; ++run) {
      const auto t0 = std::chrono::steady_clock::now();
      Result<FixResult> r = fix_penetrations(model, topo, FixParams{.criteria = &criteria});
      fix_ms.push_back(ms_since(t0));
      if (!r) {
        std::cerr << "bench_penetration_fix: " << r.error().to_string() << "\n";
        return 1;
      }
      check_ms.push_back(r->stats.check_seconds * 1e3);
      row.before = r->before.nodes.size();
      row.fix_left = r->after.nodes.size() + r->after.edges.size() + r->after.perforations.size();
      row.fix_moved = r->stats.nodes_moved;
      row.iterations = r->stats.iterations;
      if (run == 0) {
        Model after = model;
        for (std::size_t k = 0; k < r->nodes.size(); ++k)
          after.nodes.x[r->nodes[k]] = r->x[k], after.nodes.y[r->nodes[k]] = r->y[k], after.nodes.z[r->nodes[k]] = r->z[k];
        row.fix_newly = newly_failing(model, after, topo, criteria);
      }

      // The reference: every penetrating node alone by its depth plus the margin.
      const auto t1 = std::chrono::steady_clock::now();
      Result<PenetrationReport> first = check_penetrations(model, {});
      if (!first) return 1;
      Model pushed = model;
      for (const NodePenetration& p : first->nodes) {
        const double d = p.depth + kDefaultMarginShare * (p.depth + p.distance);
        pushed.nodes.x[p.node.value] += p.push.x * d;
        pushed.nodes.y[p.node.value] += p.push.y * d;
        pushed.nodes.z[p.node.value] += p.push.z * d;
      }
      Result<PenetrationReport> second = check_penetrations(pushed, {});
      ref_ms.push_back(ms_since(t1));
      if (!second) return 1;
      row.reference_left = second->nodes.size() + second->edges.size() + second->perforations.size();
      row.reference_moved = first->nodes.size();
      if (run == 0) row.reference_newly = newly_failing(model, pushed, topo, criteria);
    }
    row.fix_ms = median(fix_ms), row.fix_check_ms = median(check_ms), row.reference_ms = median(ref_ms);
    rows.push_back(row);
  }

  if (o.json) {
    nlohmann::json j;
    j["nodes"] = model.nodes.size();
    j["shells"] = model.shells.size();
    j["runs"] = o.runs;
    for (const Row& r : rows)
      j["rows"].push_back({{"threads", r.threads},
                           {"penetrating_before", r.before},
                           {"fix_ms", r.fix_ms},
                           {"fix_check_ms", r.fix_check_ms},
                           {"fix_iterations", r.iterations},
                           {"fix_left", r.fix_left},
                           {"fix_moved", r.fix_moved},
                           {"fix_newly_failing", r.fix_newly},
                           {"reference_ms", r.reference_ms},
                           {"reference_left", r.reference_left},
                           {"reference_moved", r.reference_moved},
                           {"reference_newly_failing", r.reference_newly}});
    std::cout << j.dump(1) << "\n";
    return 0;
  }
  std::cout << "bench_penetration_fix: two plates, " << model.nodes.size() << " nodes, " << model.shells.size()
            << " shells (2 mm cells), a planted bump; median of " << o.runs << " runs\n";
  for (const Row& r : rows) {
    std::cout << "threads " << r.threads << ": " << r.before << " penetrating nodes\n"
              << "  fix        " << r.fix_ms << " ms (check " << r.fix_check_ms << " ms of it), " << r.iterations
              << " iterations, left " << r.fix_left << ", moved " << r.fix_moved << " nodes, newly failing "
              << r.fix_newly << " shells\n"
              << "  reference  " << r.reference_ms << " ms (unsmoothed per-node push: two checks), left "
              << r.reference_left << ", moved " << r.reference_moved << " nodes, newly failing " << r.reference_newly
              << " shells\n";
  }
  return 0;
}
