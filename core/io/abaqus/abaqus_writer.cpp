// Lossless write-back of Abaqus decks: only the cards of what changed are touched.
//  - A moved node: its data line, with the changed coordinates in shortest round-trip text and
//    the line's own spacing; the label and other fields stay as written.
//  - A deleted shell: its record's line(s) are removed, and its label from *ELSET lists of its
//    scope (GENERATE ranges are split around it).
//  - Changed connectivity: the node fields of the record are rewritten in place. A shell whose
//    type no longer fits its *ELEMENT block is moved to a new block.
//  - New nodes and shells: new *NODE / *ELEMENT blocks (TYPE of the part's existing shells,
//    ELSET = the part's set) before the first *STEP of the main file, or before *END PART for a
//    single-instance assembly.
// Parts of a part that is instanced several times share cards: edits must agree for all copies.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/io/abaqus/abaqus_edit_text.h"
#include "core/io/abaqus/abaqus_internal.h"
#include "core/io/abaqus/abaqus_layout.h"
#include "core/io/abaqus/abaqus_transform.h"
#include "core/io/format_api.h"
#include "core/model/labels.h"

namespace mw::io::abaqus {

namespace {

constexpr std::size_t kNodeChunk = 1 << 16;

struct CardEdit {
  std::uint32_t file = 0;
  TextEdit edit;
};

class Writer {
 public:
  Writer(const Deck& deck, std::vector<std::vector<TextEdit>>& per_file, WriteReport& report)
      : src_(deck.source), m_(deck.model), per_file_(per_file), report_(report) {}

  Status run() {
    if (per_file_.size() != src_.files.size()) per_file_.resize(src_.files.size());
    if (src_.node_cards.size() != m_.nodes.size() || src_.shell_cards.size() != m_.shells.size())
      return make_error(ErrorCode::kInvalidArgument, "deck source and model disagree on node or shell counts");
    Result<DeckLayout> lay = scan_layout(src_);
    if (!lay) return lay.take_error();
    lay_ = std::move(*lay);
    // With *PART / *INSTANCE, model labels may carry per-instance offsets (abaqus_assemble.cpp).
    assembly_ = !lay_.instance_scopes.empty() || lay_.scope_names.size() > 1;
    assign_new_labels();
    if (Status s = node_edits(); !s) return s;
    if (Status s = shell_edits(); !s) return s;
    if (Status s = set_edits(); !s) return s;
    if (Status s = new_blocks(); !s) return s;
    return ok_status();
  }

 private:
  // ---- helpers -------------------------------------------------------------------------------
  BlockContext context(std::uint32_t file) const {
    BlockContext ctx;
    ctx.text = src_.files[file].text;
    ctx.file_name = &src_.files[file].path.native();
    ctx.file_index = file;
    ctx.keyword = "*NODE";
    return ctx;
  }

  bool card_ok(CardRef c) const {
    return c.valid() && c.file() < src_.files.size() && c.offset() < src_.files[c.file()].text.size();
  }

  Error stale(CardRef c, const std::string& what) const {
    const SourceFile& f = src_.files[c.file()];
    return error_at(ErrorCode::kChangedOnDisk, what + " card no longer reads back; was the source text changed?",
                    f.path.string(), f.text, c.offset(), "");
  }

  void emit(std::uint32_t file, TextEdit e) { per_file_[file].push_back(std::move(e)); }

  void warn(std::string msg, std::string keyword = {}) {
    report_.warnings.push_back({Severity::kWarning, src_.files.empty() ? "" : src_.files[0].path.string(), 0, 0,
                                std::move(keyword), std::move(msg)});
  }

  void assign_new_labels() {
    Label max_node = 0, max_elem = 0;
    for (Label l : m_.nodes.label) max_node = std::max(max_node, l);
    for (Label l : m_.shells.label) max_elem = std::max(max_elem, l);
    for (Label l : m_.others.label) max_elem = std::max(max_elem, l);
    node_label_ = m_.nodes.label;
    for (Label& l : node_label_)
      if (l == kNoLabel) l = ++max_node;
    shell_label_ = m_.shells.label;
    for (Label& l : shell_label_)
      if (l == kNoLabel) l = ++max_elem;
  }

