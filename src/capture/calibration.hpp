// Camera calibration: intrinsics and distortion as OpenCV's calibration tools
// write them (FileStorage YAML/JSON keys `camera_matrix`,
// `distortion_coefficients`, `image_width`, `image_height`, and
// `avg_reprojection_error` when `arfluid calibrate` wrote the file).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace arfluid::capture {

struct CameraCalibration {
  int image_width = 0;
  int image_height = 0;
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // fx 0 cx; 0 fy cy; 0 0 1 (pixels)
  std::vector<double> distortion;                  // k1 k2 p1 p2 [k3 ...], OpenCV order
  double avg_reprojection_error = -1.0;            // pixels; negative when unknown

  double fx() const { return camera_matrix(0, 0); }
  double fy() const { return camera_matrix(1, 1); }
  double cx() const { return camera_matrix(0, 2); }
  double cy() const { return camera_matrix(1, 2); }
};

// Reads a calibration file; throws InputError naming the file and the fault
// (missing, unreadable, a key absent, a matrix of the wrong shape, a size <= 0).
CameraCalibration load_calibration(const std::string& path);

// Writes a calibration file (format chosen by the extension: .yaml/.yml/.json);
// written through write_file_atomically (runtime/atomic_file.hpp), so a failure
// never leaves a half-written file. Throws InputError when it cannot be written.
void save_calibration(const std::string& path, const CameraCalibration& calib);

// Throws InputError naming `source` when a frame of width x height does not
// match the calibration's image size.
void check_image_size(const CameraCalibration& calib, int width, int height, const std::string& source);

}  // namespace arfluid::capture
