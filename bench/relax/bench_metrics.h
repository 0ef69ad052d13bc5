// Measures of a relaxed mesh for the benchmark table, the same for Meshwright and the peers:
// element shape (mean minimum angle, inverted shells; criteria failures come from the quality
// module), distance to the original surface, drift of feature nodes off the original feature
// lines.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/base/vec3.h"
#include "core/features/features.h"
#include "core/model/model.h"
#include "core/relax/distance.h"
#include "core/topology/topology.h"

namespace mw::bench {

using mw::Vec3;

struct ShapeStats {
  std::size_t failed = 0;    // shells failing an angle, aspect or warpage criterion (a quick subset
                             // of the crash preset; the table uses the quality module's count)
  std::size_t inverted = 0;  // shells with a corner turned against the shell's normal
  double mean_min_angle = 0;  // degrees
  double worst_min_angle = 180;
};

// Crash preset thresholds (HyperMesh 2D crash defaults, issue #3): quad angles 40..140
// degrees, triangle angles 30..120, aspect ratio 5, warpage 15 degrees.
inline ShapeStats shape_stats(const Model& m) {
  ShapeStats st;
  auto at = [&](std::uint32_t i) { return Vec3{m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; };
  const double deg = 180.0 / std::numbers::pi;
  std::size_t count = 0;
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (m.shells.flags[s] & kShellDeleted) continue;
    const auto& q = m.shells.nodes[s];
    const bool tri = m.shells.is_triangle(s);
    const int c = tri ? 3 : 4;
    Vec3 p[4];
    for (int k = 0; k < c; ++k) p[k] = at(q[static_cast<std::size_t>(k)]);
    const Vec3 normal = mw::normalized(tri ? mw::cross(p[1] - p[0], p[2] - p[0]) : mw::cross(p[2] - p[0], p[3] - p[1]));
    double amin = 180, amax = 0, emin = 1e300, emax = 0;
    bool inv = false;
    for (int k = 0; k < c; ++k) {
      const Vec3 a = p[(k + 1) % c] - p[k], b = p[(k + c - 1) % c] - p[k];
      const double ang = std::atan2(mw::norm(mw::cross(a, b)), mw::dot(a, b)) * deg;
      if (mw::dot(mw::cross(a, b), normal) <= 0) inv = true;
      amin = std::min(amin, ang);
      amax = std::max(amax, ang);
      emin = std::min(emin, mw::norm(a));
      emax = std::max(emax, mw::norm(a));
    }
    double warp = 0;
    if (!tri) {
      // Larger of the two diagonal splits' angles between the triangle normals.
      for (int d = 0; d < 2; ++d) {
        const Vec3 n1 = mw::normalized(mw::cross(p[d + 1] - p[d], p[(d + 3) % 4] - p[d]));
        const Vec3 n2 = mw::normalized(mw::cross(p[(d + 3) % 4] - p[(d + 2) % 4], p[d + 1] - p[(d + 2) % 4]));
        warp = std::max(warp, std::acos(std::clamp(mw::dot(n1, n2), -1.0, 1.0)) * deg);
      }
    }
    const bool fail = tri ? (amin < 30 || amax > 120) : (amin < 40 || amax > 140 || warp > 15);
    st.failed += (fail || emax > 5 * emin || inv) ? 1 : 0;
    st.inverted += inv ? 1 : 0;
    st.mean_min_angle += amin;
    st.worst_min_angle = std::min(st.worst_min_angle, amin);
    ++count;
  }
  if (count) st.mean_min_angle /= static_cast<double>(count);
  return st;
}

struct Deviation {
  double max_distance = 0;     // nodes to the original surface
  double max_drift = 0;        // original feature-line nodes to the smooth curves through the original feature nodes
  double max_chord_drift = 0;  // the same nodes to the original feature polylines (chords)
  double max_clean_distance = -1;  // nodes to the facets of the mesh before the noise; < 0: not measured
};

// `surface`: distance to the original shells; `curves`: to the smooth reference curves through
// the original feature nodes, `chords`: to the original feature edges (both built as
// degenerate triangles). `feature`: one byte per node, the original feature-line nodes.
inline Deviation deviation(const Model& original, const std::vector<double>& xyz, const relax::SurfaceDistance& surface,
                           const relax::SurfaceDistance& curves, const relax::SurfaceDistance& chords,
                           const std::vector<std::uint8_t>& feature, const relax::SurfaceDistance* clean = nullptr) {
  Deviation d;
  const std::size_t n = original.nodes.size();
  std::vector<Vec3> p(n), pf;
  std::vector<double> r(n), out(n), rf;
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
    r[i] = mw::norm(p[i] - Vec3{original.nodes.x[i], original.nodes.y[i], original.nodes.z[i]});
    if (feature[i]) {
      pf.push_back(p[i]);
      rf.push_back(r[i]);
    }
  }
  surface.distances(p, r, out);
  for (double v : out) d.max_distance = std::max(d.max_distance, v);
  if (clean) {
    // The noise moved nodes by at most half an edge: within a few mm of the clean facets.
    std::vector<double> rc(r);
    std::vector<std::uint8_t> on_shell(n, 0);
    for (std::size_t s = 0; s < original.shells.size(); ++s)
      if (!(original.shells.flags[s] & kShellDeleted))
        for (std::uint32_t i : original.shells.nodes[s]) on_shell[i] = 1;
    for (std::size_t i = 0; i < n; ++i) rc[i] = on_shell[i] ? rc[i] + 5.0 : 0.0;  // beam, solid nodes: not measured
    clean->distances(p, rc, out);
    d.max_clean_distance = 0;
    for (double v : out) d.max_clean_distance = std::max(d.max_clean_distance, v);
  }
  std::vector<double> outf(pf.size());
  // Search radius: the displacement plus the largest curve-to-chord offset (a fixed node
  // lies on both; a moved one may have been closer to the curve than to where it was).
  for (double& v : rf) v += 1.0;
  curves.distances(pf, rf, outf);
  for (double v : outf) d.max_drift = std::max(d.max_drift, v);
  chords.distances(pf, rf, outf);
  for (double v : outf) d.max_chord_drift = std::max(d.max_chord_drift, v);
  return d;
}

