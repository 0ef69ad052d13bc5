// Undo/redo of node moves through the Document (issue #14): apply (validate every old value,
// write, record), undo and redo of one MoveNodes edit of 1e4, 1e5 and 1e6 nodes on a quad grid
// of about 1e6 nodes, against a brute-force history in the same run that snapshots the whole
// position arrays per step (copy all x, y, z before the move; undo and redo copy them back).
// Prints the median and minimum wall time of several runs (after one untimed warm-up each), nodes per second and the history's
// bytes per moved node (edit.h: 52 at most). The edit path is serial (one thread).
// Usage: bench_history [--runs N] [--side S]   (S x S quads, default 1000)
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <vector>

#include "core/edit/document.h"
#include "tests/topology/mesh_builders.h"

namespace {

struct Samples {
  double median_ms = 0, min_ms = 0;
};

Samples summarize(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms.front()};
}

double ms_of(const std::function<void()>& work) {
  const auto t0 = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Every stride-th node moved by a small offset.
mw::edit::Edit move_edit(const mw::Model& m, std::size_t count) {
  mw::edit::Edit e;
  e.description = "move";
  auto& c = std::get<mw::edit::MoveNodes>(e.changes.emplace_back(mw::edit::MoveNodes{}));
  const std::size_t stride = std::max<std::size_t>(1, m.nodes.size() / count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t i = static_cast<std::uint32_t>((k * stride) % m.nodes.size());
    c.nodes.push_back(mw::NodeIndex(i));
    c.old_x.push_back(m.nodes.x[i]);
    c.old_y.push_back(m.nodes.y[i]);
    c.old_z.push_back(m.nodes.z[i]);
    c.new_x.push_back(m.nodes.x[i] + 0.125);
    c.new_y.push_back(m.nodes.y[i] - 0.0625);
    c.new_z.push_back(m.nodes.z[i] + 0.25);
  }
  return e;
}

// The brute-force twin: each step keeps copies of the whole position arrays before and after.
struct SnapshotHistory {
  std::vector<std::vector<double>> before_x, before_y, before_z, after_x, after_y, after_z;
  void apply(mw::Model& m, const mw::edit::MoveNodes& c) {
    before_x.push_back(m.nodes.x);
    before_y.push_back(m.nodes.y);
    before_z.push_back(m.nodes.z);
    for (std::size_t k = 0; k < c.nodes.size(); ++k) {
      const std::uint32_t i = c.nodes[k].value;
      m.nodes.x[i] = c.new_x[k];
      m.nodes.y[i] = c.new_y[k];
      m.nodes.z[i] = c.new_z[k];
    }
    after_x.push_back(m.nodes.x);
    after_y.push_back(m.nodes.y);
    after_z.push_back(m.nodes.z);
  }
  void undo(mw::Model& m) {
    m.nodes.x = before_x.back();
    m.nodes.y = before_y.back();
    m.nodes.z = before_z.back();
  }
  void redo(mw::Model& m) {
    m.nodes.x = after_x.back();
    m.nodes.y = after_y.back();
    m.nodes.z = after_z.back();
  }
  void clear() {
    for (auto* v : {&before_x, &before_y, &before_z, &after_x, &after_y, &after_z}) v->clear();
  }
  std::size_t bytes() const { return before_x.size() * 6 * (before_x.empty() ? 0 : before_x[0].size()) * sizeof(double); }
};

}  // namespace

