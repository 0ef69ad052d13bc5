// The document: validation and application of edits, the history, derived data refreshed from
// the version stamps, selections and saving (document.h).
#include "core/edit/document.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstring>
#include <deque>
#include <type_traits>
#include <unordered_set>
#include <utility>

#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/features/features.h"
#include "core/relax/surface.h"
#include "core/select/feature_region.h"
#include "core/select/lasso.h"
#include "core/select/visibility.h"

namespace mw::edit {

namespace {

// An ID image rendered here takes 4 bytes a pixel: 256 MiB at most (8192 x 8192).
constexpr std::uint64_t kMaxVisibleViewportPixels = std::uint64_t{1} << 26;

constexpr std::uint8_t kKnownNodeFlags = kNodeSelected | kNodeLocked;
constexpr std::uint8_t kKnownShellFlags = kShellDeleted | kShellSelected;

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

template <class T>
bool same_bytes(const std::vector<T>& a, std::size_t first, const std::vector<T>& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return b.empty() || (first + b.size() <= a.size() && std::memcmp(a.data() + first, b.data(), b.size() * sizeof(T)) == 0);
}

const char* change_name(const Change& c) {
  switch (c.index()) {
    case 0: return "move nodes";
    case 1: return "node flags";
    case 2: return "shell flags";
    case 3: return "append nodes";
    case 4: return "append shells";
    default: return "named set";
  }
}

struct Touched {
  bool positions = false;
  bool topology = false;
  bool selection = false;
};

}  // namespace

bool valid_set_name(std::string_view name) {
  // A set the expression could not name, or whose name a built-in or the feature resolver
  // answers first, would be unreachable.
  return name.size() <= 256 && select::is_valid_set_name(name) && !select::is_reserved_name(name) &&
         !select::parse_feature_region_name(name);
}

struct Document::Impl {
  io::Deck deck;
  std::filesystem::path path;
  DocumentOptions options;
  History history;
  ApplyReport last_report;
  DocumentObserver* observer = nullptr;
  std::uint64_t saved_state = 0;

  Topology topo;  // built_from_version 0: never built (model versions start at 1)

  std::unique_ptr<quality::QualityEvaluator> quality;
  std::string quality_key;  // the criteria as JSON, to notice other criteria
  std::uint64_t quality_topology = 0;  // topology version of the last full evaluation
  quality::UpdateStats last_quality;
  Diagnostics quality_warnings;

  std::unique_ptr<features::Features> features;
  std::unique_ptr<relax::OriginalSurface> surface;
  std::uint64_t surface_topology = 0, surface_positions = 0;

  struct MovedEntry {
    std::uint64_t version = 0;  // positions version after the change
    std::vector<std::uint32_t> nodes;
  };
  std::deque<MovedEntry> moved_log;
  std::size_t moved_log_nodes = 0;
  std::uint64_t log_base = 0;  // the log holds every position change after this version

  std::map<std::string, NamedSelection, std::less<>> named;
  std::vector<std::vector<std::uint8_t>> source_masks;
  std::vector<std::string> source_names;
  Versions sources_built{0, 0, 0};
  bool sources_valid = false;

  std::vector<std::uint8_t> mark;  // scratch for duplicate checks; all zero between uses

  std::optional<select::VisibilityScene> scene;  // built on the first visibility_scene()

  Model& model() { return deck.model; }

  // --- validation and application of one change, `backward` for undo (old and new swapped,
  // an append's removal for an append). Checks everything before it writes anything.
  Status fail(std::size_t index, const Change& c, std::string what) const {
    return Status(make_error(ErrorCode::kInvalidArgument,
                             "change " + std::to_string(index) + " (" + change_name(c) + "): " + what, {}, 0, 0, "edit"));
  }

  std::string node_name(std::uint32_t i) const {
    std::string s = "node " + std::to_string(i);
    if (i < deck.model.nodes.size()) s += " (label " + std::to_string(deck.model.nodes.label[i]) + ")";
    return s;
  }
  std::string shell_name(std::uint32_t i) const {
    std::string s = "shell " + std::to_string(i);
    if (i < deck.model.shells.size()) s += " (label " + std::to_string(deck.model.shells.label[i]) + ")";
    return s;
  }

