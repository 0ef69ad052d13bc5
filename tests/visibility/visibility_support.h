// Shared by tests/visibility and tests/engine/test_visibility_ids.cpp: the views a `render`
// picture takes and the tolerances of the visibility tests, each with its reason.
#pragma once

#include <cstdint>
#include <vector>

#include "core/camera/camera.h"
#include "core/model/model.h"
#include "core/select/visibility.h"

namespace mw::test {

// Real decks, all views: nodes where the fast path and the brute-force rays disagree. The one
// class (visibility.h): the image says visible, and an occluder narrower than a pixel covers
// the node between the pixel centres: in practice a sheet seen almost exactly edge-on (the
// orthographic side view of Bumper_Beam_AP_meshed: 13 nodes behind one flange row, part 3).
// Measured at 480 x 360: 18 of 2.2 million node tests (30 decks, 4 views, perspective and
// orthographic). Bounds: this share of all the tests, and kMaxDisagreeAbs in one deck and view.
inline constexpr double kMaxDisagreeShare = 2e-5;
inline constexpr std::size_t kMaxDisagreeAbs = 16;
// Refit against a fresh build: the BVHs differ, so a ray exactly through an edge shared by two
// shells may name the other one (a tie in depth); at most this share of pixels.
inline constexpr double kRefitIdTieShare = 1e-3;
// Renderer ID image against Embree's (tests/engine/test_visibility_ids.cpp, 320 x 240, lavapipe):
// rasterisation (top-left rule, snapped float vertices) and ray tests disagree on pixel centres
// by a shell edge: the two shells share a corner, or each image shows the other's shell within
// kIdEdgePixels. The rest are slivers: shells seen nearly edge-on (a rail's web from the top,
// 0.45 pixel wide), which the renderer's slope-scaled depth bias (the fill is pushed back for
// the wireframe) puts behind a surface a millimetre further. Measured: at most 1.8 % of the
// drawn pixels differ, 1.5 % not at an edge (the generated sample from the top).
// Bounds: kIdDifferShare of the drawn pixels differ, kIdSliverShare not at an edge.
inline constexpr double kIdDifferShare = 0.025;
inline constexpr double kIdSliverShare = 0.02;
inline constexpr int kIdEdgePixels = 1;

// The camera of `meshwright render --view V --no-legend` for a w x h picture (the legend only
// narrows the region the model is framed in).
inline select::View render_view(const Model& m, ViewPreset v, std::uint32_t w, std::uint32_t h, bool perspective) {
  glm::dvec3 forward, up;
  preset_axes(v, forward, up);
  const std::vector<glm::dvec3> pts = framing_points(m);
  const Camera cam = frame_points(pts, forward, up, int(w), int(h), PixelRect{0, 0, double(w), double(h)}, perspective);
  return {cam, w, h};
}

}  // namespace mw::test
