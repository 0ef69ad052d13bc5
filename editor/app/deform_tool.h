// The editor's manipulator (paper, section 3.2 and Fig. 3; issue #16) without a window or
// ImGui, so tests drive it headless: it locks to a picked node, draws an arrow along the local
// normal and a disk in the tangent plane, and turns mouse drags on them into DeformSession
// drags (arrow: MotionKind::kNormal, disk: kSlide) with the deformation panel's weights. The
// rotation (paper, Fig. 4(b)) is a third handle: an axis (through two picked nodes, or a node
// and a direction), a ring drawn around it, and an arc dragged on the ring turning the region
// by the angle (kRotate; the grab's origin is the selected row along the axis, as the script's
// rotate without "grab"; free ends as the panel says).
//
//   lock(node)      the manipulator sits on the node (its normal from the shells around it)
//   press(handle)   DeformSession::grab of the selection (the document's node selection, or
//                   when none, the nodes within `region_radius` of the node) and its weights
//   drag(amount)    the preview: new positions and incremental quality; nothing applied
//   release()       the edit applied through the document as one undo step, and with
//                   relax_on_release the local relaxation folded into that step
//   cancel()        Esc: the drag dropped, the document untouched
//   set_axis(spec)  the rotation axis; press(kArc) / drag({degrees, 0, 0}) / release as above
//
// Where the pieces live: the deformation panel (editor_panel.cpp) edits DeformPanel and asks
// for exact moves; the input code (editor_panel.cpp, handle_input) turns mouse events into
// press / drag / release through the screen helpers below; the frame loop (editor_main.cpp)
// shows the preview (Renderer::show_positions, the preview's glyphs). Units: the deck's length
// unit. Single-threaded (the UI thread); the session's kernels may run in parallel inside.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/base/vec3.h"
#include "core/camera/camera.h"
#include "core/deform/motion.h"
#include "core/deform/weights.h"
#include "core/edit/deform_operation.h"
#include "core/edit/document.h"
#include "core/edit/relax_local.h"
#include "core/quality/criteria.h"

