// Expression retargeting in appearance spaces: thesis 4.1.2 and 4.2.2, with the avatar's control
// mapping CMa of 4.3.
//
// What it represents: the link from the person's appearance space (AAM parameters c_h, one per
// analysed face) to an avatar's expression space, for one person model and one avatar.
//   1. The avatar's poses of the person's reduced database (4.1.1, the expressions that
//      reconstruct the whole corpus best) are solved automatically: each database face's AAM
//      shape, in the canonical face frame relative to the person's neutral, is matched by the
//      avatar's landmark displacements (LandmarkRetargeter: non-negative, bounded morph
//      weights). The thesis has an artist replicate those poses; here the 68-landmark
//      correspondence does it, so any avatar with landmark vertices gets an expression space.
//   2. Avatar appearance space (4.1.2): PCA of those poses (morph-weight vectors), keeping the
//      modes that explain `pcaVariance` of their variance; c_a are the PCA coordinates.
//   3. The map A (eq. 4.1-4.3): (c_a - c_a^n) = A (c_h - c_h^n), ordinary least squares over
//      the database correspondences, on the first n human components (they are ordered by
//      variance). n is chosen from the adjusted coefficient of determination (ACD) of each
//      regressand: the ACD curve over n = 1.. (Figure 4.3) is kept, and n is where the
//      variance-weighted mean ACD saturates: the smallest n that none of the next
//      `acdLookahead` regressors improves by `acdSaturation` or more. Beyond it regressors
//      only fit noise (with n close to the database size even the ACD rises again).
//   4. Held-out error: every corpus face outside the reduced database is solved like the
//      database faces and compared with A's prediction (RMS morph-weight error; the same for
//      predicting the neutral, as a baseline).
//   5. CMa (4.3.2): a thin-plate spline from the disk (the manifold's 2D unfolding) to c_a,
//      fitted on the neutral (origin) and the dominant directions at their disk positions,
//      whose avatar poses are solved like the database's. mimic drives the avatar through it.
// Built once; apply() and atDisk() write into caller buffers and do not allocate (they use
// internal scratch vectors, so one owner calls them: the display thread).
// Cost: apply() is n x modes + modes x channels multiply-adds (BM_Retarget56k).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/aam/aam_model.h"
#include "analysis/manifold/control_map.h"
#include "analysis/person_model/person_model.h"
#include "avatar/retarget/landmark_retarget.h"
#include "core/error.h"

namespace mimic::avatar {

struct RetargetMapOptions {
  double pcaVariance = 0.999;   // of the avatar poses kept by the avatar appearance space
  double acdSaturation = 0.02;  // n: the smallest the next `acdLookahead` improve by less
  size_t acdLookahead = 3;
  int maxRegressors = 0;        // 0: up to N_a, or (database size - 2), whichever is smaller
};

// One point of the ACD curve: n regressors (the first n human components).
struct AcdPoint {
  int regressors = 0;
  std::vector<double> acd;  // per regressand (avatar component)
  double meanAcd = 0;       // weighted by the regressands' variance
};

// Adjusted coefficient of determination of a least-squares fit of m samples with n regressors:
// 1 - (1 - R^2) (m - 1) / (m - n - 1), R^2 = 1 - residual SS / total SS (about the mean).
// Requires m > n + 1 and totalSS > 0.
double adjustedR2(double residualSS, double totalSS, int samples, int regressors);

class RetargetMap {
 public:
  // Fails when the person model has no reduced database or manifold, or the database is too
  // small for a regression (fewer than 3 faces), or the avatar poses do not vary.
  static core::Result<RetargetMap> build(const analysis::PersonModel& person,
                                         const analysis::AamModel& aam,
                                         LandmarkRetargeter& retargeter,
                                         const RetargetMapOptions& options = {});

  // Morph weights (model channels, clamped to [0, 1]) for human appearance c (N_a values).
  void apply(const Eigen::VectorXf& c, std::span<float> weights) const;
  // Morph weights at disk point p (|p| <= 1; clamped onto the disk) through CMa.
  void atDisk(float x, float y, std::span<float> weights) const;

  int regressors() const { return regressors_; }
  int avatarModes() const { return static_cast<int>(modes_.cols()); }
  int databaseSize() const { return databaseSize_; }
  const std::vector<AcdPoint>& acdCurve() const { return acd_; }
  double heldOutRmse() const { return heldOutRmse_; }          // A's prediction
  double heldOutNeutralRmse() const { return heldOutNeutralRmse_; }  // predicting the neutral
  int heldOutFaces() const { return heldOutFaces_; }
  // The avatar's pose of each reduced-database face (channels x faces), as solved.
  const Eigen::MatrixXf& databasePoses() const { return poses_; }

 private:
  RetargetMap() = default;
  void weightsFromAvatarParams(const Eigen::VectorXf& ca, std::span<float> weights) const;
  // The steps of build() after the database poses (1.), numbered as at the top of this file.
  // 2. PCA of poses_: poseMean_, modes_, avatarNeutral_; returns c_a of the poses (modes x m).
  core::Result<Eigen::MatrixXf> fitAvatarSpace(const Eigen::VectorXf& neutralPose,
                                               double pcaVariance);
  // 3. The ACD curve, n (regressors_), A_ and the scratch vectors' sizes.
  core::Result<void> fitMap(const analysis::PersonModel& person, const Eigen::MatrixXf& ca,
                            const RetargetMapOptions& options);
  // 4. heldOutRmse_, heldOutNeutralRmse_, heldOutFaces_ (uses apply(): after 3).
  void measureHeldOut(const analysis::PersonModel& person, const analysis::AamModel& aam,
                      const analysis::Shape68& neutralShape, const Eigen::VectorXf& neutralPose,
                      LandmarkRetargeter& retargeter);
  // 5. cma_.
  void fitCma(const analysis::PersonModel& person, const analysis::AamModel& aam,
              const analysis::Shape68& neutralShape, LandmarkRetargeter& retargeter);

  int channels_ = 0, regressors_ = 0, databaseSize_ = 0, heldOutFaces_ = 0;
  Eigen::VectorXf humanNeutral_;   // c_h^n (first `regressors_` components used)
  Eigen::VectorXf avatarNeutral_;  // c_a^n
  Eigen::VectorXf poseMean_;       // channels
  Eigen::MatrixXf modes_;          // channels x modes
  Eigen::MatrixXf A_;              // modes x regressors
  Eigen::MatrixXf poses_;
  std::vector<AcdPoint> acd_;
  double heldOutRmse_ = 0, heldOutNeutralRmse_ = 0;
  std::optional<analysis::ThinPlateSpline> cma_;
  mutable Eigen::VectorXf x_, ca_, point_;  // scratch (one owner)
};

// The avatar pose (weights) whose landmarks move like a person's face of AAM shape `facePx`
// relative to the person's neutral `neutralPx` (both AAM reference-frame pixels).
void solveAvatarPose(const analysis::Shape68& facePx, const analysis::Shape68& neutralPx,
                     LandmarkRetargeter& retargeter, std::span<float> weights);

}  // namespace mimic::avatar
