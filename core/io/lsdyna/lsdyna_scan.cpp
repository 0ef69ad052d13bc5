#include "core/io/lsdyna/lsdyna_scan.h"

#include <algorithm>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/io/text_fields.h"

namespace mw::io::lsdyna {

namespace {

constexpr std::uint64_t kNone = ~0ull;

// The keyword lines of a text: a '*' in column 1. A '*' anywhere else (comments, titles) is
// data, so one memchr per '*' finds every block boundary. Kept per piece of kPiece bytes as
// 32-bit offsets within the piece: 4 bytes per keyword line, where a deck of nothing but
// "*X" lines has one every 3 bytes (a flat list of 64-bit offsets, merged from the pieces,
// peaked at 24 bytes per keyword).
class KeywordLines {
 public:
  static constexpr std::uint64_t kPiece = std::uint64_t{1} << 20;

  // A large text is searched in pieces on all cores (it was a serial pass over the deck
  // before any block could be read).
  explicit KeywordLines(std::string_view text) {
    pieces_.resize(std::max<std::uint64_t>(1, (text.size() + kPiece - 1) / kPiece));
    const auto search = [&](std::size_t k) {
      find_in(text, k * kPiece, std::min<std::uint64_t>(text.size(), (k + 1) * kPiece), pieces_[k]);
      pieces_[k].shrink_to_fit();
    };
    if (pieces_.size() <= 2) {
      for (std::size_t k = 0; k < pieces_.size(); ++k) search(k);
      return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pieces_.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k != r.end(); ++k) search(k);
                      });
  }

  // Walks the keyword lines in order: next() gives the offset of the next one, or kNone.
  class Cursor {
   public:
    explicit Cursor(const KeywordLines& k) : k_(k) {}
    std::uint64_t next() {
      while (piece_ < k_.pieces_.size()) {
        const std::vector<std::uint32_t>& v = k_.pieces_[piece_];
        if (at_ < v.size()) return piece_ * kPiece + v[at_++];
        ++piece_;
        at_ = 0;
      }
      return kNone;
    }

   private:
    const KeywordLines& k_;
    std::size_t piece_ = 0, at_ = 0;
  };

 private:
  static void find_in(std::string_view text, std::uint64_t begin, std::uint64_t end, std::vector<std::uint32_t>& out) {
    const char* base = text.data();
    for (std::uint64_t pos = begin; pos < end;) {
      const void* hit = std::memchr(base + pos, '*', end - pos);
      if (hit == nullptr) return;
      const std::uint64_t q = static_cast<std::uint64_t>(static_cast<const char*>(hit) - base);
      // A UTF-8 byte-order mark may precede the first keyword.
      if (q == 0 || base[q - 1] == '\n' || (q == 3 && text.substr(0, 3) == "\xEF\xBB\xBF"))
        out.push_back(static_cast<std::uint32_t>(q - begin));
      pos = q + 1;
    }
  }

  std::vector<std::vector<std::uint32_t>> pieces_;
};

