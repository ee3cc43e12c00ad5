// The hand that holds the tool, for the synthetic camera: a palm below the
// card's lower edge, the forearm leading out of the picture, and a thumb on
// the card's margin, its tip moving up to just short of the marker. Flat convex pieces in the tool frame, a
// few millimetres in front of the card (towards the camera), drawn in skin grey
// after the card, so they hide whatever lies behind them: the marker's edge,
// and, as the tool moves, markers of the world board.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "runtime/pose.hpp"

namespace arfluid::capture {

inline constexpr int kSkinGrey = 165;

using ConvexPiece = std::vector<Eigen::Vector3d>;  // outline, tool frame

// `marker_length` and `card_half` (m) place the hand; `reach` (0..1) how far
// the thumb is onto the card (at 1 its tip is 0.05 marker lengths short of the
// marker's edge).
std::vector<ConvexPiece> hand_pieces(double marker_length, double card_half, double reach);

// Projects each piece through pinhole K at T_camera_tool and fills it
// (anti-aliased). Pieces with a point behind the near plane are skipped.
void draw_pieces(cv::Mat& canvas, const Eigen::Matrix3d& K, const Pose& T_camera_tool,
                 const std::vector<ConvexPiece>& pieces, int grey);

// Image outlines (pixels, pinhole K) of the pieces in front of the camera.
std::vector<std::vector<cv::Point2f>> project_pieces(const Eigen::Matrix3d& K, const Pose& T_camera_tool,
                                                     const std::vector<ConvexPiece>& pieces);

}  // namespace arfluid::capture
