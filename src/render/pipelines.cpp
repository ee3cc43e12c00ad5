// See pipelines.hpp.
#include "render/pipelines.hpp"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "render/gpu_layout.hpp"
#include "runtime/errors.hpp"

namespace arfluid::render {
namespace {

UniqueShaderModule load_shader(VkDevice dev, const std::string& dir, const char* name) {
  const std::string path = dir + "/" + name + ".spv";
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    throw InputError(path, "SPIR-V shader is missing (build the arfluid_shaders target, or point "
                           "ARFLUID_SHADER_DIR at a folder of compiled shaders)");
  }
  const std::streamsize size = in.tellg();
  if (size <= 0 || size % 4 != 0) throw InputError(path, "not a SPIR-V file (size " + std::to_string(size) + ")");
  std::vector<std::uint32_t> code(static_cast<std::size_t>(size) / 4);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(code.data()), size);
  if (!in || code[0] != 0x07230203u) throw InputError(path, "not a SPIR-V file (bad magic number)");
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = static_cast<std::size_t>(size);
  ci.pCode = code.data();
  VkShaderModule m = VK_NULL_HANDLE;
  vk_check(vkCreateShaderModule(dev, &ci, nullptr, &m), "vkCreateShaderModule");
  return UniqueShaderModule(dev, m);
}

enum class VertexInput { kNone, kPosition, kPositionNormal };

struct PipelineDesc {
  VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE;
  VertexInput input = VertexInput::kNone;
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkCullModeFlags cull = VK_CULL_MODE_NONE;
  bool depth_test = false, depth_write = false, blend = false;
};

UniquePipeline make_pipeline(VkDevice dev, const Pipelines& p, VkExtent2D extent, const PipelineDesc& d) {
  VkPipelineShaderStageCreateInfo stages[2]{};
  stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, d.vert,
               "main", nullptr};
  stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, d.frag,
               "main", nullptr};

  // Positions and normals live in separate buffers (bindings 0 and 1), as
  // the mesh stage stores them, so they are copied without interleaving.
  const VkVertexInputBindingDescription bindings[2] = {{0, 12, VK_VERTEX_INPUT_RATE_VERTEX},
                                                       {1, 12, VK_VERTEX_INPUT_RATE_VERTEX}};
  const VkVertexInputAttributeDescription attributes[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                           {1, 1, VK_FORMAT_R32G32B32_SFLOAT, 0}};
  const std::uint32_t streams = d.input == VertexInput::kNone ? 0 : d.input == VertexInput::kPosition ? 1 : 2;
  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = streams;
  vi.pVertexBindingDescriptions = bindings;
  vi.vertexAttributeDescriptionCount = streams;
  vi.pVertexAttributeDescriptions = attributes;

  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = d.topology;

  const VkViewport viewport{0, 0, static_cast<float>(extent.width), static_cast<float>(extent.height), 0, 1};
  const VkRect2D scissor{{0, 0}, extent};
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.pViewports = &viewport;
  vp.scissorCount = 1;
  vp.pScissors = &scissor;

  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = d.cull;
  // CCW-outward triangles in the OpenCV camera frame come out with positive
  // Vulkan area (y down), i.e. counter-clockwise: see projection.cpp.
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;

  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;

  VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  ds.depthTestEnable = d.depth_test;
  ds.depthWriteEnable = d.depth_write;
  ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;

  VkPipelineColorBlendAttachmentState blend{};
  blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                         VK_COLOR_COMPONENT_A_BIT;
  if (d.blend) {
    blend.blendEnable = VK_TRUE;
    blend.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    blend.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend.colorBlendOp = VK_BLEND_OP_ADD;
    blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
    blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    blend.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = 1;
  cb.pAttachments = &blend;

  VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  gci.stageCount = 2;
  gci.pStages = stages;
  gci.pVertexInputState = &vi;
  gci.pInputAssemblyState = &ia;
  gci.pViewportState = &vp;
  gci.pRasterizationState = &rs;
  gci.pMultisampleState = &ms;
  gci.pDepthStencilState = &ds;
  gci.pColorBlendState = &cb;
  gci.layout = p.layout;
  gci.renderPass = p.render_pass;
  gci.subpass = 0;
  VkPipeline pipeline = VK_NULL_HANDLE;
  vk_check(vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &gci, nullptr, &pipeline), "vkCreateGraphicsPipelines");
  return UniquePipeline(dev, pipeline);
}

