// The retarget drive (thesis 4.2.2): the frame's pose-free appearance c -> the map A
// (RetargetMap::apply) -> the weights, every frame, no motion model: lip-accurate copying, tracker
// noise included. When the face is lost the weights relax to the neutral with a 0.3 s time
// constant. A frame whose appearance vector is not the person model's size keeps the weights.
// Thread safety: none; one owner (AvatarDriver). No allocation per observe()/step().
#pragma once

#include <vector>

#include "avatar/drive/expression_drive.h"
#include "avatar/drive/expression_solver.h"
#include "avatar/retarget/retarget_map.h"

namespace mimic::avatar {

class RetargetDrive final : public ExpressionDrive {
 public:
  // appearanceModes: the size of the person model's appearance vectors.
  RetargetDrive(ExpressionSolver& solver, const RetargetMap& map, long appearanceModes)
      : solver_(solver), map_(map), modes_(appearanceModes), target_(solver.solveChannels(), 0.0f) {}

  DriveMode mode() const override { return DriveMode::kRetarget; }
  bool observe(const analysis::FaceFit& face, const analysis::ExpressionReading&) override;
  // A dragged point does not move this drive's weights, but the face counts as present.
  bool observeDisk(cv::Point2f) override { return true; }
  void step(double dtSeconds, bool lost, std::span<float> weights) override;

 private:
  ExpressionSolver& solver_;
  const RetargetMap& map_;
  long modes_;
  std::vector<float> target_;
};

}  // namespace mimic::avatar
