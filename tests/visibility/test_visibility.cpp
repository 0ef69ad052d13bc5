// Visible-only selection (core/select/visibility.h): exact sets on small scenes, refits, and the
// fast path (ID image + proofs + rays) against the brute-force rays on the real decks.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "core/generate/generate.h"
#include "core/io/deck_io.h"
#include "core/select/visibility.h"
#include "core/topology/topology.h"
#include "tests/support/test_paths.h"
#include "tests/visibility/visibility_support.h"

namespace mw::select {
namespace {

using test::render_view;

// A grid plate of nx x ny quads spanning [x0, x1] x [y0, y1] at height z, in part `part`.
void add_plate(Model& m, std::uint32_t part, double x0, double x1, double y0, double y1, double z, int nx, int ny) {
  const std::uint32_t base = std::uint32_t(m.nodes.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.nodes.add(Label(m.nodes.size() + 1), x0 + (x1 - x0) * i / nx, y0 + (y1 - y0) * j / ny, z);
  auto at = [&](int i, int j) { return base + std::uint32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      m.shells.add(Label(m.shells.size() + 1), part, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)},
                   ShellType::kQuad4);
}

Model two_plates() {
  Model m;
  m.parts.resize(2);
  m.parts[0].label = 1;
  m.parts[1].label = 2;
  add_plate(m, 0, 0, 10, 0, 10, 0, 10, 10);     // the back plate, nodes on integer x, y
  add_plate(m, 1, -1, 5.4, -1, 11, 5, 16, 12);  // in front (towards +z) of the back plate's x < 5.4
  return m;
}

// The closed surface of the box [0, size.x] x [0, size.y] x [0, size.z] with n x n quads a
// face, nodes shared along edges. face_normals[node] collects the outward normals of the faces
// the node lies on. Unequal sides and an odd n: no view ray of the presets runs exactly through
// grid nodes or along shell edges (those are ties a float ray test may decide either way).
Model closed_box(glm::dvec3 size, int n, std::vector<std::vector<glm::dvec3>>& face_normals) {
  Model m;
  m.parts.resize(1);
  m.parts[0].label = 1;
  std::map<std::array<int, 3>, std::uint32_t> index;
  auto node = [&](std::array<int, 3> g) {
    auto it = index.find(g);
    if (it != index.end()) return it->second;
    const std::uint32_t i = m.nodes.add(Label(m.nodes.size() + 1), size.x * g[0] / n, size.y * g[1] / n, size.z * g[2] / n);
    face_normals.emplace_back();
    index.emplace(g, i);
    return i;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      glm::dvec3 normal(0);
      normal[axis] = side ? 1 : -1;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          std::array<std::uint32_t, 4> q;
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> g;
            g[axis] = side * n, g[a] = i + di[k], g[b] = j + dj[k];
            q[k] = node(g);
          }
          m.shells.add(Label(m.shells.size() + 1), 0, q, ShellType::kQuad4);
          for (std::uint32_t v : q) {
            auto& fn = face_normals[v];
            if (std::find(fn.begin(), fn.end(), normal) == fn.end()) fn.push_back(normal);
          }
        }
    }
  return m;
}

std::vector<std::uint8_t> all_nodes(const Model& m) { return std::vector<std::uint8_t>(m.nodes.size(), 1); }

struct Scene {
  VisibilityScene vis;
  Topology topo;
};

Scene make_scene(const Model& m) {
  auto s = VisibilityScene::build(m);
  REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error().to_string()));
  return {std::move(*s), build_topology(m)};
}

