// Visible-only selection (issue 14): which nodes are not hidden behind the model from a camera.
//
// A VisibilityScene is an Embree 3 BVH over the model's live shells (one Embree quad per shell,
// second-order shells by their corners; a triangle is a quad repeating its third corner), built
// once per document and refitted after node moves. Its quads are split along the diagonal
// corner 0 - corner 2, as the renderer splits them (engine/renderer.cpp), so its ID image and
// the renderer's name the same shells. Float copies of the positions, shifted to the bounding
// box centre; the model's doubles stay the truth.
//
// A node n is visible from camera C in a w x h viewport when
//   - it lies in the view frustum: its projection (core/camera/camera.h, pixel units, y down)
//     is inside [0, w) x [0, h) and its view depth inside [near, far]; and
//   - the segment from n towards the eye (perspective) or along -forward (orthographic), from
//     n + offset to the near plane, crosses no shell except n's own (the shells that have n as
//     a corner). offset = kOffsetDiagonal * (bounding box diagonal) + kOffsetEdge * (mean
//     length of n's edges) skips coincident nodes of other parts (T-joints, contact); it is
//     in the model's length unit (1e-5 * diagonal: 0.04 mm on a 4 m car, 1e-2 of a 5 mm edge).
// visible_nodes_reference() decides every node by that occlusion ray (rtcOccluded1, own shells
// rejected by a filter function). visible_nodes() decides most nodes from an ID image
// (engine's OffscreenTarget::read_ids after an exact draw, or VisibilityScene::render_ids):
//   - hidden, exactly: one of the 2 x 2 pixels whose centres surround the projection shows a
//     shell s that is not n's own, and n's own ray crosses s (double precision, at least
//     kProofMargin * diagonal inside s and inside the segment, so Embree's float test finds
//     the same hit). Tried only where n's mean edge is at least a pixel footprint: on smaller
//     shells these proofs cost more than the rays they save (visibility.cpp, decide());
//   - visible: each of those 2 x 2 pixels shows one of n's own shells, and the guard below holds.
//   - visible, with a depth image (view depth per pixel, render_ids' `depth`; the renderer's
//     depth buffer could supply it): the depths z00, z10, z01, z11 at those 2 x 2 centres lie on
//     one plane (|z00 + z11 - z10 - z01| <= kDepthTwist * tol), the node's view depth is within
//     tol of their bilinear interpolation at its projection, and the guard below holds.
//     tol = kDepthFootprint * pixel size at the node's depth.
//     Measured on the real decks (30 decks, 8 views, 480 x 360): exact up to kDepthFootprint =
//     0.03 (no disagreement beyond the ID image's own); 0.05 added 28; a slope term (+0.05 of
//     the largest depth step between the centres) added 108: a fold of the same part in front
//     of the node. So no slope term, and 0.02.
//     A depth rule for hidden (all four centres nearer than the node by more than k * tol, one
//     part not the node's) was measured and left out: it is not a proof. Even at k * tol = 0.6
//     pixel footprints it called a visible node hidden (W1000BOstat.dat, side, perspective:
//     a gap in the occluding part narrower than a pixel).
//   - the guard of both visible rules: n's own shells all belong to one part, each of the 2 x 2
//     pixels shows a shell of that part, and each of their ring of 12 (inside the image) that
//     part or nothing (background does not hide; requiring a shell there too cost 3 % more
//     rays at 1e5 and found nothing more). Without it the rules said visible on 19 real-deck nodes (of 2.2 million tests) that
//     an occluder narrower than a pixel hides, all decided by the 2 x 2 rule (the depth rule is
//     tried after it and added none): a flange of the node's part seen edge-on along a pixel
//     boundary, the node on the border to another part (Bumper_Beam side ortho, 13 nodes); a
//     sheet exactly edge-on through a part-border node (Bulk_DFEM / aero2728 front ortho, 2 + 2);
//     a shell of another part smaller than a pixel between the centres, its part seen in the
//     ring (fe-rig_mesh2, sled: 1 + 1). With the guard 0 (test_visibility, every deck and view;
//     the guard on own parts alone left the last 2). Not a proof: a lone sub-pixel occluder of
//     another part that no pixel of the 4 x 4 shows, or a fold of a one-part sheet seen edge-on
//     in front of the node, would still pass (no point-sampled image can see it); the real decks hold none.
//   - anything else (mixed pixels, background, other parts, near the image border): the
//     reference's ray, the same rtcOccluded1 call on the same floats, so it gives the
//     reference's answer (16-wide packets did not, at ties: visibility.cpp, trace_pending).
//
// Cost (bench/visibility, 2 shared cores, CPU time of all threads): a ray of a visible node
// costs about 110 ns, of a hidden node 230 ns (bench_visibility_floor); the image decisions
// 35-110 ns a node (the projection and the 2 x 2 IDs alone 25-35). Where shells cover a few
// pixels the image decides ~85 % of the nodes (1e5 shells in 1280 x 800: 10 ms for all nodes,
// brute force 18 ms; the guard costs up to 1 ms of it). Where they are smaller than a pixel (1e6
// shells in the same view) it decides 2 % (27 % with the depth image) and the query costs
// about what the brute force does (~215 vs ~210 ms). bench_visibility_floor puts the floor of this design there at 27 ms
// wall at 2 threads even if every hidden node were proved without a ray (the visible nodes
// no image rule decides need their rays, and every node its image pass), so the 20 ms
// for 1e6 nodes in view is out of reach here; bench/README.md has the figures.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/camera/camera.h"
#include "core/model/model.h"
#include "core/topology/topology.h"

