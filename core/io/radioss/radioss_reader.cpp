// OpenRadioss starter deck reader (*_0000.rad): /NODE, /SHELL, /SH3N, /PART, shell /PROP
// thickness, other element families as "other elements", #include, /BEGIN ... /END.
//
// Two passes: a sequential scan finds the blocks and their data segments across the include
// files (radioss_layout.h); the node and element cards are then parsed in parallel over line
// chunks and concatenated in chunk order, so the result does not depend on the thread count.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "core/io/format_api.h"
#include "core/io/radioss/radioss_cards.h"
#include "core/io/radioss/radioss_layout.h"
#include "core/io/text_fields.h"
#include "core/model/labels.h"

namespace mw::io::radioss {

namespace {

namespace fs = std::filesystem;

// CardRef keeps 16 bits of file index; real decks have a handful of includes.
// Node and element segments are cut into line chunks of about this size for parallel parsing.
constexpr std::uint64_t kChunkBytes = 1u << 18;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct PendingError {
  bool set = false;
  ErrorCode code = ErrorCode::kParse;
  std::uint32_t file = 0;
  std::uint64_t offset = 0;
  std::uint32_t block = 0;
  std::string message;
};

// Part of the deck parsed by one task: a line range of one segment, or a whole block whose
// cards belong together (TETRA10 id + node cards, rigid bodies with a title card).
struct Chunk {
  std::uint32_t block = 0;
  std::uint32_t file = 0;
  std::uint64_t begin = 0, end = 0;
  bool whole_block = false;
};

struct OtherRec {
  Label label;
  std::uint32_t block;
  std::uint32_t first;  // into ChunkOut::other_nodes
  std::uint32_t count;
  std::uint64_t card;
};

// What one chunk parsed, as arrays that are copied into the model at the chunk's offset (a
// chunk holds cards of one block only).
struct ChunkOut {
  std::vector<Label> node_label;
  std::vector<double> x, y, z;
  std::vector<Label> shell_label;
  std::vector<std::array<Label, 4>> shell_nodes;
  std::vector<double> shell_thick;   // 0 = from the property
  std::vector<std::uint64_t> cards;  // node or shell cards
  std::vector<OtherRec> others;
  std::vector<Label> other_nodes;
  bool any_thick = false;
  PendingError error;
  // Filled while resolving shell nodes: first shell of the chunk naming a missing node.
  std::size_t first_missing = SIZE_MAX, missing = 0;
};

struct Reader {
  const fs::path& path;
  const ReadOptions& options;
  Deck deck;
  Layout layout;
  std::vector<double> block_factor;  // length factor of each block's unit system
  bool includes_unread = false;      // an #include was left unopened

  std::vector<SourceFile>& files() { return deck.source.files; }

  Error to_error(const PendingError& e) {
    return error_at(e.code, files(), e.file, e.offset,
                    std::string(block_keyword(files(), layout.blocks[e.block])), e.message);
  }

  void warn(std::uint32_t file, std::uint64_t offset, std::string keyword, std::string message) {
    const LineColumn lc = line_column_at(files()[file].text, offset);
    deck.warnings.push_back(Diagnostic{Severity::kWarning, files()[file].path.string(), lc.line, 1,
                                       std::move(keyword), std::move(message)});
  }
  void warn_block(const Block& b, std::string message) {
    warn(b.file, b.header, std::string(block_keyword(files(), b)), std::move(message));
  }

  // A main file without /END: cut short, most likely (an include file needs none). At its
  // last line.
  void truncation_warning() {
    const std::string_view text = files()[0].text;
    const bool open_line = !text.empty() && text.back() != '\n';
    const std::size_t end = text.size() - (open_line || text.empty() ? 0 : 1);
    const std::size_t nl = end == 0 ? std::string_view::npos : text.rfind('\n', end - 1);
    warn(0, nl == std::string_view::npos ? 0 : nl + 1, "/END",
         std::string("the main file has no /END") + (open_line ? " and its last line has no line end" : "") +
             ": the deck looks truncated; only what comes before its end was read");
  }

  Status load_and_scan(std::string text);
  std::vector<Chunk> make_chunks() const;
  void parse_chunk(const Chunk& c, ChunkOut& out) const;
  Status assemble(const std::vector<Chunk>& chunks, std::vector<ChunkOut>& outs);
  // Runs f(0..n-1), in parallel when the options allow; f must only touch its own outputs.
  template <class F>
  void for_each_chunk(F&& f, std::size_t n) const {
    if (!options.parallel) {
      for (std::size_t i = 0; i < n; ++i) f(i);
      return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i < r.end(); ++i) f(i);
                      });
  }
  Status read_parts(std::unordered_map<Label, std::uint32_t>& part_index);
  void read_materials();
  void read_stated_units();
  void read_rigid_bodies();
  std::uint32_t part_for_block(std::unordered_map<Label, std::uint32_t>& part_index, const Block& b);
};

