// The shell renderer: mirrors a Model's shells on the GPU (float copies derived from the
// double positions, refreshed from the model's version stamps) and draws them shaded with
// per-part colours and two-sided lighting, the element-edge wireframe, and the ID image
// (element index + 1), into any target compatible with create_scene_render_pass().
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <memory>

#include <limits>
#include <span>
#include <vector>

#include "core/base/result.h"
#include "core/model/model.h"
#include "core/topology/topology.h"

#include "core/camera/camera.h"
#include "engine/colormap.h"
#include "engine/context.h"
#include "engine/lod.h"
#include "engine/renderer_others.h"
#include "engine/target.h"

namespace mw::engine {

namespace gpu {
struct DrawPush;  // shaders/shared.h
}

enum class FieldLocation { kNone, kNode, kShell };

// How a scalar field set with Renderer::set_field is shown.
struct FieldDisplay {
  FieldLocation location = FieldLocation::kNone;  // kNone: per-part colours
  float range_min = 0, range_max = 1;             // mapped to the first / last texel
  // Values below this are "transparent" (the paper: distances under 0.05 mm): the colour map is
  // not applied and the shell is drawn plain light grey, still pickable; with hide_below the
  // shell is not drawn at all (no colour, no ID: what lies behind shows).
  float threshold = -std::numeric_limits<float>::infinity();
  bool hide_below = false;
  // Whether smaller values are worse (minimum angle, Jacobian, time step): a level of detail
  // then shows each cluster's smallest value instead of its largest.
  bool low_is_worse = false;
  // Values of 1e29 and more (MW_ALERT_MIN_VALUE: a marked node's stand-in) are drawn in the
  // alerting pattern (magenta and black stripes, shaders/shared.h MW_ALERT_*) instead of the
  // map's top colour, whatever the range: perforated regions.
  bool alert_marked = false;
};

struct DrawOptions {
  FieldDisplay field;
  bool glyphs = true;    // quality glyphs from the masks given to set_quality (if any)
  bool shaded = true;
  bool edges = true;     // interior wireframe (one line per unique edge)
  bool features = true;  // feature lines, free and non-manifold edges, emphasised
  // Interior edges shorter than this on screen are not drawn; they fade in up to 4x the length.
  // Below a few pixels the wireframe only greys the surface (and costs most of a large frame).
  float edge_min_pixels = 2.0f;
  float line_width_pixels = 2.0f;  // width of emphasised edges and glyph lines
  // Glyphs of an element smaller than this on screen (its longer diagonal, pixels) are drawn as
  // for an element this size (at most twice its own), centred on it, so a flagged small shell
  // stays visible; kept small so that on a dense mesh the glyphs do not paint over their neighbours.
  float glyph_min_pixels = 8.0f;
  // Level of detail (engine/lod.h): where the shells are smaller than this on screen, a vertex
  // clustering whose cells are at most this many pixels is drawn instead, with one marker per
  // cluster holding flagged shells in place of their glyphs (0: always draw the shells). The
  // interior wireframe would be under edge_min_pixels there and is not drawn. The ID image then
  // names, per pixel, a shell of the cluster triangle under it; draw_exact() gives exact IDs.
  float lod_pixels = 4.0f;
  float marker_radius_pixels = 2.5f;
  bool selection = true;            // the selected nodes (set_selected_nodes) as white octahedra
  float node_radius_pixels = 4.0f;
  // From this many selected nodes on, each is drawn as one point sprite (a shaded diamond, the
  // octahedron seen from the camera) instead of a 24-vertex octahedron: cheap enough to drag
  // 50,000 (issue #16). Needs the device's largePoints; the radius is clamped to its point sizes.
  std::uint32_t node_sprite_threshold = 4096;
  std::array<float, 4> background{1.0f, 1.0f, 1.0f, 1.0f};
  std::array<float, 4> edge_color{0.08f, 0.08f, 0.1f, 1.0f};
};

// Colour of part `part_index` (a fixed, distinguishable palette; sRGB-ish 0..1 RGBA).
std::array<float, 4> part_color(std::uint32_t part_index);

class Renderer {
 public:
  // Builds pipelines for `pass` (see create_scene_render_pass). The context must outlive it.
  static Result<std::unique_ptr<Renderer>> create(const Context& ctx, VkRenderPass pass);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads what changed since the last call (positions after a positions stamp change; all
  // buffers after a topology change or a different model). Deleted shells are drawn as nothing.
  // `topology` is built from `model`; `edge_bits` (optional) holds per topology edge the
  // features::FeatureEdge bits (core/features/features.h: boundary 1, non-manifold 2, part border 4,
  // crease 8), else free and non-manifold edges come from the topology alone.
  // Not thread-safe; the model must not change during the call.
  Status update(const Model& model, const Topology& topology, std::span<const std::uint8_t> edge_bits = {});
  // After a drag: writes only the positions of `moved_nodes` (node indices, any order) when the
  // topology is unchanged since the last update, else falls back to update(). The buffers are
  // host-visible (lavapipe, integrated GPUs: the GPU's own memory). Returns the bytes written.
  Result<std::size_t> update_moved(const Model& model, const Topology& topology,
                                   std::span<const std::uint32_t> moved_nodes);
  // Compare view (the editor's earlier state, issue #14): draws the nodes `nodes` (indices, any
  // order) at x, y, z[node] instead of the model's positions, without the model changing.
  // x, y, z: one entry per node of the model of the last update() (deck length unit); only the
  // listed nodes are written (as update_moved), so give the nodes where they differ from what
  // is shown. Calls add up. The override lasts until show_model_positions(), or until an
  // update()/update_moved() after the model's positions or topology changed, which uploads
  // every position. kInvalidArgument for spans of the wrong size. Returns the bytes written.
  Result<std::size_t> show_positions(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                                     std::span<const std::uint32_t> nodes);
  // Ends the override: the overridden nodes get the model's positions back, and the level of
  // detail its cluster means as before, bit for bit. Returns the bytes written (0: none shown).
  Result<std::size_t> show_model_positions();
  // Whether show_positions() positions are drawn.
  bool showing_other_positions() const { return !overridden_.empty(); }
  // Bytes of positions the last update()/update_moved() wrote (0: nothing had changed).
  std::size_t last_upload_bytes() const { return last_upload_bytes_; }

  // Records the frame into `cmd` (render pass begin/end included) for target `t`.
  void record(VkCommandBuffer cmd, const TargetView& t, const Camera& camera, const DrawOptions& opt) const;

  // Convenience: record, submit and wait.
  Status draw(const TargetView& t, const Camera& camera, const DrawOptions& opt = {}) const;

  std::uint32_t shell_count() const { return shell_count_; }
  // The non-shell elements drawn with the shells (solid faces, segments, points).
  const OthersLayer& others() const { return *others_; }

  // The level of detail record() draws for this view (0: the shells themselves).
  int lod_level(const Camera& camera, std::uint32_t width, std::uint32_t height, const DrawOptions& opt) const;
  const ShellLod& lod() const { return lod_; }
  // Exact picking under a level of detail: draws, at full resolution and into the rectangle
  // (pixels, x right, y down) only, the shells whose projection touches it, then waits; the
  // target's ID image is exact there (the rest of the image is cleared). Read it with
  // OffscreenTarget::read_ids; the next frame draws the whole view again.
  Status draw_exact(const TargetView& t, const Camera& camera, const DrawOptions& opt, std::uint32_t x,
                    std::uint32_t y, std::uint32_t w, std::uint32_t h);

  // Uploads a scalar field: one value per node (kNode) or per shell (kShell) of the model last
  // given to update(). Precondition: update() was called and values.size() matches.
  Status set_field(std::span<const float> values);
  // Per-shell quality masks of core/quality (QualityEvaluator::failed(), warned(): bit c =
  // Criterion c) and shape bits (quality_flags.h: kShapeWarpDiagonal13 picks the warpage
  // diagonal), from which the compute pass builds one glyph per set bit each frame.
  // Precondition: update() was called; failed and warned have one entry per shell, shape one
  // per shell or none.
  Status set_quality(std::span<const std::uint32_t> failed, std::span<const std::uint32_t> warned,
                     std::span<const std::uint8_t> shape = {});
  // Removes the glyphs.
  void clear_quality() { has_flags_ = false; }
  // Per-part visibility (the editor's part tree): one byte per part of the model given to
  // update(), 0 = hidden; empty (the default) = every part shown. A hidden part's shells are
  // drawn as nothing, as deleted ones (fill, ID image, level of detail), its edges that no shown
  // shell uses are left out and so are its glyphs. Takes effect at the next update(), which
  // then uploads the topology again (a show / hide is rare; frames pay nothing for it); give
  // the quality again (set_quality) and the selection after that update, as after any topology upload.
  void set_part_visibility(std::span<const std::uint8_t> visible);
  // The selected nodes (indices into the model of update()), drawn as small white octahedra;
  // those hidden behind the surface are drawn see-through, so the whole selection is seen.
  Status set_selected_nodes(std::span<const std::uint32_t> nodes);
  // Glyphs drawn by the last frame (read from the indirect draw count the compute pass wrote);
  // under a level of detail, the cluster markers the compute pass wrote.
  std::uint32_t last_glyph_count() const;
  // Replaces the 1D colour-map texture.
  Status set_color_map(ColorMap map);
  // GPU time of each pass of the last draw()/record() (timestamps), in milliseconds.
  struct PassTimes {
    double glyph_compute_ms = 0, fill_ms = 0, edge_ms = 0, glyph_ms = 0, total_ms = 0;
  };
  Result<PassTimes> last_pass_times() const;
  // Reads the colour-map texture back (MW_COLORMAP_TEXELS * 4 bytes), for tests.
  Result<std::vector<std::uint8_t>> read_color_map() const;

 private:
  explicit Renderer(const Context& ctx) : ctx_(ctx) {}
  Status build_pipelines(VkRenderPass pass);
  Status upload_topology(const Model& model, const Topology& topology, std::span<const std::uint8_t> edge_bits);
  void upload_positions(const Model& model);
  // Positions of `nodes` from the spans (entries beyond the model's nodes skipped), the level
  // of detail's cluster means moved with them; the caller waited for the device.
  void write_node_positions(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                            std::span<const std::uint32_t> nodes);
  void write_descriptors();
  Status create_color_map_image();
  Status upload_lod();
  // After set_quality: per cluster of every level, the flagged shells and failures the marker
  // pass reads. After set_field: the worst values per cluster (node field) or triangle (shell).
  void tally_lod_quality(std::span<const std::uint32_t> failed, std::span<const std::uint32_t> warned);
  void update_lod_field(std::span<const float> values);
  // A host-visible storage buffer of at least 16 bytes (plus `extra_usage`) into `b`.
  Status make_storage(Buffer& b, std::size_t bytes, VkBufferUsageFlags extra_usage = 0);
  void write_lod_positions();
  void begin_scene_pass(VkCommandBuffer cmd, const TargetView& t, const DrawOptions& opt) const;
  void fill_push(gpu::DrawPush& pc, const TargetView& t, const Camera& camera, const DrawOptions& opt) const;

  // One level of detail on the GPU (engine/lod.h): cluster positions, triangle index buffer,
  // the shell of each triangle, emphasised edges between clusters, the worst node field
  // values per cluster and shell field values per triangle, the quality tally and markers,
  // bound through its own descriptor set.
  struct LodBuffers {
    Buffer positions, index, tri_shell, features, field, tri_field, markers, tally;
  };
  void destroy_lod_buffers(LodBuffers& l);
  static constexpr std::uint32_t kMaxLodSets = ShellLod::kMaxLevels;
  static constexpr VkShaderStageFlags kPushStages =
      VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT | VK_SHADER_STAGE_COMPUTE_BIT;
  const Context& ctx_;
  VkRenderPass pass_ = VK_NULL_HANDLE;  // not owned
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkDescriptorPool desc_pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  VkPipeline fill_ = VK_NULL_HANDLE;
  VkPipeline edge_ = VK_NULL_HANDLE;
  VkPipeline glyph_ = VK_NULL_HANDLE;
  VkPipeline glyph_comp_ = VK_NULL_HANDLE;
  VkPipeline feature_ = VK_NULL_HANDLE;
  VkPipeline nodes_hidden_ = VK_NULL_HANDLE, nodes_visible_ = VK_NULL_HANDLE;
  VkPipeline node_points_hidden_ = VK_NULL_HANDLE, node_points_visible_ = VK_NULL_HANDLE;
  float max_point_size_ = 1.0f;  // pixels; 1 without the largePoints feature (no sprites then)
  Buffer selected_;
  std::uint32_t selected_count_ = 0;
  std::vector<std::uint8_t> part_visible_;  // set_part_visibility(); empty = all shown
  bool parts_changed_ = false;              // the next update() uploads the topology again
  // Whether part index `p` is shown (parts past the mask, and the "no part" index, are).
  bool part_shown(std::uint32_t p) const { return p >= part_visible_.size() || part_visible_[p] != 0; }
  Buffer shell_quality_, glyphs_, glyph_draw_;
  bool has_flags_ = false;
  Buffer positions_, tri_index_, edge_nodes_, feature_edges_, shell_part_, part_color_;
  std::uint32_t interior_edges_ = 0, feature_edge_count_ = 0;
  static constexpr std::uint32_t kQueries = 5;  // start, after glyph compute, fill, edges, glyphs
  VkQueryPool queries_ = VK_NULL_HANDLE;
  Buffer field_;
  VkImage cmap_image_ = VK_NULL_HANDLE;
  VkDeviceMemory cmap_memory_ = VK_NULL_HANDLE;
  VkImageView cmap_view_ = VK_NULL_HANDLE;
  VkSampler cmap_sampler_ = VK_NULL_HANDLE;
  std::uint32_t shell_count_ = 0;
  std::size_t model_nodes_ = 0;
  const Model* model_ = nullptr;
  ShellLod lod_;
  std::vector<LodBuffers> lod_gpu_;
  std::vector<VkDescriptorSet> lod_sets_;  // kMaxLodSets, allocated with the pool
  Buffer dummy_;                           // bound where a set has nothing to bind
  Buffer exact_index_, exact_tri_shell_;   // draw_exact's culled shells
  mutable int last_level_ = 0;             // level of detail of the last record()
  mutable bool last_glyphs_ = false;       // whether the last record() drew glyphs
  glm::dvec3 box_lo_{0}, box_hi_{0};       // of the uploaded positions (level choice)
  Versions uploaded_{0, 0, 0};
  std::unique_ptr<OthersLayer> others_;  // solids, beams, springs, masses (renderer_others.cpp)
  std::size_t last_upload_bytes_ = 0;
  // show_positions(): the nodes drawn elsewhere than the model says, and what to restore.
  std::vector<std::uint32_t> overridden_;
  std::vector<std::vector<double>> lod_sums_before_;
  std::array<glm::dvec3, 2> box_before_{};
};

}  // namespace mw::engine
