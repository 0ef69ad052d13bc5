// Feature detection (paper, section 4.2). An edge whose two shells' normals differ by more than
// the crease angle is only a candidate: the paper keeps it as a visible edge when one of the
// edges continuing it "in line" is a candidate too, so a single sharp edge made by a badly
// placed node is smoothed away instead of frozen.
#include "core/features/features.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mw::features {

namespace {

Vec3 pos(std::span<const double> x, std::span<const double> y, std::span<const double> z, std::uint32_t i) {
  return {x[i], y[i], z[i]};
}

// +1 when shell `s` runs along topology edge `edge` from edge_nodes[edge][0] to [1], -1 when the
// other way, 0 when the edge is not in it. Side k of a shell runs from corner k to the next
// (triangles: 0-1, 1-2, 2-0) and shell_edges[s][k] is its edge, so with a shell that has the
// edge twice (a degenerate one) the first side in corner order decides.
int edge_direction(const Model& model, const Topology& topo, std::uint32_t s, std::size_t edge) {
  const auto& sides = topo.shell_edges[s];
  for (std::size_t k = 0; k < 4; ++k)
    if (sides[k] == edge) return model.shells.nodes[s][k] == topo.edge_nodes[edge][0] ? 1 : -1;
  return 0;
}

// Node -> incident edges (CSR) from the topology's unique edges.
Csr node_edges(const Topology& topo, std::size_t node_count) {
  Csr c;
  c.begin.assign(node_count + 1, 0);
  for (const auto& e : topo.edge_nodes) {
    ++c.begin[e[0] + 1];
    ++c.begin[e[1] + 1];
  }
  for (std::size_t i = 0; i < node_count; ++i) c.begin[i + 1] += c.begin[i];
  c.items.resize(c.begin[node_count]);
  std::vector<std::uint32_t> fill(c.begin.begin(), c.begin.end() - 1);
  for (std::uint32_t e = 0; e < topo.edge_nodes.size(); ++e) {
    c.items[fill[topo.edge_nodes[e][0]]++] = e;
    c.items[fill[topo.edge_nodes[e][1]]++] = e;
  }
  return c;
}

}  // namespace

Vec3 shell_normal(const Model& model, std::span<const double> x, std::span<const double> y,
                  std::span<const double> z, std::size_t s) {
  const auto& n = model.shells.nodes[s];
  const Vec3 p0 = pos(x, y, z, n[0]), p1 = pos(x, y, z, n[1]), p2 = pos(x, y, z, n[2]);
  if (model.shells.is_triangle(s)) return normalized(cross(p1 - p0, p2 - p0));
  const Vec3 p3 = pos(x, y, z, n[3]);
  return normalized(cross(p2 - p0, p3 - p1));
}

double crease_cosine(const FeatureParams& params) { return std::cos(params.crease_angle_deg * std::numbers::pi / 180.0); }
double in_line_cosine(const FeatureParams& params) { return std::cos(params.in_line_turn_deg * std::numbers::pi / 180.0); }

bool is_crease_candidate(const Model& model, const Topology& topo, std::size_t edge, double cos_crease,
                         const Vec3& normal0, const Vec3& normal1) {
  const auto shells = topo.edge_shells.row(edge);
  if (shells.size() != 2) return false;
  Vec3 n1 = normal1;
  // Shells that run along the edge the same way have opposite orientation: compare their
  // normals as if one were flipped, so the test does not depend on orientation.
  if (edge_direction(model, topo, shells[0], edge) == edge_direction(model, topo, shells[1], edge)) n1 = n1 * -1.0;
  return dot(normal0, n1) < cos_crease && norm2(normal0) > 0 && norm2(n1) > 0;
}

bool is_crease_candidate(const Model& model, const Topology& topo, std::size_t edge, double cos_crease) {
  const auto shells = topo.edge_shells.row(edge);
  if (shells.size() != 2) return false;
  const std::span<const double> x = model.nodes.x, y = model.nodes.y, z = model.nodes.z;
  return is_crease_candidate(model, topo, edge, cos_crease, shell_normal(model, x, y, z, shells[0]),
                             shell_normal(model, x, y, z, shells[1]));
}

