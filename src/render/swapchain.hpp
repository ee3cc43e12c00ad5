// The window's swapchain. The renderer draws into its own colour target and
// blits it into a swapchain image (scaling to the window), so the swapchain
// only needs TRANSFER_DST images and is recreated freely on resize.
//
// vsync on: FIFO. vsync off: MAILBOX, else IMMEDIATE, else FIFO (the only
// mode every device has). One "render done" semaphore per swapchain image, as
// presentation may hold it until that image is acquired again.
#pragma once

#include <cstdint>
#include <vector>

#include "render/context.hpp"
#include "render/vk_util.hpp"

namespace arfluid::render {

class Swapchain {
 public:
  Swapchain(const VulkanContext& ctx, VkExtent2D wanted, bool vsync);

  // Rebuilds for a new window size (the caller has waited for the device).
  void recreate(VkExtent2D wanted);

  VkSwapchainKHR get() const noexcept { return swapchain_.get(); }
  VkExtent2D extent() const noexcept { return extent_; }
  VkFormat format() const noexcept { return format_; }
  VkPresentModeKHR present_mode() const noexcept { return mode_; }
  VkImage image(std::uint32_t i) const noexcept { return images_[i]; }
  VkSemaphore render_done(std::uint32_t i) const noexcept { return render_done_[i].get(); }

 private:
  const VulkanContext* ctx_;
  bool vsync_;
  UniqueSwapchain swapchain_;
  VkExtent2D extent_{};
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkPresentModeKHR mode_ = VK_PRESENT_MODE_FIFO_KHR;
  std::vector<VkImage> images_;
  std::vector<UniqueSemaphore> render_done_;
};

}  // namespace arfluid::render