UniqueRenderPass make_render_pass(VkDevice dev, VkFormat depth_format) {
  VkAttachmentDescription att[2]{};
  att[0].format = kColorFormat;
  att[0].samples = VK_SAMPLE_COUNT_1_BIT;
  att[0].loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;  // the camera image, copied in before the pass
  att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[0].initialLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  att[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  att[1] = att[0];
  att[1].format = depth_format;
  att[1].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[1].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;

  const VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 1;
  sub.pColorAttachments = &color_ref;
  sub.pDepthStencilAttachment = &depth_ref;

  VkSubpassDependency deps[2]{};
  // The camera image was just copied into the colour target, which the pass
  // loads and draws over; the previous frame in this slot wrote depth, which
  // this frame clears.
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  deps[0].srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                         VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
  // The colour target is read by the transfer (readback copy, swapchain blit) after the pass.
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;

  VkRenderPassCreateInfo rci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rci.attachmentCount = 2;
  rci.pAttachments = att;
  rci.subpassCount = 1;
  rci.pSubpasses = &sub;
  rci.dependencyCount = 2;
  rci.pDependencies = deps;
  VkRenderPass rp = VK_NULL_HANDLE;
  vk_check(vkCreateRenderPass(dev, &rci, nullptr, &rp), "vkCreateRenderPass");
  return UniqueRenderPass(dev, rp);
}

}  // namespace

std::string shader_directory() {
  if (const char* env = std::getenv("ARFLUID_SHADER_DIR"); env && *env) return env;
  return ARFLUID_SHADER_BINARY_DIR;
}

VkFormat pick_depth_format(const VulkanContext& ctx) {
  for (VkFormat f : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_D32_SFLOAT_S8_UINT}) {
    VkFormatProperties props;
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), f, &props);
    if (props.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) return f;
  }
  throw std::runtime_error("Vulkan: the device has no usable depth format");
}

Pipelines::Pipelines(const VulkanContext& ctx, const std::string& shader_dir, VkFormat depth_format,
                     VkExtent2D extent) {
  const VkDevice dev = ctx.device();
  render_pass = make_render_pass(dev, depth_format);

  VkDescriptorSetLayoutBinding b[3]{};
  b[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  b[1] = {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  b[2] = {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo dl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dl.bindingCount = 3;
  dl.pBindings = b;
  VkDescriptorSetLayout set = VK_NULL_HANDLE;
  vk_check(vkCreateDescriptorSetLayout(dev, &dl, nullptr, &set), "vkCreateDescriptorSetLayout");
  set_layout = UniqueDescriptorSetLayout(dev, set);

  const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(DrawPush)};
  VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &set;
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &push;
  VkPipelineLayout l = VK_NULL_HANDLE;
  vk_check(vkCreatePipelineLayout(dev, &pl, nullptr, &l), "vkCreatePipelineLayout");
  layout = UniquePipelineLayout(dev, l);

  const auto surface_vert = load_shader(dev, shader_dir, "surface.vert");
  const auto lit_frag = load_shader(dev, shader_dir, "lit.frag");
  const auto water_vert = load_shader(dev, shader_dir, "water.vert");
  const auto water_frag = load_shader(dev, shader_dir, "water.frag");
  const auto flat_vert = load_shader(dev, shader_dir, "flat.vert");
  const auto flat_frag = load_shader(dev, shader_dir, "flat.frag");
  const auto overlay_vert = load_shader(dev, shader_dir, "overlay.vert");
  const auto overlay_frag = load_shader(dev, shader_dir, "overlay.frag");

  lit = make_pipeline(dev, *this, extent,
                      {surface_vert, lit_frag, VertexInput::kPositionNormal, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST,
                       VK_CULL_MODE_BACK_BIT, true, true, false});
  // The liquid surface is closed and CCW outward (mesh stage contract), so its
  // back faces are always behind its front faces: culling them halves the
  // triangles a CPU rasteriser has to set up.
  water = make_pipeline(dev, *this, extent,
                        {water_vert, water_frag, VertexInput::kPositionNormal, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST,
                         VK_CULL_MODE_BACK_BIT, true, true, false});
  lines = make_pipeline(dev, *this, extent,
                        {flat_vert, flat_frag, VertexInput::kPosition, VK_PRIMITIVE_TOPOLOGY_LINE_LIST,
                         VK_CULL_MODE_NONE, true, true, false});
  translucent = make_pipeline(dev, *this, extent,
                              {flat_vert, flat_frag, VertexInput::kPosition, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST,
                               VK_CULL_MODE_NONE, true, false, true});
  overlay = make_pipeline(dev, *this, extent,
                          {overlay_vert, overlay_frag, VertexInput::kNone, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP,
                           VK_CULL_MODE_NONE, false, false, true});
}

}  // namespace arfluid::render