Status Reader::load_and_scan(std::string text) {
  std::vector<fs::path> canonical;  // parallel to files, for include cycle checks
  auto canon = [](const fs::path& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(p, ec);
    return ec ? p.lexically_normal() : c;
  };
  files().push_back(SourceFile{path, {}, -1, 0, std::move(text)});
  canonical.push_back(canon(path));

  const IncludeHandler on_include = [&](std::uint32_t parent, std::string_view name, int line,
                                        int column) -> Result<int> {
    if (!options.follow_includes) {
      includes_unread = true;
      return -1;
    }
    const std::string where = files()[parent].path.string();
    fs::path p{std::string(name)};
    if (p.is_relative()) p = files()[parent].path.parent_path() / p;
    const fs::path c = canon(p);
    for (int a = static_cast<int>(parent); a >= 0; a = files()[static_cast<std::size_t>(a)].parent) {
      if (canonical[static_cast<std::size_t>(a)] != c) continue;
      Error e = make_error(ErrorCode::kParse, "include cycle: '" + std::string(name) + "' includes itself",
                           where, line, column, "#include");
      for (int b = static_cast<int>(parent); b >= 0; b = files()[static_cast<std::size_t>(b)].parent)
        e.details.push_back("included from " + files()[static_cast<std::size_t>(b)].path.string());
      return e;
    }
    Result<std::string> inc = read_deck_file(options, p);  // regular files only, within the deck's budget
    if (!inc) {
      Error e = make_error(ErrorCode::kIo, "cannot open include file " + quote_excerpt(name), where,
                           line, column, "#include");
      e.details.push_back(inc.error().message + ": " + p.string());
      return e;
    }
    files().push_back(SourceFile{p, std::string(name), static_cast<int>(parent), line, std::move(*inc)});
    canonical.push_back(c);
    return static_cast<int>(files().size() - 1);
  };
  Status st = scan_layout(files(), on_include, layout);
  if (!st) return st;
  if (layout.main_end == kNoOffset) truncation_warning();

  const LengthUnits units = read_length_units(files(), layout, &deck.warnings);
  read_stated_units();
  block_factor.resize(layout.blocks.size(), 1.0);
  for (std::size_t i = 0; i < layout.blocks.size(); ++i) {
    const Block& b = layout.blocks[i];
    if (b.unit == kNoLabel) continue;
    bool known = true;
    block_factor[i] = units.factor(b.unit, known);
    if (!known)
      warn_block(b,
                 "unit_ID " + std::to_string(b.unit) + " is not defined by a /UNIT; lengths kept as written");
  }
  return ok_status();
}

// The deck's length unit where /BEGIN names it by a code ("mm", "m", "in") on the input-units
// card (card 3; blank: the work units of card 4). A real factor such as "1" only says how input
// converts to work units (decks write "1 1 1" for no conversion, whatever their unit), so it
// states no unit and the commands infer one. The first /BEGIN is the main deck's: an included
// dummy carries its own.
void Reader::read_stated_units() {
  const std::vector<SourceFile>& fl = files();
  for (const Block& b : layout.blocks) {
    if (b.kind != BlockKind::kBegin) continue;
    CardCursor cur(fl, layout, b);
    std::uint32_t f = 0;
    Line l;
    std::string_view code;
    std::uint32_t code_file = 0;
    std::uint64_t code_at = 0;
    for (int card = 1; card <= 4 && cur.next(f, l); ++card) {
      if (card < 3) continue;
      const std::string_view v = trim(fixed_field(line_text(fl[f].text, l), kRealWidth, kRealWidth).text);
      if (v.empty()) continue;
      code = v;
      code_file = f;
      code_at = l.begin;
      break;
    }
    double metres = 0;
    if (code.empty() || !std::isalpha(static_cast<unsigned char>(code[0])) || !length_unit_metres(code, metres)) return;
    constexpr std::pair<double, LengthUnit> kUnits[] = {{1e-3, LengthUnit::kMillimetre},
                                                        {1e-2, LengthUnit::kCentimetre},
                                                        {1.0, LengthUnit::kMetre},
                                                        {0.0254, LengthUnit::kInch},
                                                        {0.3048, LengthUnit::kFoot}};
    for (const auto& [m, unit] : kUnits)
      if (std::abs(metres / m - 1.0) < 1e-9)
        deck.model.units = DeckUnits{unit, UnitSource::kStated, "/BEGIN, " + place(fl, code_file, code_at)};
    return;  // a code such as "km" that has no LengthUnit stays unstated: inferred
  }
}