  Label card_label(CardRef c) const {
    const std::string_view text = src_.files[c.file()].text;
    const LineSpan ls = line_at(text, c.offset());
    const std::string_view line = text.substr(ls.begin, ls.end - ls.begin);
    Label l = 0;
    parse_label(line.substr(0, line.find(',')), l);
    return l;
  }

  // ---- nodes ---------------------------------------------------------------------------------
  // The edit of node i's card, or nullopt when the card already says what the model holds.
  Result<std::optional<TextEdit>> node_edit(std::size_t i) const {
    const CardRef c = src_.node_cards[i];
    const SourceFile& f = src_.files[c.file()];
    const LineSpan ls = line_at(f.text, c.offset());
    NodeLine nl;
    if (!read_node_line(context(c.file()), ls.begin, ls.end, nl)) return stale(c, "node");
    Label written_label = 0;
    if (!parse_label(nl.label.text, written_label)) return stale(c, "node");
    const std::array<double, 3> model{m_.nodes.x[i], m_.nodes.y[i], m_.nodes.z[i]};
    for (double v : model)
      if (!std::isfinite(v))
        return error_at(ErrorCode::kInvalidArgument,
                        "node " + std::to_string(node_label_[i]) + " has a coordinate that is not a finite number",
                        f.path.string(), f.text, ls.begin, "*NODE");
    const std::uint32_t csi = src_.node_cs.empty() ? kNoIndex : src_.node_cs[i];
    const CoordinateSystem* cs = csi < src_.coordinate_systems.size() ? &src_.coordinate_systems[csi] : nullptr;
    const std::array<double, 3> local{nl.xyz[0], nl.xyz[1], nl.xyz[2]};
    const std::array<double, 3> basic = cs ? to_basic(*cs, local) : local;
    // In an assembly labels carry instance offsets, so only flat decks can be relabelled.
    const bool relabel = !assembly_ && written_label != node_label_[i];
    if (!relabel && basic == model) return std::optional<TextEdit>();
    const std::array<double, 3> target = cs ? to_local(*cs, model) : model;
    std::vector<TokenReplacement> repl;
    if (relabel) repl.push_back({nl.label.offset, nl.label.text.size(), std::to_string(node_label_[i])});
    int last_needed = -1;
    for (int k = 0; k < 3; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      // Per coordinate also in an instance system, so that copies of an instanced part that
      // moved alike produce the same text.
      if (target[ku] == local[ku]) continue;
      if (k < nl.coord_fields)
        repl.push_back({nl.coord[ku].offset, nl.coord[ku].text.size(), shortest_real(target[ku])});
      else
        last_needed = k;
    }
    if (repl.empty() && last_needed < 0) return std::optional<TextEdit>();
    std::string line = rewrite_tokens(f.text, ls.begin, ls.end, repl);
    if (last_needed >= 0) {
      // The line omitted trailing coordinates (they read as 0): append up to the one needed.
      while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.pop_back();
      const std::string sep = field_separator(f.text.substr(ls.begin, ls.end - ls.begin));
      for (int k = std::max(nl.coord_fields, 0); k <= last_needed; ++k)
        line += sep + shortest_real(target[static_cast<std::size_t>(k)]);
    }
    return std::optional<TextEdit>(TextEdit{ls.begin, ls.end - ls.begin, std::move(line)});
  }

