// The runtime demo: a synthetic camera through four real stage threads.
//
//   capture --frames(FIFO)--> pose --frame+pose(FIFO)--------------> render
//                               \--pose(Mailbox)--> sim (fixed rate) --mesh(Mailbox)--^
//
// Each stage does bounded real work on real data, standing in for the stage a
// later issue puts there: capture draws a 640x480 grey image with a bright
// "marker" moving on a circle and stamps it at grab; pose finds the marker's
// centroid and turns it into T_world_tool; sim steps particles under gravity
// in a box, pushed by a sphere on the tool, at a fixed rate, each step at its
// own t_k with the newest pose; render draws the particles over the frame and
// measures grab-to-render latency. Frames live in a BufferPool, so the steady
// state allocates nothing. Stages meet only through the queues and mailboxes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/fixed_rate_loop.hpp"
#include "runtime/latency_histogram.hpp"
#include "runtime/pipeline.hpp"
#include "runtime/trace.hpp"

namespace arfluid::demo {

struct DemoOptions {
  double fps = 30.0;             // synthetic camera rate
  double sim_rate_hz = 120.0;    // fixed-rate simulation steps per second
  int width = 640;
  int height = 480;
  int particles = 4096;
  std::size_t frame_queue = 4;   // capture -> pose and pose -> render, drop-oldest
  Tracer* tracer = nullptr;      // record a trace when set
};

// Cumulative numbers since start; subtract two for an interval.
struct DemoReport {
  std::int64_t t_ns = 0;
  StageCounters capture, pose, sim, render;
  std::uint64_t camera_dropped = 0;    // frames the camera missed (late) or had no buffer for
  std::uint64_t frames_evicted = 0;    // dropped (oldest first) from capture -> pose
  std::uint64_t render_evicted = 0;    // dropped (oldest first) from pose -> render
  std::uint64_t poses_overwritten = 0; // poses the sim never used (newer came first)
  std::uint64_t meshes_overwritten = 0;
  std::uint64_t sim_late = 0, sim_skipped = 0;
  LatencyHistogram::Snapshot grab_to_render;
};

class SyntheticPipeline {
 public:
  explicit SyntheticPipeline(const DemoOptions& options);
  ~SyntheticPipeline();
  SyntheticPipeline(const SyntheticPipeline&) = delete;
  SyntheticPipeline& operator=(const SyntheticPipeline&) = delete;

  void start();
  void stop();
  bool failed() const noexcept;
  void rethrow_if_failed() const;
  DemoReport report() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arfluid::demo
