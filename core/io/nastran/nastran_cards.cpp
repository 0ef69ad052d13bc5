#include "core/io/nastran/nastran_cards.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "core/base/byte_scan.h"
#include "core/io/text_lines.h"
#include "core/io/text_fields.h"

namespace mw::io::nastran {


static bool is_blank_char(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// trim() for field slices, inlined: the lexer calls it for every field. An 8-column field is
// trimmed a word at a time (blanks found by a zero-byte test on the XOR with spaces).
static inline std::string_view trim_field(std::string_view s) {
#if defined(MW_BYTE_SCAN_SSE2)
  // A 16-column field (large format): one 16-byte compare against blanks.
  if (s.size() == 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s.data()));
    const unsigned data = ~static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_set1_epi8(' ')))) & 0xFFFFu;
    if (data == 0) return s.substr(0, 0);
    const std::size_t b = static_cast<std::size_t>(std::countr_zero(data));
    const std::size_t e = 32 - static_cast<std::size_t>(std::countl_zero(data));
    const char first = s[b], last = s[e - 1];
    if (first != '\t' && first != '\r' && last != '\t' && last != '\r') return s.substr(b, e - b);
  }
#endif
  if (s.size() == 8) {
    std::uint64_t x;
    std::memcpy(&x, s.data(), 8);
    const std::uint64_t y = x ^ 0x2020202020202020ull;  // zero where a space is
    constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7Full;
    const std::uint64_t blank = ~(((y & kLow7) + kLow7) | y | kLow7);  // 0x80 in each space byte
    const std::uint64_t data = ~blank & 0x8080808080808080ull;
    if (data == 0) return s.substr(0, 0);
    // Byte order of memcpy: the first character is the lowest byte on little-endian machines.
    if constexpr (std::endian::native == std::endian::little) {
      const std::size_t b = static_cast<std::size_t>(std::countr_zero(data)) / 8;
      const std::size_t e = 8 - static_cast<std::size_t>(std::countl_zero(data)) / 8;
      const char first = s[b], last = s[e - 1];
      if (first != '\t' && first != '\r' && last != '\t' && last != '\r') return s.substr(b, e - b);
    }
  }
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

// Which of ',', '$' and tab a line holds: quick_lex asks for the three on every line.
struct LineMarks {
  bool comma = false, dollar = false, tab = false;
};
// The line at `pos` (as line_at) and its marks, in one pass of 16 bytes a step.
static inline TextLine marked_line_at(std::string_view text, std::uint64_t pos, LineMarks& m) {
  const char* base = text.data();
  const char* p = base + std::min<std::uint64_t>(pos, text.size());
  const char* end = base + text.size();
  const char* nl = end;
  m = LineMarks{};
#if defined(MW_BYTE_SCAN_SSE2)
  const __m128i newline = _mm_set1_epi8('\n'), comma = _mm_set1_epi8(','), dollar = _mm_set1_epi8('$'),
                tab = _mm_set1_epi8('\t');
  for (; end - p >= 16; p += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const unsigned n = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, newline)));
    // Marks of the bytes before the newline only.
    const unsigned below = n == 0 ? 0xFFFFu : (n & (0u - n)) - 1u;
    m.comma = m.comma || (static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, comma))) & below) != 0;
    m.dollar = m.dollar || (static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, dollar))) & below) != 0;
    m.tab = m.tab || (static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, tab))) & below) != 0;
    if (n != 0) {
      nl = p + std::countr_zero(n);
      break;
    }
  }
  if (nl == end)
#endif
    for (; p < end; ++p) {
      if (*p == '\n') {
        nl = p;
        break;
      }
      m.comma = m.comma || *p == ',';
      m.dollar = m.dollar || *p == '$';
      m.tab = m.tab || *p == '\t';
    }
  const std::uint64_t b = std::min<std::uint64_t>(pos, text.size());
  std::uint64_t e = static_cast<std::uint64_t>(nl - base);
  const std::uint64_t next = e < text.size() ? e + 1 : e;
  if (e > b && text[e - 1] == '\r') --e;
  return {text.substr(b, e - b), b, next};
}

