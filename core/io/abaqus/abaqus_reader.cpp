// Abaqus / CalculiX input reader: walks the main file and its includes in input order, keeps a
// small state machine of the keyword in force (its data lines may continue across *INCLUDE),
// collects nodes, elements, sets, sections, parts and instances per scope, then builds the
// model (abaqus_assemble.cpp).
#include <algorithm>
#include <deque>
#include <filesystem>
#include <unordered_map>

#include "core/io/abaqus/abaqus_internal.h"
#include "core/io/format_api.h"
#include "core/io/text_fields.h"

namespace mw::io::abaqus {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxIncludeDepth = 32;
constexpr int kMaxIncludeRepeats = 16;

enum class Block : std::uint8_t { kNone, kNode, kElement, kElset, kNset, kSection, kInstance, kSystem, kDensity, kElastic };

// Keywords that belong to the *MATERIAL above them (normalized names); any other keyword ends
// the material definition.
bool is_material_option(std::string_view n) {
  static constexpr std::string_view kOptions[] = {
      "DENSITY",  "ELASTIC",     "PLASTIC",      "DAMPING",          "EXPANSION",       "CONDUCTIVITY",
      "SPECIFICHEAT", "HYPERELASTIC", "HYPERFOAM", "VISCOELASTIC",  "DEPVAR",          "USERMATERIAL",
      "DAMAGEINITIATION", "DAMAGEEVOLUTION", "DAMAGESTABILIZATION", "RATEDEPENDENT", "POTENTIAL",
      "CREEP",    "SHEARFAILURE", "TENSILEFAILURE", "DRUCKERPRAGER",  "MOHRCOULOMB",    "CRUSHABLEFOAM",
      "FAILSTRESS", "FAILSTRAIN", "JOHNSONCOOK"};
  for (std::string_view o : kOptions)
    if (n == o) return true;
  return false;
}

class Reader {
 public:
  explicit Reader(const ReadOptions& options) : options_(options) { st_.scopes.emplace_back(); }

  Result<Deck> run(const fs::path& path, std::string text) {
    SourceFile main;
    main.path = path;
    main.text = std::move(text);
    files_.push_back(std::move(main));
    total_bytes_ = files_[0].text.size();
    st_.set_range_budget = kSetRangeBaseBudget + 8 * total_bytes_;
    stack_.push_back(canonical_key(path));
    if (Status s = walk(0, 0); !s) return s.take_error();
    std::vector<SourceFile> files(std::make_move_iterator(files_.begin()), std::make_move_iterator(files_.end()));
    return build_deck(st_, std::move(files), options_);
  }

 private:
  // ---- files and includes ------------------------------------------------------------------
  static std::string canonical_key(const fs::path& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(p, ec);
    if (ec) c = fs::absolute(p, ec).lexically_normal();
    return c.string();
  }

  // Opens the file named by INPUT= of `kw` (relative to the including file) and walks it with
  // the current block state, as Abaqus reads an included file in place.
  Status include(std::uint32_t file, const Keyword& kw, LineCounter& lines, int depth) {
    const Param* p = kw.find("INPUT");
    const std::string& fname = files_[file].path.string();
    if (!p || p->value.empty())
      return error_at(ErrorCode::kParse, "INPUT= parameter missing", fname, files_[file].text, kw.begin,
                      kw.display);
    const int line = lines.line_at(kw.begin) + p->line_delta;
    if (!options_.follow_includes) {
      warn(file, kw.begin, kw.display, "include '" + p->value + "' not followed (follow_includes is off)");
      return ok_status();
    }
    auto fail = [&](ErrorCode code, const std::string& msg) -> Status {
      return make_error(code, msg, fname, line, p->column, kw.display);
    };
    if (depth + 1 > kMaxIncludeDepth)
      return fail(ErrorCode::kParse, "includes nested deeper than " + std::to_string(kMaxIncludeDepth));
    fs::path target = fs::path(p->value);
    if (target.is_relative()) target = files_[file].path.parent_path() / target;
    const std::string key = canonical_key(target);
    for (const std::string& s : stack_)
      if (s == key) {
        std::string chain;
        for (std::size_t i = 0; i < stack_.size(); ++i) chain += fs::path(stack_[i]).filename().string() + " -> ";
        return fail(ErrorCode::kParse, "include cycle: " + chain + fs::path(key).filename().string());
      }
    // A file included again and again (a diamond of includes doubles at every level) would
    // make the deck grow exponentially: a few repeats are allowed, not more.
    if (++include_count_[key] > kMaxIncludeRepeats)
      return fail(ErrorCode::kUnsupported, "'" + p->value + "' is included more than " +
                                               std::to_string(kMaxIncludeRepeats) + " times");
    Result<std::string> text = read_deck_file(options_, target);  // regular files only, within the deck's budget
    if (!text) return fail(ErrorCode::kIo, "cannot open include '" + p->value + "': " + text.error().message);
    total_bytes_ += text->size();
    st_.set_range_budget += 8 * text->size();
    SourceFile sf;
    sf.path = target;
    sf.include_name = p->value;
    sf.parent = static_cast<int>(file);
    sf.include_line = line;
    sf.text = std::move(*text);
    files_.push_back(std::move(sf));
    const auto idx = static_cast<std::uint32_t>(files_.size() - 1);
    stack_.push_back(key);
    Status s = walk(idx, depth + 1);
    stack_.pop_back();
    return s;
  }

