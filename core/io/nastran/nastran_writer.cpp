// Lossless Nastran write-back: moved grids get their coordinate fields rewritten in their own
// CP system and field format, shells with new connectivity get their node fields rewritten,
// deleted shells lose their card lines, and new grids / shells (with a PSHELL for a new
// property) go in before ENDDATA of the main file. Nothing else changes.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/io/format_api.h"
#include "core/io/nastran/nastran_cards.h"
#include "core/io/nastran/nastran_coords.h"
#include "core/io/nastran/nastran_format.h"
#include "core/io/nastran/nastran_parse.h"
#include "core/io/nastran/nastran_scan.h"
#include "core/io/nastran/nastran_shell_fields.h"
#include "core/io/text_fields.h"

namespace mw::io::nastran {

namespace {

constexpr std::size_t kWriteBlock = 4096;

struct FileEdit {
  std::uint32_t file = 0;
  TextEdit edit;
};

struct EditBlock {
  std::vector<FileEdit> edits;
  std::size_t rewritten = 0, deleted = 0;
  std::optional<Error> error;
};

// Runs fn(begin, end, block) over [0, n) in fixed blocks, in parallel; results stay in order.
template <class F>
std::vector<EditBlock> run_blocks(std::size_t n, F&& fn) {
  std::vector<EditBlock> blocks((n + kWriteBlock - 1) / kWriteBlock);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.size(), 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t b = r.begin(); b < r.end(); ++b)
                        fn(b * kWriteBlock, std::min(n, (b + 1) * kWriteBlock), blocks[b]);
                    });
  return blocks;
}

bool parse_coordinate(std::string_view field, double& v) {
  if (is_blank(field)) {
    v = 0.0;
    return true;
  }
  return parse_real(field, v, true);
}

// The angle equal to `a` modulo 360 that is closest to `near` (keeps 270 from becoming -90).
double nearest_angle(double a, double near) {
  if (!std::isfinite(a) || !std::isfinite(near)) return a;
  const double turns = std::round((near - a) / 360.0);
  return a + turns * 360.0;
}

// A PSHELL in small field when its values fit 8 columns exactly, else in large field.
std::string pshell_card(Label pid, Label mid, double thickness, std::string_view eol) {
  const std::string mid_text = mid == kNoLabel ? std::string() : std::to_string(mid);
  std::string t8 = std::isfinite(thickness) ? format_real(thickness, 8) : std::string();
  double back = 0;
  const bool exact = t8.empty() || (parse_real(t8, back, true) && back == thickness);
  const std::string id = std::to_string(pid);
  if (exact && id.size() <= 8 && mid_text.size() <= 8)
    return build_card("PSHELL", {id, mid_text, t8}, FieldFormat::kSmall, eol);
  return build_card("PSHELL",
                    {id, mid_text, std::isfinite(thickness) ? format_real(thickness, 16) : std::string()},
                    FieldFormat::kLarge, eol);
}

class Writer {
 public:
  Writer(const Deck& deck, std::vector<std::vector<TextEdit>>& per_file, WriteReport& report)
      : src_(deck.source), m_(deck.model), per_file_(per_file), report_(report) {}

  Status run() {
    if (src_.format != DeckFormat::kNastran)
      return make_error(ErrorCode::kInvalidArgument, "deck is not a Nastran deck");
    if (per_file_.size() != src_.files.size()) per_file_.resize(src_.files.size());
    if (src_.node_cards.size() > m_.nodes.size() || src_.shell_cards.size() > m_.shells.size())
      return make_error(ErrorCode::kInvalidArgument,
                        "deck source lists more cards than the model has entities");
    assign_labels();
    Status s = grids();
    if (!s) return s;
    s = shells();
    if (!s) return s;
    return additions();
  }

 private:
  std::string_view text_of(std::uint32_t file) const { return src_.files[file].view(); }

  Status check_ref(CardRef ref, const char* what, std::size_t index) const {
    if (!ref.valid()) return ok_status();
    if (ref.file() >= src_.files.size() || ref.offset() >= text_of(ref.file()).size())
      return make_error(ErrorCode::kInvalidArgument,
                        std::string(what) + " " + std::to_string(index) + " points outside the deck's files");
    return ok_status();
  }

  Error changed_error(CardRef ref, const std::string& message) const {
    return card_error(ErrorCode::kChangedOnDisk, ref, message);
  }

