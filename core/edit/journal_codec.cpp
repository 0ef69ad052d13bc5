// The journal's Edit payload codec (docs/journal.md, "Edit payload"): encode_edit and
// decode_edit (journal.h), and the encoder the writer frames records around
// (detail/journal_payload.h). Decoding treats the bytes as hostile: every read is bounded by
// the bytes left and every count and index by the deck's nodes and shells.
#include <algorithm>
#include <array>
#include <bit>
#include <optional>
#include <string>

#include "core/edit/detail/journal_payload.h"
#include "core/edit/journal.h"

namespace mw::edit {

// The format is little-endian; every supported host is. A big-endian port swaps in put/get.
static_assert(std::endian::native == std::endian::little, "journal codec assumes a little-endian host");

namespace detail {
namespace {

constexpr std::uint32_t kMaxDescriptionBytes = 1u << 16;
constexpr std::uint32_t kMaxSetNameBytes = 4096;

constexpr std::uint8_t kTagMove = 1, kTagNodeFlags = 2, kTagShellFlags = 3, kTagAppendNodes = 4,
                       kTagAppendShells = 5, kTagNamedSet = 6;
constexpr std::uint8_t kHasThickness = 1, kHasOffset = 2, kHasMidside = 4;
constexpr std::uint8_t kMaxShellType = static_cast<std::uint8_t>(ShellType::kTria6);

// --- encoding --------------------------------------------------------------------------------

// Raw bytes of a vector of trivially copyable values (doubles keep their bits, NaN payloads too).
template <class T>
void put_array(PayloadWriter& w, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  w.bytes(v.data(), v.size() * sizeof(T));
}
// A u32 count, then the elements (index lists, set members, texts).
template <class T>
void put_counted(PayloadWriter& w, const std::vector<T>& v) {
  put<std::uint32_t>(w, static_cast<std::uint32_t>(v.size()));
  put_array(w, v);
}
void put_counted(PayloadWriter& w, const std::string& t) {
  put<std::uint32_t>(w, static_cast<std::uint32_t>(t.size()));
  w.bytes(t.data(), t.size());
}
// The head AppendNodes and AppendShells share: tag, first index, remove flag, count.
void put_append_head(PayloadWriter& w, std::uint8_t tag, std::uint32_t first, bool remove, std::size_t count) {
  put<std::uint8_t>(w, tag);
  put<std::uint32_t>(w, first);
  put<std::uint8_t>(w, remove ? 1 : 0);
  put<std::uint32_t>(w, static_cast<std::uint32_t>(count));
}

// --- decoding --------------------------------------------------------------------------------

// Bounded reader over one payload: every read checks the bytes left, every count is checked
// before a vector of that size is made. The first failure sticks; later reads return zeros.
class PayloadReader {
 public:
  explicit PayloadReader(std::span<const std::uint8_t> bytes) : p_(bytes) {}

  std::uint64_t offset() const { return at_; }
  std::uint64_t left() const { return p_.size() - at_; }
  const std::optional<Error>& error() const { return error_; }

  void fail(const std::string& what) {
    if (!error_) error_ = make_error(ErrorCode::kParse, what + " (payload byte " + std::to_string(at_) + ")");
  }

  template <class T>
  T scalar(const char* field) {
    if (error_) return T{};
    if (left() < sizeof(T)) {
      fail(std::string(field) + ": the payload ends early");
      return T{};
    }
    T v = get<T>(p_.data() + at_);
    at_ += sizeof(T);
    return v;
  }

  // A count of elements of `elem_bytes` each that must still fit in the payload and stay at
  // most `bound` (the deck's nodes or shells); 0 on an error.
  std::uint32_t count(const char* field, std::uint64_t elem_bytes, std::uint64_t bound) {
    const std::uint32_t n = scalar<std::uint32_t>(field);
    if (error_) return 0;
    if (n > bound) {
      fail(std::string(field) + " " + std::to_string(n) + " exceeds the bound " + std::to_string(bound));
      return 0;
    }
    if (elem_bytes > 0 && n > left() / elem_bytes) {
      fail(std::string(field) + " " + std::to_string(n) + " needs " + std::to_string(n * elem_bytes) +
           " bytes, the payload has " + std::to_string(left()) + " left");
      return 0;
    }
    return n;
  }

