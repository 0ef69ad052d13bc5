#include "core/io/lsdyna/lsdyna_scan.h"

#include <algorithm>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/io/text_fields.h"

namespace mw::io::lsdyna {

namespace {

constexpr std::uint64_t kNone = ~0ull;

// Offsets of the keyword lines in text[begin, end): a '*' in column 1. A '*' anywhere else
// (comments, titles) is data, so one memchr per '*' finds every block boundary.
void keyword_lines_in(std::string_view text, std::uint64_t begin, std::uint64_t end, std::vector<std::uint64_t>& out) {
  const char* base = text.data();
  for (std::uint64_t pos = begin; pos < end;) {
    const void* hit = std::memchr(base + pos, '*', end - pos);
    if (hit == nullptr) return;
    const std::uint64_t q = static_cast<std::uint64_t>(static_cast<const char*>(hit) - base);
    // A UTF-8 byte-order mark may precede the first keyword.
    if (q == 0 || base[q - 1] == '\n' || (q == 3 && text.substr(0, 3) == "\xEF\xBB\xBF")) out.push_back(q);
    pos = q + 1;
  }
}

// Every keyword line of a file, in order. The search reads the whole text, so a large file
// is searched in pieces on all cores (it was a serial pass over the deck before any block
// could be read).
std::vector<std::uint64_t> keyword_lines(std::string_view text) {
  constexpr std::uint64_t kPiece = std::uint64_t{1} << 20;
  std::vector<std::uint64_t> out;
  if (text.size() <= 2 * kPiece) {
    keyword_lines_in(text, 0, text.size(), out);
    return out;
  }
  std::vector<std::vector<std::uint64_t>> found((text.size() + kPiece - 1) / kPiece);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, found.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k)
      keyword_lines_in(text, k * kPiece, std::min<std::uint64_t>(text.size(), (k + 1) * kPiece), found[k]);
  });
  for (const auto& f : found) out.insert(out.end(), f.begin(), f.end());
  return out;
}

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
    const std::vector<std::uint64_t> keywords = keyword_lines(files_[file].view());
    for (std::size_t i = 0; i < keywords.size(); ++i) {
      const std::uint64_t kw = keywords[i];
      std::string_view text = files_[file].view();
      const LineSpan ln = line_at(text, kw);
      const std::uint64_t next = i + 1 < keywords.size() ? keywords[i + 1] : kNone;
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
      if (b.name.rfind("INCLUDE", 0) == 0 && b.kind == BlockKind::kOther) {
        warnings_.push_back({Severity::kWarning, files_[file].path.string(), lines.line_of(kw), 1, "*" + b.name,
                             "include variant not followed; its file is not read (kept as text)"});
      }
      blocks_.push_back(b);
      if (b.kind == BlockKind::kEnd) break;
      if (b.kind == BlockKind::kIncludePath) add_search_dirs(b);
      if (b.kind == BlockKind::kInclude) {
        const std::vector<IncludeName> names = include_names(text, b);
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
          if (*child >= 0) {
            Status st = scan_file(static_cast<std::uint32_t>(*child), state);
            if (!st) {
              chain_.pop_back();
              return st;
            }
          }
        }
      }
    }
    chain_.pop_back();
    return ok_status();
  }

  std::vector<Block> take_blocks() { return std::move(blocks_); }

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
                                     Diagnostics& warnings) {
  if (files.empty()) return make_error(ErrorCode::kInternal, "no main file to scan");
  Scanner s(files, open, warnings);
  Status st = s.scan_file(0, FormatState{});
  if (!st) return st.take_error();
  return s.take_blocks();
}

}  // namespace mw::io::lsdyna
