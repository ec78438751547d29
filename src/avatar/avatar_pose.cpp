#include "avatar/avatar_pose.h"

#include <Eigen/Geometry>
#include <numbers>

namespace mimic::avatar {

std::array<double, 4> headQuaternion(const HeadRotation& head) {
  const double d = std::numbers::pi / 180.0;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(head.yawDeg * d, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(head.pitchDeg * d, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(head.rollDeg * d, Eigen::Vector3d::UnitZ());
  return {q.x(), q.y(), q.z(), q.w()};
}

}  // namespace mimic::avatar
