// The 3D shape model of the 2.5D AAM (thesis 6.2, after Sattar et al., ICVS 2007): the 68 iBUG
// landmarks as 3D points, a mean plus linear non-rigid deformation modes, seen through a rigid
// weak-perspective head pose (head_pose.h):
//
//   X(p) = mean + sum_k p_k mode_k          (3 x 68, image frame, model units)
//   x_j  = scale * (R X_j(p)).xy + t        (image pixels)
//
// Model units: the mean is centred on the origin with an RMS point distance of 1, so `scale` is
// the face's RMS radius in pixels. The modes are orthonormal (as 204-vectors) and ordered by
// decreasing variance; `variances` are the variances of p over the data the model was built from.
//
// fitShape() is the model's inverse: the pose and deformation whose projection best matches 68
// image points, in the least-squares sense with a Gaussian prior on p (a MAP estimate:
// ||x - x(q)||^2 / sigma^2 + sum_k p_k^2 / variance_k, sigma = noiseFraction * scale), by
// Levenberg-Marquardt. The rotation is updated multiplicatively (R <- exp([w]x) R), so no
// angle ever wraps or locks.
//
// Thread safety: ShapeModel3D is immutable; fitShape() is re-entrant with one ShapeFitScratch
// per thread, and allocates nothing once the scratch has been used with the model's size.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "analysis/aam/shape_alignment.h"
#include "analysis/fitting/head_pose.h"

namespace mimic::analysis {

struct ShapeModel3DData {
  Eigen::VectorXf mean;       // 204: x0, y0, z0, x1, ...
  Eigen::MatrixXf modes;      // 204 x K
  Eigen::VectorXf variances;  // K
  int numModes() const { return static_cast<int>(modes.cols()); }
};

// A pose plus deformation: the full state of a fitted face shape.
struct ShapeState {
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();  // image frame
  float scale = 1;
  Eigen::Vector2f translation = Eigen::Vector2f::Zero();
  Eigen::VectorXf params;  // p, K values
  HeadPose pose() const;   // angles in the renderer convention (head_pose.h)
};

struct ShapeFitOptions {
  int maxIterations = 10;
  float noiseFraction = 0.02f;  // sigma of the landmark noise relative to the scale (prior weight)
  float tolerancePx = 1e-3f;    // stop when no point moves more than this
  bool rigidOnly = false;       // keep p at its start value
};

struct ShapeFitScratch {
  Eigen::MatrixXf jacobian, normal;
  Eigen::VectorXf residual, trialResidual, rhs, delta, diagonal, shape;
  ShapeState trial;
  Eigen::LDLT<Eigen::MatrixXf> solver;
};

class ShapeModel3D {
 public:
  ShapeModel3D() = default;
  explicit ShapeModel3D(ShapeModel3DData data);

  const ShapeModel3DData& data() const { return data_; }
  int numModes() const { return data_.numModes(); }
  bool empty() const { return data_.mean.size() == 0; }

  // X(p) as 204 interleaved values. Requires params.size() == numModes().
  void shape3d(const Eigen::VectorXf& params, Eigen::VectorXf& out) const;
  // The 68 image points of a state (interleaved, 136 values).
  void project(const ShapeState& state, Eigen::VectorXf& outPx) const;
  // The same without allocating: `shapeScratch` receives X(p).
  void project(const ShapeState& state, Eigen::VectorXf& outPx,
               Eigen::VectorXf& shapeScratch) const;
  Shape68 projectLandmarks(const ShapeState& state) const;
  // The frontal, unit-scale shape of p: (X(p).x, X(p).y) per point (136 values): the pose-free
  // 2D shape.
  Eigen::VectorXf frontal(const Eigen::VectorXf& params) const;

  // A rigid start for fitShape: the similarity (scale, in-plane rotation, translation) that maps
  // the mean's frontal projection onto the points, with yaw = pitch = 0 and p = 0.
  ShapeState similarityStart(const Eigen::VectorXf& pointsPx) const;

  // Fits a state to 68 image points (136 interleaved values), starting from `state` (updated in
  // place). Returns the RMS point distance in pixels after the fit.
  float fit(const Eigen::VectorXf& pointsPx, ShapeState& state, ShapeFitScratch& scratch,
            const ShapeFitOptions& options = {}) const;

  // The fit of dlib's 68 points (the one every dlib-placed face goes through: the tracker's
  // dlib frames and AAM starts, calibration, estimateHeadPose): similarityStart, then fit() with
  // kLandmarkFitIterations iterations and the other options at their defaults. With no modes
  // (the generic template) this is a rigid weak-perspective pose fit.
  static constexpr int kLandmarkFitIterations = 20;
  ShapeState fitLandmarks(const Eigen::VectorXf& pointsPx, ShapeFitScratch& scratch) const;

 private:
  ShapeModel3DData data_;
};

}  // namespace mimic::analysis
