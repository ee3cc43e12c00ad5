// Draws flat printed things (a marker, a sheet of paper, a ChArUco board) into
// an image through a pinhole camera: the synthetic camera's only primitive.
//
// A texture is a grey image lying in a plane of some body; its texel (i, j)
// covers the square [i, i+1) x [j, j+1) texels from `origin` along `axis_u`
// (image x) and `axis_v` (image y). Drawing is a perspective warp of the
// texture into the bounding box of its projection: anti-aliased by a mip level
// whose texels are about one output pixel (area-averaged halvings) plus
// bilinear sampling, and, in the synthetic camera, by supersampling. A texture
// keeps a white rim so that the warp's half-texel edge never eats the black
// border of a marker (which would move its corners).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "runtime/pose.hpp"

namespace arfluid::capture {

struct PlaneTexture {
  std::vector<cv::Mat> levels;  // CV_8UC1; level 0 first, each next half size
  double texel_m = 1e-3;        // metres per level-0 texel
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // body frame: the texture's top-left corner
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();  // body frame: texture +x (unit)
  Eigen::Vector3d axis_v = -Eigen::Vector3d::UnitY();  // body frame: texture +y, downward as drawn (unit)
};

// Builds the mip chain of `grey` (padded with `pad_value` to a multiple of 16
// texels on the right and bottom so every halving is exact).
PlaneTexture make_plane_texture(const cv::Mat& grey, double texel_m, const Eigen::Vector3d& origin,
                                const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v, int pad_value = 255);

// Draws `texture` (in body frame) into the 8-bit grey `canvas` seen by a camera
// with pinhole matrix K at T_camera_body. Parts behind the camera's near plane
// skip the whole texture (the scripts never put markers there).
void draw_plane(cv::Mat& canvas, const Eigen::Matrix3d& K, const Pose& T_camera_body, const PlaneTexture& texture);

// A 0/255 image (cv::aruco::drawMarker, CharucoBoard::draw) in the grey levels
// of printed paper (ink 20, paper 235), with a paper rim of `rim_px` pixels.
cv::Mat printed_marker(const cv::Mat& marker_0_255, int rim_px);

inline constexpr int kPaperGrey = 235;

}  // namespace arfluid::capture