namespace mw::editor {

// The deformation panel's settings (paper, Fig. 4).
struct DeformPanel {
  deform::WeightParams weights;         // basis, plateau, Gaussian sigma, border damping width
  bool one_directional = false;         // weights constant across `direction` (Fig. 4(c))
  Vec3 direction{1, 0, 0};              // deck space, non-zero
  bool free_ends = true;                // the selection's free border follows the grab
  bool relax_on_release = true;         // relax_local_edit folded into the drag's step
  int relax_margin = 2;                 // element rings around the moved nodes relaxed too
  // With no node selected: the nodes within this distance of the locked node are the region
  // (deck unit; <= 0: a tenth of the model's bounding-box diagonal).
  double region_radius = 0;
};

enum class Handle : std::uint8_t { kNone, kArrow, kDisk, kArc };

// The rotation axis: through `first`, towards `second` or along a direction (the normal at
// `first`, a deck axis, or `typed`).
enum class AxisDirection : std::uint8_t { kSecondNode, kNormal, kX, kY, kZ, kTyped };
struct AxisSpec {
  NodeIndex first;
  NodeIndex second;  // kSecondNode
  AxisDirection direction = AxisDirection::kNormal;
  Vec3 typed{0, 0, 1};  // kTyped, deck space, non-zero
};
// The axis at the document's current positions: `point` (deck unit) and `direction` (unit).
struct RotationAxis {
  Vec3 point, direction;
};
// kInvalidArgument naming the problem: a node outside the model, the two nodes at one place,
// a node on no shell (for its normal), a zero or non-finite typed direction.
Result<RotationAxis> resolve_axis(edit::Document& doc, const AxisSpec& spec);
// "through nodes 12 and 40", "through node 12 along its normal", "... along x", ... (labels).
std::string describe_axis(const edit::Document& doc, const AxisSpec& spec);

// The ring around the axis (deck unit): centred on the axis point, in the plane normal to
// `axis` spanned by `u` and `v` (u x v = axis), of `radius`.
struct RingFrame {
  Vec3 center, axis, u, v;
  double radius = 1;
};
// The ring as drawn, in pixels of a w x h viewport: its rim (rim[k] at the angle 360 k / N
// degrees from u towards v) and the axis drawn through the centre, `axis_a` to `axis_b` (2.2 radii each way).
struct ScreenRing {
  std::array<glm::dvec2, 64> rim{};
  glm::dvec2 center{}, axis_a{}, axis_b{};
  bool visible = false;
};
// Grows the ring so that its radius is at least `pixels` on screen (as fit_to_screen).
void fit_ring_to_screen(RingFrame& f, const Camera& camera, int h, double pixels = 70.0);
ScreenRing project_ring(const RingFrame& f, const Camera& camera, int w, int h);
// Whether pixel `p` lies within `tolerance` pixels of the rim.
bool hit_ring(const ScreenRing& s, glm::dvec2 p, double tolerance = 7.0);
// The angle (degrees, right-handed about f.axis, in (-180, 180]) of the arc the mouse
// described from `from` to `to` (pixels): between the two rays' hits on the ring's plane, or,
// with the plane seen nearly edge-on, between the rim points nearest the two pixels. nullopt
// when neither can say (a pixel on the centre).
std::optional<double> arc_angle(const RingFrame& f, const Camera& camera, int w, int h, glm::dvec2 from, glm::dvec2 to);
// `raw` (in (-180, 180]) plus the multiple of 360 nearest `previous`: a drag turning on past
// half a turn keeps counting instead of jumping to the other sign.
double unwrap_angle(double previous, double raw);

// The rotation part of the deformation panel (plain data; editor_deform.cpp draws it).
struct RotatePanel {
  bool active = false;                                  // the ring replaces the arrow and disk
  AxisDirection direction = AxisDirection::kSecondNode;
  float typed[3] = {0, 0, 1};                           // kTyped
  int picking = 0;          // the next click picks the axis' first node (1) or second node (2)
  NodeIndex first;          // picked, waiting for the second
  float exact_angle = 10;   // numeric entry, degrees
  double drag_angle = 0;    // the arc drag's angle so far (degrees, unwrapped)
};

// The manipulator in the world (deck unit): at `origin`, the arrow along `normal` of length
// `size`, the disk of radius `size` / 2 spanned by `u` and `v`.
struct ManipulatorFrame {
  Vec3 origin, normal, u, v;
  double size = 1;
};

// The manipulator as drawn, in pixels of a w x h viewport (x right, y down).
struct ScreenManipulator {
  glm::dvec2 origin{}, tip{};
  std::array<glm::dvec2, 32> disk{};  // the disk's rim
  bool visible = false;               // in front of the camera
};
// Grows the frame so that its arrow is at least `pixels` long on screen (a viewport `h` pixels
// high): the widget stays grabbable however far the camera is; the mesh-based size otherwise.
void fit_to_screen(ManipulatorFrame& f, const Camera& camera, int h, double pixels = 80.0);
ScreenManipulator project_manipulator(const ManipulatorFrame& f, const Camera& camera, int w, int h);
// The handle under pixel `p`: the arrow within `tolerance` pixels of its shaft (beyond the
// disk's centre region), else the disk when inside its rim; kNone otherwise.
Handle hit_test(const ScreenManipulator& s, glm::dvec2 p, double tolerance = 7.0);

// The world ray through pixel p (from the eye, or for orthographic views from the near plane).
struct Ray {
  Vec3 origin, direction;  // direction unit
};
Ray pixel_ray(const Camera& camera, glm::dvec2 p, int w, int h);

// The drag amount for a mouse moved from `from` to `to` (pixels): along the arrow, the distance
// along the normal (deck unit) that keeps the arrow's tip under the mouse's move projected on
// it; on the disk, the vector between the two rays' hits on the tangent plane. nullopt when the
// view is edge-on to the plane or along the arrow.
std::optional<double> arrow_distance(const ManipulatorFrame& f, const Camera& camera, int w, int h, glm::dvec2 from,
                                     glm::dvec2 to);
std::optional<Vec3> disk_vector(const ManipulatorFrame& f, const Camera& camera, int w, int h, glm::dvec2 from,
                                glm::dvec2 to);

// What a release applied, for the session's script (editor/app/session_script.h).
struct DeformRecipe {
  bool applied = false;              // a step was made (the relaxation folded into it when `relaxed`)
  std::vector<std::uint8_t> region;  // the press's region, one byte per node
  std::optional<NodeIndex> grab;     // arrow, disk: the locked node; ring: none (the axis row)
  deform::Motion motion;
  DeformPanel panel;
};

// What release() did, for the status line and tests.
struct ReleaseReport {
  DeformRecipe recipe;
  edit::DeformReport deform;    // the preview's report of the applied drag
  std::size_t relaxed_nodes = 0;  // nodes the folded relaxation moved (0 when off or none)
  bool relaxed = false;
  std::string message;          // relaxation skipped and why, document notes
};

class DeformTool {
 public:
  // The manipulator sits on `node` (current positions): kInvalidArgument for a node outside
  // the model or on no shell.
  Status lock(edit::Document& doc, NodeIndex node);
  void unlock() { locked_.reset(), cancel(); }
  std::optional<NodeIndex> locked() const { return locked_; }
  // The frame at the locked node's current position (the document may have moved it since).
  std::optional<ManipulatorFrame> frame(edit::Document& doc) const;

