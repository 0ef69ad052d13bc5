// Deformation as an operation on the document (issue #15; paper, section 3.2): the editor's
// drag and the script's `deform` step share this path.
//
//   grab     DeformSession::begin      region, held border, geodesic distances (once per grab)
//   params   set_weights               weights from the distances (basis, plateau, damping, 1D)
//   drag     drag(motion)              new positions of the region and the quality of the shells
//                                      they touch, evaluated incrementally on a copy of the
//                                      document's evaluator (the preview: nothing is applied)
//   release  edit()                    the MoveNodes edit of the last drag; the caller applies it
//                                      (Document::apply_step), so it is one undo step, journaled
//
// deform_edit() is the same as one pure function of (document, prepared grab, parameters, drag).
// Locked nodes and unselected nodes never move; nodes of rigid parts (core/model/rigid.h) are
// held unless `unlock` names them. Units: the deck's length unit; angles in degrees.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/base/vec3.h"
#include "core/deform/grab.h"
#include "core/deform/motion.h"
#include "core/deform/weights.h"
#include "core/edit/document.h"
#include "core/edit/edit.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"

namespace mw::edit {

// What the user grabbed.
struct DeformGrabRequest {
  // One byte per node, non-zero = selected; empty = the document's node selection.
  std::span<const std::uint8_t> selection = {};
  // One byte per node: nodes of rigid parts that may move anyway; empty = none.
  std::span<const std::uint8_t> unlock = {};
  // The grabbed node (translate, normal, slide). For a rotation it may stay invalid: the
  // selected row along the axis is the origin (deform::axis_sources).
  NodeIndex grab = {};
  // Rotation axis (only used for the origin when `grab` is invalid).
  std::optional<deform::Motion> rotation = {};
  bool free_ends = true;
  // The drags will slide on the surface: the document's original surface is fitted (once per
  // document) and kept for them. Without it a slide drag is kInvalidArgument.
  bool slide = false;
};

// Per criterion, the worst value among the affected shells before the grab and after the drag
// (metric units: degrees, deck length unit, ...); `applies` when the criterion is enabled for
// one of them.
struct CriterionWorst {
  bool applies = false;
  double before = std::numeric_limits<double>::quiet_NaN();
  double after = std::numeric_limits<double>::quiet_NaN();
};

// The deformation report (script --report, the editor's status line).
struct DeformReport {
  std::size_t region_nodes = 0, held_nodes = 0;  // of the grab
  std::size_t nodes_moved = 0;                   // nodes whose position changed (bitwise)
  double max_displacement = 0.0;                 // deck length unit
  std::size_t affected_shells = 0;               // shells using a node that may move
  std::size_t newly_failing = 0, newly_passing = 0;  // affected shells whose failure status changed
  std::size_t failing_after = 0;                 // affected shells failing after the drag
  bool free_end = false;                         // the free-end rule applied
  std::array<CriterionWorst, quality::kCriterionCount> worst{};
};

class DeformSession {
 public:
  // Prepares a grab on the document's current state (builds topology if needed). Errors name
  // what is wrong ("deform: grab node 1234 lies on the held border ..."): no selection, a
  // grab node outside the selected shells, locked or rigid, every selected node held.
  // `criteria` judges the preview (a full evaluation of the model at begin, then incremental).
  static Result<DeformSession> begin(Document& doc, const DeformGrabRequest& request, const quality::Criteria& criteria);
  // The same on this session, reusing the memory of its earlier grab (the preview's evaluator
  // and position copies: at 1e6 shells their first touch costs more than the evaluation). The
  // editor keeps one session and grabs again on each press. On an error the session holds no
  // grab (drag() and edit() fail until the next successful grab).
  Status grab(Document& doc, const DeformGrabRequest& request, const quality::Criteria& criteria);
  DeformSession() = default;
  bool grabbed() const { return model_ != nullptr; }

  // The weights for `params`; `one_direction` (non-zero, deck space) selects the
  // one-directional variant. kInvalidArgument for invalid parameters. O(region nodes).
  Status set_weights(const deform::WeightParams& params, std::optional<Vec3> one_direction = {});
  std::span<const double> weights() const { return weights_; }

  // One drag step: the region's new positions for `motion` (from the grab's positions, not
  // accumulated) and the preview quality. kInvalidArgument for an invalid motion.
  Status drag(const deform::Motion& motion);
  // After drag(): positions parallel to grab().nodes() (deck unit), the report, and the
  // preview evaluator (the whole model's quality at the dragged positions: the glyphs). Its
  // values are the document's after release within the float metrics' tolerance (metrics.h):
  // a shell exactly at a threshold may differ in status.
  std::span<const double> x() const { return x_; }
  std::span<const double> y() const { return y_; }
  std::span<const double> z() const { return z_; }
  const DeformReport& report() const { return report_; }
  const quality::QualityEvaluator& preview_quality() const { return preview_; }

  // The edit of the last drag: MoveNodes of the nodes that moved, old = the document's current
  // positions. kInvalidArgument when the document's positions or topology changed since begin
  // (grab again), or before the first drag.
  Result<Edit> edit(const Document& doc) const;

  const deform::PreparedGrab& grab() const { return grab_; }
  std::size_t rigid_held() const { return rigid_held_; }    // selected nodes of rigid parts held
  std::size_t locked_held() const { return locked_held_; }  // selected locked nodes

 private:
  deform::PreparedGrab grab_;
  const Model* model_ = nullptr;
  const Topology* topology_ = nullptr;
  const relax::OriginalSurface* surface_ = nullptr;
  std::vector<double> weights_, x_, y_, z_;
  std::vector<double> px_, py_, pz_;            // the whole model's positions as previewed
  std::vector<std::uint32_t> movable_;          // model indices of the region nodes that may move
  std::vector<std::uint32_t> movable_local_;    // their positions in grab().nodes()
  quality::QualityEvaluator preview_;
  std::vector<quality::ElementStatus> base_status_;  // per affected shell: status before the grab
  DeformReport report_;
  std::string description_;
  bool dragged_ = false, weighted_ = false;
  std::size_t rigid_held_ = 0, locked_held_ = 0;
};

// The pure form: the edit that `motion` with `params` makes on `grab` (prepared on the
// document's current positions). `surface`: the document's original surface for kSlide (null
// otherwise). Same checks as DeformSession.
Result<Edit> deform_edit(const Document& doc, const deform::PreparedGrab& grab, const deform::WeightParams& params,
                         std::optional<Vec3> one_direction, const deform::Motion& motion,
                         const relax::OriginalSurface* surface);

// The weights of `grab` for `params` (one per region node), the one-directional variant when
// `one_direction` is given (non-zero). kInvalidArgument for invalid parameters.
Result<std::vector<double>> deform_weights(const deform::PreparedGrab& grab, const deform::WeightParams& params,
                                           std::optional<Vec3> one_direction = {});

}  // namespace mw::edit
