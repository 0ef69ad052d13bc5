#include "engine/renderer.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <vector>

#include "engine/vk_check.h"
#include "shaders/shared.h"
// SPIR-V generated at build time (engine/CMakeLists.txt), one array per shader stage.
#include "edge.frag.h"
#include "edge.vert.h"
#include "feature.frag.h"
#include "feature.vert.h"
#include "glyph.frag.h"
#include "glyph.vert.h"
#include "glyphs.comp.h"
#include "nodes.frag.h"
#include "nodes.vert.h"
#include "nodes_point.frag.h"
#include "nodes_point.vert.h"
#include "shell.frag.h"
#include "shell.vert.h"

namespace mw::engine {

using gpu::DrawPush;
static_assert(sizeof(DrawPush) == 128, "DrawPush must match the GLSL layout and fit 128 bytes");
static_assert(offsetof(DrawPush, light_dir) == 64 && offsetof(DrawPush, edge_rgba) == 112 &&
                  offsetof(DrawPush, mode) == 116 && offsetof(DrawPush, threshold) == 124,
              "DrawPush offsets must match the GLSL layout");

std::array<float, 4> part_color(std::uint32_t part_index) {
  // Well-separated hues at moderate saturation (engineers' usual part palette look).
  static constexpr float kPalette[][3] = {
      {0.35f, 0.55f, 0.85f}, {0.90f, 0.55f, 0.25f}, {0.45f, 0.75f, 0.40f}, {0.80f, 0.35f, 0.40f},
      {0.60f, 0.45f, 0.80f}, {0.85f, 0.75f, 0.30f}, {0.35f, 0.75f, 0.75f}, {0.75f, 0.50f, 0.65f},
      {0.55f, 0.60f, 0.35f}, {0.50f, 0.50f, 0.55f}};
  const auto& c = kPalette[part_index % (sizeof(kPalette) / sizeof(kPalette[0]))];
  return {c[0], c[1], c[2], 1.0f};
}

namespace {


Result<VkShaderModule> make_module(VkDevice dev, const std::uint32_t* code, std::size_t bytes) {
  VkShaderModuleCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  ci.codeSize = bytes;
  ci.pCode = code;
  VkShaderModule m = VK_NULL_HANDLE;
  MW_VK_CHECK(vkCreateShaderModule(dev, &ci, nullptr, &m));
  return m;
}

}  // namespace

Result<std::unique_ptr<Renderer>> Renderer::create(const Context& ctx, VkRenderPass pass) {
  std::unique_ptr<Renderer> r(new Renderer(ctx));
  r->pass_ = pass;
  if (ctx.large_points()) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(ctx.physical_device(), &props);
    r->max_point_size_ = props.limits.pointSizeRange[1];
  }
  if (Status s = r->build_pipelines(pass); !s) return s.take_error();
  if (Status s = r->create_color_map_image(); !s) return s.take_error();
  Result<std::unique_ptr<OthersLayer>> others = OthersLayer::create(ctx, pass);
  if (!others) return others.take_error();
  r->others_ = std::move(*others);
  VkQueryPoolCreateInfo q{};
  q.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
  q.queryType = VK_QUERY_TYPE_TIMESTAMP;
  q.queryCount = kQueries;
  MW_VK_CHECK(vkCreateQueryPool(ctx.device(), &q, nullptr, &r->queries_));
  if (Status s = r->set_color_map(ColorMap::kRainbow); !s) return s.take_error();
  Result<Buffer> f = create_buffer(ctx, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);  // until set_field
  if (!f) return f.take_error();
  r->field_ = *f;
  const VkBufferUsageFlags su = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  for (Buffer* b : {&r->shell_quality_, &r->glyphs_, &r->edge_nodes_, &r->feature_edges_, &r->selected_, &r->dummy_}) {
    Result<Buffer> d = create_buffer(ctx, 16, su);
    if (!d) return d.take_error();
    *b = *d;
  }
  Result<Buffer> gd = create_buffer(
      ctx, 16, su | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  if (!gd) return gd.take_error();
  r->glyph_draw_ = *gd;
  std::memset(r->glyph_draw_.mapped, 0, 16);
  return r;
}

Status Renderer::build_pipelines(VkRenderPass pass) {
  const VkDevice dev = ctx_.device();
  VkDescriptorSetLayoutBinding b[MW_BINDING_COUNT]{};
  for (std::uint32_t i = 0; i < MW_BINDING_COUNT; ++i) {
    b[i].binding = i;
    b[i].descriptorType = i == MW_BINDING_COLORMAP ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER
                                                    : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    b[i].descriptorCount = 1;
    b[i].stageFlags = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT | VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo dl{};
  dl.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  dl.bindingCount = MW_BINDING_COUNT;
  dl.pBindings = b;
  MW_VK_CHECK(vkCreateDescriptorSetLayout(dev, &dl, nullptr, &set_layout_));
  VkPushConstantRange pcr{kPushStages, 0, sizeof(DrawPush)};
  VkPipelineLayoutCreateInfo pl{};
  pl.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &set_layout_;
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &pcr;
  MW_VK_CHECK(vkCreatePipelineLayout(dev, &pl, nullptr, &layout_));
  // The main set, one per level of detail and one for draw_exact.
  constexpr std::uint32_t kSets = 2 + kMaxLodSets;
  const VkDescriptorPoolSize ps[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, (MW_BINDING_COUNT - 1) * kSets},
                                     {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kSets}};
  VkDescriptorPoolCreateInfo dp{};
  dp.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  dp.maxSets = kSets;
  dp.poolSizeCount = 2;
  dp.pPoolSizes = ps;
  MW_VK_CHECK(vkCreateDescriptorPool(dev, &dp, nullptr, &desc_pool_));
  VkDescriptorSetAllocateInfo da{};
  da.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  da.descriptorPool = desc_pool_;
  da.descriptorSetCount = 1;
  da.pSetLayouts = &set_layout_;
  MW_VK_CHECK(vkAllocateDescriptorSets(dev, &da, &set_));
  lod_sets_.assign(kMaxLodSets + 1, VK_NULL_HANDLE);  // the last one is draw_exact's
  const std::vector<VkDescriptorSetLayout> layouts(lod_sets_.size(), set_layout_);
  da.descriptorSetCount = std::uint32_t(layouts.size());
  da.pSetLayouts = layouts.data();
  MW_VK_CHECK(vkAllocateDescriptorSets(dev, &da, lod_sets_.data()));

  Result<VkShaderModule> vs = make_module(dev, kShellVert, sizeof(kShellVert));
  Result<VkShaderModule> fs = make_module(dev, kShellFrag, sizeof(kShellFrag));
  Result<VkShaderModule> ev = make_module(dev, kEdgeVert, sizeof(kEdgeVert));
  Result<VkShaderModule> es = make_module(dev, kEdgeFrag, sizeof(kEdgeFrag));
  Result<VkShaderModule> lv = make_module(dev, kFeatureVert, sizeof(kFeatureVert));
  Result<VkShaderModule> lf = make_module(dev, kFeatureFrag, sizeof(kFeatureFrag));
  Result<VkShaderModule> gv = make_module(dev, kGlyphVert, sizeof(kGlyphVert));
  Result<VkShaderModule> gf = make_module(dev, kGlyphFrag, sizeof(kGlyphFrag));
  Result<VkShaderModule> gc = make_module(dev, kGlyphsComp, sizeof(kGlyphsComp));
  Result<VkShaderModule> nv = make_module(dev, kNodesVert, sizeof(kNodesVert));
  Result<VkShaderModule> nf = make_module(dev, kNodesFrag, sizeof(kNodesFrag));
  Result<VkShaderModule> pv = make_module(dev, kNodesPointVert, sizeof(kNodesPointVert));
  Result<VkShaderModule> pf = make_module(dev, kNodesPointFrag, sizeof(kNodesPointFrag));
  for (Result<VkShaderModule>* m : {&vs, &fs, &ev, &es, &lv, &lf, &gv, &gf, &gc, &nv, &nf, &pv, &pf})
    if (!*m) return m->take_error();

  // kind: 0 fill (triangles, depth write, ID write, pushed back), 1 interior edges (lines,
  // blended), 2 emphasised edges and 3 glyphs (triangles over the surface, no depth or ID write),
  // 4 selected nodes behind the surface (depth GREATER, blended), 5 selected nodes in front;
  // 6 and 7 the same as point sprites (large selections).
  auto make = [&](int kind, VkShaderModule vert, VkShaderModule frag, VkPipeline* out) -> Status {
    const bool fill = kind == 0, lines = kind == 1, hidden = kind == 4 || kind == 6,
               front_nodes = kind == 5 || kind == 7, points = kind >= 6;
    VkPipelineShaderStageCreateInfo st[2]{};
    st[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert,
             "main", nullptr};
    st[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, frag,
             "main", nullptr};
    VkPipelineVertexInputStateCreateInfo vi{};
    vi.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO;
    VkPipelineInputAssemblyStateCreateInfo ia{};
    ia.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO;
    ia.topology = lines    ? VK_PRIMITIVE_TOPOLOGY_LINE_LIST
                  : points ? VK_PRIMITIVE_TOPOLOGY_POINT_LIST
                           : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{};
    vp.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO;
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{};
    rs.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO;
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;  // shells are seen from both sides
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    // Push the surfaces back a little so the edges and glyphs on them win the depth test.
    rs.depthBiasEnable = fill ? VK_TRUE : VK_FALSE;
    rs.depthBiasConstantFactor = 1.0f;
    rs.depthBiasSlopeFactor = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{};
    ms.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO;
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{};
    ds.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO;
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = fill || front_nodes ? VK_TRUE : VK_FALSE;
    ds.depthCompareOp = hidden ? VK_COMPARE_OP_GREATER : VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState cb[2]{};
    cb[0].colorWriteMask = 0xF;
    if (lines || hidden) {  // faded edges, see-through nodes: alpha blending over the surface
      cb[0].blendEnable = VK_TRUE;
      cb[0].srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
      cb[0].dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
      cb[0].colorBlendOp = VK_BLEND_OP_ADD;
      cb[0].srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
      cb[0].dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      cb[0].alphaBlendOp = VK_BLEND_OP_ADD;
    }
    // Only the fill writes IDs: a pick names the shell under the pixel, not an edge or glyph.
    cb[1].colorWriteMask = fill ? VkColorComponentFlags{VK_COLOR_COMPONENT_R_BIT} : VkColorComponentFlags{0};
    VkPipelineColorBlendStateCreateInfo bs{};
    bs.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO;
    bs.attachmentCount = 2;
    bs.pAttachments = cb;
    const VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{};
    dy.sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO;
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;
    VkGraphicsPipelineCreateInfo gp{};
    gp.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO;
    gp.stageCount = 2;
    gp.pStages = st;
    gp.pVertexInputState = &vi;
    gp.pInputAssemblyState = &ia;
    gp.pViewportState = &vp;
    gp.pRasterizationState = &rs;
    gp.pMultisampleState = &ms;
    gp.pDepthStencilState = &ds;
    gp.pColorBlendState = &bs;
    gp.pDynamicState = &dy;
    gp.layout = layout_;
    gp.renderPass = pass;
    MW_VK_CHECK(vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &gp, nullptr, out));
    return ok_status();
  };
  Status s2 = make(0, *vs, *fs, &fill_);
  if (s2) s2 = make(1, *ev, *es, &edge_);
  if (s2) s2 = make(2, *lv, *lf, &feature_);
  if (s2) s2 = make(3, *gv, *gf, &glyph_);
  if (s2) s2 = make(4, *nv, *nf, &nodes_hidden_);
  if (s2) s2 = make(5, *nv, *nf, &nodes_visible_);
  if (s2) s2 = make(6, *pv, *pf, &node_points_hidden_);
  if (s2) s2 = make(7, *pv, *pf, &node_points_visible_);
  if (s2) {
    VkComputePipelineCreateInfo cp{};
    cp.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    cp.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, *gc,
                "main", nullptr};
    cp.layout = layout_;
    const VkResult vr = vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &cp, nullptr, &glyph_comp_);
    if (vr != VK_SUCCESS) s2 = vk_error("vkCreateComputePipelines", __FILE__, __LINE__, vr);
  }
  for (VkShaderModule m : {*vs, *fs, *ev, *es, *lv, *lf, *gv, *gf, *gc, *nv, *nf, *pv, *pf})
    vkDestroyShaderModule(dev, m, nullptr);
  return s2;
}

