// Edit scripts: running a parsed script on a document (script.h). Every step turns into edits
// built by the document's helpers and the selection tools and applied through Document::
// apply_step, as the editor's commands are: nothing here writes model arrays.
#include <algorithm>
#include <cmath>
#include <tuple>

#include "core/contact/penetration_fix.h"
#include "core/edit/relax_local.h"
#include "core/edit/deform_operation.h"
#include "core/edit/relax_operation.h"
#include "core/edit/script.h"
#include "core/model/rigid.h"
#include "core/quality/evaluator.h"
#include "core/select/feature_region.h"
#include "core/select/lasso.h"
#include "core/select/selection.h"
#include "core/select/sets.h"
#include "core/select/visibility.h"

namespace mw::edit {
namespace {

SelectMode document_mode(SelectCombine c) {
  switch (c) {
    case SelectCombine::kReplace: return SelectMode::kReplace;
    case SelectCombine::kAdd: return SelectMode::kAdd;
    case SelectCombine::kSubtract: return SelectMode::kSubtract;
    case SelectCombine::kIntersect: return SelectMode::kIntersect;
  }
  return SelectMode::kReplace;
}

std::size_t count_flag(std::span<const std::uint8_t> flags, std::uint8_t bit) {
  std::size_t n = 0;
  for (std::uint8_t f : flags) n += (f & bit) != 0;
  return n;
}

// Nodes an edit moves and the largest distance one of them moves (deck length unit).
void measure_moves(const Edit& e, StepReport& r) {
  r.nodes_moved += moved_nodes(e).size();
  for (const Change& c : e.changes)
    if (const auto* m = std::get_if<MoveNodes>(&c))
      for (std::size_t k = 0; k < m->nodes.size(); ++k)
        r.max_displacement = std::max(r.max_displacement, std::hypot(m->new_x[k] - m->old_x[k], m->new_y[k] - m->old_y[k],
                                                                     m->new_z[k] - m->old_z[k]));
}

class Runner {
 public:
  Runner(Document& doc, const Script& script, const quality::Criteria& criteria)
      : doc_(doc), script_(script), criteria_(criteria) {}

  Result<ScriptRun> run(const std::function<void(const StepReport&)>& on_step) {
    ScriptRun out;
    counts_ = quality_counts();
    out.quality_before = counts_;
    for (const ScriptStep& step : script_.steps) {
      StepReport r;
      r.index = step.index;
      r.op = step.name;
      r.line = step.line;
      r.quality_before = counts_;
      previous_moved_ = std::move(moved_now_);
      previous_before_ = std::move(before_now_);
      previous_applied_ = applied_now_;
      moved_now_.clear();
      before_now_.clear();
      applied_now_ = false;
      Status s = std::visit([&](const auto& op) { return this->step(op, r); }, step.op);
      if (!s) {
        Error e = s.error();
        // "operation 2 (select): selection: part 9 is not in the model (column 6)": the step first.
        e.message = step_name(step) + ": " + (e.keyword.empty() ? std::string() : e.keyword + ": ") + e.message;
        e.keyword.clear();
        if (e.file.empty() || e.file == doc_.deck().source.files.front().path.string()) {
          e.file = script_.file;
          e.line = step.line;
          e.column = 0;
        }
        return e;
      }
      r.moved = r.nodes_moved > 0;
      if (r.moved) counts_ = quality_counts();
      r.quality_after = counts_;
      const Model& m = doc_.model();
      r.selected_nodes = count_flag(m.nodes.flags, kNodeSelected);
      r.locked_nodes = count_flag(m.nodes.flags, kNodeLocked);
      r.selected_shells = count_flag(m.shells.flags, kShellSelected);
      r.named_sets = doc_.named_sets().size();
      if (on_step) on_step(r);
      out.steps.push_back(std::move(r));
    }
    out.quality_after = counts_;
    out.new_failures_allowed = new_failures_allowed_;
    return out;
  }

 private:
  QualityCounts quality_counts() {
    const quality::QualityEvaluator& q = doc_.quality(criteria_);
    return {q.total().failed, q.total().warned};
  }

