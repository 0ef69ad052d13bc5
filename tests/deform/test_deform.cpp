// Deformations on documents (core/deform, core/edit/deform_operation.h): the free ends on a
// strip, rigid rotation and translation of fully free selections, locked, rigid and unselected
// nodes bit for bit, undo bit for bit, the preview's incremental quality against a full one.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "core/deform/grab.h"
#include "core/deform/motion.h"
#include "core/deform/weights.h"
#include "core/edit/deform_operation.h"
#include "core/edit/document.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/relax/surface.h"
#include "tests/edit/edit_test_support.h"
#include "tests/geodesic/geodesic_meshes.h"
#include "tests/support/tolerances.h"

using namespace mw;
using namespace mw::edit;

namespace {

constexpr int kStripLength = 20, kStripWidth = 4;  // elements of 1 mm

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A flat strip 20 x 4 mm of 1 mm quads in the xy plane, one part: node (i, j) at (i, j, 0).
Document strip_document() {
  io::Deck deck;
  deck.model = test::make_grid(kStripLength, kStripWidth, 1.0, test::MeshKind::kQuad4, test::plane_map());
  return Document(std::move(deck));
}

NodeIndex strip_node(int i, int j) { return NodeIndex(test::grid_node(kStripLength, i, j)); }

// Selects the nodes with first <= i <= last.
std::vector<std::uint8_t> strip_columns(const Document& doc, int first, int last) {
  std::vector<std::uint8_t> mask(doc.model().nodes.size(), 0);
  for (int j = 0; j <= kStripWidth; ++j)
    for (int i = first; i <= last; ++i) mask[strip_node(i, j).value] = 1;
  return mask;
}

// The document's positions after applying `e` (then undone), per node.
struct Positions {
  std::vector<double> x, y, z;
};
Positions positions(const Document& doc) { return {doc.model().nodes.x, doc.model().nodes.y, doc.model().nodes.z}; }

Edit drag_edit(Document& doc, const DeformGrabRequest& request, const deform::WeightParams& params,
               const deform::Motion& motion, std::optional<Vec3> one_direction = {}) {
  Result<DeformSession> s = DeformSession::begin(doc, request, quality::crash_preset());
  REQUIRE_MESSAGE(s.ok(), (s.ok() ? std::string() : s.error().message));
  REQUIRE(s->set_weights(params, one_direction).ok());
  REQUIRE(s->drag(motion).ok());
  Result<Edit> e = s->edit(doc);
  REQUIRE(e.ok());
  return std::move(*e);
}

}  // namespace

TEST_CASE("free end: dragging the strip's free end stretches the section linearly from the held border") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 5, kStripLength);
  const Positions before = positions(doc);
  DeformGrabRequest req{.selection = sel, .grab = strip_node(kStripLength, 2)};
  deform::Motion move{.kind = deform::MotionKind::kTranslate, .vector = {3.0, 0.0, 0.0}};
  const Edit e = drag_edit(doc, req, {}, move);
  REQUIRE(doc.apply_step(e).ok());
  const Model& m = doc.model();
  for (int j = 0; j <= kStripWidth; ++j)
    for (int i = 0; i <= kStripLength; ++i) {
      const std::uint32_t n = strip_node(i, j).value;
      CAPTURE(i);
      CAPTURE(j);
      // Held at column 5, full motion at the free end column 20: w = (x - 5) / 15.
      const double expected = i <= 5 ? 0.0 : 3.0 * (i - 5) / 15.0;
      CHECK(m.nodes.x[n] - before.x[n] == doctest::Approx(expected).epsilon(1e-9).scale(1.0));
      CHECK(m.nodes.y[n] == before.y[n]);
      if (i <= 5) CHECK(same_bits(m.nodes.x[n], before.x[n]));
    }
}

