// The manipulator's logic: geometry on screen, hit tests, mouse to motion, and the
// grab / drag / release / cancel sequence over DeformSession. See deform_tool.h.
#include "editor/app/deform_tool.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "core/model/rigid.h"
#include "core/relax/relax.h"

namespace mw::editor {
namespace {

glm::dvec3 to_glm(const Vec3& v) { return {v.x, v.y, v.z}; }
Vec3 to_vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

double segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, double& t) {
  const glm::dvec2 ab = b - a;
  const double l2 = glm::dot(ab, ab);
  t = l2 > 0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

bool inside(std::span<const glm::dvec2> poly, glm::dvec2 p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const glm::dvec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

// Where the ray meets the plane through `o` with normal `n`; nullopt when nearly parallel.
std::optional<Vec3> hit_plane(const Ray& r, const Vec3& o, const Vec3& n) {
  const double d = dot(r.direction, n);
  if (std::abs(d) < 1e-3) return std::nullopt;
  const double t = dot(o - r.origin, n) / d;
  return r.origin + r.direction * t;
}

}  // namespace

void fit_to_screen(ManipulatorFrame& f, const Camera& camera, int h, double pixels) {
  // World length of one pixel at the origin's depth.
  const double depth = glm::dot(to_glm(f.origin) - camera.eye(), camera.forward);
  const double per_pixel = camera.perspective ? 2.0 * std::max(depth, camera.near_plane) * std::tan(camera.fov_y * 0.5) / h
                                              : camera.ortho_height / h;
  f.size = std::max(f.size, pixels * per_pixel);
}

ScreenManipulator project_manipulator(const ManipulatorFrame& f, const Camera& camera, int w, int h) {
  ScreenManipulator s;
  const glm::dvec3 o = to_glm(f.origin);
  // Behind the eye (perspective) the projection flips: not drawn.
  s.visible = !camera.perspective || glm::dot(o - camera.eye(), camera.forward) > camera.near_plane;
  s.origin = project_to_pixel(camera, o, w, h);
  s.tip = project_to_pixel(camera, to_glm(f.origin + f.normal * f.size), w, h);
  for (std::size_t k = 0; k < s.disk.size(); ++k) {
    const double a = 2 * std::numbers::pi * double(k) / double(s.disk.size());
    const Vec3 p = f.origin + (f.u * std::cos(a) + f.v * std::sin(a)) * (0.5 * f.size);
    s.disk[k] = project_to_pixel(camera, to_glm(p), w, h);
  }
  return s;
}

Handle hit_test(const ScreenManipulator& s, glm::dvec2 p, double tolerance) {
  if (!s.visible) return Handle::kNone;
  double t = 0;
  // The shaft's inner part lies over the disk: there the disk is meant.
  const double d = segment_distance(p, s.origin, s.tip, t);
  if (d <= tolerance && t >= 0.35) return Handle::kArrow;
  if (inside(s.disk, p)) return Handle::kDisk;
  if (d <= tolerance) return Handle::kArrow;
  return Handle::kNone;
}

Ray pixel_ray(const Camera& camera, glm::dvec2 p, int w, int h) {
  const glm::dmat4 inv = glm::inverse(camera.view_projection(double(w) / h));
  const double nx = p.x / w * 2 - 1, ny = p.y / h * 2 - 1;
  glm::dvec4 a = inv * glm::dvec4(nx, ny, 0.0, 1.0), b = inv * glm::dvec4(nx, ny, 1.0, 1.0);
  a /= a.w, b /= b.w;
  return {to_vec(glm::dvec3(a)), normalized(to_vec(glm::dvec3(b - a)))};
}

std::optional<double> arrow_distance(const ManipulatorFrame& f, const Camera& camera, int w, int h, glm::dvec2 from,
                                     glm::dvec2 to) {
  const ScreenManipulator s = project_manipulator(f, camera, w, h);
  const glm::dvec2 axis = s.tip - s.origin;
  const double l2 = glm::dot(axis, axis);
  if (l2 < 4.0) return std::nullopt;  // the arrow points at the viewer: a drag cannot say how far
  return glm::dot(to - from, axis) / l2 * f.size;
}

std::optional<Vec3> disk_vector(const ManipulatorFrame& f, const Camera& camera, int w, int h, glm::dvec2 from,
                                glm::dvec2 to) {
  const std::optional<Vec3> a = hit_plane(pixel_ray(camera, from, w, h), f.origin, f.normal);
  const std::optional<Vec3> b = hit_plane(pixel_ray(camera, to, w, h), f.origin, f.normal);
  if (!a || !b) return std::nullopt;
  const Vec3 v = *b - *a;
  return v - f.normal * dot(v, f.normal);  // in the plane exactly
}

void fit_ring_to_screen(RingFrame& f, const Camera& camera, int h, double pixels) {
  const double depth = glm::dot(to_glm(f.center) - camera.eye(), camera.forward);
  const double per_pixel = camera.perspective ? 2.0 * std::max(depth, camera.near_plane) * std::tan(camera.fov_y * 0.5) / h
                                              : camera.ortho_height / h;
  f.radius = std::max(f.radius, pixels * per_pixel);
}

ScreenRing project_ring(const RingFrame& f, const Camera& camera, int w, int h) {
  ScreenRing s;
  const glm::dvec3 c = to_glm(f.center);
  s.visible = !camera.perspective || glm::dot(c - camera.eye(), camera.forward) > camera.near_plane;
  s.center = project_to_pixel(camera, c, w, h);
  s.axis_a = project_to_pixel(camera, to_glm(f.center - f.axis * (2.2 * f.radius)), w, h);
  s.axis_b = project_to_pixel(camera, to_glm(f.center + f.axis * (2.2 * f.radius)), w, h);
  for (std::size_t k = 0; k < s.rim.size(); ++k) {
    const double a = 2 * std::numbers::pi * double(k) / double(s.rim.size());
    s.rim[k] = project_to_pixel(camera, to_glm(f.center + (f.u * std::cos(a) + f.v * std::sin(a)) * f.radius), w, h);
  }
  return s;
}

namespace {

// The rim point nearest pixel `p`: its angle (radians from u towards v) and its distance (pixels).
std::pair<double, double> nearest_rim_angle(const ScreenRing& s, glm::dvec2 p) {
  double best = std::numeric_limits<double>::infinity(), angle = 0;
  const std::size_t n = s.rim.size();
  for (std::size_t k = 0; k < n; ++k) {
    double t = 0;
    const double d = segment_distance(p, s.rim[k], s.rim[(k + 1) % n], t);
    if (d < best) best = d, angle = 2 * std::numbers::pi * (double(k) + t) / double(n);
  }
  return {angle, best};
}

double wrap_degrees(double a) {
  a = std::fmod(a, 360.0);
  if (a > 180.0) a -= 360.0;
  if (a <= -180.0) a += 360.0;
  return a;
}

}  // namespace

bool hit_ring(const ScreenRing& s, glm::dvec2 p, double tolerance) {
  return s.visible && nearest_rim_angle(s, p).second <= tolerance;
}

std::optional<double> arc_angle(const RingFrame& f, const Camera& camera, int w, int h, glm::dvec2 from, glm::dvec2 to) {
  const Ray ra = pixel_ray(camera, from, w, h), rb = pixel_ray(camera, to, w, h);
  // Seen within ~15 degrees of edge-on the plane's hits run off to infinity: the rim instead.
  if (std::abs(dot(ra.direction, f.axis)) > 0.25 && std::abs(dot(rb.direction, f.axis)) > 0.25) {
    const std::optional<Vec3> a = hit_plane(ra, f.center, f.axis), b = hit_plane(rb, f.center, f.axis);
    if (a && b) {
      const Vec3 pa = *a - f.center, pb = *b - f.center;
      // A pixel at the centre says no direction.
      if (norm(pa) < 1e-9 * f.radius || norm(pb) < 1e-9 * f.radius) return std::nullopt;
      return wrap_degrees(std::atan2(dot(cross(pa, pb), f.axis), dot(pa, pb)) * 180.0 / std::numbers::pi);
    }
  }
  const ScreenRing s = project_ring(f, camera, w, h);
  if (!s.visible) return std::nullopt;
  const double a = nearest_rim_angle(s, from).first, b = nearest_rim_angle(s, to).first;
  return wrap_degrees((b - a) * 180.0 / std::numbers::pi);
}

double unwrap_angle(double previous, double raw) {
  if (!std::isfinite(previous) || !std::isfinite(raw)) return raw;
  return raw + 360.0 * std::round((previous - raw) / 360.0);
}

Result<RotationAxis> resolve_axis(edit::Document& doc, const AxisSpec& spec) {
  const Model& m = doc.model();
  auto at = [&](NodeIndex n) { return Vec3{m.nodes.x[n.value], m.nodes.y[n.value], m.nodes.z[n.value]}; };
  if (!spec.first.valid() || spec.first.value >= m.nodes.size())
    return make_error(ErrorCode::kInvalidArgument, "rotation axis: pick the axis' first node");
  RotationAxis a;
  a.point = at(spec.first);
  Vec3 d{};
  switch (spec.direction) {
    case AxisDirection::kSecondNode:
      if (!spec.second.valid() || spec.second.value >= m.nodes.size())
        return make_error(ErrorCode::kInvalidArgument, "rotation axis: pick the axis' second node");
      d = at(spec.second) - a.point;
      if (!(norm(d) > 0))
        return make_error(ErrorCode::kInvalidArgument, "rotation axis: nodes " + std::to_string(m.nodes.label[spec.first.value]) +
                                                           " and " + std::to_string(m.nodes.label[spec.second.value]) +
                                                           " lie at one place");
      break;
    case AxisDirection::kNormal:
      d = node_normal(doc, spec.first);
      if (norm2(d) == 0)
        return make_error(ErrorCode::kInvalidArgument, "rotation axis: node " + std::to_string(m.nodes.label[spec.first.value]) +
                                                           " has no normal (on no shell, or only degenerate ones)");
      break;
    case AxisDirection::kX: d = {1, 0, 0}; break;
    case AxisDirection::kY: d = {0, 1, 0}; break;
    case AxisDirection::kZ: d = {0, 0, 1}; break;
    case AxisDirection::kTyped:
      d = spec.typed;
      if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z) || !(norm(d) > 0))
        return make_error(ErrorCode::kInvalidArgument, "rotation axis: the typed direction must be finite and non-zero");
      break;
  }
  a.direction = normalized(d);
  return a;
}