  // Indices in range and unique; marks are cleared again before returning.
  template <class Index>
  std::optional<std::string> check_indices(const std::vector<Index>& idx, std::size_t count, const char* what) {
    // Strictly ascending lists (relax's, the selection helpers') need no marks.
    bool ascending = true;
    for (std::size_t k = 1; k < idx.size() && ascending; ++k) ascending = idx[k - 1].value < idx[k].value;
    if (ascending && (idx.empty() || idx.back().value < count)) return std::nullopt;
    if (mark.size() < count) mark.resize(count, 0);
    std::optional<std::string> err;
    std::size_t k = 0;
    for (; k < idx.size(); ++k) {
      const std::uint32_t i = idx[k].value;
      if (i >= count) {
        err = std::string(what) + " index " + std::to_string(i) + " out of range (" + std::to_string(count) + ")";
        break;
      }
      if (mark[i]) {
        err = std::string(what) + " index " + std::to_string(i) + " listed twice";
        break;
      }
      mark[i] = 1;
    }
    for (std::size_t j = 0; j < k; ++j) mark[idx[j].value] = 0;
    return err;
  }

  Status move_nodes(std::size_t index, const Change& c, const MoveNodes& m, bool backward, Touched& t) {
    Nodes& n = model().nodes;
    const std::size_t count = m.nodes.size();
    for (const auto* v : {&m.old_x, &m.old_y, &m.old_z, &m.new_x, &m.new_y, &m.new_z})
      if (v->size() != count) return fail(index, c, "position arrays are not parallel to the " + std::to_string(count) + " nodes");
    if (auto err = check_indices(m.nodes, n.size(), "node")) return fail(index, c, *err);
    const auto& fx = backward ? m.new_x : m.old_x;
    const auto& fy = backward ? m.new_y : m.old_y;
    const auto& fz = backward ? m.new_z : m.old_z;
    const auto& tx = backward ? m.old_x : m.new_x;
    const auto& ty = backward ? m.old_y : m.new_y;
    const auto& tz = backward ? m.old_z : m.new_z;
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t i = m.nodes[k].value;
      if (!same_bits(fx[k], n.x[i]) || !same_bits(fy[k], n.y[i]) || !same_bits(fz[k], n.z[i]))
        return fail(index, c, node_name(i) + ": the " + (backward ? "new" : "old") + " position differs from the current one");
      if (!std::isfinite(tx[k]) || !std::isfinite(ty[k]) || !std::isfinite(tz[k]))
        return fail(index, c, node_name(i) + ": the position to set is not finite");
    }
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t i = m.nodes[k].value;
      n.x[i] = tx[k];
      n.y[i] = ty[k];
      n.z[i] = tz[k];
    }
    t.positions = t.positions || count > 0;
    return ok_status();
  }

  template <class Index>
  Status set_flags(std::size_t index, const Change& c, const std::vector<Index>& idx, const std::vector<std::uint8_t>& old_flags,
                   const std::vector<std::uint8_t>& new_flags, std::vector<std::uint8_t>& flags, std::uint8_t known, bool shells,
                   bool backward, Touched& t) {
    const std::size_t count = idx.size();
    if (old_flags.size() != count || new_flags.size() != count)
      return fail(index, c, "flag arrays are not parallel to the " + std::to_string(count) + " entries");
    if (auto err = check_indices(idx, flags.size(), shells ? "shell" : "node")) return fail(index, c, *err);
    const auto& from = backward ? new_flags : old_flags;
    const auto& to = backward ? old_flags : new_flags;
    bool deleted_changes = false;
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t i = idx[k].value;
      auto who = [&] { return shells ? shell_name(i) : node_name(i); };
      if (from[k] != flags[i]) return fail(index, c, who() + ": the " + (backward ? "new" : "old") + " flags differ from the current ones");
      if (to[k] & ~known) return fail(index, c, who() + ": flag bits " + std::to_string(to[k] & ~known) + " are not defined");
      deleted_changes = deleted_changes || ((from[k] ^ to[k]) & kShellDeleted);
    }
    for (std::size_t k = 0; k < count; ++k) flags[idx[k].value] = to[k];
    t.selection = t.selection || count > 0;
    t.topology = t.topology || (shells && deleted_changes);
    return ok_status();
  }

  // Node label uniqueness for appended nodes: against each other and the model.
  template <class Labels>
  std::optional<std::string> check_new_labels(const std::vector<Label>& labels, const Labels& existing, const char* what) {
    std::unordered_set<Label> fresh;
    fresh.reserve(labels.size());
    for (Label l : labels) {
      if (l == kNoLabel) return std::string(what) + " without a label";
      if (!fresh.insert(l).second) return std::string(what) + " label " + std::to_string(l) + " listed twice";
    }
    for (Label l : existing)
      if (fresh.count(l)) return std::string(what) + " label " + std::to_string(l) + " exists already";
    return std::nullopt;
  }

  Status append_nodes(std::size_t index, const Change& c, const AppendNodes& a, bool backward, Touched& t) {
    Model& m = model();
    Nodes& n = m.nodes;
    io::DeckSource& src = deck.source;
    const std::size_t count = a.label.size();
    if (a.x.size() != count || a.y.size() != count || a.z.size() != count || a.flags.size() != count)
      return fail(index, c, "node arrays are not parallel to the " + std::to_string(count) + " labels");
    if (count == 0) return ok_status();
    const bool adding = a.remove == backward;
    if (adding) {
      if (a.first.value != n.size())
        return fail(index, c, "nodes appended at index " + std::to_string(a.first.value) + ", the model has " +
                                  std::to_string(n.size()));
      if (n.size() + count >= kNoIndex) return fail(index, c, "too many nodes");
      for (std::size_t k = 0; k < count; ++k) {
        if (!std::isfinite(a.x[k]) || !std::isfinite(a.y[k]) || !std::isfinite(a.z[k]))
          return fail(index, c, "new node " + std::to_string(k) + ": position not finite");
        if (a.flags[k] & ~kKnownNodeFlags) return fail(index, c, "new node " + std::to_string(k) + ": undefined flag bits");
      }
      if (auto err = check_new_labels(a.label, n.label, "node")) return fail(index, c, *err);
      n.label.insert(n.label.end(), a.label.begin(), a.label.end());
      n.x.insert(n.x.end(), a.x.begin(), a.x.end());
      n.y.insert(n.y.end(), a.y.begin(), a.y.end());
      n.z.insert(n.z.end(), a.z.begin(), a.z.end());
      n.flags.insert(n.flags.end(), a.flags.begin(), a.flags.end());
      src.node_cards.resize(n.size(), io::CardRef{});
      if (!src.node_cs.empty()) src.node_cs.resize(n.size(), kNoIndex);
    } else {
      if (count > n.size() || a.first.value != n.size() - count)
        return fail(index, c, "only the last nodes can be removed: " + std::to_string(count) + " from index " +
                                  std::to_string(a.first.value) + " of " + std::to_string(n.size()));
      const std::size_t first = a.first.value;
      if (!same_bytes(n.label, first, a.label) || !same_bytes(n.x, first, a.x) || !same_bytes(n.y, first, a.y) ||
          !same_bytes(n.z, first, a.z) || !same_bytes(n.flags, first, a.flags))
        return fail(index, c, "the nodes to remove differ from the model's last nodes");
      for (std::size_t i = first; i < n.size(); ++i)
        if (i < src.node_cards.size() && src.node_cards[i].valid())
          return fail(index, c, node_name(static_cast<std::uint32_t>(i)) + " comes from the deck; only nodes created in Meshwright can be removed");
      auto used = [&](std::uint32_t i) { return i >= first && i != kNoIndex; };
      for (std::size_t s = 0; s < m.shells.size(); ++s) {
        for (std::uint32_t i : m.shells.nodes[s])
          if (used(i)) return fail(index, c, node_name(i) + " is a corner of " + shell_name(static_cast<std::uint32_t>(s)));
        if (!m.shells.midside.empty())
          for (std::uint32_t i : m.shells.midside[s])
            if (used(i)) return fail(index, c, node_name(i) + " is a mid-side node of " + shell_name(static_cast<std::uint32_t>(s)));
      }
      for (std::uint32_t i : m.others.nodes)
        if (used(i)) return fail(index, c, node_name(i) + " belongs to another element");
      for (std::uint32_t i : m.rigid_bodies.nodes)
        if (used(i)) return fail(index, c, node_name(i) + " belongs to a rigid body");
      for (const auto& [name, set] : named)
        if (set.kind == SetKind::kNodes && !set.members.empty() && set.members.back() >= first)
          return fail(index, c, node_name(set.members.back()) + " is in the named set \"" + name + "\"");
      n.label.resize(first);
      n.x.resize(first);
      n.y.resize(first);
      n.z.resize(first);
      n.flags.resize(first);
      src.node_cards.resize(std::min(src.node_cards.size(), first));
      if (!src.node_cs.empty()) src.node_cs.resize(std::min(src.node_cs.size(), first));
    }
    t.topology = true;
    return ok_status();
  }

  Status append_shells(std::size_t index, const Change& c, const AppendShells& a, bool backward, Touched& t) {
    Model& m = model();
    Shells& s = m.shells;
    io::DeckSource& src = deck.source;
    const std::size_t count = a.label.size();
    if (a.nodes.size() != count || a.part.size() != count || a.type.size() != count || a.flags.size() != count)
      return fail(index, c, "shell arrays are not parallel to the " + std::to_string(count) + " labels");
    if (count == 0) return ok_status();
    // Optional arrays: given exactly when the model has them.
    auto optional_ok = [&](std::size_t given, bool model_has) { return given == (model_has ? count : 0); };
    if (!optional_ok(a.thickness.size(), !s.thickness.empty()))
      return fail(index, c, s.thickness.empty() ? "thickness given, the model has none per shell" : "thickness per shell missing");
    if (!optional_ok(a.offset.size(), !s.offset.empty()))
      return fail(index, c, s.offset.empty() ? "offset given, the model has none per shell" : "offset per shell missing");
    if (!optional_ok(a.midside.size(), !s.midside.empty()))
      return fail(index, c, s.midside.empty() ? "mid-side nodes given, the model has none" : "mid-side nodes missing");
    const bool adding = a.remove == backward;
    if (adding) {
      if (a.first.value != s.size())
        return fail(index, c, "shells appended at index " + std::to_string(a.first.value) + ", the model has " +
                                  std::to_string(s.size()));
      if (s.size() + count >= (std::size_t{1} << 30)) return fail(index, c, "too many shells");
      const std::size_t nodes = m.nodes.size();
      for (std::size_t k = 0; k < count; ++k) {
        const std::string who = "new shell " + std::to_string(k);
        for (std::uint32_t i : a.nodes[k])
          if (i >= nodes) return fail(index, c, who + ": corner node index " + std::to_string(i) + " out of range");
        if (!a.midside.empty())
          for (std::uint32_t i : a.midside[k])
            if (i != kNoIndex && i >= nodes) return fail(index, c, who + ": mid-side node index out of range");
        if (a.part[k] >= m.parts.size()) return fail(index, c, who + ": part index " + std::to_string(a.part[k]) + " out of range");
        if (static_cast<unsigned>(a.type[k]) > static_cast<unsigned>(ShellType::kTria6)) return fail(index, c, who + ": unknown type");
        if (a.flags[k] & ~kKnownShellFlags) return fail(index, c, who + ": undefined flag bits");
        if (!a.thickness.empty())
          for (double v : a.thickness[k])
            if (std::isinf(v)) return fail(index, c, who + ": thickness not finite");
        if (!a.offset.empty() && std::isinf(a.offset[k])) return fail(index, c, who + ": offset not finite");
      }
      if (auto err = check_new_labels(a.label, s.label, "shell")) return fail(index, c, *err);
      s.nodes.insert(s.nodes.end(), a.nodes.begin(), a.nodes.end());
      s.label.insert(s.label.end(), a.label.begin(), a.label.end());
      s.part.insert(s.part.end(), a.part.begin(), a.part.end());
      s.type.insert(s.type.end(), a.type.begin(), a.type.end());
      s.flags.insert(s.flags.end(), a.flags.begin(), a.flags.end());
      s.thickness.insert(s.thickness.end(), a.thickness.begin(), a.thickness.end());
      s.offset.insert(s.offset.end(), a.offset.begin(), a.offset.end());
      s.midside.insert(s.midside.end(), a.midside.begin(), a.midside.end());
      src.shell_cards.resize(s.size(), io::CardRef{});
    } else {
      if (count > s.size() || a.first.value != s.size() - count)
        return fail(index, c, "only the last shells can be removed: " + std::to_string(count) + " from index " +
                                  std::to_string(a.first.value) + " of " + std::to_string(s.size()));
      const std::size_t first = a.first.value;
      if (!same_bytes(s.nodes, first, a.nodes) || !same_bytes(s.label, first, a.label) || !same_bytes(s.part, first, a.part) ||
          !same_bytes(s.type, first, a.type) || !same_bytes(s.flags, first, a.flags) ||
          !same_bytes(s.thickness, first, a.thickness) || !same_bytes(s.offset, first, a.offset) ||
          !same_bytes(s.midside, first, a.midside))
        return fail(index, c, "the shells to remove differ from the model's last shells");
      for (std::size_t e = first; e < s.size(); ++e)
        if (e < src.shell_cards.size() && src.shell_cards[e].valid())
          return fail(index, c, shell_name(static_cast<std::uint32_t>(e)) + " comes from the deck; delete it (kShellDeleted) instead");
      for (const auto& [name, set] : named)
        if (set.kind == SetKind::kShells && !set.members.empty() && set.members.back() >= first)
          return fail(index, c, shell_name(set.members.back()) + " is in the named set \"" + name + "\"");
      s.nodes.resize(first);
      s.label.resize(first);
      s.part.resize(first);
      s.type.resize(first);
      s.flags.resize(first);
      if (!s.thickness.empty()) s.thickness.resize(first);
      if (!s.offset.empty()) s.offset.resize(first);
      if (!s.midside.empty()) s.midside.resize(first);
      src.shell_cards.resize(std::min(src.shell_cards.size(), first));
    }
    t.topology = true;
    return ok_status();
  }

  Status named_set(std::size_t index, const Change& c, const SetNamedSet& ns, bool backward, Touched& t) {
    if (!valid_set_name(ns.name)) return fail(index, c, "\"" + ns.name.substr(0, 80) + "\" is not a valid set name");
    const bool before = backward ? ns.exists_after : ns.existed_before;
    const bool after = backward ? ns.existed_before : ns.exists_after;
    const auto& from = backward ? ns.new_members : ns.old_members;
    const auto& to = backward ? ns.old_members : ns.new_members;
    auto it = named.find(ns.name);
    if ((it != named.end()) != before)
      return fail(index, c, "set \"" + ns.name + "\" " + (before ? "does not exist" : "exists already"));
    if (before && (it->second.kind != ns.kind || it->second.members != from))
      return fail(index, c, "set \"" + ns.name + "\": the " + (backward ? "new" : "old") + " members differ from the current ones");
    if (!before && !from.empty()) return fail(index, c, "set \"" + ns.name + "\": members given for a set that did not exist");
    if (!after && !to.empty()) return fail(index, c, "set \"" + ns.name + "\": members given for a deleted set");
    const std::size_t limit = ns.kind == SetKind::kNodes ? model().nodes.size() : model().shells.size();
    for (std::size_t k = 0; k < to.size(); ++k) {
      if (to[k] >= limit) return fail(index, c, "set \"" + ns.name + "\": member " + std::to_string(to[k]) + " out of range");
      if (k > 0 && to[k] <= to[k - 1]) return fail(index, c, "set \"" + ns.name + "\": members not sorted and unique");
    }
    if (!after)
      named.erase(it);
    else
      named[ns.name] = NamedSelection{ns.kind, to};
    t.selection = true;
    return ok_status();
  }

  Status change(const Change& c, std::size_t index, bool backward, Touched& t) {
    return std::visit(
        [&](const auto& ch) -> Status {
          using T = std::decay_t<decltype(ch)>;
          Model& m = model();
          if constexpr (std::is_same_v<T, MoveNodes>)
            return move_nodes(index, c, ch, backward, t);
          else if constexpr (std::is_same_v<T, SetNodeFlags>)
            return set_flags(index, c, ch.nodes, ch.old_flags, ch.new_flags, m.nodes.flags, kKnownNodeFlags, false, backward, t);
          else if constexpr (std::is_same_v<T, SetShellFlags>)
            return set_flags(index, c, ch.shells, ch.old_flags, ch.new_flags, m.shells.flags, kKnownShellFlags, true, backward, t);
          else if constexpr (std::is_same_v<T, AppendNodes>)
            return append_nodes(index, c, ch, backward, t);
          else if constexpr (std::is_same_v<T, AppendShells>)
            return append_shells(index, c, ch, backward, t);
          else
            return named_set(index, c, ch, backward, t);
        },
        c);
  }

  // Applies every change of `e` in order (backward: in reverse, each undone). A change that
  // fails validation rolls back the ones before it, so the model is as before (bit for bit).
  Status run(const Edit& e, bool backward, Touched& t) {
    const std::size_t n = e.changes.size();
    for (std::size_t step = 0; step < n; ++step) {
      const std::size_t k = backward ? n - 1 - step : step;
      Status s = change(e.changes[k], k, backward, t);
      if (s) continue;
      for (std::size_t back = step; back-- > 0;) {
        const std::size_t j = backward ? n - 1 - back : back;
        Touched ignored;
        [[maybe_unused]] const Status r = change(e.changes[j], j, !backward, ignored);
        assert(r.ok());
      }
      return s;
    }
    return ok_status();
  }

  // The original surface before the first move of this topology (DocumentOptions).
  void ensure_surface_before_moves(const Edit& e) {
    if (!options.keep_original_surface || surface_current()) return;
    for (const Change& c : e.changes)
      if (std::holds_alternative<MoveNodes>(c)) {
        fit_surface();
        return;
      }
  }

  bool surface_current() const {
    return surface && surface_topology == deck.model.versions().topology &&
           (options.keep_original_surface || surface_positions == deck.model.versions().positions);
  }

  const Topology& topology() {
    if (topo.built_from_version != deck.model.versions().topology) rebuild_topology(deck.model, topo);
    return topo;
  }

  Result<const select::VisibilityScene*> visibility_scene() {
    const Model& m = deck.model;
    if (scene && scene->topology_version() == m.versions().topology) {
      if (scene->positions_version() == m.versions().positions) return &*scene;
      // Only the nodes moved since the last refit: their vertices, then a BVH refit.
      std::optional<std::vector<std::uint32_t>> moved = nodes_moved_since(scene->positions_version());
      std::vector<NodeIndex> idx;
      if (moved) {
        idx.reserve(moved->size());
        for (std::uint32_t i : *moved) idx.push_back(NodeIndex(i));
      }
      // An empty list refits every node: right when the log does not reach back.
      if (Status s = scene->refit(m, idx); !s) return s.take_error();
      return &*scene;
    }
    scene.reset();  // release the old BVH before the new one is built
    Result<select::VisibilityScene> built = select::VisibilityScene::build(m);
    if (!built) return built.take_error();
    scene.emplace(std::move(*built));
    return &*scene;
  }

  std::optional<std::vector<std::uint32_t>> nodes_moved_since(std::uint64_t since) const {
    const std::uint64_t now = deck.model.versions().positions;
    if (since == now) return std::vector<std::uint32_t>{};
    if (since > now || since < log_base) return std::nullopt;
    std::vector<std::uint32_t> out;
    std::size_t lists = 0;
    for (const MovedEntry& entry : moved_log)
      if (entry.version > since) {
        out.insert(out.end(), entry.nodes.begin(), entry.nodes.end());
        ++lists;
      }
    if (lists > 1) {
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
    }
    return out;
  }

  void fit_surface() {
    const Topology& tp = topology();
    auto f = std::make_unique<features::Features>(features::detect_features(deck.model, tp, options.features));
    auto s = std::make_unique<relax::OriginalSurface>(relax::fit_original_surface(deck.model, tp, *f));
    s->walk = &topo.node_edge_neighbours;
    features = std::move(f);
    surface = std::move(s);
    surface_topology = deck.model.versions().topology;
    surface_positions = deck.model.versions().positions;
  }

  // After a successful change: version stamps and the moved-nodes log.
  void stamp(const Edit& e, const Touched& t) {
    Model& m = model();
    if (t.topology) {
      m.touch_topology();
      moved_log.clear();
      moved_log_nodes = 0;
      log_base = m.versions().positions;
    } else if (t.positions) {
      m.touch_positions();
      MovedEntry entry{m.versions().positions, moved_nodes(e)};
      moved_log_nodes += entry.nodes.size();
      moved_log.push_back(std::move(entry));
      while (!moved_log.empty() && (moved_log.size() > options.moved_log_entries || moved_log_nodes > options.moved_log_nodes)) {
        log_base = moved_log.front().version;
        moved_log_nodes -= moved_log.front().nodes.size();
        moved_log.pop_front();
      }
    }
    if (t.selection) m.touch_selection();
    if (t.topology || t.selection) sources_valid = false;
  }

  // Applies `e` forward or backward, tells the observer, stamps. Nothing changes on an error.
  Status commit(const Edit& e, bool backward, ApplyKind kind) {
    ensure_surface_before_moves(e);
    Touched t;
    if (Status s = run(e, backward, t); !s) return s;
    if (observer) {
      Status obs = kind == ApplyKind::kUndo ? observer->on_applied(inverse(e), kind) : observer->on_applied(e, kind);
      if (!obs) {
        Touched ignored;
        [[maybe_unused]] const Status r = run(e, !backward, ignored);
        assert(r.ok());
        return obs;
      }
    }
    stamp(e, t);
    return ok_status();
  }
};

