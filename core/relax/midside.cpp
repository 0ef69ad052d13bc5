// Placing mid-side nodes on their relaxed edges (see midside.h).
#include "core/relax/midside.h"

#include <algorithm>
#include <numeric>
#include <vector>

#include "core/base/vec3.h"
#include "core/features/features.h"

namespace mw::relax {

namespace {

// An orthonormal frame that follows an edge: along it, across it in the surface, the normal.
struct EdgeFrame {
  Vec3 along, across, normal;
  bool valid = false;
};

// From the edge a -> b and its shell's normal n; invalid for a zero-length edge or a normal
// along the edge (a degenerate shell).
EdgeFrame edge_frame(const Vec3& a, const Vec3& b, const Vec3& n) {
  EdgeFrame f;
  f.along = normalized(b - a);
  f.normal = normalized(n - f.along * dot(n, f.along), 1e-9);
  f.across = cross(f.normal, f.along);
  f.valid = norm2(f.along) > 0 && norm2(f.normal) > 0;
  return f;
}

}  // namespace

std::size_t place_midside_nodes(const Model& model, const RelaxParams& params, RelaxResult& result) {
  const Shells& sh = model.shells;
  if (sh.midside.empty() || result.nodes.empty()) return 0;
  const std::size_t count = model.nodes.size();
  // Positions before (the model) and after (the model with the result's corner moves).
  std::vector<double> x = model.nodes.x, y = model.nodes.y, z = model.nodes.z;
  std::vector<std::uint8_t> moved(count, 0), decided(count, 0);
  for (std::size_t k = 0; k < result.nodes.size(); ++k) {
    const std::uint32_t i = result.nodes[k];
    x[i] = result.x[k];
    y[i] = result.y[k];
    z[i] = result.z[k];
    moved[i] = 1;
    decided[i] = 1;  // moved as a corner: relax() has placed it
  }
  // A node that is some shell's corner belongs to relax(): if it did not move, it was held.
  for (std::size_t s = 0; s < sh.size(); ++s)
    if (sh.flags.empty() || !(sh.flags[s] & kShellDeleted))
      for (std::uint32_t i : sh.nodes[s])
        if (i < count) decided[i] = 1;
  if (params.features.fix_other_element_nodes)
    for (std::uint32_t i : model.others.nodes)
      if (i < count) decided[i] = 1;

  auto before = [&](std::uint32_t i) { return Vec3{model.nodes.x[i], model.nodes.y[i], model.nodes.z[i]}; };
  auto after = [&](std::uint32_t i) { return Vec3{x[i], y[i], z[i]}; };
  std::vector<std::uint32_t> placed;
  std::vector<Vec3> where;
  for (std::size_t s = 0; s < sh.midside.size(); ++s) {
    if (!sh.flags.empty() && (sh.flags[s] & kShellDeleted)) continue;
    const int corners = sh.is_triangle(s) ? 3 : 4;
    bool normals_known = false;
    Vec3 n0, n1;
    for (int j = 0; j < corners; ++j) {
      const std::uint32_t m = sh.midside[s][static_cast<std::size_t>(j)];
      if (m >= count || decided[m]) continue;
      const std::uint32_t a = sh.nodes[s][static_cast<std::size_t>(j)], b = sh.nodes[s][static_cast<std::size_t>((j + 1) % corners)];
      if (!moved[a] && !moved[b]) continue;  // a still edge keeps its mid-side node
      decided[m] = 1;
      if (!model.nodes.flags.empty() && (model.nodes.flags[m] & kNodeLocked)) continue;
      // Not movable: unselected, or locked as a node of a rigid part (a selection of shells
      // holds their mid-side nodes, select_nodes).
      if (!params.movable.empty() && !params.movable[m]) continue;
      if (!normals_known) {
        n0 = features::shell_normal(model, model.nodes.x, model.nodes.y, model.nodes.z, s);
        n1 = features::shell_normal(model, x, y, z, s);
        normals_known = true;
      }
      const Vec3 a0 = before(a), b0 = before(b), a1 = after(a), b1 = after(b);
      const Vec3 mid0 = (a0 + b0) * 0.5, mid1 = (a1 + b1) * 0.5, offset = before(m) - mid0;
      const EdgeFrame f0 = edge_frame(a0, b0, n0), f1 = edge_frame(a1, b1, n1);
      Vec3 p = before(m) + (mid1 - mid0);  // a degenerate edge or shell: the node moves with the edge's midpoint
      if (f0.valid && f1.valid) {
        // Why not project onto the relax code's reference surface (surface.h): its patches are
        // fitted to the corners only, while the deck's mid-side nodes carry curvature the corners
        // lack (on a coarse second-order mesh the best description of the surface there); and a
        // node whose edge hardly moved must hardly move, where a projection would jump it onto
        // the corner quadric. The frame turns with the edge and the shell's normal, so the offset
        // stays on the surface to second order in the corners' move (a fraction of an edge).
        const double scale = norm(b1 - a1) / norm(b0 - a0);
        p = mid1 + f1.along * (dot(offset, f0.along) * scale) + f1.across * (dot(offset, f0.across) * scale) +
            f1.normal * (dot(offset, f0.normal) * scale * scale);
      }
      placed.push_back(m);
      where.push_back(p);
    }
  }
  if (placed.empty()) return 0;

  // Merge into the result, ascending by node.
  const std::size_t total = result.nodes.size() + placed.size();
  std::vector<std::uint32_t> nodes(result.nodes);
  nodes.insert(nodes.end(), placed.begin(), placed.end());
  std::vector<Vec3> pos(total);
  for (std::size_t k = 0; k < result.nodes.size(); ++k) pos[k] = {result.x[k], result.y[k], result.z[k]};
  std::copy(where.begin(), where.end(), pos.begin() + static_cast<std::ptrdiff_t>(result.nodes.size()));
  std::vector<std::uint32_t> order(total);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t u, std::uint32_t v) { return nodes[u] < nodes[v]; });
  result.nodes.resize(total);
  result.x.resize(total);
  result.y.resize(total);
  result.z.resize(total);
  for (std::size_t k = 0; k < total; ++k) {
    result.nodes[k] = nodes[order[k]];
    result.x[k] = pos[order[k]].x;
    result.y[k] = pos[order[k]].y;
    result.z[k] = pos[order[k]].z;
  }
  return placed.size();
}

std::size_t refresh_midside_nodes(const Model& model, const RelaxParams& params, RelaxResult& result) {
  const Shells& sh = model.shells;
  if (sh.midside.empty()) return 0;
  std::vector<std::uint8_t> corner(model.nodes.size(), 0);
  for (std::size_t s = 0; s < sh.size(); ++s)
    if (sh.flags.empty() || !(sh.flags[s] & kShellDeleted))
      for (std::uint32_t i : sh.nodes[s])
        if (i < corner.size()) corner[i] = 1;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < result.nodes.size(); ++k) {
    if (!corner[result.nodes[k]]) continue;  // a mid-side node: placed again below
    result.nodes[kept] = result.nodes[k];
    result.x[kept] = result.x[k];
    result.y[kept] = result.y[k];
    result.z[kept] = result.z[k];
    ++kept;
  }
  result.nodes.resize(kept);
  result.x.resize(kept);
  result.y.resize(kept);
  result.z.resize(kept);
  return place_midside_nodes(model, params, result);
}

}  // namespace mw::relax