// 1-based line numbers of increasing offsets in one text, counted incrementally.
// The text is looked up by file index on every call: the file list may grow (and move
// short strings) while an include is being scanned.
class LineCounter {
 public:
  LineCounter(const std::vector<SourceFile>& files, std::uint32_t file) : files_(files), file_(file) {}
  int line_of(std::uint64_t offset) {
    const std::string_view text = files_[file_].view();
    offset = std::min<std::uint64_t>(offset, text.size());
    if (offset < at_) {
      at_ = 0;
      line_ = 1;
    }
    line_ += static_cast<int>(std::count(text.begin() + static_cast<std::ptrdiff_t>(at_),
                                         text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
    at_ = offset;
    return line_;
  }

 private:
  const std::vector<SourceFile>& files_;
  std::uint32_t file_;
  std::uint64_t at_ = 0;
  int line_ = 1;
};

struct FormatState {
  bool long_format = false;
  bool i10 = false;
};

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return u;
}

// Splits the text after '*' into the keyword name and the rest of the line.
void split_keyword_line(std::string_view line, std::string_view& name, std::string_view& rest) {
  std::size_t e = 0;
  while (e < line.size() && line[e] != ' ' && line[e] != '\t') ++e;
  name = line.substr(0, e);
  rest = trim(line.substr(e));
}

BlockKind classify(const std::string& n) {
  if (keyword_is(n, "KEYWORD")) return BlockKind::kKeyword;
  if (n == "END") return BlockKind::kEnd;
  if (n == "INCLUDE") return BlockKind::kInclude;
  if (n == "INCLUDE_PATH" || n == "INCLUDE_PATH_RELATIVE") return BlockKind::kIncludePath;
  if (n == "PARAMETER_DUPLICATION") return BlockKind::kParameterDuplication;
  if (keyword_is(n, "PARAMETER_EXPRESSION")) return BlockKind::kParameterExpression;
  if (n == "PARAMETER" || n == "PARAMETER_LOCAL" || n == "PARAMETER_GLOBAL" || n == "PARAMETER_NOECHO" ||
      n == "PARAMETER_LOCAL_NOECHO")
    return BlockKind::kParameter;
  if (n == "NODE") return BlockKind::kNode;
  if (keyword_is(n, "ELEMENT_SHELL")) return BlockKind::kElementShell;
  if (n.rfind("ELEMENT_", 0) == 0) return BlockKind::kElementOther;
  if (keyword_is(n, "PART")) return BlockKind::kPart;
  if (keyword_is(n, "SECTION_SHELL")) return BlockKind::kSectionShell;
  return BlockKind::kOther;
}

class Scanner {
 public:
  Scanner(const std::vector<SourceFile>& files, const IncludeOpener& open, Diagnostics& warnings)
      : files_(files), open_(open), warnings_(warnings) {}

  Status scan_file(std::uint32_t file, FormatState state) {
    chain_.push_back(file);
    LineCounter lines(files_, file);
    const KeywordLines keywords(files_[file].view());
    KeywordLines::Cursor cursor(keywords);
    bool ended = false;
    for (std::uint64_t kw = cursor.next(), next = 0; kw != kNone; kw = next) {
      next = cursor.next();
      std::string_view text = files_[file].view();
      const LineSpan ln = line_at(text, kw);
      Block b;
      b.file = file;
      b.keyword = kw;
      b.body = ln.next;
      b.end = next == kNone ? text.size() : next;
      std::string_view name, rest;
      split_keyword_line(text.substr(kw + 1, ln.end - kw - 1), name, rest);
      char suffix = 0;
      if (!name.empty() && (name.back() == '+' || name.back() == '-' || name.back() == '%')) {
        suffix = name.back();
        name.remove_suffix(1);
      } else if (rest.size() >= 1 && (rest[0] == '+' || rest[0] == '-' || rest[0] == '%') &&
                 (rest.size() == 1 || rest[1] == ' ' || rest[1] == '\t')) {
        suffix = rest[0];
      }
      b.name = upper(name);
      b.kind = classify(b.name);
      if (b.kind == BlockKind::kKeyword) apply_keyword_options(rest, state);
      b.deck_format = state.long_format ? CardFormat::kLong : state.i10 ? CardFormat::kI10 : CardFormat::kStandard;
      b.format = suffix == '+'   ? CardFormat::kLong
                 : suffix == '-' ? CardFormat::kStandard
                 : suffix == '%' ? CardFormat::kI10
                                 : b.deck_format;
      if (b.kind == BlockKind::kOther && b.name.rfind("INCLUDE", 0) == 0) {
        summary_.unread_includes = true;
        if (warned_once(b.name))
          warnings_.push_back({Severity::kWarning, files_[file].path.string(), lines.line_of(kw), 1,
                               "*" + b.name, "include variant not followed; its file is not read (kept as text)"});
      }
      if (b.kind == BlockKind::kEnd) {
        if (file == 0) {
          summary_.main_end = true;
          summary_.main_format = b.deck_format;
        }
        blocks_.push_back(std::move(b));
        ended = true;
        break;
      }
      if (b.kind == BlockKind::kIncludePath) add_search_dirs(b);
      const bool include = b.kind == BlockKind::kInclude;
      if (include) {
        if (Status st = check_include_names(b, lines); !st) {
          chain_.pop_back();
          return st;
        }
      }
      const std::vector<IncludeName> names = include ? include_names(text, b) : std::vector<IncludeName>{};
      // Only blocks the reader parses, and only those holding a card: an unread keyword or
      // an empty block costs no memory however many there are.
      if (listed(b)) blocks_.push_back(std::move(b));
      for (const IncludeName& in : names) {
        IncludeRequest req;
        req.parent = file;
        req.name = in.name;
        req.offset = in.offset;
        req.line = lines.line_of(in.offset);
        req.chain = chain_;
        req.search_dirs = search_dirs_;
        if (chain_.size() >= static_cast<std::size_t>(kMaxIncludeDepth)) {
          Error e = make_error(ErrorCode::kParse,
                               "includes nest deeper than " + std::to_string(kMaxIncludeDepth) +
                                   " levels (is there a cycle?)",
                               files_[file].path.string(), req.line, 1, "*INCLUDE");
          chain_.pop_back();
          return e;
        }
        Result<int> child = open_(req);
        if (!child) {
          chain_.pop_back();
          return child.take_error();
        }
        if (*child < 0) {
          summary_.unread_includes = true;
          continue;
        }
        Status st = scan_file(static_cast<std::uint32_t>(*child), state);
        if (!st) {
          chain_.pop_back();
          return st;
        }
      }
    }
    if (file == 0 && !ended)
      summary_.main_format = state.long_format ? CardFormat::kLong : state.i10 ? CardFormat::kI10 : CardFormat::kStandard;
    chain_.pop_back();
    return ok_status();
  }

