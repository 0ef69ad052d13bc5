#include "core/io/lsdyna/lsdyna_format.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/io/lsdyna/lsdyna_elements.h"
#include "core/io/text_fields.h"

namespace mw::io::lsdyna {

namespace {

const FieldEdit* edit_for(std::span<const FieldEdit> edits, int k) {
  for (const FieldEdit& e : edits)
    if (e.field == k) return &e;
  return nullptr;
}

}  // namespace

Status check_model_arrays(const Model& m) {
  const std::size_t nn = m.nodes.size(), ns = m.shells.size();
  if (m.nodes.x.size() != nn || m.nodes.y.size() != nn || m.nodes.z.size() != nn || m.shells.nodes.size() != ns ||
      m.shells.part.size() != ns || m.shells.flags.size() != ns ||
      (!m.shells.thickness.empty() && m.shells.thickness.size() != ns) ||
      (!m.shells.offset.empty() && m.shells.offset.size() != ns) ||
      (!m.shells.midside.empty() && m.shells.midside.size() != ns))
    return make_error(ErrorCode::kInvalidArgument, "model arrays of different lengths");
  for (std::size_t e = 0; e < ns; ++e) {
    for (std::uint32_t i : m.shells.nodes[e])
      if (i >= nn) return make_error(ErrorCode::kInvalidArgument, "a shell names a node index out of range");
    if (!m.shells.midside.empty())
      for (std::uint32_t i : m.shells.midside[e])
        if (i != kNoIndex && i >= nn)
          return make_error(ErrorCode::kInvalidArgument, "a mid-side node index is out of range");
  }
  return ok_status();
}

bool rewrite_card(std::string_view line, CardLayout layout, CardFormat format, std::span<const FieldEdit> edits,
                  std::string& out) {
  out.clear();
  int last = -1;
  for (const FieldEdit& e : edits) last = std::max(last, e.field);
  if (has_comma(line)) {
    // Free format: the same commas, the edited fields' text between them.
    std::vector<std::string_view> pieces;
    for (std::size_t pos = 0;;) {
      const std::size_t c = line.find(',', pos);
      pieces.push_back(line.substr(pos, c == std::string_view::npos ? std::string_view::npos : c - pos));
      if (c == std::string_view::npos) break;
      pos = c + 1;
    }
    const std::size_t n = std::max(pieces.size(), static_cast<std::size_t>(last + 1));
    for (std::size_t k = 0; k < n; ++k) {
      if (k > 0) out += ',';
      if (const FieldEdit* e = edit_for(edits, static_cast<int>(k)))
        out += e->text;
      else if (k < pieces.size())
        out += pieces[k];
    }
    return true;
  }
  for (const FieldEdit& e : edits) {
    if (e.field < 0 || e.field >= static_cast<int>(layout.size())) return false;
    if (static_cast<int>(e.text.size()) > field_width(layout[static_cast<std::size_t>(e.field)], format)) return false;
  }
  std::size_t col = 0;
  for (std::size_t k = 0; k < layout.size(); ++k) {
    const std::size_t w = static_cast<std::size_t>(field_width(layout[k], format));
    const bool needed = static_cast<int>(k) < last;  // a later field is written
    if (const FieldEdit* e = edit_for(edits, static_cast<int>(k))) {
      append_right(out, e->text, static_cast<int>(w));
    } else if (col < line.size()) {
      const std::string_view keep = line.substr(col, w);
      out += keep;
      if (keep.size() < w && needed) out.append(w - keep.size(), ' ');
    } else if (needed) {
      out.append(w, ' ');
    }
    col += w;
    if (col >= line.size() && static_cast<int>(k) >= last) break;
  }
  if (col < line.size()) out += line.substr(col);
  return true;
}

std::string free_card(std::string_view line, CardLayout layout, CardFormat format, std::span<const FieldEdit> edits) {
  CardFields f;
  split_card(line, layout, format, f);
  std::vector<std::string> fields;
  for (std::size_t k = 0; k < layout.size(); ++k) {
    if (const FieldEdit* e = edit_for(edits, static_cast<int>(k)))
      fields.emplace_back(e->text);
    else
      fields.emplace_back(field_text(f, static_cast<int>(k)));
  }
  while (!fields.empty() && fields.back().empty()) fields.pop_back();
  std::string out;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (k > 0) out += ',';
    out += fields[k];
  }
  return out;
}

std::string label_text(Label v) { return std::to_string(v); }

bool label_fits(Label v, int width) {
  // Digits (and the sign) of v against the width, without formatting it: the exporter asks
  // this for every label.
  static constexpr Label kPow10[] = {1,
                                     10,
                                     100,
                                     1'000,
                                     10'000,
                                     100'000,
                                     1'000'000,
                                     10'000'000,
                                     100'000'000,
                                     1'000'000'000,
                                     10'000'000'000,
                                     100'000'000'000,
                                     1'000'000'000'000,
                                     10'000'000'000'000,
                                     100'000'000'000'000,
                                     1'000'000'000'000'000,
                                     10'000'000'000'000'000,
                                     100'000'000'000'000'000,
                                     1'000'000'000'000'000'000};
  if (width <= 0) return false;
  if (v < 0) return width >= 20 || (width >= 2 && v > -kPow10[width - 1]);
  return width >= 19 || v < kPow10[width];
}