// /RBODY blocks into Model::rigid_bodies: card 2 names the main node (RBID, columns 1-10) and
// the node group of its secondary nodes (Gnod_id, columns 61-70), a /GRNOD/NODE, /PART or
// /GRNOD of those (nested at most kMaxGroupDepth deep). A group of another type (/GRNOD/SURF,
// /GRNOD/GENE ...) or one that is not defined warns: those nodes are not locked.
void Reader::read_rigid_bodies() {
  constexpr int kMaxGroupDepth = 16;
  constexpr std::size_t kGnodColumn = 60;  // RBID, ISENS, NSKEW, ISPHER (10 each), MASS (20)
  const std::vector<SourceFile>& fl = files();
  Model& m = deck.model;
  std::unordered_map<Label, std::uint32_t> group_block;
  bool any_body = false;
  for (std::uint32_t bi = 0; bi < layout.blocks.size(); ++bi) {
    const Block& b = layout.blocks[bi];
    if (b.kind == BlockKind::kNodeGroup && b.id != kNoLabel) group_block.emplace(b.id, bi);
    any_body = any_body || (b.kind == BlockKind::kRigid && rigid_family_name(b.family) == "RBODY");
  }
  if (!any_body) return;
  LabelMap node_map;
  node_map.build(m.nodes.label);
  std::unordered_map<Label, std::uint32_t> part_index;
  for (std::uint32_t p = 0; p < m.parts.size(); ++p) part_index.emplace(m.parts[p].label, p);
  // Nodes per part, built on the first /GRNOD/PART.
  std::vector<std::vector<std::uint32_t>> part_nodes;
  auto nodes_of_parts = [&]() -> const std::vector<std::vector<std::uint32_t>>& {
    if (!part_nodes.empty() || m.parts.empty()) return part_nodes;
    part_nodes.resize(m.parts.size());
    for (std::size_t e = 0; e < m.shells.size(); ++e)
      if (m.shells.part[e] < part_nodes.size())
        for (std::uint32_t n : m.shells.nodes[e]) part_nodes[m.shells.part[e]].push_back(n);
    for (std::size_t o = 0; o < m.others.size(); ++o)
      if (m.others.part[o] < part_nodes.size())
        for (std::uint32_t k = m.others.node_begin[o]; k < m.others.node_begin[o + 1]; ++k)
          part_nodes[m.others.part[o]].push_back(m.others.nodes[k]);
    return part_nodes;
  };
  // The ids on a group's data lines (ten fields of ten columns), title line skipped.
  auto group_ids = [&](const Block& g, std::vector<Label>& ids) {
    CardCursor cur(fl, layout, g);
    std::uint32_t f = 0;
    Line l;
    if (!cur.next(f, l)) return;
    while (cur.next(f, l)) {
      const std::string_view s = line_text(fl[f].text, l);
      for (std::size_t col = 0; col < s.size(); col += 10) {
        Label v = 0;
        CardError err;
        if (read_optional_int(s, col, "id", v, err) && v > 0) ids.push_back(v);
      }
    }
  };
  std::vector<std::uint32_t> nodes;
  std::vector<Label> ids;
  std::string problem;  // the first group that could not be read, for the warning
  // Hostile decks: each group and part is expanded once per body (a group naming itself, or a
  // part listed a million times, costs nothing more), and all bodies together read at most
  // `budget` ids and node references, a multiple of the deck's size.
  std::unordered_set<Label> seen_groups, seen_parts;
  const std::size_t budget = 16 * (m.nodes.size() + 4 * m.shells.size() + m.others.nodes.size()) + (1u << 20);
  std::size_t spent = 0;
  bool over_budget = false;
  auto collect = [&](auto&& self, Label group, int depth) -> void {
    if (over_budget || !seen_groups.insert(group).second) return;
    const auto it = group_block.find(group);
    if (it == group_block.end() || depth > kMaxGroupDepth) {
      if (problem.empty())
        problem = it == group_block.end() ? "node group " + std::to_string(group) + " is not defined"
                                          : "node groups nest deeper than " + std::to_string(kMaxGroupDepth);
      return;
    }
    const Block& g = layout.blocks[it->second];
    ids.clear();
    if (g.family < 0) {
      if (problem.empty()) problem = "node group " + std::to_string(group) + " is " + block_keyword(fl, g) +
                                     ", a type Meshwright does not read";
      return;
    }
    group_ids(g, ids);
    const std::vector<Label> members = ids;
    for (Label id : members) {
      if (++spent > budget) over_budget = true;
      if (over_budget) return;
      if (g.family == kGroupNode) {
        if (const std::uint32_t n = node_map.find(id); n != kNoIndex) nodes.push_back(n);
      } else if (g.family == kGroupPart) {
        if (const auto p = part_index.find(id); p != part_index.end() && seen_parts.insert(id).second) {
          const auto& pn = nodes_of_parts()[p->second];
          spent += pn.size();
          nodes.insert(nodes.end(), pn.begin(), pn.end());
        }
      } else {
        self(self, id, depth + 1);
      }
    }
  };
  for (const Block& b : layout.blocks) {
    if (b.kind != BlockKind::kRigid || rigid_family_name(b.family) != "RBODY") continue;
    CardCursor cur(fl, layout, b);
    std::uint32_t f = 0;
    Line l;
    std::string title;
    if (cur.next(f, l)) title = std::string(trim(line_text(fl[f].text, l)));
    if (!cur.next(f, l)) continue;
    const std::string_view card = line_text(fl[f].text, l);
    Label main = 0, group = 0;
    CardError err;
    nodes.clear();
    problem.clear();
    seen_groups.clear();
    seen_parts.clear();
    if (read_optional_int(card, 0, "RBID", main, err) && main > 0)
      if (const std::uint32_t n = node_map.find(main); n != kNoIndex) nodes.push_back(n);
    if (read_optional_int(card, kGnodColumn, "Gnod_id", group, err) && group > 0) collect(collect, group, 0);
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    const std::string name = "/RBODY " + std::to_string(b.id) + (title.empty() ? "" : " " + quote_excerpt(title, 40));
    if (over_budget && problem.empty()) problem = "node groups hold more members than the deck has nodes and elements many times over";
    if (!problem.empty())
      warn_block(b, "rigid body " + std::to_string(b.id) + ": " + problem + "; those nodes are not locked");
    m.rigid_bodies.add(name, nodes);
  }
}

