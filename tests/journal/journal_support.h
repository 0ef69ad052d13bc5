// Shared by test_journal and journal_crash_child: the seeded generator of random steps both
// processes take identically on an edit::Document, and bitwise comparison of edits and models.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <unordered_set>
#include <vector>

#include "core/edit/document.h"
#include "core/edit/edit.h"
#include "core/edit/journal.h"
#include "core/model/model.h"

namespace mw::test {

inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

inline bool same_change(const edit::Change& a, const edit::Change& b) {
  using namespace edit;
  if (a.index() != b.index()) return false;
  if (const auto* m = std::get_if<MoveNodes>(&a)) {
    const auto& n = std::get<MoveNodes>(b);
    return same_bytes(m->nodes, n.nodes) && same_bits(m->old_x, n.old_x) && same_bits(m->old_y, n.old_y) &&
           same_bits(m->old_z, n.old_z) && same_bits(m->new_x, n.new_x) && same_bits(m->new_y, n.new_y) &&
           same_bits(m->new_z, n.new_z);
  }
  if (const auto* f = std::get_if<SetNodeFlags>(&a)) {
    const auto& g = std::get<SetNodeFlags>(b);
    return same_bytes(f->nodes, g.nodes) && f->old_flags == g.old_flags && f->new_flags == g.new_flags;
  }
  if (const auto* f = std::get_if<SetShellFlags>(&a)) {
    const auto& g = std::get<SetShellFlags>(b);
    return same_bytes(f->shells, g.shells) && f->old_flags == g.old_flags && f->new_flags == g.new_flags;
  }
  if (const auto* p = std::get_if<AppendNodes>(&a)) {
    const auto& q = std::get<AppendNodes>(b);
    return p->first == q.first && p->remove == q.remove && p->label == q.label && same_bits(p->x, q.x) &&
           same_bits(p->y, q.y) && same_bits(p->z, q.z) && p->flags == q.flags;
  }
  if (const auto* p = std::get_if<AppendShells>(&a)) {
    const auto& q = std::get<AppendShells>(b);
    return p->first == q.first && p->remove == q.remove && same_bytes(p->nodes, q.nodes) && p->label == q.label &&
           p->part == q.part && p->type == q.type && p->flags == q.flags && same_bytes(p->thickness, q.thickness) &&
           same_bits(p->offset, q.offset) && same_bytes(p->midside, q.midside);
  }
  const auto& s = std::get<SetNamedSet>(a);
  const auto& t = std::get<SetNamedSet>(b);
  return s.name == t.name && s.kind == t.kind && s.existed_before == t.existed_before &&
         s.exists_after == t.exists_after && s.old_members == t.old_members && s.new_members == t.new_members;
}

inline bool same_edit(const edit::Edit& a, const edit::Edit& b) {
  if (a.description != b.description || a.changes.size() != b.changes.size()) return false;
  for (std::size_t k = 0; k < a.changes.size(); ++k)
    if (!same_change(a.changes[k], b.changes[k])) return false;
  return true;
}

inline double bits(std::uint64_t b) { return std::bit_cast<double>(b); }

// One edit holding every change kind, with doubles whose bits a text round trip would lose.
inline edit::Edit every_kind_edit() {
  using namespace edit;
  Edit e;
  e.description = "every change kind \xe2\x80\x94 with UTF-8";
  MoveNodes m;
  m.nodes = {NodeIndex(0), NodeIndex(999), NodeIndex(17)};
  m.old_x = {1.0, -0.0, bits(0x7ff8dead0000beefull)};  // a NaN with a payload
  m.old_y = {std::numeric_limits<double>::denorm_min(), 1e308, -1e-308};
  m.old_z = {std::numeric_limits<double>::infinity(), 0.1, 1.0 / 3.0};
  m.new_x = {2.0, 0.0, 3.5};
  m.new_y = {-std::numeric_limits<double>::infinity(), bits(0x0000000000000001ull), 7.0};
  m.new_z = {std::nextafter(1.0, 2.0), -2.5, 1e-300};
  e.changes.emplace_back(m);
  e.changes.emplace_back(SetNodeFlags{{NodeIndex(3), NodeIndex(4)}, {0, kNodeLocked}, {kNodeSelected, 0}});
  e.changes.emplace_back(SetShellFlags{{ShellIndex(799)}, {0}, {kShellDeleted | kShellSelected}});
  AppendNodes an;
  an.first = NodeIndex(1000);
  an.label = {5000000001, -7};
  an.x = {1.5, bits(0xfff0000000000001ull)};
  an.y = {2.5, -0.0};
  an.z = {3.5, 4.5};
  an.flags = {0, kNodeLocked};
  e.changes.emplace_back(an);
  AppendShells as;
  as.first = ShellIndex(800);
  as.nodes = {{1000, 1001, 3, 3}, {0, 1, 2, 4}};
  as.label = {9000000000, 42};
  as.part = {0, 3};
  as.type = {ShellType::kTria3, ShellType::kQuad8};
  as.flags = {0, kShellSelected};
  as.thickness = {{1.0, 1.0, 1.0, std::numeric_limits<double>::quiet_NaN()}, {2.0, 2.1, 2.2, 2.3}};
  as.offset = {std::numeric_limits<double>::quiet_NaN(), 0.25};
  as.midside = {{kNoIndex, kNoIndex, kNoIndex, kNoIndex}, {5, 6, 7, 1001}};
  e.changes.emplace_back(as);
  AppendNodes removed = an;
  removed.remove = true;
  e.changes.emplace_back(removed);
  e.changes.emplace_back(SetNamedSet{"left door", SetKind::kNodes, false, true, {}, {1, 2, 3, 999}});
  e.changes.emplace_back(SetNamedSet{"", SetKind::kShells, true, false, {0, 799}, {}});
  return e;
}

// Positions (bits), node flags and shell flags equal.
inline bool same_state(const Model& a, const Model& b) {
  return same_bits(a.nodes.x, b.nodes.x) && same_bits(a.nodes.y, b.nodes.y) && same_bits(a.nodes.z, b.nodes.z) &&
         a.nodes.flags == b.nodes.flags && a.shells.flags == b.shells.flags;
}

// One step of a random editing session: an edit to apply, or an undo, or a redo.
struct Step {
  edit::RecordKind kind = edit::RecordKind::kApply;
  edit::Edit edit;  // for kApply
};

// Seeded random steps: moves of random node sets (old sides from the document, new ones random
// offsets, so the bits are arbitrary), node and shell flag changes, composites, undo and redo
// mixed in. The same seed over the same document state gives the same steps.
class StepGenerator {
 public:
  explicit StepGenerator(std::uint64_t seed) : rng_(seed) {}

