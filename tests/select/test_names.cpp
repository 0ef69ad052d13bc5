// Registered names of the expression language (core/select/selection.h): each built-in name,
// names from fixed sets and from the on-demand resolver, the lasso and visible sets as tools
// produce them, and the errors of names nobody provides.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "core/select/lasso.h"
#include "core/select/selection.h"
#include "core/select/sets.h"
#include "tests/topology/mesh_builders.h"

namespace {

using mw::select::mask_indices;
using mw::select::select_nodes;
using mw::select::Sources;
using Mask = std::vector<std::uint8_t>;

// 4 x 3 quads: nodes 1..20 (index = label - 1), shells 1..12.
mw::Model small_grid() { return mw::test::grid_model(4, 3); }

Mask mask_of(std::size_t n, std::initializer_list<std::uint32_t> in) {
  Mask m(n, 0);
  for (std::uint32_t i : in) m[i] = 1;
  return m;
}

void check_unknown(const std::string& text, const mw::Model& m, const Sources& src, int column,
                   const std::string& name) {
  CAPTURE(text);
  auto r = select_nodes(text, m, src);
  REQUIRE(!r.ok());
  CHECK(r.error().code == mw::ErrorCode::kReference);
  CHECK(r.error().column == column);
  CHECK(r.error().message.find("'" + name + "'") != std::string::npos);
}

}  // namespace

TEST_CASE("names: selected, locked and selected_shells read the model's flags") {
  mw::Model m = small_grid();
  m.nodes.flags[3] |= mw::kNodeSelected;
  m.nodes.flags[7] |= mw::kNodeSelected | mw::kNodeLocked;
  m.nodes.flags[19] |= mw::kNodeLocked;
  CHECK(mask_indices(*select_nodes("selected", m)) == std::vector<std::uint32_t>{3, 7});
  CHECK(mask_indices(*select_nodes("LOCKED", m)) == std::vector<std::uint32_t>{7, 19});
  CHECK(mask_indices(*select_nodes("selected and not locked", m)) == std::vector<std::uint32_t>{3});
  // Shell 0 (nodes 0 1 6 5) selected; shell 5 selected but deleted: not taken.
  m.shells.flags[0] |= mw::kShellSelected;
  m.shells.flags[5] |= mw::kShellSelected | mw::kShellDeleted;
  CHECK(mask_indices(*select_nodes("selected_shells", m)) == std::vector<std::uint32_t>{0, 1, 5, 6});
  CHECK(mask_indices(*select_nodes("selected_shells except 1", m)) == std::vector<std::uint32_t>{1, 5, 6});
  // The same as converting the shell flags with the sets API.
  mw::select::ShellMask flagged(m.shells.size());
  for (std::size_t s = 0; s < m.shells.size(); ++s) flagged.bytes[s] = (m.shells.flags[s] & mw::kShellSelected) ? 1 : 0;
  CHECK(*select_nodes("selected_shells", m) == mw::select::nodes_of_shells(m, flagged).bytes);
}

TEST_CASE("names: lasso and visible as the tools register them") {
  const mw::Model m = small_grid();
  const int w = 100, h = 80;
  const mw::Camera cam = mw::fit_camera(m.bounding_box(), mw::ViewPreset::kTop, double(w) / h, false);
  const std::vector<glm::dvec2> left_half = {{0, 0}, {50, 0}, {50, 80}, {0, 80}};
  auto lasso = mw::select::lasso_select(left_half, m, cam, w, h);
  REQUIRE(lasso.ok());
  REQUIRE(lasso->count > 0);
  const Mask visible = mask_of(m.nodes.size(), {0, 1, 2, 3, 4, 15, 16});
  const Sources src{.sets = {{.name = "lasso", .mask = lasso->mask}, {.name = "visible", .mask = visible}}};
  auto a = select_nodes("lasso", m, src);
  REQUIRE(a.ok());
  CHECK(*a == lasso->mask);
  auto b = select_nodes("lasso and visible", m, src);
  REQUIRE(b.ok());
  Mask expect = lasso->mask;
  for (std::size_t i = 0; i < expect.size(); ++i) expect[i] = expect[i] && visible[i];
  CHECK(*b == expect);
  CHECK(mask_indices(*select_nodes("Visible except 1-3", m, src)) == std::vector<std::uint32_t>{3, 4, 15, 16});
}