  // ---- the walk ----------------------------------------------------------------------------
  Status walk(std::uint32_t file, int depth) {
    const std::string_view text = files_[file].text;  // deque elements never move
    LineCounter lines(text);
    std::uint64_t pos = 0, run = 0;
    while (pos < text.size()) {
      pos = next_keyword_line(text, pos);
      if (pos >= text.size()) break;
      if (Status s = flush(file, run, pos); !s) return s;
      Result<Keyword> kw = parse_keyword(text, pos, files_[file].path.string());
      if (!kw) return kw.take_error();
      pos = run = kw->end;
      if (Status s = on_keyword(file, *kw, lines, depth); !s) return s;
    }
    if (Status s = flush(file, run, text.size()); !s) return s;
    truncation_check(file, run);
    return ok_status();
  }

  // A file cut short (a copy or download that stopped) mostly ends inside a data line: the
  // last line of a *NODE / *ELEMENT / set block without a line end. Said once per file, as it
  // reads like a smaller model otherwise. (A cut exactly at a line end cannot be told apart.)
  void truncation_check(std::uint32_t file, std::uint64_t run) {
    const std::string_view text = files_[file].text;
    if (text.empty() || text.back() == '\n' || block_ == Block::kNone) return;
    const std::size_t nl = text.rfind('\n');
    const std::uint64_t last = nl == std::string_view::npos ? 0 : nl + 1;
    if (last < run || classify_line(text.substr(last)) != LineKind::kData) return;
    warn(file, last, kw_.display,
         "the file ends inside a data line (no line end after " + quote_excerpt(text.substr(last), 40) +
             "): it looks truncated; only what comes before its end was read");
  }

  void warn(std::uint32_t file, std::uint64_t offset, std::string keyword, std::string message) {
    st_.warnings.push_back({file, offset, std::move(keyword), std::move(message)});
  }

  Error error(ErrorCode code, std::uint32_t file, std::uint64_t offset, std::string msg) const {
    return error_at(code, std::move(msg), files_[file].path.string(), files_[file].text, offset, kw_.display);
  }

  Scope& scope() { return st_.scopes[scope_]; }

  std::uint32_t find_or_add_set(bool elset, const std::string& name) {
    Scope& sc = scope();
    auto& index = elset ? sc.elset_index : sc.nset_index;
    auto& sets = elset ? sc.elsets : sc.nsets;
    const std::string key = normalize_name(name);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    sets.push_back(LabelSet{name, {}});
    const auto idx = static_cast<std::uint32_t>(sets.size() - 1);
    index.emplace(key, idx);
    return idx;
  }

