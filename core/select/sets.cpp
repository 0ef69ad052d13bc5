// Selection sets: conversions, set operations and element rings (rules in sets.h).
#include "core/select/sets.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cassert>

namespace mw::select {

namespace {

// Below this many items a loop stays serial: TBB's start-up costs more than the work.
constexpr std::size_t kParallelMin = 1 << 14;
constexpr std::size_t kGrain = 1 << 12;

bool deleted(const Model& m, std::size_t s) { return (m.shells.flags[s] & kShellDeleted) != 0; }

// Calls f(node) for each node of shell s (corners, then mid-side nodes), skipping indices out
// of range (and shells out of range: a topology built from another model).
template <class F>
void for_each_shell_node(const Model& m, std::size_t s, std::size_t node_count, F&& f) {
  if (s >= m.shells.size()) return;
  for (std::uint32_t v : m.shells.nodes[s])
    if (v < node_count) f(v);
  if (s < m.shells.midside.size())
    for (std::uint32_t v : m.shells.midside[s])
      if (v < node_count) f(v);  // kNoIndex is out of range too
}

// A byte that several threads may set to 1 (a relaxed atomic store is a plain move on x86 and no data race).
void mark(std::uint8_t& b) { std::atomic_ref<std::uint8_t>(b).store(1, std::memory_order_relaxed); }
// Sets the byte and says whether this call was the one that set it.
bool claim(std::uint8_t& b) {
  std::atomic_ref<std::uint8_t> a(b);
  return a.load(std::memory_order_relaxed) == 0 && a.exchange(1, std::memory_order_relaxed) == 0;
}

template <class F>
void for_range(std::size_t n, F&& f) {
  if (n < kParallelMin) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
  });
}

// Runs body(item, push) for each item of `items` (in parallel when there are many) and returns
// everything pushed, in no particular order.
template <class F>
std::vector<std::uint32_t> gather(const std::vector<std::uint32_t>& items, F&& body) {
  std::vector<std::uint32_t> out;
  if (items.size() < kParallelMin) {
    auto push = [&](std::uint32_t v) { out.push_back(v); };
    for (std::uint32_t it : items) body(it, push);
    return out;
  }
  tbb::enumerable_thread_specific<std::vector<std::uint32_t>> local;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items.size(), kGrain / 4),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      std::vector<std::uint32_t>& mine = local.local();
                      auto push = [&](std::uint32_t v) { mine.push_back(v); };
                      for (std::size_t i = r.begin(); i != r.end(); ++i) body(items[i], push);
                    });
  std::size_t total = 0;
  for (const auto& v : local) total += v.size();
  out.reserve(total);
  for (const auto& v : local) out.insert(out.end(), v.begin(), v.end());
  return out;
}

std::vector<std::uint32_t> members(std::span<const std::uint8_t> bytes) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < bytes.size(); ++i)
    if (bytes[i]) out.push_back(static_cast<std::uint32_t>(i));
  return out;
}

template <class M>
std::size_t common(const M& a, const M& b) {
  assert(a.size() == b.size());
  return std::min(a.size(), b.size());
}

std::span<const std::uint32_t> shells_at(const Topology& topo, std::uint32_t v) {
  if (v >= topo.node_shells.rows()) return {};
  return topo.node_shells.row(v);
}

// Calls f(t) for every shell t sharing a corner node with shell s (s itself included, and a
// shell once per corner it shares); any_ stops at the first call that returns true and says
// whether one did. Corners suffice for shell rings: mid-side nodes are shared only along shared edges.
template <class F>
bool any_corner_neighbour(const Model& m, const Topology& topo, std::uint32_t s, std::size_t node_count, F&& f) {
  for (std::uint32_t v : m.shells.nodes[s]) {
    if (v >= node_count) continue;
    for (std::uint32_t t : shells_at(topo, v))
      if (f(t)) return true;
  }
  return false;
}
template <class F>
void for_each_corner_neighbour(const Model& m, const Topology& topo, std::uint32_t s, std::size_t node_count, F&& f) {
  any_corner_neighbour(m, topo, s, node_count, [&](std::uint32_t t) {
    f(t);
    return false;
  });
}

// The node and shell versions of the mask functions below are the same code over IndexMask.
template <class Index>
std::size_t count_members(const IndexMask<Index>& m) {
  return static_cast<std::size_t>(std::count_if(m.bytes.begin(), m.bytes.end(), [](std::uint8_t b) { return b != 0; }));
}