TEST_CASE("free end: deselecting the outer row keeps the end fixed; free ends off holds the free border") {
  Document doc = strip_document();
  const Positions before = positions(doc);
  deform::Motion lift{.kind = deform::MotionKind::kTranslate, .vector = {0.0, 0.0, 2.0}};
  SUBCASE("outer row deselected: a tent between the two held rows") {
    const std::vector<std::uint8_t> sel = strip_columns(doc, 5, kStripLength - 1);
    REQUIRE(doc.apply_step(drag_edit(doc, {.selection = sel, .grab = strip_node(12, 2)}, {}, lift)).ok());
    const Model& m = doc.model();
    for (int j = 0; j <= kStripWidth; ++j) {
      for (int i : {0, 5, kStripLength - 1, kStripLength}) {
        const std::uint32_t n = strip_node(i, j).value;
        CHECK(same_bits(m.nodes.z[n], before.z[n]));
      }
      // The sides are free: every node of a column moves alike, min(i - 5, 19 - i) / 7.
      for (int i = 6; i < kStripLength - 1; ++i)
        CHECK(m.nodes.z[strip_node(i, j).value] == doctest::Approx(2.0 * std::min(i - 5, 19 - i) / 7.0).epsilon(1e-9));
    }
  }
  SUBCASE("free ends off: grabbing the free end is refused, grabbing inside keeps the end and the sides") {
    const std::vector<std::uint8_t> sel = strip_columns(doc, 5, kStripLength);
    Result<DeformSession> s =
        DeformSession::begin(doc, {.selection = sel, .grab = strip_node(kStripLength, 2), .free_ends = false}, quality::crash_preset());
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().message.find("held border") != std::string::npos);
    REQUIRE(doc.apply_step(drag_edit(doc, {.selection = sel, .grab = strip_node(14, 2), .free_ends = false}, {}, lift)).ok());
    const Model& m = doc.model();
    for (int i = 0; i <= kStripLength; ++i)
      for (int j : {0, kStripWidth}) CHECK(same_bits(m.nodes.z[strip_node(i, j).value], before.z[strip_node(i, j).value]));
    for (int j = 0; j <= kStripWidth; ++j) CHECK(same_bits(m.nodes.z[strip_node(kStripLength, j).value], 0.0));
    CHECK(m.nodes.z[strip_node(14, 2).value] == 2.0);  // the grab itself: weight 1
    CHECK(m.nodes.z[strip_node(10, 2).value] > 0.0);
    CHECK(m.nodes.z[strip_node(10, 2).value] < 2.0);
  }
}

TEST_CASE("free ends: a band held at two cuts with free sides peaks at the grab's cross-section, no plateau") {
  // A 22 x 4 mm strip; the band is columns 1..21 (length 20 mm), held at both cuts (columns 1
  // and 21, inner edges of the part), its sides on the part's free boundary. Grabbed at 30 %.
  constexpr int kLength = 22, kCut0 = 1, kCut1 = 21, kGrab = 7;
  io::Deck deck;
  deck.model = test::make_grid(kLength, kStripWidth, 1.0, test::MeshKind::kQuad4, test::plane_map());
  Document doc(std::move(deck));
  auto node = [&](int i, int j) { return test::grid_node(kLength, i, j); };
  std::vector<std::uint8_t> sel(doc.model().nodes.size(), 0);
  for (int j = 0; j <= kStripWidth; ++j)
    for (int i = kCut0; i <= kCut1; ++i) sel[node(i, j)] = 1;
  const Positions before = positions(doc);
  deform::Motion lift{.kind = deform::MotionKind::kTranslate, .vector = {0.0, 0.0, 1.0}};
  Result<DeformSession> s = DeformSession::begin(doc, {.selection = sel, .grab = NodeIndex(node(kGrab, 2))}, quality::crash_preset());
  REQUIRE(s.ok());
  CHECK(s->grab().free_end());
  REQUIRE(s->set_weights({}).ok());
  REQUIRE(s->drag(lift).ok());
  REQUIRE(doc.apply_step(*s->edit(doc)).ok());
  const Model& m = doc.model();
  auto w = [&](int i, int j) { return m.nodes.z[node(i, j)] - before.z[node(i, j)]; };
  for (int j = 0; j <= kStripWidth; ++j) {
    CAPTURE(j);
    CHECK(w(kGrab, j) == doctest::Approx(1.0).epsilon(1e-9));  // the whole cross-section moves fully
    CHECK(same_bits(m.nodes.z[node(kCut0, j)], 0.0));
    CHECK(same_bits(m.nodes.z[node(kCut1, j)], 0.0));
    for (int i = kCut0; i < kGrab; ++i) {
      CAPTURE(i);
      CHECK(w(i, j) < w(i + 1, j));  // rising from the near cut to the grab
    }
    for (int i = kGrab; i < kCut1; ++i) {
      CAPTURE(i);
      CHECK(w(i, j) > w(i + 1, j));  // falling from the grab to the far cut: no plateau
    }
    // By hand, x = i - 1 from the near cut, d_F = |x - 6|: x / 6 before the grab; beyond it
    // x / (2 x - 6) up to mid-band, then (20 - x) / 14 to the far cut.
    CHECK(w(4, j) == doctest::Approx(0.5).epsilon(1e-9));
    CHECK(w(9, j) == doctest::Approx(0.8).epsilon(1e-9));
    CHECK(w(11, j) == doctest::Approx(10.0 / 14.0).epsilon(1e-9));
    CHECK(w(16, j) == doctest::Approx(5.0 / 14.0).epsilon(1e-9));
  }
  // Continuity: edge neighbours differ by at most the steepest slope, 1/6 per 1 mm edge.
  double worst = 0.0;
  for (int j = 0; j <= kStripWidth; ++j)
    for (int i = kCut0; i <= kCut1; ++i) {
      if (i < kCut1) worst = std::max(worst, std::abs(w(i + 1, j) - w(i, j)));
      if (j < kStripWidth) worst = std::max(worst, std::abs(w(i, j + 1) - w(i, j)));
    }
  CHECK(worst <= 1.0 / 6.0 + 1e-9);
}