  // Applies `e` as one undo step (nothing when it is empty).
  Status apply(Edit e, StepReport& r) {
    if (e.empty()) return ok_status();
    measure_moves(e, r);
    note_moves(e);
    Result<ApplyReport> a = doc_.apply_step(std::move(e));
    if (!a) return a.error();
    r.changed = true;
    applied_now_ = true;
    if (!a->message.empty()) r.notes.push_back(a->message);
    return ok_status();
  }
  Status apply(Result<Edit> e, StepReport& r) {
    if (!e) return e.error();
    return apply(std::move(*e), r);
  }

  // The document's names: named sets (the tools' "lasso" and "visible" among them) and feature:N.
  select::Sources sources() { return doc_.sources(); }

  // `field`: the script field the expression came from, named in the error (a label the deck
  // lacks is found only here, when the operation runs).
  Result<std::vector<std::uint8_t>> expression_nodes(const std::string& text, const char* field) {
    Result<std::vector<std::uint8_t>> r = select::select_nodes(text, doc_.model(), sources());
    if (r) return r;
    Error e = r.error();
    e.keyword = std::string("field \"") + field + "\"";
    return e;
  }

  // The visible nodes from `view` (one byte per node), through the document's Embree scene
  // (built once, refitted after moves); stored as the named set "visible" by the caller.
  Result<std::vector<std::uint8_t>> visible_nodes(const ScriptView& v) {
    return doc_.visible_nodes(script_camera(v, doc_.model()), int(v.width), int(v.height));
  }

  Status step(const SelectOp& op, StepReport& r) {
    const Model& m = doc_.model();
    std::vector<std::uint8_t> nodes;          // the source as nodes
    std::optional<std::vector<std::uint8_t>> shells;  // the source's own shells (feature region)
    Edit tool_sets;  // the named sets "lasso" / "visible" this step stores, applied with the selection
    switch (op.source) {
      case SelectOp::Source::kExpression: {
        Result<std::vector<std::uint8_t>> e = expression_nodes(op.expression, "expr");
        if (!e) return e.error();
        nodes = std::move(*e);
        break;
      }
      case SelectOp::Source::kLasso: {
        std::vector<glm::dvec2> polygon;
        polygon.reserve(op.lasso.size());
        for (const auto& p : op.lasso) polygon.emplace_back(p[0], p[1]);
        Result<select::LassoResult> l =
            select::lasso_select(polygon, m, script_camera(op.view, m), int(op.view.width), int(op.view.height));
        if (!l) return l.error();
        nodes = std::move(l->mask);
        Result<Edit> stored = lasso_set_edit(doc_, nodes);
        if (!stored) return stored.error();
        tool_sets = std::move(*stored);
        break;
      }
      case SelectOp::Source::kFeatureRegion: {
        const auto it = std::find(m.shells.label.begin(), m.shells.label.end(), op.region_shell);
        if (it == m.shells.label.end())
          return make_error(ErrorCode::kReference, "shell " + std::to_string(op.region_shell) + " is not in the deck");
        features::FeatureParams params = doc_.feature_params();
        params.crease_angle_deg = op.region_angle_deg;
        const select::FeatureRegion region = select::feature_region(
            m, doc_.topology(), ShellIndex(static_cast<std::uint32_t>(it - m.shells.label.begin())), params);
        nodes.assign(m.nodes.size(), 0);
        for (NodeIndex n : region.nodes) nodes[n.value] = 1;
        shells.emplace(m.shells.size(), 0);
        for (ShellIndex s : region.shells) (*shells)[s.value] = 1;
        break;
      }
    }
    if (op.visible_only) {
      Result<std::vector<std::uint8_t>> v = visible_nodes(op.view);
      if (!v) return v.error();
      Result<Edit> stored = visible_set_edit(doc_, *v);
      if (!stored) return stored.error();
      for (Change& c : stored->changes) tool_sets.changes.push_back(std::move(c));
      for (std::size_t i = 0; i < nodes.size(); ++i) nodes[i] = nodes[i] && (*v)[i];
      if (shells) {  // a region's shells: those with a visible node
        const select::ShellMask seen = select::shells_of_nodes(m, select::NodeMask(*v), select::ShellRule::kAnyNode);
        for (std::size_t s = 0; s < shells->size(); ++s) (*shells)[s] = (*shells)[s] && seen.bytes[s];
      }
    }
    Result<Edit> selection = Edit{};
    if (op.target == SelectTarget::kNodes) {
      r.source_nodes = select::mask_count(nodes);
      selection = select_nodes_edit(doc_, nodes, document_mode(op.mode));
    } else {
      if (!shells)
        shells = select::shells_of_nodes(m, select::NodeMask(std::move(nodes)), select::ShellRule::kAllNodes).bytes;
      r.source_nodes = select::mask_count(*shells);
      selection = select_shells_edit(doc_, *shells, document_mode(op.mode));
    }
    if (!selection) return selection.error();
    // One undo step: the tool's named set and the selection change (independent changes).
    for (Change& c : selection->changes) tool_sets.changes.push_back(std::move(c));
    if (!selection->description.empty()) tool_sets.description = selection->description;
    return apply(std::move(tool_sets), r);
  }

