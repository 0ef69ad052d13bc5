// The per-node signed distance from some parts to the surface of others (the renderer's
// part-distance field, issue 17): relax::SurfaceDistance over the target parts' shells only.
// Its own file: it shares the header with the penetration check but none of its machinery.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/contact/penetration.h"
#include "core/relax/distance.h"

namespace mw::contact {

Result<std::vector<float>> part_distance(const Model& model, std::span<const PartIndex> from_parts,
                                         std::span<const PartIndex> to_parts, double radius) {
  for (const auto list : {from_parts, to_parts})
    for (const PartIndex q : list)
      if (!q.valid() || q.value >= model.parts.size())
        return make_error(ErrorCode::kInvalidArgument, "part index out of range", {}, 0, 0, "part-distance");
  if (!(radius > 0) || !std::isfinite(radius))
    return make_error(ErrorCode::kInvalidArgument, "radius must be finite and > 0", {}, 0, 0, "part-distance");
  std::vector<std::uint8_t> from(model.parts.size(), 0), to(model.parts.size(), 0);
  for (const PartIndex q : from_parts) from[q.value] = 1;
  for (const PartIndex q : to_parts) to[q.value] = 1;
  std::vector<std::uint32_t> target;
  std::vector<std::uint8_t> measured(model.nodes.size(), 0);
  for (std::size_t s = 0; s < model.shells.size(); ++s) {
    if (model.shells.flags[s] & kShellDeleted) continue;
    const std::uint32_t part = model.shells.part[s];
    if (part >= model.parts.size()) continue;
    if (to[part]) target.push_back(static_cast<std::uint32_t>(s));
    if (from[part])
      for (const std::uint32_t n : model.shells.nodes[s]) measured[n] = 1;
  }
  auto scene = relax::SurfaceDistance::build(model, target);
  if (!scene) return scene.take_error();
  std::vector<float> out(model.nodes.size(), std::numeric_limits<float>::quiet_NaN());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, model.nodes.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t n = r.begin(); n != r.end(); ++n) {
      if (!measured[n]) continue;
      const Vec3 x{model.nodes.x[n], model.nodes.y[n], model.nodes.z[n]};
      const relax::SurfaceDistance::Closest c = scene->closest(x, radius);
      if (c.shell == kNoIndex) {
        out[n] = static_cast<float>(radius);
        continue;
      }
      const double side = dot(x - c.point, c.normal);
      out[n] = static_cast<float>(side < 0 ? -c.distance : c.distance);
    }
  });
  return out;
}

}  // namespace mw::contact
