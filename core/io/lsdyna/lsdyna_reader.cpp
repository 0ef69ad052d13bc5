// LS-DYNA keyword reader: scans the keyword blocks of the main file and its includes, parses
// the blocks Meshwright understands (parameters first, since fields may refer to them from
// anywhere), then resolves labels: node labels of shells and other elements, part labels,
// section thickness. Everything else stays in the source text for the lossless writer.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "core/base/fresh_storage.h"
#include "core/io/format_api.h"
#include "core/io/lsdyna/lsdyna_elements.h"
#include "core/io/lsdyna/lsdyna_read.h"
#include "core/io/lsdyna/lsdyna_scan.h"
#include "core/io/text_fields.h"
#include "core/model/labels.h"
#include "core/model/units.h"

namespace mw::io::lsdyna {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kResolveTask = 1u << 15;

// Opens include files for the scanner: the name relative to the including file's folder,
// then each *INCLUDE_PATH folder; refuses cycles (by canonical path) and runaway counts.
class IncludeFiles {
 public:
  IncludeFiles(std::vector<SourceFile>& files, const ReadOptions& options) : files_(files), options_(options) {
    canonical_.push_back(canonical(files_[0].path));
  }

  Result<int> open(const IncludeRequest& r) {
    if (!options_.follow_includes) return -1;
    const fs::path parent_path = files_[r.parent].path;
    const std::string parent_name = parent_path.string();
    std::vector<std::string> tried;
    fs::path found = find(r, r.name, parent_path, tried);
    if (found.empty() && r.name.find('\\') != std::string::npos) {
      std::string alt = r.name;  // decks written on Windows
      std::replace(alt.begin(), alt.end(), '\\', '/');
      found = find(r, alt, parent_path, tried);
    }
    if (found.empty()) {
      Error e = make_error(ErrorCode::kIo, "include file not found: " + quote_excerpt(r.name), parent_name, r.line, 1, "*INCLUDE");
      for (const std::string& t : tried) e.details.push_back("looked for " + t);
      return e;
    }
    const fs::path c = canonical(found);
    for (std::uint32_t idx : r.chain) {
      if (canonical_[idx] != c) continue;
      Error e = make_error(ErrorCode::kParse, "include cycle: " + r.name + " is already being read", parent_name,
                           r.line, 1, "*INCLUDE");
      for (std::uint32_t j : r.chain) e.details.push_back("reading " + files_[j].path.string());
      return e;
    }
    SourceFile sf;
    // Regular files only, counted against the deck's budget (files, bytes, repeats); large
    // ones stay mapped.
    Result<std::string> text = read_or_map_deck_file(options_, found, sf.mapping);
    Status got = ok_status();
    if (text)
      sf.text = std::move(*text);
    else
      got = text.take_error();
    if (!got) {
      Error e = got.take_error();
      e.message = "cannot read include " + quote_excerpt(r.name) + " (" + e.file + "): " + e.message;
      e.file = parent_name;
      e.line = r.line;
      e.column = 1;
      e.keyword = "*INCLUDE";
      return e;
    }
    sf.path = found;
    sf.include_name = r.name;
    sf.parent = static_cast<int>(r.parent);
    sf.include_line = r.line;
    files_.push_back(std::move(sf));
    canonical_.push_back(c);
    return static_cast<int>(files_.size() - 1);
  }

 private:
  static fs::path canonical(const fs::path& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(p, ec);
    return ec ? p.lexically_normal() : c;
  }

  static fs::path find(const IncludeRequest& r, const std::string& name, const fs::path& parent,
                       std::vector<std::string>& tried) {
    const fs::path np(name);
    std::vector<fs::path> candidates;
    if (np.is_absolute()) {
      candidates.push_back(np);
    } else {
      candidates.push_back(parent.parent_path().empty() ? np : parent.parent_path() / np);
      for (const fs::path& d : r.search_dirs) candidates.push_back(d / np);
    }
    // The first regular file; failing that, the first thing of another kind by that name (a
    // directory, a FIFO, a device), so that opening it says what it is instead of "not found".
    fs::path other;
    for (const fs::path& c : candidates) {
      std::error_code ec;
      const fs::file_status st = fs::status(c, ec);
      if (fs::is_regular_file(st)) return c;
      if (!ec && fs::exists(st) && other.empty()) other = c;
      tried.push_back(c.string());
    }
    return other;
  }

