// Penetration check: shared preparation (thicknesses, offsets, node -> shells), exact tests of
// one shell pair in double, and the reduction of their hits into the sorted report. The fast
// path and the reference differ only in which shell pairs they hand to the exact tests, so
// identical reports prove the fast path's culling (every hit is a function of its primitives
// alone, never of the pair it was found through).
#include "core/contact/penetration.h"

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "core/contact/detail/geometry.h"
#include "core/relax/distance.h"
#include "core/topology/topology.h"

namespace mw::contact {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool live(const Model& m, std::size_t s) { return !(m.shells.flags[s] & kShellDeleted); }

// Distinct corners of shell s (3 for a triangle, else 4; a degenerate quad keeps its repeats:
// its zero-length edges are skipped by the tests).
int corner_count(const Model& m, std::size_t s) { return m.shells.is_triangle(s) ? 3 : 4; }

Vec3 node_position(const Model& m, std::uint32_t n) { return {m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]}; }

Vec3 raw_normal(const Model& m, std::size_t s) {
  const auto& q = m.shells.nodes[s];
  const Vec3 p0 = node_position(m, q[0]), p1 = node_position(m, q[1]), p2 = node_position(m, q[2]);
  if (m.shells.is_triangle(s)) return normalized(cross(p1 - p0, p2 - p0));
  const Vec3 p3 = node_position(m, q[3]);
  return normalized(cross(p2 - p0, p3 - p1));
}

Status validate(const Model& m, const PenetrationOptions& o) {
  for (const auto* list : {&o.parts, &o.against, &o.excluded})
    for (const PartIndex p : *list)
      if (!p.valid() || p.value >= m.parts.size())
        return make_error(ErrorCode::kInvalidArgument,
                          "part index " + std::to_string(p.value) + " out of range (the model has " +
                              std::to_string(m.parts.size()) + " parts)",
                          {}, 0, 0, "penetration");
  if (o.within_part_rings < 1)
    return make_error(ErrorCode::kInvalidArgument, "within_part_rings must be at least 1", {}, 0, 0, "penetration");
  if (!(o.min_depth >= 0) || !std::isfinite(o.min_depth))
    return make_error(ErrorCode::kInvalidArgument, "min_depth must be finite and >= 0", {}, 0, 0, "penetration");
  return ok_status();
}

// Everything the exact tests read, computed once per check.
struct Prepared {
  const Model& m;
  const PenetrationOptions& o;
  Thicknesses t;
  std::vector<std::uint8_t> checked, target;  // per part
  Csr node_shells;                             // live shells of known thickness
  std::vector<Vec3> shell_shift;               // per shell: offset * normal; empty = no offsets
  std::vector<Vec3> node_shift;                // per node: mean shift of its shells; empty = none
  std::vector<std::uint32_t> node_part;        // first checked part of the node, or kNoIndex
  std::vector<std::uint32_t> node_owner;       // its lowest-index shell of that part
  std::vector<double> shell_reach;             // per shell: max(t(s), t(corners)), for culling
  std::vector<std::uint32_t> node_single_part; // the one part of all its shells; kNoIndex = several
  // Per shell: bit k = it owns its edge k (corner k to k+1), and that edge's thickest shell
  // (its thickness is the edge's), so the pair tests never walk node rows for edges.
  std::vector<std::uint8_t> owned_edges;
  std::vector<std::array<std::uint32_t, 4>> edge_thickest;

  explicit Prepared(const Model& model, const PenetrationOptions& options) : m(model), o(options) {}

  bool allowed(std::uint32_t p, std::uint32_t q) const { return checked[p] && target[q] && (p != q || o.within_part); }
  Vec3 node(std::uint32_t n) const { return node_shift.empty() ? node_position(m, n) : node_position(m, n) + node_shift[n]; }
  Vec3 corner(std::size_t s, int k) const {
    const Vec3 p = node_position(m, m.shells.nodes[s][static_cast<std::size_t>(k)]);
    return shell_shift.empty() ? p : p + shell_shift[s];
  }
  bool usable(std::size_t s) const { return live(m, s) && std::isfinite(t.shell[s]); }
};

bool shell_uses(const Model& m, std::size_t s, std::uint32_t n) {
  const auto& q = m.shells.nodes[s];
  return q[0] == n || q[1] == n || q[2] == n || q[3] == n;
}

// Whether u-v is an edge of shell s (not a quad's diagonal).
bool shell_has_edge(const Model& m, std::size_t s, std::uint32_t u, std::uint32_t v) {
  const auto& q = m.shells.nodes[s];
  const int c = corner_count(m, s);
  for (int i = 0; i < c; ++i) {
    const std::uint32_t a = q[static_cast<std::size_t>(i)], b = q[static_cast<std::size_t>((i + 1) % c)];
    if ((a == u && b == v) || (a == v && b == u)) return true;
  }
  return false;
}

