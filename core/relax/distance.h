// Exact distance from points to a shell surface (the original one, for the relaxation report
// and the renderer's distance colour map; paper, section 4.2, Fig. 11(c)) through Embree's BVH
// point queries (rtcPointQuery). Quads are split into the two triangles (0,1,3) and (2,3,1),
// as Embree does. The BVH holds float copies of the positions, shifted to the bounding box
// centre; the distance itself is computed in double from the original positions.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/base/result.h"
#include "core/base/vec3.h"
#include "core/model/model.h"

namespace mw::relax {

class SurfaceDistance {
 public:
  // Builds the query structure over the live shells of `model` at its current positions
  // (copied: the model may change afterwards). kInternal when Embree cannot start.
  static Result<SurfaceDistance> build(const Model& model);
  // The same over a chosen subset of shells only (indices into model.shells; deleted ones are
  // skipped): the part-distance field measures to some parts of the model, not all.
  static Result<SurfaceDistance> build(const Model& model, std::span<const std::uint32_t> shells);

  SurfaceDistance(SurfaceDistance&&) noexcept;
  SurfaceDistance& operator=(SurfaceDistance&&) noexcept;
  ~SurfaceDistance();

  // Distance from p to the surface, searched within `radius` (model length unit; pass an
  // upper bound: a relaxed node's distance to the original surface is at most its
  // displacement, which keeps the query small). Returns `radius` when nothing lies closer.
  // Thread-safe: many threads may query at once.
  double distance(const Vec3& p, double radius) const;

  // Distances of many points, each with its own search radius (spans of equal size; out is
  // caller-sized). TBB-parallel.
  void distances(std::span<const Vec3> points, std::span<const double> radius, std::span<double> out) const;

  // The closest point of the surface within `radius`, with the shell it lies on and that
  // triangle's unit normal (quad halves as above; their normals follow the corner order).
  // shell == kNoIndex and distance == radius when nothing lies closer. Thread-safe.
  struct Closest {
    double distance = 0;
    Vec3 point;
    Vec3 normal;
    std::uint32_t shell = kNoIndex;
  };
  Closest closest(const Vec3& p, double radius) const;

  struct Scene;  // Embree device and scene plus the double triangles (distance.cpp)

 private:
  explicit SurfaceDistance(std::unique_ptr<Scene> s);
  std::unique_ptr<Scene> scene_;
};

// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace mw::relax
