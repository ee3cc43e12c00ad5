// The live AR application: four stage threads joined by the runtime's queues.
//
//   capture --frames (FIFO)--> pose --tracked frames (FIFO)-----------------> render
//                                \--tool samples (FIFO)--> sim+mesh --Surface (Mailbox)--^
//
// capture  grabs from any FrameSource into a pre-allocated image pool, stamps
//          grab time (steady clock) and media time (messages.hpp);
// pose     detects the markers, resolves the tool's flip, runs both Kalman
//          filters (tracking::Tracker); the camera pose goes with the frame to
//          the renderer, the tool's filtered sample to the simulation;
// sim+mesh owns the tool's pose history (ToolMotion) and the Simulation; every
//          scene step samples the tool at the step's own media time; the
//          surface is meshed at most once per camera frame and published
//          newest-wins together with the solids of that step;
// render   draws each camera frame with its own camera pose, the newest
//          surface, the solids and the tank (render::Renderer), to a window or
//          offscreen, and hands each finished frame to a FrameSink.
//
// In real time the surface may be built on a fifth thread, "mesh"
// (LiveOptions::mesh_thread): the sim stage hands it a copy of the particles
// (on the device for a CUDA simulation) and the step's solids, and steps on
// while the mesh is built and published; the surface drawn is then at most a
// few steps older than the simulation, and a slow mesh no longer makes the
// fixed-rate steps late. The hand-off is one atomic flag each way: the sim
// stage fills the mailbox's back slot and the kept particles only while the
// mesh thread is idle, and a camera frame that comes while a mesh is being
// built is meshed when it is done (newest first), never queued.
//
// Two schedules (LiveOptions::realtime):
//   real time  (live cameras, or --realtime) the simulation steps on the steady
//              clock at the scene's rate (FixedRateLoop, late steps caught up, at
//              most 4); queues drop their oldest frame when a stage falls behind
//              and every drop is counted;
//   lock-step  (files and the synthetic camera) every frame is rendered; before
//              frame n is drawn the simulation has advanced exactly to frame n's
//              media time, and nothing waits on a clock, so a run is
//              reproducible frame for frame. Stages wait for space downstream
//              by sleeping on their doorbells (rung by the consumer), never on
//              a lock.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <sys/types.h>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/calibration.hpp"
#include "capture/frame_source.hpp"
#include "capture/markers.hpp"
#include "live/tool_motion.hpp"
#include "render/renderer.hpp"
#include "runtime/latency_histogram.hpp"
#include "runtime/stage.hpp"
#include "runtime/trace.hpp"
#include "sim/scene.hpp"
#include "sim/solid.hpp"

namespace arfluid::render {
class Window;
}