std::vector<Chunk> Reader::make_chunks() const {
  std::vector<Chunk> chunks;
  for (std::size_t bi = 0; bi < layout.blocks.size(); ++bi) {
    const Block& b = layout.blocks[bi];
    const bool lines = b.kind == BlockKind::kNode || b.kind == BlockKind::kShell ||
                       b.kind == BlockKind::kSh3n ||
                       (b.kind == BlockKind::kElement && !element_family(b.family).id_card_first);
    if (!lines) {
      if (b.kind == BlockKind::kElement || b.kind == BlockKind::kRigid)
        chunks.push_back(Chunk{static_cast<std::uint32_t>(bi), b.file, 0, 0, true});
      continue;
    }
    for (std::uint32_t si = b.first_segment; si < b.first_segment + b.segment_count; ++si) {
      const Segment& s = layout.segments[si];
      const std::string_view text = deck.source.files[s.file].text;
      for (std::uint64_t p = s.begin; p < s.end;) {
        std::uint64_t e = std::min(s.end, p + kChunkBytes);
        if (e < s.end) {
          const void* nl = std::memchr(text.data() + e, '\n', s.end - e);
          e = nl == nullptr ? s.end
                            : static_cast<std::uint64_t>(static_cast<const char*>(nl) - text.data()) + 1;
        }
        chunks.push_back(Chunk{static_cast<std::uint32_t>(bi), s.file, p, e, false});
        p = e;
      }
    }
  }
  return chunks;
}

void Reader::parse_chunk(const Chunk& c, ChunkOut& out) const {
  const std::vector<SourceFile>& fl = deck.source.files;
  const Block& b = layout.blocks[c.block];
  const double factor = block_factor[c.block];
  auto fail = [&](std::uint32_t file, std::uint64_t line_begin, const CardError& err) {
    out.error = PendingError{true, ErrorCode::kParse, file, line_begin + err.column, c.block, err.message};
  };

  if (c.whole_block) {
    CardCursor cur(fl, layout, b);
    std::uint32_t f = 0;
    Line l;
    CardError err;
    if (b.kind == BlockKind::kRigid) {
      // Card 1 is the title; card 2 starts with the main (RBODY, RBE2) or dependent (RBE3) node.
      if (!cur.next(f, l) || !cur.next(f, l)) return;
      Label node = 0;
      if (!read_optional_int(line_text(fl[f].text, l), 0, "node_ID", node, err)) return fail(f, l.begin, err);
      out.others.push_back(OtherRec{b.id, c.block, static_cast<std::uint32_t>(out.other_nodes.size()),
                                    node > 0 ? 1u : 0u, CardRef::make(f, l.begin).packed});
      if (node > 0) out.other_nodes.push_back(node);
      return;
    }
    const ElementFamily& fam = element_family(b.family);  // id card, then node card
    while (cur.next(f, l)) {
      const std::string_view s = line_text(fl[f].text, l);
      if (is_blank(s)) continue;
      OtherRec r{0, c.block, static_cast<std::uint32_t>(out.other_nodes.size()), 0,
                 CardRef::make(f, l.begin).packed};
      if (!read_id_field(s, 0, "element_ID", r.label, err)) return fail(f, l.begin, err);
      if (!cur.next(f, l)) {
        return fail(f, l.end, CardError{0, "element " + std::to_string(r.label) + " has no node card"});
      }
      Label nodes[16];
      int n = 0;
      if (!parse_element_nodes(line_text(fl[f].text, l), false, fam, nodes, n, err))
        return fail(f, l.begin, err);
      r.count = static_cast<std::uint32_t>(n);
      out.other_nodes.insert(out.other_nodes.end(), nodes, nodes + n);
      out.others.push_back(r);
    }
    return;
  }

  const std::string_view text = fl[c.file].text;
  // Cards are at least ~40 bytes: a bound from the chunk size, never from a count in the input.
  const std::uint64_t approx_lines = (c.end - c.begin) / 40 + 1;
  if (b.kind == BlockKind::kNode) {
    out.node_label.reserve(approx_lines);
    out.x.reserve(approx_lines);
    out.y.reserve(approx_lines);
    out.z.reserve(approx_lines);
    out.cards.reserve(approx_lines);
  } else if (b.kind == BlockKind::kShell || b.kind == BlockKind::kSh3n) {
    out.shell_label.reserve(approx_lines);
    out.shell_nodes.reserve(approx_lines);
    out.shell_thick.reserve(approx_lines);
    out.cards.reserve(approx_lines);
  }
  const bool tria = b.kind == BlockKind::kSh3n;
  CardError err;
  for (std::uint64_t pos = c.begin; pos < c.end;) {
    const Line l = line_at(text, pos);
    pos = l.next;
    const std::string_view s = line_text(text, l);
    if (s.empty() || s[0] == '#' || s[0] == '$') continue;
    if (s[0] == ' ' && blank_line(s)) continue;
    const std::uint64_t card = CardRef::make(c.file, l.begin).packed;
    if (b.kind == BlockKind::kNode) {
      NodeCard n;
      if (!parse_node_card(s, n, err)) return fail(c.file, l.begin, err);
      out.node_label.push_back(n.label);
      out.x.push_back(n.xyz[0] * factor);
      out.y.push_back(n.xyz[1] * factor);
      out.z.push_back(n.xyz[2] * factor);
      out.cards.push_back(card);
    } else if (b.kind == BlockKind::kShell || b.kind == BlockKind::kSh3n) {
      ShellCard sc;
      if (!parse_shell_card(s, tria, sc, err)) return fail(c.file, l.begin, err);
      out.shell_label.push_back(sc.label);
      out.shell_nodes.push_back({sc.nodes[0], sc.nodes[1], sc.nodes[2], sc.nodes[3]});
      out.shell_thick.push_back(sc.thick * factor);
      out.any_thick = out.any_thick || sc.thick != 0;
      out.cards.push_back(card);
    } else {
      const ElementFamily& fam = element_family(b.family);
      OtherRec r{0, c.block, static_cast<std::uint32_t>(out.other_nodes.size()), 0, card};
      if (!read_id_field(s, 0, "element_ID", r.label, err)) return fail(c.file, l.begin, err);
      Label nodes[16];
      int n = 0;
      if (!parse_element_nodes(s, true, fam, nodes, n, err)) return fail(c.file, l.begin, err);
      r.count = static_cast<std::uint32_t>(n);
      out.other_nodes.insert(out.other_nodes.end(), nodes, nodes + n);
      out.others.push_back(r);
    }
  }
}

