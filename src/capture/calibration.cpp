#include "capture/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"
#include "runtime/input_file.hpp"
#include "runtime/file_storage_error.hpp"

namespace arfluid::capture {

namespace {

cv::FileStorage open_for_reading(const std::string& path) {
  check_input_file(path, "calibration file");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw InputError(path, "cannot open calibration file");
  } catch (const cv::Exception& e) {
    throw InputError(path, "malformed calibration file (" + file_storage_error(e) + ")");
  }
  return fs;
}

}  // namespace

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A camera a lens can make: a field of view between about 1 and 170 degrees
// across the longer side (focal length 0.05 to 50 times it), pixels no more
// than 5:1 from square, the principal point within half an image of the
// image, the last row of K (0 0 1), and distortion coefficients of at most
// 1000 (OpenCV's rational and thin-prism terms stay far below that for any
// real lens). Past these the numbers are a typo, and the board is silently
// never found.
void check_calibration_ranges(const std::string& path, const CameraCalibration& c) {
  const double w = c.image_width, h = c.image_height, side = std::max(w, h);
  for (const double f : {c.fx(), c.fy()}) {
    if (f < 0.05 * side || f > 50.0 * side)
      throw InputError(path, "focal length " + number(f) + " px in 'camera_matrix' is outside " + number(0.05 * side) +
                                 " to " + number(50.0 * side) + " px (0.05 to 50 times the image's " +
                                 number(side) + " px side)");
  }
  if (c.fy() / c.fx() > 5.0 || c.fx() / c.fy() > 5.0)
    throw InputError(path, "focal lengths fx " + number(c.fx()) + " and fy " + number(c.fy()) +
                               " px in 'camera_matrix' differ by more than 5:1");
  const double cx = c.camera_matrix(0, 2), cy = c.camera_matrix(1, 2);
  if (cx < -0.5 * w || cx > 1.5 * w || cy < -0.5 * h || cy > 1.5 * h)
    throw InputError(path, "principal point (" + number(cx) + ", " + number(cy) + ") in 'camera_matrix' is outside " +
                               number(-0.5 * w) + " to " + number(1.5 * w) + " by " + number(-0.5 * h) + " to " +
                               number(1.5 * h) + " px (within half an image of the " + number(w) + "x" +
                               number(h) + " image)");
  if (std::abs(c.camera_matrix(0, 1)) > c.fx() || c.camera_matrix(1, 0) != 0 || c.camera_matrix(2, 0) != 0 ||
      c.camera_matrix(2, 1) != 0 || c.camera_matrix(2, 2) != 1)
    throw InputError(path, "'camera_matrix' must be [fx s cx; 0 fy cy; 0 0 1] with |s| <= fx");
  for (size_t i = 0; i < c.distortion.size(); ++i) {
    if (std::abs(c.distortion[i]) > 1000.0)
      throw InputError(path, "distortion coefficient " + std::to_string(i + 1) + " of 'distortion_coefficients' is " +
                                 number(c.distortion[i]) + ", outside -1000 to 1000");
  }
}

}  // namespace

CameraCalibration load_calibration(const std::string& path) {
  cv::FileStorage fs = open_for_reading(path);
  CameraCalibration c;
  try {
    if (fs["camera_matrix"].empty()) throw InputError(path, "missing key 'camera_matrix'");
    if (fs["distortion_coefficients"].empty()) throw InputError(path, "missing key 'distortion_coefficients'");
    if (fs["image_width"].empty()) throw InputError(path, "missing key 'image_width'");
    if (fs["image_height"].empty()) throw InputError(path, "missing key 'image_height'");
    cv::Mat K, d;
    fs["camera_matrix"] >> K;
    // OpenCV writes an !!opencv-matrix; hand-written files often use a plain list.
    if (fs["distortion_coefficients"].isSeq()) {
      std::vector<double> list;
      fs["distortion_coefficients"] >> list;
      d = cv::Mat(list, true);
    } else if (fs["distortion_coefficients"].isMap()) {
      fs["distortion_coefficients"] >> d;
    } else {
      throw InputError(path, "'distortion_coefficients' must be a matrix or a list of numbers");
    }
    fs["image_width"] >> c.image_width;
    fs["image_height"] >> c.image_height;
    if (K.rows != 3 || K.cols != 3) throw InputError(path, "'camera_matrix' must be 3x3");
    K.convertTo(K, CV_64F);
    c.camera_matrix = cv::Matx33d(K);
    if (!d.empty()) {
      if (d.rows != 1 && d.cols != 1) throw InputError(path, "'distortion_coefficients' must be a vector");
      d.convertTo(d, CV_64F);
      c.distortion.assign(d.begin<double>(), d.end<double>());
    }
    if (c.distortion.size() != 0 && c.distortion.size() != 4 && c.distortion.size() != 5 &&
        c.distortion.size() != 8 && c.distortion.size() != 12 && c.distortion.size() != 14)
      throw InputError(path, "'distortion_coefficients' must have 4, 5, 8, 12 or 14 entries");
    if (!fs["avg_reprojection_error"].empty()) fs["avg_reprojection_error"] >> c.avg_reprojection_error;
  } catch (const cv::Exception& e) {
    throw InputError(path, "malformed calibration file (" + file_storage_error(e) + ")");
  }
  if (c.image_width <= 0 || c.image_height <= 0 || c.image_width > 16384 || c.image_height > 16384)
    throw InputError(path, "image_width and image_height must be 1 to 16384 pixels");
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(c.camera_matrix.val[i])) throw InputError(path, "'camera_matrix' holds a NaN or an infinity");
  }
  for (const double k : c.distortion) {
    if (!std::isfinite(k)) throw InputError(path, "'distortion_coefficients' holds a NaN or an infinity");
  }
  if (!(c.fx() > 0) || !(c.fy() > 0)) throw InputError(path, "focal lengths in 'camera_matrix' must be positive");
  check_calibration_ranges(path, c);
  return c;
}

void save_calibration(const std::string& path, const CameraCalibration& c) {
  const std::string ext = std::filesystem::path(path).extension().string();
  const int format = ext == ".json" ? cv::FileStorage::FORMAT_JSON : cv::FileStorage::FORMAT_YAML;
  std::string text;
  try {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | format);
    fs << "image_width" << c.image_width;
    fs << "image_height" << c.image_height;
    fs << "camera_matrix" << cv::Mat(c.camera_matrix);
    fs << "distortion_coefficients" << cv::Mat(c.distortion, true).reshape(1, 1);
    if (c.avg_reprojection_error >= 0) fs << "avg_reprojection_error" << c.avg_reprojection_error;
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw InputError(path, "cannot write calibration file (" + file_storage_error(e) + ")");
  }
  write_file_atomically(path, text, "the calibration file");
}

void check_image_size(const CameraCalibration& calib, int width, int height, const std::string& source) {
  if (width != calib.image_width || height != calib.image_height) {
    throw InputError(source, "frames are " + std::to_string(width) + "x" + std::to_string(height) +
                                 " but the calibration is for " + std::to_string(calib.image_width) + "x" +
                                 std::to_string(calib.image_height));
  }
}

}  // namespace arfluid::capture
