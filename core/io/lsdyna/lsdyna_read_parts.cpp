// The smaller blocks of an LS-DYNA deck: *PARAMETER, *PART (and its option variants),
// *SECTION_SHELL and the element families other than shells. Read sequentially: they are
// a small share of any deck. Also the ReadContext helpers and parameter collection.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/io/lsdyna/lsdyna_elements.h"
#include "core/io/lsdyna/lsdyna_read.h"
#include "core/io/text_fields.h"

namespace mw::io::lsdyna {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string_view line_text(std::string_view text, std::uint64_t at) {
  const LineSpan ln = line_at(text, at);
  return text.substr(ln.begin, ln.end - ln.begin);
}

Issue block_issue(const Block& b, std::uint64_t offset, std::string message) {
  Issue is;
  is.file = b.file;
  is.offset = offset;
  is.keyword = keyword_label(b);
  is.message = std::move(message);
  return is;
}

// Cards after the id card of each part, by option (keyword manual, *PART).
struct PartOptions {
  bool known = true;
  bool inertia = false;    // 3 cards, a 4th when IRCS = 1
  bool composite = false;  // ply cards to the end of the block; no section
  int extra = 0;
};

PartOptions parse_part_options(std::string_view name) {
  PartOptions o;
  const std::vector<std::string_view> w = option_words(name, "PART");
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (w[i] == "INERTIA") {
      o.inertia = true;
      o.extra += 3;
    } else if (w[i] == "REPOSITION" || w[i] == "CONTACT" || w[i] == "PRINT") {
      o.extra += 1;
    } else if (w[i] == "ATTACHMENT" && i + 1 < w.size() && w[i + 1] == "NODES") {
      o.extra += 1;
      ++i;
    } else if (w[i] == "COMPOSITE" && i == 0) {
      o.composite = true;
    } else {
      o.known = false;
    }
  }
  return o;
}

// An optional id field: blank or 0 means none.
Label optional_label(const CardFields& f, int k, const Parameters& params) {
  std::int64_t v = 0;
  if (read_int(f, k, &params, v) == FieldStatus::kValue && v != 0) return v;
  return kNoLabel;
}

constexpr FieldSpec kExpressionCard[] = {{10, false, "prmr"}, {70, false, "expression"}};
constexpr FieldSpec kOneInt[] = {{10, false, "dflag"}};

}  // namespace

Issue field_issue(const Block& b, std::uint64_t line_offset, const CardFields& f, CardLayout layout, int k,
                  FieldStatus st, bool integer) {
  Issue is = block_issue(b, line_offset, {});
  const std::string name = k < static_cast<int>(layout.size()) ? layout[static_cast<std::size_t>(k)].name
                                                                : "field " + std::to_string(k + 1);
  std::uint32_t col = 1;
  if (k < f.count) {
    col = f.column[static_cast<std::size_t>(k)];
  } else if (f.free) {
    col = f.count > 0 ? f.column[static_cast<std::size_t>(f.count - 1)] + f.width[static_cast<std::size_t>(f.count - 1)] + 1 : 1;
  } else {
    for (int j = 0; j < k && j < static_cast<int>(layout.size()); ++j)
      col += static_cast<std::uint32_t>(field_width(layout[static_cast<std::size_t>(j)], b.format));
  }
  std::string where;
  if (f.free) {
    where = " (free-format field " + std::to_string(k + 1) + ")";
  } else if (k < static_cast<int>(layout.size())) {
    const int w = field_width(layout[static_cast<std::size_t>(k)], b.format);
    where = " (columns " + std::to_string(col) + "-" + std::to_string(col + static_cast<std::uint32_t>(w) - 1) + ")";
  }
  const std::string_view text = k < f.count ? trim(f.text[static_cast<std::size_t>(k)]) : std::string_view{};
  switch (st) {
    case FieldStatus::kBlank:
      is.message = k >= f.count ? "card ends before field " + name + where : "field " + name + where + " is blank";
      break;
    case FieldStatus::kBad:
      // "1e400" and 2^63 are out of range, "nan" not finite: number_problem tells them apart.
      is.message = "field " + name + where + ": " + quote_excerpt(text) + " " + std::string(number_problem(text, integer));
      break;
    case FieldStatus::kUnresolved:
      is.message = "field " + name + where + " refers to " + quote_excerpt(text) + ", which no *PARAMETER defines as a number";
      break;
    case FieldStatus::kValue: is.message = "field " + name + where; break;
  }
  is.column = col;
  return is;
}

