// Headless Vulkan 1.2 context: instance, one physical device (a real GPU if present, else
// Mesa lavapipe), one graphics+compute queue, a command pool. Owns them; not copyable.
// With ContextOptions::make_surface the same context also presents to a window (the editor).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/base/result.h"

namespace mw::engine {

struct ContextOptions {
  bool validation = false;    // enable VK_LAYER_KHRONOS_validation when installed
  bool prefer_software = false;  // pick lavapipe/CPU devices first (tests: reproducible images)
  // Window use (the editor): extra instance extensions (glfwGetRequiredInstanceExtensions) and
  // a function that makes the window's surface once the instance exists. With a surface the
  // queue must also present to it, and VK_KHR_swapchain is enabled.
  std::vector<const char*> instance_extensions = {};
  std::function<VkResult(VkInstance, VkSurfaceKHR*)> make_surface = {};
};

class Context {
 public:
  // Creates the context. Errors: no Vulkan loader/ICD, no device with graphics+compute, a
  // failed create call (kUnsupported / kInternal with the VkResult).
  static Result<std::unique_ptr<Context>> create(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkSurfaceKHR surface() const { return surface_; }  // VK_NULL_HANDLE headless
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return family_; }
  VkCommandPool command_pool() const { return pool_; }
  const std::string& device_name() const { return device_name_; }
  float timestamp_period_ns() const { return timestamp_period_; }
  // Whether the largePoints feature is enabled (point sprites wider than one pixel).
  bool large_points() const { return large_points_; }

  // Index of a memory type allowed by `type_bits` with all of `props`, or UINT32_MAX.
  std::uint32_t find_memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags props) const;

  // Records with `record` into a one-time command buffer, submits it and waits.
  template <class F>
  Status submit_and_wait(F&& record) const;

 private:
  Context() = default;
  Status begin_one_time(VkCommandBuffer* cmd) const;
  Status end_and_wait(VkCommandBuffer cmd) const;

  VkInstance instance_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t family_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  std::string device_name_;
  float timestamp_period_ = 1.0f;
  bool large_points_ = false;
  VkPhysicalDeviceMemoryProperties mem_props_{};
};

template <class F>
Status Context::submit_and_wait(F&& record) const {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  if (Status s = begin_one_time(&cmd); !s) return s;
  record(cmd);
  return end_and_wait(cmd);
}

// A buffer with its own memory (host-visible and coherent, mapped for its lifetime: lavapipe
// memory is host memory anyway; device-local staging is a later refinement for real GPUs).
struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;
};
Result<Buffer> create_buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage);
void destroy_buffer(const Context& ctx, Buffer& b);

}  // namespace mw::engine
