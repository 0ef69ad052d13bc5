// The motions of a deformation (paper, section 3.2 and Fig. 3, 4; issue #15), each scaled per
// node by its weight (weights.h) over a prepared grab (grab.h):
//
//   translate  p' = p + w v                               v: the drag vector
//   normal     p' = p + w d n_grab                        the widget's arrow: d along the grab's normal
//   slide      p' = project(p + w (t - (t . n_p) n_p))    the widget's disk: t = v less its part along
//              n_grab (the drag in the grab's tangent plane), moved in each node's own tangent plane
//              (n_p its normal) and put back onto the original surface: surface nodes onto their
//              patch, feature-line nodes onto their line's curve, corners never move (the
//              original surface of core/relax/surface.h). Moves longer than two mean edges are
//              taken in steps, so the projection's host walk follows.
//   rotate     p' = c + R(a, w theta) (p - c)             about the axis through c along a
//
// A node of weight 0 (held, or beyond the weights' reach) keeps its position bit for bit; so a
// weight of 1 everywhere is a rigid motion (translate, rotate). Units: deck length unit,
// angles in degrees.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <optional>

#include "core/base/vec3.h"
#include "core/deform/grab.h"

namespace mw::relax {
struct OriginalSurface;
}

namespace mw::deform {

enum class MotionKind : std::uint8_t { kTranslate, kNormal, kSlide, kRotate };

// "translate", "normal", "slide", "rotate".
std::string_view motion_name(MotionKind k);
std::optional<MotionKind> parse_motion(std::string_view name);

struct Motion {
  MotionKind kind = MotionKind::kTranslate;
  Vec3 vector{};               // translate, slide: the drag (deck unit)
  double distance = 0.0;       // normal: along the grab's normal (deck unit; negative pushes in)
  Vec3 axis_point{};           // rotate: a point of the axis (deck unit)
  Vec3 axis_direction{};       // rotate: its direction (non-zero; the angle turns right-handed about it)
  double angle_deg = 0.0;      // rotate
};

// Whether the motion is well formed: finite values, a non-zero axis direction for a rotation.
bool valid(const Motion& m);

// New positions of the grab's region nodes (spans sized grab.nodes(), parallel to it) for
// `weights` (one per region node, in [0, 1]). `surface` is needed for kSlide (the document's
// original surface, fitted for every node of the model) and ignored otherwise. TBB-parallel;
// the result does not depend on the thread count. Precondition: valid(motion).
void displace(const PreparedGrab& grab, std::span<const double> weights, const Motion& motion,
              const relax::OriginalSurface* surface, std::span<double> x, std::span<double> y, std::span<double> z);

}  // namespace mw::deform