// The original feature lines as degenerate triangles (a, b, b) over `nodes`, for point-to-
// segment distances: the chords themselves, or (samples > 1) a uniform Catmull-Rom spline
// through the original feature nodes, each chord sampled `samples` times. The spline is the
// benchmark's own reference, independent of core/relax's curves: at a line's end (a corner or
// a free end) the missing neighbour is taken on the parabola through the last three nodes
// (phantom p = 3a - 3b + c, which makes the end segment that parabola); a line of one chord is
// straight. Sampling 16 times leaves a sag of 1/256 of the spline's own, i.e. < 1e-3 mm.
inline Model feature_line_model(const Model& m, const Topology& t, const features::Features& f, int samples) {
  Model lines;
  lines.nodes = m.nodes;
  lines.parts.push_back(Part{.label = 1, .title = "feature lines"});
  constexpr std::uint8_t kLine = features::kEdgeBoundary | features::kEdgeNonManifold | features::kEdgePartBorder | features::kEdgeCrease;
  auto at = [&](std::uint32_t i) { return Vec3{m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; };
  // The line neighbour of `node` other than `from`, when node is an inner line node.
  auto beyond = [&](std::uint32_t node, std::uint32_t from) -> std::uint32_t {
    if (f.kind[node] != features::NodeKind::kLine) return kNoIndex;
    const auto row = f.line_neighbours.row(node);
    if (row.size() != 2) return kNoIndex;
    return row[0] == from ? row[1] : row[0];
  };
  auto add_node = [&](const Vec3& p) {
    return lines.nodes.add(static_cast<Label>(lines.nodes.size() + 1), p.x, p.y, p.z);
  };
  Label label = 1;
  for (std::size_t e = 0; e < t.edge_nodes.size(); ++e) {
    if (!(f.edge_bits[e] & kLine)) continue;
    const std::uint32_t ia = t.edge_nodes[e][0], ib = t.edge_nodes[e][1];
    const std::uint32_t ip = beyond(ia, ib), iq = beyond(ib, ia);
    if (samples <= 1 || (ip == kNoIndex && iq == kNoIndex)) {
      lines.shells.add(label++, 0, {ia, ib, ib, ib}, ShellType::kTria3);
      continue;
    }
    const Vec3 a = at(ia), b = at(ib);
    const Vec3 q = iq != kNoIndex ? at(iq) : (b * 3.0 - a * 3.0 + at(ip));  // phantom on the parabola (p, a, b)
    const Vec3 p = ip != kNoIndex ? at(ip) : (a * 3.0 - b * 3.0 + q);      // phantom on the parabola (a, b, q)
    auto spline = [&](double s) {
      const double s2 = s * s, s3 = s2 * s;
      return (a * 2.0 + (b - p) * s + (p * 2.0 - a * 5.0 + b * 4.0 - q) * s2 + (a * 3.0 - p - b * 3.0 + q) * s3) * 0.5;
    };
    std::uint32_t prev = ia;
    for (int k = 1; k <= samples; ++k) {
      const std::uint32_t cur = k == samples ? ib : add_node(spline(static_cast<double>(k) / samples));
      lines.shells.add(label++, 0, {prev, cur, cur, cur}, ShellType::kTria3);
      prev = cur;
    }
  }
  return lines;
}

// A real deck perturbed like the generated parts: every surface node (no feature line, not
// fixed) moves in its tangent plane (area-weighted shell normal) by a random vector in a disc
// of radius noise x its shortest edge, then back onto the deck's original facets (the generated parts'
// noise keeps nodes on their exact surface; a deck's surface is its facets). A move that would leave a corner of one of its shells
// with less than 0.1 of its area (along the shell's normal) is halved, up to four times, then
// dropped. Nodes are visited in order, so the result is deterministic.
inline Model perturb_deck(const Model& clean, double noise, std::uint64_t seed) {
  Model m = clean;
  const Topology t = build_topology(m);
  const features::Features f = features::detect_features(m, t, {});
  auto at = [&](std::uint32_t i) { return Vec3{m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; };
  auto at0 = [&](std::uint32_t i) { return Vec3{clean.nodes.x[i], clean.nodes.y[i], clean.nodes.z[i]}; };
  std::uint64_t state = seed * 0x9E3779B97F4A7C15ull + 1;
  auto uniform = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  // Smallest signed corner area ratio (after / before) over the shells of node i.
  auto worst_ratio = [&](std::uint32_t i, const Vec3& moved) {
    double worst = 1e300;
    for (std::uint32_t s : t.node_shells.row(i)) {
      const auto& q = m.shells.nodes[s];
      const int c = m.shells.is_triangle(s) ? 3 : 4;
      Vec3 before[4], after[4];
      for (int k = 0; k < c; ++k) {
        before[k] = at(q[static_cast<std::size_t>(k)]);
        after[k] = q[static_cast<std::size_t>(k)] == i ? moved : before[k];
      }
      const Vec3 n = c == 3 ? mw::cross(before[1] - before[0], before[2] - before[0])
                            : mw::cross(before[2] - before[0], before[3] - before[1]);
      for (int k = 0; k < c; ++k) {
        const int nx = (k + 1) % c, pv = (k + c - 1) % c;
        const double a0 = mw::dot(mw::cross(before[nx] - before[k], before[pv] - before[k]), n);
        const double a1 = mw::dot(mw::cross(after[nx] - after[k], after[pv] - after[k]), n);
        if (a0 > 0) worst = std::min(worst, a1 / a0);
      }
    }
    return worst;
  };
  for (std::uint32_t i = 0; i < m.nodes.size(); ++i) {
    const double r1 = uniform(), r2 = uniform();
    if (f.kind[i] != features::NodeKind::kSurface || (m.nodes.flags[i] & kNodeLocked)) continue;
    Vec3 normal{};
    double shortest = 1e300;
    for (std::uint32_t s : t.node_shells.row(i)) normal += features::shell_normal(m, m.nodes.x, m.nodes.y, m.nodes.z, s);
    for (std::uint32_t j : t.node_edge_neighbours.row(i)) shortest = std::min(shortest, mw::norm(at(j) - at(i)));
    normal = mw::normalized(normal);
    if (mw::norm2(normal) == 0 || !(shortest < 1e300)) continue;
    const Vec3 axis = std::abs(normal.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 e1 = mw::normalized(mw::cross(normal, axis)), e2 = mw::cross(normal, e1);
    const double radius = noise * shortest * std::sqrt(r1), angle = 2 * std::numbers::pi * r2;
    Vec3 d = e1 * (radius * std::cos(angle)) + e2 * (radius * std::sin(angle));
    // Back onto the deck's surface: the closest point of the node's shells (a move of under
    // half the shortest edge stays within them), each quad split as Embree splits it.
    auto onto_shells = [&](const Vec3& q) {
      Vec3 best = q;
      double best2 = 1e300;
      for (std::uint32_t s : t.node_shells.row(i)) {
        const auto& c = m.shells.nodes[s];
        const bool tri = m.shells.is_triangle(s);
        const std::array<std::array<std::uint32_t, 3>, 2> split = {{{c[0], c[1], c[3]}, {c[2], c[3], c[1]}}};
        const std::array<std::array<std::uint32_t, 3>, 2> one = {{{c[0], c[1], c[2]}, {c[0], c[1], c[2]}}};
        for (const auto& tr : tri ? one : split) {
          const Vec3 cp = relax::closest_point_on_triangle(q, at0(tr[0]), at0(tr[1]), at0(tr[2]));
          if (mw::norm2(cp - q) < best2) {
            best2 = mw::norm2(cp - q);
            best = cp;
          }
        }
      }
      return best;
    };
    for (int halvings = 0; halvings <= 4; ++halvings, d = d * 0.5) {
      const Vec3 moved = onto_shells(at(i) + d);
      if (worst_ratio(i, moved) >= 0.1) {
        m.nodes.x[i] = moved.x;
        m.nodes.y[i] = moved.y;
        m.nodes.z[i] = moved.z;
        break;
      }
    }
  }
  return m;
}

}  // namespace mw::bench
