// End-to-end tracking on the synthetic camera at 1280x720, against its truth:
// world board accuracy, the filtered tool under fast motion through a short
// exposure (no flips), jitter on a still tool, the lost-track policy when the
// tool is hidden for 1 s. The motion-blurred cases are in test_blur_tracking.cpp.
#include <gtest/gtest.h>

#include <cstdio>

#include <opencv2/calib3d.hpp>

#include "tests/scenario.hpp"

using namespace arfluid;
using namespace arfluid::tracking;
using namespace arfluid::tracking::testing;

namespace {

capture::SyntheticCamera make_camera(const std::string& preset, std::int64_t frames, double noise,
                                     double exposure_s = 1.0 / 60.0) {
  capture::SyntheticOptions o;
  o.frames = frames;
  o.noise_sigma = noise;
  o.exposure_s = exposure_s;
  return capture::SyntheticCamera(capture::synthetic_calibration(), capture::default_marker_layout(),
                                  capture::SyntheticScript::preset(preset, "test"), o);
}

Tracker make_tracker() { return Tracker(capture::synthetic_calibration(), capture::default_marker_layout()); }

}  // namespace

TEST(SyntheticTracking, WorldBoardPoseIsAccurateAtHalfAMetre) {
  auto camera = make_camera("default", 60, 1.0);
  auto tracker = make_tracker();
  const auto frames = run_scenario(camera, tracker);
  int found = 0;
  for (const auto& f : frames) found += f.tracked.world_found;
  EXPECT_EQ(found, static_cast<int>(frames.size()));
  const double dist = frames[0].truth.T_world_camera.translation().norm();
  EXPECT_GT(dist, 0.45);
  EXPECT_LT(dist, 0.55);
  const double rot = quantile(collect(frames, [](auto& e) { return e.world_rot_deg; }), 0.5);
  const double trans = quantile(collect(frames, [](auto& e) { return e.world_t_m; }), 0.5);
  std::printf("world board: median rotation error %.4f deg, translation error %.3f mm\n", rot, trans * 1e3);
  EXPECT_LT(rot, 0.3);
  EXPECT_LT(trans, 0.002);
}

TEST(SyntheticTracking, FastToolThroughAShortExposureIsFollowedWithoutFlips) {
  // 1 ms exposure (a bright scene or a global-shutter camera): no motion blur.
  auto camera = make_camera("fast", 200, 1.0, 0.001);
  // The script really reaches the speeds the test claims.
  double vmax = 0, wmax = 0;
  const auto& s = camera.script();
  for (int i = 0; i < 2000; ++i) {
    const double t = i * 0.001, h = 1e-4;
    const Pose a = s.T_world_tool(t), b = s.T_world_tool(t + h);
    vmax = std::max(vmax, (b.translation() - a.translation()).norm() / h);
    wmax = std::max(wmax, deg(rotation_angle_between(a, b)) / h);
  }
  std::printf("fast script: peak %.2f m/s, %.0f deg/s\n", vmax, wmax);
  EXPECT_GT(vmax, 0.9);
  EXPECT_LE(vmax, 1.0);
  EXPECT_GT(wmax, 320);
  EXPECT_LE(wmax, 360);

  TrackerParams params;
  params.exposure_s = 0.001;
  Tracker tracker(capture::synthetic_calibration(), capture::default_marker_layout(), params);
  const auto frames = run_scenario(camera, tracker);
  int found = 0, flips = 0, raw_flips = 0;
  for (const auto& f : frames) {
    found += f.tracked.tool_found;
    if (f.filtered_rot_deg > 20) ++flips;
    if (f.raw_rot_deg > 20) ++raw_flips;
  }
  const auto ft = collect(frames, [](auto& e) { return e.filtered_t_m; });
  const auto rt = collect(frames, [](auto& e) { return e.raw_t_m; });
  std::printf("fast tool: found %d/%zu, filtered error median %.2f mm p95 %.2f mm max %.2f mm; raw median %.2f mm; "
              "filtered rotation median %.2f deg; flips filtered %d raw %d\n",
              found, frames.size(), quantile(ft, 0.5) * 1e3, quantile(ft, 0.95) * 1e3, quantile(ft, 1.0) * 1e3,
              quantile(rt, 0.5) * 1e3, quantile(collect(frames, [](auto& e) { return e.filtered_rot_deg; }), 0.5),
              flips, raw_flips);
  EXPECT_GE(found, static_cast<int>(frames.size()) * 95 / 100);
  for (const auto& f : frames) EXPECT_TRUE(f.tracked.tool.has_pose()) << "frame " << f.tracked.frame_id;
  EXPECT_LT(quantile(ft, 0.5), 0.003);
  EXPECT_LT(quantile(ft, 0.95), 0.010);
  EXPECT_EQ(flips, 0);
}