  Status node_edits() {
    const std::size_t n = m_.nodes.size();
    const std::size_t chunks = (n + kNodeChunk - 1) / kNodeChunk;
    std::vector<std::vector<std::pair<std::uint32_t, TextEdit>>> out(chunks);
    std::vector<std::optional<Error>> errors(chunks);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t ch = r.begin(); ch != r.end(); ++ch) {
        for (std::size_t i = ch * kNodeChunk; i < std::min(n, (ch + 1) * kNodeChunk); ++i) {
          if (!src_.node_cards[i].valid()) continue;
          if (!card_ok(src_.node_cards[i])) {
            errors[ch] = make_error(ErrorCode::kInvalidArgument, "node card reference outside the source files");
            break;
          }
          Result<std::optional<TextEdit>> e = node_edit(i);
          if (!e) {
            errors[ch] = e.take_error();
            break;
          }
          if (*e) out[ch].emplace_back(static_cast<std::uint32_t>(i), std::move(**e));
        }
      }
    });
    for (auto& e : errors)
      if (e) return std::move(*e);
    std::unordered_map<std::uint32_t, const TextEdit*> edited;
    for (auto& v : out)
      for (auto& [i, e] : v) edited.emplace(i, &e);
    if (assembly_) {
      if (Status s = check_shared(src_.node_cards, edited, "node"); !s) return s;
    }
    std::unordered_map<std::uint64_t, bool> done;
    for (auto& v : out)
      for (auto& [i, e] : v) {
        const CardRef c = src_.node_cards[i];
        if (assembly_ && !done.emplace(c.packed, true).second) continue;
        emit(c.file(), std::move(e));
        ++report_.nodes_rewritten;
      }
    return ok_status();
  }

  // Copies of an instanced part share one card: they must all want the same text.
  template <class Edits>
  Status check_shared(const std::vector<CardRef>& cards, const Edits& edited, const char* what) const {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> by_card;
    for (std::size_t i = 0; i < cards.size(); ++i)
      if (cards[i].valid()) by_card.emplace_back(cards[i].packed, static_cast<std::uint32_t>(i));
    std::sort(by_card.begin(), by_card.end());
    for (std::size_t a = 0; a < by_card.size();) {
      std::size_t b = a + 1;
      while (b < by_card.size() && by_card[b].first == by_card[a].first) ++b;
      if (b - a > 1) {
        auto text_of = [&](std::uint32_t i) -> std::optional<std::string> {
          auto it = edited.find(i);
          if (it == edited.end()) return std::nullopt;
          return it->second->replacement + "#" + std::to_string(it->second->length);
        };
        const auto first = text_of(by_card[a].second);
        for (std::size_t k = a + 1; k < b; ++k)
          if (text_of(by_card[k].second) != first) {
            const CardRef c{by_card[a].first};
            const SourceFile& f = src_.files[c.file()];
            return error_at(ErrorCode::kUnsupported,
                            std::string("this ") + what + " belongs to a part that is instanced " +
                                std::to_string(b - a) +
                                " times, and the copies were edited differently; Abaqus cannot write that "
                                "without flattening the assembly",
                            f.path.string(), f.text, c.offset(), "*INSTANCE");
          }
      }
      a = b;
    }
    return ok_status();
  }

  // ---- shells --------------------------------------------------------------------------------
  // Whether shell e can stay in a block of this type. A triangle fits a quad block only where
  // the deck already wrote it as a collapsed quad (written_collapsed).
  bool fits(std::size_t e, const ElementTypeInfo& info, bool written_collapsed = false) const {
    if (info.shell_type != m_.shells.type[e]) return false;
    const bool tri = m_.shells.is_triangle(e);
    if (info.corners == 3 ? !tri : (tri && !written_collapsed)) return false;
    for (int k = 0; k < info.nodes - info.corners; ++k)
      if (m_.shells.midside.size() <= e || m_.shells.midside[e][static_cast<std::size_t>(k)] >= m_.nodes.size())
        return false;
    return true;
  }

  // Label to write for node j in a record of a shell whose labels carry `delta`.
  Result<Label> local_node_label(std::uint32_t j, Label delta) const {
    if (j >= m_.nodes.size())
      return make_error(ErrorCode::kInvalidArgument, "a shell names node index " + std::to_string(j) + ", beyond the nodes");
    if (!assembly_) return node_label_[j];
    const CardRef c = src_.node_cards[j];
    const Label own = card_ok(c) ? node_label_[j] - card_label(c) : 0;
    if (own != delta)
      return make_error(ErrorCode::kUnsupported,
                        "a shell was connected to node " + std::to_string(node_label_[j]) +
                            " of another instance; Abaqus parts cannot express that");
    return node_label_[j] - delta;
  }

  enum class ShellAction : std::uint8_t { kNew, kDelete, kMove, kRewrite };
  struct ShellDecision {
    std::uint32_t shell = 0;
    ShellAction action = ShellAction::kRewrite;
    TextEdit edit;
    int scope = 0;
    Label written = 0;  // label as the card writes it
  };

  // What shell e's card needs, or nullopt when it already says what the model holds.
  Result<std::optional<ShellDecision>> shell_decision(std::size_t e, ElementRecord& rec) const {
    ShellDecision d;
    d.shell = static_cast<std::uint32_t>(e);
    const CardRef c = src_.shell_cards[e];
    const bool deleted = (m_.shells.flags[e] & kShellDeleted) != 0;
    if (!c.valid()) {
      if (deleted) return std::optional<ShellDecision>();
      d.action = ShellAction::kNew;
      return std::optional<ShellDecision>(std::move(d));
    }
    if (!card_ok(c)) return make_error(ErrorCode::kInvalidArgument, "shell card reference outside the source files");
    const std::uint32_t blk = lay_.block_at(c.file(), c.offset());
    if (blk == kNoIndex || !lay_.element_blocks[blk].info.shell) return stale(c, "shell");
    const ElementTypeInfo& info = lay_.element_blocks[blk].info;
    BlockContext ctx = context(c.file());
    ctx.keyword = "*ELEMENT";
    if (!read_element_record(ctx, c.offset(), ctx.text.size(), info, rec)) return stale(c, "shell");
    if (!parse_label(rec.label.text, d.written)) return stale(c, "shell");
    const TextEdit remove{rec.begin, rec.end - rec.begin, ""};
    if (deleted) {
      d.action = ShellAction::kDelete;
      d.edit = remove;
      d.scope = lay_.scope_at(c.file(), c.offset());
      return std::optional<ShellDecision>(std::move(d));
    }
    Label c3 = 0, c4 = 0;
    const bool collapsed = info.corners == 4 && parse_label(rec.nodes[2].text, c3) &&
                           parse_label(rec.nodes[3].text, c4) && c3 == c4;
    if (!fits(e, info, collapsed)) {
      // The type changed (quad <-> triangle, order): the shell moves to a block of its type.
      d.action = ShellAction::kMove;
      d.edit = remove;
      return std::optional<ShellDecision>(std::move(d));
    }
    const Label delta = assembly_ ? shell_label_[e] - d.written : 0;
    std::vector<TokenReplacement> repl;
    if (!assembly_ && d.written != shell_label_[e])
      repl.push_back({rec.label.offset, rec.label.text.size(), std::to_string(shell_label_[e])});
    for (int k = 0; k < info.nodes; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      const std::uint32_t j =
          k < info.corners ? m_.shells.nodes[e][ku] : m_.shells.midside[e][static_cast<std::size_t>(k - info.corners)];
      Result<Label> want = local_node_label(j, delta);
      if (!want) return want.take_error();
      Label have = 0;
      if (parse_label(rec.nodes[ku].text, have) && have == *want) continue;
      repl.push_back({rec.nodes[ku].offset, rec.nodes[ku].text.size(), std::to_string(*want)});
    }
    if (repl.empty()) return std::optional<ShellDecision>();
    d.edit = TextEdit{rec.begin, rec.content_end - rec.begin, rewrite_tokens(ctx.text, rec.begin, rec.content_end, repl)};
    return std::optional<ShellDecision>(std::move(d));
  }

  Status shell_edits() {
    // Decisions in parallel chunks, applied in shell order (deterministic).
    const std::size_t n = m_.shells.size();
    const std::size_t chunks = (n + kNodeChunk - 1) / kNodeChunk;
    std::vector<std::vector<ShellDecision>> out(chunks);
    std::vector<std::optional<Error>> errors(chunks);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
      ElementRecord rec;
      for (std::size_t ch = r.begin(); ch != r.end(); ++ch)
        for (std::size_t e = ch * kNodeChunk; e < std::min(n, (ch + 1) * kNodeChunk); ++e) {
          Result<std::optional<ShellDecision>> d = shell_decision(e, rec);
          if (!d) {
            errors[ch] = d.take_error();
            break;
          }
          if (*d) out[ch].push_back(std::move(**d));
        }
    });
    for (auto& e : errors)
      if (e) return std::move(*e);
    std::unordered_map<std::uint32_t, TextEdit> edited;  // shell -> edit of its card
    std::vector<std::uint32_t> edited_order;
    for (auto& chunk : out)
      for (ShellDecision& d : chunk) {
        if (d.action == ShellAction::kNew || d.action == ShellAction::kMove) new_shells_.push_back(d.shell);
        if (d.action == ShellAction::kMove) moved_.push_back(d.shell);
        if (d.action == ShellAction::kDelete) deleted_.emplace_back(d.scope, d.written);
        if (d.action == ShellAction::kNew) continue;
        edited.emplace(d.shell, std::move(d.edit));
        edited_order.push_back(d.shell);
      }
    if (assembly_) {
      std::unordered_map<std::uint32_t, const TextEdit*> view;
      for (auto& [e, t] : edited) view.emplace(e, &t);
      if (Status s = check_shared(src_.shell_cards, view, "shell"); !s) return s;
    }
    std::unordered_map<std::uint64_t, bool> done;
    for (std::uint32_t e : edited_order) {
      const CardRef c = src_.shell_cards[e];
      if (!done.emplace(c.packed, true).second) continue;
      TextEdit& t = edited[e];
      const bool removal = t.replacement.empty() && t.length > 0;
      if (removal && (m_.shells.flags[e] & kShellDeleted)) ++report_.shells_deleted;
      else ++report_.shells_rewritten;
      emit(c.file(), std::move(t));
    }
    return ok_status();
  }

  // ---- element sets --------------------------------------------------------------------------
  Status set_edits() {
    if (deleted_.empty()) return ok_status();
    std::sort(deleted_.begin(), deleted_.end());
    deleted_.erase(std::unique(deleted_.begin(), deleted_.end()), deleted_.end());
    std::map<int, std::vector<Label>> by_scope;
    for (const auto& [scope, label] : deleted_) by_scope[scope].push_back(label);
    std::size_t removed = 0, lines = 0;
    std::string out;
    for (const SetSegment& seg : lay_.elsets) {
      auto it = by_scope.find(seg.scope);
      if (it == by_scope.end()) continue;
      const std::string_view text = src_.files[seg.file].text;
      const std::string eol = line_ending(text);
      for (std::uint64_t pos = seg.begin; pos < seg.end;) {
        const LineSpan ls = line_at(text, pos);
        pos = ls.next;
        const std::string_view line = text.substr(ls.begin, ls.end - ls.begin);
        if (classify_line(line) != LineKind::kData) continue;
        if (!remove_set_labels(line, seg.generate, it->second, eol, out, removed)) continue;
        ++lines;
        if (out.empty())
          emit(seg.file, TextEdit{ls.begin, ls.next - ls.begin, ""});
        else
          emit(seg.file, TextEdit{ls.begin, ls.end - ls.begin, out});
      }
    }
    warn(std::to_string(report_.shells_deleted) + " deleted shell(s) removed from " + std::to_string(lines) +
             " *ELSET line(s); other references to them (loads such as *DLOAD, output requests) are not checked",
         "*ELSET");
    return ok_status();
  }

  // ---- new nodes and shells ------------------------------------------------------------------
  // Where new model data goes: returns the file and offset, or an error for layouts where
  // Abaqus has no single place for it.
  Result<FilePosition> insertion_point() const {
    // Several mesh sources (instances, or a model-level mesh beside one) have separate label
    // spaces; there is no one place for new mesh there.
    bool multi = lay_.instance_scopes.size() > 1;
    if (assembly_)
      for (std::size_t i = 0; i < m_.nodes.size() && !multi; ++i)
        if (card_ok(src_.node_cards[i]) && card_label(src_.node_cards[i]) != node_label_[i]) multi = true;
    if (multi)
      return make_error(ErrorCode::kUnsupported,
                        "adding nodes or shells to an assembly of several instances is not supported");
    if (lay_.instance_scopes.size() == 1) {
      const int s = lay_.instance_scopes[0];
      if (lay_.end_part[static_cast<std::size_t>(s)]) return *lay_.end_part[static_cast<std::size_t>(s)];
      return make_error(ErrorCode::kUnsupported, "the instanced part has no *END PART to add new mesh before");
    }
    FilePosition p;
    p.file = 0;
    p.offset = lay_.first_step ? *lay_.first_step : src_.files[0].text.size();
    return p;
  }

  // TYPE= name for new shells of (part, type): the block of an existing shell of that part
  // and type when there is one, so an S4R part stays S4R.
  std::string type_name_for(std::uint32_t part, ShellType t) {
    if (!type_names_built_) {
      // One pass: the first carded shell of each (part, type) that still sits in a block of
      // that type names it.
      type_names_built_ = true;
      for (std::size_t e = 0; e < m_.shells.size(); ++e) {
        if (!card_ok(src_.shell_cards[e])) continue;
        const auto key = std::make_pair(m_.shells.part[e], static_cast<int>(m_.shells.type[e]));
        if (type_names_.count(key)) continue;
        const std::uint32_t blk = lay_.block_at(src_.shell_cards[e].file(), src_.shell_cards[e].offset());
        if (blk == kNoIndex || !lay_.element_blocks[blk].info.shell ||
            lay_.element_blocks[blk].info.shell_type != m_.shells.type[e])
          continue;
        type_names_.emplace(key, lay_.element_blocks[blk].type);
      }
    }
    auto it = type_names_.find(std::make_pair(part, static_cast<int>(t)));
    return it != type_names_.end() ? it->second : std::string(default_type_name(t));
  }

  Status new_blocks() {
    std::vector<std::uint32_t> nodes;
    for (std::uint32_t i = 0; i < m_.nodes.size(); ++i)
      if (!src_.node_cards[i].valid()) nodes.push_back(i);
    if (nodes.empty() && new_shells_.empty()) return ok_status();
    if (Status s = check_new_labels(); !s) return s;
    Result<FilePosition> at = insertion_point();
    if (!at) return at.take_error();
    const std::string_view text = src_.files[at->file].text;
    const std::string eol = line_ending(text);
    const std::string sep = new_line_separator();
    std::string out;
    if (at->offset == text.size() && !text.empty() && text.back() != '\n') out += eol;
    if (!nodes.empty()) {
      out += "** Meshwright: " + std::to_string(nodes.size()) + " new node(s)" + eol + "*NODE" + eol;
      for (std::uint32_t i : nodes) {
        std::array<double, 3> p{m_.nodes.x[i], m_.nodes.y[i], m_.nodes.z[i]};
        for (double v : p)
          if (!std::isfinite(v))
            return make_error(ErrorCode::kInvalidArgument,
                              "new node " + std::to_string(node_label_[i]) + " has a coordinate that is not a finite number");
        // A single placed instance: its part's nodes are written in the part's own system.
        const std::uint32_t c = instance_cs();
        if (c < src_.coordinate_systems.size()) p = to_local(src_.coordinate_systems[c], p);
        out += std::to_string(node_label_[i]) + sep + shortest_real(p[0]) + sep + shortest_real(p[1]) + sep +
               shortest_real(p[2]) + eol;
      }
      report_.nodes_added += nodes.size();
    }
    // Group new shells by (part, type name) in order of first appearance.
    std::vector<std::pair<std::pair<std::uint32_t, std::string>, std::vector<std::uint32_t>>> groups;
    std::map<std::pair<std::uint32_t, std::string>, std::size_t> group_index;
    std::size_t downgraded = 0, unsectioned = 0;
    for (std::uint32_t e : new_shells_) {
      ShellType t = m_.shells.type[e];
      bool second = is_second_order(t);
      if (second) {
        ElementTypeInfo info = element_type_info(normalize_name(type_name_for(m_.shells.part[e], t)));
        if (!info.shell) info = element_type_info(default_type_name(t));
        if (!fits(e, info)) {
          // Mid-side nodes missing: write the corners as a first-order shell.
          t = m_.shells.is_triangle(e) ? ShellType::kTria3 : ShellType::kQuad4;
          second = false;
          ++downgraded;
        }
      } else if (m_.shells.is_triangle(e) != is_triangle_type(t)) {
        // The corners decide; keep the reduced-integration flavour.
        const bool reduced = t == ShellType::kQuadR || t == ShellType::kTriaR;
        t = m_.shells.is_triangle(e) ? (reduced ? ShellType::kTriaR : ShellType::kTria3)
                                     : (reduced ? ShellType::kQuadR : ShellType::kQuad4);
      }
      std::string type = type_name_for(m_.shells.part[e], t);
      auto key = std::make_pair(m_.shells.part[e], std::move(type));
      auto [it, added] = group_index.emplace(key, groups.size());
      if (added) groups.push_back({std::move(key), {}});
      groups[it->second].second.push_back(e);
    }
    for (const auto& [key, shells] : groups) {
      const auto& [part, type] = key;
      const ElementTypeInfo info = element_type_info(normalize_name(type));
      out += "*ELEMENT, TYPE=" + type;
      if (part < m_.parts.size() && !m_.parts[part].title.empty() && m_.parts[part].title != kUnsectionedTitle) {
        out += ", ELSET=" + quote_name_if_needed(m_.parts[part].title);
        if (m_.parts[part].section == kNoLabel) ++unsectioned;
      } else {
        unsectioned += shells.size();
      }
      out += eol;
      for (std::uint32_t e : shells) {
        std::string line = std::to_string(shell_label_[e]);
        const int nn = info.shell ? info.nodes : (m_.shells.is_triangle(e) ? 3 : 4);
        const int corners = info.shell ? info.corners : nn;
        for (int k = 0; k < nn; ++k) {
          const std::uint32_t j = k < corners ? m_.shells.nodes[e][static_cast<std::size_t>(k)]
                                              : m_.shells.midside[e][static_cast<std::size_t>(k - corners)];
          if (j >= m_.nodes.size())
            return make_error(ErrorCode::kInvalidArgument,
                              "shell " + std::to_string(shell_label_[e]) + " names a node index beyond the nodes");
          line += sep + std::to_string(node_label_[j]);
        }
        out += line + eol;
      }
    }
    report_.shells_added += new_shells_.size() - moved_.size();
    if (downgraded > 0)
      warn(std::to_string(downgraded) + " new second-order shell(s) lack mid-side nodes; written as first-order shells",
           "*ELEMENT");
    if (unsectioned > 0)
      warn(std::to_string(unsectioned) +
               " new shell(s) are in a part without a *SHELL SECTION in the deck; Abaqus needs one for them",
           "*ELEMENT");
    emit(at->file, TextEdit{at->offset, 0, std::move(out)});
    return ok_status();
  }

  // Field separator of new data lines: the style of the deck's first node line.
  std::string new_line_separator() const {
    for (const CardRef c : src_.node_cards) {
      if (!card_ok(c)) continue;
      const std::string_view text = src_.files[c.file()].text;
      const LineSpan ls = line_at(text, c.offset());
      return field_separator(text.substr(ls.begin, ls.end - ls.begin));
    }
    return ", ";
  }

  // The coordinate system of the single placed instance, if it has one.
  std::uint32_t instance_cs() const {
    return lay_.instance_scopes.size() == 1 && src_.coordinate_systems.size() == 1 ? 0 : kNoIndex;
  }

  // New labels must not repeat existing ones (Abaqus rejects duplicates).
  Status check_new_labels() const {
    LabelMap nodes;
    nodes.build(node_label_);
    if (!nodes.duplicates().empty())
      return make_error(ErrorCode::kDuplicate,
                        "node label " + std::to_string(nodes.duplicates().front().first) + " is used twice");
    std::vector<Label> all(shell_label_);
    for (std::size_t e = 0; e < all.size(); ++e)
      if (m_.shells.flags[e] & kShellDeleted) all[e] = kNoLabel;
    all.erase(std::remove(all.begin(), all.end(), kNoLabel), all.end());
    all.insert(all.end(), m_.others.label.begin(), m_.others.label.end());
    LabelMap elems;
    elems.build(all);
    if (!elems.duplicates().empty())
      return make_error(ErrorCode::kDuplicate,
                        "element label " + std::to_string(elems.duplicates().front().first) + " is used twice");
    return ok_status();
  }

  const DeckSource& src_;
  const Model& m_;
  std::vector<std::vector<TextEdit>>& per_file_;
  WriteReport& report_;
  DeckLayout lay_;
  bool assembly_ = false;  // the deck has parts or instances
  std::vector<Label> node_label_, shell_label_;
  std::vector<std::uint32_t> new_shells_, moved_;
  std::vector<std::pair<int, Label>> deleted_;  // (scope, label as written)
  std::map<std::pair<std::uint32_t, int>, std::string> type_names_;
  bool type_names_built_ = false;
};

}  // namespace

Status collect_edits(const Deck& deck, std::vector<std::vector<TextEdit>>& per_file, WriteReport& report) {
  Writer w(deck, per_file, report);
  return w.run();
}

}  // namespace mw::io::abaqus