  // An error at the card `ref` names (the node or shell it was read from).
  Error card_error(ErrorCode code, CardRef ref, const std::string& message) const {
    const LineColumn lc = line_column_at(text_of(ref.file()), ref.offset());
    char buf[16];
    const std::string name(card_name_of(line_at(text_of(ref.file()), ref.offset()).text, buf));
    return make_error(code, message, src_.files[ref.file()].path.string(), lc.line, 1, name);
  }

  // Labels for entities created in Meshwright (kNoLabel): above the largest in use.
  void assign_labels() {
    node_label_ = m_.nodes.label;
    Label next = 0;
    for (Label l : node_label_) next = std::max(next, l);
    for (Label& l : node_label_)
      if (l == kNoLabel) l = ++next;
    shell_label_ = m_.shells.label;
    next = 0;
    for (Label l : shell_label_) next = std::max(next, l);
    for (Label l : m_.others.label) next = std::max(next, l);
    for (Label& l : shell_label_)
      if (l == kNoLabel) l = ++next;
    part_label_.resize(m_.parts.size());
    next = 0;
    for (const Part& p : m_.parts) next = std::max(next, p.label);
    for (std::size_t i = 0; i < m_.parts.size(); ++i)
      part_label_[i] = m_.parts[i].label == kNoLabel ? ++next : m_.parts[i].label;
  }

  const CoordinateSystem* system_of(std::size_t node) const {
    if (node >= src_.node_cs.size() || src_.node_cs[node] == kNoIndex) return nullptr;
    if (src_.node_cs[node] >= src_.coordinate_systems.size()) return nullptr;
    return &src_.coordinate_systems[src_.node_cs[node]];
  }

  // Replaces the whole card [card.begin, card.end) by a fresh one with these field texts.
  void rewrite_whole(std::uint32_t file, const LexedCard& card, std::string_view name,
                     const std::vector<std::string>& fields, FieldFormat format, EditBlock& out) const {
    const std::string_view text = text_of(file);
    std::string body = build_card(name, fields, format, line_end_of(text));
    if (card.end == text.size() && !text.empty() && text.back() != '\n') {
      while (!body.empty() && (body.back() == '\n' || body.back() == '\r')) body.pop_back();
    }
    out.edits.push_back({file, TextEdit{card.begin, card.end - card.begin, std::move(body)}});
  }

  static std::vector<std::string> field_texts(const LexedCard& card) {
    std::vector<std::string> f;
    f.reserve(card.fields.size());
    for (const Field& x : card.fields) f.emplace_back(trim(x.text));
    return f;
  }

  void grid_block(std::size_t begin, std::size_t end, EditBlock& out) const {
    LexedCard card;
    for (std::size_t i = begin; i < end && !out.error; ++i) {
      const CardRef ref = src_.node_cards[i];
      if (!ref.valid()) continue;
      const std::string_view text = text_of(ref.file());
      lex_card(text, ref.offset(), card_end(text, ref.offset()), card);
      if (card.name() != "GRID") {
        out.error =
            changed_error(ref, "node " + std::to_string(node_label_[i]) + ": its card is no longer a GRID");
        return;
      }
      Vec3 local{};
      for (int j = 0; j < 3; ++j)
        if (!parse_coordinate(card.field(2 + static_cast<std::size_t>(j)), local[j])) {
          out.error = changed_error(
              ref, "GRID " + std::to_string(node_label_[i]) + ": coordinate no longer readable");
          return;
        }
      const CoordinateSystem* cs = system_of(i);
      const Vec3 was = cs ? to_basic(*cs, local) : local;
      const Vec3 now = {m_.nodes.x[i], m_.nodes.y[i], m_.nodes.z[i]};
      Label card_id = 0;
      parse_int(card.field(0), card_id);
      const bool relabel = card_id != node_label_[i];
      if (was == now && !relabel) continue;
      if (!std::isfinite(now[0]) || !std::isfinite(now[1]) || !std::isfinite(now[2])) {
        out.error = card_error(ErrorCode::kInvalidArgument, ref,
                               "node " + std::to_string(node_label_[i]) +
                                   " has a coordinate that is not a finite number");
        return;
      }
      Vec3 target = cs ? from_basic(*cs, now) : now;
      if (cs && cs->kind != CoordinateSystem::Kind::kRectangular) {
        target[1] = nearest_angle(target[1], local[1]);
        if (cs->kind == CoordinateSystem::Kind::kSpherical) target[2] = nearest_angle(target[2], local[2]);
      }
      CardPatch patch(text, card);
      std::vector<std::string> texts = field_texts(card);
      bool whole = false, any = false;
      auto put = [&](std::size_t k, std::string v) {
        if (texts.size() <= k) texts.resize(k + 1);
        texts[k] = v;
        any = true;
        if (!patch.set(k, std::move(v))) whole = true;
      };
      if (relabel) put(0, std::to_string(node_label_[i]));
      for (int j = 0; j < 3; ++j) {
        if (target[j] == local[j]) continue;
        const std::size_t k = 2 + static_cast<std::size_t>(j);
        const FieldFormat f = (k < card.fields.size() && card.fields[k].line != kNoLine)
                                  ? card.lines[card.fields[k].line].format
                                  : card.format;
        std::string v = format_real(target[j], real_width(f));
        double back = 0;
        if (parse_real(v, back, true) && back == local[j]) continue;  // the field already says this
        put(k, std::move(v));
      }
      if (!any) continue;
      if (whole) {
        if (texts.size() < 5) texts.resize(5);
        for (int j = 0; j < 3; ++j)
          texts[2 + static_cast<std::size_t>(j)] = format_real(target[j], real_width(card.format));
        rewrite_whole(ref.file(), card, "GRID", texts, card.format, out);
      } else {
        std::vector<TextEdit> e;
        patch.edits(e);
        for (TextEdit& t : e) out.edits.push_back({ref.file(), std::move(t)});
      }
      ++out.rewritten;
    }
  }