std::string describe_axis(const edit::Document& doc, const AxisSpec& spec) {
  const Model& m = doc.model();
  auto label = [&](NodeIndex n) {
    return n.valid() && n.value < m.nodes.size() ? std::to_string(m.nodes.label[n.value]) : std::string("?");
  };
  switch (spec.direction) {
    case AxisDirection::kSecondNode: return "through nodes " + label(spec.first) + " and " + label(spec.second);
    case AxisDirection::kNormal: return "through node " + label(spec.first) + " along its normal";
    case AxisDirection::kX: return "through node " + label(spec.first) + " along x";
    case AxisDirection::kY: return "through node " + label(spec.first) + " along y";
    case AxisDirection::kZ: return "through node " + label(spec.first) + " along z";
    case AxisDirection::kTyped: {
      char buf[96];
      std::snprintf(buf, sizeof buf, " along (%.4g, %.4g, %.4g)", spec.typed.x, spec.typed.y, spec.typed.z);
      return "through node " + label(spec.first) + buf;
    }
  }
  return {};
}

Vec3 node_normal(edit::Document& doc, NodeIndex node) {
  const Model& m = doc.model();
  const Topology& topo = doc.topology();
  if (node.value >= topo.node_shells.rows()) return {};
  Vec3 n{};
  auto at = [&](std::uint32_t i) { return Vec3{m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; };
  for (std::uint32_t e : topo.node_shells.row(node.value)) {
    const auto& c = m.shells.nodes[e];
    // Twice the area-weighted normal for quads and triangles (c[3] == c[2]) alike.
    n += cross(at(c[2]) - at(c[0]), at(c[3]) - at(c[1]));
  }
  return normalized(n);
}

std::vector<std::uint8_t> deform_region(const edit::Document& doc, NodeIndex node, const DeformPanel& panel) {
  std::vector<std::uint8_t> sel = doc.node_selection();
  if (std::any_of(sel.begin(), sel.end(), [](std::uint8_t b) { return b != 0; })) return sel;
  const Model& m = doc.model();
  double r = panel.region_radius;
  if (!(r > 0)) {
    const BoundingBox b = m.bounding_box();
    r = b.empty ? 0.0 : 0.1 * std::sqrt(std::pow(b.max[0] - b.min[0], 2) + std::pow(b.max[1] - b.min[1], 2) +
                                        std::pow(b.max[2] - b.min[2], 2));
  }
  if (node.value >= m.nodes.size()) return sel;
  const double cx = m.nodes.x[node.value], cy = m.nodes.y[node.value], cz = m.nodes.z[node.value];
  for (std::size_t i = 0; i < sel.size(); ++i) {
    const double dx = m.nodes.x[i] - cx, dy = m.nodes.y[i] - cy, dz = m.nodes.z[i] - cz;
    sel[i] = dx * dx + dy * dy + dz * dz <= r * r ? 1 : 0;
  }
  return sel;
}

Status DeformTool::lock(edit::Document& doc, NodeIndex node) {
  if (node.value >= doc.model().nodes.size())
    return make_error(ErrorCode::kInvalidArgument, "manipulator: node index " + std::to_string(node.value) + " outside the model");
  if (norm2(node_normal(doc, node)) == 0)
    return make_error(ErrorCode::kInvalidArgument, "manipulator: node " + std::to_string(doc.model().nodes.label[node.value]) +
                                                       " lies on no shell (or only degenerate ones)");
  cancel();
  locked_ = node;
  return ok_status();
}

std::optional<ManipulatorFrame> DeformTool::frame(edit::Document& doc) const {
  if (!locked_ || locked_->value >= doc.model().nodes.size()) return std::nullopt;
  const Model& m = doc.model();
  ManipulatorFrame f;
  const std::uint32_t i = locked_->value;
  f.origin = {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]};
  f.normal = node_normal(doc, *locked_);
  if (norm2(f.normal) == 0) return std::nullopt;
  const Vec3 seed = std::abs(f.normal.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  f.u = normalized(cross(f.normal, seed));
  f.v = cross(f.normal, f.u);
  // Sized to the mesh around the node: four times the mean distance to its shells' other nodes.
  const Topology& topo = doc.topology();
  double edge = 0;
  std::size_t k = 0;
  for (std::uint32_t e : topo.node_shells.row(i))
    for (std::uint32_t n : m.shells.nodes[e])
      if (n != i) edge += norm(Vec3{m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]} - f.origin), ++k;
  f.size = k > 0 ? 4.0 * edge / double(k) : 1.0;
  return f;
}

