// Feature regions: a flood fill over shells that judges each shared edge once, lazily, with the
// same arithmetic as detect_features (features.cpp), so no model-wide pass is needed and the
// crease angle may change per call.
#include "core/select/feature_region.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cctype>
#include <utility>

#include "core/base/vec3.h"

namespace mw::select {

namespace {

using features::kEdgeBoundary;
using features::kEdgeCrease;
using features::kEdgeCreaseCandidate;
using features::kEdgeNonManifold;
using features::kEdgePartBorder;

constexpr std::uint8_t kTopologicalMask = kEdgeBoundary | kEdgeNonManifold | kEdgePartBorder;
constexpr std::uint8_t kFeatureMask = kTopologicalMask | kEdgeCrease;

// One bit per shell or node, zeroed once: an eighth of a byte per model entity is the only
// model-sized cost of a region, and scanning it yields the sorted output lists.
class BitSet {
 public:
  explicit BitSet(std::size_t n) : words_((n + 63) / 64, 0) {}
  bool test(std::uint32_t i) const { return (words_[i >> 6] >> (i & 63)) & 1u; }
  void set(std::uint32_t i) { words_[i >> 6] |= std::uint64_t{1} << (i & 63); }

  // The set indices, ascending; `count` = how many bits are set.
  template <class Index>
  std::vector<Index> indices(std::size_t count) const {
    std::vector<Index> out(count);
    Index* o = out.data();
    for (std::size_t w = 0; w < words_.size(); ++w)
      for (std::uint64_t bits = words_[w]; bits != 0; bits &= bits - 1)
        *o++ = Index{static_cast<std::uint32_t>(w * 64 + static_cast<std::size_t>(std::countr_zero(bits)))};
    assert(o == out.data() + out.size());
    return out;
  }

 private:
  std::vector<std::uint64_t> words_;
};

// A FIFO of pending shells that reuses its slots: a breadth-first growth keeps only its front
// (about the region's perimeter) pending, a few kilobytes that stay in cache, where a
// depth-first stack would grow towards the region's size.
template <class T>
class Ring {
 public:
  bool empty() const { return head_ == tail_; }
  void push(const T& v) {
    if (tail_ - head_ == slots_.size()) grow();
    slots_[tail_++ & mask_] = v;
  }
  T pop() { return slots_[head_++ & mask_]; }

 private:
  void grow() {
    std::vector<T> bigger(std::max<std::size_t>(64, slots_.size() * 2));
    for (std::size_t i = head_; i != tail_; ++i) bigger[i - head_] = slots_[i & mask_];
    tail_ -= head_;
    head_ = 0;
    slots_ = std::move(bigger);
    mask_ = slots_.size() - 1;
  }