Renderer::~Renderer() {
  const VkDevice dev = ctx_.device();
  vkDeviceWaitIdle(dev);
  for (Buffer* b : {&positions_, &tri_index_, &edge_nodes_, &feature_edges_, &shell_part_, &part_color_, &field_,
                    &shell_quality_, &glyphs_, &glyph_draw_, &selected_, &dummy_, &exact_index_, &exact_tri_shell_})
    destroy_buffer(ctx_, *b);
  for (LodBuffers& l : lod_gpu_) destroy_lod_buffers(l);
  if (glyph_) vkDestroyPipeline(dev, glyph_, nullptr);
  if (nodes_hidden_) vkDestroyPipeline(dev, nodes_hidden_, nullptr);
  if (nodes_visible_) vkDestroyPipeline(dev, nodes_visible_, nullptr);
  if (node_points_hidden_) vkDestroyPipeline(dev, node_points_hidden_, nullptr);
  if (node_points_visible_) vkDestroyPipeline(dev, node_points_visible_, nullptr);
  if (feature_) vkDestroyPipeline(dev, feature_, nullptr);
  if (glyph_comp_) vkDestroyPipeline(dev, glyph_comp_, nullptr);
  if (queries_) vkDestroyQueryPool(dev, queries_, nullptr);
  if (cmap_sampler_) vkDestroySampler(dev, cmap_sampler_, nullptr);
  if (cmap_view_) vkDestroyImageView(dev, cmap_view_, nullptr);
  if (cmap_image_) vkDestroyImage(dev, cmap_image_, nullptr);
  if (cmap_memory_) vkFreeMemory(dev, cmap_memory_, nullptr);
  if (fill_) vkDestroyPipeline(dev, fill_, nullptr);
  if (edge_) vkDestroyPipeline(dev, edge_, nullptr);
  if (desc_pool_) vkDestroyDescriptorPool(dev, desc_pool_, nullptr);
  if (layout_) vkDestroyPipelineLayout(dev, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
}

Status Renderer::make_storage(Buffer& b, std::size_t bytes, VkBufferUsageFlags extra_usage) {
  Result<Buffer> r = create_buffer(ctx_, std::max<std::size_t>(bytes, 16), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | extra_usage);
  if (!r) return r.take_error();
  b = *r;
  return ok_status();
}

Status Renderer::upload_topology(const Model& model, const Topology& topology,
                                 std::span<const std::uint8_t> edge_bits) {
  vkDeviceWaitIdle(ctx_.device());
  for (Buffer* b : {&positions_, &tri_index_, &edge_nodes_, &feature_edges_, &shell_part_, &part_color_})
    destroy_buffer(ctx_, *b);
  const std::size_t ns = model.shells.size(), nn = model.nodes.size();
  const std::size_t ne = topology.edge_nodes.size();
  // Edge classes: features::FeatureEdge bits when given, else what the topology alone knows.
  std::vector<std::uint8_t> cls(ne, 0);
  if (edge_bits.size() == ne) {
    for (std::size_t e = 0; e < ne; ++e) {
      const std::uint8_t b = edge_bits[e];
      cls[e] = (b & 2u) ? MW_EDGE_NON_MANIFOLD : (b & 1u) ? MW_EDGE_FREE : (b & (4u | 8u)) ? MW_EDGE_FEATURE : 0;
    }
  } else {
    for (std::uint32_t e : topology.boundary_edges) cls[e] = MW_EDGE_FREE;
    for (std::uint32_t e : topology.non_manifold_edges) cls[e] = MW_EDGE_NON_MANIFOLD;
  }
  // Edges only hidden parts' shells use are not drawn (kHiddenEdge; the topology has no deleted shells).
  constexpr std::uint8_t kHiddenEdge = 0xFF;
  if (!part_visible_.empty() && topology.edge_shells.rows() == ne) {
    for (std::size_t e = 0; e < ne; ++e) {
      bool shown = false;
      for (std::uint32_t s : topology.edge_shells.row(e))
        shown = shown || (s < model.shells.part.size() && part_shown(model.shells.part[s]));
      if (!shown) cls[e] = kHiddenEdge;
    }
  }
  std::size_t nf = 0, nh = 0;
  for (std::uint8_t c : cls) nf += c != 0 && c != kHiddenEdge, nh += c == kHiddenEdge;
  auto mk = [&](Buffer& b, std::size_t bytes, VkBufferUsageFlags extra = 0) { return make_storage(b, bytes, extra); };
  if (Status s = mk(positions_, nn * 3 * sizeof(float)); !s) return s;
  if (Status s = mk(tri_index_, ns * MW_VERTS_PER_SHELL_FILL * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT); !s)
    return s;
  if (Status s = mk(edge_nodes_, (ne - nf - nh) * 2 * sizeof(std::uint32_t)); !s) return s;
  if (Status s = mk(feature_edges_, nf * 4 * sizeof(std::uint32_t)); !s) return s;
  if (Status s = mk(shell_part_, ns * sizeof(std::uint32_t)); !s) return s;
  if (Status s = mk(part_color_, (model.parts.size() + 1) * 4 * sizeof(float)); !s) return s;

  auto* tri = static_cast<std::uint32_t*>(tri_index_.mapped);
  auto* part = static_cast<std::uint32_t*>(shell_part_.mapped);
  for (std::size_t e = 0; e < ns; ++e) {
    const auto& n = model.shells.nodes[e];
    const std::uint32_t p = e < model.shells.part.size() ? model.shells.part[e] : 0;
    part[e] = p < model.parts.size() ? p : static_cast<std::uint32_t>(model.parts.size());
    // A deleted shell, or one of a hidden part, collapses to node n0: zero-area triangles draw nothing.
    const bool deleted = (model.shells.flags.size() == ns && (model.shells.flags[e] & kShellDeleted)) || !part_shown(part[e]);
    const std::array<std::uint32_t, 4> m = deleted ? std::array<std::uint32_t, 4>{n[0], n[0], n[0], n[0]} : n;
    const std::uint32_t t[6] = {m[0], m[1], m[2], m[0], m[2], m[3]};  // tria: 2nd is degenerate
    std::memcpy(tri + 6 * e, t, sizeof(t));
  }
  auto* plain = static_cast<std::uint32_t*>(edge_nodes_.mapped);
  auto* emph = static_cast<std::uint32_t*>(feature_edges_.mapped);
  std::size_t ip = 0, ie = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    const auto& en = topology.edge_nodes[e];
    if (cls[e] == kHiddenEdge) continue;
    if (cls[e] == 0) {
      plain[2 * ip] = en[0];
      plain[2 * ip + 1] = en[1];
      ++ip;
    } else {
      const std::uint32_t v[4] = {en[0], en[1], cls[e], 0};
      std::memcpy(emph + 4 * ie, v, sizeof(v));
      ++ie;
    }
  }
  interior_edges_ = static_cast<std::uint32_t>(ip);
  feature_edge_count_ = static_cast<std::uint32_t>(ie);
  auto* col = static_cast<float*>(part_color_.mapped);
  for (std::size_t p = 0; p <= model.parts.size(); ++p) {
    const auto c = part_color(static_cast<std::uint32_t>(p));
    std::memcpy(col + 4 * p, c.data(), sizeof(c));
  }
  shell_count_ = static_cast<std::uint32_t>(ns);
  model_nodes_ = nn;
  has_flags_ = false;  // masks of the old topology no longer apply
  selected_count_ = 0;  // so do node indices
  write_descriptors();
  return ok_status();
}

