// The editor's manipulator without a window (editor/app/deform_tool.h): a scripted drag on the
// arrow is one undo step equal to deform_edit's edit for the same parameters; Esc leaves the
// model bit for bit; relax on release folds into the same step; the disk slides in the plane;
// the screen geometry's hit tests and mouse-to-distance maths.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <variant>
#include <vector>

#include "core/edit/deform_operation.h"
#include "core/edit/document.h"
#include "core/quality/criteria.h"
#include "editor/app/deform_tool.h"
#include "tests/geodesic/geodesic_meshes.h"

using namespace mw;
using namespace mw::editor;

namespace {

constexpr int kLength = 20, kWidth = 6;  // elements of 1 mm

edit::Document strip() {
  io::Deck deck;
  deck.model = test::make_grid(kLength, kWidth, 1.0, test::MeshKind::kQuad4, test::plane_map());
  return edit::Document(std::move(deck));
}

NodeIndex node_at(int i, int j) { return NodeIndex(test::grid_node(kLength, i, j)); }

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The positions of every node, for bit-for-bit comparisons.
struct Snapshot {
  std::vector<double> x, y, z;
  explicit Snapshot(const edit::Document& d) : x(d.model().nodes.x), y(d.model().nodes.y), z(d.model().nodes.z) {}
  bool operator==(const Snapshot& o) const { return same_bits(x, o.x) && same_bits(y, o.y) && same_bits(z, o.z); }
};

// The single MoveNodes of an edit.
const edit::MoveNodes& only_move(const edit::Edit& e) {
  REQUIRE(e.changes.size() == 1);
  REQUIRE(std::holds_alternative<edit::MoveNodes>(e.changes[0]));
  return std::get<edit::MoveNodes>(e.changes[0]);
}

DeformPanel panel_without_relax() {
  DeformPanel p;
  p.weights.basis = deform::Basis::kCosine;
  p.weights.plateau = 0.2;
  p.weights.damping_width = 1.0;
  p.free_ends = false;
  p.relax_on_release = false;
  p.region_radius = 4.5;  // nothing selected: the nodes within 4.5 mm of the grab
  return p;
}

}  // namespace

TEST_CASE("manipulator: an arrow drag released is one undo step equal to deform_edit's edit") {
  edit::Document doc = strip();
  const quality::Criteria criteria = quality::crash_preset();
  DeformTool tool;
  REQUIRE(tool.lock(doc, node_at(10, 3)).ok());
  const DeformPanel panel = panel_without_relax();
  REQUIRE(tool.press(doc, Handle::kArrow, panel, criteria).ok());
  CHECK(tool.dragging());
  // Several preview frames, from the grab each time (not accumulated): the last one counts.
  for (double d : {0.5, 1.5, 2.5}) REQUIRE(tool.drag({d, 0, 0}).ok());
  CHECK(tool.has_preview());
  CHECK(tool.session().report().nodes_moved > 0);
  CHECK(tool.session().report().max_displacement == doctest::Approx(2.5));
  // The preview is drawn but the model is untouched until release.
  CHECK(doc.model().nodes.z[node_at(10, 3).value] == 0.0);
  CHECK(tool.preview_z()[node_at(10, 3).value] == doctest::Approx(2.5));

  deform::Motion motion;
  motion.kind = deform::MotionKind::kNormal;
  motion.distance = 2.5;
  Result<edit::Edit> expected = edit::deform_edit(doc, tool.session().grab(), panel.weights, std::nullopt, motion, nullptr);
  REQUIRE(expected.ok());

  const std::size_t steps_before = doc.history().undo_count();
  Result<ReleaseReport> r = tool.release(doc);
  REQUIRE(r.ok());
  CHECK_FALSE(tool.dragging());
  CHECK_FALSE(r->relaxed);
  REQUIRE(doc.history().undo_count() == steps_before + 1);
  const edit::MoveNodes& got = only_move(doc.history().undo_step().edit);
  const edit::MoveNodes& want = only_move(*expected);
  CHECK(got.nodes == want.nodes);
  CHECK(same_bits(got.new_x, want.new_x));
  CHECK(same_bits(got.new_y, want.new_y));
  CHECK(same_bits(got.new_z, want.new_z));
  CHECK(same_bits(got.old_z, want.old_z));
  // The locked node is pushed along its normal (+z on the plane) by the full distance.
  CHECK(doc.model().nodes.z[node_at(10, 3).value] == doctest::Approx(2.5));
}