  Status step(const GrowOp& op, StepReport& r) {
    const Model& m = doc_.model();
    const Topology& topo = doc_.topology();
    if (op.target == SelectTarget::kNodes) {
      select::NodeMask set(doc_.node_selection());
      op.shrink ? select::shrink(m, topo, set, op.rings) : select::grow(m, topo, set, op.rings);
      return apply(select_nodes_edit(doc_, set.bytes, SelectMode::kReplace), r);
    }
    select::ShellMask set(doc_.shell_selection());
    op.shrink ? select::shrink(m, topo, set, op.rings) : select::grow(m, topo, set, op.rings);
    return apply(select_shells_edit(doc_, set.bytes, SelectMode::kReplace), r);
  }

  Status step(const InvertOp& op, StepReport& r) {
    return apply(op.target == SelectTarget::kNodes ? invert_node_selection_edit(doc_) : invert_shell_selection_edit(doc_),
                 r);
  }

  Status step(const SetOp& op, StepReport& r) {
    if (op.remove) {
      if (!doc_.named_set(op.name)) return make_error(ErrorCode::kReference, "there is no set named \"" + op.name + "\"");
      return apply(delete_named_set_edit(doc_, op.name), r);
    }
    const std::vector<std::uint8_t> mask = op.target == SelectTarget::kNodes ? doc_.node_selection() : doc_.shell_selection();
    const std::vector<std::uint32_t> members = select::mask_indices(mask);
    return apply(set_named_set_edit(doc_, op.name, op.target == SelectTarget::kNodes ? SetKind::kNodes : SetKind::kShells,
                                    members),
                 r);
  }

  Status step(const LockOp& op, StepReport& r) {
    std::vector<std::uint8_t> mask;
    if (op.expression.empty()) {
      mask = doc_.node_selection();
    } else {
      Result<std::vector<std::uint8_t>> e = expression_nodes(op.expression, "expr");
      if (!e) return e.error();
      mask = std::move(*e);
    }
    r.source_nodes = select::mask_count(mask);
    return apply(lock_nodes_edit(doc_, mask, op.lock), r);
  }

