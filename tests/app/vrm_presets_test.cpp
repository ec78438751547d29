// The VRM presets the VMC sink derives from the ARKit weights and the reading (vrm_presets.h),
// on constructed weights whose presets are worked out by hand from the header's formula.
#include "app/outputs/vrm_presets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "avatar/model/arkit_names.h"

namespace mimic::app {
namespace {

enum { kJoy, kAngry, kSorrow, kFun, kA, kI, kU, kE, kO, kBlinkL, kBlinkR };

struct Face {
  std::array<float, 52> w{};
  Face& set(std::string_view name, float value) {
    for (size_t k = 0; k < avatar::kArkitNames.size(); ++k)
      if (avatar::kArkitNames[k] == name) {
        w[k] = value;
        return *this;
      }
    ADD_FAILURE() << name << " is not an ARKit name";
    return *this;
  }
  Face& both(std::string_view stem, float value) {  // stem + Left and Right
    return set(std::string(stem) + "Left", value).set(std::string(stem) + "Right", value);
  }
};

std::array<float, 11> presets(const Face& f, std::string_view label = "", float intensity = 0) {
  return vrmPresets(f.w, label, intensity);
}

TEST(VrmPresets, NamesAreTheVrm0PresetsInOrder) {
  EXPECT_EQ(kVrmPresetNames[kJoy], "Joy");
  EXPECT_EQ(kVrmPresetNames[kFun], "Fun");
  EXPECT_EQ(kVrmPresetNames[kA], "A");
  EXPECT_EQ(kVrmPresetNames[kO], "O");
  EXPECT_EQ(kVrmPresetNames[kBlinkL], "Blink_L");
  EXPECT_EQ(kVrmPresetNames[kBlinkR], "Blink_R");
}

TEST(VrmPresets, NeutralFaceWithoutReadingIsAllZero) {
  for (float v : presets(Face{})) EXPECT_EQ(v, 0.f);
}

TEST(VrmPresets, TheSmileIsJoyWithOrWithoutTheCheeks) {
  // smile 0.8: Joy 0.8 whatever the cheeks do; Fun comes from a label only.
  for (float cheeks : {0.f, 0.3f, 1.f}) {
    const auto p = presets(Face{}.both("mouthSmile", 0.8f).both("cheekSquint", cheeks));
    EXPECT_FLOAT_EQ(p[kJoy], 0.8f) << "cheeks " << cheeks;
    EXPECT_EQ(p[kFun], 0.f);
    // A closed smile is no vowel.
    for (int v : {kA, kI, kU, kE, kO}) EXPECT_EQ(p[v], 0.f) << kVrmPresetNames[v];
  }
  // Left and right are averaged: (1 + 0) / 2.
  EXPECT_FLOAT_EQ(presets(Face{}.set("mouthSmileLeft", 1))[kJoy], 0.5f);
}

TEST(VrmPresets, TheReadingsLabelGivesItsPresetTheIntensity) {
  EXPECT_FLOAT_EQ(presets(Face{}, "joy", 0.9f)[kJoy], 0.9f);
  EXPECT_FLOAT_EQ(presets(Face{}, " Happiness ", 0.4f)[kJoy], 0.4f);  // case, spaces
  EXPECT_FLOAT_EQ(presets(Face{}, "anger", 0.6f)[kAngry], 0.6f);
  EXPECT_FLOAT_EQ(presets(Face{}, "sadness", 0.7f)[kSorrow], 0.7f);
  EXPECT_FLOAT_EQ(presets(Face{}, "fun", 0.2f)[kFun], 0.2f);
  // Only that preset: joy read says nothing of Fun, Angry, Sorrow or the mouth.
  const auto joy = presets(Face{}, "joy", 0.9f);
  for (int k = kJoy + 1; k < 11; ++k) EXPECT_EQ(joy[k], 0.f) << kVrmPresetNames[k];
  // Labels with no VRM 0.x preset, the neutral (""), and an intensity beyond 1.
  for (const char* label : {"surprise", "fear", "disgust", "unlabelled", "", "joyful"})
    for (float v : presets(Face{}, label, 0.8f)) EXPECT_EQ(v, 0.f) << label;
  EXPECT_FLOAT_EQ(presets(Face{}, "joy", 3.f)[kJoy], 1.f);
}

TEST(VrmPresets, EachEmotionIsTheLargerOfTheReadingAndTheFace) {
  // Sorrow's face: mean(browInnerUp 0.6, browDown 0.3, mouthFrown 0.9) = 0.6.
  const Face sad = Face{}.set("browInnerUp", 0.6f).both("browDown", 0.3f).both("mouthFrown", 0.9f);
  EXPECT_FLOAT_EQ(presets(sad)[kSorrow], 0.6f);
  EXPECT_FLOAT_EQ(presets(sad, "sadness", 0.4f)[kSorrow], 0.6f);  // the face is larger
  EXPECT_FLOAT_EQ(presets(sad, "sadness", 0.8f)[kSorrow], 0.8f);  // the reading is
  // Angry's face: mean(browDown 0.8, eyeWide 0.4, eyeSquint 0.4, mouthPress 0.4) = 0.5.
  const Face angry =
      Face{}.both("browDown", 0.8f).both("eyeWide", 0.4f).both("eyeSquint", 0.4f).both("mouthPress", 0.4f);
  EXPECT_FLOAT_EQ(presets(angry)[kAngry], 0.5f);
  // Joy: the face's 0.3 against the reading's 0.7, and the other way round.
  EXPECT_FLOAT_EQ(presets(Face{}.both("mouthSmile", 0.3f), "joy", 0.7f)[kJoy], 0.7f);
  EXPECT_FLOAT_EQ(presets(Face{}.both("mouthSmile", 0.9f), "happy", 0.7f)[kJoy], 0.9f);
}

TEST(VrmPresets, VisemesFollowHowOpenRoundAndSpreadTheMouthIs) {
  // Open, neither round nor spread: A.
  auto p = presets(Face{}.set("jawOpen", 1));
  EXPECT_FLOAT_EQ(p[kA], 1.f);
  for (int v : {kI, kU, kE, kO}) EXPECT_EQ(p[v], 0.f) << kVrmPresetNames[v];
  // Half open and round (funnel 0.8): O = 0.5 * 0.8, U = 0.5 * 0.8, A = 0.5 * 0.2.
  p = presets(Face{}.set("jawOpen", 0.5f).set("mouthFunnel", 0.8f));
  EXPECT_FLOAT_EQ(p[kO], 0.4f);
  EXPECT_FLOAT_EQ(p[kU], 0.4f);
  EXPECT_FLOAT_EQ(p[kA], 0.1f);
  EXPECT_EQ(p[kE], 0.f);
  EXPECT_EQ(p[kI], 0.f);
  // A closed pucker: U only.
  p = presets(Face{}.set("mouthPucker", 0.7f));
  EXPECT_FLOAT_EQ(p[kU], 0.7f);
  EXPECT_EQ(p[kO], 0.f);
  // Spread (stretch 0.6): closed -> I; half open -> E 0.3, I 0.3, A 0.5 * 0.4.
  p = presets(Face{}.both("mouthStretch", 0.6f));
  EXPECT_FLOAT_EQ(p[kI], 0.6f);
  EXPECT_EQ(p[kE], 0.f);
  p = presets(Face{}.both("mouthStretch", 0.6f).set("jawOpen", 0.5f));
  EXPECT_FLOAT_EQ(p[kE], 0.3f);
  EXPECT_FLOAT_EQ(p[kI], 0.3f);
  EXPECT_FLOAT_EQ(p[kA], 0.2f);
}

TEST(VrmPresets, BlinksAreTheArkitBlinksPerSide) {
  const auto p = presets(Face{}.set("eyeBlinkLeft", 0.7f).set("eyeBlinkRight", 0.2f));
  EXPECT_FLOAT_EQ(p[kBlinkL], 0.7f);
  EXPECT_FLOAT_EQ(p[kBlinkR], 0.2f);
}

TEST(VrmPresets, WeightsOutOfRangeOrNotFiniteAreClamped) {
  auto p = presets(Face{}.set("jawOpen", 1.5f).set("eyeBlinkLeft", -0.3f));
  EXPECT_FLOAT_EQ(p[kA], 1.f);
  EXPECT_EQ(p[kBlinkL], 0.f);
  p = presets(Face{}.set("jawOpen", std::numeric_limits<float>::quiet_NaN())
                  .set("eyeBlinkRight", std::numeric_limits<float>::infinity()),
              "joy", std::numeric_limits<float>::quiet_NaN());
  for (float v : p) EXPECT_EQ(v, 0.f);
}

TEST(VrmPresets, AnyFaceGivesPresetsInTheUnitIntervalAndVisemesSummingToAtMostOne) {
  std::mt19937 rng(25);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int trial = 0; trial < 2000; ++trial) {
    Face f;
    for (float& w : f.w) w = u(rng);
    const auto p = presets(f, trial % 2 ? "joy" : "sadness", u(rng));
    for (float v : p) {
      EXPECT_GE(v, 0.f);
      EXPECT_LE(v, 1.f);
    }
    EXPECT_LE(p[kA] + p[kI] + p[kU] + p[kE] + p[kO], 1.f + 1e-5f);
  }
}

}  // namespace
}  // namespace mimic::app
