// The manipulator's logic: geometry on screen, hit tests, mouse to motion, and the
// grab / drag / release / cancel sequence over DeformSession. See deform_tool.h.
#include "editor/app/deform_tool.h"

#include <algorithm>
#include <cmath>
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

Status DeformTool::press(edit::Document& doc, Handle handle, const DeformPanel& panel, const quality::Criteria& criteria) {
  cancel();
  if (!locked_) return make_error(ErrorCode::kInvalidArgument, "manipulator: pick a node first");
  if (handle == Handle::kNone) return make_error(ErrorCode::kInvalidArgument, "manipulator: no handle pressed");
  region_ = deform_region(doc, *locked_, panel);
  edit::DeformGrabRequest request;
  request.selection = region_;
  request.grab = *locked_;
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
  Result<edit::Edit> e = session_.edit(doc);
  cancel();
  if (!e) return e.error();
  if (e->empty()) return r;
  const std::vector<std::uint32_t> moved = edit::moved_nodes(*e);
  Result<edit::ApplyReport> applied = doc.apply_step(std::move(*e));
  if (!applied) return applied.error();
  r.message = applied->message;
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