  // The rotation axis (errors of resolve_axis; nothing changes on an error). Kept until
  // clear_axis; resolved again at each press (the document may have moved its nodes).
  Status set_axis(edit::Document& doc, const AxisSpec& spec);
  void clear_axis() { axis_spec_.reset(), cancel(); }
  const std::optional<AxisSpec>& axis_spec() const { return axis_spec_; }
  // The ring at the axis' current position, sized to the mesh around its first node.
  std::optional<RingFrame> ring(edit::Document& doc) const;
  // The axis the current rotation drag turns about (valid while dragging the arc).
  const RotationAxis& drag_axis() const { return drag_axis_; }

  // Grabs for a drag of `handle` (arrow, disk, or arc: the rotation about the axis, the region
  // taken around the axis' first node) with `panel`'s settings. Errors of DeformSession::grab
  // and set_weights (no region, the node held, bad weights, no axis); nothing starts.
  Status press(edit::Document& doc, Handle handle, const DeformPanel& panel, const quality::Criteria& criteria);
  // The preview for `amount`: along the arrow amount.x (deck unit along the normal), on the
  // disk the vector itself, on the arc the angle amount.x (degrees). Ignored unless dragging.
  Status drag(const Vec3& amount);
  // Applies the last drag as one step (an empty move applies nothing), then the relaxation.
  Result<ReleaseReport> release(edit::Document& doc);
  // Drops the drag; the document was never changed.
  void cancel();
  // Numeric entry: press + drag(amount) + release in one.
  Result<ReleaseReport> move_exactly(edit::Document& doc, Handle handle, const Vec3& amount, const DeformPanel& panel,
                                     const quality::Criteria& criteria);

  bool dragging() const { return handle_ != Handle::kNone; }
  Handle handle() const { return handle_; }
  bool has_preview() const { return dragging() && dragged_; }
  const edit::DeformSession& session() const { return session_; }
  // The motion of the last drag (the one release applies).
  const deform::Motion& motion() const { return motion_; }
  // Whole-model positions as previewed (deck unit), and the nodes where they may differ from
  // the model: what Renderer::show_positions draws during the drag.
  const std::vector<double>& preview_x() const { return px_; }
  const std::vector<double>& preview_y() const { return py_; }
  const std::vector<double>& preview_z() const { return pz_; }
  const std::vector<std::uint32_t>& preview_nodes() const { return preview_nodes_; }
  // The region of the current press: one byte per node.
  const std::vector<std::uint8_t>& region() const { return region_; }

 private:
  std::optional<NodeIndex> locked_;
  std::optional<AxisSpec> axis_spec_;
  RotationAxis drag_axis_;
  edit::DeformSession session_;
  Handle handle_ = Handle::kNone;
  bool dragged_ = false;
  DeformPanel panel_;
  const quality::Criteria* criteria_ = nullptr;  // of the press (the document's Shown owns it)
  deform::Motion motion_;
  std::vector<std::uint8_t> region_;
  std::vector<double> px_, py_, pz_;
  std::vector<std::uint32_t> preview_nodes_;
};

// The region a press grabs: the document's node selection, or with none the nodes within the
// panel's radius of `node` (see DeformPanel::region_radius).
std::vector<std::uint8_t> deform_region(const edit::Document& doc, NodeIndex node, const DeformPanel& panel);
// The unit normal at `node`: the area-weighted normal of its shells (zero when degenerate).
Vec3 node_normal(edit::Document& doc, NodeIndex node);

}  // namespace mw::editor
