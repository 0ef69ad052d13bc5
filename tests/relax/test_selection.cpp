// Selection expressions: labels, ranges, parts, boolean operators, names and error positions.
#include <doctest/doctest.h>

#include "core/select/selection.h"
#include "tests/relax/test_meshes.h"

namespace {

using mw::select::mask_count;
using mw::select::mask_indices;
using mw::select::select_nodes;

// 4 x 2 quads, nodes 1..15; shells 1..4 in part 3, shells 5..8 in part 7 titled "Upper Rail".
mw::Model two_part_plane() {
  mw::Model m = mw::test::make_plane(4, 2, 1.0, 3);
  m.parts.push_back(mw::Part{.label = 7, .title = "Upper Rail"});
  for (std::size_t s = 4; s < 8; ++s) m.shells.part[s] = 1;
  return m;
}

}  // namespace

TEST_CASE("selection: the issue's example joins a range, a label and a part") {
  const mw::Model m = two_part_plane();
  auto r = select_nodes("1-3, 12, part 3", m);
  REQUIRE(r.ok());
  // part 3 = rows 0 and 1 = nodes 1..10; plus 12.
  std::vector<std::uint32_t> want = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 11};
  CHECK(mask_indices(*r) == want);
}

TEST_CASE("selection: ranges are inclusive and may be written with spaces") {
  const mw::Model m = two_part_plane();
  auto r = select_nodes("node 4 - 6", m);
  REQUIRE(r.ok());
  CHECK(mask_indices(*r) == std::vector<std::uint32_t>{3, 4, 5});
}

TEST_CASE("selection: a keyword covers the labels up to the next comma") {
  const mw::Model m = two_part_plane();
  auto a = select_nodes("part 3 7", m);
  REQUIRE(a.ok());
  CHECK(mask_count(*a) == 15);
  auto b = select_nodes("part 7, 1", m);  // part 7 (nodes 6..15) plus node 1
  REQUIRE(b.ok());
  CHECK(mask_count(*b) == 11);
  CHECK((*b)[0] == 1);
}

TEST_CASE("selection: except, and, not, parentheses and precedence") {
  const mw::Model m = two_part_plane();
  auto d = select_nodes("part 3 except 1-5", m);
  REQUIRE(d.ok());
  CHECK(mask_indices(*d) == std::vector<std::uint32_t>{5, 6, 7, 8, 9});
  auto i = select_nodes("part 3 and part 7", m);  // the shared row 6..10
  REQUIRE(i.ok());
  CHECK(mask_indices(*i) == std::vector<std::uint32_t>{5, 6, 7, 8, 9});
  auto n = select_nodes("not part 7", m);
  REQUIRE(n.ok());
  CHECK(mask_count(*n) == 5);
  // "except" binds loosest: (1, 2) \ 2 = {1}; "&" binds tighter than ",": 1, (2 & 3) = {1}.
  auto p1 = select_nodes("1, 2 except 2", m);
  REQUIRE(p1.ok());
  CHECK(mask_indices(*p1) == std::vector<std::uint32_t>{0});
  auto p2 = select_nodes("1, 2 & 3", m);
  REQUIRE(p2.ok());
  CHECK(mask_indices(*p2) == std::vector<std::uint32_t>{0});
  auto p3 = select_nodes("(1, 2) & 2", m);
  REQUIRE(p3.ok());
  CHECK(mask_indices(*p3) == std::vector<std::uint32_t>{1});
}

TEST_CASE("selection: shells select their nodes, parts can be named by title") {
  const mw::Model m = two_part_plane();
  auto s = select_nodes("shell 1", m);
  REQUIRE(s.ok());
  CHECK(mask_indices(*s) == std::vector<std::uint32_t>{0, 1, 5, 6});
  auto t = select_nodes("part \"upper rail\"", m);
  REQUIRE(t.ok());
  CHECK(mask_count(*t) == 10);
}

TEST_CASE("selection: deleted shells contribute no nodes") {
  mw::Model m = two_part_plane();
  m.shells.flags[0] |= mw::kShellDeleted;
  auto s = select_nodes("part 3", m);
  REQUIRE(s.ok());
  CHECK((*s)[0] == 0);  // node 1 is used only by the deleted shell 1
  CHECK(!select_nodes("shell 1", m).ok());
}

