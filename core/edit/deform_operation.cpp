// Deformation on the document (deform_operation.h): the grab session with its preview, and the
// pure deform_edit().
#include "core/edit/deform_operation.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/model/rigid.h"
#include "core/relax/surface.h"

namespace mw::edit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The one-directional coordinates and the held border's extremes on either side of the grab.
void one_direction_coordinates(const deform::PreparedGrab& g, const Vec3& direction, std::vector<double>& s,
                               double& end_pos, double& end_neg) {
  const Vec3 u = normalized(direction);
  const std::span<const Vec3> pos = g.positions();
  s.resize(pos.size());
  end_pos = kInf, end_neg = -kInf;
  double max_pos = -1.0, min_neg = 1.0;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    s[k] = dot(pos[k] - g.grab_point(), u);
    if (!g.held()[k]) continue;
    if (s[k] >= 0.0) max_pos = std::max(max_pos, s[k]);
    else min_neg = std::min(min_neg, s[k]);
  }
  if (max_pos >= 0.0) end_pos = max_pos;
  if (min_neg < 0.0) end_neg = min_neg;
}

// Worst value of each criterion among `shells` in `q` (enabled for the shell's part and type).
void worst_values(const Model& m, const quality::QualityEvaluator& q, std::span<const std::uint32_t> shells,
                  std::array<CriterionWorst, quality::kCriterionCount>& out, bool after) {
  const auto& resolved = q.resolved();
  const std::size_t parts = m.parts.size();
  for (std::uint32_t s : shells) {
    if (m.shells.flags[s] & kShellDeleted) continue;
    const std::size_t bucket = m.shells.part[s] < parts ? m.shells.part[s] : parts;
    if (bucket >= resolved.size()) continue;
    const bool tri = m.shells.is_triangle(s);
    for (int c = 0; c < quality::kCriterionCount; ++c) {
      const quality::ResolvedThreshold& t = resolved[bucket].thresholds[c];
      if (!t.enabled || !(tri ? t.trias : t.quads) || t.metric == quality::Metric::kCount) continue;
      const double v = q.metrics().value(t.metric, s);
      CriterionWorst& w = out[c];
      w.applies = true;
      double& slot = after ? w.after : w.before;
      if (std::isnan(slot) || (t.higher_is_worse ? v > slot : v < slot)) slot = v;
    }
  }
}

Status check_current(const Document& doc, const deform::PreparedGrab& grab) {
  if (doc.versions().positions != grab.positions_version() || doc.versions().topology != grab.topology_version())
    return make_error(ErrorCode::kInvalidArgument, "deform: the model changed since the grab was prepared (grab again)");
  return ok_status();
}

}  // namespace

Result<std::vector<double>> deform_weights(const deform::PreparedGrab& grab, const deform::WeightParams& params,
                                           std::optional<Vec3> one_direction) {
  if (!deform::valid(params))
    return make_error(ErrorCode::kInvalidArgument,
                      "deform: weight parameters out of range (plateau in [0, 1), sigma in (0, 10], damping >= 0)");
  std::vector<double> w(grab.nodes().size());
  if (one_direction) {
    if (!(norm(*one_direction) > 0.0) || !std::isfinite(norm(*one_direction)))
      return make_error(ErrorCode::kInvalidArgument, "deform: the one-directional direction must be a non-zero vector");
    std::vector<double> s;
    double end_pos = kInf, end_neg = -kInf;
    one_direction_coordinates(grab, *one_direction, s, end_pos, end_neg);
    deform::compute_weights_1d(params, s, grab.d_border(), end_pos, end_neg, w);
  } else {
    // With free ends the grab's d_weight() is already the distance from the full-motion set:
    // equation (1) on it is the free-end rule (grab.h).
    deform::compute_weights(params, grab.d_weight(), grab.d_border(), w);
  }
  // Held nodes stay where they are whatever the basis.
  for (std::size_t k = 0; k < w.size(); ++k)
    if (grab.held()[k]) w[k] = 0.0;
  return w;
}

Result<Edit> deform_edit(const Document& doc, const deform::PreparedGrab& grab, const deform::WeightParams& params,
                         std::optional<Vec3> one_direction, const deform::Motion& motion,
                         const relax::OriginalSurface* surface) {
  if (Status s = check_current(doc, grab); !s) return s.error();
  if (!deform::valid(motion)) return make_error(ErrorCode::kInvalidArgument, "deform: the motion has non-finite values or a zero axis");
  if (motion.kind == deform::MotionKind::kSlide && !surface)
    return make_error(ErrorCode::kInvalidArgument, "deform: slide needs the original surface");
  Result<std::vector<double>> w = deform_weights(grab, params, one_direction);
  if (!w) return w.error();
  const std::size_t n = grab.nodes().size();
  std::vector<double> x(n), y(n), z(n);
  deform::displace(grab, *w, motion, surface, x, y, z);
  return move_nodes_edit(doc, grab.nodes(), x, y, z, "deform " + std::string(deform::motion_name(motion.kind)));
}