  std::vector<SourceFile>& files_;
  const ReadOptions& options_;
  std::vector<fs::path> canonical_;
};

std::string place(const DeckSource& src, CardRef ref) {
  if (!ref.valid() || ref.file() >= src.files.size()) return "(new)";
  const SourceFile& f = src.files[ref.file()];
  return f.path.string() + ":" + std::to_string(line_column_at(f.view(), ref.offset()).line);
}

Error at_card(const ReadContext& ctx, CardRef ref, ErrorCode code, std::string message, std::string keyword) {
  Issue is;
  is.file = ref.file();
  is.offset = ref.offset();
  is.code = code;
  is.keyword = std::move(keyword);
  is.message = std::move(message);
  return ctx.error(is);
}

// The earliest (by index) later duplicate of a label map, as an Error naming both places.
std::optional<Error> duplicate_error(const ReadContext& ctx, const LabelMap& map, std::span<const CardRef> cards,
                                     const char* what, const char* keyword) {
  if (map.duplicates().empty()) return std::nullopt;
  auto d = *std::min_element(map.duplicates().begin(), map.duplicates().end(),
                             [](const auto& a, const auto& b) { return a.second < b.second; });
  const std::uint32_t first = map.find(d.first);
  Error e = at_card(ctx, cards[d.second], ErrorCode::kDuplicate,
                    std::string(what) + " " + std::to_string(d.first) + " is defined twice", keyword);
  e.details.push_back("first defined at " + place(ctx.deck.source, cards[first]));
  e.details.push_back("defined again at " + place(ctx.deck.source, cards[d.second]));
  if (map.duplicates().size() > 1)
    e.details.push_back(std::to_string(map.duplicates().size() - 1) + " more duplicate " + what + " labels");
  return e;
}

// Resolves labels[i] through `map` into out[i]; returns the lowest i with a missing label.
template <std::size_t N>
std::size_t resolve_labels(const ReadContext& ctx, const LabelMap& map, const std::vector<std::array<Label, N>>& labels,
                           std::vector<std::array<std::uint32_t, N>>& out, bool zero_is_none, std::size_t& missing_count) {
  const std::size_t n = labels.size();
  resize_fresh(out, n);
  missing_count = 0;
  if (n == 0) return 0;
  const std::size_t tasks = (n + kResolveTask - 1) / kResolveTask;
  std::vector<std::size_t> first(tasks, n), count(tasks, 0);
  for_each_chunk(tasks, ctx.parallel, [&](std::size_t t) {
    const std::size_t e1 = std::min(n, (t + 1) * kResolveTask);
    for (std::size_t e = t * kResolveTask; e < e1; ++e) {
      bool bad = false;
      for (std::size_t k = 0; k < N; ++k) {
        if (zero_is_none && labels[e][k] == 0) {
          out[e][k] = kNoIndex;
          continue;
        }
        out[e][k] = map.find(labels[e][k]);
        bad = bad || out[e][k] == kNoIndex;
      }
      if (bad) {
        first[t] = std::min(first[t], e);
        ++count[t];
      }
    }
  });
  missing_count = std::accumulate(count.begin(), count.end(), std::size_t{0});
  return *std::min_element(first.begin(), first.end());
}

Error missing_nodes_error(const ReadContext& ctx, const char* what, Label label, CardRef card,
                          std::span<const Label> wanted, const LabelMap& nodes, std::size_t shells_missing,
                          const std::string& keyword) {
  std::string list;
  std::vector<std::string> details;
  for (Label l : wanted) {
    if (l == 0 || nodes.contains(l)) continue;
    if (std::find(details.begin(), details.end(), "node " + std::to_string(l)) != details.end()) continue;
    list += (list.empty() ? "" : ", ") + std::to_string(l);
    details.push_back("node " + std::to_string(l));
  }
  Error e = at_card(ctx, card, ErrorCode::kReference,
                    std::string(what) + " " + std::to_string(label) + " names nodes that are not defined: " + list,
                    keyword);
  e.details = std::move(details);
  if (shells_missing > 1)
    e.details.push_back(std::to_string(shells_missing - 1) + " more " + what + "s name undefined nodes");
  return e;
}

std::string card_keyword(const ReadContext& ctx, CardRef ref, const std::vector<Block>& blocks) {
  // The block holding a card: blocks of one file are in offset order.
  for (const Block& b : blocks)
    if (b.file == ref.file() && ref.offset() >= b.body && ref.offset() < b.end) return keyword_label(b);
  (void)ctx;
  return {};
}

// Shell parts naming a section no *SECTION_SHELL defines (their thickness is unknown), as
// warnings at their part cards: the first kMaxPartWarnings, then a count. Not where the
// section may be legitimately elsewhere: includes left unread, or a *SECTION_SHELL block
// read only in part. Parts without shells may name *SECTION_SOLID, _BEAM ..., not read.
void warn_missing_sections(ReadContext& ctx, const LabelMap& sections, const std::vector<CardRef>& part_cards,
                           const ScanSummary& summary) {
  constexpr std::size_t kMaxPartWarnings = 10;
  const Model& m = ctx.deck.model;
  if (summary.unread_includes || ctx.sections_partial) return;
  std::vector<std::uint8_t> has_shells(m.parts.size(), 0);
  for (std::uint32_t p : m.shells.part)
    if (p < has_shells.size()) has_shells[p] = 1;
  std::size_t count = 0;
  CardRef last;
  for (std::size_t i = 0; i < part_cards.size() && i < m.parts.size(); ++i) {
    const Part& p = m.parts[i];
    if (p.section == kNoLabel || !has_shells[i] || sections.contains(p.section)) continue;
    last = part_cards[i];
    if (++count > kMaxPartWarnings) continue;
    Issue is;
    is.file = part_cards[i].file();
    is.offset = part_cards[i].offset();
    is.keyword = i < ctx.parts_keyword.size() ? ctx.parts_keyword[i] : "*PART";
    is.message = "part " + std::to_string(p.label) + " names section " + std::to_string(p.section) +
                 ", which no *SECTION_SHELL defines; its thickness is unknown";
    ctx.warn(std::move(is));
  }
  if (count > kMaxPartWarnings) {
    Issue is;  // at the last of them
    is.file = last.file();
    is.offset = last.offset();
    is.keyword = "*PART";
    is.message = std::to_string(count - kMaxPartWarnings) + " more shell parts name sections that are not defined";
    ctx.warn(std::move(is));
  }
}

Status finish(ReadContext& ctx, const std::vector<Block>& blocks, const ScanSummary& summary) {
  Model& m = ctx.deck.model;
  const DeckSource& src = ctx.deck.source;

  // The node map was built (and checked) before the shells were read.
  const LabelMap& node_map = ctx.node_map;
  LabelMap shell_map;
  shell_map.build(m.shells.label);
  if (auto e = duplicate_error(ctx, shell_map, src.shell_cards, "shell", "*ELEMENT_SHELL"))
    return std::move(*e);
  shell_map = LabelMap();  // only needed for the duplicate check

  // Parts and the thickness of their sections.
  std::vector<CardRef> part_cards;
  for (PartDef& d : ctx.parts) {
    m.parts.push_back(std::move(d.part));
    part_cards.push_back(CardRef::make(d.file, d.offset));
    ctx.parts_keyword.push_back(std::move(d.keyword));
  }
  LabelMap missing_sections;
  LabelMap part_map;
  {
    std::vector<Label> labels;
    for (const Part& p : m.parts) labels.push_back(p.label);
    part_map.build(labels);
    if (auto e = duplicate_error(ctx, part_map, part_cards, "part", "*PART")) return std::move(*e);
  }
  {
    std::vector<Label> secids;
    for (const SectionDef& s : ctx.sections) secids.push_back(s.secid);
    LabelMap sec_map;
    sec_map.build(secids);
    for (const auto& [label, later] : sec_map.duplicates()) {
      Issue is;
      is.file = ctx.sections[later].file;
      is.offset = ctx.sections[later].offset;
      is.keyword = "*SECTION_SHELL";
      is.message = "section " + std::to_string(label) + " is defined again; the first definition is used";
      ctx.warn(std::move(is));
    }
    for (Part& p : m.parts) {
      if (p.section == kNoLabel) continue;
      const std::uint32_t s = sec_map.find(p.section);
      if (s != kNoIndex) p.thickness = ctx.sections[s].t1;
    }
    missing_sections = std::move(sec_map);
  }

  // Shell connectivity.
  Shells& sh = m.shells;
  const std::size_t ns = sh.label.size();
  std::size_t missing = 0;
  if (const std::size_t bad = ctx.missing_nodes.shell; ctx.missing_nodes.count > 0)
    return missing_nodes_error(ctx, "shell", sh.label[bad], src.shell_cards[bad], ctx.missing_nodes.labels, node_map,
                               ctx.missing_nodes.count, card_keyword(ctx, src.shell_cards[bad], blocks));
  if (!ctx.shell_mid.empty()) {
    const std::size_t bad_mid = resolve_labels(ctx, node_map, ctx.shell_mid, sh.midside, true, missing);
    if (bad_mid < ns)
      return missing_nodes_error(ctx, "shell", sh.label[bad_mid], src.shell_cards[bad_mid], ctx.shell_mid[bad_mid],
                                 node_map, missing, card_keyword(ctx, src.shell_cards[bad_mid], blocks));
  }
  resize_fresh(sh.type, ns);
  assign_fresh(sh.flags, ns, std::uint8_t{0});
  resize_fresh(sh.part, ns);
  // Types and parts in parallel; parts named by shells but never defined get a
  // placeholder in a sequential pass (in shell order, so labels map deterministically).
  const std::size_t tasks = (ns + kResolveTask - 1) / kResolveTask;
  std::vector<std::uint8_t> undefined(tasks, 0);
  for_each_chunk(tasks, ctx.parallel, [&](std::size_t t) {
    const std::size_t e1 = std::min(ns, (t + 1) * kResolveTask);
    for (std::size_t e = t * kResolveTask; e < e1; ++e) {
      const bool tri = sh.nodes[e][3] == sh.nodes[e][2];
      const bool second = !sh.midside.empty() && (sh.midside[e][0] != kNoIndex || sh.midside[e][1] != kNoIndex ||
                                                  sh.midside[e][2] != kNoIndex || sh.midside[e][3] != kNoIndex);
      sh.type[e] = second ? (tri ? ShellType::kTria6 : ShellType::kQuad8) : (tri ? ShellType::kTria3 : ShellType::kQuad4);
      sh.part[e] = part_map.find(ctx.shell_pid[e]);
      if (sh.part[e] == kNoIndex) undefined[t] = 1;
    }
  });
  if (std::find(undefined.begin(), undefined.end(), 1) != undefined.end()) {
    std::unordered_map<Label, std::uint32_t> placeholders;
    for (std::size_t e = 0; e < ns; ++e) {
      if (sh.part[e] != kNoIndex) continue;
      const Label pid = ctx.shell_pid[e];
      auto it = placeholders.find(pid);
      if (it == placeholders.end()) {
        Part part;
        part.label = pid;
        m.parts.push_back(part);
        it = placeholders.emplace(pid, static_cast<std::uint32_t>(m.parts.size() - 1)).first;
        Issue is;
        is.file = src.shell_cards[e].file();
        is.offset = src.shell_cards[e].offset();
        is.keyword = "*ELEMENT_SHELL";
        is.message = "shells name part " + std::to_string(pid) +
                     ", which the deck does not define; it is added without a title or thickness";
        ctx.warn(std::move(is));
      }
      sh.part[e] = it->second;
    }
  }
  std::vector<std::array<Label, 4>>().swap(ctx.shell_mid);
  warn_missing_sections(ctx, missing_sections, part_cards, summary);

  // Other elements: nodes must exist; parts are optional.
  OtherElements& ot = m.others;
  ot.nodes.resize(ctx.other_node_labels.size());
  for (std::size_t e = 0; e < ot.size(); ++e) {
    for (std::uint32_t k = ot.node_begin[e]; k < ot.node_begin[e + 1]; ++k) {
      ot.nodes[k] = node_map.find(ctx.other_node_labels[k]);
      if (ot.nodes[k] != kNoIndex) continue;
      std::size_t more = 0;
      for (std::size_t e2 = e + 1; e2 < ot.size(); ++e2)
        for (std::uint32_t k2 = ot.node_begin[e2]; k2 < ot.node_begin[e2 + 1]; ++k2)
          if (!node_map.contains(ctx.other_node_labels[k2])) {
            ++more;
            break;
          }
      const std::span<const Label> wanted(ctx.other_node_labels.data() + ot.node_begin[e],
                                          ot.node_begin[e + 1] - ot.node_begin[e]);
      return missing_nodes_error(ctx, ot.kind_names[ot.kind[e]].c_str(), ot.label[e], ctx.other_cards[e], wanted,
                                 node_map, more + 1, card_keyword(ctx, ctx.other_cards[e], blocks));
    }
    if (ctx.other_pid[e] != kNoLabel) ot.part[e] = part_map.find(ctx.other_pid[e]);
  }
  return ok_status();
}

// A main file without *END: cut short, most likely (LS-DYNA decks end with *END; an
// include file need not). At its last line.
Issue truncation_warning(std::string_view text) {
  const bool open_line = !text.empty() && text.back() != '\n';
  Issue is;
  const std::size_t end = text.size() - (open_line || text.empty() ? 0 : 1);  // before the final line end
  const std::size_t nl = end == 0 ? std::string_view::npos : text.rfind('\n', end - 1);
  is.offset = nl == std::string_view::npos ? 0 : nl + 1;
  is.keyword = "*END";
  is.message = std::string("the main file has no *END") + (open_line ? " and its last line has no line end" : "") +
               ": the deck looks truncated; only what comes before its end was read";
  return is;
}

// Line numbers for all warnings in one pass per file (offsets sorted), then in read order.
Diagnostics to_diagnostics(const ReadContext& ctx) {
  const std::vector<Issue>& w = ctx.warnings;
  std::vector<std::size_t> order(w.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return w[a].file != w[b].file ? w[a].file < w[b].file : w[a].offset < w[b].offset;
  });
  std::vector<int> line(w.size(), 1);
  std::uint32_t file = ~0u;
  std::uint64_t at = 0;
  int current = 1;
  for (std::size_t i : order) {
    const std::string_view text = ctx.text(w[i].file);
    if (w[i].file != file) {
      file = w[i].file;
      at = 0;
      current = 1;
    }
    const std::uint64_t off = std::min<std::uint64_t>(w[i].offset, text.size());
    current += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(at),
                                           text.begin() + static_cast<std::ptrdiff_t>(off), '\n'));
    at = off;
    line[i] = current;
  }
  Diagnostics out;
  for (std::size_t i = 0; i < w.size(); ++i)
    out.push_back({Severity::kWarning, ctx.deck.source.files[w[i].file].path.string(), line[i],
                   static_cast<int>(w[i].column), w[i].keyword, w[i].message});
  if (ctx.warnings_left_out > 0)
    out.push_back({Severity::kWarning, ctx.deck.source.files[0].path.string(), 0, 0, {},
                   std::to_string(ctx.warnings_left_out) + " more warnings are left out"});
  return out;
}