TEST_CASE("visibility: a plate in front hides exactly the nodes of the back plate behind it") {
  const Model m = two_plates();
  Scene s = make_scene(m);
  CHECK(s.vis.primitive_count() == m.shells.size());
  for (bool perspective : {false, true}) {
    CAPTURE(perspective);
    const View view = render_view(m, ViewPreset::kTop, 200, 200, perspective);
    const std::vector<std::uint32_t> ids = s.vis.render_ids(view);
    VisibilityStats st;
    const std::vector<std::uint8_t> fast = visible_nodes(s.vis, m, s.topo, view, ids, all_nodes(m), &st);
    const std::vector<std::uint8_t> ref = visible_nodes_reference(s.vis, m, s.topo, view, all_nodes(m));
    std::vector<std::uint32_t> ids2(ids.size());
    std::vector<float> depth(ids.size());
    s.vis.render_ids(view, ids2, depth);
    VisibilityStats sd;
    const std::vector<std::uint8_t> with_depth = visible_nodes(s.vis, m, s.topo, view, ids2, depth, all_nodes(m), &sd);
    CHECK(with_depth == fast);
    CHECK(sd.visible == st.visible);
    std::size_t expected_visible = 0;
    for (std::uint32_t n = 0; n < m.nodes.size(); ++n) {
      const bool back = m.nodes.z[n] == 0;
      const bool expected = !back || m.nodes.x[n] >= 6;  // back nodes at x <= 5 lie under the front plate
      expected_visible += expected;
      CAPTURE(n);
      CHECK(fast[n] == expected);
      CHECK(ref[n] == expected);
    }
    CHECK(st.candidates == m.nodes.size());
    CHECK(st.visible == expected_visible);
    CHECK(st.outside == 0);
    // The shells are 15 pixels or more: the image decides nearly every node, rays only the
    // plates' borders (background around them).
    CHECK(st.image_visible + st.image_hidden > m.nodes.size() / 2);
    // The list form: the same nodes, sorted, each once.
    std::vector<NodeIndex> list;
    for (std::uint32_t n = m.nodes.size(); n-- > 0;) list.push_back(NodeIndex(n)), list.push_back(NodeIndex(n));
    const std::vector<NodeIndex> vis = visible_nodes(s.vis, m, s.topo, view, ids, list);
    std::vector<NodeIndex> want;
    for (std::uint32_t n = 0; n < m.nodes.size(); ++n)
      if (fast[n]) want.push_back(NodeIndex(n));
    CHECK(vis == want);
  }
}

// Shells smaller than a pixel in front (bench_visibility_floor's case, where the image decides
// least): a coarse back plate (nodes on integer x, y) under a front plate of shells about a
// quarter of a pixel wide, in two pieces with a gap narrower than a pixel over the back nodes at
// x = 2, and slivers narrower than a pixel: one over the back nodes at x = 7, one between the
// node columns x = 8 and 9. The hidden proofs must never hide a node that sees the camera
// through the gap or beside a sliver; the visible rules may miss only the sliver over x = 7
// (the one known class).
TEST_CASE("visibility: sub-pixel shells in front, a sub-pixel gap and slivers: no false hidden, only the known class") {
  Model m;
  m.parts.resize(3);
  for (std::uint32_t k = 0; k < 3; ++k) m.parts[k].label = Label(k + 1);
  add_plate(m, 0, 0, 10, 0, 10, 0, 10, 10);              // back plate
  // Divisions chosen so that no back node lies under a front shell's edge (a tie that a
  // proof with a margin rightly leaves to the ray).
  add_plate(m, 1, -1, 1.97, -1, 11, 5, 60, 233);     // front, left of the gap
  add_plate(m, 1, 2.03, 5.4, -1, 11, 5, 68, 233);    // front, right of the gap (0.06 wide)
  add_plate(m, 2, 6.985, 7.015, -1, 11, 4, 1, 117);  // sliver over the column x = 7
  add_plate(m, 2, 8.485, 8.515, -1, 11, 4, 1, 117);  // sliver between x = 8 and 9
  Scene s = make_scene(m);
  const View view = render_view(m, ViewPreset::kTop, 64, 64, false);  // a pixel is about 0.19 wide
  std::vector<std::uint32_t> ids(64 * 64);
  std::vector<float> depth(ids.size());
  s.vis.render_ids(view, ids, depth);
  const std::vector<std::uint8_t> ref = visible_nodes_reference(s.vis, m, s.topo, view, all_nodes(m));
  // The reference itself: behind the front plate hidden, through the gap visible, under the
  // sliver hidden, beside it visible.
  for (std::uint32_t n = 0; n < m.nodes.size(); ++n) {
    if (m.nodes.z[n] != 0) continue;
    const double x = m.nodes.x[n];
    CAPTURE(n);
    CHECK(ref[n] == (x == 2 || x == 6 || x >= 8));
  }
  for (bool with_depth : {false, true}) {
    CAPTURE(with_depth);
    VisibilityStats st;
    const std::vector<std::uint8_t> fast =
        with_depth ? visible_nodes(s.vis, m, s.topo, view, ids, depth, all_nodes(m), &st)
                   : visible_nodes(s.vis, m, s.topo, view, ids, all_nodes(m), &st);
    std::size_t back_hidden = 0, sliver_missed = 0;
    for (std::uint32_t n = 0; n < m.nodes.size(); ++n) {
      CAPTURE(n);
      CHECK_FALSE((fast[n] == 0 && ref[n] == 1));  // never a false hidden
      const bool back = m.nodes.z[n] == 0;
      if (fast[n] != ref[n]) {
        // The one known class of the visible rules: a sliver narrower than a pixel over the
        // node, between the pixel centres.
        CHECK(back);
        CHECK(m.nodes.x[n] == 7);
        ++sliver_missed;
      }
      back_hidden += back && ref[n] == 0;
    }
    // The front shells are smaller than a pixel: the 2 x 2 shells rarely cover a back node, so
    // rays decide most of the hidden ones (measured: 66 back nodes hidden, 0 proved by the
    // image at 64 x 64).
    CHECK(st.image_hidden + st.rays >= back_hidden);
    MESSAGE(back_hidden << " back nodes hidden; 2x2 proofs " << st.image_hidden << ", rays " << st.rays
                        << ", sliver nodes the image called visible " << sliver_missed);
  }
}