Error ReadContext::error(const Issue& issue) const {
  const SourceFile& f = deck.source.files[issue.file];
  const LineColumn lc = line_column_at(f.view(), issue.offset);
  Error e = make_error(issue.code, issue.message, f.path.string(), lc.line, static_cast<int>(issue.column), issue.keyword);
  e.details = issue.details;
  return e;
}

void ReadContext::add_warnings(std::vector<Issue>&& block_warnings) {
  const bool cut = block_warnings.size() > kMaxWarningsPerBlock;
  if (cut) block_warnings.resize(kMaxWarningsPerBlock);
  Issue note;
  if (cut) note = block_warnings.back();
  for (Issue& w : block_warnings) warn(std::move(w));
  if (cut) {
    note.message = "further warnings like the above in this block are left out";
    warn(std::move(note));
  }
}

void ReadContext::warn_unread(const Block& b, const std::string& why) {
  if (std::find(unread_keywords.begin(), unread_keywords.end(), b.name) != unread_keywords.end()) return;
  // Remembered by name (looked up linearly): a deck with a million distinct unread names
  // gets its first 64 warned about.
  if (unread_keywords.size() >= 64) return;
  unread_keywords.push_back(b.name);
  warn(block_issue(b, b.keyword, why));
}

namespace {

// One *PARAMETER... block into `params`.
void parameter_block(std::string_view text, const Block& b, Parameters& params, int& dflag, std::vector<Issue>& w) {
  const std::vector<std::uint64_t> cards = card_lines(text, b.body, b.end);
  CardFields f;
  if (b.kind == BlockKind::kParameterDuplication) {
    if (cards.empty()) return;
    split_card(line_text(text, cards[0]), kOneInt, b.format, f);
    std::int64_t flag = 1;
    if (read_int(f, 0, nullptr, flag) == FieldStatus::kValue && flag >= 1 && flag <= 4) dflag = static_cast<int>(flag);
    return;
  }
  // DFLAG 1: keep the first value and warn; 2: take the new one and warn; 3, 4: silently.
  const bool replace = dflag == 2 || dflag == 4;
  const bool tell = dflag == 1 || dflag == 2;
  auto define = [&](std::string_view name, Parameter p, std::uint64_t at) {
    if (!params.define(name, p, replace) && tell)
      w.push_back(block_issue(b, at, "parameter " + quote_excerpt(name) + " is defined again; " +
                                         (replace ? "the new value is used" : "the first value is kept")));
  };
  for (std::uint64_t at : cards) {
    const std::string_view line = line_text(text, at);
    if (b.kind == BlockKind::kParameterExpression) {
      // Expressions are not evaluated: references to them are reported as unresolved.
      split_card(line, kExpressionCard, b.format, f);
      const std::string_view prmr = field_text(f, 0);
      if (prmr.size() >= 2) define(trim(prmr.substr(1)), Parameter{'X', 0}, at);
      continue;
    }
    split_card(line, kParameterCard, b.format, f);
    for (int j = 0; j < 4; ++j) {
      const std::string_view prmr = field_text(f, 2 * j);
      if (prmr.empty()) continue;
      // PRMR: the type letter, then the name.
      const char type = static_cast<char>(prmr[0] >= 'a' && prmr[0] <= 'z' ? prmr[0] - 'a' + 'A' : prmr[0]);
      const std::string_view name = trim(prmr.substr(1));
      if (name.empty() || (type != 'R' && type != 'I' && type != 'C')) {
        if (w.size() <= kMaxWarningsPerBlock)
          w.push_back(block_issue(b, at, "parameter " + quote_excerpt(prmr) +
                                             " does not start with its type (R, I or C); ignored"));
        continue;
      }
      if (type == 'C') {
        define(name, Parameter{'C', 0}, at);
        continue;
      }
      double v = 0;
      const FieldStatus s = read_real(f, 2 * j + 1, nullptr, v);
      if (s == FieldStatus::kValue || s == FieldStatus::kBlank) {
        define(name, Parameter{type, s == FieldStatus::kValue ? v : 0.0}, at);
      } else {
        if (w.size() <= kMaxWarningsPerBlock)
          w.push_back(block_issue(b, at, "parameter " + quote_excerpt(name) +
                                             " has no numeric value; references to it stay unresolved"));
        define(name, Parameter{'X', 0}, at);
      }
    }
  }
}

}  // namespace

