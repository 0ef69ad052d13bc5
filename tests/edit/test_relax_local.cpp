// Relaxation after release (core/edit/relax_local.h, issue #15): the local relaxation equals
// relax() over the whole model restricted to region + margin, bit for bit and for any thread
// count; nothing outside moves; no shell newly fails; deform + relax folded into one step
// undoes bit for bit and recovers from the journal.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/edit/journal.h"
#include "core/edit/relax_operation.h"
#include "core/edit/relax_local.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/topology/topology.h"
#include "tests/edit/edit_test_support.h"
#include "tests/journal/journal_support.h"
#include "tests/support/test_paths.h"

namespace mw {
namespace {

// The sample assembly at 5 mm, clean.
edit::Document sample_document(edit::DocumentOptions options = {.keep_original_surface = false}) {
  io::Deck deck;
  deck.model = test::small_model(generate::Preset::kSample, 5.0, 0.0);
  return edit::Document(std::move(deck), options);
}

// `count` nodes in element rings around node `centre`.
std::vector<NodeIndex> ring_region(edit::Document& doc, std::uint32_t centre, std::size_t count) {
  const Model& m = doc.model();
  const Topology& topo = doc.topology();
  std::vector<std::uint8_t> seen(m.nodes.size(), 0);
  std::vector<std::uint32_t> order = {centre};
  seen[centre] = 1;
  for (std::size_t k = 0; k < order.size() && order.size() < count; ++k)
    for (std::uint32_t s : topo.node_shells.row(order[k]))
      for (std::uint32_t j : m.shells.nodes[s])
        if (!seen[j] && order.size() < count) seen[j] = 1, order.push_back(j);
  std::vector<NodeIndex> out;
  for (std::uint32_t i : order) out.push_back(NodeIndex(i));
  return out;
}

// A deformation as the deform operation leaves one: the region's nodes pushed along z by a
// cosine bump of height h (deck unit) around the first node, as one MoveNodes edit.
edit::Edit bump_edit(const edit::Document& doc, std::span<const NodeIndex> region, double h) {
  const Nodes& n = doc.model().nodes;
  const std::uint32_t c = region[0].value;
  double radius = 0;
  for (NodeIndex i : region) radius = std::max(radius, std::hypot(n.x[i.value] - n.x[c], n.y[i.value] - n.y[c], n.z[i.value] - n.z[c]));
  std::vector<double> x, y, z;
  for (NodeIndex i : region) {
    const double d = std::hypot(n.x[i.value] - n.x[c], n.y[i.value] - n.y[c], n.z[i.value] - n.z[c]);
    const double w = 0.5 * (1 + std::cos(std::numbers::pi * std::min(1.0, d / radius)));
    x.push_back(n.x[i.value] + 0.3 * h * w);
    y.push_back(n.y[i.value]);
    z.push_back(n.z[i.value] + h * w);
  }
  auto e = edit::move_nodes_edit(doc, region, x, y, z, "deform");
  REQUIRE(e.ok());
  return std::move(*e);
}

// Region + margin as relax_local_edit grows it: element rings.
std::vector<std::uint8_t> grown(const edit::Document& doc, const Topology& topo, std::span<const NodeIndex> region, int rings) {
  const Model& m = doc.model();
  std::vector<std::uint8_t> in(m.nodes.size(), 0);
  std::vector<std::uint32_t> ring;
  for (NodeIndex i : region) in[i.value] = 1, ring.push_back(i.value);
  for (int r = 0; r < rings; ++r) {
    std::vector<std::uint32_t> next;
    for (std::uint32_t i : ring)
      for (std::uint32_t s : topo.node_shells.row(i))
        for (std::uint32_t j : m.shells.nodes[s])
          if (!in[j]) in[j] = 1, next.push_back(j);
    ring.swap(next);
  }
  return in;
}

std::uint32_t middle_node(const Model& m, std::uint32_t part = 0) {
  // A node of the part near the middle of its top (the first part: the rail's web in the sample).
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == part)
      for (std::uint32_t i : m.shells.nodes[s]) {
        const double p[3] = {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]};
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
      }
  std::uint32_t best = 0;
  double d = 1e300;
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == part)
      for (std::uint32_t i : m.shells.nodes[s]) {
        const double e = std::hypot(m.nodes.x[i] - (lo[0] + hi[0]) / 2, m.nodes.y[i] - (lo[1] + hi[1]) / 2, m.nodes.z[i] - hi[2]);
        if (e < d) d = e, best = i;
      }
  return best;
}

