// The render pass and the graphics pipelines, made once per renderer.
//
// One render pass draws everything into the colour target (B8G8R8A8_UNORM,
// the byte order of OpenCV's BGRA) and a depth buffer; afterwards the colour
// target is copied to host memory (offscreen) and/or blitted to the window's
// swapchain image. The pass loads the colour target, into which the camera
// image was copied before it (the background), and clears depth. Draw order
// and state, back to front:
//   lit         solids, depth test + write, back faces culled
//   water       liquid, depth test + write, back faces culled (the surface is closed)
//   lines       wireframes and axes, depth test
//   translucent tank walls, depth test without write, alpha blended
//   overlay     status text panel, no depth, alpha blended
// SPIR-V comes from files (see shader_directory()); a missing file is an
// InputError naming it.
#pragma once

#include <string>

#include "render/context.hpp"
#include "render/vk_util.hpp"

namespace arfluid::render {

inline constexpr VkFormat kColorFormat = VK_FORMAT_B8G8R8A8_UNORM;

// $ARFLUID_SHADER_DIR when set, else the build tree's compiled shaders.
std::string shader_directory();

struct Pipelines {
  Pipelines(const VulkanContext& ctx, const std::string& shader_dir, VkFormat depth_format, VkExtent2D extent);

  UniqueRenderPass render_pass;
  UniqueDescriptorSetLayout set_layout;
  UniquePipelineLayout layout;
  UniquePipeline lit, water, lines, translucent, overlay;
};

// A depth format the device can render to (D32_SFLOAT preferred).
VkFormat pick_depth_format(const VulkanContext& ctx);

}  // namespace arfluid::render
