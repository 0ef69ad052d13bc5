#include "core/io/abaqus/abaqus_syntax.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/base/byte_scan.h"
#include "core/io/deck.h"
#include "core/io/text_fields.h"

namespace mw::io::abaqus {

namespace {

bool is_blank_char(char c) { return c == ' ' || c == '\t' || c == '\r'; }

char upper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }

std::string_view strip_quotes(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') return s.substr(1, s.size() - 2);
  return s;
}

// A parameter never starts like a number, so a "continuation" line that does is a data line
// after a keyword line with a stray trailing comma.
bool looks_like_data(std::string_view line) {
  const std::string_view t = trim(line);
  if (t.empty()) return false;
  const char c = t.front();
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

}  // namespace

LineKind classify_line(std::string_view line) {
  std::size_t i = 0;
  while (i < line.size() && is_blank_char(line[i])) ++i;
  if (i == line.size()) return LineKind::kBlank;
  if (line[i] != '*') return LineKind::kData;
  if (i + 1 < line.size() && line[i + 1] == '*') return LineKind::kComment;
  return LineKind::kKeyword;
}

std::uint64_t next_keyword_line(std::string_view text, std::uint64_t pos) {
  const char* b = text.data();
  const std::uint64_t n = text.size();
  std::uint64_t p = pos;
  while (p < n) {
    const void* hit = std::memchr(b + p, '*', n - p);
    if (!hit) return n;
    const auto star = static_cast<std::uint64_t>(static_cast<const char*>(hit) - b);
    std::uint64_t start = star;
    while (start > pos && is_blank_char(b[start - 1])) --start;
    if (start == pos || b[start - 1] == '\n') {
      if (star + 1 < n && b[star + 1] == '*') {  // a comment line
        p = line_at(text, star).next;
        continue;
      }
      return start;
    }
    p = star + 1;  // a '*' inside a line
  }
  return n;
}

bool ends_with_comma(std::string_view line) {
  std::size_t e = line.size();
  while (e > 0 && is_blank_char(line[e - 1])) --e;
  return e > 0 && line[e - 1] == ',';
}

std::string normalize_name(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s)
    if (!is_blank_char(c)) out.push_back(upper(c));
  return out;
}

const Param* Keyword::find(std::string_view upper_name) const {
  for (const Param& p : params)
    if (p.name == upper_name) return &p;
  return nullptr;
}

std::string_view Keyword::value(std::string_view upper_name) const {
  const Param* p = find(upper_name);
  return p ? std::string_view(p->value) : std::string_view();
}

Result<Keyword> parse_keyword(std::string_view text, std::uint64_t begin, const std::string& file) {
  Keyword kw;
  kw.begin = begin;
  std::uint64_t pos = begin;
  bool first = true;
  // A keyword line has a bounded number of continuation lines; this also bounds the work on
  // hostile input made of thousands of comma-terminated lines.
  constexpr int kMaxContinuations = 256;
  for (int line_no = 0; line_no <= kMaxContinuations; ++line_no) {
    const LineSpan ls = line_at(text, pos);
    const std::string_view line = text.substr(ls.begin, ls.end - ls.begin);
    std::size_t i = 0;
    if (first) {
      while (i < line.size() && is_blank_char(line[i])) ++i;
      ++i;  // the '*'
    }
    // Split at commas outside double quotes.
    bool quoted = false;
    std::size_t seg = i;
    bool name_done = !first;
    for (std::size_t k = i; k <= line.size(); ++k) {
      if (k < line.size() && line[k] == '"') quoted = !quoted;
      if (k < line.size() && (quoted || line[k] != ',')) continue;
      const std::string_view part = line.substr(seg, k - seg);
      if (!name_done) {
        kw.name = normalize_name(part);
        kw.display = "*" + std::string(trim(part));
        name_done = true;
      } else if (!trim(part).empty()) {
        Param p;
        const std::size_t eq = part.find('=');
        p.name = normalize_name(part.substr(0, eq));
        if (eq != std::string_view::npos) {
          p.has_value = true;
          p.value = std::string(strip_quotes(trim(part.substr(eq + 1))));
        }
        std::size_t lead = 0;
        while (lead < part.size() && is_blank_char(part[lead])) ++lead;
        p.column = static_cast<int>(seg + lead) + 1;
        p.line_delta = line_no;
        kw.params.push_back(std::move(p));
      }
      seg = k + 1;
    }
    if (quoted)
      return error_at(ErrorCode::kParse, "unbalanced double quote in keyword line", file, text, ls.begin,
                      kw.display);
    first = false;
    pos = ls.next;
    if (!ends_with_comma(line) || pos >= text.size()) break;
    // Only a plain line continues a keyword line (not another keyword, nor data).
    const LineSpan nx = line_at(text, pos);
    const std::string_view next = text.substr(nx.begin, nx.end - nx.begin);
    if (classify_line(next) != LineKind::kData || looks_like_data(next)) break;
  }
  kw.end = pos;
  return kw;
}

