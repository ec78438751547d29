// The avatar's head follows the person's: the one filter on the head pose between the tracker
// and the renderer (the tracker's own One Euro smoothing of the pose is off by default:
// analysis/fitting/fit_tracker.h).
// Yaw and pitch are taken relative to their running medians (the person's rest pose towards the
// camera, which is rarely the camera axis), roll as it is; smoothed with a 0.1 s exponential
// filter; back to straight ahead, through the same filter, while the face is lost.
// FaceFit's pose is in the renderer's convention already (pinned by rendering the avatar at
// known rotations: tests/avatar/head_follower_test.cpp).
// Thread safety: none; one owner (AvatarDriver). No allocation.
#pragma once

#include "analysis/fitting/head_pose.h"
#include "avatar/avatar_pose.h"

namespace mimic::avatar {

class HeadFollower {
 public:
  void observe(const analysis::HeadPose& pose);
  // Advances the filter by dt towards the observed pose (or straight ahead when `lost`).
  void step(double dtSeconds, bool lost);
  const HeadRotation& head() const { return head_; }

 private:
  float yawRaw_ = 0, pitchRaw_ = 0, rollRaw_ = 0, yawMedian_ = 0, pitchMedian_ = 0;
  bool havePose_ = false;
  HeadRotation head_;
};

}  // namespace mimic::avatar
