// EMFACS emotion scores of ARKit weights: each prototype's own blendshapes give its emotion, a
// face that moves everything equally gives none, and non-ARKit channels are ignored.
#include <gtest/gtest.h>

#include "avatar/model/default_head.h"
#include "avatar/retarget/emfacs_labels.h"

namespace mimic::avatar {
namespace {

class Emfacs : public ::testing::Test {
 protected:
  Emfacs() : head_(toAvatarModel(buildDefaultHead())), w_(head_.channels.size(), 0.f) {}
  void set(std::initializer_list<const char*> names, float v) {
    for (const char* n : names) w_[*head_.findChannel(n)] = v;
  }
  AvatarModel head_;
  std::vector<float> w_;
};

TEST_F(Emfacs, EachPrototypeGivesItsEmotion) {
  set({"mouthSmileLeft", "mouthSmileRight", "cheekSquintLeft", "cheekSquintRight"}, 0.8f);
  EXPECT_EQ(emotionLabel(head_, w_), "joy");
  std::fill(w_.begin(), w_.end(), 0.f);
  set({"browInnerUp", "browDownLeft", "browDownRight", "mouthFrownLeft", "mouthFrownRight"}, 0.7f);
  EXPECT_EQ(emotionLabel(head_, w_), "sadness");
  std::fill(w_.begin(), w_.end(), 0.f);
  set({"browInnerUp", "browOuterUpLeft", "browOuterUpRight", "eyeWideLeft", "eyeWideRight", "jawOpen"}, 0.9f);
  EXPECT_EQ(emotionLabel(head_, w_), "surprise");
  std::fill(w_.begin(), w_.end(), 0.f);
  set({"noseSneerLeft", "noseSneerRight", "mouthLowerDownLeft", "mouthLowerDownRight"}, 0.9f);
  EXPECT_EQ(emotionLabel(head_, w_), "disgust");
}

TEST_F(Emfacs, ScoreIsThePrototypeMeanMinusTheRest) {
  // Only jawOpen at 0.52: surprise has 6 ARKit shapes (browInnerUp, 2 browOuterUp, 2 eyeWide,
  // jawOpen) -> 0.52 / 6; the rest (46 shapes) 0.
  set({"jawOpen"}, 0.52f);
  for (const EmotionScore& s : scoreEmotions(head_, w_))
    if (s.emotion == "surprise") EXPECT_NEAR(s.score, 0.52 / 6, 1e-6);
    else if (s.emotion == "joy") EXPECT_NEAR(s.score, -0.52 / 48, 1e-6);  // 4 in, 48 outside
}

TEST_F(Emfacs, EverythingMovingEquallyIsNoEmotion) {
  std::fill(w_.begin(), w_.end(), 0.4f);
  EXPECT_EQ(emotionLabel(head_, w_), "");
  AvatarModel named;  // channels without ARKit names count for nothing
  named.channels = {{"Smile", ""}, {"Frown", ""}};
  EXPECT_EQ(emotionLabel(named, std::vector<float>{1.f, 0.f}), "");
}

}  // namespace
}  // namespace mimic::avatar