template <class Index>
std::vector<Index> list_members(const IndexMask<Index>& m) {
  std::vector<Index> out;
  out.reserve(count_members(m));
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m.bytes[i]) out.emplace_back(static_cast<std::uint32_t>(i));
  return out;
}

template <class Index>
IndexMask<Index> mask_of(std::span<const Index> list, std::size_t size) {
  IndexMask<Index> m(size);
  for (Index i : list) m.set(i);
  return m;
}

template <class Index>
void add_mask(IndexMask<Index>& a, const IndexMask<Index>& b) {
  for (std::size_t i = 0, n = common(a, b); i < n; ++i) a.bytes[i] = (a.bytes[i] | b.bytes[i]) ? 1 : 0;
}
template <class Index>
void subtract_mask(IndexMask<Index>& a, const IndexMask<Index>& b) {
  for (std::size_t i = 0, n = common(a, b); i < n; ++i) a.bytes[i] = (a.bytes[i] && !b.bytes[i]) ? 1 : 0;
}
template <class Index>
void intersect_mask(IndexMask<Index>& a, const IndexMask<Index>& b) {
  const std::size_t n = common(a, b);
  for (std::size_t i = 0; i < n; ++i) a.bytes[i] = (a.bytes[i] && b.bytes[i]) ? 1 : 0;
  std::fill(a.bytes.begin() + static_cast<std::ptrdiff_t>(n), a.bytes.end(), std::uint8_t{0});
}

// Drops deleted shells (and entries past the shell count) from a shell set.
void drop_deleted(const Model& model, ShellMask& set) {
  const std::size_t n = std::min(set.size(), model.shells.size());
  for (std::size_t s = 0; s < n; ++s)
    if (deleted(model, s)) set.bytes[s] = 0;
  for (std::size_t s = n; s < set.size(); ++s) set.bytes[s] = 0;
}

}  // namespace

std::size_t count(const NodeMask& m) { return count_members(m); }
std::size_t count(const ShellMask& m) { return count_members(m); }

std::vector<NodeIndex> to_list(const NodeMask& m) { return list_members(m); }
std::vector<ShellIndex> to_list(const ShellMask& m) { return list_members(m); }

NodeMask node_mask_of(std::span<const NodeIndex> list, std::size_t size) { return mask_of(list, size); }
ShellMask shell_mask_of(std::span<const ShellIndex> list, std::size_t size) { return mask_of(list, size); }

NodeMask used_node_mask(const Model& model) {
  NodeMask out(model.nodes.size());
  used_node_mask_into(model, out.bytes);
  return out;
}

void used_node_mask_into(const Model& model, std::span<std::uint8_t> out) {
  assert(out.size() == model.nodes.size());
  const std::size_t n = std::min(out.size(), model.nodes.size());
  std::fill(out.begin(), out.end(), std::uint8_t{0});
  for_range(model.shells.size(), [&](std::size_t s) {
    if (!deleted(model, s)) for_each_shell_node(model, s, n, [&](std::uint32_t v) { mark(out[v]); });
  });
}

ShellMask live_shell_mask(const Model& model) {
  ShellMask out(model.shells.size());
  for (std::size_t s = 0; s < model.shells.size(); ++s) out.bytes[s] = deleted(model, s) ? 0 : 1;
  return out;
}

NodeMask nodes_of_shells(const Model& model, const ShellMask& shells) {
  assert(shells.size() == model.shells.size());
  const std::size_t n = model.nodes.size();
  NodeMask out(n);
  for_range(std::min(shells.size(), model.shells.size()), [&](std::size_t s) {
    if (shells.bytes[s] && !deleted(model, s))
      for_each_shell_node(model, s, n, [&](std::uint32_t v) { mark(out.bytes[v]); });
  });
  return out;
}

ShellMask shells_of_nodes(const Model& model, const NodeMask& nodes, ShellRule rule) {
  assert(nodes.size() == model.nodes.size());
  const std::size_t n = std::min(nodes.size(), model.nodes.size());
  ShellMask out(model.shells.size());
  for_range(model.shells.size(), [&](std::size_t s) {
    if (deleted(model, s)) return;
    bool any = false, all = true;
    auto test = [&](std::uint32_t v) {
      const bool in = v < n && nodes.bytes[v];
      any |= in, all &= in;
    };
    for (std::uint32_t v : model.shells.nodes[s]) test(v);
    if (s < model.shells.midside.size())
      for (std::uint32_t v : model.shells.midside[s])
        if (v != kNoIndex) test(v);
    out.bytes[s] = (rule == ShellRule::kAllNodes ? all : any) ? 1 : 0;
  });
  return out;
}

