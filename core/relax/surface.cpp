// Fitting and evaluating the interpolated original surface (quadric patches) and feature
// curves (blended parabolas). Why these: docs/relaxation.md, "Projection".
#include "core/relax/surface.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace mw::relax {

namespace {

void store(float out[3], const Vec3& v) {
  out[0] = static_cast<float>(v.x);
  out[1] = static_cast<float>(v.y);
  out[2] = static_cast<float>(v.z);
}


// Solves the k x k symmetric positive system m x = r in place (Cholesky). False when a pivot
// falls below 1e-10 of the largest diagonal (too few or collinear points).
template <int K>
bool solve_spd(std::array<std::array<double, K>, K>& m, std::array<double, K>& r) {
  double dmax = 0;
  for (int i = 0; i < K; ++i) dmax = std::max(dmax, m[i][i]);
  if (!(dmax > 0)) return false;
  for (int j = 0; j < K; ++j) {
    double d = m[j][j];
    for (int k = 0; k < j; ++k) d -= m[j][k] * m[j][k];
    if (d < 1e-10 * dmax) return false;
    m[j][j] = std::sqrt(d);
    for (int i = j + 1; i < K; ++i) {
      double s = m[i][j];
      for (int k = 0; k < j; ++k) s -= m[i][k] * m[j][k];
      m[i][j] = s / m[j][j];
    }
  }
  for (int i = 0; i < K; ++i) {
    double s = r[i];
    for (int k = 0; k < i; ++k) s -= m[i][k] * r[k];
    r[i] = s / m[i][i];
  }
  for (int i = K - 1; i >= 0; --i) {
    double s = r[i];
    for (int k = i + 1; k < K; ++k) s -= m[k][i] * r[k];
    r[i] = s / m[i][i];
  }
  return true;
}

// Weighted least-squares height field through the neighbour offsets `d` (relative to the node)
// in the frame (t, s, n): h = c0 u^2 + c1 uv + c2 v^2 (+ c3 u + c4 v with `slope`). Coordinates
// are scaled by `scale` for conditioning. Falls back to the pure quadratic, then the plane.
std::array<double, 5> fit_quadric(std::span<const Vec3> d, const Vec3& t, const Vec3& s, const Vec3& n,
                                  double scale, bool slope) {
  std::array<std::array<double, 5>, 5> m{};
  std::array<double, 5> r{};
  const double inv = 1.0 / scale;
  for (const Vec3& q : d) {
    const double u = dot(q, t) * inv, v = dot(q, s) * inv, h = dot(q, n) * inv;
    const double w = 1.0 / std::max(u * u + v * v, 1e-12);  // nearer neighbours count more
    const std::array<double, 5> row = {u * u, u * v, v * v, u, v};
    for (int i = 0; i < 5; ++i) {
      r[i] += w * row[i] * h;
      for (int j = 0; j < 5; ++j) m[i][j] += w * row[i] * row[j];
    }
  }
  std::array<double, 5> c{};
  bool solved = false;
  if (slope && d.size() >= 5) {
    auto mm = m;
    auto rr = r;
    solved = solve_spd<5>(mm, rr);
    if (solved) c = rr;
  }
  if (!solved) {
    std::array<std::array<double, 3>, 3> m3{};
    std::array<double, 3> r3{};
    for (int i = 0; i < 3; ++i) {
      r3[i] = r[i];
      for (int j = 0; j < 3; ++j) m3[i][j] = m[i][j];
    }
    if (d.size() >= 3 && solve_spd<3>(m3, r3)) c = {r3[0], r3[1], r3[2], 0, 0};
  }
  // Undo the scaling: h/L = c (u/L)^2 ... -> quadratic terms / L, slope terms unchanged.
  for (int i = 0; i < 3; ++i) c[i] *= inv;
  return c;
}

// A unit tangent of unit normal n.
Vec3 unit_tangent(const Vec3& n) {
  const Vec3 axis = std::abs(n.x) < 0.6 ? Vec3{1, 0, 0} : (std::abs(n.y) < 0.6 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  return normalized(cross(n, axis));
}

void fit_patch(const Model& model, const Topology& topo, const OriginalSurface& os, std::uint32_t i,
               SurfaceFrame& out) {
  const Vec3 o = os.origin(i);
  // Area-weighted normal of the shells at the node, each oriented like the first (decks do
  // not always orient neighbouring shells alike).
  Vec3 nsum{}, ref{};
  for (std::uint32_t s : topo.node_shells.row(i)) {
    const auto& q = model.shells.nodes[s];
    const Vec3 p0 = os.origin(q[0]), p1 = os.origin(q[1]), p2 = os.origin(q[2]), p3 = os.origin(q[3]);
    Vec3 ns = model.shells.is_triangle(s) ? cross(p1 - p0, p2 - p0) : cross(p2 - p0, p3 - p1);
    if (norm2(ref) == 0) ref = ns;
    if (dot(ns, ref) < 0) ns = ns * -1.0;
    nsum += ns;
  }
  Vec3 n = normalized(nsum);
  if (norm2(n) == 0) return;
  // Neighbour offsets: edge neighbours, then quad diagonals.
  std::array<Vec3, 64> buf;
  std::size_t m = 0;
  double sum_edge = 0, sum_len = 0;
  int edge_count = 0;
  for (const Csr* rows : {&topo.node_edge_neighbours, &topo.node_diagonal_neighbours}) {
    const bool edges = rows == &topo.node_edge_neighbours;
    for (std::uint32_t j : rows->row(i)) {
      if (m == buf.size()) break;
      const Vec3 d = os.origin(j) - o;
      const double len = norm(d);
      if (len <= 0) continue;
      if (edges) {
        sum_edge += len;
        ++edge_count;
      }
      sum_len += len;
      buf[m++] = d;
    }
  }
  if (m == 0) return;
  const std::span<const Vec3> d(buf.data(), m);
  const double scale = sum_len / static_cast<double>(m);
  // Two passes with slope terms tilt the normal until the fitted slope at the node vanishes;
  // the last pass fits the pure quadratic in that frame, which then carries the curvature.
  // The frame is rounded to float first, exactly as projections read it back.
  std::array<double, 5> c{};
  for (int pass = 0; pass < 3; ++pass) {
    Vec3 t = unit_tangent(n);
    if (pass == 2) {
      store(out.n, n);
      store(out.t, t);
      n = detail::to_vec(out.n);
      t = detail::to_vec(out.t);
    }
    const Vec3 s = cross(n, t);
    c = fit_quadric(d, t, s, n, scale, pass < 2);
    if (pass < 2) {
      const Vec3 tilted = normalized(n - t * c[3] - s * c[4]);
      if (norm2(tilted) > 0) n = tilted;
    }
  }
  out.o[0] = o.x;
  out.o[1] = o.y;
  out.o[2] = o.z;
  for (int k = 0; k < 3; ++k) out.c[k] = static_cast<float>(c[static_cast<std::size_t>(k)]);
  // Beyond this distance from its host a node looks for a nearer one. The host need not be
  // the nearest node, only one whose patch covers the point well (its fit spans the whole
  // ring), so the reach is generous: 0.6 of the mean edge, which a relaxing node rarely
  // leaves, and the walk stays out of most steps.
  const double reach = 0.6 * (edge_count > 0 ? sum_edge / edge_count : scale);
  out.reach2 = static_cast<float>(reach * reach);
}

void fit_curve(const OriginalSurface& os, const features::Features& f, std::uint32_t i, CurvePiece& out) {
  const auto line = f.line_neighbours.row(i);
  if (line.size() != 2) return;
  out.prev = line[0];
  out.next = line[1];
  const Vec3 o = os.origin(i), a = os.origin(line[0]) - o, b = os.origin(line[1]) - o;
  const Vec3 t = normalized(b - a);
  const Vec3 w = a + b;  // points from the node toward the chord: the bending direction
  const Vec3 n = normalized(w - t * dot(w, t), 1e-12 * (norm(a) + norm(b)));
  store(out.tangent, t);
  store(out.normal, n);
  if (norm2(n) == 0) return;  // straight: alpha = beta = 0
  const double sa = dot(a, t), sb = dot(b, t), ha = dot(a, n), hb = dot(b, n);
  const double det = sa * sa * sb - sa * sb * sb;  // = sa sb (sa - sb); sa < 0 < sb on a line
  if (std::abs(det) < 1e-12 * std::pow(std::abs(sa) + std::abs(sb), 3)) return;
  out.alpha = static_cast<float>((ha * sb - hb * sa) / det);
  out.beta = static_cast<float>((sa * sa * hb - sb * sb * ha) / det);
}

}  // namespace

OriginalSurface fit_original_surface(const Model& model, const Topology& topo, const features::Features& features,
                                     std::span<const std::uint8_t> want_patch) {
  const std::size_t count = model.nodes.size();
  OriginalSurface os;
  os.x = model.nodes.x;
  os.y = model.nodes.y;
  os.z = model.nodes.z;
  os.kind = features.kind;
  os.walk = &topo.node_edge_neighbours;
  os.frame.resize(count);
  os.curve.resize(count);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const auto node = static_cast<std::uint32_t>(i);
      if (os.kind[i] == features::NodeKind::kSurface && (want_patch.empty() || want_patch[i]))
        fit_patch(model, topo, os, node, os.frame[i]);
      else if (os.kind[i] == features::NodeKind::kLine)
        fit_curve(os, features, node, os.curve[i]);
    }
  });
  return os;
}

double distance_to_feature_polyline(const OriginalSurface& s, std::uint32_t host, const Vec3& p) {
  const CurvePiece& cp = s.curve[host];
  double best = norm(p - s.origin(host));
  for (std::uint32_t g : {cp.prev, cp.next}) {
    if (g == kNoIndex) continue;
    const Vec3 a = s.origin(host), ab = s.origin(g) - a;
    const double t = std::clamp(dot(p - a, ab) / std::max(norm2(ab), 1e-300), 0.0, 1.0);
    best = std::min(best, norm(p - (a + ab * t)));
  }
  return best;
}

}  // namespace mw::relax
