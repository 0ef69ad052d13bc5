// Lasso selection: scan conversion into a bit mask, then a parallel test of the projected nodes
// (rules in lasso.h).
#include "core/select/lasso.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <string>

#include "core/base/compiler.h"
#include "core/select/sets.h"

namespace mw::select {

namespace {

// Where edge a -> b crosses the horizontal line at y (a.y != b.y, y between them). One
// out-of-line function for the mask and the reference, so both get the same bits whatever the
// compiler does with contraction or inlining. The ratio is taken first: it lies in [0, 1], so
// the result stays between a.x and b.x for any finite input.
[[gnu::noinline]] double crossing_x(glm::dvec2 a, glm::dvec2 b, double y) {
  return a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x);
}

// Whether edge a -> b crosses the line at y (half-open: exactly one end has y' <= y), and which
// way: +1 going down the screen (increasing y), -1 going up.
int crossing_dir(glm::dvec2 a, glm::dvec2 b, double y) {
  const bool a_le = a.y <= y, b_le = b.y <= y;
  if (a_le == b_le) return 0;
  return a_le ? 1 : -1;
}

Error invalid(std::string message) { return make_error(ErrorCode::kInvalidArgument, std::move(message), {}, 0, 0, "lasso"); }

Status check_viewport(int width, int height) {
  if (width < 1 || height < 1)
    return invalid("lasso viewport " + std::to_string(width) + " x " + std::to_string(height) + " pixels is empty");
  if (width > kMaxLassoViewportSide || height > kMaxLassoViewportSide ||
      static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) > kMaxLassoCells)
    return invalid("lasso viewport " + std::to_string(width) + " x " + std::to_string(height) + " pixels is larger than " +
                   std::to_string(kMaxLassoCells) + " pixels");
  return ok_status();
}

struct Crossing {
  double x;  // in cells
  int dir;
};

}  // namespace