  Status step(const RelaxOp& op, StepReport& r) {
    const Model& m = doc_.model();
    std::vector<std::uint8_t> movable;
    if (!op.select.empty()) {
      Result<std::vector<std::uint8_t>> e = expression_nodes(op.select, "select");
      if (!e) return e.error();
      movable = std::move(*e);
    } else if (count_flag(m.nodes.flags, kNodeSelected) > 0) {
      movable = doc_.node_selection();
    } else {
      movable.assign(m.nodes.size(), 1);
    }
    // Rigid parts keep their shape unless `unlock` names them; locked nodes never move.
    Result<std::vector<std::uint8_t>> rigid_or_error = rigid_mask(op.unlock);
    if (!rigid_or_error) return rigid_or_error.error();
    const std::vector<std::uint8_t>& rigid = *rigid_or_error;
    std::size_t held_rigid = 0, held_locked = 0;
    for (std::size_t i = 0; i < movable.size(); ++i) {
      if (!movable[i]) continue;
      if (m.nodes.flags[i] & kNodeLocked) movable[i] = 0, ++held_locked;
      else if (i < rigid.size() && rigid[i]) movable[i] = 0, ++held_rigid;
    }
    if (held_locked) r.notes.push_back(std::to_string(held_locked) + " locked nodes held");
    if (held_rigid)
      r.notes.push_back(std::to_string(held_rigid) + " nodes of rigid parts held (relax them with \"unlock\")");
    if (select::mask_count(movable) == 0) return make_error(ErrorCode::kInvalidArgument, "no node to relax (all selected nodes are locked or rigid)");
    std::optional<quality::Criteria> criteria;
    relax::RelaxParams params;
    if (Status st = relax_settings(op, criteria, params); !st) return st;
    params.movable = movable;
    relax::RelaxStats stats;
    Result<Edit> relaxed = relax_edit(doc_, params, {}, &stats);
    if (!relaxed) return relaxed.error();
    r.relax = stats;
    return apply(std::move(*relaxed), r);
  }

  // The relax settings of a relax or relax-local step: parameters, criteria (kept in
  // `criteria`, which params.criteria points to) and the seed's index.
  Status relax_settings(const RelaxOp& op, std::optional<quality::Criteria>& criteria, relax::RelaxParams& params) {
    const Model& m = doc_.model();
    criteria = op.preset.empty() && op.target_size == 0.0
                   ? std::optional<quality::Criteria>(criteria_)
                   : script_criteria(op.preset.empty() ? script_.preset : op.preset,
                                     op.target_size > 0 ? op.target_size : script_.target_size, units_);
    if (!criteria) return make_error(ErrorCode::kInvalidArgument, "unknown preset \"" + op.preset + "\"");
    params = relax_params(op);
    params.criteria = &*criteria;
    if (op.seed) {
      const auto it = std::find(m.nodes.label.begin(), m.nodes.label.end(), *op.seed);
      if (it == m.nodes.label.end()) return make_error(ErrorCode::kReference, "node " + std::to_string(*op.seed) + " is not in the deck");
      params.seed = static_cast<std::uint32_t>(it - m.nodes.label.begin());
    }
    new_failures_allowed_ = new_failures_allowed_ || op.allow_new_failures;
    return ok_status();
  }

  // Rigid parts' nodes, less those `unlock` names, one byte per node.
  Result<std::vector<std::uint8_t>> rigid_mask(const std::string& unlock) {
    const Model& m = doc_.model();
    std::vector<std::uint8_t> rigid = rigid_nodes(m, rigid_parts(m));
    if (!unlock.empty()) {
      Result<std::vector<std::uint8_t>> un = expression_nodes(unlock, "unlock");
      if (!un) return un.error();
      for (std::size_t i = 0; i < rigid.size(); ++i) rigid[i] = rigid[i] && !(*un)[i];
    }
    return rigid;
  }

  // Called before `e` is applied: the moved nodes' current positions are where they were
  // before it (whichever way it runs, undo included).
  void note_moves(const Edit& e) {
    const std::vector<std::uint32_t> moved = moved_nodes(e);
    moved_now_.insert(moved_now_.end(), moved.begin(), moved.end());
    const Nodes& nodes = doc_.model().nodes;
    for (std::uint32_t i : moved)
      if (i < nodes.size()) before_now_.push_back({i, nodes.x[i], nodes.y[i], nodes.z[i]});
  }

  // What the previous operation distorted and how far it moved a node (deformed_region).
  DeformedRegion previous_deformation() {
    std::vector<NodeIndex> nodes;
    std::vector<double> x, y, z;
    for (const Before& b : previous_before_) nodes.push_back(NodeIndex(b.node)), x.push_back(b.x), y.push_back(b.y), z.push_back(b.z);
    return deformed_region(doc_, nodes, x, y, z);
  }

