// Undo/redo against a replayed reference, the memory cap, and the compare functions.
#include <doctest/doctest.h>

#include <cmath>

#include "core/edit/document.h"
#include "core/edit/history.h"
#include "tests/edit/edit_test_support.h"

namespace mw {
namespace {

// Hundreds of random steps: new edits (every kind, composite), undo and redo at random. After
// each step the document must equal the reference state at the cursor bit for bit, and at the
// end a fresh document that replays the kept line from the start reaches the same state.
TEST_CASE("history: random undo/redo sequences match a replayed reference") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    edit::Document doc = test::small_document({.keep_original_surface = false});
    test::RandomEdits gen(seed);
    std::mt19937_64 rng(seed * 7919);
    std::vector<test::Snapshot> line{test::snapshot(doc)};
    std::vector<edit::Edit> edits;  // edits[k] leads from line[k] to line[k + 1]
    std::size_t cursor = 0, removals = 0, appends = 0, composite = 0;
    for (int step = 0; step < 300; ++step) {
      const int what = static_cast<int>(rng() % 10);
      if (what < 2 && doc.can_undo()) {
        REQUIRE(doc.undo().ok());
        --cursor;
      } else if (what < 4 && doc.can_redo()) {
        REQUIRE(doc.redo().ok());
        ++cursor;
      } else {
        edit::Edit e = gen.next(doc);
        composite += e.changes.size() > 1;
        for (const edit::Change& c : e.changes)
          if (const auto* a = std::get_if<edit::AppendNodes>(&c)) (a->remove ? removals : appends) += 1;
        auto r = doc.apply(e);
        REQUIRE_MESSAGE(r.ok(), r.error().to_string());
        line.resize(cursor + 1);
        edits.resize(cursor);
        edits.push_back(std::move(e));
        line.push_back(test::snapshot(doc));
        ++cursor;
      }
      REQUIRE(doc.history().undo_count() == cursor);
      REQUIRE(doc.history().redo_count() == line.size() - 1 - cursor);
      REQUIRE(test::snapshot(doc) == line[cursor]);
      // Derived data follows the versions: a topology built now matches a fresh build.
      if (step % 50 == 0) {
        const Topology& t = doc.topology();
        const Topology fresh = build_topology(doc.model());
        CHECK(t.edge_nodes == fresh.edge_nodes);
        CHECK(t.node_shells.items == fresh.node_shells.items);
      }
    }
    CHECK(removals > 3);
    CHECK(appends > 3);
    CHECK(composite > 10);
    // Replay the kept line up to the cursor on a fresh document.
    edit::Document replay = test::small_document({.keep_original_surface = false});
    for (std::size_t k = 0; k < cursor; ++k) REQUIRE(replay.apply(edits[k]).ok());
    CHECK(test::snapshot(replay) == test::snapshot(doc));
    // Undo everything: back to the model as opened, bit for bit.
    while (doc.can_undo()) REQUIRE(doc.undo().ok());
    CHECK(test::snapshot(doc) == line[0]);
  }
}

TEST_CASE("history: a new edit clears the redo list") {
  edit::Document doc = test::small_document({.keep_original_surface = false});
  const Nodes& n = doc.model().nodes;
  for (int k = 0; k < 3; ++k) {
    const NodeIndex i(static_cast<std::uint32_t>(k));
    const double x = n.x[i.value] + 1, y = n.y[i.value], z = n.z[i.value];
    auto e = edit::move_nodes_edit(doc, std::span(&i, 1), std::span(&x, 1), std::span(&y, 1), std::span(&z, 1));
    REQUIRE(doc.apply(*e).ok());
  }
  REQUIRE(doc.undo().ok());
  REQUIRE(doc.undo().ok());
  CHECK(doc.history().redo_count() == 2);
  const NodeIndex i(7);
  const double x = 5, y = 6, z = 7;
  REQUIRE(doc.apply(*edit::move_nodes_edit(doc, std::span(&i, 1), std::span(&x, 1), std::span(&y, 1), std::span(&z, 1))).ok());
  CHECK(!doc.can_redo());
  CHECK(doc.history().undo_count() == 2);
  CHECK(!doc.redo().ok());
}

edit::Edit shift_all(const edit::Document& doc, double dx) {
  const Nodes& n = doc.model().nodes;
  std::vector<NodeIndex> idx;
  std::vector<double> x, y, z;
  for (std::uint32_t i = 0; i < n.size(); ++i) {
    idx.push_back(NodeIndex(i));
    x.push_back(n.x[i] + dx);
    y.push_back(n.y[i] * 1.0001);
    z.push_back(n.z[i]);
  }
  auto e = edit::move_nodes_edit(doc, idx, x, y, z, "shift");
  REQUIRE(e.ok());
  return std::move(*e);
}

