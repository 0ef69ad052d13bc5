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
//   name    := "all" | "none" | "selected" | "locked" | a word the caller registers
//              (letters, digits, "_", ":", "."; starts with a letter: "lasso", "feature:2")
//
// Limits (hostile input): "(" and "not" nest at most kMaxNesting deep (deeper is a kParse error
// naming the column); chains of ",", "or", "and", "except" may be as long as the text, and the
// terms of one entity in a union (or subtracted in an "except" chain) are merged into one term,
// so "1, 2, 3, ..." with a million labels evaluates in one pass over the nodes. Evaluation
// has a work budget of kMaxWork (a name or an operator costs one unit per node, a term five
// per node or shell tested; about 2 s at most), else kInvalidArgument naming the column where
// it ran out: a 1e7-node model allows some 40 terms that do not merge.
//
// Later selection tools (lasso, visible-only, feature regions) feed the same expressions by
// registering named node sets in a Sources object ("lasso", "visible", "feature:2" ...), so a
// batch script and the editor speak one language.
#pragma once

#include <cstdint>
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

struct Sources {
  std::vector<NamedSet> sets;
};

// Parses `text`. A syntax error returns ErrorCode::kParse with the 1-based column and what was
// expected. Thread-safe (no shared state).
Result<Expression> parse(std::string_view text);

// Evaluates `expr` (from parse()) on `model` into a node mask (one byte per node, 1 = selected).
// A label or range that matches nothing, an unknown part or an unknown name returns kReference
// naming the column; an expression over the work budget returns kInvalidArgument; a hand-built
// tree with bad indices or cycles returns kInternal. Nodes of deleted shells are not selected through shell or part terms. Reads the
// model only; safe to call from several threads on the same model.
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