Result<LassoRaster> rasterise_lasso(std::span<const glm::dvec2> polygon, int width, int height, int subsamples) {
  if (Status s = check_viewport(width, height); !s) return s.take_error();
  if (subsamples < 1 || subsamples > 16 || (subsamples & (subsamples - 1)) != 0)
    return invalid("lasso subsamples " + std::to_string(subsamples) + " is not a power of two from 1 to 16");
  while (subsamples > 1 && static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) *
                                   static_cast<std::uint64_t>(subsamples * subsamples) > kMaxLassoCells)
    subsamples /= 2;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const glm::dvec2 p = polygon[i];
    if (!(std::abs(p.x) <= kMaxLassoCoordinate && std::abs(p.y) <= kMaxLassoCoordinate))
      return invalid("lasso point " + std::to_string(i) + " (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                     ") is not a finite pixel position within +-1e15");
  }

  LassoRaster r;
  r.subsamples_ = subsamples;
  r.width_ = width, r.height_ = height;
  if (polygon.size() < 3) return r;
  const double s = subsamples;
  const std::int64_t grid_cols = std::int64_t{width} * subsamples, grid_rows = std::int64_t{height} * subsamples;

  glm::dvec2 lo = polygon[0], hi = polygon[0];
  for (const glm::dvec2& p : polygon) lo = glm::min(lo, p), hi = glm::max(hi, p);

  // Sample centre of row (column) k, in pixels: an exact binary fraction.
  auto centre = [s](std::int64_t k) { return (static_cast<double>(k) + 0.5) / s; };
  // Smallest k in [k0, k1] with v <= centre(k), else k1: an estimate, then exact fix-ups.
  auto first_at_or_above = [&](double v, std::int64_t k0, std::int64_t k1) {
    const double est = std::ceil(std::clamp(v * s, -4.0, static_cast<double>(k1) + 4.0) - 0.5);
    std::int64_t k = std::clamp(static_cast<std::int64_t>(est), k0, k1);
    while (k > k0 && v <= centre(k - 1)) --k;
    while (k < k1 && !(v <= centre(k))) ++k;
    return k;
  };
  // Only samples with centres in [lo, hi) can be inside (lasso.h: none crosses outside).
  const std::int64_t row_begin = first_at_or_above(lo.y, 0, grid_rows);
  const std::int64_t row_end = first_at_or_above(hi.y, 0, grid_rows);
  if (row_begin >= row_end || !(lo.x < hi.x)) return r;
  // One column of slack each side: a crossing may round an ulp outside [lo.x, hi.x].
  const std::int64_t col_begin = std::max<std::int64_t>(first_at_or_above(lo.x, 0, grid_cols) - 1, 0);
  const std::int64_t col_end = std::min<std::int64_t>(first_at_or_above(hi.x, 0, grid_cols) + 1, grid_cols);
  if (col_begin >= col_end) return r;
  const auto rows = static_cast<std::size_t>(row_end - row_begin);

  // Pass 1: crossings per row (each edge crosses the rows whose centres lie in [min y, max y)).
  const std::size_t n = polygon.size();
  std::vector<std::uint32_t> begin(rows + 1, 0);
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2 a = polygon[i], b = polygon[i + 1 == n ? 0 : i + 1];
    if (a.y == b.y) continue;
    const std::int64_t r0 = first_at_or_above(std::min(a.y, b.y), row_begin, row_end);
    const std::int64_t r1 = first_at_or_above(std::max(a.y, b.y), row_begin, row_end);
    if (r0 >= r1) continue;
    total += static_cast<std::size_t>(r1 - r0);
    if (total > kMaxLassoCrossings)
      return invalid("lasso too complex: more than " + std::to_string(kMaxLassoCrossings) +
                     " crossings of its edges with the scanlines (" + std::to_string(n) + " points)");
    ++begin[static_cast<std::size_t>(r0 - row_begin)];
    --begin[static_cast<std::size_t>(r1 - row_begin)];  // unsigned wrap, undone by the prefix sums
  }
  // Difference array -> counts -> offsets.
  {
    std::uint32_t run = 0;
    for (std::size_t k = 0; k < rows; ++k) {
      run += begin[k];
      begin[k] = run;
    }
    std::uint32_t at = 0;
    for (std::size_t k = 0; k < rows; ++k) {
      const std::uint32_t c = begin[k];
      begin[k] = at;
      at += c;
    }
    begin[rows] = at;
  }
  // Pass 2: the crossings themselves, x in cells.
  std::vector<Crossing> cross(total);
  {
    std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec2 a = polygon[i], b = polygon[i + 1 == n ? 0 : i + 1];
      if (a.y == b.y) continue;
      const std::int64_t r0 = first_at_or_above(std::min(a.y, b.y), row_begin, row_end);
      const std::int64_t r1 = first_at_or_above(std::max(a.y, b.y), row_begin, row_end);
      for (std::int64_t row = r0; row < r1; ++row) {
        const double y = centre(row);
        cross[fill[static_cast<std::size_t>(row - row_begin)]++] = {crossing_x(a, b, y) * s, crossing_dir(a, b, y)};
      }
    }
  }

  r.c0_ = col_begin, r.r0_ = row_begin;
  r.cols_ = col_end - col_begin, r.rows_ = row_end - row_begin;
  r.x0_ = static_cast<double>(col_begin), r.x1_ = static_cast<double>(col_end);
  r.y0_ = static_cast<double>(row_begin), r.y1_ = static_cast<double>(row_end);
  r.words_ = (static_cast<std::size_t>(r.cols_) + 63) / 64;
  r.crossings_ = total;
  r.bits_.assign(r.words_ * rows, 0);

  // Sets mask bits [c0, c1) of one row (columns relative to col_begin).
  auto fill_span = [&](std::uint64_t* row_bits, std::int64_t c0, std::int64_t c1) {
    if (c0 >= c1) return;
    auto w0 = static_cast<std::size_t>(c0 >> 6), w1 = static_cast<std::size_t>((c1 - 1) >> 6);
    const std::uint64_t first = ~std::uint64_t{0} << (c0 & 63);
    const std::uint64_t last = ~std::uint64_t{0} >> (63 - ((c1 - 1) & 63));
    if (w0 == w1) {
      row_bits[w0] |= first & last;
      return;
    }
    row_bits[w0] |= first;
    for (std::size_t w = w0 + 1; w < w1; ++w) row_bits[w] = ~std::uint64_t{0};
    row_bits[w1] |= last;
  };
  // Column index of the first sample whose centre is at or right of x (cells), clamped.
  auto first_col = [&](double x) {
    const double est = std::ceil(std::clamp(x, -4.0, static_cast<double>(grid_cols) + 4.0) - 0.5);
    std::int64_t k = std::clamp(static_cast<std::int64_t>(est), col_begin, col_end);
    while (k > col_begin && x <= static_cast<double>(k - 1) + 0.5) --k;
    while (k < col_end && !(x <= static_cast<double>(k) + 0.5)) ++k;
    return k;
  };
  for (std::size_t k = 0; k < rows; ++k) {
    Crossing* b = cross.data() + begin[k];
    Crossing* e = cross.data() + begin[k + 1];
    std::sort(b, e, [](const Crossing& u, const Crossing& v) { return u.x < v.x; });
    std::uint64_t* row_bits = r.bits_.data() + k * r.words_;
    // A sample at x winds sum(dir of crossings strictly right of x) = -sum(dir of those at or
    // left of it), the row's total being zero.
    int prefix = 0;
    for (Crossing* c = b; c != e; ++c) {
      prefix += c->dir;
      if (c + 1 != e && c[1].x == c->x) continue;
      if (prefix == 0 || c + 1 == e) continue;
      // Samples with centre in [c->x, next x) wind -prefix.
      fill_span(row_bits, first_col(c->x) - col_begin, first_col(c[1].x) - col_begin);
    }
  }
  return r;
}

