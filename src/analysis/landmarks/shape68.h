// The project's one 68-point type: the 68 iBUG landmarks of a face (dlib's convention, 0-based
// indices), from the tracker's pixels to the avatar's canonical motion frame.
//
// Stored in double because the avatar's motion code (landmark tracks, canonical frames, motion
// models) computes in double on it. The analysis computes in float, as it always has: it stores
// float values (which a double holds exactly, so reading one back as float gives the same float)
// and converts where it does arithmetic, through toShapeVector (the AAM's and the 3D fit's
// interleaved float vectors) or toPoint2f (one point, for per-point float math and OpenCV). So
// the same numbers come out of every stage as when the analysis stored cv::Point2f.
//
// A Shape68 is an array of Eigen vectors, whose default constructor does not initialise them:
// value-initialising (`Shape68 s{}`) leaves the points undefined. Use zeroShape68() where
// zeros are meant.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/types.hpp>

namespace mimic::analysis {

constexpr int kNumLandmarks = 68;  // iBUG 68-point convention (0-based indices here)

// 68 landmarks in some 2D frame (image pixels unless the name says otherwise).
using Shape68 = std::array<Eigen::Vector2d, kNumLandmarks>;

// All 68 points at (0, 0).
Shape68 zeroShape68();

// The one pair of conversions between a Shape68 and the interleaved float storage of shapes
// (x0, y0, x1, y1, ...; 136 values) that the AAM, the 3D shape model and the person model file
// use. toShape68 requires shape.size() == 2 * kNumLandmarks.
Eigen::VectorXf toShapeVector(const Shape68& points);
Shape68 toShape68(const Eigen::VectorXf& shape);

// One point as the float pixel the analysis computes with, and back (both exact for a point
// stored from floats).
inline cv::Point2f toPoint2f(const Eigen::Vector2d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y())};
}
inline Eigen::Vector2d toVector2d(cv::Point2f p) { return {p.x, p.y}; }

}  // namespace mimic::analysis
