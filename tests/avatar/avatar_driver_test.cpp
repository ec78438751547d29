// AvatarDriver: which drives exist for which avatar and person model, switching between them
// with the motion state handed over, presence (lost) and the pose it returns.
#include "avatar/drive/avatar_driver.h"

#include <gtest/gtest.h>

#include <vector>

#include "drive_test_support.h"

namespace mimic::avatar {
namespace {

using testing::defaultHead;
using testing::shippedDynamics;
using testing::smileOf;

// The rest pose, then a second of the head turned 25 degrees.
void turnHead(AvatarDriver& d, analysis::FaceFit face) {
  d.observe(face);
  face.headPose.yawDeg = 25;
  for (int i = 0; i < 25; ++i) {
    d.observe(face);
    d.step(0.04);
  }
}

TEST(AvatarDriver, WithoutAPersonModelOnlyTheLandmarkDriveExists) {
  auto d = AvatarDriver::create(defaultHead(), shippedDynamics(), 5);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->mode(), DriveMode::kLandmarks);
  EXPECT_FALSE(d->supports(DriveMode::kMimic));
  EXPECT_FALSE(d->supports(DriveMode::kRetarget));
  d->setMode(DriveMode::kRetarget);
  EXPECT_EQ(d->mode(), DriveMode::kLandmarks);
  EXPECT_EQ(d->route(), "landmark vertices");
  EXPECT_EQ(d->pose().weights.size(), defaultHead().channels.size());
}

TEST(AvatarDriver, WithAPersonModelMimicIsTheDefaultAndRetargetTakesOverFromItsPose) {
  const analysis::ExpressionReader& reader = testing::syntheticReader();
  auto d = AvatarDriver::create(defaultHead(), shippedDynamics(), 5, &reader);
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_TRUE(d->retargetMap()) << d->expressionNote();
  EXPECT_EQ(d->mode(), DriveMode::kMimic);
  EXPECT_TRUE(d->supports(DriveMode::kRetarget));
  EXPECT_TRUE(d->supports(DriveMode::kLandmarks));
  d->setNoise(false);
  analysis::FaceFit face;
  face.status = analysis::FitStatus::kOk;
  const analysis::ExpressionReading r = testing::joyReading();
  ASSERT_TRUE(r.valid);
  int64_t now = 0;
  for (int i = 0; i < 50; ++i, now += 40000) {
    d->observe(face, r);
    const AvatarPose& p = d->stepTo(now);
    EXPECT_EQ(p.timestampUs, now);
    EXPECT_EQ(p.drive, DriveMode::kMimic);
  }
  const float smiling = smileOf(d->weights());
  ASSERT_GT(smiling, 0.2f);
  // Retarget takes over: with the face now lost, it starts from the mimic's pose and relaxes
  // (no jump to the neutral, no jump to a new target).
  d->observeLost();
  d->setMode(DriveMode::kRetarget);
  EXPECT_EQ(d->mode(), DriveMode::kRetarget);
  const AvatarPose& p = d->stepTo(now + 1000);
  EXPECT_EQ(p.drive, DriveMode::kRetarget);
  EXPECT_NEAR(smileOf(p.weights), smiling, 0.05f);
  // Back to mimic: the motion models restart at the retarget pose, and the face counts as present.
  d->setMode(DriveMode::kMimic);
  d->stepTo(now + 2000);
  EXPECT_NEAR(smileOf(d->weights()), smiling, 0.1f);
}

TEST(AvatarDriver, ALostFaceTurnsTheHeadBackStraightAhead) {
  auto d = AvatarDriver::create(defaultHead(), shippedDynamics(), 5);
  ASSERT_TRUE(d);
  ExpressionSolver solver = testing::defaultHeadSolver();
  const std::vector<float> zero(solver.solveChannels(), 0.0f);
  turnHead(*d, testing::headFace(solver, zero));
  ASSERT_GT(d->head().yawDeg, 20);
  analysis::FaceFit lost;
  lost.status = analysis::FitStatus::kLost;
  for (int i = 0; i < 25; ++i) {
    d->observe(lost);
    d->step(0.04);
  }
  EXPECT_LT(std::abs(d->head().yawDeg), 0.5f);
}

TEST(AvatarDriver, AnEmotionMorphAvatarsHeadFollowsTheFace) {
  // Before issue 21's drives, a tracked face never counted as present for these avatars, so
  // their heads stayed straight ahead whatever the person did.
  AvatarModel robot;
  robot.channels = {{"Happy", ""}, {"Sad", ""}, {"Surprised", ""}, {"Angry", ""}};
  auto d = AvatarDriver::create(robot, shippedDynamics(), 5, &testing::syntheticReader());
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_EQ(d->route(), "emotion morphs") << d->expressionNote();
  EXPECT_EQ(d->mode(), DriveMode::kMimic);
  EXPECT_FALSE(d->supports(DriveMode::kLandmarks));
  analysis::FaceFit face;
  face.status = analysis::FitStatus::kOk;
  turnHead(*d, face);
  EXPECT_GT(d->head().yawDeg, 20);
}

}  // namespace
}  // namespace mimic::avatar
