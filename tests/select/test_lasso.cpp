// Lasso selection (core/select/lasso.h) against the exact point-in-polygon rule: the mask's
// sample centres agree bit for bit, nodes agree except within lasso_tolerance_px of the
// boundary; fill rule, closing, boundary rule, hostile polygons; a generated model and a real
// deck from the standard views.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "core/io/deck_io.h"
#include "core/select/lasso.h"
#include "core/select/sets.h"
#include "tests/relax/test_meshes.h"
#include "tests/support/test_paths.h"

namespace {

using glm::dvec2;
using mw::select::lasso_contains_reference;
using mw::select::lasso_tolerance_px;
using mw::select::rasterise_lasso;
using Poly = std::vector<dvec2>;

double segment_distance(dvec2 p, dvec2 a, dvec2 b) {
  const dvec2 d = b - a;
  const double len2 = glm::dot(d, d);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * d));
}

double boundary_distance(const Poly& poly, dvec2 p) {
  double best = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i) best = std::min(best, segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

// Random polygons of `n` points in a w x h viewport (with some points outside it).
Poly convex_polygon(std::mt19937& rng, int n, double cx, double cy, double r) {
  std::uniform_real_distribution<double> u(0, 2 * std::numbers::pi);
  std::vector<double> a(static_cast<std::size_t>(n));
  for (double& v : a) v = u(rng);
  std::sort(a.begin(), a.end());
  Poly p;
  for (double v : a) p.push_back({cx + r * std::cos(v), cy + r * std::sin(v)});
  return p;
}

Poly star_polygon(std::mt19937& rng, int n, double cx, double cy, double r) {
  std::uniform_real_distribution<double> rad(0.2 * r, r);
  Poly p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    const double q = rad(rng);
    p.push_back({cx + q * std::cos(a), cy + q * std::sin(a)});
  }
  return p;
}

Poly random_walk(std::mt19937& rng, int n, double w, double h) {
  std::uniform_real_distribution<double> x(-0.1 * w, 1.1 * w), y(-0.1 * h, 1.1 * h);
  Poly p;
  for (int i = 0; i < n; ++i) p.push_back({x(rng), y(rng)});
  return p;
}

// Every sample centre of a small viewport: the mask and the reference agree exactly.
void check_samples_exact(const Poly& poly, int w, int h, int subsamples) {
  auto r = rasterise_lasso(poly, w, h, subsamples);
  REQUIRE(r.ok());
  int inside = 0;
  for (int row = 0; row < h * subsamples; ++row)
    for (int col = 0; col < w * subsamples; ++col) {
      const double x = (col + 0.5) / subsamples, y = (row + 0.5) / subsamples;
      const bool ref = lasso_contains_reference(poly, x, y);
      if (r->contains(x, y) != ref) {
        FAIL_CHECK("sample (" << x << ", " << y << ") mask " << r->contains(x, y) << " reference " << ref);
        return;
      }
      inside += ref;
    }
  CHECK(inside >= 0);
}

// Random points (many near edges): disagreements only within the tolerance of the boundary.
void check_points_within_tolerance(const Poly& poly, int w, int h, int subsamples, std::mt19937& rng) {
  auto r = rasterise_lasso(poly, w, h, subsamples);
  REQUIRE(r.ok());
  std::uniform_real_distribution<double> ux(0, w), uy(0, h), jitter(-1.5, 1.5), t01(0, 1);
  std::uniform_int_distribution<std::size_t> edge(0, poly.size() - 1);
  const double tol = lasso_tolerance_px(subsamples) + 1e-9;
  int disagree = 0;
  for (int k = 0; k < 20000; ++k) {
    dvec2 p;
    if (k % 2) {
      p = {ux(rng), uy(rng)};
    } else {  // near an edge
      const std::size_t e = edge(rng);
      const dvec2 a = poly[e], b = poly[(e + 1) % poly.size()];
      p = a + t01(rng) * (b - a) + dvec2(jitter(rng), jitter(rng));
      if (!(p.x >= 0 && p.x < w && p.y >= 0 && p.y < h)) continue;
    }
    const bool ref = lasso_contains_reference(poly, p.x, p.y);
    if (r->contains(p.x, p.y) != ref) {
      ++disagree;
      const double d = boundary_distance(poly, p);
      if (d > tol) {
        FAIL_CHECK("point (" << p.x << ", " << p.y << ") disagrees " << d << " px from the boundary");
        return;
      }
    }
  }
  CHECK(disagree < 20000);
}

}  // namespace

