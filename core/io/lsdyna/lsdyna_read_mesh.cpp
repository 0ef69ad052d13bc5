// *NODE and *ELEMENT_SHELL blocks: the bulk of every deck, parsed in parallel. A block is
// cut into line-aligned chunks of fixed size (so the result never depends on the thread
// count); a first pass counts each chunk's cards, a second parses them straight into
// their place in the model arrays, fixed-column fast paths first. Multi-card shell
// variants are grouped into elements by a cheap sequential pass, then parsed in groups of
// elements in parallel and appended in order.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/base/byte_scan.h"
#include "core/base/fresh_storage.h"
#include "core/io/lsdyna/lsdyna_elements.h"
#include "core/io/lsdyna/lsdyna_read.h"
#include "core/io/text_fields.h"

namespace mw::io::lsdyna {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint64_t kChunkBytes = 1u << 18;
constexpr std::size_t kElementsPerTask = 4096;

// Line-aligned chunk starts covering [begin, end); the last entry is `end`.
std::vector<std::uint64_t> chunk_starts(std::string_view text, std::uint64_t begin, std::uint64_t end) {
  std::vector<std::uint64_t> s{begin};
  for (std::uint64_t p = begin + kChunkBytes; p < end; p += kChunkBytes) {
    std::uint64_t q = p;
    if (text[q - 1] != '\n') {
      const void* nl = std::memchr(text.data() + q, '\n', end - q);
      q = nl == nullptr ? end : static_cast<std::uint64_t>(static_cast<const char*>(nl) - text.data()) + 1;
    }
    if (q >= end) break;
    if (q > s.back()) s.push_back(q);
  }
  s.push_back(end);
  return s;
}

// What a chunk found besides the entities it wrote in place.
struct ChunkResult {
  std::size_t count = 0;  // entities written (plain node and shell blocks)
  std::uint64_t hash = 0;  // range_hash of the chunk's bytes (mapped files)
  // Shells naming undefined nodes: the chunk's first (index within the chunk), its labels,
  // and how many.
  std::size_t missing_first = 0;
  std::array<Label, 4> missing_labels{};
  std::size_t missing_count = 0;
  void note_missing(std::size_t i, const std::array<Label, 4>& labels) {
    if (missing_count++ > 0) return;
    missing_first = i;
    missing_labels = labels;
  }
  std::vector<Issue> warnings;
  std::optional<Issue> error;
  std::vector<std::pair<std::uint32_t, std::array<Label, 4>>> mid;  // shells with mid-side nodes
};

// Comment and blank lines (blank: only ' ', '\t', '\r', as is_blank). Inline: it runs on
// every line twice (count, then parse), and a card line is non-blank within its first field.
bool skipped_line(std::string_view line) {
  if (line.empty() || line[0] == '$') return true;
  for (const char c : line)
    if (c != ' ' && c != '\t' && c != '\r') return false;
  return true;
}

// Lines of [begin, end): at least as many as the cards parse_nodes / the plain shell
// parser turn into entities (comment and blank lines are the difference). A vectorised
// byte count, so the parse pass is the only one that walks the lines.
std::size_t count_lines(std::string_view text, std::uint64_t begin, std::uint64_t end) {
  if (end <= begin) return 0;
  const char* b = text.data() + begin;
  const char* e = text.data() + end;
  return count_byte(b, e, '\n') + (e[-1] != '\n' ? 1 : 0);
}

// The chunks parsed into slots from at[k] (at[k + 1] - at[k] = their line counts, an upper
// bound); where comment or blank lines left slots unused, moves later chunks down, in
// order, with move(from, to, n). Returns where each chunk's entities now start, and the
// end in the last entry.
template <class Move>
std::vector<std::size_t> close_gaps(const std::vector<std::size_t>& at, const std::vector<ChunkResult>& r,
                                    const Move& move) {
  std::vector<std::size_t> base(at.size());
  base[0] = at[0];
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (at[k] != base[k] && r[k].count > 0) move(at[k], base[k], r[k].count);
    base[k + 1] = base[k] + r[k].count;
  }
  return base;
}

// Moves n items of v from `from` down to `to` (to <= from).
template <class T>
void move_down(std::vector<T>& v, std::size_t from, std::size_t to, std::size_t n) {
  const auto f = v.begin() + static_cast<std::ptrdiff_t>(from);
  std::copy(f, f + static_cast<std::ptrdiff_t>(n), v.begin() + static_cast<std::ptrdiff_t>(to));
}