  template <class Doc>
  Step next(const Doc& doc) {
    Step s;
    const std::uint64_t r = rng_() % 100;
    if (r < 20 && doc.can_undo()) {
      s.kind = edit::RecordKind::kUndo;
      return s;
    }
    if (r < 30 && doc.can_redo()) {
      s.kind = edit::RecordKind::kRedo;
      return s;
    }
    const Model& m = doc.model();
    const std::uint64_t what = rng_() % 10;
    s.edit.description = "random step " + std::to_string(counter_++);
    if (what < 6 || what == 9) s.edit.changes.emplace_back(random_move(m));
    if (what >= 6 && what <= 8) s.edit.changes.emplace_back(node_flags(m));
    if (what == 8 || what == 9) s.edit.changes.emplace_back(shell_flags(m));
    return s;
  }

 private:
  std::vector<std::uint32_t> pick(std::size_t n, std::size_t max_count) {
    const std::size_t count = 1 + rng_() % std::max<std::size_t>(1, std::min(n, max_count));
    std::unordered_set<std::uint32_t> seen;
    std::vector<std::uint32_t> out;
    while (out.size() < count) {
      const auto k = static_cast<std::uint32_t>(rng_() % n);
      if (seen.insert(k).second) out.push_back(k);
    }
    return out;
  }
  edit::MoveNodes random_move(const Model& m) {
    edit::MoveNodes mv;
    std::uniform_real_distribution<double> d(-0.5, 0.5);
    for (std::uint32_t k : pick(m.nodes.size(), std::max<std::size_t>(1, m.nodes.size() / 20))) {
      mv.nodes.push_back(NodeIndex(k));
      mv.old_x.push_back(m.nodes.x[k]);
      mv.old_y.push_back(m.nodes.y[k]);
      mv.old_z.push_back(m.nodes.z[k]);
      mv.new_x.push_back(m.nodes.x[k] + d(rng_));
      mv.new_y.push_back(m.nodes.y[k] + d(rng_));
      mv.new_z.push_back(m.nodes.z[k] + d(rng_));
    }
    return mv;
  }
  edit::SetNodeFlags node_flags(const Model& m) {
    edit::SetNodeFlags f;
    for (std::uint32_t k : pick(m.nodes.size(), 500)) {
      f.nodes.push_back(NodeIndex(k));
      f.old_flags.push_back(m.nodes.flags[k]);
      f.new_flags.push_back(static_cast<std::uint8_t>(m.nodes.flags[k] ^ (1 + rng_() % 3)));  // selection/lock bits
    }
    return f;
  }
  edit::SetShellFlags shell_flags(const Model& m) {
    edit::SetShellFlags f;
    for (std::uint32_t k : pick(m.shells.size(), 500)) {
      f.shells.push_back(ShellIndex(k));
      f.old_flags.push_back(m.shells.flags[k]);
      f.new_flags.push_back(static_cast<std::uint8_t>(m.shells.flags[k] ^ kShellSelected));
    }
    return f;
  }

  std::mt19937_64 rng_;
  std::uint64_t counter_ = 0;
};

// Takes one step on a document; the error of apply/undo/redo otherwise.
template <class Doc>
Status take_step(Doc& doc, const Step& s) {
  switch (s.kind) {
    case edit::RecordKind::kApply: {
      auto r = doc.apply(s.edit);
      if (!r) return r.take_error();
      return ok_status();
    }
    case edit::RecordKind::kUndo: return doc.undo();
    case edit::RecordKind::kRedo: return doc.redo();
    case edit::RecordKind::kBase: break;
  }
  return make_error(ErrorCode::kInternal, "bad step");
}

}  // namespace mw::test
