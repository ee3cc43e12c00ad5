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
#include "sim/solid.hpp"

namespace arfluid::render {

// A triangle mesh owned elsewhere (e.g. arfluid::mesh::Mesh): world coordinates,
// per-vertex normals, CCW outward triangles. No dependency on the mesh stage.
struct MeshView {
  std::span<const Eigen::Vector3f> positions;
  std::span<const Eigen::Vector3f> normals;  // one per position
  std::span<const std::uint32_t> indices;    // three per triangle
};

// Solids are drawn from the simulation's own description (sim/solid.hpp:
// shape, size, T_world_solid), so scene, simulation and picture share one
// vocabulary. It is a header of plain Eigen types: no dependency on the sim library.
using Solid = sim::Solid;

// A solid of `type` at T_world_solid (half_length: capsules, half_extents: boxes).
inline Solid make_solid(sim::SolidType type, float radius, const Eigen::Vector3f& half_extents, float half_length,
                        const Pose& T_world_solid) {
  Solid s;
  s.type = type;
  s.radius = radius;
  s.half_extents = half_extents;
  s.half_length = half_length;
  s.R_world_solid = T_world_solid.linear().cast<float>();
  s.t_world_solid = T_world_solid.translation().cast<float>();
  return s;
}

// T_world_solid of a solid as a 4x4 matrix (the model matrix it is drawn with).
inline Eigen::Matrix4f world_from_solid(const Solid& s) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = s.R_world_solid;
  m.topRightCorner<3, 1>() = s.t_world_solid;
  return m;
}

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