  std::vector<Block> take_blocks() { return std::move(blocks_); }
  const ScanSummary& summary() const { return summary_; }

 private:
  static void apply_keyword_options(std::string_view rest, FormatState& state) {
    while (!rest.empty()) {
      std::size_t e = 0;
      while (e < rest.size() && rest[e] != ' ' && rest[e] != '\t') ++e;
      const std::string tok = upper(rest.substr(0, e));
      rest = trim(rest.substr(e));
      // LONG=Y and LONG=K read long-format cards; LONG=S returns to standard cards
      // (its long output is not our concern); I10=Y widens 8-column integers.
      if (tok.rfind("LONG=", 0) == 0 && tok.size() > 5) state.long_format = tok[5] == 'Y' || tok[5] == 'K';
      if (tok.rfind("I10=", 0) == 0 && tok.size() > 4) state.i10 = tok[4] == 'Y';
    }
  }

  // The blocks scan_deck lists (see lsdyna_scan.h).
  bool listed(const Block& b) {
    if (b.kind == BlockKind::kKeyword || b.kind == BlockKind::kInclude || b.kind == BlockKind::kIncludePath) return false;
    const bool material = b.kind == BlockKind::kOther && b.name.rfind("MAT_", 0) == 0;
    // *CONTROL_UNITS states the deck's length unit (read by the reader, kept as text).
    const bool units = b.kind == BlockKind::kOther && b.name == "CONTROL_UNITS";
    if (b.kind == BlockKind::kOther && !material && !units) return false;
    if (has_card(files_[b.file].view(), b.body, b.end)) return true;
    return material && empty_listed_++ < kMaxEmptyListed;
  }

  // A line in [begin, end) that is neither blank nor a comment.
  static bool has_card(std::string_view text, std::uint64_t begin, std::uint64_t end) {
    for (std::uint64_t p = begin; p < end;) {
      const LineSpan ln = line_at(text, p);
      p = ln.next;
      const std::string_view line = text.substr(ln.begin, ln.end - ln.begin);
      if (!is_comment_line(line) && !is_blank(line)) return true;
    }
    return false;
  }

