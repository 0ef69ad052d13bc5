#include "core/io/lsdyna/lsdyna_cards.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/io/text_fields.h"

namespace mw::io::lsdyna {

int field_width(const FieldSpec& f, CardFormat format) {
  switch (format) {
    case CardFormat::kStandard: return f.width;
    case CardFormat::kLong: return 20;
    case CardFormat::kI10: return f.id8 ? 10 : f.width;
  }
  return f.width;
}

void split_card(std::string_view line, CardLayout layout, CardFormat format, CardFields& out) {
  const int n = static_cast<int>(std::min<std::size_t>(layout.size(), kMaxFields));
  out.count = 0;
  out.free = has_comma(line);
  if (out.free) {
    std::size_t pos = 0;
    for (int k = 0; k < n; ++k) {
      const std::size_t comma = line.find(',', pos);
      const std::size_t e = comma == std::string_view::npos ? line.size() : comma;
      out.text[k] = line.substr(pos, e - pos);
      out.column[k] = static_cast<std::uint32_t>(pos + 1);
      out.width[k] = static_cast<std::uint32_t>(e - pos);
      out.count = k + 1;
      if (comma == std::string_view::npos) break;
      pos = comma + 1;
    }
    return;
  }
  std::size_t col = 0;
  for (int k = 0; k < n && col < line.size(); ++k) {
    const std::size_t w = static_cast<std::size_t>(field_width(layout[k], format));
    out.text[k] = line.substr(col, w);
    out.column[k] = static_cast<std::uint32_t>(col + 1);
    out.width[k] = static_cast<std::uint32_t>(w);
    out.count = k + 1;
    col += w;
  }
}

static std::string folded(std::string_view s) {
  std::string f(s);
  for (char& c : f)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return f;
}

bool Parameters::define(std::string_view name, Parameter p, bool replace) {
  auto it = items_.find(name);
  if (it == items_.end()) {
    it = items_.emplace(std::string(name), p).first;
    auto [f, fresh] = folded_.emplace(folded(name), &it->second);
    if (!fresh) f->second = nullptr;  // ambiguous without case
    return true;
  }
  if (replace) it->second = p;
  return false;
}

const Parameter* Parameters::find(std::string_view name) const {
  auto it = items_.find(name);
  if (it != items_.end()) return &it->second;
  // The manual treats names as case-sensitive, but decks written by hand mix cases; a
  // unique case-insensitive match is accepted rather than failing the whole deck.
  auto f = folded_.find(folded(name));
  return f != folded_.end() ? f->second : nullptr;
}

std::string_view field_text(const CardFields& f, int k) {
  if (k < 0 || k >= f.count) return {};
  return trim(f.text[k]);
}

// "&name" or "-&name": the referenced numeric value, if any.
static FieldStatus reference_value(std::string_view s, const Parameters* params, double& out) {
  bool negative = false;
  if (s.size() >= 2 && s[0] == '-' && s[1] == '&') {
    negative = true;
    s.remove_prefix(1);
  }
  if (s.empty() || s[0] != '&') return FieldStatus::kBad;
  const std::string_view name = trim(s.substr(1));
  if (name.empty()) return FieldStatus::kBad;
  const Parameter* p = params ? params->find(name) : nullptr;
  if (p == nullptr || (p->type != 'R' && p->type != 'I')) return FieldStatus::kUnresolved;
  out = negative ? -p->value : p->value;
  return FieldStatus::kValue;
}

FieldStatus read_int_slow(std::string_view s, const Parameters* params, std::int64_t& out) {
  if (parse_int(s, out)) {
    // Labels stay within +-1e18 (more digits than any field holds), so label arithmetic
    // elsewhere (ranges, "maximum + 1") cannot overflow.
    return out > -kMaxInteger && out < kMaxInteger ? FieldStatus::kValue : FieldStatus::kBad;
  }
  double v = 0;
  const FieldStatus st = reference_value(s, params, v);
  if (st != FieldStatus::kValue) return st;
  // Only an integral value that fits a label is an integer.
  if (!(std::fabs(v) < static_cast<double>(kMaxInteger)) || v != std::floor(v)) return FieldStatus::kBad;
  out = static_cast<std::int64_t>(v);
  return FieldStatus::kValue;
}

FieldStatus read_real_slow(std::string_view s, const Parameters* params, double& out) {
  if (parse_real(s, out)) return FieldStatus::kValue;
  return reference_value(s, params, out);
}

void append_right(std::string& out, std::string_view s, int width) {
  if (static_cast<int>(s.size()) < width) out.append(static_cast<std::size_t>(width) - s.size(), ' ');
  out.append(s);
}

std::string real_text(double v, int width) {
  char buf[64];
  width = std::clamp(width, 1, 48);
  const int n = format_real_fit(v, width, buf);
  return std::string(buf, static_cast<std::size_t>(n));
}

std::string real_text_exact(double v) { return real_text(v, 40); }

std::vector<std::string_view> option_words(std::string_view name, std::string_view base) {
  std::vector<std::string_view> words;
  std::string_view rest = name.substr(std::min(base.size(), name.size()));
  while (!rest.empty()) {
    if (rest[0] == '_') {
      rest.remove_prefix(1);
      continue;
    }
    const std::size_t e = std::min(rest.find('_'), rest.size());
    words.push_back(rest.substr(0, e));
    rest.remove_prefix(e);
  }
  return words;
}

}  // namespace mw::io::lsdyna