Status DeformTool::set_axis(edit::Document& doc, const AxisSpec& spec) {
  if (Result<RotationAxis> a = resolve_axis(doc, spec); !a) return a.error();
  cancel();
  axis_spec_ = spec;
  return ok_status();
}

std::optional<RingFrame> DeformTool::ring(edit::Document& doc) const {
  if (!axis_spec_) return std::nullopt;
  Result<RotationAxis> a = resolve_axis(doc, *axis_spec_);
  if (!a) return std::nullopt;
  RingFrame f;
  f.center = a->point;
  f.axis = a->direction;
  const Vec3 seed = std::abs(f.axis.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  f.u = normalized(cross(f.axis, seed));
  f.v = cross(f.axis, f.u);
  // Sized to the mesh like the manipulator: four mean distances to the first node's neighbours.
  const Model& m = doc.model();
  const Topology& topo = doc.topology();
  const std::uint32_t i = axis_spec_->first.value;
  double edge = 0;
  std::size_t k = 0;
  if (i < topo.node_shells.rows())
    for (std::uint32_t e : topo.node_shells.row(i))
      for (std::uint32_t n : m.shells.nodes[e])
        if (n != i) edge += norm(Vec3{m.nodes.x[n], m.nodes.y[n], m.nodes.z[n]} - f.center), ++k;
  f.radius = k > 0 ? 4.0 * edge / double(k) : 1.0;
  return f;
}

Status DeformTool::press(edit::Document& doc, Handle handle, const DeformPanel& panel, const quality::Criteria& criteria) {
  cancel();
  if (handle == Handle::kNone) return make_error(ErrorCode::kInvalidArgument, "manipulator: no handle pressed");
  edit::DeformGrabRequest request;
  if (handle == Handle::kArc) {
    if (!axis_spec_) return make_error(ErrorCode::kInvalidArgument, "rotation: define the axis first");
    Result<RotationAxis> axis = resolve_axis(doc, *axis_spec_);
    if (!axis) return axis.error();
    drag_axis_ = *axis;
    region_ = deform_region(doc, axis_spec_->first, panel);
    // No grab node: the origin of the weights is the selected row along the axis, as for the
    // script's rotate without "grab" (deform::axis_sources).
    deform::Motion rotation;
    rotation.kind = deform::MotionKind::kRotate;
    rotation.axis_point = drag_axis_.point;
    rotation.axis_direction = drag_axis_.direction;
    request.rotation = rotation;
  } else {
    if (!locked_) return make_error(ErrorCode::kInvalidArgument, "manipulator: pick a node first");
    region_ = deform_region(doc, *locked_, panel);
    request.grab = *locked_;
  }
  request.selection = region_;
  request.free_ends = panel.free_ends;
  request.slide = handle == Handle::kDisk;
  // Rigid parts keep their shape, as the script's deform does (DeformSession holds them).
  if (Status s = session_.grab(doc, request, criteria); !s) return s;
  std::optional<Vec3> direction;
  if (panel.one_directional) direction = panel.direction;
  if (Status s = session_.set_weights(panel.weights, direction); !s) return s;
  panel_ = panel;
  criteria_ = &criteria;
  handle_ = handle;
  dragged_ = false;
  const Model& m = doc.model();
  px_ = m.nodes.x, py_ = m.nodes.y, pz_ = m.nodes.z;
  preview_nodes_.clear();
  for (NodeIndex n : session_.grab().nodes()) preview_nodes_.push_back(n.value);
  return ok_status();
}

Status DeformTool::drag(const Vec3& amount) {
  if (!dragging()) return ok_status();
  deform::Motion motion;
  if (handle_ == Handle::kArrow) {
    motion.kind = deform::MotionKind::kNormal;
    motion.distance = amount.x;
  } else if (handle_ == Handle::kArc) {
    motion.kind = deform::MotionKind::kRotate;
    motion.axis_point = drag_axis_.point;
    motion.axis_direction = drag_axis_.direction;
    motion.angle_deg = amount.x;
  } else {
    motion.kind = deform::MotionKind::kSlide;
    motion.vector = amount;
  }
  if (Status s = session_.drag(motion); !s) return s;
  motion_ = motion;
  dragged_ = true;
  const std::span<const NodeIndex> nodes = session_.grab().nodes();
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const std::uint32_t i = nodes[k].value;
    px_[i] = session_.x()[k], py_[i] = session_.y()[k], pz_[i] = session_.z()[k];
  }
  return ok_status();
}