  Status step(const RelaxLocalOp& op, StepReport& r) {
    const Model& m = doc_.model();
    std::vector<std::uint8_t> region;
    if (!op.region.empty()) {
      Result<std::vector<std::uint8_t>> e = expression_nodes(op.region, "region");
      if (!e) return e.error();
      region = std::move(*e);
      if (select::mask_count(region) == 0)
        return make_error(ErrorCode::kInvalidArgument, "field \"region\": the expression names no node");
    } else {
      if (previous_moved_.empty())
        return make_error(ErrorCode::kInvalidArgument,
                          "field \"region\": not given, and the previous operation moved no node");
    }
    // What the previous operation distorted: the default region, and its largest displacement
    // the default bound of the relaxation's moves.
    const DeformedRegion deformed = previous_moved_.empty() ? DeformedRegion{} : previous_deformation();
    if (op.region.empty()) {
      if (deformed.nodes.empty()) {
        // Moved rigidly (or every distorted shell's shape within the tolerance): nothing to smooth.
        r.notes.push_back("the previous operation changed no shell's shape (" + std::to_string(deformed.moved) +
                          " nodes moved rigidly): nothing to relax");
        return ok_status();
      }
      region.assign(m.nodes.size(), 0);
      for (NodeIndex i : deformed.nodes) region[i.value] = 1;
    }
    if (op.merge && !previous_applied_)
      return make_error(ErrorCode::kInvalidArgument,
                        "field \"merge\": the previous operation made no step of its own to fold the relaxation into");
    Result<std::vector<std::uint8_t>> rigid = rigid_mask(op.relax.unlock);
    if (!rigid) return rigid.error();
    std::vector<std::uint8_t> movable(m.nodes.size(), 1);
    std::size_t held_rigid = 0;
    for (std::size_t i = 0; i < movable.size(); ++i)
      if ((*rigid)[i]) movable[i] = 0, held_rigid += region[i] ? 1 : 0;
    if (held_rigid)
      r.notes.push_back(std::to_string(held_rigid) + " nodes of rigid parts held (relax them with \"unlock\")");
    std::optional<quality::Criteria> criteria;
    relax::RelaxParams params;
    if (Status st = relax_settings(op.relax, criteria, params); !st) return st;
    params.movable = movable;
    params.move_cap_length = op.max_move >= 0 ? op.max_move : kDeformMoveFactor * deformed.max_displacement;
    if (params.move_cap_length > 0)
      r.notes.push_back("relaxation moves bounded by " + std::to_string(params.move_cap_length) + " (deck length unit)" +
                        (op.max_move >= 0 ? "" : ": the previous operation's largest displacement"));
    LocalRelaxStats stats;
    Result<Edit> relaxed = relax_local_edit(doc_, region, op.margin, params, &stats, {},
                                            op.original_surface ? LocalSurface::kOriginal : LocalSurface::kCurrent);
    if (!relaxed) {
      Error e = relaxed.error();
      if (e.message.find("seed node") != std::string::npos) e.keyword = "field \"seed\"";
      return e;
    }
    r.relax = stats.relax;
    r.region_nodes = stats.region_nodes;
    r.margin_nodes = stats.movable_nodes;
    if (!op.merge) return apply(std::move(*relaxed), r);
    if (relaxed->empty()) return ok_status();
    measure_moves(*relaxed, r);
    note_moves(*relaxed);
    Result<ApplyReport> a = fold_into_last_step(doc_, std::move(*relaxed));
    if (!a) return a.error();
    r.changed = r.merged = true;
    applied_now_ = true;
    if (!a->message.empty()) r.notes.push_back(a->message);
    return ok_status();
  }

