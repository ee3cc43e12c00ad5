// The Vulkan instance, validation messenger, chosen physical device, logical
// device and its graphics queue — everything the renderer shares.
//
// Device choice: the first discrete GPU, else integrated, virtual, then a CPU
// device (Mesa's lavapipe, which is what CI has). A window surface, when given,
// restricts the choice to devices that can present to it. The debug messenger
// counts every validation message of warning or error severity and prints it,
// so tests can assert the count is zero. The context owns the surface (if any)
// so that it dies before the instance.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace arfluid::render {

enum class Validation {
  kOff,          // no layers
  kIfAvailable,  // VK_LAYER_KHRONOS_validation when installed (debug builds' default)
  kRequired,     // fail when the layer is missing (tests)
};

// Debug builds validate when the layer is there; release builds don't unless asked.
Validation default_validation() noexcept;

struct ContextConfig {
  Validation validation = default_validation();
  std::vector<const char*> instance_extensions;            // e.g. GLFW's surface extensions
  std::function<VkSurfaceKHR(VkInstance)> create_surface;  // set in window mode
};

class VulkanContext {
 public:
  explicit VulkanContext(const ContextConfig& config);
  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  VkInstance instance() const noexcept { return instance_; }
  VkPhysicalDevice physical_device() const noexcept { return physical_; }
  VkDevice device() const noexcept { return device_; }
  VkQueue queue() const noexcept { return queue_; }
  std::uint32_t queue_family() const noexcept { return queue_family_; }
  VkSurfaceKHR surface() const noexcept { return surface_; }
  const VkPhysicalDeviceProperties& properties() const noexcept { return properties_; }
  bool validation_enabled() const noexcept { return messenger_ != VK_NULL_HANDLE; }

  // Validation messages of warning or error severity since creation.
  std::uint64_t validation_messages() const noexcept { return messages_.load(std::memory_order_relaxed); }

  // Index of a memory type allowed by `type_bits` with all of `required`
  // (preferring one that also has `preferred`); throws when there is none.
  std::uint32_t memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags required,
                            VkMemoryPropertyFlags preferred = 0) const;

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* self);
  void destroy() noexcept;

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  std::atomic<std::uint64_t> messages_{0};
};

}  // namespace arfluid::render