void prepare(Prepared& p) {
  const Model& m = p.m;
  p.t = shell_thicknesses(m);
  const std::size_t np = m.parts.size(), nn = m.nodes.size(), ns = m.shells.size();
  std::vector<std::uint8_t> excluded(np, 0), no_thickness(np, 0);
  for (const PartIndex q : p.o.excluded) excluded[q.value] = 1;
  for (const PartIndex q : p.t.parts_without_thickness) no_thickness[q.value] = 1;
  const auto mark = [&](const std::vector<PartIndex>& list) {
    std::vector<std::uint8_t> on(np, list.empty() ? 1 : 0);
    for (const PartIndex q : list) on[q.value] = 1;
    for (std::size_t i = 0; i < np; ++i) on[i] = on[i] && !excluded[i] && !no_thickness[i];
    return on;
  };
  p.checked = mark(p.o.parts);
  p.target = mark(p.o.against);

  // node -> usable shells (CSR, sorted by construction).
  p.node_shells.begin.assign(nn + 1, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    if (!p.usable(s)) continue;
    const auto& q = m.shells.nodes[s];
    for (int k = 0; k < corner_count(m, s); ++k) {
      // A degenerate quad repeating a corner lists the node once.
      bool seen = false;
      for (int j = 0; j < k; ++j) seen = seen || q[static_cast<std::size_t>(j)] == q[static_cast<std::size_t>(k)];
      if (!seen) ++p.node_shells.begin[q[static_cast<std::size_t>(k)] + 1];
    }
  }
  for (std::size_t n = 0; n < nn; ++n) p.node_shells.begin[n + 1] += p.node_shells.begin[n];
  p.node_shells.items.resize(p.node_shells.begin[nn]);
  {
    std::vector<std::uint32_t> fill(p.node_shells.begin.begin(), p.node_shells.begin.end() - 1);
    for (std::size_t s = 0; s < ns; ++s) {
      if (!p.usable(s)) continue;
      const auto& q = m.shells.nodes[s];
      for (int k = 0; k < corner_count(m, s); ++k) {
        bool seen = false;
        for (int j = 0; j < k; ++j) seen = seen || q[static_cast<std::size_t>(j)] == q[static_cast<std::size_t>(k)];
        if (!seen) p.node_shells.items[fill[q[static_cast<std::size_t>(k)]]++] = static_cast<std::uint32_t>(s);
      }
    }
  }

  bool any_offset = false;
  for (std::size_t s = 0; s < m.shells.offset.size() && !any_offset; ++s)
    any_offset = p.usable(s) && std::isfinite(m.shells.offset[s]) && m.shells.offset[s] != 0;
  if (any_offset) {
    p.shell_shift.assign(ns, Vec3{});
    for (std::size_t s = 0; s < ns; ++s)
      if (p.usable(s) && std::isfinite(m.shells.offset[s])) p.shell_shift[s] = raw_normal(m, s) * m.shells.offset[s];
    p.node_shift.assign(nn, Vec3{});
    for (std::size_t n = 0; n < nn; ++n) {
      const auto row = p.node_shells.row(n);
      if (row.empty()) continue;
      Vec3 sum;
      for (const std::uint32_t s : row) sum += p.shell_shift[s];
      p.node_shift[n] = sum * (1.0 / static_cast<double>(row.size()));
    }
  }

  p.node_part.assign(nn, kNoIndex);
  p.node_owner.assign(nn, kNoIndex);
  for (std::size_t n = 0; n < nn; ++n)
    for (const std::uint32_t s : p.node_shells.row(n))
      if (p.checked[m.shells.part[s]]) {
        p.node_part[n] = m.shells.part[s];
        p.node_owner[n] = s;
        break;
      }

  p.shell_reach.assign(ns, 0.0);
  for (std::size_t s = 0; s < ns; ++s) {
    if (!p.usable(s)) continue;
    double r = p.t.shell[s];
    for (int k = 0; k < corner_count(m, s); ++k) r = std::max(r, p.t.node[m.shells.nodes[s][static_cast<std::size_t>(k)]]);
    p.shell_reach[s] = r;
  }

  p.node_single_part.assign(nn, kNoIndex);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nn, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t n = r.begin(); n != r.end(); ++n) {
      const auto row = p.node_shells.row(n);
      if (row.empty()) continue;
      const std::uint32_t first = m.shells.part[row[0]];
      bool single = true;
      for (const std::uint32_t s : row) single = single && m.shells.part[s] == first;
      if (single) p.node_single_part[n] = first;
    }
  });
  p.owned_edges.assign(ns, 0);
  p.edge_thickest.assign(ns, {kNoIndex, kNoIndex, kNoIndex, kNoIndex});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ns, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t s = r.begin(); s != r.end(); ++s) {
      if (!p.usable(s)) continue;
      const auto& q = m.shells.nodes[s];
      const int c = corner_count(m, s);
      for (int i = 0; i < c; ++i) {
        const std::uint32_t u = q[static_cast<std::size_t>(i)], v = q[static_cast<std::size_t>((i + 1) % c)];
        if (u == v) continue;  // a degenerate quad's zero-length edge
        std::uint32_t owner = kNoIndex, thickest = kNoIndex;
        for (const std::uint32_t o : p.node_shells.row(u))
          if (shell_has_edge(m, o, u, v)) {
            owner = std::min(owner, o);
            if (thickest == kNoIndex || p.t.shell[o] > p.t.shell[thickest]) thickest = o;
          }
        if (owner == s) {
          p.owned_edges[s] |= static_cast<std::uint8_t>(1u << i);
          p.edge_thickest[s][static_cast<std::size_t>(i)] = thickest;
        }
      }
    }
  });
}

// Whether shell b lies within `rings` shell rings of node n (ring 1: shells using n).
bool in_rings(const Prepared& p, std::uint32_t n, std::size_t b) {
  if (shell_uses(p.m, b, n)) return true;
  // Nodes within rings-1 shell steps of n; b is in the rings when it uses one of them.
  // Thread-local buffers: this runs for every same-part hit.
  thread_local std::vector<std::uint32_t> seen;
  seen.clear();
  seen.push_back(n);
  std::size_t begin = 0;
  for (int r = 1; r < p.o.within_part_rings; ++r) {
    const std::size_t end = seen.size();
    for (std::size_t i = begin; i < end; ++i)
      for (const std::uint32_t s : p.node_shells.row(seen[i])) {
        if (s == b) return true;
        for (int k = 0; k < corner_count(p.m, s); ++k) {
          const std::uint32_t w = p.m.shells.nodes[s][static_cast<std::size_t>(k)];
          if (std::find(seen.begin(), seen.end(), w) == seen.end()) seen.push_back(w);
        }
      }
    begin = end;
  }
  for (std::size_t i = begin; i < seen.size(); ++i)
    if (shell_uses(p.m, b, seen[i])) return true;
  return false;
}

