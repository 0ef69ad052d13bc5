// bench_deform: the deformation's cost per grab and per drag step (issue #15). A generated
// assembly (1e5 and 1e6 elements), a selection of about 50,000 nodes in element rings around
// the middle of its largest part, grabbed at the centre. Timed, each the median of --runs:
//
//   prepare   PreparedGrab::prepare: the region, its held border, both geodesic fields
//   weights   DeformSession::set_weights (Gaussian with plateau and damping) from the distances
//   begin     DeformSession::begin as a whole (prepare + the preview's full quality evaluation)
//   grab      DeformSession::grab on a kept session: the same, reusing the preview's memory
//   drag      one drag step, DeformSession::drag: new positions and the incremental quality of
//             the affected shells (the preview); the goal is <= 5 ms at 50,000 nodes in 1e6
//   full      the brute-force reference for the drag's quality: a full evaluation of the model
//             at the same positions (QualityEvaluator::evaluate), whose failure count must agree
//   commit    the release: DeformSession::edit, Document::apply_step, the document's quality
//             brought up to date (incremental); then undone and grabbed again (not timed)
//
// Wall and CPU time (user + system of the process), for 1 and 2 threads (--threads).
//
//   bench_deform [--sizes 100000,1000000] [--region 50000] [--threads 1,2] [--runs 5] [--json]
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/support/count_list.h"
#include "core/deform/grab.h"
#include "core/edit/deform_operation.h"
#include "core/edit/document.h"
#include "core/geodesic/geodesic.h"
#include "core/generate/generate.h"
#include "core/model/rigid.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/topology/topology.h"

using namespace mw;

