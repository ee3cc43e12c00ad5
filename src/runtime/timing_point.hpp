// The named instants of one frame's life, in Monado's spirit.
//
// Every stage marks the points it owns with the frame id they belong to, so a
// trace or a latency report can say where a frame's time went: grabbed by the
// camera, markers detected, filters updated, simulated, meshed, submitted for drawing, presented.
#pragma once

#include <cstdint>

namespace arfluid {

enum class TimingPoint : std::uint8_t {
  kGrab,          // capture: the frame left the camera (its t_ns)
  kDetectDone,    // pose: markers detected and measured for the frame (full frame and blur search)
  kFilterDone,    // pose: the Kalman filters updated with the frame's measurements
  kSimStep,       // sim: a fixed-rate step that used the frame's pose finished
  kMeshDone,      // sim+mesh: the surface for that step is ready
  kRenderSubmit,  // render: the frame's draw was submitted
  kPresent,       // render: the frame reached the screen or the file
};

inline constexpr int kTimingPointCount = 7;

inline constexpr const char* to_string(TimingPoint p) noexcept {
  switch (p) {
    case TimingPoint::kGrab: return "grab";
    case TimingPoint::kDetectDone: return "detect_done";
    case TimingPoint::kFilterDone: return "filter_done";
    case TimingPoint::kSimStep: return "sim_step";
    case TimingPoint::kMeshDone: return "mesh_done";
    case TimingPoint::kRenderSubmit: return "render_submit";
    case TimingPoint::kPresent: return "present";
  }
  return "unknown";
}

}  // namespace arfluid