TEST_CASE("history: the memory cap drops the oldest steps and says so") {
  edit::Document probe = test::small_document({.keep_original_surface = false});
  const std::size_t step_bytes = edit::edit_bytes(shift_all(probe, 1.0));
  CHECK(step_bytes >= 52 * probe.model().nodes.size());
  CHECK(step_bytes <= 52 * probe.model().nodes.size() + 64);  // + the description
  edit::Document doc = test::small_document({.history_bytes = 3 * step_bytes + step_bytes / 2, .keep_original_surface = false});
  const test::Snapshot start = test::snapshot(doc);
  std::vector<test::Snapshot> states{start};
  std::size_t dropped = 0;
  for (int k = 0; k < 5; ++k) {
    auto r = doc.apply_step(shift_all(doc, 0.5 + k));
    REQUIRE(r.ok());
    dropped += r->dropped.steps;
    if (r->dropped.steps > 0) CHECK(r->message.find("dropped the 1 oldest undo step") != std::string::npos);
    states.push_back(test::snapshot(doc));
  }
  CHECK(dropped == 2);
  CHECK(doc.history().undo_count() == 3);
  CHECK(doc.history().bytes() <= doc.history().cap());
  for (int k = 0; k < 3; ++k) REQUIRE(doc.undo().ok());
  CHECK(!doc.can_undo());
  CHECK(test::snapshot(doc) == states[2]);  // the oldest kept state
  // Lowering the cap drops more (the redo side's farthest once the undo side is empty).
  const edit::HistoryDrop d = doc.set_history_limit(step_bytes + 1);
  CHECK(d.steps == 2);
  CHECK(doc.history().redo_count() == 1);
  // A single step larger than the cap is applied, but cannot be undone.
  edit::Document tiny = test::small_document({.history_bytes = 100, .keep_original_surface = false});
  auto r = tiny.apply_step(shift_all(tiny, 1.0));
  REQUIRE(r.ok());
  CHECK(r->dropped.dropped_newest);
  CHECK(r->message.find("cannot be undone") != std::string::npos);
  CHECK(!tiny.can_undo());
}

TEST_CASE("history: positions of earlier and later states, and the displacement between them") {
  edit::Document doc = test::small_document({.keep_original_surface = false});
  const std::uint64_t s0 = doc.history().current_state();
  const std::vector<double> x0 = doc.model().nodes.x, y0 = doc.model().nodes.y, z0 = doc.model().nodes.z;
  REQUIRE(doc.apply(shift_all(doc, 0.25)).ok());
  const std::uint64_t s1 = doc.history().current_state();
  const std::vector<double> x1 = doc.model().nodes.x;
  // A node appended, then moved: states with different node counts.
  edit::AppendNodes an;
  an.first = NodeIndex(static_cast<std::uint32_t>(doc.model().nodes.size()));
  an.label = {77777777};
  an.x = {1.0};
  an.y = {2.0};
  an.z = {3.0};
  an.flags = {0};
  REQUIRE(doc.apply(edit::Edit{"add", {an}}).ok());
  REQUIRE(doc.apply(shift_all(doc, -1.0)).ok());
  const std::uint64_t s3 = doc.history().current_state();
  const test::Snapshot now = test::snapshot(doc);

  auto p0 = doc.positions_at(s0);
  REQUIRE(p0.ok());
  CHECK(test::bytes_of(p0->x) == test::bytes_of(x0));
  CHECK(test::bytes_of(p0->y) == test::bytes_of(y0));
  CHECK(test::bytes_of(p0->z) == test::bytes_of(z0));
  CHECK(test::snapshot(doc) == now);  // nothing changed
  auto d = doc.displacement(s0, s1);
  REQUIRE(d.ok());
  REQUIRE(d->size() == x0.size());
  for (std::size_t i = 0; i < x0.size(); i += 17) {
    const double dx = x1[i] - x0[i], dy = y0[i] * 1.0001 - y0[i];
    CHECK((*d)[i] == doctest::Approx(std::sqrt(dx * dx + dy * dy)).epsilon(1e-12));
  }
  // Back at s1 by undo: s3 is now a redo state, reached forward.
  REQUIRE(doc.undo().ok());
  REQUIRE(doc.undo().ok());
  CHECK(test::bytes_of(doc.model().nodes.x) == test::bytes_of(x1));
  auto p3 = doc.positions_at(s3);
  REQUIRE(p3.ok());
  CHECK(p3->x.size() == x0.size() + 1);
  REQUIRE(doc.redo().ok());
  REQUIRE(doc.redo().ok());
  CHECK(test::bytes_of(p3->x) == test::bytes_of(doc.model().nodes.x));
  CHECK(!doc.positions_at(987654321).ok());
}

}  // namespace
}  // namespace mw
