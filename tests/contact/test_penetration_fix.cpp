// The automatic penetration fix (core/contact/penetration_fix.h): plates at a known overlap
// separated with no shell made to fail, locked and rigid parts left bit for bit, a perforating
// plate put back on its side, the edit undone bit for bit, the generated sample's planted flange
// penetration removed, and the stops the fix must report.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <map>

#include "core/contact/penetration.h"
#include "core/contact/penetration_fix.h"
#include "core/edit/document.h"
#include "core/generate/generate.h"
#include "core/io/deck.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/topology/topology.h"
#include "core/io/deck_io.h"
#include "tests/support/test_paths.h"

using namespace mw;
using namespace mw::contact;

namespace {

std::uint32_t add_part(Model& m, Label label, double thickness) {
  Part p;
  p.label = label;
  p.title = "plate " + std::to_string(label);
  p.thickness = thickness;
  m.parts.push_back(p);
  return static_cast<std::uint32_t>(m.parts.size() - 1);
}

// A flat nx x ny plate of square cells in z = z0 from (x0, y0); returns its first node.
std::uint32_t add_plate(Model& m, std::uint32_t part, int nx, int ny, double size, double x0, double y0, double z0) {
  const auto first = static_cast<std::uint32_t>(m.nodes.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.nodes.add(static_cast<Label>(m.nodes.size() + 1), x0 + i * size, y0 + j * size, z0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const auto at = [&](int a, int b) { return first + static_cast<std::uint32_t>(b * (nx + 1) + a); };
      m.shells.add(static_cast<Label>(m.shells.size() + 1), part, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)},
                   ShellType::kQuad4);
    }
  return first;
}

// Plate 10 (t 1.2, 12 x 12 cells of 5 mm, z = 0) and plate 20 (t 2.0, 4 x 4 cells, z = gap over
// its middle): contact distance 1.6, so every node of plate 20 penetrates by 1.6 - gap.
Model two_plates(double gap) {
  Model m;
  const std::uint32_t a = add_part(m, 10, 1.2), b = add_part(m, 20, 2.0);
  add_plate(m, a, 12, 12, 5.0, 0, 0, 0);
  add_plate(m, b, 4, 4, 5.0, 20, 20, gap);
  return m;
}

std::vector<std::uint8_t> part_nodes(const Model& m, std::uint32_t part) {
  std::vector<std::uint8_t> mask(m.nodes.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == part)
      for (std::uint32_t n : m.shells.nodes[s]) mask[n] = 1;
  return mask;
}

PenetrationReport check(const Model& m, const PenetrationOptions& o = {}) {
  Result<PenetrationReport> r = check_penetrations(m, o);
  REQUIRE(r.ok());
  return std::move(*r);
}

std::size_t found(const PenetrationReport& r) { return r.nodes.size() + r.edges.size() + r.perforations.size(); }

// The result's positions written into a copy of the model.
Model moved(const Model& m, const FixResult& r) {
  Model out = m;
  for (std::size_t k = 0; k < r.nodes.size(); ++k) {
    out.nodes.x[r.nodes[k]] = r.x[k];
    out.nodes.y[r.nodes[k]] = r.y[k];
    out.nodes.z[r.nodes[k]] = r.z[k];
  }
  return out;
}

// Shells that pass the crash criteria in `before` and fail in `after` (a fresh evaluation).
std::size_t newly_failing(const Model& before, const Model& after) {
  const quality::Criteria criteria = *quality::preset_criteria("crash");
  const Topology topo = build_topology(before);
  quality::QualityEvaluator qb, qa;
  qb.evaluate(before, topo, criteria);
  qa.evaluate(after, topo, criteria);
  std::size_t n = 0;
  for (std::size_t s = 0; s < before.shells.size(); ++s)
    n += qb.status()[s] != quality::ElementStatus::kFailure && qa.status()[s] == quality::ElementStatus::kFailure;
  return n;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

FixResult fix(const Model& m, const FixParams& p = {}) {
  const Topology topo = build_topology(m);
  Result<FixResult> r = fix_penetrations(m, topo, p);
  REQUIRE(r.ok());
  return std::move(*r);
}

}  // namespace