TEST_CASE("lasso: mask samples equal the exact rule on random convex, concave and self-intersecting polygons") {
  std::mt19937 rng(7);
  const int w = 160, h = 120;
  for (int sub : {1, 2, 4}) {
    CAPTURE(sub);
    for (int n : {3, 10, 100, 500}) {
      CAPTURE(n);
      check_samples_exact(convex_polygon(rng, n, 80, 60, 70), w, h, sub);
      check_samples_exact(star_polygon(rng, n, 75, 65, 80), w, h, sub);
      check_samples_exact(random_walk(rng, n, w, h), w, h, sub);
    }
  }
  // Vertices and horizontal edges exactly on sample centres (the half-open rule's cases).
  check_samples_exact({{0.5, 0.5}, {10.5, 0.5}, {10.5, 10.5}, {5.5, 5.5}, {0.5, 10.5}}, 16, 16, 1);
  check_samples_exact({{2.25, 1.25}, {8.25, 1.25}, {8.25, 1.25}, {8.25, 9.75}, {2.25, 9.75}}, 16, 16, 2);
}

TEST_CASE("lasso: points off the sample centres agree except within the documented fraction of a pixel") {
  std::mt19937 rng(11);
  const int w = 640, h = 480;
  for (int sub : {1, 2, 4}) {
    CAPTURE(sub);
    check_points_within_tolerance(convex_polygon(rng, 500, 320, 240, 200), w, h, sub, rng);
    check_points_within_tolerance(star_polygon(rng, 500, 300, 250, 260), w, h, sub, rng);
    check_points_within_tolerance(random_walk(rng, 500, w, h), w, h, sub, rng);
  }
  CHECK(lasso_tolerance_px(2) == doctest::Approx(0.35355339));
}

TEST_CASE("lasso: non-zero fill rule on self-intersecting lassos") {
  const Poly square = {{10, 10}, {50, 10}, {50, 50}, {10, 50}};
  Poly twice = square;  // the same square walked twice: winding 2, inside (even-odd: outside)
  twice.insert(twice.end(), square.begin(), square.end());
  CHECK(lasso_contains_reference(twice, 30, 30));
  // Pentagram: the centre pentagon winds twice.
  Poly star;
  for (int i = 0; i < 5; ++i) {
    const double a = -std::numbers::pi / 2 + 2 * std::numbers::pi * (2 * i) / 5;
    star.push_back({50 + 40 * std::cos(a), 50 + 40 * std::sin(a)});
  }
  CHECK(lasso_contains_reference(star, 50, 50));
  CHECK(lasso_contains_reference(star, 50, 15));  // a point of the star (winding 1)
  CHECK(!lasso_contains_reference(star, 5, 5));
  // Figure eight (the diagonals cross at (50, 30)): the two lobes wind opposite ways; both inside.
  const Poly eight = {{10, 10}, {90, 50}, {90, 10}, {10, 50}};
  CHECK(lasso_contains_reference(eight, 20, 30));
  CHECK(lasso_contains_reference(eight, 80, 30));
  CHECK(!lasso_contains_reference(eight, 50, 45));
  CHECK(!lasso_contains_reference(eight, 50, 15));
  for (const Poly* p : std::initializer_list<const Poly*>{&twice, &star, &eight}) {
    auto r = rasterise_lasso(*p, 100, 100, 2);
    REQUIRE(r.ok());
    CHECK(r->contains(30, 30) == lasso_contains_reference(*p, 30, 30));
    CHECK(r->contains(50.1, 50.1) == lasso_contains_reference(*p, 50.1, 50.1));
  }
  check_samples_exact(twice, 64, 64, 2);
  check_samples_exact(star, 100, 100, 2);
  check_samples_exact(eight, 100, 60, 2);
  auto r = rasterise_lasso(eight, 100, 60, 1);
  REQUIRE(r.ok());
  CHECK(r->contains(20, 30));
  CHECK(r->contains(80, 30));
}