TEST_CASE("names: feature:N and named sets from the resolver, fixed sets first") {
  const mw::Model m = small_grid();
  const std::size_t n = m.nodes.size();
  int calls = 0;
  Sources src;
  src.sets = {{.name = "Doors", .mask = {}}};
  const Mask doors = mask_of(n, {10, 11});
  src.sets[0].mask = doors;
  src.resolve = [&](std::string_view name) -> mw::Result<std::optional<Mask>> {
    ++calls;
    if (name.rfind("feature:", 0) == 0) {
      const std::string num(name.substr(8));
      if (num == "1") return std::optional<Mask>(mask_of(n, {0, 1, 2}));
      if (num == "2") return std::optional<Mask>(mask_of(n, {2, 3}));
      return mw::make_error(mw::ErrorCode::kReference, "feature:" + num + ": no such region (the model has 2)");
    }
    if (name == "doors") return std::optional<Mask>(mask_of(n, {19}));  // shadowed by the fixed set
    if (name == "short") return std::optional<Mask>(Mask(3, 1));
    return std::optional<Mask>();
  };
  CHECK(mask_indices(*select_nodes("feature:1", m, src)) == std::vector<std::uint32_t>{0, 1, 2});
  CHECK(mask_indices(*select_nodes("feature:1 or feature:2 except 2", m, src)) == std::vector<std::uint32_t>{0, 2, 3});
  CHECK(mask_indices(*select_nodes("FEATURE:2 and feature:1", m, src)) == std::vector<std::uint32_t>{2});
  CHECK(mask_indices(*select_nodes("doors", m, src)) == std::vector<std::uint32_t>{10, 11});
  // The resolver's own error comes back as it is.
  auto bad = select_nodes("1, feature:7", m, src);
  REQUIRE(!bad.ok());
  CHECK(bad.error().message.find("feature:7: no such region") != std::string::npos);
  // A resolved mask of the wrong size names the column.
  auto sh = select_nodes("1 or short", m, src);
  REQUIRE(!sh.ok());
  CHECK(sh.error().code == mw::ErrorCode::kInvalidArgument);
  CHECK(sh.error().column == 6);
  // Unknown to the resolver too: kReference naming the column.
  check_unknown("1, windows", m, src, 4, "windows");
  CHECK(calls > 0);
}

TEST_CASE("names: built-in names cannot be shadowed by registered sets") {
  mw::Model m = small_grid();
  m.nodes.flags[2] |= mw::kNodeSelected;
  const Mask everything(m.nodes.size(), 1);
  const Sources src{.sets = {{.name = "selected", .mask = everything}, {.name = "ALL", .mask = Mask(1, 0)}}};
  CHECK(mask_indices(*select_nodes("selected", m, src)) == std::vector<std::uint32_t>{2});
  CHECK(mw::select::mask_count(*select_nodes("all", m, src)) == m.nodes.size());
  for (const char* w : {"all", "None", "selected", "SELECTED_SHELLS", "locked"}) CHECK(mw::select::is_reserved_name(w));
  CHECK(!mw::select::is_reserved_name("lasso"));
  CHECK(!mw::select::is_reserved_name("feature:1"));
}

TEST_CASE("names: which words can name a set") {
  for (const char* ok : {"doors", "Door_inner", "feature:3", "set.v2", "lasso", "visible", "a1"})
    CHECK(mw::select::is_valid_set_name(ok));
  for (const char* bad : {"", "1abc", "_x", "door inner", "a-b", "part", "Node", "e", "and", "except", "not", "p",
                          "x\"y"})
    CHECK(!mw::select::is_valid_set_name(bad));
  // A valid name parses as a name.
  auto e = mw::select::parse("set.v2 or feature:3");
  REQUIRE(e.ok());
  CHECK(e->nodes[static_cast<std::size_t>(e->nodes[static_cast<std::size_t>(e->root)].lhs)].name == "set.v2");
}

TEST_CASE("names: every tool name unknown without its source, each a reference error at its column") {
  const mw::Model m = small_grid();
  const Sources none;
  check_unknown("lasso", m, none, 1, "lasso");
  check_unknown("1 or visible", m, none, 6, "visible");
  check_unknown("(2, feature:4)", m, none, 5, "feature:4");
  check_unknown("all except doors", m, none, 12, "doors");
  check_unknown("not Selected_Nodes", m, none, 5, "selected_nodes");
  // The message says who provides the tool names.
  auto l = select_nodes("lasso", m, none);
  REQUIRE(!l.ok());
  CHECK(l.error().message.find("lasso tool") != std::string::npos);
  auto v = select_nodes("visible", m, none);
  REQUIRE(!v.ok());
  CHECK(v.error().message.find("visible tool") != std::string::npos);
  // A registered set of the wrong size is an error at its column.
  const Mask tiny(2, 1);
  const Sources wrong{.sets = {{.name = "lasso", .mask = tiny}}};
  auto w = select_nodes("3, lasso", m, wrong);
  REQUIRE(!w.ok());
  CHECK(w.error().code == mw::ErrorCode::kInvalidArgument);
  CHECK(w.error().column == 4);
}