  // A grab, one drag to the script's motion, and the release: the editor's path
  // (DeformSession), so the report is the preview's.
  Status step(const DeformOp& op, StepReport& r) {
    const Model& m = doc_.model();
    std::vector<std::uint8_t> selection, unlock;
    if (!op.select.empty()) {
      Result<std::vector<std::uint8_t>> e = expression_nodes(op.select, "select");
      if (!e) return e.error();
      selection = std::move(*e);
    } else {
      selection = doc_.node_selection();
    }
    if (select::mask_count(selection) == 0)
      return make_error(ErrorCode::kInvalidArgument, "no node selected to deform (select first, or give \"select\")");
    if (!op.unlock.empty()) {
      Result<std::vector<std::uint8_t>> un = expression_nodes(op.unlock, "unlock");
      if (!un) return un.error();
      unlock = std::move(*un);
    }
    deform::Motion motion;
    motion.kind = deform::parse_motion(op.motion).value_or(deform::MotionKind::kTranslate);
    motion.vector = {op.vector[0], op.vector[1], op.vector[2]};
    motion.distance = op.distance;
    motion.axis_point = {op.axis_point[0], op.axis_point[1], op.axis_point[2]};
    motion.axis_direction = {op.axis_direction[0], op.axis_direction[1], op.axis_direction[2]};
    motion.angle_deg = op.angle;
    DeformGrabRequest request;
    request.selection = selection;
    request.unlock = unlock;
    request.free_ends = op.free_ends;
    request.slide = motion.kind == deform::MotionKind::kSlide;
    if (motion.kind == deform::MotionKind::kRotate) request.rotation = motion;
    if (op.grab) {
      const auto it = std::find(m.nodes.label.begin(), m.nodes.label.end(), *op.grab);
      if (it == m.nodes.label.end())
        return make_error(ErrorCode::kReference, "node " + std::to_string(*op.grab) + " is not in the deck", {}, 0, 0,
                          "field \"grab\"");
      request.grab = NodeIndex(static_cast<std::uint32_t>(it - m.nodes.label.begin()));
      if (!selection[request.grab.value])
        return make_error(ErrorCode::kInvalidArgument, "node " + std::to_string(*op.grab) + " is not selected", {}, 0, 0,
                          "field \"grab\"");
    }
    Result<DeformSession> session = DeformSession::begin(doc_, request, criteria_);
    if (!session) {
      // "operation 4 (deform): field "grab": node 17 lies on the held border ...".
      Error e = session.error();
      if (e.message.rfind("deform: ", 0) == 0) e.message.erase(0, 8);
      if (e.message.rfind("grab node ", 0) == 0) {
        e.message.erase(0, 5);
        // A rotation without "grab" takes the selected row along the axis: name the axis.
        if (!op.grab) e.message = "the selected row nearest the axis: " + e.message;
        e.keyword = op.grab ? "field \"grab\"" : "field \"axis\"";
        if (e.message.find("rigid part") != std::string::npos) e.message += " (\"unlock\" names rigid nodes that may move)";
      }
      return e;
    }
    deform::WeightParams params;
    params.basis = deform::parse_basis(op.basis).value_or(deform::Basis::kLinear);
    params.plateau = op.plateau;
    params.sigma = op.sigma;
    params.damping_width = op.damping;
    std::optional<Vec3> direction;
    if (op.one_direction) direction = Vec3{(*op.one_direction)[0], (*op.one_direction)[1], (*op.one_direction)[2]};
    if (Status s = session->set_weights(params, direction); !s) return s;
    if (Status s = session->drag(motion); !s) return s;
    if (session->locked_held()) r.notes.push_back(std::to_string(session->locked_held()) + " locked nodes held");
    if (session->rigid_held())
      r.notes.push_back(std::to_string(session->rigid_held()) + " nodes of rigid parts held (deform them with \"unlock\")");
    if (session->grab().selected_outside_region())
      r.notes.push_back(std::to_string(session->grab().selected_outside_region()) +
                        " selected nodes on no whole selected shell stay where they are");
    if (session->report().free_end) r.notes.push_back("free ends: the selection's free border follows the grab fully");
    r.deform = session->report();
    Result<Edit> e = session->edit(doc_);
    if (!e) return e.error();
    return apply(std::move(*e), r);
  }

