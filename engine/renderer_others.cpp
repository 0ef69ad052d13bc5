#include "engine/renderer_others.h"

#include <algorithm>
#include <cstring>

#include "engine/renderer.h"  // part_color
#include "engine/vk_check.h"
#include "shaders/others_shared.h"
// SPIR-V generated at build time (engine/CMakeLists.txt). The solids' edges reuse the shell
// wireframe's shaders: positions and edge nodes sit at the same binding numbers.
#include "edge.frag.h"
#include "edge.vert.h"
#include "others_face.frag.h"
#include "others_face.vert.h"
#include "others_line.frag.h"
#include "others_line.vert.h"
#include "others_point.frag.h"
#include "others_point.vert.h"

namespace mw::engine {

using gpu::DrawPush;

namespace {

// Neutral colour of solids, segments and points in a field view (a mid grey, darker than the
// field's "transparent" grey so the two read apart).
constexpr float kNeutral[4] = {0.62f, 0.62f, 0.64f, 1.0f};

Result<VkShaderModule> make_module(VkDevice dev, const std::uint32_t* code, std::size_t bytes) {
  VkShaderModuleCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  ci.codeSize = bytes;
  ci.pCode = code;
  VkShaderModule m = VK_NULL_HANDLE;
  MW_VK_CHECK(vkCreateShaderModule(dev, &ci, nullptr, &m));
  return m;
}

// Colour index of a part as the shaders read it: 0 is the neutral colour, 1 + part index a part,
// 1 + parts for elements without a part (as the shells' palette has it).
std::uint32_t color_index(std::uint32_t part, std::size_t parts) {
  return 1u + (part < parts ? part : static_cast<std::uint32_t>(parts));
}

}  // namespace

Result<std::unique_ptr<OthersLayer>> OthersLayer::create(const Context& ctx, VkRenderPass pass) {
  std::unique_ptr<OthersLayer> o(new OthersLayer(ctx));
  if (Status s = o->build_pipelines(pass); !s) return s.take_error();
  return o;
}

Status OthersLayer::build_pipelines(VkRenderPass pass) {
  const VkDevice dev = ctx_.device();
  VkDescriptorSetLayoutBinding b[MW_OTHERS_BINDING_COUNT]{};
  for (std::uint32_t i = 0; i < MW_OTHERS_BINDING_COUNT; ++i) {
    b[i].binding = i;
    b[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    b[i].descriptorCount = 1;
    b[i].stageFlags = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  }
  VkDescriptorSetLayoutCreateInfo dl{};
  dl.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  dl.bindingCount = MW_OTHERS_BINDING_COUNT;
  dl.pBindings = b;
  MW_VK_CHECK(vkCreateDescriptorSetLayout(dev, &dl, nullptr, &set_layout_));
  VkPushConstantRange pcr{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(DrawPush)};
  VkPipelineLayoutCreateInfo pl{};
  pl.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &set_layout_;
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &pcr;
  MW_VK_CHECK(vkCreatePipelineLayout(dev, &pl, nullptr, &layout_));
  const VkDescriptorPoolSize ps{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, MW_OTHERS_BINDING_COUNT};
  VkDescriptorPoolCreateInfo dp{};
  dp.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  dp.maxSets = 1;
  dp.poolSizeCount = 1;
  dp.pPoolSizes = &ps;
  MW_VK_CHECK(vkCreateDescriptorPool(dev, &dp, nullptr, &pool_));
  VkDescriptorSetAllocateInfo da{};
  da.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  da.descriptorPool = pool_;
  da.descriptorSetCount = 1;
  da.pSetLayouts = &set_layout_;
  MW_VK_CHECK(vkAllocateDescriptorSets(dev, &da, &set_));

  Result<VkShaderModule> fv = make_module(dev, kOthersFaceVert, sizeof(kOthersFaceVert));
  Result<VkShaderModule> ff = make_module(dev, kOthersFaceFrag, sizeof(kOthersFaceFrag));
  Result<VkShaderModule> ev = make_module(dev, kEdgeVert, sizeof(kEdgeVert));
  Result<VkShaderModule> ef = make_module(dev, kEdgeFrag, sizeof(kEdgeFrag));
  Result<VkShaderModule> lv = make_module(dev, kOthersLineVert, sizeof(kOthersLineVert));
  Result<VkShaderModule> lf = make_module(dev, kOthersLineFrag, sizeof(kOthersLineFrag));
  Result<VkShaderModule> pv = make_module(dev, kOthersPointVert, sizeof(kOthersPointVert));
  Result<VkShaderModule> pf = make_module(dev, kOthersPointFrag, sizeof(kOthersPointFrag));
  Status status = ok_status();
  for (Result<VkShaderModule>* m : {&fv, &ff, &ev, &ef, &lv, &lf, &pv, &pf})
    if (!*m && status) status = m->take_error();

  // kind 0: faces (depth write, pushed back behind coincident shells, ID write of 0);
  // 1: edges (lines, blended, no depth write); 2: segments and points (opaque, depth write, no ID).
  auto make = [&](int kind, VkShaderModule vert, VkShaderModule frag, VkPipeline* out) -> Status {
    const bool fill = kind == 0, edges = kind == 1;
    VkPipelineShaderStageCreateInfo st[2]{};
    st[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert,
             "main", nullptr};
    st[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, frag,
             "main", nullptr};
    VkPipelineVertexInputStateCreateInfo vi{};
    vi.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO;
    VkPipelineInputAssemblyStateCreateInfo ia{};
    ia.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO;
    ia.topology = edges ? VK_PRIMITIVE_TOPOLOGY_LINE_LIST : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{};
    vp.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO;
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{};
    rs.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO;
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;  // face orientation of the decks is not normalised
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    // Pushed back further than the shell fill (1, 1): dummies and seats coat their solid flesh
    // with shells on the same nodes, and the coincident shell must win, not flicker through.
    rs.depthBiasEnable = fill ? VK_TRUE : VK_FALSE;
    rs.depthBiasConstantFactor = 4.0f;
    rs.depthBiasSlopeFactor = 3.0f;
    VkPipelineMultisampleStateCreateInfo ms{};
    ms.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO;
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{};
    ds.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO;
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = edges ? VK_FALSE : VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState cb[2]{};
    cb[0].colorWriteMask = 0xF;
    if (edges) {
      cb[0].blendEnable = VK_TRUE;
      cb[0].srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
      cb[0].dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
      cb[0].colorBlendOp = VK_BLEND_OP_ADD;
      cb[0].srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
      cb[0].dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      cb[0].alphaBlendOp = VK_BLEND_OP_ADD;
    }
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
  if (status) status = make(0, *fv, *ff, &fill_);
  if (status) status = make(1, *ev, *ef, &edge_);
  if (status) status = make(2, *lv, *lf, &line_);
  if (status) status = make(2, *pv, *pf, &point_);
  for (Result<VkShaderModule>* m : {&fv, &ff, &ev, &ef, &lv, &lf, &pv, &pf})
    if (*m) vkDestroyShaderModule(dev, **m, nullptr);
  return status;
}

OthersLayer::~OthersLayer() {
  const VkDevice dev = ctx_.device();
  vkDeviceWaitIdle(dev);
  destroy_buffers();
  for (VkPipeline p : {fill_, edge_, line_, point_})
    if (p) vkDestroyPipeline(dev, p, nullptr);
  if (pool_) vkDestroyDescriptorPool(dev, pool_, nullptr);
  if (layout_) vkDestroyPipelineLayout(dev, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
}

void OthersLayer::destroy_buffers() {
  for (Buffer* b : {&positions_, &tri_index_, &face_color_, &edge_nodes_, &colors_, &lines_buf_, &points_buf_})
    destroy_buffer(ctx_, *b);
}

Status OthersLayer::update(const Model& model) {
  const Versions& v = model.versions();
  const bool rebuild = model_ != &model || v.topology != topology_stamp_ || model.others.size() != element_count_;
  if (rebuild) {
    if (Status s = upload_geometry(model); !s) return s;
    model_ = &model;
    topology_stamp_ = v.topology;
    element_count_ = model.others.size();
    positions_stamp_ = 0;
  }
  if (drawn() && v.positions != positions_stamp_) {
    vkDeviceWaitIdle(ctx_.device());  // host-mapped: no frame may still read the old positions
    upload_positions(model.nodes.x, model.nodes.y, model.nodes.z);
  }
  positions_stamp_ = v.positions;
  return ok_status();
}

Status OthersLayer::upload_geometry(const Model& model) {
  vkDeviceWaitIdle(ctx_.device());
  destroy_buffers();
  geometry_ = extract_other_geometry(model);
  const OtherGeometry& g = geometry_;
  faces_ = static_cast<std::uint32_t>(g.face_nodes.size());
  lines_ = static_cast<std::uint32_t>(g.line_nodes.size());
  points_ = static_cast<std::uint32_t>(g.point_node.size());
  edges_ = 0;
  used_nodes_.clear();
  if (!drawn()) return ok_status();

  // Compact positions: only the nodes the drawn elements use (a model of shells and a few
  // springs keeps a few positions here, not a second copy of every node).
  std::vector<std::uint32_t> local(model.nodes.size(), kNoIndex);
  auto local_of = [&](std::uint32_t n) {
    if (local[n] == kNoIndex) {
      local[n] = static_cast<std::uint32_t>(used_nodes_.size());
      used_nodes_.push_back(n);
    }
    return local[n];
  };
  std::vector<std::uint32_t> tri(std::size_t(faces_) * 6);
  std::vector<std::uint64_t> edge_keys;
  edge_keys.reserve(std::size_t(faces_) * 4);
  for (std::size_t f = 0; f < faces_; ++f) {
    std::array<std::uint32_t, 4> q;
    for (int k = 0; k < 4; ++k) q[std::size_t(k)] = local_of(g.face_nodes[f][std::size_t(k)]);
    const std::uint32_t t[6] = {q[0], q[1], q[2], q[0], q[2], q[3]};  // a triangle's 2nd is degenerate
    std::memcpy(tri.data() + 6 * f, t, sizeof(t));
    const int corners = q[3] == q[2] ? 3 : 4;
    for (int k = 0; k < corners; ++k) {
      const std::uint32_t a = q[std::size_t(k)], b = q[std::size_t((k + 1) % corners)];
      edge_keys.push_back(std::uint64_t(std::min(a, b)) << 32 | std::max(a, b));
    }
  }
  std::sort(edge_keys.begin(), edge_keys.end());
  edge_keys.erase(std::unique(edge_keys.begin(), edge_keys.end()), edge_keys.end());
  edges_ = static_cast<std::uint32_t>(edge_keys.size());
  std::vector<std::uint32_t> seg(std::size_t(lines_) * 4);
  for (std::size_t l = 0; l < lines_; ++l) {
    seg[4 * l] = local_of(g.line_nodes[l][0]);
    seg[4 * l + 1] = local_of(g.line_nodes[l][1]);
    seg[4 * l + 2] = color_index(g.line_part[l], model.parts.size());
  }
  std::vector<std::uint32_t> pts(std::size_t(points_) * 2);
  for (std::size_t p = 0; p < points_; ++p) {
    pts[2 * p] = local_of(g.point_node[p]);
    pts[2 * p + 1] = color_index(g.point_part[p], model.parts.size());
  }

  auto make = [&](Buffer& b, std::size_t bytes, VkBufferUsageFlags extra = 0) -> Status {
    Result<Buffer> r = create_buffer(ctx_, std::max<std::size_t>(bytes, 16), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | extra);
    if (!r) return r.take_error();
    b = *r;
    return ok_status();
  };
  const std::size_t ncolors = model.parts.size() + 2;
  if (Status s = make(positions_, used_nodes_.size() * 3 * sizeof(float)); !s) return s;
  if (Status s = make(tri_index_, tri.size() * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT); !s) return s;
  if (Status s = make(face_color_, std::size_t(faces_) * sizeof(std::uint32_t)); !s) return s;
  if (Status s = make(edge_nodes_, edge_keys.size() * 2 * sizeof(std::uint32_t)); !s) return s;
  if (Status s = make(colors_, ncolors * 4 * sizeof(float)); !s) return s;
  if (Status s = make(lines_buf_, seg.size() * sizeof(std::uint32_t)); !s) return s;
  if (Status s = make(points_buf_, pts.size() * sizeof(std::uint32_t)); !s) return s;
  if (!tri.empty()) std::memcpy(tri_index_.mapped, tri.data(), tri.size() * sizeof(std::uint32_t));
  auto* fc = static_cast<std::uint32_t*>(face_color_.mapped);
  for (std::size_t f = 0; f < faces_; ++f) fc[f] = color_index(g.face_part[f], model.parts.size());
  auto* en = static_cast<std::uint32_t*>(edge_nodes_.mapped);
  for (std::size_t e = 0; e < edge_keys.size(); ++e) {
    en[2 * e] = static_cast<std::uint32_t>(edge_keys[e] >> 32);
    en[2 * e + 1] = static_cast<std::uint32_t>(edge_keys[e]);
  }
  auto* col = static_cast<float*>(colors_.mapped);
  std::memcpy(col, kNeutral, sizeof(kNeutral));
  for (std::size_t p = 0; p + 1 < ncolors; ++p) {
    const auto c = part_color(static_cast<std::uint32_t>(p));
    std::memcpy(col + 4 * (p + 1), c.data(), sizeof(c));
  }
  if (!seg.empty()) std::memcpy(lines_buf_.mapped, seg.data(), seg.size() * sizeof(std::uint32_t));
  if (!pts.empty()) std::memcpy(points_buf_.mapped, pts.data(), pts.size() * sizeof(std::uint32_t));
  write_descriptors();
  return ok_status();
}

void OthersLayer::upload_positions(std::span<const double> x, std::span<const double> y, std::span<const double> z) {
  auto* p = static_cast<float*>(positions_.mapped);
  for (std::size_t i = 0; i < used_nodes_.size(); ++i) {
    const std::uint32_t n = used_nodes_[i];
    p[3 * i] = static_cast<float>(x[n]);
    p[3 * i + 1] = static_cast<float>(y[n]);
    p[3 * i + 2] = static_cast<float>(z[n]);
  }
}

Status OthersLayer::show_positions(std::span<const double> x, std::span<const double> y, std::span<const double> z) {
  if (!drawn()) return ok_status();
  const std::size_t nn = model_ ? model_->nodes.size() : 0;
  if (x.size() != nn || y.size() != nn || z.size() != nn)
    return make_error(ErrorCode::kInvalidArgument, "compare positions: " + std::to_string(x.size()) +
                                                       " nodes given for a model of " + std::to_string(nn));
  vkDeviceWaitIdle(ctx_.device());  // host-mapped: no frame may still read the old positions
  upload_positions(x, y, z);
  return ok_status();
}

void OthersLayer::write_descriptors() {
  static_assert(MW_OTHERS_BINDING_COUNT == 6 && MW_OTHERS_POSITIONS == 0 && MW_OTHERS_EDGE_NODES == 2,
                "binding table below");
  const Buffer* bufs[MW_OTHERS_BINDING_COUNT] = {&positions_, &face_color_, &edge_nodes_,
                                                 &colors_,    &lines_buf_,  &points_buf_};
  VkDescriptorBufferInfo info[MW_OTHERS_BINDING_COUNT];
  VkWriteDescriptorSet w[MW_OTHERS_BINDING_COUNT]{};
  for (std::uint32_t i = 0; i < MW_OTHERS_BINDING_COUNT; ++i) {
    info[i] = {bufs[i]->buffer, 0, VK_WHOLE_SIZE};
    w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w[i].dstSet = set_;
    w[i].dstBinding = i;
    w[i].descriptorCount = 1;
    w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[i].pBufferInfo = &info[i];
  }
  vkUpdateDescriptorSets(ctx_.device(), MW_OTHERS_BINDING_COUNT, w, 0, nullptr);
}

void OthersLayer::record(VkCommandBuffer cmd, const TargetView& t, const DrawPush& fill, const Style& style) const {
  if (!drawn()) return;
  const VkViewport vp{0, 0, float(t.width), float(t.height), 0, 1};
  const VkRect2D sc{{0, 0}, {t.width, t.height}};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
  const VkShaderStageFlags stages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  DrawPush pc = fill;
  if (faces_ > 0) {
    pc.mode = MW_MODE_FILL;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fill_);
    vkCmdPushConstants(cmd, layout_, stages, 0, sizeof(pc), &pc);
    vkCmdBindIndexBuffer(cmd, tri_index_.buffer, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, faces_ * 6, 1, 0, 0, 0);
  }
  // The edge, segment and point shaders read the screen from light_dir (shaders/shared.h).
  pc.light_dir = glm::vec4(float(t.width), float(t.height), style.line_width_pixels, style.edge_min_pixels);
  pc.edge_rgba = style.edge_rgba;
  if (style.edges && edges_ > 0) {
    pc.mode = MW_MODE_EDGE;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, edge_);
    vkCmdPushConstants(cmd, layout_, stages, 0, sizeof(pc), &pc);
    vkCmdDraw(cmd, edges_ * 2, 1, 0, 0);
  }
  if (lines_ > 0) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, line_);
    vkCmdPushConstants(cmd, layout_, stages, 0, sizeof(pc), &pc);
    vkCmdDraw(cmd, lines_ * MW_VERTS_PER_OTHER_LINE, 1, 0, 0);
  }
  if (points_ > 0) {
    pc.light_dir.z = style.point_radius_pixels;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, point_);
    vkCmdPushConstants(cmd, layout_, stages, 0, sizeof(pc), &pc);
    vkCmdDraw(cmd, points_ * MW_VERTS_PER_OTHER_POINT, 1, 0, 0);
  }
}

}  // namespace mw::engine
