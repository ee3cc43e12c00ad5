// The blur fit (blur_fit.hpp) on frames of the stir script, where the tool is
// smeared by about 40 px through a 1/60 s exposure: started 14 mm and 6
// degrees off the truth, with half the true velocities, it must verify and
// land within 2 mm and 2 degrees; started where there is no marker, or on a
// frame where the tool is hidden, it must not verify.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include <Eigen/Geometry>

#include "capture/synthetic_camera.hpp"
#include "tracking/blur_fit.hpp"
#include "tracking/marker_detector.hpp"

using namespace arfluid;
using namespace arfluid::tracking;

namespace {

Pose camera_tool(const capture::SyntheticScript& s, double t) { return s.T_world_camera(t).inverse() * s.T_world_tool(t); }

// Relative velocity of the tool (camera frame, about its origin) at t.
void relative_velocity(const capture::SyntheticScript& s, double t, Eigen::Vector3d& v, Eigen::Vector3d& w) {
  const double e = 1e-4;
  const Pose a = camera_tool(s, t - e), b = camera_tool(s, t + e);
  v = (b.translation() - a.translation()) / (2 * e);
  const Eigen::AngleAxisd d(b.linear() * a.linear().transpose());
  w = d.axis() * d.angle() / (2 * e);
}

capture::SyntheticOptions noisy() {
  capture::SyntheticOptions o;
  o.noise_sigma = 2;
  return o;
}

// The stir script's camera (sensor noise 2 grey levels) and a fitter for its marker.
struct StirFrames {
  capture::SyntheticScript script = capture::SyntheticScript::preset("stir", "test");
  capture::SyntheticOptions options = noisy();
  capture::CameraCalibration calib = capture::synthetic_calibration();
  capture::SyntheticCamera camera{calib, capture::default_marker_layout(), script, options};
  BlurFitter fitter{calib, capture::default_marker_layout()};
};

}  // namespace

TEST(BlurFit, FitsTheSmearedMarkerOfTheStirScript) {
  const StirFrames f;
  const capture::SyntheticScript& s = f.script;
  const capture::SyntheticOptions& o = f.options;
  const capture::SyntheticCamera& camera = f.camera;
  const BlurFitter& fitter = f.fitter;
  int verified = 0, n = 0;
  for (double t : {1.2, 1.4, 1.7, 2.05, 2.4}) {
    const cv::Mat grey = to_grey(camera.render_at(t, 7));
    const Pose truth = camera_tool(s, t);
    Eigen::Vector3d v, w;
    relative_velocity(s, t, v, w);
    Pose start = truth;
    start.translation() += Eigen::Vector3d(0.01, -0.01, 0.003);
    start.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() * truth.linear();
    const auto t0 = std::chrono::steady_clock::now();
    // Half the true velocities: the fit finds the rest (a filter lags a stir's onset).
    const BlurFitResult r = fitter.fit(grey, start, 0.5 * v, 0.5 * w, o.exposure_s);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double dt_mm = (r.T_camera_tool.translation() - truth.translation()).norm() * 1e3;
    const double dr_deg = Eigen::AngleAxisd(r.T_camera_tool.linear() * truth.linear().transpose()).angle() * 180 / M_PI;
    const double blur_px = 900 * v.norm() * o.exposure_s / truth.translation().z();
    std::printf("t %.2f s: blur ~%.0f px, error %.2f mm %.2f deg, ncc %.3f, inliers %.2f, contrast %.0f, sigma %.1f, "
                "%d px, %d samples, %d iterations, verified %d, sd %.2f mm, %.2f ms\n",
                t, blur_px, dt_mm, dr_deg, r.ncc, r.inlier_share, r.contrast, r.sigma, r.pixels, r.samples, r.iterations,
                r.verified, 1e3 * std::sqrt(r.covariance.topLeftCorner<3, 3>().trace()), ms);
    ++n;
    if (!r.verified) continue;
    ++verified;
    EXPECT_LT(dt_mm, 2.0) << "t " << t;
    EXPECT_LT(dr_deg, 2.0) << "t " << t;
  }
  EXPECT_EQ(verified, n);
}

TEST(BlurFit, DoesNotVerifyWhereThereIsNoMarker) {
  // The stirred tool's frames, the fit started 8 cm off (on the table, the
  // board, the hand) or a frame where the tool is hidden: never a measurement.
  const StirFrames f;
  const capture::SyntheticScript& s = f.script;
  const capture::SyntheticOptions& o = f.options;
  const capture::SyntheticCamera& camera = f.camera;
  const BlurFitter& fitter = f.fitter;
  int tried = 0;
  for (double t : {1.4, 2.05, 4.5}) {
    const cv::Mat grey = to_grey(camera.render_at(t, 7));
    const Pose truth = camera_tool(s, t);
    Eigen::Vector3d v, w;
    relative_velocity(s, t, v, w);
    for (const Eigen::Vector3d& off : {Eigen::Vector3d(0.08, 0, 0), Eigen::Vector3d(-0.08, 0.0, 0), Eigen::Vector3d(0, 0.08, 0),
                                      Eigen::Vector3d(0, -0.08, 0), Eigen::Vector3d(0, 0, 0)}) {
      if (t < 4 && off.norm() == 0) continue;  // the marker is there
      Pose start = truth;
      start.translation() += off;
      const BlurFitResult r = fitter.fit(grey, start, v, w, o.exposure_s);
      std::printf("t %.2f s, start %+.2f %+.2f m off: ncc %.3f, inliers %.2f, contrast %.0f, verified %d\n", t, off.x(),
                  off.y(), r.ncc, r.inlier_share, r.contrast, r.verified);
      EXPECT_FALSE(r.verified && (r.T_camera_tool.translation() - truth.translation()).norm() > 0.005)
          << "an invented pose at t " << t;
      if (t > 4) {
        EXPECT_FALSE(r.verified) << "a pose of a hidden tool";
      }
      ++tried;
    }
  }
  EXPECT_EQ(tried, 13);
}