std::vector<double> new_positions(const edit::Edit& e, const Model& m, int axis) {
  std::vector<double> p = axis == 0 ? m.nodes.x : axis == 1 ? m.nodes.y : m.nodes.z;
  for (const edit::Change& c : e.changes)
    if (const auto* mv = std::get_if<edit::MoveNodes>(&c))
      for (std::size_t k = 0; k < mv->nodes.size(); ++k)
        p[mv->nodes[k].value] = axis == 0 ? mv->new_x[k] : axis == 1 ? mv->new_y[k] : mv->new_z[k];
  return p;
}

}  // namespace

TEST_CASE("relax_local_edit equals relax() over the whole model with movable = region + margin, for any thread count") {
  edit::Document doc = sample_document();
  const std::vector<NodeIndex> region = ring_region(doc, middle_node(doc.model()), 400);
  REQUIRE(region.size() == 400);
  REQUIRE(doc.apply_step(bump_edit(doc, region, 6.0)).ok());
  const Model& m = doc.model();
  const Topology& topo = doc.topology();
  const quality::Criteria criteria = quality::crash_preset();
  relax::RelaxParams p{.method = relax::Method::kHierarchical, .criteria = &criteria};
  constexpr int kMargin = 2;
  edit::LocalRelaxStats st;
  auto local = edit::relax_local_edit(doc, region, kMargin, p, &st);
  REQUIRE_MESSAGE(local.ok(), local.error().to_string());
  CHECK(st.region_nodes == 400);
  CHECK(st.local_nodes > st.movable_nodes);
  CHECK(st.local_nodes < m.nodes.size() / 2);  // a copy of the neighbourhood, not of the model
  CHECK(st.relax.converged);
  CHECK(st.relax.seed != kNoIndex);
  CHECK(st.pieces == 1);
  const std::vector<std::uint32_t> moved = moved_nodes(*local);
  CHECK(moved.size() > 100);

  // Nothing outside region + margin moves.
  const std::vector<std::uint8_t> inside = grown(doc, topo, region, kMargin);
  std::size_t outside = 0;
  for (std::uint32_t i : moved) outside += inside[i] ? 0 : 1;
  CHECK(outside == 0);

  // The whole-model reference gives the same bits.
  relax::RelaxParams whole = p;
  whole.movable = inside;
  auto ref = relax::relax(m, topo, whole);
  REQUIRE(ref.ok());
  CHECK(ref->nodes == moved);
  CHECK(ref->stats.seed == st.relax.seed);
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<double> a = new_positions(*local, m, axis);
    std::vector<double> b = axis == 0 ? m.nodes.x : axis == 1 ? m.nodes.y : m.nodes.z;
    for (std::size_t k = 0; k < ref->nodes.size(); ++k) b[ref->nodes[k]] = axis == 0 ? ref->x[k] : axis == 1 ? ref->y[k] : ref->z[k];
    CHECK(test::bytes_of(a) == test::bytes_of(b));
  }

  // One thread gives the same edit.
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto serial = edit::relax_local_edit(doc, region, kMargin, p);
    REQUIRE(serial.ok());
    CHECK(test::same_edit(*serial, *local));
  }

  // No shell newly fails (the acceptance guard), judged on the whole model.
  quality::QualityEvaluator before, after;
  before.evaluate(m, topo, criteria);
  const std::vector<double> x = new_positions(*local, m, 0), y = new_positions(*local, m, 1), z = new_positions(*local, m, 2);
  after.evaluate(m, quality::NodePositions{x, y, z}, topo, criteria);
  std::size_t newly = 0;
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    newly += after.status()[s] == quality::ElementStatus::kFailure && before.status()[s] != quality::ElementStatus::kFailure;
  CHECK(newly == 0);
}