TEST(SyntheticTracking, StillToolJitterIsAQuarterOfRaw) {
  auto camera = make_camera("still", 150, 3.0);
  auto tracker = make_tracker();
  const auto frames = run_scenario(camera, tracker);
  // Jitter: RMS distance from the mean over the second half (the filter has
  // settled: its noise level falls from the top to the bottom in ~20 frames).
  auto jitter = [&](auto get) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = frames.size() / 2; i < frames.size(); ++i) mean += get(frames[i]), ++n;
    mean /= n;
    double s = 0;
    for (size_t i = frames.size() / 2; i < frames.size(); ++i) s += (get(frames[i]) - mean).squaredNorm();
    return std::sqrt(s / n);
  };
  for (const auto& f : frames) ASSERT_TRUE(f.tracked.tool_found && f.tracked.tool.has_pose());
  const double raw = jitter([](const FrameErrors& e) -> Eigen::Vector3d { return e.tracked.T_world_tool_raw.translation(); });
  const double filtered = jitter([](const FrameErrors& e) -> Eigen::Vector3d { return e.tracked.tool.pose.translation(); });
  std::printf("still tool: raw jitter %.3f mm, filtered %.3f mm (ratio %.3f), noise level %.2f\n", raw * 1e3,
              filtered * 1e3, filtered / raw, tracker.tool_filter().noise_level());
  EXPECT_GT(raw, 0.0);
  EXPECT_LE(filtered, 0.25 * raw);
}

TEST(SyntheticTracking, HiddenToolIsLostThenReacquired) {
  auto camera = make_camera("hidden", 100, 1.0);  // hidden from 2.0 s to 3.0 s: frames 60..89
  const int first_hidden = 60, first_back = 90;
  auto tracker = make_tracker();
  const auto frames = run_scenario(camera, tracker);
  const PoseFilterParams& p = tracker.tool_filter().params();
  const Pose last_seen = frames[first_hidden - 1].tracked.tool.pose;
  const Eigen::Vector3d v = frames[first_hidden - 1].tracked.tool.velocity;
  int lost_at = -1;
  for (int i = first_hidden; i < first_back; ++i) {
    const TrackedFrame& t = frames[i].tracked;
    EXPECT_FALSE(t.tool_found) << "frame " << i;
    const double hidden_s = (i - first_hidden + 1) / 30.0;
    if (t.tool.state == TrackState::Lost && lost_at < 0) lost_at = i;
    if (t.tool.has_pose()) {
      // Predicts no further than the bound: the decayed velocity's reach.
      const double reach = (t.tool.pose.translation() - last_seen.translation()).norm();
      EXPECT_LE(reach, v.norm() * tracker.tool_filter().max_extrapolation_s() + 1e-9) << "frame " << i;
      EXPECT_LE(hidden_s, p.lost_timeout_s + 1.0 / 30 + 1e-9);
    }
  }
  ASSERT_GE(lost_at, 0) << "never reported lost";
  std::printf("hidden tool: lost %.3f s after it vanished (timeout %.3f s)\n", (lost_at - first_hidden + 1) / 30.0,
              p.lost_timeout_s);
  EXPECT_LE((lost_at - first_hidden + 1) / 30.0, p.lost_timeout_s + 1.0 / 30 + 1e-9);
  int back_at = -1;
  for (int i = first_back; i < static_cast<int>(frames.size()); ++i)
    if (frames[i].tracked.tool.has_pose() && frames[i].filtered_t_m < 0.005) {
      back_at = i;
      break;
    }
  ASSERT_GE(back_at, 0);
  EXPECT_LE(back_at - first_back, 1) << "re-acquired " << back_at - first_back << " frames after reappearing";
}

