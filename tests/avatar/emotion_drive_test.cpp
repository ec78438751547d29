// The emotion drive: morphs named after emotions, driven by the reading's label and intensity
// through a critically damped second-order approach (EmotionMorphs).
#include "avatar/drive/emotion_drive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mimic::avatar {
namespace {

AvatarModel emotionAvatar() {
  AvatarModel m;
  m.channels = {{"Happy", ""}, {"Sad", ""}, {"Surprised", ""}, {"Blink", ""}};
  return m;
}

TEST(EmotionMorphs, ApproachTheTargetAsACriticallyDampedSystem) {
  AvatarModel m;
  m.channels = {{"Angry", ""}, {"Sad", ""}, {"Surprised", ""}};
  auto e = EmotionMorphs::create(m, {"joy", "sadness", "surprise"});
  ASSERT_TRUE(e);
  EXPECT_EQ(e->channelOfDirection(), (std::vector<int>{-1, 1, 2}));
  std::vector<float> w(3, 0.f);
  e->setTarget(1, 0.8f);
  // x(t) = 0.8 (1 - (1 + t / tau) e^(-t / tau)), tau = 0.12 s, at any step size.
  double t = 0;
  for (int i = 0; i < 30; ++i) {
    const double dt = i % 2 ? 0.01 : 0.03;
    e->step(dt, w);
    t += dt;
    const double expected = 0.8 * (1 - (1 + t / 0.12) * std::exp(-t / 0.12));
    ASSERT_NEAR(w[1], expected, 1e-5) << "t " << t;
    EXPECT_EQ(w[0], 0.f);
    EXPECT_EQ(w[2], 0.f);
  }
  e->setTarget(0, 1.f);  // joy has no morph here: back to the neutral
  for (int i = 0; i < 100; ++i) e->step(0.02, w);
  EXPECT_LT(w[1], 1e-3f);
  EXPECT_FALSE(EmotionMorphs::create(m, {"joy", "unlabelled"}).has_value());
}

TEST(EmotionDrive, TheReadingsLabelMovesItsMorphAndALostFaceReturnsToNeutral) {
  const AvatarModel m = emotionAvatar();
  auto e = EmotionMorphs::create(m, {"joy", "sadness", "surprise"});
  ASSERT_TRUE(e);
  EmotionDrive drive(std::move(*e));
  EXPECT_EQ(drive.mode(), DriveMode::kMimic) << "the reading drives it, as the mimic drive";
  analysis::ExpressionReading joy;
  joy.valid = true;
  joy.nearestDirection = 0;
  joy.radius = 0.9f;
  std::vector<float> w(4, 0.0f);
  EXPECT_TRUE(drive.observe(analysis::FaceFit{}, joy)) << "a tracked face is present";
  for (int i = 0; i < 50; ++i) drive.step(0.02, false, w);
  EXPECT_NEAR(w[0], 0.9f, 0.02f);
  EXPECT_EQ(w[1], 0.0f);
  drive.observeLost();
  for (int i = 0; i < 50; ++i) drive.step(0.02, true, w);
  EXPECT_LT(w[0], 0.02f);
  analysis::ExpressionReading unread;  // not valid: neutral
  drive.observe(analysis::FaceFit{}, joy);
  drive.observe(analysis::FaceFit{}, unread);
  for (int i = 0; i < 50; ++i) drive.step(0.02, false, w);
  EXPECT_LT(w[0], 0.02f);
}

}  // namespace
}  // namespace mimic::avatar
