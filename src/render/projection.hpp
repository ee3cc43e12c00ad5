// Registration: the projection from the calibration's intrinsics and the view
// from the camera pose of the frame being drawn.
//
// The camera frame is OpenCV's (x right, y down, z forward); Vulkan's clip
// space has x right, y down and depth z/w in [0, 1] with w the forward
// distance, so the two agree axis for axis. `clip_from_camera` is the one place
// that writes this mapping down (derivation in projection.cpp).
#pragma once

#include <Eigen/Core>

#include "capture/calibration.hpp"
#include "runtime/pose.hpp"

namespace arfluid::render {

struct DepthRange {
  float near_m = 0.01f;  // nothing nearer the camera than this is drawn
  float far_m = 20.0f;
};

// Clip coordinates of an OpenCV camera-frame point for a width x height render
// target whose pixels are the calibration's pixels (same intrinsics, no scaling).
Eigen::Matrix4f clip_from_camera(const capture::CameraCalibration& calib, DepthRange depth);

// Camera frame from world: the inverse of T_world_camera.
Eigen::Matrix4f camera_from_world(const Pose& T_world_camera);

// Where clip_from_world puts a world point, in OpenCV pixel coordinates
// (integer = pixel centre) for a target of width x height; z is the depth value.
Eigen::Vector3d project_to_pixel(const Eigen::Matrix4f& clip_from_world, const Eigen::Vector3d& p_world, int width,
                                 int height);

}  // namespace arfluid::render