Result<DeformSession> DeformSession::begin(Document& doc, const DeformGrabRequest& request, const quality::Criteria& criteria) {
  DeformSession session;
  if (Status s = session.grab(doc, request, criteria); !s) return s.error();
  return session;
}

Status DeformSession::grab(Document& doc, const DeformGrabRequest& request, const quality::Criteria& criteria) {
  // Nothing of an earlier grab stays valid, whatever happens below.
  model_ = nullptr, topology_ = nullptr, surface_ = nullptr;
  dragged_ = weighted_ = false;
  rigid_held_ = locked_held_ = 0;
  report_ = DeformReport{};
  movable_.clear(), movable_local_.clear();
  DeformSession& session = *this;
  const Model& m = doc.model();
  const std::size_t n_nodes = m.nodes.size();
  std::vector<std::uint8_t> selection = request.selection.empty() ? doc.node_selection()
                                                                  : std::vector<std::uint8_t>(request.selection.begin(),
                                                                                              request.selection.end());
  if (selection.size() != n_nodes)
    return make_error(ErrorCode::kInvalidArgument, "deform: the selection mask has " + std::to_string(selection.size()) +
                                                       " entries for " + std::to_string(n_nodes) + " nodes");
  if (!request.unlock.empty() && request.unlock.size() != n_nodes)
    return make_error(ErrorCode::kInvalidArgument, "deform: the unlock mask has " + std::to_string(request.unlock.size()) +
                                                       " entries for " + std::to_string(n_nodes) + " nodes");
  if (std::none_of(selection.begin(), selection.end(), [](std::uint8_t b) { return b != 0; }))
    return make_error(ErrorCode::kInvalidArgument, "deform: no node is selected");

  // Fixed: locked nodes, and nodes of rigid parts unless unlocked.
  std::vector<std::uint8_t> fixed = rigid_nodes(m, rigid_parts(m));
  for (std::size_t i = 0; i < n_nodes; ++i) {
    if (!request.unlock.empty() && request.unlock[i]) fixed[i] = 0;
    if (selection[i] && fixed[i] && !(m.nodes.flags[i] & kNodeLocked)) ++session.rigid_held_;
    if (m.nodes.flags[i] & kNodeLocked) {
      fixed[i] = 1;
      if (selection[i]) ++session.locked_held_;
    }
  }

  // Say why nothing can move rather than "no grab node" when every selected node is held.
  std::size_t free_selected = 0;
  for (std::size_t i = 0; i < n_nodes; ++i) free_selected += selection[i] && !fixed[i];
  if (free_selected == 0)
    return make_error(ErrorCode::kInvalidArgument,
                      "deform: every selected node is locked or on a rigid part" +
                          std::string(session.rigid_held_ ? " (\"unlock\" names rigid nodes that may move)" : ""));

  const Topology& topo = doc.topology();
  deform::GrabSpec spec;
  spec.selection = selection;
  spec.fixed = fixed;
  spec.free_ends = request.free_ends;
  if (request.grab.valid()) {
    if (request.grab.value >= n_nodes) return make_error(ErrorCode::kInvalidArgument, "deform: grab node index out of range");
    spec.origin.push_back(request.grab);
  } else if (request.rotation && request.rotation->kind == deform::MotionKind::kRotate && deform::valid(*request.rotation)) {
    spec.origin = deform::axis_sources(m, topo, selection, fixed, request.rotation->axis_point,
                                       request.rotation->axis_direction, deform::mean_selected_edge(m, topo, selection));
  }
  if (spec.origin.empty())
    return make_error(ErrorCode::kInvalidArgument, "deform: no grab node (and no rotation axis near a selected node)");
  Result<deform::PreparedGrab> g = deform::PreparedGrab::prepare(m, topo, spec);
  if (!g) return g.error();
  if (std::all_of(g->held().begin(), g->held().end(), [](std::uint8_t h) { return h != 0; }))
    return make_error(ErrorCode::kInvalidArgument, "deform: every selected node is held (border, locked or rigid)");
  session.grab_ = std::move(*g);

  session.topology_ = &topo;
  if (request.slide) session.surface_ = &doc.original_surface();
  const std::span<const NodeIndex> nodes = session.grab_.nodes();
  for (std::size_t k = 0; k < nodes.size(); ++k)
    if (!session.grab_.held()[k]) {
      session.movable_.push_back(nodes[k].value);
      session.movable_local_.push_back(static_cast<std::uint32_t>(k));
    }
  session.px_ = m.nodes.x, session.py_ = m.nodes.y, session.pz_ = m.nodes.z;
  // A fresh evaluation: QualityEvaluator is not copyable (its criteria tests point into its own
  // metric arrays).
  session.preview_.evaluate(m, topo, criteria);
  const std::span<const std::uint32_t> affected = session.grab_.affected_shells();
  session.base_status_.resize(affected.size());
  for (std::size_t k = 0; k < affected.size(); ++k) session.base_status_[k] = session.preview_.status()[affected[k]];
  worst_values(m, session.preview_, affected, session.report_.worst, false);
  session.report_.region_nodes = nodes.size();
  session.report_.held_nodes = session.grab_.held_count();
  session.report_.affected_shells = affected.size();
  session.report_.free_end = session.grab_.free_end();
  session.model_ = &m;  // grabbed()
  return ok_status();
}

