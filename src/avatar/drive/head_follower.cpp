#include "avatar/drive/head_follower.h"

#include <cmath>

namespace mimic::avatar {
namespace {

constexpr float kPoseMedianStep = 0.05f;  // degrees per observation
constexpr double kHeadTau = 0.1;          // s

}  // namespace

void HeadFollower::observe(const analysis::HeadPose& pose) {
  yawRaw_ = pose.yawDeg;
  pitchRaw_ = pose.pitchDeg;
  rollRaw_ = pose.rollDeg;
  if (!havePose_) {
    yawMedian_ = yawRaw_;
    pitchMedian_ = pitchRaw_;
    havePose_ = true;
  } else {
    yawMedian_ += yawRaw_ > yawMedian_ ? kPoseMedianStep : -kPoseMedianStep;
    pitchMedian_ += pitchRaw_ > pitchMedian_ ? kPoseMedianStep : -kPoseMedianStep;
  }
}

void HeadFollower::step(double dt, bool lost) {
  const float a = static_cast<float>(1.0 - std::exp(-dt / kHeadTau));
  const float yaw = lost ? 0.0f : yawRaw_ - yawMedian_;
  const float pitch = lost ? 0.0f : pitchRaw_ - pitchMedian_;
  const float roll = lost ? 0.0f : rollRaw_;
  head_.yawDeg += a * (yaw - head_.yawDeg);
  head_.pitchDeg += a * (pitch - head_.pitchDeg);
  head_.rollDeg += a * (roll - head_.rollDeg);
}

}  // namespace mimic::avatar
