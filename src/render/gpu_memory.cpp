// See gpu_memory.hpp.
#include "render/gpu_memory.hpp"

#include <algorithm>

namespace arfluid::render {

Buffer::Buffer(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible)
    : size_(size) {
  const VkDevice dev = ctx.device();
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = size;
  bci.usage = usage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer b = VK_NULL_HANDLE;
  vk_check(vkCreateBuffer(dev, &bci, nullptr, &b), "vkCreateBuffer");
  buffer_ = UniqueBuffer(dev, b);

  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(dev, b, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  // Host-visible buffers prefer device-local too (resizable BAR on discrete GPUs;
  // every type on a CPU device), so the GPU reads them at full speed.
  mai.memoryTypeIndex =
      host_visible ? ctx.memory_type(req.memoryTypeBits,
                                     VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                     VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)
                   : ctx.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VkDeviceMemory m = VK_NULL_HANDLE;
  vk_check(vkAllocateMemory(dev, &mai, nullptr, &m), "vkAllocateMemory (buffer)");
  memory_ = UniqueMemory(dev, m);
  vk_check(vkBindBufferMemory(dev, b, m, 0), "vkBindBufferMemory");
  if (host_visible) vk_check(vkMapMemory(dev, m, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
}

void GrowableBuffer::reserve(VkDeviceSize bytes) {
  if (bytes <= buffer_.size()) return;
  const VkDeviceSize grown = std::max<VkDeviceSize>({bytes, 2 * buffer_.size(), 4096});
  buffer_ = Buffer();  // free the old one first, so peak memory is not old + new
  buffer_ = Buffer(*ctx_, grown, usage_, true);
  ++reallocations_;
}

Image::Image(const VulkanContext& ctx, std::uint32_t width, std::uint32_t height, VkFormat format,
             VkImageUsageFlags usage, VkImageAspectFlags aspect)
    : format_(format) {
  const VkDevice dev = ctx.device();
  VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = format;
  ici.extent = {width, height, 1};
  ici.mipLevels = 1;
  ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = usage;
  ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage img = VK_NULL_HANDLE;
  vk_check(vkCreateImage(dev, &ici, nullptr, &img), "vkCreateImage");
  image_ = UniqueImage(dev, img);

  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(dev, img, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = ctx.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VkDeviceMemory m = VK_NULL_HANDLE;
  vk_check(vkAllocateMemory(dev, &mai, nullptr, &m), "vkAllocateMemory (image)");
  memory_ = UniqueMemory(dev, m);
  vk_check(vkBindImageMemory(dev, img, m, 0), "vkBindImageMemory");

  VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vci.image = img;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = format;
  vci.subresourceRange = {aspect, 0, 1, 0, 1};
  VkImageView v = VK_NULL_HANDLE;
  vk_check(vkCreateImageView(dev, &vci, nullptr, &v), "vkCreateImageView");
  view_ = UniqueImageView(dev, v);
}

}  // namespace arfluid::render
