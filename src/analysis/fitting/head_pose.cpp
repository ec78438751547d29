#include "analysis/fitting/head_pose.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace mimic::analysis {
namespace {

constexpr float kDeg = 180.f / 3.14159265358979f;
const Eigen::Matrix3f kFlip = Eigen::Vector3f(1.f, -1.f, -1.f).asDiagonal();

}  // namespace

Eigen::Matrix3f rotationFromAngles(float yawDeg, float pitchDeg, float rollDeg) {
  const Eigen::Matrix3f render =
      (Eigen::AngleAxisf(yawDeg / kDeg, Eigen::Vector3f::UnitY()) *
       Eigen::AngleAxisf(pitchDeg / kDeg, Eigen::Vector3f::UnitX()) *
       Eigen::AngleAxisf(rollDeg / kDeg, Eigen::Vector3f::UnitZ()))
          .toRotationMatrix();
  return kFlip * render * kFlip;
}

void anglesFromRotation(const Eigen::Matrix3f& r, float& yawDeg, float& pitchDeg, float& rollDeg) {
  const Eigen::Matrix3f m = kFlip * r * kFlip;
  // Ry(y) Rx(p) Rz(r): m(1,2) = -sin p, m(1,0) = cos p sin r, m(1,1) = cos p cos r,
  // m(0,2) = sin y cos p, m(2,2) = cos y cos p.
  const float sp = std::clamp(-m(1, 2), -1.f, 1.f);
  pitchDeg = std::asin(sp) * kDeg;
  if (std::abs(sp) > 0.99999f) {
    rollDeg = 0;
    yawDeg = std::atan2(-m(2, 0), m(0, 0)) * kDeg;
    return;
  }
  rollDeg = std::atan2(m(1, 0), m(1, 1)) * kDeg;
  yawDeg = std::atan2(m(0, 2), m(2, 2)) * kDeg;
}

Eigen::Matrix3f nearestRotation(const Eigen::Matrix3f& m) {
  Eigen::JacobiSVD<Eigen::Matrix3f> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3f d = Eigen::Matrix3f::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

Eigen::Matrix3f rotationExp(const Eigen::Vector3f& w) {
  const float angle = w.norm();
  if (angle < 1e-9f) {
    Eigen::Matrix3f k;
    k << 1, -w.z(), w.y(), w.z(), 1, -w.x(), -w.y(), w.x(), 1;
    return nearestRotation(k);
  }
  return Eigen::AngleAxisf(angle, w / angle).toRotationMatrix();
}

}  // namespace mimic::analysis