// The guard of the visible rules (visibility.h): a shell of another part smaller than a pixel
// right over a back node, between the 2 x 2 pixel centres around it (so those show only the
// node's own shells: the 2 x 2 rule alone would call it visible), with a second such shell on
// a pixel centre of the ring (its part shows there: the real decks' fe-rig_mesh2 and sled
// cases). The guard sends the node to its ray: hidden, as the brute force says.
TEST_CASE("visibility: a sub-pixel shell of another part over a node, its part seen in the ring: hidden") {
  constexpr std::uint32_t kSize = 64;
  Model m;
  m.parts.resize(2);
  m.parts[0].label = 1;
  m.parts[1].label = 2;
  add_plate(m, 0, 0, 10, 0, 10, 0, 10, 10);  // back plate, shells of about 5 x 5 pixels
  const double z = 1;  // the occluders' height
  Model framed = m;     // framed with something at that height, so the near plane keeps it
  add_plate(framed, 1, 4, 6, 4, 6, z, 1, 1);
  const View view = render_view(framed, ViewPreset::kTop, kSize, kSize, false);
  // Pixel <-> world at the occluders' height (orthographic top view: an axis-aligned map).
  const glm::dvec2 o = project_to_pixel(view.camera, {0, 0, z}, kSize, kSize);
  const glm::dvec2 ex = project_to_pixel(view.camera, {1, 0, z}, kSize, kSize) - o;
  const glm::dvec2 ey = project_to_pixel(view.camera, {0, 1, z}, kSize, kSize) - o;
  const double det = ex.x * ey.y - ex.y * ey.x;
  REQUIRE(std::abs(det) > 0);
  auto world = [&](glm::dvec2 px) {
    const glm::dvec2 d = px - o;
    return glm::dvec2((d.x * ey.y - d.y * ey.x) / det, (ex.x * d.y - ex.y * d.x) / det);
  };
  // The back node nearest the middle of the square of pixel centres around it.
  std::uint32_t node = 0;
  double best = -1;
  glm::dvec2 at(0);
  for (std::uint32_t n = 0; n < m.nodes.size(); ++n) {
    if (m.nodes.x[n] < 2 || m.nodes.x[n] > 8 || m.nodes.y[n] < 2 || m.nodes.y[n] > 8) continue;
    const glm::dvec2 p = project_to_pixel(view.camera, {m.nodes.x[n], m.nodes.y[n], 0}, kSize, kSize);
    const double fx = p.x - 0.5 - std::floor(p.x - 0.5), fy = p.y - 0.5 - std::floor(p.y - 0.5);
    const double margin = std::min({fx, 1 - fx, fy, 1 - fy});
    if (margin > best) best = margin, node = n, at = p;
  }
  REQUIRE(best > 0.05);
  auto add_square = [&](glm::dvec2 centre_px, double half_px) {
    const glm::dvec2 a = world(centre_px - glm::dvec2(half_px)), b = world(centre_px + glm::dvec2(half_px));
    add_plate(m, 1, std::min(a.x, b.x), std::max(a.x, b.x), std::min(a.y, b.y), std::max(a.y, b.y), z, 1, 1);
  };
  add_square(at, 0.5 * best);  // over the node, clear of the 2 x 2 centres
  const glm::dvec2 ring_centre(std::floor(at.x - 0.5) - 0.5, std::floor(at.y - 0.5) - 0.5);
  add_square(ring_centre, 0.25);  // on the centre of a ring pixel: part 2 shows there
  Scene s = make_scene(m);
  std::vector<std::uint32_t> ids(kSize * kSize);
  std::vector<float> depth(ids.size());
  s.vis.render_ids(view, ids, depth);
  const glm::dvec2 rc = ring_centre;
  const std::uint32_t ring_id = ids[std::size_t(rc.y) * kSize + std::size_t(rc.x)];
  REQUIRE(ring_id > m.shells.size() - 2);  // the ring pixel shows the second occluder
  const std::span<const std::uint32_t> own = s.topo.node_shells.row(node);
  const long x0 = long(std::floor(at.x - 0.5)), y0 = long(std::floor(at.y - 0.5));
  for (long y = y0; y <= y0 + 1; ++y)
    for (long x = x0; x <= x0 + 1; ++x) {
      const std::uint32_t id = ids[std::size_t(y) * kSize + std::size_t(x)];
      CHECK(id > 0);
      CHECK(std::find(own.begin(), own.end(), id - 1) != own.end());  // the 2 x 2 rule would say visible
    }
  const std::vector<std::uint8_t> ref = visible_nodes_reference(s.vis, m, s.topo, view, all_nodes(m));
  CHECK(ref[node] == 0);
  VisibilityStats st, sd;
  CHECK(visible_nodes(s.vis, m, s.topo, view, ids, all_nodes(m), &st) == ref);
  CHECK(visible_nodes(s.vis, m, s.topo, view, ids, depth, all_nodes(m), &sd) == ref);
  CHECK(st.image_visible > 0);  // elsewhere the image still decides
}

