#include "core/io/radioss/radioss_layout.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/io/text_fields.h"

namespace mw::io::radioss {

namespace {

// Include nesting deeper than this is almost certainly a mistake (or a fuzzer); real decks
// nest two or three levels.
constexpr int kMaxIncludeDepth = 32;

// Property types whose third card is "N Istrain Thick ...", Thick in columns 21-40
// (Reference Guide: /PROP/TYPE1 SHELL, TYPE9 SH_ORTH, TYPE10 SH_COMP, TYPE11 SH_SANDW,
// TYPE16 SH_FABR).
constexpr std::array<std::string_view, 10> kShellPropertyTypes = {
    "SHELL", "TYPE1", "SH_ORTH", "TYPE9", "SH_COMP", "TYPE10", "SH_SANDW", "TYPE11", "SH_FABR", "TYPE16"};

struct Component {
  std::string_view text;
  std::size_t column = 0;  // 0-based in the keyword line
};

// An id component of a keyword ("/SHELL/12"): a positive integer.
bool component_id(const Component& c, const char* name, Label& out, CardError& err) {
  std::int64_t v = 0;
  if (!parse_int(c.text, v) || v <= 0) {
    err = {c.column, std::string(name) + " in the keyword must be a positive integer, not " + quote_excerpt(c.text)};
    return false;
  }
  out = v;
  return true;
}

bool optional_unit(const Component* c, Label& out, CardError& err) {
  if (c == nullptr || c->text.empty()) return true;
  return component_id(*c, "unit_ID", out, err);
}

// Fills kind, ids and family of `b` from its keyword line.
bool parse_keyword(std::string_view line, Block& b, CardError& err) {
  std::array<Component, 6> comps{};
  std::size_t n = 0;
  std::size_t start = 1;
  while (start <= line.size() && n < comps.size()) {
    std::size_t slash = line.find('/', start);
    if (slash == std::string_view::npos) slash = line.size();
    comps[n++] = Component{trim(line.substr(start, slash - start)), start};
    start = slash + 1;
  }
  while (n > 0 && comps[n - 1].text.empty()) --n;  // "/NODE/" reads as "/NODE"
  if (n == 0) return true;
  const std::string_view name = comps[0].text;
  auto comp = [&](std::size_t i) -> const Component* { return i < n ? &comps[i] : nullptr; };
  auto required_id = [&](std::size_t i, const char* what) -> bool {
    if (comp(i) == nullptr || comp(i)->text.empty()) {
      err = {line.size(),
             std::string("keyword needs a ") + what + ": /" + std::string(name) + "/<" + what + ">"};
      return false;
    }
    return component_id(*comp(i), what, b.id, err);
  };

  if (iequals(name, "BEGIN")) {
    b.kind = BlockKind::kBegin;
  } else if (iequals(name, "END")) {
    if (n == 1) b.kind = BlockKind::kEnd;  // "/END/ENGINE" closes an engine section, not the deck
  } else if (iequals(name, "NODE")) {
    b.kind = BlockKind::kNode;
    return optional_unit(comp(1), b.unit, err);
  } else if (iequals(name, "SHELL") || iequals(name, "SH3N")) {
    b.kind = iequals(name, "SHELL") ? BlockKind::kShell : BlockKind::kSh3n;
    return required_id(1, "part_ID") && optional_unit(comp(2), b.unit, err);
  } else if (const int fam = find_element_family(name); fam >= 0) {
    b.kind = BlockKind::kElement;
    b.family = static_cast<std::int16_t>(fam);
    return required_id(1, "part_ID");
  } else if (const int rig = find_rigid_family(name); rig >= 0) {
    b.kind = BlockKind::kRigid;
    b.family = static_cast<std::int16_t>(rig);
    return required_id(1, "id");
  } else if (iequals(name, "PART")) {
    b.kind = BlockKind::kPart;
    return required_id(1, "part_ID") && optional_unit(comp(2), b.unit, err);
  } else if (iequals(name, "PROP")) {
    // "/PROP/type/prop_ID[/unit_ID]"; a property without a type name is not one we read.
    if (n < 2) return true;
    b.kind = BlockKind::kProp;
    for (std::string_view t : kShellPropertyTypes)
      if (iequals(comps[1].text, t)) b.shell_property = true;
    return required_id(2, "prop_ID") && optional_unit(comp(3), b.unit, err);
  } else if (iequals(name, "MAT")) {
    // "/MAT/law/mat_ID[/unit_ID]": read for the time step only, so a bad id is the reader's
    // warning (id kNoLabel), not an error.
    if (n < 2) return true;
    b.kind = BlockKind::kMaterial;
    b.material_law = static_cast<std::int16_t>(find_material_law(comps[1].text));
    std::int64_t v = 0;
    if (comp(2) != nullptr && parse_int(comp(2)->text, v) && v > 0) b.id = v;
    if (comp(3) != nullptr && parse_int(comp(3)->text, v) && v > 0) b.unit = v;
    return true;
  } else if (iequals(name, "GRNOD")) {
    // Read for rigid bodies only: a group with a bad id is simply not found.
    if (n < 3) return true;
    b.kind = BlockKind::kNodeGroup;
    b.family = iequals(comps[1].text, "NODE") ? kGroupNode
               : iequals(comps[1].text, "PART") ? kGroupPart
               : iequals(comps[1].text, "GRNOD") ? kGroupGrnod
                                                  : -1;
    std::int64_t v = 0;
    if (parse_int(comps[2].text, v) && v > 0) b.id = v;
    return true;
  } else if (iequals(name, "UNIT")) {
    b.kind = BlockKind::kUnit;
    return required_id(1, "unit_ID");
  }
  return true;
}

bool wants_segments(BlockKind k) { return k != BlockKind::kOther && k != BlockKind::kEnd; }

class Scanner {
 public:
  Scanner(const std::vector<SourceFile>& files, const IncludeHandler& on_include, Layout& out)
      : files_(files), on_include_(on_include), out_(out) {}

