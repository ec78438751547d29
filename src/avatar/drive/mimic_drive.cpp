#include "avatar/drive/mimic_drive.h"

namespace mimic::avatar {

bool MimicDrive::observe(const analysis::FaceFit&, const analysis::ExpressionReading& reading) {
  if (!reading.valid) return false;
  return observeDisk(reading.point);
}

bool MimicDrive::observeDisk(cv::Point2f point) {
  map_.atDisk(point.x, point.y, target_);
  motion_.targetWeights(solver_, target_);
  return true;
}

bool MimicDrive::enter() {
  // The motion models take over from the pose shown (no jump).
  motion_.targetWeights(solver_, solver_.solved());
  motion_.resetToTargets();
  return true;
}

void MimicDrive::step(double dt, bool lost, std::span<float> weights) {
  motion_.step(dt, lost, &solver_);
  solver_.publish(weights);
}

}  // namespace mimic::avatar
