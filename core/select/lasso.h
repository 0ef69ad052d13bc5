// Lasso selection (issue #14): a closed screen-space polygon plus a camera and a viewport select
// the nodes whose projection falls inside.
//
// Coordinates: pixels of a `width` x `height` viewport, x right, y down, pixel centres at +0.5,
// exactly as project_to_pixel (core/camera/camera.h). The polygon is closed automatically from
// its last point to its first.
//
// Fill rule: NON-ZERO winding. A point is inside when the polygon winds around it a non-zero
// number of times, so a scribble that circles a region twice, or a figure eight drawn either
// way round, takes everything it encloses (even-odd would drop the doubly wound parts).
//
// Boundary rule (the half-open rule of rasterisers): an edge crosses the horizontal line through
// a point when exactly one of its ends has y <= the point's y, and it counts when it crosses
// strictly to the right of the point. So a point exactly on a left edge is inside, on a right
// edge outside; of two lassos that share an edge, a point on it falls in exactly one.
// lasso_contains_reference() is that rule, exactly, for one point.
//
// Rasterisation: the polygon is scan-converted once into a bit mask of sample cells,
// `subsamples` x `subsamples` per pixel (a power of two), covering the polygon's bounding box
// clipped to the viewport. Each cell takes the reference's answer at its centre, bit for bit
// (the same crossing arithmetic, and the sample centres are exact binary fractions). A node
// takes the answer of the cell its projection falls in, so it can disagree with the exact
// reference only when the polygon's boundary passes within half a cell diagonal of it:
// lasso_tolerance_px(subsamples) = sqrt(2) / (2 * subsamples) pixels (0.354 px by default).
//
// Projection: in double, with Camera::view_projection(width / height) as project_to_pixel, the
// viewport transform folded into the matrix and one reciprocal per node: a few ulps from
// project_to_pixel, far inside the tolerance. Float would do as well (its rounding is about
// 1e-4 px for a 4 m car seen whole), but the positions are doubles in memory and reading them
// costs the same either way.
// A node is never inside when it is behind the camera's near plane (clip w <= 0 or clip z < 0;
// the far plane does not cut, so a stale far plane hides nothing), outside the viewport, or has
// a non-finite position.
//
// Which nodes are candidates: by default the nodes used by non-deleted shells (corners and
// second-order mid-side nodes); optionally all nodes; optionally only those in a candidate mask.
// Visible-only selection is core/select/visibility.h (visible_nodes); the caller combines it
// with the lasso result (intersect, sets.h), or passes it as the candidate mask.
//
// Hostile input: fewer than three points, or a polygon of no area, selects nothing (not an
// error; up to rounding: a slanted zero-area polygon may keep a sliver some 1e-13 px wide, which
// only a point exactly on it can hit, identically in the mask and the reference). A non-finite point, or a coordinate beyond kMaxLassoCoordinate pixels, is
// kInvalidArgument naming the point's index. Work is bounded: O(points) to scan the edges, and the
// number of scanline crossings (the sum over edges of the sample rows they span, inside the
// viewport) may not exceed kMaxLassoCrossings (kInvalidArgument otherwise: about 16 bytes each);
// the mask is at most viewport cells (a viewport over kMaxLassoCells pixels or wider or taller
// than kMaxLassoViewportSide is kInvalidArgument, and subsamples are reduced until the mask
// fits kMaxLassoCells). A hand-drawn lasso of 1e4 points has some 1e4 - 1e5 crossings.
//
// Threads: the node test runs in parallel (TBB); everything reads its inputs only.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/camera/camera.h"
#include "core/model/model.h"

namespace mw::select {

inline constexpr double kMaxLassoCoordinate = 1e15;  // pixels; beyond 2^50 a double resolves less than 1/8 px
inline constexpr std::size_t kMaxLassoCrossings = std::size_t{1} << 23;
inline constexpr std::uint64_t kMaxLassoCells = std::uint64_t{1} << 28;  // 32 MiB of mask bits
inline constexpr int kMaxLassoViewportSide = 1 << 16;                    // pixels
inline constexpr int kDefaultLassoSubsamples = 2;

// Largest distance (pixels) from the polygon's boundary at which a node's answer may differ
// from lasso_contains_reference at its projected position.
constexpr double lasso_tolerance_px(int subsamples) { return 0.70710678118654752 / subsamples; }

// The rasterised polygon: row r, column c of the mask is sample cell (c0 + c, r0 + r) of the
// viewport's cell grid (cell = 1 / subsamples pixel).
class LassoRaster {
 public:
  int subsamples() const { return subsamples_; }
  int width() const { return width_; }  // the viewport it was made for, pixels
  int height() const { return height_; }
  bool empty() const { return rows_ == 0 || cols_ == 0; }
  std::size_t crossings() const { return crossings_; }
  std::size_t memory_bytes() const { return bits_.capacity() * sizeof(std::uint64_t); }