void add(NodeMask& a, const NodeMask& b) { add_mask(a, b); }
void subtract(NodeMask& a, const NodeMask& b) { subtract_mask(a, b); }
void intersect(NodeMask& a, const NodeMask& b) { intersect_mask(a, b); }
void add(ShellMask& a, const ShellMask& b) { add_mask(a, b); }
void subtract(ShellMask& a, const ShellMask& b) { subtract_mask(a, b); }
void intersect(ShellMask& a, const ShellMask& b) { intersect_mask(a, b); }

void invert(const Model& model, NodeMask& a, InvertScope scope) {
  assert(a.size() == model.nodes.size());
  if (scope == InvertScope::kAll) {
    for (std::uint8_t& b : a.bytes) b = b ? 0 : 1;
    return;
  }
  const NodeMask used = used_node_mask(model);
  const std::size_t n = std::min(a.size(), used.size());
  for (std::size_t i = 0; i < n; ++i) a.bytes[i] = (used.bytes[i] && !a.bytes[i]) ? 1 : 0;
  std::fill(a.bytes.begin() + static_cast<std::ptrdiff_t>(n), a.bytes.end(), std::uint8_t{0});
}

void invert(const Model& model, ShellMask& a) {
  assert(a.size() == model.shells.size());
  for (std::size_t s = 0; s < a.size(); ++s) a.bytes[s] = a.bytes[s] ? 0 : 1;
  drop_deleted(model, a);
}

// ---- rings ----

void grow(const Model& model, const Topology& topo, NodeMask& set, int rings) {
  assert(set.size() == model.nodes.size());
  if (rings <= 0) return;
  const std::size_t n = std::min(set.size(), model.nodes.size());
  std::uint8_t* in = set.bytes.data();
  std::vector<std::uint32_t> frontier = members({in, n});
  // Mid-side nodes have no node_shells row: the shells they belong to join the first ring by a
  // scan. Later rings need none: a shell sharing a mid-side node shares that edge's corners.
  std::vector<std::uint32_t> midside_shells;
  if (!model.shells.midside.empty()) {
    for (std::size_t s = 0; s < model.shells.midside.size() && s < model.shells.size(); ++s) {
      if (deleted(model, s)) continue;
      for (std::uint32_t v : model.shells.midside[s])
        if (v < n && in[v]) {
          midside_shells.push_back(static_cast<std::uint32_t>(s));
          break;
        }
    }
  }
  for (int ring = 0; ring < rings && !(frontier.empty() && midside_shells.empty()); ++ring) {
    auto add_shell = [&](std::uint32_t s, auto& push) {
      for_each_shell_node(model, s, n, [&](std::uint32_t u) {
        if (claim(in[u])) push(u);
      });
    };
    std::vector<std::uint32_t> next = gather(frontier, [&](std::uint32_t v, auto& push) {
      for (std::uint32_t s : shells_at(topo, v)) add_shell(s, push);
    });
    if (ring == 0) {
      auto push = [&](std::uint32_t u) { next.push_back(u); };
      for (std::uint32_t s : midside_shells) add_shell(s, push);
      midside_shells.clear();
    }
    frontier = std::move(next);
  }
}

void shrink(const Model& model, const Topology& topo, NodeMask& set, int rings) {
  assert(set.size() == model.nodes.size());
  if (rings <= 0) return;
  const std::size_t n = std::min(set.size(), model.nodes.size());
  std::uint8_t* in = set.bytes.data();
  const bool has_midside = !model.shells.midside.empty();
  std::vector<std::uint32_t> candidates = members({in, n});
  std::vector<std::uint8_t> queued;  // candidate list dedup for rings after the first
  for (int ring = 0; ring < rings && !candidates.empty(); ++ring) {
    auto outside = [&](std::uint32_t u) { return !in[u]; };
    // A candidate leaves when one of its shells has a node outside (judged on the set as it
    // was before this ring).
    std::vector<std::uint32_t> removed = gather(candidates, [&](std::uint32_t v, auto& push) {
      if (!in[v]) return;
      for (std::uint32_t s : shells_at(topo, v)) {
        bool out = false;
        for_each_shell_node(model, s, n, [&](std::uint32_t u) { out = out || outside(u); });
        if (out) {
          push(v);
          return;
        }
      }
    });
    if (has_midside) {
      // Mid-side nodes of shells with a node outside (every ring: they have no node_shells row).
      for (std::size_t s = 0; s < model.shells.midside.size() && s < model.shells.size(); ++s) {
        if (deleted(model, s)) continue;
        bool out = false, mid_in = false;
        for_each_shell_node(model, s, n, [&](std::uint32_t u) { out = out || outside(u); });
        for (std::uint32_t u : model.shells.midside[s]) mid_in = mid_in || (u < n && in[u]);
        if (out && mid_in)
          for (std::uint32_t u : model.shells.midside[s])
            if (u < n && in[u]) removed.push_back(u);
      }
    }
    for (std::uint32_t v : removed) in[v] = 0;
    if (ring + 1 == rings) break;
    if (has_midside) {
      // A removed mid-side node has no node_shells row to find its shell's corners by.
      candidates = members({in, n});
      continue;
    }
    // Next candidates: the members that share a shell with a node removed now.
    if (queued.empty()) queued.assign(n, 0);
    candidates = gather(removed, [&](std::uint32_t v, auto& push) {
      for (std::uint32_t s : shells_at(topo, v))
        for_each_shell_node(model, s, n, [&](std::uint32_t u) {
          if (in[u] && claim(queued[u])) push(u);
        });
    });
    for (std::uint32_t u : candidates) queued[u] = 0;
  }
}

