// The landmark drive (no person model): the person's landmarks, relative to their neutral,
// become motion-model targets and the weights are solved from the animated markers. Ground truth
// by construction: faces are the default head's own landmarks at known weights, so the drive
// must recover those weights (through the motion models' dynamics, not in one step).
#include "avatar/drive/landmark_drive.h"

#include <gtest/gtest.h>

#include <vector>

#include "drive_test_support.h"

namespace mimic::avatar {
namespace {

using testing::defaultHead;
using testing::headFace;
using testing::smileOf;

class LandmarkDriveTest : public ::testing::Test {
 protected:
  LandmarkDriveTest()
      : solver_(testing::defaultHeadSolver()),
        motion_(testing::shippedMarkerMotion(3)),
        weights_(defaultHead().channels.size(), 0.0f),
        smile_(solver_.solveChannels(), 0.0f) {
    for (const char* c : {"mouthSmileLeft", "mouthSmileRight"})
      smile_[static_cast<size_t>(*defaultHead().findChannel(c))] = 0.8f;
  }
  // Steps `seconds` at 25 fps, observing `face` each frame (nullptr: lost).
  void run(LandmarkDrive& drive, const analysis::FaceFit* face, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 25); ++i) {
      const bool present = face && drive.observe(*face, {});
      drive.step(0.04, !present, weights_);
    }
  }

  ExpressionSolver solver_;
  MarkerMotion motion_;
  std::vector<float> weights_;
  std::vector<float> smile_;
};

TEST_F(LandmarkDriveTest, RecoversTheSmileOfTheFaceWithDynamicsThenRelaxesWhenLost) {
  motion_.setNoise(false);
  LandmarkDrive drive(motion_, &solver_, nullptr);
  EXPECT_EQ(drive.mode(), DriveMode::kLandmarks);
  const std::vector<float> zero(solver_.solveChannels(), 0.0f);
  const analysis::FaceFit neutral = headFace(solver_, zero), smiling = headFace(solver_, smile_);
  // The person's neutral given (as a person model gives it): the online estimate would follow a
  // face that smiles for seconds (next test).
  motion_.setPersonNeutral(neutral.landmarksPx);
  run(drive, &neutral, 1.0);
  EXPECT_LT(smileOf(weights_), 0.05f);
  ASSERT_TRUE(drive.observe(smiling, {}));
  drive.step(0.04, false, weights_);
  const float afterOneFrame = smileOf(weights_);
  run(drive, &smiling, 1.5);
  const float settled = smileOf(weights_);
  EXPECT_GT(settled, 0.6f) << "the solve recovers most of the 0.8 smile";
  EXPECT_LT(afterOneFrame, 0.5f * settled) << "the motion models move, they do not jump";
  RecordProperty("settled", std::to_string(settled));
  run(drive, nullptr, 2.0);
  RecordProperty("relaxed", std::to_string(smileOf(weights_)));
  // Lost: back towards the neutral through the dynamics (measured: 0.11 of a settled 0.76 after
  // 2 s; the shipped models' relaxation has a slow tail).
  EXPECT_LT(smileOf(weights_), 0.2f * settled) << "settled " << settled;
}

TEST_F(LandmarkDriveTest, WithoutAGivenNeutralTheFirstFaceIsTheNeutralAndTheEstimateFollowsSlowly) {
  motion_.setNoise(false);
  LandmarkDrive drive(motion_, &solver_, nullptr);
  const std::vector<float> zero(solver_.solveChannels(), 0.0f);
  const analysis::FaceFit neutral = headFace(solver_, zero), smiling = headFace(solver_, smile_);
  run(drive, &neutral, 1.0);  // the first face is taken as the neutral
  EXPECT_LT(smileOf(weights_), 0.05f);
  run(drive, &smiling, 0.5);
  const float brief = smileOf(weights_);
  run(drive, &smiling, 4.0);  // a smile held for seconds becomes the estimated neutral
  EXPECT_GT(brief, 0.3f) << "a brief smile is seen";
  EXPECT_LT(smileOf(weights_), 0.5f * brief) << "the running median follows a held smile";
}

TEST_F(LandmarkDriveTest, WithoutASolverOnlyTheMotionRunsAndTheWeightsStayZero) {
  LandmarkDrive drive(motion_, nullptr, nullptr);
  const analysis::FaceFit smiling = headFace(solver_, smile_);
  run(drive, &smiling, 1.0);
  for (float w : weights_) EXPECT_EQ(w, 0.0f);
  EXPECT_FALSE(drive.enter()) << "nothing on screen to take over from";
  EXPECT_FALSE(drive.observeDisk({0.5f, 0})) << "no person model, no disk";
}

TEST_F(LandmarkDriveTest, TakingOverStartsFromThePoseOnScreen) {
  motion_.setNoise(false);
  LandmarkDrive drive(motion_, &solver_, nullptr);
  // The pose on screen (as another drive left it): the smile, solved.
  std::copy(smile_.begin(), smile_.end(), solver_.solved().begin());
  ASSERT_TRUE(drive.enter());
  drive.step(0.001, false, weights_);
  EXPECT_NEAR(smileOf(weights_), 0.8f, 0.1f) << "no jump back to the neutral on the switch";
}

}  // namespace
}  // namespace mimic::avatar