void collect_parameters(const std::vector<SourceFile>& files, const std::vector<Block>& blocks, Parameters& params,
                        std::vector<Issue>& warnings) {
  int dflag = 1;
  for (const Block& b : blocks)
    if (b.kind == BlockKind::kParameterDuplication)
      parameter_block(files[b.file].view(), b, params, dflag, warnings);
  for (const Block& b : blocks) {
    if (b.kind != BlockKind::kParameter && b.kind != BlockKind::kParameterExpression) continue;
    std::vector<Issue> w;
    parameter_block(files[b.file].view(), b, params, dflag, w);
    if (w.size() > kMaxWarningsPerBlock) w.resize(kMaxWarningsPerBlock);
    if (warnings.size() + w.size() > kMaxWarnings) w.resize(kMaxWarnings - std::min(kMaxWarnings, warnings.size()));
    warnings.insert(warnings.end(), std::make_move_iterator(w.begin()), std::make_move_iterator(w.end()));
  }
}

Status read_part_block(ReadContext& ctx, const Block& b) {
  const PartOptions o = parse_part_options(b.name);
  if (!o.known) {
    ctx.warn_unread(b, "not read as a part definition (options not known to Meshwright); kept as text");
    return ok_status();
  }
  const std::string_view text = ctx.text(b.file);
  const std::vector<std::uint64_t> cards = card_lines(text, b.body, b.end);
  std::vector<Issue> w;
  CardFields f;
  std::size_t i = 0;
  while (i < cards.size()) {
    const std::string title(trim(line_text(text, cards[i])));
    if (i + 1 >= cards.size()) {
      Issue is = block_issue(b, cards[i], "part " + quote_excerpt(title) + " has no card with its pid: the block ends first");
      return ctx.error(is);
    }
    const std::uint64_t at = cards[i + 1];
    split_card(line_text(text, at), kPartCard, b.format, f);
    std::int64_t pid = 0;
    const FieldStatus s = read_int(f, 0, &ctx.params, pid);
    if (s != FieldStatus::kValue) return ctx.error(field_issue(b, at, f, kPartCard, 0, s, true));
    PartDef def;
    def.part.label = pid;
    def.part.title = title;
    def.file = b.file;
    def.offset = at;
    def.keyword = keyword_label(b);
    if (o.composite) {
      // *PART_COMPOSITE: the plies give the thickness (sum of THICKi) in place of a section.
      double sum = 0;
      for (std::size_t c = i + 2; c < cards.size(); ++c) {
        split_card(line_text(text, cards[c]), kTenFields, b.format, f);
        for (int k : {1, 5}) {
          double t = 0;
          if (read_real(f, k, &ctx.params, t) == FieldStatus::kValue) sum += t;
        }
      }
      if (sum > 0) def.part.thickness = sum;
      ctx.parts.push_back(std::move(def));
      break;
    }
    def.part.section = optional_label(f, 1, ctx.params);
    def.part.material = optional_label(f, 2, ctx.params);
    int extra = o.extra;
    if (o.inertia && i + 2 < cards.size()) {
      split_card(line_text(text, cards[i + 2]), kTenFields, b.format, f);
      std::int64_t ircs = 0;
      if (read_int(f, 4, &ctx.params, ircs) == FieldStatus::kValue && ircs == 1) ++extra;
    }
    ctx.parts.push_back(std::move(def));
    i += 2 + static_cast<std::size_t>(extra);
  }
  ctx.add_warnings(std::move(w));
  return ok_status();
}

Status read_section_block(ReadContext& ctx, const Block& b) {
  bool title = false, known = true;
  for (std::string_view word : option_words(b.name, "SECTION_SHELL")) {
    if (word == "TITLE")
      title = true;
    else
      known = false;
  }
  const std::string_view text = ctx.text(b.file);
  const std::vector<std::uint64_t> cards = card_lines(text, b.body, b.end);
  std::vector<Issue> w;
  CardFields f;
  std::size_t i = 0;
  while (i < cards.size()) {
    if (title && ++i >= cards.size()) break;
    const std::uint64_t at = cards[i];
    split_card(line_text(text, at), kSectionShellCard1, b.format, f);
    std::int64_t secid = 0, elform = 0, nip = 0, icomp = 0;
    const FieldStatus s = read_int(f, 0, &ctx.params, secid);
    if (s != FieldStatus::kValue) {
      Issue is = field_issue(b, at, f, kSectionShellCard1, 0, s, true);
      is.message += "; this section and the rest of the block are not read";
      w.push_back(std::move(is));
      ctx.sections_partial = true;
      break;
    }
    (void)read_int(f, 1, &ctx.params, elform);
    if (read_int(f, 3, &ctx.params, nip) != FieldStatus::kValue || nip == 0) nip = 2;
    (void)read_int(f, 6, &ctx.params, icomp);
    SectionDef sec;
    sec.secid = secid;
    sec.file = b.file;
    sec.offset = at;
    sec.t1 = kNaN;
    if (i + 1 >= cards.size()) {
      w.push_back(block_issue(b, at, "section " + std::to_string(secid) + " has no thickness card: thickness unknown"));
      ctx.sections.push_back(sec);
      break;
    }
    split_card(line_text(text, cards[i + 1]), kSectionShellCard2, b.format, f);
    double t1 = 0;
    const FieldStatus ts = read_real(f, 0, &ctx.params, t1);
    if (ts == FieldStatus::kValue || ts == FieldStatus::kBlank) {
      sec.t1 = ts == FieldStatus::kValue ? t1 : 0.0;
    } else {
      Issue is = field_issue(b, cards[i + 1], f, kSectionShellCard2, 0, ts, false);
      is.message += "; thickness unknown (NaN)";
      w.push_back(std::move(is));
    }
    ctx.sections.push_back(sec);
    i += 2;
    if (icomp == 1) {
      // Integration-point angles, eight per card.
      if (nip < 0 || nip > 1000) {
        w.push_back(block_issue(b, at, "nip out of range; the rest of the block is not read"));
        ctx.sections_partial = true;
        break;
      }
      i += static_cast<std::size_t>((nip + 7) / 8);
    }
    if ((elform >= 101 && elform <= 105) || !known) {  // user-defined or unknown layout: first only
      ctx.sections_partial = ctx.sections_partial || i < cards.size();
      break;
    }
  }
  ctx.add_warnings(std::move(w));
  return ok_status();
}