TEST_CASE("free ends: on an irregular band held at two cuts the grab's cross-section still moves fully") {
  // The band of the case above, 8 mm wide, its interior nodes (the cuts' inner nodes too)
  // moved by up to 0.3 mm: no node lies exactly level with the grab, so F takes the nodes
  // within a quarter edge of the grab's level for each cut.
  constexpr int kLength = 22, kWidth = 8, kCut0 = 1, kCut1 = 21, kGrab = 7;
  io::Deck deck;
  deck.model = test::make_grid(kLength, kWidth, 1.0, test::MeshKind::kQuad4, test::plane_map());
  test::jitter_interior(deck.model, kLength, kWidth, 0.3, 7);
  Document doc(std::move(deck));
  auto node = [&](int i, int j) { return test::grid_node(kLength, i, j); };
  std::vector<std::uint8_t> sel(doc.model().nodes.size(), 0);
  for (int j = 0; j <= kWidth; ++j)
    for (int i = kCut0; i <= kCut1; ++i) sel[node(i, j)] = 1;
  const Positions before = positions(doc);
  deform::Motion lift{.kind = deform::MotionKind::kTranslate, .vector = {0.0, 0.0, 1.0}};
  REQUIRE(doc.apply_step(drag_edit(doc, {.selection = sel, .grab = NodeIndex(node(kGrab, kWidth / 2))}, {}, lift)).ok());
  const Model& m = doc.model();
  auto w = [&](int i, int j) { return m.nodes.z[node(i, j)] - before.z[node(i, j)]; };
  double worst = 0.0;
  for (int j = 0; j <= kWidth; ++j) {
    CAPTURE(j);
    CHECK(w(kGrab, j) == doctest::Approx(1.0).epsilon(1e-9));
    CHECK(w(kCut0, j) == 0.0);
    CHECK(w(kCut1, j) == 0.0);
    for (int i = kCut0; i < kGrab; ++i) {
      CAPTURE(i);
      CHECK(w(i, j) < w(i + 1, j));
    }
    for (int i = kGrab; i < kCut1; ++i) {
      CAPTURE(i);
      CHECK(w(i, j) > w(i + 1, j));
    }
    for (int i = kCut0; i < kCut1; ++i) worst = std::max(worst, std::abs(w(i + 1, j) - w(i, j)));
  }
  CHECK(worst < 0.3);  // edges up to 1.6 mm at the steepest slope 1/6 per mm, no jump
}

TEST_CASE("free ends with a held border in more pieces than handled apart: merged, weights stay in [0, 1]") {
  // Held at column 5, free end at 20, and 12 lone locked nodes inside: 13 held pieces, the
  // smallest merged so that at most 8 marches run.
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 5, kStripLength);
  std::vector<std::uint8_t> lock(doc.model().nodes.size(), 0);
  for (int i = 8; i <= 18; i += 2)
    for (int j : {1, 3}) lock[strip_node(i, j).value] = 1;
  REQUIRE(doc.apply_step(*lock_nodes_edit(doc, lock, true)).ok());
  const Positions before = positions(doc);
  deform::Motion lift{.kind = deform::MotionKind::kTranslate, .vector = {0.0, 0.0, 1.0}};
  REQUIRE(doc.apply_step(drag_edit(doc, {.selection = sel, .grab = strip_node(kStripLength, 2)}, {}, lift)).ok());
  const Model& m = doc.model();
  CHECK(m.nodes.z[strip_node(kStripLength, 2).value] == doctest::Approx(1.0).epsilon(1e-12));
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const double dz = m.nodes.z[i] - before.z[i];
    CHECK(dz >= 0.0);
    CHECK(dz <= 1.0);
    if (lock[i] || !sel[i]) CHECK(same_bits(m.nodes.z[i], before.z[i]));
  }
  for (int j = 0; j <= kStripWidth; ++j) CHECK(same_bits(m.nodes.z[strip_node(5, j).value], before.z[strip_node(5, j).value]));
}