void grow(const Model& model, const Topology& topo, ShellMask& set, int rings) {
  assert(set.size() == model.shells.size());
  drop_deleted(model, set);
  if (rings <= 0) return;
  const std::size_t n = model.nodes.size();
  const std::size_t count_shells = std::min(set.size(), model.shells.size());
  std::uint8_t* in = set.bytes.data();
  std::vector<std::uint32_t> frontier = members({in, count_shells});
  for (int ring = 0; ring < rings && !frontier.empty(); ++ring) {
    frontier = gather(frontier, [&](std::uint32_t s, auto& push) {
      for_each_corner_neighbour(model, topo, s, n, [&](std::uint32_t t) {
        if (t < count_shells && claim(in[t])) push(t);
      });
    });
  }
}

void shrink(const Model& model, const Topology& topo, ShellMask& set, int rings) {
  assert(set.size() == model.shells.size());
  drop_deleted(model, set);
  if (rings <= 0) return;
  const std::size_t n = model.nodes.size();
  const std::size_t count_shells = std::min(set.size(), model.shells.size());
  std::uint8_t* in = set.bytes.data();
  std::vector<std::uint32_t> candidates = members({in, count_shells});
  std::vector<std::uint8_t> queued;
  for (int ring = 0; ring < rings && !candidates.empty(); ++ring) {
    std::vector<std::uint32_t> removed = gather(candidates, [&](std::uint32_t s, auto& push) {
      if (in[s] && any_corner_neighbour(model, topo, s, n, [&](std::uint32_t t) { return t >= count_shells || !in[t]; }))
        push(s);
    });
    for (std::uint32_t s : removed) in[s] = 0;
    if (ring + 1 == rings) break;
    if (queued.empty()) queued.assign(count_shells, 0);
    candidates = gather(removed, [&](std::uint32_t s, auto& push) {
      for_each_corner_neighbour(model, topo, s, n, [&](std::uint32_t t) {
        if (t < count_shells && in[t] && claim(queued[t])) push(t);
      });
    });
    for (std::uint32_t t : candidates) queued[t] = 0;
  }
}

void grow_reference(const Model& model, NodeMask& set, int rings) {
  const std::size_t n = set.size();
  for (int ring = 0; ring < rings; ++ring) {
    NodeMask next = set;
    for (std::size_t s = 0; s < model.shells.size(); ++s) {
      if (deleted(model, s)) continue;
      bool touches = false;
      for_each_shell_node(model, s, n, [&](std::uint32_t v) { touches = touches || set.bytes[v]; });
      if (touches) for_each_shell_node(model, s, n, [&](std::uint32_t v) { next.bytes[v] = 1; });
    }
    set = std::move(next);
  }
}

void shrink_reference(const Model& model, NodeMask& set, int rings) {
  const std::size_t n = set.size();
  for (int ring = 0; ring < rings; ++ring) {
    NodeMask next = set;
    for (std::size_t s = 0; s < model.shells.size(); ++s) {
      if (deleted(model, s)) continue;
      bool out = false;
      for_each_shell_node(model, s, n, [&](std::uint32_t v) { out = out || !set.bytes[v]; });
      if (out) for_each_shell_node(model, s, n, [&](std::uint32_t v) { next.bytes[v] = 0; });
    }
    set = std::move(next);
  }
}

}  // namespace mw::select