TEST_CASE("lasso: closed automatically from the last point to the first") {
  const Poly open = {{10, 10}, {90, 10}, {90, 70}, {10, 70}};
  Poly closed = open;
  closed.push_back(open.front());
  auto a = rasterise_lasso(open, 100, 80, 2);
  auto b = rasterise_lasso(closed, 100, 80, 2);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  for (double y = 0.3; y < 80; y += 1.7)
    for (double x = 0.2; x < 100; x += 1.3) CHECK(a->contains(x, y) == b->contains(x, y));
  CHECK(a->contains(50, 40));
  CHECK(a->contains(15, 65));  // near the closing edge's end
}

TEST_CASE("lasso: boundary rule puts a point on a shared edge in exactly one of two lassos") {
  const Poly left = {{10, 10}, {50, 10}, {50, 50}, {10, 50}};
  const Poly right = {{50, 10}, {90, 10}, {90, 50}, {50, 50}};
  for (double y = 10; y <= 50; y += 0.5) {
    const int in = int(lasso_contains_reference(left, 50, y)) + int(lasso_contains_reference(right, 50, y));
    CHECK(in == ((y >= 10 && y < 50) ? 1 : 0));
  }
  CHECK(lasso_contains_reference(left, 10, 30));    // left edge: inside
  CHECK(!lasso_contains_reference(left, 50, 30));   // right edge: outside
  CHECK(lasso_contains_reference(right, 50, 30));   // ... and inside its neighbour
  CHECK(lasso_contains_reference(left, 30, 10));    // top edge: inside
  CHECK(!lasso_contains_reference(left, 30, 50));   // bottom edge: outside
  // The mask follows the same rule at its sample centres (edges on centres at subsamples 1).
  const Poly on_centres = {{10.5, 10.5}, {20.5, 10.5}, {20.5, 20.5}, {10.5, 20.5}};
  auto r = rasterise_lasso(on_centres, 32, 32, 1);
  REQUIRE(r.ok());
  CHECK(r->contains(10.5, 15.5));
  CHECK(!r->contains(20.5, 15.5));
  CHECK(r->contains(15.5, 10.5));
  CHECK(!r->contains(15.5, 20.5));
}