TEST_CASE("rotation of a fully free selection is rigid: pairwise distances kept to 1e-9") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> all(doc.model().nodes.size(), 1);
  deform::Motion turn{.kind = deform::MotionKind::kRotate,
                      .axis_point = {10.0, 0.0, 0.0},
                      .axis_direction = {0.0, 1.0, 0.2},
                      .angle_deg = 37.0};
  const Positions before = positions(doc);
  for (deform::Basis b : {deform::Basis::kLinear, deform::Basis::kGaussian}) {
    CAPTURE(static_cast<int>(b));
    const Edit e = drag_edit(doc, {.selection = all, .rotation = turn}, {.basis = b, .damping_width = 3.0}, turn);
    REQUIRE(doc.apply_step(e).ok());
    const Model& m = doc.model();
    double worst = 0.0;
    for (std::size_t a = 0; a < m.nodes.size(); a += 3)
      for (std::size_t c = a + 1; c < m.nodes.size(); ++c) {
        const double d0 = std::hypot(before.x[a] - before.x[c], before.y[a] - before.y[c], before.z[a] - before.z[c]);
        const double d1 = std::hypot(m.nodes.x[a] - m.nodes.x[c], m.nodes.y[a] - m.nodes.y[c], m.nodes.z[a] - m.nodes.z[c]);
        worst = std::max(worst, std::abs(d1 - d0));
      }
    CHECK(worst < test::kRigidDistanceTol);
    CHECK(m.nodes.z[strip_node(0, 0).value] != 0.0);  // it did turn
    REQUIRE(doc.undo().ok());
  }
}

TEST_CASE("translation of a fully selected part is exact, and undo restores the model bit for bit") {
  Document doc = test::small_document();
  const test::Snapshot start = test::snapshot(doc);
  const Model& m = doc.model();
  std::vector<std::uint8_t> part0(m.nodes.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] == 0)
      for (std::uint32_t c : m.shells.nodes[s]) part0[c] = 1;
  // The part's nodes shared with other parts' shells would hold it: select those parts' free
  // pieces away by taking only nodes no other part uses.
  std::vector<std::uint8_t> other(m.nodes.size(), 0);
  for (std::size_t s = 0; s < m.shells.size(); ++s)
    if (m.shells.part[s] != 0)
      for (std::uint32_t c : m.shells.nodes[s]) other[c] = 1;
  std::size_t shared = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) shared += part0[i] && other[i];
  REQUIRE(shared == 0);  // the sample's rail stands alone (its flange partner only overlaps)
  const Positions before = positions(doc);
  const Vec3 v{1.25, -0.5, 3.0};
  REQUIRE(doc.apply_step(drag_edit(doc, {.selection = part0, .grab = NodeIndex(m.shells.nodes[0][0])},
                                   {.basis = deform::Basis::kSmoothstep, .damping_width = 10.0},
                                   {.kind = deform::MotionKind::kTranslate, .vector = v}))
              .ok());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (!part0[i]) {
      REQUIRE(same_bits(m.nodes.x[i], before.x[i]));
      continue;
    }
    REQUIRE(same_bits(m.nodes.x[i], before.x[i] + v.x));
    REQUIRE(same_bits(m.nodes.y[i], before.y[i] + v.y));
    REQUIRE(same_bits(m.nodes.z[i], before.z[i] + v.z));
  }
  REQUIRE(doc.undo().ok());
  CHECK(test::snapshot(doc) == start);
}