// A half-covered board marker is still decoded with corners a pixel or two
// off; world_board drops it instead of tilting the board's pose by it. The
// same corners solved all together (what world_board did before) are pulled
// several times further, so the test would fail without the outlier step.
TEST(SyntheticTracking, WorldBoardDropsAMarkerWithCornersOff) {
  auto camera = make_camera("still", 1, 1.0, 0.0);
  auto f = camera.grab();
  ASSERT_TRUE(f.has_value());
  const MarkerDetector detector(capture::synthetic_calibration(), capture::default_marker_layout());
  Detections d = detector.detect(f->value.bgr);
  const auto clean = detector.world_board(d);
  ASSERT_TRUE(clean.has_value());
  const capture::MarkerLayout layout = capture::default_marker_layout();
  int bent = -1;
  for (size_t i = 0; i < d.ids.size() && bent < 0; ++i)
    if (layout.board_index(d.ids[i]) >= 0) bent = static_cast<int>(i);
  ASSERT_GE(bent, 0);
  // Two neighbouring corners pulled 2 px inward along one edge, as a thumb over that edge would.
  const cv::Point2f along = d.corners[bent][1] - d.corners[bent][0];
  const cv::Point2f inward = cv::Point2f(-along.y, along.x) * (2.0f / static_cast<float>(cv::norm(along)));
  d.corners[bent][0] += inward;
  d.corners[bent][1] += inward;
  const auto robust = detector.world_board(d);
  ASSERT_TRUE(robust.has_value());
  const Pose truth = clean->T_camera_body.inverse();  // the pose from the untouched corners
  // A point 15 cm above the board (the tank's top), in pixels.
  const auto calib = capture::synthetic_calibration();
  auto top_px = [&](const Pose& T_world_camera) {
    const Eigen::Vector3d c = T_world_camera.inverse() * Eigen::Vector3d(0.1, 0.075, 0.15);
    return Eigen::Vector2d(calib.fx() * c.x() / c.z(), calib.fy() * c.y() / c.z());
  };
  const double robust_px = (top_px(robust->T_camera_body.inverse()) - top_px(truth)).norm();
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  for (size_t i = 0; i < d.ids.size(); ++i) {
    const int index = layout.board_index(d.ids[i]);
    if (index < 0) continue;
    for (int k = 0; k < 4; ++k) {
      obj.push_back(layout.world_corners(index)[k]);
      img.push_back(d.corners[i][k]);
    }
  }
  cv::Mat rvec, tvec;
  ASSERT_TRUE(cv::solvePnP(obj, img, calib.camera_matrix, calib.distortion, rvec, tvec, false, cv::SOLVEPNP_IPPE));
  cv::solvePnPRefineLM(obj, img, calib.camera_matrix, calib.distortion, rvec, tvec);
  const double plain_px = (top_px(pose_from_rodrigues(rvec, tvec).inverse()) - top_px(truth)).norm();
  std::printf("tank top moved by one marker's corners 2 px off: %.3f px (all corners solved together: %.3f px), %d markers used of %d\n",
              robust_px, plain_px, robust->markers, static_cast<int>(obj.size() / 4));
  EXPECT_EQ(robust->markers, static_cast<int>(obj.size() / 4) - 1) << "the bent marker is dropped";
  EXPECT_LT(robust_px, 0.25 * plain_px);
}
