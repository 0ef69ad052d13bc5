// Camera model: view, projection (Vulkan clip space: y down, depth 0..1), viewport maths and the
// interactive moves. In core, not the engine (issue #5): the screen-space selection tools and
// the renderer must agree on what a pixel means. Header-only (GLM).
// Axes follow the crash convention: x rearward along the vehicle, y to the right, z up.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "core/model/model.h"

namespace mw {

enum class ViewPreset { kIso, kFront, kTop, kSide };

inline std::optional<ViewPreset> parse_view_preset(std::string_view s) {
  if (s == "iso") return ViewPreset::kIso;
  if (s == "front") return ViewPreset::kFront;
  if (s == "top") return ViewPreset::kTop;
  if (s == "side") return ViewPreset::kSide;
  return std::nullopt;
}

struct Camera {
  glm::dvec3 target{0, 0, 0};    // point looked at (deck units)
  glm::dvec3 forward{1, 0, 0};   // unit viewing direction
  glm::dvec3 up{0, 0, 1};        // unit, orthogonal to forward
  double distance = 1;           // eye = target - forward * distance
  double fov_y = glm::radians(30.0);  // perspective vertical field of view (radians)
  double ortho_height = 1;       // orthographic: world height of the viewport
  bool perspective = true;
  double near_plane = 0.01, far_plane = 100;

  glm::dvec3 eye() const { return target - forward * distance; }
  glm::dmat4 view() const { return glm::lookAtRH(eye(), target, up); }
  // Vulkan projection: depth 0..1, y flipped so +y world-up is up on screen.
  glm::dmat4 projection(double aspect) const {
    glm::dmat4 p;
    if (perspective) {
      p = glm::perspectiveRH_ZO(fov_y, aspect, near_plane, far_plane);
    } else {
      const double h = ortho_height * 0.5, w = h * aspect;
      p = glm::orthoRH_ZO(-w, w, -h, h, near_plane, far_plane);
    }
    p[1][1] *= -1.0;
    return p;
  }
  glm::dmat4 view_projection(double aspect) const { return projection(aspect) * view(); }
};

// Direction looked along and up vector of a preset. front: looking along +x (from the front of
// the vehicle); side: along +y (from the left); top: along -z; iso: along (1, 1, -1).
inline void preset_axes(ViewPreset v, glm::dvec3& forward, glm::dvec3& up) {
  switch (v) {
    case ViewPreset::kFront: forward = {1, 0, 0}; up = {0, 0, 1}; break;
    case ViewPreset::kSide: forward = {0, 1, 0}; up = {0, 0, 1}; break;
    case ViewPreset::kTop: forward = {0, 0, -1}; up = {-1, 0, 0}; break;
    case ViewPreset::kIso: {
      forward = glm::normalize(glm::dvec3(1, 1, -1));
      up = glm::normalize(glm::dvec3(0, 0, 1) - forward * forward.z);
      break;
    }
  }
}

// Camera looking at the centre of `box` from preset `v` so the whole box fits a viewport of
// aspect `aspect` (width / height) with a 5 % margin: the box corners are measured in the view
// basis, so a long rail seen end-on fills the frame instead of its bounding sphere.
inline Camera fit_camera(const BoundingBox& box, ViewPreset v, double aspect, bool perspective) {
  Camera c;
  preset_axes(v, c.forward, c.up);
  c.perspective = perspective;
  glm::dvec3 lo(0), hi(1);
  if (!box.empty) {
    lo = {box.min[0], box.min[1], box.min[2]};
    hi = {box.max[0], box.max[1], box.max[2]};
  }
  c.target = 0.5 * (lo + hi);
  const glm::dvec3 right = glm::normalize(glm::cross(c.forward, c.up));
  double hw = 0, hh = 0, hd = 0;
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 q(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    const glm::dvec3 d = q - c.target;
    hw = std::max(hw, std::abs(glm::dot(d, right)));
    hh = std::max(hh, std::abs(glm::dot(d, c.up)));
    hd = std::max(hd, std::abs(glm::dot(d, c.forward)));
  }
  const double fit = std::max({hh, hw / aspect, 1e-6}) * 1.05;  // half height to show
  c.fov_y = glm::radians(30.0);
  // Perspective: the nearest face of the box (hd in front of the target) must fit.
  c.distance = perspective ? fit / std::tan(c.fov_y * 0.5) + hd : 2 * hd + fit;
  c.ortho_height = 2 * fit;
  c.near_plane = std::max(c.distance - hd * 1.1 - 1e-3 * fit, c.distance * 1e-3);
  c.far_plane = c.distance + hd * 1.1 + 1e-3 * fit;
  return c;
}

// A rectangle of the viewport in pixels (x right, y down; x1, y1 exclusive): where a picture's
// model goes when a legend takes the rest.
struct PixelRect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

// Up to `max_points` positions of the nodes that elements use (every k-th one, in node order),
// the points framing measures: the projected bounds of the nodes are tighter than those of the
// bounding box's corners, which in an oblique view leave empty margins.
inline std::vector<glm::dvec3> framing_points(const Model& m, std::size_t max_points = 20000) {
  std::vector<std::uint8_t> used(m.nodes.size(), 0);
  std::size_t n_used = 0;
  auto use = [&](std::uint32_t n) {
    if (n < used.size() && !used[n]) used[n] = 1, ++n_used;
  };
  for (const auto& e : m.shells.nodes)
    for (std::uint32_t n : e) use(n);
  for (std::uint32_t n : m.others.nodes) use(n);
  if (n_used == 0) std::fill(used.begin(), used.end(), std::uint8_t{1}), n_used = used.size();
  const std::size_t stride = std::max<std::size_t>(1, (n_used + max_points - 1) / std::max<std::size_t>(max_points, 1));
  std::vector<glm::dvec3> pts;
  pts.reserve(std::min(n_used, max_points) + 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (!used[i]) continue;
    const glm::dvec3 p(m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]);
    if ((k++ % stride) == 0 && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) pts.push_back(p);
  }
  return pts;
}