TEST_CASE("manipulator: Esc (cancel) during a drag leaves the model bit for bit, with no step") {
  edit::Document doc = strip();
  const Snapshot before(doc);
  const auto versions = doc.versions().positions;
  DeformTool tool;
  REQUIRE(tool.lock(doc, node_at(8, 2)).ok());
  REQUIRE(tool.press(doc, Handle::kArrow, panel_without_relax(), quality::crash_preset()).ok());
  REQUIRE(tool.drag({3.0, 0, 0}).ok());
  tool.cancel();
  CHECK_FALSE(tool.dragging());
  CHECK(tool.preview_nodes().empty());
  CHECK(Snapshot(doc) == before);
  CHECK(doc.versions().positions == versions);
  CHECK(doc.history().undo_count() == 0);
  CHECK_FALSE(tool.release(doc).ok());  // nothing left to release
  CHECK(Snapshot(doc) == before);
  CHECK(tool.locked().has_value());     // the manipulator stays on its node
}

TEST_CASE("manipulator: relax on release folds the local relaxation into the drag's step") {
  edit::Document doc = strip();
  const Snapshot before(doc);
  DeformPanel panel = panel_without_relax();
  panel.weights.basis = deform::Basis::kLinear;  // a cone: its tip distorts the shells the relaxation improves
  panel.weights.plateau = 0;
  panel.weights.damping_width = 0;
  panel.relax_on_release = true;
  DeformTool tool;
  REQUIRE(tool.lock(doc, node_at(10, 3)).ok());
  Result<ReleaseReport> r = tool.move_exactly(doc, Handle::kArrow, {3.0, 0, 0}, panel, quality::crash_preset());
  REQUIRE(r.ok());
  INFO(r->message);
  CHECK(doc.history().undo_count() == 1);
  CHECK(r->relaxed);
  CHECK(r->relaxed_nodes > 0);
  CHECK(doc.history().undo_step().edit.description.find(" + ") != std::string::npos);
  // One undo takes both back, bit for bit.
  REQUIRE(doc.undo().ok());
  CHECK(Snapshot(doc) == before);
}

TEST_CASE("manipulator: a disk drag slides the region in the plane of a flat strip") {
  edit::Document doc = strip();
  DeformTool tool;
  REQUIRE(tool.lock(doc, node_at(10, 3)).ok());
  DeformPanel panel = panel_without_relax();
  Result<ReleaseReport> r = tool.move_exactly(doc, Handle::kDisk, {0.6, 0.0, 0.0}, panel, quality::crash_preset());
  REQUIRE(r.ok());
  CHECK(doc.history().undo_count() == 1);
  CHECK(doc.model().nodes.x[node_at(10, 3).value] == doctest::Approx(10.6));
  for (double z : doc.model().nodes.z) CHECK(std::abs(z) < 1e-9);
}

TEST_CASE("manipulator: the document's node selection is the region; bad grabs are errors") {
  edit::Document doc = strip();
  DeformTool tool;
  CHECK_FALSE(tool.press(doc, Handle::kArrow, panel_without_relax(), quality::crash_preset()).ok());  // not locked
  CHECK_FALSE(tool.lock(doc, NodeIndex(1u << 30)).ok());
  std::vector<std::uint8_t> mask(doc.model().nodes.size(), 0);
  for (int i = 2; i <= 6; ++i)
    for (int j = 0; j <= kWidth; ++j) mask[node_at(i, j).value] = 1;
  Result<edit::Edit> select = edit::select_nodes_edit(doc, mask, edit::SelectMode::kReplace);
  REQUIRE(select.ok());
  REQUIRE(doc.apply_step(std::move(*select)).ok());
  const std::vector<std::uint8_t> region = deform_region(doc, node_at(4, 3), panel_without_relax());
  CHECK(region == mask);
  REQUIRE(tool.lock(doc, node_at(15, 3)).ok());  // outside the selection: the grab says why
  CHECK_FALSE(tool.press(doc, Handle::kArrow, panel_without_relax(), quality::crash_preset()).ok());
  CHECK_FALSE(tool.dragging());
}

