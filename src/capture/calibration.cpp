#include "capture/calibration.hpp"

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
