// What one rendered frame shows: the camera image, the pose the camera had
// when it was taken, the newest liquid mesh, the solids, the tank, marker axes
// and the status overlay text. The renderer copies what it needs during
// Renderer::render; nothing here has to outlive that call.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "runtime/pose.hpp"

namespace arfluid::render {

// A triangle mesh owned elsewhere (e.g. arfluid::mesh::Mesh): world coordinates,
// per-vertex normals, CCW outward triangles. No dependency on the mesh stage.
struct MeshView {
  std::span<const Eigen::Vector3f> positions;
  std::span<const Eigen::Vector3f> normals;  // one per position
  std::span<const std::uint32_t> indices;    // three per triangle
};

enum class SolidShape { kSphere, kBox, kCapsule };

// A signed-distance solid as the simulation sees it.
struct Solid {
  SolidShape shape = SolidShape::kSphere;
  float radius = 0.0f;                                      // sphere, capsule
  Eigen::Vector3f half_extents = Eigen::Vector3f::Zero();   // box; capsule: z = half the segment length
  Pose T_world_solid = Pose::Identity();
};

enum class SolidStyle { kFilled, kWireframe, kFilledAndWireframe };

// The tank: an axis-aligned box in world coordinates, drawn as translucent walls.
struct Tank {
  Eigen::Vector3f min = Eigen::Vector3f::Zero();
  Eigen::Vector3f max = Eigen::Vector3f::Zero();
};

struct FrameInputs {
  const cv::Mat* background = nullptr;  // CV_8UC3 BGR as captured, the calibration's size; null: black
  Pose T_world_camera = Pose::Identity();  // estimated for the frame `background` is
  MeshView liquid;
  std::span<const Solid> solids;
  SolidStyle solid_style = SolidStyle::kFilled;
  std::optional<Tank> tank;
  std::span<const Pose> axes;  // T_world_marker of markers to draw axes on (x red, y green, z blue)
  float axis_length_m = 0.05f;
  std::string_view overlay;    // status text, '\n' between lines; empty: no overlay
};

}  // namespace arfluid::render