TEST_CASE("manipulator on screen: hit tests of arrow and disk, and mouse moves to distances") {
  edit::Document doc = strip();
  DeformTool tool;
  REQUIRE(tool.lock(doc, node_at(10, 3)).ok());
  const std::optional<ManipulatorFrame> f = tool.frame(doc);
  REQUIRE(f.has_value());
  CHECK(f->normal.z == doctest::Approx(1.0));
  CHECK(f->size == doctest::Approx(4.0 * (2.0 + std::sqrt(2.0)) / 3.0));  // four mean distances to its shells' nodes
  // Looking at the strip obliquely (the arrow and the disk both visible).
  Camera cam;
  cam.target = {10, 3, 0};
  cam.forward = glm::normalize(glm::dvec3(0, 1, -1));
  cam.up = glm::normalize(glm::dvec3(0, 1, 1));
  cam.distance = 30;
  cam.near_plane = 1, cam.far_plane = 100;
  const int w = 800, h = 600;
  const ScreenManipulator s = project_manipulator(*f, cam, w, h);
  REQUIRE(s.visible);
  CHECK(hit_test(s, s.tip) == Handle::kArrow);
  CHECK(hit_test(s, 0.5 * (s.origin + s.tip) + glm::dvec2(0.3, 0)) == Handle::kArrow);
  CHECK(hit_test(s, s.origin + 0.5 * (s.disk[8] - s.origin)) == Handle::kDisk);
  CHECK(hit_test(s, s.origin + glm::dvec2(300, 200)) == Handle::kNone);
  // The mouse moved from the arrow's foot to its tip: the arrow's length along the normal.
  const std::optional<double> d = arrow_distance(*f, cam, w, h, s.origin, s.tip);
  REQUIRE(d.has_value());
  CHECK(*d == doctest::Approx(f->size));
  // On the disk: from the centre to the rim point at angle 0 is u times the disk radius.
  const std::optional<Vec3> v = disk_vector(*f, cam, w, h, s.origin, s.disk[0]);
  REQUIRE(v.has_value());
  CHECK(v->x == doctest::Approx(f->u.x * 0.5 * f->size).epsilon(1e-6));
  CHECK(v->y == doctest::Approx(f->u.y * 0.5 * f->size).epsilon(1e-6));
  CHECK(std::abs(v->z) < 1e-9);
  // Seen along the arrow, a drag cannot say how far.
  Camera down = cam;
  down.forward = {0, 0, -1};
  down.up = {0, 1, 0};
  CHECK_FALSE(arrow_distance(*f, down, w, h, s.origin, s.tip).has_value());
}

TEST_CASE("manipulator on screen: a far camera grows the widget to a grabbable size") {
  edit::Document doc = strip();
  DeformTool tool;
  REQUIRE(tool.lock(doc, node_at(10, 3)).ok());
  ManipulatorFrame f = *tool.frame(doc);
  const double mesh_size = f.size;
  Camera cam;
  cam.target = {10, 3, 0};
  cam.forward = glm::normalize(glm::dvec3(1, 0, -1));
  cam.up = glm::normalize(glm::dvec3(1, 0, 1));
  cam.distance = 2000;
  cam.near_plane = 1, cam.far_plane = 5000;
  fit_to_screen(f, cam, 600, 80.0);
  CHECK(f.size > mesh_size);
  const ScreenManipulator s = project_manipulator(f, cam, 800, 600);
  CHECK(glm::length(s.tip - s.origin) == doctest::Approx(80.0 * std::sqrt(0.5)).epsilon(0.08));  // 45 degrees to the view, its tip nearer
  cam.distance = 10;  // close: the mesh's size is kept
  ManipulatorFrame g = *tool.frame(doc);
  fit_to_screen(g, cam, 600, 80.0);
  CHECK(g.size == mesh_size);
}

// --- The rotation tool: axis, ring, arc drag (paper, Fig. 4(b)).