void Renderer::upload_positions(const Model& model) {
  // Float copies derived from the double truth (never written back).
  auto* p = static_cast<float*>(positions_.mapped);
  const std::size_t nn = model.nodes.size();
  for (std::size_t i = 0; i < nn; ++i) {
    p[3 * i] = static_cast<float>(model.nodes.x[i]);
    p[3 * i + 1] = static_cast<float>(model.nodes.y[i]);
    p[3 * i + 2] = static_cast<float>(model.nodes.z[i]);
  }
  const BoundingBox box = model.bounding_box();
  box_lo_ = box.empty ? glm::dvec3(0) : glm::dvec3(box.min[0], box.min[1], box.min[2]);
  box_hi_ = box.empty ? glm::dvec3(0) : glm::dvec3(box.max[0], box.max[1], box.max[2]);
}

void Renderer::write_descriptors() {
  static_assert(MW_BINDING_COLORMAP == 6 && MW_BINDING_COUNT == 15, "binding table below");
  // `level`: 0 the main set, k a level of detail, kMaxLodSets + 1 draw_exact's set.
  auto write = [&](VkDescriptorSet set, std::uint32_t level) {
    const LodBuffers* l = level >= 1 && level <= lod_gpu_.size() ? &lod_gpu_[level - 1] : nullptr;
    const bool exact = level == kMaxLodSets + 1;
    const Buffer* bufs[MW_BINDING_COUNT] = {
        l ? &l->positions : &positions_, l ? &l->index : &tri_index_, &edge_nodes_, &shell_part_, &part_color_,
        &field_, nullptr, l ? &l->tally : &shell_quality_, l ? &l->markers : &glyphs_, &glyph_draw_,
        l ? &l->features : &feature_edges_, &selected_,
        l ? &l->tri_shell : exact && exact_tri_shell_.buffer ? &exact_tri_shell_ : &dummy_,
        l ? &l->field : &dummy_, l ? &l->tri_field : &dummy_};
    VkDescriptorBufferInfo info[MW_BINDING_COUNT];
    VkWriteDescriptorSet w[MW_BINDING_COUNT]{};
    for (std::uint32_t i = 0; i < MW_BINDING_COUNT; ++i) {
      w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      w[i].dstSet = set;
      w[i].dstBinding = i;
      w[i].descriptorCount = 1;
      w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      if (bufs[i] != nullptr) {
        info[i] = {bufs[i]->buffer, 0, VK_WHOLE_SIZE};
        w[i].pBufferInfo = &info[i];
      }
    }
    const VkDescriptorImageInfo img{cmap_sampler_, cmap_view_, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    w[MW_BINDING_COLORMAP].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w[MW_BINDING_COLORMAP].pImageInfo = &img;
    vkUpdateDescriptorSets(ctx_.device(), MW_BINDING_COUNT, w, 0, nullptr);
  };
  if (positions_.buffer == VK_NULL_HANDLE) return;  // nothing uploaded yet
  write(set_, 0);
  for (std::uint32_t k = 1; k <= lod_gpu_.size(); ++k) write(lod_sets_[k - 1], k);
  write(lod_sets_[kMaxLodSets], kMaxLodSets + 1);
}

Status Renderer::update(const Model& model, const Topology& topology, std::span<const std::uint8_t> edge_bits) {
  const Versions& v = model.versions();
  bool new_topology = false;
  if (model_ != &model || v.topology != uploaded_.topology || parts_changed_) {
    parts_changed_ = false;
    if (Status s = upload_topology(model, topology, edge_bits); !s) return s;
    uploaded_.positions = 0;
    new_topology = true;
  }
  last_upload_bytes_ = 0;
  if (v.positions != uploaded_.positions) {
    vkDeviceWaitIdle(ctx_.device());  // buffers are host-mapped: no frame may still read them
    upload_positions(model);
    overridden_.clear();  // a compare view's positions are gone with the upload
    lod_sums_before_.clear();
    last_upload_bytes_ = model.nodes.size() * 3 * sizeof(float);
    if (new_topology) {
      // Levels of detail are clustered from the positions of the first upload; later moves
      // only move the cluster means.
      if (Status s = upload_lod(); !s) return s;
      write_descriptors();
    } else if (!lod_gpu_.empty()) {
      lod_.compute_positions({static_cast<const float*>(positions_.mapped), model.nodes.size() * 3});
      write_lod_positions();
    }
  }
  model_ = &model;
  uploaded_ = v;
  return others_->update(model);
}

Result<std::size_t> Renderer::update_moved(const Model& model, const Topology& topology,
                                           std::span<const std::uint32_t> moved_nodes) {
  const Versions& v = model.versions();
  if (model_ != &model || v.topology != uploaded_.topology || !overridden_.empty()) {
    // A new model or topology, or a compare view's positions still shown: every position.
    if (Status s = update(model, topology); !s) return s.take_error();
    return last_upload_bytes_;
  }
  last_upload_bytes_ = 0;
  if (v.positions == uploaded_.positions) return std::size_t{0};
  vkDeviceWaitIdle(ctx_.device());
  write_node_positions(model.nodes.x, model.nodes.y, model.nodes.z, moved_nodes);
  last_upload_bytes_ = moved_nodes.size() * 3 * sizeof(float);
  uploaded_ = v;
  if (Status s = others_->update(model); !s) return s.take_error();  // solids sharing moved nodes
  return last_upload_bytes_;
}

void Renderer::write_node_positions(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                                    std::span<const std::uint32_t> nodes) {
  auto* p = static_cast<float*>(positions_.mapped);
  const std::size_t nn = std::min({model_nodes_, x.size(), y.size(), z.size()});
  std::vector<std::uint32_t> lod_nodes;
  std::vector<float> old_xyz, new_xyz;
  const bool lod = !lod_gpu_.empty();
  for (std::uint32_t i : nodes) {
    if (i >= nn) continue;
    const float q[3] = {static_cast<float>(x[i]), static_cast<float>(y[i]), static_cast<float>(z[i])};
    if (lod) {
      lod_nodes.push_back(i);
      old_xyz.insert(old_xyz.end(), p + 3 * i, p + 3 * i + 3);
      new_xyz.insert(new_xyz.end(), q, q + 3);
    }
    std::memcpy(p + 3 * i, q, sizeof(q));
    for (int a = 0; a < 3; ++a) {
      box_lo_[a] = std::min(box_lo_[a], double(q[a]));
      box_hi_[a] = std::max(box_hi_[a], double(q[a]));
    }
  }
  if (lod) {  // move the means of the clusters the nodes belong to, on every level
    std::vector<std::vector<std::uint32_t>> touched;
    lod_.move_nodes(lod_nodes, old_xyz, new_xyz, touched);
    for (std::size_t k = 0; k < lod_gpu_.size(); ++k) {
      auto* lp = static_cast<float*>(lod_gpu_[k].positions.mapped);
      for (std::uint32_t c : touched[k]) lod_.mean(int(k) + 1, c, lp + 3 * c);
    }
  }
}

Result<std::size_t> Renderer::show_positions(std::span<const double> x, std::span<const double> y,
                                             std::span<const double> z, std::span<const std::uint32_t> nodes) {
  if (model_ == nullptr || x.size() != model_nodes_ || y.size() != x.size() || z.size() != x.size())
    return make_error(ErrorCode::kInvalidArgument,
                      "compare positions: " + std::to_string(x.size()) + " nodes given for a model of " +
                          std::to_string(model_nodes_));
  vkDeviceWaitIdle(ctx_.device());  // host-mapped: no frame may still read the old positions
  if (overridden_.empty()) {
    // Kept so that show_model_positions() gives the means back bit for bit (moving nodes there
    // and back through move_nodes' sums need not round to the same doubles).
    lod_sums_before_ = lod_.sums();
    box_before_ = {box_lo_, box_hi_};
  }
  write_node_positions(x, y, z, nodes);
  overridden_.insert(overridden_.end(), nodes.begin(), nodes.end());
  if (Status s = others_->show_positions(x, y, z); !s) return s.take_error();
  return nodes.size() * 3 * sizeof(float);
}

Result<std::size_t> Renderer::show_model_positions() {
  if (overridden_.empty()) return std::size_t{0};
  vkDeviceWaitIdle(ctx_.device());
  std::sort(overridden_.begin(), overridden_.end());
  overridden_.erase(std::unique(overridden_.begin(), overridden_.end()), overridden_.end());
  auto* p = static_cast<float*>(positions_.mapped);
  const Nodes& n = model_->nodes;
  const std::size_t nn = std::min(model_nodes_, n.size());  // the model may have changed since
  for (std::uint32_t i : overridden_) {
    if (i >= nn) continue;
    p[3 * i] = static_cast<float>(n.x[i]);
    p[3 * i + 1] = static_cast<float>(n.y[i]);
    p[3 * i + 2] = static_cast<float>(n.z[i]);
  }
  if (!lod_gpu_.empty()) {
    lod_.restore_sums(std::move(lod_sums_before_));
    write_lod_positions();
  }
  box_lo_ = box_before_[0], box_hi_ = box_before_[1];
  const std::size_t bytes = overridden_.size() * 3 * sizeof(float);
  overridden_.clear();
  lod_sums_before_.clear();
  if (Status s = others_->show_positions(n.x, n.y, n.z); !s) return s.take_error();
  return bytes;
}

void Renderer::fill_push(DrawPush& pc, const TargetView& t, const Camera& camera, const DrawOptions& opt) const {
  pc.view_proj = glm::mat4(camera.view_projection(double(t.width) / double(t.height)));
  // Headlight from above the viewer's shoulder, fixed to the camera.
  const glm::dvec3 right = glm::normalize(glm::cross(camera.forward, camera.up));
  const glm::dvec3 light = glm::normalize(-camera.forward + 0.4 * camera.up + 0.3 * right);
  pc.light_dir = glm::vec4(glm::vec3(light), opt.field.range_min);
  pc.eye = glm::vec4(glm::vec3(camera.eye()), camera.perspective ? 1.0f : 0.0f);
  pc.view_dir = glm::vec4(glm::vec3(camera.forward), opt.field.range_max);
  pc.field_kind = opt.field.location == FieldLocation::kNode    ? MW_FIELD_NODE
                  : opt.field.location == FieldLocation::kShell ? MW_FIELD_SHELL
                                                                : MW_FIELD_NONE;
  if (opt.field.hide_below) pc.field_kind |= MW_FIELD_HIDE_BELOW;
  if (opt.field.low_is_worse) pc.field_kind |= MW_FIELD_LOW_WORSE;
  if (opt.field.alert_marked) pc.field_kind |= MW_FIELD_ALERT_MARKED;
  pc.threshold = opt.field.threshold;
  std::uint32_t rgba = 0;
  for (int i = 0; i < 4; ++i)
    rgba |= std::uint32_t(std::lround(std::clamp(opt.edge_color[i], 0.0f, 1.0f) * 255.0f)) << (8 * i);
  pc.edge_rgba = rgba;
}

void Renderer::begin_scene_pass(VkCommandBuffer cmd, const TargetView& t, const DrawOptions& opt) const {
  VkClearValue clear[3]{};  // colour: the background; ID: 0 (nothing); depth: far
  std::memcpy(clear[0].color.float32, opt.background.data(), sizeof(float) * 4);
  clear[1].color.uint32[0] = 0;
  clear[2].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo rb{};
  rb.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
  rb.renderPass = pass_;
  rb.framebuffer = t.framebuffer;
  rb.renderArea = {{0, 0}, {t.width, t.height}};
  rb.clearValueCount = 3;
  rb.pClearValues = clear;
  vkCmdBeginRenderPass(cmd, &rb, VK_SUBPASS_CONTENTS_INLINE);
}

void Renderer::record(VkCommandBuffer cmd, const TargetView& t, const Camera& camera,
                      const DrawOptions& opt) const {
  vkCmdResetQueryPool(cmd, queries_, 0, kQueries);
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, 0);
  const bool glyphs = opt.glyphs && has_flags_ && shell_count_ > 0;
  // A level of detail replaces the fill, the sub-pixel wireframe and the per-shell glyphs.
  const int level = lod_level(camera, t.width, t.height, opt);
  const LodBuffers* lod = level > 0 ? &lod_gpu_[std::size_t(level - 1)] : nullptr;
  const VkDescriptorSet lod_set = lod ? lod_sets_[std::size_t(level - 1)] : VK_NULL_HANDLE;
  last_level_ = level;
  last_glyphs_ = glyphs;
  if (glyphs) {
    // Reset the indirect command {vertexCount 0, instanceCount 1}, then let glyphs.comp fill it.
    const std::uint32_t init[4] = {0, 1, 0, 0};
    vkCmdUpdateBuffer(cmd, glyph_draw_.buffer, 0, sizeof(init), init);
    VkMemoryBarrier mb{};
    mb.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
    mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &mb, 0,
                         nullptr, 0, nullptr);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, glyph_comp_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, lod ? &lod_set : &set_, 0, nullptr);
    DrawPush cp{};
    // Under a level of detail one invocation per cluster writes its marker.
    const std::uint32_t items = lod ? lod_.levels()[std::size_t(level - 1)].clusters() : shell_count_;
    cp.mode = lod ? MW_MODE_GLYPH_LOD : MW_MODE_GLYPH;
    cp.edge_rgba = items;  // the dispatch reads the item count from here
    vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(cp), &cp);
    const std::uint32_t groups = (items + MW_GLYPH_WORKGROUP - 1) / MW_GLYPH_WORKGROUP;
    const std::uint32_t gx = std::min<std::uint32_t>(groups, 65535);
    vkCmdDispatch(cmd, gx, (groups + gx - 1) / gx, 1);
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT, 0, 1, &mb, 0,
                         nullptr, 0, nullptr);
  }
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 1);
  begin_scene_pass(cmd, t, opt);
  const bool draw_any = shell_count_ > 0;
  DrawPush pc{};
  if (draw_any) {
    const VkViewport vp{0, 0, float(t.width), float(t.height), 0, 1};
    const VkRect2D sc{{0, 0}, {t.width, t.height}};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
    fill_push(pc, t, camera, opt);
    if (opt.shaded && lod) {
      DrawPush lp = pc;
      lp.mode = MW_MODE_FILL;
      lp.field_kind |= MW_FIELD_LOD;
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &lod_set, 0, nullptr);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fill_);
      vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(lp), &lp);
      vkCmdBindIndexBuffer(cmd, lod->index.buffer, 0, VK_INDEX_TYPE_UINT32);
      vkCmdDrawIndexed(cmd, std::uint32_t(lod_.levels()[std::size_t(level - 1)].tris.size()), 1, 0, 0, 0);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
    } else if (opt.shaded) {
      pc.mode = MW_MODE_FILL;
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fill_);
      vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(pc), &pc);
      vkCmdBindIndexBuffer(cmd, tri_index_.buffer, 0, VK_INDEX_TYPE_UINT32);
      vkCmdDrawIndexed(cmd, shell_count_ * MW_VERTS_PER_SHELL_FILL, 1, 0, 0, 0);
    }
  }
  if (others_->drawn()) {  // solid faces, segments, points (renderer_others.cpp), in the fill's depth
    DrawPush op{};
    fill_push(op, t, camera, opt);
    others_->record(cmd, t, op, {opt.edges, opt.edge_min_pixels, opt.line_width_pixels, 3.5f, op.edge_rgba});
    if (draw_any) vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
  }
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 2);
  if (draw_any) {
    // The edge, feature and glyph modes read the screen from light_dir (shaders/shared.h).
    pc.light_dir = glm::vec4(float(t.width), float(t.height), opt.line_width_pixels, opt.edge_min_pixels);
    if (opt.edges && interior_edges_ > 0 && !lod) {
      pc.mode = MW_MODE_EDGE;
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, edge_);
      vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(pc), &pc);
      vkCmdDraw(cmd, interior_edges_ * MW_VERTS_PER_EDGE, 1, 0, 0);
    }
    const std::uint32_t features =
        lod ? std::uint32_t(lod_.levels()[std::size_t(level - 1)].features.size() / 4) : feature_edge_count_;
    if (opt.features && features > 0) {
      pc.mode = MW_MODE_FEATURE;
      if (lod) vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &lod_set, 0, nullptr);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, feature_);
      vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(pc), &pc);
      vkCmdDraw(cmd, features * MW_VERTS_PER_FEATURE_EDGE, 1, 0, 0);
      if (lod) vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
    }
  }
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 3);
  if (draw_any && glyphs && lod) {
    DrawPush mp = pc;
    mp.mode = MW_MODE_GLYPH_LOD;
    mp.light_dir.z = opt.marker_radius_pixels;
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &lod_set, 0, nullptr);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, glyph_);
    vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(mp), &mp);
    vkCmdDrawIndirect(cmd, glyph_draw_.buffer, 0, 1, sizeof(VkDrawIndirectCommand));
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
  } else if (draw_any && glyphs) {
    pc.mode = MW_MODE_GLYPH;
    pc.light_dir.w = opt.glyph_min_pixels;  // the glyph mode reads its minimum size here
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, glyph_);
    vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(pc), &pc);
    vkCmdDrawIndirect(cmd, glyph_draw_.buffer, 0, 1, sizeof(VkDrawIndirectCommand));
  }
  if (draw_any && opt.selection && selected_count_ > 0) {
    pc.mode = MW_MODE_NODES;
    pc.light_dir.z = opt.node_radius_pixels;
    // Many selected nodes: one point sprite each instead of a 24-vertex octahedron (issue #16:
    // 50,000 octahedra cost more than the rest of the frame). Small selections keep the
    // octahedra, so their pictures stay as they were.
    const bool sprites = selected_count_ >= opt.node_sprite_threshold && max_point_size_ > 1.0f;
    if (sprites) pc.light_dir.z = std::min(opt.node_radius_pixels, 0.5f * max_point_size_);
    const std::uint32_t counts = sprites ? selected_count_ : selected_count_ * MW_VERTS_PER_OCTAHEDRON;
    pc.edge_rgba = 0x59u << 24;  // behind the surface: 35 % opaque
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, sprites ? node_points_hidden_ : nodes_hidden_);
    vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(pc), &pc);
    vkCmdDraw(cmd, counts, 1, 0, 0);
    pc.edge_rgba = 0xFFu << 24;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, sprites ? node_points_visible_ : nodes_visible_);
    vkCmdPushConstants(cmd, layout_, kPushStages, 0, sizeof(pc), &pc);
    vkCmdDraw(cmd, counts, 1, 0, 0);
  }
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 4);
  vkCmdEndRenderPass(cmd);
}

