// The pose stage's per-frame work: detect, measure the world board and the
// tool, resolve the tool's planar flip, and filter both bodies.
//
// Bodies: the camera (T_world_camera, measured from the world board) and the
// tool (T_world_tool = T_world_camera * T_camera_tool). Each has a PoseFilter.
// When the board is hidden in a frame the camera filter's prediction places
// the tool. Flip: IPPE_SQUARE's two solutions; when the second's reprojection
// error is at least `ambiguity_ratio` times the first's, the first is clear;
// otherwise the solution nearer the tool filter's prediction (Mahalanobis) is
// taken. The filter's gate then rejects whatever flip is left.
//
// Motion blur: when the full-frame pass misses the tool while its filter has a
// track, the region where the filter predicts it is searched again at full
// resolution with blur_detector_parameters(). Whatever is found, its corners'
// noise grows with the blur the filter's velocity predicts for the exposure
// (`exposure_s`): sigma^2 = sigma_corners^2 + (blur_sigma_per_px * blur)^2, so
// a smeared marker counts for less against the motion model; and the quad's
// widening by the blur is undone (blur_correction.hpp) before its pose. Once
// the track is lost, the region round where the tool was last seen is
// searched for `reacquire_window_s`. The detector's ArUco3 scale follows the
// markers' size in the image (MarkerDetector::adapt_scale).
//
// Odd measurements: a tool quad whose reprojection error is more than
// `odd_rms_ratio` times its usual (a running mean in log space, floored at
// min_sigma_px) has a corner off - an edge of the background pulled the
// sub-pixel search, or the thumb grazed the border - and its pose can be
// degrees off while the filter, in a manoeuvre, would take it. It is not
// folded in; a third odd one in a row is (the image really changed).
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "tracking/blur_fit.hpp"
#include "tracking/marker_detector.hpp"
#include "tracking/pose_filter.hpp"

namespace arfluid::tracking {

struct TrackerParams {
  PoseFilterParams camera_filter{};  // the world board's: R as the detector gives it (tried decoupled and scaled: the live test's tank top moved past 3 px)
  PoseFilterParams tool_filter = tool_filter_params();
  double ambiguity_ratio = 3.0;
  double odd_rms_ratio = 3.0;  // a tool measurement this many times its usual error is odd (see above)
  double min_sigma_px = 0.1;  // floor of the corners' pixel noise
  int min_board_markers = 2;
  double exposure_s = 1.0 / 60.0;    // the camera's exposure, for the blur estimate (0: none)
  double blur_sigma_per_px = 0.2;    // corner noise per pixel of predicted blur
  double min_blur_px = 8.0;          // below it the corners are taken as detected
  double blur_widening_rate = 0.25;  // blur_correction.hpp
  bool region_search = true;         // search the predicted region again when the full frame misses the tool
  double region_margin_px = 24;      // around the predicted card and its blur
  double reacquire_window_s = 1.0;   // after the track is lost, search round where the tool was last seen for so long
  double reacquire_margin_px = 200;
  // The blur fit (blur_fit.hpp): above `fit_min_blur_px` of predicted blur,
  // the marker rendered over the exposure is fitted to the pixels, from the
  // prediction (then from the ArUco quad's pose, when there is one); a
  // verified fit is the measurement.
  bool blur_fit = true;
  double fit_min_blur_px = 8.0;
  double fit_recent_span_s = 0.12;
  double fit_max_accel = 40.0;  // m/s^2: the most acceleration the fit's start takes from two fits' velocities  // the three measurements the fit's start extrapolates lie within this of the frame
  BlurFitParams fit{};
};

struct TrackedFrame {
  std::int64_t frame_id = -1;
  std::int64_t t_ns = 0;  // the instant the frame shows (media time)

  bool world_found = false;
  Pose T_world_camera = Pose::Identity();  // measured from this frame (valid when world_found)
  int board_markers = 0;
  double board_rms_px = 0;

  bool tool_found = false;                   // the tool marker was detected and placed in the world
  Pose T_world_tool_raw = Pose::Identity();  // measured from this frame (valid when tool_found)
  double tool_rms_px = 0;
  bool tool_ambiguous = false;               // the flip was resolved by the prediction
  bool tool_from_region = false;             // found by the search of the predicted region
  bool tool_odd = false;                     // its reprojection error far above the usual: not folded in
  bool tool_from_fit = false;                // measured by the blur fit (blur_fit.hpp)
  bool fit_tried = false;                    // the blur fit ran (whether or not it verified)
  double fit_ncc = 0;                        // its model's correlation with the pixels
  double tool_blur_px = 0;                   // the blur the filter predicted for this exposure
  UpdateResult tool_update = UpdateResult::Rejected;

  std::int64_t detect_done_ns = 0;  // steady clock: detection and measurement done (filters not yet updated)
  std::int64_t filter_done_ns = 0;  // steady clock: both filters updated
  PosePrediction camera;  // filtered T_world_camera at t_ns
  PosePrediction tool;    // filtered T_world_tool at t_ns
};

class Tracker {
 public:
  Tracker(capture::CameraCalibration calib, capture::MarkerLayout layout, TrackerParams params = {},
          cv::Ptr<cv::aruco::DetectorParameters> detector_params = tuned_detector_parameters());

  TrackedFrame process(std::int64_t frame_id, std::int64_t t_ns, const cv::Mat& image);

  const PoseFilter& camera_filter() const { return camera_filter_; }
  const PoseFilter& tool_filter() const { return tool_filter_; }
  const MarkerDetector& detector() const { return detector_; }

 private:
  // Image motion (px) of each tool corner over one exposure, from the
  // filter's velocities (empty without a track); and the region its card is
  // predicted to cover.
  std::vector<cv::Point2f> predicted_corner_motion(const Pose& T_camera_world, const PosePrediction& tool) const;
  cv::Rect predicted_region(const Pose& T_camera_world, const PosePrediction& tool, double blur_px) const;

  MarkerDetector detector_;
  TrackerParams params_;
  BlurFitter fitter_;
  PoseFilter camera_filter_, tool_filter_;
  Pose last_seen_tool_ = Pose::Identity();  // T_world_tool of the last accepted measurement
  std::int64_t last_seen_ns_ = -1;
  // The last three accepted tool measurements (newest last), for the blur
  // fit's start: the last two fits' velocities (constant acceleration between
  // them) or a quadratic through three positions follow a circling tool where
  // the filter's constant velocity falls a centimetre behind in one frame.
  struct RecentMeasurement {
    std::int64_t t_ns = 0;
    Pose pose = Pose::Identity();  // T_world_tool
    bool has_velocity = false;     // the blur fit's velocities (world; sign taken from the motion since the last)
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero(), angular_velocity = Eigen::Vector3d::Zero();
  };
  std::vector<RecentMeasurement> recent_;
  // The quadratic through the last three measured positions, at t_ns.
  struct Quadratic {
    Eigen::Vector3d position, velocity, acceleration;
  };
  std::optional<Quadratic> recent_quadratic(std::int64_t t_ns) const;
  // The last measurement carried to t_ns (camera_position: world, where the camera is).
  std::optional<PosePrediction> extrapolate_recent(std::int64_t t_ns, const Eigen::Vector3d& camera_position) const;
  double usual_tool_rms_px_ = 0;  // running mean of log(rms) of the tool's measurements, as rms; 0: none yet
  int odd_in_row_ = 0;
};

}  // namespace arfluid::tracking