  // An *INCLUDE whose first card is blank (or that has no card) names no file: LS-DYNA would
  // read the blank card as the file name.
  Status check_include_names(const Block& b, LineCounter& lines) const {
    const std::string_view text = files_[b.file].view();
    std::uint64_t at = b.keyword;
    for (std::uint64_t p = b.body; p < b.end;) {
      const LineSpan ln = line_at(text, p);
      p = ln.next;
      const std::string_view line = text.substr(ln.begin, ln.end - ln.begin);
      if (is_comment_line(line)) continue;
      if (!is_blank(line)) return ok_status();
      at = ln.begin;
      break;
    }
    return make_error(ErrorCode::kParse,
                      at == b.keyword ? "*INCLUDE names no file: the block has no file name card"
                                      : "*INCLUDE names no file: its file name card is blank",
                      files_[b.file].path.string(), lines.line_of(at), 1, "*INCLUDE");
  }

  // True the first time a name is seen here, for warnings given once per keyword (at most
  // 64 names are remembered; later ones are not warned about).
  bool warned_once(const std::string& name) {
    if (std::find(warned_.begin(), warned_.end(), name) != warned_.end() || warned_.size() >= 64) return false;
    warned_.push_back(name);
    return true;
  }

  void add_search_dirs(const Block& b) {
    std::string_view text = files_[b.file].view();
    const std::filesystem::path main_dir = files_[0].path.parent_path();
    for (std::uint64_t p = b.body; p < b.end;) {
      const LineSpan ln = line_at(text, p);
      p = ln.next;
      const std::string_view line = text.substr(ln.begin, ln.end - ln.begin);
      if (is_comment_line(line)) continue;
      const std::string_view dir = trim(line);
      if (dir.empty() || search_dirs_.size() >= 256) continue;
      std::filesystem::path d(std::string{dir});
      search_dirs_.push_back(d.is_absolute() ? d : main_dir / d);
    }
  }

  const std::vector<SourceFile>& files_;
  const IncludeOpener& open_;
  Diagnostics& warnings_;
  std::vector<Block> blocks_;
  std::vector<std::uint32_t> chain_;
  std::vector<std::filesystem::path> search_dirs_;
  std::vector<std::string> warned_;
  std::size_t empty_listed_ = 0;
  ScanSummary summary_;
};

}  // namespace

bool keyword_is(std::string_view name, std::string_view base) {
  return name.size() >= base.size() && name.substr(0, base.size()) == base &&
         (name.size() == base.size() || name[base.size()] == '_');
}

std::vector<IncludeName> include_names(std::string_view text, const Block& block) {
  std::vector<IncludeName> out;
  std::string pending;
  std::uint64_t pending_offset = 0;
  bool continuing = false;
  for (std::uint64_t p = block.body; p < block.end;) {
    const LineSpan ln = line_at(text, p);
    p = ln.next;
    const std::string_view line = text.substr(ln.begin, ln.end - ln.begin);
    if (is_comment_line(line)) continue;
    std::string_view piece = trim(line);
    if (piece.empty() && !continuing) continue;
    if (!continuing) pending_offset = ln.begin;
    // A trailing " +" continues the name on the next card.
    const bool more = piece.size() >= 2 && piece.back() == '+' && (piece[piece.size() - 2] == ' ');
    if (more) piece = trim(piece.substr(0, piece.size() - 1));
    pending.append(piece);
    continuing = more;
    if (!more) {
      if (!pending.empty()) out.push_back({pending, pending_offset});
      pending.clear();
    }
    if (out.size() >= 4096) break;
  }
  if (continuing && !pending.empty()) out.push_back({pending, pending_offset});
  return out;
}

Result<std::vector<Block>> scan_deck(const std::vector<SourceFile>& files, const IncludeOpener& open,
                                     Diagnostics& warnings, ScanSummary* summary) {
  if (files.empty()) return make_error(ErrorCode::kInternal, "no main file to scan");
  Scanner s(files, open, warnings);
  Status st = s.scan_file(0, FormatState{});
  if (!st) return st.take_error();
  if (summary != nullptr) *summary = s.summary();
  return s.take_blocks();
}

}  // namespace mw::io::lsdyna
