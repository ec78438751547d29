// Builds the 3D shape model of the 2.5D AAM from 2D landmark tracks of one person (issue 10):
// non-rigid structure from motion by alternating least squares, with a generic 3D template as
// the prior on depth.
//
// Model (shape_model_3d.h): w_fj = s_f (R_f (X0_j + sum_k p_fk M_kj)).xy + t_f for frame f and
// landmark j. Weak perspective sees depth only through rotation, so a calibration video with
// small head turns constrains it weakly; the template (face_template_3d.h, the default head's
// landmark vertices) fills in what the turns do not determine:
//   1. rigid stage: X0 starts as the 2D Procrustes mean with the template's depth; alternate
//      per-frame pose fits (ShapeModel3D::fit, rigid) and the per-landmark linear least squares
//      for X0_j, regularised by depthPrior * sum_f s_f^2 * (X0_jz - T_jz)^2; frames whose rigid
//      fit is an outlier (RMS residual > 3 x the median) are dropped;
//   2. non-rigid stage: the residuals, lifted to 3D with zero depth in the camera frame, give
//      initial modes by PCA; then alternate per-frame fits of (pose, p) and the per-landmark
//      least squares for (X0_j, M_1j..M_Kj), the modes' depth components ridge-regularised
//      (modeDepthPrior) since small turns barely observe them;
//   after every structure step the gauge is fixed: X0 centred, rotated onto the template
//   (Kabsch, so yaw = pitch = roll = 0 means "as the template faces the camera"), RMS radius 1;
//   modes orthonormalised with p re-expressed (an SVD of the deformations), sorted by variance.
// This is the ALS scheme of non-rigid factorisation (Bregler et al. 2000, Torresani et al.
// 2008) with a template prior instead of a probabilistic one. Modes are kept up to
// `varianceFraction` of the deformation variance, at most `maxModes`.
//
// Cost: O(iterations * F * 68 * (3(K+1))^2); about a second for 800 frames and 16 modes.
// Re-entrant.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "analysis/fitting/shape_model_3d.h"
#include "core/error.h"

namespace mimic::analysis {

struct NonRigidSfmOptions {
  int rigidIterations = 30;       // Levenberg-Marquardt iterations of the rigid bundle adjustment
  int nonRigidIterations = 10;
  int maxModes = 16;
  float varianceFraction = 0.98f;
  float depthPrior = 0.005f;     // weight of the template depth, in frames' worth of data
  float modeDepthPrior = 0.2f;   // ridge on the modes' depth components (relative)
  int maxFrames = 800;           // evenly subsampled beyond this (speed)
};

struct NonRigidSfmResult {
  ShapeModel3DData model;
  std::vector<int> frames;          // indices (into the input) of the frames used
  std::vector<ShapeState> states;   // their fitted states, same order
  float rmsPx = 0;                  // median RMS reprojection error over those frames
};

// tracksPx: 136 interleaved pixel coordinates per frame. templateShape: 204 interleaved values
// (image frame). Errors: "need at least <n> frames of landmarks for the 3D shape model, got <m>".
core::Result<NonRigidSfmResult> buildShapeModel3D(const std::vector<Eigen::VectorXf>& tracksPx,
                                                  const Eigen::VectorXf& templateShape,
                                                  const NonRigidSfmOptions& options = {});

// Centres a 204-vector shape and scales it to RMS point distance 1.
Eigen::VectorXf normaliseShape3d(const Eigen::VectorXf& shape);

}  // namespace mimic::analysis