namespace mw::select {

inline constexpr double kOffsetDiagonal = 1e-5;  // ray start offset, share of the box diagonal
inline constexpr double kOffsetEdge = 1e-2;      // plus this share of the node's mean edge
inline constexpr double kProofMargin = 1e-6;     // hidden proofs: margin, share of the diagonal
// The depth-image decision (visible_nodes with a depth image), tol = kDepthFootprint * (size of
// a pixel at the node's view depth, model length unit): see "depth image" below.
inline constexpr double kDepthFootprint = 0.02;
inline constexpr double kDepthTwist = 1.0;  // the 2 x 2 depths on one plane within this * tol

// A viewport seen through a camera: pixels w x h, the camera's maths (camera.h).
struct View {
  Camera camera;
  std::uint32_t width = 1, height = 1;
};

class VisibilityScene {
 public:
  // Builds the BVH over the live (not kShellDeleted) shells of `model` at its current
  // positions. kInternal when Embree cannot start or allocate. Remembers the model's version
  // stamps. Memory: 36 bytes per live shell and 12 per node, besides Embree's BVH.
  static Result<VisibilityScene> build(const Model& model);

  VisibilityScene(VisibilityScene&&) noexcept;
  VisibilityScene& operator=(VisibilityScene&&) noexcept;
  ~VisibilityScene();

  // After a position-only change: copies the positions of `moved` (all nodes when empty) and
  // refits the BVH (RTC_BUILD_QUALITY_REFIT). kInvalidArgument when the model's topology
  // changed since build (call build again) or a moved index is out of range.
  Status refit(const Model& model, std::span<const NodeIndex> moved = {});
  // Refits when only positions changed since, rebuilds after a topology change, nothing when
  // the model's stamps are those the scene was made from.
  Status update(const Model& model);

  std::uint64_t topology_version() const;   // Model::versions().topology at build
  std::uint64_t positions_version() const;  // Model::versions().positions at the last build/refit
  std::size_t primitive_count() const;      // live shells
  ShellIndex shell_of_primitive(std::uint32_t prim) const;
  double diagonal() const;  // bounding box diagonal at build (model length unit)
  // The point Embree's float coordinates are relative to (model length unit): the bounding box
  // centre at build.
  glm::dvec3 centre() const;