  // Parts an expression names (every node of their shells), or all parts for an empty one.
  Result<std::vector<contact::PartIndex>> expression_parts(const std::string& text, const char* field) {
    if (text.empty()) return std::vector<contact::PartIndex>{};
    Result<std::vector<std::uint8_t>> nodes = expression_nodes(text, field);
    if (!nodes) return nodes.error();
    std::vector<contact::PartIndex> parts = contact::parts_of_nodes(doc_.model(), *nodes);
    if (parts.empty())
      return make_error(ErrorCode::kInvalidArgument, "\"" + text + "\" names no whole part (a part is named when every node of its shells is)",
                        {}, 0, 0, std::string("field \"") + field + "\"");
    return parts;
  }

  // The check and the fix of core/contact: one MoveNodes step, as `meshwright penetration --fix`.
  Status step(const FixPenetrationsOp& op, StepReport& r) {
    contact::FixParams params;
    for (auto [text, field, out] : {std::tuple{&op.parts, "parts", &params.check.parts},
                                    std::tuple{&op.against, "against", &params.check.against},
                                    std::tuple{&op.exclude, "exclude", &params.check.excluded}}) {
      Result<std::vector<contact::PartIndex>> parts = expression_parts(*text, field);
      if (!parts) return parts.error();
      *out = std::move(*parts);
    }
    params.check.min_depth = op.min_depth;
    params.check.within_part = op.within_part;
    params.check.edge_to_edge = op.edge_to_edge;
    std::vector<std::uint8_t> lock, unlock;
    if (!op.lock.empty()) {
      Result<std::vector<std::uint8_t>> e = expression_nodes(op.lock, "lock");
      if (!e) return e.error();
      lock = std::move(*e);
      params.lock = lock;
    }
    if (!op.unlock.empty()) {
      Result<std::vector<std::uint8_t>> e = expression_nodes(op.unlock, "unlock");
      if (!e) return e.error();
      unlock = std::move(*e);
      params.unlock = unlock;
    }
    params.margin = op.margin;
    params.fraction = op.fraction;
    params.falloff = op.falloff;
    params.max_iterations = op.max_iterations;
    params.allow_worse = op.allow_worse;
    params.criteria = &criteria_;
    contact::FixResult fixed;
    Result<Edit> e = contact::fix_penetrations_edit(doc_, params, &fixed);
    if (!e) return e.error();
    PenetrationFixSummary sum;
    auto max_depth = [](const contact::PenetrationReport& p) {
      double d = 0.0;
      for (const contact::PartPairSummary& s : p.pairs) d = std::max(d, s.max_depth);
      return d;
    };
    sum.nodes_before = fixed.before.nodes.size(), sum.edges_before = fixed.before.edges.size();
    sum.perforations_before = fixed.before.perforations.size();
    sum.nodes_after = fixed.after.nodes.size(), sum.edges_after = fixed.after.edges.size();
    sum.perforations_after = fixed.after.perforations.size();
    sum.max_depth_before = max_depth(fixed.before), sum.max_depth_after = max_depth(fixed.after);
    sum.iterations = fixed.stats.iterations;
    sum.stop = std::string(contact::fix_stop_name(fixed.stats.stop));
    sum.locked_both_sides = fixed.remaining_by_reason[std::size_t(contact::RemainReason::kLockedBothSides)];
    sum.would_fail = fixed.remaining_by_reason[std::size_t(contact::RemainReason::kWouldFail)];
    sum.iteration_limit = fixed.remaining_by_reason[std::size_t(contact::RemainReason::kIterationLimit)];
    sum.guard_pulled_back = fixed.stats.guard_pulled_back;
    sum.newly_failing = fixed.stats.newly_failing;
    r.penetration = sum;
    if (fixed.stats.rigid_held) r.notes.push_back(std::to_string(fixed.stats.rigid_held) + " nodes of rigid parts held (move them with \"unlock\")");
    if (!fixed.before.parts_without_thickness.empty())
      r.notes.push_back(std::to_string(fixed.before.parts_without_thickness.size()) + " parts without a thickness not checked");
    const std::size_t left = sum.nodes_after + sum.edges_after + sum.perforations_after;
    if (left > 0)
      r.notes.push_back(std::to_string(left) + " penetrations and perforations left (" + std::to_string(sum.locked_both_sides) +
                        " locked on both sides, " + std::to_string(sum.would_fail) + " would make elements fail, " +
                        std::to_string(sum.iteration_limit) + " at the iteration limit)");
    new_failures_allowed_ = new_failures_allowed_ || op.allow_worse;
    return apply(std::move(*e), r);
  }