// Where a chunk's nodes go: the first of its slots in the model arrays.
struct NodeSink {
  Label* label;
  double* x;
  double* y;
  double* z;
  io::CardRef* card;
};

void unresolved_coordinate(const Block& b, std::uint64_t off, const CardFields& f, int k, std::vector<Issue>& w) {
  if (w.size() > kMaxWarningsPerBlock) return;
  Issue is = field_issue(b, off, f, kNodeCard, k, FieldStatus::kUnresolved, false);
  is.message += "; the coordinate is unknown (NaN)";
  w.push_back(std::move(is));
}

// Parses the node lines of [begin, end) into `out`. Stops at the first hard problem.
void parse_nodes(std::string_view text, const Block& b, const Parameters& params, std::uint64_t begin,
                 std::uint64_t end, NodeSink out, ChunkResult& r) {
  CardFields f;
  std::size_t i = 0;
  for (std::uint64_t p = begin; p < end;) {
    const LineSpan ln = line_at(text, p);
    p = ln.next;
    const std::string_view line = text.substr(ln.begin, ln.end - ln.begin);
    if (skipped_line(line)) continue;
    Label label = 0;
    double xyz[3] = {0, 0, 0};
    if (!fast_node_card(line, b.format, label, xyz) || label <= 0) {
      split_card(line, kNodeCard, b.format, f);
      const FieldStatus ls = read_int(f, 0, &params, label);
      if (ls != FieldStatus::kValue || label <= 0) {
        r.error = field_issue(b, ln.begin, f, kNodeCard, 0, ls, true);
        if (ls == FieldStatus::kValue) r.error->message += ": node label " + std::to_string(label) + " is not positive";
        return;
      }
      for (int k = 0; k < 3; ++k) {
        const FieldStatus s = read_real(f, k + 1, &params, xyz[k]);
        if (s == FieldStatus::kValue) continue;
        if (s == FieldStatus::kBlank) {
          xyz[k] = 0.0;  // the manual's default
        } else if (s == FieldStatus::kUnresolved) {
          xyz[k] = kNaN;
          unresolved_coordinate(b, ln.begin, f, k + 1, r.warnings);
        } else {
          r.error = field_issue(b, ln.begin, f, kNodeCard, k + 1, s, false);
          return;
        }
      }
    }
    out.label[i] = label;
    out.x[i] = xyz[0];
    out.y[i] = xyz[1];
    out.z[i] = xyz[2];
    out.card[i] = io::CardRef::make(b.file, ln.begin);
    r.count = ++i;
  }
}

// One shell element as read, node and part labels unresolved.
struct ShellRow {
  Label label = 0, pid = 0;
  std::array<Label, 4> nodes{}, mid{};
  bool has_mid = false;
  std::array<double, 4> thickness{};
  double offset = 0;
  std::uint64_t card = 0;
};

// The shells of one chunk of a block; mid-side nodes are rare, so they are kept sparse.
struct ShellRows : ChunkResult {
  std::vector<Label> label, pid;
  std::vector<std::array<Label, 4>> nodes;
  std::vector<std::array<double, 4>> thickness;
  std::vector<double> offset;
  std::vector<std::uint64_t> card;

  void reserve(std::size_t n, bool thick, bool off) {
    label.reserve(n);
    pid.reserve(n);
    nodes.reserve(n);
    card.reserve(n);
    if (thick) thickness.reserve(n);
    if (off) offset.reserve(n);
  }
  void push(const ShellRow& r, bool thick, bool off) {
    if (r.has_mid) mid.emplace_back(static_cast<std::uint32_t>(label.size()), r.mid);
    label.push_back(r.label);
    pid.push_back(r.pid);
    nodes.push_back(r.nodes);
    card.push_back(r.card);
    if (thick) thickness.push_back(r.thickness);
    if (off) offset.push_back(r.offset);
  }
};