// Principal axes of a point set (the eigenvectors of its covariance, by cyclic Jacobi
// rotations), ordered by decreasing spread; `spread` gets the standard deviations along them.
inline std::array<glm::dvec3, 3> principal_axes(std::span<const glm::dvec3> pts, glm::dvec3& spread) {
  glm::dvec3 mean(0);
  for (const glm::dvec3& p : pts) mean += p;
  mean /= double(std::max<std::size_t>(pts.size(), 1));
  double a[3][3] = {};
  for (const glm::dvec3& p : pts) {
    const glm::dvec3 d = p - mean;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a[i][j] += d[i] * d[j];
  }
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off <= 1e-30 * (a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2]) + 1e-300) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0) continue;
        const double theta = 0.5 * std::atan2(2 * a[p][q], a[q][q] - a[p][p]);
        const double c = std::cos(theta), s = std::sin(theta);
        for (int k = 0; k < 3; ++k) {  // A <- A J (columns p, q)
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq, a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A (rows p, q)
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk, a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq, v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return a[i][i] > a[j][j]; });
  std::array<glm::dvec3, 3> axes;
  const double n = double(std::max<std::size_t>(pts.size(), 1));
  for (int k = 0; k < 3; ++k) {
    const int c = order[k];
    axes[std::size_t(k)] = glm::dvec3(v[0][c], v[1][c], v[2][c]);
    spread[k] = std::sqrt(std::max(a[c][c], 0.0) / n);
  }
  return axes;
}

// Extents of `pts` along `axes` (max - min of the projections).
inline glm::dvec3 extents_along(std::span<const glm::dvec3> pts, const std::array<glm::dvec3, 3>& axes) {
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::dvec3& p : pts) {
    const glm::dvec3 q(glm::dot(p, axes[0]), glm::dot(p, axes[1]), glm::dot(p, axes[2]));
    lo = glm::min(lo, q), hi = glm::max(hi, q);
  }
  return pts.empty() ? glm::dvec3(0) : hi - lo;
}

// A model is flat (plate-like) when its extent along its thinnest principal axis is under this
// share of the largest extent and under half the middle one: a wing or wing box (dummy_wing:
// 3823 x 2094 x 892), a floor or a door panel; not a car body, a seated dummy or a rail.
inline constexpr double kFlatExtentRatio = 0.25;

// The view a picture takes when none is asked for: the iso view, unless the model is flat
// (kFlatExtentRatio), which the iso view can see nearly edge-on: then it is seen from its
// normal, tilted by 25 degrees towards the iso direction so its plan reads and its relief still
// shows. Returns whether the model was found flat.
inline bool shape_view_axes(std::span<const glm::dvec3> pts, glm::dvec3& forward, glm::dvec3& up) {
  preset_axes(ViewPreset::kIso, forward, up);
  if (pts.size() < 3) return false;
  glm::dvec3 spread;
  const std::array<glm::dvec3, 3> axes = principal_axes(pts, spread);
  const glm::dvec3 ext = extents_along(pts, axes);
  if (!(ext[2] < kFlatExtentRatio * ext[0] && ext[2] < 0.5 * ext[1])) return false;
  const glm::dvec3 iso = forward;
  glm::dvec3 normal = axes[2];
  if (glm::dot(normal, iso) < 0) normal = -normal;  // look at the side the iso view looks at
  // Tilt: turn the normal towards the iso direction by 25 degrees (in their common plane).
  glm::dvec3 along = iso - normal * glm::dot(iso, normal);
  if (glm::length(along) < 1e-6) along = glm::abs(normal.z) < 0.9 ? glm::dvec3(0, 0, -1) : glm::dvec3(1, 0, 0);
  along = glm::normalize(along - normal * glm::dot(along, normal));
  const double tilt = glm::radians(25.0);
  forward = glm::normalize(std::cos(tilt) * normal + std::sin(tilt) * along);
  // Up: the world z axis as it shows on screen; for a model seen from nearly above or below,
  // the model's long axis across the screen instead (its plan then fills a landscape frame).
  glm::dvec3 u = glm::dvec3(0, 0, 1) - forward * forward.z;
  if (std::abs(forward.z) > 0.8) {
    const glm::dvec3 longest = axes[0] - forward * glm::dot(axes[0], forward);
    u = glm::cross(glm::normalize(longest), forward);  // the long axis runs left to right
    if (u.z < 0 || (std::abs(u.z) < 1e-9 && glm::dot(u, glm::dvec3(-1, 0, 0)) < 0)) u = -u;
  }
  up = glm::normalize(u);
  return true;
}