TEST_CASE("relax_local_edit on the document's surface as opened equals relax_edit with movable = region + margin") {
  edit::Document doc = sample_document({});  // keeps the surface as opened
  const std::vector<NodeIndex> region = ring_region(doc, middle_node(doc.model()), 300);
  REQUIRE(doc.apply_step(bump_edit(doc, region, 2.0)).ok());
  const relax::RelaxParams p{.method = relax::Method::kHierarchical};
  edit::LocalRelaxStats st;
  auto local = edit::relax_local_edit(doc, region, 2, p, &st, {}, edit::LocalSurface::kOriginal);
  REQUIRE_MESSAGE(local.ok(), local.error().to_string());
  CHECK(st.pieces == 1);
  relax::RelaxParams whole = p;
  const std::vector<std::uint8_t> inside = grown(doc, doc.topology(), region, 2);
  whole.movable = inside;
  auto ref = edit::relax_edit(doc, whole);
  REQUIRE(ref.ok());
  CHECK(test::same_edit(*ref, [&] {
    edit::Edit e = *local;
    e.description = ref->description;
    return e;
  }()));
  // Back toward the plate as opened: the bump's top comes down; on the current surface it stays up.
  auto current = edit::relax_local_edit(doc, region, 2, p);
  REQUIRE(current.ok());
  const Model& m = doc.model();
  const std::uint32_t top = region[0].value;
  const double drop_original = m.nodes.z[top] - new_positions(*local, m, 2)[top];
  const double drop_current = m.nodes.z[top] - new_positions(*current, m, 2)[top];
  MESSAGE("bump top (2 mm) comes down by " << drop_original << " on the surface as opened, " << drop_current << " on the current one");
  CHECK(drop_original > drop_current + 0.5);
  // Other feature settings than the document's cannot use its surface.
  relax::RelaxParams other = p;
  other.features.crease_angle_deg = 30;
  CHECK_FALSE(edit::relax_local_edit(doc, region, 2, other, nullptr, {}, edit::LocalSurface::kOriginal).ok());
}

TEST_CASE("relax_local_edit: a region given as a mask, an explicit seed, locked nodes and the errors") {
  edit::Document doc = sample_document();
  const std::vector<NodeIndex> region = ring_region(doc, middle_node(doc.model()), 200);
  REQUIRE(doc.apply_step(bump_edit(doc, region, 4.0)).ok());
  const Model& m = doc.model();
  std::vector<std::uint8_t> mask(m.nodes.size(), 0);
  for (NodeIndex i : region) mask[i.value] = 1;
  relax::RelaxParams p{.method = relax::Method::kHierarchical};
  auto by_list = edit::relax_local_edit(doc, region, 1, p);
  auto by_mask = edit::relax_local_edit(doc, mask, 1, p);
  REQUIRE(by_list.ok());
  REQUIRE(by_mask.ok());
  CHECK(test::same_edit(*by_list, *by_mask));

  // Margin 0: only the region moves.
  auto tight = edit::relax_local_edit(doc, region, 0, p);
  REQUIRE(tight.ok());
  for (std::uint32_t i : moved_nodes(*tight)) CHECK(mask[i] == 1);

  // A seed of the region is used (the stats say it, as a model node index).
  relax::RelaxParams seeded = p;
  seeded.seed = region[5].value;
  edit::LocalRelaxStats st;
  auto s = edit::relax_local_edit(doc, region, 1, seeded, &st);
  REQUIRE_MESSAGE(s.ok(), s.error().to_string());
  CHECK(st.relax.seed == region[5].value);

  // Locked nodes stay (the document's lock flags travel into the local model).
  std::vector<std::uint8_t> lock(m.nodes.size(), 0);
  for (std::size_t k = 0; k < region.size(); k += 2) lock[region[k].value] = 1;
  REQUIRE(doc.apply_step(*edit::lock_nodes_edit(doc, lock, true)).ok());
  auto held = edit::relax_local_edit(doc, region, 1, p);
  REQUIRE(held.ok());
  for (std::uint32_t i : moved_nodes(*held)) CHECK(lock[i] == 0);

  // Errors.
  CHECK(edit::relax_local_edit(doc, region, -1, p).error().code == ErrorCode::kInvalidArgument);
  CHECK(edit::relax_local_edit(doc, std::span<const NodeIndex>(), 1, p).error().code == ErrorCode::kInvalidArgument);
  const std::vector<NodeIndex> outside = {NodeIndex(static_cast<std::uint32_t>(m.nodes.size()))};
  CHECK(edit::relax_local_edit(doc, outside, 1, p).error().message.find("not in the model") != std::string::npos);
  CHECK(edit::relax_local_edit(doc, std::vector<std::uint8_t>(3, 1), 1, p).error().code == ErrorCode::kInvalidArgument);
  relax::RelaxParams far = p;
  far.seed = middle_node(m) == 0 ? 1 : 0;  // node 0 or 1: far from the rail's middle
  if (!grown(doc, doc.topology(), region, 1)[far.seed]) {
    auto r = edit::relax_local_edit(doc, region, 1, far);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message.find("seed") != std::string::npos);
  }
}

