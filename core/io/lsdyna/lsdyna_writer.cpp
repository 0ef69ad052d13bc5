// Lossless LS-DYNA write-back: edits to the source text for what changed in the model.
// The deck is re-scanned with the reader's own scanner (includes matched to the files
// already read), so every card is re-read with the field format it was read with. A node
// card changes only when its label or coordinates differ from the model, a shell card only
// when its label, part or connectivity differ; deleted shells lose all their card lines;
// new nodes and shells go into one new block each before the main file's *END.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/io/format_api.h"
#include "core/io/lsdyna/lsdyna_elements.h"
#include "core/io/lsdyna/lsdyna_format.h"
#include "core/io/lsdyna/lsdyna_parallel.h"
#include "core/io/lsdyna/lsdyna_scan.h"

namespace mw::io::lsdyna {

namespace {

constexpr std::size_t kEntitiesPerTask = 1u << 14;

// The blocks of each file in offset order, to find the block holding a card.
class BlockIndex {
 public:
  BlockIndex(const std::vector<Block>& blocks, std::size_t files) : per_file_(files) {
    for (const Block& b : blocks)
      if (b.file < files) per_file_[b.file].push_back(&b);
  }
  const Block* at(CardRef ref) const {
    if (ref.file() >= per_file_.size()) return nullptr;
    const std::vector<const Block*>& v = per_file_[ref.file()];
    auto it = std::upper_bound(v.begin(), v.end(), ref.offset(),
                               [](std::uint64_t off, const Block* b) { return off < b->body; });
    if (it == v.begin()) return nullptr;
    const Block* b = *(it - 1);
    return ref.offset() < b->end ? b : nullptr;
  }