// /PART blocks in deck order, and their property's thickness.
Status Reader::read_parts(std::unordered_map<Label, std::uint32_t>& part_index) {
  const std::vector<SourceFile>& fl = files();
  struct Prop {
    double thickness;
    std::uint64_t header;
    std::uint32_t file;
  };
  std::unordered_map<Label, Prop> props;
  for (std::size_t bi = 0; bi < layout.blocks.size(); ++bi) {
    const Block& b = layout.blocks[bi];
    if (b.kind != BlockKind::kProp) continue;
    double thick = kNaN;
    if (b.shell_property) {
      // Card 1 title, 2 formulation flags, 3 hourglass, 4 "N Istrain Thick ...".
      CardCursor cur(fl, layout, b);
      std::uint32_t f = 0;
      Line l;
      int k = 0;
      while (k < 4 && cur.next(f, l)) ++k;
      if (k == 4) {
        CardError err;
        double t = 0;
        const std::string_view s = line_text(fl[f].text, l);
        if (!read_real_field(s, 2 * kIntWidth, "Thick", false, t, err))
          return error_at(ErrorCode::kParse, fl, f, l.begin + err.column, std::string(block_keyword(fl, b)),
                          err.message);
        if (!is_blank(fixed_field(s, 2 * kIntWidth, kRealWidth).text)) thick = t * block_factor[bi];
      } else {
        warn_block(b, "shell property has no thickness card; the thickness of its parts is unknown");
      }
    }
    auto [it, fresh] = props.emplace(b.id, Prop{thick, b.header, b.file});
    if (!fresh)
      warn_block(b, "property " + std::to_string(b.id) + " is defined again (first at " +
                        place(fl, it->second.file, it->second.header) + "); the first definition is used");
  }

  constexpr std::size_t kMaxPartWarnings = 10;
  std::size_t missing_props = 0;
  std::pair<std::uint32_t, std::uint64_t> last_missing{0, 0};
  for (std::size_t bi = 0; bi < layout.blocks.size(); ++bi) {
    const Block& b = layout.blocks[bi];
    if (b.kind != BlockKind::kPart) continue;
    const std::string kw(block_keyword(fl, b));
    CardCursor cur(fl, layout, b);
    std::uint32_t f = 0;
    Line l;
    Part p;
    p.label = b.id;
    if (cur.next(f, l)) p.title = std::string(trim(line_text(fl[f].text, l)));
    if (!cur.next(f, l))
      return error_at(ErrorCode::kParse, fl, b.file, b.header, kw,
                      "part has no card with prop_ID and mat_ID");
    const std::string_view s = line_text(fl[f].text, l);
    CardError err;
    Label prop = 0, mat = 0;
    if (!read_optional_int(s, 0, "prop_ID", prop, err) ||
        !read_optional_int(s, kIntWidth, "mat_ID", mat, err))
      return error_at(ErrorCode::kParse, fl, f, l.begin + err.column, kw, err.message);
    if (prop > 0) p.section = prop;
    if (mat > 0) p.material = mat;
    if (auto it = props.find(prop); it != props.end()) {
      p.thickness = it->second.thickness;
    } else if (prop > 0 && !includes_unread && ++missing_props <= kMaxPartWarnings) {
      // An unread include may hold it; otherwise the part's thickness is unknown.
      warn(f, l.begin, kw, "part " + std::to_string(b.id) + " names property " + std::to_string(prop) +
                               ", which no /PROP defines; its thickness is unknown");
      last_missing = {f, l.begin};
    } else if (prop > 0 && !includes_unread) {
      last_missing = {f, l.begin};
    }
    auto [it, fresh] = part_index.emplace(p.label, static_cast<std::uint32_t>(deck.model.parts.size()));
    if (!fresh) {
      const Block* first = nullptr;
      for (const Block& o : layout.blocks)
        if (o.kind == BlockKind::kPart && o.id == b.id) {
          first = &o;
          break;
        }
      Error e = error_at(ErrorCode::kDuplicate, fl, b.file, b.header, kw,
                         "part " + std::to_string(b.id) + " is defined twice");
      e.details.push_back("first definition: " + place(fl, first->file, first->header));
      e.details.push_back("second definition: " + place(fl, b.file, b.header));
      return e;
    }
    deck.model.parts.push_back(std::move(p));
  }
  if (missing_props > kMaxPartWarnings)
    warn(last_missing.first, last_missing.second, "/PART",
         std::to_string(missing_props - kMaxPartWarnings) + " more parts name properties that are not defined");
  return ok_status();
}

