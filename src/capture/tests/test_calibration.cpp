// Calibration files (the lead's load/save): round trip in YAML and JSON, and
// every kind of bad file gives an InputError naming it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "capture/calibration.hpp"
#include "capture/synthetic_camera.hpp"
#include "runtime/errors.hpp"

using namespace arfluid;
using namespace arfluid::capture;

namespace {

std::filesystem::path temp_dir() {
  auto d = std::filesystem::temp_directory_path() / ("arfluid_calib_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

void write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string calibration_error(const std::string& path) {
  try {
    load_calibration(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Calibration, RoundTripYamlAndJson) {
  CameraCalibration c = synthetic_calibration();
  c.distortion = {0.1, -0.2, 0.001, 0.002, 0.05};
  c.avg_reprojection_error = 0.25;
  for (const char* name : {"c.yaml", "c.json"}) {
    const auto p = temp_dir() / name;
    save_calibration(p.string(), c);
    const CameraCalibration r = load_calibration(p.string());
    EXPECT_EQ(r.image_width, 1280);
    EXPECT_EQ(r.image_height, 720);
    for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(r.camera_matrix.val[i], c.camera_matrix.val[i]) << name;
    ASSERT_EQ(r.distortion.size(), 5u);
    for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(r.distortion[i], c.distortion[i]);
    EXPECT_DOUBLE_EQ(r.avg_reprojection_error, 0.25);
  }
}

TEST(Calibration, ShippedFilesLoad) {
  const std::string root = std::getenv("ARFLUID_SOURCE_DIR") ? std::getenv("ARFLUID_SOURCE_DIR") : ".";
  const CameraCalibration s = load_calibration(root + "/calib/synthetic_1280x720.yaml");
  const CameraCalibration exact = synthetic_calibration();
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(s.camera_matrix.val[i], exact.camera_matrix.val[i]);
  EXPECT_EQ(load_calibration(root + "/calib/webcam_640x480.yaml").image_width, 640);
  EXPECT_EQ(load_calibration(root + "/calib/webcam_1280x720.yaml").image_height, 720);
}

TEST(Calibration, BadFilesNameTheFileAndTheFault) {
  const auto d = temp_dir();
  EXPECT_NE(calibration_error((d / "missing.yaml").string()).find("no such calibration file"), std::string::npos);
  write(d / "garbage.yaml", "%YAML:1.0\n: : [ unclosed\n");
  EXPECT_NE(calibration_error((d / "garbage.yaml").string()).find("garbage.yaml"), std::string::npos);
  write(d / "nokey.yaml", "%YAML:1.0\nimage_width: 640\nimage_height: 480\n");
  EXPECT_NE(calibration_error((d / "nokey.yaml").string()).find("camera_matrix"), std::string::npos);
  write(d / "shape.yaml",
        "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n  rows: 2\n  cols: 2\n"
        "  dt: d\n  data: [1, 0, 0, 1]\ndistortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 4\n  dt: d\n  data: [0, 0, 0, 0]\n");
  EXPECT_NE(calibration_error((d / "shape.yaml").string()).find("3x3"), std::string::npos);
  write(d / "size.yaml",
        "%YAML:1.0\nimage_width: 0\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n"
        "  dt: d\n  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\ndistortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 4\n  dt: d\n  data: [0, 0, 0, 0]\n");
  EXPECT_NE(calibration_error((d / "size.yaml").string()).find("must be 1 to 16384 pixels"), std::string::npos);
  write(d / "nan.yaml",
        "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n"
        "  dt: d\n  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\ndistortion_coefficients: [ .nan, 0, 0, 0 ]\n");
  EXPECT_NE(calibration_error((d / "nan.yaml").string()).find("'distortion_coefficients' holds a NaN"), std::string::npos);
}

TEST(Calibration, DistortionAsAPlainListOrNamedFault) {
  const auto d = temp_dir();
  const std::string head =
      "%YAML:1.0\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n"
      "  dt: d\n  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n";
  write(d / "list.yaml", head + "distortion_coefficients: [0.1, -0.2, 0.0, 0.0, 0.03]\n");
  const CameraCalibration c = load_calibration((d / "list.yaml").string());
  ASSERT_EQ(c.distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(c.distortion[1], -0.2);
  EXPECT_DOUBLE_EQ(c.distortion[4], 0.03);
  write(d / "scalar.yaml", head + "distortion_coefficients: 0.1\n");
  const std::string e = calibration_error((d / "scalar.yaml").string());
  EXPECT_NE(e.find("scalar.yaml"), std::string::npos);
  EXPECT_NE(e.find("distortion_coefficients"), std::string::npos);
}

TEST(Calibration, ImageSizeCheckNamesTheSource) {
  const CameraCalibration c = synthetic_calibration();
  EXPECT_NO_THROW(check_image_size(c, 1280, 720, "cam"));
  try {
    check_image_size(c, 640, 480, "camera 0");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera 0"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("640x480"), std::string::npos);
  }
}