bool node_in_part(const Prepared& p, std::uint32_t n, std::uint32_t part) {
  if (p.node_single_part[n] != kNoIndex) return p.node_single_part[n] == part;
  for (const std::uint32_t s : p.node_shells.row(n))
    if (p.m.shells.part[s] == part) return true;
  return false;
}

// Closest point of the (offset) mid-surface of shell s to x.
Vec3 closest_on_shell(const Prepared& p, std::size_t s, const Vec3& x) {
  const Vec3 c0 = p.corner(s, 0), c1 = p.corner(s, 1), c2 = p.corner(s, 2);
  if (p.m.shells.is_triangle(s)) return relax::closest_point_on_triangle(x, c0, c1, c2);
  const Vec3 c3 = p.corner(s, 3);
  const Vec3 a = relax::closest_point_on_triangle(x, c0, c1, c3);
  const Vec3 b = relax::closest_point_on_triangle(x, c2, c3, c1);
  return norm2(b - x) < norm2(a - x) ? b : a;
}

struct NodeTest {
  bool penetrates = false;
  double depth = 0, distance = 0;
  Vec3 closest;
};

// Node n against shell b, as the header defines it (eligibility included).
NodeTest test_node(const Prepared& p, std::uint32_t n, std::size_t b) {
  NodeTest r;
  if (p.node_part[n] == kNoIndex || shell_uses(p.m, b, n)) return r;
  const std::uint32_t q = p.m.shells.part[b];
  if (!p.target[q]) return r;
  const bool own_part = node_in_part(p, n, q);
  if (own_part && !p.o.within_part) return r;
  const Vec3 x = p.node(n);
  r.closest = closest_on_shell(p, b, x);
  r.distance = norm(x - r.closest);
  r.depth = (p.t.node[n] + p.t.shell[b]) / 2 - r.distance;
  r.penetrates = r.depth > 0;
  // The ring walk only for what would count (neighbours are close by construction).
  if (r.penetrates && own_part && in_rings(p, n, b)) r = NodeTest{};
  return r;
}

struct NodeHit {
  std::uint32_t node, shell_part, shell;
  double depth, distance;
  Vec3 closest;
};

struct EdgeHit {
  std::array<std::uint32_t, 4> key;  // edge (asc), other edge (asc)
  std::uint32_t shell, other_shell, part, other_part;
  double depth, distance;
  Vec3 point, other_point;
  bool explained;
};

struct PerforationHit {
  std::array<std::uint32_t, 3> key;  // edge (asc), shell
  std::uint32_t edge_shell, edge_part, shell_part;
  Vec3 point;
};

// Per thread. Node hits are kept per (node, shell part), the deepest only, so memory stays
// bounded by the report's size even where a thickness dwarfs the mesh (every node then
// penetrates every shell of a part). Edge contacts and perforations stop at max_records.
struct Hits {
  std::unordered_map<std::uint64_t, NodeHit> nodes;
  std::vector<EdgeHit> edges;
  std::vector<PerforationHit> perforations;
  std::size_t pairs = 0;
  bool truncated = false;

  void add_node(const NodeHit& h, std::size_t part_count) {
    const std::uint64_t key = std::uint64_t{h.node} * part_count + h.shell_part;
    const auto [it, inserted] = nodes.try_emplace(key, h);
    if (!inserted && (h.depth > it->second.depth || (h.depth == it->second.depth && h.shell < it->second.shell)))
      it->second = h;
  }
};

// The usable shells using edge (u, v): their largest thickness and the lowest index (the
// edge's owner: each edge test runs from its owner only, so a hit is found once per pair).
struct EdgeInfo {
  double thickness = 0;
  std::uint32_t owner = kNoIndex;
};

// Whether an end node of one edge penetrates a shell using the other (the rule against
// counting a node penetration again as an edge contact).
bool edge_pair_explained(const Prepared& p, std::uint32_t u, std::uint32_t v, std::uint32_t x, std::uint32_t y) {
  const auto penetrates_edge_shells = [&](std::uint32_t n, std::uint32_t a, std::uint32_t b) {
    for (const std::uint32_t s : p.node_shells.row(a))
      if (shell_has_edge(p.m, s, a, b) && test_node(p, n, s).penetrates) return true;
    return false;
  };
  return penetrates_edge_shells(u, x, y) || penetrates_edge_shells(v, x, y) || penetrates_edge_shells(x, u, v) ||
         penetrates_edge_shells(y, u, v);
}

// (first, second) of an unordered part pair as the report files it.
std::pair<std::uint32_t, std::uint32_t> canonical(const Prepared& p, std::uint32_t a, std::uint32_t b) {
  if (a == b) return {a, b};
  if (p.allowed(a, b) && p.allowed(b, a)) return {std::min(a, b), std::max(a, b)};
  return p.allowed(a, b) ? std::pair{a, b} : std::pair{b, a};
}