// Index of the first a or b in s, or npos.
static inline std::size_t find_first_of2(std::string_view s, char a, char b) {
  const char* p = s.data();
  const char* end = p + s.size();
#if defined(MW_BYTE_SCAN_SSE2)
  const __m128i va = _mm_set1_epi8(a), vb = _mm_set1_epi8(b);
  for (; end - p >= 16; p += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const int mask = _mm_movemask_epi8(_mm_or_si128(_mm_cmpeq_epi8(v, va), _mm_cmpeq_epi8(v, vb)));
    if (mask != 0) return static_cast<std::size_t>(p - s.data()) + static_cast<std::size_t>(__builtin_ctz(mask));
  }
#endif
  for (; p < end; ++p)
    if (*p == a || *p == b) return static_cast<std::size_t>(p - s.data());
  return std::string_view::npos;
}

LineKind classify_line(std::string_view line) {
  if (line.empty()) return LineKind::kBlank;
  const char c = line[0];
  if (c == '$') return LineKind::kBlank;
  if (c == '+' || c == '*' || c == ',') return LineKind::kContinuation;
  if (is_blank_char(c)) {
    std::size_t i = 1;
    while (i < line.size() && is_blank_char(line[i])) ++i;
    if (i == line.size() || line[i] == '$') return LineKind::kBlank;
    return LineKind::kContinuation;
  }
  return LineKind::kStart;
}

bool continues_by_marker(std::string_view prev, std::string_view line) {
  if (prev.size() <= 72 || prev.find(',') != std::string_view::npos ||
      prev.find('\t') != std::string_view::npos)
    return false;
  std::string_view marker = prev.substr(72, 8);
  const std::size_t dollar = marker.find('$');
  if (dollar != std::string_view::npos) marker = marker.substr(0, dollar);
  marker = trim(marker);
  if (marker.empty() || marker[0] == '+' || marker[0] == '*') return false;
  return iequals(marker, trim(line.substr(0, 8)));
}

CardExtent card_extent(std::string_view text, std::uint64_t begin) { return card_extent(text, line_at(text, begin)); }

CardExtent card_extent(std::string_view text, const TextLine& first, TextLine* after) {
  CardExtent x;
  x.end = first.next;
  x.next = text.size();
  std::uint32_t seen = 1;
  std::string_view prev = first.text;
  std::uint64_t pos = first.next;
  while (pos < text.size()) {
    const TextLine l = line_at(text, pos);
    const LineKind kind = classify_line(l.text);
    if (kind == LineKind::kStart && !continues_by_marker(prev, l.text)) {
      x.next = l.begin;
      if (after) *after = l;
      break;
    }
    ++seen;
    pos = l.next;
    if (kind == LineKind::kBlank) continue;
    x.end = l.next;
    x.lines = seen;
    prev = l.text;
  }
  x.skipped = seen;
  return x;
}

std::uint64_t card_end(std::string_view text, std::uint64_t begin, std::uint32_t* lines) {
  const CardExtent x = card_extent(text, begin);
  if (lines) *lines = x.lines;
  return x.end;
}

void LexedCard::clear() {
  name_len = 0;
  large = false;
  format = FieldFormat::kSmall;
  begin = end = 0;
  fields.clear();
  lines.clear();
  if (!expanded.empty()) expanded.clear();
}

static char upper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }

// Upper-cases `tok` (trimmed) into buf, dropping a trailing '*'.
static std::string_view store_name(std::string_view tok, char (&buf)[16], bool* large) {
  tok = trim_field(tok);
  bool star = false;
  if (!tok.empty() && tok.back() == '*') {
    star = true;
    tok.remove_suffix(1);
    tok = trim_field(tok);
  }
  const std::size_t n = tok.size() < sizeof(buf) - 1 ? tok.size() : sizeof(buf) - 1;
  for (std::size_t i = 0; i < n; ++i) buf[i] = upper(tok[i]);
  buf[n] = '\0';
  if (large) *large = star;
  return {buf, n};
}