// Camera looking along `forward` (unit; `up` unit and orthogonal to it) whose picture of `pts`
// fills the rectangle `region` of a w x h viewport, leaving `margin` (a fraction of the region's
// size) on each side: the points are projected (not their bounding sphere or box corners), the
// view is scaled until their projected bounds just fit the region and shifted so they are
// centred in it. Perspective is solved by a few fixed-point rounds on the eye position.
inline Camera frame_points(std::span<const glm::dvec3> pts, glm::dvec3 forward, glm::dvec3 up, int w, int h,
                           PixelRect region, bool perspective, double margin = 0.03) {
  Camera c;
  c.forward = forward;
  c.up = up;
  c.perspective = perspective;
  c.fov_y = glm::radians(30.0);
  w = std::max(w, 1), h = std::max(h, 1);
  if (!(region.width() >= 1 && region.height() >= 1)) region = {0, 0, double(w), double(h)};
  const double avail_w = region.width() * (1 - 2 * margin), avail_h = region.height() * (1 - 2 * margin);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, up));
  glm::dvec3 lo(1e300), hi(-1e300);  // extent in the view basis (right, up, forward)
  for (const glm::dvec3& p : pts) {
    const glm::dvec3 q(glm::dot(p, right), glm::dot(p, up), glm::dot(p, forward));
    lo = glm::min(lo, q), hi = glm::max(hi, q);
  }
  if (pts.empty()) lo = glm::dvec3(-0.5), hi = glm::dvec3(0.5);
  const glm::dvec3 ext = glm::max(hi - lo, glm::dvec3(1e-9 * std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-9})));
  // Orthographic (and the perspective start): pixels per world unit that fit the region.
  double scale = std::min(avail_w / ext.x, avail_h / ext.y);
  auto basis = [&](double r, double u, double f) { return r * right + u * up + f * forward; };
  const double cu = 0.5 * (lo.x + hi.x), cv = 0.5 * (lo.y + hi.y), cd = 0.5 * (lo.z + hi.z);
  const double rx = 0.5 * (region.x0 + region.x1) - 0.5 * w, ry = 0.5 * (region.y0 + region.y1) - 0.5 * h;
  if (!perspective) {
    c.ortho_height = h / scale;
    // The image centre shows the target: shift it so the points' centre lands on the region's.
    c.distance = ext.z + c.ortho_height;
    c.target = basis(cu - rx / scale, cv + ry / scale, cd);
    c.near_plane = std::max(c.distance - 0.5 * ext.z - 0.01 * c.distance, 1e-6);
    c.far_plane = c.distance + 0.5 * ext.z + 0.01 * c.distance;
    return c;
  }
  const double focal = 0.5 * h / std::tan(0.5 * c.fov_y);  // pixels per unit of (lateral / depth)
  // Eye in the view basis: start at the distance where the extent fits, in front of the nearest point.
  double er = cu, eu = cv, ef = lo.z - focal / scale;
  for (int round = 0; round < 40; ++round) {
    double px0 = 1e300, px1 = -1e300, py0 = 1e300, py1 = -1e300;
    for (const glm::dvec3& p : pts) {
      const double d = glm::dot(p, forward) - ef;
      const double x = 0.5 * w + focal * (glm::dot(p, right) - er) / d, y = 0.5 * h - focal * (glm::dot(p, up) - eu) / d;
      px0 = std::min(px0, x), px1 = std::max(px1, x), py0 = std::min(py0, y), py1 = std::max(py1, y);
    }
    if (pts.empty()) break;
    const double grow = std::max((px1 - px0) / avail_w, (py1 - py0) / avail_h);  // > 1: too big
    const double depth = glm::dot(basis(cu, cv, cd), forward) - ef;              // centre depth
    // Too big: back off (the picture shrinks about in proportion to the centre's depth).
    const double new_depth = depth * grow;
    ef -= (new_depth - depth);
    // Shift sideways so the projected bounds' centre meets the region's centre.
    const double dx = 0.5 * (px0 + px1) - (0.5 * (region.x0 + region.x1));
    const double dy = 0.5 * (py0 + py1) - (0.5 * (region.y0 + region.y1));
    er += dx * new_depth / focal;
    eu -= dy * new_depth / focal;
    // Never let the eye reach the points.
    ef = std::min(ef, lo.z - 1e-3 * ext.x);
    if (std::abs(grow - 1) < 1e-4 && std::abs(dx) < 0.05 && std::abs(dy) < 0.05) break;
  }
  const glm::dvec3 eye = basis(er, eu, ef);
  c.distance = std::max(cd - ef, 1e-9);
  c.target = eye + forward * c.distance;
  const double near_d = lo.z - ef, far_d = hi.z - ef;
  c.near_plane = std::max(near_d * 0.98 - 1e-6 * far_d, far_d * 1e-5);
  c.far_plane = far_d * 1.02 + 1e-6;
  return c;
}