TEST_CASE("visibility: the ID image names the front plate over the back one, and nothing beside them") {
  const Model m = two_plates();
  Scene s = make_scene(m);
  const View view = render_view(m, ViewPreset::kTop, 200, 200, false);
  const std::vector<std::uint32_t> ids = s.vis.render_ids(view);
  const std::uint32_t front_first = 100;  // the back plate's 100 shells come first
  auto id_at = [&](double x, double y, double z) {
    const glm::dvec2 p = project_to_pixel(view.camera, {x, y, z}, 200, 200);
    return ids[std::size_t(p.y) * 200 + std::size_t(p.x)];
  };
  CHECK(id_at(2.3, 4.6, 0) > front_first);   // under the front plate: it is seen
  CHECK(id_at(7.5, 4.5, 0) == 7 + 4 * 10 + 1);  // shell (7, 4) of the back plate, index + 1
  CHECK(ids[0] == 0);
  CHECK(ids[200 * 200 - 1] == 0);
  // The depth image: the view depth of each plate where it is seen, +inf beside them.
  std::vector<std::uint32_t> ids2(ids.size());
  std::vector<float> depth(ids.size());
  s.vis.render_ids(view, ids2, depth);
  auto depth_at = [&](double x, double y, double z) {
    const glm::dvec2 p = project_to_pixel(view.camera, {x, y, z}, 200, 200);
    return double(depth[std::size_t(p.y) * 200 + std::size_t(p.x)]);
  };
  const double d_front = glm::dot(glm::dvec3(2.3, 4.6, 5) - view.camera.eye(), view.camera.forward);
  const double d_back = glm::dot(glm::dvec3(7.5, 4.5, 0) - view.camera.eye(), view.camera.forward);
  CHECK(depth_at(2.3, 4.6, 0) == doctest::Approx(d_front).epsilon(1e-5));
  CHECK(depth_at(7.5, 4.5, 0) == doctest::Approx(d_back).epsilon(1e-5));
  CHECK(std::isinf(depth[0]));
  // A depth image of the wrong size is not read: the answer is the one without it.
  CHECK(visible_nodes(s.vis, m, s.topo, view, ids, std::vector<float>(7, 1.0f), all_nodes(m)) ==
        visible_nodes(s.vis, m, s.topo, view, ids, all_nodes(m)));
}