namespace {

// The strip's columns i >= `from` selected (through the document, as the editor's selection tools do).
void select_columns_from(edit::Document& doc, int from) {
  std::vector<std::uint8_t> mask(doc.model().nodes.size(), 0);
  for (int i = from; i <= kLength; ++i)
    for (int j = 0; j <= kWidth; ++j) mask[node_at(i, j).value] = 1;
  Result<edit::Edit> e = edit::select_nodes_edit(doc, mask, edit::SelectMode::kReplace);
  REQUIRE(e.ok());
  REQUIRE(doc.apply_step(std::move(*e)).ok());
}

}  // namespace

TEST_CASE("rotation: an arc drag released is one undo step equal to deform_edit's kRotate edit, free ends honoured") {
  for (const bool free_ends : {true, false}) {
    CAPTURE(free_ends);
    edit::Document doc = strip();
    select_columns_from(doc, 12);
    const quality::Criteria criteria = quality::crash_preset();
    DeformTool tool;
    // The axis across the strip through two picked nodes of column 14 (inside the selection:
    // on its held border the axis row would have nothing to turn).
    AxisSpec spec;
    spec.first = node_at(14, 0);
    spec.second = node_at(14, kWidth);
    spec.direction = AxisDirection::kSecondNode;
    REQUIRE(tool.set_axis(doc, spec).ok());
    CHECK(describe_axis(doc, spec) == "through nodes " + std::to_string(doc.model().nodes.label[node_at(14, 0).value]) +
                                          " and " + std::to_string(doc.model().nodes.label[node_at(14, kWidth).value]));
    DeformPanel panel = panel_without_relax();
    panel.free_ends = free_ends;
    REQUIRE(tool.press(doc, Handle::kArc, panel, criteria).ok());
    for (double a : {5.0, 12.0, 30.0}) REQUIRE(tool.drag({a, 0, 0}).ok());
    CHECK(tool.motion().kind == deform::MotionKind::kRotate);
    CHECK(tool.session().report().free_end == free_ends);
    const Snapshot before(doc);
    CHECK(Snapshot(doc) == before);  // the preview changes nothing

    deform::Motion motion;
    motion.kind = deform::MotionKind::kRotate;
    motion.axis_point = {14, 0, 0};
    motion.axis_direction = {0, 1, 0};
    motion.angle_deg = 30.0;
    // The same request the script's rotate without "grab" makes.
    edit::DeformGrabRequest request;
    request.free_ends = free_ends;
    request.rotation = motion;
    Result<edit::DeformSession> reference = edit::DeformSession::begin(doc, request, criteria);
    REQUIRE(reference.ok());
    Result<edit::Edit> expected =
        edit::deform_edit(doc, reference->grab(), panel.weights, std::nullopt, motion, nullptr);
    REQUIRE(expected.ok());

    Result<ReleaseReport> r = tool.release(doc);
    REQUIRE(r.ok());
    REQUIRE(doc.history().undo_count() == 2);  // the selection, the rotation
    const edit::MoveNodes& got = only_move(doc.history().undo_step().edit);
    const edit::MoveNodes& want = only_move(*expected);
    CHECK(got.nodes == want.nodes);
    CHECK(same_bits(got.new_x, want.new_x));
    CHECK(same_bits(got.new_y, want.new_y));
    CHECK(same_bits(got.new_z, want.new_z));
    // The free end (column 20, the strip's border inside the selection) turns by the whole angle
    // about the axis: z = -6 sin 30 (right-handed about +y takes +x to -z); held otherwise.
    const std::uint32_t end = node_at(kLength, 3).value;
    if (free_ends) {
      CHECK(doc.model().nodes.z[end] == doctest::Approx(-6.0 * std::sin(30.0 * std::numbers::pi / 180)));
      CHECK(doc.model().nodes.x[end] == doctest::Approx(14.0 + 6.0 * std::cos(30.0 * std::numbers::pi / 180)));
    } else {
      CHECK(doc.model().nodes.z[end] == 0.0);
    }
    CHECK(doc.undo().ok());
    CHECK(Snapshot(doc) == before);
  }
}