int id_width(CardFormat format) { return format == CardFormat::kLong ? 20 : format == CardFormat::kI10 ? 10 : 8; }
int coordinate_width(CardFormat format) { return format == CardFormat::kLong ? 20 : 16; }

namespace {

// Fields of fresh cards, formatted on the stack (the exporter writes millions of them): each
// card goes into a local buffer, right-aligned field by field, and is appended once.
// kCardRoom holds the widest card: ten labels of 20 columns, or reals of up to 48.
constexpr std::size_t kCardRoom = 512;

// Writes `n` bytes of `s` right-aligned in `width` columns at p (wider text as it is, as
// append_right does); returns the end.
inline char* put_right(char* p, const char* s, std::size_t n, int width) {
  if (n <= 32 && static_cast<int>(n) <= width && width <= 32) {
    // Blanks over 32 columns (the card buffer has room; later fields overwrite the excess).
    std::memset(p, ' ', 32);
    copy_short(p + width - n, s, n);
    return p + width;
  }
  if (static_cast<int>(n) < width) {
    const std::size_t pad = static_cast<std::size_t>(width) - n;
    std::memset(p, ' ', pad);
    p += pad;
  }
  std::memcpy(p, s, n);
  return p + n;
}

inline char* put_label(char* p, Label v, int width) {
  if (v >= 0 && width >= 1 && width <= 18 && label_fits(v, width)) {
    // Digits written backwards from the field's end, two at a time from a table (half the
    // dependent divisions), blanks before them: no copy.
    static constexpr char kPairs[] =
        "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
        "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
        "8081828384858687888990919293949596979899";
    char* end = p + width;
    std::memset(p, ' ', 32);  // as put_right: the card buffer has room
    auto u = static_cast<std::uint64_t>(v);
    while (u >= 100) {
      end -= 2;
      std::memcpy(end, kPairs + 2 * (u % 100), 2);
      u /= 100;
    }
    if (u >= 10) {
      end -= 2;
      std::memcpy(end, kPairs + 2 * u, 2);
    } else {
      *--end = static_cast<char>('0' + u);
    }
    return p + width;
  }
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return put_right(p, buf, static_cast<std::size_t>(r.ptr - buf), width);
}

inline char* put_real(char* p, double v, int width) {
  char buf[64];
  const int n = format_real_fit(std::isfinite(v) ? v : 0.0, std::clamp(width, 1, 48), buf);
  return put_right(p, buf, static_cast<std::size_t>(n), width);
}

inline void append_line(std::string& out, const char* line, char* end, std::string_view eol) {
  out.append(line, static_cast<std::size_t>(end - line));
  out.append(eol);
}

}  // namespace

void append_node_card(std::string& out, Label label, double x, double y, double z, CardFormat format,
                      std::string_view eol) {
  const int wi = id_width(format), wr = coordinate_width(format);
  char line[kCardRoom];
  char* p = put_label(line, label, wi);
  p = put_real(p, x, wr);
  p = put_real(p, y, wr);
  p = put_real(p, z, wr);
  append_line(out, line, p, eol);
}

void append_shell_card(std::string& out, Label eid, Label pid, const std::array<Label, 4>& nodes,
                       const std::array<Label, 4>* midside, CardFormat format, std::string_view eol) {
  const int w = id_width(format);
  char line[kCardRoom];
  char* p = put_label(line, eid, w);
  p = put_label(p, pid, w);
  for (Label n : nodes) p = put_label(p, n, w);
  if (midside != nullptr)
    for (Label n : *midside) p = put_label(p, n, w);
  append_line(out, line, p, eol);
}

void append_real_card(std::string& out, std::span<const double> values, CardFormat format, std::string_view eol) {
  const int w = coordinate_width(format);
  char line[kCardRoom];
  char* p = line;
  for (double v : values) {
    if (static_cast<std::size_t>(p - line) + 96 > sizeof line) {  // more values than a card holds
      out.append(line, static_cast<std::size_t>(p - line));
      p = line;
    }
    p = put_real(p, v, w);
  }
  append_line(out, line, p, eol);
}

std::string node_comment(CardFormat format, std::string_view eol) {
  const int wi = id_width(format), wr = coordinate_width(format);
  std::string s = "$#";
  append_right(s, "nid", wi - 2);
  for (const char* n : {"x", "y", "z"}) append_right(s, n, wr);
  s += eol;
  return s;
}

std::string shell_comment(CardFormat format, std::string_view eol) {
  const int w = id_width(format);
  std::string s = "$#";
  append_right(s, "eid", w - 2);
  for (const char* n : {"pid", "n1", "n2", "n3", "n4"}) append_right(s, n, w);
  s += eol;
  return s;
}

std::string_view format_suffix(CardFormat format, CardFormat deck_format) {
  if (format == deck_format) return "";
  switch (format) {
    case CardFormat::kLong: return " +";
    case CardFormat::kI10: return " %";
    case CardFormat::kStandard: return " -";
  }
  return "";
}

}  // namespace mw::io::lsdyna
