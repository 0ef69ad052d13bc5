// The deck's non-shell elements on the GPU: solid boundary faces (filled, lit like shells, with
// their edges), beam/spring/damper segments and mass points, in part colours (a neutral colour
// in field views, since fields are shell fields). Owned and driven by Renderer (renderer.h),
// which records it inside its scene pass after the shell fill. The geometry comes from
// core/topology/solid_faces.h; nothing here touches the shell buffers or their IDs: solid
// faces write ID 0 (no shell), segments and points write no ID.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "core/base/result.h"
#include "core/model/model.h"
#include "core/topology/solid_faces.h"
#include "engine/context.h"
#include "engine/target.h"

namespace mw::engine {

namespace gpu {
struct DrawPush;  // shaders/shared.h
}

class OthersLayer {
 public:
  static Result<std::unique_ptr<OthersLayer>> create(const Context& ctx, VkRenderPass pass);
  ~OthersLayer();
  OthersLayer(const OthersLayer&) = delete;
  OthersLayer& operator=(const OthersLayer&) = delete;

  // Rebuilds the geometry when the model or its topology stamp changed, re-copies the positions
  // when its positions stamp changed (float copies of the double truth). Not thread-safe.
  Status update(const Model& model);
  // Draws the elements' nodes at x, y, z[node] (one entry per node of the model of the last
  // update(), deck unit) without the model changing: the renderer's compare view
  // (Renderer::show_positions). Lasts until the next update() after the positions changed.
  // kInvalidArgument for spans of the wrong size.
  Status show_positions(std::span<const double> x, std::span<const double> y, std::span<const double> z);
  // Whether anything is drawn (a model without solids, segments or points records nothing).
  bool drawn() const { return faces_ + lines_ + points_ > 0; }

  // Records the draws into an open scene pass for target `t`: `fill` is the shell fill's push
  // constants (camera, light, field kind); line widths and radii in pixels. Binds its own
  // pipelines and descriptor set (the caller rebinds its own afterwards).
  struct Style {
    bool edges = true;
    float edge_min_pixels = 2.0f;  // as DrawOptions::edge_min_pixels
    float line_width_pixels = 2.0f;
    float point_radius_pixels = 3.5f;
    std::uint32_t edge_rgba = 0;  // packUnorm4x8 wireframe colour
  };
  void record(VkCommandBuffer cmd, const TargetView& t, const gpu::DrawPush& fill, const Style& style) const;

  // What the last update() uploaded (for tests and summaries).
  const OtherGeometry& geometry() const { return geometry_; }
  std::uint32_t face_count() const { return faces_; }
  std::uint32_t line_count() const { return lines_; }
  std::uint32_t point_count() const { return points_; }
  std::uint32_t edge_count() const { return edges_; }

 private:
  explicit OthersLayer(const Context& ctx) : ctx_(ctx) {}
  Status build_pipelines(VkRenderPass pass);
  Status upload_geometry(const Model& model);
  void upload_positions(std::span<const double> x, std::span<const double> y, std::span<const double> z);
  void write_descriptors();
  void destroy_buffers();

  const Context& ctx_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  VkPipeline fill_ = VK_NULL_HANDLE, edge_ = VK_NULL_HANDLE, line_ = VK_NULL_HANDLE, point_ = VK_NULL_HANDLE;
  Buffer positions_, tri_index_, face_color_, edge_nodes_, colors_, lines_buf_, points_buf_;
  OtherGeometry geometry_;
  std::vector<std::uint32_t> used_nodes_;  // model node index of each compact position
  std::uint32_t faces_ = 0, lines_ = 0, points_ = 0, edges_ = 0;
  const Model* model_ = nullptr;
  std::uint64_t topology_stamp_ = 0, positions_stamp_ = 0;
  std::size_t element_count_ = 0;
};

}  // namespace mw::engine
