// The editor's manipulator without a window (editor/app/deform_tool.h): a scripted drag on the
// arrow is one undo step equal to deform_edit's edit for the same parameters; Esc leaves the
// model bit for bit; relax on release folds into the same step; the disk slides in the plane;
// the screen geometry's hit tests and mouse-to-distance maths.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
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
