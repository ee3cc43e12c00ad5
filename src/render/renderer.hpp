// The AR renderer: composes the camera image with the virtual scene, drawn
// through the calibration's projection and the camera pose of that image.
//
// Frames go round a ring of `frames_in_flight` slots. Each slot owns every
// per-frame resource — command buffer, fence, uniform buffer, staging buffers
// for the camera image and the overlay, the liquid's vertex and index buffers
// (grown geometrically), colour and depth targets and a readback buffer — all
// made once, so a steady stream of frames allocates nothing. `render` waits
// only for the slot's previous frame, fills its mapped memory, records and
// submits (and presents, in window mode); the GPU works on it while the caller
// prepares the next one.
//
// The render target always has the calibration's size, so pixels are the
// camera's pixels; the window shows it scaled by a blit. The background is
// undistorted (cv::remap with maps made once) when the calibration has
// distortion and `undistort_background` is set, so that the pinhole
// projection of the virtual scene registers with it everywhere in the image;
// otherwise it is drawn as captured.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "capture/calibration.hpp"
#include "render/context.hpp"
#include "render/projection.hpp"
#include "render/scene.hpp"

namespace arfluid::render {

class Window;

struct RendererConfig {
  DepthRange depth;
  Validation validation = default_validation();
  std::string shader_dir;          // empty: shader_directory()
  bool undistort_background = true;
  bool read_back = true;           // copy every frame to host memory for read_frame()
  bool vsync = true;               // window mode: FIFO when on, else mailbox/immediate
  int frames_in_flight = 2;
};

struct FrameTiming {
  std::int64_t upload_ns = 0;             // CPU: camera image, liquid mesh, overlay and uniforms into mapped memory
  std::int64_t draw_ns = 0;               // CPU: recording, submit and present calls
  std::int64_t submit_to_present_ns = 0;  // submit until the frame was complete (swapchain image or host copy
                                          // ready), seen when its fence was waited for: exact after finish()
  std::int64_t submit_ns = 0;             // steady clock: when the frame was submitted
  // GPU: from the top to the bottom of the frame's command buffer, by two
  // timestamp queries; -1 where the device or its queue has no timestamps.
  std::int64_t gpu_ns = -1;
};

struct RendererStats {
  std::uint64_t frames = 0;
  std::uint64_t validation_messages = 0;
  std::uint64_t liquid_buffer_bytes = 0;     // capacity of the liquid buffers over all slots
  std::uint64_t liquid_reallocations = 0;
  std::uint64_t geometry_rebuilds = 0;       // solids/tank geometry remade because their shape changed
  std::uint64_t swapchain_recreations = 0;
};

class Renderer {
 public:
  // Throws InputError for a bad calibration, a missing shader file or no usable
  // Vulkan device. With a window, presents to it; the window must outlive the renderer.
  Renderer(const capture::CameraCalibration& calib, const RendererConfig& config, Window* window = nullptr);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws one frame. Throws InputError when the background's size or type, or
  // the liquid mesh, is malformed.
  void render(const FrameInputs& frame);

  // Waits until every submitted frame is complete; returns the newest one's timing.
  FrameTiming finish();

  // The newest frame as CV_8UC3 BGR of the calibration's size (waits for it).
  void read_frame(cv::Mat& bgr);

  FrameTiming last_timing() const noexcept;  // newest frame seen complete
  RendererStats stats() const noexcept;
  const VulkanContext& context() const noexcept;
  const Eigen::Matrix4f& clip_from_camera_matrix() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arfluid::render