TEST_CASE("relax_local_edit: each piece of a region that shares no shell with the rest gets its own seed") {
  edit::Document doc = sample_document();
  const Model& m = doc.model();
  REQUIRE(m.parts.size() >= 2);
  const std::vector<NodeIndex> a = ring_region(doc, middle_node(m, 0), 200);
  const std::vector<NodeIndex> b = ring_region(doc, middle_node(m, static_cast<std::uint32_t>(m.parts.size() - 1)), 200);
  REQUIRE(doc.apply_step(bump_edit(doc, a, 4.0)).ok());
  REQUIRE(doc.apply_step(bump_edit(doc, b, 4.0)).ok());
  std::vector<NodeIndex> both = a;
  both.insert(both.end(), b.begin(), b.end());
  const relax::RelaxParams p{.method = relax::Method::kHierarchical};
  edit::LocalRelaxStats st, sa, sb;
  auto together = edit::relax_local_edit(doc, both, 1, p, &st);
  auto alone_a = edit::relax_local_edit(doc, a, 1, p, &sa);
  auto alone_b = edit::relax_local_edit(doc, b, 1, p, &sb);
  REQUIRE(together.ok());
  REQUIRE(alone_a.ok());
  REQUIRE(alone_b.ok());
  CHECK(st.pieces == 2);
  CHECK(sa.pieces == 1);
  CHECK(sb.pieces == 1);
  CHECK(st.relax.node_updates == sa.relax.node_updates + sb.relax.node_updates);
  // The two pieces relaxed together are the two relaxed alone.
  std::vector<std::uint32_t> moved_a = moved_nodes(*alone_a), moved_b = moved_nodes(*alone_b), joined;
  CHECK(!moved_a.empty());
  CHECK(!moved_b.empty());
  joined = moved_a;
  joined.insert(joined.end(), moved_b.begin(), moved_b.end());
  std::sort(joined.begin(), joined.end());
  CHECK(moved_nodes(*together) == joined);
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> expected = new_positions(*alone_a, m, axis);
    const std::vector<double> from_b = new_positions(*alone_b, m, axis);
    for (std::uint32_t i : moved_b) expected[i] = from_b[i];
    CHECK(test::bytes_of(new_positions(*together, m, axis)) == test::bytes_of(expected));
  }
  // With a seed given: one run from it, which leaves the other piece alone.
  relax::RelaxParams seeded = p;
  seeded.seed = a[0].value;
  auto one = edit::relax_local_edit(doc, both, 1, seeded, &st);
  REQUIRE(one.ok());
  CHECK(st.pieces == 1);
  std::vector<std::uint8_t> in_b(m.nodes.size(), 0);
  for (std::uint32_t i : moved_b) in_b[i] = 1;
  std::size_t moved_in_b = 0;
  for (std::uint32_t i : moved_nodes(*one)) moved_in_b += in_b[i];
  CHECK(moved_in_b == 0);
}