TEST_CASE("locked, rigid and unselected nodes stay bit for bit; unlock lets a rigid part move") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 2, 18);
  std::vector<std::uint8_t> lock(doc.model().nodes.size(), 0);
  lock[strip_node(10, 2).value] = lock[strip_node(11, 1).value] = 1;
  REQUIRE(doc.apply_step(*lock_nodes_edit(doc, lock, true)).ok());
  const Positions before = positions(doc);
  deform::Motion push{.kind = deform::MotionKind::kNormal, .distance = -1.5};
  Result<DeformSession> s = DeformSession::begin(doc, {.selection = sel, .grab = strip_node(6, 2)}, quality::crash_preset());
  REQUIRE(s.ok());
  CHECK(s->locked_held() == 2);
  REQUIRE(s->set_weights({.basis = deform::Basis::kCosine, .plateau = 0.3}).ok());
  REQUIRE(s->drag(push).ok());
  REQUIRE(doc.apply_step(*s->edit(doc)).ok());
  const Model& m = doc.model();
  std::size_t moved = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const bool same = same_bits(m.nodes.x[i], before.x[i]) && same_bits(m.nodes.y[i], before.y[i]) &&
                      same_bits(m.nodes.z[i], before.z[i]);
    if (!sel[i] || lock[i]) REQUIRE(same);
    moved += !same;
  }
  CHECK(moved > 20);
  CHECK(m.nodes.z[strip_node(6, 2).value] == doctest::Approx(-1.5).epsilon(1e-12));  // against the normal (0, 0, 1)
  CHECK(std::abs(m.nodes.x[strip_node(6, 2).value] - 6.0) < 1e-12);
}

TEST_CASE("the preview's incremental quality: a full evaluation's metrics, and what the document shows after release") {
  Document doc = test::small_document();
  const Model& m = doc.model();
  const quality::Criteria criteria = quality::crash_preset();
  std::vector<std::uint8_t> sel(m.nodes.size(), 0);
  // A patch of the sample: the nodes within 40 mm of a node a third into the shells.
  const std::uint32_t g = m.shells.nodes[m.shells.size() / 3][0];
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    sel[i] = std::hypot(m.nodes.x[i] - m.nodes.x[g], m.nodes.y[i] - m.nodes.y[g], m.nodes.z[i] - m.nodes.z[g]) < 40.0;
  Result<DeformSession> s = DeformSession::begin(doc, {.selection = sel, .grab = NodeIndex(g)}, criteria);
  REQUIRE(s.ok());
  REQUIRE(s->set_weights({.basis = deform::Basis::kGaussian, .plateau = 0.2}).ok());
  for (double d : {2.0, 8.0, -5.0}) {
    REQUIRE(s->drag({.kind = deform::MotionKind::kNormal, .distance = d}).ok());
    std::vector<double> x = m.nodes.x, y = m.nodes.y, z = m.nodes.z;
    const std::span<const NodeIndex> nodes = s->grab().nodes();
    for (std::size_t k = 0; k < nodes.size(); ++k)
      x[nodes[k].value] = s->x()[k], y[nodes[k].value] = s->y()[k], z[nodes[k].value] = s->z()[k];
    // The incremental metrics are the full pass's within the float storage's tolerance (metrics.h;
    // a shell exactly at a threshold may then differ in status, so statuses are compared below,
    // against the document's own incremental update).
    quality::QualityEvaluator full;
    full.evaluate(m, quality::NodePositions{x, y, z}, doc.topology(), criteria);
    const quality::QualityEvaluator& inc = s->preview_quality();
    for (int k = 0; k < quality::kGeometricMetricCount; ++k)
      for (std::size_t e = 0; e < m.shells.size(); ++e) {
        const double a = inc.metrics().values[k][e], b = full.metrics().values[k][e];
        REQUIRE(std::abs(a - b) <= 2e-5 * std::max(1.0, std::abs(b)));
      }
    CHECK(s->report().nodes_moved > 0);
    CHECK(s->report().max_displacement == doctest::Approx(std::abs(d)).epsilon(1e-9));
  }
  CHECK_FALSE(doc.can_undo());  // nothing was applied while dragging
  const quality::QualityEvaluator& preview = s->preview_quality();
  REQUIRE(doc.apply_step(*s->edit(doc)).ok());
  const quality::QualityEvaluator& after = doc.quality(criteria);
  // Statuses agree but where a value lies within the float tolerance of a threshold.
  std::size_t borderline = 0;
  for (std::size_t e = 0; e < m.shells.size(); ++e) {
    if (after.status()[e] == preview.status()[e]) continue;
    const std::size_t bucket = std::min<std::size_t>(m.shells.part[e], m.parts.size());
    bool near = false;
    for (const quality::ResolvedThreshold& t : preview.resolved()[bucket].thresholds) {
      if (!t.enabled || t.metric == quality::Metric::kCount) continue;
      const double v = preview.metrics().value(t.metric, e);
      for (double limit : {t.warning, t.failure})
        near = near || std::abs(v - limit) <= 2e-5 * std::max(1.0, std::abs(limit));
    }
    CAPTURE(e);
    CHECK(near);
    ++borderline;
  }
  CHECK(borderline <= 2);
  CHECK(s->report().affected_shells > 0);
}