namespace {

struct Options {
  std::vector<std::size_t> sizes = {100000, 1000000};
  std::vector<int> threads = {1, 2};
  std::size_t region = 50000;
  int runs = 5;
  bool json = false;
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Timing {
  double wall_ms = 0, cpu_ms = 0;
};

// Median wall and CPU time of `runs` calls of `f` (`after`, untimed, between calls).
Timing measure(int runs, const std::function<void()>& f, const std::function<void()>& after = {}) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < runs; ++r) {
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back((cpu_seconds() - c0) * 1e3);
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (after) after();
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

// `count` nodes in element rings around the node of the largest part nearest its top middle.
std::vector<std::uint8_t> make_selection(const Model& m, const Topology& topo, std::size_t count, std::uint32_t& centre) {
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
  double best = 1e300;
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == part)
      for (std::uint32_t i : m.shells.nodes[s]) {
        const double d = std::hypot(m.nodes.x[i] - (lo[0] + hi[0]) / 2, m.nodes.y[i] - (lo[1] + hi[1]) / 2, m.nodes.z[i] - hi[2]);
        if (d < best) best = d, centre = i;
      }
  std::vector<std::uint8_t> seen(m.nodes.size(), 0);
  std::vector<std::uint32_t> order = {centre};
  seen[centre] = 1;
  for (std::size_t k = 0; k < order.size() && order.size() < count; ++k)
    for (std::uint32_t s : topo.node_shells.row(order[k]))
      for (std::uint32_t j : m.shells.nodes[s])
        if (!seen[j] && order.size() < count) seen[j] = 1, order.push_back(j);
  return seen;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "bench_deform: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--sizes") o.sizes = bench::parse_count_list("bench_deform", next());
    else if (a == "--threads") {
      o.threads.clear();
      for (std::size_t t : bench::parse_count_list("bench_deform", next())) o.threads.push_back(static_cast<int>(t));
    } else if (a == "--region") o.region = std::strtoull(next(), nullptr, 10);
    else if (a == "--runs") o.runs = std::max(1, std::atoi(next()));
    else if (a == "--json") o.json = true;
    else {
      std::cerr << "usage: bench_deform [--sizes N,N] [--region N] [--threads 1,2] [--runs N] [--json]\n";
      return 2;
    }
  }
  nlohmann::json all = nlohmann::json::array();
  bool agree_all = true;
  for (std::size_t size : o.sizes) {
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
    quality::Criteria criteria = quality::crash_preset();
    quality::set_target_size(criteria, gen->element_size);
    io::Deck deck;
    deck.model = std::move(gen->model);
    edit::Document doc(std::move(deck));
    const Model& m = doc.model();
    const Topology& topo = doc.topology();
    std::uint32_t centre = 0;
    const std::vector<std::uint8_t> selection = make_selection(m, topo, o.region, centre);
    doc.quality(criteria);  // the document's own evaluation, as the editor has it before a grab
    for (int threads : o.threads) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      const edit::DeformGrabRequest request{.selection = selection, .grab = NodeIndex(centre)};
      const std::vector<std::uint8_t> fixed = rigid_nodes(m, rigid_parts(m));
      const deform::GrabSpec spec{.selection = selection, .fixed = fixed, .origin = {NodeIndex(centre)}};
      std::size_t region_nodes = 0;
      bool free_end = false;  // whether the free-end rule (its extra marches) is in the prepare figure
      const Timing prepare = measure(o.runs, [&] {
        Result<deform::PreparedGrab> p = deform::PreparedGrab::prepare(m, topo, spec);
        if (!p) std::exit((std::cerr << p.error().to_string() << "\n", 1));
        region_nodes = p->nodes().size();
        free_end = p->free_end();
      });
      // Of which the geodesic part: the region's build and one distance field.
      std::optional<geodesic::RegionDistance> rd;
      const Timing geo_build = measure(o.runs, [&] {
        Result<geodesic::RegionDistance> b = geodesic::RegionDistance::build(m, topo, selection);
        if (!b) std::exit((std::cerr << b.error().to_string() << "\n", 1));
        rd.emplace(std::move(*b));
      });
      const NodeIndex grab_node(centre);
      const Timing geo_field = measure(o.runs, [&] { (void)rd->distances(std::span<const NodeIndex>(&grab_node, 1)); });
      std::optional<edit::DeformSession> session;
      const Timing begin = measure(o.runs, [&] {
        Result<edit::DeformSession> s = edit::DeformSession::begin(doc, request, criteria);
        if (!s) std::exit((std::cerr << s.error().to_string() << "\n", 1));
        session.emplace(std::move(*s));
      });
      // The editor keeps its session and grabs again on each press: the memory is reused.
      const Timing regrab = measure(o.runs, [&] {
        if (Status st = session->grab(doc, request, criteria); !st) std::exit((std::cerr << st.error().to_string() << "\n", 1));
      });
      const deform::WeightParams params{.basis = deform::Basis::kGaussian, .plateau = 0.2, .damping_width = 3 * gen->element_size};
      const Timing weights = measure(o.runs, [&] { (void)session->set_weights(params); });
      // Drag steps of growing length, as the mouse moves: 0.1 .. 0.1 runs element sizes.
      int step = 0;
      const Timing drag = measure(std::max(o.runs, 9), [&] {
        ++step;
        (void)session->drag({.kind = deform::MotionKind::kNormal, .distance = 0.1 * step * gen->element_size});
      });
      // The brute-force reference at the last drag's positions.
      std::vector<double> x = m.nodes.x, y = m.nodes.y, z = m.nodes.z;
      const std::span<const NodeIndex> nodes = session->grab().nodes();
      for (std::size_t k = 0; k < nodes.size(); ++k)
        x[nodes[k].value] = session->x()[k], y[nodes[k].value] = session->y()[k], z[nodes[k].value] = session->z()[k];
      quality::QualityEvaluator full;
      const Timing full_eval = measure(o.runs, [&] { full.evaluate(m, quality::NodePositions{x, y, z}, topo, criteria); });
      const std::size_t inc_failed = session->preview_quality().total().failed, full_failed = full.total().failed;
      // Float metrics of the list and batch paths may round a shell at a threshold apart.
      const bool agree = inc_failed + 2 >= full_failed && full_failed + 2 >= inc_failed;
      agree_all = agree_all && agree;
      const edit::DeformReport report = session->report();
      const Timing commit = measure(
          o.runs,
          [&] {
            Result<edit::Edit> e = session->edit(doc);
            if (!e || !doc.apply_step(std::move(*e))) std::exit((std::cerr << "commit failed\n", 1));
            doc.quality(criteria);
          },
          [&] {
            // The undo changes the positions' version: the next release needs a fresh grab.
            (void)doc.undo(), doc.quality(criteria);
            Result<edit::DeformSession> s = edit::DeformSession::begin(doc, request, criteria);
            if (!s) std::exit((std::cerr << s.error().to_string() << "\n", 1));
            session.emplace(std::move(*s));
            (void)session->set_weights(params);
            (void)session->drag({.kind = deform::MotionKind::kNormal, .distance = 0.1 * step * gen->element_size});
          });
      nlohmann::json j = {{"elements", m.shells.size()},
                          {"nodes", m.nodes.size()},
                          {"selection", std::count(selection.begin(), selection.end(), 1)},
                          {"region_nodes", region_nodes}, {"free_end", free_end},
                          {"affected_shells", report.affected_shells},
                          {"threads", threads},
                          {"prepare_ms", prepare.wall_ms}, {"prepare_cpu_ms", prepare.cpu_ms},
                          {"geodesic_build_cpu_ms", geo_build.cpu_ms}, {"geodesic_field_cpu_ms", geo_field.cpu_ms},
                          {"begin_ms", begin.wall_ms}, {"begin_cpu_ms", begin.cpu_ms},
                          {"regrab_ms", regrab.wall_ms}, {"regrab_cpu_ms", regrab.cpu_ms},
                          {"weights_ms", weights.wall_ms}, {"weights_cpu_ms", weights.cpu_ms},
                          {"drag_ms", drag.wall_ms}, {"drag_cpu_ms", drag.cpu_ms},
                          {"full_eval_ms", full_eval.wall_ms}, {"full_eval_cpu_ms", full_eval.cpu_ms},
                          {"commit_ms", commit.wall_ms}, {"commit_cpu_ms", commit.cpu_ms},
                          {"failed_incremental", inc_failed}, {"failed_full", full_failed}, {"agree", agree}};
      all.push_back(j);
      if (!o.json)
        std::printf("%8zu elements, %zu region nodes%s, %zu affected shells, %d thread%s: prepare %.1f ms (cpu %.1f; "
                    "geodesic build cpu %.1f, one field cpu %.1f), begin %.1f (cpu %.1f), grab again %.1f (cpu %.1f), weights %.2f (cpu %.2f), drag %.2f ms (cpu %.2f) vs full evaluation "
                    "%.1f (cpu %.1f), commit %.1f (cpu %.1f); failed %zu incremental / %zu full%s\n",
                    static_cast<std::size_t>(m.shells.size()), region_nodes, free_end ? " (free ends)" : "", report.affected_shells, threads,
                    threads == 1 ? "" : "s", prepare.wall_ms, prepare.cpu_ms, geo_build.cpu_ms, geo_field.cpu_ms, begin.wall_ms, begin.cpu_ms, regrab.wall_ms, regrab.cpu_ms, weights.wall_ms,
                    weights.cpu_ms, drag.wall_ms, drag.cpu_ms, full_eval.wall_ms, full_eval.cpu_ms, commit.wall_ms,
                    commit.cpu_ms, inc_failed, full_failed, agree ? "" : "  DISAGREE");
    }
  }
  if (o.json) std::cout << all.dump(1) << "\n";
  return agree_all ? 0 : 1;
}
