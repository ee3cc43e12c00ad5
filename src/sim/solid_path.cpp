// Keyframe interpolation of scripted solids (see solid_path.hpp).
#include "sim/solid_path.hpp"

#include <algorithm>

namespace arfluid::sim {

Eigen::Isometry3f pose_at(const SolidDesc& d, double t_s) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  if (d.path.empty()) {
    T.linear() = d.rotation.toRotationMatrix();
    T.translation() = d.position;
    return T;
  }
  const auto& p = d.path;
  if (t_s <= p.front().t_s || p.size() == 1) {
    T.linear() = p.front().rotation.toRotationMatrix();
    T.translation() = p.front().position;
    return T;
  }
  if (t_s >= p.back().t_s) {
    T.linear() = p.back().rotation.toRotationMatrix();
    T.translation() = p.back().position;
    return T;
  }
  const auto next = std::upper_bound(p.begin(), p.end(), t_s, [](double t, const Keyframe& k) { return t < k.t_s; });
  const Keyframe& b = *next;
  const Keyframe& a = *(next - 1);
  const float w = static_cast<float>((t_s - a.t_s) / (b.t_s - a.t_s));
  T.linear() = a.rotation.slerp(w, b.rotation).toRotationMatrix();
  T.translation() = a.position + w * (b.position - a.position);
  return T;
}

}  // namespace arfluid::sim