  // Whether pixel position (x, y) lies in an inside cell. Positions outside the viewport (or
  // non-finite) are outside.
  bool contains(double x, double y) const { return contains_cell(x * subsamples_, y * subsamples_); }

  // The same for a position in cell units (pixels * subsamples()).
  bool contains_cell(double cx, double cy) const {
    // Written so that NaN compares false and falls out.
    if (!(cx >= x0_ && cx < x1_ && cy >= y0_ && cy < y1_)) return false;
    const auto c = static_cast<std::size_t>(static_cast<std::int64_t>(cx) - c0_);
    const auto r = static_cast<std::size_t>(static_cast<std::int64_t>(cy) - r0_);
    return (bits_[r * words_ + (c >> 6)] >> (c & 63)) & 1u;
  }

 private:
  friend Result<LassoRaster> rasterise_lasso(std::span<const glm::dvec2>, int, int, int);
  int subsamples_ = 1;
  int width_ = 0, height_ = 0;
  std::int64_t c0_ = 0, r0_ = 0, cols_ = 0, rows_ = 0;  // in cells
  double x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0;            // the same as doubles: [c0, c0 + cols) ...
  std::size_t words_ = 0;                               // 64-bit words per mask row
  std::size_t crossings_ = 0;
  std::vector<std::uint64_t> bits_;
};

// Scan-converts `polygon` (pixels, see above) for a `width` x `height` viewport with
// `subsamples` cells per pixel side (a power of two, 1..16; reduced when the mask would pass
// kMaxLassoCells). Errors: kInvalidArgument for a bad viewport or subsample count, a
// non-finite or out-of-range point (named by index), or too many crossings.
Result<LassoRaster> rasterise_lasso(std::span<const glm::dvec2> polygon, int width, int height,
                                    int subsamples = kDefaultLassoSubsamples);

enum class NodeScope : std::uint8_t {
  kUsedByShells,  // nodes that non-deleted shells use (corners and mid-side nodes)
  kAll,           // every node of the model
};

struct LassoOptions {
  NodeScope scope = NodeScope::kUsedByShells;
  // Optional: one byte per node, non-zero = may be selected (e.g. the visible nodes).
  std::span<const std::uint8_t> candidates = {};
  // Optional: used_node_mask(model) (sets.h) computed beforehand, which saves a pass over the
  // shells for kUsedByShells (the document caches it).
  std::span<const std::uint8_t> used_nodes = {};
  int subsamples = kDefaultLassoSubsamples;
  bool want_list = false;  // also fill LassoResult::nodes
};

struct LassoResult {
  std::vector<std::uint8_t> mask;  // one byte per model node, 1 = inside
  std::vector<NodeIndex> nodes;    // ascending; only with LassoOptions::want_list
  std::size_t count = 0;           // nodes inside
};

// Tests the nodes of `model` against an already rasterised lasso (`raster` from
// rasterise_lasso). Errors: kInvalidArgument when a given candidate or used-node mask does not
// have one byte per node, or width and height are not the raster's.
Result<LassoResult> lasso_nodes(const LassoRaster& raster, const Model& model, const Camera& camera, int width,
                                int height, const LassoOptions& options = {});

// The same into a caller's mask of one byte per node (every byte written), returning the number
// of nodes inside: no allocation, so a caller that keeps its buffer pays for no fresh pages
// (first-touch page faults cost more than the test itself at 1e6 nodes on a loaded machine).
// want_list is ignored. Errors as lasso_nodes, and kInvalidArgument for a mask of the wrong size.
Result<std::size_t> lasso_nodes_into(const LassoRaster& raster, const Model& model, const Camera& camera, int width,
                                     int height, const LassoOptions& options, std::span<std::uint8_t> mask);

// rasterise_lasso + lasso_nodes.
Result<LassoResult> lasso_select(std::span<const glm::dvec2> polygon, const Model& model, const Camera& camera,
                                 int width, int height, const LassoOptions& options = {});

// The exact rule for one point (pixels): non-zero winding with the half-open boundary rule
// above; false for fewer than three points or a non-finite point. O(points).
bool lasso_contains_reference(std::span<const glm::dvec2> polygon, double x, double y);

// Brute-force twin of lasso_select, for tests and benchmarks: every candidate node projected
// with project_to_pixel and tested with lasso_contains_reference (no mask, so it agrees with
// lasso_select except within lasso_tolerance_px of the boundary). Serial; O(nodes * points).
std::vector<std::uint8_t> lasso_select_reference(std::span<const glm::dvec2> polygon, const Model& model,
                                                 const Camera& camera, int width, int height,
                                                 const LassoOptions& options = {});

}  // namespace mw::select