Result<Renderer::PassTimes> Renderer::last_pass_times() const {
  std::uint64_t t[kQueries] = {};
  MW_VK_CHECK(vkGetQueryPoolResults(ctx_.device(), queries_, 0, kQueries, sizeof(t), t, sizeof(std::uint64_t),
                                    VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const double ns = ctx_.timestamp_period_ns();
  auto ms = [&](int a, int b) { return double(t[b] - t[a]) * ns * 1e-6; };
  PassTimes p;
  p.glyph_compute_ms = ms(0, 1);
  p.fill_ms = ms(1, 2);
  p.edge_ms = ms(2, 3);
  p.glyph_ms = ms(3, 4);
  p.total_ms = ms(0, 4);
  return p;
}

Status Renderer::create_color_map_image() {
  const VkDevice dev = ctx_.device();
  VkImageCreateInfo ici{};
  ici.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
  ici.imageType = VK_IMAGE_TYPE_1D;
  ici.format = VK_FORMAT_R8G8B8A8_UNORM;
  ici.extent = {MW_COLORMAP_TEXELS, 1, 1};
  ici.mipLevels = 1;
  ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  MW_VK_CHECK(vkCreateImage(dev, &ici, nullptr, &cmap_image_));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(dev, cmap_image_, &req);
  VkMemoryAllocateInfo mai{};
  mai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = ctx_.find_memory_type(req.memoryTypeBits, 0);
  MW_VK_CHECK(vkAllocateMemory(dev, &mai, nullptr, &cmap_memory_));
  MW_VK_CHECK(vkBindImageMemory(dev, cmap_image_, cmap_memory_, 0));
  VkImageViewCreateInfo vci{};
  vci.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
  vci.image = cmap_image_;
  vci.viewType = VK_IMAGE_VIEW_TYPE_1D;
  vci.format = VK_FORMAT_R8G8B8A8_UNORM;
  vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  MW_VK_CHECK(vkCreateImageView(dev, &vci, nullptr, &cmap_view_));
  VkSamplerCreateInfo sci{};
  sci.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO;
  sci.magFilter = VK_FILTER_LINEAR;
  sci.minFilter = VK_FILTER_LINEAR;
  sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  MW_VK_CHECK(vkCreateSampler(dev, &sci, nullptr, &cmap_sampler_));
  return ok_status();
}

namespace {
void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                   VkAccessFlags src_access, VkAccessFlags dst_access, VkPipelineStageFlags src,
                   VkPipelineStageFlags dst) {
  VkImageMemoryBarrier b{};
  b.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, src, dst, 0, 0, nullptr, 0, nullptr, 1, &b);
}
}  // namespace