  Status on_keyword(std::uint32_t file, const Keyword& kw, LineCounter& lines, int depth) {
    // An *INCLUDE is transparent: the block in force continues inside the included file.
    if (kw.name == "INCLUDE") return include(file, kw, lines, depth);
    kw_ = kw;
    block_ = Block::kNone;
    const std::string& n = kw.name;
    if (n != "MATERIAL" && !is_material_option(n)) material_ = kNoIndex;
    const bool assembly_level = in_assembly_ && !in_instance_;
    if (n == "NODE") {
      if (in_instance_) {
        warn(file, kw.begin, kw.display, "nodes inside *INSTANCE are not read");
        return ok_status();
      }
      const std::string_view sys = kw.value("SYSTEM");
      if (!sys.empty() && !iequals(sys, "R"))
        warn(file, kw.begin, kw.display,
             "SYSTEM=" + quote_excerpt(sys) + " is not supported: coordinates are read as rectangular");
      if (system_active_)
        warn(file, kw.begin, kw.display, "*SYSTEM is not applied: coordinates are read as written");
      block_ = Block::kNode;
    } else if (n == "ELEMENT") {
      const std::string type = normalize_name(kw.value("TYPE"));
      if (type.empty()) return error(ErrorCode::kParse, file, kw.begin, "TYPE= parameter missing");
      if (assembly_level || in_instance_) {
        warn(file, kw.begin, kw.display, "assembly-level elements (TYPE=" + quote_excerpt(type) + ") are kept but not read");
        return ok_status();
      }
      etype_ = element_type_info(type);
      if (etype_.shell && etype_.nodes > etype_.corners) st_.any_second_order = true;
      if (!etype_.shell) {
        auto it = kind_index_.find(type);
        if (it == kind_index_.end()) {
          if (st_.kind_names.size() >= 0xffff)
            return error(ErrorCode::kUnsupported, file, kw.begin, "more than 65535 element types");
          st_.kind_names.push_back(type);
          it = kind_index_.emplace(type, static_cast<std::uint16_t>(st_.kind_names.size() - 1)).first;
          // Once per type: a typo (S4RR) or a type Meshwright lacks reads no shells at all.
          if (etype_.nodes == 0)
            warn(file, kw.begin, kw.display,
                 "element type " + quote_excerpt(type) +
                     " is not known: its elements are kept and written back unchanged but not read as shells "
                     "(a trailing comma continues a record)");
        }
        other_kind_ = it->second;
      }
      const std::string_view elset = kw.value("ELSET");
      block_set_ = elset.empty() ? kNoIndex : find_or_add_set(true, std::string(elset));
      block_ = Block::kElement;
    } else if (n == "ELSET" || n == "NSET") {
      const bool elset = n == "ELSET";
      const std::string_view name = kw.value(elset ? "ELSET" : "NSET");
      if (name.empty()) return error(ErrorCode::kParse, file, kw.begin, std::string(elset ? "ELSET" : "NSET") + "= parameter missing");
      // Assembly-level sets name instance members ("Part-1-1.17"); they do not feed sections.
      if (assembly_level || kw.has("INSTANCE")) return ok_status();
      block_set_ = find_or_add_set(elset, std::string(name));
      generate_ = kw.has("GENERATE");
      block_ = elset ? Block::kElset : Block::kNset;
    } else if (n == "SHELLSECTION" || n == "SHELLGENERALSECTION" || n == "MEMBRANESECTION") {
      const std::string_view elset = kw.value("ELSET");
      if (elset.empty()) return error(ErrorCode::kParse, file, kw.begin, "ELSET= parameter missing");
      ShellSection sec;
      sec.elset = std::string(elset);
      sec.elset_key = normalize_name(elset);
      sec.material = std::string(kw.value("MATERIAL"));
      sec.thickness = std::numeric_limits<double>::quiet_NaN();
      sec.composite = kw.has("COMPOSITE");
      sec.file = file;
      sec.offset = kw.begin;
      sec.keyword = kw.display;
      sec.scope = scope_;
      st_.sections.push_back(std::move(sec));
      block_ = Block::kSection;
    } else if (n == "RIGIDBODY") {
      // The solver moves these sets as one body: relax locks them (core/model/rigid.h).
      ReadState::RigidBodyDef rb;
      rb.elset = normalize_name(kw.value("ELSET"));
      rb.pin_nset = normalize_name(kw.value("PINNSET"));
      rb.tie_nset = normalize_name(kw.value("TIENSET"));
      Label ref = 0;
      if (parse_int(kw.value("REFNODE"), ref) && ref > 0) rb.ref_node = ref;
      rb.scope = scope_;
      rb.file = file;
      rb.offset = kw.begin;
      rb.keyword = kw.display;
      st_.rigid_bodies.push_back(std::move(rb));
    } else if (n == "MATERIAL") {
      const std::string name(kw.value("NAME"));
      const std::string key = normalize_name(name);
      material_ = kNoIndex;  // a repeated name keeps the first definition's values
      if (!key.empty() && !st_.material_index.count(key)) {
        st_.materials.push_back(name);
        material_ = static_cast<std::uint32_t>(st_.materials.size() - 1);
        st_.material_index.emplace(key, material_);
        st_.material_values.resize(st_.materials.size());
        st_.material_values[material_].keyword = kw.display;
      }
    } else if (n == "DENSITY" || n == "ELASTIC") {
      // Read for the explicit time step: the first data line (the first temperature).
      const std::string type = normalize_name(kw.value("TYPE"));
      if (material_ == kNoIndex) {
        // Outside a *MATERIAL (or a repeated one): nothing to attach the values to.
      } else if (n == "ELASTIC" && !type.empty() && type != "ISOTROPIC" && type != "ISO") {
        warn(file, kw.begin, kw.display,
             "TYPE=" + quote_excerpt(kw.value("TYPE")) +
                 " is not read for the time step (isotropic only); parts of this material use the criteria file's material");
      } else {
        block_ = n == "DENSITY" ? Block::kDensity : Block::kElastic;
        material_lines_ = 0;
      }
    } else if (n == "PART") {
      const std::string name(kw.value("NAME"));
      if (name.empty()) return error(ErrorCode::kParse, file, kw.begin, "NAME= parameter missing");
      if (scope_ != 0) return error(ErrorCode::kParse, file, kw.begin, "*PART inside *PART (missing *END PART)");
      const std::string key = normalize_name(name);
      if (st_.part_scope.count(key))
        return error(ErrorCode::kDuplicate, file, kw.begin, "part " + quote_excerpt(name) + " is defined twice");
      st_.scopes.emplace_back();
      st_.scopes.back().name = name;
      scope_ = static_cast<std::uint32_t>(st_.scopes.size() - 1);
      st_.part_scope.emplace(key, scope_);
    } else if (n == "ENDPART") {
      scope_ = 0;
    } else if (n == "ASSEMBLY") {
      in_assembly_ = true;
    } else if (n == "ENDASSEMBLY") {
      in_assembly_ = false;
      in_instance_ = false;
    } else if (n == "INSTANCE") {
      Instance inst;
      inst.name = std::string(kw.value("NAME"));
      inst.part = std::string(kw.value("PART"));
      inst.file = file;
      inst.offset = kw.begin;
      in_instance_ = true;
      if (inst.part.empty()) {
        warn(file, kw.begin, kw.display, "instance " + quote_excerpt(inst.name) + " names no PART=; it is not read");
        return ok_status();
      }
      auto it = st_.part_scope.find(normalize_name(inst.part));
      if (it == st_.part_scope.end())
        return error(ErrorCode::kReference, file, kw.begin,
                     "instance " + quote_excerpt(inst.name) + " names part " + quote_excerpt(inst.part) +
                         ", which is not defined before it");
      inst.scope = it->second;
      ++st_.scopes[it->second].instance_count;
      st_.instances.push_back(std::move(inst));
      instance_lines_ = 0;
      block_ = Block::kInstance;
    } else if (n == "ENDINSTANCE") {
      in_instance_ = false;
    } else if (n == "SYSTEM") {
      // A *SYSTEM with a data line puts later nodes in a local system; one without resets it.
      system_active_ = false;
      block_ = Block::kSystem;
    } else if (n == "NGEN" || n == "NFILL" || n == "NCOPY" || n == "NMAP" || n == "ELGEN" || n == "ELCOPY" ||
               n == "PARAMETER") {
      warn(file, kw.begin, kw.display, "not supported: the nodes or elements it defines or changes are not read");
    }
    // Data lines in another file (INPUT=) are read as if included here.
    if (block_ != Block::kNone && kw.has("INPUT")) return include(file, kw, lines, depth);
    return ok_status();
  }