struct Edge {
  std::uint32_t u, v;  // u < v
};
// The exact tests of one shell pair (a, b); either order, repeats harmless. Each node, edge
// and (edge, shell) test runs only from the owner shell of the node or edge, so a primitive
// pair is tested once however many shell pairs share it.
void test_pair(const Prepared& p, std::uint32_t a, std::uint32_t b, Hits& out) {
  const Model& m = p.m;
  const std::uint32_t pa = m.shells.part[a], pb = m.shells.part[b];
  const bool ab = p.allowed(pa, pb), ba = p.allowed(pb, pa);
  if (!ab && !ba) return;
  ++out.pairs;
  const double min_depth = p.o.min_depth;
  // Nodes of each shell into the other.
  const auto nodes_into = [&](std::uint32_t from, std::uint32_t into) {
    for (int k = 0; k < corner_count(m, from); ++k) {
      const std::uint32_t n = m.shells.nodes[from][static_cast<std::size_t>(k)];
      if (p.node_owner[n] != from) continue;
      const NodeTest r = test_node(p, n, into);
      if (r.penetrates && r.depth > min_depth)
        out.add_node({n, m.shells.part[into], into, r.depth, r.distance, r.closest}, m.parts.size());
    }
  };
  nodes_into(a, b);
  nodes_into(b, a);

  Edge ea[4], eb[4];
  EdgeInfo ia[4], ib[4];
  // Only the edges each shell owns.
  const auto owned = [&](Edge* edges, EdgeInfo* info, std::uint32_t shell) {
    int k = 0;
    const auto& q = m.shells.nodes[shell];
    const int c = corner_count(m, shell);
    for (int i = 0; i < c; ++i) {
      if (!(p.owned_edges[shell] & (1u << i))) continue;
      const std::uint32_t x = q[static_cast<std::size_t>(i)], y = q[static_cast<std::size_t>((i + 1) % c)];
      edges[k] = {std::min(x, y), std::max(x, y)};
      info[k++] = {p.t.shell[p.edge_thickest[shell][static_cast<std::size_t>(i)]], shell};
    }
    return k;
  };
  const int na = owned(ea, ia, a), nb = owned(eb, ib, b);
  if (na == 0 && nb == 0) return;
  const bool same_part = pa == pb;
  const auto ring_blocked = [&](const Edge& e, std::uint32_t shell) {
    return same_part && (in_rings(p, e.u, shell) || in_rings(p, e.v, shell));
  };

  if (p.o.edge_to_edge) {
    const double bound = (p.shell_reach[a] + p.shell_reach[b]) / 2;
    for (int i = 0; i < na; ++i)
      for (int j = 0; j < nb; ++j) {
        const Edge& e = ea[i];
        const Edge& f = eb[j];
        if (e.u == f.u || e.u == f.v || e.v == f.u || e.v == f.v) continue;
        // Orient first: the first edge belongs to the report's first part (same part: the
        // smaller edge), and the distance is computed in that order whichever shell pair
        // found it, so the fast path and the reference round alike.
        const std::uint32_t first = canonical(p, pa, pb).first;
        const bool a_first = same_part ? std::tie(e.u, e.v) < std::tie(f.u, f.v) : first == pa;
        const Edge& e1 = a_first ? e : f;
        const Edge& e2 = a_first ? f : e;
        const detail::SegmentClosest c = detail::closest_segment_segment(p.node(e1.u), p.node(e1.v), p.node(e2.u), p.node(e2.v));
        if (!(c.distance < bound)) continue;
        const double depth = (ia[i].thickness + ib[j].thickness) / 2 - c.distance;
        if (!(depth > min_depth)) continue;
        if (ring_blocked(e, b) || ring_blocked(f, a)) continue;
        if (edge_pair_explained(p, e1.u, e1.v, e2.u, e2.v)) continue;  // owners: each pair comes once
        if (out.edges.size() >= p.o.max_records) {
          out.truncated = true;
          continue;
        }
        if (a_first)
          out.edges.push_back({{e.u, e.v, f.u, f.v}, a, b, pa, pb, depth, c.distance, c.p, c.q, false});
        else
          out.edges.push_back({{f.u, f.v, e.u, e.v}, b, a, pb, pa, depth, c.distance, c.p, c.q, false});
      }
  }

  // Perforations: edges of each shell through the other.
  const auto edges_through = [&](const Edge* edges, int count, std::uint32_t edge_shell, std::uint32_t shell) {
    for (int i = 0; i < count; ++i) {
      const Edge& e = edges[i];
      if (shell_uses(m, shell, e.u) || shell_uses(m, shell, e.v)) continue;
      const Vec3 x = p.node(e.u), y = p.node(e.v);
      const Vec3 c0 = p.corner(shell, 0), c1 = p.corner(shell, 1), c2 = p.corner(shell, 2);
      std::optional<Vec3> hit;
      if (m.shells.is_triangle(shell)) {
        hit = detail::segment_crosses_triangle(x, y, c0, c1, c2);
      } else {
        const Vec3 c3 = p.corner(shell, 3);
        hit = detail::segment_crosses_triangle(x, y, c0, c1, c3);
        if (!hit) hit = detail::segment_crosses_triangle(x, y, c2, c3, c1);
      }
      if (hit && !ring_blocked(e, shell) && out.perforations.size() >= p.o.max_records) out.truncated = true;
      else if (hit && !ring_blocked(e, shell))
        out.perforations.push_back({{e.u, e.v, shell}, edge_shell, m.shells.part[edge_shell], m.shells.part[shell], *hit});
    }
  };
  edges_through(ea, na, a, b);
  edges_through(eb, nb, b, a);
}

std::vector<std::string> thickness_warnings(const Prepared& p);