  Status grids() {
    for (std::size_t i = 0; i < src_.node_cards.size(); ++i) {
      Status s = check_ref(src_.node_cards[i], "node", i);
      if (!s) return s;
    }
    std::vector<EditBlock> blocks = run_blocks(
        src_.node_cards.size(), [&](std::size_t b, std::size_t e, EditBlock& out) { grid_block(b, e, out); });
    return take(blocks, report_.nodes_rewritten);
  }

  Status take(std::vector<EditBlock>& blocks, std::size_t& rewritten) {
    for (EditBlock& b : blocks)
      if (b.error) return std::move(*b.error);
    for (EditBlock& b : blocks) {
      for (FileEdit& fe : b.edits) per_file_[fe.file].push_back(std::move(fe.edit));
      rewritten += b.rewritten;
      report_.shells_deleted += b.deleted;
    }
    return ok_status();
  }

  ShellValues values_of(std::size_t e) const {
    ShellValues v;
    v.type = m_.shells.type[e];
    v.eid = shell_label_[e];
    v.pid = part_label_[m_.shells.part[e]];
    for (int j = 0; j < 4; ++j) v.corners[j] = node_label_[m_.shells.nodes[e][j]];
    if (e < m_.shells.midside.size())
      for (int j = 0; j < 4; ++j) {
        const std::uint32_t n = m_.shells.midside[e][j];
        v.mid[j] = n == kNoIndex || n >= node_label_.size() ? 0 : node_label_[n];
      }
    if (e < m_.shells.offset.size()) v.zoffs = m_.shells.offset[e];
    if (e < m_.shells.thickness.size()) v.t = m_.shells.thickness[e];
    return v;
  }