TEST_CASE("rotation: Esc during the arc drag leaves the model bit for bit; exact angle equals the dragged one") {
  edit::Document doc = strip();
  select_columns_from(doc, 8);
  const Snapshot start(doc);
  const auto versions = doc.versions().positions;
  DeformTool tool;
  AxisSpec spec;
  spec.first = node_at(10, 3);
  spec.direction = AxisDirection::kY;
  REQUIRE(tool.set_axis(doc, spec).ok());
  DeformPanel panel = panel_without_relax();
  Status pressed = tool.press(doc, Handle::kArc, panel, quality::crash_preset());
  const std::string why = pressed.ok() ? std::string() : pressed.error().to_string();
  INFO(why);
  REQUIRE(pressed.ok());
  REQUIRE(tool.drag({-20, 0, 0}).ok());
  CHECK(tool.has_preview());
  tool.cancel();
  CHECK_FALSE(tool.dragging());
  CHECK(Snapshot(doc) == start);
  CHECK(doc.versions().positions == versions);
  CHECK(doc.history().undo_count() == 1);  // the selection only

  // Numeric entry gives the same step as the drag to the same angle.
  REQUIRE(tool.press(doc, Handle::kArc, panel, quality::crash_preset()).ok());
  REQUIRE(tool.drag({-20, 0, 0}).ok());
  REQUIRE(tool.release(doc).ok());
  const Snapshot dragged(doc);
  REQUIRE(doc.undo().ok());
  REQUIRE(tool.move_exactly(doc, Handle::kArc, {-20, 0, 0}, panel, quality::crash_preset()).ok());
  CHECK(Snapshot(doc) == dragged);
  CHECK_FALSE(Snapshot(doc) == start);
}

TEST_CASE("rotation axis: errors are named, directions resolved") {
  edit::Document doc = strip();
  DeformTool tool;
  AxisSpec same;
  same.first = same.second = node_at(3, 3);
  same.direction = AxisDirection::kSecondNode;
  Status s = tool.set_axis(doc, same);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().to_string().find("lie at one place") != std::string::npos);
  CHECK_FALSE(tool.axis_spec().has_value());
  AxisSpec typed;
  typed.first = node_at(3, 3);
  typed.direction = AxisDirection::kTyped;
  typed.typed = {0, 0, 0};
  CHECK_FALSE(tool.set_axis(doc, typed).ok());
  typed.typed = {0, 0, std::numeric_limits<double>::quiet_NaN()};
  CHECK_FALSE(tool.set_axis(doc, typed).ok());
  typed.typed = {0, 3, 4};
  REQUIRE(tool.set_axis(doc, typed).ok());
  Result<RotationAxis> a = resolve_axis(doc, typed);
  REQUIRE(a.ok());
  CHECK(a->direction.y == doctest::Approx(0.6));
  CHECK(a->direction.z == doctest::Approx(0.8));
  AxisSpec normal;
  normal.first = node_at(3, 3);
  normal.direction = AxisDirection::kNormal;
  a = resolve_axis(doc, normal);
  REQUIRE(a.ok());
  CHECK(std::abs(a->direction.z) == doctest::Approx(1.0));
  AxisSpec outside;
  outside.first = NodeIndex(100000);
  CHECK_FALSE(resolve_axis(doc, outside).ok());
  // Pressing the arc without an axis is refused.
  DeformTool bare;
  CHECK_FALSE(bare.press(doc, Handle::kArc, panel_without_relax(), quality::crash_preset()).ok());
}