  // ---- data lines --------------------------------------------------------------------------
  Status flush(std::uint32_t file, std::uint64_t begin, std::uint64_t end) {
    if (begin >= end) return ok_status();
    switch (block_) {
      case Block::kNode: return flush_nodes(file, begin, end);
      case Block::kElement: return flush_elements(file, begin, end);
      case Block::kElset:
      case Block::kNset: return flush_set(file, begin, end);
      case Block::kSection: return flush_section(file, begin, end);
      case Block::kDensity:
      case Block::kElastic: return flush_material(file, begin, end);
      case Block::kInstance: return flush_instance(file, begin, end);
      case Block::kSystem:
        for_each_data_line(file, begin, end, [&](const LineSpan&) {
          system_active_ = true;
          return false;
        });
        return ok_status();
      case Block::kNone: return ok_status();
    }
    return ok_status();
  }

  template <class F>
  void for_each_data_line(std::uint32_t file, std::uint64_t begin, std::uint64_t end, F&& f) {
    const std::string_view text = files_[file].text;
    for (std::uint64_t pos = begin; pos < end;) {
      const LineSpan ls = line_at(text, pos);
      pos = ls.next;
      if (classify_line(text.substr(ls.begin, ls.end - ls.begin)) != LineKind::kData) continue;
      if (!f(ls)) return;
    }
  }