TEST_CASE("deform + relax folded into one step: undo restores the model bit for bit, redo the relaxed one") {
  edit::Document doc = sample_document();
  const test::Snapshot opened = test::snapshot(doc);
  const std::vector<NodeIndex> region = ring_region(doc, middle_node(doc.model()), 300);
  REQUIRE(doc.apply_step(bump_edit(doc, region, 5.0)).ok());
  CHECK(edit::nodes_moved_by_last_step(doc).size() > 250);  // the bump's rim (weight 0) stays
  const std::size_t steps = doc.history().undo_count();
  auto relaxed = edit::relax_local_edit(doc, edit::nodes_moved_by_last_step(doc), 2, {.method = relax::Method::kHierarchical});
  REQUIRE(relaxed.ok());
  REQUIRE(!relaxed->empty());
  // What the model must look like after the folded step: deform, then relax.
  edit::Document expected = sample_document();
  REQUIRE(expected.apply_step(bump_edit(expected, region, 5.0)).ok());
  REQUIRE(expected.apply_step(*relaxed).ok());
  const test::Snapshot after = test::snapshot(expected);

  auto folded = edit::fold_into_last_step(doc, *relaxed);
  REQUIRE_MESSAGE(folded.ok(), folded.error().to_string());
  CHECK(doc.history().undo_count() == steps);  // one step: deform + relax
  CHECK(doc.history().undo_step().edit.description.find(" + relax-local") != std::string::npos);
  CHECK(doc.history().undo_step().edit.changes.size() == 1);  // the moves merged
  CHECK(test::snapshot(doc) == after);
  REQUIRE(doc.undo().ok());
  CHECK(test::snapshot(doc) == opened);
  CHECK_FALSE(doc.can_undo());
  REQUIRE(doc.redo().ok());
  CHECK(test::snapshot(doc) == after);

  // An edit that does not apply after the step leaves the document as it was.
  edit::Edit stale = *relaxed;  // its old sides are the deformed positions, not the relaxed ones
  auto bad = edit::fold_into_last_step(doc, stale);
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.find("not built on the document as it is") != std::string::npos);
  CHECK(test::snapshot(doc) == after);
  CHECK(doc.history().undo_count() == steps);
  // Nothing to fold into.
  edit::Document fresh = sample_document();
  CHECK_FALSE(edit::fold_into_last_step(fresh, *relaxed).ok());
  CHECK(edit::fold_into_last_step(fresh, edit::Edit{}).ok());  // an empty edit: nothing to do
}

TEST_CASE("deform + relax folded into one step is recovered from the journal bit for bit") {
  const std::filesystem::path dir = test::output_dir("relax_local_journal");
  io::Deck deck;
  deck.model = test::small_model(generate::Preset::kSample, 5.0, 0.0);
  deck.source.files.push_back({dir / "sample.k", "", -1, 0, "*KEYWORD\n*END\n", nullptr});
  deck.source.node_cards.resize(deck.model.nodes.size());
  deck.source.shell_cards.resize(deck.model.shells.size());
  const std::filesystem::path path = edit::journal_path_for(dir / "sample.k");
  std::filesystem::remove(path);
  const edit::DocumentOptions opt{.keep_original_surface = false};
  edit::Document live(deck, opt);
  auto j = edit::DocumentJournal::start(live, path);
  REQUIRE_MESSAGE(j.ok(), j.error().to_string());
  const std::vector<NodeIndex> region = ring_region(live, middle_node(live.model()), 300);
  REQUIRE(live.apply_step(bump_edit(live, region, 5.0)).ok());
  auto relaxed = edit::relax_local_edit(live, region, 2, {.method = relax::Method::kHierarchical});
  REQUIRE(relaxed.ok());
  REQUIRE(edit::fold_into_last_step(live, std::move(*relaxed)).ok());
  live.set_observer(nullptr);
  j->reset();

  edit::Document back(deck, opt);
  auto bj = edit::DocumentJournal::recover(back, path);
  REQUIRE_MESSAGE(bj.ok(), bj.error().to_string());
  CHECK(test::same_state(back.model(), live.model()));
  CHECK(back.history().undo_count() == 1);
  CHECK(test::same_edit(back.history().undo_step().edit, live.history().undo_step().edit));
  back.set_observer(nullptr);
  REQUIRE(back.undo().ok());
  CHECK(test::same_state(back.model(), deck.model));
}

