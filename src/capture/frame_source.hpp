// One interface for every frame source: a camera, a video file, an image
// sequence, or the synthetic camera.
//
// `grab()` returns the next frame stamped at grab time (`t_ns` = now_ns() when
// the frame was taken off the source, `frame_id` counting from 0) or nothing
// when a finite source has ended cleanly; a source that fails (a camera that
// stops delivering, a corrupt or truncated file) throws InputError naming it.
// Each frame also carries `media_ns`, the instant it shows on the source's own
// timeline from 0 at frame 0: id / fps for files and the synthetic camera
// (which may be read faster or slower than real time), grab time since the
// first grab for a live camera. Trackers filter on `media_ns`, so that motion
// models see the real spacing of frames however fast a file is read.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "capture/calibration.hpp"
#include "capture/charuco_board.hpp"
#include "capture/markers.hpp"
#include "runtime/pose.hpp"
#include "runtime/stamped.hpp"

namespace arfluid::capture {

// What the synthetic camera knows about the frame it drew.
struct FrameTruth {
  Pose T_world_camera = Pose::Identity();
  Pose T_world_tool = Pose::Identity();
  bool tool_visible = true;  // false while the script hides the tool
  double tool_visible_fraction = 1.0;  // share of the tool marker's area in the frame and not under the hand
};

struct Frame {
  cv::Mat bgr;                       // 8-bit, 3 channels
  std::int64_t media_ns = 0;         // on the source's timeline, 0 at frame 0
  std::optional<FrameTruth> truth;   // synthetic camera only
};

using StampedFrame = Stamped<Frame>;

// Frame `id` of a recorded source (a file, an image sequence): grabbed now,
// shown at id / fps on the recording's timeline.
inline StampedFrame stamp_recorded_frame(FrameId id, cv::Mat bgr, double fps) {
  const std::int64_t t_ns = now_ns();
  Frame f;
  f.bgr = std::move(bgr);
  f.media_ns = s_to_ns(static_cast<double>(id) / fps);
  return stamp(id, t_ns, std::move(f), t_ns);
}

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame, or nullopt when a finite source has ended cleanly
  // (end_reason() says how). Throws InputError naming the source on failure.
  virtual std::optional<StampedFrame> grab() = 0;
  virtual std::string name() const = 0;   // e.g. "camera 0", "clip.mp4"
  virtual cv::Size frame_size() const = 0;
  virtual double fps() const = 0;         // nominal rate, frames per second
  virtual bool live() const { return false; }  // true for cameras: frames come in real time
  std::string end_reason() const { return end_reason_; }

 protected:
  std::string end_reason_;
};

struct SourceOptions {
  std::string spec = "synthetic";  // camera index, video file, image pattern, synthetic[:still|fast|hidden|charuco]
  double fps = 0;                  // image sequences (default 30), camera request, synthetic (default 30)
  int width = 0, height = 0;       // camera request / synthetic size (default 1280x720)
  std::int64_t frames = -1;        // synthetic: number of frames (default 300 = 10 s at 30 fps; charuco: 18 views)
  double noise_sigma = -1;         // synthetic: image noise in grey levels (default 1)
  double blur_sigma = 0;           // synthetic: Gaussian blur in pixels (default none)
  double exposure_s = -1;          // synthetic: exposure time, s (default 1/60; 0: no motion blur)
  std::optional<CameraCalibration> calibration;  // synthetic: the lens it films through (default its exact one)
  std::optional<MarkerLayout> markers;  // synthetic: what to draw (default_marker_layout())
  CharucoBoardSpec charuco;        // synthetic:charuco: the board it films
};

// Opens the source a SRC string names; throws InputError naming it when it
// cannot be opened (no such camera or file, no frames, unreadable image).
std::unique_ptr<FrameSource> open_source(const SourceOptions& options);

}  // namespace arfluid::capture