TEST_CASE("lasso: degenerate and hostile polygons") {
  // Nothing to enclose: no error, nothing selected.
  for (const Poly& p : {Poly{}, Poly{{5, 5}}, Poly{{5, 5}, {50, 50}}, Poly{{5, 1}, {5, 20}, {5, 40}},
                        Poly{{3, 3}, {3, 3}, {3, 3}, {3, 3}}, Poly{{0, 10}, {50, 10}, {90, 10}}}) {
    auto r = rasterise_lasso(p, 100, 100);
    REQUIRE(r.ok());
    for (double y = 0.25; y < 100; y += 2.5)
      for (double x = 0.25; x < 100; x += 2.5) CHECK(!r->contains(x, y));
  }
  // A diagonal line: rounding may leave a sliver of no width, but mask and rule still agree.
  check_samples_exact({{1, 1}, {20, 20}, {40, 40}}, 64, 64, 2);
  // NaN and out-of-range points: an error naming the point.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Poly& p : {Poly{{0, 0}, {10, 0}, {nan, 10}}, Poly{{0, 0}, {10, 0}, {10, 1e16}},
                        Poly{{0, 0}, {10, 0}, {10, std::numeric_limits<double>::infinity()}}}) {
    auto r = rasterise_lasso(p, 100, 100);
    REQUIRE(!r.ok());
    CHECK(r.error().code == mw::ErrorCode::kInvalidArgument);
    CHECK(r.error().message.find("lasso point 2") != std::string::npos);
  }
  CHECK(!lasso_contains_reference(Poly{{0, 0}, {10, 0}, {nan, 10}}, 5, 1));
  // Huge but valid coordinates: a triangle reaching far outside still agrees at the samples.
  check_samples_exact({{-1e14, -3e13}, {40.3, 70.1}, {9e14, 2e14}}, 80, 80, 2);
  check_samples_exact({{-1e15, 40}, {1e15, 41}, {30, 1e15}}, 80, 80, 1);
  // Bad viewports and subsample counts.
  const Poly tri = {{0, 0}, {10, 0}, {0, 10}};
  CHECK(!rasterise_lasso(tri, 0, 10).ok());
  CHECK(!rasterise_lasso(tri, 10, -1).ok());
  CHECK(!rasterise_lasso(tri, 100000, 100000).ok());
  CHECK(!rasterise_lasso(tri, 10, 10, 3).ok());
  CHECK(!rasterise_lasso(tri, 10, 10, 0).ok());
  // A large viewport lowers the subsamples until the mask fits.
  CHECK(!rasterise_lasso(tri, 1, 1 << 20).ok());  // a sliver viewport too tall: its rows would cost memory
  auto big = rasterise_lasso(tri, 12000, 12000, 4);
  REQUIRE(big.ok());
  CHECK(big->subsamples() == 1);
  // Millions of points on a circle: fine (the crossings are few per row).
  Poly circle;
  for (int i = 0; i < 2000000; ++i) {
    const double a = 2 * std::numbers::pi * i / 2000000;
    circle.push_back({500 + 400 * std::cos(a), 500 + 400 * std::sin(a)});
  }
  auto c = rasterise_lasso(circle, 1000, 1000, 2);
  REQUIRE(c.ok());
  CHECK(c->contains(500, 500));
  CHECK(!c->contains(50, 50));
  // A million-point zigzag across the full height: bounded work, an error rather than a stall.
  Poly zig;
  for (int i = 0; i < 1000000; ++i) zig.push_back({i * 0.001, (i % 2) ? 0.0 : 1000.0});
  auto z = rasterise_lasso(zig, 1000, 1000, 2);
  REQUIRE(!z.ok());
  CHECK(z.error().message.find("too complex") != std::string::npos);
}

namespace {

// A wavy surface of nx x ny quads over [0, 100] x [0, 60] (z varies), plus a node no shell uses
// and a node used only by a deleted shell.
mw::Model wavy_model(int nx, int ny) {
  mw::Model m = mw::test::make_plane(nx, ny, 1.0);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    m.nodes.x[i] *= 100.0 / nx;
    m.nodes.y[i] *= 60.0 / ny;
    m.nodes.z[i] = 8 * std::sin(m.nodes.x[i] * 0.1) * std::cos(m.nodes.y[i] * 0.13);
  }
  return m;
}

void check_model_lasso(const mw::Model& m, const mw::Camera& cam, int w, int h, const Poly& poly,
                       const mw::select::LassoOptions& opt = {}) {
  auto got = mw::select::lasso_select(poly, m, cam, w, h, opt);
  REQUIRE(got.ok());
  const std::vector<std::uint8_t> ref = mw::select::lasso_select_reference(poly, m, cam, w, h, opt);
  REQUIRE(got->mask.size() == m.nodes.size());
  const double tol = lasso_tolerance_px(opt.subsamples) + 1e-6;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (got->mask[i] == ref[i]) continue;
    const dvec2 p = mw::project_to_pixel(cam, {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}, w, h);
    const double d = boundary_distance(poly, p);
    if (d > tol) {
      FAIL_CHECK("node " << i << " at pixel (" << p.x << ", " << p.y << ") disagrees " << d << " px from the edge");
      return;
    }
  }
  CHECK(got->count == mw::select::count(mw::select::NodeMask(got->mask)));
}

}  // namespace

TEST_CASE("lasso: generated model from the standard views agrees with brute force") {
  const mw::Model m = wavy_model(200, 120);
  const int w = 800, h = 600;
  std::mt19937 rng(3);
  for (mw::ViewPreset v : {mw::ViewPreset::kIso, mw::ViewPreset::kFront, mw::ViewPreset::kTop, mw::ViewPreset::kSide}) {
    for (bool persp : {true, false}) {
      CAPTURE(static_cast<int>(v));
      CAPTURE(persp);
      const mw::Camera cam = mw::fit_camera(m.bounding_box(), v, double(w) / h, persp);
      check_model_lasso(m, cam, w, h, star_polygon(rng, 500, 400, 300, 280));
      check_model_lasso(m, cam, w, h, random_walk(rng, 12, w, h));
      check_model_lasso(m, cam, w, h, convex_polygon(rng, 40, 380, 320, 200), {.subsamples = 1});
    }
  }
}