// /MAT blocks into Model::materials: title, then rho_i, then "E nu" for the laws of
// find_material_law (density only for other laws). Read for the time step only: a bad field is
// a warning naming its line and the value stays unknown. Values are as written; a block with
// its own unit_ID is not converted (only lengths are), so its values are left unknown.
void Reader::read_materials() {
  const std::vector<SourceFile>& fl = files();
  Materials& mats = deck.model.materials;
  for (const Block& b : layout.blocks) {
    if (b.kind != BlockKind::kMaterial) continue;
    const std::string kw(block_keyword(fl, b));
    if (b.id == kNoLabel) {
      warn_block(b, "mat_ID in the keyword is not a positive integer; this material is not read");
      continue;
    }
    CardCursor cur(fl, layout, b);
    std::uint32_t f = 0;
    Line l;
    std::string title;
    if (cur.next(f, l)) title = std::string(trim(line_text(fl[f].text, l)));
    // "/MAT/PLAS_JOHNS" as written, without the ids (the table has the label).
    const std::uint32_t m = mats.add(b.id, kw.substr(0, std::min(kw.size(), kw.find('/', 5))), std::move(title));
    if (b.unit != kNoLabel) {
      warn_block(b, "material " + std::to_string(b.id) + " is given in unit system " + std::to_string(b.unit) +
                        ", which Meshwright does not convert for materials; its parts use the criteria file's material");
      continue;
    }
    const bool elastic = b.material_law >= 0;
    // One real field of a card; a bad one warns (known laws only) and stays NaN.
    auto value = [&](std::string_view line, std::uint32_t file, const Line& at, std::size_t col, const char* name,
                     double& out) {
      if (blank_line(line) || is_blank(fixed_field(line, col, kRealWidth).text)) return;
      CardError err;
      double v = 0;
      if (read_real_field(line, col, name, false, v, err)) {
        out = v;
      } else if (elastic) {
        const LineColumn lc = line_column_at(fl[file].text, at.begin);
        deck.warnings.push_back(Diagnostic{Severity::kWarning, fl[file].path.string(), lc.line,
                                           static_cast<int>(err.column) + 1, kw,
                                           err.message + "; material " + std::to_string(b.id) + " has no " + name +
                                               " (its parts use the criteria file's material)"});
      }
    };
    if (!cur.next(f, l)) {
      if (elastic) warn_block(b, "material " + std::to_string(b.id) + " has no density card");
      continue;
    }
    value(line_text(fl[f].text, l), f, l, 0, "rho_i", mats.density[m]);
    if (!elastic) continue;
    if (!cur.next(f, l)) {
      warn_block(b, "material " + std::to_string(b.id) + " has no card with E and nu");
      continue;
    }
    const std::string_view s = line_text(fl[f].text, l);
    value(s, f, l, 0, "E", mats.youngs_modulus[m]);
    mats.poisson_ratio[m] = 0.0;  // blank nu reads as 0, the Radioss default
    value(s, f, l, kRealWidth, "nu", mats.poisson_ratio[m]);
  }
}

std::uint32_t Reader::part_for_block(std::unordered_map<Label, std::uint32_t>& part_index, const Block& b) {
  auto it = part_index.find(b.id);
  if (it != part_index.end()) return it->second;
  warn_block(b, "part " + std::to_string(b.id) + " is referenced but not defined; added without property");
  Part p;
  p.label = b.id;
  const auto idx = static_cast<std::uint32_t>(deck.model.parts.size());
  deck.model.parts.push_back(std::move(p));
  part_index.emplace(b.id, idx);
  return idx;
}