TEST_CASE("visibility: a closed box seen from outside shows the nodes of its front faces only") {
  std::vector<std::vector<glm::dvec3>> normals;
  const Model m = closed_box({100, 83, 61}, 11, normals);
  Scene s = make_scene(m);
  struct Case {
    ViewPreset v;
    bool perspective;
  };
  for (Case c : {Case{ViewPreset::kIso, false}, Case{ViewPreset::kIso, true}, Case{ViewPreset::kFront, true},
                 Case{ViewPreset::kTop, true}, Case{ViewPreset::kSide, true}}) {
    CAPTURE(int(c.v));
    CAPTURE(c.perspective);
    const View view = render_view(m, c.v, 320, 240, c.perspective);
    const std::vector<std::uint32_t> ids = s.vis.render_ids(view);
    VisibilityStats st;
    const std::vector<std::uint8_t> fast = visible_nodes(s.vis, m, s.topo, view, ids, all_nodes(m), &st);
    const std::vector<std::uint8_t> ref = visible_nodes_reference(s.vis, m, s.topo, view, all_nodes(m));
    const glm::dvec3 eye = view.camera.eye();
    std::size_t wrong_fast = 0, wrong_ref = 0, visible = 0;
    for (std::uint32_t n = 0; n < m.nodes.size(); ++n) {
      const glm::dvec3 p(m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]);
      bool facing = false;  // on a face turned towards the eye
      for (const glm::dvec3& nrm : normals[n])
        facing |= glm::dot(nrm, c.perspective ? eye - p : -view.camera.forward) > 1e-9;
      visible += facing;
      wrong_fast += fast[n] != facing;
      wrong_ref += ref[n] != facing;
    }
    CHECK(wrong_fast == 0);
    CHECK(wrong_ref == 0);
    CHECK(st.visible == visible);
    CHECK(visible > 0);
    CHECK(visible < m.nodes.size() / 2 + 50);
  }
}

TEST_CASE("visibility: nodes outside the view frustum are not visible") {
  const Model m = two_plates();
  Scene s = make_scene(m);
  View view = render_view(m, ViewPreset::kTop, 200, 200, true);
  // Zoom in on the middle: the plates' outer nodes leave the picture.
  zoom(view.camera, 3.0);
  const std::vector<std::uint32_t> ids = s.vis.render_ids(view);
  VisibilityStats st;
  const std::vector<std::uint8_t> fast = visible_nodes(s.vis, m, s.topo, view, ids, all_nodes(m), &st);
  const std::vector<std::uint8_t> ref = visible_nodes_reference(s.vis, m, s.topo, view, all_nodes(m));
  CHECK(fast == ref);
  CHECK(st.outside > 0);
  for (std::uint32_t n = 0; n < m.nodes.size(); ++n) {
    const glm::dvec2 p = project_to_pixel(view.camera, {m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]}, 200, 200);
    if (!(p.x >= 0 && p.x < 200 && p.y >= 0 && p.y < 200)) CHECK(fast[n] == 0);
  }
  // Behind a near plane past the front plate, nothing of it is drawn or hides anything.
  View cut = render_view(m, ViewPreset::kTop, 200, 200, false);
  cut.camera.near_plane = glm::dot(glm::dvec3(0, 0, 2.5) - cut.camera.eye(), cut.camera.forward);
  const std::vector<std::uint32_t> cut_ids = s.vis.render_ids(cut);
  const std::vector<std::uint8_t> cut_vis = visible_nodes(s.vis, m, s.topo, cut, cut_ids, all_nodes(m));
  for (std::uint32_t n = 0; n < m.nodes.size(); ++n) CHECK(cut_vis[n] == (m.nodes.z[n] == 0 ? 1 : 0));
}