TEST_CASE("selection: flags and registered named sets") {
  mw::Model m = two_part_plane();
  m.nodes.flags[2] |= mw::kNodeSelected;
  m.nodes.flags[4] |= mw::kNodeLocked;
  auto s = select_nodes("selected, locked", m);
  REQUIRE(s.ok());
  CHECK(mask_indices(*s) == std::vector<std::uint32_t>{2, 4});
  std::vector<std::uint8_t> lasso(m.nodes.size(), 0);
  lasso[10] = lasso[11] = 1;
  mw::select::Sources src{.sets = {{.name = "Lasso", .mask = lasso}}};
  auto l = select_nodes("lasso except 12", m, src);
  REQUIRE(l.ok());
  CHECK(mask_indices(*l) == std::vector<std::uint32_t>{10});
  CHECK(select_nodes("all", m)->size() == m.nodes.size());
  CHECK(mask_count(*select_nodes("none", m)) == 0);
}

TEST_CASE("selection: syntax errors name the column") {
  const mw::Model m = two_part_plane();
  struct Case {
    const char* text;
    int column;
  };
  for (const Case& c : {Case{"1-", 3}, Case{"part", 5}, Case{"1, , 2", 4}, Case{"(1, 2", 6}, Case{"5-2", 1},
                        Case{"1 # 2", 3}, Case{"", 1}, Case{"node \"x\"", 6}, Case{"1 2)", 4}}) {
    CAPTURE(c.text);
    auto r = select_nodes(c.text, m);
    REQUIRE(!r.ok());
    CHECK(r.error().code == mw::ErrorCode::kParse);
    CHECK(r.error().column == c.column);
  }
}

TEST_CASE("selection: labels that name nothing are errors with their column") {
  const mw::Model m = two_part_plane();
  auto a = select_nodes("1, 99", m);
  REQUIRE(!a.ok());
  CHECK(a.error().code == mw::ErrorCode::kReference);
  CHECK(a.error().column == 4);
  CHECK(!select_nodes("part 4", m).ok());
  CHECK(!select_nodes("1000-2000", m).ok());
  CHECK(!select_nodes("visible", m).ok());
  CHECK(select_nodes("10-2000", m).ok());  // a range needs only one match
}

// ---- hostile expressions (issue 12): no recursion without bound, no quadratic lists ----

namespace {

// "1<sep>2<sep>...<sep>n".
std::string label_list(int n, const std::string& sep, int step = 1) {
  std::string s;
  for (int i = 1, k = 0; k < n; i += step, ++k) {
    if (k) s += sep;
    s += std::to_string(i);
  }
  return s;
}

std::string repeat(const std::string& piece, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += piece;
  return s;
}

// 120 x 100 quads: 12221 nodes, 12000 shells.
const mw::Model& big_plane() {
  static const mw::Model m = mw::test::make_plane(120, 100, 1.0, 3);
  return m;
}

}  // namespace

TEST_CASE("selection: a comma list of 12000 labels is one term") {
  const mw::Model& m = big_plane();
  for (const char* sep : {",", ", ", " or ", "|", "+"}) {
    CAPTURE(sep);
    auto r = select_nodes(label_list(12000, sep), m);
    REQUIRE(r.ok());
    CHECK(mask_count(*r) == 12000);
    CHECK((*r)[11999] == 1);
    CHECK((*r)[12000] == 0);
  }
  auto e = mw::select::parse(label_list(12000, ","));
  REQUIRE(e.ok());
  CHECK(e->nodes.size() == 1);  // merged, not a 12000-deep tree
}

TEST_CASE("selection: lists mixing entities merge per entity and keep their meaning") {
  const mw::Model m = two_part_plane();
  // node 1, part 7, node 2, shell 1, node 3: the nodes of part 7 (6..15), shell 1 (1 2 6 7), 1 2 3.
  auto r = select_nodes("1, part 7, 2, shell 1, 3", m);
  REQUIRE(r.ok());
  CHECK(mask_count(*r) == 13);
  CHECK((*r)[3] == 0);
  CHECK((*r)[4] == 0);
  // Overlapping items of one term each need a match of their own, and both have one here.
  CHECK(select_nodes("1-10 5", m).ok());
  CHECK(select_nodes("1-10, 5, 5", m).ok());
  CHECK(select_nodes("part 3 3 \"upper rail\" 7", m).ok());
  // The first unmatched item of a merged list is reported at its own column.
  auto bad = select_nodes("1, 2, 99, 3", m);
  REQUIRE(!bad.ok());
  CHECK(bad.error().column == 7);
  // Subtracted terms merge too: all \ 1 \ 2 \ ... \ 15.
  auto ex = select_nodes("all except " + label_list(14, " except "), m);
  REQUIRE(ex.ok());
  CHECK(mask_indices(*ex) == std::vector<std::uint32_t>{14});
}

