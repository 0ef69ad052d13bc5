#include "engine/context.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "engine/vk_check.h"

namespace mw::engine {

const char* vk_result_name(VkResult r) {
  switch (r) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_FORMAT_NOT_SUPPORTED: return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    default: return "VkResult(other)";
  }
}

Error vk_error(const char* call, const char* file, int line, VkResult r) {
  Error e = make_error(r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_FEATURE_NOT_PRESENT ||
                               r == VK_ERROR_EXTENSION_NOT_PRESENT
                           ? ErrorCode::kUnsupported
                           : ErrorCode::kInternal,
                       std::string(call) + " failed: " + vk_result_name(r) + " (" +
                           std::to_string(static_cast<int>(r)) + ")",
                       file, line);
  return e;
}

Result<std::unique_ptr<Context>> Context::create(const ContextOptions& options) {
  std::unique_ptr<Context> c(new Context());

  VkApplicationInfo app{};

  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "meshwright";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers;
  if (options.validation) {
    std::uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> props(n);
    vkEnumerateInstanceLayerProperties(&n, props.data());
    for (const auto& p : props)
      if (std::strcmp(p.layerName, "VK_LAYER_KHRONOS_validation") == 0)
        layers.push_back("VK_LAYER_KHRONOS_validation");
  }
  VkInstanceCreateInfo ici{};
  ici.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  ici.pApplicationInfo = &app;
  ici.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  ici.enabledExtensionCount = static_cast<std::uint32_t>(options.instance_extensions.size());
  ici.ppEnabledExtensionNames = options.instance_extensions.data();
  MW_VK_CHECK(vkCreateInstance(&ici, nullptr, &c->instance_));
  if (options.make_surface) MW_VK_CHECK(options.make_surface(c->instance_, &c->surface_));

  std::uint32_t count = 0;
  MW_VK_CHECK(vkEnumeratePhysicalDevices(c->instance_, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  MW_VK_CHECK(vkEnumeratePhysicalDevices(c->instance_, &count, devices.data()));
  if (devices.empty())
    return make_error(ErrorCode::kUnsupported, "no Vulkan device (is mesa-vulkan-drivers installed?)");

  // Rank: discrete > integrated > other > CPU (lavapipe), reversed for CPU when preferred.
  auto rank = [&](VkPhysicalDevice d) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(d, &p);
    if (p.apiVersion < VK_API_VERSION_1_2) return -1;
    int r = 1;
    if (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU) r = 4;
    if (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU) r = 3;
    if (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU) r = options.prefer_software ? 5 : 0;
    return r;
  };
  int best = -1;
  for (VkPhysicalDevice d : devices) {
    const int r = rank(d);
    if (r < 0) continue;
    std::uint32_t nf = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &nf, nullptr);
    std::vector<VkQueueFamilyProperties> fams(nf);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &nf, fams.data());
    for (std::uint32_t f = 0; f < nf; ++f) {
      const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
      VkBool32 present = VK_TRUE;
      if (c->surface_) vkGetPhysicalDeviceSurfaceSupportKHR(d, f, c->surface_, &present);
      if ((fams[f].queueFlags & need) == need && present && r > best) {
        best = r;
        c->physical_ = d;
        c->family_ = f;
        break;
      }
    }
  }
  if (c->physical_ == VK_NULL_HANDLE)
    return make_error(ErrorCode::kUnsupported, "no Vulkan 1.2 device with a graphics+compute queue");

  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(c->physical_, &props);
  c->device_name_ = props.deviceName;
  c->timestamp_period_ = props.limits.timestampPeriod;
  vkGetPhysicalDeviceMemoryProperties(c->physical_, &c->mem_props_);

  VkPhysicalDeviceFeatures have{};
  vkGetPhysicalDeviceFeatures(c->physical_, &have);
  if (!have.independentBlend || !have.geometryShader)
    return make_error(ErrorCode::kUnsupported,
                      "device lacks independentBlend or geometryShader (gl_PrimitiveID): " + c->device_name_);
  VkPhysicalDeviceFeatures want{};
  want.independentBlend = VK_TRUE;  // the edge pass blends colour but never touches the ID attachment
  want.geometryShader = VK_TRUE;    // gl_PrimitiveID in the fill's fragment shader (shell of a pixel)
  // Point sprites over one pixel for large node selections (Renderer); without it they stay octahedra.
  want.largePoints = have.largePoints;
  c->large_points_ = have.largePoints == VK_TRUE;

  const float prio = 1.0f;
  VkDeviceQueueCreateInfo qci{};
  qci.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  qci.queueFamilyIndex = c->family_;
  qci.queueCount = 1;
  qci.pQueuePriorities = &prio;
  VkDeviceCreateInfo dci{};
  dci.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.pEnabledFeatures = &want;
  const char* swapchain_ext = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
  if (c->surface_) {
    dci.enabledExtensionCount = 1;
    dci.ppEnabledExtensionNames = &swapchain_ext;
  }
  MW_VK_CHECK(vkCreateDevice(c->physical_, &dci, nullptr, &c->device_));
  vkGetDeviceQueue(c->device_, c->family_, 0, &c->queue_);

  VkCommandPoolCreateInfo pci{};

  pci.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = c->family_;
  MW_VK_CHECK(vkCreateCommandPool(c->device_, &pci, nullptr, &c->pool_));
  VkFenceCreateInfo fci{};
  fci.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  MW_VK_CHECK(vkCreateFence(c->device_, &fci, nullptr, &c->fence_));
  return c;
}

