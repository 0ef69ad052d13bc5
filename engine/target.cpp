#include "engine/target.h"

#include <array>
#include <cassert>
#include <cstring>
#include <string>

#include "engine/vk_check.h"

namespace mw::engine {

Result<VkRenderPass> create_scene_render_pass(const Context& ctx) {
  std::array<VkAttachmentDescription, 3> att{};
  const VkFormat formats[3] = {kColorFormat, kIdFormat, kDepthFormat};
  for (int i = 0; i < 3; ++i) {
    att[i].format = formats[i];
    att[i].samples = VK_SAMPLE_COUNT_1_BIT;
    att[i].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[i].storeOp = i < 2 ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[i].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[i].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[i].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[i].finalLayout = i < 2 ? VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL
                               : VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  }
  const VkAttachmentReference color_refs[2] = {{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL},
                                               {1, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}};
  const VkAttachmentReference depth_ref{2, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 2;
  sub.pColorAttachments = color_refs;
  sub.pDepthStencilAttachment = &depth_ref;
  // The read-back copy waits for the attachment writes.
  VkSubpassDependency dep{};
  dep.srcSubpass = 0;
  dep.dstSubpass = VK_SUBPASS_EXTERNAL;
  dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  dep.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dep.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo rpci{};
  rpci.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO;
  rpci.attachmentCount = 3;
  rpci.pAttachments = att.data();
  rpci.subpassCount = 1;
  rpci.pSubpasses = &sub;
  rpci.dependencyCount = 1;
  rpci.pDependencies = &dep;
  VkRenderPass pass = VK_NULL_HANDLE;
  MW_VK_CHECK(vkCreateRenderPass(ctx.device(), &rpci, nullptr, &pass));
  return pass;
}

Status OffscreenTarget::make_image(Image& img, VkFormat format, VkImageUsageFlags usage,
                                   VkImageAspectFlags aspect) {
  VkImageCreateInfo ici{};
  ici.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = format;
  ici.extent = {width_, height_, 1};
  ici.mipLevels = 1;
  ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = usage;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  MW_VK_CHECK(vkCreateImage(ctx_.device(), &ici, nullptr, &img.image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(ctx_.device(), img.image, &req);
  VkMemoryAllocateInfo mai{};
  mai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = ctx_.find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (mai.memoryTypeIndex == UINT32_MAX) mai.memoryTypeIndex = ctx_.find_memory_type(req.memoryTypeBits, 0);
  MW_VK_CHECK(vkAllocateMemory(ctx_.device(), &mai, nullptr, &img.memory));
  MW_VK_CHECK(vkBindImageMemory(ctx_.device(), img.image, img.memory, 0));
  VkImageViewCreateInfo vci{};
  vci.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
  vci.image = img.image;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = format;
  vci.subresourceRange = {aspect, 0, 1, 0, 1};
  MW_VK_CHECK(vkCreateImageView(ctx_.device(), &vci, nullptr, &img.view));
  return ok_status();
}

Result<std::unique_ptr<OffscreenTarget>> OffscreenTarget::create(const Context& ctx, VkRenderPass pass,
                                                                 std::uint32_t width, std::uint32_t height) {
  assert(width > 0 && height > 0);
  std::unique_ptr<OffscreenTarget> t(new OffscreenTarget(ctx));
  t->width_ = width;
  t->height_ = height;
  const VkImageUsageFlags cu = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  if (Status s = t->make_image(t->color_, kColorFormat, cu, VK_IMAGE_ASPECT_COLOR_BIT); !s) return s.take_error();
  if (Status s = t->make_image(t->id_, kIdFormat, cu, VK_IMAGE_ASPECT_COLOR_BIT); !s) return s.take_error();
  if (Status s = t->make_image(t->depth_, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                               VK_IMAGE_ASPECT_DEPTH_BIT);
      !s)
    return s.take_error();
  const VkImageView views[3] = {t->color_.view, t->id_.view, t->depth_.view};
  VkFramebufferCreateInfo fci{};
  fci.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO;
  fci.renderPass = pass;
  fci.attachmentCount = 3;
  fci.pAttachments = views;
  fci.width = width;
  fci.height = height;
  fci.layers = 1;
  MW_VK_CHECK(vkCreateFramebuffer(ctx.device(), &fci, nullptr, &t->framebuffer_));
  return t;
}

void OffscreenTarget::destroy(Image& img) {
  if (img.view) vkDestroyImageView(ctx_.device(), img.view, nullptr);
  if (img.image) vkDestroyImage(ctx_.device(), img.image, nullptr);
  if (img.memory) vkFreeMemory(ctx_.device(), img.memory, nullptr);
  img = Image{};
}

OffscreenTarget::~OffscreenTarget() {
  vkDeviceWaitIdle(ctx_.device());
  if (framebuffer_) vkDestroyFramebuffer(ctx_.device(), framebuffer_, nullptr);
  destroy(color_);
  destroy(id_);
  destroy(depth_);
}

Result<std::vector<std::uint8_t>> OffscreenTarget::read_image(VkImage image, std::uint32_t x, std::uint32_t y,
                                                              std::uint32_t w, std::uint32_t h) const {
  if (w == 0 || h == 0 || x >= width_ || y >= height_ || w > width_ - x || h > height_ - y)
    return make_error(ErrorCode::kInvalidArgument,
                      "read-back rectangle " + std::to_string(x) + "," + std::to_string(y) + " " + std::to_string(w) +
                          "x" + std::to_string(h) + " is not inside the " + std::to_string(width_) + "x" +
                          std::to_string(height_) + " image");
  const VkDeviceSize bytes = VkDeviceSize(w) * h * 4;  // both formats are 4 bytes a texel
  Result<Buffer> buf = create_buffer(ctx_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  if (!buf) return buf.take_error();
  Status s = ctx_.submit_and_wait([&](VkCommandBuffer cmd) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageOffset = {static_cast<std::int32_t>(x), static_cast<std::int32_t>(y), 0};
    region.imageExtent = {w, h, 1};
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf->buffer, 1, &region);
  });
  std::vector<std::uint8_t> out;
  if (s) {
    out.resize(bytes);
    std::memcpy(out.data(), buf->mapped, bytes);
  }
  destroy_buffer(ctx_, *buf);
  if (!s) return s.take_error();
  return out;
}

Result<std::vector<std::uint8_t>> OffscreenTarget::read_color() const {
  return read_image(color_.image, 0, 0, width_, height_);
}

Result<std::vector<std::uint32_t>> OffscreenTarget::read_ids(std::uint32_t x, std::uint32_t y, std::uint32_t w,
                                                             std::uint32_t h) const {
  Result<std::vector<std::uint8_t>> raw = read_image(id_.image, x, y, w, h);
  if (!raw) return raw.take_error();
  std::vector<std::uint32_t> ids(std::size_t(w) * h);
  std::memcpy(ids.data(), raw->data(), raw->size());
  return ids;
}

}  // namespace mw::engine