 private:
  std::vector<std::vector<const Block*>> per_file_;
};

struct FileEdit {
  std::uint32_t file = 0;
  TextEdit edit;
};

// Edits found by one task, with its counts and problems.
struct TaskResult {
  std::vector<FileEdit> edits;
  std::size_t rewritten = 0, deleted = 0;
  Diagnostics warnings;
  std::optional<Error> error;
};

bool same_value(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

Error bad_ref(const DeckSource& src, CardRef ref, const char* what) {
  const std::string file = ref.file() < src.files.size() ? src.files[ref.file()].path.string() : std::string{};
  return make_error(ErrorCode::kInvalidArgument,
                    std::string(what) + " card reference does not point into a block of that kind; was the deck text changed?",
                    file);
}

// The edited line of a card, in its own layout if the texts fit, else in free format.
std::string edited_line(std::string_view line, CardLayout layout, CardFormat format,
                        const std::vector<FieldEdit>& edits) {
  std::string out;
  if (!rewrite_card(line, layout, format, edits, out)) out = free_card(line, layout, format, edits);
  return out;
}

void node_task(const Deck& deck, const BlockIndex& index, const Parameters& params, std::size_t i0, std::size_t i1,
               TaskResult& r) {
  const Nodes& nodes = deck.model.nodes;
  const DeckSource& src = deck.source;
  CardFields f;
  std::vector<FieldEdit> edits;
  for (std::size_t i = i0; i < i1; ++i) {
    const CardRef ref = src.node_cards[i];
    if (!ref.valid()) continue;
    const Block* b = index.at(ref);
    if (b == nullptr || b->kind != BlockKind::kNode) {
      r.error = bad_ref(src, ref, "node");
      return;
    }
    const std::string_view text = src.files[ref.file()].view();
    const LineSpan ln = line_at(text, ref.offset());
    const std::string_view line = text.substr(ln.begin, ln.end - ln.begin);
    const double model[3] = {nodes.x[i], nodes.y[i], nodes.z[i]};
    std::int64_t label = 0;
    double was[3];
    if (fast_node_card(line, b->format, label, was) && label == nodes.label[i] && same_value(was[0], model[0]) &&
        same_value(was[1], model[1]) && same_value(was[2], model[2]))
      continue;  // unchanged, the common case
    split_card(line, kNodeCard, b->format, f);
    edits.clear();
    if (nodes.label[i] != kNoLabel &&
        (read_int(f, 0, &params, label) != FieldStatus::kValue || label != nodes.label[i]))
      edits.push_back({0, label_text(nodes.label[i])});
    for (int k = 0; k < 3; ++k) {
      const FieldStatus s = read_real(f, k + 1, &params, was[k]);
      if (s == FieldStatus::kBlank) was[k] = 0.0;
      if (s == FieldStatus::kUnresolved || s == FieldStatus::kBad) was[k] = std::numeric_limits<double>::quiet_NaN();
      if (same_value(was[k], model[k])) continue;
      if (!std::isfinite(model[k])) {
        if (r.warnings.size() < 20)
          r.warnings.push_back({Severity::kWarning, src.files[ref.file()].path.string(),
                              line_column_at(text, ln.begin).line, 1, "*NODE",
                              "node " + label_text(nodes.label[i]) + " has no finite coordinate; its card keeps the old field"});
        continue;
      }
      edits.push_back({k + 1, f.free ? real_text_exact(model[k])
                                     : real_text(model[k], field_width(kNodeCard[k + 1], b->format))});
    }
    if (edits.empty()) continue;
    r.edits.push_back({ref.file(), TextEdit{ln.begin, ln.end - ln.begin, edited_line(line, kNodeCard, b->format, edits)}});
    ++r.rewritten;
  }
}

void shell_task(const Deck& deck, const BlockIndex& index, const Parameters& params, std::size_t e0, std::size_t e1,
                TaskResult& r) {
  const Model& m = deck.model;
  const DeckSource& src = deck.source;
  CardFields f;
  std::vector<FieldEdit> edits;
  for (std::size_t e = e0; e < e1; ++e) {
    const CardRef ref = src.shell_cards[e];
    if (!ref.valid()) continue;
    const Block* b = index.at(ref);
    if (b == nullptr || b->kind != BlockKind::kElementShell) {
      r.error = bad_ref(src, ref, "shell");
      return;
    }
    const std::string_view text = src.files[ref.file()].view();
    if (m.shells.flags[e] & kShellDeleted) {
      const ElementExtent x = shell_extent(text, *b, ref.offset());
      r.edits.push_back({ref.file(), TextEdit{x.begin, x.end - x.begin, {}}});
      ++r.deleted;
      continue;
    }
    const LineSpan ln = line_at(text, ref.offset());
    const std::string_view line = text.substr(ln.begin, ln.end - ln.begin);
    std::int64_t was[10] = {};
    if (!fast_shell_card(line, b->format, was)) {
      split_card(line, kShellCard, b->format, f);
      for (int k = 0; k < 6; ++k)
        if (read_int(f, k, &params, was[k]) != FieldStatus::kValue) was[k] = 0;
    }
    const bool n4_zero = was[5] == 0;  // triangle written with n4 = 0
    if (n4_zero) was[5] = was[4];
    const std::uint32_t part = m.shells.part[e];
    const Label now[6] = {m.shells.label[e],
                          part < m.parts.size() ? m.parts[part].label : was[1],
                          m.nodes.label[m.shells.nodes[e][0]], m.nodes.label[m.shells.nodes[e][1]],
                          m.nodes.label[m.shells.nodes[e][2]], m.nodes.label[m.shells.nodes[e][3]]};
    edits.clear();
    for (int k = 0; k < 5; ++k)
      if (now[k] != kNoLabel && now[k] != was[k]) edits.push_back({k, label_text(now[k])});
    const bool tri = m.shells.nodes[e][3] == m.shells.nodes[e][2];
    // A triangle keeps n4 = 0 if it was written so; otherwise n4 repeats n3.
    if (!(tri && n4_zero) && now[5] != was[5]) edits.push_back({5, label_text(now[5])});
    if (edits.empty()) continue;
    r.edits.push_back({ref.file(), TextEdit{ln.begin, ln.end - ln.begin, edited_line(line, kShellCard, b->format, edits)}});
    ++r.rewritten;
  }
}

template <class Fn>
Status run_tasks(std::size_t n, Fn fn, std::vector<std::vector<TextEdit>>& per_file, std::size_t& rewritten,
                 std::size_t* deleted, WriteReport& report) {
  const std::size_t tasks = (n + kEntitiesPerTask - 1) / kEntitiesPerTask;
  std::vector<TaskResult> results(tasks);
  for_each_chunk(tasks, true, [&](std::size_t t) {
    fn(t * kEntitiesPerTask, std::min(n, (t + 1) * kEntitiesPerTask), results[t]);
  });
  for (TaskResult& r : results) {
    if (r.error) return std::move(*r.error);
    for (FileEdit& fe : r.edits)
      if (fe.file < per_file.size()) per_file[fe.file].push_back(std::move(fe.edit));
    rewritten += r.rewritten;
    if (deleted != nullptr) *deleted += r.deleted;
    report.warnings.insert(report.warnings.end(), r.warnings.begin(), r.warnings.end());
  }
  return ok_status();
}

std::string_view line_ending(std::string_view text) {
  const std::size_t nl = text.find('\n');
  return nl != std::string_view::npos && nl > 0 && text[nl - 1] == '\r' ? "\r\n" : "\n";
}

Label max_label(std::span<const Label> labels) {
  Label mx = 0;
  for (Label l : labels)
    if (l != kNoLabel) mx = std::max(mx, l);
  return mx;
}

// New nodes and shells (no card yet) as text: one *NODE block and one *ELEMENT_SHELL
// block, labels above the deck's maximum where the model has none.
std::string new_blocks(const Deck& deck, CardFormat deck_format, std::string_view eol, WriteReport& report) {
  const Model& m = deck.model;
  const DeckSource& src = deck.source;
  auto is_new_node = [&](std::size_t i) { return i >= src.node_cards.size() || !src.node_cards[i].valid(); };
  auto is_new_shell = [&](std::size_t e) {
    return (e >= src.shell_cards.size() || !src.shell_cards[e].valid()) && !(m.shells.flags[e] & kShellDeleted);
  };
  std::unordered_map<std::uint32_t, Label> assigned;  // new nodes without a label
  Label next_node = max_label(m.nodes.label);
  std::vector<std::uint32_t> new_nodes;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (!is_new_node(i)) continue;
    new_nodes.push_back(static_cast<std::uint32_t>(i));
    if (m.nodes.label[i] == kNoLabel) assigned[static_cast<std::uint32_t>(i)] = ++next_node;
  }
  auto node_label = [&](std::uint32_t i) {
    auto it = assigned.find(i);
    return it != assigned.end() ? it->second : m.nodes.label[i];
  };
  std::vector<std::uint32_t> new_shells;
  for (std::size_t e = 0; e < m.shells.size(); ++e)
    if (is_new_shell(e)) new_shells.push_back(static_cast<std::uint32_t>(e));

  std::string out;
  if (!new_nodes.empty()) {
    CardFormat fmt = deck_format;
    for (std::uint32_t i : new_nodes)
      if (!label_fits(node_label(i), id_width(fmt))) fmt = CardFormat::kLong;
    out += "*NODE";
    out += format_suffix(fmt, deck_format);
    out += eol;
    out += node_comment(fmt, eol);
    for (std::uint32_t i : new_nodes) append_node_card(out, node_label(i), m.nodes.x[i], m.nodes.y[i], m.nodes.z[i], fmt, eol);
    report.nodes_added = new_nodes.size();
  }
  if (!new_shells.empty()) {
    bool thick = false, off = false, mid = false;
    Label next_shell = max_label(m.shells.label);
    std::vector<Label> eid(new_shells.size()), pid(new_shells.size());
    CardFormat fmt = deck_format;
    for (std::size_t j = 0; j < new_shells.size(); ++j) {
      const std::uint32_t e = new_shells[j];
      eid[j] = m.shells.label[e] == kNoLabel ? ++next_shell : m.shells.label[e];
      const std::uint32_t p = m.shells.part[e];
      pid[j] = p < m.parts.size() && m.parts[p].label != kNoLabel ? m.parts[p].label : 0;
      if (!m.shells.thickness.empty())
        for (double t : m.shells.thickness[e]) thick = thick || std::isfinite(t);
      if (!m.shells.offset.empty()) off = off || std::isfinite(m.shells.offset[e]);
      if (!m.shells.midside.empty())
        for (std::uint32_t n : m.shells.midside[e]) mid = mid || n != kNoIndex;
      bool fits = label_fits(eid[j], id_width(fmt)) && label_fits(pid[j], id_width(fmt));
      for (std::uint32_t n : m.shells.nodes[e]) fits = fits && label_fits(node_label(n), id_width(fmt));
      if (!fits) fmt = CardFormat::kLong;
    }
    out += "*ELEMENT_SHELL";
    if (thick) out += "_THICKNESS";
    if (off) out += "_OFFSET";
    out += format_suffix(fmt, deck_format);
    out += eol;
    out += shell_comment(fmt, eol);
    for (std::size_t j = 0; j < new_shells.size(); ++j) {
      const std::uint32_t e = new_shells[j];
      const auto& n = m.shells.nodes[e];
      const std::array<Label, 4> labels{node_label(n[0]), node_label(n[1]), node_label(n[2]), node_label(n[3])};
      std::array<Label, 4> ms{0, 0, 0, 0};
      bool has_mid = false;
      if (mid)
        for (int k = 0; k < 4; ++k)
          if (m.shells.midside[e][static_cast<std::size_t>(k)] != kNoIndex) {
            ms[static_cast<std::size_t>(k)] = node_label(m.shells.midside[e][static_cast<std::size_t>(k)]);
            has_mid = true;
          }
      append_shell_card(out, eid[j], pid[j], labels, has_mid ? &ms : nullptr, fmt, eol);
      if (thick) {
        const std::array<double, 4> t = m.shells.thickness[e];
        append_real_card(out, t, fmt, eol);
        if (has_mid) append_real_card(out, t, fmt, eol);  // THIC5-8: the corner values
      }
      if (off) {
        const double o = m.shells.offset[e];
        append_real_card(out, std::span<const double>(&o, 1), fmt, eol);
      }
    }
    report.shells_added = new_shells.size();
  }
  return out;
}

}  // namespace

Status collect_edits(const Deck& deck, std::vector<std::vector<TextEdit>>& per_file, WriteReport& report) {
  const DeckSource& src = deck.source;
  const Model& m = deck.model;
  if (src.files.empty()) return make_error(ErrorCode::kInvalidArgument, "deck has no source files");
  if (per_file.size() < src.files.size()) per_file.resize(src.files.size());
  if (src.node_cards.size() > m.nodes.size() || src.shell_cards.size() > m.shells.size())
    return make_error(ErrorCode::kInvalidArgument, "deck has more card references than model entities");
  if (Status st = check_model_arrays(m); !st) return st;

  // Includes are the files already read, matched by parent, line and name.
  const IncludeOpener lookup = [&src](const IncludeRequest& r) -> Result<int> {
    for (std::size_t j = 1; j < src.files.size(); ++j) {
      const SourceFile& f = src.files[j];
      if (f.parent == static_cast<int>(r.parent) && f.include_line == r.line && f.include_name == r.name)
        return static_cast<int>(j);
    }
    return -1;
  };
  Diagnostics scan_warnings;
  ScanSummary summary;
  Result<std::vector<Block>> blocks = scan_deck(src.files, lookup, scan_warnings, &summary);
  if (!blocks) return blocks.take_error();
  Parameters params;
  std::vector<Issue> param_warnings;
  collect_parameters(src.files, *blocks, params, param_warnings);
  const BlockIndex index(*blocks, src.files.size());

  if (Status st = run_tasks(
          src.node_cards.size(),
          [&](std::size_t a, std::size_t b, TaskResult& r) { node_task(deck, index, params, a, b, r); }, per_file,
          report.nodes_rewritten, nullptr, report);
      !st)
    return st;
  if (Status st = run_tasks(
          src.shell_cards.size(),
          [&](std::size_t a, std::size_t b, TaskResult& r) { shell_task(deck, index, params, a, b, r); }, per_file,
          report.shells_rewritten, &report.shells_deleted, report);
      !st)
    return st;

  // New entities go before the main file's *END (or at its end).
  const std::string_view main_text = src.files[0].view();
  std::uint64_t insert_at = main_text.size();
  const CardFormat deck_format = summary.main_format;
  for (const Block& b : *blocks) {
    if (b.file != 0) continue;
    if (b.kind == BlockKind::kEnd) {
      insert_at = b.keyword;
      break;
    }
  }
  const std::string_view eol = line_ending(main_text);
  std::string added = new_blocks(deck, deck_format, eol, report);
  if (!added.empty()) {
    if (insert_at == main_text.size() && !main_text.empty() && main_text.back() != '\n') added.insert(0, eol);
    per_file[0].push_back(TextEdit{insert_at, 0, std::move(added)});
  }
  return ok_status();
}

}  // namespace mw::io::lsdyna
