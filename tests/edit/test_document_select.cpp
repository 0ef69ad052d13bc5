// The document's selection tools: the visibility scene kept up to date (refit after moves,
// rebuild after a topology change), the registered names of the expression language
// (feature:N, lasso, visible, named sets) and the set operations on the selections as edits.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "core/camera/camera.h"
#include "core/edit/document.h"
#include "core/select/feature_region.h"
#include "core/select/lasso.h"
#include "core/select/sets.h"
#include "core/select/visibility.h"
#include "tests/edit/edit_test_support.h"

namespace mw {
namespace {

constexpr int kWidth = 320, kHeight = 240;

Camera iso_camera(const Model& m) { return fit_camera(m.bounding_box(), ViewPreset::kIso, double(kWidth) / kHeight, true); }

// Moves the nodes well inside the bounding box (so a fresh build shifts the float copies by the
// same centre and must agree bit for bit) by `d` along each axis.
edit::Edit move_interior(const edit::Document& doc, double d, std::size_t stride) {
  const Nodes& n = doc.model().nodes;
  const BoundingBox box = doc.model().bounding_box();
  const double margin = 2 * std::abs(d);
  std::vector<NodeIndex> idx;
  std::vector<double> x, y, z;
  for (std::size_t i = 0; i < n.size(); i += stride) {
    const double p[3] = {n.x[i], n.y[i], n.z[i]};
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && p[a] > box.min[a] + margin && p[a] < box.max[a] - margin;
    if (!inside) continue;
    idx.push_back(NodeIndex(static_cast<std::uint32_t>(i)));
    x.push_back(n.x[i] + d);
    y.push_back(n.y[i] - d);
    z.push_back(n.z[i] + d);
  }
  REQUIRE(idx.size() > 10);
  auto e = edit::move_nodes_edit(doc, idx, x, y, z);
  REQUIRE(e.ok());
  return std::move(*e);
}

std::vector<std::uint8_t> eval(edit::Document& doc, const std::string& text) {
  auto r = select::select_nodes(text, doc.model(), doc.sources());
  REQUIRE_MESSAGE(r.ok(), text << ": " << (r.ok() ? "" : r.error().message));
  return std::move(*r);
}

TEST_CASE("document: the visibility scene is refitted after moves and equals a fresh build") {
  edit::Document doc = test::small_document();
  const select::View view{iso_camera(doc.model()), kWidth, kHeight};
  auto first = doc.visibility_scene();
  REQUIRE(first.ok());
  const std::vector<std::uint32_t> ids_before = (*first)->render_ids(view);
  const std::uint64_t topology = (*first)->topology_version();

  REQUIRE(doc.apply(move_interior(doc, 3.0, 3)).ok());
  REQUIRE(doc.apply(move_interior(doc, -1.5, 7)).ok());  // two log entries since the build
  auto refitted = doc.visibility_scene();
  REQUIRE(refitted.ok());
  const select::VisibilityScene& scene = **refitted;
  CHECK(scene.topology_version() == topology);  // refitted, not rebuilt
  CHECK(scene.positions_version() == doc.model().versions().positions);

  auto fresh = select::VisibilityScene::build(doc.model());
  REQUIRE(fresh.ok());
  const std::vector<std::uint32_t> ids = scene.render_ids(view);
  CHECK(ids == fresh->render_ids(view));
  CHECK(ids != ids_before);  // the moves are seen at all

  // visible_nodes through the document: its own ID image, or the one given, as a fresh scene.
  const std::vector<std::uint8_t> used = select::used_node_mask(doc.model()).bytes;
  const Topology topo = build_topology(doc.model());
  const std::vector<std::uint8_t> want = select::visible_nodes(*fresh, doc.model(), topo, view, ids, used);
  CHECK(select::mask_count(want) > 0);
  CHECK(select::mask_count(want) < select::mask_count(used));
  std::vector<std::uint32_t> fresh_ids(ids.size());
  std::vector<float> fresh_depth(ids.size());
  fresh->render_ids(view, fresh_ids, fresh_depth);
  CHECK(fresh_ids == ids);
  const std::vector<std::uint8_t> want_headless =
      select::visible_nodes(*fresh, doc.model(), topo, view, fresh_ids, fresh_depth, used);
  auto headless = doc.visible_nodes(view.camera, kWidth, kHeight);
  REQUIRE(headless.ok());
  CHECK(*headless == want_headless);
  auto given = doc.visible_nodes(view.camera, kWidth, kHeight, used, ids);
  REQUIRE(given.ok());
  CHECK(*given == want);

  // Undo is a move too: refitted back to the first image.
  REQUIRE(doc.undo().ok());
  REQUIRE(doc.undo().ok());
  auto back = doc.visibility_scene();
  REQUIRE(back.ok());
  CHECK((*back)->render_ids(view) == ids_before);

  // Bad sizes are errors, not reads out of range.
  CHECK(!doc.visible_nodes(view.camera, kWidth, kHeight, std::vector<std::uint8_t>(3, 1)).ok());
  CHECK(!doc.visible_nodes(view.camera, kWidth, kHeight, {}, std::vector<std::uint32_t>(5, 0)).ok());
  CHECK(!doc.visible_nodes(view.camera, 0, kHeight).ok());
  CHECK(!doc.visible_nodes(view.camera, 1 << 20, 1 << 20).ok());
}

TEST_CASE("document: the visibility scene is rebuilt after a topology change") {
  edit::Document doc = test::small_document();
  auto scene = doc.visibility_scene();
  REQUIRE(scene.ok());
  const std::size_t live = (*scene)->primitive_count();
  REQUIRE(live == doc.model().shells.size());
  edit::SetShellFlags del;
  del.shells = {ShellIndex(5)};
  del.old_flags = {doc.model().shells.flags[5]};
  del.new_flags = {static_cast<std::uint8_t>(doc.model().shells.flags[5] | kShellDeleted)};
  REQUIRE(doc.apply(edit::Edit{"delete shell", {del}}).ok());
  auto rebuilt = doc.visibility_scene();
  REQUIRE(rebuilt.ok());
  CHECK((*rebuilt)->topology_version() == doc.model().versions().topology);
  CHECK((*rebuilt)->primitive_count() == live - 1);
  const select::View view{iso_camera(doc.model()), kWidth, kHeight};
  auto fresh = select::VisibilityScene::build(doc.model());
  REQUIRE(fresh.ok());
  CHECK((*rebuilt)->render_ids(view) == fresh->render_ids(view));
}

TEST_CASE("document: feature:N, lasso, visible and named sets evaluate through sources()") {
  edit::Document doc = test::small_document();
  const Model& m = doc.model();
  const std::size_t n = m.nodes.size();

  // feature:N: the region grown from the shell labelled N with the document's params.
  const std::string feature = "feature:" + std::to_string(m.shells.label[0]);
  auto want_region = select::feature_region_node_mask(m, build_topology(m), feature, doc.feature_params());
  REQUIRE(want_region.ok());
  CHECK(select::mask_count(*want_region) > 0);
  CHECK(eval(doc, feature) == *want_region);
  CHECK(eval(doc, "FEATURE:" + std::to_string(m.shells.label[0])) == *want_region);  // names in any case
  auto missing = select::select_nodes("feature:999999999", m, doc.sources());
  REQUIRE(!missing.ok());
  CHECK(missing.error().code == ErrorCode::kReference);

  // Unknown names stay errors, lasso and visible included until a tool stored them.
  for (const char* unknown : {"doors", "lasso", "visible", "region:3"}) {
    auto r = select::select_nodes(unknown, m, doc.sources());
    REQUIRE(!r.ok());
    CHECK(r.error().code == ErrorCode::kReference);
  }

  // A named set.
  const std::vector<std::uint32_t> members{1, 7, 20};
  REQUIRE(doc.apply(*edit::set_named_set_edit(doc, "doors", edit::SetKind::kNodes, members)).ok());
  std::vector<std::uint8_t> doors(n, 0);
  for (std::uint32_t i : members) doors[i] = 1;
  CHECK(eval(doc, "doors") == doors);

  // lasso: the nodes inside a rectangle over the middle of the view, stored as the set "lasso".
  const Camera camera = iso_camera(m);
  const std::vector<glm::dvec2> polygon{{80, 60}, {240, 60}, {240, 180}, {80, 180}};
  auto lasso = select::lasso_select(polygon, m, camera, kWidth, kHeight);
  REQUIRE(lasso.ok());
  REQUIRE(lasso->count > 0);
  REQUIRE(doc.apply(*edit::lasso_set_edit(doc, lasso->mask)).ok());
  CHECK(eval(doc, "lasso") == lasso->mask);

  // visible: the document's visible-only result, stored as the set "visible".
  auto visible = doc.visible_nodes(camera, kWidth, kHeight);
  REQUIRE(visible.ok());
  REQUIRE(doc.apply(*edit::visible_set_edit(doc, *visible)).ok());
  CHECK(eval(doc, "visible") == *visible);
  std::vector<std::uint8_t> both(n, 0);
  for (std::size_t i = 0; i < n; ++i) both[i] = lasso->mask[i] && (*visible)[i];
  CHECK(eval(doc, "lasso and visible") == both);
  CHECK(!edit::lasso_set_edit(doc, std::vector<std::uint8_t>(n + 1, 0)).ok());  // wrong size

  // Undo takes the tool results back like any set change.
  REQUIRE(doc.undo().ok());
  CHECK(!select::select_nodes("visible", m, doc.sources()).ok());
  CHECK(eval(doc, "lasso") == lasso->mask);
  REQUIRE(doc.undo().ok());
  CHECK(!select::select_nodes("lasso", m, doc.sources()).ok());

  // Which names a set may have.
  for (const char* ok : {"lasso", "visible", "doors", "feature_doors", "set:doors", "region.3"})
    CHECK_MESSAGE(edit::valid_set_name(ok), ok);
  for (const char* bad : {"feature:12", "Feature:3", "selected_shells", "selected", "ALL", "and", "part", "9lives", ""})
    CHECK_MESSAGE(!edit::valid_set_name(bad), bad);
  CHECK(!edit::valid_set_name(std::string(257, 'a')));
}

// A few scattered nodes (shells) selected as the start of ring operations.
edit::Document seeded_document() {
  edit::Document doc = test::small_document();
  std::vector<std::uint8_t> nodes(doc.model().nodes.size(), 0), shells(doc.model().shells.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); i += 97) nodes[i] = 1;
  for (std::size_t s = 0; s < shells.size(); s += 53) shells[s] = 1;
  REQUIRE(doc.apply(*edit::select_nodes_edit(doc, nodes, edit::SelectMode::kReplace)).ok());
  REQUIRE(doc.apply(*edit::select_shells_edit(doc, shells, edit::SelectMode::kReplace)).ok());
  return doc;
}

// Applies `e`, checks the selections against the wanted ones, then undo restores every byte.
void apply_and_undo(edit::Document& doc, const edit::Edit& e, const std::vector<std::uint8_t>& want_nodes,
                    const std::vector<std::uint8_t>& want_shells) {
  const test::Snapshot before = test::snapshot(doc);
  const std::vector<std::uint8_t> node_flags = doc.model().nodes.flags, shell_flags = doc.model().shells.flags;
  REQUIRE(!e.empty());
  REQUIRE(doc.apply(e).ok());
  CHECK(doc.node_selection() == want_nodes);
  CHECK(doc.shell_selection() == want_shells);
  REQUIRE(doc.undo().ok());
  CHECK(test::snapshot(doc) == before);
  CHECK(doc.model().nodes.flags == node_flags);
  CHECK(doc.model().shells.flags == shell_flags);
  REQUIRE(doc.redo().ok());
  CHECK(doc.node_selection() == want_nodes);
  REQUIRE(doc.undo().ok());
}

TEST_CASE("document: grow and shrink of the selections by rings are undoable edits") {
  edit::Document doc = seeded_document();
  const Model& m = doc.model();
  const Topology topo = build_topology(m);
  const std::vector<std::uint8_t> nodes = doc.node_selection(), shells = doc.shell_selection();
  for (int rings : {1, 2}) {
    select::NodeMask grown(nodes);
    select::grow(m, topo, grown, rings);
    CHECK(select::count(grown) > select::mask_count(nodes));
    apply_and_undo(doc, edit::grow_selection_edit(doc, edit::SetKind::kNodes, rings), grown.bytes, shells);

    select::ShellMask grown_shells(shells);
    select::grow(m, topo, grown_shells, rings);
    apply_and_undo(doc, edit::grow_selection_edit(doc, edit::SetKind::kShells, rings), nodes, grown_shells.bytes);
  }
  // Shrink a grown selection: select the two-ring growth first, then shrink by one ring.
  select::NodeMask big(nodes);
  select::grow(m, topo, big, 2);
  REQUIRE(doc.apply(*edit::select_nodes_edit(doc, big.bytes, edit::SelectMode::kReplace)).ok());
  select::NodeMask shrunk = big;
  select::shrink(m, topo, shrunk, 1);
  CHECK(select::count(shrunk) < select::count(big));
  CHECK(select::count(shrunk) > 0);
  apply_and_undo(doc, edit::shrink_selection_edit(doc, edit::SetKind::kNodes, 1), shrunk.bytes, shells);
  select::ShellMask big_shells(shells);
  select::grow(m, topo, big_shells, 2);
  REQUIRE(doc.apply(*edit::select_shells_edit(doc, big_shells.bytes, edit::SelectMode::kReplace)).ok());
  select::ShellMask shrunk_shells = big_shells;
  select::shrink(m, topo, shrunk_shells, 1);
  CHECK(select::count(shrunk_shells) < select::count(big_shells));
  apply_and_undo(doc, edit::shrink_selection_edit(doc, edit::SetKind::kShells, 1), big.bytes, shrunk_shells.bytes);
  // No rings: nothing to do.
  CHECK(edit::grow_selection_edit(doc, edit::SetKind::kNodes, 0).empty());
  CHECK(edit::shrink_selection_edit(doc, edit::SetKind::kShells, -3).empty());
}

TEST_CASE("document: node <-> shell selection conversions are undoable edits") {
  edit::Document doc = seeded_document();
  const Model& m = doc.model();
  const Topology topo = build_topology(m);
  // Grow the node seeds so that some shells have all their nodes selected.
  select::NodeMask nodes(doc.node_selection());
  select::grow(m, topo, nodes, 1);
  REQUIRE(doc.apply(*edit::select_nodes_edit(doc, nodes.bytes, edit::SelectMode::kReplace)).ok());
  const std::vector<std::uint8_t> shells = doc.shell_selection();

  const select::ShellMask all = select::shells_of_nodes(m, nodes, select::ShellRule::kAllNodes);
  const select::ShellMask any = select::shells_of_nodes(m, nodes, select::ShellRule::kAnyNode);
  CHECK(select::count(all) > 0);
  CHECK(select::count(any) > select::count(all));
  apply_and_undo(doc, edit::shells_from_node_selection_edit(doc, select::ShellRule::kAllNodes), nodes.bytes, all.bytes);
  apply_and_undo(doc, edit::shells_from_node_selection_edit(doc, select::ShellRule::kAnyNode), nodes.bytes, any.bytes);
  select::ShellMask added(shells);
  select::add(added, all);
  apply_and_undo(doc, edit::shells_from_node_selection_edit(doc, select::ShellRule::kAllNodes, edit::SelectMode::kAdd),
                 nodes.bytes, added.bytes);

  const select::NodeMask of_shells = select::nodes_of_shells(m, select::ShellMask(shells));
  apply_and_undo(doc, edit::nodes_from_shell_selection_edit(doc), of_shells.bytes, shells);
  select::NodeMask minus = nodes;
  select::subtract(minus, of_shells);
  apply_and_undo(doc, edit::nodes_from_shell_selection_edit(doc, edit::SelectMode::kSubtract), minus.bytes, shells);
}

}  // namespace
}  // namespace mw