Context::~Context() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (fence_) vkDestroyFence(device_, fence_, nullptr);
    if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

std::uint32_t Context::find_memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags props) const {
  for (std::uint32_t i = 0; i < mem_props_.memoryTypeCount; ++i)
    if ((type_bits & (1u << i)) && (mem_props_.memoryTypes[i].propertyFlags & props) == props) return i;
  return UINT32_MAX;
}

Status Context::begin_one_time(VkCommandBuffer* cmd) const {
  VkCommandBufferAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  MW_VK_CHECK(vkAllocateCommandBuffers(device_, &ai, cmd));
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  MW_VK_CHECK(vkBeginCommandBuffer(*cmd, &bi));
  return ok_status();
}

Status Context::end_and_wait(VkCommandBuffer cmd) const {
  MW_VK_CHECK(vkEndCommandBuffer(cmd));
  VkSubmitInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  MW_VK_CHECK(vkResetFences(device_, 1, &fence_));
  MW_VK_CHECK(vkQueueSubmit(queue_, 1, &si, fence_));
  MW_VK_CHECK(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
  vkFreeCommandBuffers(device_, pool_, 1, &cmd);
  return ok_status();
}

Result<Buffer> create_buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage) {
  Buffer b;
  b.size = std::max<VkDeviceSize>(size, 16);
  VkBufferCreateInfo bci{};
  bci.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bci.size = b.size;
  bci.usage = usage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  MW_VK_CHECK(vkCreateBuffer(ctx.device(), &bci, nullptr, &b.buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx.device(), b.buffer, &req);
  VkMemoryAllocateInfo mai{};
  mai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = ctx.find_memory_type(
      req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (mai.memoryTypeIndex == UINT32_MAX)
    return make_error(ErrorCode::kUnsupported, "no host-visible coherent memory type");
  MW_VK_CHECK(vkAllocateMemory(ctx.device(), &mai, nullptr, &b.memory));
  MW_VK_CHECK(vkBindBufferMemory(ctx.device(), b.buffer, b.memory, 0));
  MW_VK_CHECK(vkMapMemory(ctx.device(), b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
  return b;
}

void destroy_buffer(const Context& ctx, Buffer& b) {
  if (b.buffer) vkDestroyBuffer(ctx.device(), b.buffer, nullptr);
  if (b.memory) vkFreeMemory(ctx.device(), b.memory, nullptr);
  b = Buffer{};
}

}  // namespace mw::engine