  // The ID image of `view` by Embree primary rays through the pixel centres (row-major, y
  // down, width * height entries): shell index + 1 of the first shell hit between the near and
  // far planes, 0 = nothing; the renderer's convention (engine/pick.h). `out` is caller-sized.
  // TBB-parallel over 8 x 8 tiles, ray packets where Embree offers them. Thread-safe.
  void render_ids(const View& view, std::span<std::uint32_t> out) const;
  std::vector<std::uint32_t> render_ids(const View& view) const;
  // The same and the depth image: view depth dot(hit - eye, forward) of each pixel's hit
  // (model length unit; +inf where nothing is hit). `depth` caller-sized like `out` (or empty).
  void render_ids(const View& view, std::span<std::uint32_t> out, std::span<float> depth) const;

  struct Impl;  // Embree device, scene, per-primitive arrays (visibility.cpp)
  const Impl& impl() const { return *impl_; }

 private:
  explicit VisibilityScene(std::unique_ptr<Impl> s);
  std::unique_ptr<Impl> impl_;
};

// How visible_nodes decided (for benches and tests).
struct VisibilityStats {
  std::size_t candidates = 0;
  std::size_t outside = 0;         // outside the frustum
  std::size_t image_visible = 0;   // decided visible by the ID image
  std::size_t image_hidden = 0;    // decided hidden by a proof on a shell of the ID image
  std::size_t depth_visible = 0;   // decided visible by the depth image (with one)
  std::size_t rays = 0;            // left to an occlusion ray
  std::size_t visible = 0;         // in the result
};

// Visible candidates: `candidates` has one byte per model node (non-zero = test it); the result
// likewise, 1 = visible. `ids` is the ID image of `view` (width * height entries, shell index
// + 1, 0 = nothing: an exact one, not a level of detail). Preconditions (asserted): `scene` is
// up to date with `model` (same stamps) and `topo` is built from its current topology. Handled
// without an assertion: an ID naming no live shell is background, an image of the wrong size
// is not read (every node then takes its ray), a shorter `candidates` leaves the nodes past it
// out. TBB-parallel; thread-safe.
std::vector<std::uint8_t> visible_nodes(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                        const View& view, std::span<const std::uint32_t> ids,
                                        std::span<const std::uint8_t> candidates, VisibilityStats* stats = nullptr);
// The same for a list of candidates (any order, repeats allowed): the visible ones, sorted,
// each once.
std::vector<NodeIndex> visible_nodes(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                     const View& view, std::span<const std::uint32_t> ids,
                                     std::span<const NodeIndex> candidates, VisibilityStats* stats = nullptr);

// With a depth image of the same view (render_ids' `depth`; the size of `ids`, else not read)
// besides the ID image: nodes the ID image leaves undecided are tried on the depth image first.
std::vector<std::uint8_t> visible_nodes(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                        const View& view, std::span<const std::uint32_t> ids,
                                        std::span<const float> depth, std::span<const std::uint8_t> candidates,
                                        VisibilityStats* stats = nullptr);
std::vector<NodeIndex> visible_nodes(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                     const View& view, std::span<const std::uint32_t> ids,
                                     std::span<const float> depth, std::span<const NodeIndex> candidates,
                                     VisibilityStats* stats = nullptr);

// The segment the reference's ray tests for one node (visibility.h, top), as Embree sees it:
// origin and direction in the scene's float coordinates (relative to centre()), unit
// direction, tfar its length (<= 0: nothing to test, the node is visible); px, py its
// projection (pixels, y down). For benches and tests that trace the same rays another way.
struct OcclusionSegment {
  std::uint32_t node = 0;
  float px = 0, py = 0;
  float org[3] = {}, dir[3] = {}, tfar = 0;
};
// The segments of the candidates inside the view frustum, in node order.
std::vector<OcclusionSegment> occlusion_segments(const VisibilityScene& scene, const Model& model, const Topology& topo,
                                                 const View& view, std::span<const std::uint8_t> candidates);

// The brute-force twin: the frustum test and an occlusion ray for every candidate, no ID image.
std::vector<std::uint8_t> visible_nodes_reference(const VisibilityScene& scene, const Model& model,
                                                  const Topology& topo, const View& view,
                                                  std::span<const std::uint8_t> candidates);

}  // namespace mw::select