  BlockContext context(std::uint32_t file) const {
    BlockContext ctx;
    ctx.text = files_[file].text;
    ctx.file_name = &files_[file].path.native();
    ctx.file_index = file;
    ctx.keyword = kw_.display;
    ctx.parallel = options_.parallel;
    return ctx;
  }

  Status flush_nodes(std::uint32_t file, std::uint64_t begin, std::uint64_t end) {
    NodeRows rows;
    if (Status s = parse_node_block(context(file), begin, end, rows, st_.warnings); !s) return s;
    for (std::uint64_t& o : rows.offset) o = CardRef::make(file, o).packed;
    NodeRows& dst = scope().nodes;
    if (dst.size() == 0) {
      dst = std::move(rows);  // the usual single big block: no copy
      return ok_status();
    }
    append(dst.label, rows.label);
    append(dst.x, rows.x);
    append(dst.y, rows.y);
    append(dst.z, rows.z);
    append(dst.offset, rows.offset);
    return ok_status();
  }

  Status flush_elements(std::uint32_t file, std::uint64_t begin, std::uint64_t end) {
    ElementRows rows;
    if (Status s = parse_element_block(context(file), begin, end, etype_, rows); !s) return s;
    Scope& sc = scope();
    for (std::uint64_t& o : rows.offset) o = CardRef::make(file, o).packed;
    if (block_set_ != kNoIndex) {
      LabelSet& set = sc.elsets[block_set_];
      for (Label l : rows.label) add_label(set, l);
    }
    const std::size_t n = rows.size();
    if (etype_.shell) {
      ScopeShells& d = sc.shells;
      const std::size_t before = d.size();
      d.type.insert(d.type.end(), n, etype_.shell_type);
      // Mid-side labels stay one per shell once any second-order block appeared.
      constexpr std::array<Label, 4> kNone4{kNoLabel, kNoLabel, kNoLabel, kNoLabel};
      if (!rows.midside.empty()) {
        d.midside.resize(before, kNone4);
        append(d.midside, rows.midside);
      } else if (!d.midside.empty()) {
        d.midside.resize(before + n, kNone4);
      }
      append(d.label, rows.label);
      append(d.corners, rows.corners);
      append(d.card, rows.offset);
    } else {
      ScopeOthers& d = sc.others;
      d.kind.insert(d.kind.end(), n, other_kind_);
      append(d.label, rows.label);
      const std::uint32_t base = d.node_begin.back();
      for (std::size_t i = 1; i < rows.node_begin.size(); ++i) d.node_begin.push_back(base + rows.node_begin[i]);
      d.nodes.insert(d.nodes.end(), rows.nodes.begin(), rows.nodes.end());
      append(d.card, rows.offset);
    }
    return ok_status();
  }

  // Appends src to dst, moving when dst is empty.
  template <class T>
  static void append(std::vector<T>& dst, std::vector<T>& src) {
    if (dst.empty())
      dst = std::move(src);
    else
      dst.insert(dst.end(), src.begin(), src.end());
  }

  // Explicit labels: consecutive ones extend the last range, so "1,\n2,\n3," costs one range.
  static void add_label(LabelSet& set, Label l) {
    if (!set.ranges.empty()) {
      SetRange& r = set.ranges.back();
      if (r.step == 1 && r.last + 1 == l) {
        r.last = l;
        return;
      }
    }
    set.ranges.push_back({l, l, 1});
  }