void split_fields(std::string_view line, std::vector<Field>& out) {
  out.clear();
  if (trim(line).empty()) return;
  std::size_t b = 0;
  while (true) {
    std::size_t e = line.find(',', b);
    const bool last = e == std::string_view::npos;
    if (last) e = line.size();
    std::size_t tb = b, te = e;
    while (tb < te && is_blank_char(line[tb])) ++tb;
    while (te > tb && is_blank_char(line[te - 1])) --te;
    out.push_back(Field{line.substr(tb, te - tb), static_cast<std::uint32_t>(tb)});
    if (last) break;
    b = e + 1;
  }
}

bool parse_label(std::string_view field, Label& out) {
  // Fast path: trimmed plain digits (nearly every label); anything else takes the full parser.
  if (!field.empty() && field.size() <= 9) {
    Label v = 0;
    bool digits = true;
    for (char c : field) {
      if (c < '0' || c > '9') {
        digits = false;
        break;
      }
      v = v * 10 + (c - '0');
    }
    if (digits) {
      out = v;
      return v >= 1;
    }
  }
  std::int64_t v = 0;
  if (!parse_int(field, v)) return false;
  if (v < 1 || v > std::numeric_limits<std::int32_t>::max()) return false;
  out = v;
  return true;
}

std::string label_problem(std::string_view field) {
  if (number_problem(field, true) == "is out of range")
    return "is out of range (labels are positive 32-bit integers)";
  return "is not a positive 32-bit integer";
}

std::string real_problem(std::string_view field) {
  return quote_excerpt(field) + " " + std::string(number_problem(field, false));
}

bool parse_finite_real(std::string_view field, double& out) {
  return parse_real(field, out) && std::isfinite(out);
}