TEST_CASE("slide: nodes stay on the original surface, feature lines on their curves") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 3, 17);
  deform::Motion slide{.kind = deform::MotionKind::kSlide, .vector = {1.0, 0.7, 5.0}};
  const Edit e = drag_edit(doc, {.selection = sel, .grab = strip_node(10, 2), .slide = true}, {}, slide);
  REQUIRE(doc.apply_step(e).ok());
  const Model& m = doc.model();
  for (std::size_t i = 0; i < m.nodes.size(); ++i) CHECK(std::abs(m.nodes.z[i]) < 1e-12);  // the plane kept
  // The strip's free sides are feature lines: their nodes stay on y = 0 and y = 4.
  for (int i = 0; i <= kStripLength; ++i) {
    CHECK(std::abs(m.nodes.y[strip_node(i, 0).value]) < 1e-9);
    CHECK(std::abs(m.nodes.y[strip_node(i, kStripWidth).value] - kStripWidth) < 1e-9);
  }
  CHECK(m.nodes.x[strip_node(10, 2).value] == doctest::Approx(11.0).epsilon(1e-9));
  CHECK(m.nodes.y[strip_node(10, 2).value] == doctest::Approx(2.7).epsilon(1e-9));
}

TEST_CASE("one-directional weights: constant across the direction") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 2, 18);
  const Edit e = drag_edit(doc, {.selection = sel, .grab = strip_node(10, 2)}, {.basis = deform::Basis::kLinear},
                           {.kind = deform::MotionKind::kTranslate, .vector = {0, 0, 1}}, Vec3{1, 0, 0});
  REQUIRE(doc.apply_step(e).ok());
  const Model& m = doc.model();
  // The sides are free (not held): every node of a column between the held columns 2 and 18
  // moves by 1 - |x - 10| / 8.
  for (int i = 3; i < 18; ++i)
    for (int j = 0; j <= kStripWidth; ++j)
      CHECK(m.nodes.z[strip_node(i, j).value] == doctest::Approx(1.0 - std::abs(i - 10) / 8.0).epsilon(1e-12));
}

TEST_CASE("bad grabs are errors that say why") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 5, 15);
  const quality::Criteria c = quality::crash_preset();
  auto message = [&](const DeformGrabRequest& r) {
    Result<DeformSession> s = DeformSession::begin(doc, r, c);
    REQUIRE_FALSE(s.ok());
    return s.error().message;
  };
  CHECK(message({.selection = sel, .grab = strip_node(2, 2)}).find("not on a selected shell") != std::string::npos);
  CHECK(message({.selection = sel, .grab = strip_node(5, 2)}).find("held border") != std::string::npos);
  CHECK(message({.grab = strip_node(8, 2)}).find("no node is selected") != std::string::npos);
  CHECK(message({.selection = sel}).find("no grab node") != std::string::npos);
  Result<DeformSession> s = DeformSession::begin(doc, {.selection = sel, .grab = strip_node(8, 2)}, c);
  REQUIRE(s.ok());
  CHECK_FALSE(s->set_weights({.plateau = 1.0}).ok());
  CHECK_FALSE(s->drag({.kind = deform::MotionKind::kRotate}).ok());  // zero axis
  CHECK_FALSE(s->drag({.kind = deform::MotionKind::kSlide, .vector = {1, 0, 0}}).ok());  // no surface asked for
  CHECK_FALSE(s->edit(doc).ok());  // nothing dragged
  REQUIRE(s->drag({.vector = {1, 0, 0}}).ok());
  REQUIRE(doc.apply_step(*s->edit(doc)).ok());
  CHECK_FALSE(s->edit(doc).ok());  // stale after the document changed
}