// Sorts and reduces the hits of all threads into the report.
PenetrationReport reduce(const Prepared& p, std::vector<Hits>& parts) {
  const Model& m = p.m;
  PenetrationReport r;
  std::vector<NodeHit> nodes;
  std::vector<EdgeHit> edges;
  std::vector<PerforationHit> perfs;
  for (Hits& h : parts) {
    for (const auto& kv : h.nodes) nodes.push_back(kv.second);
    r.truncated = r.truncated || h.truncated;
    edges.insert(edges.end(), h.edges.begin(), h.edges.end());
    perfs.insert(perfs.end(), h.perforations.begin(), h.perforations.end());
    r.candidate_pairs += h.pairs;
  }
  tbb::parallel_sort(nodes.begin(), nodes.end(), [](const NodeHit& x, const NodeHit& y) {
    return std::tie(x.node, x.shell_part, y.depth, x.shell) < std::tie(y.node, y.shell_part, x.depth, y.shell);
  });
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (i > 0 && nodes[i].node == nodes[i - 1].node && nodes[i].shell_part == nodes[i - 1].shell_part) continue;
    const NodeHit& h = nodes[i];
    NodePenetration np;
    np.node = NodeIndex(h.node);
    np.shell = ShellIndex(h.shell);
    np.node_part = PartIndex(p.node_part[h.node]);
    np.shell_part = PartIndex(h.shell_part);
    np.depth = h.depth;
    np.distance = h.distance;
    np.closest = h.closest;
    const Vec3 x = p.node(h.node);
    const double thr = h.depth + h.distance;
    if (h.distance > 1e-12 * thr) {
      np.push = (x - h.closest) * (1.0 / h.distance);
    } else {
      Vec3 n = raw_normal(m, h.shell), own;
      for (const std::uint32_t s : p.node_shells.row(h.node)) own += raw_normal(m, s);
      np.push = dot(n, own) < 0 ? n * -1.0 : n;
    }
    r.nodes.push_back(np);
  }

  tbb::parallel_sort(edges.begin(), edges.end(), [](const EdgeHit& x, const EdgeHit& y) {
    return std::tie(x.key, x.shell, x.other_shell) < std::tie(y.key, y.shell, y.other_shell);
  });
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    bool explained = false;
    for (; j < edges.size() && edges[j].key == edges[i].key; ++j) explained = explained || edges[j].explained;
    const EdgeHit& h = edges[i];  // the lowest shells; depth and distance are the edges' own
    if (!explained) {
      EdgeContact c;
      c.edge = {NodeIndex(h.key[0]), NodeIndex(h.key[1])};
      c.other_edge = {NodeIndex(h.key[2]), NodeIndex(h.key[3])};
      c.shell = ShellIndex(h.shell);
      c.other_shell = ShellIndex(h.other_shell);
      c.part = PartIndex(h.part);
      c.other_part = PartIndex(h.other_part);
      c.depth = h.depth;
      c.distance = h.distance;
      c.point = h.point;
      c.other_point = h.other_point;
      r.edges.push_back(c);
    }
    i = j;
  }

  tbb::parallel_sort(perfs.begin(), perfs.end(), [](const PerforationHit& x, const PerforationHit& y) {
    return std::tie(x.key, x.edge_shell) < std::tie(y.key, y.edge_shell);
  });
  r.node_perforated.assign(m.nodes.size(), 0);
  r.shell_perforated.assign(m.shells.size(), 0);
  for (std::size_t i = 0; i < perfs.size(); ++i) {
    if (i > 0 && perfs[i].key == perfs[i - 1].key) continue;
    const PerforationHit& h = perfs[i];
    Perforation f;
    f.edge = {NodeIndex(h.key[0]), NodeIndex(h.key[1])};
    f.edge_shell = ShellIndex(h.edge_shell);
    f.shell = ShellIndex(h.key[2]);
    f.edge_part = PartIndex(h.edge_part);
    f.shell_part = PartIndex(h.shell_part);
    f.point = h.point;
    r.perforations.push_back(f);
    r.node_perforated[h.key[0]] = r.node_perforated[h.key[1]] = 1;
    for (int k = 0; k < 4; ++k) r.node_perforated[m.shells.nodes[h.key[2]][static_cast<std::size_t>(k)]] = 1;
    r.shell_perforated[h.key[2]] = r.shell_perforated[h.edge_shell] = 1;
  }

  // Fields and per pair summaries.
  r.node_depth.assign(m.nodes.size(), 0.0f);
  std::vector<PartPairSummary> pairs;
  const auto summary = [&](std::uint32_t a, std::uint32_t b) -> PartPairSummary& {
    for (PartPairSummary& s : pairs)
      if (s.part.value == a && s.other_part.value == b) return s;
    PartPairSummary s;
    s.part = PartIndex(a);
    s.other_part = PartIndex(b);
    pairs.push_back(s);
    return pairs.back();
  };
  const auto deeper = [&](PartPairSummary& s, double depth, std::uint32_t node, std::uint32_t shell) {
    if (depth > s.max_depth || (depth == s.max_depth && std::tie(node, shell) < std::tie(s.max_node.value, s.max_shell.value))) {
      s.max_depth = depth;
      s.max_node = NodeIndex(node);
      s.max_shell = ShellIndex(shell);
    }
  };
  for (const NodePenetration& n : r.nodes) {
    PartPairSummary& s = summary(n.node_part.value, n.shell_part.value);
    ++s.penetrating_nodes;
    deeper(s, n.depth, n.node.value, n.shell.value);
    float& f = r.node_depth[n.node.value];
    f = std::max(f, static_cast<float>(n.depth));
  }
  for (const EdgeContact& e : r.edges) {
    PartPairSummary& s = summary(e.part.value, e.other_part.value);
    ++s.edge_contacts;
    deeper(s, e.depth, e.edge[0].value, e.other_shell.value);
    for (const NodeIndex n : {e.edge[0], e.edge[1], e.other_edge[0], e.other_edge[1]}) {
      float& f = r.node_depth[n.value];
      f = std::max(f, static_cast<float>(e.depth));
    }
  }
  for (const Perforation& f : r.perforations) {
    const auto [a, b] = canonical(p, f.edge_part.value, f.shell_part.value);
    ++summary(a, b).perforations;
  }
  for (PartPairSummary& s : pairs)
    if (s.max_node.valid()) {
      s.max_node_label = m.nodes.label[s.max_node.value];
      s.max_shell_label = m.shells.label[s.max_shell.value];
    }
  std::sort(pairs.begin(), pairs.end(), [](const PartPairSummary& x, const PartPairSummary& y) {
    return std::tie(x.part, x.other_part) < std::tie(y.part, y.other_part);
  });
  r.pairs = std::move(pairs);
  r.parts_without_thickness = p.t.parts_without_thickness;
  for (std::size_t n = 0; n < m.nodes.size(); ++n) r.checked_nodes += p.node_part[n] != kNoIndex;
  return r;
}

}  // namespace