  template <class T>
  void array(const char* field, std::vector<T>& v, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (error_) return;
    if (n > left() / sizeof(T)) {
      fail(std::string(field) + ": the payload ends early");
      return;
    }
    v.resize(n);
    if (n) std::memcpy(v.data(), p_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
  }

  std::string text(const char* field, std::uint32_t max_bytes) {
    const std::uint32_t n = count(field, 1, max_bytes);
    if (error_) return {};
    std::string s(reinterpret_cast<const char*>(p_.data() + at_), n);
    at_ += n;
    return s;
  }

 private:
  std::span<const std::uint8_t> p_;
  std::uint64_t at_ = 0;
  std::optional<Error> error_;
};

template <class Index>
void check_indices(PayloadReader& r, const char* field, const std::vector<Index>& v, std::uint64_t bound) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    std::uint32_t raw_value;
    if constexpr (std::is_same_v<Index, std::uint32_t>) raw_value = v[k];
    else raw_value = v[k].value;
    if (raw_value >= bound) {
      r.fail(std::string(field) + "[" + std::to_string(k) + "] = " + std::to_string(raw_value) +
             " is not below " + std::to_string(bound));
      return;
    }
  }
}

// A u32 count, then that many indices below `bound`: the count is also checked against
// `elem_bytes` per index (the index and what the change stores for it later). Returns the count.
template <class Index>
std::uint32_t counted_indices(PayloadReader& r, const char* count_field, const char* field, std::vector<Index>& v,
                              std::uint64_t elem_bytes, std::uint64_t bound) {
  const std::uint32_t n = r.count(count_field, elem_bytes, bound);
  r.array(field, v, n);
  check_indices(r, field, v, bound);
  return n;
}

// The node indices of appended shells' corners or midside nodes: each below `nodes`
// (`kNoIndex` allowed where `none_allowed`: a midside node the shell does not have).
void check_shell_nodes(PayloadReader& r, const char* field, const std::vector<std::array<std::uint32_t, 4>>& v,
                       std::uint64_t nodes, bool none_allowed) {
  for (std::size_t k = 0; k < v.size() && !r.error(); ++k)
    for (std::uint32_t n : v[k])
      if (!(none_allowed && n == kNoIndex) && n >= nodes) {
        r.fail(std::string(field) + "[" + std::to_string(k) + "] = " + std::to_string(n) + " is not below " +
               std::to_string(nodes));
        break;
      }
}

// The index range of an AppendNodes or AppendShells change (`what`, of `items`): appending
// starts at most at the current count (`count`) and stays below kNoIndex; removing takes items
// that exist.
void check_append_range(PayloadReader& r, const char* what, const char* items, std::uint32_t first, std::uint32_t n,
                        bool remove, std::uint64_t count) {
  const std::uint64_t end = std::uint64_t{first} + n;
  if (!remove && (first > count || end > kNoIndex))
    r.fail(std::string(what) + " first " + std::to_string(first) + " is beyond the " + std::to_string(count) + " " +
           items + " there can be");
  if (remove && end > count)
    r.fail(std::string(what) + " removes " + items + " up to " + std::to_string(end) + ", beyond the " +
           std::to_string(count) + " there can be");
}

bool is_bool_byte(std::uint8_t b) { return b <= 1; }

}  // namespace

Status check_encodable(const Edit& e) {
  auto bad = [](const std::string& what) { return make_error(ErrorCode::kInvalidArgument, "journal: " + what); };
  if (e.description.size() > kMaxDescriptionBytes) return bad("edit description longer than 64 KiB");
  if (e.changes.size() > kNoIndex) return bad("too many changes in one edit");
  // Check every change first, so that nothing is appended on an error.
  for (const Change& c : e.changes) {
    Status ok = std::visit(
        [&](const auto& ch) -> Status {
          using T = std::decay_t<decltype(ch)>;
          if constexpr (std::is_same_v<T, MoveNodes>) {
            const std::size_t n = ch.nodes.size();
            if (ch.old_x.size() != n || ch.old_y.size() != n || ch.old_z.size() != n || ch.new_x.size() != n ||
                ch.new_y.size() != n || ch.new_z.size() != n)
              return bad("MoveNodes arrays of different lengths");
          } else if constexpr (std::is_same_v<T, SetNodeFlags>) {
            if (ch.old_flags.size() != ch.nodes.size() || ch.new_flags.size() != ch.nodes.size())
              return bad("SetNodeFlags arrays of different lengths");
          } else if constexpr (std::is_same_v<T, SetShellFlags>) {
            if (ch.old_flags.size() != ch.shells.size() || ch.new_flags.size() != ch.shells.size())
              return bad("SetShellFlags arrays of different lengths");
          } else if constexpr (std::is_same_v<T, AppendNodes>) {
            const std::size_t n = ch.label.size();
            if (ch.x.size() != n || ch.y.size() != n || ch.z.size() != n || ch.flags.size() != n)
              return bad("AppendNodes arrays of different lengths");
          } else if constexpr (std::is_same_v<T, AppendShells>) {
            const std::size_t n = ch.label.size();
            if (ch.nodes.size() != n || ch.part.size() != n || ch.type.size() != n || ch.flags.size() != n ||
                (!ch.thickness.empty() && ch.thickness.size() != n) || (!ch.offset.empty() && ch.offset.size() != n) ||
                (!ch.midside.empty() && ch.midside.size() != n))
              return bad("AppendShells arrays of different lengths");
          } else {
            if (ch.name.size() > kMaxSetNameBytes) return bad("named set name longer than 4096 bytes");
          }
          return ok_status();
        },
        c);
    if (!ok) return ok;
  }
  return ok_status();
}

void encode_body(const Edit& e, PayloadWriter& out) {
  put_counted(out, e.description);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(e.changes.size()));
  for (const Change& c : e.changes) {
    std::visit(
        [&](const auto& ch) {
          using T = std::decay_t<decltype(ch)>;
          if constexpr (std::is_same_v<T, MoveNodes>) {
            put<std::uint8_t>(out, kTagMove);
            put_counted(out, ch.nodes);
            put_array(out, ch.old_x);
            put_array(out, ch.old_y);
            put_array(out, ch.old_z);
            put_array(out, ch.new_x);
            put_array(out, ch.new_y);
            put_array(out, ch.new_z);
          } else if constexpr (std::is_same_v<T, SetNodeFlags>) {
            put<std::uint8_t>(out, kTagNodeFlags);
            put_counted(out, ch.nodes);
            put_array(out, ch.old_flags);
            put_array(out, ch.new_flags);
          } else if constexpr (std::is_same_v<T, SetShellFlags>) {
            put<std::uint8_t>(out, kTagShellFlags);
            put_counted(out, ch.shells);
            put_array(out, ch.old_flags);
            put_array(out, ch.new_flags);
          } else if constexpr (std::is_same_v<T, AppendNodes>) {
            put_append_head(out, kTagAppendNodes, ch.first.value, ch.remove, ch.label.size());
            put_array(out, ch.label);
            put_array(out, ch.x);
            put_array(out, ch.y);
            put_array(out, ch.z);
            put_array(out, ch.flags);
          } else if constexpr (std::is_same_v<T, AppendShells>) {
            put_append_head(out, kTagAppendShells, ch.first.value, ch.remove, ch.label.size());
            const std::uint8_t opt = (ch.thickness.empty() ? 0 : kHasThickness) | (ch.offset.empty() ? 0 : kHasOffset) |
                                     (ch.midside.empty() ? 0 : kHasMidside);
            put<std::uint8_t>(out, opt);
            put_array(out, ch.nodes);
            put_array(out, ch.label);
            put_array(out, ch.part);
            put_array(out, ch.type);
            put_array(out, ch.flags);
            put_array(out, ch.thickness);
            put_array(out, ch.offset);
            put_array(out, ch.midside);
          } else {
            put<std::uint8_t>(out, kTagNamedSet);
            put_counted(out, ch.name);
            put<std::uint8_t>(out, static_cast<std::uint8_t>(ch.kind));
            put<std::uint8_t>(out, ch.existed_before ? 1 : 0);
            put<std::uint8_t>(out, ch.exists_after ? 1 : 0);
            put_counted(out, ch.old_members);
            put_counted(out, ch.new_members);
          }
        },
        c);
  }
}

}  // namespace detail

