// Typed indices for the edit and selection APIs: a node index and a shell index are both dense
// 32-bit positions (model.h), but they must never be mixed up, least of all in the remaps that
// follow deletions. Each is a 4-byte trivially copyable value, so vectors of them can be
// written to the journal and compared bytewise. `.value` is the raw index; kNoIndex = none.
#pragma once

#include <compare>
#include <cstdint>
#include <limits>
#include <span>

namespace mw {

template <class Tag>
struct TypedIndex {
  std::uint32_t value = std::numeric_limits<std::uint32_t>::max();

  constexpr TypedIndex() = default;
  constexpr explicit TypedIndex(std::uint32_t v) : value(v) {}
  constexpr bool valid() const { return value != std::numeric_limits<std::uint32_t>::max(); }
  constexpr auto operator<=>(const TypedIndex&) const = default;
};

using NodeIndex = TypedIndex<struct NodeIndexTag>;
using ShellIndex = TypedIndex<struct ShellIndexTag>;

static_assert(sizeof(NodeIndex) == 4 && sizeof(ShellIndex) == 4);

// The raw indices behind a span of typed ones (same bytes), for kernels that take uint32.
template <class Tag>
std::span<const std::uint32_t> raw(std::span<const TypedIndex<Tag>> s) {
  return {reinterpret_cast<const std::uint32_t*>(s.data()), s.size()};
}

}  // namespace mw