Status Reader::assemble(const std::vector<Chunk>& chunks, std::vector<ChunkOut>& outs) {
  const std::vector<SourceFile>& fl = files();
  Model& m = deck.model;
  DeckSource& src = deck.source;

  // Nodes in deck order: each chunk's arrays land at its offset, copied in parallel.
  const std::size_t n_chunks = outs.size();
  std::vector<std::size_t> node_at(n_chunks + 1, 0), shell_at(n_chunks + 1, 0);
  for (std::size_t c = 0; c < n_chunks; ++c) {
    node_at[c + 1] = node_at[c] + outs[c].node_label.size();
    shell_at[c + 1] = shell_at[c] + outs[c].shell_label.size();
  }
  const std::size_t n_nodes = node_at.back(), n_shells = shell_at.back();
  if (n_nodes >= kNoIndex || n_shells >= kNoIndex)
    return make_error(ErrorCode::kUnsupported, "more nodes or shells than 32-bit indices address",
                      fl[0].path.string());
  m.nodes.x.resize(n_nodes);
  m.nodes.y.resize(n_nodes);
  m.nodes.z.resize(n_nodes);
  m.nodes.label.resize(n_nodes);
  m.nodes.flags.assign(n_nodes, 0);
  src.node_cards.resize(n_nodes);
  for_each_chunk(
      [&](std::size_t c) {
        ChunkOut& o = outs[c];
        const auto at = static_cast<std::ptrdiff_t>(node_at[c]);
        std::copy(o.node_label.begin(), o.node_label.end(), m.nodes.label.begin() + at);
        std::copy(o.x.begin(), o.x.end(), m.nodes.x.begin() + at);
        std::copy(o.y.begin(), o.y.end(), m.nodes.y.begin() + at);
        std::copy(o.z.begin(), o.z.end(), m.nodes.z.begin() + at);
        if (!o.node_label.empty())
          for (std::size_t i = 0; i < o.cards.size(); ++i)
            src.node_cards[node_at[c] + i] = CardRef{o.cards[i]};
        o.node_label = {};
        o.x = {};
        o.y = {};
        o.z = {};
      },
      n_chunks);
  LabelMap node_map;
  node_map.build(m.nodes.label);
  if (!node_map.duplicates().empty()) {
    std::uint32_t second = kNoIndex;
    for (const auto& d : node_map.duplicates()) second = std::min(second, d.second);
    const Label lbl = m.nodes.label[second];
    const CardRef a = src.node_cards[node_map.find(lbl)], b = src.node_cards[second];
    Error e = error_at(ErrorCode::kDuplicate, fl, b.file(), b.offset(), "/NODE",
                       "node " + std::to_string(lbl) + " is defined twice");
    e.details.push_back("first definition: " + place(fl, a.file(), a.offset()));
    e.details.push_back("second definition: " + place(fl, b.file(), b.offset()));
    if (node_map.duplicates().size() > 1)
      e.details.push_back(std::to_string(node_map.duplicates().size() - 1) + " more duplicate node ids");
    return e;
  }

  std::unordered_map<Label, std::uint32_t> part_index;
  Status st = read_parts(part_index);
  if (!st) return st;
  read_materials();
  std::vector<std::uint32_t> block_part(layout.blocks.size(), kNoIndex);
  for (std::size_t bi = 0; bi < layout.blocks.size(); ++bi) {
    const Block& b = layout.blocks[bi];
    if (b.kind == BlockKind::kShell || b.kind == BlockKind::kSh3n || b.kind == BlockKind::kElement)
      block_part[bi] = part_for_block(part_index, b);
  }

  // Shells: node labels resolved straight from the chunk arrays, in parallel.
  Shells& sh = m.shells;
  sh.nodes.resize(n_shells);
  sh.label.resize(n_shells);
  sh.part.resize(n_shells);
  sh.type.resize(n_shells);
  sh.flags.assign(n_shells, 0);
  src.shell_cards.resize(n_shells);
  bool any_thick = false;
  for (const ChunkOut& o : outs) any_thick = any_thick || o.any_thick;
  if (any_thick) sh.thickness.assign(n_shells, {kNaN, kNaN, kNaN, kNaN});
  for_each_chunk(
      [&](std::size_t c) {
        ChunkOut& o = outs[c];
        if (o.shell_label.empty()) return;
        const Block& b = layout.blocks[chunks[c].block];
        const ShellType type = b.kind == BlockKind::kSh3n ? ShellType::kTria3 : ShellType::kQuad4;
        const std::uint32_t part = block_part[chunks[c].block];
        for (std::size_t i = 0; i < o.shell_label.size(); ++i) {
          const std::size_t e = shell_at[c] + i;
          sh.label[e] = o.shell_label[i];
          sh.part[e] = part;
          sh.type[e] = type;
          src.shell_cards[e] = CardRef{o.cards[i]};
          bool miss = false;
          for (std::size_t k = 0; k < 4; ++k) {
            const std::uint32_t idx = node_map.find(o.shell_nodes[i][k]);
            sh.nodes[e][k] = idx;
            miss = miss || idx == kNoIndex;
          }
          if (miss && o.missing++ == 0) o.first_missing = i;
          if (o.shell_thick[i] != 0)
            sh.thickness[e] = {o.shell_thick[i], o.shell_thick[i], o.shell_thick[i], o.shell_thick[i]};
        }
      },
      n_chunks);
  std::size_t total_missing = 0;
  for (const ChunkOut& o : outs) total_missing += o.missing;
  for (std::size_t c = 0; c < n_chunks && total_missing > 0; ++c) {
    const ChunkOut& o = outs[c];
    if (o.missing == 0) continue;
    // The first shell in deck order that names an undefined node.
    const std::size_t e = shell_at[c] + o.first_missing;
    const CardRef card = src.shell_cards[e];
    const bool tria = sh.type[e] == ShellType::kTria3;
    Error err =
        error_at(ErrorCode::kReference, fl, card.file(), card.offset(), tria ? "/SH3N" : "/SHELL", "");
    std::string labels;
    std::vector<Label> listed;
    for (std::size_t k = 0; k < (tria ? 3u : 4u); ++k) {
      const Label l = o.shell_nodes[o.first_missing][k];
      if (sh.nodes[e][k] != kNoIndex || std::find(listed.begin(), listed.end(), l) != listed.end()) continue;
      listed.push_back(l);
      labels += (labels.empty() ? " " : ", ") + std::to_string(l);
      err.details.push_back("missing node " + std::to_string(l));
    }
    err.message = "shell " + std::to_string(sh.label[e]) + " names nodes that are not defined:" + labels;
    if (total_missing > 1)
      err.details.push_back(std::to_string(total_missing - 1) + " more shells name undefined nodes");
    return err;
  }
  for (ChunkOut& o : outs) {
    o.shell_label = {};
    o.shell_nodes = {};
    o.shell_thick = {};
    o.cards = {};
  }

  // Shell labels: unique per family (/SHELL, /SH3N); the two families may share a label.
  LabelMap shell_map;
  shell_map.build(sh.label);
  std::size_t shared = 0;
  for (const auto& [lbl, second] : shell_map.duplicates()) {
    const std::uint32_t first = shell_map.find(lbl);
    if (sh.type[first] != sh.type[second]) {
      ++shared;
      continue;
    }
    std::uint32_t later = second;
    for (const auto& d : shell_map.duplicates())
      if (sh.type[shell_map.find(d.first)] == sh.type[d.second]) later = std::min(later, d.second);
    const Label dl = sh.label[later];
    const CardRef a = src.shell_cards[shell_map.find(dl)], b = src.shell_cards[later];
    Error e = error_at(ErrorCode::kDuplicate, fl, b.file(), b.offset(),
                       sh.type[later] == ShellType::kTria3 ? "/SH3N" : "/SHELL",
                       "shell " + std::to_string(dl) + " is defined twice");
    e.details.push_back("first definition: " + place(fl, a.file(), a.offset()));
    e.details.push_back("second definition: " + place(fl, b.file(), b.offset()));
    return e;
  }
  if (shared > 0)
    deck.warnings.push_back(Diagnostic{
        Severity::kWarning, fl[0].path.string(), 0, 0, "/SH3N",
        std::to_string(shared) + " triangle ids are also used by 4-node shells; labels are not unique"});

  // Other elements: nodes that are not defined are dropped with one warning.
  std::size_t missing_other = 0;
  std::string first_missing;
  std::vector<std::int32_t> kind_of_block(layout.blocks.size(), -1);
  std::vector<std::uint32_t> idx;
  for (const ChunkOut& o : outs)
    for (const OtherRec& r : o.others) {
      const Block& b = layout.blocks[r.block];
      std::int32_t& kind = kind_of_block[r.block];
      if (kind < 0) {
        const std::string name(b.kind == BlockKind::kRigid ? rigid_family_name(b.family)
                                                           : element_family(b.family).keyword);
        kind = m.others.kind_index(name);
      }
      idx.clear();
      for (std::uint32_t k = 0; k < r.count; ++k) {
        const Label l = o.other_nodes[r.first + k];
        const std::uint32_t ni = node_map.find(l);
        if (ni != kNoIndex) {
          idx.push_back(ni);
        } else if (missing_other++ == 0) {
          first_missing = place(fl, CardRef{r.card}.file(), CardRef{r.card}.offset()) + " (node " +
                          std::to_string(l) + ")";
        }
      }
      m.others.add(r.label, static_cast<std::uint16_t>(kind), block_part[r.block], idx);
    }
  if (missing_other > 0)
    deck.warnings.push_back(
        Diagnostic{Severity::kWarning, fl[0].path.string(), 0, 0, "",
                   std::to_string(missing_other) +
                       " node references of other elements name undefined nodes and are dropped; first at " +
                       first_missing});
  return ok_status();
}

}  // namespace

Result<Deck> read(const std::filesystem::path& path, std::string text, const ReadOptions& options) {
  Reader r{path, options, {}, {}, {}};
  r.deck.source.format = DeckFormat::kRadioss;
  Status st = r.load_and_scan(std::move(text));
  if (!st) return st.take_error();

  const std::vector<Chunk> chunks = r.make_chunks();
  std::vector<ChunkOut> outs(chunks.size());
  r.for_each_chunk([&](std::size_t i) { r.parse_chunk(chunks[i], outs[i]); }, chunks.size());
  // The first failing chunk in deck order is the error reported, whatever the thread count.
  for (const ChunkOut& o : outs)
    if (o.error.set) return r.to_error(o.error);

  st = r.assemble(chunks, outs);
  if (!st) return st.take_error();
  link_part_materials(r.deck.model);
  r.read_rigid_bodies();
  return std::move(r.deck);
}

}  // namespace mw::io::radioss