Document::Document(io::Deck deck, DocumentOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->history.set_cap(options.history_bytes);
  impl_->deck = std::move(deck);
  Model& m = impl_->deck.model;
  io::DeckSource& src = impl_->deck.source;
  assert(src.node_cards.size() <= m.nodes.size() && src.shell_cards.size() <= m.shells.size());
  src.node_cards.resize(m.nodes.size(), io::CardRef{});
  src.shell_cards.resize(m.shells.size(), io::CardRef{});
  if (!src.node_cs.empty()) src.node_cs.resize(m.nodes.size(), kNoIndex);
  m.nodes.flags.resize(m.nodes.size(), 0);
  m.shells.flags.resize(m.shells.size(), 0);
  impl_->log_base = m.versions().positions;
  impl_->saved_state = impl_->history.current_state();
}

Document::~Document() = default;
Document::Document(Document&&) noexcept = default;
Document& Document::operator=(Document&&) noexcept = default;

Result<Document> Document::open(const std::filesystem::path& path, std::optional<io::DeckFormat> format,
                                const io::ReadOptions& read, DocumentOptions options) {
  Result<io::Deck> deck = io::read_deck(path, format, read);
  if (!deck) return deck.take_error();
  Document doc(std::move(*deck), options);
  doc.impl_->path = path;
  return doc;
}

