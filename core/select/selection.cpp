// Evaluation of selection expressions into node masks (grammar and semantics in selection.h).
// Not a hot path (one pass over the nodes or shells per term), so it stays serial and simple,
// but hostile expressions are bounded: recursion only follows nesting (chains of one operator
// are loops), and the total work (mask bytes touched) has a budget, kMaxWork.
#include "core/select/selection.h"

#include <algorithm>
#include <cctype>
#include <iterator>
#include <limits>
#include <unordered_set>
#include <utility>

#include "core/io/text_fields.h"
#include "core/select/detail/expression_error.h"

namespace mw::select {

namespace {

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

Error reference_error(const Expression& expr, int column, std::string message) {
  return detail::expression_error(ErrorCode::kReference, expr.text, column, std::move(message));
}

using Mask = std::vector<std::uint8_t>;

std::string describe(const Item& it) {
  if (!it.title.empty()) return io::quote_excerpt(it.title);
  if (it.first == it.last) return std::to_string(it.first);
  return std::to_string(it.first) + "-" + std::to_string(it.last);
}

std::string normalized_title(std::string_view title) { return lower(trim(title)); }

// The numeric items of a term as sorted, disjoint label runs: a label is tested with one
// binary search, so a term of a million items costs O(entities * log items), not a product.
class Runs {
 public:
  explicit Runs(const std::vector<Item>& items) {
    for (const Item& it : items)
      if (it.title.empty() && it.first <= it.last) runs_.emplace_back(it.first, it.last);
    std::sort(runs_.begin(), runs_.end());
    std::size_t out = 0;
    for (std::size_t i = 0; i < runs_.size(); ++i) {
      // Overlapping or adjacent runs join (no "last + 1" past the largest label).
      const bool joins = out > 0 && (runs_[i].first <= runs_[out - 1].second ||
                                     (runs_[out - 1].second < std::numeric_limits<Label>::max() &&
                                      runs_[i].first == runs_[out - 1].second + 1));
      if (joins) {
        runs_[out - 1].second = std::max(runs_[out - 1].second, runs_[i].second);
      } else {
        runs_[out++] = runs_[i];
      }
    }
    runs_.resize(out);
  }

  bool contains(Label label) const {
    auto it = std::upper_bound(runs_.begin(), runs_.end(), label,
                               [](Label l, const std::pair<Label, Label>& r) { return l < r.first; });
    return it != runs_.begin() && label <= std::prev(it)->second;
  }

