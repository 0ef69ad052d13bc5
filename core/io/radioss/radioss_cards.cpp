#include "core/io/radioss/radioss_cards.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>

#include "core/base/compiler.h"
#include "core/io/text_fields.h"

namespace mw::io::radioss {

LineKind classify_line(std::string_view line) {
  if (line.empty()) return LineKind::kBlank;
  const char c = line[0];
  if (c == '/') return LineKind::kKeyword;
  if (c == '$') return LineKind::kComment;
  if (c == '#') {
    // Directives are "#include" followed by a blank and "#enddata"; "#includes" is a comment.
    if (istarts_with(line, "#include") && line.size() > 8 && (line[8] == ' ' || line[8] == '\t'))
      return LineKind::kInclude;
    if (istarts_with(line, "#enddata") && is_blank(line.substr(8))) return LineKind::kEndData;
    return LineKind::kComment;
  }
  return is_blank(line) ? LineKind::kBlank : LineKind::kData;
}

std::string_view include_target(std::string_view line, std::size_t& column) {
  std::size_t b = 8;
  while (b < line.size() && (line[b] == ' ' || line[b] == '\t')) ++b;
  std::size_t e = line.size();
  while (e > b && (line[e - 1] == ' ' || line[e - 1] == '\t' || line[e - 1] == '\r')) --e;
  if (e - b >= 2 && ((line[b] == '"' && line[e - 1] == '"') || (line[b] == '\'' && line[e - 1] == '\''))) {
    ++b;
    --e;
  }
  column = b;
  return line.substr(b, e - b);
}

Field fixed_field(std::string_view line, std::size_t col, std::size_t width) {
  if (col >= line.size()) return {};
  return Field{line.substr(col, width), true};
}

namespace {

// The field scanners run several times per card line; keep them inlined into the card parsers.

MW_ALWAYS_INLINE bool blank_char(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// First non-blank byte of [b, e). Fixed-format fields are right-aligned, so most of a card
// is leading blanks: skip them eight at a time.
MW_ALWAYS_INLINE const char* skip_blanks(const char* b, const char* e) {
  constexpr std::uint64_t kEightBlanks = 0x2020202020202020ull;
  while (e - b >= 8) {
    std::uint64_t w;
    std::memcpy(&w, b, 8);
    if (w != kEightBlanks) break;
    b += 8;
  }
  while (b < e && blank_char(*b)) ++b;
  return b;
}

MW_ALWAYS_INLINE const char* trim_end(const char* b, const char* e) {
  while (e > b && blank_char(e[-1])) --e;
  return e;
}

enum class Num : std::uint8_t { kBlank, kOk, kBad };

// One trim and one conversion per field. Integer fields hold at most 10 digits, so a plain
// digit loop cannot overflow; the rare real forms std::from_chars does not take ("+1.",
// "1.0D-3") go through parse_real.
MW_ALWAYS_INLINE Num scan_int(std::string_view f, std::int64_t& out) {
  const char* b = skip_blanks(f.data(), f.data() + f.size());
  const char* e = trim_end(b, f.data() + f.size());
  if (b == e) return Num::kBlank;
  const bool neg = *b == '-';
  if (*b == '+' || *b == '-') ++b;
  if (b == e || e - b > 18) return Num::kBad;
  std::uint64_t v = 0;
  for (; b < e; ++b) {
    const unsigned d = static_cast<unsigned char>(*b) - unsigned{'0'};
    if (d > 9) return Num::kBad;
    v = v * 10 + d;
  }
  out = neg ? -static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v);
  return Num::kOk;
}

MW_ALWAYS_INLINE Num scan_real(std::string_view f, double& out) {
  const char* b = skip_blanks(f.data(), f.data() + f.size());
  const char* e = trim_end(b, f.data() + f.size());
  if (b == e) return Num::kBlank;
  const auto r = std::from_chars(b, e, out);
  if (r.ec == std::errc() && r.ptr == e) return std::isfinite(out) ? Num::kOk : Num::kBad;
  return parse_real(std::string_view(b, static_cast<std::size_t>(e - b)), out) && std::isfinite(out)
             ? Num::kOk
             : Num::kBad;
}

// Column of the first non-blank character of a field, for error messages.
std::size_t first_char_column(std::string_view line, std::size_t col, std::size_t width) {
  const std::size_t end = std::min(line.size(), col + width);
  const char* p = skip_blanks(line.data() + col, line.data() + end);
  return p == line.data() + end ? col : static_cast<std::size_t>(p - line.data());
}

// A field for a message: at most 80 characters, control and non-ASCII bytes escaped.
std::string quoted(std::string_view s) { return quote_excerpt(trim(s)); }

// "<name>: '<text>' is out of range" (or not an integer, not a number, not finite).
std::string bad_number(const char* name, std::string_view field, bool integer) {
  return std::string(name) + ": " + quoted(field) + " " + std::string(number_problem(trim(field), integer));
}

std::string columns(std::size_t col, std::size_t width) {
  return " (columns " + std::to_string(col + 1) + "-" + std::to_string(col + width) + ")";
}


}  // namespace

bool blank_line(std::string_view line) {
  return skip_blanks(line.data(), line.data() + line.size()) == line.data() + line.size();
}

bool read_id_field(std::string_view line, std::size_t col, const char* name, Label& out, CardError& err) {
  const Field f = fixed_field(line, col, kIntWidth);
  if (!f.present) {
    err = {col, std::string("card ends before field ") + name + columns(col, kIntWidth)};
    return false;
  }
  std::int64_t v = 0;
  switch (scan_int(f.text, v)) {
    case Num::kBlank:
      err = {col, std::string(name) + " is blank" + columns(col, kIntWidth)};
      return false;
    case Num::kBad:
      err = {first_char_column(line, col, kIntWidth), bad_number(name, f.text, true)};
      return false;
    case Num::kOk:
      break;
  }
  if (v <= 0) {
    err = {first_char_column(line, col, kIntWidth),
           std::string(name) + " must be a positive id, not " + quoted(f.text)};
    return false;
  }
  out = v;
  return true;
}

bool read_optional_int(std::string_view line, std::size_t col, const char* name, Label& out, CardError& err) {
  const Field f = fixed_field(line, col, kIntWidth);
  out = 0;
  if (!f.present) return true;
  std::int64_t v = 0;
  const Num n = scan_int(f.text, v);
  if (n == Num::kBad) {
    err = {first_char_column(line, col, kIntWidth), bad_number(name, f.text, true)};
    return false;
  }
  if (n == Num::kOk) out = v;
  return true;
}

bool read_real_field(std::string_view line, std::size_t col, const char* name, bool required, double& out,
                     CardError& err) {
  const Field f = fixed_field(line, col, kRealWidth);
  out = 0;
  if (!f.present) {
    if (!required) return true;
    err = {col, std::string("card ends before field ") + name + columns(col, kRealWidth)};
    return false;
  }
  const Num n = scan_real(f.text, out);
  if (n == Num::kBad) {
    err = {first_char_column(line, col, kRealWidth), bad_number(name, f.text, false)};
    out = 0;
    return false;
  }
  if (n == Num::kBlank) out = 0;
  return true;
}

bool parse_node_card(std::string_view line, NodeCard& out, CardError& err) {
  static constexpr const char* kNames[3] = {"Xc", "Yc", "Zc"};
  if (!read_id_field(line, 0, "node_ID", out.label, err)) return false;
  for (int k = 0; k < 3; ++k)
    if (!read_real_field(line, kNodeCoordColumn + kRealWidth * static_cast<std::size_t>(k), kNames[k], true,
                         out.xyz[k], err))
      return false;
  return true;
}

bool parse_shell_card(std::string_view line, bool tria, ShellCard& out, CardError& err) {
  static constexpr const char* kNames[4] = {"node_ID1", "node_ID2", "node_ID3", "node_ID4"};
  if (!read_id_field(line, 0, tria ? "tria_ID" : "shell_ID", out.label, err)) return false;
  const int n = tria ? 3 : 4;
  for (int k = 0; k < n; ++k)
    if (!read_id_field(line, kIntWidth * static_cast<std::size_t>(k + 1), kNames[k], out.nodes[k], err))
      return false;
  if (tria) out.nodes[3] = out.nodes[2];
  return read_real_field(line, kShellThickColumn, "Thick", false, out.thick, err);
}

namespace {

using Group = ElementFamily::Group;
constexpr std::array<ElementFamily, 10> kFamilies = {{
    {"BRICK", 8, 4, false, Group::kSolid},  // nodes 5-8 are 0 for tetrahedral formulations
    {"TETRA4", 4, 4, false, Group::kSolid},
    {"TETRA10", 10, 4, true, Group::kSolid},  // may degenerate to 4-9 nodes
    {"PENTA6", 6, 6, false, Group::kSolid},
    {"BEAM", 3, 2, false, Group::kBeam},      // node 3 orients the section, optional
    {"SPRING", 6, 2, false, Group::kSpring},  // nodes 3-6 for multi-node spring types
    {"RIVET", 2, 2, false, Group::kSpring},
    {"TRUSS", 2, 2, false, Group::kTruss},
    {"QUAD", 4, 4, false, Group::k2d},
    {"TRIA", 3, 3, false, Group::k2d},
}};
constexpr std::array<std::string_view, 3> kRigid = {"RBODY", "RBE2", "RBE3"};

}  // namespace

namespace {

struct MaterialLaw {
  std::string_view law, name, alias;
};
constexpr MaterialLaw kMaterialLaws[] = {
    {"LAW1", "ELAST", ""},         {"LAW2", "PLAS_JOHNS", "PLAS_ZERIL"}, {"LAW4", "HYD_JCOOK", ""},
    {"LAW13", "RIGID", ""},        {"LAW27", "PLAS_BRIT", ""},           {"LAW36", "PLAS_TAB", ""},
    {"LAW44", "COWPER", ""},       {"LAW60", "PLAS_T3", ""},
};

bool same_upper(std::string_view a, std::string_view b) {
  if (a.size() != b.size() || a.empty()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const char c = a[i] >= 'a' && a[i] <= 'z' ? static_cast<char>(a[i] - 'a' + 'A') : a[i];
    if (c != b[i]) return false;
  }
  return true;
}

}  // namespace

int find_material_law(std::string_view name) {
  for (std::size_t i = 0; i < std::size(kMaterialLaws); ++i) {
    const MaterialLaw& l = kMaterialLaws[i];
    if (same_upper(name, l.law) || same_upper(name, l.name) || same_upper(name, l.alias)) return static_cast<int>(i);
  }
  return -1;
}

std::string_view material_law_name(int law) {
  return law >= 0 && law < static_cast<int>(std::size(kMaterialLaws)) ? kMaterialLaws[law].law : std::string_view("?");
}

int find_element_family(std::string_view name) {
  for (std::size_t i = 0; i < kFamilies.size(); ++i)
    if (iequals(name, kFamilies[i].keyword)) return static_cast<int>(i);
  return -1;
}

const ElementFamily& element_family(int index) { return kFamilies[static_cast<std::size_t>(index)]; }

int find_rigid_family(std::string_view name) {
  for (std::size_t i = 0; i < kRigid.size(); ++i)
    if (iequals(name, kRigid[i])) return static_cast<int>(i);
  return -1;
}

std::string_view rigid_family_name(int index) { return kRigid[static_cast<std::size_t>(index)]; }

bool parse_element_nodes(std::string_view line, bool skip_id, const ElementFamily& family, Label* out,
                         int& count, CardError& err) {
  static constexpr const char* kNames[10] = {"node_ID1", "node_ID2", "node_ID3", "node_ID4", "node_ID5",
                                             "node_ID6", "node_ID7", "node_ID8", "node_ID9", "node_ID10"};
  count = 0;
  const std::size_t first = skip_id ? kIntWidth : 0;
  for (int k = 0; k < family.node_fields; ++k) {
    const std::size_t col = first + kIntWidth * static_cast<std::size_t>(k);
    Label v = 0;
    if (k < family.required) {
      if (!read_id_field(line, col, kNames[k], v, err)) return false;
    } else {
      if (!read_optional_int(line, col, kNames[k], v, err)) return false;
      if (v <= 0) continue;
    }
    out[count++] = v;
  }
  return true;
}

bool put_int(std::string& line, std::size_t col, std::size_t width, Label value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  const std::size_t n = static_cast<std::size_t>(r.ptr - buf);
  if (n > width) return false;
  if (line.size() < col + width) line.resize(col + width, ' ');
  std::fill_n(line.begin() + static_cast<std::ptrdiff_t>(col), width - n, ' ');
  std::memcpy(line.data() + col + width - n, buf, n);
  return true;
}

void put_real(std::string& line, std::size_t col, double value) {
  char buf[kRealWidth];
  const std::size_t n = static_cast<std::size_t>(format_real_fit(value, static_cast<int>(kRealWidth), buf));
  if (line.size() < col + kRealWidth) line.resize(col + kRealWidth, ' ');
  std::fill_n(line.begin() + static_cast<std::ptrdiff_t>(col), kRealWidth - n, ' ');
  std::memcpy(line.data() + col + kRealWidth - n, buf, n);
}

}  // namespace mw::io::radioss
