#include "avatar/drive/landmark_drive.h"

namespace mimic::avatar {

bool LandmarkDrive::observe(const analysis::FaceFit& face, const analysis::ExpressionReading&) {
  motion_.targetShape(face.landmarksPx);
  return true;
}

bool LandmarkDrive::observeDisk(cv::Point2f point) {
  if (!reader_) return false;
  motion_.targetShape(reader_->shapeAt(point));
  return true;
}

bool LandmarkDrive::enter() {
  // The motion models take over from the pose shown (no jump).
  if (!solver_) return false;
  motion_.targetWeights(*solver_, solver_->solved());
  motion_.resetToTargets();
  return true;
}

void LandmarkDrive::step(double dt, bool lost, std::span<float> weights) {
  motion_.step(dt, lost, solver_);
  if (solver_) solver_->publish(weights);
}

}  // namespace mimic::avatar
