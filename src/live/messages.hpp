// What the live pipeline's stages hand each other (one type per seam).
//
//   capture --CameraFrame--> pose --TrackedCameraFrame--------------------> render
//                              \--ToolSample--> sim+mesh --Surface (Mailbox)--^
//
// Two clocks, never mixed in one field:
//   `grab_ns`   steady clock (runtime/time.hpp) when the frame left the source;
//               what latency is measured from.
//   `media_ns`  the frame's instant on the source's own timeline, 0 at frame 0
//               (id / fps for files and the synthetic camera, time since the
//               pipeline's start for a live camera). Filters, the pose history
//               and the simulation's step times are all on media time.
// In real time, media time m happens at steady time `media_origin_ns + m`.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "capture/frame_source.hpp"
#include "mesh/mesh.hpp"
#include "runtime/buffer_pool.hpp"
#include "runtime/pose.hpp"
#include "runtime/time.hpp"
#include "sim/solid.hpp"
#include "tracking/pose_filter.hpp"

namespace arfluid::live {

// A camera image in a pre-allocated buffer of the capture stage's pool.
using ImageRef = BufferPool<cv::Mat>::Handle;

struct CameraFrame {
  FrameId frame_id = kNoFrame;
  std::int64_t grab_ns = 0;
  std::int64_t media_ns = 0;
  std::int64_t pushed_ns = 0;  // steady clock: handed to the pose stage
  ImageRef image;
  std::optional<capture::FrameTruth> truth;  // synthetic source only
};

// A frame with the poses estimated for it, on its way to the renderer.
struct TrackedCameraFrame {
  CameraFrame frame;
  bool world_found = false;      // the board was measured in this frame
  bool camera_held = false;      // board lost: T_world_camera is the last good one
  Pose T_world_camera = Pose::Identity();
  bool tool_found = false;       // the tool marker was measured in this frame
  tracking::TrackState tool_state = tracking::TrackState::None;
  Pose T_world_tool = Pose::Identity();  // filtered, valid while the filter has a track
  std::int64_t pose_start_ns = 0;        // steady clock: the pose stage took the frame
  std::int64_t detect_done_ns = 0;       // steady clock: poses filtered, handed to the renderer
};

// The tool filter's output for one frame, on its way to the simulation's pose history.
struct ToolSample {
  FrameId frame_id = kNoFrame;
  std::int64_t grab_ns = 0;
  std::int64_t media_ns = 0;
  bool measured = false;  // the filter took a measurement in this frame (state Tracking)
  Pose T_world_tool = Pose::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s, world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, world
};

// The newest liquid surface and the solids of the same simulation step.
struct Surface {
  mesh::Mesh liquid;                 // liquid.frame_id: the newest frame whose pose the sim had used
  std::vector<sim::Solid> solids;    // where the simulation had them at that step (tool solids taken out: not here)
  std::vector<std::optional<Pose>> T_tool_solid;  // per solid: its offset on the tool, or none (attach: world)
  sim::Aabb tank;                    // the scene's container
  std::int64_t step = 0;             // scene steps done
  std::int64_t media_ns = 0;         // the step's instant on media time
  std::int64_t grab_ns = 0;          // grab time of liquid.frame_id
  std::uint64_t penetrations = 0;    // particles inside a solid or outside the tank after the step
  bool nan = false;                  // the simulation stopped on a non-finite value
};

}  // namespace arfluid::live