using detail::PayloadReader;

Status encode_edit(const Edit& e, std::vector<std::uint8_t>& out) {
  if (Status s = detail::check_encodable(e); !s) return s;
  detail::PayloadWriter w;
  detail::encode_body(e, w);
  w.close_run();
  out.reserve(out.size() + w.total);
  w.each([&](const std::uint8_t* p, std::size_t n) { out.insert(out.end(), p, p + n); });
  return ok_status();
}

Result<Edit> decode_edit(std::span<const std::uint8_t> payload, std::uint64_t& max_nodes, std::uint64_t& max_shells) {
  using namespace detail;
  PayloadReader r(payload);
  Edit e;
  e.description = r.text("description length", kMaxDescriptionBytes);
  // Each change takes at least 5 bytes (a tag and a count).
  const std::uint32_t changes = r.count("change count", 5, kNoIndex);
  e.changes.reserve(changes);
  constexpr std::uint64_t kMaxIndexCount = kNoIndex;  // a new node or shell index must stay below kNoIndex
  for (std::uint32_t c = 0; c < changes && !r.error(); ++c) {
    const std::uint64_t change_at = r.offset();
    const std::uint8_t tag = r.scalar<std::uint8_t>("change tag");
    if (r.error()) break;
    switch (tag) {
      case kTagMove: {
        MoveNodes m;
        const std::uint32_t n =
            counted_indices(r, "MoveNodes node count", "MoveNodes nodes", m.nodes, 4 + 6 * 8, max_nodes);
        r.array("MoveNodes old_x", m.old_x, n);
        r.array("MoveNodes old_y", m.old_y, n);
        r.array("MoveNodes old_z", m.old_z, n);
        r.array("MoveNodes new_x", m.new_x, n);
        r.array("MoveNodes new_y", m.new_y, n);
        r.array("MoveNodes new_z", m.new_z, n);
        e.changes.emplace_back(std::move(m));
        break;
      }
      case kTagNodeFlags: {
        SetNodeFlags f;
        const std::uint32_t n =
            counted_indices(r, "SetNodeFlags node count", "SetNodeFlags nodes", f.nodes, 4 + 2, max_nodes);
        r.array("SetNodeFlags old_flags", f.old_flags, n);
        r.array("SetNodeFlags new_flags", f.new_flags, n);
        e.changes.emplace_back(std::move(f));
        break;
      }
      case kTagShellFlags: {
        SetShellFlags f;
        const std::uint32_t n =
            counted_indices(r, "SetShellFlags shell count", "SetShellFlags shells", f.shells, 4 + 2, max_shells);
        r.array("SetShellFlags old_flags", f.old_flags, n);
        r.array("SetShellFlags new_flags", f.new_flags, n);
        e.changes.emplace_back(std::move(f));
        break;
      }
      case kTagAppendNodes: {
        AppendNodes a;
        a.first = NodeIndex(r.scalar<std::uint32_t>("AppendNodes first"));
        const std::uint8_t remove = r.scalar<std::uint8_t>("AppendNodes remove");
        const std::uint32_t n = r.count("AppendNodes count", 8 + 3 * 8 + 1, kMaxIndexCount);
        if (r.error()) break;
        if (!is_bool_byte(remove)) r.fail("AppendNodes remove is " + std::to_string(remove) + ", not 0 or 1");
        a.remove = remove == 1;
        check_append_range(r, "AppendNodes", "nodes", a.first.value, n, a.remove, max_nodes);
        r.array("AppendNodes label", a.label, n);
        r.array("AppendNodes x", a.x, n);
        r.array("AppendNodes y", a.y, n);
        r.array("AppendNodes z", a.z, n);
        r.array("AppendNodes flags", a.flags, n);
        if (!a.remove) max_nodes = std::max(max_nodes, std::uint64_t{a.first.value} + n);
        e.changes.emplace_back(std::move(a));
        break;
      }
      case kTagAppendShells: {
        AppendShells a;
        a.first = ShellIndex(r.scalar<std::uint32_t>("AppendShells first"));
        const std::uint8_t remove = r.scalar<std::uint8_t>("AppendShells remove");
        const std::uint32_t n = r.count("AppendShells count", 16 + 8 + 4 + 1 + 1, kMaxIndexCount);
        const std::uint8_t opt = r.scalar<std::uint8_t>("AppendShells optional arrays");
        if (r.error()) break;
        if (!is_bool_byte(remove)) r.fail("AppendShells remove is " + std::to_string(remove) + ", not 0 or 1");
        if (opt & ~(kHasThickness | kHasOffset | kHasMidside)) r.fail("AppendShells optional arrays: unknown bits");
        a.remove = remove == 1;
        check_append_range(r, "AppendShells", "shells", a.first.value, n, a.remove, max_shells);
        r.array("AppendShells nodes", a.nodes, n);
        check_shell_nodes(r, "AppendShells nodes", a.nodes, max_nodes, false);
        r.array("AppendShells label", a.label, n);
        r.array("AppendShells part", a.part, n);
        r.array("AppendShells type", a.type, n);
        for (std::size_t k = 0; k < a.type.size() && !r.error(); ++k)
          if (static_cast<std::uint8_t>(a.type[k]) > kMaxShellType)
            r.fail("AppendShells type[" + std::to_string(k) + "] = " +
                   std::to_string(static_cast<unsigned>(a.type[k])) + " is no shell type");
        r.array("AppendShells flags", a.flags, n);
        if (opt & kHasThickness) r.array("AppendShells thickness", a.thickness, n);
        if (opt & kHasOffset) r.array("AppendShells offset", a.offset, n);
        if (opt & kHasMidside) {
          r.array("AppendShells midside", a.midside, n);
          check_shell_nodes(r, "AppendShells midside", a.midside, max_nodes, true);
        }
        if (!a.remove) max_shells = std::max(max_shells, std::uint64_t{a.first.value} + n);
        e.changes.emplace_back(std::move(a));
        break;
      }
      case kTagNamedSet: {
        SetNamedSet s;
        s.name = r.text("SetNamedSet name length", kMaxSetNameBytes);
        const std::uint8_t kind = r.scalar<std::uint8_t>("SetNamedSet kind");
        const std::uint8_t before = r.scalar<std::uint8_t>("SetNamedSet existed_before");
        const std::uint8_t after = r.scalar<std::uint8_t>("SetNamedSet exists_after");
        if (r.error()) break;
        if (kind > 1) r.fail("SetNamedSet kind is " + std::to_string(kind) + ", not 0 (nodes) or 1 (shells)");
        if (!is_bool_byte(before) || !is_bool_byte(after)) r.fail("SetNamedSet existed_before/exists_after not 0 or 1");
        s.kind = static_cast<SetKind>(kind);
        s.existed_before = before == 1;
        s.exists_after = after == 1;
        const std::uint64_t bound = s.kind == SetKind::kNodes ? max_nodes : max_shells;
        counted_indices(r, "SetNamedSet old member count", "SetNamedSet old members", s.old_members, 4, bound);
        counted_indices(r, "SetNamedSet new member count", "SetNamedSet new members", s.new_members, 4, bound);
        e.changes.emplace_back(std::move(s));
        break;
      }
      default:
        r.fail("change " + std::to_string(c) + " at payload byte " + std::to_string(change_at) + ": unknown kind " +
               std::to_string(tag));
    }
    if (r.error()) {
      Error err = *r.error();
      err.message = "change " + std::to_string(c) + ": " + err.message;
      return err;
    }
  }
  if (r.error()) return *r.error();
  if (r.left() != 0) return make_error(ErrorCode::kParse, std::to_string(r.left()) + " bytes after the last change");
  return e;
}

}  // namespace mw::edit
