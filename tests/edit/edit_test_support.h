// Shared pieces of the edit tests: small generated documents, a bitwise snapshot of everything
// an edit may change, and a random edit generator for undo/redo sequences.
#pragma once

#include <doctest/doctest.h>

#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/edit/document.h"
#include "core/generate/generate.h"
#include "core/io/deck_io.h"

namespace mw::test {

inline Model small_model(generate::Preset preset = generate::Preset::kSample, double element_size = 10.0, double noise = 0.2) {
  generate::Options o;
  o.preset = preset;
  o.element_size = element_size;
  o.noise = noise;
  auto g = generate::generate(o);
  REQUIRE(g.ok());
  return std::move(g->model);
}

inline edit::Document small_document(edit::DocumentOptions options = {}, generate::Preset preset = generate::Preset::kSample) {
  io::Deck deck;
  deck.model = small_model(preset);
  return edit::Document(std::move(deck), options);
}

template <class T>
std::vector<unsigned char> bytes_of(const std::vector<T>& v) {
  std::vector<unsigned char> b(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// Everything an edit may change, as bytes (so doubles compare bit for bit, NaN included).
struct Snapshot {
  std::vector<std::vector<unsigned char>> arrays;
  std::map<std::string, std::pair<int, std::vector<std::uint32_t>>> sets;

  bool operator==(const Snapshot&) const = default;
};

inline Snapshot snapshot(const edit::Document& doc) {
  const Model& m = doc.model();
  const io::DeckSource& src = doc.deck().source;
  Snapshot s;
  s.arrays = {bytes_of(m.nodes.x),        bytes_of(m.nodes.y),      bytes_of(m.nodes.z),      bytes_of(m.nodes.label),
              bytes_of(m.nodes.flags),    bytes_of(m.shells.nodes), bytes_of(m.shells.label), bytes_of(m.shells.part),
              bytes_of(m.shells.type),    bytes_of(m.shells.flags), bytes_of(m.shells.thickness),
              bytes_of(m.shells.offset),  bytes_of(m.shells.midside), bytes_of(src.node_cards), bytes_of(src.shell_cards),
              bytes_of(src.node_cs)};
  for (const auto& [name, set] : doc.named_sets()) s.sets[name] = {static_cast<int>(set.kind), set.members};
  return s;
}

// Random edits of every kind on the document's current state (valid by construction).
class RandomEdits {
 public:
  explicit RandomEdits(std::uint64_t seed) : rng_(seed) {}

  edit::Edit next(const edit::Document& doc) {
    edit::Edit e;
    const int parts = 1 + static_cast<int>(rng_() % 3);  // composite edits: up to three changes
    // Track the node/shell counts the earlier changes of this edit leave.
    std::size_t nodes = doc.model().nodes.size(), shells = doc.model().shells.size();
    bool touched_positions = false, touched_flags = false, touched_set = false;
    for (int p = 0; p < parts; ++p) {
      switch (rng_() % 8) {
        case 0:
        case 1:
          if (touched_positions) break;  // one move per edit keeps old values simple
          e.changes.push_back(move(doc, std::min(nodes, doc.model().nodes.size())));
          touched_positions = true;
          break;
        case 2:
          if (touched_flags) break;
          e.changes.push_back(node_flags(doc));
          touched_flags = true;
          break;
        case 3:
          if (touched_flags) break;
          e.changes.push_back(shell_flags(doc));
          touched_flags = true;
          break;
        case 4:
          if (nodes != doc.model().nodes.size() || shells != doc.model().shells.size()) break;
          append(doc, e);
          nodes = shells = 0;  // no further changes that read counts
          touched_positions = touched_flags = touched_set = true;
          break;
        case 5:
          if (!e.changes.empty()) break;  // it compares with the state before this edit
          if (remove(doc, e)) {
            nodes = shells = 0;
            touched_positions = touched_flags = touched_set = true;
          }
          break;
        default:
          if (touched_set) break;
          named_set(doc, e);
          touched_set = true;
          break;
      }
    }
    e.description = "random " + std::to_string(e.changes.size());
    return e;
  }

 private:
  edit::MoveNodes move(const edit::Document& doc, std::size_t count) {
    const Nodes& n = doc.model().nodes;
    edit::MoveNodes m;
    const std::size_t k = 1 + rng_() % std::max<std::size_t>(1, count / 4);
    std::vector<std::uint8_t> used(count, 0);
    std::uniform_real_distribution<double> d(-0.5, 0.5);
    for (std::size_t j = 0; j < k; ++j) {
      const std::uint32_t i = static_cast<std::uint32_t>(rng_() % count);
      if (used[i]) continue;
      used[i] = 1;
      m.nodes.push_back(NodeIndex(i));
      m.old_x.push_back(n.x[i]);
      m.old_y.push_back(n.y[i]);
      m.old_z.push_back(n.z[i]);
      m.new_x.push_back(n.x[i] + d(rng_));
      m.new_y.push_back(n.y[i] + d(rng_));
      m.new_z.push_back(n.z[i] + d(rng_));
    }
    return m;
  }

  edit::SetNodeFlags node_flags(const edit::Document& doc) {
    const Nodes& n = doc.model().nodes;
    edit::SetNodeFlags c;
    for (std::size_t i = 0; i < n.size(); ++i)
      if (rng_() % 5 == 0) {
        c.nodes.push_back(NodeIndex(static_cast<std::uint32_t>(i)));
        c.old_flags.push_back(n.flags[i]);
        c.new_flags.push_back(static_cast<std::uint8_t>(rng_() % 4));
      }
    return c;
  }

  edit::SetShellFlags shell_flags(const edit::Document& doc) {
    const Shells& s = doc.model().shells;
    edit::SetShellFlags c;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (rng_() % 7 == 0) {
        c.shells.push_back(ShellIndex(static_cast<std::uint32_t>(i)));
        c.old_flags.push_back(s.flags[i]);
        c.new_flags.push_back(static_cast<std::uint8_t>(rng_() % 4));  // deletes and restores too
      }
    return c;
  }

  // A few new nodes and shells on them (and on old nodes), with a move of an old node.
  void append(const edit::Document& doc, edit::Edit& e) {
    const Model& m = doc.model();
    edit::AppendNodes an;
    an.first = NodeIndex(static_cast<std::uint32_t>(m.nodes.size()));
    const std::size_t k = 1 + rng_() % 4;
    Label next = 1;
    for (Label l : m.nodes.label) next = std::max(next, l + 1);
    for (std::size_t j = 0; j < k; ++j) {
      an.label.push_back(next + static_cast<Label>(j));
      an.x.push_back(1000.0 + static_cast<double>(rng_() % 100));
      an.y.push_back(static_cast<double>(j));
      an.z.push_back(-3.25);
      an.flags.push_back(0);
    }
    edit::AppendShells as;
    as.first = ShellIndex(static_cast<std::uint32_t>(m.shells.size()));
    Label next_shell = 1;
    for (Label l : m.shells.label) next_shell = std::max(next_shell, l + 1);
    const std::uint32_t base = an.first.value;
    for (std::size_t j = 0; j + 1 < k; ++j) {
      const std::uint32_t a = base + static_cast<std::uint32_t>(j), b = a + 1, c = static_cast<std::uint32_t>(rng_() % base);
      as.nodes.push_back({a, b, c, c});
      as.label.push_back(next_shell + static_cast<Label>(j));
      as.part.push_back(0);
      as.type.push_back(ShellType::kTria3);
      as.flags.push_back(0);
      if (!m.shells.thickness.empty()) as.thickness.push_back({1.0, 1.0, 1.0, 1.0});
      if (!m.shells.offset.empty()) as.offset.push_back(0.0);
      if (!m.shells.midside.empty()) as.midside.push_back({kNoIndex, kNoIndex, kNoIndex, kNoIndex});
    }
    e.changes.push_back(std::move(an));
    if (!as.label.empty()) e.changes.push_back(std::move(as));
  }

  // Takes the last created shells and then the last created, unused nodes off the end.
  bool remove(const edit::Document& doc, edit::Edit& e) {
    const Model& m = doc.model();
    const auto& nc = doc.deck().source.node_cards;
    const auto& sc = doc.deck().source.shell_cards;
    std::size_t s_first = m.shells.size();
    while (s_first > 0 && !sc[s_first - 1].valid() && m.shells.size() - s_first < 3) --s_first;
    for (const auto& [name, set] : doc.named_sets())
      if (set.kind == edit::SetKind::kShells && !set.members.empty()) s_first = std::max<std::size_t>(s_first, set.members.back() + 1);
    std::vector<std::uint8_t> used(m.nodes.size(), 0);
    for (std::size_t s = 0; s < s_first; ++s)
      for (std::uint32_t i : m.shells.nodes[s]) used[i] = 1;
    for (const auto& [name, set] : doc.named_sets())
      if (set.kind == edit::SetKind::kNodes)
        for (std::uint32_t i : set.members) used[i] = 1;
    std::size_t n_first = m.nodes.size();
    while (n_first > 0 && !nc[n_first - 1].valid() && !used[n_first - 1]) --n_first;
    if (s_first == m.shells.size() && n_first == m.nodes.size()) return false;
    if (s_first < m.shells.size()) {
      edit::AppendShells as;
      as.remove = true;
      as.first = ShellIndex(static_cast<std::uint32_t>(s_first));
      for (std::size_t s = s_first; s < m.shells.size(); ++s) {
        as.nodes.push_back(m.shells.nodes[s]);
        as.label.push_back(m.shells.label[s]);
        as.part.push_back(m.shells.part[s]);
        as.type.push_back(m.shells.type[s]);
        as.flags.push_back(m.shells.flags[s]);
        if (!m.shells.thickness.empty()) as.thickness.push_back(m.shells.thickness[s]);
        if (!m.shells.offset.empty()) as.offset.push_back(m.shells.offset[s]);
        if (!m.shells.midside.empty()) as.midside.push_back(m.shells.midside[s]);
      }
      e.changes.push_back(std::move(as));
    }
    // Nodes used only by the shells just removed become free as well.
    std::vector<std::uint8_t> used_after(m.nodes.size(), 0);
    for (std::size_t s = 0; s < s_first; ++s)
      for (std::uint32_t i : m.shells.nodes[s]) used_after[i] = 1;
    for (const auto& [name, set] : doc.named_sets())
      if (set.kind == edit::SetKind::kNodes)
        for (std::uint32_t i : set.members) used_after[i] = 1;
    n_first = m.nodes.size();
    while (n_first > 0 && !nc[n_first - 1].valid() && !used_after[n_first - 1]) --n_first;
    if (n_first < m.nodes.size()) {
      edit::AppendNodes an;
      an.remove = true;
      an.first = NodeIndex(static_cast<std::uint32_t>(n_first));
      for (std::size_t i = n_first; i < m.nodes.size(); ++i) {
        an.label.push_back(m.nodes.label[i]);
        an.x.push_back(m.nodes.x[i]);
        an.y.push_back(m.nodes.y[i]);
        an.z.push_back(m.nodes.z[i]);
        an.flags.push_back(m.nodes.flags[i]);
      }
      e.changes.push_back(std::move(an));
    }
    return true;
  }

  void named_set(const edit::Document& doc, edit::Edit& e) {
    const std::string name = "set" + std::to_string(rng_() % 3);
    const auto kind = rng_() % 2 ? edit::SetKind::kNodes : edit::SetKind::kShells;
    if (doc.named_set(name) && rng_() % 3 == 0) {
      auto del = edit::delete_named_set_edit(doc, name);
      REQUIRE(del.ok());
      for (auto& c : del->changes) e.changes.push_back(std::move(c));
      return;
    }
    const std::size_t limit = kind == edit::SetKind::kNodes ? doc.model().nodes.size() : doc.model().shells.size();
    std::vector<std::uint32_t> members;
    for (int j = 0; j < 5; ++j) members.push_back(static_cast<std::uint32_t>(rng_() % limit));
    auto set = edit::set_named_set_edit(doc, name, kind, members);
    REQUIRE(set.ok());
    for (auto& c : set->changes) e.changes.push_back(std::move(c));
  }

  std::mt19937_64 rng_;
};

}  // namespace mw::test