  Status scan(std::uint32_t file, int depth) {
    std::string_view text = files_[file].text;
    std::uint64_t pos = 0;
    std::uint64_t seg_begin = 0;
    int line_no = 0;
    while (pos < text.size()) {
      const Line l = line_at(text, pos);
      ++line_no;
      pos = l.next;
      const std::string_view s = line_text(text, l);
      if (s.empty() || (s[0] != '/' && s[0] != '#')) continue;  // data, blank or '$' comment
      const LineKind kind = classify_line(s);
      if (kind == LineKind::kKeyword) {
        close_segment(file, seg_begin, l.begin);
        Block b;
        b.file = file;
        b.header = l.begin;
        CardError err;
        if (!parse_keyword(trim(s), b, err))
          return make_error(ErrorCode::kParse, err.message, files_[file].path.string(), line_no,
                            static_cast<int>(err.column) + 1, keyword_text(s));
        seg_begin = l.next;
        // Blocks not read and empty /NODE blocks are not listed (their lines stay in the
        // text): a deck of bare "/X" lines costs no memory per line.
        drop_if_empty();
        if (b.kind == BlockKind::kOther) {
          current_ = -1;
          continue;
        }
        current_ = static_cast<int>(out_.blocks.size());
        out_.blocks.push_back(b);
        if (b.kind == BlockKind::kEnd) {
          if (file == 0) out_.main_end = l.begin;
          return ok_status();  // everything after /END is ignored
        }
      } else if (kind == LineKind::kInclude) {
        close_segment(file, seg_begin, l.begin);
        seg_begin = l.next;
        std::size_t col = 0;
        const std::string_view name = include_target(s, col);
        if (name.empty())
          return make_error(ErrorCode::kParse, "#include names no file", files_[file].path.string(), line_no,
                            static_cast<int>(s.size()) + 1, "#include");
        if (depth + 1 > kMaxIncludeDepth)
          return make_error(ErrorCode::kParse,
                            "includes nested deeper than " + std::to_string(kMaxIncludeDepth) + " levels",
                            files_[file].path.string(), line_no, static_cast<int>(col) + 1, "#include");
        Result<int> child = on_include_(file, name, line_no, static_cast<int>(col) + 1);
        if (!child) return child.take_error();
        if (*child >= 0) {
          Status st = scan(static_cast<std::uint32_t>(*child), depth + 1);
          if (!st) return st;
        }
        text = files_[file].text;  // the handler may have grown `files`
      } else if (kind == LineKind::kEndData && file != 0) {
        close_segment(file, seg_begin, l.begin);
        return ok_status();
      }
    }
    close_segment(file, seg_begin, text.size());
    return ok_status();
  }