// Fixed-column fast path of a plain shell card.
bool fast_shell(std::string_view line, CardFormat format, std::uint64_t card, ShellRow& r) {
  std::int64_t v[10];
  if (!fast_shell_card(line, format, v) || v[0] <= 0 || v[2] == 0 || v[3] == 0 || v[4] == 0) return false;
  r.label = v[0];
  r.pid = v[1];
  r.nodes = {v[2], v[3], v[4], v[5] == 0 ? v[4] : v[5]};
  r.mid = {v[6], v[7], v[8], v[9]};
  r.has_mid = v[6] != 0 || v[7] != 0 || v[8] != 0 || v[9] != 0;
  r.card = card;
  return true;
}

const char* extra_card_name(const ShellOptions& o, int index, bool mid) {
  if (o.thickness && index-- == 0) return "thickness (THIC1-4)";
  if (o.thickness && mid && index-- == 0) return "mid-side thickness (THIC5-8)";
  if (o.offset && index-- == 0) return "offset";
  return "scalar-node (DOF)";
}

// Reads a real card field where blank means `blank` and an unknown parameter means NaN.
bool shell_real(const Block& b, std::uint64_t off, const CardFields& f, CardLayout layout, int k,
                const Parameters& params, double blank, double& v, ChunkResult& out) {
  const FieldStatus s = read_real(f, k, &params, v);
  if (s == FieldStatus::kValue) return true;
  if (s == FieldStatus::kBlank) {
    v = blank;
    return true;
  }
  if (s == FieldStatus::kUnresolved) {
    v = kNaN;
    if (out.warnings.size() <= kMaxWarningsPerBlock) {
      Issue is = field_issue(b, off, f, layout, k, s, false);
      is.message += "; the value is unknown (NaN)";
      out.warnings.push_back(std::move(is));
    }
    return true;
  }
  out.error = field_issue(b, off, f, layout, k, s, false);
  return false;
}

// Parses the element whose `ncards` cards start at cards[0]; false with out.error set.
bool parse_shell(std::string_view text, const Block& b, const ShellOptions& o, const Parameters& params,
                 const std::uint64_t* cards, std::size_t ncards, ShellRow& row, ChunkResult& out) {
  LineSpan ln = line_at(text, cards[0]);
  const std::string_view line1 = text.substr(ln.begin, ln.end - ln.begin);
  const bool single = !o.thickness && !o.offset && !o.dof;
  if (single && fast_shell(line1, b.format, ln.begin, row)) return true;
  CardFields f;
  split_card(line1, kShellCard, b.format, f);
  std::int64_t v[10] = {};
  for (int k = 0; k < 10; ++k) {
    const FieldStatus s = read_int(f, k, &params, v[k]);
    const bool required = k <= 4;
    if (s == FieldStatus::kValue) {
      if (k == 0 && v[k] <= 0) {
        out.error = field_issue(b, ln.begin, f, kShellCard, k, s, true);
        out.error->message += ": element label " + std::to_string(v[k]) + " is not positive";
        return false;
      }
      if (required && k >= 2 && v[k] == 0) {
        out.error = field_issue(b, ln.begin, f, kShellCard, k, FieldStatus::kBlank, true);
        out.error->message = "field " + std::string(kShellCard[k].name) + " is 0: a shell needs nodes n1 to n3";
        return false;
      }
      continue;
    }
    if (s == FieldStatus::kBlank && !required) {
      v[k] = 0;
      continue;
    }
    out.error = field_issue(b, ln.begin, f, kShellCard, k, s, true);
    return false;
  }
  row.label = v[0];
  row.pid = v[1];
  // n4 = 0 or n4 = n3: a triangle, stored with its third node repeated.
  row.nodes = {v[2], v[3], v[4], v[5] == 0 ? v[4] : v[5]};
  row.card = ln.begin;
  row.mid = {v[6], v[7], v[8], v[9]};
  row.has_mid = v[6] != 0 || v[7] != 0 || v[8] != 0 || v[9] != 0;

  const std::size_t needed = 1 + static_cast<std::size_t>(shell_extra_cards(o, f));
  if (ncards < needed) {
    Issue is;
    is.file = b.file;
    is.offset = ln.begin;
    is.keyword = keyword_label(b);
    is.message = "element " + std::to_string(v[0]) + " has no " +
                 extra_card_name(o, static_cast<int>(ncards) - 1, row.has_mid) + " card: the block ends first";
    out.error = std::move(is);
    return false;
  }
  std::size_t c = 1;
  if (o.thickness) {
    ln = line_at(text, cards[c++]);
    split_card(text.substr(ln.begin, ln.end - ln.begin), kShellThicknessCard, b.format, f);
    for (int k = 0; k < 4; ++k) {
      double& t = row.thickness[static_cast<std::size_t>(k)];
      if (!shell_real(b, ln.begin, f, kShellThicknessCard, k, params, 0.0, t, out)) return false;
      if (t == 0.0) t = kNaN;  // zero: the section's thickness applies
    }
    if (row.has_mid) ++c;  // THIC5-8 stay in the text
  }
  if (o.offset) {
    ln = line_at(text, cards[c++]);
    split_card(text.substr(ln.begin, ln.end - ln.begin), kShellOffsetCard, b.format, f);
    if (!shell_real(b, ln.begin, f, kShellOffsetCard, 0, params, 0.0, row.offset, out)) return false;
  }
  return true;
}