Status read_other_element_block(ReadContext& ctx, const Block& b) {
  const std::optional<OtherSpec> spec = other_element_spec(b.name);
  if (!spec) {
    ctx.warn_unread(b, "element keyword not read by Meshwright; kept as text (its nodes do not count as used)");
    return ok_status();
  }
  const std::string_view text = ctx.text(b.file);
  const std::vector<std::uint64_t> cards = card_lines(text, b.body, b.end);
  OtherElements& others = ctx.deck.model.others;
  if (others.node_begin.empty()) others.node_begin.push_back(0);
  const std::uint16_t kind = others.kind_index(spec->kind);
  CardFields f;
  std::size_t i = 0;
  while (i < cards.size()) {
    const std::uint64_t at = cards[i];
    const std::string_view line = line_text(text, at);
    split_card(line, spec->card, b.format, f);
    std::int64_t label = 0;
    const FieldStatus s = read_int(f, spec->label_field, &ctx.params, label);
    if (s != FieldStatus::kValue) return ctx.error(field_issue(b, at, f, spec->card, spec->label_field, s, true));
    Label pid = kNoLabel;
    if (spec->pid_field >= 0) pid = optional_label(f, spec->pid_field, ctx.params);
    bool any_node_field = false;
    for (int n = 0; n < spec->node_count; ++n) {
      const int k = spec->nodes[static_cast<std::size_t>(n)];
      std::int64_t v = 0;
      const FieldStatus ns = read_int(f, k, &ctx.params, v);
      if (ns == FieldStatus::kBad || ns == FieldStatus::kUnresolved)
        return ctx.error(field_issue(b, at, f, spec->card, k, ns, true));
      if (ns == FieldStatus::kValue) any_node_field = true;
      if (ns == FieldStatus::kValue && v != 0) ctx.other_node_labels.push_back(v);
    }
    ++i;
    if (spec->solid_two_card && !any_node_field) {
      // Two-card solid: EID/PID, then up to ten nodes on the next card.
      if (i >= cards.size())
        return ctx.error(block_issue(b, at, "element " + std::to_string(label) + " has no node card: the block ends first"));
      split_card(line_text(text, cards[i]), kSolidNodeCard, b.format, f);
      for (int k = 0; k < 10; ++k) {
        std::int64_t v = 0;
        const FieldStatus ns = read_int(f, k, &ctx.params, v);
        if (ns == FieldStatus::kBad || ns == FieldStatus::kUnresolved)
          return ctx.error(field_issue(b, cards[i], f, kSolidNodeCard, k, ns, true));
        if (ns == FieldStatus::kValue && v != 0) ctx.other_node_labels.push_back(v);
      }
      ++i;
    }
    i += static_cast<std::size_t>(spec->extra_cards);
    others.label.push_back(label);
    others.kind.push_back(kind);
    others.part.push_back(kNoIndex);
    others.node_begin.push_back(static_cast<std::uint32_t>(ctx.other_node_labels.size()));
    ctx.other_pid.push_back(pid);
    ctx.other_cards.push_back(CardRef::make(b.file, at));
    if (ctx.other_node_labels.size() >= kNoIndex)
      return ctx.error(block_issue(b, at, "too many element nodes"));
  }
  return ok_status();
}

}  // namespace mw::io::lsdyna
