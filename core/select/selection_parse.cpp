// Recursive-descent parser of selection expressions (grammar in selection.h). The recursion
// is bounded: only "(" and "not" nest, at most kMaxNesting deep; operator chains are loops, and
// in a chain of unions (or of subtracted terms) terms of one entity are merged into one term,
// so a flat list of a million labels is one term node, not a million-deep tree.
#include <array>
#include <cctype>
#include <charconv>
#include <string>

#include "core/io/text_fields.h"
#include "core/select/selection.h"
#include "core/select/detail/expression_error.h"

namespace mw::select {

namespace {

enum class Tok : std::uint8_t { kEnd, kInt, kWord, kString, kDash, kComma, kBar, kPlus, kAmp, kBang, kBackslash, kOpen, kClose };

struct Token {
  Tok kind = Tok::kEnd;
  std::string_view text;  // the word / digits / string contents
  Label value = 0;        // kInt
  int column = 0;         // 1-based
};

bool is_word_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; }
bool is_word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == ':' || c == '.';
}

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  Result<Expression> run() {
    expr_.text = std::string(text_);
    if (Status s = advance(); !s) return s.take_error();
    if (tok_.kind == Tok::kEnd) return fail(tok_.column, "empty selection expression");
    Result<std::int32_t> root = parse_expr();
    if (!root) return root.take_error();
    if (tok_.kind != Tok::kEnd) return fail(tok_.column, "unexpected " + io::quote_excerpt(tok_.text, 40));
    expr_.root = *root;
    return std::move(expr_);
  }

 private:
  Error fail(int column, std::string message) const {
    return detail::expression_error(ErrorCode::kParse, text_, column, std::move(message));
  }

  // "(" and "not" are the only recursion; each level costs a few stack frames.
  Status enter(int column) {
    if (++depth_ > kMaxNesting)
      return fail(column, "parentheses and 'not' nest deeper than " + std::to_string(kMaxNesting) + " levels");
    return ok_status();
  }

  // Appends the items of term `rhs` to term `into` when `rhs` is the newest node (so popping it
  // leaves no dangling index). Used where the two are united, which merging does not change.
  bool merge_term(std::int32_t into, std::int32_t rhs) {
    if (into < 0 || rhs != static_cast<std::int32_t>(expr_.nodes.size()) - 1) return false;
    ExprNode& a = expr_.nodes[static_cast<std::size_t>(into)];
    ExprNode& b = expr_.nodes[static_cast<std::size_t>(rhs)];
    if (a.op != Op::kTerm || b.op != Op::kTerm || a.entity != b.entity) return false;
    a.items.insert(a.items.end(), std::make_move_iterator(b.items.begin()), std::make_move_iterator(b.items.end()));
    expr_.nodes.pop_back();
    return true;
  }

  // The term node of each entity that is a direct operand of the chain being parsed, or -1.
  using ChainTerms = std::array<std::int32_t, 3>;

  // Merges `rhs` into the chain's term of its entity, or records it as that term. True when merged.
  bool merge_into_chain(ChainTerms& terms, std::int32_t rhs) {
    const ExprNode& b = expr_.nodes[static_cast<std::size_t>(rhs)];
    if (b.op != Op::kTerm) return false;
    std::int32_t& slot = terms[static_cast<std::size_t>(b.entity)];
    if (merge_term(slot, rhs)) return true;
    slot = rhs;
    return false;
  }

  // Reads the next token into tok_.
  Status advance() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    tok_ = Token{};
    tok_.column = static_cast<int>(pos_) + 1;
    if (pos_ >= text_.size()) return ok_status();
    const char c = text_[pos_];
    const std::size_t start = pos_;
    if (std::isdigit(static_cast<unsigned char>(c))) {
      while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) ++pos_;
      tok_.kind = Tok::kInt;
      tok_.text = text_.substr(start, pos_ - start);
      const auto [p, ec] = std::from_chars(tok_.text.data(), tok_.text.data() + tok_.text.size(), tok_.value);
      if (ec != std::errc() || p != tok_.text.data() + tok_.text.size())
        return fail(tok_.column, "label " + io::quote_excerpt(tok_.text, 40) + " is out of range");
      return ok_status();
    }
    if (is_word_start(c)) {
      while (pos_ < text_.size() && is_word_char(text_[pos_])) ++pos_;
      tok_.kind = Tok::kWord;
      tok_.text = text_.substr(start, pos_ - start);
      return ok_status();
    }
    if (c == '"') {
      const std::size_t close = text_.find('"', pos_ + 1);
      if (close == std::string_view::npos) return fail(tok_.column, "unterminated quoted title");
      tok_.kind = Tok::kString;
      tok_.text = text_.substr(pos_ + 1, close - pos_ - 1);
      pos_ = close + 1;
      return ok_status();
    }
    ++pos_;
    tok_.text = text_.substr(start, 1);
    switch (c) {
      case '-': tok_.kind = Tok::kDash; break;
      case ',': tok_.kind = Tok::kComma; break;
      case '|': tok_.kind = Tok::kBar; break;
      case '+': tok_.kind = Tok::kPlus; break;
      case '&': tok_.kind = Tok::kAmp; break;
      case '!': tok_.kind = Tok::kBang; break;
      case '\\': tok_.kind = Tok::kBackslash; break;
      case '(': tok_.kind = Tok::kOpen; break;
      case ')': tok_.kind = Tok::kClose; break;
      default: return fail(tok_.column, "unexpected character " + io::quote_excerpt(tok_.text));
    }
    return ok_status();
  }

  bool word_is(std::string_view w) const { return tok_.kind == Tok::kWord && lower(tok_.text) == w; }

  std::int32_t add(ExprNode n) {
    expr_.nodes.push_back(std::move(n));
    return static_cast<std::int32_t>(expr_.nodes.size() - 1);
  }

  std::int32_t add_binary(Op op, std::int32_t lhs, std::int32_t rhs, int column) {
    ExprNode n;
    n.op = op;
    n.lhs = lhs;
    n.rhs = rhs;
    n.column = column;
    return add(std::move(n));
  }

  // a \ b \ c = a \ (b | c): subtracted terms of one entity merge into the first of them.
  Result<std::int32_t> parse_expr() {
    Result<std::int32_t> lhs = parse_union();
    if (!lhs) return lhs;
    ChainTerms subtracted{-1, -1, -1};
    while (word_is("except") || tok_.kind == Tok::kBackslash) {
      const int col = tok_.column;
      if (Status s = advance(); !s) return s.take_error();
      Result<std::int32_t> rhs = parse_union();
      if (!rhs) return rhs;
      if (merge_into_chain(subtracted, *rhs)) continue;
      lhs = add_binary(Op::kDifference, *lhs, *rhs, col);
    }
    return lhs;
  }

  // Terms of one entity in a union chain merge into one term ("1, 2, part 3, 4" is the node
  // term "1 2 4" united with "part 3").
  Result<std::int32_t> parse_union() {
    Result<std::int32_t> lhs = parse_inter();
    if (!lhs) return lhs;
    ChainTerms terms{-1, -1, -1};
    merge_into_chain(terms, *lhs);
    while (tok_.kind == Tok::kComma || tok_.kind == Tok::kBar || tok_.kind == Tok::kPlus || word_is("or")) {
      const int col = tok_.column;
      if (Status s = advance(); !s) return s.take_error();
      Result<std::int32_t> rhs = parse_inter();
      if (!rhs) return rhs;
      if (merge_into_chain(terms, *rhs)) continue;
      lhs = add_binary(Op::kUnion, *lhs, *rhs, col);
    }
    return lhs;
  }

  Result<std::int32_t> parse_inter() {
    Result<std::int32_t> lhs = parse_unary();
    if (!lhs) return lhs;
    while (tok_.kind == Tok::kAmp || word_is("and")) {
      const int col = tok_.column;
      if (Status s = advance(); !s) return s.take_error();
      Result<std::int32_t> rhs = parse_unary();
      if (!rhs) return rhs;
      lhs = add_binary(Op::kIntersect, *lhs, *rhs, col);
    }
    return lhs;
  }

  Result<std::int32_t> parse_unary() {
    if (tok_.kind == Tok::kBang || word_is("not")) {
      const int col = tok_.column;
      if (Status s = enter(col); !s) return s.take_error();
      if (Status s = advance(); !s) return s.take_error();
      Result<std::int32_t> inner = parse_unary();
      if (!inner) return inner;
      --depth_;
      return add_binary(Op::kComplement, *inner, -1, col);
    }
    return parse_primary();
  }

  Result<std::int32_t> parse_primary() {
    if (tok_.kind == Tok::kOpen) {
      const int col = tok_.column;
      if (Status s = enter(col); !s) return s.take_error();
      if (Status s = advance(); !s) return s.take_error();
      Result<std::int32_t> inner = parse_expr();
      if (!inner) return inner;
      if (tok_.kind != Tok::kClose) return fail(tok_.column, "expected ')' to close '(' at column " + std::to_string(col));
      if (Status s = advance(); !s) return s.take_error();
      --depth_;
      return inner;
    }
    ExprNode term;
    term.op = Op::kTerm;
    term.column = tok_.column;
    if (tok_.kind == Tok::kWord) {
      const std::string w = lower(tok_.text);
      if (w == "node" || w == "nodes" || w == "n") {
        term.entity = Entity::kNode;
      } else if (w == "shell" || w == "shells" || w == "element" || w == "elements" || w == "elem" || w == "e") {
        term.entity = Entity::kShell;
      } else if (w == "part" || w == "parts" || w == "p") {
        term.entity = Entity::kPart;
      } else if (w == "except" || w == "or" || w == "and" || w == "not") {
        return fail(tok_.column, "expected labels or a name before '" + w + "'");
      } else {
        ExprNode name;
        name.op = Op::kName;
        name.name = w;
        name.column = tok_.column;
        if (Status s = advance(); !s) return s.take_error();
        return add(std::move(name));
      }
      const std::string keyword(tok_.text);
      if (Status s = advance(); !s) return s.take_error();
      if (tok_.kind != Tok::kInt && tok_.kind != Tok::kString)
        return fail(tok_.column, "expected a label or range after '" + keyword + "'");
    } else if (tok_.kind != Tok::kInt) {
      return fail(tok_.column, tok_.kind == Tok::kEnd ? std::string("expression ends early: expected a label, range or name")
                                                      : "expected a label, range or name, found " + io::quote_excerpt(tok_.text, 40));
    }
    while (tok_.kind == Tok::kInt || tok_.kind == Tok::kString) {
      Item item;
      item.column = tok_.column;
      if (tok_.kind == Tok::kString) {
        if (term.entity != Entity::kPart) return fail(tok_.column, "a quoted title names a part: write part \"...\"");
        item.title = std::string(tok_.text);
        if (Status s = advance(); !s) return s.take_error();
        term.items.push_back(std::move(item));
        continue;
      }
      item.first = item.last = tok_.value;
      if (Status s = advance(); !s) return s.take_error();
      if (tok_.kind == Tok::kDash) {
        if (Status s = advance(); !s) return s.take_error();
        if (tok_.kind != Tok::kInt) return fail(tok_.column, "expected the end label of the range");
        item.last = tok_.value;
        if (item.last < item.first) return fail(item.column, "range runs backwards (first label above last)");
        if (Status s = advance(); !s) return s.take_error();
      }
      term.items.push_back(std::move(item));
    }
    return add(std::move(term));
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  Token tok_;
  Expression expr_;
};

}  // namespace

Result<Expression> parse(std::string_view text) { return Parser(text).run(); }

bool is_valid_set_name(std::string_view name) {
  if (name.empty() || !is_word_start(name.front())) return false;
  for (char c : name)
    if (!is_word_char(c)) return false;
  // The words parse_primary takes as an entity keyword or an operator.
  static constexpr std::string_view kKeywords[] = {"node",     "nodes", "n",    "shell", "shells", "element",
                                                   "elements", "elem",  "e",    "part",  "parts",  "p",
                                                   "except",   "or",    "and",  "not"};
  const std::string w = lower(name);
  for (std::string_view k : kKeywords)
    if (w == k) return false;
  return true;
}

}  // namespace mw::select