int main(int argc, char** argv) {
  int runs = 7;
  std::uint32_t side = 1000;
  for (int a = 1; a + 1 < argc; a += 2) {
    if (std::strcmp(argv[a], "--runs") == 0) runs = std::max(1, std::atoi(argv[a + 1]));
    if (std::strcmp(argv[a], "--side") == 0) side = static_cast<std::uint32_t>(std::max(10, std::atoi(argv[a + 1])));
  }
  mw::io::Deck deck;
  deck.model = mw::test::grid_model(side, side);
  const std::size_t nodes = deck.model.nodes.size();
  mw::Model brute_model = deck.model;
  // The edit path alone: no original surface fitted before the first move.
  mw::edit::Document doc(std::move(deck), {.keep_original_surface = false});
  std::printf("model: %zu nodes, %zu quads; edit path serial (1 thread; TBB default %d); %d runs\n", nodes,
              doc.model().shells.size(), tbb::info::default_concurrency(), runs);
  std::printf("%9s | %-10s | %9s %9s | %9s %9s | %9s %9s | %10s | %12s %12s\n", "moved", "history", "apply ms", "min",
              "undo ms", "min", "redo ms", "min", "Mnodes/s", "bytes/node", "step bytes");
  for (const std::size_t count : {std::size_t{10000}, std::size_t{100000}, std::size_t{1000000}}) {
    if (count > nodes) continue;
    const mw::edit::Edit e = move_edit(doc.model(), count);
    std::vector<double> apply_ms, undo_ms, redo_ms;
    double per_node = 0, step_bytes = 0;
    {
      mw::edit::Edit warm = e;  // warm-up, untimed, as for the snapshots
      if (!doc.apply_step(std::move(warm)).ok() || !doc.undo().ok()) std::abort();
    }
    for (int r = 0; r < runs; ++r) {
      mw::edit::Edit copy = e;  // apply_step takes the edit; the copy is not timed
      apply_ms.push_back(ms_of([&] {
        if (!doc.apply_step(std::move(copy)).ok()) std::abort();
      }));
      step_bytes = static_cast<double>(doc.history().bytes());
      per_node = step_bytes / static_cast<double>(count);
      undo_ms.push_back(ms_of([&] {
        if (!doc.undo().ok()) std::abort();
      }));
      redo_ms.push_back(ms_of([&] {
        if (!doc.redo().ok()) std::abort();
      }));
      if (!doc.undo().ok()) std::abort();  // back to the grid; the next apply drops the redo step
    }
    const Samples a = summarize(apply_ms), u = summarize(undo_ms), d = summarize(redo_ms);
    std::printf("%9zu | %-10s | %9.3f %9.3f | %9.3f %9.3f | %9.3f %9.3f | %10.1f | %12.1f %12.0f\n", count, "document",
                a.median_ms, a.min_ms, u.median_ms, u.min_ms, d.median_ms, d.min_ms,
                static_cast<double>(count) / a.median_ms / 1e3, per_node, step_bytes);

    SnapshotHistory brute;
    const auto& c = std::get<mw::edit::MoveNodes>(e.changes[0]);
    apply_ms.clear();
    undo_ms.clear();
    redo_ms.clear();
    brute.apply(brute_model, c);  // warm-up, untimed: the allocator's first pages of the snapshots
    brute.undo(brute_model);
    for (int r = 0; r < runs; ++r) {
      brute.clear();
      apply_ms.push_back(ms_of([&] { brute.apply(brute_model, c); }));
      undo_ms.push_back(ms_of([&] { brute.undo(brute_model); }));
      redo_ms.push_back(ms_of([&] { brute.redo(brute_model); }));
      brute.undo(brute_model);
      step_bytes = static_cast<double>(brute.bytes());
    }
    // Both histories must agree on the result.
    if (brute_model.nodes.x != doc.model().nodes.x) std::abort();
    const Samples ba = summarize(apply_ms), bu = summarize(undo_ms), bd = summarize(redo_ms);
    std::printf("%9zu | %-10s | %9.3f %9.3f | %9.3f %9.3f | %9.3f %9.3f | %10.1f | %12.1f %12.0f\n", count, "snapshots",
                ba.median_ms, ba.min_ms, bu.median_ms, bu.min_ms, bd.median_ms, bd.min_ms,
                static_cast<double>(count) / ba.median_ms / 1e3, step_bytes / static_cast<double>(count), step_bytes);
  }
  return 0;
}