TEST_CASE("rotation on screen: the ring's hit test and the arc's angle, face-on and edge-on") {
  RingFrame f;
  f.center = {0, 0, 0};
  f.axis = {0, 0, 1};
  f.u = {1, 0, 0};
  f.v = {0, 1, 0};
  f.radius = 2;
  const int w = 800, h = 600;
  // Looking down the axis (-z), y up on screen: the ring is a circle.
  Camera top;
  top.target = {0, 0, 0};
  top.forward = {0, 0, -1};
  top.up = {0, 1, 0};
  top.distance = 20;
  top.near_plane = 1, top.far_plane = 100;
  const ScreenRing s = project_ring(f, top, w, h);
  REQUIRE(s.visible);
  CHECK(hit_ring(s, s.rim[0]));
  CHECK(hit_ring(s, s.rim[16] + glm::dvec2(3, 0)));
  CHECK_FALSE(hit_ring(s, s.center));
  // A quarter turn from u to v on the rim: +90 degrees about +z (right-handed).
  std::optional<double> a = arc_angle(f, top, w, h, s.rim[0], s.rim[16]);
  REQUIRE(a.has_value());
  CHECK(*a == doctest::Approx(90.0).epsilon(1e-6));
  // Anywhere along the same rays (inside or outside the rim) the same angle.
  a = arc_angle(f, top, w, h, s.center + 0.5 * (s.rim[0] - s.center), s.center + 2.0 * (s.rim[16] - s.center));
  REQUIRE(a.has_value());
  CHECK(*a == doctest::Approx(90.0).epsilon(1e-6));
  // Back again: the opposite sign.
  a = arc_angle(f, top, w, h, s.rim[16], s.rim[0]);
  REQUIRE(a.has_value());
  CHECK(*a == doctest::Approx(-90.0).epsilon(1e-6));
  // From below (looking up +z) the same world turn still reads +90.
  Camera below = top;
  below.forward = {0, 0, 1};
  const ScreenRing sb = project_ring(f, below, w, h);
  a = arc_angle(f, below, w, h, sb.rim[0], sb.rim[16]);
  REQUIRE(a.has_value());
  CHECK(*a == doctest::Approx(90.0).epsilon(1e-6));
  // The centre says no direction.
  CHECK_FALSE(arc_angle(f, top, w, h, s.center, s.rim[8]).has_value());
  // Nearly edge-on (the view 5 degrees off the ring's plane): the rim points' angles.
  Camera edge;
  edge.target = {0, 0, 0};
  const double tilt = 5.0 * std::numbers::pi / 180;
  edge.forward = glm::normalize(glm::dvec3(0, std::cos(tilt), -std::sin(tilt)));
  edge.up = glm::normalize(glm::cross(glm::cross(edge.forward, glm::dvec3(0, 0, 1)), edge.forward));
  edge.distance = 20;
  edge.near_plane = 1, edge.far_plane = 100;
  const ScreenRing se = project_ring(f, edge, w, h);
  REQUIRE(se.visible);
  a = arc_angle(f, edge, w, h, se.rim[0], se.rim[8]);  // u to 45 degrees, the near half of the rim
  REQUIRE(a.has_value());
  CHECK(*a == doctest::Approx(45.0).epsilon(0.02));
  // Past half a turn the unwrapped angle keeps counting.
  CHECK(unwrap_angle(170.0, -175.0) == doctest::Approx(185.0));
  CHECK(unwrap_angle(-170.0, 175.0) == doctest::Approx(-185.0));
  CHECK(unwrap_angle(10.0, 20.0) == doctest::Approx(20.0));
  CHECK(unwrap_angle(350.0, -5.0) == doctest::Approx(355.0));
}

TEST_CASE("rotation ring: sized to the mesh, grown on screen for a far camera") {
  edit::Document doc = strip();
  DeformTool tool;
  CHECK_FALSE(tool.ring(doc).has_value());
  AxisSpec spec;
  spec.first = node_at(10, 3);
  spec.direction = AxisDirection::kX;
  REQUIRE(tool.set_axis(doc, spec).ok());
  std::optional<RingFrame> f = tool.ring(doc);
  REQUIRE(f.has_value());
  CHECK(f->axis.x == doctest::Approx(1.0));
  CHECK(std::abs(dot(f->u, f->axis)) < 1e-12);
  CHECK(norm(cross(f->u, f->v) - f->axis) < 1e-12);
  const double mesh = f->radius;
  Camera far;
  far.target = {10, 3, 0};
  far.forward = {-1, 0, 0};
  far.up = {0, 0, 1};
  far.distance = 3000;
  far.near_plane = 1, far.far_plane = 5000;
  fit_ring_to_screen(*f, far, 600, 70.0);
  CHECK(f->radius > mesh);
  const ScreenRing s = project_ring(*f, far, 800, 600);
  CHECK(glm::length(s.rim[0] - s.center) == doctest::Approx(70.0).epsilon(0.05));
}
