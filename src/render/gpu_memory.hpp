// Buffers and images with their memory, and the geometrically grown buffer
// that holds the liquid mesh.
//
// Host-visible buffers stay mapped for their whole life (coherent memory, so
// writes need no flush). `GrowableBuffer::reserve` only reallocates when the
// request exceeds the capacity, and then doubles it, so a mesh whose size
// changes every frame settles after a few frames and allocates nothing more.
#pragma once

#include <cstddef>
#include <cstdint>

#include "render/context.hpp"
#include "render/vk_util.hpp"

namespace arfluid::render {

class Buffer {
 public:
  Buffer() = default;
  // Host-visible (and mapped) when `host_visible`, else device-local.
  Buffer(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible);

  VkBuffer get() const noexcept { return buffer_; }
  VkDeviceSize size() const noexcept { return size_; }
  void* mapped() const noexcept { return mapped_; }

 private:
  UniqueBuffer buffer_;
  UniqueMemory memory_;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

class GrowableBuffer {
 public:
  GrowableBuffer() = default;
  GrowableBuffer(const VulkanContext& ctx, VkBufferUsageFlags usage) : ctx_(&ctx), usage_(usage) {}

  // Makes room for `bytes`; reallocates (to max(bytes, 2 * capacity)) only when
  // they do not fit. The caller guarantees the GPU no longer reads the buffer.
  void reserve(VkDeviceSize bytes);

  VkBuffer get() const noexcept { return buffer_.get(); }
  void* mapped() const noexcept { return buffer_.mapped(); }
  VkDeviceSize capacity() const noexcept { return buffer_.size(); }
  std::uint64_t reallocations() const noexcept { return reallocations_; }

 private:
  const VulkanContext* ctx_ = nullptr;
  VkBufferUsageFlags usage_ = 0;
  Buffer buffer_;
  std::uint64_t reallocations_ = 0;
};

class Image {
 public:
  Image() = default;
  // A 2D, single-mip, optimally tiled, device-local image and a view of it.
  Image(const VulkanContext& ctx, std::uint32_t width, std::uint32_t height, VkFormat format,
        VkImageUsageFlags usage, VkImageAspectFlags aspect);

  VkImage get() const noexcept { return image_.get(); }
  VkImageView view() const noexcept { return view_.get(); }
  VkFormat format() const noexcept { return format_; }

 private:
  UniqueImage image_;
  UniqueMemory memory_;
  UniqueImageView view_;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
};

}  // namespace arfluid::render
