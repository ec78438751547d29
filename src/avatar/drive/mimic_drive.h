// The mimic drive (the thesis's Mimic Game, 4.3 + ch. 5; the default with a person model): the
// frame's point on the person's expression manifold -> the avatar's control map CMa
// (RetargetMap::atDisk) -> the avatar pose there -> its landmark displacements (the solver's
// basis) -> motion-model targets; the per-marker Hammerstein models move the markers with human
// dynamics at display rate and the weights are solved from the animated markers. Capture noise
// off the manifold never reaches the avatar; when the face is lost the targets are dropped and the
// face relaxes to neutral through the same dynamics. A dragged disk point drives the same way.
// A tracked face without a reading (its appearance could not be computed) keeps the target.
// Thread safety: none; one owner (AvatarDriver). No allocation per observe()/step().
#pragma once

#include <vector>

#include "avatar/drive/expression_drive.h"
#include "avatar/drive/expression_solver.h"
#include "avatar/drive/marker_motion.h"
#include "avatar/retarget/retarget_map.h"

namespace mimic::avatar {

class MimicDrive final : public ExpressionDrive {
 public:
  MimicDrive(MarkerMotion& motion, ExpressionSolver& solver, const RetargetMap& map)
      : motion_(motion), solver_(solver), map_(map), target_(solver.solveChannels(), 0.0f) {}

  DriveMode mode() const override { return DriveMode::kMimic; }
  bool observe(const analysis::FaceFit& face, const analysis::ExpressionReading& reading) override;
  bool observeDisk(cv::Point2f point) override;
  bool enter() override;
  void step(double dtSeconds, bool lost, std::span<float> weights) override;

 private:
  MarkerMotion& motion_;
  ExpressionSolver& solver_;
  const RetargetMap& map_;
  std::vector<float> target_;  // the avatar pose at the disk point (CMa)
};

}  // namespace mimic::avatar