Model sample() {
  generate::Options o;
  o.preset = generate::Preset::kSample;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  return std::move(g->model);
}

std::size_t differing(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  std::size_t d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d += a[i] != b[i];
  return d;
}

TEST_CASE("visibility: a refit after moving nodes answers as a fresh build") {
  Model m = sample();
  Scene s = make_scene(m);
  const View view = render_view(m, ViewPreset::kIso, 320, 240, true);
  const std::vector<std::uint32_t> before = s.vis.render_ids(view);
  // A wave over the whole model (up to 8 mm, more than a shell is thick), then only part of it.
  for (std::size_t i = 0; i < m.nodes.size(); ++i) m.nodes.z[i] += 8 * std::sin(m.nodes.x[i] / 40.0);
  m.touch_positions();
  REQUIRE(s.vis.refit(m).ok());
  CHECK(s.vis.positions_version() == m.versions().positions);
  std::vector<NodeIndex> moved;
  for (std::uint32_t i = 0; i < m.nodes.size(); i += 3) {
    m.nodes.y[i] += 1.5;
    moved.push_back(NodeIndex(i));
  }
  m.touch_positions();
  REQUIRE(s.vis.refit(m, moved).ok());
  Scene fresh = make_scene(m);
  const std::vector<std::uint32_t> refit_ids = s.vis.render_ids(view), fresh_ids = fresh.vis.render_ids(view);
  CHECK(differing(before, refit_ids) > 1000);  // the picture did change
  CHECK(double(differing(refit_ids, fresh_ids)) <= test::kRefitIdTieShare * double(refit_ids.size()));
  const Topology topo = build_topology(m);
  CHECK(visible_nodes_reference(s.vis, m, topo, view, all_nodes(m)) ==
        visible_nodes_reference(fresh.vis, m, topo, view, all_nodes(m)));
  CHECK(visible_nodes(s.vis, m, topo, view, fresh_ids, all_nodes(m)) ==
        visible_nodes(fresh.vis, m, topo, view, fresh_ids, all_nodes(m)));
  // update(): nothing to do, then a refit, then (topology changed) a rebuild.
  REQUIRE(s.vis.update(m).ok());
  m.nodes.x[0] += 0.5;
  m.touch_positions();
  REQUIRE(s.vis.update(m).ok());
  CHECK(s.vis.positions_version() == m.versions().positions);
  m.shells.flags[0] |= kShellDeleted;
  m.touch_topology();
  CHECK_FALSE(s.vis.refit(m).ok());
  REQUIRE(s.vis.update(m).ok());
  CHECK(s.vis.primitive_count() == m.shells.size() - 1);
  CHECK(s.vis.topology_version() == m.versions().topology);
  CHECK(s.vis.shell_of_primitive(0).value == 1);
  CHECK_FALSE(s.vis.refit(m, std::vector<NodeIndex>{NodeIndex(std::uint32_t(m.nodes.size()))}).ok());
}

TEST_CASE("visibility: hostile ID images and models do not break the query") {
  const Model m = two_plates();
  Scene s = make_scene(m);
  const View view = render_view(m, ViewPreset::kTop, 64, 64, true);
  // IDs beyond the shells are background: the rays decide, so the answer is the reference's.
  std::vector<std::uint32_t> junk(64 * 64, 0xFFFFFFF0u);
  CHECK(visible_nodes(s.vis, m, s.topo, view, junk, all_nodes(m)) ==
        visible_nodes_reference(s.vis, m, s.topo, view, all_nodes(m)));
  // An image of the wrong size is not read.
  CHECK(visible_nodes(s.vis, m, s.topo, view, std::vector<std::uint32_t>(10, 1), all_nodes(m)) ==
        visible_nodes_reference(s.vis, m, s.topo, view, all_nodes(m)));
  // An empty model and a node at NaN.
  Model empty;
  Scene e = make_scene(empty);
  CHECK(e.vis.render_ids(view) == std::vector<std::uint32_t>(64 * 64, 0));
  Model bad = two_plates();
  bad.nodes.x[3] = std::nan("");
  Scene b = make_scene(bad);
  const std::vector<std::uint8_t> vis = visible_nodes(b.vis, bad, b.topo, view, b.vis.render_ids(view), all_nodes(bad));
  CHECK(vis[3] == 0);
}

