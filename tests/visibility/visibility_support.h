// Shared by tests/visibility and tests/engine/test_visibility_ids.cpp: the views a `render`
// picture takes and the tolerances of the visibility tests, each with its reason.
#pragma once

#include <cstdint>
#include <vector>

#include "core/camera/camera.h"
#include "core/model/model.h"
#include "core/select/visibility.h"

namespace mw::test {

// The query on the renderer's ID image (tests/engine/test_visibility_ids.cpp) against the
// brute-force rays, in one picture: at most this many nodes disagree, each one the image called
// visible. The renderer's image is not Embree's (kIdDifferShare below: rasterisation rules and
// the wireframe's depth bias), so a shell it shows that a pixel centre's ray would not hit can
// vouch for a node. On Embree's own image the query is exact (tests/visibility, real decks).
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