TEST_CASE("fix: two plates at a known overlap are separated, both moving half, and no shell fails") {
  for (const double gap : {0.2, 0.9, 1.5}) {
    CAPTURE(gap);
    const Model m = two_plates(gap);
    REQUIRE(check(m).nodes.size() > 0);
    const FixResult r = fix(m);
    CHECK(r.stats.stop == FixStop::kClean);
    CHECK(found(r.after) == 0);
    CHECK(r.remaining.empty());
    CHECK(r.stats.iterations >= 1);
    CHECK(r.stats.newly_failing == 0);
    const Model after = moved(m, r);
    CHECK(found(check(after)) == 0);  // an independent check of the result
    CHECK(newly_failing(m, after) == 0);
    // Both plates are free: each takes half the push, plate 20 up, plate 10 down under it.
    const std::vector<std::uint8_t> upper = part_nodes(m, 1);
    double upper_min = 1e9, lower_max = -1e9;  // plate 10: under plate 20 (x, y in [20, 40])
    for (std::size_t i = 0; i < m.nodes.size(); ++i) {
      if (upper[i]) upper_min = std::min(upper_min, after.nodes.z[i]);
      else if (m.nodes.x[i] >= 20 && m.nodes.x[i] <= 40 && m.nodes.y[i] >= 20 && m.nodes.y[i] <= 40)
        lower_max = std::max(lower_max, after.nodes.z[i]);
    }
    const double depth = 1.6 - gap;
    CHECK(upper_min > gap + 0.4 * depth);
    CHECK(lower_max < -0.4 * depth);
    CHECK(upper_min - lower_max >= 1.6);
    // The fall-off is smooth: nodes beyond its radius from plate 20's shadow stay bit for bit.
    CHECK(same_bits(after.nodes.z[0], 0.0));
    CHECK(r.stats.falloff > 0);
  }
}

TEST_CASE("fix: a locked plate stays bit for bit and the other takes the whole push") {
  const Model m = two_plates(0.9);
  const std::vector<std::uint8_t> lower = part_nodes(m, 0);
  FixParams p;
  p.lock = lower;
  const FixResult r = fix(m, p);
  CHECK(r.stats.stop == FixStop::kClean);
  CHECK(found(r.after) == 0);
  for (std::uint32_t n : r.nodes) CHECK_FALSE(lower[n]);
  const Model after = moved(m, r);
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (lower[i]) {
      CHECK(same_bits(after.nodes.x[i], m.nodes.x[i]));
      CHECK(same_bits(after.nodes.y[i], m.nodes.y[i]));
      CHECK(same_bits(after.nodes.z[i], m.nodes.z[i]));
    } else {
      CHECK(after.nodes.z[i] >= 1.6);  // plate 20 alone moved the full depth (plus the margin)
    }
  CHECK(r.stats.held_nodes == 13 * 13);
}

TEST_CASE("fix: a rigid part is held by default and moves when unlocked") {
  Model m = two_plates(0.9);
  m.parts[0].material_index = m.materials.add(7, "*MAT_RIGID");
  const FixResult r = fix(m);
  CHECK(found(r.after) == 0);
  const std::vector<std::uint8_t> lower = part_nodes(m, 0);
  for (std::uint32_t n : r.nodes) CHECK_FALSE(lower[n]);
  CHECK(r.stats.rigid_held == 13 * 13);
  FixParams p;
  p.unlock = lower;
  const FixResult u = fix(m, p);
  CHECK(found(u.after) == 0);
  bool lower_moved = false;
  for (std::uint32_t n : u.nodes) lower_moved = lower_moved || lower[n];
  CHECK(lower_moved);
}

