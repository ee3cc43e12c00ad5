// Rigid solids as signed distance functions (seed §3.3): sphere, box, capsule.
//
// A `Solid` is its shape in its own frame plus where it is now (`T_world_solid`)
// and how it moves (linear velocity of its origin, angular velocity, world
// frame), so the contact step can give a particle the solid's velocity at the
// contact point. `signed_distance` is negative inside; `normal` is the outward
// unit gradient. Plain floats and Eigen fixed-size types only: a CUDA kernel can
// take the struct by value.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scene.hpp"

namespace arfluid::sim {

struct SdfSample {
  float distance;          // signed: < 0 inside the solid
  Eigen::Vector3f normal;  // outward unit normal (world)
};

struct Solid {
  SolidType type = SolidType::sphere;
  float radius = 0;
  Eigen::Vector3f half_extents = Eigen::Vector3f::Zero();
  float half_length = 0;
  Eigen::Matrix3f R_world_solid = Eigen::Matrix3f::Identity();
  Eigen::Vector3f t_world_solid = Eigen::Vector3f::Zero();
  Eigen::Vector3f linear_velocity = Eigen::Vector3f::Zero();   // of the solid's origin (m/s)
  Eigen::Vector3f angular_velocity = Eigen::Vector3f::Zero();  // (rad/s)
  float adhesion = 0;  // 1 + cos θ of its contact angle θ (surface_tension.hpp)

  // A sphere bounding the solid: cheap rejection of particles far away.
  float bounding_radius() const {
    switch (type) {
      case SolidType::sphere: return radius;
      case SolidType::capsule: return radius + half_length;
      case SolidType::box: return half_extents.norm();
    }
    return 0;
  }

  SdfSample sample(const Eigen::Vector3f& x_world) const {
    const Eigen::Vector3f p = R_world_solid.transpose() * (x_world - t_world_solid);
    SdfSample s;
    Eigen::Vector3f n_local = Eigen::Vector3f::UnitZ();
    switch (type) {
      case SolidType::sphere: s.distance = sphere(p, radius, n_local); break;
      case SolidType::capsule: {
        // Distance to the axis segment z in [-half_length, half_length], less the radius.
        const Eigen::Vector3f axis_point(0.0f, 0.0f, std::clamp(p.z(), -half_length, half_length));
        s.distance = sphere(p - axis_point, radius, n_local);
        break;
      }
      case SolidType::box: s.distance = box(p, half_extents, n_local); break;
    }
    s.normal = R_world_solid * n_local;
    return s;
  }

  // Velocity of the solid's material at x (rigid motion).
  Eigen::Vector3f velocity_at(const Eigen::Vector3f& x_world) const {
    return linear_velocity + angular_velocity.cross(x_world - t_world_solid);
  }

 private:
  static float sphere(const Eigen::Vector3f& p, float r, Eigen::Vector3f& n) {
    const float len = p.norm();
    // At the centre every direction is the nearest way out; pick +z.
    n = len > 1e-12f ? Eigen::Vector3f(p / len) : Eigen::Vector3f::UnitZ();
    return len - r;
  }

  static float box(const Eigen::Vector3f& p, const Eigen::Vector3f& b, Eigen::Vector3f& n) {
    const Eigen::Vector3f q = p.cwiseAbs() - b;
    const Eigen::Vector3f sign = p.unaryExpr([](float v) { return v < 0.0f ? -1.0f : 1.0f; });
    const Eigen::Vector3f outside = q.cwiseMax(0.0f);
    const float out_len = outside.norm();
    if (out_len > 0.0f) {
      n = outside.cwiseProduct(sign) / out_len;
      return out_len;
    }
    // Inside: the nearest face is the axis of largest q (least negative).
    int a = 0;
    if (q.y() > q[a]) a = 1;
    if (q.z() > q[a]) a = 2;
    n = Eigen::Vector3f::Zero();
    n[a] = sign[a];
    return q[a];
  }
};

}  // namespace arfluid::sim