// Appends the chunks' shells, in chunk order, to the context's shell arrays.
void append_shells(ReadContext& ctx, const Block& b, std::vector<ShellRows>& rows, bool thick, bool off) {
  Shells& sh = ctx.deck.model.shells;
  const std::size_t base = sh.label.size();
  std::vector<std::size_t> at(rows.size() + 1, base);
  bool any_mid = !ctx.shell_mid.empty();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    at[k + 1] = at[k] + rows[k].label.size();
    any_mid = any_mid || !rows[k].mid.empty();
  }
  const std::size_t total = at.back();
  sh.label.resize(total);
  ctx.shell_pid.resize(total);
  sh.nodes.resize(total);
  ctx.deck.source.shell_cards.resize(total);
  if (any_mid) ctx.shell_mid.resize(total, {0, 0, 0, 0});
  const std::array<double, 4> none{kNaN, kNaN, kNaN, kNaN};
  if (thick || !sh.thickness.empty()) sh.thickness.resize(total, none);
  if (off || !sh.offset.empty()) sh.offset.resize(total, kNaN);
  for_each_chunk(rows.size(), ctx.parallel, [&](std::size_t k) {
    ShellRows& r = rows[k];
    const std::size_t n = r.label.size();
    const auto o = static_cast<std::ptrdiff_t>(at[k]);
    std::copy_n(r.label.begin(), n, sh.label.begin() + o);
    std::copy_n(r.pid.begin(), n, ctx.shell_pid.begin() + o);
    for (std::size_t i = 0; i < n; ++i)
      if (!ctx.resolve_nodes(r.nodes[i], sh.nodes[at[k] + i])) r.note_missing(i, r.nodes[i]);
    for (std::size_t i = 0; i < n; ++i) ctx.deck.source.shell_cards[at[k] + i] = CardRef::make(b.file, r.card[i]);
    for (const auto& [i, m] : r.mid) ctx.shell_mid[at[k] + i] = m;
    if (thick) std::copy_n(r.thickness.begin(), n, sh.thickness.begin() + o);
    if (off) std::copy_n(r.offset.begin(), n, sh.offset.begin() + o);
  });
  for (std::size_t k = 0; k < rows.size(); ++k)
    ctx.note_missing(at[k] + rows[k].missing_first, rows[k].missing_labels, rows[k].missing_count);
}

// The chunks' hashes, for seal(): each chunk was hashed right after it was parsed, while
// its bytes were in cache (a separate pass over a 108 MB deck took 8-12 ms).
void note_hashes(ReadContext& ctx, const Block& b, const std::vector<std::uint64_t>& starts,
                 const std::vector<ChunkResult>& results) {
  std::vector<HashedRange>& out = ctx.hashed[b.file];
  for (std::size_t k = 0; k < results.size(); ++k) out.push_back({starts[k], starts[k + 1], results[k].hash});
}

template <class Rows>
Status first_error(ReadContext& ctx, std::vector<Rows>& rows) {
  for (Rows& r : rows) ctx.add_warnings(std::move(r.warnings));
  for (const Rows& r : rows)
    if (r.error) return ctx.error(*r.error);
  return ok_status();
}

}  // namespace

