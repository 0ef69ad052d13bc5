// Edits as values: inverse, size and what an edit touches (edit.h). Pure functions, no model.
#include "core/edit/edit.h"

#include <algorithm>
#include <span>
#include <type_traits>
#include <utility>

namespace mw::edit {

namespace {

template <class T>
std::size_t vector_bytes(const std::vector<T>& v) {
  return v.size() * sizeof(T);
}

Change inverse_change(const Change& c) {
  return std::visit(
      [](const auto& ch) -> Change {
        using T = std::decay_t<decltype(ch)>;
        T out = ch;
        if constexpr (std::is_same_v<T, MoveNodes>) {
          std::swap(out.old_x, out.new_x);
          std::swap(out.old_y, out.new_y);
          std::swap(out.old_z, out.new_z);
        } else if constexpr (std::is_same_v<T, SetNodeFlags> || std::is_same_v<T, SetShellFlags>) {
          std::swap(out.old_flags, out.new_flags);
        } else if constexpr (std::is_same_v<T, AppendNodes> || std::is_same_v<T, AppendShells>) {
          out.remove = !ch.remove;  // the data stays: an append's inverse takes the same entities off the end
        } else if constexpr (std::is_same_v<T, SetNamedSet>) {
          std::swap(out.existed_before, out.exists_after);
          std::swap(out.old_members, out.new_members);
        }
        return out;
      },
      c);
}

}  // namespace

Edit inverse(const Edit& e) {
  Edit out;
  out.description = e.description;
  out.changes.reserve(e.changes.size());
  for (auto it = e.changes.rbegin(); it != e.changes.rend(); ++it) out.changes.push_back(inverse_change(*it));
  return out;
}

std::size_t edit_bytes(const Edit& e) {
  std::size_t bytes = e.description.size();
  for (const Change& c : e.changes) {
    bytes += std::visit(
        [](const auto& ch) -> std::size_t {
          using T = std::decay_t<decltype(ch)>;
          if constexpr (std::is_same_v<T, MoveNodes>) {
            return vector_bytes(ch.nodes) + vector_bytes(ch.old_x) + vector_bytes(ch.old_y) + vector_bytes(ch.old_z) +
                   vector_bytes(ch.new_x) + vector_bytes(ch.new_y) + vector_bytes(ch.new_z);
          } else if constexpr (std::is_same_v<T, SetNodeFlags>) {
            return vector_bytes(ch.nodes) + vector_bytes(ch.old_flags) + vector_bytes(ch.new_flags);
          } else if constexpr (std::is_same_v<T, SetShellFlags>) {
            return vector_bytes(ch.shells) + vector_bytes(ch.old_flags) + vector_bytes(ch.new_flags);
          } else if constexpr (std::is_same_v<T, AppendNodes>) {
            return vector_bytes(ch.label) + vector_bytes(ch.x) + vector_bytes(ch.y) + vector_bytes(ch.z) +
                   vector_bytes(ch.flags);
          } else if constexpr (std::is_same_v<T, AppendShells>) {
            return vector_bytes(ch.nodes) + vector_bytes(ch.label) + vector_bytes(ch.part) + vector_bytes(ch.type) +
                   vector_bytes(ch.flags) + vector_bytes(ch.thickness) + vector_bytes(ch.offset) +
                   vector_bytes(ch.midside);
          } else {
            return ch.name.size() + vector_bytes(ch.old_members) + vector_bytes(ch.new_members);
          }
        },
        c);
  }
  return bytes;
}

std::vector<std::uint32_t> moved_nodes(const Edit& e) {
  std::vector<std::uint32_t> out;
  for (const Change& c : e.changes)
    if (const auto* m = std::get_if<MoveNodes>(&c)) {
      const std::span<const std::uint32_t> r = raw(std::span<const NodeIndex>(m->nodes));
      out.insert(out.end(), r.begin(), r.end());
    }
  // One MoveNodes is the common case; its nodes may already be ascending (relax gives them so).
  if (!std::is_sorted(out.begin(), out.end())) std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool changes_topology(const Edit& e) {
  for (const Change& c : e.changes) {
    if (const auto* a = std::get_if<AppendShells>(&c); a && !a->label.empty()) return true;
    // New or removed nodes change the node count every per-node topology row is sized by.
    if (const auto* a = std::get_if<AppendNodes>(&c); a && !a->label.empty()) return true;
    if (const auto* f = std::get_if<SetShellFlags>(&c)) {
      const std::size_t n = std::min(f->old_flags.size(), f->new_flags.size());
      for (std::size_t k = 0; k < n; ++k)
        if ((f->old_flags[k] ^ f->new_flags[k]) & kShellDeleted) return true;
    }
  }
  return false;
}

}  // namespace mw::edit