Features detect_features(const Model& model, const Topology& topo, const FeatureParams& params) {
  const std::size_t node_count = model.nodes.size();
  const std::size_t edge_count = topo.edge_nodes.size();
  const std::span<const double> x = model.nodes.x, y = model.nodes.y, z = model.nodes.z;
  Features f;
  f.edge_bits.assign(edge_count, 0);
  const double cos_crease = crease_cosine(params);
  const double cos_in_line = in_line_cosine(params);
  const double cos_corner = std::cos(params.corner_angle_deg * std::numbers::pi / 180.0);

  // Pass 1: per edge, topological features and crease candidates.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edge_count), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t e = r.begin(); e != r.end(); ++e) {
      const auto shells = topo.edge_shells.row(e);
      std::uint8_t bits = 0;
      if (shells.size() == 1) bits |= kEdgeBoundary;
      if (shells.size() >= 3) bits |= kEdgeNonManifold;
      if (shells.size() == 2) {
        const std::uint32_t s0 = shells[0], s1 = shells[1];
        if (params.part_borders && model.shells.part[s0] != model.shells.part[s1]) bits |= kEdgePartBorder;
        if (is_crease_candidate(model, topo, e, cos_crease)) bits |= kEdgeCreaseCandidate;
      }
      f.edge_bits[e] = bits;
    }
  });

  // Pass 2: the paper's "in line" rule confirms crease candidates. Reads pass-1 bits only.
  // A candidate with no candidate in line is still kept when both its ends lie on a free edge,
  // a part border or a non-manifold edge: it crosses the sheet from border to border, which
  // is a kink between large shells (a floor of two quads meeting its ramp), not a single node
  // placed badly inside a sheet, which the rule is there to smooth away.
  const Csr incident = node_edges(topo, node_count);
  constexpr std::uint8_t kTopologicalMask = kEdgeBoundary | kEdgeNonManifold | kEdgePartBorder;
  std::vector<std::uint8_t> on_border(node_count, 0);
  for (std::size_t e = 0; e < edge_count; ++e)
    if (f.edge_bits[e] & kTopologicalMask) on_border[topo.edge_nodes[e][0]] = on_border[topo.edge_nodes[e][1]] = 1;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edge_count), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t e = r.begin(); e != r.end(); ++e) {
      if (!(f.edge_bits[e] & kEdgeCreaseCandidate)) continue;
      const auto [a, b] = topo.edge_nodes[e];
      bool confirmed = on_border[a] && on_border[b];
      for (int end = 0; end < 2 && !confirmed; ++end) {
        const std::uint32_t from = end == 0 ? a : b, at = end == 0 ? b : a;
        const Vec3 dir = normalized(pos(x, y, z, at) - pos(x, y, z, from));
        for (std::uint32_t g : incident.row(at)) {
          if (g == e || !(f.edge_bits[g] & kEdgeCreaseCandidate)) continue;
          const std::uint32_t other = topo.edge_nodes[g][0] == at ? topo.edge_nodes[g][1] : topo.edge_nodes[g][0];
          if (dot(dir, normalized(pos(x, y, z, other) - pos(x, y, z, at))) >= cos_in_line) {
            confirmed = true;
            break;
          }
        }
      }
      if (confirmed) f.edge_bits[e] |= kEdgeCrease;
    }
  });
  constexpr std::uint8_t kFeatureMask = kEdgeBoundary | kEdgeNonManifold | kEdgePartBorder | kEdgeCrease;
  for (std::uint8_t bits : f.edge_bits)
    if (bits & kFeatureMask) ++f.feature_edges;

  // Line neighbours per node (CSR), sorted for determinism.
  Csr& ln = f.line_neighbours;
  ln.begin.assign(node_count + 1, 0);
  for (std::size_t e = 0; e < edge_count; ++e)
    if (f.edge_bits[e] & kFeatureMask) {
      ++ln.begin[topo.edge_nodes[e][0] + 1];
      ++ln.begin[topo.edge_nodes[e][1] + 1];
    }
  for (std::size_t i = 0; i < node_count; ++i) ln.begin[i + 1] += ln.begin[i];
  ln.items.resize(ln.begin[node_count]);
  {
    std::vector<std::uint32_t> fill(ln.begin.begin(), ln.begin.end() - 1);
    for (std::size_t e = 0; e < edge_count; ++e)
      if (f.edge_bits[e] & kFeatureMask) {
        const auto [a, b] = topo.edge_nodes[e];
        ln.items[fill[a]++] = b;
        ln.items[fill[b]++] = a;
      }
  }

  // Node kinds.
  f.kind.assign(node_count, NodeKind::kUnused);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, node_count), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      std::sort(ln.items.begin() + ln.begin[i], ln.items.begin() + ln.begin[i + 1]);
      if (topo.node_shells.rows() <= i || topo.node_shells.row(i).empty()) continue;
      const auto line = ln.row(i);
      if (line.empty()) {
        f.kind[i] = NodeKind::kSurface;
      } else if (line.size() == 2) {
        const Vec3 p = pos(x, y, z, static_cast<std::uint32_t>(i));
        const Vec3 in = normalized(p - pos(x, y, z, line[0])), out = normalized(pos(x, y, z, line[1]) - p);
        f.kind[i] = dot(in, out) < cos_corner ? NodeKind::kCorner : NodeKind::kLine;
      } else {
        f.kind[i] = NodeKind::kCorner;  // a line ends here, or two or more lines meet
      }
    }
  });
  for (NodeKind k : f.kind) {
    if (k == NodeKind::kCorner) ++f.corners;
    if (k == NodeKind::kLine) ++f.line_nodes;
  }
  return f;
}

}  // namespace mw::features