const io::Deck& Document::deck() const { return impl_->deck; }
const Model& Document::model() const { return impl_->deck.model; }
const std::filesystem::path& Document::path() const { return impl_->path; }
const DocumentOptions& Document::options() const { return impl_->options; }

const Topology& Document::topology() { return impl_->topology(); }

const quality::QualityEvaluator& Document::quality(const quality::Criteria& criteria) {
  Impl& d = *impl_;
  const Topology& tp = d.topology();
  std::string key = quality::criteria_to_json(criteria);
  const Model& m = d.deck.model;
  d.last_quality = {};
  const bool fresh = !d.quality || key != d.quality_key || d.quality_topology != m.versions().topology ||
                     d.quality->resolved().empty() || d.quality->status().size() != m.shells.size();
  if (!fresh && d.quality->positions_version() == m.versions().positions) return *d.quality;
  if (!fresh) {
    if (auto moved = nodes_moved_since(d.quality->positions_version())) {
      d.last_quality = d.quality->update(m, tp, *moved);
      return *d.quality;
    }
  }
  if (!d.quality) d.quality = std::make_unique<quality::QualityEvaluator>();
  d.quality_warnings.clear();
  d.quality->evaluate(m, tp, criteria, &d.quality_warnings);
  d.quality_key = std::move(key);
  d.quality_topology = m.versions().topology;
  d.last_quality = {.shells = m.shells.size(), .full = true};
  return *d.quality;
}

