// Camera model: view, projection (Vulkan clip space: y down, depth 0..1), viewport maths and the
// interactive moves. In core, not the engine (issue #5): the screen-space selection tools and
// the renderer must agree on what a pixel means. Header-only (GLM).
// Axes follow the crash convention: x rearward along the vehicle, y to the right, z up.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>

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