  Status flush_set(std::uint32_t file, std::uint64_t begin, std::uint64_t end) {
    const bool elset = block_ == Block::kElset;
    const std::string_view text = files_[file].text;
    std::vector<Field> fields;
    Status result = ok_status();
    for_each_data_line(file, begin, end, [&](const LineSpan& ls) {
      const std::string_view line = text.substr(ls.begin, ls.end - ls.begin);
      split_fields(line, fields);
      Scope& sc = scope();
      LabelSet& set = (elset ? sc.elsets : sc.nsets)[block_set_];
      auto bad = [&](const Field& f, const std::string& what) {
        result = error(ErrorCode::kParse, file, ls.begin + f.pos, quote_excerpt(f.text) + " " + what);
        return false;
      };
      if (generate_) {
        Label v[3] = {0, 0, 1};
        int got = 0;
        for (const Field& f : fields) {
          if (f.text.empty()) continue;
          if (got == 3) return bad(f, "is a 4th value; GENERATE takes first, last, increment");
          if (!parse_label(f.text, v[got])) return bad(f, label_problem(f.text) + " (GENERATE)");
          ++got;
        }
        if (got == 0) return true;
        if (got == 1) v[1] = v[0];
        if (v[1] < v[0]) return bad(fields[1], "is below the first label of the GENERATE range");
        if (!spend(1)) return budget_error(file, ls.begin);
        set.ranges.push_back({v[0], v[1], v[2]});
        return true;
      }
      for (const Field& f : fields) {
        if (f.text.empty()) continue;
        const char c = f.text.front();
        if ((c >= '0' && c <= '9') || c == '-' || c == '+') {
          Label l = 0;
          if (!parse_label(f.text, l)) return bad(f, label_problem(f.text));
          if (!spend(1)) return budget_error(file, ls.begin);
          add_label(set, l);
          continue;
        }
        // A set name: its current members are copied (Abaqus resolves names as it reads).
        auto& index = elset ? sc.elset_index : sc.nset_index;
        auto it = index.find(normalize_name(f.text));
        if (it == index.end()) {
          warn(file, ls.begin + f.pos, kw_.display, "unknown set " + quote_excerpt(f.text) + " ignored");
          continue;
        }
        if (it->second == block_set_) continue;
        const std::vector<SetRange> src = (elset ? sc.elsets : sc.nsets)[it->second].ranges;
        if (!spend(src.size())) return budget_error(file, ls.begin);
        LabelSet& dst = (elset ? sc.elsets : sc.nsets)[block_set_];
        dst.ranges.insert(dst.ranges.end(), src.begin(), src.end());
      }
      return true;
    });
    if (budget_error_) return take_budget_error();
    return result;
  }

  bool spend(std::size_t n) {
    if (n > st_.set_range_budget) return false;
    st_.set_range_budget -= n;
    return true;
  }
  bool budget_error(std::uint32_t file, std::uint64_t offset) {
    budget_error_ = error(ErrorCode::kUnsupported, file, offset,
                          "set definitions grow far beyond the input size (sets that name each other?)");
    return false;
  }

  Status flush_section(std::uint32_t file, std::uint64_t begin, std::uint64_t end) {
    const std::string_view text = files_[file].text;
    ShellSection& sec = st_.sections.back();
    std::vector<Field> fields;
    for_each_data_line(file, begin, end, [&](const LineSpan& ls) {
      const int line_no = sec.data_lines++;
      if (line_no > 0 && !sec.composite) return false;  // only the first line holds the thickness
      split_fields(text.substr(ls.begin, ls.end - ls.begin), fields);
      double t = 0;
      const std::string_view f0 = fields.empty() ? std::string_view() : fields[0].text;
      if (!parse_finite_real(f0, t)) {
        warn(file, ls.begin, sec.keyword,
             f0.empty() ? "no thickness given"
                        : "thickness " + quote_excerpt(f0) + " " + std::string(number_problem(f0, false)));
        t = std::numeric_limits<double>::quiet_NaN();
      }
      if (sec.composite) {
        // The shell is as thick as its layers together; the first layer names the material.
        sec.thickness = line_no == 0 ? t : sec.thickness + t;
        if (sec.material.empty() && fields.size() > 2) sec.material = std::string(fields[2].text);
        return true;
      }
      sec.thickness = t;
      return false;
    });
    return ok_status();
  }

