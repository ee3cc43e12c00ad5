#include "tracking/track_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace arfluid::tracking {

namespace {

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

double tool_error_m(const capture::FrameTruth& t, const Pose& p) {
  return (p.translation() - t.T_world_tool.translation()).norm();
}

}  // namespace

double quantile_of(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

TrackScore score(const std::vector<capture::FrameTruth>& truth, const MethodTrack& m, int from, int to,
                 double min_visible) {
  TrackScore s;
  int found = 0;
  std::vector<double> t_err, rot_err, cam_t, cam_rot, ms;
  to = std::min<int>(to, static_cast<int>(truth.size()));
  for (int i = std::max(from, 0); i < to; ++i) {
    const capture::FrameTruth& tr = truth[i];
    const bool has = i < static_cast<int>(m.tool.size()) && m.tool[i].has_value();
    if (tr.tool_visible && tr.tool_visible_fraction >= min_visible) {
      ++s.eligible;
      found += has;
    }
    if (has && tr.tool_visible) {
      ++s.scored;
      t_err.push_back(tool_error_m(tr, *m.tool[i]) * 1e3);
      const double r = deg(rotation_angle_between(*m.tool[i], tr.T_world_tool));
      rot_err.push_back(r);
      s.flips += r > kFlipDeg;
    }
    if (i < static_cast<int>(m.camera.size()) && m.camera[i]) {
      cam_t.push_back((m.camera[i]->translation() - tr.T_world_camera.translation()).norm() * 1e3);
      cam_rot.push_back(deg(rotation_angle_between(*m.camera[i], tr.T_world_camera)));
    }
    if (i < static_cast<int>(m.ms.size())) ms.push_back(m.ms[i]);
  }
  s.found_share = s.eligible > 0 ? static_cast<double>(found) / s.eligible : NAN;
  s.t_p50_mm = quantile_of(t_err, 0.5);
  s.t_p95_mm = quantile_of(t_err, 0.95);
  s.t_max_mm = quantile_of(t_err, 1.0);
  s.rot_p50_deg = quantile_of(rot_err, 0.5);
  s.camera_t_p50_mm = quantile_of(cam_t, 0.5);
  s.camera_rot_p50_deg = quantile_of(cam_rot, 0.5);
  s.ms_p50 = quantile_of(ms, 0.5);
  return s;
}

double position_jitter_m(const MethodTrack& m, int from, int to) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  to = std::min<int>(to, static_cast<int>(m.tool.size()));
  for (int i = from; i < to; ++i)
    if (m.tool[i]) mean += m.tool[i]->translation(), ++n;
  if (n < 2) return NAN;
  mean /= n;
  double sum2 = 0;
  for (int i = from; i < to; ++i)
    if (m.tool[i]) sum2 += (m.tool[i]->translation() - mean).squaredNorm();
  return std::sqrt(sum2 / n);
}

double worst_window_ratio(const std::vector<capture::FrameTruth>& truth, const MethodTrack& a, const MethodTrack& b,
                          int window) {
  const int n = static_cast<int>(std::min({truth.size(), a.tool.size(), b.tool.size()}));
  double worst = 0;
  for (int start = 0; start + window <= n; ++start) {
    double ea = 0, eb = 0;
    int count = 0;
    for (int i = start; i < start + window; ++i) {
      if (!truth[i].tool_visible || !a.tool[i] || !b.tool[i]) continue;
      ea += tool_error_m(truth[i], *a.tool[i]);
      eb += tool_error_m(truth[i], *b.tool[i]);
      ++count;
    }
    if (count >= window / 2 && eb > 0) worst = std::max(worst, ea / eb);
  }
  return worst;
}

MethodTrack trailing_error_smoother(const std::vector<capture::FrameTruth>& truth, const MethodTrack& raw, int frames) {
  MethodTrack out;
  out.name = "raw error, running median";
  const int n = static_cast<int>(std::min(truth.size(), raw.tool.size()));
  out.tool.resize(n);
  std::vector<double> e[3];
  for (int i = 0; i < n; ++i) {
    if (!raw.tool[i]) continue;
    for (auto& c : e) c.clear();
    for (int j = std::max(0, i - frames + 1); j <= i; ++j)
      if (raw.tool[j] && truth[j].tool_visible)
        for (int k = 0; k < 3; ++k) e[k].push_back(raw.tool[j]->translation()[k] - truth[j].T_world_tool.translation()[k]);
    Pose p = *raw.tool[i];
    if (!e[0].empty())
      for (int k = 0; k < 3; ++k) p.translation()[k] = truth[i].T_world_tool.translation()[k] + quantile_of(e[k], 0.5);
    out.tool[i] = p;
  }
  return out;
}

int frames_to_reacquire(const std::vector<capture::FrameTruth>& truth, const MethodTrack& m, int back,
                        double tolerance_m) {
  const int n = static_cast<int>(std::min(truth.size(), m.tool.size()));
  for (int i = back; i < n; ++i)
    if (m.tool[i] && tool_error_m(truth[i], *m.tool[i]) <= tolerance_m) return i - back;
  return -1;
}

}  // namespace arfluid::tracking