TEST_CASE("fix: a perforating plate goes back to its side") {
  // Plate 20 lies 1.0 above plate 10 (penetrating: contact distance 1.6) with a dent of its four
  // middle nodes through plate 10 to z = -0.5: its side is + (all its other nodes), so the dent
  // goes back up and plate 20 ends wholly above plate 10 at the contact distance.
  Model m;
  const std::uint32_t a = add_part(m, 10, 1.2), b = add_part(m, 20, 2.0);
  add_plate(m, a, 12, 12, 5.0, 0, 0, 0);
  const std::uint32_t first = add_plate(m, b, 6, 6, 5.0, 15, 15, 1.0);
  for (int j : {2, 3})
    for (int i : {2, 3}) m.nodes.z[first + static_cast<std::uint32_t>(j * 7 + i)] = -0.5;
  PenetrationOptions o;
  const PenetrationReport before = check(m, o);
  REQUIRE(before.perforations.size() > 0);
  FixParams p;
  const std::vector<std::uint8_t> lower = part_nodes(m, a);
  p.lock = lower;  // plate 10 stays: the side decision alone brings plate 20 back
  const FixResult r = fix(m, p);
  CHECK(r.stats.perforation_iterations >= 1);
  CHECK(r.after.perforations.empty());
  CHECK(found(r.after) == 0);
  const Model after = moved(m, r);
  const std::vector<std::uint8_t> upper = part_nodes(m, b);
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (upper[i]) CHECK(after.nodes.z[i] >= 1.6);
  CHECK(r.stats.newly_failing == 0);
  CHECK(newly_failing(m, after) == 0);
}

TEST_CASE("fix: a perforation with both plates free ends clean on the same sides") {
  Model m;
  const std::uint32_t a = add_part(m, 10, 1.2), b = add_part(m, 20, 2.0);
  add_plate(m, a, 12, 12, 5.0, 0, 0, 0);
  const std::uint32_t first = add_plate(m, b, 6, 6, 5.0, 15, 15, 1.0);
  m.nodes.z[first + 3 * 7 + 3] = -0.8;  // one node of plate 20 through plate 10
  const FixResult r = fix(m);
  CHECK(r.stats.perforation_iterations >= 1);
  CHECK(found(r.after) == 0);
  const Model after = moved(m, r);
  CHECK(found(check(after)) == 0);
  // Plate 20 stays above plate 10 everywhere: the dented node is back above the node below it.
  const std::uint32_t below = static_cast<std::uint32_t>(6 * 13 + 6);  // plate 10's node at (30, 30)
  CHECK(after.nodes.z[first + 3 * 7 + 3] - after.nodes.z[below] >= 1.6 - 1e-9);
  CHECK(newly_failing(m, after) == 0);
}

TEST_CASE("fix: a smaller fraction takes more iterations and ends the same way") {
  const Model m = two_plates(0.2);
  FixParams p;
  p.fraction = 0.3;
  p.max_iterations = 40;
  const FixResult r = fix(m, p);
  CHECK(r.stats.stop == FixStop::kClean);
  CHECK(r.stats.iterations > fix(m).stats.iterations);
  CHECK(found(check(moved(m, r))) == 0);
}