// Every real deck with shells, the four standard views framed as `render` frames them.
TEST_CASE("visibility: the fast path agrees with brute-force rays on every node of the real decks") {
  namespace fs = std::filesystem;
  std::vector<fs::path> decks;
  for (const auto& entry : fs::recursive_directory_iterator(test::models_dir())) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".k" || ext == ".key" || ext == ".rad" || ext == ".bdf" || ext == ".dat" ||
                                    ext == ".nas" || ext == ".blk" || ext == ".inp"))
      decks.push_back(entry.path());
  }
  std::sort(decks.begin(), decks.end());
  if (decks.empty()) {
    MESSAGE("no decks in " << test::models_dir().string());
    return;
  }
  constexpr std::uint32_t kW = 480, kH = 360;  // render's 4:3, at a size that keeps the test short
  std::size_t tested = 0, disagree = 0, deck_count = 0, rays = 0, image_decided = 0;
  std::size_t false_hidden = 0;
  std::size_t disagree_depth = 0, rays_depth = 0, depth_decided = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (const fs::path& path : decks) {
    auto deck = io::read_deck(path);
    if (!deck || deck->model.shells.size() == 0) continue;
    const Model& m = deck->model;
    ++deck_count;
    Scene s = make_scene(m);
    const std::vector<std::uint8_t> cand = all_nodes(m);
    for (ViewPreset v : {ViewPreset::kIso, ViewPreset::kFront, ViewPreset::kTop, ViewPreset::kSide})
      for (bool perspective : {true, false}) {
        const View view = render_view(m, v, kW, kH, perspective);
        std::vector<std::uint32_t> ids(std::size_t(kW) * kH);
        std::vector<float> depth(ids.size());
        s.vis.render_ids(view, ids, depth);
        // The same IDs as without depth, but for ties (a ray exactly through an edge shared by
        // two shells names either, depending on the packet it was traced in).
        CHECK(double(differing(s.vis.render_ids(view), ids)) <= test::kRefitIdTieShare * double(ids.size()));
        VisibilityStats st, sd;
        const std::vector<std::uint8_t> fast = visible_nodes(s.vis, m, s.topo, view, ids, cand, &st);
        const std::vector<std::uint8_t> with_depth = visible_nodes(s.vis, m, s.topo, view, ids, depth, cand, &sd);
        const std::vector<std::uint8_t> ref = visible_nodes_reference(s.vis, m, s.topo, view, cand);
        // Exact, with and without the depth image: every node gets the brute force's answer.
        std::size_t dd = 0, d = 0;
        for (std::size_t i = 0; i < with_depth.size(); ++i) dd += with_depth[i] != ref[i];
        for (std::size_t i = 0; i < fast.size(); ++i) d += fast[i] != ref[i];
        if (dd > 0) MESSAGE(path.filename().string() << " view " << int(v) << (perspective ? " persp" : " ortho") << ": " << dd << " of " << fast.size() << " nodes disagree with the depth image");
        if (d > 0) MESSAGE(path.filename().string() << " view " << int(v) << (perspective ? " persp" : " ortho") << ": " << d << " of " << fast.size() << " nodes disagree");
        CHECK(dd == 0);
        CHECK(d == 0);
        disagree_depth += dd;
        for (std::size_t i = 0; i < with_depth.size(); ++i) false_hidden += with_depth[i] == 0 && ref[i] == 1;
        rays_depth += sd.rays;
        depth_decided += sd.depth_visible;
        tested += fast.size();
        disagree += d;
        rays += st.rays;
        image_decided += st.image_visible + st.image_hidden;
      }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE(deck_count << " decks, 8 views each, " << tested << " node tests: " << disagree << " disagree; "
                     << image_decided << " decided by the image, " << rays << " by rays; " << secs << " s");
  CHECK(deck_count >= 20);
  CHECK(disagree == 0);
  MESSAGE("with the depth image: " << disagree_depth << " disagree (" << false_hidden << " said hidden); " << depth_decided << " decided by the depth image, "
                                   << rays_depth << " by rays");
  CHECK(disagree_depth == 0);
}

}  // namespace
}  // namespace mw::select