  void shell_block(std::size_t begin, std::size_t end, EditBlock& out) const {
    LexedCard card;
    for (std::size_t e = begin; e < end && !out.error; ++e) {
      const CardRef ref = src_.shell_cards[e];
      if (!ref.valid()) continue;
      const std::string_view text = text_of(ref.file());
      const std::uint64_t stop = card_end(text, ref.offset());
      if (m_.shells.flags[e] & kShellDeleted) {
        out.edits.push_back({ref.file(), TextEdit{ref.offset(), stop - ref.offset(), {}}});
        ++out.deleted;
        continue;
      }
      lex_card(text, ref.offset(), stop, card);
      const ShellLayout* layout = shell_layout(card.name());
      if (!layout) {
        out.error = changed_error(
            ref, "shell " + std::to_string(shell_label_[e]) + ": its card is no longer a shell");
        return;
      }
      ShellValues v = values_of(e);
      const bool shear = card.name() == "CSHEAR";
      const bool tri = v.corners[3] == v.corners[2];
      // A quad card that repeats its third grid as the fourth (CQUAD4 1 1 2 2 2) reads as a
      // triangle; it stays the card it was (byte-identical when unchanged, its own fields
      // patched when edited). Only a quad card whose corners newly collapse becomes a triangle
      // card, and a triangle card that gains a fourth corner a quad card.
      Label g3 = 0, g4 = 0;
      const bool card_degenerate =
          layout->corners == 4 && parse_int(card.field(4), g3) && parse_int(card.field(5), g4) && g3 == g4;
      const bool same_type = v.type == layout->type && (tri == (layout->corners == 3) || (tri && card_degenerate));
      std::vector<std::pair<std::size_t, std::string>> changes;
      auto check = [&](std::size_t k, Label want, Label blank_means) {
        Label have = blank_means;
        if (!is_blank(card.field(k)) && !parse_int(card.field(k), have)) have = kNoLabel;
        if (have != want) changes.emplace_back(k, want == 0 ? std::string() : std::to_string(want));
      };
      if (same_type) {
        check(0, v.eid, kNoLabel);
        Label eid_on_card = 0;
        parse_int(card.field(0), eid_on_card);
        check(1, v.pid, eid_on_card);
        for (int j = 0; j < layout->corners; ++j)
          check(2 + static_cast<std::size_t>(j), v.corners[j], kNoLabel);
        for (int j = 0; j < layout->mid_count && e < m_.shells.midside.size(); ++j)
          check(static_cast<std::size_t>(layout->mid_first) + static_cast<std::size_t>(j), v.mid[j], 0);
        if (changes.empty()) continue;
        CardPatch patch(text, card);
        bool whole = false;
        for (auto& [k, s] : changes)
          if (s.size() > 16 || !patch.set(k, s)) whole = true;
        if (!whole) {
          std::vector<TextEdit> edits;
          patch.edits(edits);
          for (TextEdit& t : edits) out.edits.push_back({ref.file(), std::move(t)});
          ++out.rewritten;
          continue;
        }
      }
      // A different card type (quad <-> triangle) or fields that do not fit: a fresh card in the
      // card's own format (large field when a label outgrows 8 columns), THETA/MCID kept.
      if (layout->theta >= 0)
        v.theta = std::string(trim(card.field(static_cast<std::size_t>(layout->theta))));
      const FieldFormat f =
          card.format == FieldFormat::kSmall && !fits_small_field(v) ? FieldFormat::kLarge : card.format;
      const ShellType type = same_type ? layout->type : fitting_shell_type(v);
      std::vector<std::string> fields = shell_fields(v, type, f);
      if (same_type && shear) fields.resize(6);  // CSHEAR: EID PID G1..G4
      rewrite_whole(ref.file(), card, same_type ? card.name() : shell_card_name(type), fields, f, out);
      ++out.rewritten;
    }
  }

  Status shells() {
    for (std::size_t e = 0; e < src_.shell_cards.size(); ++e) {
      Status s = check_ref(src_.shell_cards[e], "shell", e);
      if (!s) return s;
    }
    for (std::size_t e = 0; e < m_.shells.size(); ++e) {
      bool bad = m_.shells.part[e] >= m_.parts.size();
      for (std::uint32_t n : m_.shells.nodes[e]) bad = bad || n >= m_.nodes.size();
      if (!bad) continue;
      const std::string message =
          "shell " + std::to_string(shell_label_[e]) + " names a node or part that does not exist";
      if (e < src_.shell_cards.size() && src_.shell_cards[e].valid())
        return card_error(ErrorCode::kInvalidArgument, src_.shell_cards[e], message);
      return make_error(ErrorCode::kInvalidArgument, message);
    }
    std::vector<EditBlock> blocks =
        run_blocks(src_.shell_cards.size(),
                   [&](std::size_t b, std::size_t e, EditBlock& out) { shell_block(b, e, out); });
    return take(blocks, report_.shells_rewritten);
  }

  // Property ids the deck's files define (PSHELL, PCOMP, PCOMPG, PSHEAR).
  std::set<Label> defined_properties() const {
    std::set<Label> ids;
    LexedCard card;
    for (const SourceFile& f : src_.files) {
      const std::string_view text = f.text;
      std::uint64_t pos = 0;
      while (pos < text.size()) {
        const TextLine l = line_at(text, pos);
        pos = l.next;
        if (classify_line(l.text) != LineKind::kStart) continue;
        char buf[16];
        const std::string_view name = card_name_of(l.text, buf);
        if (name != "PSHELL" && name != "PCOMP" && name != "PCOMPG" && name != "PSHEAR") continue;
        lex_card(text, l.begin, card_end(text, l.begin), card);
        Label pid = 0;
        if (parse_int(card.field(0), pid)) ids.insert(pid);
      }
    }
    return ids;
  }