TEST_CASE("fix: as an edit of the document, applied and undone bit for bit") {
  io::Deck deck;
  deck.model = two_plates(0.5);
  edit::Document doc(std::move(deck));
  const Model input = doc.model();
  FixResult r;
  Result<edit::Edit> e = fix_penetrations_edit(doc, {}, &r);
  REQUIRE(e.ok());
  REQUIRE_FALSE(e->empty());
  CHECK(e->description.rfind("fix penetrations", 0) == 0);
  REQUIRE(doc.apply_step(std::move(*e)).ok());
  CHECK(found(check(doc.model())) == 0);
  REQUIRE(doc.undo().ok());
  const Model& back = doc.model();
  CHECK(std::memcmp(back.nodes.x.data(), input.nodes.x.data(), input.nodes.x.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(back.nodes.y.data(), input.nodes.y.data(), input.nodes.y.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(back.nodes.z.data(), input.nodes.z.data(), input.nodes.z.size() * sizeof(double)) == 0);
  REQUIRE(doc.redo().ok());
  CHECK(found(check(doc.model())) == 0);
}

TEST_CASE("fix: the generated sample's planted flange penetration is found and removed, no shell made to fail") {
  generate::Options o;
  o.preset = generate::Preset::kSample;
  Result<generate::Generated> g = generate::generate(o);
  REQUIRE(g.ok());
  const Model& m = g->model;
  const PenetrationReport before = check(m);
  REQUIRE(before.nodes.size() > 0);
  double deepest = 0;
  for (const PartPairSummary& s : before.pairs) deepest = std::max(deepest, s.max_depth);
  CHECK(std::abs(deepest - g->penetration) < 1e-6);  // the planted 0.2 mm
  const FixResult r = fix(m);
  CHECK(r.stats.stop == FixStop::kClean);
  CHECK(found(r.after) == 0);
  CHECK(r.stats.newly_failing == 0);
  const Model after = moved(m, r);
  CHECK(found(check(after)) == 0);
  CHECK(newly_failing(m, after) == 0);
  CHECK(r.stats.max_displacement < 1.0);  // a local push, not a reshaped part
}

TEST_CASE("fix: with both parts locked the fix stops at once and says why") {
  const Model m = two_plates(0.9);
  std::vector<std::uint8_t> all(m.nodes.size(), 1);
  FixParams p;
  p.lock = all;
  const FixResult r = fix(m, p);
  CHECK(r.stats.stop == FixStop::kNoProgress);
  CHECK(r.nodes.empty());
  CHECK(r.stats.iterations == 0);
  REQUIRE(r.remaining.size() == found(r.after));
  REQUIRE_FALSE(r.remaining.empty());
  for (const RemainingItem& item : r.remaining) CHECK(item.reason == RemainReason::kLockedBothSides);
  CHECK(r.remaining_by_reason[static_cast<std::size_t>(RemainReason::kLockedBothSides)] == r.remaining.size());
}

TEST_CASE("fix: the iteration limit and a guard that holds the push back are reported") {
  // No iteration allowed: what the check finds is left at the limit.
  const Model m = two_plates(0.9);
  FixParams p;
  p.max_iterations = 0;
  const FixResult r = fix(m, p);
  CHECK(r.stats.stop == FixStop::kIterationLimit);
  CHECK(r.nodes.empty());
  for (const RemainingItem& item : r.remaining) CHECK(item.reason == RemainReason::kIterationLimit);

  // A pointlike bump deep into a locked plate with a fall-off of one edge: the push would
  // crush the shells around it; the guard holds it back and says so.
  Model bump;
  const std::uint32_t a = add_part(bump, 10, 1.2), b = add_part(bump, 20, 2.0);
  add_plate(bump, a, 12, 12, 5.0, 0, 0, 0);
  const std::uint32_t first = add_plate(bump, b, 4, 4, 5.0, 20, 20, 3.0);
  bump.nodes.z[first + 12] = 0.5;  // the middle node of plate 20, 1.1 deep
  FixParams q;
  const std::vector<std::uint8_t> lower = part_nodes(bump, a);
  q.lock = lower;
  q.falloff = 1.0;
  q.margin = 40.0;  // an absurd clearance: 40 mm up over one 5 mm cell folds the shells around it
  const FixResult h = fix(bump, q);
  CHECK(h.stats.guard_pulled_back > 0);
  CHECK(h.stats.newly_failing == 0);
  CHECK(newly_failing(bump, moved(bump, h)) == 0);
}

TEST_CASE("fix: bad parameters are refused") {
  const Model m = two_plates(0.9);
  const Topology topo = build_topology(m);
  FixParams p;
  p.fraction = 0;
  CHECK(fix_penetrations(m, topo, p).error().code == ErrorCode::kInvalidArgument);
  p = {};
  p.falloff = -1;
  CHECK_FALSE(fix_penetrations(m, topo, p).ok());
  p = {};
  p.max_iterations = -1;
  CHECK_FALSE(fix_penetrations(m, topo, p).ok());
  p = {};
  std::vector<std::uint8_t> short_mask(3, 1);
  p.lock = short_mask;
  CHECK_FALSE(fix_penetrations(m, topo, p).ok());
}

TEST_CASE("parts_of_nodes: a part is named when every node of its shells is") {
  const Model m = two_plates(0.9);
  std::vector<std::uint8_t> mask = part_nodes(m, 1);
  std::vector<PartIndex> parts = parts_of_nodes(m, mask);
  REQUIRE(parts.size() == 1);
  CHECK(parts[0].value == 1);
  mask[m.shells.nodes[m.shells.size() - 1][0]] = 0;
  CHECK(parts_of_nodes(m, mask).empty());
  CHECK(parts_of_nodes(m, std::vector<std::uint8_t>(m.nodes.size(), 1)).size() == 2);
}

TEST_CASE("fix: an edge-to-edge contact that no node sees is opened, both strips moving apart") {
  // Two perpendicular vertical strips (t 1.0 each) whose edges cross 0.5 apart: the contact
  // distance is 1.0, no node is within it of the other strip, so only the edge pair is found.
  Model m;
  const std::uint32_t a = add_part(m, 1, 1.0), b = add_part(m, 2, 1.0);
  for (int k = 0; k <= 1; ++k)
    for (int i = 0; i <= 4; ++i) m.nodes.add(static_cast<Label>(100 + k * 5 + i), 5.0 * i, 0, -5.0 + 5 * k);
  for (int i = 0; i < 4; ++i) {
    const auto i0 = static_cast<std::uint32_t>(i);
    m.shells.add(static_cast<Label>(10 + i), a, {i0, i0 + 1, i0 + 6, i0 + 5}, ShellType::kQuad4);
  }
  const auto first = static_cast<std::uint32_t>(m.nodes.size());
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= 5; ++j) m.nodes.add(static_cast<Label>(200 + k * 6 + j), 12.5, -12.5 + 5 * j, 0.5 + 5 * k);
  for (int j = 0; j < 5; ++j) {
    const std::uint32_t j0 = first + static_cast<std::uint32_t>(j);
    m.shells.add(static_cast<Label>(20 + j), b, {j0, j0 + 1, j0 + 7, j0 + 6}, ShellType::kQuad4);
  }
  const PenetrationReport before = check(m);
  REQUIRE(before.nodes.empty());
  REQUIRE(before.edges.size() == 1);
  const FixResult r = fix(m);
  CHECK(r.stats.stop == FixStop::kClean);
  CHECK(found(r.after) == 0);
  CHECK(r.stats.pushed_nodes == 4);  // the two edges' end nodes
  const Model after = moved(m, r);
  CHECK(found(check(after)) == 0);
  CHECK(newly_failing(m, after) == 0);
  // Strip a's top edge went down and strip b's bottom edge up: the gap between them is at
  // least the contact distance where they cross.
  const EdgeContact& e = before.edges[0];
  const double down = std::max(after.nodes.z[e.edge[0].value], after.nodes.z[e.edge[1].value]);
  const double up = std::min(after.nodes.z[e.other_edge[0].value], after.nodes.z[e.other_edge[1].value]);
  CHECK(down < 0.0);
  CHECK(up > 0.5);
  CHECK(up - down >= 1.0);

  // Strip a locked: strip b takes the whole push and a stays bit for bit.
  FixParams p;
  const std::vector<std::uint8_t> lock_a = part_nodes(m, a);
  p.lock = lock_a;
  const FixResult l = fix(m, p);
  CHECK(found(l.after) == 0);
  const Model locked = moved(m, l);
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (lock_a[i]) CHECK(same_bits(locked.nodes.z[i], m.nodes.z[i]));
  CHECK(std::min(locked.nodes.z[e.other_edge[0].value], locked.nodes.z[e.other_edge[1].value]) >= 1.0);
}

TEST_CASE("fix: mid-side nodes of second-order shells follow their edges and are not checked themselves") {
  // Plate 20 as 8-node quads (CQUAD8 / S8R) 0.5 over plate 10 (contact distance 1.6), each
  // mid-side node at its edge's middle. The check judges the corners' flat shells, so the
  // mid-side nodes add no records; after the fix every mid-side node is still at its edge's
  // middle (it moved with the mean of its corners) and nothing is left.
  Model m = two_plates(0.5);
  const std::size_t lower_shells = 12 * 12;
  m.shells.midside.assign(m.shells.size(), {kNoIndex, kNoIndex, kNoIndex, kNoIndex});
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
  for (std::size_t s = lower_shells; s < m.shells.size(); ++s) {
    m.shells.type[s] = ShellType::kQuad8;
    for (int e = 0; e < 4; ++e) {
      std::uint32_t u = m.shells.nodes[s][e], v = m.shells.nodes[s][(e + 1) % 4];
      if (u > v) std::swap(u, v);
      auto [it, fresh] = mid.try_emplace({u, v}, 0u);
      if (fresh)
        it->second = m.nodes.add(static_cast<Label>(m.nodes.size() + 1), 0.5 * (m.nodes.x[u] + m.nodes.x[v]),
                                 0.5 * (m.nodes.y[u] + m.nodes.y[v]), 0.5 * (m.nodes.z[u] + m.nodes.z[v]));
      m.shells.midside[s][e] = it->second;
    }
  }
  const Model first_order = two_plates(0.5);
  const PenetrationReport before = check(m);
  CHECK(before.nodes.size() == check(first_order).nodes.size());
  CHECK(before.checked_nodes == check(first_order).checked_nodes);
  const FixResult r = fix(m);
  CHECK(r.stats.stop == FixStop::kClean);
  CHECK(found(r.after) == 0);
  const Model after = moved(m, r);
  CHECK(found(check(after)) == 0);
  CHECK(newly_failing(m, after) == 0);
  std::size_t mids_moved = 0;
  for (const auto& [edge, n] : mid) {
    const std::uint32_t u = edge.first, v = edge.second;
    CHECK(std::abs(after.nodes.x[n] - 0.5 * (after.nodes.x[u] + after.nodes.x[v])) < 1e-9);
    CHECK(std::abs(after.nodes.y[n] - 0.5 * (after.nodes.y[u] + after.nodes.y[v])) < 1e-9);
    CHECK(std::abs(after.nodes.z[n] - 0.5 * (after.nodes.z[u] + after.nodes.z[v])) < 1e-9);
    mids_moved += !same_bits(after.nodes.z[n], m.nodes.z[n]);
  }
  CHECK(mids_moved == mid.size());  // the whole plate 20 went up, its mid-side nodes with it
}

TEST_CASE("fix: never ends worse than it found a real deck (W1000BOstat: stiffeners cross the skin by design)") {
  // Pushing one crossing back makes others there; after 10 iterations the last state has more
  // perforations than the input, so the fix keeps the best state it saw (here the input).
  auto d = io::read_deck(test::model_path("nastran/W1000BOstat.dat"));
  REQUIRE(d.ok());
  const Model& m = d->model;
  const FixResult r = fix(m);
  REQUIRE(r.before.perforations.size() > 0);
  CHECK(r.after.perforations.size() <= r.before.perforations.size());
  CHECK(r.stats.stop == FixStop::kKeptBest);
  CHECK(fix_stop_name(r.stats.stop) == "kept the best state");
  // The result is what it says: an independent check of the returned positions.
  const PenetrationReport again = check(moved(m, r));
  CHECK(again.perforations.size() == r.after.perforations.size());
  CHECK(again.nodes.size() == r.after.nodes.size());
  CHECK(again.edges.size() == r.after.edges.size());
  CHECK(r.stats.newly_failing == 0);
  CHECK(r.remaining.size() == found(r.after));
}
