// Structured shell grids over a parametric surface for the geodesic tests: first- and
// second-order quads and triangles, optionally closed round the first parameter (a tube).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <utility>

#include "core/base/index.h"
#include "core/base/vec3.h"
#include "core/model/model.h"
#include "tests/support/tolerances.h"

namespace mw::test {

enum class MeshKind { kQuad4, kTria3, kQuad8, kTria6 };

// Surface point of grid coordinates (u, v) in length units (node (i, j) at u = i h, v = j h).
using SurfaceMap = std::function<Vec3(double u, double v)>;

inline SurfaceMap plane_map() {
  return [](double u, double v) { return Vec3{u, v, 0}; };
}
// Tube of `radius` about the x axis, `around` elements of arc length h round: u runs round.
inline SurfaceMap cylinder_map(double radius, int around, double h) {
  return [=](double u, double v) {
    const double a = 2 * std::numbers::pi * u / (around * h);
    return Vec3{v, radius * std::cos(a), radius * std::sin(a)};
  };
}

// Index of corner node (i, j) of a grid of nu elements across (wrap: closed round u).
inline std::uint32_t grid_node(int nu, int i, int j, bool wrap = false) {
  const int row = wrap ? nu : nu + 1;
  return static_cast<std::uint32_t>(j * row + (wrap ? i % nu : i));
}

inline Vec3 node_pos(const Model& m, NodeIndex n) {
  return {m.nodes.x[n.value], m.nodes.y[n.value], m.nodes.z[n.value]};
}

// Appends nu x nv elements of size h over `map` (a new part); returns the first node's index.
// Corner nodes come first, row by row (u fastest, grid_node() + the returned offset), then the
// mid-side nodes of second-order kinds. Triangles split each quad, the diagonal alternating.
inline std::uint32_t append_grid(Model& m, int nu, int nv, double h, MeshKind kind, const SurfaceMap& map,
                                 bool wrap = false) {
  const std::uint32_t base = static_cast<std::uint32_t>(m.nodes.size());
  const std::uint32_t part = static_cast<std::uint32_t>(m.parts.size());
  m.parts.push_back(Part{.label = static_cast<Label>(part + 1), .title = "grid"});
  const int row = wrap ? nu : nu + 1;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < row; ++i) {
      const Vec3 p = map(i * h, j * h);
      m.nodes.add(static_cast<Label>(m.nodes.size() + 1), p.x, p.y, p.z);
    }
  const bool second = kind == MeshKind::kQuad8 || kind == MeshKind::kTria6;
  const bool tri = kind == MeshKind::kTria3 || kind == MeshKind::kTria6;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mids;
  auto corner = [&](int i, int j) { return base + grid_node(nu, i, j, wrap); };
  // Mid-side node of the edge between grid points (i0, j0) and (i1, j1).
  auto mid = [&](int i0, int j0, int i1, int j1) {
    const std::uint32_t a = corner(i0, j0), b = corner(i1, j1);
    const auto key = std::minmax(a, b);
    auto it = mids.find(key);
    if (it != mids.end()) return it->second;
    const Vec3 p = map(0.5 * (i0 + i1) * h, 0.5 * (j0 + j1) * h);
    const std::uint32_t idx = m.nodes.add(static_cast<Label>(m.nodes.size() + 1), p.x, p.y, p.z);
    mids.emplace(key, idx);
    return idx;
  };
  auto add = [&](std::array<std::array<int, 2>, 4> c, int corners) {
    std::array<std::uint32_t, 4> n{};
    for (int k = 0; k < 4; ++k) n[k] = corner(c[k < corners ? k : 2][0], c[k < corners ? k : 2][1]);
    const ShellType type = corners == 3 ? (second ? ShellType::kTria6 : ShellType::kTria3)
                                        : (second ? ShellType::kQuad8 : ShellType::kQuad4);
    const std::uint32_t s = m.shells.add(static_cast<Label>(m.shells.size() + 1), part, n, type);
    if (second) {
      if (m.shells.midside.size() < m.shells.size()) m.shells.midside.resize(m.shells.size(), {kNoIndex, kNoIndex, kNoIndex, kNoIndex});
      for (int k = 0; k < corners; ++k) {
        const auto& p = c[k];
        const auto& q = c[(k + 1) % corners];
        m.shells.midside[s][k] = mid(p[0], p[1], q[0], q[1]);
      }
    }
  };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      if (!tri) {
        add({{{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}}, 4);
      } else if ((i + j) % 2 == 0) {
        add({{{i, j}, {i + 1, j}, {i + 1, j + 1}, {0, 0}}}, 3);
        add({{{i, j}, {i + 1, j + 1}, {i, j + 1}, {0, 0}}}, 3);
      } else {
        add({{{i, j}, {i + 1, j}, {i, j + 1}, {0, 0}}}, 3);
        add({{{i + 1, j}, {i + 1, j + 1}, {i, j + 1}, {0, 0}}}, 3);
      }
    }
  if (second) m.shells.midside.resize(m.shells.size(), {kNoIndex, kNoIndex, kNoIndex, kNoIndex});
  return base;
}

inline Model make_grid(int nu, int nv, double h, MeshKind kind, const SurfaceMap& map, bool wrap = false) {
  Model m;
  append_grid(m, nu, nv, h, kind, map, wrap);
  return m;
}

// Exact geodesic on the tube of cylinder_map() (axis x) by unrolling: the shorter way round.
inline double cylinder_exact(const Model& m, double radius, NodeIndex a, NodeIndex b) {
  const Vec3 p = node_pos(m, a), q = node_pos(m, b);
  double da = std::atan2(q.z, q.y) - std::atan2(p.z, p.y);
  da = std::remainder(da, 2 * std::numbers::pi);
  return std::hypot(radius * da, q.x - p.x);
}

}  // namespace mw::test