TEST_CASE("free end under rotation: the part beyond the axis turns rigidly, the rest falls off to the held border") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 4, kStripLength);
  const Positions before = positions(doc);
  // The axis across the strip at x = 12, in its plane: the row along it is the origin.
  deform::Motion bend{.kind = deform::MotionKind::kRotate,
                      .axis_point = {12.0, 0.0, 0.0},
                      .axis_direction = {0.0, 1.0, 0.0},
                      .angle_deg = 20.0};
  Result<DeformSession> s = DeformSession::begin(doc, {.selection = sel, .rotation = bend}, quality::crash_preset());
  REQUIRE(s.ok());
  CHECK(s->grab().free_end());
  CHECK(s->grab().origin().size() == kStripWidth + 1);  // the column at x = 12
  REQUIRE(s->drag(bend).ok());
  REQUIRE(doc.apply_step(*s->edit(doc)).ok());
  const Model& m = doc.model();
  std::vector<std::uint32_t> beyond;
  for (int i = 12; i <= kStripLength; ++i)
    for (int j = 0; j <= kStripWidth; ++j) beyond.push_back(strip_node(i, j).value);
  double worst = 0.0;
  for (std::uint32_t a : beyond)
    for (std::uint32_t c : beyond) {
      const double d0 = std::hypot(before.x[a] - before.x[c], before.y[a] - before.y[c], before.z[a] - before.z[c]);
      const double d1 = std::hypot(m.nodes.x[a] - m.nodes.x[c], m.nodes.y[a] - m.nodes.y[c], m.nodes.z[a] - m.nodes.z[c]);
      worst = std::max(worst, std::abs(d1 - d0));
    }
  CHECK(worst < test::kRigidDistanceTol);
  // The free end turned by the full 20 degrees about the axis: (20, j, 0) -> (12 + 8 cos, j, -8 sin).
  const double a = 20.0 * std::numbers::pi / 180.0;
  CHECK(m.nodes.x[strip_node(kStripLength, 1).value] == doctest::Approx(12.0 + 8.0 * std::cos(a)).epsilon(1e-9));
  CHECK(std::abs(m.nodes.z[strip_node(kStripLength, 1).value]) == doctest::Approx(8.0 * std::sin(a)).epsilon(1e-9));
  // Between the held column 4 and the axis: partial turns, the held column in place.
  for (int j = 0; j <= kStripWidth; ++j) CHECK(same_bits(m.nodes.z[strip_node(4, j).value], before.z[strip_node(4, j).value]));
  CHECK(std::abs(m.nodes.z[strip_node(8, 2).value]) > 0.0);
}

TEST_CASE("a hinge: the axis along the held border with free ends turns the whole selection rigidly") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 4, kStripLength);
  const Positions before = positions(doc);
  // The axis along the held column at x = 4 (a flange bent about its fold line).
  deform::Motion bend{.kind = deform::MotionKind::kRotate,
                      .axis_point = {4.0, 0.0, 0.0},
                      .axis_direction = {0.0, 1.0, 0.0},
                      .angle_deg = 20.0};
  Result<DeformSession> s = DeformSession::begin(doc, {.selection = sel, .rotation = bend}, quality::crash_preset());
  REQUIRE(s.ok());
  CHECK(s->grab().free_end());
  REQUIRE(s->drag(bend).ok());
  REQUIRE(doc.apply_step(*s->edit(doc)).ok());
  const Model& m = doc.model();
  const double a = 20.0 * std::numbers::pi / 180.0;
  for (int i = 4; i <= kStripLength; ++i)
    for (int j = 0; j <= kStripWidth; ++j) {
      const std::uint32_t k = strip_node(i, j).value;
      const double r = before.x[k] - 4.0;
      CHECK(m.nodes.x[k] == doctest::Approx(4.0 + r * std::cos(a)).epsilon(1e-9));
      CHECK(std::abs(m.nodes.z[k]) == doctest::Approx(r * std::sin(a)).epsilon(1e-9));
    }
  for (int j = 0; j <= kStripWidth; ++j) CHECK(same_bits(m.nodes.z[strip_node(4, j).value], before.z[strip_node(4, j).value]));
  // Without free ends the same axis holds everything: refused, nothing would move.
  CHECK_FALSE(DeformSession::begin(doc, {.selection = sel, .rotation = bend, .free_ends = false}, quality::crash_preset()).ok());
}

TEST_CASE("slide on a cylinder: the nodes stay on the original surface") {
  const double radius = 50.0, h = 5.0;
  const int around = 62;  // 2 pi 50 / 5
  io::Deck deck;
  deck.model = test::make_grid(around, 20, h, test::MeshKind::kQuad4, test::cylinder_map(radius, around, h), true);
  Document doc(std::move(deck));
  const Model& m = doc.model();
  // A patch of the tube: 12 elements round, 12 along.
  std::vector<std::uint8_t> sel(m.nodes.size(), 0);
  for (int j = 4; j <= 16; ++j)
    for (int i = 10; i <= 22; ++i) sel[test::grid_node(around, i, j, true)] = 1;
  const NodeIndex grab(test::grid_node(around, 16, 10, true));
  const Vec3 g = test::node_pos(m, grab);
  // Drag round the tube (the tangent of the circle at the grab) and a little along it.
  const Vec3 round = normalized(cross(Vec3{1, 0, 0}, g - Vec3{g.x, 0, 0}));
  const Edit e = drag_edit(doc, {.selection = sel, .grab = grab, .slide = true}, {.basis = deform::Basis::kSmoothstep},
                           {.kind = deform::MotionKind::kSlide, .vector = round * 8.0 + Vec3{3, 0, 0}});
  REQUIRE(doc.apply_step(e).ok());
  double worst = 0.0, moved = 0.0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    worst = std::max(worst, std::abs(std::hypot(m.nodes.y[i], m.nodes.z[i]) - radius));
    moved = std::max(moved, norm(test::node_pos(m, NodeIndex(static_cast<std::uint32_t>(i))) - doc.original_surface().origin(static_cast<std::uint32_t>(i))));
  }
  CHECK(moved > 5.0);
  CHECK(worst < 1e-3);  // the quadric patches' error at 5 mm on r = 50 mm is about 1e-4 (surface.h)
}