 private:
  std::vector<std::pair<Label, Label>> runs_;
};

// Marks the numeric items of `items` that hold at least one of `hits` (labels present in the
// model and inside the term's runs; sorted here).
void match_numeric_items(const std::vector<Item>& items, std::vector<Label>& hits, std::vector<std::uint8_t>& matched) {
  if (!std::is_sorted(hits.begin(), hits.end())) std::sort(hits.begin(), hits.end());
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (!items[k].title.empty()) continue;
    auto it = std::lower_bound(hits.begin(), hits.end(), items[k].first);
    if (it != hits.end() && *it <= items[k].last) matched[k] = 1;
  }
}

void mark_shell_nodes(const Model& model, std::size_t s, Mask& out) {
  for (std::uint32_t n : model.shells.nodes[s]) out[n] = 1;
  // A second-order shell's mid-side nodes are its nodes too (relax moves them with its edges).
  if (s < model.shells.midside.size())
    for (std::uint32_t n : model.shells.midside[s])
      if (n != kNoIndex) out[n] = 1;
}

Result<Mask> eval_term(const Expression& expr, const ExprNode& t, const Model& model) {
  Mask out(model.nodes.size(), 0);
  std::vector<std::uint8_t> matched(t.items.size(), 0);
  const Runs runs(t.items);
  std::vector<Label> hits;
  switch (t.entity) {
    case Entity::kNode:
      for (std::size_t i = 0; i < model.nodes.size(); ++i) {
        if (!runs.contains(model.nodes.label[i])) continue;
        out[i] = 1;
        hits.push_back(model.nodes.label[i]);
      }
      break;
    case Entity::kShell:
      for (std::size_t s = 0; s < model.shells.size(); ++s) {
        if (model.shells.flags[s] & kShellDeleted) continue;
        if (!runs.contains(model.shells.label[s])) continue;
        mark_shell_nodes(model, s, out);
        hits.push_back(model.shells.label[s]);
      }
      break;
    case Entity::kPart: {
      std::unordered_set<std::string> wanted_titles, part_titles;
      for (const Item& it : t.items)
        if (!it.title.empty()) wanted_titles.insert(normalized_title(it.title));
      std::vector<std::uint8_t> part_in(model.parts.size(), 0);
      for (std::size_t p = 0; p < model.parts.size(); ++p) {
        const Label label = model.parts[p].label;
        if (runs.contains(label)) {
          part_in[p] = 1;
          hits.push_back(label);
        }
        if (wanted_titles.empty()) continue;
        std::string title = normalized_title(model.parts[p].title);
        if (wanted_titles.count(title) != 0) part_in[p] = 1;
        part_titles.insert(std::move(title));
      }
      for (std::size_t k = 0; k < t.items.size(); ++k)
        if (!t.items[k].title.empty() && part_titles.count(normalized_title(t.items[k].title)) != 0) matched[k] = 1;
      for (std::size_t s = 0; s < model.shells.size(); ++s) {
        if (model.shells.flags[s] & kShellDeleted) continue;
        const std::uint32_t p = model.shells.part[s];
        if (p < part_in.size() && part_in[p]) mark_shell_nodes(model, s, out);
      }
      break;
    }
  }
  match_numeric_items(t.items, hits, matched);
  for (std::size_t k = 0; k < t.items.size(); ++k) {
    if (matched[k]) continue;
    static constexpr const char* kWhat[] = {"node", "shell", "part"};
    const char* what = kWhat[static_cast<int>(t.entity)];
    const Item& it = t.items[k];
    const bool range = it.title.empty() && it.first != it.last;
    return reference_error(expr, it.column,
                           std::string(range ? "no " : "") + what + (range ? " label in " : " ") + describe(it) +
                               (range ? "" : " is not in the model"));
  }
  return out;
}

// A registered mask as 0 / 1 bytes, or kInvalidArgument naming the column when its size is wrong.
Result<Mask> copy_named(const Expression& expr, const ExprNode& n, std::span<const std::uint8_t> mask,
                        std::size_t count, const char* origin) {
  if (mask.size() != count)
    return detail::expression_error(ErrorCode::kInvalidArgument, expr.text, n.column,
                                    std::string(origin) + " '" + n.name + "' has " + std::to_string(mask.size()) +
                                        " entries, the model " + std::to_string(count) + " nodes");
  Mask out(count, 0);
  for (std::size_t i = 0; i < count; ++i) out[i] = mask[i] ? 1 : 0;
  return out;
}

Result<Mask> eval_name(const Expression& expr, const ExprNode& n, const Model& model, const Sources& sources) {
  const std::size_t count = model.nodes.size();
  if (n.name == "all") return Mask(count, 1);
  if (n.name == "none") return Mask(count, 0);
  if (n.name == "selected" || n.name == "locked") {
    const std::uint8_t bit = n.name == "selected" ? kNodeSelected : kNodeLocked;
    Mask out(count, 0);
    for (std::size_t i = 0; i < count; ++i) out[i] = (model.nodes.flags[i] & bit) ? 1 : 0;
    return out;
  }
  if (n.name == "selected_shells") {
    Mask out(count, 0);
    for (std::size_t s = 0; s < model.shells.size(); ++s) {
      const std::uint8_t f = model.shells.flags[s];
      if ((f & kShellSelected) && !(f & kShellDeleted)) mark_shell_nodes(model, s, out);
    }
    return out;
  }
  for (const NamedSet& set : sources.sets)
    if (lower(set.name) == n.name) return copy_named(expr, n, set.mask, count, "named set");
  if (sources.resolve) {
    Result<std::optional<Mask>> r = sources.resolve(n.name);
    if (!r) return r.take_error();
    if (r->has_value()) {
      if ((*r)->size() != count) return copy_named(expr, n, **r, count, "resolved set");
      Mask out = std::move(**r);
      for (std::uint8_t& v : out) v = v ? 1 : 0;
      return out;
    }
  }
  // Say who would provide the well-known tool names, so a script author knows what is missing.
  std::string why;
  if (n.name == "lasso") why = ": no lasso has been drawn (the lasso tool registers it)";
  else if (n.name == "visible") why = ": no visible-only set is registered (the visible tool provides it)";
  else if (n.name.rfind("feature:", 0) == 0) why = ": no feature region of that name is available";
  else why = " (built in: all, none, selected, selected_shells, locked; others are registered sets)";
  return reference_error(expr, n.column, "unknown name '" + n.name + "'" + why);
}

// What one evaluation carries: the work budget spent so far.
struct Eval {
  const Expression& expr;
  const Model& model;
  const Sources& sources;
  std::uint64_t work = 0;

  // Charges one pass over the nodes for a name or an operator; a term tests each node (or
  // shell) with a binary search, measured at about four times a mask pass.
  Status charge(const ExprNode& n, bool term) {
    const std::uint64_t tested = n.entity == Entity::kNode ? model.nodes.size() : model.shells.size();
    work += model.nodes.size() + (term ? 4 * tested : 0) + 1;
    if (work <= kMaxWork) return ok_status();
    return detail::expression_error(ErrorCode::kInvalidArgument, expr.text, n.column,
                                    "selection expression too costly for this model (more than " +
                                        std::to_string(kMaxWork) + " node visits)");
  }