namespace arfluid::live {

// One rendered frame, as the FrameSink sees it.
struct FrameRecord {
  FrameId frame_id = kNoFrame;
  std::int64_t media_ns = 0;
  std::int64_t grab_ns = 0;
  std::int64_t detect_done_ns = 0;
  std::int64_t render_done_ns = 0;
  bool world_found = false, camera_held = false, tool_found = false;
  Pose T_world_camera = Pose::Identity();         // the pose the frame was drawn with
  std::optional<capture::FrameTruth> truth;       // synthetic source only
  std::vector<sim::Solid> solids;                 // as drawn (tool solids taken out are not)
  FrameId surface_frame = kNoFrame;               // the frame whose sim state was drawn
  std::int64_t surface_media_ns = 0;
  std::int64_t surface_step = 0;
  std::size_t triangles = 0;
  std::uint64_t penetrations = 0;
  bool nan = false;
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Does on_frame need the rendered image (read back from the GPU)?
  virtual bool wants_image() const { return true; }
  // Called on the render thread for every rendered frame, in frame order.
  // `rendered` is null when wants_image() is false. Throwing stops the run.
  virtual void on_frame(const FrameRecord& record, const cv::Mat& camera_bgr, const cv::Mat* rendered) = 0;
};

// Per-stage hooks, called at the start of each unit of work (tests and the
// stress run inject stalls with them). Empty: nothing.
struct LiveHooks {
  std::function<void(FrameId)> capture, pose, render, mesh;  // mesh: the mesh thread's, per surface
  std::function<void(std::int64_t step)> sim;
};

struct LiveOptions {
  capture::CameraCalibration calib;
  capture::MarkerLayout markers;
  sim::SceneDesc scene;
  std::string scene_name;             // for messages
  std::vector<std::pair<sim::SceneDesc, std::string>> more_scenes;  // request_next_scene() cycles through these
  bool realtime = false;              // see above; live sources are always real time
  std::int64_t max_frames = -1;       // the source "ends" after this many frames (< 0: no limit)
  // A source that fails or ends is reopened with this (every `reconnect_wait_ns`
  // until it opens) instead of ending the run; empty: it ends the run. Frame
  // ids and media time go on from where the lost source stopped.
  std::function<std::unique_ptr<capture::FrameSource>()> reopen;
  std::int64_t reconnect_wait_ns = 1'000'000'000;
  std::size_t frame_queue = 4;        // capture -> pose and pose -> render
  int sim_threads = 1;                // OpenMP team of the simulation
  std::string sim_backend = "cpu";    // cpu, cuda or auto (sim/backend_choice.hpp), for every scene
  // The mesh thread (above), in real time only: lock-step meshes in the step,
  // so that frame n is drawn with frame n's state. kAuto: on when the first
  // scene's simulation runs on CUDA (the GPU builds the mesh; on the CPU the
  // mesher's threads would take the solver's cores).
  enum class MeshThread { kOff, kOn, kAuto };
  MeshThread mesh_thread = MeshThread::kAuto;
  render::RendererConfig renderer;    // read_back is set from the sink
  render::Window* window = nullptr;   // on-screen output; null: offscreen
  bool overlay = false;               // status text in the frame
  Tracer* tracer = nullptr;
  LiveHooks hooks;
};

// Where a frame's time goes, stage by stage (steady clock, ns), and the
// registration error against the synthetic camera's truth (µm, millidegrees).
struct StageTimes {
  LatencyHistogram::Snapshot capture;       // grab -> handed to pose (copy into the pool)
  LatencyHistogram::Snapshot wait_pose;     // queued capture -> pose
  LatencyHistogram::Snapshot pose;          // detection, flip, filters
  LatencyHistogram::Snapshot wait_render;   // queued pose -> render
  LatencyHistogram::Snapshot render;        // draw, and read back or present
  LatencyHistogram::Snapshot render_gpu;    // the frame's command buffer on the GPU (timestamp queries; read-back runs)
  LatencyHistogram::Snapshot sim_step;      // one scene step, all substeps
  LatencyHistogram::Snapshot mesh;          // one surface
  LatencyHistogram::Snapshot camera_error_um;    // |t_world_camera drawn - true|
  LatencyHistogram::Snapshot camera_error_mdeg;  // rotation between drawn and true
  LatencyHistogram::Snapshot tool_error_um;      // drawn tool solid centre - true (tool in view)
};

// Cumulative figures since start (any thread may ask).
struct LiveReport {
  std::int64_t t_ns = 0;
  std::size_t particles = 0;           // in the simulation
  std::uint64_t captured = 0;          // frames taken from the source into the pipeline
  std::uint64_t camera_dropped = 0;    // frames the source delivered with no free buffer
  std::uint64_t tracked = 0;           // frames through the pose stage
  std::uint64_t world_found = 0, tool_found = 0;
  std::uint64_t rendered = 0;
  std::uint64_t dropped_capture_pose = 0;  // evicted / discarded between capture and pose
  std::uint64_t dropped_pose_render = 0;   // between pose and render
  std::uint64_t samples_dropped = 0;       // tool samples the sim never took
  std::uint64_t sim_steps = 0, sim_late = 0, sim_skipped = 0;
  std::uint64_t meshes = 0, meshes_unseen = 0;  // published; replaced before the renderer took them
  std::uint64_t max_penetrations = 0;
  bool nan = false;
  bool source_ended = false;
  std::string end_reason;
  std::uint64_t reconnects = 0;        // times a lost source was opened again
  std::string last_loss;               // why it was lost the last time
  bool camera_held = false;            // board lost now: drawing with the last good pose
  ToolPhase tool_phase = ToolPhase::kNone;
  LatencyHistogram::Snapshot grab_to_render;  // capture-to-render latency
  LatencyHistogram::Snapshot pose_age;        // |frame media time - drawn sim state's media time|
  StageTimes stages;
  // Items queued now, and each queue's bound: capture->pose, pose->render, pose->sim.
  std::size_t depth_frames = 0, depth_render = 0, depth_samples = 0;
  std::size_t bound_frames = 0, bound_render = 0, bound_samples = 0;
  StageCounters capture, pose, sim, render;
  bool mesh_thread = false;            // the surface is built on its own thread (LiveOptions::mesh_thread)
  StageCounters mesh;                  // that thread's: in = surfaces handed to it, out = published

  // Every captured frame is rendered or counted as dropped at a named queue.
  std::uint64_t unaccounted() const {
    const std::uint64_t done = rendered + dropped_capture_pose + dropped_pose_render;
    return captured > done ? captured - done : 0;
  }
};

class LivePipeline {
 public:
  // Builds every stage (the simulation, the tracker, the Vulkan renderer) on
  // the calling thread; throws InputError for what it cannot build.
  LivePipeline(std::unique_ptr<capture::FrameSource> source, LiveOptions options, FrameSink* sink);
  ~LivePipeline();
  LivePipeline(const LivePipeline&) = delete;
  LivePipeline& operator=(const LivePipeline&) = delete;

  void start();
  // Stops every stage (frames in flight are drained, then the rest counted as dropped).
  void stop();
  // The source has ended and every frame it gave is rendered or dropped.
  bool finished() const;
  bool failed() const noexcept;
  void rethrow_if_failed() const;
  LiveReport report() const;
  bool realtime() const noexcept;
  // The simulation thread's kernel id, once it runs (after start()).
  pid_t sim_thread_id() const;
  const capture::FrameSource& source() const;

  // Controls (any thread): pause the simulation, reset it to the scene's start, the next scene,
  // draw solids as wireframes, draw marker axes.
  void set_paused(bool paused);
  void request_reset();
  // Starts the next scene of LiveOptions::more_scenes (after the last, the first again).
  void request_next_scene();
  void set_wireframe(bool on);
  void set_axes(bool on);
  void set_overlay(bool on);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arfluid::live