Thicknesses shell_thicknesses(const Model& m) {
  Thicknesses t;
  const std::size_t ns = m.shells.size();
  t.shell.assign(ns, kNaN);
  t.node.assign(m.nodes.size(), kNaN);
  std::vector<std::uint8_t> unknown(m.parts.size(), 0);
  const bool overrides = m.shells.thickness.size() == ns;
  for (std::size_t s = 0; s < ns; ++s) {
    if (!live(m, s)) continue;
    const std::uint32_t part = m.shells.part[s];
    const double pt = part < m.parts.size() ? m.parts[part].thickness : kNaN;
    double sum = 0;
    bool known = true;
    const int c = corner_count(m, s);
    std::array<double, 4> corner{};
    for (int k = 0; k < c; ++k) {
      const double e = overrides ? m.shells.thickness[s][static_cast<std::size_t>(k)] : kNaN;
      const double v = std::isfinite(e) && e > 0 ? e : pt;
      known = known && std::isfinite(v) && v > 0;
      corner[static_cast<std::size_t>(k)] = v;
      sum += v;
    }
    if (!known) {
      if (part < unknown.size()) unknown[part] = 1;
      continue;
    }
    t.shell[s] = sum / c;
    for (int k = 0; k < c; ++k) {
      double& tn = t.node[m.shells.nodes[s][static_cast<std::size_t>(k)]];
      tn = std::isfinite(tn) ? std::max(tn, corner[static_cast<std::size_t>(k)]) : corner[static_cast<std::size_t>(k)];
    }
  }
  // A part without thickness is skipped whole: its shells lose the thickness they may have.
  bool any = false;
  for (std::size_t i = 0; i < unknown.size(); ++i)
    if (unknown[i]) {
      t.parts_without_thickness.push_back(PartIndex(static_cast<std::uint32_t>(i)));
      any = true;
    }
  if (any) {
    for (std::size_t s = 0; s < ns; ++s)
      if (m.shells.part[s] < unknown.size() && unknown[m.shells.part[s]]) t.shell[s] = kNaN;
    // Node thickness again, from the remaining shells only.
    std::fill(t.node.begin(), t.node.end(), kNaN);
    for (std::size_t s = 0; s < ns; ++s) {
      if (!std::isfinite(t.shell[s])) continue;
      const double pt = m.parts[m.shells.part[s]].thickness;
      for (int k = 0; k < corner_count(m, s); ++k) {
        const double e = overrides ? m.shells.thickness[s][static_cast<std::size_t>(k)] : kNaN;
        const double v = std::isfinite(e) && e > 0 ? e : pt;
        double& tn = t.node[m.shells.nodes[s][static_cast<std::size_t>(k)]];
        tn = std::isfinite(tn) ? std::max(tn, v) : v;
      }
    }
  }
  return t;
}

Result<PenetrationReport> check_penetrations_reference(const Model& model, const PenetrationOptions& options) {
  if (Status st = validate(model, options); !st) return st.take_error();
  const auto t0 = Clock::now();
  Prepared p(model, options);
  prepare(p);
  std::vector<std::uint32_t> checked_shells, target_shells;
  double reach = 0;
  for (std::size_t s = 0; s < model.shells.size(); ++s) {
    if (!p.usable(s)) continue;
    const std::uint32_t part = model.shells.part[s];
    if (p.checked[part]) checked_shells.push_back(static_cast<std::uint32_t>(s));
    if (p.target[part]) target_shells.push_back(static_cast<std::uint32_t>(s));
    reach = std::max(reach, p.shell_reach[s]);
  }
  // Bounding spheres (centre, radius) of the offset shells; nodes may sit off them by their
  // own shift, so the sphere holds those too.
  std::vector<Vec3> centre(model.shells.size());
  std::vector<double> radius(model.shells.size(), 0.0);
  for (const auto* list : {&checked_shells, &target_shells})
    for (const std::uint32_t s : *list) {
      Vec3 c;
      const int n = corner_count(model, s);
      for (int k = 0; k < n; ++k) c += p.corner(s, k);
      c = c * (1.0 / n);
      double r = 0;
      for (int k = 0; k < n; ++k) {
        r = std::max(r, norm(p.corner(s, k) - c));
        r = std::max(r, norm(p.node(model.shells.nodes[s][static_cast<std::size_t>(k)]) - c));
      }
      centre[s] = c;
      radius[s] = r;
    }
  tbb::enumerable_thread_specific<Hits> hits;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, checked_shells.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
    Hits& h = hits.local();
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::uint32_t a = checked_shells[i];
      for (const std::uint32_t b : target_shells) {
        if (a == b) continue;
        if (norm(centre[a] - centre[b]) > radius[a] + radius[b] + reach) continue;
        test_pair(p, a, b, h);
      }
    }
  });
  std::vector<Hits> all(hits.begin(), hits.end());
  PenetrationReport r = reduce(p, all);
  r.warnings = thickness_warnings(p);
  r.check_seconds = seconds_since(t0);
  return r;
}

namespace {

// One Embree scene per part over its usable shells, as user geometry whose boxes are the
// shell's (offset) corners and its nodes' shifted positions grown by shell_reach / 2: two
// shells can hold a hit only when their boxes meet, since every threshold is at most the sum
// of the two half reaches. Float boxes relative to the model's centre, rounded outwards.
struct PartScenes {
  RTCDevice device = nullptr;
  std::vector<RTCScene> scene;                        // per part; nullptr = not in the check
  std::vector<std::vector<std::uint32_t>> shells;     // per part: its shells, by primID
  std::vector<std::vector<RTCBounds>> boxes;          // per part: by primID
  std::vector<std::array<double, 6>> part_box;        // per part: lo, hi (double)

  PartScenes() = default;
  PartScenes(const PartScenes&) = delete;
  PartScenes& operator=(const PartScenes&) = delete;
  ~PartScenes() {
    for (RTCScene s : scene)
      if (s) rtcReleaseScene(s);
    if (device) rtcReleaseDevice(device);
  }
};

void box_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* boxes = static_cast<const std::vector<RTCBounds>*>(args->geometryUserPtr);
  *args->bounds_o = (*boxes)[args->primID];
}

