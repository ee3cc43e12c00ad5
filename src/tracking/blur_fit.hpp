// Pose of a motion-blurred tool marker by analysis by synthesis: the known
// marker (its bits, its black border, one cell of white quiet zone) is
// rendered as the camera records it - the mean of its images at evenly spaced
// instants over the exposure, moving at the given velocities - and its
// mid-exposure pose, with an image gain and offset, is fitted to the pixels
// of a small patch by robust (Huber) Gauss-Newton with step halving. No
// corners are needed: a marker smeared by 40 px, which ArUco finds in one
// frame in six, still shows its bits across the smear.
//
// Coarse to fine: a level of the image pyramid where the marker is about 28 px
// first, then one where it is at least `fine_marker_px`. The model texture is
// smoothed by each level's pixel footprint. Pixels whose ray leaves the marker
// and its quiet zone at any instant of the exposure are not used (the card
// beyond, the table, the hand are unknown).
//
// Jacobian per sub-exposure k and pixel (normalised coordinates x): the
// plane point m seen along x, P = x / (H_k^-1 x)_z, a = R_k [m, 0];
// under the perturbation p' = p + dp, R' = Exp(dtheta) R (the covariance
// convention of marker_detector.hpp) the point seen moves by
// dm = -A^-1 J_pi (dp - [a]x dtheta), A = J_pi [r1 r2]; so
// dI/d(dp) = -g J_pi and dI/d(dtheta) = (g J_pi) x a, g = grad T . A^-1.
//
// The result is a measurement only when verified: converged, the gain
// positive and above `min_contrast`, normalised cross-correlation of model
// and pixels at least `min_ncc`, at least `min_inlier_share` of the pixels
// within 3 robust sigmas, not moved further than `max_shift_m` /
// `max_turn_rad` from where it started. Its covariance is sigma^2 (J^T J)^-1
// (pose block), sigma the robust residual, times `covariance_inflation`
// (neighbouring pixels' residuals are not independent).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "capture/calibration.hpp"
#include "capture/markers.hpp"
#include "runtime/pose.hpp"
#include "tracking/pose_filter.hpp"

namespace arfluid::tracking {

struct BlurFitParams {
  int coarse_iterations = 8, fine_iterations = 3;
  double quiet_zone_cells = 1.0;     // white round the marker the model assumes (ArUco needs one cell)
  double sample_spacing_px = 1.0;    // most a point moves between two sub-exposures, in working pixels
  double fine_sample_spacing_px = 2.0;  // the same on the fine level (model and pixels smoothed by half of it)
  bool fine_checkerboard = true;        // the fine level fits every other pixel
  int max_samples = 24;
  double fine_marker_px = 48;        // the fine level: coarsest where the marker is at least this wide
  double coarse_marker_px = 24;      // the coarse level: coarsest where the marker is at least this wide
  double min_contrast = 30;          // grey levels (ink to paper)
  double min_ncc = 0.97;
  double min_inlier_share = 0.75;
  double max_shift_m = 0.03, max_turn_rad = 0.5;
  double covariance_inflation = 4.0;
  int translation_only_iterations = 3;         // coarse level: move across the image first
  double max_step_m = 0.005, max_step_rad = 0.08;  // per iteration
  double converged_m = 1e-4, converged_rad = 1e-3;  // a step smaller than both ends the level
  int search_cells = 3;            // starts tried on a (2n+1)^2 grid across the image plane, before the fit
  double search_step_cells = 0.75;  // its spacing, in marker cells
  bool fit_motion = true;  // fit the velocities too (from where they start: the blur is symmetric in time)
  // Sigmas of the velocities' prior about where they start (camera frame):
  // across the image and about the line of sight weak; along the line of
  // sight and about the image axes (which barely change a smear) tight.
  double motion_prior_speed = 2.0, motion_prior_depth_speed = 0.2;  // m/s
  double motion_prior_turn = 20.0, motion_prior_tilt_rate = 2.0;    // rad/s
};

struct BlurFitResult {
  bool verified = false;
  Pose T_camera_tool = Pose::Identity();     // mid-exposure
  Matrix6d covariance = Matrix6d::Identity();  // over [dp, dtheta], camera frame
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero(), angular_velocity = Eigen::Vector3d::Zero();  // fitted, camera frame (sign: see above)
  double ncc = 0, contrast = 0, offset = 0, sigma = 0, inlier_share = 0;
  int pixels = 0, samples = 0, iterations = 0;
};

class BlurFitter {
 public:
  BlurFitter(const capture::CameraCalibration& calib, const capture::MarkerLayout& layout, BlurFitParams params = {});

  // Fits the tool's mid-exposure pose starting at `T_camera_tool`; `v`, `w`:
  // its linear and angular velocity relative to the camera (camera frame,
  // about the tool's origin), m/s and rad/s, held over the exposure.
  BlurFitResult fit(const cv::Mat& grey, const Pose& T_camera_tool, const Eigen::Vector3d& v, const Eigen::Vector3d& w,
                    double exposure_s) const;

  // A starting velocity (camera frame) for a marker whose motion the caller
  // does not know: along the direction in which the patch round the marker
  // at T_camera_tool has the least gradient energy (a smear flattens the
  // image along its motion; the structure tensor's weaker eigenvector), fast
  // enough for a smear of `smear_share` of the marker's side. Zero when the
  // patch is flat or leaves the image.
  Eigen::Vector3d seed_velocity(const cv::Mat& grey, const Pose& T_camera_tool, double exposure_s,
                                double smear_share = 1.0 / 3.0) const;

  const BlurFitParams& params() const { return params_; }

 private:
  struct Texel {
    float t, gx, gy;
  };
  struct Texture {
    double sigma_texels = 0;
    std::vector<Texel> texels;  // size_ x size_
  };
  struct Level {
    int scale = 1;
    cv::Mat ray_x, ray_y;  // normalised coordinates of each pixel centre (CV_32F), empty: pinhole
  };

  double cx_, cy_, fx_, fy_;
  cv::Matx33d camera_matrix_;
  std::vector<double> distortion_;
  cv::Size image_size_;
  bool distorted_ = false;
  std::vector<Level> levels_;
  double marker_length_, texel_m_, half_domain_m_;
  int size_ = 0, origin_ = 0;  // texture is size_ x size_ texels, texel (origin_, origin_) has its corner at (-h, +h)
  std::vector<Texture> textures_;
  BlurFitParams params_;

  const Texture& texture_for(double sigma_texels) const;
  const Level& level(int scale) const;
};

}  // namespace arfluid::tracking