std::string_view card_name_of(std::string_view line, char (&buf)[16], bool* large) {
  // Same rule as lex_card: a comma anywhere before a '$' comment makes the line free format.
  // The first '$' or ',' in one pass: a ',' first is a free-format line's separator; a '$'
  // first ends the line before any ','.
  const std::size_t stop_at = find_first_of2(line, '$', ',');
  if (stop_at != std::string_view::npos) {
    if (line[stop_at] == ',') return store_name(line.substr(0, stop_at), buf, large);
    line = line.substr(0, stop_at);
  }
  std::size_t stop = line.size() < 8 ? line.size() : 8;
  for (std::size_t i = 0; i < stop; ++i) {
    if (line[i] == '\t') {
      stop = i;
      break;
    }
  }
  return store_name(line.substr(0, stop), buf, large);
}

// Byte index in `src` of the character shown at tab-expanded column `col`.
static std::uint32_t byte_column(std::string_view src, std::uint32_t col) {
  std::uint32_t c = 0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (c >= col) return static_cast<std::uint32_t>(i);
    c = src[i] == '\t' ? (c / 8 + 1) * 8 : c + 1;
  }
  return static_cast<std::uint32_t>(src.size()) + (col > c ? col - c : 0);
}

void expand_tabs(std::string_view src, std::string& out) {
  out.clear();
  out.reserve(src.size() + 32);
  for (char c : src) {
    if (c == '\t') {
      out.append(8 - out.size() % 8, ' ');
    } else {
      out.push_back(c);
    }
  }
}

static void pad_fields(std::vector<Field>& fields, std::size_t multiple) {
  const std::size_t n = (fields.size() + multiple - 1) / multiple * multiple;
  fields.resize(n);
}

void lex_card(std::string_view text, std::uint64_t begin, std::uint64_t end, LexedCard& out) {
  out.clear();
  out.begin = begin;
  out.end = end;
  std::uint64_t pos = begin;
  std::uint32_t line_index = 0;
  bool first = true;
  while (pos < end && pos < text.size()) {
    const TextLine l = line_at(text, pos);
    pos = l.next;
    const std::uint32_t idx = line_index++;
    if (classify_line(l.text) == LineKind::kBlank && !first) continue;
    CardLine cl;
    cl.begin = l.begin;
    cl.length = static_cast<std::uint32_t>(l.text.size());
    cl.line_in_card = idx;
    std::string_view content = l.text;
    const std::size_t dollar = content.find('$');
    if (dollar != std::string_view::npos) {
      cl.comment = static_cast<std::uint32_t>(dollar);
      content = content.substr(0, dollar);
    }
    const std::string_view original = content;
    const bool free = content.find(',') != std::string_view::npos;
    if (!free && content.find('\t') != std::string_view::npos) {
      out.expanded.emplace_back();
      expand_tabs(content, out.expanded.back());
      content = out.expanded.back();
      cl.tabs = true;
    }
    bool large_line = false;
    if (first) {
      // The rule of card_name_of, on the line already cut at '$' and tab-expanded.
      const std::string_view tok = free ? content.substr(0, content.find(',')) : content.substr(0, 8);
      const std::string_view nm = store_name(tok, out.name_buf, &out.large);
      out.name_len = static_cast<std::uint8_t>(nm.size());
      large_line = out.large;
      out.format = free ? FieldFormat::kFree : (out.large ? FieldFormat::kLarge : FieldFormat::kSmall);
    } else {
      large_line = !content.empty() && content[0] == '*';
    }
    cl.format = free ? FieldFormat::kFree : (large_line ? FieldFormat::kLarge : FieldFormat::kSmall);
    const std::size_t slots = large_line ? 4 : 8;
    pad_fields(out.fields, slots);
    const auto li = static_cast<std::uint32_t>(out.lines.size());
    out.lines.push_back(cl);
    first = false;
    if (!free) {
      if (content.size() > kFixedColumns) content = content.substr(0, kFixedColumns);
      const std::uint8_t w = large_line ? 16 : 8;
      const std::size_t base = out.fields.size();
      out.fields.resize(base + slots);
      for (std::size_t i = 0; i < slots; ++i) {
        Field& f = out.fields[base + i];
        f.line = li;
        f.column = static_cast<std::uint32_t>(8 + i * w);
        f.byte_column = cl.tabs ? byte_column(original, f.column) : f.column;
        f.width = w;
        f.present = f.column < content.size();
        if (f.present) {
          f.text = content.substr(f.column, w);
          f.value = trim_field(f.text);
        }
      }
      continue;
    }
    // Free format: every (slots + 2) tokens form one logical line: a name or marker, the data
    // fields, and a trailing continuation marker.
    const std::size_t group = slots + 2;
    std::size_t tok_index = 0, start = 0;
    while (start <= content.size()) {
      std::size_t comma = content.find(',', start);
      if (comma == std::string_view::npos) comma = content.size();
      const std::size_t r = tok_index % group;
      if (r == 0 && tok_index > 0) pad_fields(out.fields, slots);
      if (r != 0 && r != group - 1) {
        Field f;
        f.text = content.substr(start, comma - start);
        f.value = trim_field(f.text);
        f.line = li;
        f.column = f.byte_column = static_cast<std::uint32_t>(start);
        f.present = true;
        out.fields.push_back(f);
      }
      ++tok_index;
      start = comma + 1;
    }
  }
}

