// The landmark drive (without a person model: what a new user gets): the frame's 68 landmarks,
// in the canonical face frame relative to the person's neutral (MarkerMotion), are the motion
// models' targets; the avatar's weights are solved from the animated markers. With a person
// model but no control map (its map A could not be built), a dragged disk point drives the
// person's face synthesised there.
// Thread safety: none; one owner (AvatarDriver).
#pragma once

#include "avatar/drive/expression_drive.h"
#include "avatar/drive/expression_solver.h"
#include "avatar/drive/marker_motion.h"

namespace mimic::avatar {

class LandmarkDrive final : public ExpressionDrive {
 public:
  // solver may be null (an avatar whose expressions cannot be solved: only the head turns);
  // reader may be null (no person model: no disk control).
  LandmarkDrive(MarkerMotion& motion, ExpressionSolver* solver,
                const analysis::ExpressionReader* reader)
      : motion_(motion), solver_(solver), reader_(reader) {}

  DriveMode mode() const override { return DriveMode::kLandmarks; }
  bool observe(const analysis::FaceFit& face, const analysis::ExpressionReading&) override;
  bool observeDisk(cv::Point2f point) override;
  bool enter() override;
  void step(double dtSeconds, bool lost, std::span<float> weights) override;

 private:
  MarkerMotion& motion_;
  ExpressionSolver* solver_;
  const analysis::ExpressionReader* reader_;
};

}  // namespace mimic::avatar