bool lasso_contains_reference(std::span<const glm::dvec2> polygon, double x, double y) {
  const std::size_t n = polygon.size();
  if (n < 3 || !std::isfinite(x) || !std::isfinite(y)) return false;
  int winding = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2 a = polygon[i], b = polygon[i + 1 == n ? 0 : i + 1];
    if (!(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(b.x) && std::isfinite(b.y))) return false;
    const int dir = crossing_dir(a, b, y);
    if (dir != 0 && crossing_x(a, b, y) > x) winding += dir;
  }
  return winding != 0;
}

namespace {

// Rows of the view-projection with the viewport transform folded in (lasso_nodes).
struct Projection {
  double rx[4], ry[4], rz[4], rw[4];
};

// Cell coordinates of `len` nodes, and the clip w and z that say whether each is in front of
// the near plane. Straight-line arithmetic, so it vectorises (AVX2 + FMA where the CPU has
// them, chosen at load time; FMA changes the last bits only).
MW_KERNEL_CLONES void project_block(const Projection& p, const double* __restrict x, const double* __restrict y,
                   const double* __restrict z, std::size_t len, double* __restrict cx, double* __restrict cy,
                   double* __restrict cw, double* __restrict cz) {
  for (std::size_t k = 0; k < len; ++k) {
    const double w = p.rw[0] * x[k] + p.rw[1] * y[k] + p.rw[2] * z[k] + p.rw[3];
    const double inv = 1.0 / w;
    cw[k] = w;
    cz[k] = p.rz[0] * x[k] + p.rz[1] * y[k] + p.rz[2] * z[k] + p.rz[3];
    cx[k] = (p.rx[0] * x[k] + p.rx[1] * y[k] + p.rx[2] * z[k] + p.rx[3]) * inv;
    cy[k] = (p.ry[0] * x[k] + p.ry[1] * y[k] + p.ry[2] * z[k] + p.ry[3]) * inv;
  }
}

Status check_node_mask(std::span<const std::uint8_t> mask, std::size_t nodes, const char* what) {
  if (mask.empty() || mask.size() == nodes) return ok_status();
  return invalid(std::string("lasso ") + what + " mask has " + std::to_string(mask.size()) + " entries, the model " +
                 std::to_string(nodes) + " nodes");
}

}  // namespace