  std::vector<T> slots_;
  std::size_t mask_ = 0;  // slots_.size() - 1: the size is a power of two
  std::size_t head_ = 0, tail_ = 0;
};

Vec3 pos(const Model& m, std::uint32_t i) { return {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; }

// detect_features' bits of single edges, computed on demand.
class EdgeJudge {
 public:
  EdgeJudge(const Model& model, const Topology& topo, const features::FeatureParams& params)
      : model_(model),
        topo_(topo),
        cos_crease_(features::crease_cosine(params)),
        cos_in_line_(features::in_line_cosine(params)),
        part_borders_(params.part_borders) {}

  // Free edge, non-manifold edge, part border: what the edge's shells alone say.
  std::uint8_t topological_bits(std::uint32_t e) const {
    const auto shells = topo_.edge_shells.row(e);
    if (shells.size() == 1) return kEdgeBoundary;
    if (shells.size() >= 3) return kEdgeNonManifold;
    if (shells.size() == 2 && part_borders_ && model_.shells.part[shells[0]] != model_.shells.part[shells[1]])
      return kEdgePartBorder;
    return 0;
  }

  bool candidate(std::uint32_t e) const { return features::is_crease_candidate(model_, topo_, e, cos_crease_); }

  // A crease candidate `e` is a crease when the in-line rule confirms it (detect_features'
  // pass 2): both ends on topological borders, or an edge continuing it in line is a candidate.
  bool confirmed(std::uint32_t e) const {
    const auto [a, b] = topo_.edge_nodes[e];
    return (on_border(a) && on_border(b)) || in_line_candidate(e, a, b) || in_line_candidate(e, b, a);
  }

  // All of detect_features' bits of edge `e`.
  std::uint8_t bits(std::uint32_t e) const {
    std::uint8_t b = topological_bits(e);
    if (topo_.edge_shells.row(e).size() == 2 && candidate(e)) {
      b |= kEdgeCreaseCandidate;
      if (confirmed(e)) b |= kEdgeCrease;
    }
    return b;
  }

  Vec3 normal(std::uint32_t s) const {
    return features::shell_normal(model_, model_.nodes.x, model_.nodes.y, model_.nodes.z, s);
  }

  // Whether the growth may cross manifold edge `e` (its two shells `shells`) from shell s to
  // shell t, with their normals ns and nt.
  bool crossable(std::uint32_t e, std::span<const std::uint32_t> shells, std::uint32_t s, const Vec3& ns,
                 const Vec3& nt) const {
    if (part_borders_ && model_.shells.part[shells[0]] != model_.shells.part[shells[1]]) return false;
    const bool s_first = shells[0] == s;
    const bool candidate = features::is_crease_candidate(model_, topo_, e, cos_crease_, s_first ? ns : nt,
                                                         s_first ? nt : ns);
    return !(candidate && confirmed(e));
  }

 private:
  // Calls f(g) for each edge g at `node` (an edge shared by k of the node's shells comes k times).
  template <class F>
  bool any_edge_at(std::uint32_t node, F&& f) const {
    for (std::uint32_t s : topo_.node_shells.row(node))
      for (std::uint32_t g : topo_.shell_edges[s]) {
        if (g == kNoIndex) continue;
        const auto& ends = topo_.edge_nodes[g];
        if ((ends[0] == node || ends[1] == node) && f(g)) return true;
      }
    return false;
  }

  bool on_border(std::uint32_t node) const {
    return any_edge_at(node, [&](std::uint32_t g) { return topological_bits(g) != 0; });
  }

  // An edge other than `e` at `at` that continues from->at within the in-line turn and is a
  // crease candidate (the order of the tests is detect_features' own, for the same cost model).
  bool in_line_candidate(std::uint32_t e, std::uint32_t from, std::uint32_t at) const {
    const Vec3 dir = normalized(pos(model_, at) - pos(model_, from));
    return any_edge_at(at, [&](std::uint32_t g) {
      if (g == e || !candidate(g)) return false;
      const std::uint32_t other = topo_.edge_nodes[g][0] == at ? topo_.edge_nodes[g][1] : topo_.edge_nodes[g][0];
      return dot(dir, normalized(pos(model_, other) - pos(model_, at))) >= cos_in_line_;
    });
  }

  const Model& model_;
  const Topology& topo_;
  double cos_crease_, cos_in_line_;
  bool part_borders_;
};

// A topology of another shell count is stale (built before shells were added or removed):
// growing over it would read past the model's arrays, so it gives an empty region.
bool live_seed(const Model& model, const Topology& topo, ShellIndex seed) {
  return seed.valid() && seed.value < model.shells.size() && topo.shell_edges.size() == model.shells.size() &&
         !(model.shells.flags[seed.value] & kShellDeleted);
}

// detect_features' bits read from a full pass: the brute-force judge.
class PassJudge {
 public:
  explicit PassJudge(const features::Features& f) : f_(f) {}
  Vec3 normal(std::uint32_t) const { return {}; }
  bool crossable(std::uint32_t e, std::span<const std::uint32_t>, std::uint32_t, const Vec3&, const Vec3&) const {
    return !(f_.edge_bits[e] & kFeatureMask);
  }
  std::uint8_t bits(std::uint32_t e) const { return f_.edge_bits[e]; }

 private:
  const features::Features& f_;
};

// The flood fill both judges share, breadth first. Each edge of the region is judged once: when
// the first of its shells is taken off the queue (`done`), whether or not the other shell was reached already
// by another way, so a crease ending inside the region is reported too. A shell's normal is
// computed when it is reached and travels through the queue with it.
template <class Judge>
FeatureRegion grow(const Model& model, const Topology& topo, ShellIndex seed, const Judge& judge) {
  FeatureRegion r;
  if (!live_seed(model, topo, seed)) return r;
  struct Pending {
    std::uint32_t shell;
    Vec3 normal;
  };
  BitSet reached(model.shells.size()), done(model.shells.size());
  Ring<Pending> queue;
  queue.push({seed.value, judge.normal(seed.value)});
  reached.set(seed.value);
  std::vector<std::pair<std::uint32_t, std::uint8_t>> borders;
  std::size_t count = 0;
  while (!queue.empty()) {
    const Pending p = queue.pop();
    done.set(p.shell);
    ++count;
    for (std::uint32_t e : topo.shell_edges[p.shell]) {
      if (e == kNoIndex) continue;
      const auto shells = topo.edge_shells.row(e);
      if (shells.size() != 2) {
        borders.emplace_back(e, judge.bits(e));
        continue;
      }
      const std::uint32_t t = shells[0] == p.shell ? shells[1] : shells[0];
      if (done.test(t)) continue;  // judged from t's side
      const Vec3 nt = judge.normal(t);
      if (!judge.crossable(e, shells, p.shell, p.normal, nt)) {
        borders.emplace_back(e, judge.bits(e));
      } else if (!reached.test(t)) {
        reached.set(t);
        queue.push({t, nt});
      }
    }
  }
  r.shells = done.indices<ShellIndex>(count);
  BitSet nodes(model.nodes.size());
  std::size_t corners = 0;
  for (ShellIndex s : r.shells)
    for (std::uint32_t n : model.shells.nodes[s.value]) {
      corners += !nodes.test(n);
      nodes.set(n);
    }
  r.nodes = nodes.indices<NodeIndex>(corners);
  // A non-manifold edge is met from each of its region shells: keep it once.
  std::sort(borders.begin(), borders.end());
  borders.erase(std::unique(borders.begin(), borders.end()), borders.end());
  r.border_edges.reserve(borders.size());
  r.border_bits.reserve(borders.size());
  for (const auto& [e, b] : borders) {
    r.border_edges.push_back(e);
    r.border_bits.push_back(b);
  }
  return r;
}

}  // namespace

FeatureRegion feature_region(const Model& model, const Topology& topo, ShellIndex seed,
                             const features::FeatureParams& params) {
  return grow(model, topo, seed, EdgeJudge(model, topo, params));
}

FeatureRegion feature_region_from_features(const Model& model, const Topology& topo, const features::Features& f,
                                           ShellIndex seed) {
  if (f.edge_bits.size() != topo.edge_nodes.size()) return {};  // a pass over another topology
  return grow(model, topo, seed, PassJudge(f));
}

std::vector<NodeIndex> feature_region_nodes(const Model& model, const Topology& topo, ShellIndex seed,
                                            const features::FeatureParams& params) {
  return feature_region(model, topo, seed, params).nodes;
}

std::optional<Label> parse_feature_region_name(std::string_view name) {
  constexpr std::string_view kPrefix = "feature:";
  if (name.size() <= kPrefix.size() || name.size() > kPrefix.size() + 18) return std::nullopt;
  for (std::size_t i = 0; i < kPrefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(name[i])) != kPrefix[i]) return std::nullopt;
  Label n = 0;
  for (char c : name.substr(kPrefix.size())) {
    if (c < '0' || c > '9') return std::nullopt;
    n = n * 10 + (c - '0');  // at most 18 digits: no overflow
  }
  return n;
}

Result<std::vector<std::uint8_t>> feature_region_node_mask(const Model& model, const Topology& topo,
                                                           std::string_view name,
                                                           const features::FeatureParams& params) {
  const std::optional<Label> label = parse_feature_region_name(name);
  if (!label)
    return make_error(ErrorCode::kParse, "'" + std::string(name) +
                                             "' is not a feature region name: expected feature:N with N the label "
                                             "of the clicked shell");
  std::uint32_t seed = kNoIndex;
  for (std::size_t s = 0; s < model.shells.size(); ++s)
    if (model.shells.label[s] == *label && !(model.shells.flags[s] & kShellDeleted)) {
      seed = static_cast<std::uint32_t>(s);
      break;
    }
  if (seed == kNoIndex)
    return make_error(ErrorCode::kReference, "feature region " + std::string(name) + ": no shell has label " +
                                                 std::to_string(*label));
  std::vector<std::uint8_t> mask(model.nodes.size(), 0);
  for (NodeIndex n : feature_region_nodes(model, topo, ShellIndex{seed}, params)) mask[n.value] = 1;
  return mask;
}

Result<std::optional<std::vector<std::uint8_t>>> resolve_feature_region_name(const Model& model, const Topology& topo,
                                                                            std::string_view name,
                                                                            const features::FeatureParams& params) {
  if (!parse_feature_region_name(name)) return std::optional<std::vector<std::uint8_t>>{};
  auto mask = feature_region_node_mask(model, topo, name, params);
  if (!mask) return mask.take_error();
  return std::optional<std::vector<std::uint8_t>>{std::move(*mask)};
}

}  // namespace mw::select
