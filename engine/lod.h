// Level of detail for the shell fill of large models (issue #5): nested vertex clusterings
// (Rossignac-Borrel grid clustering, each level's cells sqrt(2) times the size of the level
// below and built from its clusters), so a zoomed-out view of a 1e6-shell assembly draws one triangle per
// few pixels instead of several shells per pixel. Pure CPU data; the renderer mirrors it on
// the GPU and chooses a level per frame from the camera (choose_level).
//
// Each level keeps, per LOD triangle, the shell it came from: the fill takes that shell's part
// colour, shell field value and ID, so the ID image stays a valid (approximate) pick; the
// renderer draws the exact shells inside a pick rectangle when asked (DrawOptions::exact_rect).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/camera/camera.h"

namespace mw::engine {

struct LodLevel {
  double cell_size = 0;                    // grid cell edge (model units, mm)
  std::vector<std::uint32_t> from_below;   // level 1: per node; level k > 1: per cluster of level k-1
  std::vector<std::uint32_t> count;        // nodes in each cluster
  std::vector<std::uint32_t> tris;         // 3 cluster indices per LOD triangle
  std::vector<std::uint32_t> tri_shell;    // the shell each LOD triangle stands for
  std::vector<std::uint32_t> features;     // 4 per emphasised edge: cluster a, cluster b, class, 0
  std::uint32_t clusters() const { return static_cast<std::uint32_t>(count.size()); }
  std::uint32_t triangles() const { return static_cast<std::uint32_t>(tri_shell.size()); }
};

class ShellLod {
 public:
  static constexpr std::uint32_t kMaxLevels = 24;
  // `positions`: xyz per node (float, as uploaded); `fill_index`: 6 node indices per shell (two
  // triangles, a tria's second degenerate, a deleted shell all equal), as the renderer's index
  // buffer; `features`: 4 per emphasised edge (node a, node b, class, 0). Levels are built
  // until a level has fewer than `min_clusters` clusters or stops shrinking.
  static ShellLod build(std::span<const float> positions, std::span<const std::uint32_t> fill_index,
                        std::span<const std::uint32_t> features, std::uint32_t min_clusters = 64);

  // Typical element size: the median edge length of the shells (model units).
  double base_edge() const { return base_edge_; }
  const std::vector<LodLevel>& levels() const { return levels_; }

  // The coarsest level (1-based; 0 = draw the shells themselves) whose cells project to at most
  // `max_pixels` on a `w` x `h` image where the model (bounding box lo..hi) is nearest the eye.
  int choose_level(const Camera& camera, int w, int h, const glm::dvec3& lo, const glm::dvec3& hi,
                   double max_pixels) const;

  // Cluster of node `n` at level `k` (1-based).
  std::uint32_t cluster_of(std::uint32_t n, int k) const;

  // Mean positions (xyz float per cluster; nodes on emphasised edges weigh more, so outlines
  // stay in place) of every level from the node positions.
  void compute_positions(std::span<const float> positions);
  // After nodes moved: `old_xyz` / `new_xyz` hold 3 floats per moved node. Updates the sums and
  // lists, per level, the clusters whose mean changed (appended to `touched[k-1]`).
  void move_nodes(std::span<const std::uint32_t> nodes, std::span<const float> old_xyz,
                  std::span<const float> new_xyz, std::vector<std::vector<std::uint32_t>>& touched);
  // The weighted position sums behind the means, per level; restore_sums() puts saved ones
  // back (same levels), so a temporary move is taken back bit for bit (the renderer's compare view).
  const std::vector<std::vector<double>>& sums() const { return sums_; }
  void restore_sums(std::vector<std::vector<double>> sums);
  // Mean position of cluster c of level k (1-based), 3 floats.
  void mean(int k, std::uint32_t c, float* out) const;

 private:
  // Counts, weights and sums of level k (0-based) from the level below (the nodes for k = 0).
  void accumulate_level(std::size_t k, std::span<const float> positions);

  double base_edge_ = 0;
  std::vector<LodLevel> levels_;
  std::vector<float> weight_;                 // per node: 1, more on emphasised edges
  std::vector<std::vector<double>> sums_;     // per level: weighted xyz sum of the member nodes
  std::vector<std::vector<double>> weights_;  // per level: sum of the member nodes' weights
};

}  // namespace mw::engine
