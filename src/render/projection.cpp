// See projection.hpp.
//
// Derivation of clip_from_camera. A camera point (x, y, z) lands on the OpenCV
// pixel u = fx x/z + s y/z + cx, v = fy y/z + cy, where an integer pixel
// coordinate is a pixel's centre. Vulkan's viewport puts pixel i's centre at
// framebuffer coordinate i + 1/2 and maps NDC x_n = 2 X_fb / W - 1 (likewise y,
// with y down like OpenCV's), so with w_c = z:
//   x_c = (2 fx / W) x + (2 s / W) y + (2 (cx + 1/2) / W - 1) z
//   y_c = (2 fy / H) y +               (2 (cy + 1/2) / H - 1) z
//   z_c = f/(f-n) z - f n/(f-n)        (depth 0 at z = n, 1 at z = f)
//   w_c = z
// No axis changes sign: the OpenGL convention (y up, looking down -z) would
// need diag(1, -1, -1) here, Vulkan's does not.
#include "render/projection.hpp"

namespace arfluid::render {

Eigen::Matrix4f clip_from_camera(const capture::CameraCalibration& calib, DepthRange depth) {
  const double W = calib.image_width, H = calib.image_height;
  const double n = depth.near_m, f = depth.far_m;
  const double skew = calib.camera_matrix(0, 1);
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * calib.fx() / W;
  P(0, 1) = 2.0 * skew / W;
  P(0, 2) = 2.0 * (calib.cx() + 0.5) / W - 1.0;
  P(1, 1) = 2.0 * calib.fy() / H;
  P(1, 2) = 2.0 * (calib.cy() + 0.5) / H - 1.0;
  P(2, 2) = f / (f - n);
  P(2, 3) = -f * n / (f - n);
  P(3, 2) = 1.0;
  return P.cast<float>();
}

Eigen::Matrix4f camera_from_world(const Pose& T_world_camera) {
  return T_world_camera.inverse(Eigen::Isometry).matrix().cast<float>();
}

Eigen::Vector3d project_to_pixel(const Eigen::Matrix4f& clip_from_world, const Eigen::Vector3d& p_world, int width,
                                 int height) {
  const Eigen::Vector4d c = clip_from_world.cast<double>() * p_world.homogeneous();
  const Eigen::Vector3d ndc = c.head<3>() / c.w();
  return {(ndc.x() + 1.0) * 0.5 * width - 0.5, (ndc.y() + 1.0) * 0.5 * height - 0.5, ndc.z()};
}

}  // namespace arfluid::render