 private:
  // The block in force when it is the last one listed, a /NODE block and has no data line.
  void drop_if_empty() {
    if (current_ < 0 || static_cast<std::size_t>(current_) + 1 != out_.blocks.size()) return;
    const Block& b = out_.blocks.back();
    if (b.kind == BlockKind::kNode && b.segment_count == 0) out_.blocks.pop_back();
    current_ = -1;
  }

  void close_segment(std::uint32_t file, std::uint64_t begin, std::uint64_t end) {
    if (current_ < 0 || end <= begin) return;
    Block& b = out_.blocks[static_cast<std::size_t>(current_)];
    if (!wants_segments(b.kind)) return;
    if (b.segment_count == 0) b.first_segment = static_cast<std::uint32_t>(out_.segments.size());
    ++b.segment_count;
    out_.segments.push_back(Segment{static_cast<std::uint32_t>(current_), file, begin, end});
  }

  const std::vector<SourceFile>& files_;
  const IncludeHandler& on_include_;
  Layout& out_;
  int current_ = -1;  // block in force; it continues across include boundaries
};

}  // namespace

Status scan_layout(const std::vector<SourceFile>& files, const IncludeHandler& on_include, Layout& out) {
  out = Layout{};
  if (files.empty()) return ok_status();
  Scanner s(files, on_include, out);
  return s.scan(0, 0);
}

std::string keyword_text(std::string_view line) {
  const std::string_view k = trim(line);
  const bool plain = k.size() <= 80 && std::all_of(k.begin(), k.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
  return plain ? std::string(k) : quote_excerpt(k);
}

std::string block_keyword(const std::vector<SourceFile>& files, const Block& b) {
  const std::string_view text = files[b.file].text;
  return keyword_text(line_text(text, line_at(text, b.header)));
}

CardCursor::CardCursor(const std::vector<SourceFile>& files, const Layout& layout, const Block& block)
    : files_(files),
      layout_(layout),
      seg_(block.first_segment),
      seg_end_(block.first_segment + block.segment_count) {}

bool CardCursor::next(std::uint32_t& file, Line& line) {
  while (seg_ < seg_end_) {
    const Segment& s = layout_.segments[seg_];
    if (!started_) {
      pos_ = s.begin;
      started_ = true;
    }
    const std::string_view text = files_[s.file].text;
    while (pos_ < s.end) {
      const Line l = line_at(text, pos_);
      pos_ = l.next;
      if (classify_line(line_text(text, l)) == LineKind::kComment) continue;
      file = s.file;
      line = l;
      return true;
    }
    ++seg_;
    started_ = false;
  }
  return false;
}

bool length_unit_metres(std::string_view field, double& metres) {
  const std::string_view s = trim(field);
  if (s.empty()) return false;
  double v = 0;
  if (parse_real(s, v)) {
    if (!(v > 0) || !std::isfinite(v)) return false;
    metres = v;
    return true;
  }
  struct Named {
    std::string_view code;
    double metres;
  };
  static constexpr std::array<Named, 5> kNamed = {
      {{"m", 1.0}, {"in", 0.0254}, {"ft", 0.3048}, {"yd", 0.9144}, {"mi", 1609.344}}};
  for (const Named& n : kNamed)
    if (s == n.code) {
      metres = n.metres;
      return true;
    }
  // SI prefix + "m"; prefixes are case-sensitive ("Mm" is a megametre, "mm" a millimetre).
  static constexpr std::array<Named, 19> kPrefix = {{{"y", 1e-24},
                                                     {"z", 1e-21},
                                                     {"a", 1e-18},
                                                     {"f", 1e-15},
                                                     {"p", 1e-12},
                                                     {"n", 1e-9},
                                                     {"mu", 1e-6},
                                                     {"u", 1e-6},
                                                     {"m", 1e-3},
                                                     {"c", 1e-2},
                                                     {"d", 1e-1},
                                                     {"da", 1e1},
                                                     {"h", 1e2},
                                                     {"k", 1e3},
                                                     {"M", 1e6},
                                                     {"G", 1e9},
                                                     {"T", 1e12},
                                                     {"P", 1e15},
                                                     {"E", 1e18}}};
  if (s.size() < 2 || s.back() != 'm') return false;
  const std::string_view prefix = s.substr(0, s.size() - 1);
  for (const Named& p : kPrefix)
    if (prefix == p.code) {
      metres = p.metres;
      return true;
    }
  return false;
}

double LengthUnits::factor(Label unit, bool& known) const {
  known = true;
  if (unit == kNoLabel || unit <= 0) return 1.0;
  for (const auto& [id, m] : local_metres)
    if (id == unit) return m / input_metres;
  known = false;
  return 1.0;
}

LengthUnits read_length_units(const std::vector<SourceFile>& files, const Layout& layout,
                              Diagnostics* warnings) {
  LengthUnits u;
  auto warn = [&](const Block& b, std::string msg) {
    if (warnings == nullptr) return;
    const LineColumn lc = line_column_at(files[b.file].text, b.header);
    warnings->push_back(Diagnostic{Severity::kWarning, files[b.file].path.string(), lc.line, 1,
                                   std::string(block_keyword(files, b)), std::move(msg)});
  };
  // The length field of the k-th card (1-based) of a block, columns 21-40.
  auto length_field = [&](const Block& b, int card) -> std::string_view {
    CardCursor c(files, layout, b);
    std::uint32_t f = 0;
    Line l;
    for (int k = 1; c.next(f, l); ++k)
      if (k == card) return fixed_field(line_text(files[f].text, l), kRealWidth, kRealWidth).text;
    return {};
  };
  bool begin_seen = false;
  for (const Block& b : layout.blocks) {
    if (b.kind == BlockKind::kBegin && !begin_seen) {
      begin_seen = true;
      // Input units on card 3; when blank they default to the work units of card 4.
      std::string_view f = length_field(b, 3);
      if (is_blank(f)) f = length_field(b, 4);
      if (!is_blank(f) && !length_unit_metres(f, u.input_metres)) {
        u.input_metres = 1.0;
        warn(b, "length unit " + quote_excerpt(trim(f)) + " not understood; local unit systems are not converted");
      }
    } else if (b.kind == BlockKind::kUnit) {
      const std::string_view f = length_field(b, 2);
      double m = 0;
      if (length_unit_metres(f, m))
        u.local_metres.emplace_back(b.id, m);
      else
        warn(b, "length unit " + quote_excerpt(trim(f)) + " not understood; lengths in this unit are kept as written");
    }
  }
  return u;
}

std::vector<std::vector<std::uint32_t>> index_segments_by_file(const Layout& layout, std::size_t file_count) {
  std::vector<std::vector<std::uint32_t>> by_file(file_count);
  for (std::size_t i = 0; i < layout.segments.size(); ++i) {
    const Segment& s = layout.segments[i];
    if (s.file < file_count) by_file[s.file].push_back(static_cast<std::uint32_t>(i));
  }
  return by_file;
}

int find_segment(const Layout& layout, const std::vector<std::vector<std::uint32_t>>& by_file,
                 std::uint32_t file, std::uint64_t offset) {
  if (file >= by_file.size()) return -1;
  const std::vector<std::uint32_t>& v = by_file[file];
  // Segments of one file are disjoint and in offset order: the last one starting at or
  // before `offset` is the only candidate.
  auto it = std::upper_bound(v.begin(), v.end(), offset, [&](std::uint64_t off, std::uint32_t si) {
    return off < layout.segments[si].begin;
  });
  if (it == v.begin()) return -1;
  --it;
  const Segment& s = layout.segments[*it];
  return offset < s.end ? static_cast<int>(*it) : -1;
}

std::string place(const std::vector<SourceFile>& files, std::uint32_t file, std::uint64_t offset) {
  if (file >= files.size()) return "?";
  const LineColumn lc = line_column_at(files[file].text, offset);
  return files[file].path.string() + ":" + std::to_string(lc.line);
}

Error error_at(ErrorCode code, const std::vector<SourceFile>& files, std::uint32_t file, std::uint64_t offset,
               std::string keyword, std::string message) {
  const LineColumn lc = line_column_at(files[file].text, offset);
  return make_error(code, std::move(message), files[file].path.string(), lc.line, lc.column,
                    std::move(keyword));
}

}  // namespace mw::io::radioss