// *CONTROL_UNITS: card 1 is LENGTH, TIME, MASS, TEMP (A10 each); LENGTH is m, mm, cm, inch,
// ft or a factor. The deck's length unit when named; a factor or a name Meshwright does not
// know warns and leaves the unit unstated (the commands then infer it).
void read_control_units(ReadContext& ctx, const Block& b) {
  static constexpr FieldSpec kUnitsCard[] = {
      {10, false, "length"}, {10, false, "time"}, {10, false, "mass"}, {10, false, "temp"}};
  const std::string_view text = ctx.text(b.file);
  const std::vector<std::uint64_t> cards = card_lines(text, b.body, b.end);
  if (cards.empty()) return;
  CardFields f;
  const LineSpan card = line_at(text, cards[0]);
  split_card(text.substr(card.begin, card.end - card.begin), kUnitsCard, b.format, f);
  const std::string_view length = trim(field_text(f, 0));
  if (length.empty()) return;  // blank: no statement
  if (const std::optional<LengthUnit> unit = parse_length_unit(length)) {
    const LineColumn lc = line_column_at(text, cards[0]);
    ctx.deck.model.units = DeckUnits{*unit, UnitSource::kStated,
                                     "*CONTROL_UNITS, " + ctx.deck.source.files[b.file].path.filename().string() +
                                         ":" + std::to_string(lc.line)};
    return;
  }
  Issue is;
  is.file = b.file;
  is.offset = cards[0];
  is.column = f.column[0];
  is.keyword = keyword_label(b);
  is.message = "LENGTH " + quote_excerpt(length) +
               " is not a unit Meshwright reads (mm, cm, m, inch, ft); the length unit is inferred from the mesh";
  ctx.warn(std::move(is));
}

}  // namespace