Status Renderer::set_color_map(ColorMap map) {
  const std::vector<std::uint8_t> texels = color_map_texels(map, MW_COLORMAP_TEXELS);
  Result<Buffer> staging = create_buffer(ctx_, texels.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
  if (!staging) return staging.take_error();
  std::memcpy(staging->mapped, texels.data(), texels.size());
  vkDeviceWaitIdle(ctx_.device());
  Status s = ctx_.submit_and_wait([&](VkCommandBuffer cmd) {
    image_barrier(cmd, cmap_image_, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                  VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {MW_COLORMAP_TEXELS, 1, 1};
    vkCmdCopyBufferToImage(cmd, staging->buffer, cmap_image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    image_barrier(cmd, cmap_image_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT);
  });
  destroy_buffer(ctx_, *staging);
  return s;
}

Result<std::vector<std::uint8_t>> Renderer::read_color_map() const {
  const std::size_t bytes = MW_COLORMAP_TEXELS * 4;
  Result<Buffer> buf = create_buffer(ctx_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  if (!buf) return buf.take_error();
  Status s = ctx_.submit_and_wait([&](VkCommandBuffer cmd) {
    image_barrier(cmd, cmap_image_, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_ACCESS_SHADER_READ_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                  VK_PIPELINE_STAGE_TRANSFER_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {MW_COLORMAP_TEXELS, 1, 1};
    vkCmdCopyImageToBuffer(cmd, cmap_image_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf->buffer, 1, &region);
    image_barrier(cmd, cmap_image_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_ACCESS_TRANSFER_READ_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT);
  });
  std::vector<std::uint8_t> out;
  if (s) out.assign(static_cast<const std::uint8_t*>(buf->mapped), static_cast<const std::uint8_t*>(buf->mapped) + bytes);
  destroy_buffer(ctx_, *buf);
  if (!s) return s.take_error();
  return out;
}

void Renderer::set_part_visibility(std::span<const std::uint8_t> visible) {
  // All shown is kept as empty, so that the common case costs no lookups at upload.
  const bool all = std::all_of(visible.begin(), visible.end(), [](std::uint8_t b) { return b != 0; });
  std::vector<std::uint8_t> want = all ? std::vector<std::uint8_t>{} : std::vector<std::uint8_t>(visible.begin(), visible.end());
  if (want == part_visible_) return;
  part_visible_ = std::move(want);
  parts_changed_ = true;
}

Status Renderer::set_quality(std::span<const std::uint32_t> failed, std::span<const std::uint32_t> warned,
                             std::span<const std::uint8_t> shape) {
  assert(model_ != nullptr && failed.size() == model_->shells.size() && warned.size() == failed.size());
  assert(shape.empty() || shape.size() == failed.size());
  vkDeviceWaitIdle(ctx_.device());
  const std::size_t ns = failed.size();
  // Hidden parts show no glyphs (nor level-of-detail markers): their masks are taken as clear.
  std::vector<std::uint32_t> shown_failed, shown_warned;
  if (!part_visible_.empty()) {
    shown_failed.assign(failed.begin(), failed.end());
    shown_warned.assign(warned.begin(), warned.end());
    for (std::size_t e = 0; e < ns && e < model_->shells.part.size(); ++e)
      if (!part_shown(model_->shells.part[e])) shown_failed[e] = shown_warned[e] = 0;
    failed = shown_failed;
    warned = shown_warned;
  }
  std::size_t glyph_count = 0;
  for (std::size_t e = 0; e < ns; ++e) glyph_count += std::size_t(std::popcount(failed[e] | warned[e]));
  const VkBufferUsageFlags su = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  if (shell_quality_.size < std::max<std::size_t>(ns * 16, 16)) {
    destroy_buffer(ctx_, shell_quality_);
    Result<Buffer> f = create_buffer(ctx_, std::max<std::size_t>(ns * 16, 16), su);
    if (!f) return f.take_error();
    shell_quality_ = *f;
  }
  auto* q = static_cast<std::uint32_t*>(shell_quality_.mapped);
  for (std::size_t e = 0; e < ns; ++e) {
    q[4 * e] = failed[e];
    q[4 * e + 1] = warned[e] & ~failed[e];  // one glyph per criterion, in its worst severity
    q[4 * e + 2] = shape.empty() ? 0u : shape[e];
    q[4 * e + 3] = 0;
  }
  // Exactly as many glyph slots as bits set (the compute pass writes one per bit).
  const std::size_t glyph_bytes = std::max<std::size_t>(glyph_count * 2 * sizeof(std::uint32_t), 16);
  if (glyphs_.size < glyph_bytes) {
    destroy_buffer(ctx_, glyphs_);
    Result<Buffer> g = create_buffer(ctx_, glyph_bytes, su);
    if (!g) return g.take_error();
    glyphs_ = *g;
  }

  tally_lod_quality(failed, warned);
  has_flags_ = true;
  write_descriptors();
  return ok_status();
}

Status Renderer::set_selected_nodes(std::span<const std::uint32_t> nodes) {
  assert(model_ != nullptr);
  vkDeviceWaitIdle(ctx_.device());
  const std::size_t bytes = std::max<std::size_t>(nodes.size_bytes(), 16);
  if (selected_.size < bytes) {
    destroy_buffer(ctx_, selected_);
    Result<Buffer> b = create_buffer(ctx_, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    if (!b) return b.take_error();
    selected_ = *b;
  }
  auto* dst = static_cast<std::uint32_t*>(selected_.mapped);
  std::uint32_t n = 0;
  for (std::uint32_t i : nodes)
    if (i < model_->nodes.size()) dst[n++] = i;  // indices of another model are dropped
  selected_count_ = n;
  write_descriptors();
  return ok_status();
}

std::uint32_t Renderer::last_glyph_count() const {
  if (!last_glyphs_) return 0;
  return static_cast<const std::uint32_t*>(glyph_draw_.mapped)[0] /
         (last_level_ > 0 ? MW_VERTS_PER_MARKER : MW_VERTS_PER_GLYPH);
}

Status Renderer::set_field(std::span<const float> values) {
  assert(model_ != nullptr);
  assert(values.size() == model_->nodes.size() || values.size() == model_->shells.size());
  vkDeviceWaitIdle(ctx_.device());
  if (field_.size < values.size_bytes()) {
    destroy_buffer(ctx_, field_);
    Result<Buffer> f = create_buffer(ctx_, values.size_bytes(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    if (!f) return f.take_error();
    field_ = *f;
  }
  std::memcpy(field_.mapped, values.data(), values.size_bytes());
  update_lod_field(values);
  write_descriptors();
  return ok_status();
}

Status Renderer::draw(const TargetView& t, const Camera& camera, const DrawOptions& opt) const {
  return ctx_.submit_and_wait([&](VkCommandBuffer cmd) { record(cmd, t, camera, opt); });
}

}  // namespace mw::engine
