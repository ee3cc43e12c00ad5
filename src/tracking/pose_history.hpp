// A ring of timestamped poses of one body, answering "where was it at t?"
// (after Monado's m_relation_history). Eigen only, no OpenCV.
//
// `at(t)` says which answer it gives: Exact (t is a sample's time),
// Interpolated (between two samples: lerp of position, slerp of rotation),
// Predicted (past the newest sample, by its velocities, at most
// `max_prediction_ns` ahead; the pose stops there) or None (empty, before the
// oldest sample, or further past the newest than `max_prediction_ns` allows:
// then the body is not known, and the caller decides what to hold).
//
// Single-threaded by design: a stage that samples poses (the simulation, the
// renderer) receives the tracker's samples through its queue and pushes them
// into its own history, so no history is ever shared between threads.
// Capacity is fixed; push() never allocates and overwrites the oldest sample.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "runtime/pose.hpp"
#include "runtime/time.hpp"

namespace arfluid::tracking {

enum class HistoryAnswer { None, Exact, Interpolated, Predicted };

const char* to_string(HistoryAnswer a);

struct PoseSample {
  std::int64_t t_ns = 0;
  Pose pose = Pose::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s, world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, world
};

struct HistoryResult {
  HistoryAnswer answer = HistoryAnswer::None;
  Pose pose = Pose::Identity();
  // The filter's velocities at t (interpolated between samples, the newest's when predicted).
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s, world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, world
  std::int64_t newest_age_ns = 0;  // t minus the newest sample's time (Predicted: how far ahead)
};

template <std::size_t Capacity = 64>
class PoseHistory {
  static_assert(Capacity >= 2, "a history interpolates between two samples");

 public:
  explicit PoseHistory(std::int64_t max_prediction_ns = s_to_ns(0.1)) : max_prediction_ns_(max_prediction_ns) {}

  // Appends a sample. Times must increase; a sample not newer than the newest
  // replaces it when equal in time and is dropped when older (returns false).
  bool push(const PoseSample& s) noexcept {
    if (size_ > 0) {
      PoseSample& newest = slot(size_ - 1);
      if (s.t_ns == newest.t_ns) {
        newest = s;
        return true;
      }
      if (s.t_ns < newest.t_ns) return false;
    }
    if (size_ < Capacity) {
      ring_[(head_ + size_) % Capacity] = s;
      ++size_;
    } else {
      ring_[head_] = s;
      head_ = (head_ + 1) % Capacity;
    }
    return true;
  }
  bool push(std::int64_t t_ns, const Pose& pose) noexcept { return push(PoseSample{t_ns, pose, {}, {}}); }

  HistoryResult at(std::int64_t t_ns) const noexcept {
    HistoryResult r;
    if (size_ == 0) return r;
    const PoseSample& newest = slot(size_ - 1);
    r.newest_age_ns = t_ns - newest.t_ns;
    if (t_ns >= newest.t_ns) {
      r.velocity = newest.velocity;
      r.angular_velocity = newest.angular_velocity;
      if (t_ns == newest.t_ns) {
        r.answer = HistoryAnswer::Exact;
        r.pose = newest.pose;
        return r;
      }
      if (r.newest_age_ns > max_prediction_ns_) return r;
      const double dt = ns_to_s(r.newest_age_ns);
      const Eigen::Vector3d rot = newest.angular_velocity * dt;
      const double angle = rot.norm();
      Pose p = newest.pose;
      p.translation() += newest.velocity * dt;
      if (angle > 0) p.linear() = Eigen::AngleAxisd(angle, rot / angle).toRotationMatrix() * newest.pose.linear();
      r.answer = HistoryAnswer::Predicted;
      r.pose = p;
      return r;
    }
    if (t_ns < slot(0).t_ns) return r;
    // Binary search for the first sample later than t.
    std::size_t lo = 0, hi = size_ - 1;
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (slot(mid).t_ns > t_ns) hi = mid;
      else lo = mid + 1;
    }
    const PoseSample& b = slot(lo);
    const PoseSample& a = slot(lo - 1);
    if (a.t_ns == t_ns) {
      r.answer = HistoryAnswer::Exact;
      r.pose = a.pose;
      r.velocity = a.velocity;
      r.angular_velocity = a.angular_velocity;
      return r;
    }
    const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    r.answer = HistoryAnswer::Interpolated;
    r.pose = interpolate(a.pose, b.pose, s);
    r.velocity = (1.0 - s) * a.velocity + s * b.velocity;
    r.angular_velocity = (1.0 - s) * a.angular_velocity + s * b.angular_velocity;
    return r;
  }

  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  void clear() noexcept { size_ = head_ = 0; }
  const PoseSample& newest() const noexcept { return slot(size_ - 1); }
  const PoseSample& oldest() const noexcept { return slot(0); }
  std::int64_t max_prediction_ns() const noexcept { return max_prediction_ns_; }

 private:
  const PoseSample& slot(std::size_t i) const noexcept { return ring_[(head_ + i) % Capacity]; }
  PoseSample& slot(std::size_t i) noexcept { return ring_[(head_ + i) % Capacity]; }

  std::array<PoseSample, Capacity> ring_{};
  std::size_t head_ = 0, size_ = 0;
  std::int64_t max_prediction_ns_;
};

inline const char* to_string(HistoryAnswer a) {
  switch (a) {
    case HistoryAnswer::None: return "none";
    case HistoryAnswer::Exact: return "exact";
    case HistoryAnswer::Interpolated: return "interpolated";
    case HistoryAnswer::Predicted: return "predicted";
  }
  return "?";
}

}  // namespace arfluid::tracking