TEST_CASE("deformed_region: the shells a step changed in shape, none after a rigid move; move_cap_length bounds every relax move") {
  edit::Document doc = sample_document();
  const Model& m = doc.model();
  // A rigid translation of every node: no shell changes shape, nothing to relax.
  {
    std::vector<NodeIndex> all;
    std::vector<double> x, y, z;
    for (std::uint32_t i = 0; i < m.nodes.size(); ++i)
      all.push_back(NodeIndex(i)), x.push_back(m.nodes.x[i] + 5), y.push_back(m.nodes.y[i] - 3), z.push_back(m.nodes.z[i] + 1);
    auto e = edit::move_nodes_edit(doc, all, x, y, z, "translate");
    REQUIRE(e.ok());
    REQUIRE(doc.apply_step(std::move(*e)).ok());
    const edit::DeformedRegion rigid = edit::deformed_region_of_last_step(doc);
    CHECK(rigid.moved == m.nodes.size());
    CHECK(rigid.shells == 0);
    CHECK(rigid.nodes.empty());
    CHECK(rigid.max_displacement == doctest::Approx(std::sqrt(35.0)).epsilon(1e-12));
  }
  // A bump: its shells (the rim's too, whose unmoved corners are in the region), not beyond.
  const std::vector<NodeIndex> region = ring_region(doc, middle_node(m), 300);
  edit::Edit bump = bump_edit(doc, region, 5.0);
  double largest = 0;
  for (const edit::Change& c : bump.changes)
    if (const auto* mv = std::get_if<edit::MoveNodes>(&c))
      for (std::size_t k = 0; k < mv->nodes.size(); ++k)
        largest = std::max(largest, std::hypot(mv->new_x[k] - mv->old_x[k], mv->new_y[k] - mv->old_y[k], mv->new_z[k] - mv->old_z[k]));
  REQUIRE(doc.apply_step(std::move(bump)).ok());
  const std::vector<NodeIndex> moved = edit::nodes_moved_by_last_step(doc);
  const edit::DeformedRegion d = edit::deformed_region_of_last_step(doc);
  CHECK(d.max_displacement == largest);
  CHECK(d.shells > 0);
  const Topology& topo = doc.topology();
  const std::vector<std::uint8_t> near = grown(doc, topo, moved, 1);
  for (NodeIndex i : d.nodes) CHECK(near[i.value]);
  // The relaxation without a length cap moves some node further than 0.5; with it, none.
  relax::RelaxParams params{.method = relax::Method::kHierarchical};
  auto free_run = edit::relax_local_edit(doc, d.nodes, 2, params);
  REQUIRE(free_run.ok());
  auto largest_move = [](const edit::Edit& e) {
    double most = 0;
    for (const edit::Change& c : e.changes)
      if (const auto* mv = std::get_if<edit::MoveNodes>(&c))
        for (std::size_t k = 0; k < mv->nodes.size(); ++k)
          most = std::max(most, std::hypot(mv->new_x[k] - mv->old_x[k], mv->new_y[k] - mv->old_y[k], mv->new_z[k] - mv->old_z[k]));
    return most;
  };
  const double free_most = largest_move(*free_run);
  REQUIRE(free_most > 0.5);
  for (relax::Method method : {relax::Method::kHierarchical, relax::Method::kFull}) {
    params.method = method;
    params.move_cap_length = 0.5;
    edit::LocalRelaxStats st;
    auto capped = edit::relax_local_edit(doc, d.nodes, 2, params, &st);
    REQUIRE(capped.ok());
    CHECK(!capped->empty());
    CHECK(largest_move(*capped) <= 0.5);
    CHECK(st.relax.guard_failures_left == 0);
  }
  params.move_cap_length = -1;
  CHECK_FALSE(edit::relax_local_edit(doc, d.nodes, 2, params).ok());
}

}  // namespace mw