Result<std::size_t> lasso_nodes_into(const LassoRaster& raster, const Model& model, const Camera& camera, int width,
                                     int height, const LassoOptions& options, std::span<std::uint8_t> mask) {
  if (Status s = check_viewport(width, height); !s) return s.take_error();
  if (width != raster.width() || height != raster.height())
    return invalid("lasso rasterised for " + std::to_string(raster.width()) + " x " + std::to_string(raster.height()) +
                   " pixels, tested for " + std::to_string(width) + " x " + std::to_string(height));
  const std::size_t n = model.nodes.size();
  if (Status s = check_node_mask(options.candidates, n, "candidate"); !s) return s.take_error();
  if (Status s = check_node_mask(options.used_nodes, n, "used-node"); !s) return s.take_error();
  if (mask.size() != n)
    return invalid("lasso output mask has " + std::to_string(mask.size()) + " entries, the model " + std::to_string(n) +
                   " nodes");
  if (raster.empty() || n == 0) {
    std::fill(mask.begin(), mask.end(), std::uint8_t{0});
    return std::size_t{0};
  }

  std::span<const std::uint8_t> used;
  if (options.scope == NodeScope::kUsedByShells) {
    used = options.used_nodes;
    if (used.empty()) {
      // The output doubles as the used-node mask: each node's byte is read before it is
      // written, by the one thread that owns it, and no fresh 1-byte-per-node buffer (with its
      // first-touch page faults) is needed.
      used_node_mask_into(model, mask);
      used = mask;
    }
  }

  // The view-projection with the viewport transform folded in: cell x = X / W with
  // X = (row 0 + row 3) * (width * subsamples / 2) . p, as project_to_pixel's
  // (ndc * 0.5 + 0.5) * width, times the subsamples; rounding differs from it by a few ulps.
  const glm::dmat4 m = camera.view_projection(static_cast<double>(width) / height);
  const double sx = 0.5 * width * raster.subsamples(), sy = 0.5 * height * raster.subsamples();
  Projection proj;
  for (int c = 0; c < 4; ++c) {
    proj.rx[c] = (m[c][0] + m[c][3]) * sx;
    proj.ry[c] = (m[c][1] + m[c][3]) * sy;
    proj.rz[c] = m[c][2];
    proj.rw[c] = m[c][3];
  }
  const double* xs = model.nodes.x.data();
  const double* ys = model.nodes.y.data();
  const double* zs = model.nodes.z.data();
  const std::uint8_t* use = used.empty() ? nullptr : used.data();
  const std::uint8_t* can = options.candidates.empty() ? nullptr : options.candidates.data();
  std::uint8_t* dst = mask.data();
  constexpr std::size_t kBlock = 256;

  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 16384), std::size_t{0},
      [&](const tbb::blocked_range<std::size_t>& range, std::size_t count) {
        // Per block: a straight-line projection loop (vectorised), then the mask lookups.
        double cx[kBlock], cy[kBlock], cw[kBlock], cz[kBlock];
        for (std::size_t b0 = range.begin(); b0 < range.end(); b0 += kBlock) {
          const std::size_t len = std::min(kBlock, range.end() - b0);
          project_block(proj, xs + b0, ys + b0, zs + b0, len, cx, cy, cw, cz);
          for (std::size_t k = 0; k < len; ++k) {
            const std::size_t i = b0 + k;
            const bool candidate = (!use || use[i]) && (!can || can[i]);
            // Behind the near plane (clip w <= 0 or z < 0; NaN compares false): never inside.
            const bool in = candidate && cw[k] > 0 && cz[k] >= 0 && raster.contains_cell(cx[k], cy[k]);
            dst[i] = in ? 1 : 0;
            count += in ? 1 : 0;
          }
        }
        return count;
      },
      [](std::size_t a, std::size_t b) { return a + b; });
}

Result<LassoResult> lasso_nodes(const LassoRaster& raster, const Model& model, const Camera& camera, int width,
                                int height, const LassoOptions& options) {
  LassoResult out;
  out.mask.resize(model.nodes.size());
  Result<std::size_t> count = lasso_nodes_into(raster, model, camera, width, height, options, out.mask);
  if (!count) return count.take_error();
  out.count = *count;
  if (options.want_list) {
    out.nodes.reserve(out.count);
    for (std::size_t i = 0; i < out.mask.size(); ++i)
      if (out.mask[i]) out.nodes.emplace_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

Result<LassoResult> lasso_select(std::span<const glm::dvec2> polygon, const Model& model, const Camera& camera,
                                 int width, int height, const LassoOptions& options) {
  Result<LassoRaster> raster = rasterise_lasso(polygon, width, height, options.subsamples);
  if (!raster) return raster.take_error();
  return lasso_nodes(*raster, model, camera, width, height, options);
}

std::vector<std::uint8_t> lasso_select_reference(std::span<const glm::dvec2> polygon, const Model& model,
                                                 const Camera& camera, int width, int height,
                                                 const LassoOptions& options) {
  const std::size_t n = model.nodes.size();
  std::vector<std::uint8_t> out(n, 0);
  if (width < 1 || height < 1) return out;
  std::vector<std::uint8_t> used;
  if (options.scope == NodeScope::kUsedByShells) {
    used.assign(n, 0);
    for (std::size_t s = 0; s < model.shells.size(); ++s) {
      if (model.shells.flags[s] & kShellDeleted) continue;
      for (std::uint32_t v : model.shells.nodes[s]) used[v] = 1;
      if (s < model.shells.midside.size())
        for (std::uint32_t v : model.shells.midside[s])
          if (v != kNoIndex) used[v] = 1;
    }
  }
  const glm::dmat4 vp = camera.view_projection(static_cast<double>(width) / height);
  for (std::size_t i = 0; i < n; ++i) {
    if (!used.empty() && !used[i]) continue;
    if (options.candidates.size() == n && !options.candidates[i]) continue;
    const glm::dvec3 p(model.nodes.x[i], model.nodes.y[i], model.nodes.z[i]);
    const glm::dvec4 clip = vp * glm::dvec4(p, 1.0);
    if (!(clip.w > 0 && clip.z >= 0)) continue;
    const glm::dvec2 px = project_to_pixel(camera, p, width, height);
    if (!(px.x >= 0 && px.x < width && px.y >= 0 && px.y < height)) continue;
    out[i] = lasso_contains_reference(polygon, px.x, px.y) ? 1 : 0;
  }
  return out;
}

}  // namespace mw::select