quality::UpdateStats Document::last_quality_update() const { return impl_->last_quality; }
const Diagnostics& Document::quality_warnings() const { return impl_->quality_warnings; }

const features::Features& Document::features() {
  if (!impl_->surface_current()) impl_->fit_surface();
  return *impl_->features;
}

const relax::OriginalSurface& Document::original_surface() {
  if (!impl_->surface_current()) impl_->fit_surface();
  impl_->surface->walk = &impl_->topology().node_edge_neighbours;  // the topology may have been rebuilt in place
  return *impl_->surface;
}

const features::FeatureParams& Document::feature_params() const { return impl_->options.features; }
std::uint64_t Document::surface_positions_version() const { return impl_->surface_positions; }

Result<Edit> Document::apply(const Edit& e) {
  Impl& d = *impl_;
  if (Status s = d.commit(e, false, ApplyKind::kApply); !s) return s.take_error();
  d.last_report = {};
  d.last_report.dropped = d.history.push(e);
  d.last_report.message = d.last_report.dropped.message(d.history.cap());
  return inverse(e);
}

Result<ApplyReport> Document::apply_step(Edit e) {
  Impl& d = *impl_;
  if (Status s = d.commit(e, false, ApplyKind::kApply); !s) return s.take_error();
  d.last_report = {};
  d.last_report.dropped = d.history.push(std::move(e));
  d.last_report.message = d.last_report.dropped.message(d.history.cap());
  return d.last_report;
}

