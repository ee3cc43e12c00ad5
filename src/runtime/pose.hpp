// Rigid poses with the frame conventions of docs/design.md.
//
// A pose `T_a_b` maps points from frame b into frame a: p_a = T_a_b * p_b.
// Rotations are Hamilton unit quaternions written (qw, qx, qy, qz). Frames:
// camera (OpenCV: x right, y down, z forward), world (board centre, z out of the
// board, gravity -z), tool (marker centre, z out of the marker face).
#pragma once

#include <Eigen/Geometry>

namespace arfluid {

using Pose = Eigen::Isometry3d;

inline Pose make_pose(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Pose T = Pose::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

inline Pose make_pose(double tx, double ty, double tz, double qw, double qx, double qy, double qz) {
  return make_pose(Eigen::Vector3d(tx, ty, tz), Eigen::Quaterniond(qw, qx, qy, qz));
}

// `T_world_camera` of an OpenCV camera (x right, y down, z forward) at `eye`
// looking at `target`, with world +z up in the picture (`target - eye` must not
// be parallel to z).
inline Pose look_at_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  Pose T = Pose::Identity();
  T.linear().col(0) = right;
  T.linear().col(1) = forward.cross(right);  // down
  T.linear().col(2) = forward;
  T.translation() = eye;
  return T;
}

// Rotation of a pose as a unit quaternion with qw >= 0 (one sign, for files and tests).
inline Eigen::Quaterniond rotation_of(const Pose& T) {
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

// Pose between a (s=0) and b (s=1): lerp of translation, slerp of rotation.
inline Pose interpolate(const Pose& a, const Pose& b, double s) {
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  return make_pose((1.0 - s) * a.translation() + s * b.translation(), qa.slerp(s, qb));
}

// Angle of the rotation between two poses, radians.
inline double rotation_angle_between(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

}  // namespace arfluid