  // *DENSITY (rho) or isotropic *ELASTIC (E, nu) of material_: the first data line only. A bad
  // number is a warning and the value stays unknown; a blank nu reads as 0.
  Status flush_material(std::uint32_t file, std::uint64_t begin, std::uint64_t end) {
    const std::string_view text = files_[file].text;
    ReadState::MaterialValues& v = st_.material_values[material_];
    const bool density = block_ == Block::kDensity;
    std::vector<Field> fields;
    for_each_data_line(file, begin, end, [&](const LineSpan& ls) {
      if (material_lines_++ > 0) return false;
      split_fields(text.substr(ls.begin, ls.end - ls.begin), fields);
      auto value = [&](std::size_t k, const char* what, double blank, double& out) {
        const std::string_view f = k < fields.size() ? fields[k].text : std::string_view();
        double x = 0;
        if (f.empty()) {
          out = blank;
        } else if (parse_finite_real(f, x)) {
          out = x;
        } else {
          warn(file, ls.begin, kw_.display,
               std::string(what) + " " + quote_excerpt(f) + " " + std::string(number_problem(f, false)) +
                   "; material " + quote_excerpt(st_.materials[material_]) + " has no " + what +
                   " (its parts use the criteria file's material)");
        }
      };
      constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
      if (density) {
        value(0, "density", kNaN, v.density);
      } else {
        value(0, "E", kNaN, v.youngs_modulus);
        value(1, "nu", 0.0, v.poisson_ratio);
      }
      return false;
    });
    return ok_status();
  }

  Status flush_instance(std::uint32_t file, std::uint64_t begin, std::uint64_t end) {
    const std::string_view text = files_[file].text;
    Instance& inst = st_.instances.back();
    std::vector<Field> fields;
    Status result = ok_status();
    for_each_data_line(file, begin, end, [&](const LineSpan& ls) {
      const int line_no = instance_lines_++;
      if (line_no > 1) {
        warn(file, ls.begin, kw_.display, "extra data line ignored");
        return true;
      }
      split_fields(text.substr(ls.begin, ls.end - ls.begin), fields);
      double v[7] = {0, 0, 0, 0, 0, 0, 0};
      const std::size_t want = line_no == 0 ? 3 : 7;
      for (std::size_t k = 0; k < fields.size() && k < want; ++k) {
        if (fields[k].text.empty()) continue;
        if (!parse_finite_real(fields[k].text, v[k])) {
          result = error(ErrorCode::kParse, file, ls.begin + fields[k].pos,
                         "field " + std::to_string(k + 1) + ": " + quote_excerpt(fields[k].text) + " " +
                             std::string(number_problem(fields[k].text, false)));
          return false;
        }
      }
      if (line_no == 0) {
        for (int k = 0; k < 3; ++k) inst.translation[k] = v[k];
      } else {
        inst.has_rotation = true;
        for (int k = 0; k < 3; ++k) {
          inst.axis_a[k] = v[k];
          inst.axis_b[k] = v[3 + k];
        }
        inst.angle_deg = v[6];
      }
      return true;
    });
    return result;
  }

  // flush_set reports the budget error through this member (its callback returns bool).
  Status take_budget_error() {
    if (!budget_error_) return ok_status();
    Error e = std::move(*budget_error_);
    budget_error_.reset();
    return e;
  }

  const ReadOptions& options_;
  std::deque<SourceFile> files_;
  std::vector<std::string> stack_;
  std::unordered_map<std::string, int> include_count_;  // canonical path -> times included
  std::uint64_t total_bytes_ = 0;
  ReadState st_;

  Keyword kw_;
  Block block_ = Block::kNone;
  std::uint32_t scope_ = 0;
  bool in_assembly_ = false, in_instance_ = false;
  ElementTypeInfo etype_;
  std::uint16_t other_kind_ = 0;
  std::unordered_map<std::string, std::uint16_t> kind_index_;  // into st_.kind_names
  std::uint32_t block_set_ = kNoIndex;
  bool generate_ = false;
  int instance_lines_ = 0;
  std::uint32_t material_ = kNoIndex;  // the *MATERIAL whose options are being read
  int material_lines_ = 0;             // data lines seen of its current *DENSITY / *ELASTIC
  bool system_active_ = false;
  std::optional<Error> budget_error_;
};

}  // namespace

Result<Deck> read(const fs::path& path, std::string text, const ReadOptions& options) {
  Reader reader(options);
  return reader.run(path, std::move(text));
}

}  // namespace mw::io::abaqus