const ApplyReport& Document::last_report() const { return impl_->last_report; }
bool Document::can_undo() const { return impl_->history.can_undo(); }
bool Document::can_redo() const { return impl_->history.can_redo(); }

Status Document::undo() {
  Impl& d = *impl_;
  if (!d.history.can_undo()) return Status(make_error(ErrorCode::kInvalidArgument, "nothing to undo", {}, 0, 0, "undo"));
  if (Status s = d.commit(d.history.undo_step().edit, true, ApplyKind::kUndo); !s) return s;
  d.history.step_back();
  return ok_status();
}

Status Document::redo() {
  Impl& d = *impl_;
  if (!d.history.can_redo()) return Status(make_error(ErrorCode::kInvalidArgument, "nothing to redo", {}, 0, 0, "redo"));
  if (Status s = d.commit(d.history.redo_step().edit, false, ApplyKind::kRedo); !s) return s;
  d.history.step_forward();
  return ok_status();
}

const History& Document::history() const { return impl_->history; }
HistoryDrop Document::set_history_limit(std::size_t bytes) { return impl_->history.set_cap(bytes); }

Result<StatePositions> Document::positions_at(std::uint64_t state) const {
  return edit::positions_at(impl_->deck.model, impl_->history, state);
}

Result<std::vector<double>> Document::displacement(std::uint64_t from_state, std::uint64_t to_state) const {
  return edit::displacement(impl_->deck.model, impl_->history, from_state, to_state);
}

