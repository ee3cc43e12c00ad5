// Small Vulkan helpers: result checking and move-only owners of device objects.
//
// Every Vulkan call that can fail goes through `vk_check`, which throws a
// std::runtime_error naming the call and the VkResult. Device objects are held
// by `DeviceObject<T, destroy>` so that a constructor that throws half way
// releases what it already made (creation fully succeeds or undoes itself).
#pragma once

#include <utility>

#include <vulkan/vulkan.h>

namespace arfluid::render {

const char* vk_result_name(VkResult r) noexcept;

// Throws std::runtime_error("Vulkan: <what> failed: <VkResult>") unless r is VK_SUCCESS.
void vk_check(VkResult r, const char* what);

template <typename T, void (*Destroy)(VkDevice, T, const VkAllocationCallbacks*)>
class DeviceObject {
 public:
  DeviceObject() = default;
  DeviceObject(VkDevice device, T handle) noexcept : device_(device), handle_(handle) {}
  DeviceObject(DeviceObject&& o) noexcept
      : device_(o.device_), handle_(std::exchange(o.handle_, static_cast<T>(VK_NULL_HANDLE))) {}
  DeviceObject& operator=(DeviceObject&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_;
      handle_ = std::exchange(o.handle_, static_cast<T>(VK_NULL_HANDLE));
    }
    return *this;
  }
  DeviceObject(const DeviceObject&) = delete;
  DeviceObject& operator=(const DeviceObject&) = delete;
  ~DeviceObject() { reset(); }

  void reset() noexcept {
    if (handle_ != VK_NULL_HANDLE) Destroy(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }
  T get() const noexcept { return handle_; }
  operator T() const noexcept { return handle_; }  // NOLINT: a handle is used where Vulkan wants one

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  T handle_ = VK_NULL_HANDLE;
};

using UniqueBuffer = DeviceObject<VkBuffer, vkDestroyBuffer>;
using UniqueMemory = DeviceObject<VkDeviceMemory, vkFreeMemory>;
using UniqueImage = DeviceObject<VkImage, vkDestroyImage>;
using UniqueImageView = DeviceObject<VkImageView, vkDestroyImageView>;
using UniqueSampler = DeviceObject<VkSampler, vkDestroySampler>;
using UniqueFence = DeviceObject<VkFence, vkDestroyFence>;
using UniqueSemaphore = DeviceObject<VkSemaphore, vkDestroySemaphore>;
using UniqueQueryPool = DeviceObject<VkQueryPool, vkDestroyQueryPool>;
using UniqueCommandPool = DeviceObject<VkCommandPool, vkDestroyCommandPool>;
using UniqueDescriptorPool = DeviceObject<VkDescriptorPool, vkDestroyDescriptorPool>;
using UniqueDescriptorSetLayout = DeviceObject<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using UniquePipelineLayout = DeviceObject<VkPipelineLayout, vkDestroyPipelineLayout>;
using UniquePipeline = DeviceObject<VkPipeline, vkDestroyPipeline>;
using UniqueRenderPass = DeviceObject<VkRenderPass, vkDestroyRenderPass>;
using UniqueFramebuffer = DeviceObject<VkFramebuffer, vkDestroyFramebuffer>;
using UniqueShaderModule = DeviceObject<VkShaderModule, vkDestroyShaderModule>;
using UniqueSwapchain = DeviceObject<VkSwapchainKHR, vkDestroySwapchainKHR>;

}  // namespace arfluid::render