TEST_CASE("lasso: real decks from the standard views agree with brute force") {
  // A crash part set, a sled with solids and a dummy (their nodes are not shell nodes), a
  // second-order wing box (mid-side nodes) and the largest Nastran shell mesh.
  for (const char* rel : {"lsdyna/car6_crash.k", "radioss/example_h305_sled_0000.rad", "nastran/wingbox-L2-Order2.bdf",
                          "nastran/blade_2dv.bdf"}) {
    CAPTURE(rel);
    auto deck = mw::io::read_deck(mw::test::model_path(rel));
    if (!deck.ok()) {
      MESSAGE("skipped: " << deck.error().to_string());
      continue;
    }
    const mw::Model& m = deck->model;
    const int w = 1024, h = 768;
    std::mt19937 rng(5);
    const std::vector<glm::dvec3> pts = mw::framing_points(m);
    for (mw::ViewPreset v : {mw::ViewPreset::kIso, mw::ViewPreset::kFront, mw::ViewPreset::kTop, mw::ViewPreset::kSide}) {
      CAPTURE(static_cast<int>(v));
      glm::dvec3 forward, up;
      mw::preset_axes(v, forward, up);
      const mw::Camera cam = mw::frame_points(pts, forward, up, w, h, {0, 0, double(w), double(h)}, true);
      check_model_lasso(m, cam, w, h, star_polygon(rng, 500, 512, 384, 350));
      check_model_lasso(m, cam, w, h, random_walk(rng, 30, w, h), {.scope = mw::select::NodeScope::kAll});
    }
  }
}

TEST_CASE("lasso: nodes behind the camera or outside the viewport are never inside") {
  mw::Model m = wavy_model(20, 10);
  const int w = 200, h = 100;
  const mw::Camera cam = mw::fit_camera(m.bounding_box(), mw::ViewPreset::kTop, double(w) / h, true);
  // Mirror images of every node through the eye: behind the camera, projecting into the view.
  const std::size_t n0 = m.nodes.size();
  const glm::dvec3 eye = cam.eye();
  for (std::size_t i = 0; i < n0; ++i) {
    const glm::dvec3 p(m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]);
    const glm::dvec3 q = 2.0 * eye - p;
    m.nodes.add(static_cast<mw::Label>(100000 + i), q.x, q.y, q.z);
  }
  // And nodes far to the side (off screen); one NaN node.
  m.nodes.add(900001, 1e6, 0, 0);
  m.nodes.add(900002, std::numeric_limits<double>::quiet_NaN(), 0, 0);
  const Poly everything = {{-1e6, -1e6}, {1e6, -1e6}, {1e6, 1e6}, {-1e6, 1e6}};
  auto r = mw::select::lasso_select(everything, m, cam, w, h, {.scope = mw::select::NodeScope::kAll});
  REQUIRE(r.ok());
  for (std::size_t i = 0; i < n0; ++i) CHECK(r->mask[i] == 1);
  for (std::size_t i = n0; i < m.nodes.size(); ++i) CHECK(r->mask[i] == 0);
  CHECK(r->count == n0);
}