bool Document::modified() const { return impl_->history.current_state() != impl_->saved_state; }

std::optional<std::vector<std::uint32_t>> Document::nodes_moved_since(std::uint64_t since) const {
  return impl_->nodes_moved_since(since);
}

std::vector<std::uint8_t> Document::node_selection() const {
  const auto& f = model().nodes.flags;
  std::vector<std::uint8_t> out(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) out[i] = (f[i] & kNodeSelected) ? 1 : 0;
  return out;
}

std::vector<std::uint8_t> Document::shell_selection() const {
  const auto& f = model().shells.flags;
  std::vector<std::uint8_t> out(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) out[i] = (f[i] & kShellSelected) ? 1 : 0;
  return out;
}

std::vector<std::uint8_t> Document::locked_nodes() const {
  const auto& f = model().nodes.flags;
  std::vector<std::uint8_t> out(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) out[i] = (f[i] & kNodeLocked) ? 1 : 0;
  return out;
}

const NamedSelection* Document::named_set(std::string_view name) const {
  auto it = impl_->named.find(name);
  return it == impl_->named.end() ? nullptr : &it->second;
}

const std::map<std::string, NamedSelection, std::less<>>& Document::named_sets() const { return impl_->named; }

select::Sources Document::sources() {
  Impl& d = *impl_;
  const Model& m = d.deck.model;
  if (!d.sources_valid) {
    d.source_masks.clear();
    d.source_names.clear();
    for (const auto& [name, set] : d.named) {
      std::vector<std::uint8_t> mask(m.nodes.size(), 0);
      if (set.kind == SetKind::kNodes) {
        for (std::uint32_t i : set.members) mask[i] = 1;
      } else {
        for (std::uint32_t s : set.members) {
          if (m.shells.flags[s] & kShellDeleted) continue;  // as the expression's shell terms
          for (std::uint32_t i : m.shells.nodes[s]) mask[i] = 1;
        }
      }
      d.source_names.push_back(name);
      d.source_masks.push_back(std::move(mask));
    }
    d.sources_valid = true;
  }
  select::Sources out;
  for (std::size_t k = 0; k < d.source_names.size(); ++k) out.sets.push_back({d.source_names[k], d.source_masks[k]});
  // Impl is heap-held, so the resolver survives a move of the Document.
  out.resolve = [impl = impl_.get()](std::string_view name) -> Result<std::optional<std::vector<std::uint8_t>>> {
    return select::resolve_feature_region_name(impl->deck.model, impl->topology(), name, impl->options.features);
  };
  return out;
}

