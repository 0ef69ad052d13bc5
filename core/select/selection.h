// Selection expressions: the text box of the paper's section 3.1 ("unique labels of the nodes",
// "extended with boolean and range selection operations"). An expression names a set of nodes:
//
//   1000-1500, 2001, part 3            nodes 1000..1500, node 2001 and every node of part 3
//   part 3 4 except 1200-1300          parts 3 and 4 without nodes 1200..1300
//   shell 77 or (part 5 and selected)  nodes of shell 77, plus selected nodes of part 5
//   part "B-PILLAR INNER"              a part by its title
//
// Grammar (lowest precedence first; keywords are case-insensitive):
//   expr    := union { ("except" | "\") union }
//   union   := inter { ("," | "|" | "+" | "or") inter }
//   inter   := unary { ("&" | "and") unary }
//   unary   := ("not" | "!") unary | primary
//   primary := "(" expr ")" | term | name
//   term    := [ "node" | "shell" | "element" | "part" ] item { item }   (items up to the next
//              operator; bare items are node labels; a comma ends a term: "part 3, 4" is part 3
//              plus node 4)
//   item    := LABEL | LABEL "-" LABEL | "quoted title" (parts only)
//   name    := a word (letters, digits, "_", ":", "."; starts with a letter), see Names below
//
// Names (case-insensitive; each is a node set):
//   all, none          every node / no node
//   selected           nodes flagged kNodeSelected (the document's node selection)
//   selected_shells    all nodes (corners and mid-side) of the non-deleted shells flagged
//                      kShellSelected (the document's element selection, as nodes)
//   locked             nodes flagged kNodeLocked
//   lasso, visible     the last lasso / the visible-only set: registered by the caller (the
//                      document or a script) in Sources, as the tools produce them
//   feature:N          feature region N: computed on demand by Sources::resolve (the "region"
//                      tool); any other word with ":" likewise ("set:doors", "region:12")
//   any other word     a named selection set registered in Sources (sets or resolve)
// The built-in words (all, none, selected, selected_shells, locked) cannot be redefined: a
// registered set of that name is never consulted (is_reserved_name). A name nobody provides is
// a kReference error naming its column.
//
// Limits (hostile input): "(" and "not" nest at most kMaxNesting deep (deeper is a kParse error
// naming the column); chains of ",", "or", "and", "except" may be as long as the text, and the
// terms of one entity in a union (or subtracted in an "except" chain) are merged into one term,
// so "1, 2, 3, ..." with a million labels evaluates in one pass over the nodes. Evaluation
// has a work budget of kMaxWork (a name or an operator costs one unit per node, a term five
// per node or shell tested; about 2 s at most), else kInvalidArgument naming the column where
// it ran out: a 1e7-node model allows some 40 terms that do not merge.
//
// The selection tools (lasso.h, visible-only, feature regions) and the document's named sets
// feed the same expressions through a Sources object, so a batch script and the editor speak
// one language.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.h"
#include "core/model/model.h"

namespace mw::select {

inline constexpr int kMaxNesting = 128;
inline constexpr std::uint64_t kMaxWork = std::uint64_t{1} << 31;

enum class Entity : std::uint8_t { kNode, kShell, kPart };

// One label or an inclusive label range [first, last]; a part may instead be named by title.
struct Item {
  Label first = 0;
  Label last = 0;
  std::string title;  // non-empty: a part title (kPart only)
  int column = 0;     // 1-based column in the expression, for error messages
};

enum class Op : std::uint8_t {
  kTerm,        // entity + items
  kName,        // a named set: all, none, selected, locked or a registered one
  kUnion,       // lhs | rhs
  kIntersect,   // lhs & rhs
  kDifference,  // lhs \ rhs
  kComplement,  // not lhs
};

// The parsed expression as a flat tree: nodes[root] is the top; children are indices.
struct ExprNode {
  Op op = Op::kTerm;
  std::int32_t lhs = -1, rhs = -1;
  Entity entity = Entity::kNode;
  std::vector<Item> items;  // kTerm
  std::string name;         // kName (lower case)
  int column = 0;           // 1-based, where this node starts
};

struct Expression {
  std::vector<ExprNode> nodes;
  std::int32_t root = -1;
  std::string text;  // the source text, for messages
};

// A node set another tool provides under a name: `mask` has one byte per model node, non-zero
// = in the set. The span must stay valid while expressions are evaluated with it.
struct NamedSet {
  std::string name;  // one word as in the grammar, compared case-insensitively
  std::span<const std::uint8_t> mask;
};

// Computes the node mask of a name on demand (e.g. "feature:3", or a named set the document
// keeps as shells). Called with the lower-case name, once per occurrence in an expression, only
// for names that are not built in and not in Sources::sets. Returns the mask (one byte per node,
// non-zero = in), std::nullopt when the resolver does not know the name (then evaluation reports
// kReference naming the column), or an Error, which evaluation returns as it is (say what is
// wrong: "feature:99: no region 99, the model has 12"). Must be safe to call from the thread that
// evaluates.
using NameResolver =
    std::function<Result<std::optional<std::vector<std::uint8_t>>>(std::string_view name)>;

struct Sources {
  std::vector<NamedSet> sets;  // fixed sets, looked up first
  NameResolver resolve = {};   // optional, for names the fixed sets do not hold
};

// Whether `name` (any case) is a built-in name of the language (all, none, selected,
// selected_shells, locked), which registered sets cannot shadow.
bool is_reserved_name(std::string_view name);

// Whether `name` can be written as a name in an expression: a word of letters, digits, "_",
// ":" and "." that starts with a letter and is not a keyword of the grammar (node, shell,
// element, part, and, or, not, except). For the document to check set names when they are made.
bool is_valid_set_name(std::string_view name);

// Parses `text`. A syntax error returns ErrorCode::kParse with the 1-based column and what was
// expected. Thread-safe (no shared state).
Result<Expression> parse(std::string_view text);

// Evaluates `expr` (from parse()) on `model` into a node mask (one byte per node, 1 = selected).
// A label or range that matches nothing, an unknown part or an unknown name returns kReference
// naming the column; a registered set or resolved mask of the wrong size returns
// kInvalidArgument naming the column; a resolver's error is returned as it is; an expression
// over the work budget returns kInvalidArgument; a hand-built tree with bad indices or cycles
// returns kInternal. Nodes of deleted shells are not selected through shell or part terms, nor
// through selected_shells. Reads the model only; safe to call from several threads on the same
// model when the resolver is.
Result<std::vector<std::uint8_t>> evaluate(const Expression& expr, const Model& model,
                                           const Sources& sources = {});

// parse + evaluate in one call: what the command line and batch scripts use.
Result<std::vector<std::uint8_t>> select_nodes(std::string_view text, const Model& model,
                                               const Sources& sources = {});

// Indices of the non-zero entries of `mask`, ascending.
std::vector<std::uint32_t> mask_indices(std::span<const std::uint8_t> mask);

// Number of non-zero entries of `mask`.
std::size_t mask_count(std::span<const std::uint8_t> mask);

}  // namespace mw::select