// Pads the quick fields to a multiple of `multiple` with blanks (pad_fields); false when that
// passes kQuickFields.
static bool pad_quick(QuickFields& q, std::size_t multiple) {
  const std::size_t n = (q.count + multiple - 1) / multiple * multiple;
  if (n > kQuickFields) return false;
  for (std::size_t k = q.count; k < n; ++k) q.value[k] = {};
  q.count = n;
  return true;
}

// lex_card's rules for the lines it accepts (no tab, no '$', no line inside the card that
// lex_card would skip), with values only and no allocation.
bool quick_lex(std::string_view text, std::uint64_t begin, std::uint64_t end, QuickFields& out) {
  out.count = 0;
  std::uint64_t pos = begin;
  bool first = true, card_large = false;
  while (pos < end && pos < text.size()) {
    LineMarks marks;
    const TextLine l = marked_line_at(text, pos, marks);
    pos = l.next;
    const std::string_view content = l.text;
    if (marks.dollar || marks.tab) return false;
    const bool free = marks.comma;
    if (!first && classify_line(content) == LineKind::kBlank) return false;
    bool large_line = false;
    if (first) {
      // store_name's rule: a '*' after the name (trailing blanks dropped) marks large field.
      std::string_view tok = free ? content.substr(0, content.find(',')) : content.substr(0, 8);
      while (!tok.empty() && (tok.back() == ' ' || tok.back() == '\t' || tok.back() == '\r')) tok.remove_suffix(1);
      card_large = !tok.empty() && tok.back() == '*';
      large_line = card_large;
    } else {
      large_line = !content.empty() && content[0] == '*';
    }
    first = false;
    const std::size_t slots = large_line ? 4 : 8;
    if (!pad_quick(out, slots)) return false;
    if (!free) {
      if (out.count + slots > kQuickFields) return false;
      const std::string_view fixed = content.substr(0, std::min(content.size(), kFixedColumns));
      const std::size_t w = large_line ? 16 : 8;
      for (std::size_t i = 0; i < slots; ++i) {
        const std::size_t column = 8 + i * w;
        out.value[out.count + i] = column < fixed.size() ? trim_field(fixed.substr(column, w)) : std::string_view();
      }
      out.count += slots;
      continue;
    }
    const std::size_t group = slots + 2;
    std::size_t tok_index = 0, start = 0;
    while (start <= content.size()) {
      std::size_t comma = start;  // free fields are short: a byte loop, not a call per field
      while (comma < content.size() && content[comma] != ',') ++comma;
      const std::size_t r = tok_index % group;
      if (r == 0 && tok_index > 0 && !pad_quick(out, slots)) return false;
      if (r != 0 && r != group - 1) {
        if (out.count >= kQuickFields) return false;
        out.value[out.count++] = trim_field(content.substr(start, comma - start));
      }
      ++tok_index;
      start = comma + 1;
    }
  }
  return true;
}

std::string describe_field(std::size_t k, const char* what) {
  std::string s = what;
  s += " (field " + std::to_string(k % 8 + 2);
  if (k >= 8) s += " of continuation " + std::to_string(k / 8);
  s += ")";
  return s;
}

}  // namespace mw::io::nastran
