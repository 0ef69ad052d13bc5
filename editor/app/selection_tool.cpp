// The selection tools' logic (selection_tool.h): requests into selection edits, the lasso and
// box under the mouse, the expression history and live count.
#include "editor/app/selection_tool.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "core/edit/edit.h"
#include "core/features/features.h"
#include "core/select/feature_region.h"
#include "core/select/lasso.h"
#include "core/select/selection.h"
#include "core/select/sets.h"
#include "core/select/visibility.h"
#include "core/topology/topology.h"

namespace mw::editor {

edit::SelectMode select_mode_from_modifiers(bool shift, bool ctrl) {
  if (shift && ctrl) return edit::SelectMode::kIntersect;
  if (shift) return edit::SelectMode::kAdd;
  if (ctrl) return edit::SelectMode::kSubtract;
  return edit::SelectMode::kReplace;
}

const char* select_mode_name(edit::SelectMode mode) {
  switch (mode) {
    case edit::SelectMode::kReplace: return "replace";
    case edit::SelectMode::kAdd: return "add";
    case edit::SelectMode::kSubtract: return "subtract";
    case edit::SelectMode::kIntersect: return "intersect";
  }
  return "replace";
}

namespace {

// Live shells of shown parts.
select::ShellMask shown_shells(const Model& m, std::span<const std::uint8_t> part_visible) {
  select::ShellMask s = select::live_shell_mask(m);
  if (part_visible.empty()) return s;
  for (std::size_t e = 0; e < s.bytes.size(); ++e) {
    const std::uint32_t p = e < m.shells.part.size() ? m.shells.part[e] : kNoIndex;
    if (p < part_visible.size() && part_visible[p] == 0) s.bytes[e] = 0;
  }
  return s;
}

// Appends the changes of `more` to `e` (one undo step).
void append(edit::Edit& e, edit::Edit&& more) {
  for (edit::Change& c : more.changes) e.changes.push_back(std::move(c));
}

// The node mask as the selection in the context's mode: nodes, or the shells all of whose
// nodes are in (restricted to `allowed` shells when given).
Result<edit::Edit> mask_edit(const edit::Document& doc, const std::vector<std::uint8_t>& nodes, const SelectContext& c,
                             edit::SelectMode mode, const select::ShellMask* allowed) {
  if (c.target == SelectTarget::kNodes) return edit::select_nodes_edit(doc, nodes, mode);
  select::ShellMask shells = select::shells_of_nodes(doc.model(), select::NodeMask(nodes), select::ShellRule::kAllNodes);
  if (allowed) select::intersect(shells, *allowed);
  return edit::select_shells_edit(doc, shells.bytes, mode);
}

}  // namespace

Result<std::vector<std::uint8_t>> polygon_nodes(edit::Document& doc, std::span<const glm::dvec2> polygon,
                                                const SelectContext& c) {
  const Model& m = doc.model();
  // Candidates: the nodes of shown live shells, then, with visible only, those not hidden.
  std::vector<std::uint8_t> candidates = select::nodes_of_shells(m, shown_shells(m, c.part_visible)).bytes;
  const bool parts_hidden = std::any_of(c.part_visible.begin(), c.part_visible.end(), [](std::uint8_t b) { return b == 0; });
  if (c.visible_only && !parts_hidden) {
    Result<std::vector<std::uint8_t>> vis = doc.visible_nodes(c.camera, c.width, c.height, candidates, c.ids);
    if (!vis) return vis.take_error();
    candidates = std::move(*vis);
  } else if (c.visible_only) {
    // Hidden parts hide nothing: the rays and the ID image are of a scene of the shown parts
    // only (a copy of the model with the hidden parts' shells taken as deleted; built per use,
    // an occasional cost of about a topology build).
    if (c.width < 1 || c.height < 1 || c.width > 65536 || c.height > 65536 ||
        std::uint64_t(c.width) * std::uint64_t(c.height) > (std::uint64_t{1} << 26))
      return make_error(ErrorCode::kInvalidArgument, "visible only: a viewport of " + std::to_string(c.width) + " x " +
                                                         std::to_string(c.height) + " pixels", {}, 0, 0, "select");
    Model shown_model = m;
    const select::ShellMask shown = shown_shells(m, c.part_visible);
    for (std::size_t e = 0; e < shown.bytes.size(); ++e)
      if (!shown.bytes[e]) shown_model.shells.flags[e] |= kShellDeleted;
    shown_model.touch_topology();
    const Topology topo = build_topology(shown_model);
    Result<select::VisibilityScene> scene = select::VisibilityScene::build(shown_model);
    if (!scene) return scene.take_error();
    const select::View view{c.camera, std::uint32_t(c.width), std::uint32_t(c.height)};
    std::vector<std::uint32_t> ids(std::size_t(c.width) * std::size_t(c.height));
    std::vector<float> depth(ids.size());
    scene->render_ids(view, ids, depth);
    candidates = select::visible_nodes(*scene, shown_model, topo, view, ids, depth, candidates);
  }
  select::LassoOptions lo;
  lo.scope = select::NodeScope::kAll;  // the candidates already hold only used nodes
  lo.candidates = candidates;
  Result<select::LassoResult> r = select::lasso_select(polygon, m, c.camera, c.width, c.height, lo);
  if (!r) return r.take_error();
  return std::move(r->mask);
}

Result<edit::Edit> selection_edit(edit::Document& doc, const SelectRequest& r, const SelectContext& c) {
  using Kind = SelectRequest::Kind;
  const Model& m = doc.model();
  const bool nodes = c.target == SelectTarget::kNodes;
  switch (r.kind) {
    case Kind::kExpression: {
      Result<std::vector<std::uint8_t>> mask = select::select_nodes(r.expression, m, doc.sources());
      if (!mask) return mask.take_error();
      Result<edit::Edit> e = mask_edit(doc, *mask, c, r.mode, nullptr);
      if (e) e->description = "expression \"" + r.expression.substr(0, 80) + "\": " + e->description;
      return e;
    }
    case Kind::kLasso:
    case Kind::kBox: {
      Result<std::vector<std::uint8_t>> inside = polygon_nodes(doc, r.polygon, c);
      if (!inside) return inside.take_error();
      const select::ShellMask allowed = shown_shells(m, c.part_visible);
      Result<edit::Edit> e = mask_edit(doc, *inside, c, r.mode, &allowed);
      if (!e) return e;
      e->description = std::string(r.kind == Kind::kLasso ? "lasso" : "box") + " (" + select_mode_name(r.mode) +
                       (c.visible_only ? ", visible only" : "") + "): " + e->description;
      // The lasso's nodes (and the visible-only set) kept as named sets, in the same step.
      if (r.kind == Kind::kLasso) {
        Result<edit::Edit> set = edit::lasso_set_edit(doc, *inside);
        if (!set) return set;
        append(*e, std::move(*set));
      }
      return e;
    }
    case Kind::kFeature: {
      if (r.seed.value >= m.shells.size() || (m.shells.flags[r.seed.value] & kShellDeleted))
        return make_error(ErrorCode::kInvalidArgument, "feature region: shell index " + std::to_string(r.seed.value) +
                                                           " is not a live shell", {}, 0, 0, "select");
      if (!(r.crease_deg > 0 && r.crease_deg < 180))
        return make_error(ErrorCode::kInvalidArgument, "feature region: crease angle must lie in (0, 180) degrees", {}, 0,
                          0, "select");
      features::FeatureParams params = doc.feature_params();
      params.crease_angle_deg = r.crease_deg;
      const select::FeatureRegion region = select::feature_region(m, doc.topology(), r.seed, params);
      Result<edit::Edit> e = make_error(ErrorCode::kInternal, "feature region");
      if (nodes) {
        const std::vector<std::uint8_t> mask = select::node_mask_of(region.nodes, m.nodes.size()).bytes;
        e = edit::select_nodes_edit(doc, mask, r.mode);
      } else {
        const std::vector<std::uint8_t> mask = select::shell_mask_of(region.shells, m.shells.size()).bytes;
        e = edit::select_shells_edit(doc, mask, r.mode);
      }
      if (e)
        e->description = "feature region of shell " + std::to_string(m.shells.label[r.seed.value]) + " (crease " +
                         std::to_string(int(std::lround(r.crease_deg))) + " deg, " + std::to_string(region.shells.size()) +
                         " shells): " + e->description;
      return e;
    }
    case Kind::kClear:
      return nodes ? edit::select_nodes_edit(doc, std::vector<std::uint8_t>(m.nodes.size(), 0), edit::SelectMode::kReplace)
                   : edit::select_shells_edit(doc, std::vector<std::uint8_t>(m.shells.size(), 0), edit::SelectMode::kReplace);
    case Kind::kInvert:
      return nodes ? edit::invert_node_selection_edit(doc) : edit::invert_shell_selection_edit(doc);
    case Kind::kGrow:
    case Kind::kShrink: {
      const edit::SetKind kind = nodes ? edit::SetKind::kNodes : edit::SetKind::kShells;
      const int rings = std::clamp(r.rings, 1, 1000);
      return r.kind == Kind::kGrow ? edit::grow_selection_edit(doc, kind, rings) : edit::shrink_selection_edit(doc, kind, rings);
    }
    case Kind::kDeleteElements: {
      const select::ShellMask victims =
          nodes ? select::shells_of_nodes(m, select::NodeMask(doc.node_selection()), select::ShellRule::kAllNodes)
                : select::ShellMask(doc.shell_selection());
      edit::SetShellFlags ch;
      for (std::size_t s = 0; s < victims.bytes.size(); ++s) {
        if (!victims.bytes[s] || (m.shells.flags[s] & kShellDeleted)) continue;
        ch.shells.push_back(ShellIndex(std::uint32_t(s)));
        ch.old_flags.push_back(m.shells.flags[s]);
        ch.new_flags.push_back(std::uint8_t(m.shells.flags[s] | kShellDeleted));
      }
      edit::Edit e;
      e.description = "delete " + std::to_string(ch.shells.size()) + " selected shells";
      if (!ch.shells.empty()) e.changes.push_back(std::move(ch));
      return e;
    }
  }
  return make_error(ErrorCode::kInternal, "unknown selection request", {}, 0, 0, "select");
}

std::vector<glm::dvec2> box_polygon(glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 lo = glm::min(a, b), hi = glm::max(a, b);
  return {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
}

bool SelectionTool::press(glm::dvec2 p) {
  if (tool != DragTool::kLasso && tool != DragTool::kBox) return false;
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
  active_ = true;
  drawing_ = tool;
  points_.assign(1, p);
  if (drawing_ == DragTool::kBox) points_.push_back(p);
  lo_ = hi_ = p;
  return true;
}

void SelectionTool::move(glm::dvec2 p) {
  if (!active_ || !std::isfinite(p.x) || !std::isfinite(p.y)) return;
  lo_ = glm::min(lo_, p), hi_ = glm::max(hi_, p);
  if (drawing_ == DragTool::kBox) {
    points_[1] = p;
    return;
  }
  if (glm::length(p - points_.back()) < kMinStep) return;
  if (points_.size() < kMaxPoints) points_.push_back(p);
  else points_.back() = p;
}

std::optional<SelectRequest> SelectionTool::release(glm::dvec2 p, bool shift, bool ctrl) {
  if (!active_) return std::nullopt;
  move(p);
  active_ = false;
  const glm::dvec2 extent = hi_ - lo_;
  std::vector<glm::dvec2> pts = std::move(points_);
  points_.clear();
  if (std::max(extent.x, extent.y) < kMinExtent) return std::nullopt;
  SelectRequest r;
  r.mode = select_mode_from_modifiers(shift, ctrl);
  if (drawing_ == DragTool::kBox) {
    r.kind = SelectRequest::Kind::kBox;
    r.polygon = box_polygon(pts[0], pts[1]);
  } else {
    if (pts.size() < 3) return std::nullopt;  // a stroke, not an area
    r.kind = SelectRequest::Kind::kLasso;
    r.polygon = std::move(pts);
  }
  return r;
}

void SelectionTool::cancel() {
  active_ = false;
  points_.clear();
}

std::vector<glm::dvec2> SelectionTool::outline() const {
  if (!active_) return {};
  if (drawing_ == DragTool::kBox) return box_polygon(points_[0], points_[1]);
  return points_;
}

void ExpressionHistory::push(std::string text) {
  cursor_ = entries_.size();
  typed_.clear();
  if (text.empty()) return;
  if (!entries_.empty() && entries_.back() == text) return;
  entries_.push_back(std::move(text));
  if (entries_.size() > kMaxEntries) entries_.erase(entries_.begin());
  cursor_ = entries_.size();
}

std::optional<std::string> ExpressionHistory::older(std::string_view current) {
  if (cursor_ > entries_.size()) cursor_ = entries_.size();
  if (cursor_ == 0) return std::nullopt;
  if (cursor_ == entries_.size()) typed_ = std::string(current);
  return entries_[--cursor_];
}

std::optional<std::string> ExpressionHistory::newer() {
  if (cursor_ >= entries_.size()) return std::nullopt;
  ++cursor_;
  return cursor_ == entries_.size() ? typed_ : entries_[cursor_];
}

LiveCount count_expression(edit::Document& doc, std::string_view text, SelectTarget target) {
  LiveCount c;
  if (text.find_first_not_of(" \t") == std::string_view::npos) {
    c.error = "type an expression: 1000-1500, part 3, lasso except part 4, feature:77 ...";
    return c;
  }
  Result<std::vector<std::uint8_t>> mask = select::select_nodes(text, doc.model(), doc.sources());
  if (!mask) {
    c.error = mask.error().to_string();
    return c;
  }
  c.ok = true;
  c.nodes = select::mask_count(*mask);
  if (target == SelectTarget::kElements)
    c.shells = select::count(select::shells_of_nodes(doc.model(), select::NodeMask(std::move(*mask)), select::ShellRule::kAllNodes));
  return c;
}

std::optional<std::vector<glm::dvec2>> parse_pixel_points(std::string_view text, std::size_t min_points) {
  std::vector<glm::dvec2> pts;
  auto number = [](std::string_view s, double& out) {
    const std::string t(s);
    if (t.empty() || t.size() > 32) return false;
    char* end = nullptr;
    out = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && std::isfinite(out);
  };
  for (std::size_t b = 0; b <= text.size();) {
    const std::size_t e = std::min(text.find(';', b), text.size());
    const std::string_view item = text.substr(b, e - b);
    const std::size_t slash = item.find('/');
    glm::dvec2 p{};
    if (slash == std::string_view::npos || !number(item.substr(0, slash), p.x) || !number(item.substr(slash + 1), p.y))
      return std::nullopt;
    pts.push_back(p);
    if (pts.size() > SelectionTool::kMaxPoints) return std::nullopt;
    b = e + 1;
  }
  if (pts.size() < min_points) return std::nullopt;
  return pts;
}

}  // namespace mw::editor