TEST_CASE("selection: a flat list of a million labels is read in one pass") {
  static const mw::Model m = mw::test::make_plane(1000, 1000, 1.0, 3);  // 1002001 nodes
  // Every other label, so that the items stay a million separate runs.
  auto r = select_nodes(label_list(500000, ",", 2) + ", " + label_list(500000, " ", 2).replace(0, 1, "2"), m);
  REQUIRE(r.ok());
  CHECK(mask_count(*r) == 500000 + 1);  // odd labels 1..999999, plus label 2 (the rest repeat odd labels)
  auto all = select_nodes(label_list(1000000, ","), m);
  REQUIRE(all.ok());
  CHECK(mask_count(*all) == 1000000);
}

TEST_CASE("selection: parentheses and not nest at most kMaxNesting deep") {
  const mw::Model m = two_part_plane();
  const int k = mw::select::kMaxNesting;
  auto ok = select_nodes(repeat("(", k) + "1" + repeat(")", k), m);
  REQUIRE(ok.ok());
  CHECK(mask_count(*ok) == 1);
  CHECK(select_nodes(repeat("not ", k) + "1", m).ok());
  for (const std::string& text : {repeat("(", 12000) + "1" + repeat(")", 12000), repeat("(", 12000),
                                  repeat("not ", 12000) + "1", repeat("!", 12000) + "1", repeat("!(", 12000) + "1",
                                  repeat("(", k + 1) + "1" + repeat(")", k + 1)}) {
    CAPTURE(text.substr(0, 20));
    auto r = select_nodes(text, m);
    REQUIRE(!r.ok());
    CHECK(r.error().code == mw::ErrorCode::kParse);
    CHECK(r.error().message.find("nest deeper than") != std::string::npos);
    CHECK(r.error().column > k);
    CHECK(r.error().column <= 4 * (k + 1));
    // The message shows an excerpt around the column, not the whole text.
    REQUIRE(r.error().details.size() == 2);
    CHECK(r.error().details[0].size() < 100);
  }
}

TEST_CASE("selection: long chains of and, except and unmerged operands evaluate without recursion") {
  const mw::Model& m = big_plane();
  auto inter = select_nodes(repeat("1-12000 and ", 11999) + "1-12000", m);
  REQUIRE(inter.ok());
  CHECK(mask_count(*inter) == 12000);
  auto nots = select_nodes(repeat("not 1, ", 5000) + "not 2", m);  // a 5000-deep left chain of unions
  REQUIRE(nots.ok());
  CHECK(mask_count(*nots) == m.nodes.size());
  auto names = select_nodes("all" + repeat(" except none", 12000), m);
  REQUIRE(names.ok());
  CHECK(mask_count(*names) == m.nodes.size());
  auto mixed = select_nodes(repeat("1-100 and 50-12000, ", 3000) + "7", m);
  REQUIRE(mixed.ok());
  CHECK(mask_count(*mixed) == 52);  // 50..100 and 7
}

TEST_CASE("selection: an expression over the work budget is an error, not a hang") {
  static const mw::Model m = mw::test::make_plane(300, 300, 1.0, 3);  // 90601 nodes
  // Each "all" and each union is a pass over the nodes: 2 * 12000 passes > kMaxWork / 90601.
  auto r = select_nodes("all" + repeat(" or all", 12000), m);
  REQUIRE(!r.ok());
  CHECK(r.error().code == mw::ErrorCode::kInvalidArgument);
  CHECK(r.error().message.find("too costly") != std::string::npos);
  CHECK(r.error().column > 1);
}

TEST_CASE("selection: hostile bytes in an expression are quoted, labels out of range rejected") {
  const mw::Model m = two_part_plane();
  auto c = select_nodes("1 \xff 2", m);
  REQUIRE(!c.ok());
  CHECK(c.error().column == 3);
  CHECK(c.error().message.find("\\xff") != std::string::npos);
  auto big = select_nodes("99999999999999999999999", m);
  REQUIRE(!big.ok());
  CHECK(big.error().message.find("out of range") != std::string::npos);
  auto t = select_nodes("part \"\xff\"", m);
  REQUIRE(!t.ok());
  CHECK(t.error().code == mw::ErrorCode::kReference);
  CHECK(t.error().message.find("\\xff") != std::string::npos);
  CHECK(select_nodes(std::string("1\0 2", 4), m).error().column == 2);
}
