// Deformation weights (paper, section 3.2; issue #15): how much of the drag each selected node
// follows, from its geodesic distances to the grab point and to the selection's held border.
//
//   raw    w0 = d_border / (d_origin + d_border)                     (paper, equation (1))
//   free   w0 = d_border / (d_F + d_border)  with free ends: equation (1) with d_F (below)
//   1D     w0 = 1 - s / s_end                  one-directional variant (below)
//   remap  s  = min(1, w0 / (1 - plateau));    w = basis(s)
//   damp   w *= damping(d_border)             smoothstep(d_border / width), 1 beyond the width
//
// Held border: the nodes of the selection's boundary edges (edges of exactly one region shell),
// less those on the part's free boundary when free ends are on, plus the selected nodes that
// never move (locked, rigid). d_border = 0 on it (weight 0), +inf where no held node is
// reachable (weight 1: nothing holds the node, so a fully free selection moves rigidly).
//
// Free ends (paper: "nodes between the axis of rotation and border segments where the boundary
// of the car component and of the selection match exactly get the full motion"): when the
// grab's part of the region has a boundary edge on the part's free boundary, PreparedGrab
// (grab.h) builds the full-motion set F, the nodes no connected piece of the held border is
// nearer to than to the grab, and equation (1) takes d_F, the distance from F, in place of
// d_origin: w0 = d_border / (d_F + d_border), 1 on F, continuous at its edge. On a strip held
// at one end F is the part beyond the grab (the linear stretch before it); on a band held at
// two cuts with free sides it is the grab's cross-section, falling off towards both cuts.
// Deselecting the outer row makes that row a held border, so the end stays fixed.
// (An earlier rule, min(1, d_border / d_grab), was right for one held end but gave a band held
// at two cuts a plateau between the grab and its mirror.)

// One-directional variant (paper, Fig. 4(a): "applied only into one direction; in the
// perpendicular direction the weights are ignored and set to constant 1"): the distances are
// measured along a direction u only. With s = (p - p_grab) . u / |u| for every region node,
// s_end is, on the side of the grab a node lies on (s >= 0 or s < 0), the held border node
// furthest along u on that side (largest |s|); w0 = 1 - s / s_end clamped to [0, 1], and 1 when
// no held border node lies on that side (a free end). Nodes at the same s get the same weight,
// whatever their distance across u. Damping still uses the geodesic d_border.
//
// Units: distances in the deck's length unit (the damping width too); weights and the basis
// parameters are unit-free. All functions are pure and thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <optional>

namespace mw::deform {

// The remapping of the raw weight s in [0, 1] (after the plateau), each with f(0) = 0, f(1) = 1:
enum class Basis : std::uint8_t {
  kConstant,    // f = 1 everywhere (a parallel translation; combine with damping for a bulge)
  kLinear,      // f = s: a cone or a pyramid, depending on the selection's shape (the paper)
  kSmoothstep,  // f = 3 s^2 - 2 s^3
  kCosine,      // f = (1 - cos(pi s)) / 2
  kGaussian,    // f = (g(s) - g(0)) / (1 - g(0)), g(s) = exp(-(1 - s)^2 / (2 sigma^2))
};

// "constant", "linear", "smoothstep", "cosine", "gaussian".
std::string_view basis_name(Basis b);
std::optional<Basis> parse_basis(std::string_view name);

struct WeightParams {
  Basis basis = Basis::kLinear;
  // Share of the raw weight range mapped to 1, in [0, 1): the flat top of the paper's
  // flattened Gaussian (Fig. 4(a)); applies to every basis.
  double plateau = 0.0;
  // Width of the Gaussian in units of the raw weight, in (0, 10].
  double sigma = 0.4;
  // Border damping width (deck length unit, >= 0; 0 = none): the weight is multiplied by
  // smoothstep(d_border / damping_width), so the deformation meets the held mesh with zero slope.
  double damping_width = 0.0;
};

// Whether p is valid: plateau in [0, 1), sigma in (0, 10], damping_width >= 0 and finite.
bool valid(const WeightParams& p);

// f(s) of the basis for s in [0, 1] (clamped), after the plateau.
double remap(const WeightParams& p, double raw);

// The damping factor at distance d_border (deck unit) from the held border: 1 without damping
// (width 0) or for d_border >= width or +inf.
double damping(const WeightParams& p, double d_border);

// Equation (1): d_border / (d_origin + d_border); 0 on the held border (d_border <= 0, also when
// the node is the grab itself), 1 for d_border = +inf, 0 for d_origin = +inf (unreachable from
// the grab). Distances >= 0.
double raw_weight(double d_origin, double d_border);

// The one-directional raw weight of a node at coordinate s along the direction (grab at 0):
// `s_end_pos` (> 0) and `s_end_neg` (< 0) the held border's extreme coordinates on either side,
// +inf / -inf when no held node lies there.
double raw_weight_1d(double s, double s_end_pos, double s_end_neg);

// The final weight from a raw weight: remap, then damping at d_border; 0 on the held border
// (d_border <= 0) whatever the basis, so the constant basis holds it too.
inline double final_weight(const WeightParams& p, double raw, double d_border) {
  return d_border > 0.0 ? remap(p, raw) * damping(p, d_border) : 0.0;
}

// Batch: final weights of every region node (spans parallel, `out` caller-sized): equation (1)
// on `d_origin` (the grab's d_weight(): d_F with free ends, grab.h). The scalar twin of the per-node
// formula above, written for clarity; TBB-parallel for long spans.
void compute_weights(const WeightParams& p, std::span<const double> d_origin, std::span<const double> d_border,
                     std::span<double> out);

// Batch, one-directional: `s` the coordinate along the direction per region node.
void compute_weights_1d(const WeightParams& p, std::span<const double> s, std::span<const double> d_border,
                        double s_end_pos, double s_end_neg, std::span<double> out);

}  // namespace mw::deform