  Result<Mask> run(std::int32_t at, int depth) {
    // Parsed expressions nest at most about 4 * kMaxNesting deep; more means a hand-built
    // tree with a cycle or a runaway depth.
    if (at < 0 || static_cast<std::size_t>(at) >= expr.nodes.size() || depth > 4 * kMaxNesting + 16)
      return make_error(ErrorCode::kInternal, "malformed selection expression tree");
    const ExprNode& n = expr.nodes[static_cast<std::size_t>(at)];
    switch (n.op) {
      case Op::kTerm:
        if (Status s = charge(n, true); !s) return s.take_error();
        return eval_term(expr, n, model);
      case Op::kName:
        if (Status s = charge(n, false); !s) return s.take_error();
        return eval_name(expr, n, model, sources);
      case Op::kComplement: {
        Result<Mask> a = run(n.lhs, depth + 1);
        if (!a) return a;
        if (Status s = charge(n, false); !s) return s.take_error();
        for (std::uint8_t& v : *a) v = v ? 0 : 1;
        return a;
      }
      case Op::kUnion:
      case Op::kIntersect:
      case Op::kDifference: return run_chain(n, depth);
    }
    return make_error(ErrorCode::kInternal, "bad selection expression node");
  }

  // ((a op b) op c) op d ...: the parser builds chains of one operator left-deep; walk the
  // left spine in a loop so that a long chain costs no stack.
  Result<Mask> run_chain(const ExprNode& top, int depth) {
    std::vector<std::int32_t> operands;  // right-hand sides, last first
    const ExprNode* cur = &top;
    while (cur->op == top.op) {
      operands.push_back(cur->rhs);
      if (cur->lhs < 0 || static_cast<std::size_t>(cur->lhs) >= expr.nodes.size() ||
          operands.size() > expr.nodes.size())
        return make_error(ErrorCode::kInternal, "malformed selection expression tree");
      cur = &expr.nodes[static_cast<std::size_t>(cur->lhs)];
    }
    Result<Mask> a = run(static_cast<std::int32_t>(cur - expr.nodes.data()), depth + 1);
    if (!a) return a;
    Mask& x = *a;
    for (auto it = operands.rbegin(); it != operands.rend(); ++it) {
      Result<Mask> b = run(*it, depth + 1);
      if (!b) return b;
      if (Status s = charge(top, false); !s) return s.take_error();
      const Mask& y = *b;
      if (y.size() != x.size()) return make_error(ErrorCode::kInternal, "selection masks of different sizes");
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (top.op == Op::kUnion) x[i] = (x[i] | y[i]) ? 1 : 0;
        else if (top.op == Op::kIntersect) x[i] = (x[i] & y[i]) ? 1 : 0;
        else x[i] = (x[i] && !y[i]) ? 1 : 0;
      }
    }
    return a;
  }
};

}  // namespace

Result<std::vector<std::uint8_t>> evaluate(const Expression& expr, const Model& model, const Sources& sources) {
  assert(expr.root >= 0 && static_cast<std::size_t>(expr.root) < expr.nodes.size());
  Eval e{.expr = expr, .model = model, .sources = sources};
  return e.run(expr.root, 0);
}

Result<std::vector<std::uint8_t>> select_nodes(std::string_view text, const Model& model, const Sources& sources) {
  Result<Expression> e = parse(text);
  if (!e) return e.take_error();
  return evaluate(*e, model, sources);
}

std::vector<std::uint32_t> mask_indices(std::span<const std::uint8_t> mask) {
  std::vector<std::uint32_t> out;
  out.reserve(mask_count(mask));
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) out.push_back(static_cast<std::uint32_t>(i));
  return out;
}

std::size_t mask_count(std::span<const std::uint8_t> mask) {
  return static_cast<std::size_t>(std::count_if(mask.begin(), mask.end(), [](std::uint8_t v) { return v != 0; }));
}

bool is_reserved_name(std::string_view name) {
  const std::string w = lower(name);
  return w == "all" || w == "none" || w == "selected" || w == "selected_shells" || w == "locked";
}

namespace detail {

Error expression_error(ErrorCode code, std::string_view text, int column, std::string message) {
  Error e = make_error(code, std::move(message) + " (column " + std::to_string(column) + ")", {}, 1, column,
                       "selection");
  // A window of the text around the column, about 60 characters before and 20 after.
  constexpr std::size_t kBefore = 60, kAfter = 20;
  const std::size_t at = std::min(static_cast<std::size_t>(column > 0 ? column - 1 : 0), text.size());
  const std::size_t from = at > kBefore ? at - kBefore : 0;
  const std::size_t to = std::min(text.size(), at + kAfter);
  std::string window = from > 0 ? "..." : "";
  const std::size_t caret = window.size() + (at - from);
  for (std::size_t i = from; i < to; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    window += c < 0x20 || c >= 0x7f ? '?' : static_cast<char>(c);
  }
  if (to < text.size()) window += "...";
  e.details.push_back(std::move(window));
  e.details.push_back(std::string(caret, ' ') + "^");
  return e;
}

}  // namespace detail

}  // namespace mw::select
