// See renderer.hpp. The per-frame path (render) allocates nothing once the
// liquid buffers have grown to the largest mesh seen; geometry for solids and
// the tank is remade only when their shapes change.
#include "render/renderer.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "render/cpu_device_heap.hpp"
#include "render/font.hpp"
#include "render/gpu_layout.hpp"
#include "render/gpu_memory.hpp"
#include "render/pipelines.hpp"
#include "render/shapes.hpp"
#include "render/swapchain.hpp"
#include "render/vk_util.hpp"
#include "render/window.hpp"
#include "runtime/errors.hpp"
#include "runtime/time.hpp"

namespace arfluid::render {
namespace {

constexpr std::uint32_t kOverlayWidth = 640;
constexpr std::uint32_t kOverlayHeight = 120;
constexpr int kOverlayScale = 2;

// Colours (linear RGBA) of what is not the liquid.
constexpr std::array<float, 4> kSolidColor{0.85f, 0.55f, 0.25f, 1.0f};
constexpr std::array<float, 4> kWireColor{1.0f, 0.9f, 0.3f, 1.0f};
constexpr std::array<float, 4> kTankWallColor{0.7f, 0.85f, 1.0f, 0.15f};
constexpr std::array<float, 4> kTankEdgeColor{0.8f, 0.9f, 1.0f, 0.9f};
constexpr std::array<std::array<float, 4>, 3> kAxisColors{{{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}}};

// Geometry made on the CPU once and kept in host-visible buffers.
struct StaticMesh {
  Buffer positions, normals, indices;
  std::uint32_t index_count = 0;
};

template <typename T>
Buffer upload(const VulkanContext& ctx, const std::vector<T>& data, VkBufferUsageFlags usage) {
  Buffer b(ctx, std::max<VkDeviceSize>(sizeof(T) * data.size(), 4), usage, true);
  std::memcpy(b.mapped(), data.data(), sizeof(T) * data.size());
  return b;
}

StaticMesh upload(const VulkanContext& ctx, const TriangleMesh& m) {
  StaticMesh s;
  s.positions = upload(ctx, m.positions, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  s.normals = upload(ctx, m.normals, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  s.indices = upload(ctx, m.indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  s.index_count = static_cast<std::uint32_t>(m.indices.size());
  return s;
}

StaticMesh upload(const VulkanContext& ctx, const LineMesh& m) {
  StaticMesh s;
  s.positions = upload(ctx, m.positions, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  s.indices = upload(ctx, m.indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  s.index_count = static_cast<std::uint32_t>(m.indices.size());
  return s;
}

struct SolidKey {
  sim::SolidType type;
  float radius;
  Eigen::Vector3f half_extents;
  float half_length;
  bool operator==(const SolidKey& o) const {
    return type == o.type && radius == o.radius && half_extents == o.half_extents && half_length == o.half_length;
  }
};

struct SolidGeometry {
  SolidKey key;
  StaticMesh filled, wire;
};

void store(float* dst, const Eigen::Matrix4f& m) { std::memcpy(dst, m.data(), 16 * sizeof(float)); }
void store4(float* dst, const std::array<float, 4>& v) { std::memcpy(dst, v.data(), 4 * sizeof(float)); }

// Pixel size of the overlay panel for `text` (drawn at kOverlayMargin, scale kOverlayScale).
constexpr int kOverlayMargin = 6;
std::pair<std::uint32_t, std::uint32_t> overlay_extent(std::string_view text) {
  int lines = 1, columns = 0, longest = 0;
  for (char c : text) {
    if (c == '\n') {
      ++lines;
      columns = 0;
    } else {
      longest = std::max(longest, ++columns);
    }
  }
  const int w = 2 * kOverlayMargin + longest * kGlyphAdvance * kOverlayScale - kOverlayScale;
  const int h = 2 * kOverlayMargin + ((lines - 1) * kLineAdvance + kGlyphHeight) * kOverlayScale;
  return {std::min<std::uint32_t>(static_cast<std::uint32_t>(w), kOverlayWidth),
          std::min<std::uint32_t>(static_cast<std::uint32_t>(h), kOverlayHeight)};
}

bool has_distortion(const capture::CameraCalibration& c) {
  return std::any_of(c.distortion.begin(), c.distortion.end(), [](double k) { return k != 0.0; });
}

VkImageMemoryBarrier image_barrier(VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src,
                                   VkAccessFlags dst) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = src;
  b.dstAccessMask = dst;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  return b;
}

}  // namespace

struct Renderer::Impl {
  struct Slot {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    UniqueFence done;
    UniqueSemaphore acquired;
    Buffer uniforms;
    Buffer background_staging, overlay_staging, readback;
    Image background, overlay, color, depth;
    UniqueFramebuffer framebuffer;
    GrowableBuffer positions, normals, indices;
    VkDescriptorSet set = VK_NULL_HANDLE;
    UniqueQueryPool timestamps;  // 2 queries: top and bottom of the command buffer (when the device has them)
    bool in_flight = false;
    std::int64_t submit_ns = 0;
    FrameTiming timing;
  };

  Impl(const capture::CameraCalibration& calib_in, const RendererConfig& config_in, Window* window_in);
  ~Impl();
  void wait_slot(Slot& s);
  void update_geometry(const FrameInputs& in);
  void upload_background(Slot& s, const cv::Mat* image);
  void upload_liquid(Slot& s, const MeshView& mesh);
  void fill_uniforms(Slot& s, const Pose& T_world_camera);
  std::optional<std::uint32_t> acquire(Slot& s);
  void record(Slot& s, const FrameInputs& in, std::optional<std::uint32_t> swap_image);
  void push(VkCommandBuffer cmd, const Eigen::Matrix4f& world_from_model, const std::array<float, 4>& color,
            const std::array<float, 4>& rect = {0, 0, 0, 0});
  void draw_mesh(VkCommandBuffer cmd, const StaticMesh& m, bool with_normals);

  capture::CameraCalibration calib;
  RendererConfig config;
  Window* window;
  std::uint32_t width, height;
  Eigen::Matrix4f clip_from_camera;

  // Destroyed last (declared first): everything below lives on its device.
  std::unique_ptr<VulkanContext> ctx;
  std::unique_ptr<Pipelines> pipelines;
  std::unique_ptr<Swapchain> swapchain;
  UniqueCommandPool command_pool;
  UniqueDescriptorPool descriptor_pool;
  UniqueSampler linear_sampler, nearest_sampler;
  std::vector<Slot> slots;
  std::size_t next_slot = 0;
  std::optional<std::size_t> newest_slot;

  StaticMesh axes;
  std::vector<SolidGeometry> solid_geometry;  // one per solid of the last frame, in order
  std::optional<Tank> tank_key;
  StaticMesh tank_walls, tank_edges;

  cv::Mat undistort_map1, undistort_map2, undistorted;
  FrameTiming last;
  bool gpu_timestamps = false;   // the queue writes timestamps (timestampValidBits > 0, graphics and compute)
  double timestamp_period_ns = 1.0;
  std::uint64_t timestamp_mask = ~0ull;
  RendererStats counters;
  bool swapchain_stale = false;
};

Renderer::Impl::Impl(const capture::CameraCalibration& calib_in, const RendererConfig& config_in, Window* window_in)
    : calib(calib_in), config(config_in), window(window_in) {
  if (calib.image_width <= 0 || calib.image_height <= 0 || calib.fx() <= 0 || calib.fy() <= 0)
    throw InputError("calibration", "image size and focal lengths must be positive");
  if (config.frames_in_flight < 1 || config.frames_in_flight > 4)
    throw InputError("renderer", "frames_in_flight must be 1..4, not " + std::to_string(config.frames_in_flight));
  if (!(config.depth.near_m > 0 && config.depth.far_m > config.depth.near_m))
    throw InputError("renderer", "depth range needs 0 < near < far");
  if (config.shader_dir.empty()) config.shader_dir = shader_directory();
  width = static_cast<std::uint32_t>(calib.image_width);
  height = static_cast<std::uint32_t>(calib.image_height);
  clip_from_camera = render::clip_from_camera(calib, config.depth);

  ContextConfig cc;
  cc.validation = config.validation;
  if (window) {
    cc.instance_extensions = window->instance_extensions();
    cc.create_surface = [w = window](VkInstance instance) { return w->create_surface(instance); };
  }
  ctx = std::make_unique<VulkanContext>(cc);
  if (ctx->properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU) keep_freed_memory_in_heap();
  const VkDevice dev = ctx->device();
  const VkExtent2D extent{width, height};
  const VkFormat depth_format = pick_depth_format(*ctx);
  pipelines = std::make_unique<Pipelines>(*ctx, config.shader_dir, depth_format, extent);
  if (window) swapchain = std::make_unique<Swapchain>(*ctx, window->framebuffer_extent(), config.vsync);

  VkCommandPoolCreateInfo cpi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  cpi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  cpi.queueFamilyIndex = ctx->queue_family();
  VkCommandPool pool = VK_NULL_HANDLE;
  vk_check(vkCreateCommandPool(dev, &cpi, nullptr, &pool), "vkCreateCommandPool");
  command_pool = UniqueCommandPool(dev, pool);

  const std::uint32_t n = static_cast<std::uint32_t>(config.frames_in_flight);
  const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, n},
                                         {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2 * n}};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.maxSets = n;
  dpi.poolSizeCount = 2;
  dpi.pPoolSizes = sizes;
  VkDescriptorPool dp = VK_NULL_HANDLE;
  vk_check(vkCreateDescriptorPool(dev, &dpi, nullptr, &dp), "vkCreateDescriptorPool");
  descriptor_pool = UniqueDescriptorPool(dev, dp);

  for (VkFilter filter : {VK_FILTER_LINEAR, VK_FILTER_NEAREST}) {
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = si.minFilter = filter;
    si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    si.maxLod = 0.0f;
    VkSampler s = VK_NULL_HANDLE;
    vk_check(vkCreateSampler(dev, &si, nullptr, &s), "vkCreateSampler");
    (filter == VK_FILTER_LINEAR ? linear_sampler : nearest_sampler) = UniqueSampler(dev, s);
  }

  {
    std::uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(ctx->physical_device(), &families, nullptr);
    std::vector<VkQueueFamilyProperties> props(families);
    vkGetPhysicalDeviceQueueFamilyProperties(ctx->physical_device(), &families, props.data());
    const std::uint32_t bits = ctx->queue_family() < families ? props[ctx->queue_family()].timestampValidBits : 0;
    gpu_timestamps = bits > 0 && ctx->properties().limits.timestampComputeAndGraphics == VK_TRUE;
    timestamp_period_ns = ctx->properties().limits.timestampPeriod;
    timestamp_mask = bits >= 64 ? ~0ull : (1ull << bits) - 1;
  }

  const VkDeviceSize image_bytes = VkDeviceSize{width} * height * 4;
  slots.resize(n);
  for (Slot& s : slots) {
    if (gpu_timestamps) {
      VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
      qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
      qi.queryCount = 2;
      VkQueryPool pool = VK_NULL_HANDLE;
      vk_check(vkCreateQueryPool(dev, &qi, nullptr, &pool), "vkCreateQueryPool");
      s.timestamps = UniqueQueryPool(dev, pool);
    }
    VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cai.commandPool = command_pool;
    cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cai.commandBufferCount = 1;
    vk_check(vkAllocateCommandBuffers(dev, &cai, &s.cmd), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    VkFence f = VK_NULL_HANDLE;
    vk_check(vkCreateFence(dev, &fi, nullptr, &f), "vkCreateFence");
    s.done = UniqueFence(dev, f);
    VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore sem = VK_NULL_HANDLE;
    vk_check(vkCreateSemaphore(dev, &sci, nullptr, &sem), "vkCreateSemaphore");
    s.acquired = UniqueSemaphore(dev, sem);

    s.uniforms = Buffer(*ctx, sizeof(FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
    s.background_staging = Buffer(*ctx, image_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
    std::memset(s.background_staging.mapped(), 0, image_bytes);
    s.overlay_staging =
        Buffer(*ctx, VkDeviceSize{kOverlayWidth} * kOverlayHeight, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
    s.readback = Buffer(*ctx, image_bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    s.background = Image(*ctx, width, height, VK_FORMAT_B8G8R8A8_UNORM,
                         VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    s.overlay = Image(*ctx, kOverlayWidth, kOverlayHeight, VK_FORMAT_R8_UNORM,
                      VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    s.color = Image(*ctx, width, height, kColorFormat,
                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                    VK_IMAGE_ASPECT_COLOR_BIT);
    s.depth = Image(*ctx, width, height, depth_format, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                    VK_IMAGE_ASPECT_DEPTH_BIT);
    const VkImageView views[2] = {s.color.view(), s.depth.view()};
    VkFramebufferCreateInfo fbi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fbi.renderPass = pipelines->render_pass;
    fbi.attachmentCount = 2;
    fbi.pAttachments = views;
    fbi.width = width;
    fbi.height = height;
    fbi.layers = 1;
    VkFramebuffer fb = VK_NULL_HANDLE;
    vk_check(vkCreateFramebuffer(dev, &fbi, nullptr, &fb), "vkCreateFramebuffer");
    s.framebuffer = UniqueFramebuffer(dev, fb);
    s.positions = GrowableBuffer(*ctx, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    s.normals = GrowableBuffer(*ctx, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    s.indices = GrowableBuffer(*ctx, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);

    VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    dai.descriptorPool = descriptor_pool;
    dai.descriptorSetCount = 1;
    const VkDescriptorSetLayout set_layout = pipelines->set_layout;
    dai.pSetLayouts = &set_layout;
    vk_check(vkAllocateDescriptorSets(dev, &dai, &s.set), "vkAllocateDescriptorSets");
    const VkDescriptorBufferInfo ubo{s.uniforms.get(), 0, sizeof(FrameUniforms)};
    const VkDescriptorImageInfo bg{linear_sampler, s.background.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    const VkDescriptorImageInfo ov{nearest_sampler, s.overlay.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet w[3]{};
    for (int i = 0; i < 3; ++i) {
      w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      w[i].dstSet = s.set;
      w[i].dstBinding = static_cast<std::uint32_t>(i);
      w[i].descriptorCount = 1;
      w[i].descriptorType = i == 0 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    }
    w[0].pBufferInfo = &ubo;
    w[1].pImageInfo = &bg;
    w[2].pImageInfo = &ov;
    vkUpdateDescriptorSets(dev, 3, w, 0, nullptr);
  }

  LineMesh axis_lines;
  axis_lines.positions = {Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(),
                          Eigen::Vector3f::UnitZ()};
  axis_lines.indices = {0, 1, 0, 2, 0, 3};
  axes = upload(*ctx, axis_lines);

  if (config.undistort_background && has_distortion(calib)) {
    cv::initUndistortRectifyMap(calib.camera_matrix, calib.distortion, cv::noArray(), calib.camera_matrix,
                                cv::Size(calib.image_width, calib.image_height), CV_16SC2, undistort_map1,
                                undistort_map2);
    undistorted.create(calib.image_height, calib.image_width, CV_8UC3);
  }
}

Renderer::Impl::~Impl() {
  if (ctx) vkDeviceWaitIdle(ctx->device());
}

void Renderer::Impl::wait_slot(Slot& s) {
  const VkFence fence = s.done;
  vk_check(vkWaitForFences(ctx->device(), 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  if (s.in_flight) {
    s.timing.submit_to_present_ns = now_ns() - s.submit_ns;
    s.timing.submit_ns = s.submit_ns;
    s.timing.gpu_ns = -1;
    if (gpu_timestamps) {
      std::uint64_t t[2] = {0, 0};
      vk_check(vkGetQueryPoolResults(ctx->device(), s.timestamps.get(), 0, 2, sizeof t, t, sizeof t[0],
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
               "vkGetQueryPoolResults");
      const std::uint64_t ticks = ((t[1] & timestamp_mask) - (t[0] & timestamp_mask)) & timestamp_mask;
      s.timing.gpu_ns = static_cast<std::int64_t>(static_cast<double>(ticks) * timestamp_period_ns);
    }
    s.in_flight = false;
    last = s.timing;
  }
}

void Renderer::Impl::update_geometry(const FrameInputs& in) {
  bool same = solid_geometry.size() == in.solids.size();
  for (std::size_t i = 0; same && i < in.solids.size(); ++i) {
    const Solid& s = in.solids[i];
    same = solid_geometry[i].key == SolidKey{s.type, s.radius, s.half_extents, s.half_length};
  }
  const bool same_tank = tank_key.has_value() == in.tank.has_value() &&
                         (!in.tank || (tank_key->min == in.tank->min && tank_key->max == in.tank->max));
  if (same && same_tank) return;

  // Frames in flight may still draw the old geometry.
  vk_check(vkDeviceWaitIdle(ctx->device()), "vkDeviceWaitIdle");
  ++counters.geometry_rebuilds;
  if (!same) {
    solid_geometry.clear();
    for (const Solid& s : in.solids) {
      if (!(s.radius >= 0.0f) || !(s.half_extents.array() >= 0.0f).all() || !(s.half_length >= 0.0f))
        throw InputError("solid", "radius, half extents and half length must be >= 0");
      SolidGeometry g{{s.type, s.radius, s.half_extents, s.half_length}, {}, {}};
      switch (s.type) {
        case sim::SolidType::sphere:
          g.filled = upload(*ctx, make_uv_sphere(s.radius, 24, 48));
          g.wire = upload(*ctx, make_wire_sphere(s.radius, 8, 48));
          break;
        case sim::SolidType::box:
          g.filled = upload(*ctx, make_box(s.half_extents));
          g.wire = upload(*ctx, make_wire_box(s.half_extents));
          break;
        case sim::SolidType::capsule:
          g.filled = upload(*ctx, make_capsule(s.radius, s.half_length, 24, 48));
          g.wire = upload(*ctx, make_wire_capsule(s.radius, s.half_length, 48));
          break;
      }
      solid_geometry.push_back(std::move(g));
    }
  }
  if (!same_tank) {
    tank_key = in.tank;
    tank_walls = {};
    tank_edges = {};
    if (in.tank) {
      if (!(in.tank->max.array() > in.tank->min.array()).all()) throw InputError("tank", "max must exceed min");
      tank_walls = upload(*ctx, make_box(in.tank->min, in.tank->max));
      LineMesh edges = make_wire_box(0.5f * (in.tank->max - in.tank->min));
      const Eigen::Vector3f centre = 0.5f * (in.tank->max + in.tank->min);
      for (auto& p : edges.positions) p += centre;
      tank_edges = upload(*ctx, edges);
    }
  }
}

void Renderer::Impl::upload_background(Slot& s, const cv::Mat* image) {
  cv::Mat staging(static_cast<int>(height), static_cast<int>(width), CV_8UC4, s.background_staging.mapped());
  if (!image) {
    staging.setTo(cv::Scalar(0, 0, 0, 255));  // opaque black
    return;
  }
  if (image->type() != CV_8UC3 || image->cols != static_cast<int>(width) || image->rows != static_cast<int>(height)) {
    throw InputError("background image", "is " + std::to_string(image->cols) + "x" + std::to_string(image->rows) +
                                             " with " + std::to_string(image->channels()) +
                                             " channel(s); the calibration needs " + std::to_string(width) + "x" +
                                             std::to_string(height) + " 8-bit BGR");
  }
  const cv::Mat* source = image;
  if (!undistort_map1.empty()) {
    cv::remap(*image, undistorted, undistort_map1, undistort_map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    source = &undistorted;
  }
  cv::cvtColor(*source, staging, cv::COLOR_BGR2BGRA);
  if (staging.data != s.background_staging.mapped())
    throw std::logic_error("render: background conversion reallocated instead of writing the staging buffer");
}

void Renderer::Impl::upload_liquid(Slot& s, const MeshView& mesh) {
  const std::size_t nv = mesh.positions.size(), ni = mesh.indices.size();
  if (mesh.normals.size() != nv || ni % 3 != 0) {
    throw InputError("liquid mesh", std::to_string(nv) + " positions, " + std::to_string(mesh.normals.size()) +
                                        " normals, " + std::to_string(ni) +
                                        " indices: needs one normal per position and three indices per triangle");
  }
  if (ni == 0) return;
  if (*std::max_element(mesh.indices.begin(), mesh.indices.end()) >= nv)
    throw InputError("liquid mesh", "an index refers past the last of its " + std::to_string(nv) + " vertices");
  const VkDeviceSize vbytes = nv * sizeof(Eigen::Vector3f), ibytes = ni * sizeof(std::uint32_t);
  const std::uint64_t before = s.positions.reallocations() + s.normals.reallocations() + s.indices.reallocations();
  s.positions.reserve(vbytes);
  s.normals.reserve(vbytes);
  s.indices.reserve(ibytes);
  counters.liquid_reallocations +=
      s.positions.reallocations() + s.normals.reallocations() + s.indices.reallocations() - before;
  std::memcpy(s.positions.mapped(), mesh.positions.data(), vbytes);
  std::memcpy(s.normals.mapped(), mesh.normals.data(), vbytes);
  std::memcpy(s.indices.mapped(), mesh.indices.data(), ibytes);
}

void Renderer::Impl::fill_uniforms(Slot& s, const Pose& T_world_camera) {
  FrameUniforms u{};
  const Eigen::Matrix4f view = camera_from_world(T_world_camera);
  store(u.clip_from_world, clip_from_camera * view);
  store(u.view_from_world, view);
  const Eigen::Vector3f eye = T_world_camera.translation().cast<float>();
  const Eigen::Vector3f light = Eigen::Vector3f(0.3f, -0.4f, 1.0f).normalized();  // world z is up
  store4(u.camera_pos_world, {eye.x(), eye.y(), eye.z(), 1.0f});
  store4(u.light_dir_world, {light.x(), light.y(), light.z(), 0.0f});
  store4(u.env_zenith, {0.75f, 0.85f, 1.0f, 1.0f});
  store4(u.env_horizon, {0.35f, 0.42f, 0.5f, 1.0f});
  store4(u.water_tint, {0.8f, 0.93f, 1.0f, 0.02f});  // F0 = ((1.33 - 1) / (1.33 + 1))^2
  store4(u.params, {0.03f, static_cast<float>(width), static_cast<float>(height), 0.0f});
  std::memcpy(s.uniforms.mapped(), &u, sizeof(u));
}

std::optional<std::uint32_t> Renderer::Impl::acquire(Slot& s) {
  const VkExtent2D want = window->framebuffer_extent();
  if (want.width == 0 || want.height == 0) return std::nullopt;  // minimised: nothing to present
  const VkExtent2D have = swapchain->extent();
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (swapchain_stale || want.width != have.width || want.height != have.height) {
      vk_check(vkDeviceWaitIdle(ctx->device()), "vkDeviceWaitIdle");
      swapchain->recreate(want);
      swapchain_stale = false;
      ++counters.swapchain_recreations;
    }
    std::uint32_t index = 0;
    const VkResult r =
        vkAcquireNextImageKHR(ctx->device(), swapchain->get(), UINT64_MAX, s.acquired, VK_NULL_HANDLE, &index);
    if (r == VK_SUCCESS || r == VK_SUBOPTIMAL_KHR) {
      swapchain_stale = r == VK_SUBOPTIMAL_KHR;
      return index;
    }
    if (r != VK_ERROR_OUT_OF_DATE_KHR) vk_check(r, "vkAcquireNextImageKHR");
    swapchain_stale = true;
  }
  return std::nullopt;
}

void Renderer::Impl::push(VkCommandBuffer cmd, const Eigen::Matrix4f& world_from_model,
                          const std::array<float, 4>& color, const std::array<float, 4>& rect) {
  DrawPush p{};
  store(p.world_from_model, world_from_model);
  store4(p.color, color);
  store4(p.rect, rect);
  vkCmdPushConstants(cmd, pipelines->layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                     sizeof(p), &p);
}

void Renderer::Impl::draw_mesh(VkCommandBuffer cmd, const StaticMesh& m, bool with_normals) {
  if (m.index_count == 0) return;
  const VkBuffer vbs[2] = {m.positions.get(), m.normals.get()};
  const VkDeviceSize offsets[2] = {0, 0};
  vkCmdBindVertexBuffers(cmd, 0, with_normals ? 2 : 1, vbs, offsets);
  vkCmdBindIndexBuffer(cmd, m.indices.get(), 0, VK_INDEX_TYPE_UINT32);
  vkCmdDrawIndexed(cmd, m.index_count, 1, 0, 0, 0);
}

void Renderer::Impl::record(Slot& s, const FrameInputs& in, std::optional<std::uint32_t> swap_image) {
  const VkCommandBuffer cmd = s.cmd;
  vk_check(vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
  if (gpu_timestamps) {
    vkCmdResetQueryPool(cmd, s.timestamps.get(), 0, 2);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, s.timestamps.get(), 0);
  }

  // Camera image and overlay: staging -> sampled images, and the camera image
  // also straight into the colour target as the frame's background (a copy,
  // where a full-screen pass would cost a CPU rasteriser a shader run per
  // pixel). The previous frame of this slot finished reading them all (its
  // fence was waited for).
  const bool overlay = !in.overlay.empty();
  VkImageMemoryBarrier to_dst[3] = {
      image_barrier(s.background.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                    VK_ACCESS_TRANSFER_WRITE_BIT),
      image_barrier(s.overlay.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                    VK_ACCESS_TRANSFER_WRITE_BIT),
      image_barrier(s.color.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                    VK_ACCESS_TRANSFER_WRITE_BIT)};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 3, to_dst);
  VkBufferImageCopy copy{};
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {width, height, 1};
  vkCmdCopyBufferToImage(cmd, s.background_staging.get(), s.background.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                         &copy);
  vkCmdCopyBufferToImage(cmd, s.background_staging.get(), s.color.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                         &copy);
  copy.imageExtent = {kOverlayWidth, kOverlayHeight, 1};
  vkCmdCopyBufferToImage(cmd, s.overlay_staging.get(), s.overlay.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                         &copy);
  VkImageMemoryBarrier to_read[2] = {
      image_barrier(s.background.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                    VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT),
      image_barrier(s.overlay.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                    VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT)};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, 0, nullptr, 0,
                       nullptr, 2, to_read);

  VkClearValue clear[2]{};  // the colour target is loaded (it holds the camera image), depth cleared
  clear[1].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rp.renderPass = pipelines->render_pass;
  rp.framebuffer = s.framebuffer;
  rp.renderArea = {{0, 0}, {width, height}};
  rp.clearValueCount = 2;
  rp.pClearValues = clear;
  vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines->layout, 0, 1, &s.set, 0, nullptr);
  const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();

  const bool filled = in.solid_style != SolidStyle::kWireframe;
  const bool wire = in.solid_style != SolidStyle::kFilled;
  if (filled && !in.solids.empty()) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines->lit);
    for (std::size_t i = 0; i < in.solids.size(); ++i) {
      push(cmd, world_from_solid(in.solids[i]), kSolidColor);
      draw_mesh(cmd, solid_geometry[i].filled, true);
    }
  }

  if (!in.liquid.indices.empty()) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines->water);
    push(cmd, identity, {0, 0, 0, 0});
    const VkBuffer vbs[2] = {s.positions.get(), s.normals.get()};
    const VkDeviceSize offsets[2] = {0, 0};
    vkCmdBindVertexBuffers(cmd, 0, 2, vbs, offsets);
    vkCmdBindIndexBuffer(cmd, s.indices.get(), 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, static_cast<std::uint32_t>(in.liquid.indices.size()), 1, 0, 0, 0);
  }

  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines->lines);
  if (wire) {
    for (std::size_t i = 0; i < in.solids.size(); ++i) {
      push(cmd, world_from_solid(in.solids[i]), kWireColor);
      draw_mesh(cmd, solid_geometry[i].wire, false);
    }
  }
  if (in.tank) {
    push(cmd, identity, kTankEdgeColor);
    draw_mesh(cmd, tank_edges, false);
  }
  if (!in.axes.empty()) {
    const VkBuffer vb = axes.positions.get();
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
    vkCmdBindIndexBuffer(cmd, axes.indices.get(), 0, VK_INDEX_TYPE_UINT32);
    for (const Pose& T_world_marker : in.axes) {
      const Eigen::Matrix4f model =
          T_world_marker.matrix().cast<float>() * Eigen::Vector4f(in.axis_length_m, in.axis_length_m,
                                                                  in.axis_length_m, 1.0f).asDiagonal();
      for (std::uint32_t axis = 0; axis < 3; ++axis) {
        push(cmd, model, kAxisColors[axis]);
        vkCmdDrawIndexed(cmd, 2, 1, 2 * axis, 0, 0);
      }
    }
  }

  if (in.tank) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines->translucent);
    push(cmd, identity, kTankWallColor);
    draw_mesh(cmd, tank_walls, false);
  }

  if (overlay) {
    // A panel just big enough for the text, 8 px in from the top-left corner,
    // one overlay texel per pixel; color.xy carries the panel's share of the texture.
    const auto [text_w, text_h] = overlay_extent(in.overlay);
    const float w = static_cast<float>(text_w), h = static_cast<float>(text_h);
    const float x0 = 8.0f, y0 = 8.0f;
    const auto ndc_x = [&](float px) { return 2.0f * px / static_cast<float>(width) - 1.0f; };
    const auto ndc_y = [&](float py) { return 2.0f * py / static_cast<float>(height) - 1.0f; };
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines->overlay);
    push(cmd, identity, {w / kOverlayWidth, h / kOverlayHeight, 0, 0},
         {ndc_x(x0), ndc_y(y0), ndc_x(x0 + w), ndc_y(y0 + h)});
    vkCmdDraw(cmd, 4, 1, 0, 0);
  }
  vkCmdEndRenderPass(cmd);

  // The render pass left the colour target in TRANSFER_SRC_OPTIMAL.
  if (config.read_back) {
    VkBufferImageCopy out{};
    out.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    out.imageExtent = {width, height, 1};
    vkCmdCopyImageToBuffer(cmd, s.color.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, s.readback.get(), 1, &out);
    VkBufferMemoryBarrier to_host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    to_host.srcQueueFamilyIndex = to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_host.buffer = s.readback.get();
    to_host.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &to_host,
                         0, nullptr);
  }
  if (swap_image) {
    const VkImage target = swapchain->image(*swap_image);
    // Waits on the acquire semaphore at the transfer stage (see submit), which this barrier chains to.
    VkImageMemoryBarrier to_blit = image_barrier(target, VK_IMAGE_LAYOUT_UNDEFINED,
                                                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT);
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                         nullptr, 1, &to_blit);
    const VkExtent2D e = swapchain->extent();
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {static_cast<std::int32_t>(width), static_cast<std::int32_t>(height), 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstOffsets[1] = {static_cast<std::int32_t>(e.width), static_cast<std::int32_t>(e.height), 1};
    vkCmdBlitImage(cmd, s.color.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
    VkImageMemoryBarrier to_present = image_barrier(target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                                    VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_ACCESS_TRANSFER_WRITE_BIT, 0);
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, nullptr, 0,
                         nullptr, 1, &to_present);
  }
  if (gpu_timestamps) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, s.timestamps.get(), 1);
  vk_check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
}

Renderer::Renderer(const capture::CameraCalibration& calib, const RendererConfig& config, Window* window)
    : impl_(std::make_unique<Impl>(calib, config, window)) {}

Renderer::~Renderer() = default;

void Renderer::render(const FrameInputs& in) {
  Impl& r = *impl_;
  Impl::Slot& s = r.slots[r.next_slot];
  r.wait_slot(s);
  const std::int64_t t0 = now_ns();
  r.update_geometry(in);
  r.upload_background(s, in.background);
  r.upload_liquid(s, in.liquid);
  if (!in.overlay.empty()) {
    cv::Mat coverage(static_cast<int>(kOverlayHeight), static_cast<int>(kOverlayWidth), CV_8UC1,
                     s.overlay_staging.mapped());
    coverage.setTo(cv::Scalar::all(0));
    draw_text(coverage, kOverlayMargin, kOverlayMargin, in.overlay, kOverlayScale);
  }
  r.fill_uniforms(s, in.T_world_camera);
  const std::int64_t t1 = now_ns();

  const std::optional<std::uint32_t> swap_image = r.window ? r.acquire(s) : std::nullopt;
  r.record(s, in, swap_image);
  const VkFence fence = s.done;
  vk_check(vkResetFences(r.ctx->device(), 1, &fence), "vkResetFences");
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &s.cmd;
  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkSemaphore render_done = VK_NULL_HANDLE;
  const VkSemaphore acquired = s.acquired;
  if (swap_image) {
    render_done = r.swapchain->render_done(*swap_image);
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &acquired;
    si.pWaitDstStageMask = &wait_stage;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &render_done;
  }
  s.submit_ns = now_ns();
  vk_check(vkQueueSubmit(r.ctx->queue(), 1, &si, fence), "vkQueueSubmit");
  s.in_flight = true;
  if (swap_image) {
    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &render_done;
    pi.swapchainCount = 1;
    const VkSwapchainKHR sc = r.swapchain->get();
    pi.pSwapchains = &sc;
    pi.pImageIndices = &*swap_image;
    const VkResult pr = vkQueuePresentKHR(r.ctx->queue(), &pi);
    if (pr == VK_SUBOPTIMAL_KHR || pr == VK_ERROR_OUT_OF_DATE_KHR)
      r.swapchain_stale = true;
    else
      vk_check(pr, "vkQueuePresentKHR");
  }
  const std::int64_t t2 = now_ns();
  s.timing.upload_ns = t1 - t0;
  s.timing.draw_ns = t2 - t1;
  s.timing.submit_to_present_ns = 0;
  r.newest_slot = r.next_slot;
  r.next_slot = (r.next_slot + 1) % r.slots.size();
  ++r.counters.frames;
}

FrameTiming Renderer::finish() {
  Impl& r = *impl_;
  // Oldest first, so `last` ends as the newest frame's timing.
  for (std::size_t i = 0; i < r.slots.size(); ++i) r.wait_slot(r.slots[(r.next_slot + i) % r.slots.size()]);
  return r.last;
}

void Renderer::read_frame(cv::Mat& bgr) {
  Impl& r = *impl_;
  if (!r.config.read_back) throw std::logic_error("render: read_frame needs RendererConfig::read_back");
  if (!r.newest_slot) throw std::logic_error("render: read_frame before any frame was rendered");
  Impl::Slot& s = r.slots[*r.newest_slot];
  r.wait_slot(s);
  const cv::Mat bgra(static_cast<int>(r.height), static_cast<int>(r.width), CV_8UC4, s.readback.mapped());
  cv::cvtColor(bgra, bgr, cv::COLOR_BGRA2BGR);
}

FrameTiming Renderer::last_timing() const noexcept { return impl_->last; }

RendererStats Renderer::stats() const noexcept {
  RendererStats st = impl_->counters;
  st.validation_messages = impl_->ctx->validation_messages();
  st.liquid_buffer_bytes = 0;
  for (const auto& s : impl_->slots)
    st.liquid_buffer_bytes += s.positions.capacity() + s.normals.capacity() + s.indices.capacity();
  return st;
}

const VulkanContext& Renderer::context() const noexcept { return *impl_->ctx; }

const Eigen::Matrix4f& Renderer::clip_from_camera_matrix() const noexcept { return impl_->clip_from_camera; }

}  // namespace arfluid::render
