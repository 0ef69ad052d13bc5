// Structured shell grids over a parametric surface for the geodesic tests: first- and
// second-order quads and triangles, optionally closed round the first parameter (a tube).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <limits>
#include <numbers>
#include <numeric>
#include <queue>
#include <vector>
#include <random>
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

// Patch of a sphere of `radius` about +x: u along the equator, v along a meridian, each spanning
// `span` of arc, centred on the x axis.
inline SurfaceMap sphere_map(double radius, double span) {
  return [=](double u, double v) {
    const double lon = (u - span / 2) / radius, lat = (v - span / 2) / radius;
    return Vec3{radius * std::cos(lat) * std::cos(lon), radius * std::cos(lat) * std::sin(lon), radius * std::sin(lat)};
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

// Moves every interior corner node of an nu x nv plane grid (z = 0, no wrap) in the plane by up
// to `amount` (uniform in a square, deterministic for `seed`): irregular, partly obtuse shells.
inline void jitter_interior(Model& m, int nu, int nv, double amount, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  for (int j = 1; j < nv; ++j)
    for (int i = 1; i < nu; ++i) {
      const std::uint32_t n = grid_node(nu, i, j);
      m.nodes.x[n] += u(rng);
      m.nodes.y[n] += u(rng);
    }
}

// Reference geodesics on a parametric square: Dijkstra over an (n+1)^2 grid of spacing h whose
// nodes link to every node (i + di, j + dj) with |di|, |dj| <= k, gcd(|di|, |dj|) = 1, each link
// as long as the surface curve over its parametric segment (16 chords). Graph paths then turn in
// steps of at most atan(1/k) (7.1 degrees for k = 8), which bounds the overestimate by
// 1/cos(atan(1/k)/2) - 1 (0.19 %; k = 10 and a grid twice as fine change the saddle test's
// reference by under 0.05 %); plain 8-neighbour Dijkstra never gets below 8 %.
// Returns the distances from node (si, sj), row by row.
inline std::vector<double> fine_grid_dijkstra(const SurfaceMap& map, int n, double h, int si, int sj, int k) {
  const int row = n + 1;
  std::vector<std::array<int, 2>> steps;
  for (int dj = -k; dj <= k; ++dj)
    for (int di = -k; di <= k; ++di)
      if ((di != 0 || dj != 0) && std::gcd(std::abs(di), std::abs(dj)) == 1) steps.push_back({di, dj});
  std::vector<double> d(static_cast<std::size_t>(row) * row, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> q;
  d[static_cast<std::size_t>(sj * row + si)] = 0;
  q.push({0, sj * row + si});
  while (!q.empty()) {
    const auto [dist, node] = q.top();
    q.pop();
    if (dist > d[static_cast<std::size_t>(node)]) continue;
    const int i = node % row, j = node / row;
    for (const auto& st : steps) {
      const int i2 = i + st[0], j2 = j + st[1];
      if (i2 < 0 || j2 < 0 || i2 > n || j2 > n) continue;
      double len = 0;
      Vec3 prev = map(i * h, j * h);
      for (int s = 1; s <= 16; ++s) {
        const Vec3 p = map((i + st[0] * s / 16.0) * h, (j + st[1] * s / 16.0) * h);
        len += norm(p - prev);
        prev = p;
      }
      const std::size_t to = static_cast<std::size_t>(j2 * row + i2);
      if (dist + len < d[to]) {
        d[to] = dist + len;
        q.push({d[to], static_cast<int>(to)});
      }
    }
  }
  return d;
}

}  // namespace mw::test