  Status step(const UndoOp& op, StepReport& r) {
    for (int k = 0; k < op.steps; ++k) {
      if (op.redo ? !doc_.can_redo() : !doc_.can_undo())
        return make_error(ErrorCode::kInvalidArgument, std::string("nothing to ") + (op.redo ? "redo" : "undo") +
                                                           (k > 0 ? " after " + std::to_string(k) + " steps" : std::string()));
      measure_moves(op.redo ? doc_.history().redo_step().edit : doc_.history().undo_step().edit, r);
      note_moves(op.redo ? doc_.history().redo_step().edit : doc_.history().undo_step().edit);
      if (Status s = op.redo ? doc_.redo() : doc_.undo(); !s) return s;
      r.changed = true;
    }
    return ok_status();
  }

 public:
  DeckUnits units_;

 private:
  Document& doc_;
  const Script& script_;
  const quality::Criteria& criteria_;
  QualityCounts counts_;
  bool new_failures_allowed_ = false;
  // Nodes the current and the previous operation moved, and whether each applied a step of its
  // own (relax-local's default region and its merge).
  std::vector<std::uint32_t> moved_now_, previous_moved_;
  struct Before {
    std::uint32_t node;
    double x, y, z;
  };
  std::vector<Before> before_now_, previous_before_;  // the moved nodes' positions before each edit
  bool applied_now_ = false, previous_applied_ = false;
};

}  // namespace

Camera script_camera(const ScriptView& view, const Model& model) {
  const std::vector<glm::dvec3> pts = framing_points(model);
  const int w = int(view.width), h = int(view.height);
  const PixelRect region{0, 0, double(w), double(h)};
  if (!view.view) return frame_default_view(pts, w, h, region, !view.ortho);
  glm::dvec3 forward, up;
  preset_axes(*view.view, forward, up);
  return frame_points(pts, forward, up, w, h, region, !view.ortho);
}

std::optional<quality::Criteria> script_criteria(std::string_view name, double target_size, const DeckUnits& units) {
  std::optional<quality::Criteria> c = quality::preset_criteria(name);
  if (!c) return c;
  if (target_size > 0.0) quality::set_target_size(*c, target_size);
  else quality::scale_lengths(*c, 1.0 / mm_per_unit(units.length));
  return c;
}

relax::RelaxParams relax_params(const RelaxOp& op) {
  relax::RelaxParams p;
  p.features.crease_angle_deg = op.crease;
  p.features.corner_angle_deg = op.corner;
  p.features.part_borders = !op.no_part_borders;
  p.method = op.hierarchical ? relax::Method::kHierarchical : relax::Method::kFull;
  p.max_iterations = op.max_iter;
  p.tolerance = op.tol;
  p.move_cap = op.move_cap;
  p.polish_cap = op.polish_cap;
  if (op.paper_rest_length) p.rest_length = relax::RestLength::kAverage;
  p.polish = !op.no_polish;
  p.guard = !op.no_guard;
  p.guard_ignores_part_wide_failures = op.ignore_part_wide_failures;
  p.guard_holds_passing = !op.allow_new_failures;
  p.relax_coarse_parts = op.relax_coarse_parts;
  return p;
}

Result<ScriptRun> run_script(Document& doc, const Script& script, const quality::Criteria& criteria,
                             const std::function<void(const StepReport&)>& on_step) {
  Runner runner(doc, script, criteria);
  runner.units_ = resolve_length_unit(doc.model(), script.unit);
  return runner.run(on_step);
}

}  // namespace mw::edit