float down(double v) { return std::nextafter(static_cast<float>(v), -std::numeric_limits<float>::infinity()); }
float up(double v) { return std::nextafter(static_cast<float>(v), std::numeric_limits<float>::infinity()); }

Status build_scenes(const Prepared& p, PartScenes& ps) {
  const Model& m = p.m;
  const std::size_t np = m.parts.size();
  ps.scene.assign(np, nullptr);
  ps.shells.assign(np, {});
  ps.boxes.assign(np, {});
  ps.part_box.assign(np, {1e300, 1e300, 1e300, -1e300, -1e300, -1e300});
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (!p.usable(s)) continue;
    const std::uint32_t part = m.shells.part[s];
    if (!(p.checked[part] || p.target[part])) continue;
    // Boxes hold the finite points only (a test with a non-finite point finds nothing, as
    // in the reference, since every comparison with NaN fails); a shell with none stays out.
    bool any_finite = false;
    for (int k = 0; k < corner_count(m, s); ++k) {
      const Vec3 c = p.corner(s, k), n = p.node(m.shells.nodes[s][static_cast<std::size_t>(k)]);
      any_finite = any_finite || std::isfinite(c.x + c.y + c.z) || std::isfinite(n.x + n.y + n.z);
    }
    if (any_finite) ps.shells[part].push_back(static_cast<std::uint32_t>(s));
  }
  // Float boxes are relative to the centre of the finite node positions.
  Vec3 all_lo{1e300, 1e300, 1e300}, all_hi{-1e300, -1e300, -1e300};
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    const Vec3 x = node_position(m, static_cast<std::uint32_t>(n));
    if (!std::isfinite(x.x + x.y + x.z)) continue;
    all_lo = {std::min(all_lo.x, x.x), std::min(all_lo.y, x.y), std::min(all_lo.z, x.z)};
    all_hi = {std::max(all_hi.x, x.x), std::max(all_hi.y, x.y), std::max(all_hi.z, x.z)};
  }
  const Vec3 centre = all_lo.x <= all_hi.x ? (all_lo + all_hi) * 0.5 : Vec3{};
  ps.device = rtcNewDevice(nullptr);
  if (!ps.device) return make_error(ErrorCode::kInternal, "Embree device could not be created", {}, 0, 0, "penetration");
  std::vector<std::uint8_t> failed(np, 0);
  tbb::parallel_for(std::size_t{0}, np, [&](std::size_t part) {
    const std::vector<std::uint32_t>& list = ps.shells[part];
    if (list.empty()) return;
    std::vector<RTCBounds>& boxes = ps.boxes[part];
    boxes.resize(list.size());
    std::array<double, 6> pb{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const std::uint32_t s = list[i];
        Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
        const auto grow = [&](const Vec3& x) {
          if (!std::isfinite(x.x + x.y + x.z)) return;
          lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
          hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
        };
        for (int k = 0; k < corner_count(m, s); ++k) {
          grow(p.corner(s, k));
          grow(p.node(m.shells.nodes[s][static_cast<std::size_t>(k)]));
        }
        const double h = p.shell_reach[s] / 2;
        const Vec3 a = lo - centre - Vec3{h, h, h}, b = hi - centre + Vec3{h, h, h};
        boxes[i] = {down(a.x), down(a.y), down(a.z), 0.0f, up(b.x), up(b.y), up(b.z), 0.0f};
      }
    });
    for (const RTCBounds& b : boxes) {
      pb = {std::min<double>(pb[0], b.lower_x), std::min<double>(pb[1], b.lower_y), std::min<double>(pb[2], b.lower_z),
            std::max<double>(pb[3], b.upper_x), std::max<double>(pb[4], b.upper_y), std::max<double>(pb[5], b.upper_z)};
    }
    ps.part_box[part] = pb;
    RTCScene scene = rtcNewScene(ps.device);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
    RTCGeometry g = rtcNewGeometry(ps.device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(list.size()));
    rtcSetGeometryUserData(g, &boxes);
    rtcSetGeometryBoundsFunction(g, box_bounds, nullptr);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    ps.scene[part] = scene;
  });
  if (rtcGetDeviceError(ps.device) != RTC_ERROR_NONE)
    return make_error(ErrorCode::kInternal, "Embree failed to build the penetration scenes", {}, 0, 0, "penetration");
  return ok_status();
}

// One shell's box against a part's scene: an Embree point query with the sphere round the
// box, so each query can be cut short when the work budget is spent (rtcCollide cannot).
struct BoxQuery {
  const Prepared* p;
  const std::vector<std::uint32_t>* shells;  // of the queried part, by primID
  const std::vector<RTCBounds>* boxes;
  RTCBounds box;
  std::uint32_t shell;
  bool same_part;
  Hits* hits;
  std::size_t tested = 0;
  std::size_t budget;
  std::atomic<bool>* over;
};

bool on_box_query(RTCPointQueryFunctionArguments* args) {
  auto* c = static_cast<BoxQuery*>(args->userPtr);
  if (c->over->load(std::memory_order_relaxed)) {
    args->query->radius = 0;  // nothing more will be tested: shrink the search to a point
    return true;
  }
  const RTCBounds& x = c->box;
  const RTCBounds& y = (*c->boxes)[args->primID];
  if (x.lower_x > y.upper_x || y.lower_x > x.upper_x || x.lower_y > y.upper_y || y.lower_y > x.upper_y ||
      x.lower_z > y.upper_z || y.lower_z > x.upper_z)
    return false;
  const std::uint32_t b = (*c->shells)[args->primID];
  if (b == c->shell || (c->same_part && b < c->shell)) return false;  // each unordered pair once
  test_pair(*c->p, c->shell, b, *c->hits);
  if (++c->tested > c->budget) c->over->store(true, std::memory_order_relaxed);
  return false;
}