namespace {

Result<Deck> read_source(SourceFile main, const ReadOptions& options) {
  Deck deck;
  deck.source.format = DeckFormat::kLsDyna;
  deck.source.files.push_back(std::move(main));

  IncludeFiles includes(deck.source.files, options);
  const IncludeOpener open = [&includes](const IncludeRequest& r) { return includes.open(r); };
  Diagnostics scan_warnings;
  ScanSummary summary;
  Result<std::vector<Block>> scanned = scan_deck(deck.source.files, open, scan_warnings, &summary);
  if (!scanned) return scanned.take_error();
  const std::vector<Block>& blocks = *scanned;

  ReadContext ctx(deck);
  ctx.parallel = options.parallel;
  ctx.hashed.resize(deck.source.files.size());
  // Parameters first: a field may refer to a parameter defined further down or in an include.
  collect_parameters(deck.source.files, blocks, ctx.params, ctx.warnings);

  // Nodes first, wherever their blocks are, so that shells resolve their nodes as they are
  // read. The node arrays keep the deck's order.
  for (const Block& b : blocks)
    if (b.kind == BlockKind::kNode)
      if (Status st = read_node_block(ctx, b); !st) return st.take_error();
  ctx.node_map.build(deck.model.nodes.label);
  if (auto e = duplicate_error(ctx, ctx.node_map, deck.source.node_cards, "node", "*NODE")) return std::move(*e);

  for (const Block& b : blocks) {
    Status st = ok_status();
    switch (b.kind) {
      case BlockKind::kNode: break;
      case BlockKind::kElementShell: st = read_shell_block(ctx, b); break;
      case BlockKind::kElementOther: st = read_other_element_block(ctx, b); break;
      case BlockKind::kPart: st = read_part_block(ctx, b); break;
      case BlockKind::kSectionShell: st = read_section_block(ctx, b); break;
      case BlockKind::kOther:
        if (is_material_keyword(b.name)) st = read_material_block(ctx, b);
        else if (b.name == "CONTROL_UNITS") read_control_units(ctx, b);
        break;
      default: break;
    }
    if (!st) return st.take_error();
  }
  if (Status st = finish(ctx, blocks, summary); !st) return st.take_error();
  if (!summary.main_end) ctx.warn(truncation_warning(ctx.text(0)));
  link_part_materials(deck.model);

  deck.warnings = std::move(scan_warnings);
  Diagnostics more = to_diagnostics(ctx);
  deck.warnings.insert(deck.warnings.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
  // Mapped files: hash what was read and check nothing changed meanwhile; their pages go
  // back to the page cache.
  for (std::size_t k = 0; k < deck.source.files.size(); ++k)
    if (deck.source.files[k].mapping)
      if (Status st = deck.source.files[k].mapping->seal(std::move(ctx.hashed[k])); !st) return st.take_error();
  return deck;
}

}  // namespace

Result<Deck> read(const fs::path& path, std::string text, const ReadOptions& options) {
  SourceFile main;
  main.path = path;
  main.text = std::move(text);
  return read_source(std::move(main), options);
}

Result<Deck> read_mapped(const fs::path& path, std::shared_ptr<MappedText> text, const ReadOptions& options) {
  SourceFile main;
  main.path = path;
  main.mapping = std::move(text);
  return read_source(std::move(main), options);
}

}  // namespace mw::io::lsdyna
