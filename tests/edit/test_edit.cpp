// Edits as values: inverse, bytes, moved nodes, topology; apply + inverse restores the model bit
// for bit; validation errors leave it untouched.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "core/edit/document.h"
#include "core/edit/edit.h"
#include "tests/edit/edit_test_support.h"
#include "tests/support/test_paths.h"

namespace mw {
namespace {

edit::MoveNodes move_of(const Model& m, std::initializer_list<std::uint32_t> nodes, double dx) {
  edit::MoveNodes c;
  for (std::uint32_t i : nodes) {
    c.nodes.push_back(NodeIndex(i));
    c.old_x.push_back(m.nodes.x[i]);
    c.old_y.push_back(m.nodes.y[i]);
    c.old_z.push_back(m.nodes.z[i]);
    c.new_x.push_back(m.nodes.x[i] + dx);
    c.new_y.push_back(m.nodes.y[i]);
    c.new_z.push_back(m.nodes.z[i] - dx);
  }
  return c;
}

TEST_CASE("edit: inverse swaps the sides and reverses the order; twice is the identity") {
  const Model m = test::small_model();
  edit::Edit e;
  e.description = "two";
  e.changes.push_back(move_of(m, {3, 1}, 0.5));
  edit::SetNamedSet s;
  s.name = "a";
  s.exists_after = true;
  s.new_members = {1, 2};
  e.changes.push_back(s);
  const edit::Edit inv = edit::inverse(e);
  REQUIRE(inv.changes.size() == 2);
  const auto& is = std::get<edit::SetNamedSet>(inv.changes[0]);
  CHECK(is.existed_before);
  CHECK(!is.exists_after);
  CHECK(is.old_members == std::vector<std::uint32_t>{1, 2});
  const auto& im = std::get<edit::MoveNodes>(inv.changes[1]);
  CHECK(im.new_x == std::get<edit::MoveNodes>(e.changes[0]).old_x);
  CHECK(im.old_x == std::get<edit::MoveNodes>(e.changes[0]).new_x);
  const edit::Edit back = edit::inverse(inv);
  CHECK(std::get<edit::MoveNodes>(back.changes[0]).new_x == std::get<edit::MoveNodes>(e.changes[0]).new_x);
  CHECK(std::get<edit::SetNamedSet>(back.changes[1]).exists_after);
}

TEST_CASE("edit: 52 bytes per moved node; moved nodes ascending and unique; topology changes") {
  const Model m = test::small_model();
  edit::Edit e;
  e.changes.push_back(move_of(m, {9, 2, 5}, 1.0));
  e.changes.push_back(move_of(m, {2, 7}, 2.0));
  CHECK(edit::edit_bytes(e) == 5 * 52);
  CHECK(edit::moved_nodes(e) == std::vector<std::uint32_t>{2, 5, 7, 9});
  CHECK(!edit::changes_topology(e));
  edit::SetShellFlags sel;
  sel.shells = {ShellIndex(0)};
  sel.old_flags = {0};
  sel.new_flags = {kShellSelected};
  e.changes.push_back(sel);
  CHECK(!edit::changes_topology(e));  // selection only
  edit::SetShellFlags del = sel;
  del.new_flags = {kShellDeleted};
  e.changes.push_back(del);
  CHECK(edit::changes_topology(e));
}

TEST_CASE("edit: apply then the returned inverse restores everything bit for bit") {
  edit::Document doc = test::small_document();
  const test::Snapshot before = test::snapshot(doc);
  const Model& m = doc.model();
  edit::Edit e;
  e.description = "everything";
  e.changes.push_back(move_of(m, {0, 10, 20}, 0.25));
  {
    edit::SetNodeFlags f;
    f.nodes = {NodeIndex(4), NodeIndex(5)};
    f.old_flags = {m.nodes.flags[4], m.nodes.flags[5]};
    f.new_flags = {kNodeSelected, kNodeLocked};
    e.changes.push_back(f);
    edit::SetShellFlags s;
    s.shells = {ShellIndex(3), ShellIndex(8)};
    s.old_flags = {m.shells.flags[3], m.shells.flags[8]};
    s.new_flags = {kShellDeleted, kShellSelected};
    e.changes.push_back(s);
  }
  const std::uint32_t n0 = static_cast<std::uint32_t>(m.nodes.size()), s0 = static_cast<std::uint32_t>(m.shells.size());
  {
    edit::AppendNodes an;
    an.first = NodeIndex(n0);
    an.label = {90000001, 90000002, 90000003};
    an.x = {1, 2, 3};
    an.y = {0, 0, 1};
    an.z = {0.5, 0.5, 0.5};
    an.flags = {0, kNodeSelected, 0};
    e.changes.push_back(an);
    edit::AppendShells as;
    as.first = ShellIndex(s0);
    as.nodes = {{n0, n0 + 1, n0 + 2, n0 + 2}};
    as.label = {90000001};
    as.part = {0};
    as.type = {ShellType::kTria3};
    as.flags = {0};
    if (!m.shells.thickness.empty()) as.thickness = {{1.5, 1.5, 1.5, std::numeric_limits<double>::quiet_NaN()}};
    if (!m.shells.offset.empty()) as.offset = {0.0};
    if (!m.shells.midside.empty()) as.midside = {{kNoIndex, kNoIndex, kNoIndex, kNoIndex}};
    e.changes.push_back(as);
    edit::SetNamedSet ns;
    ns.name = "fresh";
    ns.kind = edit::SetKind::kNodes;
    ns.exists_after = true;
    ns.new_members = {1, n0 + 2};
    e.changes.push_back(ns);
  }
  const Versions v0 = doc.versions();
  auto inv = doc.apply(e);
  REQUIRE_MESSAGE(inv.ok(), inv.error().to_string());
  CHECK(doc.model().nodes.size() == n0 + 3);
  CHECK(doc.model().shells.size() == s0 + 1);
  CHECK(doc.deck().source.node_cards.size() == n0 + 3);
  CHECK(!doc.deck().source.node_cards.back().valid());
  CHECK(doc.deck().source.shell_cards.size() == s0 + 1);
  CHECK(doc.named_set("fresh") != nullptr);
  CHECK(doc.versions().topology > v0.topology);
  CHECK(doc.versions().positions > v0.positions);
  CHECK(doc.versions().selection > v0.selection);
  CHECK(test::snapshot(doc) != before);
  // The inverse, applied as a new edit, restores the model; so does undo of the original.
  const test::Snapshot after = test::snapshot(doc);
  auto again = doc.apply(*inv);
  REQUIRE_MESSAGE(again.ok(), again.error().to_string());
  CHECK(test::snapshot(doc) == before);
  REQUIRE(doc.undo().ok());
  CHECK(test::snapshot(doc) == after);
  REQUIRE(doc.undo().ok());
  CHECK(test::snapshot(doc) == before);
  CHECK(doc.topology().built_from_version == doc.versions().topology);
}

// Each bad edit returns an error naming the change and leaves model and versions untouched.
TEST_CASE("edit: validation errors change nothing") {
  edit::Document doc = test::small_document();
  const Model& m = doc.model();
  const test::Snapshot before = test::snapshot(doc);
  const Versions v0 = doc.versions();
  const std::uint32_t n0 = static_cast<std::uint32_t>(m.nodes.size());
  std::vector<std::pair<const char*, edit::Edit>> bad;
  auto with = [&](const char* why, std::vector<edit::Change> changes) { bad.push_back({why, edit::Edit{why, std::move(changes)}}); };
  {
    auto c = move_of(m, {1, 2}, 1.0);
    c.old_x[1] += 1e-12;  // one ulp-ish off: old values must match bit for bit
    with("stale old position", {move_of(m, {7}, 1.0), c});
  }
  {
    auto c = move_of(m, {1}, 1.0);
    c.nodes[0] = NodeIndex(n0);
    with("index out of range", {c});
  }
  {
    auto c = move_of(m, {4, 4}, 1.0);
    with("duplicate index", {c});
  }
  {
    auto c = move_of(m, {4}, 1.0);
    c.new_y.push_back(0);
    with("not parallel", {c});
  }
  {
    auto c = move_of(m, {4}, 1.0);
    c.new_z[0] = std::numeric_limits<double>::quiet_NaN();
    with("NaN position", {c});
  }
  {
    edit::AppendNodes an;
    an.first = NodeIndex(n0 + 1);
    an.label = {99999999};
    an.x = an.y = an.z = {0};
    an.flags = {0};
    with("append not at the end", {an});
    an.first = NodeIndex(n0);
    an.label = {m.nodes.label[0]};
    with("append a label that exists", {an});
  }
  {
    edit::AppendNodes rm;
    rm.remove = true;
    rm.first = NodeIndex(n0 - 1);
    rm.label = {m.nodes.label[n0 - 1]};
    rm.x = {m.nodes.x[n0 - 1]};
    rm.y = {m.nodes.y[n0 - 1]};
    rm.z = {m.nodes.z[n0 - 1]};
    rm.flags = {m.nodes.flags[n0 - 1]};
    with("remove a node a shell uses", {rm});
  }
  {
    edit::SetShellFlags s;
    s.shells = {ShellIndex(0)};
    s.old_flags = {m.shells.flags[0]};
    s.new_flags = {0x80};
    with("undefined flag bit", {move_of(m, {3}, 1.0), s});
  }
  {
    edit::SetNamedSet ns;
    ns.name = "selected";
    ns.exists_after = true;
    with("reserved set name", {ns});
    ns.name = "ok";
    ns.new_members = {5, 3};
    with("members not sorted", {ns});
    ns.new_members = {n0};
    with("member out of range", {ns});
    ns.new_members = {};
    ns.existed_before = true;
    with("set that does not exist", {ns});
  }
  for (const auto& item : bad) {
    // Not a structured binding: clang 14 cannot capture one in CAPTURE's lambda.
    const auto& why = item.first;
    const auto& e = item.second;
    CAPTURE(why);
    auto r = doc.apply(e);
    REQUIRE(!r.ok());
    CHECK(r.error().code == ErrorCode::kInvalidArgument);
    CHECK(r.error().message.find("change ") == 0);
    CHECK(test::snapshot(doc) == before);
    CHECK(doc.versions().positions == v0.positions);
    CHECK(doc.versions().topology == v0.topology);
    CHECK(doc.versions().selection == v0.selection);
    CHECK(!doc.can_undo());
  }
}

TEST_CASE("edit: deck nodes and shells cannot be removed, only deleted") {
  // A document read from a deck: every node and shell has a card.
  const auto dir = test::output_dir("edit_remove_deck");
  const Model m0 = test::small_model(generate::Preset::kPlate);
  REQUIRE(io::export_deck(m0, io::DeckFormat::kLsDyna, dir / "plate.k").ok());
  auto doc = edit::Document::open(dir / "plate.k");
  REQUIRE(doc.ok());
  const Model& m = doc->model();
  const std::uint32_t s_last = static_cast<std::uint32_t>(m.shells.size() - 1);
  edit::AppendShells rm;
  rm.remove = true;
  rm.first = ShellIndex(s_last);
  rm.nodes = {m.shells.nodes[s_last]};
  rm.label = {m.shells.label[s_last]};
  rm.part = {m.shells.part[s_last]};
  rm.type = {m.shells.type[s_last]};
  rm.flags = {m.shells.flags[s_last]};
  if (!m.shells.thickness.empty()) rm.thickness = {m.shells.thickness[s_last]};
  if (!m.shells.offset.empty()) rm.offset = {m.shells.offset[s_last]};
  if (!m.shells.midside.empty()) rm.midside = {m.shells.midside[s_last]};
  auto r = doc->apply(edit::Edit{"remove", {rm}});
  REQUIRE(!r.ok());
  CHECK(r.error().message.find("comes from the deck") != std::string::npos);
}

}  // namespace
}  // namespace mw