// Median edge length of each part (edges 0-1 and 1-2 of its usable shells: enough to judge
// the element size) against its largest thickness: a thickness many elements wide is almost
// always a wrong thickness or length unit, and makes the check test many pairs per shell.
std::vector<std::string> thickness_warnings(const Prepared& p) {
  const Model& m = p.m;
  const std::size_t np = m.parts.size();
  std::vector<std::vector<double>> lengths(np);
  std::vector<double> thickest(np, 0.0);
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    if (!p.usable(s)) continue;
    const std::uint32_t part = m.shells.part[s];
    if (!(p.checked[part] || p.target[part])) continue;
    const auto& q = m.shells.nodes[s];
    for (int k = 0; k < 2; ++k) {
      const double l = norm(node_position(m, q[static_cast<std::size_t>(k + 1)]) - node_position(m, q[static_cast<std::size_t>(k)]));
      if (std::isfinite(l) && l > 0) lengths[part].push_back(l);
    }
    thickest[part] = std::max(thickest[part], p.t.shell[s]);
  }
  std::vector<std::string> out;
  for (std::size_t part = 0; part < np; ++part) {
    std::vector<double>& l = lengths[part];
    if (l.empty()) continue;
    std::nth_element(l.begin(), l.begin() + static_cast<std::ptrdiff_t>(l.size() / 2), l.end());
    const double median = l[l.size() / 2];
    if (!(thickest[part] > 10 * median)) continue;
    char text[256];
    std::snprintf(text, sizeof text,
                  "part %lld '%s': thickness %g is larger than 10x its median edge length %g; the thickness or the "
                  "length unit is probably wrong",
                  static_cast<long long>(m.parts[part].label), m.parts[part].title.c_str(), thickest[part], median);
    out.emplace_back(text);
  }
  return out;
}

}  // namespace

Result<PenetrationReport> check_penetrations(const Model& model, const PenetrationOptions& options) {
  if (Status st = validate(model, options); !st) return st.take_error();
  const auto t0 = Clock::now();
  Prepared p(model, options);
  prepare(p);
  PartScenes ps;
  if (Status st = build_scenes(p, ps); !st) return st.take_error();
  const double build_seconds = seconds_since(t0);
  const auto t1 = Clock::now();

  // Part pairs that can hold a hit: one checked against the other, boxes meeting.
  const std::size_t np = model.parts.size();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 0; i < np; ++i) {
    if (!ps.scene[i]) continue;
    for (std::uint32_t j = i; j < np; ++j) {
      if (!ps.scene[j] || !(p.allowed(i, j) || p.allowed(j, i))) continue;
      const auto& a = ps.part_box[i];
      const auto& b = ps.part_box[j];
      if (a[0] > b[3] || b[0] > a[3] || a[1] > b[4] || b[1] > a[4] || a[2] > b[5] || b[2] > a[5]) continue;
      pairs.emplace_back(i, j);
    }
  }
  std::size_t usable = 0;
  for (const auto& list : ps.shells) usable += list.size();
  const std::size_t budget =
      options.max_candidate_pairs ? options.max_candidate_pairs : 200 * usable + 1'000'000;
  std::vector<std::string> warnings = thickness_warnings(p);
  std::atomic<bool> over{false};
  std::atomic<std::size_t> tested{0};
  tbb::enumerable_thread_specific<Hits> hits;
  tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t k) {
    // Not a structured binding: clang 14 cannot capture one in the lambda below.
    const std::size_t i = pairs[k].first, j = pairs[k].second;
    const std::vector<std::uint32_t>& from = ps.shells[i];
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, from.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
      Hits& h = hits.local();
      for (std::size_t a = r.begin(); a != r.end() && !over.load(std::memory_order_relaxed); ++a) {
        const RTCBounds& box = ps.boxes[i][a];
        BoxQuery c{&p, &ps.shells[j], &ps.boxes[j], box, from[a], i == j, &h, 0, budget, &over};
        const double cx = (double{box.lower_x} + box.upper_x) / 2, cy = (double{box.lower_y} + box.upper_y) / 2,
                     cz = (double{box.lower_z} + box.upper_z) / 2;
        const double dx = double{box.upper_x} - box.lower_x, dy = double{box.upper_y} - box.lower_y,
                     dz = double{box.upper_z} - box.lower_z;
        RTCPointQuery q;
        q.x = static_cast<float>(cx);
        q.y = static_cast<float>(cy);
        q.z = static_cast<float>(cz);
        q.time = 0;
        // The sphere holds the whole box, rounded up for the float centre.
        q.radius = up(std::sqrt(dx * dx + dy * dy + dz * dz) * 0.5 * (1 + 1e-6) +
                      1e-6 * (std::abs(cx) + std::abs(cy) + std::abs(cz)) + 1e-30);
        RTCPointQueryContext ctx;
        rtcInitPointQueryContext(&ctx);
        rtcPointQuery(ps.scene[j], &q, &ctx, on_box_query, &c);
        if (tested.fetch_add(c.tested, std::memory_order_relaxed) + c.tested > budget)
          over.store(true, std::memory_order_relaxed);
      }
    });
  });
  if (over.load()) {
    std::string cause = warnings.empty() ? "the thicknesses are large against the element sizes" : warnings.front();
    return make_error(ErrorCode::kInvalidArgument,
                      "check stopped after " + std::to_string(budget) +
                          " candidate shell pairs (the work budget, " +
                          (options.max_candidate_pairs ? std::string("max_candidate_pairs") : std::string("200 per shell")) +
                          "): " + cause,
                      {}, 0, 0, "penetration");
  }
  std::vector<Hits> all(hits.begin(), hits.end());
  PenetrationReport r = reduce(p, all);
  r.warnings = std::move(warnings);
  r.build_seconds = build_seconds;
  r.check_seconds = seconds_since(t1);
  return r;
}

}  // namespace mw::contact