TEST_CASE("second-order shells: a fully free selection translates exactly, mid-side nodes with their shells") {
  io::Deck deck;
  deck.model = test::make_grid(6, 3, 2.0, test::MeshKind::kQuad8, test::plane_map());
  Document doc(std::move(deck));
  const Model& m = doc.model();
  const std::vector<std::uint8_t> all(m.nodes.size(), 1);
  const Positions before = positions(doc);
  REQUIRE(doc.apply_step(drag_edit(doc, {.selection = all, .grab = NodeIndex(test::grid_node(6, 3, 1))}, {},
                                   {.kind = deform::MotionKind::kTranslate, .vector = {0.5, 0.25, -2.0}}))
              .ok());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    REQUIRE(same_bits(m.nodes.x[i], before.x[i] + 0.5));
    REQUIRE(same_bits(m.nodes.y[i], before.y[i] + 0.25));
    REQUIRE(same_bits(m.nodes.z[i], before.z[i] - 2.0));
  }
}

TEST_CASE("second-order shells: a held border keeps its mid-side nodes bit for bit") {
  // Every boundary edge holds (free ends off): a mid-side node between two held corners must not
  // move either, or the held edge would bend (it did: 0.004 of 0.67 on the CalculiX S8 plate).
  io::Deck deck;
  deck.model = test::make_grid(6, 3, 2.0, test::MeshKind::kQuad8, test::plane_map());
  Document doc(std::move(deck));
  const Model& m = doc.model();
  const std::vector<std::uint8_t> all(m.nodes.size(), 1);
  const Positions before = positions(doc);
  REQUIRE(doc.apply_step(drag_edit(doc, {.selection = all, .grab = NodeIndex(test::grid_node(6, 3, 1)), .free_ends = false},
                                   {}, {.kind = deform::MotionKind::kTranslate, .vector = {0.0, 0.0, 1.5}}))
              .ok());
  std::size_t border = 0, moved = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const bool on_border = before.x[i] == 0.0 || before.x[i] == 12.0 || before.y[i] == 0.0 || before.y[i] == 6.0;
    if (on_border) {
      ++border;
      CHECK(same_bits(m.nodes.x[i], before.x[i]));
      CHECK(same_bits(m.nodes.y[i], before.y[i]));
      CHECK(same_bits(m.nodes.z[i], before.z[i]));
    } else {
      moved += m.nodes.z[i] != before.z[i];
    }
  }
  CHECK(border == 2 * (6 + 3) * 2);  // corners and mid-side nodes round a 6 x 3 outline
  CHECK(moved > 0);
}

TEST_CASE("a kept session grabs again after a release, and a failed grab leaves it empty") {
  Document doc = strip_document();
  const std::vector<std::uint8_t> sel = strip_columns(doc, 3, 17);
  const quality::Criteria c = quality::crash_preset();
  DeformSession session;
  CHECK_FALSE(session.grabbed());
  CHECK_FALSE(session.drag({.vector = {1, 0, 0}}).ok());
  for (int k = 1; k <= 3; ++k) {
    REQUIRE(session.grab(doc, {.selection = sel, .grab = strip_node(10, 2)}, c).ok());
    REQUIRE(session.drag({.kind = deform::MotionKind::kNormal, .distance = 1.0}).ok());
    REQUIRE(doc.apply_step(*session.edit(doc)).ok());
    CHECK(doc.model().nodes.z[strip_node(10, 2).value] == doctest::Approx(k * 1.0).epsilon(1e-12));
  }
  CHECK_FALSE(session.grab(doc, {.selection = sel, .grab = strip_node(3, 2)}, c).ok());  // on the held border
  CHECK_FALSE(session.grabbed());
  CHECK_FALSE(session.edit(doc).ok());
}