Status DeformSession::set_weights(const deform::WeightParams& params, std::optional<Vec3> one_direction) {
  if (!grabbed()) return make_error(ErrorCode::kInvalidArgument, "deform: nothing grabbed");
  Result<std::vector<double>> w = deform_weights(grab_, params, one_direction);
  if (!w) return w.error();
  weights_ = std::move(*w);
  weighted_ = true;
  return ok_status();
}

Status DeformSession::drag(const deform::Motion& motion) {
  if (!grabbed()) return make_error(ErrorCode::kInvalidArgument, "deform: nothing grabbed");
  if (!deform::valid(motion)) return make_error(ErrorCode::kInvalidArgument, "deform: the motion has non-finite values or a zero axis");
  if (!weighted_)
    if (Status s = set_weights({}); !s) return s;
  if (motion.kind == deform::MotionKind::kSlide && !surface_)
    return make_error(ErrorCode::kInvalidArgument, "deform: a slide needs a grab begun with DeformGrabRequest::slide");
  const std::size_t n = grab_.nodes().size();
  x_.resize(n), y_.resize(n), z_.resize(n);
  deform::displace(grab_, weights_, motion, surface_, x_, y_, z_);
  description_ = "deform " + std::string(deform::motion_name(motion.kind));

  // The preview: the moved nodes into the model-sized copy, then the incremental update.
  const std::span<const Vec3> start = grab_.positions();
  std::size_t moved = 0;
  double max_d2 = 0.0;
  for (std::size_t j = 0; j < movable_.size(); ++j) {
    const std::uint32_t k = movable_local_[j], i = movable_[j];
    px_[i] = x_[k], py_[i] = y_[k], pz_[i] = z_[k];
    const Vec3 d{x_[k] - start[k].x, y_[k] - start[k].y, z_[k] - start[k].z};
    if (!same_bits(x_[k], start[k].x) || !same_bits(y_[k], start[k].y) || !same_bits(z_[k], start[k].z)) ++moved;
    max_d2 = std::max(max_d2, norm2(d));
  }
  preview_.update(*model_, quality::NodePositions{px_, py_, pz_}, *topology_, movable_);

  report_.nodes_moved = moved;
  report_.max_displacement = std::sqrt(max_d2);
  report_.newly_failing = report_.newly_passing = report_.failing_after = 0;
  const std::span<const std::uint32_t> affected = grab_.affected_shells();
  const std::span<const quality::ElementStatus> status = preview_.status();
  for (std::size_t k = 0; k < affected.size(); ++k) {
    const bool was = base_status_[k] == quality::ElementStatus::kFailure;
    const bool is = status[affected[k]] == quality::ElementStatus::kFailure;
    report_.newly_failing += !was && is;
    report_.newly_passing += was && !is;
    report_.failing_after += is;
  }
  for (CriterionWorst& w : report_.worst) w.after = std::numeric_limits<double>::quiet_NaN();
  worst_values(*model_, preview_, affected, report_.worst, true);
  dragged_ = true;
  return ok_status();
}

Result<Edit> DeformSession::edit(const Document& doc) const {
  if (!grabbed() || !dragged_) return make_error(ErrorCode::kInvalidArgument, "deform: nothing dragged yet");
  if (Status s = check_current(doc, grab_); !s) return s.error();
  std::vector<NodeIndex> nodes;
  std::vector<double> x, y, z;
  nodes.reserve(movable_.size());
  x.reserve(movable_.size()), y.reserve(movable_.size()), z.reserve(movable_.size());
  for (std::size_t j = 0; j < movable_.size(); ++j) {
    const std::uint32_t k = movable_local_[j];
    nodes.push_back(NodeIndex(movable_[j]));
    x.push_back(x_[k]), y.push_back(y_[k]), z.push_back(z_[k]);
  }
  return move_nodes_edit(doc, nodes, x, y, z, description_);
}

}  // namespace mw::edit