void DeformTool::cancel() {
  handle_ = Handle::kNone;
  dragged_ = false;
  preview_nodes_.clear();
}

Result<ReleaseReport> DeformTool::release(edit::Document& doc) {
  if (!dragging()) return make_error(ErrorCode::kInvalidArgument, "manipulator: no drag to release");
  if (!dragged_) {  // pressed and let go without a move
    cancel();
    return ReleaseReport{};
  }
  ReleaseReport r;
  r.deform = session_.report();
  const Handle handle = handle_;
  Result<edit::Edit> e = session_.edit(doc);
  cancel();
  if (!e) return e.error();
  if (e->empty()) return r;
  const std::vector<std::uint32_t> moved = edit::moved_nodes(*e);
  Result<edit::ApplyReport> applied = doc.apply_step(std::move(*e));
  if (!applied) return applied.error();
  r.message = applied->message;
  r.recipe.applied = true;
  r.recipe.region = region_;
  if (handle != Handle::kArc) r.recipe.grab = locked_;
  r.recipe.motion = motion_;
  r.recipe.panel = panel_;
  if (!panel_.relax_on_release || moved.empty()) return r;
  // The paper's interactive relaxation: hierarchical, seeded at the worst shell the move made,
  // over the moved nodes and a margin, on the deformed shape (LocalSurface::kCurrent).
  relax::RelaxParams params;
  params.method = relax::Method::kHierarchical;
  params.features = doc.feature_params();
  params.criteria = criteria_;
  std::size_t rigid_locked = 0;
  const std::vector<std::uint8_t> movable = nodes_outside_rigid(doc.model(), &rigid_locked);
  if (rigid_locked > 0) params.movable = movable;
  // Over the shells the move distorted (a rigid move relaxes nothing), no node further than
  // the move's largest displacement: smoothing what the drag changed, not reshaping the part.
  const edit::DeformedRegion deformed = edit::deformed_region_of_last_step(doc);
  if (deformed.nodes.empty()) return r;
  params.move_cap_length = edit::kDeformMoveFactor * deformed.max_displacement;
  Result<edit::Edit> relaxed = edit::relax_local_edit(doc, deformed.nodes, panel_.relax_margin, params);
  if (!relaxed) {
    // The deformation stays applied: the relaxation is a help, its failure no reason to lose the move.
    r.message += (r.message.empty() ? "" : "\n") + std::string("relaxation skipped: ") + relaxed.error().to_string();
    return r;
  }
  r.relaxed_nodes = edit::moved_nodes(*relaxed).size();
  if (relaxed->empty()) return r;
  Result<edit::ApplyReport> folded = edit::fold_into_last_step(doc, std::move(*relaxed));
  if (!folded) {
    r.message += (r.message.empty() ? "" : "\n") + std::string("relaxation not applied: ") + folded.error().to_string();
    r.relaxed_nodes = 0;
    return r;
  }
  r.relaxed = true;
  if (!folded->message.empty()) r.message += (r.message.empty() ? "" : "\n") + folded->message;
  return r;
}

Result<ReleaseReport> DeformTool::move_exactly(edit::Document& doc, Handle handle, const Vec3& amount,
                                               const DeformPanel& panel, const quality::Criteria& criteria) {
  if (Status s = press(doc, handle, panel, criteria); !s) return s.error();
  if (Status s = drag(amount); !s) {
    cancel();
    return s.error();
  }
  return release(doc);
}

}  // namespace mw::editor
