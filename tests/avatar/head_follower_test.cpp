// The head follower: relative to the running medians of yaw and pitch, a 0.1 s exponential
// filter, back to straight ahead when the face is lost. Closed forms checked here; the signs of
// the renderer convention are pinned by rendering (tests/app/avatar_driver_test.cpp).
#include "avatar/drive/head_follower.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mimic::avatar {
namespace {

analysis::HeadPose pose(float yaw, float pitch, float roll) {
  analysis::HeadPose p;
  p.yawDeg = yaw;
  p.pitchDeg = pitch;
  p.rollDeg = roll;
  return p;
}

TEST(HeadFollower, FollowsThePoseRelativeToTheRestPoseThroughTheFilter) {
  HeadFollower head;
  head.observe(pose(10, -5, 0));  // the rest pose: 10 degrees to the side, 5 down
  head.step(1.0, false);
  EXPECT_NEAR(head.head().yawDeg, 0, 1e-5) << "the rest pose is straight ahead";
  EXPECT_NEAR(head.head().pitchDeg, 0, 1e-5);
  head.observe(pose(30, -5, 8));  // turns 20 degrees, rolls 8; the median moves 0.05 degrees
  head.step(0.1, false);          // one time constant
  const double a = 1 - std::exp(-1.0);
  EXPECT_NEAR(head.head().yawDeg, a * (30 - 10.05), 1e-3);
  EXPECT_NEAR(head.head().rollDeg, a * 8, 1e-3) << "roll is absolute";
  EXPECT_NEAR(head.head().pitchDeg, a * (-5 - (-5 - 0.05)), 1e-3);
}

TEST(HeadFollower, ReturnsStraightAheadWhenLost) {
  HeadFollower head;
  head.observe(pose(0, 0, 0));
  head.observe(pose(20, 10, 5));
  head.step(2.0, false);
  ASSERT_GT(head.head().yawDeg, 19);
  head.step(0.2, true);  // two time constants towards 0
  EXPECT_NEAR(head.head().yawDeg, (20 - 0.05) * std::exp(-2.0), 0.05);
  head.step(2.0, true);
  EXPECT_NEAR(head.head().yawDeg, 0, 0.01);
  EXPECT_NEAR(head.head().pitchDeg, 0, 0.01);
  EXPECT_NEAR(head.head().rollDeg, 0, 0.01);
}

}  // namespace
}  // namespace mimic::avatar