Status read_node_block(ReadContext& ctx, const Block& b) {
  const std::string_view text = ctx.text(b.file);
  const bool hash = ctx.hashes(b.file);
  const std::vector<std::uint64_t> starts = chunk_starts(text, b.body, b.end);
  const std::size_t nchunks = starts.size() - 1;
  // Count each chunk's lines, parse the cards straight into place, then close the gaps
  // comment lines left (none in most decks).
  Nodes& nodes = ctx.deck.model.nodes;
  std::vector<std::size_t> at(nchunks + 1, nodes.label.size());
  for_each_chunk(nchunks, ctx.parallel,
                 [&](std::size_t k) { at[k + 1] = count_lines(text, starts[k], starts[k + 1]); });
  for (std::size_t k = 0; k < nchunks; ++k) at[k + 1] += at[k];
  const std::size_t total = at.back();
  if (total >= kNoIndex)
    return make_error(ErrorCode::kUnsupported, "more than 4e9 nodes", ctx.deck.source.files[b.file].path.string());
  // Growing (and zero-filling) the arrays is a good part of the work: one array per task.
  for_each_chunk(6, ctx.parallel, [&](std::size_t k) {
    switch (k) {
      case 0: grow_fresh(nodes.x, total); break;
      case 1: grow_fresh(nodes.y, total); break;
      case 2: grow_fresh(nodes.z, total); break;
      case 3: grow_fresh(nodes.label, total); break;
      case 4: grow_fresh(nodes.flags, total, std::uint8_t{0}); break;
      default: grow_fresh(ctx.deck.source.node_cards, total); break;
    }
  });
  std::vector<ChunkResult> results(nchunks);
  for_each_chunk(nchunks, ctx.parallel, [&](std::size_t k) {
    const std::size_t o = at[k];
    const NodeSink sink{nodes.label.data() + o, nodes.x.data() + o, nodes.y.data() + o, nodes.z.data() + o,
                        ctx.deck.source.node_cards.data() + o};
    parse_nodes(text, b, ctx.params, starts[k], starts[k + 1], sink, results[k]);
    if (hash) results[k].hash = range_hash(text, starts[k], starts[k + 1]);
  });
  if (Status st = first_error(ctx, results); !st) return st;
  if (hash) note_hashes(ctx, b, starts, results);
  const std::size_t end = close_gaps(at, results, [&](std::size_t from, std::size_t to, std::size_t n) {
                            move_down(nodes.x, from, to, n);
                            move_down(nodes.y, from, to, n);
                            move_down(nodes.z, from, to, n);
                            move_down(nodes.label, from, to, n);
                            move_down(ctx.deck.source.node_cards, from, to, n);
                          }).back();
  if (end != total) {
    for (auto* v : {&nodes.x, &nodes.y, &nodes.z}) v->resize(end);
    nodes.label.resize(end);
    nodes.flags.resize(end);
    ctx.deck.source.node_cards.resize(end);
  }
  return ok_status();
}