Result<const select::VisibilityScene*> Document::visibility_scene() { return impl_->visibility_scene(); }

Result<std::vector<std::uint8_t>> Document::visible_nodes(const Camera& camera, int width, int height,
                                                         std::span<const std::uint8_t> candidates,
                                                         std::span<const std::uint32_t> ids) {
  auto bad = [](std::string what) { return make_error(ErrorCode::kInvalidArgument, std::move(what), {}, 0, 0, "visible"); };
  if (width < 1 || height < 1 || width > select::kMaxLassoViewportSide || height > select::kMaxLassoViewportSide ||
      std::uint64_t(width) * std::uint64_t(height) > kMaxVisibleViewportPixels)
    return bad("viewport " + std::to_string(width) + " x " + std::to_string(height) + " pixels out of range");
  const Model& m = model();
  if (!candidates.empty() && candidates.size() != m.nodes.size())
    return bad("candidate mask has " + std::to_string(candidates.size()) + " entries, the model " + std::to_string(m.nodes.size()));
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  if (!ids.empty() && ids.size() != pixels)
    return bad("ID image has " + std::to_string(ids.size()) + " pixels, the viewport " + std::to_string(pixels));
  Result<const select::VisibilityScene*> scene = visibility_scene();
  if (!scene) return scene.take_error();
  const Topology& topo = topology();
  const select::View view{camera, std::uint32_t(width), std::uint32_t(height)};
  std::vector<std::uint8_t> used;
  if (candidates.empty()) {
    used = select::used_node_mask(m).bytes;
    candidates = used;
  }
  if (!ids.empty()) return select::visible_nodes(**scene, m, topo, view, ids, candidates);
  // Headless: the ID image and the depth image by primary rays; the depth decides more nodes
  // without an occlusion ray.
  std::vector<std::uint32_t> own_ids(pixels);
  std::vector<float> depth(pixels);
  (*scene)->render_ids(view, own_ids, depth);
  return select::visible_nodes(**scene, m, topo, view, own_ids, depth, candidates);
}

Result<io::WriteReport> Document::save(const std::filesystem::path& target, const io::WritePolicy& policy) {
  Impl& d = *impl_;
  Result<io::WriteReport> report = io::write_deck(d.deck, target, policy);
  if (!report) return report;
  d.saved_state = d.history.current_state();
  d.path = target;
  if (d.observer)
    if (Status s = d.observer->on_saved(target); !s) return s.take_error();
  return report;
}

void Document::set_observer(DocumentObserver* observer) { impl_->observer = observer; }

}  // namespace mw::edit