TEST_CASE("lasso: node scope, candidate mask and the sorted list") {
  mw::Model m = wavy_model(30, 20);
  const std::uint32_t free_node = m.nodes.add(700001, 50, 30, 0);
  const std::uint32_t a = m.nodes.add(700002, 50.2, 30.1, 0), b = m.nodes.add(700003, 50.4, 30.1, 0),
                      c = m.nodes.add(700004, 50.3, 30.3, 0);
  const std::uint32_t dead = m.shells.add(900, 0, {a, b, c, c}, mw::ShellType::kTria3);
  m.shells.flags[dead] |= mw::kShellDeleted;
  const int w = 300, h = 200;
  const mw::Camera cam = mw::fit_camera(m.bounding_box(), mw::ViewPreset::kTop, double(w) / h, false);
  const Poly all_view = {{0, 0}, {double(w), 0}, {double(w), double(h)}, {0, double(h)}};
  auto used = mw::select::lasso_select(all_view, m, cam, w, h);
  REQUIRE(used.ok());
  CHECK(used->mask[free_node] == 0);
  CHECK(used->mask[a] == 0);
  CHECK(used->count == m.nodes.size() - 4);
  auto all = mw::select::lasso_select(all_view, m, cam, w, h, {.scope = mw::select::NodeScope::kAll, .want_list = true});
  REQUIRE(all.ok());
  CHECK(all->count == m.nodes.size());
  REQUIRE(all->nodes.size() == m.nodes.size());
  CHECK(std::is_sorted(all->nodes.begin(), all->nodes.end()));
  // A precomputed used-node mask gives the same answer.
  const mw::select::NodeMask used_mask = mw::select::used_node_mask(m);
  auto cached = mw::select::lasso_select(all_view, m, cam, w, h, {.used_nodes = used_mask.bytes});
  REQUIRE(cached.ok());
  CHECK(cached->mask == used->mask);
  // Candidates: every third node.
  std::vector<std::uint8_t> cand(m.nodes.size(), 0);
  for (std::size_t i = 0; i < cand.size(); i += 3) cand[i] = 1;
  auto some = mw::select::lasso_select(all_view, m, cam, w, h, {.candidates = cand, .want_list = true});
  REQUIRE(some.ok());
  for (std::size_t i = 0; i < cand.size(); ++i) CHECK(some->mask[i] == (cand[i] && used_mask.bytes[i] ? 1 : 0));
  CHECK(some->nodes == mw::select::to_list(mw::select::NodeMask(some->mask)));
  // Masks of the wrong size are errors.
  std::vector<std::uint8_t> short_mask(5, 1);
  CHECK(!mw::select::lasso_select(all_view, m, cam, w, h, {.candidates = short_mask}).ok());
  CHECK(!mw::select::lasso_select(all_view, m, cam, w, h, {.used_nodes = short_mask}).ok());
  CHECK(!mw::select::lasso_select(all_view, m, cam, 0, h).ok());
}

TEST_CASE("lasso: into a caller's mask, with threading on and off, and a broken camera") {
  const mw::Model m = wavy_model(400, 300);  // 120701 nodes: several parallel chunks
  const int w = 640, h = 480;
  const mw::Camera cam = mw::fit_camera(m.bounding_box(), mw::ViewPreset::kIso, double(w) / h, true);
  std::mt19937 rng(21);
  const Poly poly = star_polygon(rng, 200, 320, 240, 220);
  auto raster = rasterise_lasso(poly, w, h);
  REQUIRE(raster.ok());
  auto whole = mw::select::lasso_nodes(*raster, m, cam, w, h);
  REQUIRE(whole.ok());
  std::vector<std::uint8_t> mask(m.nodes.size(), 7);  // every byte gets written
  auto count = mw::select::lasso_nodes_into(*raster, m, cam, w, h, {}, mask);
  REQUIRE(count.ok());
  CHECK(*count == whole->count);
  CHECK(mask == whole->mask);
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto serial = mw::select::lasso_nodes(*raster, m, cam, w, h);
    REQUIRE(serial.ok());
    CHECK(serial->mask == whole->mask);
  }
  CHECK(!mw::select::lasso_nodes(*raster, m, cam, w + 1, h).ok());  // not the raster's viewport
  std::vector<std::uint8_t> wrong(3);
  CHECK(!mw::select::lasso_nodes_into(*raster, m, cam, w, h, {}, wrong).ok());
  // A camera with NaN in it selects nothing (no error, no crash).
  mw::Camera bad = cam;
  bad.target.x = std::numeric_limits<double>::quiet_NaN();
  auto none = mw::select::lasso_nodes(*raster, m, bad, w, h);
  REQUIRE(none.ok());
  CHECK(none->count == 0);
}