// *ELEMENT_SHELL without options: one card per element, counted then parsed in place.
static Status read_plain_shells(ReadContext& ctx, const Block& b, const ShellOptions& o) {
  const std::string_view text = ctx.text(b.file);
  const bool hash = ctx.hashes(b.file);
  const std::vector<std::uint64_t> starts = chunk_starts(text, b.body, b.end);
  const std::size_t nchunks = starts.size() - 1;
  Shells& sh = ctx.deck.model.shells;
  std::vector<std::size_t> at(nchunks + 1, sh.label.size());
  for_each_chunk(nchunks, ctx.parallel,
                 [&](std::size_t k) { at[k + 1] = count_lines(text, starts[k], starts[k + 1]); });
  for (std::size_t k = 0; k < nchunks; ++k) at[k + 1] += at[k];
  const std::size_t total = at.back();
  if (total >= kNoIndex)
    return make_error(ErrorCode::kUnsupported, "more than 4e9 shells", ctx.deck.source.files[b.file].path.string());
  for_each_chunk(4, ctx.parallel, [&](std::size_t k) {
    switch (k) {
      case 0: grow_fresh(sh.label, total); break;
      case 1: grow_fresh(ctx.shell_pid, total); break;
      case 2: grow_fresh(sh.nodes, total); break;
      default: grow_fresh(ctx.deck.source.shell_cards, total); break;
    }
  });
  std::vector<ChunkResult> results(nchunks);
  for_each_chunk(nchunks, ctx.parallel, [&](std::size_t k) {
    ChunkResult& r = results[k];
    ShellRow row;
    std::size_t i = at[k];
    for (std::uint64_t p = starts[k]; p < starts[k + 1];) {
      const LineSpan ln = line_at(text, p);
      p = ln.next;
      if (skipped_line(text.substr(ln.begin, ln.end - ln.begin))) continue;
      const std::uint64_t card = ln.begin;
      if (!parse_shell(text, b, o, ctx.params, &card, 1, row, r)) return;
      sh.label[i] = row.label;
      ctx.shell_pid[i] = row.pid;
      if (!ctx.resolve_nodes(row.nodes, sh.nodes[i])) r.note_missing(i - at[k], row.nodes);
      ctx.deck.source.shell_cards[i] = CardRef::make(b.file, row.card);
      if (row.has_mid) r.mid.emplace_back(static_cast<std::uint32_t>(i - at[k]), row.mid);
      r.count = ++i - at[k];
    }
    if (hash) r.hash = range_hash(text, starts[k], starts[k + 1]);
  });
  if (Status st = first_error(ctx, results); !st) return st;
  if (hash) note_hashes(ctx, b, starts, results);
  const std::vector<std::size_t> base =
      close_gaps(at, results, [&](std::size_t from, std::size_t to, std::size_t n) {
        move_down(sh.label, from, to, n);
        move_down(ctx.shell_pid, from, to, n);
        move_down(sh.nodes, from, to, n);
        move_down(ctx.deck.source.shell_cards, from, to, n);
      });
  for (std::size_t k = 0; k < nchunks; ++k)
    ctx.note_missing(base[k] + results[k].missing_first, results[k].missing_labels, results[k].missing_count);
  const std::size_t end = base.back();
  if (end != total) {
    sh.label.resize(end);
    ctx.shell_pid.resize(end);
    sh.nodes.resize(end);
    ctx.deck.source.shell_cards.resize(end);
  }
  const std::array<double, 4> none{kNaN, kNaN, kNaN, kNaN};
  if (!sh.thickness.empty()) sh.thickness.resize(end, none);
  if (!sh.offset.empty()) sh.offset.resize(end, kNaN);
  bool any_mid = !ctx.shell_mid.empty();
  for (const ChunkResult& r : results) any_mid = any_mid || !r.mid.empty();
  if (any_mid) {
    ctx.shell_mid.resize(end, {0, 0, 0, 0});
    for (std::size_t k = 0; k < nchunks; ++k)
      for (const auto& [i, m] : results[k].mid) ctx.shell_mid[base[k] + i] = m;
  }
  return ok_status();
}

Status read_shell_block(ReadContext& ctx, const Block& b) {
  const ShellOptions o = parse_shell_options(b.name);
  if (!o.known) {
    ctx.warn_unread(b, "option not known to Meshwright; its shells are not read (kept as text)");
    return ok_status();
  }
  const std::string_view text = ctx.text(b.file);
  const bool single_card = !o.thickness && !o.offset && !o.dof && !o.composite;
  if (single_card) return read_plain_shells(ctx, b, o);
  // Several cards per element: group them (a cheap sequential pass), then parse groups of
  // elements in parallel.
  const std::vector<std::uint64_t> cards = card_lines(text, b.body, b.end, true);
  const std::vector<std::uint32_t> first = group_shell_cards(text, cards, o, b.format);
  const std::size_t n = first.size() - 1;
  const std::size_t tasks = (n + kElementsPerTask - 1) / kElementsPerTask;
  std::vector<ShellRows> rows(tasks);
  for_each_chunk(tasks, ctx.parallel, [&](std::size_t k) {
    ShellRows& r = rows[k];
    const std::size_t e0 = k * kElementsPerTask, e1 = std::min(n, e0 + kElementsPerTask);
    r.reserve(e1 - e0, o.thickness, o.offset);
    ShellRow row;
    for (std::size_t e = e0; e < e1; ++e) {
      if (!parse_shell(text, b, o, ctx.params, cards.data() + first[e], first[e + 1] - first[e], row, r)) break;
      r.push(row, o.thickness, o.offset);
    }
  });
  if (Status st = first_error(ctx, rows); !st) return st;
  append_shells(ctx, b, rows, o.thickness, o.offset);
  return ok_status();
}

}  // namespace mw::io::lsdyna
