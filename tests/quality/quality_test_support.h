// Helpers for the quality tests: tiny generated models, a small local topology builder (only
// for tests, until core/topology's builder lands in this branch) and the tolerances these tests
// use.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "core/model/model.h"
#include "core/topology/topology.h"

namespace mw::test {

// Batch kernel vs scalar twin: the kernel's polynomial acos/asin and shared sub-expressions
// differ from libm and the reference formulas by a few ulp; 1e-12 relative leaves room for the
// extra rounding of a few chained operations, the absolute floor covers values that are 0 in
// exact arithmetic (skew of a rectangle) and angles whose cosine is within rounding of +-1.
inline constexpr double kTwinRelTol = 1e-12;
inline constexpr double kTwinAbsTol = 1e-9;
// Float results (FloatMetricArrays) against the double results: common quads are computed in
// float arithmetic from edges rounded once to float (metric_kernel.cpp, float lanes), the other
// shells in double and rounded once. Measured worst on the twin tests' random shells and an
// offset grid: lengths, areas and time steps 3.5e-7 relative; angles (degrees) and dimensionless
// values (ratios, cosines) 3.7e-6 absolute (float rounding of the edges alone turns a normal by
// about 1e-7 rad, so a warpage or skew of a few degrees is only good to about 3e-6 relative).
// Either limit passes a value; they leave a factor of about 5 over the measured worst.
inline constexpr double kFloatRelTol = 2e-6;
inline constexpr double kFloatAbsTol = 2e-5;  // of 1 degree for angles, of 1 for dimensionless values
// Agreement with VTK's vtkMeshQuality (Verdict) where the definitions coincide (the issue's
// requirement): 1e-9 of the larger value, or of the metric's natural scale (1 for ratios and
// cosines, 1 degree for angles) when both are smaller. Values near 0 come from cancellation (the
// skew of a near-rectangle is a dot product of nearly perpendicular axes) and no two summation
// orders agree on them relatively.
inline constexpr double kVtkRelTol = 1e-9;
// Known values computed by hand from closed forms (sqrt(3), acos(1/1.04) ...).
inline constexpr double kKnownTol = 1e-12;

inline bool close(double a, double b, double rel, double abs_floor) {
  return std::fabs(a - b) <= std::max(abs_floor, rel * std::max(std::fabs(a), std::fabs(b)));
}

using Point = std::array<double, 3>;

// A model with one shell per corner list (3 corners: a triangle, 4: a quad), all in part 0
// (label 1). Node labels 1.., shell labels 1...
inline Model model_of(const std::vector<std::vector<Point>>& shells) {
  Model m;
  m.parts.push_back(Part{1, "part", 1.0, kNoLabel, kNoLabel});
  for (const auto& corners : shells) {
    std::array<std::uint32_t, 4> n{};
    for (std::size_t k = 0; k < corners.size(); ++k)
      n[k] = m.nodes.add(static_cast<Label>(m.nodes.size() + 1), corners[k][0], corners[k][1], corners[k][2]);
    if (corners.size() == 3) n[3] = n[2];
    m.shells.add(static_cast<Label>(m.shells.size() + 1), 0, n, corners.size() == 3 ? ShellType::kTria3 : ShellType::kQuad4);
  }
  return m;
}

// A nx x ny grid of quads of size h (nodes shared), optionally with every `tri_every`-th cell split
// into two triangles, cells assigned to `parts` parts in bands of rows; small noise on positions.
inline Model grid_model(int nx, int ny, double h, int parts, int tri_every, std::uint32_t seed, double noise = 0.1,
                        double wave = 0.0) {
  Model m;
  for (int p = 0; p < parts; ++p) m.parts.push_back(Part{static_cast<Label>(100 + p), "band", 1.0, kNoLabel, kNoLabel});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-noise * h, noise * h);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = i * h + u(rng), y = j * h + u(rng);
      m.nodes.add(static_cast<Label>(m.nodes.size() + 1), x, y, wave * std::sin(0.3 * x) * std::cos(0.2 * y) + u(rng));
    }
  auto node = [nx](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
  int cell = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i, ++cell) {
      const auto part = static_cast<std::uint32_t>(std::min(parts - 1, j * parts / ny));
      const std::uint32_t a = node(i, j), b = node(i + 1, j), c = node(i + 1, j + 1), d = node(i, j + 1);
      if (tri_every > 0 && cell % tri_every == 0) {
        m.shells.add(static_cast<Label>(m.shells.size() + 1), part, {a, b, c, c}, ShellType::kTria3);
        m.shells.add(static_cast<Label>(m.shells.size() + 1), part, {a, c, d, d}, ShellType::kTria3);
      } else {
        m.shells.add(static_cast<Label>(m.shells.size() + 1), part, {a, b, c, d}, ShellType::kQuad4);
      }
    }
  return m;
}

// Node -> shells, unique edges with their shells, shell -> edges and inconsistent edges, built
// the simple way (a std::map). Enough for the tests' small meshes.
inline Topology local_topology(const Model& m) {
  Topology t;
  t.built_from_version = m.versions().topology;
  const std::size_t nn = m.nodes.size(), ns = m.shells.size();
  std::vector<std::vector<std::uint32_t>> ns_rows(nn);
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge_index;
  std::vector<std::vector<std::uint32_t>> edge_rows;
  std::vector<std::vector<int>> edge_dirs;  // +1 when the shell runs a -> b with a < b
  t.shell_edges.assign(ns, {kNoIndex, kNoIndex, kNoIndex, kNoIndex});
  for (std::uint32_t s = 0; s < ns; ++s) {
    if (m.shells.flags[s] & kShellDeleted) continue;
    const auto& n = m.shells.nodes[s];
    const int corners = m.shells.is_triangle(s) ? 3 : 4;
    for (int k = 0; k < corners; ++k)
      if (std::find(ns_rows[n[k]].begin(), ns_rows[n[k]].end(), s) == ns_rows[n[k]].end()) ns_rows[n[k]].push_back(s);
    for (int k = 0; k < corners; ++k) {
      const std::uint32_t a = n[k], b = n[(k + 1) % corners];
      const auto key = std::minmax(a, b);
      auto [it, inserted] = edge_index.emplace(std::pair(key.first, key.second), static_cast<std::uint32_t>(edge_rows.size()));
      if (inserted) {
        edge_rows.emplace_back();
        edge_dirs.emplace_back();
        t.edge_nodes.push_back({key.first, key.second});
      }
      edge_rows[it->second].push_back(s);
      edge_dirs[it->second].push_back(a < b ? 1 : -1);
      t.shell_edges[s][k] = it->second;
    }
  }
  auto to_csr = [](const std::vector<std::vector<std::uint32_t>>& rows, Csr& c) {
    c.begin.assign(1, 0);
    for (const auto& r : rows) {
      std::vector<std::uint32_t> sorted = r;
      std::sort(sorted.begin(), sorted.end());
      c.items.insert(c.items.end(), sorted.begin(), sorted.end());
      c.begin.push_back(static_cast<std::uint32_t>(c.items.size()));
    }
  };
  to_csr(ns_rows, t.node_shells);
  to_csr(edge_rows, t.edge_shells);
  for (std::uint32_t e = 0; e < edge_rows.size(); ++e) {
    if (edge_rows[e].size() == 1) t.boundary_edges.push_back(e);
    if (edge_rows[e].size() > 2) t.non_manifold_edges.push_back(e);
    if (edge_rows[e].size() == 2 && edge_dirs[e][0] == edge_dirs[e][1]) t.inconsistent_edges.push_back(e);
  }
  return t;
}

}  // namespace mw::test