// The camera of a picture with no --view: shape_view_axes framed by frame_points; for a flat
// model, of its two turns about the view direction (the long axis across or up the screen), the
// one that draws it larger in `region` (a legend column leaves a region taller than wide).
inline Camera frame_default_view(std::span<const glm::dvec3> pts, int w, int h, PixelRect region, bool perspective) {
  glm::dvec3 forward, up;
  const bool flat = shape_view_axes(pts, forward, up);
  Camera best = frame_points(pts, forward, up, w, h, region, perspective);
  if (!flat) return best;
  glm::dvec3 turned = glm::cross(forward, up);  // the screen's right axis, as up
  if (turned.z < 0) turned = -turned;
  const Camera other = frame_points(pts, forward, turned, w, h, region, perspective);
  const bool larger = perspective ? other.distance < 0.98 * best.distance : other.ortho_height < 0.98 * best.ortho_height;
  return larger ? other : best;
}

// Pixel (x right, y down, pixel centres at +0.5) of a world point, for a viewport w x h.
inline glm::dvec2 project_to_pixel(const Camera& c, glm::dvec3 p, int w, int h) {
  const glm::dvec4 clip = c.view_projection(double(w) / h) * glm::dvec4(p, 1.0);
  const glm::dvec2 ndc(clip.x / clip.w, clip.y / clip.w);
  return {(ndc.x * 0.5 + 0.5) * w, (ndc.y * 0.5 + 0.5) * h};
}

// Interactive camera moves (the editor; the same maths for any window size).
// Orbit about the target: yaw about the world z axis (the crash "up"), pitch about the camera's
// right axis; radians.
inline void orbit(Camera& c, double yaw, double pitch) {
  const glm::dmat4 rz = glm::rotate(glm::dmat4(1.0), yaw, glm::dvec3(0, 0, 1));
  c.forward = glm::normalize(glm::dvec3(rz * glm::dvec4(c.forward, 0.0)));
  c.up = glm::normalize(glm::dvec3(rz * glm::dvec4(c.up, 0.0)));
  const glm::dvec3 right = glm::normalize(glm::cross(c.forward, c.up));
  const glm::dmat4 rx = glm::rotate(glm::dmat4(1.0), pitch, right);
  c.forward = glm::normalize(glm::dvec3(rx * glm::dvec4(c.forward, 0.0)));
  c.up = glm::normalize(glm::cross(right, c.forward));
}

// Moves target and eye so the scene follows the cursor by (dx, dy) pixels in a viewport of
// height h pixels.
inline void pan(Camera& c, double dx, double dy, int h) {
  const double world_per_px =
      (c.perspective ? 2.0 * c.distance * std::tan(c.fov_y * 0.5) : c.ortho_height) / std::max(h, 1);
  const glm::dvec3 right = glm::normalize(glm::cross(c.forward, c.up));
  c.target += (-dx * right + dy * c.up) * world_per_px;
}

// Zoom by `factor` (> 1: closer).
inline void zoom(Camera& c, double factor) {
  c.distance /= factor;
  c.ortho_height /= factor;
}

// Near and far planes that keep `box` inside the depth range after any move.
inline void fit_depth(Camera& c, const BoundingBox& box) {
  if (box.empty) return;
  const glm::dvec3 lo(box.min[0], box.min[1], box.min[2]), hi(box.max[0], box.max[1], box.max[2]);
  const double r = 0.5 * glm::length(hi - lo) + 1e-6;
  const double d = glm::dot(0.5 * (lo + hi) - c.eye(), c.forward);  // box centre depth
  c.far_plane = std::max(d + r * 1.05, 1e-3);
  c.near_plane = std::max(d - r * 1.05, c.far_plane * 1e-4);
}

}  // namespace mw
