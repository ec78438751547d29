// The 68 markers animated by the per-marker motion models (thesis ch. 5), for the drives that
// set marker targets (mimic, landmarks): the targets in, the animated markers' displacements out.
//
// Targets come either from a face shape (the person's landmarks, in the canonical face frame,
// relative to the person's neutral: fixed from the person model, or estimated online as a running
// median, since faces rest most of the time) or from avatar weights (their landmark displacements
// through the solver's basis). Both land on the motion models' own neutral (the dynamics').
// One instance is shared by the drives of an AvatarDriver, so that switching drives hands the
// motion state (and the noise generator's) over.
// Thread safety: none; one owner. No allocation after construction.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "analysis/landmarks/shape68.h"
#include "avatar/drive/expression_solver.h"
#include "avatar/motion/motion_models.h"

namespace mimic::avatar {

class MarkerMotion {
 public:
  MarkerMotion(MotionModels motion, const Shape68& neutral);

  // The person's neutral shape in image pixels (any scale/position); replaces the estimate.
  void setPersonNeutral(const analysis::Shape68& neutralPx);
  // Targets from a face shape in image pixels (updates the online neutral unless it is fixed).
  void targetShape(const analysis::Shape68& shapePx);
  // Targets from weights on the solver's model: the avatar's landmarks there.
  void targetWeights(const ExpressionSolver& solver, std::span<const float> weights);
  // Restarts the motion models at the current targets (a drive taking over from the pose shown).
  void resetToTargets() { motion_.reset(targets_); }

  // Advances the motion models towards the targets (towards the neutral when `lost`), then, with
  // a solver, solves its weights from the animated markers.
  void step(double dtSeconds, bool lost, ExpressionSolver* solver);

  void setNoise(bool on) { motion_.setNoiseEnabled(on); }
  MotionModels& models() { return motion_; }

 private:
  MotionModels motion_;
  Shape68 neutral_{};        // motion models' neutral (canonical)
  Shape68 personNeutral_{};  // the person's neutral (canonical)
  bool haveNeutral_ = false, fixedNeutral_ = false;
  Shape68 scratch_{}, displacement_{};
  std::vector<double> targets_;
  std::vector<Eigen::Vector2d> markers_;
};

}  // namespace mimic::avatar