  // Where new cards go: before ENDDATA of the main file, else at its end.
  std::uint64_t insertion_offset(bool& need_eol) const {
    const std::string_view text = text_of(0);
    std::uint64_t pos = 0;
    while (pos < text.size()) {
      const TextLine l = line_at(text, pos);
      if (is_enddata(l.text)) {
        need_eol = false;
        return l.begin;
      }
      pos = l.next;
    }
    need_eol = !text.empty() && text.back() != '\n';
    return text.size();
  }

  Status additions() {
    const std::size_t first_new_node = src_.node_cards.size();
    std::string eol(line_end_of(text_of(0)));
    std::string block;
    for (std::size_t i = 0; i < m_.nodes.size(); ++i) {
      if (i < first_new_node && src_.node_cards[i].valid()) continue;
      const double p[3] = {m_.nodes.x[i], m_.nodes.y[i], m_.nodes.z[i]};
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        return make_error(ErrorCode::kInvalidArgument,
                          "new node " + std::to_string(node_label_[i]) + " has a coordinate that is not a finite number");
      // Large field keeps 16 significant characters of each coordinate.
      block += build_card("GRID",
                          {std::to_string(node_label_[i]), "", format_real(p[0], 16), format_real(p[1], 16),
                           format_real(p[2], 16)},
                          FieldFormat::kLarge, eol);
      ++report_.nodes_added;
    }
    std::vector<char> part_used_by_card(m_.parts.size(), 0), part_needs_card(m_.parts.size(), 0);
    for (std::size_t e = 0; e < src_.shell_cards.size(); ++e)
      if (src_.shell_cards[e].valid() && m_.shells.part[e] < m_.parts.size())
        part_used_by_card[m_.shells.part[e]] = 1;
    std::string shells;
    bool any_new_shell = false;
    for (std::size_t e = 0; e < m_.shells.size(); ++e) {
      if (e < src_.shell_cards.size() && src_.shell_cards[e].valid()) continue;
      if (m_.shells.flags[e] & kShellDeleted) continue;
      if (m_.shells.part[e] >= m_.parts.size())
        return make_error(ErrorCode::kInvalidArgument,
                          "new shell " + std::to_string(shell_label_[e]) + " has no part");
      const ShellValues v = values_of(e);
      const FieldFormat f = fits_small_field(v) ? FieldFormat::kSmall : FieldFormat::kLarge;
      const ShellType type = fitting_shell_type(v);
      shells += build_card(shell_card_name(type), shell_fields(v, type, f), f, eol);
      if (!part_used_by_card[m_.shells.part[e]]) part_needs_card[m_.shells.part[e]] = 1;
      any_new_shell = true;
      ++report_.shells_added;
    }
    if (any_new_shell) {
      const std::set<Label> defined = defined_properties();
      for (std::size_t p = 0; p < m_.parts.size(); ++p) {
        if (!part_needs_card[p] || (m_.parts[p].label != kNoLabel && defined.count(m_.parts[p].label)))
          continue;
        const Part& part = m_.parts[p];
        if (part.material == kNoLabel)
          report_.warnings.push_back(Diagnostic{
              Severity::kWarning, src_.files[0].path.string(), 0, 0, "PSHELL",
              "new property " + std::to_string(part_label_[p]) + " has no material; MID1 left blank"});
        block += pshell_card(part_label_[p], part.material, part.thickness, eol);
      }
    }
    block += shells;
    if (block.empty()) return ok_status();
    bool need_eol = false;
    const std::uint64_t at = insertion_offset(need_eol);
    per_file_[0].push_back(
        TextEdit{at, 0, (need_eol ? eol : std::string()) + "$ Added by Meshwright" + eol + block});
    return ok_status();
  }

  const DeckSource& src_;
  const Model& m_;
  std::vector<std::vector<TextEdit>>& per_file_;
  WriteReport& report_;
  std::vector<Label> node_label_, shell_label_, part_label_;
};

}  // namespace

Status collect_edits(const Deck& deck, std::vector<std::vector<TextEdit>>& per_file, WriteReport& report) {
  Writer w(deck, per_file, report);
  return w.run();
}

}  // namespace mw::io::nastran
