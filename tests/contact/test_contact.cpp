// The penetration check (core/contact) on tiny generated meshes with exact answers, and the
// fast path against the brute-force reference.
#include <doctest/doctest.h>

#include <cmath>

#include "core/contact/penetration.h"

using namespace mw;
using namespace mw::contact;

namespace {

constexpr double kDepthTol = 1e-9;  // mm; exact geometry in double

std::uint32_t add_part(Model& m, Label label, double thickness) {
  Part p;
  p.label = label;
  p.title = "part " + std::to_string(label);
  p.thickness = thickness;
  m.parts.push_back(p);
  return static_cast<std::uint32_t>(m.parts.size() - 1);
}

// A flat nx x ny quad plate of `size` cells in the plane z = z0 from (x0, y0), in part `part`.
// Labels continue from the model's counts.
void add_plate(Model& m, std::uint32_t part, int nx, int ny, double size, double x0, double y0, double z0) {
  const auto first = static_cast<std::uint32_t>(m.nodes.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.nodes.add(static_cast<Label>(m.nodes.size() + 1), x0 + i * size, y0 + j * size, z0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const auto at = [&](int a, int b) { return first + static_cast<std::uint32_t>(b * (nx + 1) + a); };
      m.shells.add(static_cast<Label>(m.shells.size() + 1), part, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)},
                   ShellType::kQuad4);
    }
}

PenetrationReport check(const Model& m, const PenetrationOptions& o = {}) {
  auto r = check_penetrations(m, o);
  REQUIRE(r.ok());
  return std::move(r.value());
}

}  // namespace

TEST_CASE("two parallel plates at a known gap: every node of the smaller plate penetrates by the exact depth") {
  for (const double gap : {0.3, 1.0, 1.4}) {
    CAPTURE(gap);
    Model m;
    const std::uint32_t a = add_part(m, 10, 1.2), b = add_part(m, 20, 2.0);
    add_plate(m, a, 10, 10, 5.0, 0, 0, 0);
    add_plate(m, b, 4, 4, 5.0, 10, 10, gap);  // fully over plate a
    PenetrationOptions o;
    o.parts = {PartIndex(b)};
    o.against = {PartIndex(a)};
    const PenetrationReport r = check(m, o);
    const double expected = (1.2 + 2.0) / 2 - gap;
    CHECK(r.nodes.size() == 25);
    for (const NodePenetration& n : r.nodes) {
      CHECK(n.node_part.value == b);
      CHECK(n.shell_part.value == a);
      CHECK(std::abs(n.depth - expected) < kDepthTol);
      CHECK(std::abs(n.distance - gap) < kDepthTol);
      CHECK(std::abs(n.push.z - 1.0) < 1e-12);
    }
    REQUIRE(r.pairs.size() == 1);
    CHECK(r.pairs[0].penetrating_nodes == 25);
    CHECK(std::abs(r.pairs[0].max_depth - expected) < kDepthTol);
    CHECK(r.perforations.empty());
    CHECK(r.edges.empty());  // every close edge pair is explained by its end nodes
  }
}