ElementTypeInfo element_type_info(std::string_view t) {
  struct Entry {
    std::string_view name;
    ElementTypeInfo info;
  };
  using S = ShellType;
  // Shells and membranes Meshwright edits: corners first, then mid-side nodes.
  static constexpr std::array<Entry, 27> kShells = {{
      {"S4", {4, true, S::kQuad4, 4}},     {"S4R", {4, true, S::kQuadR, 4}},
      {"S4R5", {4, true, S::kQuadR, 4}},   {"S4RS", {4, true, S::kQuadR, 4}},
      {"S4RSW", {4, true, S::kQuadR, 4}},  {"S4T", {4, true, S::kQuad4, 4}},
      {"S4RT", {4, true, S::kQuadR, 4}},   {"S3", {3, true, S::kTria3, 3}},
      {"S3R", {3, true, S::kTriaR, 3}},    {"S3RS", {3, true, S::kTriaR, 3}},
      {"S3T", {3, true, S::kTria3, 3}},    {"S3RT", {3, true, S::kTriaR, 3}},
      {"STRI3", {3, true, S::kTria3, 3}},  {"M3D4", {4, true, S::kQuad4, 4}},
      {"M3D4R", {4, true, S::kQuadR, 4}},  {"M3D3", {3, true, S::kTria3, 3}},
      {"S8R", {8, true, S::kQuad8, 4}},    {"S8", {8, true, S::kQuad8, 4}},
      {"S8R5", {8, true, S::kQuad8, 4}},   {"S8RT", {8, true, S::kQuad8, 4}},
      {"M3D8", {8, true, S::kQuad8, 4}},   {"M3D8R", {8, true, S::kQuad8, 4}},
      {"S6", {6, true, S::kTria6, 3}},     {"STRI65", {6, true, S::kTria6, 3}},
      {"M3D6", {6, true, S::kTria6, 3}},   {"S6R", {6, true, S::kTria6, 3}},
      {"S8T", {8, true, S::kQuad8, 4}},
  }};
  for (const Entry& e : kShells)
    if (e.name == t) return e.info;
  // Other elements with a known node count, so that a complete line ending with a comma does
  // not swallow the next record.
  static constexpr std::array<std::pair<std::string_view, int>, 48> kOthers = {{
      {"C3D4", 4},   {"C3D4H", 4},   {"C3D6", 6},    {"C3D8", 8},    {"C3D8R", 8},   {"C3D8I", 8},
      {"C3D8H", 8},  {"C3D8RH", 8},  {"C3D10", 10},  {"C3D10M", 10}, {"C3D10H", 10}, {"C3D15", 15},
      {"C3D20", 20}, {"C3D20R", 20}, {"C3D20H", 20}, {"SC6R", 6},    {"SC8R", 8},    {"B31", 2},
      {"B31H", 2},   {"B32", 3},     {"B33", 2},     {"B21", 2},     {"B22", 3},     {"T3D2", 2},
      {"T3D3", 3},   {"T2D2", 2},    {"SPRINGA", 2}, {"SPRING1", 1}, {"SPRING2", 2}, {"DASHPOTA", 2},
      {"DASHPOT1", 1}, {"DASHPOT2", 2}, {"MASS", 1}, {"ROTARYI", 1}, {"CONN3D2", 2}, {"R3D4", 4},
      {"R3D3", 3},   {"RB3D2", 2},   {"CPS4", 4},    {"CPE4", 4},    {"CAX4", 4},    {"CPS3", 3},
      {"CPE3", 3},   {"CAX3", 3},    {"CPS8", 8},    {"CPE8", 8},    {"S9R5", 9},    {"GAPUNI", 2},
  }};
  for (const auto& [name, n] : kOthers)
    if (name == t) return ElementTypeInfo{n, false, ShellType::kQuad4, 0, name == "CONN3D2"};
  return ElementTypeInfo{};
}

const char* default_type_name(ShellType t) {
  switch (t) {
    case ShellType::kQuad4: return "S4";
    case ShellType::kQuadR: return "S4R";
    case ShellType::kTria3: return "S3";
    case ShellType::kTriaR: return "S3R";
    case ShellType::kQuad8: return "S8R";
    case ShellType::kTria6: return "S6";
  }
  return "S4";
}

int LineCounter::line_at(std::uint64_t offset) {
  offset = std::min<std::uint64_t>(offset, text_.size());
  if (offset < pos_) {
    pos_ = 0;
    line_ = 1;
  }
  const char* p = text_.data() + pos_;
  const char* end = text_.data() + offset;
  line_ += static_cast<int>(count_byte(p, end, '\n'));
  pos_ = offset;
  return line_;
}

int LineCounter::column_at(std::uint64_t offset) const {
  offset = std::min<std::uint64_t>(offset, text_.size());
  if (offset == 0) return 1;
  const std::size_t nl = text_.rfind('\n', offset - 1);
  return static_cast<int>(offset - (nl == std::string_view::npos ? 0 : nl + 1)) + 1;
}

Error error_at(ErrorCode code, std::string message, const std::string& file, std::string_view text,
               std::uint64_t offset, std::string keyword) {
  const LineColumn lc = line_column_at(text, offset);
  return make_error(code, std::move(message), file, lc.line, lc.column, std::move(keyword));
}

std::string quote_name_if_needed(std::string_view name) {
  const bool plain = !name.empty() && std::none_of(name.begin(), name.end(), [](char c) {
    return c == ' ' || c == ',' || c == '=' || c == '\t' || c == '*';
  });
  if (plain) return std::string(name);
  return "\"" + std::string(name) + "\"";
}

void append_real(std::string& out, double v) {
  if (v == 0.0) {  // also turns -0 into 0
    out += '0';
    return;
  }
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  if (r.ptr - buf <= kMaxRealChars) {
    out.append(buf, r.ptr);
    return;
  }
  // Too wide for CalculiX: the most significant digits that fit.
  const int n = format_real_fit(v, kMaxRealChars, buf);
  out.append(buf, static_cast<std::size_t>(n));
}

std::string shortest_real(double v) {
  std::string s;
  append_real(s, v);
  return s;
}

void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace mw::io::abaqus
